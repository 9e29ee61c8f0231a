"""Searches through a quality volume (3-D): `VolumeRun` (Dijkstra or A*) and `volume_front` (BOA*)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._memory import check_allocation
from ..config import BOUND_SLACK
from ..errors import InvalidInputError, NoPathError, SearchLimitError
from ..obstacles import Obstacles
from ..rules import VERTICAL, FlightRules
from ..volume import QualityVolume
from . import (
    _MAX_LABELS,
    _NO_TARGETS,
    ALGORITHMS,
    PAUSE_POPS,
    LabelPaths,
    SearchBudget,
    SearchResult,
    _check_choice,
    _drive,
    _grown,
    _kernel,
    _labels,
    _volume,
    _volume_front,
    outage_endpoint,
    parse_alpha,
)
from ._checks import blocked_endpoint, check_endpoints_free, cut_off

__all__ = ["VERTICAL_MODES", "VolumeRun", "volume_front"]

#: How a path may change layer: any of the 26 moves, or straight up and down only.
VERTICAL_MODES = VERTICAL  # declared with the rule, in skyroute.rules
# Per cell of the padded volume: class (1), cost per metre (8), g (8), parent (1), and the serving
# cell (4) when handovers cost.
VOLUME_BYTES_PER_CELL = 22


@dataclass(frozen=True)
class _Problem:
    """A search over a volume, set up: the padded layer-major volume (walls around) and its endpoints."""

    cls: np.ndarray  # (K + 2, N + 2, M + 2), OPEN, WALL or BLOCKED
    outage: np.ndarray  # (K, N, M), the volume's outage in the kernel's layout
    altitude: np.ndarray  # (K + 2,), the padding layers repeating the ends
    moves: np.ndarray
    src: tuple[int, int, int]
    dsts: list[tuple[int, int, int]]
    p_src: int
    obstacles: Obstacles | None  # the volume's, (N, M, K), to name in a refusal
    boxed: bool  # some node is BLOCKED: the kernels test each move's box
    walls_in_outage: bool  # alpha = inf: outage cells are walls
    allowed: np.ndarray  # (K,), the layers within the rules' floor and ceiling

    @property
    def dst(self) -> tuple[int, int, int]:
        return self.dsts[0]

    @property
    def p_dst(self) -> int:
        return self.node(self.dst)

    def node(self, cell) -> int:
        return _node(cell, self.cls.shape)

    @property
    def dims(self) -> np.ndarray:
        return np.array(self.cls.shape, dtype=np.int64)

    def cells(self, nodes: np.ndarray) -> np.ndarray:
        """Padded nodes as cells ``(i, j, k)``."""
        shape = self.cls.shape
        k, rest = np.divmod(nodes, shape[1] * shape[2])
        i, j = np.divmod(rest, shape[2])
        return np.column_stack([i - 1, j - 1, k - 1]).astype(np.int64)

    def space(self, flat_cls: np.ndarray, res: float) -> tuple:
        """The kernels' bundle of the laid-out volume (``_volume.SPACE``), with `flat_cls` for its classes."""
        box = _volume.box_table(self.moves, self.cls.shape) if self.boxed else None
        return (flat_cls, self.altitude, self.dims, float(res), self.moves, box)

    def with_outage_bits(self) -> np.ndarray:
        """`cls` with the bit `IN_OUTAGE` on the outage cells a path may enter (open ones: never a blocked one)."""
        cls = self.cls.copy()
        inner = cls[1:-1, 1:-1, 1:-1]
        inner |= np.where(self.outage & (inner == _volume.OPEN), _volume.IN_OUTAGE, np.uint8(0))
        return cls

    def interior(self, padded: np.ndarray) -> np.ndarray:
        """A per-node array of the padded volume as the volume's (N, M, K)."""
        return np.moveaxis(padded.reshape(self.cls.shape)[1:-1, 1:-1, 1:-1], 0, 2)

    def no_path(self, dst, reached: np.ndarray, corner_cutting: bool) -> NoPathError:
        """The refusal when `dst` is out of reach, `reached` (per padded node) the cells reachable from the source.

        On a volume with blocked cells: the sentence of `cut_off`, naming every
        obstacle that borders the reached cells, and the floor, the ceiling
        and the outage that alpha = inf forbids where they border them too.
        """
        if self.boxed:
            region = self.interior(reached)
            also = []
            # The layers are by increasing altitude: a reached layer next to a left-out one meets the floor
            # (below it) or the ceiling (above it).
            layers = np.asarray(region.any(axis=(0, 1)))
            out = ~self.allowed
            if (layers[1:] & out[:-1]).any():
                also.append("the floor")
            if (layers[:-1] & out[1:]).any():
                also.append("the ceiling")
            if self.walls_in_outage:
                from scipy.ndimage import binary_dilation

                ring = binary_dilation(region, structure=np.ones((3, 3, 3), dtype=bool)) & ~region
                if (ring & np.moveaxis(self.outage, 0, 2)).any():
                    also.append("the outage cells that alpha = inf forbids")
            err = cut_off(self.src, dst, self.obstacles, region, also=tuple(also))
            if err is not None:
                return err
        return _no_path(self.src, dst, corner_cutting)


