"""The SKYMAP study (skyroute skymap): its rows against direct csgraph computations, budgets, the CLI."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("gstools")

from skyroute.experiments import skymap

RES_M = 10.0
SIDE_CELLS = 20
ZS_M = np.array([30.0, 45.0, 60.0, 75.0, 90.0])
RASTER_M = 2.0
#: Buildings of the small city: x0, y0, x1, y1 (m), height (m).
BOXES = ((40.0, 40.0, 70.0, 90.0, 55.0), (120.0, 30.0, 150.0, 60.0, 80.0), (90.0, 130.0, 160.0, 150.0, 35.0))
SITES = ((20.0, 25.0, 30.0), (170.0, 40.0, 28.0), (95.0, 180.0, 40.0))
#: The noise power, dBm: thermal over 10 MHz with a 7 dB noise figure (-174 + 70 + 7), as SKYMAP.
NOISE_DBM = -97.0


def small_city(seed: int = 3) -> dict:
    """A 200 m city in the --city layout: three box buildings, three sites, log-distance power with smooth shadowing."""
    from scipy.ndimage import gaussian_filter

    rng = np.random.default_rng(seed)
    n_raster = int(SIDE_CELLS * RES_M / RASTER_M)
    height = np.zeros((n_raster, n_raster))
    centre = (np.arange(n_raster) + 0.5) * RASTER_M
    for x0, y0, x1, y1, h in BOXES:
        inside_x = (centre > x0) & (centre < x1)
        inside_y = (centre > y0) & (centre < y1)
        height[np.ix_(inside_x, inside_y)] = h
    xs = (np.arange(SIDE_CELLS) + 0.5) * RES_M
    per = int(RES_M / RASTER_M)
    roof = height.reshape(SIDE_CELLS, per, SIDE_CELLS, per).max(axis=(1, 3))
    valid = ZS_M[None, None, :] > roof[:, :, None] + 3.0
    gx, gy, gz = np.meshgrid(xs, xs, ZS_M, indexing="ij")
    rsrp = np.empty((*gx.shape, len(SITES)))
    for s, (bx, by, bz) in enumerate(SITES):
        d3 = np.maximum(np.sqrt((gx - bx) ** 2 + (gy - by) ** 2 + (gz - bz) ** 2), 10.0)
        shadow = gaussian_filter(rng.standard_normal(gx.shape), (3.0, 3.0, 1.2))
        shadow *= 6.0 / shadow.std()
        rsrp[..., s] = 46.0 - (28.0 + 22.0 * np.log10(d3) + 20.0 * np.log10(2.0)) + shadow
    flat_valid = np.flatnonzero(valid.ravel())
    sample_flat = np.sort(rng.choice(flat_valid, 320, replace=False))
    sample_rsrp = rsrp.reshape(-1, len(SITES))[sample_flat] + rng.normal(0.0, 2.0, (320, len(SITES)))
    nz = ZS_M.size

    def flat(i: int, j: int, k: int) -> int:
        return (i * SIDE_CELLS + j) * nz + k

    pairs = np.array([[flat(0, 0, 2), flat(18, 18, 3)], [flat(18, 0, 4), flat(0, 18, 2)],
                      [flat(0, 10, 3), flat(18, 8, 4)], [flat(8, 0, 2), flat(10, 18, 4)]])  # fmt: skip
    return {"building_height": height, "building_res_m": np.float64(RASTER_M), "bs_xyz": np.array(SITES),
            "xs_m": xs, "zs_m": ZS_M, "valid": valid, "rsrp_true_dbm": rsrp, "sample_flat": sample_flat,
            "sample_rsrp_dbm": sample_rsrp, "pairs": pairs}  # fmt: skip


def _flat_cell(flat: int, ny: int, nz: int) -> tuple[int, int, int]:
    i, rest = divmod(int(flat), ny * nz)
    j, k = divmod(rest, nz)
    return i, j, k


def _true_sinr_db(rsrp_dbm: np.ndarray) -> np.ndarray:
    """Best server over the rest plus the noise, computed here from the powers (independent of the study)."""
    mw = 10.0 ** (rsrp_dbm / 10.0)
    best = mw.max(axis=-1)
    return 10.0 * np.log10(best / (mw.sum(axis=-1) - best + 10.0 ** (NOISE_DBM / 10.0)))


@pytest.fixture(scope="module")
def city_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("skymap") / "city.npz"
    np.savez(path, **small_city())
    return path


@pytest.fixture(scope="module")
def compat_study(city_file):
    from skyroute.experiments.skymap_city import load

    return skymap.run_skymap(city=load(city_file), compat="skymap-code")


@pytest.fixture(scope="module")
def default_study(city_file):
    from skyroute.experiments.skymap_city import load

    return skymap.run_skymap(city=load(city_file))


def test_compat_shortest_and_oracle_costs_equal_csgraph(compat_study):
    """Compat mode: each pair's shortest length and oracle cost equal Dijkstra on a graph built here from the arrays."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    arrays = small_city()
    valid, xs, zs = arrays["valid"], arrays["xs_m"], arrays["zs_m"]
    nx, ny, nz = valid.shape
    outage = _true_sinr_db(arrays["rsrp_true_dbm"]) < 0.0
    nodes = [(i, j, k) for i in range(0, nx, 2) for j in range(0, ny, 2) for k in range(nz) if valid[i, j, k]]
    index = {c: n for n, c in enumerate(nodes)}
    rows, cols, length, weight = [], [], [], []
    for (i, j, k), a in index.items():
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                for dk in (-1, 0, 1):
                    b = index.get((i + 2 * di, j + 2 * dj, k + dk))
                    if b is None or b == a:
                        continue
                    c = (i + 2 * di, j + 2 * dj, k + dk)
                    ell = float(np.linalg.norm([xs[c[0]] - xs[i], xs[c[1]] - xs[j], zs[c[2]] - zs[k]]))
                    rows.append(a)
                    cols.append(b)
                    length.append(ell)
                    weight.append(ell * (1.0 + skymap.LAMBDA * (outage[i, j, k] + outage[c]) / 2.0))
    n = len(nodes)
    by_length = coo_matrix((length, (rows, cols)), shape=(n, n)).tocsr()
    by_oracle = coo_matrix((weight, (rows, cols)), shape=(n, n)).tocsr()
    got = {(r.pair, r.method): r for r in compat_study.rows}
    for p, (s_flat, d_flat) in enumerate(arrays["pairs"]):
        s, d = index[_flat_cell(s_flat, ny, nz)], index[_flat_cell(d_flat, ny, nz)]
        short = got[(p, "shortest")]
        oracle = got[(p, "oracle")]
        assert short.length_m == pytest.approx(dijkstra(by_length, indices=s)[d], rel=1e-9)
        oracle_cost = oracle.length_m * (1.0 + skymap.LAMBDA * oracle.outage_node)
        assert oracle_cost == pytest.approx(dijkstra(by_oracle, indices=s)[d], rel=1e-9)
        # What the oracle planned on is the truth itself, by the same (node) rule.
        assert oracle.planned_outage_m == pytest.approx(oracle.length_m * oracle.outage_node, rel=1e-9, abs=1e-9)


