"""Grid planners: the paper's modified Dijkstra and A*, the exact additive model, and the label searches.

:func:`grid_path` validates its inputs, lays the map out for the compiled
kernel in :mod:`._kernel` (through :class:`._grid.PaddedGrid`), runs it and
returns a :class:`SearchResult`; :func:`pareto_paths` and
:func:`run_bounded_path` do the same for the label searches of
:mod:`._labels` and return :class:`LabelPaths`. The user-facing
:func:`skyroute.plan` and :func:`skyroute.pareto` add the path metrics on
top. The models: ``docs/planning.md`` and ``docs/tradeoffs.md``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .._memory import available_bytes, check_allocation
from ..config import BOUND_SLACK, LABEL_MEMORY_SHARE
from ..errors import InvalidInputError, NoPathError, SearchLimitError
from ..qmap import QualityMap
from . import _kernel, _labels
from ._grid import CLASS_MASK, OUTAGE, SQRT2, PaddedGrid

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
    "grid_path",
    "pareto_paths",
    "parse_alpha",
    "least_run_bound",
    "run_bounded_path",
]

ALGORITHMS = ("dijkstra", "astar")
MODELS = ("additive", "paper")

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


def parse_alpha(alpha) -> float:
    """Return `alpha` as a float in ``[1, inf]``; accepts "inf" and "infinity".

    Raises
    ------
    InvalidInputError
        If alpha is not a number, is NaN, or is below 1.
    """
    if isinstance(alpha, str):
        text = alpha.strip().lower()
        if text in ("inf", "infinity", "+inf"):
            return math.inf
        try:
            value = float(text)
        except ValueError:
            raise InvalidInputError(f"alpha must be a number >= 1 or 'inf', got {alpha!r}.") from None
    elif isinstance(alpha, bool):
        raise InvalidInputError(f"alpha must be a number >= 1 or 'inf', got {alpha!r}.")
    else:
        try:
            value = float(alpha)
        except (TypeError, ValueError):
            raise InvalidInputError(f"alpha must be a number >= 1 or 'inf', got {alpha!r}.") from None
    if math.isnan(value):
        raise InvalidInputError("alpha must be a number >= 1 or 'inf', got NaN.")
    if value < 1.0:
        raise InvalidInputError(f"alpha must be at least 1 (1 = shortest path), got {value:g}.")
    return value


def _check_choice(value: str, allowed: tuple[str, ...], what: str) -> str:
    if value not in allowed:
        raise InvalidInputError(f"unknown {what} {value!r}; choose one of {', '.join(allowed)}.")
    return value


def grid_path(
    qm: QualityMap,
    source,
    destination,
    *,
    alpha=1.0,
    algorithm: str = "astar",
    model: str = "additive",
    corner_cutting: bool = True,
) -> SearchResult:
    """Plan one path on `qm`; see :func:`skyroute.plan` for the parameters.

    Raises
    ------
    InvalidInputError
        For a cell outside the map, a bad alpha, algorithm or model.
    NoPathError
        If the destination cannot be reached (only possible with alpha = inf).
    """
    alpha = parse_alpha(alpha)
    _check_choice(algorithm, ALGORITHMS, "algorithm")
    _check_choice(model, MODELS, "model")
    src = qm.check_cell(source, "source")
    dst = qm.check_cell(destination, "destination")
    if math.isinf(alpha):
        for name, cell in (("source", src), ("destination", dst)):
            if qm.outage[cell]:
                raise NoPathError(f"the {name} {cell} is in outage, and alpha = inf forbids entering outage cells.")
    n, m = qm.shape
    check_allocation((n + 2, m + 2), SEARCH_BYTES_PER_CELL + 4, "a search over a map")
    grid = PaddedGrid.of(qm, outage_impassable=math.isinf(alpha))
    cls, width = grid.cls, grid.width
    g = np.full(cls.size, np.inf)
    parent = np.empty(cls.size, dtype=np.int8)  # read only along the found path
    p_src, p_dst = grid.node(src), grid.node(dst)
    if algorithm == "dijkstra":
        heuristic = _kernel.HEURISTIC_NONE
    elif model == "paper":
        heuristic = _kernel.HEURISTIC_EUCLIDEAN  # the paper's eq. 13
    else:
        # Octile distance: admissible and consistent for 8-connected moves with
        # costs >= length, and tighter than the Euclidean one.
        heuristic = _kernel.HEURISTIC_OCTILE
    model_id = _kernel.MODEL_PAPER if model == "paper" else _kernel.MODEL_ADDITIVE
    finite_alpha = 1.0 if math.isinf(alpha) else alpha
    status, expanded, queue_bytes = _kernel.grid_search(
        cls,
        width,
        p_src,
        p_dst,
        float(qm.resolution_m),
        finite_alpha,
        model_id,
        heuristic,
        bool(corner_cutting),
        g,
        parent,
    )
    if status == _kernel.SEQ_OVERFLOW:
        raise InvalidInputError(
            f"the search on the {n} x {m} map needed more than 2**31 open-list insertions; use a coarser map."
        )
    if status != _kernel.FOUND:
        raise NoPathError(
            f"no path from {src} to {dst}: every path crosses outage"
            + ("" if corner_cutting else " or cuts a corner of it")
            + "; alpha = inf forbids it."
        )
    cells = grid.cells(_kernel.trace_back(parent, width, p_src, p_dst))
    cost = float(g[p_dst])
    if model == "paper" and qm.outage[dst]:
        cost *= alpha
    return SearchResult(
        cells=cells,
        cost=cost,
        expanded=int(expanded),
        heap_bytes=int(queue_bytes),
        work_bytes=cls.nbytes + g.nbytes + parent.nbytes,
    )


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


def check_timeout(timeout_s) -> float:
    """Return `timeout_s` as a positive number of seconds, or raise."""
    try:
        value = float(timeout_s)
    except (TypeError, ValueError):
        raise InvalidInputError(f"the timeout must be a number of seconds, got {timeout_s!r}.") from None
    if not value > 0:
        raise InvalidInputError(f"the timeout must be a positive number of seconds, got {timeout_s!r}.")
    return value


# Labels popped between two looks at the budget (a few milliseconds). A label kept for its path
# costs 8 bytes (node and parent); one waiting in the open list 52 (its node, parent and four
# counts, 24, its open-list entry and bucket link, 24, its free-stack slot, 4), for as long as
# it waits, and 24 more in the heap while its bucket is popped.
PAUSE_POPS = 1 << 18
KEPT_LABEL_BYTES = 8
OPEN_LABEL_BYTES = 52
# Kept labels are numbered with int32, and the heap tag holds the creation count in 31 bits.
_MAX_LABELS = (1 << 31) - 64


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
    """Drive the compiled label search (`._labels.run`) within `budget`.

    Returns a :class:`LabelRun`: the solutions' ids among the kept
    (expanded) labels by increasing length, each kept label's node and parent
    (-1 for the start), and the search's counts.

    Raises
    ------
    SearchLimitError
        The search would pass the memory budget, or its deadline passed.
    """
    budget = budget or SearchBudget()
    limit = budget.memory_limit()
    t0 = time.monotonic()
    cls, width = grid.cls, grid.width
    cap = 4096
    pnode = np.empty(cap, dtype=np.int32)
    pparent = np.empty(cap, dtype=np.int32)
    pc = np.empty((cap, 4), dtype=np.int32)
    pnext, pseq = np.empty(cap, dtype=np.int32), np.empty(cap, dtype=np.int32)
    pkey, pg = np.empty(cap), np.empty(cap)
    free = np.empty(cap, dtype=np.int32)
    head = np.full(_labels.N_BUCKETS, -1, dtype=np.int32)
    count = np.zeros(_labels.N_BUCKETS, dtype=np.int64)
    enode = np.empty(cap, dtype=np.int32)
    eparent = np.empty(cap, dtype=np.int32)
    hk, hg, hs = np.empty(cap), np.empty(cap), np.empty(cap, dtype=np.int64)
    sols = np.empty(64, dtype=np.int64)
    nodes = _node_records(cls.size)
    nodes[:, _labels.H2] = h2
    start_run = 1 if mode == _labels.MODE_RUN_STATES and (cls[p_src] & CLASS_MASK) == OUTAGE else 0
    pnode[0], pparent[0] = p_src, -1
    pc[0] = (0, 0, start_run, 0)
    di, dj = abs(p_src // width - p_dst // width), abs(p_src % width - p_dst % width)
    lo = min(di, dj)
    hk[0] = res * ((max(di, dj) - lo) + lo * SQRT2)  # the octile h1 of the start, as the kernel counts it
    hg[0], hs[0] = -(float(start_run) + h2[p_src]), 0
    # (labels created, heap size, solutions, labels kept, pool slots in use, free slots,
    #  labels in bucket lists, the bucket being popped, heap entries needed)
    state = np.array([1, 1, 0, 0, 1, 0, 0, int(hk[0] * _labels.BUCKET_STEPS / res), 0], dtype=np.int64)
    peak_heap = 1
    if mode != _labels.MODE_PARETO and start_run > bound + BOUND_SLACK:
        return LabelRun(sols[:0].copy(), enode, eparent, 1, 0, 1, 0)

    def used() -> int:
        arrays = (pnode, pparent, pc, pnext, pkey, pg, pseq, free, enode, eparent, hk, hg, hs, sols, nodes, cls)
        return sum(a.nbytes for a in arrays)

    def stop(reason: str) -> SearchLimitError:
        return SearchLimitError(
            f"the label search stopped {reason}, at {int(state[0]):,} labels ({int(state[3]):,} kept) and "
            f"{used() / 2**20:,.0f} MiB; raise the limit, or search a smaller or coarser map."
        )

    while True:
        status = _labels.run(
            cls, width, p_src, p_dst, res, mode, bound, bool(corner_cutting), nodes,
            pnode, pparent, pc, pnext, pkey, pg, pseq, free, head, count, enode, eparent, hk, hg, hs,
            state, sols, PAUSE_POPS,
        )  # fmt: skip
        peak_heap = max(peak_heap, int(state[1] + state[6]))
        if status == _labels.PAUSE:
            elapsed = time.monotonic() - t0
            if budget.progress is not None:
                budget.progress(int(state[0]), elapsed)
            if time.monotonic() > budget.deadline_s:
                raise stop(f"when its time ran out ({elapsed:.1f} s into the search)")
            continue
        if status != _labels.GROW:
            break
        grow_kept = state[3] + 1 > enode.size
        grow_heap = state[8] > hk.size
        grow_pool = state[5] < 8 and state[4] + 8 > pnode.size
        # While an array grows, the old and the new one are both alive: count both before allocating.
        extra = 2 * (enode.nbytes + eparent.nbytes) if grow_kept else 0
        heap_size = max(2 * hk.size, 1 << int(state[8] - 1).bit_length()) if grow_heap else hk.size
        extra += (hk.nbytes + hg.nbytes + hs.nbytes) * (1 + heap_size // hk.size) if grow_heap else 0
        pool = (pnode, pparent, pc, pnext, pkey, pg, pseq, free)
        extra += 2 * sum(a.nbytes for a in pool) if grow_pool else 0
        if used() + extra > limit:
            raise stop(f"before passing the memory limit of {limit / 2**20:,.0f} MiB")
        if max(2 * enode.size, state[0]) > _MAX_LABELS:
            raise stop("at the largest number of labels it can count")
        if grow_kept:
            enode, eparent = _grown(enode, 2 * enode.size), _grown(eparent, 2 * eparent.size)
        if grow_heap:
            hk, hg, hs = _grown(hk, heap_size), _grown(hg, heap_size), _grown(hs, heap_size)
        if grow_pool:
            n = 2 * pnode.size
            pnode, pparent, free = _grown(pnode, n), _grown(pparent, n), _grown(free, n)
            pnext, pkey, pg, pseq = _grown(pnext, n), _grown(pkey, n), _grown(pg, n), _grown(pseq, n)
            pc = np.concatenate([pc, np.empty_like(pc)])
        if state[2] + 1 > sols.size:
            sols = _grown(sols, 2 * sols.size)
    return LabelRun(sols[: state[2]].copy(), enode, eparent, int(state[0]), int(state[3]), peak_heap, used())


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
    qm: QualityMap, source, destination, *, corner_cutting: bool = True, budget: SearchBudget | None = None
) -> LabelPaths:
    """One path per point of the Pareto front of (length, outage distance), by BOA*.

    See :func:`skyroute.pareto`, which adds the metrics; the search is
    described in ``docs/tradeoffs.md``.
    """
    grid, p_src, p_dst = _label_problem(qm, source, destination)
    res = float(qm.resolution_m)
    h2 = _labels.outage_distance_to(grid.cls, grid.width, p_dst, res, bool(corner_cutting))
    found = label_search(grid, p_src, p_dst, res, _labels.MODE_PARETO, 0.0, h2, corner_cutting, budget)
    return _label_paths(grid, found)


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
