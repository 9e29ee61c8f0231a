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
from dataclasses import dataclass

import numpy as np

from .._memory import check_allocation
from ..errors import InvalidInputError, NoPathError
from ..qmap import QualityMap
from . import _kernel, _labels
from ._grid import PaddedGrid

__all__ = [
    "ALGORITHMS",
    "MODELS",
    "RUN_UNITS",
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


def pareto_paths(qm: QualityMap, source, destination, *, corner_cutting: bool = True) -> LabelPaths:
    """One path per point of the Pareto front of (length, outage distance), by BOA*.

    See :func:`skyroute.pareto`, which adds the metrics; the search is
    described in ``docs/tradeoffs.md``.
    """
    grid, p_src, p_dst = _label_problem(qm, source, destination)
    res = float(qm.resolution_m)
    h2 = _labels.outage_distance_to(grid.cls, grid.width, p_dst, res, bool(corner_cutting))
    sols, lnode, lparent, _, n_labels = _labels.label_search(
        grid.cls, grid.width, p_src, p_dst, res, _labels.MODE_PARETO, 0.0, h2, bool(corner_cutting)
    )
    return _label_paths(grid, sols, lnode, lparent, n_labels)


def run_bounded_path(
    qm: QualityMap, source, destination, *, bound: float, unit: str, corner_cutting: bool = True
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
    sols, lnode, lparent, _, n_labels = _labels.label_search(
        grid.cls,
        grid.width,
        p_src,
        p_dst,
        float(qm.resolution_m),
        mode,
        float(bound),
        np.zeros(grid.cls.size),
        bool(corner_cutting),
    )
    return _label_paths(grid, sols, lnode, lparent, n_labels)
