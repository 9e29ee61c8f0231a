"""Compiled search over a quality volume: K layers of one grid, 26 (or 10) moves.

The volume is padded with one wall cell on every side and flattened as
``node = (k * (N + 2) + i) * (M + 2) + j`` (padded indices), so that every
move is a fixed offset. The additive cost of a step u -> v is (``docs/planning.md``)

    l (w(u) + w(v)) / 2 + climb max(dz, 0) + descent max(-dz, 0) + handover [s(u) != s(v)]

with l the Euclidean distance between the cell centres, w the cell's cost
per metre (1 served, alpha in outage, or ``1 + (alpha - 1) p`` for an outage
probability p), dz the altitude change and s the serving cell (-1 unknown,
never a handover).

A BLOCKED node (``docs/airspace.md``) is never entered, and a move is refused
when any cell of the axis-aligned box spanned by its two end cells is
BLOCKED, whatever corner_cutting says; corner_cutting governs the WALL nodes
only (the outage that alpha = inf forbids). The boxes are looked at only when
the volume has a BLOCKED node (``box`` in `SPACE`, otherwise None, and each
kernel is then compiled without the test).
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from numba import njit, types
from numba.extending import overload

from . import _queue as q
from ._kernel import last_target

OPEN = np.uint8(0)
WALL = np.uint8(2)
CLOSED = np.uint8(3)  # set by the search on the nodes it closes
#: A blocked cell (``docs/airspace.md``): never entered, and no move's box may hold one, whatever corner_cutting says.
BLOCKED = np.uint8(4)
IN_OUTAGE = np.uint8(0x10)  # above the class, for the FIFO search: the cell's cost class
FOUND = 1
EXHAUSTED = 2
#: The laid-out volume the kernels take as one bundle: the class of each padded node, the padded layers'
#: altitudes, the padded shape (K + 2, N + 2, M + 2), the cell side in metres, the moves, and the moves'
#: boxes (`box_table`) where some node is BLOCKED, else None (chosen once per search: a kernel given None
#: is compiled without the box test, `box_blocked`, so that a volume without blocked cells pays nothing for it).
SPACE = ("cls", "altitude", "shape", "res", "moves", "box")
#: The most cells a move's box holds besides its two ends (a slanted diagonal's 2 x 2 x 2 box).
MAX_BOX = 6


def moves(vertical: str, neighbours: int = 8) -> np.ndarray:
    """Moves ``(dk, di, dj)``: the in-layer ones, then straight up and down, then (``"any"``) those that do both.

    `neighbours` 8: the 8 in-layer moves and 16 that change layer too; 4: the
    4 straight in-layer moves and 8 that change layer too.
    """
    flat = [
        (0, di, dj)
        for di in (-1, 0, 1)
        for dj in (-1, 0, 1)
        if (di, dj) != (0, 0) and (neighbours == 8 or di == 0 or dj == 0)
    ]
    column = [(1, 0, 0), (-1, 0, 0)]
    slanted = [(dk, di, dj) for dk in (1, -1) for di, dj in ((m[1], m[2]) for m in flat)]
    return np.array(flat + column + (slanted if vertical == "any" else []), dtype=np.int64)


@njit(cache=True, inline="always")
def _corner_blocked(cls, u, v, dk, di, dj, sk, si, corner_cutting):
    """An in-layer diagonal component next to a wall, when corners may not be cut (in both layers)."""
    if corner_cutting or di == 0 or dj == 0:
        return False
    for layer in (0, dk):
        base = u + layer * sk
        if cls[base + di * si] == WALL or cls[base + dj] == WALL:
            return True
    return False


def box_table(moves: np.ndarray, shape) -> np.ndarray:
    """Per move, how many cells its axis-aligned box holds besides its two ends, then their offsets.

    `shape` is the padded (K + 2, N + 2, M + 2). The box of a move
    ``(dk, di, dj)`` is every ``(a, b, c)`` with a in {0, dk}, b in {0, di},
    c in {0, dj}: 2 cells besides the ends for a diagonal in a layer or a
    straight slanted move, 6 for a slanted diagonal, none for a straight move.
    Row m is ``[count, offset, ...]`` (`MAX_BOX` offsets, the unused ones 0).
    """
    layer_stride, row_stride = shape[1] * shape[2], shape[2]
    table = np.zeros((moves.shape[0], MAX_BOX + 1), dtype=np.int64)
    for m, (dk, di, dj) in enumerate(moves.tolist()):
        # A corner takes each axis the move changes from one end or the other: the subsets of the
        # changed axes, less none (u) and all (v).
        changed = [d for d in ((dk, layer_stride), (di, row_stride), (dj, 1)) if d[0]]
        corners = [
            sum(d * stride for (d, stride), bit in zip(changed, bits, strict=True) if bit)
            for bits in itertools.product((0, 1), repeat=len(changed))
            if 0 < sum(bits) < len(changed)
        ]
        table[m, 0] = len(corners)
        table[m, 1 : 1 + len(corners)] = corners
    return table


@njit(cache=True, inline="always")
def _box_holds_blocked(cls, u, box, m):
    for t in range(box[m, 0]):  # noqa: SIM110 (a loop: Numba compiles no generator into any())
        if cls[u + box[m, 1 + t]] == BLOCKED:
            return True
    return False


def box_blocked(cls, u, box, m) -> bool:
    """Whether a cell of move `m`'s box from node `u` (its ends aside) is BLOCKED; False when `box` is None.

    `box` is `box_table`'s, or None for a volume without blocked cells. In a
    kernel the test is chosen by the type of `box` when it compiles
    (`_box_blocked_typed`): given None it is the constant False, and the
    kernel has no box test at all.
    """
    return box is not None and bool(_box_holds_blocked(cls, u, box, m))


@overload(box_blocked, inline="always")
def _box_blocked_typed(cls, u, box, m):
    if isinstance(box, types.NoneType):
        return lambda cls, u, box, m: False
    return lambda cls, u, box, m: _box_holds_blocked(cls, u, box, m)


@njit(cache=True, nogil=True)
def volume_search(space, weight, serving, costs, ends, astar, corner_cutting, out):
    """Dijkstra, or A* with the admissible 3-D heuristic, from `src` to `dst` (or to `targets`, as in `._kernel`).

    The bundles: `space` = ``(cls, altitude, shape, res, moves, box)`` (see
    `SPACE`), `costs` = ``(climb, descent, handover)``, `ends` =
    ``(src, dst, targets, n_targets)``, `out` = ``(g, parent)``.
    `shape` = (K + 2, N + 2, M + 2) padded; `altitude[k]` of padded layer k;
    `cls` is OPEN, WALL or BLOCKED (the search marks the nodes it closes CLOSED);
    `serving` has one entry per node, or one (no handovers counted); `g`
    (inf) receives the costs, `parent` the move index into each closed node.
    The heuristic is the straight-line distance plus the climb or descent
    cost of the net altitude change: each is a lower bound of its part of the
    cost and never falls by more than a step costs, so A* stays exact.
    Returns (status, nodes expanded).
    """
    cls, altitude, shape, res, moves, box = space
    climb, descent, handover = costs
    src, dst, targets, n_targets = ends
    g, parent = out
    sk, si, kd, id_, jd = _strides_and_cell(shape, dst)
    n_moves = moves.shape[0]
    offsets = _offsets(moves, sk, si)
    step_m, vertical_cost = _step_tables(altitude, moves, res, climb, descent)
    has_serving = serving.size == cls.size
    hk = np.empty(4096)
    hg = np.empty(4096)
    hs = np.empty(4096, dtype=np.int64)
    g[src] = 0.0
    hk[0], hg[0], hs[0] = 0.0, 0.0, src
    size, seq, expanded = 1, 1, 0
    left = np.array([n_targets], dtype=np.int64)
    multi = targets.size > 1  # targets marked: stop when the last closes
    while size > 0:
        tag, size = q.heap_pop(hk, hg, hs, size)
        u = tag & q.NODE_MASK
        if cls[u] == CLOSED:
            continue
        cls[u] = CLOSED
        expanded += 1
        if u == dst or (multi and last_target(targets, u, left, 0)):
            return FOUND, expanded
        ku = u // sk
        iu = (u % sk) // si
        ju = u % si
        for m in range(n_moves):
            v = u + offsets[m]
            if cls[v] != OPEN:
                continue
            dk, di, dj = moves[m, 0], moves[m, 1], moves[m, 2]
            if _corner_blocked(cls, u, v, dk, di, dj, sk, si, corner_cutting):
                continue
            if box_blocked(cls, u, box, m):
                continue
            cost = 0.5 * step_m[ku, m] * (weight[u] + weight[v]) + vertical_cost[ku, m]
            if has_serving and serving[u] >= 0 and serving[v] >= 0 and serving[u] != serving[v]:
                cost += handover
            nd = g[u] + cost
            if nd < g[v]:
                g[v] = nd
                parent[v] = m
                h = 0.0
                if astar:
                    ex = (iu + di - id_) * res
                    ey = (ju + dj - jd) * res
                    ez = altitude[kd] - altitude[ku + dk]
                    h = math.sqrt(ex * ex + ey * ey + ez * ez)
                    h += climb * ez if ez > 0.0 else -descent * ez
                if size + 1 > hk.size:
                    hk, hg, hs = q.grown(hk, 2 * hk.size), q.grown(hg, 2 * hg.size), q.grown(hs, 2 * hs.size)
                q.heap_push(hk, hg, hs, size, nd + h, nd, (seq << 32) | v)
                size += 1
                seq += 1
    return EXHAUSTED, expanded


def offsets(moves: np.ndarray, shape) -> np.ndarray:
    """Each move's offset in the flattened padded volume of `shape` (K + 2, N + 2, M + 2)."""
    return _offsets(moves, shape[1] * shape[2], shape[2])


