"""Buildings block the cells they stand in, plus a clearance: hand-computed cells, an independent oracle, the faces.

The rule (radio/buildings.py, docs/airspace.md): a cell, at its centre (x, y)
and its layer's altitude z, is blocked when (x, y) lies within
wall_clearance_m of a footprint (on it, or at most that far from it) and
z < roof + roof_clearance_m.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import run_cli

from skyroute import QualityMap, QualityVolume, plan
from skyroute.errors import InvalidInputError
from skyroute.qmap import load_grid
from skyroute.radio import RadioMap, Scenario
from skyroute.radio.buildings import Buildings, blocked_cells, read_buildings

# Cells of 10 m from (0, 0): centres 5, 15, 25, ... m.
CENTRES = np.arange(8) * 10.0 + 5.0
# One box: x 30..50 m, y 20..30 m, 50 m tall.
BOX = Buildings(np.array([[30.0, 20.0, 50.0, 30.0, 50.0]]))


def _cells(mask) -> set[tuple[int, ...]]:
    return {tuple(int(v) for v in c) for c in np.argwhere(mask)}


def test_one_box_blocks_the_hand_computed_cells_with_its_clearances():
    mask = blocked_cells(BOX, CENTRES, CENTRES, [10.0, 40.0, 53.0, 60.0], roof_clearance_m=3.0, wall_clearance_m=5.0)
    # Within 5 m of x 30..50: centres 25 (exactly 5 m out), 35, 45, 55 (exactly 5 m out): i = 2..5.
    # Within 5 m of y 20..30: centres 15, 25, 35 (5 m out each): j = 1..3. The corners (25, 15), (55, 35) and the
    # like lie 7.07 m from the box: free. Below 50 + 3 m: the layers at 10 and 40 m; 53 m is not below 53 m.
    layer = {(3, 1), (3, 2), (3, 3), (4, 1), (4, 2), (4, 3), (2, 2), (5, 2)}
    assert _cells(mask) == {(i, j, k) for i, j in layer for k in (0, 1)}
    # Without clearances: the centres on the footprint (35 and 45 by 25), below the roof (40 m, not 53 m).
    bare = blocked_cells(BOX, CENTRES, CENTRES, [10.0, 40.0, 53.0], roof_clearance_m=0.0, wall_clearance_m=0.0)
    assert _cells(bare) == {(3, 2, 0), (4, 2, 0), (3, 2, 1), (4, 2, 1)}
    # One altitude: a map's one layer.
    assert _cells(blocked_cells(BOX, CENTRES, CENTRES, 52.9)) == layer
    assert not blocked_cells(BOX, CENTRES, CENTRES, 53.0).any()


def test_a_polygon_footprint_blocks_the_hand_computed_cells():
    # A right triangle (0, 0), (40, 0), (0, 40), 20 m tall, on cells of 10 m from (-20, -20): centres -15, -5, 5, ...
    tri = Buildings(np.zeros((0, 5)), np.array([[0.0, 0.0], [40.0, 0.0], [0.0, 40.0]]), np.array([0, 3]), [20.0])
    centres = np.arange(8) * 10.0 - 15.0
    mask = blocked_cells(tri, centres, centres, [10.0, 30.0], roof_clearance_m=3.0, wall_clearance_m=6.0)
    # On or in it: x + y <= 40 for centres 5..35 (i, j = 2..5; (5, 35) and the like lie on the hypotenuse).
    inside = {(2, 2), (2, 3), (2, 4), (2, 5), (3, 2), (3, 3), (3, 4), (4, 2), (4, 3), (5, 2)}
    # 5 m from a leg (x = -5 or y = -5 beside it); the corners (-5, -5), (-5, 45), (45, -5) lie 7.07 m from a vertex,
    # and x + y = 50 lies 7.07 m from the hypotenuse: free.
    legs = {(1, 2), (1, 3), (1, 4), (1, 5), (2, 1), (3, 1), (4, 1), (5, 1)}
    assert _cells(mask) == {(i, j, 0) for i, j in inside | legs}  # 30 m is above 20 + 3 m


def test_a_footprint_file_blocks_as_its_boxes(tmp_path):
    BOX.save(tmp_path / "b.csv")
    assert np.array_equal(
        blocked_cells(read_buildings(tmp_path / "b.csv"), CENTRES, CENTRES, [10.0, 60.0]),
        blocked_cells(BOX, CENTRES, CENTRES, [10.0, 60.0]),
    )


def test_random_footprints_match_shapely():
    """Seeded boxes and polygons against shapely's distance (GEOS), cell by cell."""
    shapely = pytest.importorskip("shapely")
    rng = np.random.default_rng(7)
    boxes = []
    for _ in range(12):
        x0, y0 = rng.uniform(-20, 180, 2)
        w, d = rng.uniform(3, 40, 2)
        boxes.append([x0, y0, x0 + w, y0 + d, rng.uniform(5, 60)])
    rings, heights = [], []
    for _ in range(6):  # star-shaped polygons: simple by construction
        cx, cy = rng.uniform(0, 160, 2)
        angles = np.sort(rng.uniform(0, 2 * np.pi, 7))
        radii = rng.uniform(4, 25, 7)
        rings.append(np.column_stack([cx + radii * np.cos(angles), cy + radii * np.sin(angles)]))
        heights.append(rng.uniform(5, 60))
    start = np.concatenate([[0], np.cumsum([len(r) for r in rings])])
    city = Buildings(np.array(boxes), np.concatenate(rings), start, np.array(heights))
    centres = np.arange(-2.5, 185.0, 5.0)
    altitudes = [8.0, 30.0, 50.0]
    got = blocked_cells(city, centres, centres, altitudes, roof_clearance_m=2.5, wall_clearance_m=4.0)
    shapes = [shapely.box(*b[:4]) for b in boxes] + [shapely.Polygon(r) for r in rings]
    tops = [b[4] for b in boxes] + heights
    x, y = np.meshgrid(centres, centres, indexing="ij")
    points = shapely.points(x.ravel(), y.ravel())
    expected = np.zeros(got.shape, dtype=bool)
    for shape, top in zip(shapes, tops, strict=True):
        near = shapely.dwithin(shape, points, 4.0).reshape(x.shape)
        for k, z in enumerate(altitudes):
            if z < top + 2.5:
                expected[:, :, k] |= near
    assert expected.any() and np.array_equal(got, expected)


