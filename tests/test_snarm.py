"""Buildings, fading and the SNARM study: against brute force, an independent Monte Carlo and scipy."""

import csv
import math

import numpy as np
import pytest
from conftest import run_cli as run
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

import skyroute
from skyroute import QualityMap
from skyroute.errors import ScenarioError
from skyroute.radio import Scenario, compute, prepare
from skyroute.radio.buildings import Buildings, p1410_city, read_buildings


def _brute_blocked(boxes, a, b, step_m=0.01):
    """Samples every 1 cm along the segment: blocked if one lies strictly inside a box."""
    length = float(np.linalg.norm(b - a))
    t = np.linspace(0.0, 1.0, max(2, int(length / step_m) + 1))
    pts = a[None, :] + t[:, None] * (b - a)[None, :]
    for x0, y0, x1, y1, h in boxes:
        inside = (pts[:, 0] > x0) & (pts[:, 0] < x1) & (pts[:, 1] > y0) & (pts[:, 1] < y1) & (pts[:, 2] < h)
        if inside.any():
            return True
    return False


def _grown(boxes, d):
    g = boxes.copy()
    g[:, :2] -= d
    g[:, 2:4] += d
    g[:, 4] += d
    return g


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**31))
def test_line_of_sight_equals_one_cm_sampling_except_within_a_millimetre_of_an_edge(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 12))
    lo = rng.uniform(0, 80, (n, 2))
    boxes = np.column_stack([lo, lo + rng.uniform(2, 25, (n, 2)), rng.uniform(1, 60, n)])
    city = Buildings(boxes)
    a = np.column_stack([rng.uniform(-10, 110, (20, 2)), rng.uniform(0, 70, 20)])
    b = np.column_stack([rng.uniform(-10, 110, (20, 2)), rng.uniform(0, 70, 20)])
    exact = ~city.line_of_sight(a, b)
    near = ~Buildings(_grown(boxes, 1e-3)).line_of_sight(a, b) != ~Buildings(_grown(boxes, -1e-3)).line_of_sight(a, b)
    for k in range(len(a)):
        if not near[k]:
            assert exact[k] == _brute_blocked(boxes, a[k], b[k]), (a[k], b[k])


def test_a_ray_that_grazes_a_face_is_clear_and_one_through_a_corner_is_blocked():
    city = Buildings(np.array([[0.0, 0.0, 10.0, 10.0, 20.0]]))
    clear, through = city.line_of_sight([[-5.0, 10.0, 5.0], [-5.0, -5.0, 5.0]], [[15.0, 10.0, 5.0], [15.0, 15.0, 5.0]])
    assert clear and not through
    assert city.line_of_sight([[5.0, 5.0, 30.0]], [[50.0, 50.0, 25.0]])[0]  # above the roof


def test_the_p1410_city_follows_the_stated_layout(tmp_path):
    city = p1410_city(seed=3)
    b = city.boxes
    assert len(city) == 1200 and np.allclose(b[:, 2] - b[:, 0], math.sqrt(0.3 / 300) * 1000)
    assert city.coverage / 4e6 == pytest.approx(0.3)
    assert b[:, 4].max() <= 90.0 and b[:, 4].min() > 0
    size = (2000 - 2 * 20) / 3
    cluster = np.floor(((b[:, 0] + b[:, 2]) / 2) / (size + 20)) * 3 + np.floor(((b[:, 1] + b[:, 3]) / 2) / (size + 20))
    counts = np.bincount(cluster.astype(int), minlength=9)
    assert sorted(counts.tolist()) == [133] * 6 + [134] * 3
    pitch = np.diff(np.unique(np.round((b[:, 0] + b[:, 2]) / 2, 6)))[:11]
    assert np.allclose(pitch, (size - 2 * 31.6227766) / 11, atol=1e-6)  # 53.64 m
    assert np.array_equal(p1410_city(seed=3).boxes, b) and not np.array_equal(p1410_city(seed=4).boxes, b)
    city.save(tmp_path / "b.csv")
    assert np.allclose(read_buildings(tmp_path / "b.csv").boxes, b, atol=1e-3)
    (tmp_path / "bad.csv").write_text("x0_m,y0_m,x1_m,y1_m,height_m\n1,1,0,2,5\n")
    with pytest.raises(ScenarioError, match="x1 > x0"):
        read_buildings(tmp_path / "bad.csv")


