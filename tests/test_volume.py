"""Planning through a quality volume: against scipy's Dijkstra on a graph built here from the definition."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from oracles import volume_field

import skyroute
from skyroute import InvalidInputError, InvalidMapError, NoPathError, QualityMap, QualityVolume


def reference_cost(outage, serving, altitudes, res, src, dst, alpha, climb, descent, handover, vertical, cc):
    """The least cost by the definition of docs/planning.md, through scipy's Dijkstra on an explicit graph."""
    field = volume_field(outage, serving, altitudes, res, src, alpha, climb, descent, handover, vertical, cc)
    return float(field[dst])


@st.composite
def volume_case(draw):
    n, m, nk = draw(st.integers(1, 10)), draw(st.integers(1, 10)), draw(st.integers(1, 4))
    rng = np.random.default_rng(draw(st.integers(0, 2**31)))
    outage = rng.random((n, m, nk)) < draw(st.floats(0.0, 0.6))
    altitudes = np.cumsum(rng.uniform(5.0, 80.0, nk)) + 30.0
    serving = rng.integers(0, 4, (n, m, nk)) if draw(st.booleans()) else None
    src = tuple(int(rng.integers(0, s)) for s in (n, m, nk))
    dst = tuple(int(rng.integers(0, s)) for s in (n, m, nk))
    alpha = draw(st.sampled_from([1.0, 1.7, 4.0, math.inf]))
    costs = [draw(st.sampled_from([0.0, 0.4, 2.5])) for _ in range(3)]
    return (
        outage,
        serving,
        altitudes,
        src,
        dst,
        alpha,
        costs,
        draw(st.sampled_from(["any", "column"])),
        draw(st.booleans()),
    )


def _recount(qv, t, speed=10.0):
    c = t.cells
    z = qv.altitudes_m[c[:, 2]]
    xy = (c[:, :2] + 0.5) * qv.resolution_m
    step = np.sqrt((np.diff(xy, axis=0) ** 2).sum(1) + np.diff(z) ** 2)
    out = qv.outage[c[:, 0], c[:, 1], c[:, 2]]
    outage_m = float((0.5 * step * (out[:-1].astype(float) + out[1:])).sum())
    climb = float(np.clip(np.diff(z), 0, None).sum())
    descent = float(np.clip(-np.diff(z), 0, None).sum())
    moves_ok = bool((np.abs(np.diff(c, axis=0)).max(axis=1, initial=1) == 1).all()) if len(c) > 1 else True
    return float(step.sum()), outage_m, climb, descent, moves_ok


@settings(max_examples=150, deadline=None)
@given(volume_case())
def test_dijkstra_and_astar_equal_scipy_on_the_explicit_graph(case):
    outage, serving, altitudes, src, dst, alpha, (climb, descent, handover), vertical, cc = case
    if serving is None:
        handover = 0.0
    qv = QualityVolume.from_outage(outage, 10.0, altitudes, serving_cell=serving)
    ref = reference_cost(outage, serving, altitudes, 10.0, src, dst, alpha, climb, descent, handover, vertical, cc)
    kwargs = dict(alpha=alpha, climb_cost=climb, descent_cost=descent, handover_cost=handover, vertical=vertical,
                  corner_cutting=cc)  # fmt: skip
    for algorithm in ("dijkstra", "astar"):
        if math.isinf(ref) or (math.isinf(alpha) and (outage[src] or outage[dst])):
            with pytest.raises(NoPathError):
                skyroute.plan(qv, src, dst, algorithm=algorithm, **kwargs)
            continue
        t = skyroute.plan(qv, src, dst, algorithm=algorithm, **kwargs)
        assert t.cost == pytest.approx(ref, rel=1e-9, abs=1e-9)
        length, outage_m, climb_m, descent_m, moves_ok = _recount(qv, t)
        assert moves_ok and tuple(t.cells[0]) == src and tuple(t.cells[-1]) == dst
        assert t.length_m == pytest.approx(length) and t.outage_m == pytest.approx(outage_m, abs=1e-9)
        assert (t.climb_m, t.descent_m) == (pytest.approx(climb_m), pytest.approx(descent_m))
        if vertical == "column":
            assert all(d[2] == 0 or (d[0] == 0 and d[1] == 0) for d in np.diff(t.cells, axis=0))
        if serving is not None:
            s = serving[t.cells[:, 0], t.cells[:, 1], t.cells[:, 2]]
            assert t.handovers == int((s[1:] != s[:-1]).sum())
        model = length + (alpha - 1) * outage_m if not math.isinf(alpha) else length
        model += climb * climb_m + descent * descent_m + (handover * t.handovers if serving is not None else 0.0)
        assert t.cost == pytest.approx(model, rel=1e-9, abs=1e-9)


