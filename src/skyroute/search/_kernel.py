"""The compiled grid search behind every planner.

Both algorithms (Dijkstra, A*) and both models (the paper's biased key, the
exact additive cost) share one expansion step, `_expand`: it charges each
move, forms each child's key and records improved children. Two loops drive
it, one per kind of open list (`._queue`): a heap for any key, and cost-class
FIFOs for Dijkstra in the additive model.

The grid arrives padded and flattened as :mod:`._grid` lays it out, and the
moves come from there; a node is closed by setting ``CLOSED`` on its class.

Open lists use lazy deletion: a node is pushed each time its g improves, and
stale entries are skipped when popped.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from . import _queue as q
from ._grid import (
    CLASS_MASK,
    CLOSED,
    FIRST_DIAGONAL,
    MOVES,
    OUTAGE,
    SQRT2,
    additive_step_cost,
    move_blocked,
    prefetch_around,
    step_m,
)

MODEL_ADDITIVE = 0
MODEL_PAPER = 1

HEURISTIC_NONE = 0
HEURISTIC_EUCLIDEAN = 1
HEURISTIC_OCTILE = 2

FOUND = 1
EXHAUSTED = 2
SEQ_OVERFLOW = 3
_GROW = 4

# Push numbers must stay below 2**31 for the packed tag to stay positive.
_SEQ_LIMIT = 1 << 31


@njit(cache=True, inline="always")
def _heuristic(kind, di, dj, res):
    """h of a node `di`, `dj` cells away from the destination, metres."""
    if kind == HEURISTIC_NONE:
        return 0.0
    di = abs(di)
    dj = abs(dj)
    if kind == HEURISTIC_EUCLIDEAN:
        return res * np.sqrt(float(di * di + dj * dj))
    lo = min(di, dj)
    hi = max(di, dj)
    return res * (hi + (SQRT2 - 1.0) * lo)


@njit(cache=True, inline="always")
def reached_better(g, parent, v, ng):
    """Whether `ng` improves node `v`: `v` is unreached (``parent[v] == 0``, its `g` unset) or ``ng < g[v]``.

    `g` is not initialised (a fill of the whole grid cost more than the search
    of a short A* path): its value counts only where `parent` says a move
    entered the node. Both are read and combined without a branch.
    """
    return parent[v] == 0 or ng < g[v]


@njit(cache=True, inline="always")
def _expand(u, problem, found, out):
    """Relax the first `n_moves` neighbours of the closed node `u` (8, or the 4 straight); returns how many improved.

    For each improved child: its node, key, g and key-increment class (see
    `._queue`: ``9 * (3 * diagonal + outage cells among u and v)`` plus the
    change of the octile heuristic's max and min parts) go to the ``out_*``
    arrays, and its g and entering move are stored. `problem` and `found`
    are the bundles of `grid_search`; `out` = (``out_v``, ``out_key``,
    ``out_g``, ``out_class``).
    """
    cls, width, dst, res, alpha, model, heuristic, limit, n_moves = problem
    g, parent = found
    out_v, out_key, out_g, out_class = out
    cu = cls[u] & CLASS_MASK
    gu = g[u]
    ui = uj = hi_u = lo_u = 0
    if heuristic != HEURISTIC_NONE:
        row = u // width
        ui = row - dst // width
        uj = u - row * width - dst % width
        hi_u = max(abs(ui), abs(uj))
        lo_u = min(abs(ui), abs(uj))
    n = 0
    for k in range(n_moves):
        di = MOVES[k, 0]
        dj = MOVES[k, 1]
        v = u + di * width + dj
        if move_blocked(cls, u, v, k, width, limit):
            continue
        cv = cls[v]
        diagonal = k >= FIRST_DIAGONAL
        step = step_m(k, res)
        n_out = cu + cv
        # The paper model's g is the distance flown (eqs. 11-12).
        ng = gu + (additive_step_cost(step, n_out, alpha) if model == MODEL_ADDITIVE else step)
        if reached_better(g, parent, v, ng):
            g[v] = ng
            parent[v] = k + 1
            key = ng + _heuristic(heuristic, ui + di, uj + dj, res)
            if model == MODEL_PAPER and cv == OUTAGE:
                key *= alpha  # eq. 10: w(v) = m(v) (g(v) + h(v))
            out_v[n] = v
            out_key[n] = key
            out_g[n] = ng
            d_hi = 0
            d_lo = 0
            if heuristic == HEURISTIC_OCTILE:
                vi = abs(ui + di)
                vj = abs(uj + dj)
                d_hi = max(vi, vj) - hi_u
                d_lo = min(vi, vj) - lo_u
            out_class[n] = 9 * (3 * diagonal + n_out) + 3 * (d_hi + 1) + (d_lo + 1)
            n += 1
    return n


@njit(cache=True, inline="always")
def _children():
    """The `_expand` output arrays (``out_v``, ``out_key``, ``out_g``, ``out_class``), room for 8 children."""
    return np.empty(8, dtype=np.int64), np.empty(8), np.empty(8), np.empty(8, dtype=np.int64)


@njit(cache=True, inline="always")
def last_target(targets, u, left, k):
    """Whether closing `u` closes the last of the marked `targets` still open (``left[k]`` counts them).

    `targets` has one entry (no targets: the search runs to its `dst`, or over
    every reachable node) or one mark per node. Callers test ``targets.size > 1``
    once, before their loop: a search to one node then pays nothing.
    """
    if targets[u]:
        left[k] -= 1
        return left[k] == 0
    return False


@njit(cache=True, error_model="numpy")
def _run_heap(problem, found, heap, state, targets):
    """Search with the heap until done or the heap is nearly full.

    `state` = (next push number, nodes expanded, heap size, targets still open), kept between calls;
    `heap` = (``hk``, ``hg``, ``hs``), `problem` and `found` the bundles of `grid_search`.
    """
    cls, dst = problem[0], problem[2]
    hk, hg, hs = heap
    out = _children()
    out_v, out_key, out_g, out_class = out
    seq, expanded, size = state[0], state[1], state[2]
    multi = targets.size > 1  # targets marked: stop when the last closes
    status = EXHAUSTED
    while size > 0:
        if size + 8 > hk.size:
            status = _GROW
            break
        if seq + 8 >= _SEQ_LIMIT:
            status = SEQ_OVERFLOW
            break
        # Popped in place rather than through q.heap_pop: its tuple costs the paper model's loop some 7 %.
        u = hs[0] & q.NODE_MASK
        size -= 1
        if size > 0:
            q.heap_pop_root(hk, hg, hs, size)
        if cls[u] >= CLOSED:
            continue  # stale: the node was closed through a better entry
        cls[u] |= CLOSED
        expanded += 1
        if u == dst or (multi and last_target(targets, u, state, 3)):
            status = FOUND
            break
        n = _expand(u, problem, found, out)
        for e in range(n):
            q.heap_push(hk, hg, hs, size, out_key[e], out_g[e], (seq << 32) | out_v[e])
            size += 1
            seq += 1
    state[0], state[1], state[2] = seq, expanded, size
    return status


@njit(cache=True, inline="always")
def _fifo_head(fk, fg, fs, base, first, heads, c):
    """Copy FIFO `c`'s first entry into `heads` = (keys, g, tags), one entry per FIFO."""
    a = base[c] + first[c]
    keys, gs, tags = heads
    keys[c], gs[c], tags[c] = fk[a], fg[a], fs[a]


@njit(cache=True, inline="always")
def _head_before(heads, c1, c2):
    """True if FIFO `c1`'s head leaves before FIFO `c2`'s (the order of `._queue.before`)."""
    keys, gs, tags = heads
    return q.before(keys[c1], gs[c1], tags[c1], keys[c2], gs[c2], tags[c2])


@njit(cache=True, inline="always")
def _row_of(u, width, inv_width):
    """``u // width`` for a node index `u` >= 0, by a multiplication (a 64-bit division costs tens of cycles)."""
    row = int(u * inv_width)
    # The product may round across a multiple of `width`: one step fixes it.
    if row * width > u:
        row -= 1
    elif (row + 1) * width <= u:
        row += 1
    return row


@njit(cache=True, inline="always")
def fifo_step_tables(res, alpha, heuristic):
    """Per move `k` and outage count `n_out` (index ``3 k + n_out``): the additive step cost and its FIFO class.

    The costs are `additive_step_cost`'s, computed once per search instead of
    once per move (the same floats). The class is that of `._queue`
    (``9 * (3 * diagonal + n_out)``) with the heuristic's part for no change
    (``3 * 1 + 1``); the octile heuristic's change is added per move.
    """
    cost = np.empty(3 * 8)
    klass = np.empty(3 * 8, dtype=np.int64)
    for k in range(8):
        diagonal = k >= FIRST_DIAGONAL
        for n_out in range(3):
            cost[3 * k + n_out] = additive_step_cost(step_m(k, res), n_out, alpha)
            klass[3 * k + n_out] = 9 * (3 * diagonal + n_out) + (0 if heuristic == HEURISTIC_OCTILE else 4)
    return cost, klass


@njit(cache=True, inline="always")
def zero_increment_classes(res, alpha):
    """Which of A*'s FIFO classes raise the key by nothing: ``c(u, v) = h(u) - h(v)``, exactly, for the octile h.

    A straight step toward the destination along its farther axis, or a
    diagonal one toward it, through served cells (and at alpha = 1 through
    any): the child's key is its parent's. Computed in floating point, the
    sum is zero to rounding; ``1e-9 res`` separates it from every other
    increment, the least of which is ``(sqrt(2) - 1) res`` or ``(alpha - 1) res / 2``
    (alpha = 1 + 1e-9 or less counts as 1).
    """
    zero = np.zeros(q.N_CLASSES, dtype=np.bool_)
    for diagonal in range(2):
        step = res * SQRT2 if diagonal else res
        for n_out in range(3):
            for d_hi in range(-1, 2):
                for d_lo in range(-1, 2):
                    inc = additive_step_cost(step, n_out, alpha) + res * (d_hi + (SQRT2 - 1.0) * d_lo)
                    zero[9 * (3 * diagonal + n_out) + 3 * (d_hi + 1) + (d_lo + 1)] = abs(inc) <= 1e-9 * res
    return zero


@njit(cache=True, inline="always")
def _fifo_loop(problem, found, fifo, state, targets, octile):
    """The additive model with increment-class FIFOs (see `._queue`).

    `state` = (next push number, nodes expanded, non-empty FIFOs, targets
    still open), kept between calls. Dijkstra keeps in `heads` a copy of each
    non-empty FIFO's first entry (keys, g, tags), indexed by FIFO, and in `hh`
    the non-empty FIFOs, unordered: choosing the next scans a few entries of
    one small array. A* keeps in `heads` a binary heap (`._queue`) of the
    non-empty FIFOs' first entries, each a copy ``(key, g, seq << 32 | FIFO)``:
    the push number orders ties as the entry's own tag does, and the FIFO in
    its low bits says where to pop, so the heap reads no FIFO. A FIFO entry
    whose g is no longer its node's (a later push improved the node) is
    dropped when the FIFO's first entry advances past it, before it reaches
    the heap. The expansion is `_expand`'s, written out
    here for this one model so that each child goes straight to its FIFO.
    Returns _GROW with `grow` marking the FIFOs to enlarge. `fifo` =
    (``fk``, ``fg``, ``fs``, ``base``, ``cap``, ``first``, ``last``,
    ``grow``, ``hh``, ``heads``); `problem` and `found` the bundles of
    `grid_search`.
    """
    cls, width, dst, res, alpha, model, heuristic, limit, n_moves = problem
    g, parent = found
    fk, fg, fs, base, cap, first, last, grow, hh, heads, stack = fifo
    head_k, head_g, head_tags = heads
    step_cost, step_class = fifo_step_tables(res, alpha, heuristic)
    zero = zero_increment_classes(res, alpha)
    d_row = dst // width
    d_col = dst - d_row * width
    inv_width = 1.0 / width
    seq, expanded, nh, ns = state[0], state[1], state[2], state[4]
    multi = targets.size > 1  # targets marked: stop when the last closes
    status = EXHAUSTED
    while nh > 0 or (octile and ns > 0):
        if seq + 8 >= _SEQ_LIMIT:
            status = SEQ_OVERFLOW
            break
        if octile and ns + 8 > stack.size:
            status = _GROW
            break
        if octile and ns > 0:
            # A*'s children of zero increment wait on a stack, their keys equal to the least (see `grid_search`).
            ns -= 1
            u = stack[ns]
        elif octile:
            # The heap of heads holds copies (key, g, seq << 32 | FIFO): its root names the FIFO to pop.
            c = head_tags[0] & q.NODE_MASK
            at = base[c]
            mask = cap[c] - 1
            f = first[c]
            u = fs[at + f] & q.NODE_MASK
            f = (f + 1) & mask
            # Entries whose g is no longer their node's are stale: dropped here, before any heap work.
            while f != last[c] and fg[at + f] != g[fs[at + f] & q.NODE_MASK]:
                f = (f + 1) & mask
            first[c] = f
            if f != last[c]:
                # The FIFO's next entry is often the next node closed: fetch its rows while `u` is expanded
                # (placed before the heap work, the call leaves that work's reference counts prunable).
                prefetch_around(cls, g, parent, fs[at + f] & q.NODE_MASK, width)
            if f == last[c]:
                nh -= 1
                if nh > 0:
                    q.heap_pop_root(head_k, head_g, head_tags, nh)
            else:
                # The FIFO's next entry replaces its head at the root and sinks to its place.
                a = at + f
                q.heap_replace_root(head_k, head_g, head_tags, nh, fk[a], fg[a], ((fs[a] >> 32) << 32) | c)
        else:
            # Dijkstra uses at most 6 FIFOs: `hh` is kept unordered and scanned.
            h = 0
            for e in range(1, nh):
                if _head_before(heads, hh[e], hh[h]):
                    h = e
            c = hh[h]
            u = fs[base[c] + first[c]] & q.NODE_MASK
            first[c] = (first[c] + 1) & (cap[c] - 1)
            if first[c] == last[c]:
                nh -= 1
                hh[h] = hh[nh]
            else:
                _fifo_head(fk, fg, fs, base, first, heads, c)
        cu = cls[u]
        if cu >= CLOSED:
            continue
        cls[u] = cu | CLOSED
        expanded += 1
        if u == dst or (multi and last_target(targets, u, state, 3)):
            status = FOUND
            break
        gu = g[u]
        ui = uj = hi_u = lo_u = 0
        if octile:
            row = _row_of(u, width, inv_width)
            ui = row - d_row
            uj = u - row * width - d_col
            hi_u = max(abs(ui), abs(uj))
            lo_u = min(abs(ui), abs(uj))
        full = False
        for k in range(8):
            if k == n_moves:
                break
            di = MOVES[k, 0]
            dj = MOVES[k, 1]
            v = u + di * width + dj
            if move_blocked(cls, u, v, k, width, limit):
                continue
            t = 3 * k + cu + cls[v]
            ng = gu + step_cost[t]
            if reached_better(g, parent, v, ng):
                g[v] = ng
                parent[v] = k + 1
                key = ng
                c = step_class[t]
                if octile:
                    vi = abs(ui + di)
                    vj = abs(uj + dj)
                    hi_v = max(vi, vj)
                    lo_v = min(vi, vj)
                    key = ng + res * (hi_v + (SQRT2 - 1.0) * lo_v)
                    c += 3 * (hi_v - hi_u + 1) + (lo_v - lo_u + 1)
                    if zero[c]:
                        stack[ns] = v
                        ns += 1
                        seq += 1
                        continue
                at = last[c]
                slot = base[c] + at
                tag = (seq << 32) | v
                fk[slot], fg[slot], fs[slot] = key, ng, tag
                last[c] = (at + 1) & (cap[c] - 1)
                seq += 1
                if first[c] == at:
                    if octile:
                        q.heap_push(head_k, head_g, head_tags, nh, key, ng, ((tag >> 32) << 32) | c)
                    else:
                        head_k[c], head_g[c], head_tags[c] = key, ng, tag
                        hh[nh] = c
                    nh += 1
                # The next expansion adds at most 8 entries to a FIFO: grow first.
                if ((last[c] - first[c]) & (cap[c] - 1)) > cap[c] - 9:
                    grow[c] = True
                    full = True
        if full:
            status = _GROW
            break
    state[0], state[1], state[2], state[4] = seq, expanded, nh, ns
    return status


@njit(cache=True, error_model="numpy")
def _run_fifo_dijkstra(problem, found, fifo, state, targets):
    """`_fifo_loop` for Dijkstra: compiled apart, so that no test of the heuristic stays in its loop."""
    return _fifo_loop(problem, found, fifo, state, targets, False)


@njit(cache=True, error_model="numpy")
def _run_fifo_astar(problem, found, fifo, state, targets):
    """`_fifo_loop` for A* with the octile heuristic."""
    return _fifo_loop(problem, found, fifo, state, targets, True)


# nogil: a progress display's thread keeps its clock running while a long search runs.
@njit(cache=True, nogil=True)
def grid_search(problem, src, found, targets, n_targets):
    """Search the padded flat grid from `src` to `dst`, or to every node marked in `targets`.

    The arguments that every loop of the search reads travel as two bundles
    (tuples): `problem` = (`cls`, `width`, `dst`, `res`, `alpha`, `model`,
    `heuristic`, `limit`, `n_moves`), what is searched and how, and
    `found` = (`g`, `parent`), what the search writes.

    Additive A* pushes a child of zero key increment (`zero_increment_classes`)
    on a stack that pops before any FIFO: its key is its parent's, the least
    open, and the last pushed, nearest the destination, goes first
    (``docs/planning.md``, tie-breaking).

    Parameters
    ----------
    cls : uint8[:]
        Cell classes of the padded grid (modified: closed cells get CLOSED).
    width : int
        Row length of the padded grid (``M + 2``).
    src, dst : int
        Flat indices of source and destination in the padded grid (`src`
        beside the bundles, `dst` in `problem`).
    res : float
        Cell side, metres.
    alpha : float
        The biasing factor of outage cells (finite; alpha = inf arrives as walls).
    model : int
        MODEL_ADDITIVE or MODEL_PAPER.
    heuristic : int
        HEURISTIC_NONE (Dijkstra), HEURISTIC_EUCLIDEAN or HEURISTIC_OCTILE.
    limit : int
        The corner rule, as :meth:`._grid.PaddedGrid.limit` chooses it: a
        diagonal move is refused when an orthogonal neighbour's class is
        `limit` or more (blocked cells always, walls without corner cutting).
    g : float64[:]
        Uninitialised; on return the g value of the source and of each node
        that `parent` marks reached (metres flown for the paper model, the
        additive cost otherwise), any value elsewhere.
    parent : uint8[:]
        Zeros from the caller; on return, for each node reached from another
        ``k + 1``, k the move that entered it (0: unreached, and the source).
    targets : uint8[:]
        One entry: search to `dst`, or with ``dst = -1`` until every reachable
        node is closed (a distance field). One mark per node: with ``dst = -1``
        and heuristic NONE, the search stops once the `n_targets` marked nodes
        are all closed (one search for many destinations).
    n_moves : int
        8 (the king's moves) or 4 (the straight ones, `MOVES`' first four).

    Returns
    -------
    status : int
        FOUND (`dst` or every target closed), EXHAUSTED (nothing left to
        close) or SEQ_OVERFLOW (2**31 pushes).
    expanded : int
        Nodes closed.
    queue_bytes : int
        Peak size of the open list's arrays, bytes.
    """
    cls, width, dst, res, alpha, model, heuristic, limit, n_moves = problem
    g = found[0]
    g[src] = 0.0
    if model == MODEL_ADDITIVE and heuristic != HEURISTIC_EUCLIDEAN:
        # A FIFO's first size grows with the grid's side (a front is some rows long), up to 1024:
        # fewer doublings of the pool, each of which copies every FIFO.
        cap0 = 64
        while cap0 < 1024 and 2 * cap0 <= width:
            cap0 *= 2
        cap = np.full(q.N_CLASSES, cap0, dtype=np.int64)
        base = np.arange(q.N_CLASSES, dtype=np.int64) * cap0
        fk = np.empty(q.N_CLASSES * cap0, dtype=np.float64)
        fg = np.empty(q.N_CLASSES * cap0, dtype=np.float64)
        fs = np.empty(q.N_CLASSES * cap0, dtype=np.int64)
        first = np.zeros(q.N_CLASSES, dtype=np.int64)
        last = np.zeros(q.N_CLASSES, dtype=np.int64)
        grow = np.zeros(q.N_CLASSES, dtype=np.bool_)
        hh = np.zeros(q.N_CLASSES, dtype=np.int64)
        heads = (np.zeros(q.N_CLASSES), np.zeros(q.N_CLASSES), np.zeros(q.N_CLASSES, dtype=np.int64))
        c0 = 4  # the source alone: any class will do
        key = _heuristic(heuristic, src // width - dst // width, src % width - dst % width, res)
        at = base[c0]
        fk[at], fg[at], fs[at], last[c0] = key, 0.0, src, 1
        hh[0] = c0
        if heuristic == HEURISTIC_OCTILE:
            heads[0][0], heads[1][0], heads[2][0] = key, 0.0, c0  # the root of A*'s heap, tagged with its FIFO
        else:
            heads[0][c0], heads[1][c0], heads[2][c0] = key, 0.0, src
        stack = np.empty(64 if heuristic == HEURISTIC_OCTILE else 8, dtype=np.int64)
        # (next push number, nodes expanded, non-empty FIFOs, targets still open, nodes on the stack)
        state = np.array([1, 0, 1, n_targets, 0], dtype=np.int64)
        peak = 0
        while True:
            fifo = (fk, fg, fs, base, cap, first, last, grow, hh, heads, stack)
            if heuristic == HEURISTIC_OCTILE:
                status = _run_fifo_astar(problem, found, fifo, state, targets)
            else:
                status = _run_fifo_dijkstra(problem, found, fifo, state, targets)
            if status != _GROW:
                return status, state[1], max(peak, fk.nbytes + fg.nbytes + fs.nbytes + stack.nbytes)
            old_bytes = fk.nbytes + fg.nbytes + fs.nbytes + stack.nbytes
            if state[4] + 8 > stack.size:
                stack = q.grown(stack, 2 * stack.size)
            if grow.any():
                fk, fg, fs = q.fifo_grown(fk, fg, fs, base, cap, first, last, grow)
            peak = max(peak, old_bytes + fk.nbytes + fg.nbytes + fs.nbytes + stack.nbytes)
    hk = np.empty(4096, dtype=np.float64)
    hg = np.empty(4096, dtype=np.float64)
    hs = np.empty(4096, dtype=np.int64)
    key = _heuristic(heuristic, src // width - dst // width, src % width - dst % width, res)
    if model == MODEL_PAPER and cls[src] == OUTAGE:
        key *= alpha
    hk[0], hg[0], hs[0] = key, 0.0, src
    state = np.array([1, 0, 1, n_targets], dtype=np.int64)
    peak = 0
    while True:
        status = _run_heap(problem, found, (hk, hg, hs), state, targets)
        if status != _GROW:
            return status, state[1], max(peak, hk.nbytes + hg.nbytes + hs.nbytes)
        # While growing, the old and the new arrays are both alive.
        peak = max(peak, 3 * (hk.nbytes + hg.nbytes + hs.nbytes))
        n = 2 * hk.size
        hk, hg, hs = q.grown(hk, n), q.grown(hg, n), q.grown(hs, n)


@njit(cache=True)
def trace_back(parent, offsets, src, dst):
    """Flat indices of the path from `src` to `dst`, following the `parent` moves (`offsets[move]` apart).

    One routine for every grid: the 2-D kernels pass their moves' offsets in
    the padded grid, the volume search its 26.
    """
    n = 1
    p = dst
    while p != src:
        p -= offsets[parent[p]]
        n += 1
    path = np.empty(n, dtype=np.int64)
    p = dst
    for idx in range(n - 1, -1, -1):
        path[idx] = p
        if idx > 0:
            p -= offsets[parent[p]]
    return path
