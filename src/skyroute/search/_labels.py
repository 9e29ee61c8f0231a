"""Compiled bi-criteria label searches: the Pareto front and outage-run constraints.

A label is a partial path ending at a node, with two costs: ``g1`` the
length flown and ``g2`` either the outage distance so far (the Pareto
search) or the length of the outage run in progress (a bound on it is the
constraint). Labels leave the open list in lexicographic order of
``(g1 + h1, g2 + h2)``, and a label is discarded when an earlier label at the
same node had a second cost no larger: it then dominates it (BOA*, Hernandez
et al., "Simple and efficient bi-objective search algorithms via fast
dominance checks", 2023). ``h1`` is the octile distance, exact on a grid
without walls, and ``h2`` the least outage distance to the destination (a
backward Dijkstra) or 0.

Lengths are kept exact: a length is ``res (a + b sqrt 2)`` with integer counts
of straight and diagonal (half) steps, and every cost is computed from its
counts in one fixed way, so that equal costs are equal floats and the
lexicographic order and the dominance test see ties as ties.

The grid is the padded, flattened layout of `._kernel` (walls around it).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..config import BOUND_SLACK
from . import _queue as q
from ._grid import CLASS_MASK, FIRST_DIAGONAL, MOVES, N_MOVES, OUTAGE, SQRT2, move_blocked, outage_step_m, step_m
from ._kernel import EXHAUSTED, FOUND

MODE_PARETO = 0  # g2 = outage distance, additive; every non-dominated (g1, g2) is a solution
MODE_RUN_M = 1  # g2 = outage run in progress, metres (half-step rule); stop at the first solution
MODE_RUN_STATES = 2  # g2 = outage run in progress, in states

GROW = 9
PENDING = 3  # waiting labels remembered a node
# Columns of the search's per-node record, one 64-byte cache line a node: the least second cost of
# a label expanded there, the heuristic h2, and (f1, g2) of the last PENDING labels pushed there.
G2MIN, H2, PEND = 0, 1, 2
NODE_COLUMNS = 8
assert PEND + 2 * PENDING <= NODE_COLUMNS
PAUSE = 10  # `max_pops` labels popped: the driver checks its budget, then calls again
# The open list's ring of f1 buckets (see `run`): a bucket is 1/BUCKET_STEPS of a cell wide, and the
# ring spans 2 sqrt(2) cells, the largest rise of f1 in one step, with room to spare.
BUCKET_STEPS = 32
N_BUCKETS = 128
# Slack of the dominance test (sums of the same steps in another order differ in the last bits).
_EPS = BOUND_SLACK


@njit(cache=True, inline="always")
def boa_pruned(g2, u, dst, h2, g2min):
    """BOA*'s test of a popped label with second cost `g2` at node `u` (Hernandez et al., 2023).

    The label is pruned (True) when an earlier label at `u`, or a solution
    with its lower bound `h2`, has a second cost no larger (to `BOUND_SLACK`);
    otherwise `g2` becomes the least second cost expanded at `u`.
    """
    if g2 >= g2min[u] - _EPS or g2 + h2[u] >= g2min[dst] - _EPS:
        return True
    g2min[u] = g2
    return False


@njit(cache=True)
def outage_distance_to(cls, width, dst, res, limit):
    """Least outage distance (half-step rule) from every node to `dst`, metres; inf where unreachable.

    `limit` is the corner rule (:meth:`._grid.PaddedGrid.limit`).
    """
    n = cls.size
    dist = np.full(n, np.inf)
    done = np.zeros(n, dtype=np.bool_)
    hk = np.empty(1024)
    hg = np.zeros(1024)
    hs = np.empty(1024, dtype=np.int64)
    dist[dst] = 0.0
    hk[0], hs[0] = 0.0, dst
    state = np.array([1, 1], dtype=np.int64)  # entries in the heap, next push number
    # The heap grows between calls of the loop, not inside it: an array rebound in a compiled loop
    # costs a reference count on every access.
    while _outage_distance_run(cls, width, res, limit, dist, done, hk, hg, hs, state):
        hk = q.grown(hk, 2 * hk.size)
        hg = q.grown(hg, 2 * hg.size)
        hs = q.grown(hs, 2 * hs.size)
        hg[hg.size // 2 :] = 0.0
    return dist


@njit(cache=True)
def _outage_distance_run(cls, width, res, limit, dist, done, hk, hg, hs, state):
    """`outage_distance_to`'s Dijkstra, run until the heap is empty (False) or might overflow (True)."""
    size, seq = state[0], state[1]
    full = False
    while size > 0:
        if size + N_MOVES > hk.size:
            full = True
            break
        tag, size = q.heap_pop(hk, hg, hs, size)
        u = tag & q.NODE_MASK
        if done[u]:
            continue
        done[u] = True
        cu = cls[u] & CLASS_MASK
        for m in range(N_MOVES):
            v = u + MOVES[m, 0] * width + MOVES[m, 1]
            if move_blocked(cls, u, v, m, width, limit):
                continue
            nd = dist[u] + outage_step_m(step_m(m, res), cu + (cls[v] & CLASS_MASK))
            if nd < dist[v]:
                dist[v] = nd
                q.heap_push(hk, hg, hs, size, nd, 0.0, (seq << 32) | v)
                size += 1
                seq += 1
    state[0], state[1] = size, seq
    return full