def _problem(
    qv: QualityVolume, source, destinations, *, rules: FlightRules, walls_in_outage: bool, what: str,
    bytes_per_cell: int,
) -> _Problem:  # fmt: skip
    """Check the endpoints and limits of a search over `qv` under `rules`, and lay the volume out for the kernels."""
    src = qv.check_cell(source, "source")
    dsts = [qv.check_cell(d, "destination") for d in destinations]
    check_endpoints_free(qv.obstacles, source=src)
    for d in dsts:
        check_endpoints_free(qv.obstacles, destination=d)
    n, m, nk = qv.shape
    check_allocation((n + 2, m + 2, nk + 2), bytes_per_cell, what)
    lo = -math.inf if rules.min_altitude_m is None else rules.min_altitude_m
    hi = math.inf if rules.max_altitude_m is None else rules.max_altitude_m
    allowed = (qv.altitudes_m >= lo) & (qv.altitudes_m <= hi)
    for name, cell in (("source", src), *(("destination", d) for d in dsts)):
        if not allowed[cell[2]]:
            raise InvalidInputError(
                f"the {name}'s layer {cell[2]} ({qv.altitudes_m[cell[2]]:g} m) is outside the allowed altitudes, "
                f"{_between(lo, hi)}."
            )
        if walls_in_outage and qv.outage[cell]:
            raise outage_endpoint(name, cell)
    shape = (nk + 2, n + 2, m + 2)
    outage = np.moveaxis(qv.outage, 2, 0)
    walls = ~allowed[:, None, None] | (outage if walls_in_outage else np.zeros((1, 1, 1), dtype=bool))
    cls = np.full(shape, _volume.WALL, dtype=np.uint8)
    cls[1:-1, 1:-1, 1:-1] = np.where(walls, _volume.WALL, _volume.OPEN)
    boxed = False
    if qv.blocked is not None:
        # Blocked before outage: the box rule holds whatever corner_cutting says, and corner_cutting
        # governs only the outage walls. The layers outside the altitudes stay walls.
        blocked = np.moveaxis(qv.blocked, 2, 0) & allowed[:, None, None]
        cls[1:-1, 1:-1, 1:-1][blocked] = _volume.BLOCKED
        boxed = bool(blocked.any())
    return _Problem(
        cls=cls,
        outage=outage,
        altitude=np.concatenate(([qv.altitudes_m[0]], qv.altitudes_m, [qv.altitudes_m[-1]])),
        moves=_volume.moves(rules.vertical, rules.neighbours),
        src=src,
        dsts=dsts,
        p_src=_node(src, shape),
        obstacles=qv.obstacles,
        boxed=boxed,
        walls_in_outage=walls_in_outage,
        allowed=allowed,
    )


