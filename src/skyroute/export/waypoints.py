"""From grid states to the waypoints a pilot flies: turns only, or a pulled string.

A grid path of K + 1 states is a polyline through cell centres. Its
waypoints are the states where the heading changes (the same polyline,
fewer points). :func:`smooth` goes further and pulls the string: from each
kept turn it jumps to the farthest later turn that a straight leg reaches
without touching a cell the plan may not enter and without flying more
outage than the grid path does between the two (looking `SMOOTH_LOOKAHEAD`
turns past the last one reached, so that a blocked leg does not end the
search). It keeps at most as many waypoints as the turns. So the smoothed polyline
never enters a forbidden cell, and its outage, sampled at a quarter cell or
finer (:func:`flown_outage_m`), is at most the grid path's.

Outage along any polyline is measured one way (:func:`sample_polyline`):
each leg is cut into an even number of equal pieces no longer than the
spacing, and each piece counts as outage when the cell under its midpoint
is. On a grid step the first half of the pieces lies in the first cell and
the second half in the next, so on the grid polyline this is the half-step
rule of ``docs/planning.md`` exactly.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..qmap import QualityMap
from ._lineofsight import segment_clear

__all__ = ["Samples", "sample_polyline", "flown_outage_m", "turns", "smooth", "outage_stretches"]


@dataclass(frozen=True, eq=False)
class Samples:
    """Pieces of a polyline: midpoints ``x_m``, ``y_m``, lengths, where each starts (arc length) and its leg."""

    x_m: np.ndarray
    y_m: np.ndarray
    length_m: np.ndarray
    start_m: np.ndarray
    leg: np.ndarray


def sample_polyline(points_m: np.ndarray, spacing_m: float) -> Samples:
    """Cut each leg of `points_m` (``(K, 2)``, metres) into an even number of pieces of at most `spacing_m`."""
    p = np.asarray(points_m, dtype=float)
    legs = np.diff(p, axis=0)
    leg_m = np.hypot(legs[:, 0], legs[:, 1])
    pieces = 2 * np.maximum(1, np.ceil(leg_m / (2.0 * spacing_m))).astype(np.int64)
    leg_of = np.repeat(np.arange(legs.shape[0]), pieces)
    first = np.concatenate(([0], np.cumsum(pieces)[:-1]))
    k = np.arange(leg_of.size) - first[leg_of]
    frac = (k + 0.5) / pieces[leg_of]
    x = p[leg_of, 0] + frac * legs[leg_of, 0]
    y = p[leg_of, 1] + frac * legs[leg_of, 1]
    piece_m = leg_m[leg_of] / pieces[leg_of]
    leg_start = np.concatenate(([0.0], np.cumsum(leg_m)[:-1]))
    start = leg_start[leg_of] + k * piece_m
    return Samples(x, y, piece_m, start, leg_of)


def _cells_of(qm: QualityMap, x_m: np.ndarray, y_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    x0, y0 = qm.origin_m
    n, m = qm.shape
    i = np.clip(np.floor((x_m - x0) / qm.resolution_m).astype(np.int64), 0, n - 1)
    j = np.clip(np.floor((y_m - y0) / qm.resolution_m).astype(np.int64), 0, m - 1)
    return i, j


def outage_flags(qm: QualityMap, samples: Samples) -> np.ndarray:
    """Outage of the cell under each piece's midpoint."""
    i, j = _cells_of(qm, samples.x_m, samples.y_m)
    return qm.outage[i, j]


def flown_outage_m(qm: QualityMap, points_m: np.ndarray, spacing_m: float | None = None) -> float:
    """Metres of the polyline `points_m` flown over outage cells, sampled at `spacing_m` (default: a quarter cell)."""
    samples = sample_polyline(points_m, spacing_m or qm.resolution_m / 4.0)
    return float(samples.length_m[outage_flags(qm, samples)].sum())


def turns(cells: np.ndarray) -> np.ndarray:
    """Indices of the states to keep as waypoints: the ends and every change of heading."""
    c = np.asarray(cells, dtype=np.int64)
    if c.shape[0] <= 2:
        return np.arange(c.shape[0])
    step = np.diff(c, axis=0)
    change = np.any(step[1:] != step[:-1], axis=1)
    return np.concatenate(([0], np.flatnonzero(change) + 1, [c.shape[0] - 1]))


