"""A figure a person can read, checked from matplotlib's own extents after a draw.

:func:`layout_problems` walks every axes of a figure and returns one sentence per defect:

- two pieces of text (titles, axis and tick labels, annotations, figure texts, legends as
  whole boxes) whose boxes overlap;
- a marker (a Line2D's marker, a scatter's dot) that is not wholly inside its axes;
- an annotation without a leader line that sits far from the point it labels;
- a label of a point (an annotation) whose text leaves its axes;
- blocked cells hatched (a patch whose gid is ``"blocked KIND"``) that no key of their axes names, and a
  zone outlined (a collection whose gid is ``"zone NAME"``) whose name no text of its axes gives.
"""

from __future__ import annotations

import numpy as np
from matplotlib.axis import Axis
from matplotlib.legend import Legend
from matplotlib.markers import MarkerStyle
from matplotlib.text import Annotation, Text
from matplotlib.transforms import Bbox

#: Pixels two boxes may share before they count as overlapping (anti-aliasing, rounding).
TOLERANCE_PX = 0.5
#: How far, in points, an annotation without a leader line may sit from its point.
NEAR_PT = 12.0


def _tick_labels(axis: Axis) -> list[Text]:
    """The tick labels drawn: visible, non-empty, at a tick inside the view interval."""
    locs = axis.get_majorticklocs()
    lo, hi = sorted(axis.get_view_interval())
    span = hi - lo
    out = []
    for tick, loc in zip(axis.get_major_ticks(len(locs)), locs, strict=False):
        if not lo - 1e-9 * span <= loc <= hi + 1e-9 * span:
            continue
        for label in (tick.label1, tick.label2):
            if label.get_visible() and label.get_text().strip():
                out.append(label)
    return out


def _texts(fig) -> list[tuple[str, Text | Legend]]:
    """Every piece of text drawn, named for the report; a legend is one box."""
    items: list[tuple[str, Text | Legend]] = []
    for t in fig.texts:
        items.append((f"figure text {t.get_text()!r}", t))
    if fig._suptitle is not None:
        items.append((f"suptitle {fig._suptitle.get_text()!r}", fig._suptitle))
    for leg in fig.legends:
        items.append(("figure legend", leg))
    for n, ax in enumerate(fig.axes):
        where = f"axes {n}"
        for title in (ax.title, ax._left_title, ax._right_title):
            items.append((f"{where} title {title.get_text()!r}", title))
        for axis, name in ((ax.xaxis, "x"), (ax.yaxis, "y")):
            items.append((f"{where} {name} label {axis.label.get_text()!r}", axis.label))
            items.append((f"{where} {name} offset text", axis.offsetText))
            for label in _tick_labels(axis):
                items.append((f"{where} {name} tick label {label.get_text()!r}", label))
        for t in ax.texts:
            items.append((f"{where} text {t.get_text()!r}", t))
        for leg in [c for c in ax.get_children() if isinstance(c, Legend)]:
            items.append((f"{where} legend", leg))
    out, seen = [], set()
    for name, artist in items:
        # The suptitle is one of the figure's texts too: each artist once.
        if id(artist) in seen or not artist.get_visible():
            continue
        seen.add(id(artist))
        if not artist.get_visible():
            continue
        if isinstance(artist, Text) and not artist.get_text().strip():
            continue
        out.append((name, artist))
    return out


def _overlap(a: Bbox, b: Bbox) -> bool:
    return min(a.x1, b.x1) - max(a.x0, b.x0) > TOLERANCE_PX and min(a.y1, b.y1) - max(a.y0, b.y0) > TOLERANCE_PX


def _inside(point_px, radius_px: float, box: Bbox) -> bool:
    x, y = point_px
    t = TOLERANCE_PX
    return (
        box.x0 - t <= x - radius_px and x + radius_px <= box.x1 + t and box.y0 - t <= y - radius_px
        and y + radius_px <= box.y1 + t
    )  # fmt: skip


def _marker_radius_pt(line) -> float:
    """How far a line's marker reaches from its point, in points: its path's extent, its edge and a
    miter's tip (a full edge width covers the miter of a triangle's or a star's points)."""
    style = MarkerStyle(line.get_marker())
    reach = float(np.abs(style.get_path().transformed(style.get_transform()).vertices).max())
    return reach * line.get_markersize() + line.get_markeredgewidth()


