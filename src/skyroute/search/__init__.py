"""Grid planners: the paper's modified Dijkstra and A*, and the exact additive model.

:func:`grid_path` validates its inputs, lays the map out for the compiled
kernel in :mod:`._kernel`, runs it and returns a :class:`SearchResult`. The
user-facing :func:`skyroute.plan` adds the path metrics on top.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._memory import check_allocation
from ..errors import InvalidInputError, NoPathError
from ..qmap import QualityMap
from . import _kernel

__all__ = ["ALGORITHMS", "MODELS", "SearchResult", "grid_path", "parse_alpha"]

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


def padded_classes(qm: QualityMap, alpha: float) -> np.ndarray:
    """The kernel's flat, wall-padded class array for `qm` at `alpha`."""
    n, m = qm.shape
    cls = np.full((n + 2, m + 2), _kernel.WALL, dtype=np.uint8)
    inner = cls[1:-1, 1:-1]
    inner[...] = _kernel.SERVED
    inner[qm.outage] = _kernel.WALL if math.isinf(alpha) else _kernel.OUTAGE
    return cls.ravel()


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
    cls = padded_classes(qm, alpha)
    width = m + 2
    g = np.full(cls.size, np.inf)
    parent = np.empty(cls.size, dtype=np.int8)  # read only along the found path
    p_src = (src[0] + 1) * width + src[1] + 1
    p_dst = (dst[0] + 1) * width + dst[1] + 1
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
    flat = _kernel.trace_back(parent, width, p_src, p_dst)
    cells = np.column_stack([flat // width - 1, flat % width - 1])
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
