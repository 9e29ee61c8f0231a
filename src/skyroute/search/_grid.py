"""The 8-connected grid that every search walks: cell classes, moves, the step rule, the layout.

The searches see the map padded by one wall cell on each side and flattened
row by row (``i`` the row, ``j`` the column), so that a neighbour is
``u + di * width + dj`` with no bounds test. Cell classes:

- ``SERVED`` (0) and ``OUTAGE`` (1): passable;
- ``WALL`` (2): the padding and, with alpha = inf, outage cells;
- ``BLOCKED`` (3): the map's blocked cells (:mod:`skyroute.obstacles`),
  never entered, and no diagonal passes beside one;
- a search may mark a closed cell by setting ``CLOSED`` (0x80) on its class;
  ``cls & CLASS_MASK`` is the class without it, and ``cls >= WALL`` is true
  of walls, blocked and closed cells alike.

The moves and the corner-cutting rule are those of ``docs/planning.md``:
the four straight moves (the paper's set H) of length ``res``, then the four
diagonals (set D) of length ``sqrt(2) res``. A diagonal is refused when one
of its two orthogonal neighbours (the rest of the box its end cells span) is
blocked, whatever the corner-cutting rule; that rule governs the walls.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic

from ..qmap import QualityMap
from ._checks import check_endpoints_free

SERVED = np.uint8(0)
OUTAGE = np.uint8(1)
WALL = np.uint8(2)
BLOCKED = np.uint8(3)
CLOSED = np.uint8(0x80)
CLASS_MASK = np.uint8(0x7F)

# Move k: (di, dj). The first four are the paper's set H, the last four D.
MOVES = np.array([(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)], dtype=np.int64)
N_MOVES = 8
FIRST_DIAGONAL = 4
SQRT2 = math.sqrt(2.0)


@njit(cache=True, inline="always")
def move_blocked(cls, u, v, k, width, limit):
    """True where move `k` from `u` to its neighbour `v` may not be taken.

    Not into a wall, a blocked cell or a node the caller has closed
    (``cls[v] >= WALL`` covers all three), nor diagonally past an orthogonal
    neighbour whose class is `limit` or more (:meth:`PaddedGrid.limit`; a
    closed neighbour counts by its class). A limit of ``CLOSED``, which no
    class reaches, skips that test: a search with corner cutting on a map
    without blocked cells reads no neighbour, as before there were any.
    """
    if cls[v] >= WALL:
        return True
    return (
        k >= FIRST_DIAGONAL
        and limit < CLOSED
        and ((cls[u + MOVES[k, 0] * width] & CLASS_MASK) >= limit or (cls[u + MOVES[k, 1]] & CLASS_MASK) >= limit)
    )


@intrinsic
def prefetch(typingctx, arr, idx):
    """Ask the CPU to fetch the cache line of ``arr[idx]`` ahead of use (``llvm.prefetch``); changes no value.

    `idx` must lie inside `arr` (no wraparound, no bounds test).
    """
    sig = types.void(arr, idx)

    def codegen(context, builder, signature, args):
        ary_t = signature.args[0]
        ary = context.make_array(ary_t)(context, builder, args[0])
        ptr = cgutils.get_item_pointer(context, builder, ary_t, ary, [args[1]], wraparound=False, boundscheck=False)
        i8p = builder.bitcast(ptr, ir.IntType(8).as_pointer())
        i32 = ir.IntType(32)
        # The intrinsic is named by its pointer type: opaque (LLVM 15 and later) or i8*.
        name = "llvm.prefetch.p0" if getattr(i8p.type, "is_opaque", False) else "llvm.prefetch.p0i8"
        fn = cgutils.get_or_insert_function(
            builder.module, ir.FunctionType(ir.VoidType(), [i8p.type, i32, i32, i32]), name
        )
        builder.call(fn, [i8p, i32(0), i32(3), i32(1)])  # a read, kept in every cache level, of data
        return context.get_dummy_value()

    return sig, codegen


@njit(cache=True, inline="always")
def prefetch_around(cls, g, entered, w, width):
    """Prefetch what expanding node `w` reads: the class, g and entering move of its row and the rows beside it."""
    for p in (w - width, w, w + width):
        prefetch(cls, p)
        prefetch(entered, p)
        prefetch(g, p)


@njit(cache=True, inline="always")
def step_m(k, res):
    """Length of move `k` on cells of side `res`, metres."""
    return res * SQRT2 if k >= FIRST_DIAGONAL else res


@njit(cache=True, inline="always")
def additive_step_cost(step, n_out, alpha):
    """Additive-model cost of a step of length `step` with `n_out` of its two cells in outage.

    ``c(u, v) = l(u, v) (m(u) + m(v)) / 2`` with ``m = 1`` served and alpha in
    outage (``docs/planning.md``): each half of the step is charged at the
    quality of the cell it lies in.
    """
    if n_out == 0:
        return step
    if n_out == 1:
        return step * ((1.0 + alpha) / 2.0)
    return step * alpha


@njit(cache=True, inline="always")
def outage_step_m(step, n_out):
    """Metres of a step of length `step` flown in outage, `n_out` of its two cells in outage.

    The half-step rule of ``docs/planning.md``: each half of a step lies in
    the cell it touches.
    """
    return step * n_out * 0.5


def check_ends_free(qm: QualityMap, ends) -> None:
    """Refuse the first of `ends`, ``(name, cell)`` pairs, in a blocked cell of `qm`, naming what blocks it."""
    for name, cell in ends:
        check_endpoints_free(qm.obstacles, **{name: cell})


@dataclass(frozen=True, eq=False)
class PaddedGrid:
    """A quality map laid out for the kernels: flat classes with a wall border.

    Attributes
    ----------
    cls : ndarray of uint8, shape ((N + 2) * (M + 2),)
        Cell classes (``SERVED``, ``OUTAGE``, ``WALL``, ``BLOCKED``), row
        ``i + 1`` and column ``j + 1`` for cell ``(i, j)``.
    width : int
        Row length, ``M + 2``.
    has_blocked : bool
        Whether any cell is ``BLOCKED``.
    """

    cls: np.ndarray
    width: int
    has_blocked: bool = False

    @classmethod
    def of(cls, qm: QualityMap, *, outage_impassable: bool = False, ends=()) -> PaddedGrid:
        """Lay out `qm`; with `outage_impassable` (alpha = inf) outage cells become walls.

        `ends` are the search's ``(name, cell)`` endpoints: one in a blocked
        cell is refused here, the one place every 2-D search passes, with the
        sentence that names what blocks it.
        """
        check_ends_free(qm, ends)
        n, m = qm.shape
        classes = np.empty((n + 2, m + 2), dtype=np.uint8)
        classes[[0, -1], :] = WALL
        classes[:, [0, -1]] = WALL
        inner = classes[1:-1, 1:-1]
        # SERVED is 0: the outage mask times the outage class lays out every inner cell in one pass,
        # the mask read as its bytes (0 or 1): a bool times a Python int takes a casting loop ten times slower.
        outage = np.asarray(qm.outage, dtype=bool).view(np.uint8)
        np.multiply(outage, WALL if outage_impassable else OUTAGE, out=inner)
        blocked = qm.blocked
        has_blocked = blocked is not None and bool(blocked.any())
        if has_blocked:
            inner[blocked] = BLOCKED  # over outage: a blocked cell in outage is blocked
        return cls(classes.ravel(), m + 2, has_blocked)

    def limit(self, corner_cutting: bool) -> int:
        """The `move_blocked` limit of a search with or without `corner_cutting`, chosen once per search.

        Without corner cutting a wall or a blocked orthogonal neighbour refuses
        a diagonal (``WALL``); with it only a blocked one does (``BLOCKED``,
        the box rule of ``docs/airspace.md``), and on a map without blocked
        cells none does (``CLOSED``: the test is skipped, as before there were any).
        A Python int: the kernels compiled for a uint8 limit ran some 3 % slower.
        """
        if not corner_cutting:
            return int(WALL)
        return int(BLOCKED if self.has_blocked else CLOSED)

    def node(self, cell: tuple[int, int]) -> int:
        """Flat index of cell ``(i, j)``."""
        return (cell[0] + 1) * self.width + cell[1] + 1

    def cells(self, nodes: np.ndarray) -> np.ndarray:
        """Cells ``(i, j)``, shape (K, 2), of flat indices `nodes`."""
        return np.column_stack([nodes // self.width - 1, nodes % self.width - 1])

    def interior(self, padded: np.ndarray) -> np.ndarray:
        """A per-node array of the padded grid as the map's N x M."""
        return padded.reshape(-1, self.width)[1:-1, 1:-1]