def test_compat_keeps_edges_through_buildings_and_default_refuses_them(compat_study, default_study):
    """Compat keeps every edge between valid nodes; the default refuses each one whose segment crosses a box."""
    assert compat_study.cities[0].graph.refused == 0
    g = default_study.cities[0].graph
    kept = {(int(a), int(b)) for a, b in zip(g.u, g.v, strict=True)}
    every = {(int(a), int(b)) for a, b in zip(compat_study.cities[0].graph.u, compat_study.cities[0].graph.v,
                                               strict=True)}  # fmt: skip
    assert kept < every and len(every) - len(kept) == g.refused > 0
    t = np.linspace(0.0, 1.0, 801)[1:-1, None]

    def crosses(a: int, b: int) -> bool:
        pts = g.xyz_m[a] + t * (g.xyz_m[b] - g.xyz_m[a])
        return any(
            ((pts[:, 0] > x0) & (pts[:, 0] < x1) & (pts[:, 1] > y0) & (pts[:, 1] < y1) & (pts[:, 2] < h)).any()
            for x0, y0, x1, y1, h in BOXES
        )

    assert not any(crosses(a, b) for a, b in kept)
    assert all(crosses(a, b) for a, b in every - kept)


def test_grid_rule_scores_the_midpoint_with_the_layers_mean():
    """An edge's 10 m grid outage: l/4 (c_u + 2 c_m + c_v), the midpoint's SINR the mean of its two layers'."""
    sinr = np.full((3, 1, 2), 5.0)
    sinr[1, 0, 0], sinr[1, 0, 1] = -4.0, 2.0  # mean -1 dB: in outage
    u, v, ell = np.array([[0, 0, 0]]), np.array([[2, 0, 1]]), np.array([25.0])
    assert skymap.edge_outage_m(sinr, False, u, v, ell, "grid")[0] == pytest.approx(12.5)
    assert skymap.edge_outage_m(sinr, False, u, v, ell, "node")[0] == 0.0
    sinr[1, 0, 1] = 6.0  # mean +1 dB: served
    assert skymap.edge_outage_m(sinr, False, u, v, ell, "grid")[0] == 0.0
    p = np.zeros((3, 1, 2))
    p[0, 0, 0], p[1, 0, 0], p[1, 0, 1], p[2, 0, 1] = 0.2, 0.5, 0.1, 0.4
    assert skymap.edge_outage_m(p, True, u, v, ell, "grid")[0] == pytest.approx(25.0 * (0.2 + 2 * 0.3 + 0.4) / 4)
    assert skymap.edge_outage_m(p, True, u, v, ell, "node")[0] == pytest.approx(25.0 * 0.3)