@dataclass(eq=False)
class VolumeRun:
    """One search of a volume from a source, to one destination, to many, or over every reachable cell."""

    pb: _Problem
    alpha: float
    costs: tuple[float, float, float]  # climb, descent, handover
    corner_cutting: bool
    res: float
    weight: np.ndarray | None
    serving: np.ndarray
    g: np.ndarray
    parent: np.ndarray
    expanded: int = 0
    work_bytes: int = 0

    @classmethod
    def start(cls, qv: QualityVolume, source, destinations, *, alpha, rules: FlightRules, weight) -> VolumeRun:
        """Set up a search from `source` under `rules` (`weight`: each cell's cost per metre, or None: binary)."""
        alpha = parse_alpha(alpha)
        climb, descent, handover = rules.climb_cost, rules.descent_cost, rules.handover_cost
        if handover > 0 and qv.serving_cell is None:
            raise InvalidInputError(
                "handover_cost needs the serving cells, and this volume has none; build it from radio maps "
                "(skyroute map --heights)."
            )
        pb = _problem(
            qv, source, destinations, rules=rules, walls_in_outage=math.isinf(alpha), what="a search over a volume",
            bytes_per_cell=VOLUME_BYTES_PER_CELL,
        )  # fmt: skip
        serving = np.full(1, -1, dtype=np.int32)  # one entry: no handovers to count
        if handover > 0:
            assert qv.serving_cell is not None
            serving = np.full(pb.cls.shape, -1, dtype=np.int32)
            serving[1:-1, 1:-1, 1:-1] = np.moveaxis(qv.serving_cell, 2, 0)
        g = np.full(pb.cls.size, np.inf)
        parent = np.zeros(pb.cls.size, dtype=np.int8)
        return cls(
            pb, alpha, (climb, descent, handover), rules.corner_cutting, float(qv.resolution_m), weight,
            serving.ravel(), g, parent,
        )  # fmt: skip

    def search(self, algorithm: str, p_dst: int = -1, targets: np.ndarray | None = None) -> None:
        """Run a kernel to `p_dst`, or with ``p_dst = -1`` to every node marked in `targets` (or all)."""
        _check_choice(algorithm, ALGORITHMS, "algorithm")
        pb, alpha = self.pb, self.alpha
        n_targets = 0 if targets is None else int(np.count_nonzero(targets))
        marks = _NO_TARGETS if targets is None else targets
        if algorithm == "dijkstra" and self.weight is None:
            # Binary costs take a few thousand values: FIFOs of increments replace the heap. With
            # alpha = inf the outage cells are walls, and every cell left is served.
            flat = pb.with_outage_bits().ravel()
            work = 0
            _, expanded = _volume.volume_dijkstra_fifo(
                pb.space(flat, self.res), self.serving, self.costs, (pb.p_src, p_dst, marks, n_targets),
                1.0 if math.isinf(alpha) else float(alpha), self.corner_cutting, (self.g, self.parent),
            )  # fmt: skip
        else:
            flat = pb.cls.ravel()
            per_m = np.ones(pb.cls.shape)
            if self.weight is not None:
                per_m[1:-1, 1:-1, 1:-1] = np.moveaxis(self.weight, 2, 0)
            elif not math.isinf(alpha):
                per_m[1:-1, 1:-1, 1:-1] = np.where(pb.outage, alpha, 1.0)
            work = per_m.nbytes
            _, expanded = _volume.volume_search(
                pb.space(flat, self.res), per_m.ravel(), self.serving, self.costs, (pb.p_src, p_dst, marks, n_targets),
                algorithm == "astar", self.corner_cutting, (self.g, self.parent),
            )  # fmt: skip
        self.expanded = int(expanded)
        self.work_bytes = flat.nbytes + work + self.serving.nbytes + self.g.nbytes + self.parent.nbytes

    def node(self, cell) -> int:
        return self.pb.node(cell)

    @property
    def n_nodes(self) -> int:
        return int(self.pb.cls.size)

    def result(self, dst) -> SearchResult:
        """The path to `dst` the search found; NoPathError if it reached none."""
        pb = self.pb
        p_dst = pb.node(dst)
        if not math.isfinite(self.g[p_dst]):
            if pb.obstacles is not None and pb.obstacles.mask[tuple(dst)]:
                raise blocked_endpoint("destination", dst, pb.obstacles)
            # The search ran out of nodes before reaching `dst`: the finite costs are what the source reaches.
            raise pb.no_path(dst, np.isfinite(self.g), self.corner_cutting)
        nodes = _kernel.trace_back(self.parent, _volume.offsets(pb.moves, pb.cls.shape), pb.p_src, p_dst)
        return SearchResult(
            cells=pb.cells(nodes),
            cost=float(self.g[p_dst]),
            expanded=self.expanded,
            heap_bytes=0,
            work_bytes=self.work_bytes,
        )


def _between(lo: float, hi: float) -> str:
    """The allowed altitudes in words: "at most 120 m" (a ceiling), "at least 30 m" (a floor), or both."""
    if math.isinf(lo):
        return f"at most {hi:g} m (the ceiling)"
    if math.isinf(hi):
        return f"at least {lo:g} m (the floor)"
    return f"{lo:g} to {hi:g} m (the floor and the ceiling)"


def _no_path(src, dst, corner_cutting: bool) -> NoPathError:
    return NoPathError(
        f"no path from {src} to {dst}: every path crosses outage or leaves the allowed altitudes"
        + ("" if corner_cutting else " or cuts a corner of outage")
        + "."
    )


