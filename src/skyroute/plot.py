"""Figures: quality maps with paths, and metric curves.

matplotlib is imported lazily, with the non-interactive Agg backend, so that
importing skyroute stays fast and works without a display.

Every figure keeps its text apart and its markers whole: keys sit under the
axis labels (a fixed distance in points below the axes, whatever their
size), view limits are widened where a marker sits on the map's edge
(:func:`keep_markers_whole`), and labels of points are placed beside their
markers without overlap (:func:`place_labels`). A map's blocked cells are
hatched by kind and keyed, and each no-fly zone is outlined and named
(:func:`draw_map`, :func:`label_zones`), the names placed the same way.
"""

from __future__ import annotations

import io
import math
import os
import weakref
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ._atomic import write_bytes
from ._text import plural
from .metrics import Trajectory
from .qmap import QualityMap

__all__ = [
    "METRIC_CURVES",
    "PATH_COLOURS",
    "alpha_label",
    "BLOCKED_STYLES",
    "alphas_label",
    "blocked_outlines_m",
    "cell_rings",
    "choose_paths",
    "distinct_paths",
    "grid_label",
    "draw_map",
    "keep_markers_whole",
    "label_zones",
    "place_labels",
    "plot_antenna",
    "plot_focus_area",
    "plot_front",
    "plot_metric_curves",
    "plot_pair_panels",
    "plot_paths",
    "plot_radio_map",
    "readable",
    "save_figure",
    "sweep_paths_note",
]

# Served cells grey, outage cells black, as in the paper's Figs. 2-3.
_SERVED_GREY = 0.78
PATH_COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#17becf", "#e377c2", "#8c564b")
#: Points between the axes' bottom edge and a key under them: the tick labels and the axis label
#: (10 pt text, ticks 3.5 pt, pads 3.5 and 4 pt) take about 37 pt.
_UNDER_AXES_PT = 42.0
#: Height, in points, of one row of the map's key (7 pt text, no frame), and the gap under it.
_KEY_ROW_PT = 16.0
#: Source and destination markers of the map figures: style and size (points).
_SOURCE: dict[str, Any] = {"marker": "o", "color": "white", "mec": "black", "ms": 9}
_DESTINATION: dict[str, Any] = {"marker": "*", "color": "white", "mec": "black", "ms": 13}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def alpha_label(alpha: float) -> str:
    """``"inf"`` or the shortest decimal form of `alpha`."""
    return "inf" if math.isinf(alpha) else f"{alpha:g}"


def alphas_label(alphas: Sequence[float], among: Sequence[float] | None = None) -> str:
    """`alphas` in a few words: runs of three or more neighbours in `among` as ``"1.5 to 1.9"``.

    Examples
    --------
    >>> alphas_label([1.5, 1.6, 1.7, 3.0], among=[1.4, 1.5, 1.6, 1.7, 2.0, 3.0])
    '1.5 to 1.7, 3'
    >>> alphas_label([2.0, float("inf")])
    '2, inf'
    """
    order = sorted(set(among if among is not None else alphas))
    position = {a: n for n, a in enumerate(order)}
    runs: list[list[float]] = []
    for a in sorted(set(alphas)):
        if runs and position[a] == position[runs[-1][-1]] + 1:
            runs[-1].append(a)
        else:
            runs.append([a])
    words = []
    for run in runs:
        if len(run) >= 3:
            words.append(f"{alpha_label(run[0])} to {alpha_label(run[-1])}")
        else:
            words += [alpha_label(a) for a in run]
    return ", ".join(words)


def grid_label(alphas: Sequence[float]) -> str:
    """A grid of alphas in a few words: evenly spaced runs of four or more as ``"1 to 3 by 0.1"``.

    Examples
    --------
    >>> grid_label([1.0, 1.1, 1.2, 1.3, 5.0, 10.0, float("inf")])
    '1 to 1.3 by 0.1, 5, 10, inf'
    """
    values = sorted(set(alphas))
    words: list[str] = []
    k = 0
    while k < len(values):
        end = k
        if k + 3 < len(values) and math.isfinite(values[k + 1]):
            step = values[k + 1] - values[k]
            end = k + 1
            while end + 1 < len(values) and math.isfinite(values[end + 1]):
                if not math.isclose(values[end + 1] - values[end], step, rel_tol=1e-6, abs_tol=1e-9):
                    break
                end += 1
        if end - k >= 3:
            words.append(f"{alpha_label(values[k])} to {alpha_label(values[end])} by {step:.6g}")
            k = end + 1
        else:
            words.append(alpha_label(values[k]))
            k += 1
    return ", ".join(words)


def distinct_paths(trajectories: Sequence[Trajectory]) -> list[list[Trajectory]]:
    """The trajectories grouped by path (the same cells in the same order), by their least alpha.

    Two alphas that give the same path would draw one line exactly over the
    other; a figure draws each group once and names all its alphas.
    """
    groups: dict[bytes, list[Trajectory]] = {}
    for t in sorted(trajectories, key=lambda t: t.alpha):
        key = np.ascontiguousarray(t.cells).tobytes() + str(t.cells.shape).encode()
        groups.setdefault(key, []).append(t)
    return list(groups.values())


def choose_paths(groups: Sequence[list[Trajectory]], limit: int) -> list[list[Trajectory]]:
    """At most `limit` of the `groups` (from :func:`distinct_paths`): the first, the last, evenly between.

    The first holds the smallest alpha and the last the largest, so a
    figure of the chosen paths always spans the whole range swept.
    """
    if len(groups) <= limit:
        return list(groups)
    if limit < 2:
        return list(groups[:limit])
    picks = sorted({round(k * (len(groups) - 1) / (limit - 1)) for k in range(limit)})
    return [groups[k] for k in picks]


def sweep_paths_note(panels: Sequence[Sequence[Trajectory]], alphas: Sequence[float], limit: int) -> str:
    """The line under a sweep's path panels: which alphas they show, and how.

    `panels` are each panel's trajectories, `alphas` the alphas swept,
    `limit` the distinct paths a panel draws at most (:func:`choose_paths`).
    """
    swept = sorted(set(alphas))
    words = [f"one line per distinct path, named by the alphas that give it ({len(swept)} alphas swept: "
             f"{grid_label(swept)})"]  # fmt: skip
    if any(len(distinct_paths(trajs)) > limit for trajs in panels):
        words.append(
            f"a panel with more than {limit} distinct paths draws those of the smallest and the largest alpha "
            f"and {limit - 2} evenly between"
        )
    if any(len({t.alpha for t in trajs}) < len(swept) for trajs in panels):
        words.append("alphas without a path are not drawn")
    return "; ".join(words) + "; every run is in metrics.csv"


def _key_handles(qm: QualityMap, endpoints: bool) -> list:
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    share = 100 * qm.outage_share
    key: list[Any] = [
        Patch(facecolor=str(_SERVED_GREY), edgecolor="black", lw=0.5, label=f"served ({100 - share:.0f} %)"),
        Patch(facecolor="black", edgecolor="black", label=f"outage ({share:.0f} %)"),
    ]
    if endpoints:
        key += [
            Line2D([], [], ls="none", **{**_SOURCE, "ms": 7}, label="source"),
            Line2D([], [], ls="none", **{**_DESTINATION, "ms": 10}, label="destination"),
        ]
    return key