@pytest.mark.parametrize("mode", ["default", "compat"])
def test_exact_budget_rows_dominate_lb_rap(mode, default_study, compat_study):
    """Pair by pair, every budget, both maps: the exact row meets the budget with no more outage than LB-RAP."""
    study = default_study if mode == "default" else compat_study
    got = {(r.pair, r.method): r for r in study.rows}
    pairs = sorted({r.pair for r in study.rows})
    for p in pairs:
        short = got[(p, "shortest")].length_m
        for on in skymap.BUDGET_MAPS:
            for delta in skymap.BUDGETS:
                exact = got[(p, skymap.budget_row("exact", on, delta))]
                lb = got[(p, skymap.budget_row("lb-rap", on, delta))]
                assert exact.budget_m == pytest.approx((1.0 + delta) * short)
                assert exact.length_m <= exact.budget_m * (1 + 1e-12) and lb.length_m <= lb.budget_m * (1 + 1e-12)
                assert exact.planned_outage_m <= lb.planned_outage_m + 1e-9
    # The bisection leaves outage on the table for some pair, or this city would test nothing.
    assert any(
        got[(p, skymap.budget_row("exact", on, d))].planned_outage_m
        < got[(p, skymap.budget_row("lb-rap", on, d))].planned_outage_m - 1e-6
        for p in pairs
        for on in skymap.BUDGET_MAPS
        for d in skymap.BUDGETS
    )


def test_least_outage_row_is_the_front_end(default_study):
    """The least-outage row has the front's least outage, and no front point of that outage is shorter."""
    c = default_study.cities[0]
    got = {(r.pair, r.method): r for r in c.rows}
    for p, f in enumerate(c.fronts):
        row = got[(p, "least-outage")]
        assert row.planned_outage_m == pytest.approx(f[:, 1].min(), abs=1e-9)
        assert row.length_m == pytest.approx(f[f[:, 1] <= f[:, 1].min() + 1e-9, 0].min(), rel=1e-12)
        assert row.planned_outage_m <= got[(p, "oracle")].planned_outage_m + 1e-9


def test_same_seed_same_rows_other_seed_other_draws(city_file, default_study):
    """A seed gives the same rows every time; another seed other Monte Carlo draws (other learned probabilities)."""
    from skyroute.experiments.skymap_city import load

    again = skymap.run_skymap(city=load(city_file))
    assert skymap.pairs_csv(again) == skymap.pairs_csv(default_study)
    other = skymap.run_skymap(city=load(city_file), seed=1)
    a, b = default_study.cities[0].learned.p_out, other.cities[0].learned.p_out
    assert not np.array_equal(a, b)


def test_cli_on_a_given_city(city_file, tmp_path, capsys):
    from skyroute.cli import main

    out = tmp_path / "out"
    assert main(["skymap", "--out", str(out), "--city", str(city_file), "--quiet"]) == 0
    printed = capsys.readouterr().out
    assert "Table 8" in printed and "Table 9" in printed and "skymap-risk" in printed
    for name in skymap.OUTPUTS:
        assert (out / name).stat().st_size > 0
    lines = (out / "pairs.csv").read_text().splitlines()
    assert lines[0].split(",") == list(skymap.CSV_COLUMNS)
    # A city given as arrays has no scenario: the scenario learners' rows are left out, and the report says so.
    table8 = len(skymap.ROWS) - len(skymap.SCENARIO_ROWS)
    rows_a_pair = table8 + len(skymap.BUDGETS) * len(skymap.BUDGET_MAPS) * len(skymap.BUDGET_PLANNERS)
    assert len(lines) == 1 + len(small_city()["pairs"]) * rows_a_pair
    assert not {line.split(",")[2] for line in lines[1:]} & set(skymap.SCENARIO_ROWS)
    assert "are left out for city 0: a city given as arrays has no scenario" in printed


