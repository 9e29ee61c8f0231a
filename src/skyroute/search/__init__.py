"""Grid planners: the paper's modified Dijkstra and A*, the exact additive model, and the label searches.

:class:`GridRun` lays a map out for the compiled kernel in :mod:`._kernel`
(through :class:`._grid.PaddedGrid`), runs it to one destination, to many or
over every cell, and reads :class:`SearchResult` paths off it; :func:`pareto_paths` and
:func:`run_bounded_path` do the same for the label searches of
:mod:`._labels` and return :class:`LabelPaths`. The user-facing
:func:`skyroute.plan` and :func:`skyroute.pareto` add the path metrics on
top. The models: ``docs/planning.md`` and ``docs/tradeoffs.md``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from .._checks import ALGORITHMS, MODELS, check_timeout, parse_alpha
from .._checks import check_choice as _check_choice
from .._memory import available_bytes, check_allocation
from ..config import BOUND_SLACK, LABEL_MEMORY_SHARE
from ..errors import InvalidInputError, NoPathError, SearchLimitError
from ..qmap import QualityMap
from . import _kernel, _labels
from ._grid import CLASS_MASK, MOVES, OUTAGE, SQRT2, PaddedGrid

__all__ = [
    "ALGORITHMS",
    "MODELS",
    "RUN_UNITS",
    "SearchBudget",
    "check_timeout",
    "label_search",
    "LabelPaths",
    "LabelRun",
    "SearchResult",
    "GridRun",
    "outage_endpoint",
    "pareto_paths",
    "parse_alpha",
    "least_run_bound",
    "run_bounded_path",
]

# Per cell of the padded grid: class (1 byte), g (8), entering move (1).
SEARCH_BYTES_PER_CELL = 10


@dataclass(frozen=True)
class SearchResult:
    """What one search found, before any metric is computed.

    Attributes
    ----------
    cells : ndarray of int64, shape (K + 1, 2)
        The path's cells ``(i, j)`` from source to destination.
    cost : float
        The model's objective at the destination: ``L + (alpha - 1) L_out``
        in metres for the additive model; the paper model's key
        ``m(d) g(d)`` (eq. 10 with ``h(d) = 0``) for the paper model.
    expanded : int
        Nodes closed.
    heap_bytes : int
        Peak size of the open list, bytes.
    work_bytes : int
        Per-cell working arrays of the search, bytes.
    """

    cells: np.ndarray
    cost: float
    expanded: int
    heap_bytes: int
    work_bytes: int


# One entry: a search with no marked targets (see `_kernel.last_target`).
_NO_TARGETS = np.zeros(1, dtype=np.uint8)

#: The move sets of a grid: the 8 king's moves, or the 4 straight ones.
NEIGHBOURS = (8, 4)


def check_neighbours(neighbours) -> int:
    """`neighbours` as 4 or 8, or raise."""
    if neighbours not in NEIGHBOURS or isinstance(neighbours, bool):
        raise InvalidInputError(f"neighbours must be 8 or 4, got {neighbours!r}.")
    return int(neighbours)


def outage_endpoint(name: str, cell) -> NoPathError:
    """The sentence for an endpoint in outage when alpha = inf makes outage impassable."""
    return NoPathError(
        f"the {name} {tuple(int(v) for v in cell)} is in outage, and alpha = inf forbids entering outage cells."
    )


@dataclass(eq=False)
class GridRun:
    """One search of the grid kernel from a source: its arrays, to read one or many paths from.

    :meth:`search` runs to one destination, to every marked target, or (no
    destination) over every reachable cell; :meth:`result` reads a path off.
    """

    qm: QualityMap
    grid: PaddedGrid
    p_src: int
    alpha: float
    model: str
    corner_cutting: bool
    g: np.ndarray
    parent: np.ndarray
    neighbours: int = 8
    expanded: int = 0
    queue_bytes: int = 0

    @classmethod
    def start(
        cls, qm: QualityMap, src: tuple[int, int], alpha: float, model: str, corner_cutting: bool, neighbours: int = 8
    ) -> GridRun:
        n, m = qm.shape
        check_allocation((n + 2, m + 2), SEARCH_BYTES_PER_CELL + 4, "a search over a map")
        grid = PaddedGrid.of(qm, outage_impassable=math.isinf(alpha))
        g = np.full(grid.cls.size, np.inf)
        parent = np.zeros(grid.cls.size, dtype=np.int8)  # read only along the found paths
        return cls(
            qm, grid, grid.node(src), alpha, model, bool(corner_cutting), g, parent, check_neighbours(neighbours)
        )

    def search(self, algorithm: str, p_dst: int = -1, targets: np.ndarray | None = None) -> int:
        """Run the kernel to `p_dst`, or with ``p_dst = -1`` to every node marked in `targets` (or all)."""
        if algorithm == "dijkstra":
            heuristic = _kernel.HEURISTIC_NONE
        elif self.model == "paper":
            heuristic = _kernel.HEURISTIC_EUCLIDEAN  # the paper's eq. 13
        else:
            # Octile distance: admissible and consistent for 8-connected moves with
            # costs >= length, and tighter than the Euclidean one.
            heuristic = _kernel.HEURISTIC_OCTILE
        marks = _NO_TARGETS if targets is None else targets
        status, expanded, queue_bytes = _kernel.grid_search(
            self.grid.cls,
            self.grid.width,
            self.p_src,
            p_dst,
            float(self.qm.resolution_m),
            1.0 if math.isinf(self.alpha) else self.alpha,
            _kernel.MODEL_PAPER if self.model == "paper" else _kernel.MODEL_ADDITIVE,
            heuristic,
            self.corner_cutting,
            self.g,
            self.parent,
            marks,
            0 if targets is None else int(np.count_nonzero(targets)),
            self.neighbours,
        )
        if status == _kernel.SEQ_OVERFLOW:
            n, m = self.qm.shape
            raise InvalidInputError(
                f"the search on the {n} x {m} map needed more than 2**31 open-list insertions; use a coarser map."
            )
        self.expanded, self.queue_bytes = int(expanded), int(queue_bytes)
        return int(status)

    def result(self, dst) -> SearchResult:
        """The path to `dst` the search found; NoPathError if it reached none."""
        p_dst = self.grid.node(dst)
        if not math.isfinite(self.g[p_dst]):
            src = self.grid.cells(np.array([self.p_src]))[0]
            raise NoPathError(
                f"no path from {tuple(int(v) for v in src)} to {dst}: every path crosses outage"
                + ("" if self.corner_cutting else " or cuts a corner of it")
                + "; alpha = inf forbids it."
            )
        cells = self.grid.cells(_kernel.trace_back(self.parent, self.offsets(), self.p_src, p_dst))
        cost = float(self.g[p_dst])
        if self.model == "paper" and self.qm.outage[dst]:
            cost *= self.alpha
        return SearchResult(
            cells=cells,
            cost=cost,
            expanded=self.expanded,
            heap_bytes=self.queue_bytes,
            work_bytes=self.grid.cls.nbytes + self.g.nbytes + self.parent.nbytes,
        )

    def offsets(self) -> np.ndarray:
        return MOVES[:, 0] * self.grid.width + MOVES[:, 1]

    def node(self, cell) -> int:
        return self.grid.node(cell)

    @property
    def n_nodes(self) -> int:
        return int(self.grid.cls.size)


# Per cell of the padded grid in a label search: class (1), least outage distance to the
# destination (8), and the kernel's record (64: best second cost so far, h2, three pending labels).
LABEL_BYTES_PER_CELL = 73

#: Units of an outage-run bound: metres flown in outage (half-step rule) or states.
RUN_UNITS = ("m", "states")


@dataclass(frozen=True, eq=False)
class LabelPaths:
    """What a label search found.

    Attributes
    ----------
    paths : list of ndarray of int64, shape (K + 1, 2)
        The cells of each path found, source first, by increasing length.
    labels : int
        Labels (partial paths) the search created.
    kept : int
        Labels expanded, and so kept for their paths (8 bytes each).
    peak_open : int
        Most labels waiting in the open list at once (`OPEN_LABEL_BYTES` each), as seen
        at the search's pauses.
    memory_bytes : int
        Size of the search's arrays when it ended, bytes.
    """

    paths: list[np.ndarray]
    labels: int
    kept: int = 0
    peak_open: int = 0
    memory_bytes: int = 0


def _label_problem(qm: QualityMap, source, destination) -> tuple[PaddedGrid, int, int]:
    src = qm.check_cell(source, "source")
    dst = qm.check_cell(destination, "destination")
    n, m = qm.shape
    check_allocation((n + 2, m + 2), LABEL_BYTES_PER_CELL, "a label search over a map")
    grid = PaddedGrid.of(qm)
    return grid, grid.node(src), grid.node(dst)


def _label_paths(grid: PaddedGrid, found: LabelRun) -> LabelPaths:
    paths = [grid.cells(_labels.label_path(found.lnode, found.lparent, x)) for x in found.sols]
    return LabelPaths(
        paths=paths,
        labels=found.labels,
        kept=found.kept,
        peak_open=found.peak_open,
        memory_bytes=found.memory_bytes,
    )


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


# Labels popped between two looks at the budget (a few milliseconds). A label kept for its path
# costs 8 bytes (node and parent); one waiting in the open list 52 (its node, parent and four
# counts, 24, its open-list entry and bucket link, 24, its free-stack slot, 4), for as long as
# it waits, and 24 more in the heap while its bucket is popped.
PAUSE_POPS = 1 << 18
KEPT_LABEL_BYTES = 8
OPEN_LABEL_BYTES = 52
# Kept labels are numbered with int32, and the heap tag holds the creation count in 31 bits.
_MAX_LABELS = (1 << 31) - 64


class _Search:
    """One compiled label search (`._labels.run`) and its arrays, run a chunk of pops at a time.

    `swap` makes it the outage-first half of a bidirectional Pareto search;
    `stop_key` (set between chunks) ends it when its keys pass the other half's.
    """

    def __init__(self, grid: PaddedGrid, p_src, p_dst, res, mode, bound, h2, corner_cutting, *, swap=False):
        cls, width = grid.cls, grid.width
        self.args = (cls, width, p_src, p_dst, float(res), mode, float(bound), bool(corner_cutting))
        self.res, self.swap, self.stop_key = float(res), bool(swap), math.inf
        cap = 4096
        self.pnode = np.empty(cap, dtype=np.int32)
        self.pparent = np.empty(cap, dtype=np.int32)
        self.pc = np.empty((cap, 4), dtype=np.int32)
        self.pnext, self.pseq = np.empty(cap, dtype=np.int32), np.empty(cap, dtype=np.int32)
        self.pkey, self.pg = np.empty(cap), np.empty(cap)
        self.free = np.empty(cap, dtype=np.int32)
        self.head = np.full(_labels.N_BUCKETS, -1, dtype=np.int32)
        self.count = np.zeros(_labels.N_BUCKETS, dtype=np.int64)
        self.enode = np.empty(cap, dtype=np.int32)
        self.eparent = np.empty(cap, dtype=np.int32)
        self.hk, self.hg, self.hs = np.empty(cap), np.empty(cap), np.empty(cap, dtype=np.int64)
        self.sols = np.empty(64, dtype=np.int64)
        self.nodes = _node_records(cls.size)
        self.nodes[:, _labels.H2] = h2
        self.cls = cls
        start_run = 1 if mode == _labels.MODE_RUN_STATES and (cls[p_src] & CLASS_MASK) == OUTAGE else 0
        self.pnode[0], self.pparent[0] = p_src, -1
        self.pc[0] = (0, 0, start_run, 0)
        di, dj = abs(p_src // width - p_dst // width), abs(p_src % width - p_dst % width)
        lo = min(di, dj)
        octile = res * ((max(di, dj) - lo) + lo * SQRT2)  # the start's octile h1, as the kernel counts it
        key, second = (float(h2[p_src]), octile) if swap else (octile, float(start_run) + float(h2[p_src]))
        self.hk[0], self.hg[0], self.hs[0] = key, -second, 0
        # (labels created, heap size, solutions, labels kept, pool slots in use, free slots,
        #  labels in bucket lists, the bucket being popped, heap entries needed)
        self.state = np.array([1, 1, 0, 0, 1, 0, 0, int(key * _labels.BUCKET_STEPS / res), 0], dtype=np.int64)
        self.peak_open = 1
        self.done = mode != _labels.MODE_PARETO and start_run > bound + BOUND_SLACK
        self.status = _labels.EXHAUSTED if self.done else _labels.PAUSE

    def used(self) -> int:
        arrays = (self.pnode, self.pparent, self.pc, self.pnext, self.pkey, self.pg, self.pseq, self.free,
                  self.enode, self.eparent, self.hk, self.hg, self.hs, self.sols, self.nodes)  # fmt: skip
        return sum(a.nbytes for a in arrays)

    def chunk(self, max_pops: int) -> None:
        """Run up to `max_pops` pops (no Python objects touched: callable from a second thread)."""
        if self.done:
            return
        self.status = _labels.run(
            *self.args, self.nodes, self.pnode, self.pparent, self.pc, self.pnext, self.pkey, self.pg, self.pseq,
            self.free, self.head, self.count, self.enode, self.eparent, self.hk, self.hg, self.hs,
            self.state, self.sols, max_pops, self.swap, self.stop_key,
        )  # fmt: skip
        self.peak_open = max(self.peak_open, int(self.state[1] + self.state[6]))
        self.done = self.status not in (_labels.PAUSE, _labels.GROW)

    def grow_bytes(self) -> int:
        """Bytes the arrays that are full need to grow, old and new both alive; 0 if none is full."""
        st = self.state
        extra = 2 * (self.enode.nbytes + self.eparent.nbytes) if st[3] + 1 > self.enode.size else 0
        if st[8] > self.hk.size:
            extra += (self.hk.nbytes + self.hg.nbytes + self.hs.nbytes) * (1 + self._heap_size() // self.hk.size)
        if st[5] < 8 and st[4] + 8 > self.pnode.size:
            pool = (self.pnode, self.pparent, self.pc, self.pnext, self.pkey, self.pg, self.pseq, self.free)
            extra += 2 * sum(a.nbytes for a in pool)
        return extra

    def _heap_size(self) -> int:
        return max(2 * self.hk.size, 1 << int(self.state[8] - 1).bit_length())

    def grow(self) -> None:
        st = self.state
        if max(2 * self.enode.size, st[0]) > _MAX_LABELS:
            raise SearchLimitError("the label search stopped at the largest number of labels it can count.")
        if st[3] + 1 > self.enode.size:
            self.enode, self.eparent = (
                _grown(self.enode, 2 * self.enode.size),
                _grown(self.eparent, 2 * self.enode.size),
            )
        if st[8] > self.hk.size:
            m = self._heap_size()
            self.hk, self.hg, self.hs = _grown(self.hk, m), _grown(self.hg, m), _grown(self.hs, m)
        if st[5] < 8 and st[4] + 8 > self.pnode.size:
            n = 2 * self.pnode.size
            self.pnode, self.pparent, self.free = _grown(self.pnode, n), _grown(self.pparent, n), _grown(self.free, n)
            self.pnext, self.pkey = _grown(self.pnext, n), _grown(self.pkey, n)
            self.pg, self.pseq = _grown(self.pg, n), _grown(self.pseq, n)
            self.pc = np.concatenate([self.pc, np.empty_like(self.pc)])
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
        width = self.args[1]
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
    b = np.empty(n, dtype=a.dtype)
    b[: a.size] = a
    return b


def pareto_paths(
    qm: QualityMap,
    source,
    destination,
    *,
    corner_cutting: bool = True,
    budget: SearchBudget | None = None,
    bidirectional: bool = True,
) -> LabelPaths:
    """One path per point of the Pareto front of (length, outage distance), by bidirectional BOA*.

    A forward search finds the front from its shortest end and a backward
    one, outage first, from its least-outage end, side by side; each stops
    where the other's solutions begin. ``bidirectional=False`` runs the
    forward search alone (the same front). See :func:`skyroute.pareto`, which
    adds the metrics; the search is described in ``docs/tradeoffs.md``.
    """
    grid, p_src, p_dst = _label_problem(qm, source, destination)
    res = float(qm.resolution_m)
    cc = bool(corner_cutting)
    to_dst = _labels.outage_distance_to(grid.cls, grid.width, p_dst, res, cc)
    to_src = _labels.outage_distance_to(grid.cls, grid.width, p_src, res, cc) if bidirectional else None
    forward = _Search(grid, p_src, p_dst, res, _labels.MODE_PARETO, 0.0, to_dst, cc)
    searches = [forward]
    if bidirectional:
        searches.append(_Search(grid, p_dst, p_src, res, _labels.MODE_PARETO, 0.0, to_src, cc, swap=True))
    _drive(searches, budget)
    found: list[tuple[float, float, np.ndarray]] = []
    for search in searches:
        for e in search.sols[: search.state[2]]:
            length, outage = search.solution_costs(int(e))
            path = _labels.label_path(search.enode, search.eparent, int(e))
            found.append((length, outage, path if search is forward else path[::-1]))
    # Both halves may find the point where they meet: keep one of each cost pair, the forward's
    # (listed first, and the sort is stable), and drop what another point dominates.
    found.sort(key=lambda f: (f[0], f[1]))
    front: list[tuple[float, float, np.ndarray]] = []
    for length, outage, path in found:
        if front and outage >= front[-1][1] - BOUND_SLACK:
            continue
        front.append((length, outage, path))
    return LabelPaths(
        paths=[grid.cells(path) for _, _, path in front],
        labels=sum(int(s.state[0]) for s in searches),
        kept=sum(int(s.state[3]) for s in searches),
        peak_open=sum(s.peak_open for s in searches),
        memory_bytes=sum(s.used() for s in searches) + grid.cls.nbytes,
    )


def run_bounded_path(
    qm: QualityMap,
    source,
    destination,
    *,
    bound: float,
    unit: str,
    corner_cutting: bool = True,
    budget: SearchBudget | None = None,
) -> LabelPaths:
    """The shortest path whose every outage run is at most `bound`; no path if none is.

    Parameters
    ----------
    bound : float
        Longest outage run allowed, in `unit`.
    unit : {"m", "states"}
        Metres flown in outage (half-step rule) or consecutive outage states.

    Returns
    -------
    LabelPaths
        With one path, or none when no path meets the bound.
    """
    _check_choice(unit, RUN_UNITS, "run unit")
    grid, p_src, p_dst = _label_problem(qm, source, destination)
    mode = _labels.MODE_RUN_M if unit == "m" else _labels.MODE_RUN_STATES
    found = label_search(
        grid, p_src, p_dst, float(qm.resolution_m), mode, float(bound), np.zeros(grid.cls.size), corner_cutting, budget
    )
    return _label_paths(grid, found)


def least_run_bound(qm: QualityMap, source, destination, *, unit: str, corner_cutting: bool = True) -> float:
    """The least bound on the longest outage run that some path meets, in `unit` (see :func:`run_bounded_path`).

    Exact, by one label search on (longest run so far, run in progress); inf
    when no path joins the two cells.
    """
    _check_choice(unit, RUN_UNITS, "run unit")
    grid, p_src, p_dst = _label_problem(qm, source, destination)
    mode = _labels.MODE_RUN_M if unit == "m" else _labels.MODE_RUN_STATES
    return float(
        _labels.least_run(grid.cls, grid.width, p_src, p_dst, float(qm.resolution_m), mode, bool(corner_cutting))
    )