@njit(cache=True)
def _offsets(moves, layer_stride, row_stride):
    return moves[:, 0] * layer_stride + moves[:, 1] * row_stride + moves[:, 2]


@njit(cache=True, inline="always")
def _strides_and_cell(shape, node):
    """The layer and row strides of the padded volume of `shape`, and `node`'s padded (k, i, j)."""
    sk = shape[1] * shape[2]
    si = shape[2]
    return sk, si, node // sk, (node % sk) // si, node % si


@njit(cache=True)
def _step_tables(altitude, moves, res, climb, descent):
    """A step's length and its climb or descent cost, by padded layer and move (they depend on nothing else)."""
    n_layers, n_moves = altitude.size, moves.shape[0]
    step_m = np.zeros((n_layers, n_moves))
    vertical_cost = np.zeros((n_layers, n_moves))
    for k in range(1, n_layers - 1):
        for m in range(n_moves):
            dz = altitude[k + moves[m, 0]] - altitude[k]
            step_m[k, m] = math.sqrt((moves[m, 1] ** 2 + moves[m, 2] ** 2) * res * res + dz * dz)
            vertical_cost[k, m] = climb * dz if dz > 0.0 else -descent * dz
    return step_m, vertical_cost


@njit(cache=True, nogil=True)
def volume_dijkstra_fifo(space, serving, costs, ends, alpha, corner_cutting, out):
    """Dijkstra over a binary volume with increment-class FIFOs instead of a heap (see `._queue`).

    The bundles are those of `volume_search`.

    `cls` marks outage cells with the bit `IN_OUTAGE` above their class
    (never on a BLOCKED cell, so that the box test compares whole bytes). A
    step's cost depends only on its layer, its move, whether its two cells
    are in outage and whether it hands over: a few
    thousand increments, each computed once. Children pushed with one
    increment arrive in key order, so each FIFO stays sorted and a pop takes
    the least of their heads. The costs are those of `volume_search`.
    Returns (status, nodes expanded).
    """
    cls, altitude, shape, res, moves, box = space
    climb, descent, handover = costs
    src, dst, targets, n_targets = ends
    g, parent = out
    sk = shape[1] * shape[2]
    si = shape[2]
    n_moves = moves.shape[0]
    n_layers = shape[0]
    offsets = _offsets(moves, sk, si)
    step_m, vertical_cost = _step_tables(altitude, moves, res, climb, descent)
    n_steps = n_layers * n_moves * 3 * 2
    inc = np.zeros(n_steps)
    for k in range(n_layers):
        for m in range(n_moves):
            for w in range(3):
                weights = (2.0, 1.0 + alpha, 2.0 * alpha)[w]  # served + served, one of each, both in outage
                for hand in range(2):
                    # The same sum as volume_search's, so that both searches give equal floats.
                    cost = 0.5 * step_m[k, m] * weights + vertical_cost[k, m]
                    inc[((k * n_moves + m) * 3 + w) * 2 + hand] = cost + handover if hand else cost
    # Steps of equal cost share one FIFO: layers equally spaced repeat the same few dozen
    # increments, and fewer FIFOs make a shallower heap of heads.
    increments = np.unique(inc)
    fifo_of = np.searchsorted(increments, inc)
    n_classes = increments.size
    has_serving = serving.size == cls.size
    cap = np.full(n_classes, 16, dtype=np.int64)
    base = np.arange(n_classes, dtype=np.int64) * 16
    first = np.zeros(n_classes, dtype=np.int64)
    last = np.zeros(n_classes, dtype=np.int64)
    grow = np.zeros(n_classes, dtype=np.bool_)
    # A FIFO entry's key is its g (no heuristic): one array serves as both.
    fk = np.empty(16 * n_classes)
    fs = np.empty(16 * n_classes, dtype=np.int64)
    hh = np.empty(n_classes, dtype=np.int64)
    g[src] = 0.0
    # The source enters through class 0 with key 0 (its increment is never read).
    fk[0], fs[0] = 0.0, src
    last[0] = 1
    hh[0] = 0
    nh, seq, expanded = 1, 1, 0
    left = np.array([n_targets], dtype=np.int64)
    multi = targets.size > 1  # targets marked: stop when the last closes
    while nh > 0:
        c = hh[0]
        u = fs[base[c] + first[c]] & q.NODE_MASK
        first[c] = (first[c] + 1) & (cap[c] - 1)
        if first[c] == last[c]:
            nh -= 1
            hh[0] = hh[nh]
        if nh > 0:
            q.heads_sift_down(hh, nh, fk, fk, fs, base, first)
        if cls[u] == CLOSED:
            continue
        wu = cls[u] >> 4
        cls[u] = CLOSED
        expanded += 1
        if u == dst or (multi and last_target(targets, u, left, 0)):
            return FOUND, expanded
        ku = u // sk
        full = False
        gu = g[u]
        row = ku * n_moves
        for m in range(n_moves):
            v = u + offsets[m]
            cv = cls[v]
            if cv & 0x0F != OPEN:
                continue
            if not corner_cutting and _corner_blocked(
                cls, u, v, moves[m, 0], moves[m, 1], moves[m, 2], sk, si, corner_cutting
            ):
                continue
            if box_blocked(cls, u, box, m):
                continue
            hand = 0
            if has_serving and serving[u] >= 0 and serving[v] >= 0 and serving[u] != serving[v]:
                hand = 1
            step = ((row + m) * 3 + wu + (cv >> 4)) * 2 + hand
            nd = gu + inc[step]
            if nd < g[v]:
                g[v] = nd
                parent[v] = m
                cc = fifo_of[step]
                at = last[cc]
                slot = base[cc] + at
                fk[slot], fs[slot] = nd, (seq << 32) | v
                last[cc] = (at + 1) & (cap[cc] - 1)
                seq += 1
                if first[cc] == at:
                    q.heads_push(hh, nh, fk, fk, fs, base, first, cc)
                    nh += 1
                if ((last[cc] - first[cc]) & (cap[cc] - 1)) > cap[cc] - 2 * n_moves - 2:
                    grow[cc] = True
                    full = True
        if full:
            fk, _, fs = q.fifo_grown(fk, fk[:0], fs, base, cap, first, last, grow)
    return EXHAUSTED, expanded