def _radio_map(scenario: Scenario, altitude_m: float) -> RadioMap:
    """A radio map of `scenario`'s area at `altitude_m`, with made-up SINR (the buildings' cells need none)."""
    n, m = scenario.area.cells
    res = scenario.area.resolution_m
    x0, y0 = scenario.area.origin_m
    sinr = np.full((n, m), 3.0)
    return RadioMap(sinr, np.zeros((n, m), np.int16), sinr, x0 + (np.arange(n) + 0.5) * res,
                    y0 + (np.arange(m) + 0.5) * res, altitude_m, scenario)  # fmt: skip


def test_a_snarm_city_volume_blocks_every_buildings_cells():
    s = Scenario.packaged("snarm")
    city = s.city()
    altitudes = [10.0, 60.0, 100.0]
    qv = QualityVolume.from_radio_maps([_radio_map(s, h) for h in altitudes])
    (ob,) = qv.obstacles.items
    assert (ob.name, ob.kind, ob.label) == ("buildings", "building", "buildings")
    assert ob.info == {"roof_clearance_m": 3.0, "wall_clearance_m": 5.0}
    centres = (np.arange(200) + 0.5) * 10.0
    for x0, y0, x1, y1, h in city.boxes:
        # The cells whose centres lie on the footprint, by the cell index of each edge.
        i = np.flatnonzero((centres >= x0) & (centres <= x1))
        j = np.flatnonzero((centres >= y0) & (centres <= y1))
        assert i.size and j.size
        for k, z in enumerate(altitudes):
            assert qv.blocked[np.ix_(i, j, [k])].all() == (z < h + 3.0)
    # Its tallest roof is 90 m: nothing at 100 m; the share built on plus its clearance at 10 m.
    assert not qv.blocked[:, :, 2].any()
    assert 0.3 < qv.blocked[:, :, 0].mean() < 0.7
    # The clearances change the blocked cells; and a volume may do without them.
    tight = QualityVolume.from_radio_maps([_radio_map(s, h) for h in altitudes], wall_clearance_m=0.0)
    assert tight.blocked.sum() < qv.blocked.sum() and (tight.blocked <= qv.blocked).all()
    assert QualityVolume.from_radio_maps([_radio_map(s, 10.0)], buildings=False).obstacles is None


def test_a_map_at_a_height_and_its_file_keep_the_buildings(tmp_path):
    s = Scenario.packaged("snarm")
    radio = _radio_map(s, 40.0)
    qm = radio.quality_map()
    expected = blocked_cells(s.city(), radio.x_m, radio.y_m, 40.0)
    assert np.array_equal(qm.blocked, expected) and qm.obstacles.names_at(np.argwhere(expected)[0]) == ["buildings"]
    radio.save(tmp_path / "r.npz", roof_clearance_m=10.0)
    loaded = load_grid(tmp_path / "r.npz")
    assert np.array_equal(loaded.blocked, blocked_cells(s.city(), radio.x_m, radio.y_m, 40.0, roof_clearance_m=10.0))
    assert loaded.obstacles.items[0].info["roof_clearance_m"] == 10.0
    # At 100 m the city blocks nothing, and nothing is kept.
    assert _radio_map(s, 100.0).quality_map().obstacles is None
    # The paper's scenario has no buildings.
    assert _radio_map(Scenario.paper().replace(area={"cells": (4, 3)}), 30.0).quality_map().obstacles is None