def test_buildings_in_a_scenario_set_each_links_los(tmp_path):
    base = Scenario.paper().replace(
        area={"cells": (12, 10), "resolution_m": 20.0, "origin_m": (-120.0, -100.0)},
        ue={"altitude_m": 60.0},
    )
    (tmp_path / "far.csv").write_text("x0_m,y0_m,x1_m,y1_m,height_m\n9000,9000,9010,9010,5\n")
    far = base.replace(
        propagation={"los": "buildings"}, buildings={"source": "file", "file": str(tmp_path / "far.csv")}
    )
    # no building in the way: LOS everywhere (both in the float64 kernel, which buildings need)
    assert np.array_equal(compute(far).sinr_db, compute(base, exact=True).sinr_db)
    # A tall ring around the central site: every link that crosses it is NLOS, every other one LOS.
    (tmp_path / "ring.csv").write_text(
        "x0_m,y0_m,x1_m,y1_m,height_m\n-30,-30,30,-25,200\n-30,25,30,30,200\n-30,-25,-25,25,200\n25,-25,30,25,200\n"
    )
    ring = far.replace(buildings={"file": str(tmp_path / "ring.csv")})
    points = [(i, j) for i in range(12) for j in range(10)]
    _, los = prepare(ring).powers(points)
    cells = skyroute.radio.sites.network_cells(ring)
    site = cells.site_of_cell()
    city = ring.city()
    for (i, j), row in zip(points, los, strict=True):
        uav = [-120.0 + (i + 0.5) * 20.0, -100.0 + (j + 0.5) * 20.0, 60.0]
        bs = np.column_stack([cells.site_xy_m[site], np.full(site.size, 25.0)])
        assert np.array_equal(row, city.line_of_sight(bs, np.tile(uav, (site.size, 1))))
    inside = np.array([abs(-120 + (i + 0.5) * 20) < 25 and abs(-100 + (j + 0.5) * 20) < 25 for i, j in points])
    assert not los[~inside][:, site == 0].any() and los[inside][:, site == 0].all()
    with pytest.raises(ScenarioError, match="needs a \\[buildings\\] section"):
        base.replace(propagation={"los": "buildings"})
    with pytest.raises(ScenarioError, match="wrap_around"):
        far.replace(network={"wrap_around": True})


def test_the_fading_outage_probability_agrees_with_an_independent_monte_carlo():
    s = Scenario.packaged("snarm").replace(area={"cells": (40, 40), "resolution_m": 50.0},
                                           propagation={"fading_samples": 4000})  # fmt: skip
    inputs = prepare(s)
    tile = inputs.tile(0, 40)
    p, se = tile.outage_probability, tile.outage_se
    rng = np.random.default_rng(11)
    points = np.column_stack([rng.integers(0, 40, 50), rng.integers(0, 40, 50)])
    mean_mw, los = inputs.powers(points)
    k = 10 ** (15 / 10)
    n = 20000
    for (i, j), pw, lo in zip(points, mean_mw, los, strict=True):
        noise = (rng.standard_normal((n, pw.size)) + 1j * rng.standard_normal((n, pw.size))) / math.sqrt(2)
        h = np.where(lo, math.sqrt(k / (k + 1)) + math.sqrt(1 / (k + 1)) * noise, noise)
        r = np.abs(h) ** 2 * pw
        sir = r / (r.sum(axis=1, keepdims=True) - r)
        mine = (sir < 1.0).mean(axis=0).min()
        tolerance = 3 * math.sqrt(se[i, j] ** 2 + mine * (1 - mine) / n) + 1e-12
        assert abs(p[i, j] - mine) <= tolerance, (i, j, p[i, j], mine)


def _lattice_field(cost_per_m, res, src, neighbours):
    n, m = cost_per_m.shape
    moves = [(1, 0), (-1, 0), (0, 1), (0, -1)] + ([(1, 1), (1, -1), (-1, 1), (-1, -1)] if neighbours == 8 else [])
    rows, cols, data = [], [], []
    for i in range(n):
        for j in range(m):
            for di, dj in moves:
                a, b = i + di, j + dj
                if 0 <= a < n and 0 <= b < m:
                    rows.append(i * m + j)
                    cols.append(a * m + b)
                    data.append(res * math.hypot(di, dj) * (cost_per_m[i, j] + cost_per_m[a, b]) / 2)
    graph = coo_matrix((data, (rows, cols)), shape=(n * m, n * m)).tocsr()
    return dijkstra(graph, indices=src[0] * m + src[1]).reshape(n, m)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**31), st.sampled_from([4, 8]))