def _under_axes(ax, offset_pt: float):
    """A transform whose origin is `offset_pt` points under the axes' bottom edge (x in axes fractions)."""
    from matplotlib.transforms import ScaledTranslation

    return ax.transAxes + ScaledTranslation(0.0, -offset_pt / 72.0, ax.figure.dpi_scale_trans)


def _legend_under(ax, below_pt: float = _UNDER_AXES_PT) -> dict:
    """Legend options that hang it `below_pt` points under the axes, clear of the tick and axis labels."""
    return {
        "loc": "upper center",
        "bbox_to_anchor": (0.5, 0.0),
        "bbox_transform": _under_axes(ax, below_pt),
        "borderaxespad": 0.0,
        "frameon": False,
    }


def draw_map(ax, qm: QualityMap, endpoints: bool = False) -> None:
    """Draw `qm` on `ax`: served cells grey, outage cells black (with a key), axes in metres.

    The key sits under the axis label; with `endpoints` it also shows the
    source (circle) and destination (star) markers the caller draws. Blocked
    cells are hatched, one hatch per obstacle kind (:data:`BLOCKED_STYLES`,
    keyed "no-fly", "buildings", "blocked"), and each no-fly zone is
    outlined; its name is placed by :func:`label_zones` once the figure's
    layout is final. A map without blocked cells is drawn as before.
    """
    image = np.where(qm.outage, 0.0, _SERVED_GREY)
    x0, x1, y0, y1 = qm.extent_m
    ax.imshow(image.T, origin="lower", extent=(x0, x1, y0, y1), cmap="gray", vmin=0, vmax=1, interpolation="nearest")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")
    key = _key_handles(qm, endpoints) + _draw_blocked(ax, qm)
    # One row as long as it fits a panel (the map's cells and the endpoints); with obstacles, two.
    rows = 1 if len(key) <= 4 else 2
    _KEY_ROWS[ax] = rows
    # add_artist keeps the key beside the paths' legend.
    ax.add_artist(
        ax.legend(handles=key, ncol=math.ceil(len(key) / rows), fontsize=7, columnspacing=1.2, **_legend_under(ax))
    )


#: How each kind of obstacle (:data:`skyroute.obstacles.KINDS`) is drawn: its hatch, colour and key label.
BLOCKED_STYLES: dict[str, dict[str, str]] = {
    "zone": {"hatch": "xxx", "colour": "#ff00ff", "label": "no-fly"},
    "building": {"hatch": "////", "colour": "#ff8c00", "label": "buildings"},
    "cells": {"hatch": "...", "colour": "#00bfff", "label": "blocked"},
}
#: The rows of each map key drawn (:func:`draw_map`), and the zone names waiting for :func:`label_zones`.
_KEY_ROWS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
_ZONE_LABELS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _under_key_pt(ax) -> float:
    """Points under the axes at which a legend hangs clear of the map's key (one or two rows)."""
    return _UNDER_AXES_PT + _KEY_ROWS.get(ax, 1) * _KEY_ROW_PT


def cell_rings(cells: np.ndarray, start: Sequence[int] = (0, 0)) -> list[np.ndarray]:
    """The outline of the True cells of a 2-D boolean array: closed rings of cell corners.

    Corners are in cell units, ``(i, j)`` the lower-left corner of cell
    ``(i, j)``, offset by `start`. Each boundary edge (between a True cell and
    a False one or the array's edge) is in exactly one ring, outer rings
    anticlockwise and holes clockwise, so the rings filled even-odd are the
    cells; collinear corners are dropped. Cells that touch only at a corner
    give rings that touch there.

    Examples
    --------
    >>> ring, = cell_rings(np.array([[True, True], [True, False]]))
    >>> ring.tolist()
    [[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2], [0, 0]]
    """
    c = np.pad(np.asarray(cells, dtype=bool), 1)
    inner = c[1:-1, 1:-1]
    i, j = np.nonzero(inner & ~c[1:-1, :-2])  # free below: the bottom edge, left to right
    edges = [np.column_stack([i, j, i + 1, j])]
    i, j = np.nonzero(inner & ~c[2:, 1:-1])  # free to the right: upwards
    edges.append(np.column_stack([i + 1, j, i + 1, j + 1]))
    i, j = np.nonzero(inner & ~c[1:-1, 2:])  # free above: right to left
    edges.append(np.column_stack([i + 1, j + 1, i, j + 1]))
    i, j = np.nonzero(inner & ~c[:-2, 1:-1])  # free to the left: downwards
    edges.append(np.column_stack([i, j + 1, i, j]))
    leaving: dict[tuple[int, int], list[tuple[int, int]]] = {}
    for a, b, e, f in np.concatenate(edges).tolist():
        leaving.setdefault((a, b), []).append((e, f))
    rings = []
    for first in sorted(leaving):
        while leaving.get(first):
            ring = [first]
            at = leaving[first].pop()
            while at != first:
                ring.append(at)
                at = leaving[at].pop()
            ring.append(first)
            rings.append(_corners_only(np.array(ring)) + np.asarray(start[:2]))
    return rings


def _corners_only(ring: np.ndarray) -> np.ndarray:
    """`ring` (closed) without the points that lie on a straight run between their neighbours."""
    prev, nxt = np.roll(ring[:-1], 1, axis=0), np.roll(ring[:-1], -1, axis=0)
    d1, d2 = ring[:-1] - prev, nxt - ring[:-1]
    turn = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0] != 0
    kept = ring[:-1][turn]
    # Start at the lowest, leftmost corner, so that a ring is the same whatever edge it was walked from.
    first = int(np.lexsort((kept[:, 1], kept[:, 0]))[0])
    kept = np.roll(kept, -first, axis=0)
    return np.vstack([kept, kept[:1]])


def blocked_outlines_m(qm, obstacle) -> list[np.ndarray]:
    """The outline of `obstacle`'s cells on the map `qm`, as closed rings of ``(x, y)`` in metres.

    See :func:`cell_rings`; a volume's obstacle is outlined on one layer by
    its caller (``Obstacles.layer``).
    """
    x0, _, y0, _ = qm.extent_m
    return [np.asarray((x0, y0)) + qm.resolution_m * r for r in cell_rings(obstacle.cells, obstacle.start)]


def _label_point_m(qm, obstacle) -> tuple[float, float]:
    """Where a zone's name points: the centre of its cell deepest inside it (farthest from its edge)."""
    from scipy.ndimage import distance_transform_edt

    depth = distance_transform_edt(np.pad(obstacle.cells, 1))[1:-1, 1:-1]
    i, j = np.unravel_index(int(np.argmax(depth)), depth.shape)
    x, y = qm.center_of(int(i) + obstacle.start[0], int(j) + obstacle.start[1])
    return float(x), float(y)


