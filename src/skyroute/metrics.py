"""Path metrics (paper section 2.4, and their time-based counterparts).

For a path ``p = <u_0 ... u_K>`` on a quality map:

- ``length_m``: the sum of step lengths;
- ``qor_pct`` (eq. 5): the share of the K + 1 visited states in outage;
- ``qods`` (eq. 6): the lengths, in states, of the maximal runs of outage
  states, and ``max_qod`` the largest;
- at a constant speed V (eq. 3), each step split at its midpoint and each half
  counted with the state it belongs to: ``outage_m``, ``outage_s``, the longest
  contiguous outage ``max_qod_s``, and ``flight_s``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ._checks import parse_alpha
from .config import DEFAULT_SPEED_MPS
from .errors import InvalidInputError
from .grid import Grid
from .qmap import QualityMap
from .volume import QualityVolume

__all__ = ["DEFAULT_SPEED_MPS", "Trajectory", "build_trajectory", "check_speed", "evaluate", "path_metrics"]


@dataclass(frozen=True, eq=False)
class Trajectory:
    """A path on a quality map with its metrics and the inputs that produced it.

    Attributes
    ----------
    cells : ndarray of int64, shape (K + 1, 2)
        Visited cells ``(i, j)``, source first.
    waypoints_m : ndarray of float64, shape (K + 1, 2)
        Cell centres ``(x, y)`` in metres of the map frame.
    length_m : float
        Path length, metres.
    qor_pct : float
        Quality outage ratio, percent of visited states (eq. 5).
    qods : tuple of int
        Quality outage durations in states (eq. 6), in flight order.
    max_qod : int
        Longest outage run in states, 0 without outage.
    outage_m, outage_s : float
        Distance and time flown in outage (half-step rule), metres and seconds.
    max_qod_s : float
        Longest contiguous time in outage, seconds.
    flight_s : float
        Flight time at `speed_mps`, seconds.
    cost : float
        The model's objective (see :class:`skyroute.search.SearchResult`);
        for :func:`evaluate`, the additive cost at the given alpha.
    expanded : int
        Nodes the search closed (0 for an evaluated path).
    source, destination : tuple of int
    alpha : float
        The biasing factor planned with (1 for a bounded plan or a front point).
    algorithm : str or None
        ``"dijkstra"`` or ``"astar"``; ``"boa*"`` for a path of the label
        searches (a ``max_*`` bound of :func:`skyroute.plan`, or
        :func:`skyroute.pareto`); None for a path that was evaluated, not planned.
    model : str
        ``"additive"`` or ``"paper"`` (see :func:`skyroute.plan`);
        ``"constrained"`` for the shortest path under a ``max_*`` bound,
        ``"pareto"`` for a point of the Pareto front.
    corner_cutting : bool
    speed_mps : float
    climb_m, descent_m : float
        Metres climbed and descended (a path through a volume; 0 in 2-D).
    handovers : int or None
        Changes of serving cell between consecutive states, where the map
        knows the serving cells; `handover_rate_per_km` the same per km flown.
    expected_outage_m, expected_outage_s : float or None
        Expected outage distance and time under shadow fading, where the map
        keeps outage probabilities: each step's halves weighted by their
        cells' probabilities.
    """

    cells: np.ndarray
    waypoints_m: np.ndarray
    length_m: float
    qor_pct: float
    qods: tuple[int, ...]
    max_qod: int
    outage_m: float
    outage_s: float
    max_qod_s: float
    flight_s: float
    cost: float
    expanded: int
    source: tuple[int, int]
    destination: tuple[int, int]
    alpha: float
    algorithm: str | None
    model: str
    corner_cutting: bool
    speed_mps: float
    extra: dict = field(default_factory=dict)
    climb_m: float = 0.0
    descent_m: float = 0.0
    handovers: int | None = None
    handover_rate_per_km: float | None = None
    expected_outage_m: float | None = None
    expected_outage_s: float | None = None

    def __repr__(self) -> str:
        """One line: length, states, QOR, the model and the search (not the arrays of cells and waypoints)."""
        alpha = "inf" if math.isinf(self.alpha) else f"{self.alpha:g}"
        return (
            f"Trajectory({self.length_m:.1f} m, {self.n_states} states, QOR {self.qor_pct:.2f} %, "
            f"model {self.model!r}, algorithm {self.algorithm!r}, alpha {alpha}, "
            f"{tuple(int(v) for v in self.source)} -> {tuple(int(v) for v in self.destination)})"
        )

    @property
    def n_states(self) -> int:
        """K + 1, the number of visited states."""
        return int(self.cells.shape[0])

    def metrics(self) -> dict:
        """The scalar metrics (``alpha = inf`` kept as ``math.inf``; the 3-D and handover ones where they apply)."""
        out: dict[str, float | int | None] = {
            "length_m": self.length_m,
            "qor_pct": self.qor_pct,
            "max_qod": self.max_qod,
            "outage_m": self.outage_m,
            "outage_s": self.outage_s,
            "max_qod_s": self.max_qod_s,
            "flight_s": self.flight_s,
            "cost": self.cost,
            "expanded": self.expanded,
        }
        if self.cells.shape[1] == 3:
            out["climb_m"], out["descent_m"] = self.climb_m, self.descent_m
        if self.handovers is not None:
            out["handovers"], out["handover_rate_per_km"] = self.handovers, self.handover_rate_per_km
        if self.expected_outage_m is not None:
            out["expected_outage_m"], out["expected_outage_s"] = self.expected_outage_m, self.expected_outage_s
        return out

    def to_dict(self) -> dict:
        """A JSON-ready description: inputs, metrics and the path itself."""
        alpha = "inf" if math.isinf(self.alpha) else self.alpha
        return {
            "inputs": {
                "source": list(self.source),
                "destination": list(self.destination),
                "alpha": alpha,
                "algorithm": self.algorithm,
                "model": self.model,
                "corner_cutting": self.corner_cutting,
                "speed_mps": self.speed_mps,
            },
            "metrics": {**self.metrics(), "qods": list(self.qods), "n_states": self.n_states},
            "cells": self.cells.tolist(),
            "waypoints_m": self.waypoints_m.tolist(),
        }


def path_metrics(outage: np.ndarray, step_m: np.ndarray, speed_mps: float) -> dict:
    """Metrics of a path from its per-state outage flags and step lengths.

    Parameters
    ----------
    outage : ndarray of bool, shape (K + 1,)
        ``L_k`` of eq. 5.
    step_m : ndarray of float, shape (K,)
        Length of each step, metres.
    speed_mps : float
        Constant flight speed, m/s.

    Examples
    --------
    The worked example of ``docs/planning.md``: three states, the middle one in
    outage, 10 m steps.

    >>> import numpy as np
    >>> m = path_metrics(np.array([False, True, False]), np.array([10.0, 10.0]), 10.0)
    >>> round(m["qor_pct"], 2), m["qods"], m["outage_m"], m["max_qod_s"]
    (33.33, (1,), 10.0, 1.0)
    """
    flags = outage.astype(np.int8)
    # Maximal runs of outage states: starts where a 0 -> 1 edge is, ends at 1 -> 0.
    edges = np.diff(np.concatenate(([0], flags, [0])))
    starts = np.flatnonzero(edges == 1)
    ends = np.flatnonzero(edges == -1)  # one past the last state of the run
    qods = tuple(int(v) for v in ends - starts)
    half = 0.5 * step_m
    # Outage distance of each state: the half steps on either side of it.
    per_state = np.zeros(flags.size)
    per_state[1:] += half
    per_state[:-1] += half
    per_state *= flags
    run_m = [float(per_state[a:b].sum()) for a, b in zip(starts, ends, strict=True)]
    length_m = float(step_m.sum())
    outage_m = float(per_state.sum())
    return {
        "length_m": length_m,
        "qor_pct": 100.0 * float(flags.sum()) / flags.size,
        "qods": qods,
        "max_qod": max(qods, default=0),
        "outage_m": outage_m,
        "outage_s": outage_m / speed_mps,
        "max_qod_s": max(run_m, default=0.0) / speed_mps,
        "flight_s": length_m / speed_mps,
    }


def check_speed(speed_mps) -> float:
    """Return `speed_mps` as a positive finite float, or raise."""
    try:
        speed = float(speed_mps)
    except (TypeError, ValueError):
        raise InvalidInputError(f"the speed must be a number of m/s, got {speed_mps!r}.") from None
    if not (math.isfinite(speed) and speed > 0):
        raise InvalidInputError(f"the speed must be a positive number of m/s, got {speed_mps!r}.")
    return speed


def _check_path(qm: QualityMap, cells) -> np.ndarray:
    try:
        path = np.asarray(cells, dtype=np.float64)
    except (TypeError, ValueError):
        raise InvalidInputError("a path must be a sequence of (i, j) cells.") from None
    if path.ndim != 2 or path.shape[1] != 2 or path.shape[0] == 0:
        raise InvalidInputError(f"a path must be a (K + 1) x 2 array of cells, got shape {path.shape}.")
    if not np.all(path == np.round(path)):
        raise InvalidInputError("a path's cells must be integers.")
    path = path.astype(np.int64)
    n, m = qm.shape
    inside = (path[:, 0] >= 0) & (path[:, 0] < n) & (path[:, 1] >= 0) & (path[:, 1] < m)
    if not inside.all():
        k = int(np.flatnonzero(~inside)[0])
        raise InvalidInputError(f"state {k} of the path, {tuple(path[k])}, is outside the map.")
    moves = np.abs(np.diff(path, axis=0))
    bad = (moves.max(axis=1, initial=0) != 1) if moves.size else np.zeros(0, bool)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise InvalidInputError(
            f"the path is not connected: state {k} {tuple(path[k])} and state {k + 1} "
            f"{tuple(path[k + 1])} are not neighbours."
        )
    return path


def evaluate(qm: QualityMap, cells, *, speed_mps: float = DEFAULT_SPEED_MPS, alpha=1.0) -> Trajectory:
    """Metrics of any path on `qm`, so that paths from elsewhere can be compared.

    Parameters
    ----------
    qm : QualityMap
    cells : array_like of int, shape (K + 1, 2)
        Consecutive cells must be one of the 8 moves apart.
    speed_mps : float, optional
        Constant flight speed for the time metrics, m/s.
    alpha : float or "inf", optional
        Biasing factor for the reported additive cost ``L + (alpha - 1) L_out``.

    Returns
    -------
    Trajectory
        With ``algorithm=None`` and ``expanded=0``.

    Examples
    --------
    >>> import numpy as np
    >>> qm = QualityMap.from_outage(np.array([[False], [True], [False]]), resolution_m=10.0)
    >>> t = evaluate(qm, [(0, 0), (1, 0), (2, 0)], alpha=3)
    >>> t.length_m, t.outage_m, t.outage_s, t.cost
    (20.0, 10.0, 1.0, 40.0)
    """
    alpha = parse_alpha(alpha)
    speed = check_speed(speed_mps)
    path = _check_path(qm, cells)
    return build_trajectory(
        qm,
        path,
        speed_mps=speed,
        alpha=alpha,
        cost=None,
        expanded=0,
        algorithm=None,
        model="additive",
        corner_cutting=True,
    )


def build_trajectory(qm: Grid, path, *, speed_mps, alpha, cost, expanded, algorithm, model, corner_cutting, extra=None):
    """Assemble a :class:`Trajectory` for a validated path (cells as int64 K+1 x 2)."""
    steps = np.diff(path, axis=0)
    diagonal = (steps[:, 0] != 0) & (steps[:, 1] != 0)
    step_m = np.where(diagonal, math.sqrt(2.0), 1.0) * qm.resolution_m
    x0, y0 = qm.origin_m
    waypoints = np.column_stack([x0 + (path[:, 0] + 0.5) * qm.resolution_m, y0 + (path[:, 1] + 0.5) * qm.resolution_m])
    inputs = dict(speed_mps=speed_mps, alpha=alpha, cost=cost, expanded=expanded, algorithm=algorithm, model=model,
                  corner_cutting=corner_cutting, extra=extra)  # fmt: skip
    return _assemble(qm, path, waypoints, step_m, qm.outage[path[:, 0], path[:, 1]], inputs)


def build_volume_trajectory(
    qv: QualityVolume, path, *, speed_mps, alpha, cost, expanded, algorithm, corner_cutting, extra=None,
    model="additive",
):  # fmt: skip
    """Assemble a :class:`Trajectory` for a path of cells ``(i, j, k)`` through a :class:`~skyroute.QualityVolume`.

    Steps are the Euclidean distances between cell centres (the layers'
    altitudes for z); outage follows the half-step rule along them.
    """
    i, j, k = path[:, 0], path[:, 1], path[:, 2]
    x0, y0 = qv.origin_m
    z = qv.altitudes_m[k]
    waypoints = np.column_stack([x0 + (i + 0.5) * qv.resolution_m, y0 + (j + 0.5) * qv.resolution_m, z])
    step_m = np.sqrt((np.diff(waypoints, axis=0) ** 2).sum(axis=1))
    dz = np.diff(z)
    inputs = dict(speed_mps=speed_mps, alpha=alpha, cost=cost, expanded=expanded, algorithm=algorithm, model=model,
                  corner_cutting=corner_cutting, extra=extra)  # fmt: skip
    climbed = (float(np.clip(dz, 0.0, None).sum()), float(np.clip(-dz, 0.0, None).sum()))
    return _assemble(qv, path, waypoints, step_m, qv.outage[i, j, k], inputs, climbed)


def _assemble(
    grid: Grid, path, waypoints, step_m, outage, inputs: dict, climbed: tuple[float, float] = (0.0, 0.0)
) -> Trajectory:
    """The :class:`Trajectory` of a path on a map or a volume (`grid`), from its steps and outage flags.

    `inputs` are the keywords of :func:`build_trajectory` that describe how
    the path was found; `climbed` the metres climbed and descended.
    """
    m = path_metrics(outage, step_m, inputs["speed_mps"])
    cost, alpha = inputs["cost"], inputs["alpha"]
    if cost is None:
        cost = m["length_m"] if m["outage_m"] == 0 else m["length_m"] + (alpha - 1.0) * m["outage_m"]
    expected = _expected_outage(grid.outage_probability, path, step_m, inputs["speed_mps"])
    handovers, rate = _handovers(grid.serving_cell, path, m["length_m"])
    return Trajectory(
        cells=path,
        waypoints_m=waypoints,
        cost=float(cost),
        expanded=int(inputs["expanded"]),
        source=tuple(int(v) for v in path[0]),  # type: ignore[arg-type]
        destination=tuple(int(v) for v in path[-1]),  # type: ignore[arg-type]
        alpha=float(alpha),
        algorithm=inputs["algorithm"],
        model=inputs["model"],
        corner_cutting=bool(inputs["corner_cutting"]),
        speed_mps=float(inputs["speed_mps"]),
        extra=dict(inputs["extra"] or {}),
        climb_m=climbed[0],
        descent_m=climbed[1],
        handovers=handovers,
        handover_rate_per_km=rate,
        expected_outage_m=expected[0],
        expected_outage_s=expected[1],
        **m,
    )


def _expected_outage(probability, path, step_m, speed_mps) -> tuple[float | None, float | None]:
    """Expected outage metres and seconds of a path (half-step rule, halves weighted by probability)."""
    if probability is None:
        return None, None
    p = probability[tuple(path.T)]
    metres = float((0.5 * step_m * (p[:-1] + p[1:])).sum()) if len(p) > 1 else 0.0
    return metres, metres / speed_mps


def _handovers(serving, path, length_m: float) -> tuple[int | None, float | None]:
    """Changes of serving cell between consecutive states (where both are known), and per km flown."""
    if serving is None:
        return None, None
    s = serving[tuple(path.T)]
    count = int(((s[1:] != s[:-1]) & (s[1:] >= 0) & (s[:-1] >= 0)).sum())
    return count, (count / (length_m / 1000.0) if length_m > 0 else 0.0)
