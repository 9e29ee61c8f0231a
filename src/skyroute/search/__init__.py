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
    "SearchResult",
    "grid_path",
    "pareto_paths",
    "parse_alpha",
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


# Per cell of the padded grid in a label search: class (1), least outage
# distance to the destination (8), best second cost so far (8).
LABEL_BYTES_PER_CELL = 17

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
    """

    paths: list[np.ndarray]
    labels: int


def _label_problem(qm: QualityMap, source, destination) -> tuple[PaddedGrid, int, int]:
    src = qm.check_cell(source, "source")
    dst = qm.check_cell(destination, "destination")
    n, m = qm.shape
    check_allocation((n + 2, m + 2), LABEL_BYTES_PER_CELL, "a label search over a map")
    grid = PaddedGrid.of(qm)
    return grid, grid.node(src), grid.node(dst)


def _label_paths(grid: PaddedGrid, sols, lnode, lparent, n_labels) -> LabelPaths:
    paths = [grid.cells(_labels.label_path(lnode, lparent, x)) for x in sols]
    return LabelPaths(paths=paths, labels=int(n_labels))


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


# Labels popped between two looks at the budget, and the bytes of one label:
# node and parent (4 + 4), four step counts (4 x 4), and its heap entry (8 + 8 + 8).
PAUSE_POPS = 1 << 20
LABEL_BYTES = 48
# Labels are numbered with int32.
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

    Returns ``(sols, lnode, lparent, n_labels)``: the solutions' label ids by
    increasing length, each label's node and parent (-1 for the start).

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
    lnode = np.empty(cap, dtype=np.int32)
    lparent = np.empty(cap, dtype=np.int32)
    lc = np.empty((cap, 4), dtype=np.int32)
    hk, hg, hs = np.empty(cap), np.empty(cap), np.empty(cap, dtype=np.int64)
    sols = np.empty(64, dtype=np.int64)
    g2min = np.full(cls.size, np.inf)
    start_run = 1 if mode == _labels.MODE_RUN_STATES and (cls[p_src] & CLASS_MASK) == OUTAGE else 0
    lnode[0], lparent[0] = p_src, -1
    lc[0] = (0, 0, start_run, 0)
    di, dj = abs(p_src // width - p_dst // width), abs(p_src % width - p_dst % width)
    lo = min(di, dj)
    hk[0] = res * ((max(di, dj) - lo) + lo * SQRT2)  # the octile h1 of the start, as the kernel counts it
    hg[0], hs[0] = -(float(start_run) + h2[p_src]), 0
    state = np.array([1, 1, 0], dtype=np.int64)
    if mode != _labels.MODE_PARETO and start_run > bound + BOUND_SLACK:
        return sols[:0].copy(), lnode, lparent, 1

    def used(*extra: np.ndarray) -> int:
        arrays = (lnode, lparent, lc, hk, hg, hs, sols, g2min, h2, cls, *extra)
        return sum(a.nbytes for a in arrays)

    def stop(reason: str) -> SearchLimitError:
        return SearchLimitError(
            f"the label search stopped {reason}, at {int(state[0]):,} labels and {used() / 2**20:,.0f} MiB "
            f"({LABEL_BYTES} bytes a label); raise the limit, or search a smaller or coarser map."
        )

    while True:
        status = _labels.run(
            cls,
            width,
            p_src,
            p_dst,
            res,
            mode,
            bound,
            h2,
            bool(corner_cutting),
            g2min,
            lnode,
            lparent,
            lc,
            hk,
            hg,
            hs,
            state,
            sols,
            PAUSE_POPS,
        )
        if status == _labels.PAUSE:
            elapsed = time.monotonic() - t0
            if budget.progress is not None:
                budget.progress(int(state[0]), elapsed)
            if time.monotonic() > budget.deadline_s:
                raise stop(f"when its time ran out ({elapsed:.1f} s into the search)")
            continue
        if status != _labels.GROW:
            break
        # While an array grows, the old and the new one are both alive: count both before allocating.
        grow_labels = state[0] + 8 > lnode.size
        grow_heap = state[1] + 8 > hk.size
        extra = (lnode.nbytes + lparent.nbytes + lc.nbytes) * 2 if grow_labels else 0
        extra += (hk.nbytes + hg.nbytes + hs.nbytes) * 2 if grow_heap else 0
        if used() + extra > limit:
            raise stop(f"before passing the memory limit of {limit / 2**20:,.0f} MiB")
        if grow_labels:
            if 2 * lnode.size > _MAX_LABELS:
                raise stop("at the largest number of labels it can number")
            n = 2 * lnode.size
            lnode, lparent = _grown(lnode, n), _grown(lparent, n)
            lc = np.concatenate([lc, np.empty_like(lc)])
        if grow_heap:
            m = 2 * hk.size
            hk, hg, hs = _grown(hk, m), _grown(hg, m), _grown(hs, m)
        if state[2] + 1 > sols.size:
            sols = _grown(sols, 2 * sols.size)
    return sols[: state[2]].copy(), lnode, lparent, int(state[0])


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
    sols, lnode, lparent, n_labels = label_search(
        grid, p_src, p_dst, res, _labels.MODE_PARETO, 0.0, h2, corner_cutting, budget
    )
    return _label_paths(grid, sols, lnode, lparent, n_labels)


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
    sols, lnode, lparent, n_labels = label_search(
        grid, p_src, p_dst, float(qm.resolution_m), mode, float(bound), np.zeros(grid.cls.size), corner_cutting, budget
    )
    return _label_paths(grid, sols, lnode, lparent, n_labels)
