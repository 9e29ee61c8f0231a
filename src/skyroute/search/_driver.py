"""The label-search driver: a compiled label search (`._labels.run`) run in rounds within a budget.

:class:`_Search` holds one search's arrays in the bundles the kernel takes
(the problem, the label pool, the bucket lists, the kept labels, the heap);
:func:`_drive` runs one or two of them side by side, checks the
:class:`SearchBudget` between rounds and grows what is full;
:func:`label_search` is one search driven to its end. The searches:
``docs/tradeoffs.md``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .._checks import check_timeout
from .._memory import available_bytes
from ..config import BOUND_SLACK, LABEL_MEMORY_SHARE
from ..errors import SearchLimitError
from . import _labels
from ._grid import CLASS_MASK, OUTAGE, SQRT2, PaddedGrid


@dataclass(frozen=True)
class SearchBudget:
    """Limits of a label search, and a way to watch it.

    Attributes
    ----------
    max_memory_bytes : float
        Largest size of the search's arrays, bytes; reaching it stops the
        search with :class:`SearchLimitError` before the memory is taken.
        Default: `LABEL_MEMORY_SHARE` of the memory available at the start.
    deadline_s : float
        ``time.monotonic()`` after which the search stops with
        :class:`SearchLimitError`; ``inf`` for none. :meth:`with_timeout`
        makes one from a number of seconds.
    progress : callable, optional
        Called as ``progress(labels, elapsed_s)`` about every `PAUSE_POPS`
        labels.
    """

    max_memory_bytes: float | None = None
    deadline_s: float = math.inf
    progress: Callable[[int, float], None] | None = None

    @classmethod
    def with_timeout(cls, timeout_s: float | None, **kwargs) -> SearchBudget:
        """A budget whose deadline is `timeout_s` seconds from now (None: no deadline)."""
        deadline = math.inf if timeout_s is None else time.monotonic() + check_timeout(timeout_s)
        return cls(deadline_s=deadline, **kwargs)

    def memory_limit(self) -> float:
        if self.max_memory_bytes is not None:
            return float(self.max_memory_bytes)
        return LABEL_MEMORY_SHARE * available_bytes()


@dataclass(frozen=True, eq=False)
class LabelRun:
    """The raw result of :func:`label_search`: solutions as kept-label ids, and the kept labels."""

    sols: np.ndarray
    lnode: np.ndarray
    lparent: np.ndarray
    labels: int
    kept: int
    peak_open: int
    memory_bytes: int


# Labels popped between two looks at the budget (a few milliseconds). A label kept for its path
# costs 8 bytes (node and parent); one waiting in the open list 52 (its node, parent and four
# counts, 24, its open-list entry and bucket link, 24, its free-stack slot, 4), for as long as
# it waits, and 24 more in the heap while its bucket is popped.
PAUSE_POPS = 1 << 18
KEPT_LABEL_BYTES = 8
OPEN_LABEL_BYTES = 52
# Kept labels are numbered with int32, and the heap tag holds the creation count in 31 bits.
_MAX_LABELS = (1 << 31) - 64


class _Pool(NamedTuple):
    """The slots of the labels waiting in the open list, one bundle for `._labels.run`; they grow together."""

    pnode: np.ndarray  # int32: the label's node
    pparent: np.ndarray  # int32: its parent's kept id
    pc: np.ndarray  # int32, shape (cap, 4): its step counts
    pnext: np.ndarray  # int32: the next label in its bucket's list
    pkey: np.ndarray  # float64: its open-list key, f1
    pg: np.ndarray  # float64: -f2
    pseq: np.ndarray  # int32: its creation number
    free: np.ndarray  # int32: the stack of free slots


class _Heap(NamedTuple):
    """The heap of the bucket being popped (keys, tie-breaks, tags; see `._queue`)."""

    hk: np.ndarray
    hg: np.ndarray
    hs: np.ndarray


class _Kept(NamedTuple):
    """The expanded labels, kept for their paths: node and parent's kept id."""

    enode: np.ndarray
    eparent: np.ndarray


