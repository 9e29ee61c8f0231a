"""Open lists of the grid search.

Entries are ``(key, g, tag)``; ``tag = seq << 32 | node`` packs the push
number above the node, so that comparing tags compares push order. Every open
list here pops in the same total order, that of ``docs/planning.md``: the smaller key
first, then the larger g, then the earlier push.

- A binary heap, for any keys (A*, and the paper model whose keys are not
  monotone).
- Increment-class FIFOs, for the additive model (Dijkstra, and A* with the
  octile heuristic). There a child's key is its parent's key plus
  ``c(u, v) + h(v) - h(u)``, which takes one of a few values (`N_CLASSES`),
  is never negative (the heuristic is consistent), and popped keys never
  decrease. So the entries pushed with one increment arrive in key order: a
  FIFO per increment keeps them sorted, a push is an append, and a pop
  takes the first of the FIFOs' heads, themselves kept in a small heap
  (at most `N_CLASSES` entries; the 2-D A* keeps copies of the heads in it,
  see `._kernel._fifo_loop`) instead of sifting a heap of all entries. Keys are
  computed as ``g + h``, so two keys that are equal in exact arithmetic may
  differ in the last bit; the order then differs from the heap's by that much
  and no more.
"""

from __future__ import annotations

import numpy as np
from numba import njit

NODE_MASK = 0xFFFFFFFF
# Key-increment classes of the additive model: 6 step costs (straight or
# diagonal, 0, 1 or 2 cells in outage) times 9 changes of the octile
# heuristic (its max and min parts each change by -1, 0 or +1 cell).
N_CLASSES = 54


@njit(cache=True)
def grown(a, n):
    """A copy of `a` enlarged to `n` entries (the new tail uninitialised)."""
    b = np.empty(n, dtype=a.dtype)
    b[: a.size] = a
    return b


@njit(cache=True, inline="always")
def before(k1, g1, s1, k2, g2, s2):
    """True if entry 1 leaves the open list before entry 2."""
    if k1 != k2:
        return k1 < k2
    if g1 != g2:
        return g1 > g2
    return s1 < s2


@njit(cache=True, inline="always")
def _place_up(hk, hg, hs, pos, key, g, tag):
    """Put ``(key, g, tag)`` into the hole at `pos`, moving the hole up past later parents."""
    while pos > 0:
        parent = (pos - 1) >> 1
        if before(key, g, tag, hk[parent], hg[parent], hs[parent]):
            hk[pos], hg[pos], hs[pos] = hk[parent], hg[parent], hs[parent]
            pos = parent
        else:
            break
    hk[pos], hg[pos], hs[pos] = key, g, tag


@njit(cache=True, inline="always")
def heap_push(hk, hg, hs, size, key, g, tag):
    """Insert ``(key, g, tag)`` into a heap of `size` entries."""
    _place_up(hk, hg, hs, size, key, g, tag)


@njit(cache=True, inline="always")
def heap_pop(hk, hg, hs, size):
    """Remove the root of a heap of `size` entries: its tag, and the number of entries left."""
    tag = hs[0]
    size -= 1
    if size > 0:
        heap_pop_root(hk, hg, hs, size)
    return tag, size


@njit(cache=True, inline="always")
def heap_pop_root(hk, hg, hs, size):
    """Remove the root of a heap that holds `size` entries after the removal."""
    # Bottom-up deletion: walk the hole down along the smaller children to a
    # leaf (one comparison a level), then sift the last entry up from there.
    pos = 0
    while True:
        child = 2 * pos + 1
        if child + 1 < size:
            if before(hk[child + 1], hg[child + 1], hs[child + 1], hk[child], hg[child], hs[child]):
                child += 1
        elif child >= size:
            break
        hk[pos], hg[pos], hs[pos] = hk[child], hg[child], hs[child]
        pos = child
    _place_up(hk, hg, hs, pos, hk[size], hg[size], hs[size])


@njit(cache=True, inline="always")
def heap_replace_root(hk, hg, hs, size, key, g, tag):
    """Replace the root of a heap of `size` entries by ``(key, g, tag)``, sifting it down (top-down, stops early)."""
    pos = 0
    while True:
        child = 2 * pos + 1
        if child >= size:
            break
        if child + 1 < size and before(hk[child + 1], hg[child + 1], hs[child + 1], hk[child], hg[child], hs[child]):
            child += 1
        if before(hk[child], hg[child], hs[child], key, g, tag):
            hk[pos], hg[pos], hs[pos] = hk[child], hg[child], hs[child]
            pos = child
        else:
            break
    hk[pos], hg[pos], hs[pos] = key, g, tag


@njit(cache=True, inline="always")
def head_before(fk, fg, fs, base, first, c1, c2):
    a1 = base[c1] + first[c1]
    a2 = base[c2] + first[c2]
    return before(fk[a1], fg[a1], fs[a1], fk[a2], fg[a2], fs[a2])


@njit(cache=True, inline="always")
def heads_sift_down(hh, nh, fk, fg, fs, base, first):
    """Restore the heap of FIFO heads after the root's head grew."""
    pos = 0
    c = hh[0]
    while True:
        child = 2 * pos + 1
        if child >= nh:
            break
        if child + 1 < nh and head_before(fk, fg, fs, base, first, hh[child + 1], hh[child]):
            child += 1
        if head_before(fk, fg, fs, base, first, hh[child], c):
            hh[pos] = hh[child]
            pos = child
        else:
            break
    hh[pos] = c


@njit(cache=True, inline="always")
def heads_push(hh, nh, fk, fg, fs, base, first, c):
    """Add FIFO `c`, just become non-empty, to the heap of heads of `nh` FIFOs."""
    pos = nh
    while pos > 0:
        parent = (pos - 1) >> 1
        if head_before(fk, fg, fs, base, first, c, hh[parent]):
            hh[pos] = hh[parent]
            pos = parent
        else:
            break
    hh[pos] = c


@njit(cache=True)
def fifo_grown(fk, fg, fs, base, cap, first, last, grow):
    """A new pool in which each FIFO marked in `grow` has twice its capacity.

    FIFO c is the ring ``pool[base[c] : base[c] + cap[c]]`` (cap a power of
    two) from ``first[c]`` (included) to ``last[c]`` (excluded). Each FIFO is
    unwrapped to start at 0; `base`, `cap`, `first`, `last` are updated and
    `grow` cleared. An empty `fg` stands for FIFOs whose keys are their g
    (no heuristic) and stays empty.
    """
    n_fifo = base.size
    new_cap = cap.copy()
    for c in range(n_fifo):
        if grow[c]:
            new_cap[c] *= 2
    total = 0
    for c in range(n_fifo):
        total += new_cap[c]
    nk = np.empty(total, dtype=fk.dtype)
    has_g = fg.size > 0
    ng = np.empty(total if has_g else 0, dtype=fg.dtype)
    ns = np.empty(total, dtype=fs.dtype)
    at = 0
    for c in range(n_fifo):
        n = (last[c] - first[c]) & (cap[c] - 1)
        for e in range(n):
            old = base[c] + ((first[c] + e) & (cap[c] - 1))
            nk[at + e], ns[at + e] = fk[old], fs[old]
            if has_g:
                ng[at + e] = fg[old]
        base[c] = at
        first[c] = 0
        last[c] = n
        cap[c] = new_cap[c]
        grow[c] = False
        at += new_cap[c]
    return nk, ng, ns