def _marker_problems(fig, name_of_axes) -> list[str]:
    problems = []
    px_per_pt = fig.dpi / 72.0
    for ax in fig.axes:
        box = ax.get_window_extent()
        for line in ax.get_lines():
            if (
                not line.get_visible()
                or line.get_marker() in (None, "None", "none", "", " ")
                or line.get_markersize() <= 0
            ):
                continue
            xy = np.column_stack([np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)])
            xy = xy[np.isfinite(xy).all(axis=1)]
            if not xy.size:
                continue
            radius = _marker_radius_pt(line) * px_per_pt
            for p in line.get_transform().transform(xy):
                if not _inside(p, radius, box):
                    problems.append(
                        f"{name_of_axes(ax)}: a {line.get_marker()!r} marker of {line.get_label()!r} at "
                        f"{line.get_transform().inverted().transform(p).round(1).tolist()} is not inside its axes"
                    )
                    break
        for coll in ax.collections:
            offsets = np.asarray(coll.get_offsets(), float)
            sizes = getattr(coll, "get_sizes", lambda: [])()
            if not coll.get_visible() or offsets.size == 0 or len(sizes) == 0 or offsets.shape[0] < 1:
                continue
            # A scatter's sizes are areas in points squared.
            radius = np.sqrt(np.max(sizes)) / 2 * px_per_pt
            points = coll.get_offset_transform().transform(offsets[np.isfinite(offsets).all(axis=1)])
            for p in points:
                if not _inside(p, radius, box):
                    problems.append(
                        f"{name_of_axes(ax)}: a dot of a scatter at {p.round(1).tolist()} px is not inside its axes"
                    )
                    break
    return problems


def _airspace_problems(fig, name_of_axes) -> list[str]:
    from skyroute.plot import BLOCKED_STYLES

    problems = []
    for ax in fig.axes:
        keyed = {t.get_text() for leg in ax.get_children() if isinstance(leg, Legend) for t in leg.get_texts()}
        named = {t.get_text() for t in ax.texts}
        for patch in ax.patches:
            gid = patch.get_gid() or ""
            if gid.startswith("blocked ") and BLOCKED_STYLES[gid.removeprefix("blocked ")]["label"] not in keyed:
                problems.append(f"{name_of_axes(ax)}: the {gid} cells are hatched without a key")
        for coll in ax.collections:
            gid = coll.get_gid() or ""
            if gid.startswith("zone ") and gid.removeprefix("zone ") not in named:
                problems.append(f"{name_of_axes(ax)}: the {gid} is outlined without its name")
    return problems


def layout_problems(fig) -> list[str]:
    """One sentence per overlap of text, marker outside its axes, label far from its point or out of its
    axes, or blocked cells without their key or zone name."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    index = {id(ax): n for n, ax in enumerate(fig.axes)}

    def name_of_axes(ax) -> str:
        return f"axes {index[id(ax)]} ({ax.get_title()!r})"

    # An annotation's own extent takes in its leader line: the text's box is Text's.
    texts = [
        (name, a, (Text.get_window_extent(a, renderer) if isinstance(a, Text) else a.get_window_extent(renderer)))
        for name, a in _texts(fig)
    ]
    texts = [(n, a, b) for n, a, b in texts if b.width > 0 and b.height > 0]
    problems = []
    for i in range(len(texts)):
        for j in range(i + 1, len(texts)):
            if _overlap(texts[i][2], texts[j][2]):
                problems.append(f"{texts[i][0]} overlaps {texts[j][0]}")
    problems += _marker_problems(fig, name_of_axes)
    problems += _airspace_problems(fig, name_of_axes)
    for ax in fig.axes:
        frame = ax.get_window_extent(renderer)
        for t in ax.texts:
            if not isinstance(t, Annotation) or not t.get_text().strip():
                continue
            point = t.xycoords if isinstance(t.xycoords, str) else None
            if point not in ("data", None):
                continue
            box = Text.get_window_extent(t, renderer)
            if not (
                frame.x0 - TOLERANCE_PX <= box.x0 and box.x1 <= frame.x1 + TOLERANCE_PX
                and frame.y0 - TOLERANCE_PX <= box.y0 and box.y1 <= frame.y1 + TOLERANCE_PX
            ):  # fmt: skip
                problems.append(f"{name_of_axes(ax)}: the label {t.get_text()!r} leaves its axes")
            if t.arrow_patch is not None:
                continue
            x, y = ax.transData.transform(t.xy)
            dx = max(box.x0 - x, 0.0, x - box.x1)
            dy = max(box.y0 - y, 0.0, y - box.y1)
            if np.hypot(dx, dy) > NEAR_PT * fig.dpi / 72.0:
                problems.append(
                    f"{name_of_axes(ax)}: the label {t.get_text()!r} is {np.hypot(dx, dy) / fig.dpi * 72:.0f} pt "
                    "from its point, without a leader line"
                )
    return problems
