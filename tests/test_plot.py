"""Figures a person reads: a key for served and outage cells, whole markers at the edge, the bound named."""

import numpy as np

from skyroute import QualityMap, plan
from skyroute.plot import plot_pair_panels, plot_paths, plot_radio_map
from skyroute.radio import Scenario, compute


def _texts(fig):
    out = []
    for ax in fig.axes:
        for legend in [c for c in ax.get_children() if c.__class__.__name__ == "Legend"]:
            out += [t.get_text() for t in legend.get_texts()]
    return out + [t.get_text() for t in fig.texts]


def _qm():
    mask = np.zeros((20, 10), dtype=bool)
    mask[8:12, :8] = True
    return QualityMap.from_outage(mask, resolution_m=10.0)


def test_every_map_figure_has_a_key_for_served_and_outage_cells():
    qm = _qm()
    t = plan(qm, (0, 0), (19, 0), alpha=2.0)
    texts = _texts(plot_paths(qm, [t]))
    assert "served (84 %)" in texts and "outage (16 %)" in texts
    radio = compute(Scenario.paper().replace(area={"cells": (12, 12)}))
    assert any(s.startswith("outage, below -3 dB") for s in _texts(plot_radio_map(radio)))


def test_edge_markers_are_not_clipped_and_a_bound_is_named():
    qm = _qm()
    t = plan(qm, (0, 0), (19, 0), max_qod_s=1.0)
    fig = plot_paths(qm, [t], title="shortest path with --max-qod-s 1")
    markers = [line for line in fig.axes[0].get_lines() if line.get_marker() in ("o", "*")]
    assert len(markers) == 2 and not any(m.get_clip_on() for m in markers)
    assert any(s.startswith("shortest within the bound") for s in _texts(fig))


def test_a_figure_that_shows_some_alphas_says_so():
    qm = _qm()
    paths = [plan(qm, (0, 0), (19, 0), alpha=a) for a in (1.0, 3.0)]
    fig = plot_pair_panels(qm, [("a", paths)], note="2 of 9 alphas shown (1, 3)")
    assert "2 of 9 alphas shown (1, 3)" in _texts(fig)


# -- The airspace: blocked cells hatched by kind, zones outlined and named ---------------------------------------


def _zoned(names=("helipad of the city hospital", "stadium of the football club")):
    """The map of `_qm` with two zones side by side (their names, placed naively, would overlap) and buildings."""
    from skyroute.obstacles import Obstacle

    qm = _qm()
    a, b, bld = (np.zeros(qm.shape, dtype=bool) for _ in range(3))
    a[2:6, 3:7] = True
    b[6:8, 3:7] = True
    bld[14:17, 1:3] = True
    zone = Obstacle.from_mask(a, names[0], "zone", {"reason": "hospital"})
    return (
        qm.with_blocked(zone)
        .with_blocked(b, name=names[1], kind="zone")
        .with_blocked(bld, name="buildings", kind="building")
    )


def _hatches(ax) -> dict[str, str]:
    """The blocked layers drawn on `ax`: gid -> hatch."""
    return {p.get_gid(): p.get_hatch() for p in ax.patches if (p.get_gid() or "").startswith("blocked")}


def test_a_map_with_two_zones_hatches_them_names_both_and_nothing_overlaps():
    from figure_checks import layout_problems

    from skyroute.plot import BLOCKED_STYLES

    qm = _zoned()
    t = plan(qm, (0, 9), (19, 9), alpha=2.0)
    fig = plot_paths(qm, [t], title="two zones")
    ax = fig.axes[0]
    assert _hatches(ax) == {"blocked zone": BLOCKED_STYLES["zone"]["hatch"], "blocked building": "////"}
    assert {"no-fly", "buildings"} <= set(_texts(fig))
    names = [a.get_text() for a in ax.texts]
    assert sorted(names) == ["helipad of the city hospital", "stadium of the football club"]
    assert layout_problems(fig) == []
    # Each zone outlined by its cells' boundary: the rings of both zones, in metres.
    outlines = [c for c in ax.collections if c.__class__.__name__ == "LineCollection"]
    assert [len(c.get_segments()) for c in outlines] == [1, 1]
    assert outlines[0].get_segments()[0].tolist() == [[20, 30], [60, 30], [60, 70], [20, 70], [20, 30]]


def test_a_map_without_blocked_cells_is_drawn_as_before():
    qm = _qm()
    fig = plot_paths(qm, [plan(qm, (0, 0), (19, 0), alpha=2.0)])
    ax = fig.axes[0]
    assert _hatches(ax) == {} and len(ax.texts) == 0 and len(ax.collections) == 0
    key = ax.artists[0] if ax.artists else [c for c in ax.get_children() if c.__class__.__name__ == "Legend"][0]
    assert [t.get_text() for t in key.get_texts()] == ["served (84 %)", "outage (16 %)", "source", "destination"]
    assert key._ncols == 4


def test_every_kind_of_obstacle_has_a_style_of_its_own():
    from skyroute.obstacles import KINDS
    from skyroute.plot import BLOCKED_STYLES

    assert set(BLOCKED_STYLES) == set(KINDS)
    for field in ("hatch", "colour", "label"):
        assert len({s[field] for s in BLOCKED_STYLES.values()}) == len(KINDS)