def _draw_blocked(ax, qm) -> list:
    """Hatch `qm`'s blocked cells by kind, outline its zones; returns the key's entries (none without any)."""
    from matplotlib.collections import LineCollection
    from matplotlib.patches import Patch, PathPatch
    from matplotlib.path import Path as MplPath

    obstacles = getattr(qm, "obstacles", None)
    if obstacles is None or not obstacles.n_blocked:
        return []
    x0, _, y0, _ = qm.extent_m
    res = qm.resolution_m
    key: list[Any] = []
    pending: list[tuple[float, float, str, str]] = []
    for kind, style in BLOCKED_STYLES.items():
        mine = [ob for ob in obstacles.items if ob.kind == kind and ob.n_cells]
        if not mine:
            continue
        mask = np.zeros(qm.shape, dtype=bool)
        for ob in mine:
            mask[ob.box()] |= ob.cells
        # One rectangle per run of blocked cells up a column; the hatch is continuous across them.
        verts, codes = [], []
        for i in np.flatnonzero(mask.any(axis=1)):
            col = np.concatenate(([False], mask[i], [False]))
            edges = np.flatnonzero(col[1:] != col[:-1])
            for a, b in edges.reshape(-1, 2):
                xa, ya, yb = x0 + i * res, y0 + a * res, y0 + b * res
                verts += [(xa, ya), (xa + res, ya), (xa + res, yb), (xa, yb), (xa, ya)]
                codes += [MplPath.MOVETO, MplPath.LINETO, MplPath.LINETO, MplPath.LINETO, MplPath.CLOSEPOLY]
        ax.add_patch(
            PathPatch(
                MplPath(verts, codes), facecolor="none", edgecolor=style["colour"], lw=0, hatch=style["hatch"],
                zorder=2, gid=f"blocked {kind}",
            )
        )  # fmt: skip
        key.append(Patch(facecolor="none", edgecolor=style["colour"], hatch=style["hatch"], label=style["label"]))
        if kind != "zone":
            continue
        for ob in mine:
            rings = blocked_outlines_m(qm, ob)
            outline = LineCollection(rings, colors=style["colour"], linewidths=1.2, zorder=3, gid=f"zone {ob.name}")
            ax.add_collection(outline)
            # White on a dark outline (readable), as the focus area names its pairs.
            pending.append((*_label_point_m(qm, ob), ob.name, "white"))
    if pending:
        _ZONE_LABELS[ax] = pending
    return key


def label_zones(fig) -> list:
    """Name the no-fly zones that :func:`draw_map` outlined on `fig`'s axes (:func:`place_labels`).

    Call it once the layout is final (after ``tight_layout``): no name lands
    on another, on a marker or on a legend, and each stays inside its axes.
    The figures of this module call it themselves; a caller that draws on
    its own axes calls it last. Returns the annotations.
    """
    out = []
    for ax in fig.axes:
        labels = _ZONE_LABELS.pop(ax, None)
        if labels:
            for text in place_labels(ax, labels, fontsize=8):
                readable(text)
                out.append(text)
    return out


def readable(text_artist) -> None:
    """A dark outline, so that white labels read on grey served cells and black outage cells alike."""
    from matplotlib import patheffects

    text_artist.set_path_effects([patheffects.withStroke(linewidth=2.5, foreground="black")])


def _markers(ax):
    """(points in data coordinates, radius in points) of every marker and scatter dot drawn on `ax`."""
    for line in ax.get_lines():
        if not line.get_visible() or line.get_marker() in (None, "None", "none", "", " "):
            continue
        xy = np.column_stack([np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)])
        # Half the size, and a whole edge width for the stroke and the miter of a pointed marker.
        yield xy[np.isfinite(xy).all(axis=1)], line.get_markersize() / 2 + line.get_markeredgewidth()
    for coll in ax.collections:
        sizes = coll.get_sizes() if hasattr(coll, "get_sizes") else []
        offsets = np.asarray(coll.get_offsets(), float)
        if coll.get_visible() and len(sizes) and offsets.size and coll.get_offset_transform() is ax.transData:
            # A scatter's sizes are areas in points squared.
            yield offsets[np.isfinite(offsets).all(axis=1)], float(np.sqrt(np.max(sizes))) / 2 + 0.5


def keep_markers_whole(ax, slack: float = 1.6) -> None:
    """Widen the view limits of `ax` where a marker would stick out of it (a start on the map's edge).

    The margin is the marker's radius in data units at the axes' current
    size, times `slack` for the layout still to come (tight_layout may
    shrink the axes a little). Linear axes only; call after drawing.
    """
    fig = ax.figure
    pos = ax.get_position()
    w_pt = max(pos.width * fig.get_figwidth() * 72.0, 1.0)
    h_pt = max(pos.height * fig.get_figheight() * 72.0, 1.0)
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    per_x, per_y = (x1 - x0) / w_pt, (y1 - y0) / h_pt
    if ax.get_aspect() == 1.0:
        # Equal aspect: the box shrinks in one direction, so both scales are the larger one.
        per_x = per_y = max(per_x, per_y)
    lo_x, hi_x, lo_y, hi_y = x0, x1, y0, y1
    for xy, radius_pt in _markers(ax):
        if not xy.size:
            continue
        rx, ry = slack * radius_pt * per_x, slack * radius_pt * per_y
        lo_x, hi_x = min(lo_x, float(xy[:, 0].min()) - rx), max(hi_x, float(xy[:, 0].max()) + rx)
        lo_y, hi_y = min(lo_y, float(xy[:, 1].min()) - ry), max(hi_y, float(xy[:, 1].max()) + ry)
    ax.set_xlim(lo_x, hi_x)
    ax.set_ylim(lo_y, hi_y)


def _endpoints(ax, source_xy, destination_xy) -> None:
    """The source circle and the destination star (whole, on top; keyed by :func:`draw_map`)."""
    # Not clipped either: keep_markers_whole makes room, and a marker drawn whole says so at once.
    ax.plot(*source_xy, ls="none", zorder=5, clip_on=False, **_SOURCE)
    ax.plot(*destination_xy, ls="none", zorder=5, clip_on=False, **_DESTINATION)


def plot_paths(
    qm: QualityMap,
    trajectories: Sequence[Trajectory],
    labels: Sequence[str] | None = None,
    title: str | None = None,
    ax=None,
    max_paths: int | None = None,
):
    """Draw trajectories over the map; returns the figure.

    Each path is a line through its cell centres, with the source marked by a
    circle and the destination by a star. Without `labels`, alphas that give
    the same path share one line, labelled with all of them; `max_paths`
    keeps that many of the distinct paths (:func:`choose_paths`).
    """
    plt = _pyplot()
    own = ax is None
    if ax is None:
        fig, ax = plt.subplots(figsize=(6.4, 6.0))
    else:
        fig = ax.figure
    draw_map(ax, qm, endpoints=bool(trajectories))
    if labels:
        lines = [(label, t) for label, t in zip(labels, trajectories, strict=True)]
    else:
        groups = distinct_paths(trajectories)
        if max_paths is not None:
            groups = choose_paths(groups, max_paths)
        every = [t.alpha for t in trajectories]
        lines = [(_group_label(g, every), g[0]) for g in groups]
    for n, (label, t) in enumerate(lines):
        style = ("-", "--", "-.", ":")[n % 4]
        ax.plot(
            t.waypoints_m[:, 0],
            t.waypoints_m[:, 1],
            style,
            color=PATH_COLOURS[n % len(PATH_COLOURS)],
            lw=2.0,
            label=f"{label}: {t.length_m:.0f} m, QOR {t.qor_pct:.1f} %",
        )
    if trajectories:
        _endpoints(ax, trajectories[0].waypoints_m[0], trajectories[0].waypoints_m[-1])
        keep_markers_whole(ax)
        ax.legend(fontsize=8, **_legend_under(ax, _under_key_pt(ax)))
    if title:
        ax.set_title(title)
    fig.tight_layout()
    if own:  # on the caller's axes, the caller's layout comes last: it names the zones (label_zones)
        label_zones(fig)
    return fig


