"""`volume_path`: the exact additive plan through a quality volume (3-D), by Dijkstra or A*."""

from __future__ import annotations

import math

import numpy as np

from .._memory import check_allocation
from ..errors import InvalidInputError, NoPathError
from ..volume import QualityVolume
from . import ALGORITHMS, SearchResult, _check_choice, _kernel, _volume, parse_alpha

__all__ = ["VERTICAL_MODES", "volume_path", "check_cost"]

#: How a path may change layer: any of the 26 moves, or straight up and down only.
VERTICAL_MODES = ("any", "column")
# Per cell of the padded volume: class (1), cost per metre (8), g (8), parent (1), and the serving
# cell (4) when handovers cost.
VOLUME_BYTES_PER_CELL = 22


def check_cost(name: str, value) -> float:
    """A cost per metre or per handover: a finite number >= 0."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be a number, got {value!r}.") from None
    if not (math.isfinite(v) and v >= 0):
        raise InvalidInputError(f"{name} must be a finite number >= 0, got {value!r}.")
    return v


def volume_path(
    qv: QualityVolume,
    source,
    destination,
    *,
    alpha=1.0,
    algorithm: str = "astar",
    climb_cost: float = 0.0,
    descent_cost: float = 0.0,
    handover_cost: float = 0.0,
    vertical: str = "any",
    corner_cutting: bool = True,
    min_altitude_m: float | None = None,
    max_altitude_m: float | None = None,
    weight: np.ndarray | None = None,
) -> SearchResult:
    """Plan the least-cost path between two cells ``(i, j, k)`` of `qv`; see :func:`skyroute.plan`.

    `weight` (N x M x K, >= 1), when given, is each cell's cost per metre in
    place of 1 and alpha by outage (a soft or a custom cost; alpha must then
    be finite).

    Raises
    ------
    InvalidInputError
        A cell outside the volume, a bad alpha, cost or mode, a handover cost
        without serving cells, or an endpoint outside the allowed altitudes.
    NoPathError
        No path joins the cells (with alpha = inf or altitude limits).
    """
    alpha = parse_alpha(alpha)
    _check_choice(algorithm, ALGORITHMS, "algorithm")
    _check_choice(vertical, VERTICAL_MODES, "vertical mode")
    climb = check_cost("climb_cost", climb_cost)
    descent = check_cost("descent_cost", descent_cost)
    handover = check_cost("handover_cost", handover_cost)
    if handover > 0 and qv.serving_cell is None:
        raise InvalidInputError(
            "handover_cost needs the serving cells, and this volume has none; build it from radio maps "
            "(skyroute map --heights)."
        )
    src = qv.check_cell(source, "source")
    dst = qv.check_cell(destination, "destination")
    n, m, nk = qv.shape
    check_allocation((n + 2, m + 2, nk + 2), VOLUME_BYTES_PER_CELL, "a search over a volume")
    lo = -math.inf if min_altitude_m is None else float(min_altitude_m)
    hi = math.inf if max_altitude_m is None else float(max_altitude_m)
    allowed = (qv.altitudes_m >= lo) & (qv.altitudes_m <= hi)
    for name, cell in (("source", src), ("destination", dst)):
        if not allowed[cell[2]]:
            raise InvalidInputError(
                f"the {name}'s layer {cell[2]} ({qv.altitudes_m[cell[2]]:g} m) is outside the allowed altitudes "
                f"{lo:g} to {hi:g} m."
            )
        if math.isinf(alpha) and qv.outage[cell]:
            raise NoPathError(f"the {name} {cell} is in outage, and alpha = inf forbids entering outage cells.")
    # The kernel's layout is layer-major, (K + 2, N + 2, M + 2), walls around.
    shape = (nk + 2, n + 2, m + 2)
    outage = np.moveaxis(qv.outage, 2, 0)
    blocked = ~allowed[:, None, None] | (outage if math.isinf(alpha) else False)
    cls = np.full(shape, _volume.WALL, dtype=np.uint8)
    cls[1:-1, 1:-1, 1:-1] = np.where(blocked, _volume.WALL, np.uint8(0))
    serving = np.full(1, -1, dtype=np.int32)  # one entry: no handovers to count
    if handover > 0:
        assert qv.serving_cell is not None
        serving = np.full(shape, -1, dtype=np.int32)
        serving[1:-1, 1:-1, 1:-1] = np.moveaxis(qv.serving_cell, 2, 0)
    altitude = np.concatenate(([qv.altitudes_m[0]], qv.altitudes_m, [qv.altitudes_m[-1]]))
    moves = _volume.moves(vertical)
    flat = cls.ravel()
    g = np.full(flat.size, np.inf)
    parent = np.zeros(flat.size, dtype=np.int8)
    p_src, p_dst = _node(src, shape), _node(dst, shape)
    dims = np.array(shape, dtype=np.int64)
    if algorithm == "dijkstra" and weight is None:
        # Binary costs take a few thousand values: FIFOs of increments replace the heap. With
        # alpha = inf the outage cells are walls, and every cell left is served.
        if not math.isinf(alpha):
            cls[1:-1, 1:-1, 1:-1] |= np.where(outage, _volume.IN_OUTAGE, np.uint8(0))
        work = 0
        status, expanded = _volume.volume_dijkstra_fifo(
            flat, serving.ravel(), altitude, dims, p_src, p_dst, float(qv.resolution_m), moves,
            climb, descent, handover, 1.0 if math.isinf(alpha) else float(alpha), bool(corner_cutting), g, parent,
        )  # fmt: skip
    else:
        per_m = np.ones(shape)
        if weight is not None:
            per_m[1:-1, 1:-1, 1:-1] = np.moveaxis(weight, 2, 0)
        elif not math.isinf(alpha):
            per_m[1:-1, 1:-1, 1:-1] = np.where(outage, alpha, 1.0)
        work = per_m.nbytes
        status, expanded = _volume.volume_search(
            flat, per_m.ravel(), serving.ravel(), altitude, dims, p_src, p_dst, float(qv.resolution_m), moves,
            climb, descent, handover, algorithm == "astar", bool(corner_cutting), g, parent,
        )  # fmt: skip
    if status != _volume.FOUND:
        raise NoPathError(
            f"no path from {src} to {dst}: every path crosses outage or leaves the allowed altitudes"
            + ("" if corner_cutting else " or cuts a corner of outage")
            + "."
        )
    nodes = _kernel.trace_back(parent, _volume.offsets(moves, shape), p_src, p_dst)
    k, rest = np.divmod(nodes, shape[1] * shape[2])
    i, j = np.divmod(rest, shape[2])
    cells = np.column_stack([i - 1, j - 1, k - 1]).astype(np.int64)
    return SearchResult(
        cells=cells,
        cost=float(g[p_dst]),
        expanded=int(expanded),
        heap_bytes=0,
        work_bytes=flat.nbytes + work + serving.nbytes + g.nbytes + parent.nbytes,
    )


def _node(cell: tuple[int, int, int], shape: tuple[int, int, int]) -> int:
    i, j, k = cell
    return ((k + 1) * shape[1] + (i + 1)) * shape[2] + (j + 1)