@njit(cache=True, inline="always")
def _length(res, straight, diagonal):
    return res * (straight + diagonal * SQRT2)


@njit(cache=True, inline="always")
def _second_cost(mode, res, bound, cu, cv, diagonal, s2, d2):
    """The second cost after a step from a cell of class `cu` into one of class `cv`.

    `s2`, `d2` are the counts before the step (straight and diagonal outage
    half steps, or for MODE_RUN_STATES the run in states). Returns (allowed,
    new counts, new second cost, peak): the outage distance (MODE_PARETO),
    or the run in progress, which grows by the step's halves that lie in
    outage and closes, that half step its last part, when the path enters a
    served cell (MODE_RUN_M), or counts outage states (MODE_RUN_STATES).
    `peak` is the longest the run gets in the step (a closing run's length);
    a step whose peak passes `bound` is not allowed.
    """
    n_out = cu + cv  # outage half steps of this step
    if mode == MODE_RUN_STATES:
        n2s, n2d = (s2 + 1 if cv == OUTAGE else 0), 0
        ng2 = float(n2s)
        return ng2 <= bound + _EPS, n2s, n2d, ng2, ng2
    n2s, n2d = (s2, d2 + n_out) if diagonal else (s2 + n_out, d2)
    ng2 = 0.5 * _length(res, n2s, n2d)
    peak = ng2
    if mode == MODE_RUN_M and cu == OUTAGE and cv != OUTAGE:
        n2s, n2d = 0, 0
        ng2 = 0.0
    return mode == MODE_PARETO or peak <= bound + _EPS, n2s, n2d, ng2, peak


