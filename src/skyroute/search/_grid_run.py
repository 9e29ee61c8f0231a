"""The 2-D run: one search of the grid kernel (`._kernel`) from a source, and the paths read off it.

:class:`GridRun` lays a map out for the kernel (through :class:`._grid.PaddedGrid`),
runs it to one destination, to many or over every cell, and reads
:class:`SearchResult` paths off it. The models: ``docs/planning.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._memory import check_allocation
from ..errors import InvalidInputError, NoPathError
from ..obstacles import Obstacles
from ..qmap import QualityMap
from . import _kernel
from ._checks import blocked_endpoint, check_neighbours, cut_off
from ._grid import CLOSED, MOVES, PaddedGrid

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


# How a cut-off sentence names the outage cells that border the reached region when alpha = inf.
_OUTAGE_WALLS = "the outage cells that alpha = inf forbids"

# One entry: a search with no marked targets (see `_kernel.last_target`).
_NO_TARGETS = np.zeros(1, dtype=np.uint8)


@dataclass(eq=False)
class GridRun:
    """One search of the grid kernel from a source: its arrays, to read one or many paths from.

    :meth:`search` runs to one destination, to every marked target, or (no
    destination) over every reachable cell; :meth:`result` reads a path off.
    The kernel's own arrays are `g_set` (g, set only where the search
    reached) and `entered` (0 where it did not reach, else the entering
    move + 1); :attr:`g` and :attr:`parent` give them as the rest of the
    package reads them.
    """

    qm: QualityMap
    grid: PaddedGrid
    p_src: int
    alpha: float
    model: str
    corner_cutting: bool
    g_set: np.ndarray
    entered: np.ndarray
    neighbours: int = 8
    expanded: int = 0
    queue_bytes: int = 0

    @classmethod
    def start(
        cls, qm: QualityMap, src: tuple[int, int], alpha: float, model: str, corner_cutting: bool, neighbours: int = 8,
        destinations=(),
    ) -> GridRun:  # fmt: skip
        """Lay `qm` out for a search from `src`; `src` or one of `destinations` in a blocked cell is refused."""
        n, m = qm.shape
        check_allocation((n + 2, m + 2), SEARCH_BYTES_PER_CELL + 4, "a search over a map")
        ends = (("source", src), *(("destination", d) for d in destinations))
        grid = PaddedGrid.of(qm, outage_impassable=math.isinf(alpha), ends=ends)
        # No fill of g: `entered` (zeros, which the system hands over without writing them) tells where it is set.
        g = np.empty(grid.cls.size)
        entered = np.zeros(grid.cls.size, dtype=np.uint8)
        return cls(
            qm, grid, grid.node(src), alpha, model, bool(corner_cutting), g, entered, check_neighbours(neighbours)
        )

    @property
    def g(self) -> np.ndarray:
        """g of every node of the padded grid, +inf where the search did not reach (a new array)."""
        g = np.where(self.entered != 0, self.g_set, np.inf)
        g[self.p_src] = self.g_set[self.p_src]
        return g

    @property
    def parent(self) -> np.ndarray:
        """For every node of the padded grid the move that entered it, -1 where none did (a new int8 array)."""
        return self.entered.astype(np.int8) - np.int8(1)

    def g_at(self, p: int) -> float:
        """g of node `p`, +inf if the search did not reach it."""
        if p == self.p_src or self.entered[p]:
            return float(self.g_set[p])
        return math.inf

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
        problem = (
            self.grid.cls,
            self.grid.width,
            p_dst,
            float(self.qm.resolution_m),
            1.0 if math.isinf(self.alpha) else self.alpha,
            _kernel.MODEL_PAPER if self.model == "paper" else _kernel.MODEL_ADDITIVE,
            heuristic,
            self.grid.limit(self.corner_cutting),
            self.neighbours,
        )
        n_targets = 0 if targets is None else int(np.count_nonzero(targets))
        found = (self.g_set, self.entered)
        status, expanded, queue_bytes = _kernel.grid_search(problem, self.p_src, found, marks, n_targets)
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
        cost = self.g_at(p_dst)
        if not math.isfinite(cost):
            raise self._no_path(dst)
        # `entered` holds move + 1: offset 0 stands before the moves' own.
        offsets = np.concatenate(([0], self.offsets()))
        cells = self.grid.cells(_kernel.trace_back(self.entered, offsets, self.p_src, p_dst))
        if self.model == "paper" and self.qm.outage[dst]:
            cost *= self.alpha
        return SearchResult(
            cells=cells,
            cost=cost,
            expanded=self.expanded,
            heap_bytes=self.queue_bytes,
            work_bytes=self.grid.cls.nbytes + self.g_set.nbytes + self.entered.nbytes,
        )

    def _no_path(self, dst) -> Exception:
        """Why the search reached no path to `dst`: a blocked `dst`, obstacles that close it off, or outage."""
        s = tuple(int(v) for v in self.grid.cells(np.array([self.p_src]))[0])
        d = tuple(int(v) for v in dst)
        obstacles = self.qm.obstacles
        if self.grid.has_blocked and obstacles is not None:
            if obstacles.mask[d]:
                return blocked_endpoint("destination", d, obstacles)
            # The search ran until nothing was left to close: its closed cells are all it could reach.
            reached = (self.grid.interior(self.grid.cls) & CLOSED) != 0
            if obstacles.bordering(reached):
                walls = math.isinf(self.alpha) and bool(Obstacles.from_mask(self.qm.outage).bordering(reached))
                error = cut_off(s, d, obstacles, reached, also=(_OUTAGE_WALLS,) if walls else ())
                if error is not None:
                    return error
        return NoPathError(
            f"no path from {s} to {d}: every path crosses outage"
            + ("" if self.corner_cutting else " or cuts a corner of it")
            + "; alpha = inf forbids it."
        )

    def offsets(self) -> np.ndarray:
        return MOVES[:, 0] * self.grid.width + MOVES[:, 1]

    def node(self, cell) -> int:
        return self.grid.node(cell)

    @property
    def n_nodes(self) -> int:
        return int(self.grid.cls.size)