#: Turns tried past the last one a leg reached before the pulled string settles for that one.
SMOOTH_LOOKAHEAD = 32


def smooth(qm: QualityMap, cells: np.ndarray, blocked: np.ndarray) -> np.ndarray:
    """Indices of the states a pulled string keeps (see the module's text).

    Parameters
    ----------
    qm : QualityMap
    cells : ndarray of int, shape (K + 1, 2)
        The grid path.
    blocked : ndarray of bool, shape (N, M)
        Cells the plan may not enter (outage cells for ``alpha = inf``).
    """
    c = np.asarray(cells, dtype=np.int64)
    centres = np.column_stack(
        [qm.origin_m[0] + (c[:, 0] + 0.5) * qm.resolution_m, qm.origin_m[1] + (c[:, 1] + 0.5) * qm.resolution_m]
    )
    spacing = qm.resolution_m / 4.0
    # Grid outage between states, cumulative, by the same sampling (exactly the half-step rule).
    per_leg = np.zeros(c.shape[0])
    if c.shape[0] > 1:
        samples = sample_polyline(centres, spacing)
        flags = outage_flags(qm, samples)
        per_leg[1:] = np.bincount(samples.leg, weights=samples.length_m * flags, minlength=c.shape[0] - 1)
    grid_outage = np.cumsum(per_leg)
    # Legs join turns of the grid path: two consecutive turns are joined by the grid path itself, so
    # the pulled string never has more waypoints than the turns.
    corners = turns(c)
    keep = [0]
    p = 0
    while p < corners.size - 1:
        best, misses = p + 1, 0
        for q in range(p + 2, corners.size):
            a, b = corners[p], corners[q]
            if _leg_allowed(qm, c, centres, blocked, a, b, grid_outage[b] - grid_outage[a], spacing):
                best, misses = q, 0
            else:
                misses += 1
                if misses == SMOOTH_LOOKAHEAD:
                    break
        keep.append(int(corners[best]))
        p = best
    return np.array(keep, dtype=np.int64)


def _leg_lengths(points: np.ndarray) -> np.ndarray:
    d = np.diff(points, axis=0)
    return np.hypot(d[:, 0], d[:, 1])


def _leg_allowed(qm, cells, centres, blocked, a, b, grid_outage_m, spacing) -> bool:
    if not segment_clear(blocked, cells[a, 0] + 0.5, cells[a, 1] + 0.5, cells[b, 0] + 0.5, cells[b, 1] + 0.5):
        return False
    leg = centres[[a, b]]
    # A slack of a nanometre a metre: sums of the same pieces in another order differ in the last bits.
    return flown_outage_m(qm, leg, spacing) <= grid_outage_m + 1e-9 * max(1.0, grid_outage_m)


def outage_stretches(points_m: np.ndarray, samples: Samples, flags: np.ndarray) -> list[np.ndarray]:
    """The parts of the polyline flown in outage, each as a ``(K, 2)`` polyline in metres."""
    p = np.asarray(points_m, dtype=float)
    if not flags.any():
        return []
    arc = np.concatenate(([0.0], np.cumsum(_leg_lengths(p))))
    f = flags.astype(np.int8)
    edges = np.diff(np.concatenate(([0], f, [0])))
    starts = np.flatnonzero(edges == 1)
    ends = np.flatnonzero(edges == -1) - 1
    out = []
    for s, e in zip(starts, ends, strict=True):
        a_m = samples.start_m[s]
        b_m = samples.start_m[e] + samples.length_m[e]
        inner = np.flatnonzero((arc > a_m) & (arc < b_m))
        pts = [_at(p, arc, a_m), *p[inner], _at(p, arc, b_m)]
        out.append(np.array(pts))
    return out


def _at(points: np.ndarray, arc: np.ndarray, s_m: float) -> np.ndarray:
    k = int(min(max(np.searchsorted(arc, s_m, side="right") - 1, 0), points.shape[0] - 2))
    span = arc[k + 1] - arc[k]
    t = 0.0 if span == 0 else (s_m - arc[k]) / span
    return points[k] + t * (points[k + 1] - points[k])


def polyline_length_m(points_m: np.ndarray) -> float:
    """Length of a polyline ``(K, 2)`` in metres."""
    return float(_leg_lengths(np.asarray(points_m, dtype=float)).sum()) if len(points_m) > 1 else 0.0