@njit(cache=True)
def least_run(cls, width, src, dst, res, mode, limit):
    """The least longest outage run of any path from `src` to `dst` (MODE_RUN_M, metres, or MODE_RUN_STATES).

    A bi-criteria label search on (longest run so far, run in progress):
    labels leave in lexicographic order, and a label is dropped when an
    earlier one at its cell had no longer a run in progress (as in BOA*). The
    longest run never shrinks along a path, so the first label to reach
    `dst` carries the answer. inf when `dst` cannot be reached. `limit` is
    the corner rule (:meth:`._grid.PaddedGrid.limit`).
    """
    cap = 1024
    lnode = np.empty(cap, dtype=np.int32)
    lc = np.empty((cap, 2), dtype=np.int32)
    hk = np.empty(cap)
    hg = np.empty(cap)
    hs = np.empty(cap, dtype=np.int64)
    rmin = np.full(cls.size, np.inf)
    start = 1 if mode == MODE_RUN_STATES and (cls[src] & CLASS_MASK) == OUTAGE else 0
    lnode[0] = src
    lc[0, 0], lc[0, 1] = start, 0
    hk[0], hg[0], hs[0] = float(start), -float(start), 0
    n_labels, size = 1, 1
    while size > 0:
        worst = hk[0]
        tag, size = q.heap_pop(hk, hg, hs, size)
        x = tag & q.NODE_MASK
        u = lnode[x]
        s2, d2 = lc[x, 0], lc[x, 1]
        r = float(s2) if mode == MODE_RUN_STATES else 0.5 * _length(res, s2, d2)
        if r >= rmin[u] - _EPS:
            continue
        rmin[u] = r
        if u == dst:
            return worst
        cu = cls[u] & CLASS_MASK
        for m in range(N_MOVES):
            v = u + MOVES[m, 0] * width + MOVES[m, 1]
            if move_blocked(cls, u, v, m, width, limit):
                continue
            _, n2s, n2d, ng2, peak = _second_cost(
                mode, res, np.inf, cu, cls[v] & CLASS_MASK, m >= FIRST_DIAGONAL, s2, d2
            )
            if ng2 >= rmin[v] - _EPS:
                continue
            if n_labels + 1 > lnode.size or size + 1 > hk.size:
                lnode = q.grown(lnode, 2 * lnode.size)
                grown = np.empty((2 * lc.shape[0], 2), dtype=np.int32)
                grown[: lc.shape[0]] = lc
                lc = grown
                hk, hg, hs = q.grown(hk, 2 * hk.size), q.grown(hg, 2 * hg.size), q.grown(hs, 2 * hs.size)
            lnode[n_labels] = v
            lc[n_labels, 0], lc[n_labels, 1] = n2s, n2d
            # The heap breaks key ties by the larger g: give it -run so that the shorter run leaves first.
            q.heap_push(hk, hg, hs, size, max(worst, peak), -ng2, n_labels)
            n_labels += 1
            size += 1
    return np.inf