class _Search:
    """One compiled label search (`._labels.run`) and its arrays, run a chunk of pops at a time.

    `swap` makes it the outage-first half of a bidirectional Pareto search;
    `stop_key` (set between chunks) ends it when its keys pass the other half's.
    """

    def __init__(self, grid: PaddedGrid, p_src, p_dst, res, mode, bound, h2, corner_cutting, *, swap=False):
        cls, width = grid.cls, grid.width
        self.problem = (cls, width, p_src, p_dst, float(res), mode, float(bound), grid.limit(bool(corner_cutting)))
        self.res, self.swap, self.stop_key = float(res), bool(swap), math.inf
        cap = 4096
        i32 = np.int32
        self.pool = _Pool(
            pnode=np.empty(cap, dtype=i32),
            pparent=np.empty(cap, dtype=i32),
            pc=np.empty((cap, 4), dtype=i32),
            pnext=np.empty(cap, dtype=i32),
            pkey=np.empty(cap),
            pg=np.empty(cap),
            pseq=np.empty(cap, dtype=i32),
            free=np.empty(cap, dtype=i32),
        )
        self.lists = (np.full(_labels.N_BUCKETS, -1, dtype=i32), np.zeros(_labels.N_BUCKETS, dtype=np.int64))
        self.kept = _Kept(np.empty(cap, dtype=i32), np.empty(cap, dtype=i32))
        self.heap = _Heap(np.empty(cap), np.empty(cap), np.empty(cap, dtype=np.int64))
        self.sols = np.empty(64, dtype=np.int64)
        self.nodes = _node_records(cls.size)
        self.nodes[:, _labels.H2] = h2
        self.cls = cls
        start_run = 1 if mode == _labels.MODE_RUN_STATES and (cls[p_src] & CLASS_MASK) == OUTAGE else 0
        self.pool.pnode[0], self.pool.pparent[0] = p_src, -1
        self.pool.pc[0] = (0, 0, start_run, 0)
        di, dj = abs(p_src // width - p_dst // width), abs(p_src % width - p_dst % width)
        lo = min(di, dj)
        octile = res * ((max(di, dj) - lo) + lo * SQRT2)  # the start's octile h1, as the kernel counts it
        key, second = (float(h2[p_src]), octile) if swap else (octile, float(start_run) + float(h2[p_src]))
        self.heap.hk[0], self.heap.hg[0], self.heap.hs[0] = key, -second, 0
        # (labels created, heap size, solutions, labels kept, pool slots in use, free slots,
        #  labels in bucket lists, the bucket being popped, heap entries needed)
        self.state = np.array([1, 1, 0, 0, 1, 0, 0, int(key * _labels.BUCKET_STEPS / res), 0], dtype=np.int64)
        self.peak_open = 1
        self.done = mode != _labels.MODE_PARETO and start_run > bound + BOUND_SLACK
        self.status = _labels.EXHAUSTED if self.done else _labels.PAUSE

    @property
    def enode(self) -> np.ndarray:
        return self.kept.enode

    @property
    def eparent(self) -> np.ndarray:
        return self.kept.eparent

    def used(self) -> int:
        arrays = (*self.pool, *self.kept, *self.heap, self.sols, self.nodes)
        return sum(a.nbytes for a in arrays)

    def chunk(self, max_pops: int) -> None:
        """Run up to `max_pops` pops (no Python objects touched: callable from a second thread)."""
        if self.done:
            return
        # Plain tuples: the kernel unpacks them, and its compiled signature stays free of Python classes.
        self.status = _labels.run(
            self.problem, self.nodes, tuple(self.pool), self.lists, tuple(self.kept), tuple(self.heap),
            self.state, self.sols, max_pops, self.swap, self.stop_key,
        )  # fmt: skip
        self.peak_open = max(self.peak_open, int(self.state[1] + self.state[6]))
        self.done = self.status not in (_labels.PAUSE, _labels.GROW)

    def _full(self) -> tuple[bool, bool, bool]:
        """Whether the kept labels, the heap and the pool are full."""
        st = self.state
        return st[3] + 1 > self.enode.size, st[8] > self.heap.hk.size, st[5] < 8 and st[4] + 8 > self.pool.pnode.size

    def grow_bytes(self) -> int:
        """Bytes the arrays that are full need to grow, old and new both alive; 0 if none is full."""
        kept, heap, pool = self._full()
        extra = 2 * sum(a.nbytes for a in self.kept) if kept else 0
        if heap:
            extra += sum(a.nbytes for a in self.heap) * (1 + self._heap_size() // self.heap.hk.size)
        if pool:
            extra += 2 * sum(a.nbytes for a in self.pool)
        return extra

    def _heap_size(self) -> int:
        return max(2 * self.heap.hk.size, 1 << int(self.state[8] - 1).bit_length())

    def grow(self) -> None:
        st = self.state
        if max(2 * self.enode.size, st[0]) > _MAX_LABELS:
            raise SearchLimitError("the label search stopped at the largest number of labels it can count.")
        kept, heap, pool = self._full()
        if kept:
            self.kept = _Kept(*(_grown(a, 2 * self.enode.size) for a in self.kept))
        if heap:
            m = self._heap_size()
            self.heap = _Heap(*(_grown(a, m) for a in self.heap))
        if pool:
            n = 2 * self.pool.pnode.size
            self.pool = _Pool(*(_grown(a, n) for a in self.pool))
        if st[2] + 1 > self.sols.size:
            self.sols = _grown(self.sols, 2 * self.sols.size)
        st[8] = 0

    def last_solution(self) -> tuple[float, float] | None:
        """(length, outage) of the last solution found, or None."""
        if self.state[2] == 0:
            return None
        e = int(self.sols[self.state[2] - 1])
        return self.solution_costs(e)

    def solution_costs(self, e: int) -> tuple[float, float]:
        """(length, outage) of the kept label `e` at the destination, summed along its path."""
        nodes = _labels.label_path(self.enode, self.eparent, e)
        cls = (self.cls & CLASS_MASK).astype(np.int64)
        width = self.problem[1]
        step = np.abs(np.diff(nodes))
        diagonal = (step != 1) & (step != width)
        halves = cls[nodes[:-1]] + cls[nodes[1:]]
        # From step counts, as the kernel computes its costs, so that equal costs are equal floats.
        straight, diag = int((~diagonal).sum()), int(diagonal.sum())
        out_straight, out_diag = int(halves[~diagonal].sum()), int(halves[diagonal].sum())
        length = self.res * (straight + diag * SQRT2)
        outage = 0.5 * (self.res * (out_straight + out_diag * SQRT2))
        return float(length), float(outage)


def _drive(searches: list[_Search], budget: SearchBudget | None) -> None:
    """Run `searches` in rounds of `PAUSE_POPS` pops, side by side, within `budget`.

    Two searches run at once on two threads; between rounds the budget is
    checked, full arrays grow, and the halves of a bidirectional search
    exchange their stop keys. Each round's work depends only on the state at
    its start, so the result does not depend on the threads' timing.
    """
    budget = budget or SearchBudget()
    limit = budget.memory_limit()
    t0 = time.monotonic()

    def used() -> int:
        return sum(s.used() for s in searches) + searches[0].cls.nbytes

    def stop(reason: str) -> SearchLimitError:
        labels = sum(int(s.state[0]) for s in searches)
        kept = sum(int(s.state[3]) for s in searches)
        return SearchLimitError(
            f"the label search stopped {reason}, at {labels:,} labels ({kept:,} kept) and "
            f"{used() / 2**20:,.0f} MiB; raise the limit, or search a smaller or coarser map."
        )

    pool = ThreadPoolExecutor(max_workers=2) if len(searches) > 1 else None
    try:
        while not all(s.done for s in searches):
            if pool is None:
                searches[0].chunk(PAUSE_POPS)
            else:
                for future in [pool.submit(s.chunk, PAUSE_POPS) for s in searches]:
                    future.result()
            for s in searches:
                if s.status == _labels.GROW:
                    if used() + s.grow_bytes() > limit:
                        raise stop(f"before passing the memory limit of {limit / 2**20:,.0f} MiB")
                    s.grow()
            if len(searches) == 2:
                forward, backward = searches
                last_f, last_b = forward.last_solution(), backward.last_solution()
                # Each half stops where the other's solutions begin (docs/tradeoffs.md).
                forward.stop_key = math.inf if last_b is None else last_b[0]
                backward.stop_key = math.inf if last_f is None else last_f[1]
            elapsed = time.monotonic() - t0
            if budget.progress is not None:
                budget.progress(sum(int(s.state[0]) for s in searches), elapsed)
            if time.monotonic() > budget.deadline_s:
                raise stop(f"when its time ran out ({elapsed:.1f} s into the search)")
    finally:
        if pool is not None:
            pool.shutdown()


def label_search(
    grid: PaddedGrid,
    p_src: int,
    p_dst: int,
    res: float,
    mode: int,
    bound: float,
    h2,
    corner_cutting: bool,
    budget: SearchBudget | None = None,
):
    """Drive one compiled label search (`._labels.run`) within `budget`.

    Returns a :class:`LabelRun`: the solutions' ids among the kept
    (expanded) labels by increasing length, each kept label's node and parent
    (-1 for the start), and the search's counts.

    Raises
    ------
    SearchLimitError
        The search would pass the memory budget, or its deadline passed.
    """
    search = _Search(grid, p_src, p_dst, res, mode, bound, h2, corner_cutting)
    _drive([search], budget)
    st = search.state
    return LabelRun(
        search.sols[: st[2]].copy(), search.enode, search.eparent, int(st[0]), int(st[3]), search.peak_open,
        search.used() + grid.cls.nbytes,
    )  # fmt: skip


def _node_records(n: int) -> np.ndarray:
    """The kernel's per-node records (`._labels.G2MIN` ...), inf, each row on a cache line of its own."""
    cols = _labels.NODE_COLUMNS
    buf = np.empty(n * cols + 8)
    first = (-buf.ctypes.data % 64) // 8
    nodes = buf[first : first + n * cols].reshape(n, cols)
    nodes.fill(np.inf)
    return nodes


def _grown(a: np.ndarray, n: int) -> np.ndarray:
    """`a` in a new array of `n` rows (its first axis), the rows beyond its own left unset."""
    b = np.empty((n, *a.shape[1:]), dtype=a.dtype)
    b[: a.shape[0]] = a
    return b