def _group_label(group: Sequence[Trajectory], every: Sequence[float]) -> str:
    """The legend's name of one distinct path: its alphas (or the bound it was planned within)."""
    t = group[0]
    if len(group) == 1:
        if t.model == "constrained":
            return f"shortest within the bound (longest outage {t.max_qod_s:.1f} s)"
        return f"alpha = {alpha_label(t.alpha)}"
    return f"alpha = {alphas_label([g.alpha for g in group], every)} (same path)"


def plot_focus_area(qm: QualityMap, pairs, title: str | None = None):
    """The map with each pair's source (circle, named) and destination (star) in the pair's colour.

    `pairs` have ``name``, ``source`` and ``destination`` (cells).
    """
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 6.0))
    draw_map(ax, qm, endpoints=bool(pairs))
    for k, p in enumerate(pairs):
        colour = PATH_COLOURS[k % len(PATH_COLOURS)]
        for cell, style in ((p.source, _SOURCE), (p.destination, _DESTINATION)):
            ax.plot(*qm.center_of(*cell), ls="none", zorder=5, **{**style, "color": colour, "mec": "white"})
    if title:
        ax.set_title(title)
    keep_markers_whole(ax)
    fig.tight_layout()
    # Each pair named beside its source, inside the axes and clear of the other names (a source on the edge too).
    names = [(*(float(v) for v in qm.center_of(*p.source)), p.name, "white") for p in pairs]
    for text in place_labels(ax, names, fontsize=10):
        readable(text)
    label_zones(fig)
    return fig


