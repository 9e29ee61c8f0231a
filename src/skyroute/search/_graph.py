"""Compiled searches on an explicit graph in CSR form (`.graph.EdgeGraph`): Dijkstra or A*, and BOA*.

A graph is ``(indptr, indices)``: the edges leaving node u are the slots
``indptr[u] : indptr[u + 1]``, slot s going to ``indices[s]``; costs are arrays
with one entry per slot. Both searches use the binary heap of `._queue`,
which pops the smaller key first, then the larger g, then the earlier push.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..config import BOUND_SLACK
from . import _queue as q
from ._kernel import EXHAUSTED
from ._labels import GROW, PAUSE, boa_pruned

__all__ = ["EXHAUSTED", "GROW", "PAUSE", "boa_run", "dijkstra"]
_EPS = BOUND_SLACK


@njit(cache=True, nogil=True)
def dijkstra(indptr, indices, c1, c2, weight2, src, targets, xyz, dist, g1, g2, pred):
    """Dijkstra (or A*) from `src` on the edge weights ``c1 + weight2 * c2``; returns the number of nodes settled.

    `dist`, `g1`, `g2` (inf) and `pred` (-1) have one entry per node and are
    filled: the least cost, the sums of `c1` and of `c2` along the path that
    gives it, and the node before the last on that path (as a label's parent:
    `._labels.label_path` reads the path off it). The search ends when
    every node of `targets` is settled (an empty `targets`: every node
    reachable). With node coordinates `xyz` (shape (n, 3); (0, 3) for none)
    and one target it is A*, its heuristic the straight-line distance to
    the target: consistent when no edge's weight is below the distance
    between its ends. The heap pops the least key, then the larger cost so
    far, then the earlier push, and a node's `pred` changes only on a
    strictly smaller cost, so of equal-cost paths the one kept reaches each
    node from the neighbour settled first (slots in order).
    """
    n = indptr.size - 1
    done = np.zeros(n, dtype=np.bool_)
    wanted = np.zeros(n, dtype=np.bool_)
    left = 0
    for k in targets:
        if not wanted[k]:
            wanted[k] = True
            left += 1
    # A push follows the relaxation of an edge out of a settled node, each edge's once: the heap never
    # holds more than E + 1 entries, and arrays that never grow keep the loop free of reallocation.
    cap = indices.size + 1
    hk = np.empty(cap)
    hg = np.empty(cap)
    hs = np.empty(cap, dtype=np.int64)
    astar = xyz.shape[0] > 0 and targets.size == 1
    t = targets[0] if astar else 0
    dist[src], g1[src], g2[src] = 0.0, 0.0, 0.0
    hk[0], hg[0], hs[0] = 0.0, 0.0, src
    size, seq, settled = 1, 1, 0
    while size > 0:
        tag, size = q.heap_pop(hk, hg, hs, size)
        u = tag & q.NODE_MASK
        if done[u]:
            continue
        done[u] = True
        settled += 1
        if wanted[u]:
            left -= 1
            if left == 0:
                break
        du = dist[u]
        for s in range(indptr[u], indptr[u + 1]):
            v = indices[s]
            nd = du + (c1[s] + weight2 * c2[s])
            # A settled node keeps its path (the sums of a consistent A* may round a later one lower).
            if nd < dist[v] and not done[v]:
                dist[v], g1[v], g2[v], pred[v] = nd, g1[u] + c1[s], g2[u] + c2[s], u
                h = 0.0
                if astar:
                    dx, dy, dz = xyz[v, 0] - xyz[t, 0], xyz[v, 1] - xyz[t, 1], xyz[v, 2] - xyz[t, 2]
                    h = math.sqrt(dx * dx + dy * dy + dz * dz)
                q.heap_push(hk, hg, hs, size, nd + h, nd, (seq << 32) | v)
                size += 1
                seq += 1
    return settled


@njit(cache=True, nogil=True)
def boa_run(graph, dst, h1, h2, bound2, first_only, g2min, labels, heap, sols, state, stop, max_pops):
    """BOA* on two per-slot costs: pop and expand labels until done (EXHAUSTED), full (GROW) or `max_pops` pops.

    `graph` = ``(indptr, indices, c1, c2)``. A label is a path from the
    source with its sums ``g1``, ``g2``; labels leave the heap in
    lexicographic order of ``(g1 + h1, g2 + h2)``, and a popped label is
    dropped when an earlier label at its node, or a solution, had a second
    cost no larger (within `BOUND_SLACK`; Hernandez et al., 2023). `h1`, `h2`
    must be consistent lower bounds (exact backward distances are). A label
    whose ``g2 + h2`` passes `bound2` is not created. With `first_only` the
    search ends once the keys pass the first solution's ``g1`` by the slack:
    its solutions are then those of least ``g1`` (to the slack), the last the
    one of least ``g2``.

    `g2min` (inf) has one entry per node; `labels` = ``(lnode, lparent, lg1,
    lg2)`` (label 0 the source's), `heap` = ``(hk, hf, hs)`` (f1, -f2,
    label), `sols` the labels at `dst` in the order found, `state` = (labels,
    heap size, solutions, labels expanded) and `stop` = [the key past which
    the search ends] are kept between calls.
    """
    indptr, indices, c1, c2 = graph
    lnode, lparent, lg1, lg2 = labels
    hk, hf, hs = heap
    n_nodes = indptr.size - 1
    deg = 0
    for u in range(n_nodes):
        deg = max(deg, indptr[u + 1] - indptr[u])
    n_lab, size, n_sols, n_exp = state[0], state[1], state[2], state[3]
    status = EXHAUSTED
    pops = 0
    while size > 0:
        if pops >= max_pops:
            status = PAUSE
            break
        if n_lab + deg > lnode.size or size + deg > hk.size or n_sols + 1 > sols.size:
            status = GROW
            break
        if hk[0] > stop[0]:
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
            if first_only and n_sols == 1:
                stop[0] = lg1[e] + _EPS
            continue
        n_exp += 1
        g1 = lg1[e]
        for s in range(indptr[u], indptr[u + 1]):
            v = indices[s]
            ng2 = g2 + c2[s]
            f2 = ng2 + h2[v]
            if ng2 >= g2min[v] - _EPS or f2 >= g2min[dst] - _EPS or f2 > bound2 + _EPS:
                continue
            ng1 = g1 + c1[s]
            lnode[n_lab], lparent[n_lab], lg1[n_lab], lg2[n_lab] = v, e, ng1, ng2
            q.heap_push(hk, hf, hs, size, ng1 + h1[v], -f2, n_lab)
            size += 1
            n_lab += 1
    state[0], state[1], state[2], state[3] = n_lab, size, n_sols, n_exp
    return status