@settings(max_examples=60, deadline=None)
@given(st.integers(2, 12), st.integers(2, 12), st.integers(0, 2**31), st.sampled_from([1.0, 2.0, math.inf]))
def test_a_one_layer_volume_plans_as_the_map(n, m, seed, alpha):
    mask = np.random.default_rng(seed).random((n, m)) < 0.3
    mask[0, 0] = mask[-1, -1] = False
    qm = QualityMap.from_outage(mask, 10.0)
    qv = QualityVolume.from_map(qm, 120.0)
    try:
        flat = skyroute.plan(qm, (0, 0), (n - 1, m - 1), alpha=alpha)
    except NoPathError:
        with pytest.raises(NoPathError):
            skyroute.plan(qv, (0, 0, 0), (n - 1, m - 1, 0), alpha=alpha)
        return
    deep = skyroute.plan(qv, (0, 0, 0), (n - 1, m - 1, 0), alpha=alpha)
    # Equal costs, not necessarily the same path: ties may break apart (alpha = 1 ties every outage split).
    assert deep.cost == pytest.approx(flat.cost, rel=1e-12) and deep.climb_m == 0.0 and deep.cells.shape[1] == 3


def test_a_climb_over_a_hole_when_it_pays():
    mask = np.zeros((9, 3, 2), bool)
    mask[3:6, :, 0] = True  # a hole across the low layer only
    qv = QualityVolume.from_outage(mask, 10.0, [60.0, 120.0])
    low = skyroute.plan(qv, (0, 1, 0), (8, 1, 0), alpha=10.0, climb_cost=0.0)
    assert low.climb_m == 60.0 and low.descent_m == 60.0 and low.outage_m == 0.0
    stay = skyroute.plan(qv, (0, 1, 0), (8, 1, 0), alpha=10.0, climb_cost=100.0)
    assert stay.climb_m == 0.0 and stay.outage_m > 0


def test_volume_files_round_trip(tmp_path):
    rng = np.random.default_rng(1)
    qv = QualityVolume.from_sinr(
        rng.normal(0, 5, (5, 4, 3)), 10.0, [60, 90, 150], serving_cell=rng.integers(0, 9, (5, 4, 3))
    )
    qv.save(tmp_path / "v.npz")
    back = QualityVolume.load(tmp_path / "v.npz")
    assert np.array_equal(back.sinr_db, qv.sinr_db) and np.array_equal(back.serving_cell, qv.serving_cell)
    assert np.array_equal(back.altitudes_m, qv.altitudes_m) and back.threshold_db == qv.threshold_db
    (tmp_path / "bad.npz").write_bytes(b"PK\x03\x04junk")
    with pytest.raises(InvalidMapError, match="not a readable volume"):
        QualityVolume.load(tmp_path / "bad.npz")


@pytest.mark.parametrize(
    ("make", "error", "message"),
    [
        (lambda: QualityVolume.from_outage(np.zeros((2, 2, 2), bool), 10.0, [100, 50]), InvalidMapError,
         "must ascend strictly"),
        (lambda: QualityVolume.from_outage(np.zeros((2, 2, 2), bool), 10.0, [50]), InvalidMapError, "2 layers but 1"),
        (lambda: QualityVolume.from_sinr(np.full((2, 2, 1), np.nan), 10.0, [50]), InvalidMapError, "NaN"),
        (lambda: skyroute.plan(QualityVolume.from_outage(np.zeros((2, 2, 2), bool), 10.0, [50, 80]), (0, 0, 2),
                               (1, 1, 0)), InvalidInputError, "layer 2 is outside the volume"),
        (lambda: skyroute.plan(QualityVolume.from_outage(np.zeros((2, 2, 2), bool), 10.0, [50, 80]), (0, 0, 0),
                               (1, 1, 0), handover_cost=5), InvalidInputError, "needs the serving cells"),
        (lambda: skyroute.plan(QualityVolume.from_outage(np.zeros((2, 2, 2), bool), 10.0, [50, 80]), (0, 0, 0),
                               (1, 1, 0), climb_cost=-1), InvalidInputError, "climb_cost must be a finite number >= 0"),
        (lambda: skyroute.plan(QualityVolume.from_outage(np.zeros((2, 2, 2), bool), 10.0, [50, 80]), (0, 0, 0),
                               (1, 1, 1), max_altitude_m=60), InvalidInputError, "outside the allowed altitudes"),
        (lambda: skyroute.plan(QualityMap.from_outage(np.zeros((2, 2), bool)), (0, 0), (1, 1), climb_cost=1),
         InvalidInputError, "climb_cost applies to a volume, not to a map"),
    ],
)  # fmt: skip
def test_bad_volume_input_is_one_sentence(make, error, message):
    with pytest.raises(error, match=message):
        make()