def save_figure(fig, path: str | os.PathLike, dpi: int = 150) -> bool:
    """Write `fig` atomically (format from the suffix) and close it.

    A file that already holds the same bytes is left untouched; returns
    whether the file was written.
    """
    plt = _pyplot()
    buf = io.BytesIO()
    fig.savefig(buf, format=Path(path).suffix.lstrip(".").lower() or None, dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return write_bytes(path, buf.getvalue(), keep_same=True)


def plot_radio_map(radio_map, ax=None, grid=None):
    """SINR map with the outage cells hatched, the sites and their sector boresights.

    `grid` (optional) is a map of the same cells whose blocked cells are
    drawn too (hatched by kind, zones outlined and named), as :func:`draw_map`
    draws them: ``radio_map.quality_map()`` with the zones or buildings added.
    """
    from .radio.layout import wrap_shifts
    from .radio.sites import network_cells

    plt = _pyplot()
    if ax is None:
        fig, ax = plt.subplots(figsize=(7.0, 6.0))
    else:
        fig = ax.figure
    s = radio_map.scenario
    res = s.area.resolution_m
    x0, y0 = s.area.origin_m
    n, m = radio_map.sinr_db.shape
    extent = (x0, x0 + n * res, y0, y0 + m * res)
    image = ax.imshow(radio_map.sinr_db.T, origin="lower", extent=extent, cmap="viridis", interpolation="nearest")
    fig.colorbar(image, ax=ax, label="SINR (dB)")
    threshold = s.quality.threshold_db
    outage = (radio_map.sinr_db < threshold).T.astype(float)
    ax.contourf(radio_map.x_m, radio_map.y_m, outage, levels=[0.5, 1.5], colors="none", hatches=["///"])
    ax.contour(
        radio_map.x_m,
        radio_map.y_m,
        radio_map.sinr_db.T,
        levels=[threshold],
        colors="white",
        linewidths=1.0,
        linestyles="solid",
    )
    # Sites, with their wrap-around copies, that fall inside the area, and their cells' boresights.
    cells = network_cells(s)
    span = max(extent[1] - extent[0], extent[3] - extent[2])
    arrow = 0.15 * s.network.isd_m if s.network.layout == "hex19" else 0.05 * span
    site_of = cells.site_of_cell()
    for shift in wrap_shifts(s.network.isd_m, s.network.wrap_around):
        for k, (sx, sy) in enumerate(cells.site_xy_m + shift):
            if extent[0] <= sx <= extent[1] and extent[2] <= sy <= extent[3]:
                ax.plot(sx, sy, "^", color="red", mec="white", ms=9, zorder=5)
                for b in cells.boresight_deg[site_of == k]:
                    ax.annotate(
                        "",
                        xy=(sx + arrow * math.cos(math.radians(b)), sy + arrow * math.sin(math.radians(b))),
                        xytext=(sx, sy),
                        arrowprops={"arrowstyle": "->", "color": "red", "lw": 1.2},
                    )
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.set_aspect("equal")
    keep_markers_whole(ax)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    share = 100 * radio_map.outage_share()
    ax.set_title(f"SINR at {radio_map.altitude_m:g} m; hatched: below {threshold:g} dB ({share:.1f} %)")
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    key = [
        Patch(
            facecolor="none", edgecolor="black", hatch="///", label=f"outage, below {threshold:g} dB ({share:.1f} %)"
        ),
        Patch(facecolor="none", edgecolor="black", label=f"served ({100 - share:.1f} %)"),
        Line2D([], [], color="white", lw=1.0, label=f"{threshold:g} dB contour"),
        Line2D([], [], marker="^", color="red", mec="white", ls="none", label="site, sector boresights"),
    ]
    if grid is not None:
        key += _draw_blocked(ax, grid)
    ax.legend(handles=key, ncol=2, fontsize=8, **{**_legend_under(ax), "frameon": True}, facecolor="0.6")
    fig.tight_layout()
    label_zones(fig)
    return fig


_MODEL_STYLES = {"paper": "-", "additive": "--"}
_ALGORITHM_TITLES = {"dijkstra": "modified Dijkstra", "astar": "modified A*"}


#: The metrics a study draws against alpha (:func:`plot_metric_curves`), in order, each with its axis label;
#: ``{speed_mps}`` is the planning speed (the paper's Figs. 4-7, and each group of ``skyroute sweep``).
METRIC_CURVES = (
    ("length_m", "path length (m)"),
    ("qor_pct", "QOR (%)"),
    ("max_qod", "max QOD (states)"),
    ("max_qod_s", "longest outage (s) at {speed_mps:g} m/s"),
)


def plot_metric_curves(runs, metric: str, ylabel: str, *, algorithms=("dijkstra", "astar"), title: str | None = None):
    """A metric against alpha, one panel per algorithm (the paper's Figs. 4-6 layout).

    Pairs get one colour each; the paper model is drawn solid, the additive
    model dashed. The value at alpha = inf is a dotted horizontal line, since
    it has no place on the alpha axis.
    """
    plt = _pyplot()
    fig, axes = plt.subplots(1, len(algorithms), figsize=(5.2 * len(algorithms), 4.0), sharey=True, squeeze=False)
    pairs = list(dict.fromkeys(r.pair for r in runs))
    models = list(dict.fromkeys(r.model for r in runs))
    for ax, algorithm in zip(axes[0], algorithms, strict=True):
        for p_idx, pair in enumerate(pairs):
            colour = PATH_COLOURS[p_idx % len(PATH_COLOURS)]
            for model in models:
                sel = [
                    r
                    for r in runs
                    if r.pair == pair and r.model == model and r.algorithm == algorithm and r.trajectory is not None
                ]
                finite = sorted((r.alpha, getattr(r.trajectory, metric)) for r in sel if math.isfinite(r.alpha))
                if finite:
                    a, v = zip(*finite, strict=True)
                    # Metrics change in jumps between the alphas of the grid: steps, not slopes.
                    ax.plot(
                        a,
                        v,
                        _MODEL_STYLES.get(model, "-"),
                        color=colour,
                        lw=1.6,
                        drawstyle="steps-post",
                        label=f"{pair}, {model} model",
                    )
                inf = [getattr(r.trajectory, metric) for r in sel if math.isinf(r.alpha)]
                if inf:
                    ax.axhline(inf[0], color=colour, ls=":", lw=1.0)
        ax.set_title(f"({'ab'[list(algorithms).index(algorithm)]}) {_ALGORITHM_TITLES.get(algorithm, algorithm)}")
        ax.set_xscale("log")
        ticks = [
            t for t in (1, 1.5, 2, 3, 5, 10, 20, 50, 100) if t <= max(r.alpha for r in runs if math.isfinite(r.alpha))
        ]
        ax.set_xticks(ticks, [f"{t:g}" for t in ticks])
        ax.minorticks_off()
        ax.set_xlabel("biasing factor alpha (log scale; dotted: alpha = inf)")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel(ylabel)
    handles, labels = axes[0][0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="lower center", ncol=min(4, len(labels)), fontsize=8, frameon=False)
    if title:
        fig.suptitle(title)
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    return fig


def plot_pair_panels(
    qm: QualityMap, panels, title: str | None = None, note: str | None = None, max_paths: int | None = None
):
    """Trajectories on the map, one panel per (subtitle, trajectories) item (Figs. 2-3).

    `note` is printed under the panels, e.g. which alphas of a sweep they show;
    `max_paths` is :func:`plot_paths`'s, for each panel.
    """
    plt = _pyplot()
    fig, axes = plt.subplots(1, len(panels), figsize=(6.0 * len(panels), 6.6), squeeze=False)
    for ax, (subtitle, trajectories) in zip(axes[0], panels, strict=True):
        plot_paths(qm, trajectories, ax=ax, title=subtitle, max_paths=max_paths)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    label_zones(fig)
    if note:
        # Under everything the panels draw (their keys and legends hang below the axes).
        renderer = fig.canvas.get_renderer()
        bottom_px = min(ax.get_tightbbox(renderer).y0 for ax in fig.axes) - 6.0 * fig.dpi / 72.0
        y = fig.transFigure.inverted().transform((0.0, bottom_px))[1]
        fig.text(0.5, y, note, ha="center", va="top", fontsize=8, style="italic")
    return fig


def plot_front(front, sweeps: dict | None = None, ax=None, title: str | None = None):
    """Length against outage time: the Pareto front, with alpha-swept paths overlaid.

    `sweeps` maps a label to trajectories planned at several alphas; each is
    drawn as markers, and each distinct point of a sweep is labelled with
    the alphas that land on it (:func:`place_labels`), so the gap to the
    front shows. The legend sits right of the axes, off the points.
    """
    plt = _pyplot()
    if ax is None:
        fig, ax = plt.subplots(figsize=(8.6, 5.0))
    else:
        fig = ax.figure
    ax.step(
        [t.outage_s for t in front],
        [t.length_m for t in front],
        "-o",
        where="post",
        color="black",
        ms=4,
        lw=1.2,
        label=f"Pareto front ({len(front)} points)",
    )
    markers = ("s", "^", "D", "v", "P", "X")
    labels: list[tuple[float, float, str, str]] = []
    for n, (label, trajs) in enumerate((sweeps or {}).items()):
        if not trajs:
            continue
        colour = PATH_COLOURS[n % len(PATH_COLOURS)]
        ax.plot(
            [t.outage_s for t in trajs],
            [t.length_m for t in trajs],
            markers[n % len(markers)],
            ms=7,
            mfc="none",
            color=colour,
            label=label,
        )
        # One label per distinct point, listing every alpha that lands on it.
        points: dict[tuple[float, float], list[float]] = {}
        for t in trajs:
            points.setdefault((round(t.outage_s, 9), round(t.length_m, 9)), []).append(t.alpha)
        every = [t.alpha for t in trajs]
        labels += [(x, y, alphas_label(alphas, every), colour) for (x, y), alphas in points.items()]
    ax.set_xlabel(f"time in outage (s) at {front[0].speed_mps:g} m/s" if front else "time in outage (s)")
    ax.set_ylabel("path length (m)")
    ax.grid(alpha=0.3)
    # Room inside the axes for the labels of the points at the ends.
    ax.margins(x=0.12, y=0.12)
    ax.legend(
        fontsize=8,
        loc="upper left",
        bbox_to_anchor=(1.02, 1.0),
        borderaxespad=0.0,
        title="numbers at the points: alpha" if labels else None,
        title_fontsize=8,
    )
    if title:
        ax.set_title(title)
    ax.set(xlim=ax.get_xlim(), ylim=ax.get_ylim())
    fig.tight_layout()
    place_labels(ax, labels, fontsize=7)
    return fig


#: Distances (points) from a point at which :func:`place_labels` tries a label, nearest first.
_LABEL_RADII_PT = (3.0, 6.0, 10.0, 15.0, 21.0, 28.0, 36.0, 45.0, 56.0, 70.0, 90.0)
#: Directions tried at each distance, degrees anticlockwise from the right, in order of preference.
_LABEL_DIRECTIONS_DEG = (30, 0, 60, -30, 90, -60, 120, -90, 150, -120, 180, -150)
#: A label whose box lies farther than this from its point (points) gets a leader line.
_LEADER_FROM_PT = 8.0


def place_labels(ax, labels: Sequence[tuple[float, float, str, str]], fontsize: float = 7) -> list:
    """Label points of `ax` near their markers, no label on another, on a marker, a legend or off the axes.

    `labels` are ``(x, y, text, colour)`` in data coordinates. Each label
    tries positions around its point, nearest first; one that lands farther
    than a few points from its point gets a thin leader line to it. Call it
    when the layout is final (after ``tight_layout``): the positions are
    worked out in display space. Returns the annotations.
    """
    fig = ax.figure
    renderer = fig.canvas.get_renderer()
    px = fig.dpi / 72.0
    ax.apply_aspect()  # an equal-aspect axes shrinks to its box only when drawn: the labels need that box
    frame = ax.get_window_extent(renderer)
    from matplotlib.legend import Legend

    taken = [leg.get_window_extent(renderer) for leg in ax.get_children() if isinstance(leg, Legend)]
    taken += [t.get_window_extent(renderer) for t in ax.texts]
    for xy, radius_pt in _markers(ax):
        r = radius_pt * px
        for x, y in ax.transData.transform(xy) if xy.size else ():
            taken.append(_box(x - r, y - r, x + r, y + r))
    gap = 1.0 * px
    out = []
    for x, y, text, colour in labels:
        px_x, px_y = ax.transData.transform((x, y))
        probe = ax.text(0, 0, text, fontsize=fontsize)
        size = probe.get_window_extent(renderer)
        probe.remove()
        w, h = size.width, size.height
        choice = None
        first_inside = None  # where nothing is free: the nearest place inside the axes, if any
        for r in _LABEL_RADII_PT:
            for deg in _LABEL_DIRECTIONS_DEG:
                c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
                ha = "left" if c > 0.3 else "right" if c < -0.3 else "center"
                va = "bottom" if s > 0.3 else "top" if s < -0.3 else "center"
                ax_x, ax_y = px_x + r * c * px, px_y + r * s * px
                x0 = {"left": ax_x, "right": ax_x - w, "center": ax_x - w / 2}[ha]
                y0 = {"bottom": ax_y, "top": ax_y - h, "center": ax_y - h / 2}[va]
                box = _box(x0 - gap, y0 - gap, x0 + w + gap, y0 + h + gap)
                inside = frame.x0 <= box.x0 and box.x1 <= frame.x1 and frame.y0 <= box.y0 and box.y1 <= frame.y1
                if inside and first_inside is None:
                    first_inside = (r, c, s, ha, va, box)
                if inside and not any(_overlaps(box, other) for other in taken):
                    choice = (r, c, s, ha, va, box)
                    break
            if choice:
                break
        if choice is None:
            choice = first_inside or _clamped(px_x, px_y, w, h, frame, px)
        r, c, s, ha, va, box = choice
        taken.append(box)
        far = math.hypot(max(box.x0 - px_x, 0.0, px_x - box.x1), max(box.y0 - px_y, 0.0, px_y - box.y1)) / px
        arrow = {"arrowstyle": "-", "color": colour, "lw": 0.6, "shrinkA": 0.0, "shrinkB": 3.0}
        out.append(
            ax.annotate(
                text,
                (x, y),
                xytext=(r * c, r * s),
                textcoords="offset points",
                ha=ha,
                va=va,
                fontsize=fontsize,
                color=colour,
                arrowprops=arrow if far > _LEADER_FROM_PT else None,
                annotation_clip=False,
            )
        )
    return out


def _clamped(px_x: float, py_y: float, w: float, h: float, frame, px: float) -> tuple:
    """A label centred on its point, slid into the axes `frame` as far as it fits (a choice of `place_labels`)."""
    x0 = min(max(px_x - w / 2, frame.x0), max(frame.x1 - w, frame.x0))
    y0 = min(max(py_y - h / 2, frame.y0), max(frame.y1 - h, frame.y0))
    dx_pt, dy_pt = (x0 + w / 2 - px_x) / px, (y0 + h / 2 - py_y) / px
    return 1.0, dx_pt, dy_pt, "center", "center", _box(x0, y0, x0 + w, y0 + h)


def _box(x0: float, y0: float, x1: float, y1: float):
    from matplotlib.transforms import Bbox

    return Bbox([[x0, y0], [x1, y1]])


def _overlaps(a, b) -> bool:
    return min(a.x1, b.x1) > max(a.x0, b.x0) and min(a.y1, b.y1) > max(a.y0, b.y0)


def plot_antenna(antenna, title: str | None = None):
    """Horizontal and vertical cuts of a BS antenna, polar and Cartesian; returns the figure.

    `antenna` is a scenario's :class:`~skyroute.radio.scenario.Antenna`. The
    horizontal cut is taken at the zenith angle of the beam's peak (``90 +
    electrical tilt``), the vertical cut in the boresight plane, front
    (``phi = 0``) and back (``phi = 180``), as gain in dBi against the angle.
    """
    plt = _pyplot()
    tilt = antenna.electrical_tilt_deg or 0.0
    phi = np.linspace(-180.0, 180.0, 721)
    theta = np.linspace(0.0, 180.0, 361)
    h_cut = np.array([antenna.gain_dbi(90.0 + tilt, p) for p in phi])
    v_front = np.array([antenna.gain_dbi(t, 0.0) for t in theta])
    v_back = np.array([antenna.gain_dbi(t, 180.0) for t in theta])
    peak = antenna.peak_gain_dbi
    floor = 10.0 * math.ceil((peak - 50.0) / 10.0)  # about 50 dB of range, on round numbers
    fig = plt.figure(figsize=(11.0, 9.0))
    ax = fig.add_subplot(2, 2, 1, projection="polar")
    ax.plot(np.radians(phi), np.clip(h_cut - floor, 0, None), color=PATH_COLOURS[0])
    ax.set_theta_zero_location("E")
    ax.set_title(f"horizontal cut at {tilt:g} deg below the horizon", pad=14)
    _polar_db_ticks(ax, floor, peak)
    ax = fig.add_subplot(2, 2, 2)
    ax.plot(phi, h_cut, color=PATH_COLOURS[0])
    ax.axhline(peak - 3.0, color="grey", lw=0.8, ls=":", label="-3 dB")
    ax.set_xlabel("azimuth from boresight (deg)")
    ax.set_ylabel("gain (dBi)")
    ax.set_xlim(-180, 180)
    ax.legend(loc="lower center")
    ax.grid(alpha=0.3)
    # Vertical cut: elevation = 90 - theta, drawn with the front at 0 and the back at 180 degrees.
    ax = fig.add_subplot(2, 2, 3, projection="polar")
    elevation = 90.0 - theta
    ax.plot(np.radians(elevation), np.clip(v_front - floor, 0, None), color=PATH_COLOURS[1], label="front")
    ax.plot(np.radians(180.0 - elevation), np.clip(v_back - floor, 0, None), color=PATH_COLOURS[2], label="back")
    ax.set_title("vertical cut (elevation; front right, back left)", pad=14)
    _polar_db_ticks(ax, floor, peak)
    ax.legend(loc="upper left", bbox_to_anchor=(-0.2, 1.12), fontsize="small")
    ax = fig.add_subplot(2, 2, 4)
    ax.plot(elevation, v_front, color=PATH_COLOURS[1], label="front (phi = 0)")
    ax.plot(elevation, v_back, color=PATH_COLOURS[2], label="back (phi = 180)")
    ax.axvline(-tilt, color="grey", lw=0.8, ls=":", label=f"beam peak, {-tilt:g} deg")
    ax.set_xlabel("elevation (deg, negative below the horizon)")
    ax.set_ylabel("gain (dBi)")
    ax.set_xlim(-90, 90)
    ax.legend(loc="lower center", fontsize="small")
    ax.grid(alpha=0.3)
    fig.suptitle(title or antenna.summary(), fontsize="small")
    fig.tight_layout()
    return fig


def _polar_db_ticks(ax, floor: float, peak: float) -> None:
    ticks = np.arange(0.0, peak - floor + 1e-9, 10.0)
    ax.set_ylim(0.0, peak - floor)
    ax.set_yticks(ticks)
    ax.set_yticklabels([f"{floor + t:g}" for t in ticks], fontsize="x-small")


def plot_volume_path(qv, t: Trajectory, title: str | None = None):
    """A 3-D flight: the top view over the layer it flies most, coloured by altitude, and its altitude profile.

    The profile is altitude against distance flown, with the stretches flown
    in outage shaded (half-step rule) and each change of serving cell marked.
    """
    plt = _pyplot()
    fig, (top, side) = plt.subplots(1, 2, figsize=(12.0, 5.2), gridspec_kw={"width_ratios": [1.0, 1.3]})
    k_most = int(np.bincount(t.cells[:, 2]).argmax())
    draw_map(top, qv.layer(k_most), endpoints=True)
    xyz = t.waypoints_m
    top.plot(xyz[:, 0], xyz[:, 1], "-", color="white", lw=1.0, zorder=3)
    lo, hi = float(qv.altitudes_m[0]), float(qv.altitudes_m[-1])
    dots = top.scatter(
        xyz[:, 0], xyz[:, 1], c=xyz[:, 2], cmap="plasma", vmin=lo, vmax=max(hi, lo + 1.0), s=10, zorder=4
    )
    fig.colorbar(dots, ax=top, label="altitude (m)", shrink=0.8)
    _endpoints(top, xyz[0, :2], xyz[-1, :2])
    keep_markers_whole(top)
    top.set_title(f"top view over the {qv.altitudes_m[k_most]:g} m layer (outage shown for it)", fontsize=9)
    step = np.sqrt((np.diff(xyz, axis=0) ** 2).sum(axis=1))
    flown = np.concatenate(([0.0], np.cumsum(step)))
    side.plot(flown, xyz[:, 2], "-", color=PATH_COLOURS[0], lw=1.6, label="altitude")
    out = qv.outage[t.cells[:, 0], t.cells[:, 1], t.cells[:, 2]]
    mid = np.concatenate(([0.0], (flown[:-1] + flown[1:]) / 2, [flown[-1]]))
    for n in np.flatnonzero(out):
        side.axvspan(mid[n], mid[n + 1], color="#d62728", alpha=0.25, lw=0)
    from matplotlib.patches import Patch

    handles = [side.lines[0], Patch(color="#d62728", alpha=0.25, label="flown in outage")]
    handles += _profile_blocked(side, qv, t.cells, mid)
    if qv.serving_cell is not None:
        s = qv.serving_cell[t.cells[:, 0], t.cells[:, 1], t.cells[:, 2]]
        change = np.flatnonzero(s[1:] != s[:-1])
        if change.size:
            marks = side.plot(mid[change + 1], xyz[change + 1, 2], "|", color="black", ms=14, mew=1.5, label="handover")
            handles.append(marks[0])
    side.set_xlabel("distance flown (m)")
    side.set_ylabel("altitude (m)")
    side.set_ylim(qv.altitudes_m[0] - 10.0, qv.altitudes_m[-1] + 10.0)
    for a in qv.altitudes_m:
        side.axhline(a, color="0.85", lw=0.6, zorder=0)
    side.legend(handles=handles, loc="upper right", fontsize=8)
    handover = "" if t.handovers is None else f", {plural(t.handovers, 'handover')}"
    side.set_title(f"{t.length_m:.0f} m, {t.outage_m:.0f} m in outage, climb {t.climb_m:.0f} m{handover}", fontsize=9)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    label_zones(fig)
    return fig


def _profile_blocked(ax, qv, cells: np.ndarray, mid: np.ndarray) -> list:
    """In a flight's altitude profile, the blocked cells of the columns it flies over, hatched by kind.

    State n's column spans the distances ``mid[n]`` to ``mid[n + 1]`` (the
    half-step rule) and each layer the altitudes halfway to its neighbours,
    so that a zone the flight climbs over shows beneath it. Returns the key's
    entries (none without blocked cells under the route).
    """
    from matplotlib.patches import Patch, PathPatch
    from matplotlib.path import Path as MplPath

    if qv.obstacles is None:
        return []
    alts = np.asarray(qv.altitudes_m, dtype=float)
    edges = np.concatenate(([alts[0] - 10.0], (alts[:-1] + alts[1:]) / 2, [alts[-1] + 10.0]))
    key = []
    for kind, style in BLOCKED_STYLES.items():
        mask = np.zeros(qv.shape, dtype=bool)
        for ob in qv.obstacles.items:
            if ob.kind == kind:
                mask[ob.box()] |= ob.cells
        column = mask[cells[:, 0], cells[:, 1], :]  # (states, layers)
        if not column.any():
            continue
        verts, codes = [], []
        for n, k in np.argwhere(column):
            x0, x1, y0, y1 = mid[n], mid[n + 1], edges[k], edges[k + 1]
            verts += [(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)]
            codes += [MplPath.MOVETO, MplPath.LINETO, MplPath.LINETO, MplPath.LINETO, MplPath.CLOSEPOLY]
        ax.add_patch(
            PathPatch(MplPath(verts, codes), facecolor="none", edgecolor=style["colour"], lw=0, hatch=style["hatch"],
                      zorder=1, gid=f"blocked {kind} under the route")
        )  # fmt: skip
        key.append(
            Patch(
                facecolor="none",
                edgecolor=style["colour"],
                hatch=style["hatch"],
                label=f"{style['label']} along the route",
            )
        )
    return key


def plot_altitude_study(study, title: str | None = None):
    """The cost of a pair at each constant height, and the best one beside the path that may climb.

    Top: the cost at each height, and both flights' altitude profiles.
    Bottom: each flight over its own layer's outage (the best constant
    height, and the layer the path through the volume flies most), so that
    the black cells under a path are those it flies through.
    """
    plt = _pyplot()
    fig, ((costs, side), (top_best, top_through)) = plt.subplots(
        2, 2, figsize=(13.0, 11.5), gridspec_kw={"height_ratios": [0.75, 1.0]}
    )
    heights = [h for h, _ in study.constant]
    costs.plot(heights, [t.cost for _, t in study.constant], "o-", color=PATH_COLOURS[0], label="constant height")
    low = study.volume.altitudes_m[0]
    costs.axhline(
        study.through.cost, color=PATH_COLOURS[1], ls="--", label=f"through the layers, from and to {low:g} m"
    )
    costs.set_xlabel("flight height (m)")
    costs.set_ylabel("additive cost (m)")
    costs.legend(fontsize=8)
    costs.set_title(f"cost at alpha = {alpha_label(study.best.alpha)}", fontsize=9)
    t3 = study.through
    k_most = int(np.bincount(t3.cells[:, 2]).argmax())
    through_height = float(study.volume.altitudes_m[k_most])
    flights = (
        (study.best, study.volume.layer_at(study.best_height_m), f"best constant height, {study.best_height_m:g} m"),
        (t3, k_most, f"through the layers, from {low:g} m"),
    )
    for n, (ax, (t, k, label)) in enumerate(zip((top_best, top_through), flights, strict=True)):
        draw_map(ax, study.volume.layer(k), endpoints=True)
        ax.plot(t.waypoints_m[:, 0], t.waypoints_m[:, 1], ("-", "--")[n], color=PATH_COLOURS[n], lw=1.8, label=label)
        _endpoints(ax, t.waypoints_m[0, :2], t.waypoints_m[-1, :2])
        keep_markers_whole(ax)
        ax.legend(fontsize=8, **_legend_under(ax, _under_key_pt(ax)))
    top_best.set_title(f"best constant height over the {study.best_height_m:g} m layer (its outage)", fontsize=9)
    climbs = f", climbs {t3.climb_m:.0f} m" if t3.climb_m > 0 else f", stays at {through_height:g} m"
    top_through.set_title(
        f"through the layers over the {through_height:g} m layer, where it flies most{climbs}", fontsize=9
    )
    for n, t in enumerate((study.best, t3)):
        xyz = t.waypoints_m if t.waypoints_m.shape[1] == 3 else None
        step = np.sqrt((np.diff(t.waypoints_m[:, :2], axis=0) ** 2).sum(axis=1))
        flown = np.concatenate(([0.0], np.cumsum(step)))
        z = xyz[:, 2] if xyz is not None else np.full(flown.size, study.best_height_m)
        side.plot(flown, z, ("-", "--")[n], color=PATH_COLOURS[n], lw=1.6, label=flights[n][2])
    side.set_xlabel("distance flown over the ground (m)")
    side.set_ylabel("altitude (m)")
    side.legend(fontsize=8, loc="upper right")
    for a in study.volume.altitudes_m:
        side.axhline(a, color="0.85", lw=0.6, zorder=0)
    side.set_title(
        f"constant: {study.best.length_m:.0f} m, {study.best.outage_m:.0f} m in outage; through the layers: "
        f"{t3.length_m:.0f} m, {t3.outage_m:.0f} m in outage, climb {t3.climb_m:.0f} m",
        fontsize=9,
    )
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    label_zones(fig)
    return fig


def plot_snarm_city(study, goal_m: tuple[float, float], goal_radius_m: float, title: str | None = None):
    """The SNARM city: building footprints shaded by height, the sites, the destination disk."""
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle, Rectangle

    from .radio.sites import network_cells

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.0, 6.2))
    city = study.scenario.city()
    boxes = city.boxes
    patches = [Rectangle((b[0], b[1]), b[2] - b[0], b[3] - b[1]) for b in boxes]
    coll = PatchCollection(patches, cmap="copper_r", edgecolor="none")
    coll.set_array(boxes[:, 4])
    ax.add_collection(coll)
    fig.colorbar(coll, ax=ax, label="building height (m)")
    cells = network_cells(study.scenario)
    ax.plot(cells.site_xy_m[:, 0], cells.site_xy_m[:, 1], "^", color="red", mec="white", ms=10, label="sites")
    ax.add_patch(Circle(goal_m, goal_radius_m, fill=False, color="blue", lw=2))
    side = study.scenario.buildings.side_m
    ax.set(xlim=(0, side), ylim=(0, side), xlabel="x (m)", ylabel="y (m)", aspect="equal")
    keep_markers_whole(ax)
    ax.set_title(title or f"P.1410 city: {len(boxes)} buildings, {cells.site_xy_m.shape[0]} sites")
    handles = [ax.lines[0], _destination_disk_handle(goal_radius_m)]
    ax.legend(handles=handles, ncol=2, fontsize=8, **_legend_under(ax))
    return fig