@pytest.mark.parametrize(
    "change, message",
    [
        ({"pairs": np.array([[102, 0]])}, "not a valid node"),
        ({"rsrp_true_dbm": None}, "rsrp_true_dbm"),
    ],
)
def test_cli_refuses_a_bad_city(tmp_path, capsys, change, message):
    from skyroute.cli import main

    arrays = {k: v for k, v in {**small_city(), **change}.items() if v is not None}
    path = tmp_path / "bad.npz"
    np.savez(path, **arrays)
    assert main(["skymap", "--out", str(tmp_path / "out"), "--city", str(path), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("error: ") and message in err and "Traceback" not in err
    assert not (tmp_path / "out" / "report.md").exists()


@pytest.mark.parametrize(
    "args, message",
    [
        (["--city", "missing.npz"], "missing.npz"),
        (["--cities", "3-1"], "--cities"),
        (["--pairs", "0"], "--pairs"),
        (["--compat", "paper"], "--compat"),
        (["--cities", "1", "--city", "x.npz"], "not both"),
    ],
)
def test_cli_refuses_bad_options(tmp_path, capsys, args, message):
    from skyroute.cli import main

    assert main(["skymap", "--out", str(tmp_path / "out"), *args, "--quiet"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("error: ") and message in err


def test_lb_rap_equals_the_plain_bisection(default_study):
    """LB-RAP with its certified shortcuts ends where the plain bisection (a search at every lambda) ends."""
    from skyroute.search.graph import shortest

    c = default_study.cities[0]
    g = c.graph
    base = g.search_graph(np.zeros(len(g.u)))
    cu, cv = g.cells[g.u], g.cells[g.v]
    graph = base.with_outage(skymap.edge_outage_m(c.learned.p_out, True, cu, cv, g.length_m, "grid"))
    searched = 0
    for src, dst in c.pairs:
        optima = skymap._Optima(graph, int(src), int(dst))
        short = shortest(graph, int(src), int(dst)).length_m
        for delta in (0.01, *skymap.BUDGETS, 0.5):
            budget = (1.0 + delta) * short
            lo, hi = 0.0, 64.0
            best = shortest(graph, int(src), int(dst))
            for _ in range(12):
                mid = (lo + hi) / 2.0
                path = shortest(graph, int(src), int(dst), weight_outage=mid)
                if path.length_m <= budget:
                    best, lo = path, mid
                else:
                    hi = mid
            got = skymap._bisection(optima, budget)
            assert got.length_m == pytest.approx(best.length_m, rel=1e-12)
            assert got.outage_m == pytest.approx(best.outage_m, rel=1e-9, abs=1e-9)
        searched += optima.searches
    assert searched < len(c.pairs) * 5 * 12  # fewer searches than one a step


def test_cli_quick_mode_on_a_built_city(tmp_path, capsys):
    """--cities 1 --pairs 8: a SKYMAP city built, every file written, both tables printed with the paper's numbers."""
    from skyroute.cli import main

    out = tmp_path / "quick"
    assert main(["skymap", "--out", str(out), "--cities", "1", "--pairs", "8", "--quiet"]) == 0
    printed = capsys.readouterr().out
    assert "37.3 %" in printed and "10.0 % / 3.3 %" in printed
    for name in skymap.OUTPUTS:
        assert (out / name).stat().st_size > 0
    rows = (out / "pairs.csv").read_text().splitlines()[1:]
    assert {r.split(",")[1] for r in rows} == {str(p) for p in range(8)}
    assert {r.split(",")[0] for r in rows} == {"1"}
    # Every row of Table 8, skyroute's own included, for every pair, in the CSV and in the report.
    methods = [r.split(",")[2] for r in rows]
    for name in skymap.ROWS:
        assert methods.count(name) == 8
        assert f"| {name} |" in printed
    assert "left out" not in printed


@pytest.fixture(scope="module")
def built_study():
    """City 1 built (the default mode), two pairs: every learner, the scenario ones included."""
    return skymap.run_skymap([1], pairs=2)


def test_prior_scenario_powers_are_the_city_mean_powers(built_study, default_study):
    """The skyroute learner's trend, before its level is fitted, is each site's mean power of the city, exactly."""
    from skyroute.learn._trend import CellPowers, ScenarioTrend

    city = built_study.cities[0].city
    scenario = skymap.prior_scenario(city)
    powers = CellPowers(scenario)
    assert powers.n_cells == city.n_sites
    gx, gy, gz = np.meshgrid(city.xs_m, city.xs_m, city.zs_m, indexing="ij")
    for site in range(city.n_sites):
        trend = ScenarioTrend(scenario=scenario, quantity="rsrp_dbm", cells=(site,), powers=powers,
                              slope_prior_sd=0.0)  # fmt: skip
        np.testing.assert_allclose(trend.physics(gx, gy, gz), city.rsrp_mean_dbm[..., site], rtol=0, atol=1e-6)
        # Its shadowing sd (the scaled residuals' divisor) is the one the city drew each link's shadowing with.
        sigma = 4.64 * np.exp(-0.0066 * gz)  # TR 36.777 Table B-3, UMa-AV: LOS; NLOS 6 dB
        np.testing.assert_allclose(trend.shadow_std(gx, gy, gz), np.where(city.los[..., site], sigma, 6.0),
                                   rtol=1e-12)  # fmt: skip
    # The wrong prior's sites are elsewhere, within the error; a city given as arrays has no scenario.
    wrong = skymap.prior_scenario(city, 7)
    moved = np.array(wrong.network.site_positions_m) - city.bs_xyz[:, :2]
    assert (np.abs(moved) > 0).all() and (np.abs(moved) <= skymap.PRIOR_SITE_ERROR_M).all()
    assert skymap.prior_scenario(default_study.cities[0].city) is None
    assert default_study.cities[0].scenario_fields == {}


def test_skyroute_learner_is_seeded_and_beats_the_layer_means(built_study):
    """Learning again with the same seed gives the same maps; its mean SINR is nearer the truth than SKYMAP's."""
    c = built_study.cities[0]
    assert set(c.scenario_fields) == set(skymap.SCENARIO_LEARNERS)
    stream = np.random.SeedSequence([0, 1]).generate_state(4)
    flat, rsrp = skymap._samples(c.city, int(stream[0]), None, 1)
    np.testing.assert_array_equal(flat, c.sample_flat)
    again = skymap.learn_fields(c.city, flat, rsrp, name="skyroute", independent=False, seed=int(stream[1]),
                                scenario=skymap.prior_scenario(c.city))  # fmt: skip
    first = c.scenario_fields["skyroute"]
    assert skymap.SCALED_RESIDUALS and all(cell.scaled for cell in first.learned.cells.values())
    np.testing.assert_array_equal(again.p_out, first.p_out)
    np.testing.assert_array_equal(again.mean_db, first.mean_db)
    valid = np.asarray(c.city.valid)
    truth = c.city.sinr_true_db[valid]

    def rms(f):
        return float(np.sqrt(np.mean((f.mean_db[valid] - truth) ** 2)))

    assert rms(first) < rms(c.learned)
    assert not np.array_equal(c.scenario_fields["skyroute-off"].p_out, first.p_out)


def test_exact_budget_rows_on_the_truth_equal_the_budgeted_search(default_study):
    """The exact rows on the truth, read off the front, are least_outage_within's answers."""
    from skyroute.search.graph import least_outage_within

    c = default_study.cities[0]
    g = c.graph
    cu, cv = g.cells[g.u], g.cells[g.v]
    truth = g.search_graph(skymap.edge_outage_m(c.city.sinr_true_db, False, cu, cv, g.length_m, "grid"))
    got = {(r.pair, r.method): r for r in c.rows}
    for p, (src, dst) in enumerate(c.pairs):
        for delta in skymap.BUDGETS:
            row = got[(p, skymap.budget_row("exact", "truth", delta))]
            path = least_outage_within(truth, int(src), int(dst), row.budget_m)
            assert row.planned_outage_m == pytest.approx(path.outage_m, abs=1e-9)
            assert row.length_m == pytest.approx(path.length_m, rel=1e-12)


def test_cli_reports_progress_and_a_failure_in_one_sentence(tmp_path, capsys, monkeypatch):
    """The study's progress lines go to standard error; a failure inside it is one sentence, no file written."""
    import re

    from skyroute.cli import main
    from skyroute.errors import NoPathError

    def study(*args, progress, **kwargs):
        progress("city 1: building it (buildings, sites, path loss, shadowing)")
        raise NoPathError("no path from node 3 to node 9: no edges lead from one to the other.")

    monkeypatch.setattr(skymap, "run_skymap", study)
    assert main(["skymap", "--out", str(tmp_path / "out"), "--cities", "1", "--progress"]) == 1
    *lines, error = capsys.readouterr().err.splitlines()
    assert error == "error: no path from node 3 to node 9: no edges lead from one to the other."
    assert lines and all(re.match(r"^skyroute skymap: .+, \d+ (s|min|h) elapsed$", line) for line in lines)
    assert not (tmp_path / "out" / "report.md").exists()