def test_map_heights_and_plan_on_the_volume(capsys, tmp_path):
    import json

    from conftest import run_cli as run

    scenario = tmp_path / "s.toml"
    scenario.write_text("[area]\norigin_m = [800.0, -1100.0]\ncells = [14, 12]\nresolution_m = 40.0\n")
    vol = tmp_path / "vol.npz"
    code, out, err = run(capsys, "map", "--scenario", scenario, "--heights", "200,60,120", "--out", vol, "--quiet")
    assert code == 0, err
    qv = QualityVolume.load(vol)
    assert qv.shape == (14, 12, 3) and qv.altitudes_m.tolist() == [60.0, 120.0, 200.0] and qv.serving_cell is not None
    code, out, err = run(capsys, "plan", vol, "--cells", "--from", 0, 0, 60, "--to", 13, 11, 200, "--alpha", 3,
                         "--climb-cost", 0.2, "--handover-cost", 10, "--json", tmp_path / "f.json", "--png",
                         tmp_path / "f.png")  # fmt: skip
    assert code == 0, err
    doc = json.loads((tmp_path / "f.json").read_text())
    assert doc["cells"][0] == [0, 0, 0] and doc["cells"][-1] == [13, 11, 2] and doc["metrics"]["climb_m"] >= 140.0
    assert "handovers" in doc["metrics"] and (tmp_path / "f.png").stat().st_size > 0
    # The long form of the altitudes gives the same flight.
    long_form = ("--from", 0, 0, "--to", 13, 11, "--from-alt", 60, "--to-alt", 200)
    costs = ("--alpha", 3, "--climb-cost", 0.2, "--handover-cost", 10)
    code, _, err = run(capsys, "plan", vol, "--cells", *long_form, *costs, "--json", tmp_path / "g.json")
    assert code == 0, err
    assert json.loads((tmp_path / "g.json").read_text())["cells"] == doc["cells"]
    plan = ("plan", vol, "--cells")
    for extra, message in [
        (("--from", 0, 0, "--to", 13, 11), "give the source's altitude as a third value, --from X Y H"),
        (("--from", 0, 0, 60, "--to", 13, 11), "give the destination's altitude as a third value, --to X Y H"),
        (("--from", 0, 0, 70, "--to", 13, 11, 60), "no layer at 70 m"),
        (("--from", 0, 0, 60, "--to", 13, 11, 60, "--vertical", "up"), "--vertical must be one of any, column"),
    ]:
        code, _, err = run(capsys, *plan, *extra)
        assert code == 1 and message in err and err.count("\n") == 1
    code, _, err = run(capsys, "map", "--scenario", scenario, "--heights", "60", "--out", tmp_path / "v2.npz")
    assert code == 1 and "at least two different heights" in err and not (tmp_path / "v2.npz").exists()
    code, _, err = run(capsys, "map", "--scenario", scenario, "--heights", "60,1000", "--out", tmp_path / "v3.npz")
    assert code == 1 and "outside the UMa-AV model's range" in err and not (tmp_path / "v3.npz").exists()


def test_plans_on_a_radio_map_count_their_handovers(tmp_path):
    from skyroute import radio

    s = radio.Scenario.paper().replace(area={"cells": (30, 24), "resolution_m": 20.0, "anchor": (48.1, 11.5)})
    rm = radio.compute(s)
    qm = rm.quality_map()
    t = skyroute.plan(qm, (0, 0), (29, 23), alpha=3)
    served_by = rm.serving_cell[t.cells[:, 0], t.cells[:, 1]]
    assert t.handovers == int((served_by[1:] != served_by[:-1]).sum())
    assert t.handover_rate_per_km == pytest.approx(t.handovers / (t.length_m / 1000))
    rm.save(tmp_path / "r.npz")
    rm.save_geotiff(tmp_path / "r.tif")
    qm.save(tmp_path / "q.npz")
    for name in ("r.npz", "r.tif", "q.npz"):
        assert np.array_equal(QualityMap.load(tmp_path / name).serving_cell, rm.serving_cell), name
    assert skyroute.plan(QualityMap.from_outage(qm.outage), (0, 0), (29, 23)).handovers is None


def test_altitude_limits_keep_the_path_in_its_layers():
    mask = np.zeros((9, 3, 3), bool)
    mask[3:6, :, 0] = True  # a hole across the lowest layer
    qv = QualityVolume.from_outage(mask, 10.0, [60.0, 120.0, 180.0])
    free = skyroute.plan(qv, (0, 1, 0), (8, 1, 0), alpha=20.0)
    assert free.climb_m > 0 and free.outage_m == 0.0
    low = skyroute.plan(qv, (0, 1, 0), (8, 1, 0), alpha=20.0, max_altitude_m=100.0)
    assert low.climb_m == 0.0 and low.outage_m > 0 and (low.cells[:, 2] == 0).all()
    mid = skyroute.plan(qv, (0, 1, 1), (8, 1, 1), alpha=20.0, min_altitude_m=100.0, max_altitude_m=150.0)
    assert (mid.cells[:, 2] == 1).all()