def test_buildings_block_a_grid_of_their_frame():
    qv = BOX.block(QualityVolume.from_outage(np.zeros((8, 8, 2), bool), 10.0, [40.0, 60.0]))
    assert _cells(qv.blocked) == {
        (3, 1, 0),
        (3, 2, 0),
        (3, 3, 0),
        (4, 1, 0),
        (4, 2, 0),
        (4, 3, 0),
        (2, 2, 0),
        (5, 2, 0),
    }
    with pytest.raises(InvalidInputError, match="the map has no height"):
        BOX.block(QualityMap.from_outage(np.zeros((8, 8), bool)))
    for bad, name in ((dict(roof_clearance_m=-1), "roof_clearance_m"), (dict(wall_clearance_m=np.nan), "wall_clear")):
        with pytest.raises(InvalidInputError, match=f"{name}.* must be a finite number >= 0"):
            blocked_cells(BOX, CENTRES, CENTRES, 10.0, **bad)


def test_a_plan_through_a_building_goes_round_or_over_it():
    # A wall of a building across the volume's lower layer, 30 m tall: a flight at 20 m climbs over it to 60 m.
    wall = Buildings(np.array([[40.0, -10.0, 50.0, 90.0, 30.0]]))
    qv = wall.block(QualityVolume.from_outage(np.zeros((9, 8, 2), bool), 10.0, [20.0, 60.0]), wall_clearance_m=0.0)
    assert qv.blocked[4, :, 0].all() and not qv.blocked[:, :, 1].any()
    t = plan(qv, (0, 3, 0), (8, 3, 0))
    assert not qv.blocked[tuple(np.asarray(t.cells).T)].any() and np.asarray(t.cells)[:, 2].max() == 1


# -- The CLI -------------------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def city_toml(tmp_path_factory):
    """The paper's network over a 12 x 9 area with one 50 m building in it, from a footprint file."""
    d = tmp_path_factory.mktemp("city")
    Buildings(np.array([[850.0, -1080.0, 890.0, -1040.0, 50.0]])).save(d / "b.csv")
    toml = d / "city.toml"
    toml.write_text('[area]\ncells = [12, 9]\n[buildings]\nsource = "file"\nfile = "b.csv"\n')
    return toml


# The building over the area's cells of 10 m from (800, -1100) m (centres 805 + 10 i, -1095 + 10 j): its footprint
# holds the centres i = 5..8, j = 2..5; 5 m out lie i = 4 and 9 beside it, j = 1 and 6 above and below it.
ON_FOOTPRINT = {(i, j) for i in range(5, 9) for j in range(2, 6)}
WITHIN_5_M = (
    ON_FOOTPRINT | {(i, j) for i in (4, 9) for j in range(2, 6)} | {(i, j) for i in range(5, 9) for j in (1, 6)}
)


def test_map_blocks_the_buildings_of_its_scenario(capsys, tmp_path, city_toml):
    code, out, err = run_cli(capsys, "map", "--scenario", city_toml, "--heights", "40,60", "--out", tmp_path / "v.npz")
    assert code == 0, err
    qv = load_grid(tmp_path / "v.npz")
    assert _cells(qv.blocked) == {(i, j, 0) for i, j in WITHIN_5_M}  # 60 m is above 50 + 3 m
    assert qv.obstacles.items[0].name == "buildings"
    assert "buildings block 32 cells of the volume (3 m above the roofs, 5 m from the walls)" in out
    code, out, err = run_cli(capsys, "map", "--scenario", city_toml, "--height", 40, "--wall-clearance-m", 0,
                             "--roof-clearance-m", 20, "--out", tmp_path / "m.npz")  # fmt: skip
    assert code == 0, err
    assert _cells(load_grid(tmp_path / "m.npz").blocked) == ON_FOOTPRINT
    assert "buildings block 16 cells at 40 m (20 m above the roofs, 0 m from the walls); kept in" in out


@pytest.mark.parametrize(
    "args, message",
    [
        (("--scenario", "paper", "--roof-clearance-m", 2), "--roof-clearance-m applies where the scenario has buil"),
        (("--wall-clearance-m", -1), "--wall-clearance-m must be a finite number >= 0, got -1.0."),
    ],
)
def test_map_refuses_a_clearance_by_name(capsys, tmp_path, city_toml, args, message):
    args = args if "--scenario" in args else ("--scenario", city_toml, *args)
    code, _, err = run_cli(capsys, "map", *args, "--out", tmp_path / "m.npz")
    assert code == 1 and message in err and err.count("\n") == 1, err
    assert not (tmp_path / "m.npz").exists()