def test_four_and_eight_neighbour_optima_on_a_soft_map_equal_scipy(seed, neighbours):
    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(1, 15)), int(rng.integers(1, 15))
    p = rng.random((n, m)) ** 2
    qm = QualityMap.from_probability(p, resolution_m=10.0)
    src = (int(rng.integers(0, n)), int(rng.integers(0, m)))
    field = skyroute.distance_field(qm, src, alpha=41.0, neighbours=neighbours)
    ref = _lattice_field(1 + 40 * p, 10.0, src, neighbours)
    assert np.allclose(field.cost, ref, rtol=1e-9, atol=1e-9)
    dst = (int(rng.integers(0, n)), int(rng.integers(0, m)))
    for algorithm in ("dijkstra", "astar"):
        t = skyroute.plan(qm, src, dst, alpha=41.0, neighbours=neighbours, algorithm=algorithm)
        assert t.cost == pytest.approx(ref[dst], rel=1e-9, abs=1e-9)
        if neighbours == 4:
            assert (np.abs(np.diff(t.cells, axis=0)).sum(axis=1) == 1).all()
    binary = QualityMap.from_outage(p > 0.5)
    t = skyroute.plan(binary, src, dst, alpha=3.0, neighbours=neighbours, algorithm="dijkstra")
    assert t.cost == pytest.approx(_lattice_field(np.where(p > 0.5, 3.0, 1.0), 10.0, src, neighbours)[dst], rel=1e-9)
    with pytest.raises(skyroute.InvalidInputError, match="neighbours must be 8 or 4"):
        skyroute.plan(qm, src, dst, neighbours=6)


def test_a_probability_map_round_trips_through_npz(tmp_path):
    p = np.random.default_rng(1).random((6, 5))
    qm = QualityMap.from_probability(p, 10.0, (5.0, 5.0))
    qm.save(tmp_path / "p.npz")
    back = QualityMap.load(tmp_path / "p.npz")
    assert np.array_equal(back.outage_probability, p) and np.array_equal(back.outage, p > 0.5)
    with pytest.raises(skyroute.InvalidMapError, match="between 0 and 1"):
        QualityMap.from_probability(p + 1)


def test_the_snarm_study_is_the_exact_optimum_and_its_report_is_the_run(capsys, tmp_path):
    from skyroute.experiments.snarm import OUTAGE_WEIGHT, SPEED_MPS, run_snarm

    s = Scenario.packaged("snarm").replace(propagation={"fading_samples": 40})
    study = run_snarm(s, starts=25, seed=2)
    p = study.quality_map.outage_probability
    # The optimum against scipy on the same 4-move lattice: the least cost over the destination disk.
    for start, t in zip(study.starts[:3], study.examples["optimal"][:3], strict=True):
        ref = _lattice_field(1 + OUTAGE_WEIGHT * p, 10.0, tuple(start), 4)
        best = min(ref[tuple(g)] for g in study.goal_cells)
        assert (t.flight_s + OUTAGE_WEIGHT * t.expected_outage_s) * SPEED_MPS == pytest.approx(best, rel=1e-9)
    shortest, binary, optimal = study.methods
    assert optimal.mean_weighted_s <= binary.mean_weighted_s and optimal.mean_weighted_s <= shortest.mean_weighted_s
    assert shortest.mean_t_s <= optimal.mean_t_s
    assert (optimal.returns >= shortest.returns - 1e-9).all() and (optimal.returns >= binary.returns - 1e-9).all()

    out = tmp_path / "snarm"
    code, text, err = run(capsys, "snarm", "--out", out, "--starts", 25, "--samples", 40, "--seed", 2, "--quiet")
    assert code == 0, err
    rows = {r["planner"]: r for r in csv.DictReader((out / "methods.csv").open())}
    assert float(rows["optimal"]["mean_return"]) == pytest.approx(optimal.mean_return, abs=1e-6)
    report = (out / "report.md").read_text()
    assert f"| optimal | {optimal.mean_t_s:.1f} | {optimal.mean_t_out_s:.2f} |" in report and "-1089" in report
    for name in ("city.png", "outage_map.png", "returns.png", "outage_map.npz"):
        assert (out / name).stat().st_size > 0
    code, _, err = run(capsys, "snarm", "--out", tmp_path / "x", "--compat", "sloppy")
    assert code == 1 and "--compat is none or snarm-code" in err and err.count("\n") == 1


