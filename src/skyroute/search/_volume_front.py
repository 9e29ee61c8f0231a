"""Compiled BOA* over a quality volume: the Pareto front of (length, outage distance) in 3-D.

The volume is the padded, flattened layout of `._volume` (``cls`` OPEN,
WALL or BLOCKED; a move is refused into a cell that is not open, or past a
blocked cell of its box). A label is a partial path with its length ``g1``
(the sum of the Euclidean steps) and its (expected) outage distance ``g2``
(half-step rule: a step of length l costs ``l (p(u) + p(v)) / 2`` with p a
cell's outage probability, 0 or 1 on a binary volume). That is the soft
additive model's own edge cost (``._volume.volume_search`` with the weight
``1 + (alpha - 1) p``) less the length, divided by alpha - 1: the cost at
alpha is ``g1 + (alpha - 1) g2``, so the optimum at every alpha is a point of
the front. Labels leave a binary heap in lexicographic order of
``(g1 + h1, g2 + h2)``, ``h1`` the straight-line distance to the destination
and ``h2`` the least outage distance to it; a popped label is dropped when an
earlier label at its node had a second cost no larger (BOA*, Hernandez et
al., 2023). Lengths are float sums here (steps between unequally spaced
layers have no common unit), so comparisons of second costs use the slack
`BOUND_SLACK`, and the caller filters the solutions once more.

Every created label is kept (its node, its parent, its two costs): the
search is meant for volumes of moderate size, within the caller's memory
budget. A length bound (`max_f1`) drops every label whose ``g1 + h1``
exceeds it: no path through it can meet the bound, so the solutions are the
front's points within it, exactly.
"""

from __future__ import annotations

import math

from numba import njit

from ..config import BOUND_SLACK
from . import _queue as q
from ._kernel import EXHAUSTED
from ._labels import GROW, PAUSE, boa_pruned
from ._volume import (
    OPEN,
    _corner_blocked,
    _offsets,
    _step_tables,
    _strides_and_cell,
    box_blocked,
)

__all__ = ["EXHAUSTED", "GROW", "PAUSE", "front_run"]
# (labels created, heap size, solutions, labels expanded)
N_STATE = 4
_EPS = BOUND_SLACK


@njit(cache=True, nogil=True)
def front_run(space, dst, corner_cutting, prob, max_f1, h2, g2min, labels, heap, sols, state, max_pops):
    """Pop and expand labels until the open list is empty (EXHAUSTED), an array is full (GROW) or `max_pops` pops.

    `space` is the volume's bundle (``._volume.SPACE``). `prob` (each
    node's outage probability, 0 or 1 on a binary volume), `h2` and `g2min`
    (inf at the start) have one entry per node; `max_f1` bounds the length
    of a path (m, inf: none); `labels` = ``(lnode, lparent, lg1, lg2)`` hold the
    labels (label 0 the source's), `heap` = ``(hk, hf, hs)`` the heap
    (f1, -f2, label), ``sols`` the labels that reached `dst`, by increasing
    length. `state` is kept between calls.
    """
    cls, altitude, shape, res, moves, box = space
    lnode, lparent, lg1, lg2 = labels
    hk, hf, hs = heap
    sk, si, kd, id_, jd = _strides_and_cell(shape, dst)
    n_moves = moves.shape[0]
    offsets = _offsets(moves, sk, si)
    step_m, _ = _step_tables(altitude, moves, res, 0.0, 0.0)
    n_lab, size, n_sols, n_exp = state[0], state[1], state[2], state[3]
    status = EXHAUSTED
    pops = 0
    while size > 0:
        if pops >= max_pops:
            status = PAUSE
            break
        if n_lab + n_moves > lnode.size or size + n_moves > hk.size or n_sols + 1 > sols.size:
            status = GROW
            break
        e, size = q.heap_pop(hk, hf, hs, size)
        pops += 1
        u = lnode[e]
        g2 = lg2[e]
        if boa_pruned(g2, u, dst, h2, g2min):
            continue
        if u == dst:
            sols[n_sols] = e
            n_sols += 1
            continue
        n_exp += 1
        g1 = lg1[e]
        ku = u // sk
        iu = (u % sk) // si
        ju = u % si
        ou = prob[u]
        for m in range(n_moves):
            v = u + offsets[m]
            if cls[v] != OPEN:
                continue
            dk, di, dj = moves[m, 0], moves[m, 1], moves[m, 2]
            if _corner_blocked(cls, u, v, dk, di, dj, sk, si, corner_cutting):
                continue
            if box_blocked(cls, u, box, m):
                continue
            length = step_m[ku, m]
            ng2 = g2 + 0.5 * length * (ou + prob[v])
            if ng2 >= g2min[v] - _EPS or ng2 + h2[v] >= g2min[dst] - _EPS:
                continue
            ng1 = g1 + length
            ex = (iu + di - id_) * res
            ey = (ju + dj - jd) * res
            ez = altitude[kd] - altitude[ku + dk]
            f1 = ng1 + math.sqrt(ex * ex + ey * ey + ez * ez)
            if f1 > max_f1 + _EPS:
                continue
            lnode[n_lab], lparent[n_lab], lg1[n_lab], lg2[n_lab] = v, e, ng1, ng2
            q.heap_push(hk, hf, hs, size, f1, -(ng2 + h2[v]), n_lab)
            size += 1
            n_lab += 1
    state[0], state[1], state[2], state[3] = n_lab, size, n_sols, n_exp
    return status
