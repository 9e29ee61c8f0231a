import csv
import math

import numpy as np
import pytest

from skyroute import InvalidInputError, QualityMap, evaluate
from skyroute.cli import main
from skyroute.experiments import Pair, parse_alphas, read_pairs, sweep, write_metrics
from skyroute.experiments.reproduce import READINGS, study
from skyroute.radio import Scenario


def test_parse_alphas_ranges_values_and_inf():
    assert parse_alphas("1:3:0.5,5,10,inf") == [1.0, 1.5, 2.0, 2.5, 3.0, 5.0, 10.0, math.inf]
    assert parse_alphas("2, 1, 2") == [1.0, 2.0]
    for bad, msg in (
        ("0.5", "at least 1"),
        ("1:2", "start:stop:step"),
        ("1:2:0", "must be positive"),
        ("1:inf:1", "finite ends"),
        ("", "empty"),
    ):
        with pytest.raises(InvalidInputError, match=msg):
            parse_alphas(bad)


@pytest.fixture
def wall_map():
    mask = np.zeros((8, 6), dtype=bool)
    mask[4, 0:5] = True
    return QualityMap.from_outage(mask, resolution_m=10.0)


def test_sweep_records_every_combination_and_writes_csv(tmp_path, wall_map):
    pairs = [Pair("a", (0, 0), (7, 0)), Pair("b", (0, 5), (7, 5))]
    runs = sweep(wall_map, pairs, [1, 2, "inf"])
    assert len(runs) == 2 * 2 * 2 * 3
    write_metrics(runs, tmp_path / "m.csv", tmp_path / "m.json")
    rows = list(csv.DictReader((tmp_path / "m.csv").read_text().splitlines()))
    assert len(rows) == len(runs)
    assert {r["alpha"] for r in rows} == {"1", "2", "inf"}
    r = next(r for r in rows if r["pair"] == "a" and r["alpha"] == "1" and r["model"] == "additive")
    t = evaluate(wall_map, [(i, 0) for i in range(8)])
    assert float(r["length_m"]) == pytest.approx(t.length_m)
    assert float(r["qor_pct"]) == pytest.approx(t.qor_pct)


def test_read_pairs_in_cells_and_metres(tmp_path, wall_map):
    p = tmp_path / "p.csv"
    p.write_text("name,source_i,source_j,destination_i,destination_j\nx,0,0,7,5\n")
    assert read_pairs(p, wall_map) == [Pair("x", (0, 0), (7, 5))]
    p.write_text("name,source_x_m,source_y_m,destination_x_m,destination_y_m\nx,5,5,75,55\n")
    assert read_pairs(p, wall_map) == [Pair("x", (0, 0), (7, 5))]
    p.write_text("name,source_i,source_j,destination_i,destination_j\nx,0,0,9,5\n")
    with pytest.raises(InvalidInputError, match=r"p.csv:2: the destination \(9, 5\) is outside the map"):
        read_pairs(p, wall_map)
    p.write_text("a,b\n1,2\n")
    with pytest.raises(InvalidInputError, match="the header must be"):
        read_pairs(p, wall_map)


def test_sweep_cli(tmp_path, wall_map, capsys):
    wall_map.save(tmp_path / "m.npz")
    (tmp_path / "p.csv").write_text("name,source_i,source_j,destination_i,destination_j\nx,0,0,7,0\n")
    code = main(
        [
            "sweep",
            "--map",
            str(tmp_path / "m.npz"),
            "--pairs",
            str(tmp_path / "p.csv"),
            "--alphas",
            "1:2:0.5,inf",
            "--out",
            str(tmp_path / "out"),
        ]
    )
    assert code == 0, capsys.readouterr().err
    assert len(list(csv.DictReader((tmp_path / "out" / "metrics.csv").read_text().splitlines()))) == 2 * 2 * 4
    assert (tmp_path / "out" / "qor_pct.png").exists() and (tmp_path / "out" / "paths_x.png").exists()
    code = main(
        [
            "sweep",
            "--map",
            str(tmp_path / "m.npz"),
            "--pairs",
            str(tmp_path / "p.csv"),
            "--alphas",
            "0.3",
            "--out",
            str(tmp_path / "bad"),
        ]
    )
    assert code == 1 and "alpha must be at least 1" in capsys.readouterr().err


def _table(report):
    rows = {}
    for line in report.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 6 and cells[0].startswith("pair"):
            rows[(cells[0], cells[1])] = cells
    return rows


def _metrics(out):
    return list(csv.DictReader(open(out / "metrics.csv")))


def _get(rows, pair, algorithm, model, alpha):
    return next(
        r for r in rows if (r["pair"], r["algorithm"], r["model"], r["alpha"]) == (pair, algorithm, model, alpha)
    )


