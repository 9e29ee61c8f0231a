"""The label searches on a 2-D map: the Pareto front of (length, outage) and the outage-run bounds.

:func:`pareto_paths`, :func:`run_bounded_path` and :func:`least_run_bound`
lay a map out for the compiled label searches of :mod:`._labels`, drive
them (:mod:`._driver`) and return :class:`LabelPaths`; :func:`skyroute.pareto`
and :func:`skyroute.plan` add the path metrics on top. The searches:
``docs/tradeoffs.md``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from .._checks import check_choice
from .._memory import check_allocation
from ..config import BOUND_SLACK
from ..qmap import QualityMap
from . import _labels
from ._checks import cut_off
from ._driver import LabelRun, SearchBudget, _drive, _Search, label_search
from ._grid import PaddedGrid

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
    grid = PaddedGrid.of(qm, ends=(("source", src), ("destination", dst)))
    check_joined(qm, src, dst)
    return grid, grid.node(src), grid.node(dst)


def check_joined(qm: QualityMap, src, dst) -> None:
    """Raise the NoPathError that names the obstacles when blocked cells part `src` from `dst`.

    A label search crosses outage at a price, so only blocked cells can part
    two cells; and as no diagonal passes beside a blocked cell, two cells are
    joined exactly when straight steps through unblocked cells join them
    (their 4-connected region: `scipy.ndimage.label`'s default structure).
    """
    if qm.blocked is None:
        return
    regions, _ = ndimage.label(~qm.blocked)
    if regions[src] != regions[dst]:
        error = cut_off(src, dst, qm.obstacles, regions == regions[src])
        if error is not None:
            raise error


def _label_paths(grid: PaddedGrid, found: LabelRun) -> LabelPaths:
    paths = [grid.cells(_labels.label_path(found.lnode, found.lparent, x)) for x in found.sols]
    return LabelPaths(
        paths=paths,
        labels=found.labels,
        kept=found.kept,
        peak_open=found.peak_open,
        memory_bytes=found.memory_bytes,
    )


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

    Raises
    ------
    InvalidInputError
        The source or the destination lies in a blocked cell (naming what blocks it).
    NoPathError
        Blocked cells part the two cells (naming the obstacles that close off the source).
    """
    grid, p_src, p_dst = _label_problem(qm, source, destination)
    res = float(qm.resolution_m)
    cc = bool(corner_cutting)
    limit = grid.limit(cc)
    to_dst = _labels.outage_distance_to(grid.cls, grid.width, p_dst, res, limit)
    to_src = _labels.outage_distance_to(grid.cls, grid.width, p_src, res, limit) if bidirectional else None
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

    Raises
    ------
    InvalidInputError, NoPathError
        As :func:`pareto_paths`.
    """
    check_choice(unit, RUN_UNITS, "run unit")
    grid, p_src, p_dst = _label_problem(qm, source, destination)
    mode = _labels.MODE_RUN_M if unit == "m" else _labels.MODE_RUN_STATES
    found = label_search(
        grid, p_src, p_dst, float(qm.resolution_m), mode, float(bound), np.zeros(grid.cls.size), corner_cutting, budget
    )
    return _label_paths(grid, found)


def least_run_bound(qm: QualityMap, source, destination, *, unit: str, corner_cutting: bool = True) -> float:
    """The least bound on the longest outage run that some path meets, in `unit` (see :func:`run_bounded_path`).

    Exact, by one label search on (longest run so far, run in progress).

    Raises
    ------
    NoPathError
        Blocked cells part the two cells (naming the obstacles that close off the source).
    """
    check_choice(unit, RUN_UNITS, "run unit")
    grid, p_src, p_dst = _label_problem(qm, source, destination)
    mode = _labels.MODE_RUN_M if unit == "m" else _labels.MODE_RUN_STATES
    return float(
        _labels.least_run(
            grid.cls, grid.width, p_src, p_dst, float(qm.resolution_m), mode, grid.limit(bool(corner_cutting))
        )
    )
