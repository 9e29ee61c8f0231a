"""From grid states to the waypoints a pilot flies: turns only, or a pulled string.

A grid path of K + 1 states is a polyline through cell centres. Its
waypoints are the states where the heading changes (the same polyline,
fewer points). :func:`smooth` goes further and pulls the string: from each
kept turn it jumps to the farthest later turn that a straight leg reaches
without touching a cell the plan may not enter and without flying more
outage than the grid path does between the two (looking `SMOOTH_LOOKAHEAD`
turns past the last one reached, so that a blocked leg does not end the
search). It keeps at most as many waypoints as the turns. So the smoothed
polyline never enters a forbidden cell, and its outage (:func:`flown_outage_m`)
is at most the grid path's.

Outage along any polyline is measured one way (:func:`sample_polyline`):
each leg is cut where it crosses a cell edge, so that every piece lies in
one cell, and the pieces are cut further to a quarter cell or less; a piece
counts as outage when its cell is. This is the exact length flown over
outage cells. On a grid step the one edge crossed is at the step's middle,
so on the grid polyline it is the half-step rule of ``docs/planning.md``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..qmap import QualityMap
from ._lineofsight import segment_clear

__all__ = ["Samples", "sample_polyline", "samples_on", "flown_outage_m", "turns", "smooth", "outage_stretches"]


@dataclass(frozen=True, eq=False)
class Samples:
    """Pieces of a polyline, each inside one cell.

    Midpoints ``x_m``, ``y_m``; lengths ``length_m``; where each starts along
    the polyline ``start_m``; its leg ``leg`` and the midpoint's fraction of
    that leg ``frac``.
    """

    x_m: np.ndarray
    y_m: np.ndarray
    length_m: np.ndarray
    start_m: np.ndarray
    leg: np.ndarray
    frac: np.ndarray


# Edge crossings closer than this (a fraction of the leg) are one: a leg through a cell's corner.
_SAME_CUT = 1e-12


def _leg_cuts(a: np.ndarray, b: np.ndarray, resolution_m: float, origin_m: tuple[float, float]) -> np.ndarray:
    """Fractions of the leg a -> b where it crosses a cell edge, with 0 and 1, sorted."""
    cuts = [np.array([0.0, 1.0])]
    for axis in (0, 1):
        d = b[axis] - a[axis]
        if d == 0.0:
            continue
        lo, hi = sorted((a[axis], b[axis]))
        k0 = np.floor((lo - origin_m[axis]) / resolution_m) + 1
        k1 = np.ceil((hi - origin_m[axis]) / resolution_m) - 1
        lines = origin_m[axis] + resolution_m * np.arange(k0, k1 + 1)
        cuts.append((lines - a[axis]) / d)
    t = np.unique(np.clip(np.concatenate(cuts), 0.0, 1.0))
    return t[np.concatenate(([True], np.diff(t) > _SAME_CUT))] if t.size > 2 else t


def sample_polyline(
    points_m: np.ndarray, spacing_m: float, resolution_m: float, origin_m: tuple[float, float] = (0.0, 0.0)
) -> Samples:
    """Cut each leg of `points_m` (``(K, 2)``, m) at the cell edges, then to pieces of at most `spacing_m`."""
    p = np.asarray(points_m, dtype=float)
    if p.shape[0] < 2:
        empty = np.zeros(0)
        return Samples(empty, empty, empty, empty, np.zeros(0, dtype=np.int64), empty)
    parts: list[tuple[np.ndarray, np.ndarray]] = []
    for k in range(p.shape[0] - 1):
        t = _leg_cuts(p[k], p[k + 1], resolution_m, origin_m)
        length = float(np.hypot(*(p[k + 1] - p[k])))
        span = np.diff(t)
        n = np.maximum(1, np.ceil(span * length / spacing_m)).astype(np.int64)
        start = np.repeat(t[:-1], n) + np.concatenate([np.arange(c) * (w / c) for c, w in zip(n, span, strict=True)])
        width = np.repeat(span / n, n)
        parts.append((start, width))
    legs = np.diff(p, axis=0)
    leg_m = np.hypot(legs[:, 0], legs[:, 1])
    leg_of = np.concatenate([np.full(s.size, k) for k, (s, _) in enumerate(parts)]).astype(np.int64)
    t0 = np.concatenate([s for s, _ in parts])
    w = np.concatenate([w for _, w in parts])
    frac = t0 + w / 2
    leg_start = np.concatenate(([0.0], np.cumsum(leg_m)[:-1]))
    return Samples(
        x_m=p[leg_of, 0] + frac * legs[leg_of, 0],
        y_m=p[leg_of, 1] + frac * legs[leg_of, 1],
        length_m=w * leg_m[leg_of],
        start_m=leg_start[leg_of] + t0 * leg_m[leg_of],
        leg=leg_of,
        frac=frac,
    )


def samples_on(qm: QualityMap, points_m: np.ndarray) -> Samples:
    """:func:`sample_polyline` on the grid of `qm`, pieces of at most a quarter cell."""
    return sample_polyline(points_m, qm.resolution_m / 4.0, qm.resolution_m, qm.origin_m)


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


def flown_outage_m(qm: QualityMap, points_m: np.ndarray) -> float:
    """Metres of the polyline `points_m` flown over outage cells of `qm` (exact; see the module's text)."""
    samples = samples_on(qm, points_m)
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
    # Grid outage between states, cumulative, measured as any leg's is (exactly the half-step rule).
    per_leg = np.zeros(c.shape[0])
    if c.shape[0] > 1:
        samples = samples_on(qm, centres)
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
            if _leg_allowed(qm, c, centres, blocked, a, b, grid_outage[b] - grid_outage[a]):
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


def _leg_allowed(qm, cells, centres, blocked, a, b, grid_outage_m) -> bool:
    if not segment_clear(blocked, cells[a, 0] + 0.5, cells[a, 1] + 0.5, cells[b, 0] + 0.5, cells[b, 1] + 0.5):
        return False
    # A slack of a nanometre a metre: sums of the same pieces in another order differ in the last bits.
    return flown_outage_m(qm, centres[[a, b]]) <= grid_outage_m + 1e-9 * max(1.0, grid_outage_m)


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