def test_study_writes_report_metrics_and_figures(small_study):
    out, study = small_study
    for name in (
        "report.md",
        "metrics.csv",
        "metrics.json",
        "fig_map.png",
        "fig2_pair1_paper.png",
        "fig3_pair2_additive.png",
        "fig4_length_m.png",
        "fig5_qor_pct.png",
        "fig6_max_qod.png",
    ):
        assert (out / name).stat().st_size > 0, name
    rows = _metrics(out)
    assert set(rows[0]) >= {
        "pair",
        "algorithm",
        "model",
        "alpha",
        "length_m",
        "qor_pct",
        "max_qod",
        "outage_m",
        "outage_s",
        "max_qod_s",
        "expanded",
    }
    assert {r["alpha"] for r in rows} >= {"1", "1.1", "1.3", "2", "inf"}
    assert study.checks.problems == [] and study.checks.trajectories == len(study.runs)


def test_report_table_is_filled_from_the_metrics(small_study):
    out, _ = small_study
    report = (out / "report.md").read_text()
    table = _table(report)
    rows = _metrics(out)
    for pair in ("pair1", "pair2"):
        shortest = float(_get(rows, pair, "dijkstra", "paper", "1")["length_m"])
        detour = float(_get(rows, pair, "dijkstra", "paper", "inf")["length_m"])
        astar_qor = float(_get(rows, pair, "astar", "paper", "1")["qor_pct"])
        assert table[(pair, "shortest length, Dijkstra (m)")][3] == f"{shortest:.1f}"
        assert table[(pair, "detour length, alpha = inf (m)")][3] == f"{detour:.1f}"
        assert table[(pair, "detour lengthening (%)")][3] == f"{100 * (detour / shortest - 1):.1f}"
        assert table[(pair, "QOR of the shortest path, A* (%)")][3] == f"{astar_qor:.1f}"
        l11 = float(_get(rows, pair, "dijkstra", "paper", "1.1")["length_m"])
        assert table[(pair, "Dijkstra, alpha = 1.1: length increase (%)")][3] == f"{100 * (l11 / shortest - 1):.2f}"
        q1 = float(_get(rows, pair, "astar", "additive", "1")["qor_pct"])
        q2 = float(_get(rows, pair, "astar", "additive", "2")["qor_pct"])
        cell = table[(pair, "A*, alpha = 2: QOR improvement, ratio reading (%)")][4]
        expected = "inf" if q2 == 0 else f"{100 * (q1 / q2 - 1):.1f}"
        assert cell.startswith(expected)
    # Every reading's numbers in the text are the run's own.
    _, study = small_study
    for r in study.readings:
        assert (
            f"{r.reading.name}**: {r.reading.title} |" in report or f"{r.reading.name}: {r.reading.title} |" in report
        )
        assert f"{r.reading.title} | {100 * r.region_share:.1f} % |" in report
        assert f"{r.windows} of {r.searched}" in report
    assert f"**{study.main.reading.name}**" in report


def test_study_trajectories_are_valid(small_study):
    _, study = small_study
    qm = study.qm
    for r in study.runs:
        t = r.trajectory
        assert t is not None  # the pairs were chosen so that an outage-free path exists
        assert tuple(t.cells[0]) == next(p.source for p in study.pairs if p.name == r.pair)
        if math.isinf(r.alpha):
            assert not qm.outage[t.cells[:, 0], t.cells[:, 1]].any()
        assert evaluate(qm, t.cells).length_m == pytest.approx(t.length_m)


def test_the_main_reading_is_the_nearest_one_with_pairs(small_study):
    _, study = small_study
    assert [r.reading.name for r in study.readings] == list(READINGS)
    scored = [r.focus.score for r in study.readings if r.focus is not None]
    assert study.main.focus is not None and study.main.focus.score == min(scored)
    for r in study.readings:
        if r.focus is None:
            assert r.runs == [] and r.pairs == []
        else:
            assert r.checks is not None and r.checks.problems == []
            assert len(r.runs) == len(study.runs) and r.scenario.area.origin_m == r.focus.origin_m


def test_a_reading_can_be_chosen_and_an_unknown_one_is_refused(capsys, tmp_path):
    scenario = Scenario.paper().replace(area={"resolution_m": 20.0, "cells": (31, 31)})
    chosen = study(scenario=scenario, reading="column-0.407")
    assert chosen.main.reading.name == "column-0.407" and chosen.chosen_by == "chosen with --reading"
    code = main(["reproduce", "--out", str(tmp_path / "r"), "--reading", "nope"])
    assert code == 1 and "unknown reading 'nope'" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()


def test_the_paper_scenario_holds_the_focus_area_its_own_search_finds():
    # Scenario.paper() and scenarios/paper.toml state the window that the main reading chooses; if the
    # search or the radio model changes, this says so instead of leaving the default stale.
    from skyroute.experiments.reproduce import run_reading

    paper = Scenario.paper()
    found = run_reading(READINGS["extended-nowrap"], paper)
    assert found.focus is not None and found.focus.origin_m == paper.area.origin_m
    assert 0.40 <= found.focus.outage_share <= 0.50 and found.checks.problems == []


