"""Figures: quality maps with paths, and metric curves.

matplotlib is imported lazily, with the non-interactive Agg backend, so that
importing skyroute stays fast and works without a display.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence

import numpy as np

from ._atomic import atomic_path
from ._text import plural
from .metrics import Trajectory
from .qmap import QualityMap

__all__ = [
    "PATH_COLOURS",
    "alpha_label",
    "draw_map",
    "plot_antenna",
    "plot_front",
    "plot_metric_curves",
    "plot_pair_panels",
    "plot_paths",
    "plot_radio_map",
    "readable",
    "save_figure",
]

# Served cells grey, outage cells black, as in the paper's Figs. 2-3.
_SERVED_GREY = 0.78
PATH_COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#17becf", "#e377c2", "#8c564b")


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def alpha_label(alpha: float) -> str:
    """``"inf"`` or the shortest decimal form of `alpha`."""
    return "inf" if math.isinf(alpha) else f"{alpha:g}"


def draw_map(ax, qm: QualityMap) -> None:
    """Draw `qm` on `ax`: served cells grey, outage cells black (with a key), axes in metres."""
    from matplotlib.patches import Patch

    image = np.where(qm.outage, 0.0, _SERVED_GREY)
    x0, x1, y0, y1 = qm.extent_m
    ax.imshow(image.T, origin="lower", extent=(x0, x1, y0, y1), cmap="gray", vmin=0, vmax=1, interpolation="nearest")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")
    share = 100 * qm.outage_share
    key = [
        Patch(facecolor=str(_SERVED_GREY), edgecolor="black", lw=0.5, label=f"served ({100 - share:.0f} %)"),
        Patch(facecolor="black", edgecolor="black", label=f"outage ({share:.0f} %)"),
    ]
    # The key sits under the axis label, where it hides no cell; add_artist keeps it beside the paths' legend.
    ax.add_artist(
        ax.legend(handles=key, loc="upper center", bbox_to_anchor=(0.5, -0.09), ncol=2, fontsize=7, frameon=False)
    )


def readable(text_artist) -> None:
    """A dark outline, so that white labels read on grey served cells and black outage cells alike."""
    from matplotlib import patheffects

    text_artist.set_path_effects([patheffects.withStroke(linewidth=2.5, foreground="black")])


def plot_paths(
    qm: QualityMap,
    trajectories: Sequence[Trajectory],
    labels: Sequence[str] | None = None,
    title: str | None = None,
    ax=None,
):
    """Draw trajectories over the map; returns the figure.

    Each path is a line through its cell centres, with the source marked by a
    circle and the destination by a star.
    """
    plt = _pyplot()
    if ax is None:
        fig, ax = plt.subplots(figsize=(6.4, 6.0))
    else:
        fig = ax.figure
    draw_map(ax, qm)
    for n, t in enumerate(trajectories):
        if labels:
            label = labels[n]
        elif t.model == "constrained":
            label = f"shortest within the bound (longest outage {t.max_qod_s:.1f} s)"
        else:
            label = f"alpha = {alpha_label(t.alpha)}"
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
        s, d = trajectories[0].waypoints_m[0], trajectories[0].waypoints_m[-1]
        # Not clipped: a source or destination on the map's edge keeps its whole marker.
        ax.plot(*s, "o", color="white", mec="black", ms=9, zorder=5, clip_on=False)
        ax.plot(*d, "*", color="white", mec="black", ms=13, zorder=5, clip_on=False)
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=1, fontsize=8, frameon=False)
    if title:
        ax.set_title(title)
    fig.tight_layout()
    return fig


def save_figure(fig, path: str | os.PathLike, dpi: int = 150) -> None:
    """Write `fig` atomically (format from the suffix) and close it."""
    plt = _pyplot()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, bbox_inches="tight")
    plt.close(fig)


def plot_radio_map(radio_map, ax=None):
    """SINR map with the outage cells hatched, the sites and their sector boresights."""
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
                ax.plot(sx, sy, "^", color="red", mec="white", ms=9, clip_on=False, zorder=5)
                for b in cells.boresight_deg[site_of == k]:
                    ax.annotate(
                        "",
                        xy=(sx + arrow * math.cos(math.radians(b)), sy + arrow * math.sin(math.radians(b))),
                        xytext=(sx, sy),
                        arrowprops={"arrowstyle": "->", "color": "red", "lw": 1.2},
                    )
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")
    share = 100 * radio_map.outage_share()
    ax.set_title(f"SINR at {radio_map.height_m:g} m; hatched: below {threshold:g} dB ({share:.1f} %)")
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
    ax.legend(
        handles=key, loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=2, fontsize=8, frameon=True, facecolor="0.6"
    )
    fig.tight_layout()
    return fig


_MODEL_STYLES = {"paper": "-", "additive": "--"}
_ALGORITHM_TITLES = {"dijkstra": "modified Dijkstra", "astar": "modified A*"}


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


def plot_pair_panels(qm: QualityMap, panels, title: str | None = None, note: str | None = None):
    """Trajectories on the map, one panel per (subtitle, trajectories) item (Figs. 2-3).

    `note` is printed under the panels, e.g. which alphas of a sweep they show.
    """
    plt = _pyplot()
    fig, axes = plt.subplots(1, len(panels), figsize=(6.0 * len(panels), 6.6), squeeze=False)
    for ax, (subtitle, trajectories) in zip(axes[0], panels, strict=True):
        plot_paths(qm, trajectories, ax=ax, title=subtitle)
    if note:
        fig.text(0.5, 0.005, note, ha="center", va="bottom", fontsize=8, style="italic")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def plot_front(front, sweeps: dict | None = None, ax=None):
    """Length against outage time: the Pareto front, with alpha-swept paths overlaid.

    `sweeps` maps a label to trajectories planned at several alphas; each is
    drawn as markers annotated with alpha, so the gap to the front shows.
    """
    plt = _pyplot()
    if ax is None:
        fig, ax = plt.subplots(figsize=(7.0, 5.0))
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
    for n, (label, trajs) in enumerate((sweeps or {}).items()):
        if not trajs:
            continue
        ax.plot(
            [t.outage_s for t in trajs],
            [t.length_m for t in trajs],
            markers[n % len(markers)],
            ms=7,
            mfc="none",
            color=PATH_COLOURS[n % len(PATH_COLOURS)],
            label=label,
        )
        # One label per distinct point, listing every alpha that lands on it.
        points: dict[tuple[float, float], list[str]] = {}
        for t in trajs:
            points.setdefault((round(t.outage_s, 9), round(t.length_m, 9)), []).append(alpha_label(t.alpha))
        for (x, y), alphas in points.items():
            ax.annotate(
                ", ".join(alphas),
                (x, y),
                xytext=(4, 3 + 8 * n),
                textcoords="offset points",
                fontsize=7,
                color=PATH_COLOURS[n % len(PATH_COLOURS)],
            )
    ax.set_xlabel(f"time in outage (s) at {front[0].speed_mps:g} m/s" if front else "time in outage (s)")
    ax.set_ylabel("path length (m)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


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
    draw_map(top, qv.layer(k_most))
    xyz = t.waypoints_m
    top.plot(xyz[:, 0], xyz[:, 1], "-", color="white", lw=1.0, zorder=3)
    lo, hi = float(qv.altitudes_m[0]), float(qv.altitudes_m[-1])
    dots = top.scatter(
        xyz[:, 0], xyz[:, 1], c=xyz[:, 2], cmap="plasma", vmin=lo, vmax=max(hi, lo + 1.0), s=10, zorder=4, clip_on=False
    )
    fig.colorbar(dots, ax=top, label="altitude (m)", shrink=0.8)
    top.plot(*xyz[0, :2], "o", color="white", mec="black", ms=8, zorder=5, clip_on=False)
    top.plot(*xyz[-1, :2], "*", color="white", mec="black", ms=12, zorder=5, clip_on=False)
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
    return fig


def plot_altitude_study(study, title: str | None = None):
    """The cost of a pair at each constant height, and the best one beside the path that may climb."""
    plt = _pyplot()
    fig, (costs, top, side) = plt.subplots(1, 3, figsize=(16.0, 5.0), gridspec_kw={"width_ratios": [0.8, 1.0, 1.2]})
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
    k = study.volume.layer_at(study.best_height_m)
    draw_map(top, study.volume.layer(k))
    for n, (t, label) in enumerate(
        (
            (study.best, f"best constant height, {study.best_height_m:g} m"),
            (study.through, f"through the layers, from {low:g} m"),
        )
    ):
        top.plot(t.waypoints_m[:, 0], t.waypoints_m[:, 1], ("-", "--")[n], color=PATH_COLOURS[n], lw=1.8, label=label)
    top.plot(*study.best.waypoints_m[0, :2], "o", color="white", mec="black", ms=8, clip_on=False, zorder=5)
    top.plot(*study.best.waypoints_m[-1, :2], "*", color="white", mec="black", ms=12, clip_on=False, zorder=5)
    top.legend(fontsize=7, loc="upper left")
    top.set_title(f"top view over the {study.best_height_m:g} m layer (its outage)", fontsize=9)
    for n, t in enumerate((study.best, study.through)):
        xyz = t.waypoints_m if t.waypoints_m.shape[1] == 3 else None
        step = np.sqrt((np.diff(t.waypoints_m[:, :2], axis=0) ** 2).sum(axis=1))
        flown = np.concatenate(([0.0], np.cumsum(step)))
        z = xyz[:, 2] if xyz is not None else np.full(flown.size, study.best_height_m)
        side.plot(flown, z, ("-", "--")[n], color=PATH_COLOURS[n], lw=1.6)
    side.set_xlabel("distance flown over the ground (m)")
    side.set_ylabel("altitude (m)")
    for a in study.volume.altitudes_m:
        side.axhline(a, color="0.85", lw=0.6, zorder=0)
    t3 = study.through
    side.set_title(
        f"constant: {study.best.length_m:.0f} m, {study.best.outage_m:.0f} m in outage; through the layers: "
        f"{t3.length_m:.0f} m, {t3.outage_m:.0f} m in outage, climb {t3.climb_m:.0f} m",
        fontsize=9,
    )
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def plot_snarm_city(study, title: str | None = None):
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
    from .experiments.snarm import DESTINATION_M, GOAL_RADIUS_M

    ax.add_patch(Circle(DESTINATION_M, GOAL_RADIUS_M, fill=False, color="blue", lw=2, label="destination"))
    side = study.scenario.buildings.side_m
    ax.set(xlim=(0, side), ylim=(0, side), xlabel="x (m)", ylabel="y (m)", aspect="equal")
    ax.set_title(title or f"P.1410 city: {len(boxes)} buildings, {cells.site_xy_m.shape[0]} sites")
    ax.legend(loc="upper left", fontsize=8)
    return fig


def plot_snarm_map(study, title: str | None = None):
    """The outage probability map with the optimal paths of a few starts, and the shortest ones dashed."""
    from matplotlib.patches import Circle

    from .experiments.snarm import DESTINATION_M, GOAL_RADIUS_M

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
    for k, (opt, short) in enumerate(zip(study.examples["optimal"], study.examples["shortest"], strict=True)):
        w_o, w_s = opt.waypoints_m, short.waypoints_m
        ax.plot(w_s[:, 0], w_s[:, 1], "--", color="0.7", lw=1.2, label="shortest" if k == 0 else None)
        ax.plot(w_o[:, 0], w_o[:, 1], "-", color="cyan", lw=1.8, label="optimal, T + 40 T_out" if k == 0 else None)
        ax.plot(w_o[0, 0], w_o[0, 1], "o", color="cyan", mec="black", ms=6)
    ax.add_patch(Circle(DESTINATION_M, GOAL_RADIUS_M, fill=False, color="blue", lw=2))
    ax.set(xlabel="x (m)", ylabel="y (m)", aspect="equal")
    default = f"outage probability at {study.scenario.ue.height_m:g} m, {study.samples} fading draws"
    if transposed:
        default = "outage probability (transposed, as the SNARM code drew it)"
    ax.set_title(title or default)
    ax.legend(loc="lower left", fontsize=8)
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