def test_cell_rings_filled_even_odd_are_the_cells():
    from matplotlib.path import Path

    from skyroute.plot import cell_rings

    rng = np.random.default_rng(7)
    for _ in range(20):
        cells = rng.random((int(rng.integers(1, 12)), int(rng.integers(1, 12)))) < rng.uniform(0.2, 0.8)
        rings = cell_rings(cells, start=(3, -2))
        centres = np.argwhere(np.ones_like(cells)) + 0.5 + np.array([3, -2])
        inside = np.zeros(len(centres), dtype=int)
        for r in rings:
            inside += Path(r).contains_points(centres)
        assert np.array_equal(inside % 2 == 1, cells.ravel())
        # Every boundary edge once: the rings' length is the count of True-False (and edge) sides.
        padded = np.pad(cells, 1).astype(int)
        sides = np.abs(np.diff(padded, axis=0)).sum() + np.abs(np.diff(padded, axis=1)).sum()
        assert sum(np.abs(np.diff(r, axis=0)).sum() for r in rings) == sides


def test_the_focus_area_and_a_volume_flight_show_the_zones_too():
    from figure_checks import layout_problems

    from skyroute import QualityVolume
    from skyroute.plot import plot_focus_area, plot_volume_path

    qm = _zoned()

    class Pair:
        def __init__(self, name, source, destination):
            self.name, self.source, self.destination = name, source, destination

    fig = plot_focus_area(qm, [Pair("p1", (3, 8), (19, 9)), Pair("p2", (7, 8), (19, 0))])
    assert "blocked zone" in _hatches(fig.axes[0]) and layout_problems(fig) == []
    assert {"helipad of the city hospital", "p1", "p2"} <= {a.get_text() for a in fig.axes[0].texts}
    sinr = np.where(np.stack([qm.outage] * 2, axis=2), -10.0, 10.0)
    zone = np.zeros(sinr.shape, dtype=bool)
    zone[2:6, 3:7, 0] = True  # the lower layer only
    qv = QualityVolume.from_sinr(sinr, altitudes_m=(60.0, 120.0), threshold_db=0.0).with_blocked(
        zone, name="low helipad", kind="zone"
    )
    t = plan(qv, (0, 0, 0), (19, 0, 0), alpha=2.0)
    fig = plot_volume_path(qv, t)
    assert _hatches(fig.axes[0]) == {"blocked zone": "xxx"} and [a.get_text() for a in fig.axes[0].texts] == [
        "low helipad"
    ]
    assert layout_problems(fig) == []


def test_the_radio_map_figure_draws_the_blocked_cells_of_its_map():
    from figure_checks import layout_problems

    radio = compute(Scenario.paper().replace(area={"cells": (20, 10)}))
    qm = radio.quality_map()
    zoned = _zoned()
    grid = qm.with_blocked(zoned.obstacles)
    fig = plot_radio_map(radio, grid=grid)
    ax = fig.axes[0]
    assert set(_hatches(ax)) == {"blocked zone", "blocked building"}
    assert {"no-fly", "buildings"} <= set(_texts(fig))
    zones = sorted(o.name for o in zoned.obstacles.items if o.kind == "zone")
    assert sorted(t.get_text() for t in ax.texts if t.get_text()) == zones  # the boresights' arrows have no text
    assert layout_problems(fig) == []
    assert _hatches(plot_radio_map(radio).axes[0]) == {}


def test_a_volume_flights_profile_shows_the_zone_it_climbs_over():
    from skyroute import QualityVolume
    from skyroute.plot import plot_volume_path

    qv = QualityVolume.from_outage(np.zeros((30, 20, 3), bool), 10.0, [60.0, 120.0, 200.0])
    low = np.zeros(qv.shape, dtype=bool)
    low[12:18, :, 0] = True  # a zone across the whole width at 60 m only: the flight climbs over it
    qv = qv.with_blocked(low, name="low zone", kind="zone")
    t = plan(qv, (0, 10, 0), (29, 10, 0), alpha=2.0, climb_cost=0.1)
    assert t.cells[:, 2].max() == 1
    fig = plot_volume_path(qv, t)
    side = fig.axes[1]
    drawn = [p for p in side.patches if p.get_gid() == "blocked zone under the route"]
    assert len(drawn) == 1
    x0, y0, x1, y1 = drawn[0].get_path().get_extents().extents
    assert (y0, y1) == (50.0, 90.0)  # the 60 m layer, down to the axis and halfway to the 120 m one
    assert "no-fly along the route" in _texts(fig)
    bare = QualityVolume.from_outage(np.zeros((30, 20, 3), bool), 10.0, [60.0, 120.0, 200.0])
    fig = plot_volume_path(bare, plan(bare, (0, 10, 0), (29, 10, 0)))
    assert not [p for p in fig.axes[1].patches if (p.get_gid() or "").startswith("blocked")]


def test_a_long_zone_name_by_the_edge_stays_inside_the_axes():
    """An equal-aspect map shrinks its axes when drawn: the names are placed in the shrunk box, not the first one."""
    from figure_checks import layout_problems

    qm = QualityMap.from_outage(np.zeros((61, 61), dtype=bool), resolution_m=10.0)
    zone = np.zeros(qm.shape, dtype=bool)
    zone[24:37, 54:61] = True  # at the top, in the middle, with a path across the map
    qm = qm.with_blocked(zone, name="Very Long Hospital Helicopter Landing Site North", kind="zone")
    fig = plot_paths(qm, [plan(qm, (0, 0), (60, 60), alpha=2.0)])
    fig.canvas.draw()
    assert layout_problems(fig) == []