def volume_front(
    qv: QualityVolume, source, destination, *, rules: FlightRules, budget: SearchBudget | None = None,
    max_length_m: float = math.inf,
) -> LabelPaths:  # fmt: skip
    """One path per point of the Pareto front of (length, expected outage distance) through `qv`, by BOA*.

    Lengths are 3-D (the Euclidean steps of `VolumeRun`), outage distances
    follow the half-step rule with each cell's outage probability (a soft
    volume, :meth:`QualityVolume.from_probability`) or 0 and 1 (a binary
    one): the cost of a path at alpha in the additive model is its length
    plus alpha - 1 times its second cost, so the optimum at every alpha is a
    point of this front. The moves are those of `rules` (corner cutting,
    neighbours, vertical mode, altitude limits), none into a blocked cell or
    past one in its box, and climbs, descents and handovers carry no cost of
    their own here. With `max_length_m` (m) the result is the part of the
    front within that length, found by a search that drops every label that
    cannot meet it (no path when none does). See :func:`skyroute.pareto`,
    which adds the metrics and checks the rules. The paths of the result are
    cells ``(i, j, k)``.
    """
    corner_cutting = rules.corner_cutting
    pb = _problem(
        qv, source, [destination], rules=rules, walls_in_outage=False, what="a front search over a volume",
        bytes_per_cell=_FRONT_BYTES_PER_CELL,
    )  # fmt: skip
    res = float(qv.resolution_m)
    # Each node's outage probability (0 or 1 on a binary volume; 0 on the padding, never entered).
    padded = np.zeros(pb.cls.shape)
    p = qv.outage if qv.outage_probability is None else qv.outage_probability
    padded[1:-1, 1:-1, 1:-1] = np.moveaxis(p, 2, 0)
    prob = padded.ravel()
    # h2: the least outage distance to the destination, by Dijkstra from it (the moves are symmetric).
    h2 = np.full(pb.cls.size, np.inf)
    _volume.volume_search(
        pb.space(pb.cls.ravel().copy(), res), prob, np.full(1, -1, dtype=np.int32), (0.0, 0.0, 0.0),
        (pb.p_dst, -1, _NO_TARGETS, 0), False, bool(corner_cutting), (h2, np.zeros(pb.cls.size, dtype=np.int8)),
    )  # fmt: skip
    if not math.isfinite(h2[pb.p_src]):
        raise _front_no_path(pb, res, bool(corner_cutting))
    search = _FrontSearch(pb, res, bool(corner_cutting), prob, h2, float(max_length_m))
    _drive([search], budget)  # type: ignore[list-item]
    found = [(float(search.lg1[e]), float(search.lg2[e]), int(e)) for e in search.sols[: search.state[2]]]
    return LabelPaths(
        paths=[pb.cells(_labels.label_path(search.lnode, search.lparent, e)) for _, _, e in _nondominated(found)],
        labels=int(search.state[0]),
        kept=int(search.state[3]),
        peak_open=search.peak_open,
        memory_bytes=search.used() + search.cls.nbytes,
    )


def _front_no_path(pb: _Problem, res: float, corner_cutting: bool) -> NoPathError:
    """The refusal of a front search whose destination is out of the source's reach (what the source reaches, named)."""
    if not pb.boxed:
        return _no_path(pb.src, pb.dst, corner_cutting)
    g = np.full(pb.cls.size, np.inf)
    _volume.volume_search(
        pb.space(pb.cls.ravel().copy(), res), np.ones(pb.cls.size), np.full(1, -1, dtype=np.int32), (0.0, 0.0, 0.0),
        (pb.p_src, -1, _NO_TARGETS, 0), False, corner_cutting, (g, np.zeros(pb.cls.size, dtype=np.int8)),
    )  # fmt: skip
    return pb.no_path(pb.dst, np.isfinite(g), corner_cutting)


# The front search's arrays per cell: class (1), outage probability (8), h2 (8), least second cost expanded (8).
_FRONT_BYTES_PER_CELL = 25


def _nondominated(found: list[tuple[float, float, int]]) -> list[tuple[float, float, int]]:
    """The points of `found` (length, outage, label) that no other dominates beyond `BOUND_SLACK`, by length.

    The search's float sums may order two paths of equal length by their last
    bits; this drops the one that is then dominated, and repeats of a point.
    """
    eps = BOUND_SLACK
    found = sorted(found)
    kept: list[tuple[float, float, int]] = []
    for length, outage, e in found:
        # Another point no worse in both (within the slack) and better in one beyond it, or a repeat of a kept one.
        dominated = any(
            lo <= length + eps and oo <= outage + eps and (lo < length - eps or oo < outage - eps)
            for lo, oo, _ in found
        )
        repeat = any(abs(lo - length) <= eps and abs(oo - outage) <= eps for lo, oo, _ in kept)
        if not (dominated or repeat):
            kept.append((length, outage, e))
    return kept