@njit(cache=True, error_model="numpy", nogil=True)
def run(problem, nodes, pool, lists, kept, heap, state, sols, max_pops, swap, stop_key):
    """Pop and expand labels until done, an array is full (GROW) or `max_pops` labels are popped (PAUSE).

    With `swap` (MODE_PARETO only) the two costs trade roles: labels leave in
    order of (outage f, length f), the dominance test is on the length, and
    ``nodes[:, H2]`` holds the outage heuristic while the length's is the
    octile distance; the search then finds the front from its least-outage
    end (the backward half of a bidirectional search, see `.pareto_paths`).
    The search also ends (EXHAUSTED) when the next label's key passes
    `stop_key`: the other half has found every solution beyond it.

    A label waiting in the open list lives in a slot of the pool ``pnode``,
    ``pparent``, ``pc`` (its node, its parent's expanded id, and its counts:
    straight and diagonal steps, its length; straight and diagonal half steps
    in outage, its outage distance or its run in progress, or for
    MODE_RUN_STATES the run in states), with its open-list entry ``pkey``,
    ``pg``, ``pseq`` (f1, -f2 and its creation number). A popped label frees
    its slot; only a label that is expanded is kept, as ``enode``,
    ``eparent`` (its path). Most labels are dominated when popped, so the kept
    ones are few and the pool holds no more than the open list. ``pend[v]``
    holds the costs (f1, g2) of the `PENDING` labels last pushed at node v,
    against which a new label is checked before it is pushed.

    The open list is a ring of `N_BUCKETS` buckets of f1, each `BUCKET_STEPS`
    of a cell wide, and a heap (``hk``, ``hg``, ``hs``) of the labels in the
    bucket being popped. A label's f1 exceeds its parent's by at most twice a
    diagonal step (the octile heuristic is consistent), so every waiting label
    lies within `N_BUCKETS` buckets of the one being popped. A label bound for
    a later bucket waits in its bucket's list (``head``, ``pnext``, ``count``)
    and enters the heap when its bucket's turn comes. The heap is small, and
    the pops follow the order of one heap of all labels: f1, then the smaller
    f2, then creation.

    `state` = (labels created, heap size, solutions, labels expanded, pool
    slots in use, free slots on the `free` stack, labels in bucket lists, the
    bucket being popped, heap entries the next bucket needs), kept between calls.

    The arrays arrive in bundles (tuples, unpacked here): `problem` =
    (``cls``, ``width``, ``src``, ``dst``, ``res``, ``mode``, ``bound``,
    ``limit``, the corner rule of :meth:`._grid.PaddedGrid.limit`), `pool` = (``pnode``, ``pparent``, ``pc``, ``pnext``,
    ``pkey``, ``pg``, ``pseq``, ``free``), `lists` = (``head``, ``count``),
    `kept` = (``enode``, ``eparent``), `heap` = (``hk``, ``hg``, ``hs``):
    what grows together travels together (`._driver._Search`).
    """
    cls, width, src, dst, res, mode, bound, limit = problem
    pnode, pparent, pc, pnext, pkey, pg, pseq, free = pool
    head, count = lists
    enode, eparent = kept
    hk, hg, hs = heap
    n_created, size, n_sols, n_exp, pool_top, n_free = state[0], state[1], state[2], state[3], state[4], state[5]
    n_listed, cur = state[6], state[7]
    inv_width = BUCKET_STEPS / res
    i_dst = dst // width
    j_dst = dst % width
    status = EXHAUSTED
    pops = 0
    while True:
        if size == 0:
            if n_listed == 0:
                break
            r = cur & (N_BUCKETS - 1)
            while head[r] < 0:
                cur += 1
                r = cur & (N_BUCKETS - 1)
            if count[r] + 8 > hk.size:
                state[8] = count[r] + 8
                status = GROW
                break
            y = head[r]
            while y >= 0:
                q.heap_push(hk, hg, hs, size, pkey[y], pg[y], (np.int64(pseq[y]) << 32) | y)
                size += 1
                y = pnext[y]
            n_listed -= count[r]
            head[r], count[r] = -1, 0
        if (
            n_exp + 1 > enode.size
            or size + 8 > hk.size
            or n_sols + 1 > sols.size
            or (n_free < 8 and pool_top + 8 > pnode.size)
        ):
            state[8] = size + 8
            status = GROW
            break
        if pops >= max_pops:
            status = PAUSE
            break
        if hk[0] > stop_key + _EPS:
            break
        pops += 1
        tag, size = q.heap_pop(hk, hg, hs, size)
        x = tag & q.NODE_MASK  # pool slot
        u = pnode[x]
        parent = pparent[x]
        s1, d1, s2, d2 = pc[x, 0], pc[x, 1], pc[x, 2], pc[x, 3]
        free[n_free] = x
        n_free += 1
        g2 = 0.5 * _length(res, s2, d2) if mode != MODE_RUN_STATES else float(s2)
        if swap:
            # The length is the second cost: compared at u, and bounded by the octile distance to dst.
            g2 = _length(res, s1, d1)
            ou = abs(u // width - i_dst)
            ov = abs(u % width - j_dst)
            h_second = _length(res, max(ou, ov) - min(ou, ov), min(ou, ov))
        else:
            h_second = nodes[u, H2]
        if g2 >= nodes[u, G2MIN] - _EPS or g2 + h_second >= nodes[dst, G2MIN] - _EPS:
            continue
        nodes[u, G2MIN] = g2
        e = n_exp
        enode[e], eparent[e] = u, parent
        n_exp += 1
        if u == dst:
            sols[n_sols] = e
            n_sols += 1
            if mode != MODE_PARETO:
                status = FOUND
                break
            continue
        cu = cls[u] & CLASS_MASK
        row = u // width
        ui = row - i_dst
        uj = u - row * width - j_dst
        for m in range(N_MOVES):
            di = MOVES[m, 0]
            dj = MOVES[m, 1]
            v = u + di * width + dj
            if move_blocked(cls, u, v, m, width, limit):
                continue
            cv = cls[v] & CLASS_MASK
            diagonal = m >= FIRST_DIAGONAL
            n1s, n1d = (s1, d1 + 1) if diagonal else (s1 + 1, d1)
            ok, n2s, n2d, ng2, _ = _second_cost(mode, res, bound, cu, cv, diagonal, s2, d2)
            if not ok:
                continue
            vi = abs(ui + di)
            vj = abs(uj + dj)
            lo = min(vi, vj)
            nf1 = _length(res, n1s + max(vi, vj) - lo, n1d + lo)  # g1 + octile h1, from counts
            nf2 = ng2 + nodes[v, H2]
            if swap:
                # Key on the outage, compare and bound the length.
                nf1, nf2 = nf2, nf1
                ng2 = _length(res, n1s, n1d)
            if ng2 >= nodes[v, G2MIN] - _EPS or nf2 >= nodes[dst, G2MIN] - _EPS:
                continue
            # A label still waiting at v that is no longer and has no larger second cost makes this one
            # redundant: that label is expanded before it, or dropped for a reason that drops this one too.
            dominated = False
            dead = -1
            g2v = nodes[v, G2MIN]
            for r in range(PEND, PEND + 2 * PENDING, 2):
                if nodes[v, r] <= nf1 + _EPS and nodes[v, r + 1] <= ng2 + _EPS:
                    dominated = True
                    break
                if nodes[v, r + 1] >= g2v - _EPS:
                    dead = r
            if dominated:
                continue
            if dead < 0:
                for r in range(PEND + 2 * PENDING - 2, PEND, -2):
                    nodes[v, r], nodes[v, r + 1] = nodes[v, r - 2], nodes[v, r - 1]
                dead = PEND
            # A remembered label whose second cost is no less than an expanded one's can no longer make
            # a new label redundant (the expanded one does): its slot is reused first.
            nodes[v, dead], nodes[v, dead + 1] = nf1, ng2
            if n_free > 0:
                n_free -= 1
                y = free[n_free]
            else:
                y = pool_top
                pool_top += 1
            pnode[y], pparent[y] = v, e
            pc[y, 0], pc[y, 1], pc[y, 2], pc[y, 3] = n1s, n1d, n2s, n2d
            # The heap breaks key ties by the larger g: give it -f2 so that the smaller f2 leaves first.
            bucket = np.int64(nf1 * inv_width)
            if bucket <= cur:
                q.heap_push(hk, hg, hs, size, nf1, -nf2, (n_created << 32) | y)
                size += 1
            else:
                r = bucket & (N_BUCKETS - 1)
                pkey[y], pg[y], pseq[y] = nf1, -nf2, n_created
                pnext[y] = head[r]
                head[r] = y
                count[r] += 1
                n_listed += 1
            n_created += 1
    state[0], state[1], state[2], state[3], state[4], state[5] = n_created, size, n_sols, n_exp, pool_top, n_free
    state[6], state[7] = n_listed, cur
    return status


@njit(cache=True)
def label_path(lnode, lparent, x):
    """Nodes of the path of expanded label `x` (``lnode``, ``lparent`` the expanded labels), start first."""
    n = 0
    y = x
    while y >= 0:
        n += 1
        y = lparent[y]
    out = np.empty(n, dtype=np.int64)
    y = x
    for i in range(n - 1, -1, -1):
        out[i] = lnode[y]
        y = lparent[y]
    return out