def test_sweep_jobs_keep_a_sources_consecutive_pairs_together_and_cover_every_pair():
    from skyroute.config import SWEEP_JOB_PAIRS
    from skyroute.experiments.sweep import Pair, jobs_of, settings_of

    qm = QualityMap.from_outage(np.zeros((50, 50), dtype=bool))
    sources = [(0, 0)] * (SWEEP_JOB_PAIRS + 8) + [(1, 1)] * 5 + [(2, 2)] * (SWEEP_JOB_PAIRS + 3) + [(0, 0)] * 2
    pairs = [Pair(f"p{k}", s, (k % 50, 49)) for k, s in enumerate(sources)]
    jobs = jobs_of(pairs, settings_of(qm), [0.0], ["additive"], ["dijkstra"], [1.0, 2.0])
    for alpha in (1.0, 2.0):
        mine = [j for j in jobs if j.alpha == alpha]
        assert [n for j in mine for n in j.pairs] == list(range(len(pairs)))  # every pair once, in order
        # Cuts only at a change of source past SWEEP_JOB_PAIRS: (0, 0) x 40 | (1, 1) x 5, (2, 2) x 35 | (0, 0) x 2.
        first, second = SWEEP_JOB_PAIRS + 8, 2 * SWEEP_JOB_PAIRS + 16
        assert [j.pairs for j in mine] == [tuple(range(first)), tuple(range(first, second)), (second, second + 1)]
    skip = {("p0", "dijkstra", "additive", "1", "", "0")}
    assert 0 not in jobs_of(pairs, settings_of(qm), [0.0], ["additive"], ["dijkstra"], [1.0], skip)[0].pairs


def test_a_run_without_a_path_gives_its_reason_in_metrics_csv(tmp_path, wall_map):
    from skyroute import NoPathError, plan

    # "c" starts in outage: no outage-free path at alpha = inf; "a" has one (around the wall).
    pairs = [Pair("a", (0, 0), (7, 0)), Pair("c", (4, 0), (7, 0))]
    runs = sweep(wall_map, pairs, [1, "inf"], algorithms=["dijkstra"], models=["additive"])
    write_metrics(runs, tmp_path / "m.csv")
    rows = {(r["pair"], r["alpha"]): r for r in csv.DictReader((tmp_path / "m.csv").open())}
    with pytest.raises(NoPathError) as why:
        plan(wall_map, (4, 0), (7, 0), alpha=math.inf, algorithm="dijkstra", model="additive")
    assert rows[("c", "inf")]["reason"] == str(why.value) and str(why.value)
    assert rows[("c", "inf")]["length_m"] == "" and rows[("c", "inf")]["qor_pct"] == ""
    assert all(rows[k]["reason"] == "" and rows[k]["length_m"] for k in (("a", "1"), ("a", "inf"), ("c", "1")))


def test_the_metrics_csv_columns_are_documented_in_order():
    from pathlib import Path

    from skyroute.experiments.sweep import METRIC_COLUMNS

    paragraphs = (Path(__file__).parents[1] / "docs" / "planning.md").read_text().split("\n\n")
    paragraph = next(p for p in paragraphs if "`metrics.csv` has one row a run" in " ".join(p.split()))
    named = [c for c in paragraph.split("`")[1::2] if c in METRIC_COLUMNS]
    assert list(dict.fromkeys(named)) == list(METRIC_COLUMNS)


def test_reproduce_summary_says_in_words_which_reading_it_reports_in_full(capsys, monkeypatch, small_study, tmp_path):
    """The command's summary of a finished study: one line a reading, the main one named so, full lines."""
    from skyroute.experiments import reproduce

    _, finished = small_study
    monkeypatch.setattr(reproduce, "run_study", lambda out, **kwargs: finished)
    code = main(["reproduce", "--out", str(tmp_path / "r")])
    lines = capsys.readouterr().out.splitlines()
    assert code == 0
    readings = [line for line in lines if line.startswith("reading ")]
    assert len(readings) == len(READINGS) == len(finished.readings)
    main_line = f"reading {finished.main.reading.name}, reported in full (its pairs come nearest the paper's): "
    assert [line for line in readings if line.startswith(main_line)] == [
        line for line in readings if "reported in full" in line
    ]
    assert any(main_line in line and "pairs like the paper's in " in line for line in readings)
    assert not any(line.startswith(("main ", "     ")) for line in lines)
    names = tuple(f"{p.name}: " for p in finished.pairs)
    assert [line for line in lines if line.startswith(names)] == [
        f"{p.name}: cells {p.source} -> {p.destination}" for p in finished.pairs
    ]
    assert lines[-1].startswith(f"{len(finished.runs):,} runs in ") and "more files" in lines[-1]