def _inside(poly, x, y):
    inside = np.zeros(x.shape, dtype=bool)
    n = len(poly)
    for k in range(n):
        (xi, yi), (xj, yj) = poly[k], poly[k - 1]
        cross = (yi > y) != (yj > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xs = xi + (y - yi) * (xj - xi) / (yj - yi)
        inside ^= cross & (x < xs)
    return inside


def _segment_distance(p0, p1, q0, q1):
    """Least distance between two 2-D segments (by dense sampling of one against the exact point distance)."""
    t = np.linspace(0, 1, 2001)[:, None]
    pts = p0 + t * (p1 - p0)
    d = q1 - q0
    s = np.clip(((pts - q0) @ d) / max(d @ d, 1e-300), 0, 1)[:, None]
    return float(np.min(np.linalg.norm(pts - (q0 + s * d), axis=1)))


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**31))
def test_footprint_prisms_equal_one_cm_sampling_and_a_rectangle_equals_its_box(seed):
    rng = np.random.default_rng(seed)
    k = int(rng.integers(3, 9))
    angles = np.sort(rng.uniform(0, 2 * np.pi, k))
    radii = rng.uniform(5, 30, k)  # star-shaped about (50, 50), often concave
    poly = np.column_stack([50 + radii * np.cos(angles), 50 + radii * np.sin(angles)])
    h = float(rng.uniform(5, 60))
    city = Buildings(np.zeros((0, 5)), poly, np.array([0, k]), np.array([h]))
    a = np.column_stack([rng.uniform(0, 100, (15, 2)), rng.uniform(0, 70, 15)])
    b = np.column_stack([rng.uniform(0, 100, (15, 2)), rng.uniform(0, 70, 15)])
    exact = ~city.line_of_sight(a, b)
    for n in range(len(a)):
        if min(_segment_distance(a[n, :2], b[n, :2], poly[e], poly[e - 1]) for e in range(k)) < 1e-3:
            continue
        length = float(np.linalg.norm(b[n] - a[n]))
        t = np.linspace(0, 1, max(2, int(length / 0.01) + 1))[:, None]
        pts = a[n] + t * (b[n] - a[n])
        brute = bool((_inside(poly, pts[:, 0], pts[:, 1]) & (pts[:, 2] < h)).any())
        assert exact[n] == brute, (a[n], b[n])
    x0, y0, x1, y1 = 20.0, 30.0, 45.0, 70.0
    rect = Buildings(np.zeros((0, 5)), [[x0, y0], [x1, y0], [x1, y1], [x0, y1]], np.array([0, 4]), np.array([h]))
    box = Buildings(np.array([[x0, y0, x1, y1, h]]))
    assert np.array_equal(rect.line_of_sight(a, b), box.line_of_sight(a, b))


def test_geojson_footprints_in_a_scenario(tmp_path):
    import json

    from skyroute.geo import GeoFrame

    frame = GeoFrame.at(48.137, 11.575)
    square = [(-40.0, -40.0), (40.0, -40.0), (40.0, 40.0), (-40.0, 40.0)]
    lat, lon = frame.to_latlon(np.array([p[0] for p in square]), np.array([p[1] for p in square]))
    ring = [[float(b), float(a)] for a, b in zip(lat, lon, strict=True)]
    geometry = {"type": "Polygon", "coordinates": [ring + ring[:1]]}
    doc = {"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {"height_m": 300},
                                                      "geometry": geometry}]}  # fmt: skip
    (tmp_path / "city.geojson").write_text(json.dumps(doc))
    city = read_buildings(tmp_path / "city.geojson", frame)
    assert len(city) == 1 and city.coverage == pytest.approx(6400.0, rel=1e-6)
    s = Scenario.paper().replace(
        area={"cells": (8, 8), "resolution_m": 25.0, "origin_m": (-100.0, -100.0), "anchor": (48.137, 11.575)},
        ue={"altitude_m": 60.0}, propagation={"los": "buildings"},
        buildings={"source": "file", "file": str(tmp_path / "city.geojson")},
    )  # fmt: skip
    _, los = prepare(s).powers([(0, 0), (7, 7)])
    site = skyroute.radio.sites.network_cells(s).site_of_cell()
    assert not los[:, site == 0].any()  # the central site stands inside the 300 m block
    doc["features"][0]["properties"] = {}
    (tmp_path / "bad.geojson").write_text(json.dumps(doc))
    with pytest.raises(ScenarioError, match="feature 0 is not a Polygon or MultiPolygon with a height_m"):
        read_buildings(tmp_path / "bad.geojson", frame)
    with pytest.raises(ScenarioError, match="needs a geo frame"):
        read_buildings(tmp_path / "city.geojson")