def _destination_disk_handle(goal_radius_m: float):
    """The legend's picture of the SNARM destination disk: a blue ring, as the map draws it."""
    from matplotlib.lines import Line2D

    return Line2D(
        [], [], ls="none", marker="o", ms=10, mfc="none", mec="blue", mew=2,
        label=f"destination, within {goal_radius_m:g} m",
    )  # fmt: skip


def plot_snarm_map(study, goal_m: tuple[float, float], goal_radius_m: float, title: str | None = None):
    """The outage probability map with the optimal paths of a few starts, and the shortest ones dashed."""
    from matplotlib.patches import Circle

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.0, 6.2))
    qm = study.quality_map
    p = qm.outage_probability
    n, m = qm.shape
    x0, y0 = qm.origin_m
    res = qm.resolution_m
    extent = (x0, x0 + n * res, y0, y0 + m * res)
    # The published code drew its maps transposed; compat = "snarm-code" draws this one the same way.
    transposed = study.scenario.buildings.compat == "snarm-code"
    image = ax.imshow(p if transposed else p.T, origin="lower", extent=extent, cmap="magma_r", vmin=0, vmax=1)
    fig.colorbar(image, ax=ax, label="outage probability")
    # The three planners the report compares, in the colours of the returns' figure.
    styles = {
        "shortest": ("--", "0.7", 1.2, "shortest"),
        "binary": (":", "tab:orange", 1.8, "binary map (P_out > 0.5), same alpha"),
        "optimal": ("-", "cyan", 1.8, "optimal, T + 40 T_out"),
    }
    for name, (style, colour, lw, label) in styles.items():
        for k, t in enumerate(study.examples.get(name, [])):
            w = t.waypoints_m
            ax.plot(w[:, 0], w[:, 1], style, color=colour, lw=lw, label=label if k == 0 else None)
    starts = np.array([t.waypoints_m[0, :2] for t in study.examples["optimal"]])
    if starts.size:
        ax.plot(starts[:, 0], starts[:, 1], "o", color="white", mec="black", ms=6, zorder=5, label="start")
    ax.add_patch(Circle(goal_m, goal_radius_m, fill=False, color="blue", lw=2))
    ax.set(xlabel="x (m)", ylabel="y (m)", aspect="equal")
    ax.set(xlim=(extent[0], extent[1]), ylim=(extent[2], extent[3]))
    keep_markers_whole(ax)
    default = f"outage probability at {study.scenario.ue.altitude_m:g} m, {study.samples} fading draws"
    if transposed:
        default = "outage probability (transposed, as the SNARM code drew it)"
    ax.set_title(title or default)
    handles, _ = ax.get_legend_handles_labels()
    ax.legend(handles=[*handles, _destination_disk_handle(goal_radius_m)], ncol=2, fontsize=8, **_legend_under(ax))
    return fig


def plot_snarm_returns(study, paper_returns: dict[str, float], title: str | None = None):
    """The distribution of SNARM's return over the starts, for each planner, beside the paper's learned returns."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    lo = min(float(m.returns.min()) for m in study.methods)
    bins = np.linspace(min(lo, min(paper_returns.values())) - 50, 0, 60)
    for m, colour in zip(study.methods, ("0.6", "tab:orange", "tab:cyan"), strict=True):
        ax.hist(m.returns, bins=bins, histtype="step", lw=2, color=colour, label=f"{m.name}: mean {m.mean_return:.0f}")
    for (name, value), style in zip(paper_returns.items(), ("-", ":"), strict=True):
        ax.axvline(value, color="black", ls=style, lw=1.5, label=f"{name}: {value:.0f}")
    ax.set(xlabel="return, -(T + 40 T_out) / 0.5 s", ylabel="starts")
    ax.set_title(title or f"SNARM's return over {len(study.starts)} starts")
    ax.legend(fontsize=8)
    return fig