class _FrontSearch:
    """The state of one BOA* over a volume, run in rounds by `._drive` within a budget."""

    def __init__(
        self, pb: _Problem, res: float, corner_cutting: bool, prob: np.ndarray, h2: np.ndarray, max_length_m: float
    ):
        self.cls = pb.cls.ravel()
        self.args = (pb.space(self.cls, res), pb.p_dst, corner_cutting, prob, max_length_m, h2)
        self.n_moves = int(pb.moves.shape[0])
        self.h2 = h2
        self.extra_bytes = h2.nbytes + prob.nbytes
        self._start(self.cls.size, pb.p_src, 0.0, -float(h2[pb.p_src]))
        self.status = _volume_front.PAUSE

    def _start(self, n_nodes: int, src: int, f1: float, f2: float) -> None:
        """The label arrays, the heap and the counters, with the source's label (label 0) as the one open label."""
        self.g2min = np.full(n_nodes, np.inf)
        cap = 4096
        self.lnode, self.lparent = np.empty(cap, dtype=np.int64), np.empty(cap, dtype=np.int64)
        self.lg1, self.lg2 = np.empty(cap), np.empty(cap)
        self.hk, self.hf, self.hs = np.empty(cap), np.empty(cap), np.empty(cap, dtype=np.int64)
        self.sols = np.empty(64, dtype=np.int64)
        self.lnode[0], self.lparent[0], self.lg1[0], self.lg2[0] = src, -1, 0.0, 0.0
        self.hk[0], self.hf[0], self.hs[0] = f1, f2, 0
        self.state = np.array([1, 1, 0, 0], dtype=np.int64)  # labels, heap size, solutions, expanded
        self.peak_open = 1
        self.done = False

    def used(self) -> int:
        """Bytes held: the label, heap and solution arrays, and `extra_bytes` (what the search reads besides)."""
        arrays = (self.lnode, self.lparent, self.lg1, self.lg2, self.hk, self.hf, self.hs, self.sols, self.g2min)
        return sum(a.nbytes for a in arrays) + self.extra_bytes

    def chunk(self, max_pops: int = PAUSE_POPS) -> None:
        self.status = _volume_front.front_run(
            *self.args, self.g2min, (self.lnode, self.lparent, self.lg1, self.lg2), (self.hk, self.hf, self.hs),
            self.sols, self.state, max_pops,
        )  # fmt: skip
        self.peak_open = max(self.peak_open, int(self.state[1]))
        self.done = self.status not in (_volume_front.PAUSE, _volume_front.GROW)

    def _full(self) -> tuple[bool, bool, bool]:
        """Which of the labels, the heap and the solutions have no room for one more expansion."""
        n_moves = self.n_moves
        labels, size, sols = (int(v) for v in self.state[:3])
        return labels + n_moves > self.lnode.size, size + n_moves > self.hk.size, sols + 1 > self.sols.size

    def grow_bytes(self) -> int:
        labels, heap, sols = self._full()
        label_arrays, heap_arrays = (self.lnode, self.lparent, self.lg1, self.lg2), (self.hk, self.hf, self.hs)
        return 2 * (
            labels * sum(a.nbytes for a in label_arrays)
            + heap * sum(a.nbytes for a in heap_arrays)
            + sols * self.sols.nbytes
        )

    def grow(self) -> None:
        labels, heap, sols = self._full()
        if labels:
            n = 2 * self.lnode.size
            if n > _MAX_LABELS:
                raise SearchLimitError("the label search stopped at the largest number of labels it can count.")
            self.lnode, self.lparent = _grown(self.lnode, n), _grown(self.lparent, n)
            self.lg1, self.lg2 = _grown(self.lg1, n), _grown(self.lg2, n)
        if heap:
            n = 2 * self.hk.size
            self.hk, self.hf, self.hs = _grown(self.hk, n), _grown(self.hf, n), _grown(self.hs, n)
        if sols:
            self.sols = _grown(self.sols, 2 * self.sols.size)


def _node(cell: tuple[int, int, int], shape: tuple[int, int, int]) -> int:
    i, j, k = cell
    return ((k + 1) * shape[1] + (i + 1)) * shape[2] + (j + 1)
