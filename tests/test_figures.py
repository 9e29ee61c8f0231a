"""Every figure the commands write reads: no text on text, no legend on a label, every marker whole.

One small run of each command that draws (``map``, ``plan`` and ``pareto`` in 2-D and 3-D,
``sweep``, ``reproduce``'s figures, ``snarm``), every figure checked from matplotlib's own extents
where it is saved (tests/figure_checks.py says what is checked).
"""

import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest
from conftest import run_cli
from figure_checks import layout_problems

from skyroute import QualityMap, QualityVolume, plan
from skyroute.plot import alphas_label, choose_paths, distinct_paths, plot_paths
from skyroute.radio import Scenario


@pytest.fixture
def checked(monkeypatch):
    """The layout problems of every figure the commands save, by file name.

    Each figure is checked where it would be saved, then closed unwritten: the
    writing is the other tests' (and takes as long as the drawing).
    """
    import skyroute.plot as plot

    problems: dict[str, list[str]] = {}

    def check(fig, path, dpi=150):
        problems[Path(path).name] = layout_problems(fig)
        plt.close(fig)

    monkeypatch.setattr(plot, "save_figure", check)
    return problems


def _small_paper_scenario(path: Path) -> Path:
    """The top of the paper's focus area (31 x 31 cells of 10 m): a site 3 m from the top edge, an outage wall."""
    path.write_text("[area]\norigin_m = [800.0, -807.0]\ncells = [31, 31]\nresolution_m = 10.0\n")
    return path


def test_every_figure_of_every_command_reads(checked, small_study, capsys, tmp_path):
    from skyroute.experiments.figures import write_figures
    from skyroute.experiments.snarm import run_snarm, write_outputs

    toml = _small_paper_scenario(tmp_path / "small.toml")
    run = lambda *args: run_cli(capsys, *args)  # noqa: E731
    code, _, err = run("map", "--scenario", toml, "--out", tmp_path / "map.npz", "--png", tmp_path / "map.png")
    assert code == 0, err
    code, _, err = run("map", "--scenario", toml, "--heights", "60,120", "--out", tmp_path / "vol.npz")
    assert code == 0, err
    grid = ("--cells", "--from", 0, 4, "--to", 29, 30)
    code, _, err = run("plan", tmp_path / "map.npz", *grid, "--alpha", 1.3, "--png", tmp_path / "flight.png")
    assert code == 0, err
    code, _, err = run("pareto", tmp_path / "map.npz", *grid, "--png", tmp_path / "front.png")
    assert code == 0, err
    ends = ("--from", 815, -795, 120, "--to", 1095, -500, 120)  # the destination in the top row
    code, _, err = run(
        "plan", tmp_path / "vol.npz", *ends, "--alpha", 5, "--climb-cost", 0.2, "--handover-cost", 20,
        "--png", tmp_path / "vol.png",
    )  # fmt: skip
    assert code == 0, err
    code, _, err = run("pareto", tmp_path / "vol.npz", *ends, "--png", tmp_path / "vol-front.png")
    assert code == 0, err
    pairs = tmp_path / "pairs.csv"
    pairs.write_text("name,source_i,source_j,destination_i,destination_j\np1,0,4,29,30\n")
    alphas = "1:3:0.1,5,10,inf"
    code, _, err = run("sweep", "--map", tmp_path / "map.npz", "--pairs", pairs, "--alphas", alphas,
                       "--out", tmp_path / "sweep")  # fmt: skip
    assert code == 0, err
    write_figures(small_study[1], tmp_path)  # what reproduce draws, of the study the study's tests share
    snarm = Scenario.packaged("snarm").replace(
        propagation={"fading_samples": 10}, area={"resolution_m": 40.0, "cells": (50, 50)}
    )
    study = run_snarm(snarm, starts=6, seed=0)
    write_outputs(study, tmp_path / "snarm")

    expected = {
        "map.png", "flight.png", "front.png", "vol.png", "vol-front.png",
        "paths_p1.png", "length_m.png", "qor_pct.png", "max_qod.png", "max_qod_s.png",
        "fig_map.png", "fig2_pair1_paper.png", "fig3_pair2_additive.png", "fig4_length_m.png",
        "fig7_max_qod_s.png", "fig8_front_pair1.png", "fig8_front_pair2.png", "fig9_altitudes_pair1.png",
        "city.png", "outage_map.png", "returns.png",
    }  # fmt: skip
    assert expected <= set(checked), sorted(expected - set(checked))
    bad = {name: found for name, found in checked.items() if found}
    assert not bad, "\n".join(f"{name}: {p}" for name, found in sorted(bad.items()) for p in found)

    # The keys say what the maps draw: the destination disk as a ring, every planner the report compares.
    from matplotlib.lines import Line2D

    from skyroute.experiments.snarm import DESTINATION_M, GOAL_RADIUS_M, METHODS
    from skyroute.plot import plot_snarm_city, plot_snarm_map

    goal = (DESTINATION_M, GOAL_RADIUS_M)
    for fig in (plot_snarm_city(study, *goal), plot_snarm_map(study, *goal)):
        legend = fig.axes[0].get_legend()
        texts = [t.get_text() for t in legend.get_texts()]
        disk = legend.legend_handles[next(k for k, t in enumerate(texts) if t.startswith("destination"))]
        assert isinstance(disk, Line2D) and disk.get_marker() == "o" and disk.get_markerfacecolor() == "none"
        plt.close(fig)
    assert all(any(t.startswith(m) for t in texts) for m in METHODS), texts


def _wall_map():
    """40 x 20 cells of 10 m, an outage wall across x = 20 with a gap at the top."""
    mask = np.zeros((40, 20), dtype=bool)
    mask[20, :16] = True
    return QualityMap.from_outage(mask, resolution_m=10.0)


def _path_lines(ax):
    return [line for line in ax.get_lines() if line.get_label().startswith("alpha")]


def test_alphas_with_one_path_share_a_line_and_a_sweep_draws_its_whole_range():
    qm = _wall_map()
    alphas = [1.0, 1.05, 1.1, 1.2, 1.5, 2.0, 3.0, 5.0, 10.0, math.inf]
    trajectories = [plan(qm, (0, 0), (39, 0), alpha=a, model="additive") for a in alphas]
    groups = distinct_paths(trajectories)
    assert 2 <= len(groups) < len(alphas)
    assert sum(len(g) for g in groups) == len(alphas)
    for g in groups:  # each group is one path, and no two groups are
        assert all(np.array_equal(t.cells, g[0].cells) for t in g)
    assert len({g[0].cells.tobytes() for g in groups}) == len(groups)

    ax = plot_paths(qm, trajectories).axes[0]
    lines = _path_lines(ax)
    assert len(lines) == len(groups)
    named = " ".join(line.get_label() for line in lines)
    assert "inf" in named and "alpha = 1" in named and "(same path)" in named
    plt.close(ax.figure)

    # Fewer lines than paths: the smallest and the largest alpha are always among them.
    ax = plot_paths(qm, trajectories, max_paths=2).axes[0]
    lines = _path_lines(ax)
    assert len(lines) == 2
    assert lines[0].get_label().startswith("alpha = 1") and "inf" in lines[-1].get_label()
    plt.close(ax.figure)
    assert choose_paths(groups, 2) == [groups[0], groups[-1]]
    assert alphas_label([2.0, 3.0, 5.0, 10.0, math.inf], among=alphas) == "2 to inf"
    assert alphas_label([2.0, 3.0, 5.0, math.inf], among=alphas) == "2 to 5, inf"
    assert alphas_label([1.0, 1.1, 2.0], among=alphas) == "1, 1.1, 2"


def test_each_top_view_shows_the_layer_its_flight_flies():
    from skyroute.experiments.altitudes import AltitudeStudy
    from skyroute.plot import plot_altitude_study

    low = _wall_map().outage
    high = np.zeros_like(low)
    high[10:12, 4:] = True
    qv = QualityVolume.from_outage(np.stack([low, high], axis=2), resolution_m=10.0, altitudes_m=(60.0, 90.0))
    best = plan(qv.layer(1), (0, 0), (39, 0), alpha=5.0)
    through = plan(qv, (0, 0, 0), (39, 0, 0), alpha=5.0, climb_cost=100.0)  # too dear to climb: stays at 60 m
    assert (through.cells[:, 2] == 0).all()
    study = AltitudeStudy(
        qv, [(60.0, plan(qv.layer(0), (0, 0), (39, 0), alpha=5.0)), (90.0, best)], 90.0, best, through
    )
    fig = plot_altitude_study(study)
    tops = [ax for ax in fig.axes if ax.images]
    assert len(tops) == 2
    for ax, layer, height in zip(tops, (high, low), ("90 m", "60 m"), strict=True):
        shown = np.asarray(ax.images[0].get_array()).T == 0.0  # outage cells are drawn black
        assert np.array_equal(shown, layer) and height in ax.get_title()
    plt.close(fig)


def test_the_check_finds_text_on_text_a_covered_label_and_a_marker_out_of_its_axes():
    fig, ax = plt.subplots(figsize=(4, 3))
    ax.set(xlim=(0, 10), ylim=(0, 10), xlabel="x (m)")
    assert layout_problems(fig) == []
    ax.plot([5], [10], "*", ms=12, clip_on=False)  # half above the top edge
    ax.text(2, 2, "first label")
    ax.text(2.2, 2.1, "second label")
    ax.legend(handles=ax.lines, labels=["star"], loc="upper center", bbox_to_anchor=(0.5, -0.05))
    ax.annotate("far", (8, 8), xytext=(30, -30), textcoords="offset points")
    problems = layout_problems(fig)
    plt.close(fig)
    assert any("'first label' overlaps" in p and "'second label'" in p for p in problems), problems
    assert any("x label 'x (m)' overlaps axes 0 legend" in p for p in problems), problems
    assert any("'*' marker" in p and "not inside its axes" in p for p in problems), problems
    assert any("the label 'far' is" in p for p in problems), problems


def test_the_check_finds_a_label_out_of_its_axes_and_an_unkeyed_or_unnamed_zone():
    from matplotlib.collections import LineCollection
    from matplotlib.patches import Rectangle

    fig, ax = plt.subplots(figsize=(4, 3))
    ax.set(xlim=(0, 10), ylim=(0, 10))
    ax.annotate("outside", (9.5, 5), xytext=(20, 0), textcoords="offset points", arrowprops={"arrowstyle": "-"})
    ax.add_patch(Rectangle((1, 1), 2, 2, hatch="xxx", fill=False, gid="blocked zone"))
    ax.add_collection(LineCollection([[(1, 1), (3, 1)]], gid="zone helipad"))
    problems = layout_problems(fig)
    plt.close(fig)
    assert any("the label 'outside' leaves its axes" in p for p in problems), problems
    assert any("the blocked zone cells are hatched without a key" in p for p in problems), problems
    assert any("the zone helipad is outlined without its name" in p for p in problems), problems


def _zoned_map():
    """The wall map with two zones beside the wall, names long enough to collide, and buildings."""
    qm = _wall_map()
    a, b, bld = (np.zeros(qm.shape, dtype=bool) for _ in range(3))
    a[14:20, 2:8] = True
    b[21:26, 2:8] = True
    bld[30:34, 14:18] = True
    return (
        qm.with_blocked(a, name="helipad of the west hospital", kind="zone")
        .with_blocked(b, name="east stadium and its car park", kind="zone")
        .with_blocked(bld, name="buildings", kind="building")
    )


def test_every_map_figure_shows_the_zones_and_reads():
    from skyroute.experiments.altitudes import AltitudeStudy
    from skyroute.plot import plot_altitude_study, plot_focus_area, plot_pair_panels, plot_volume_path

    qm = _zoned_map()
    names = {"helipad of the west hospital", "east stadium and its car park"}
    paths = [plan(qm, (0, 0), (39, 0), alpha=a) for a in (1.0, 3.0, math.inf)]
    qv = QualityVolume.from_outage(np.stack([qm.outage] * 2, axis=2), resolution_m=10.0, altitudes_m=(60.0, 90.0))
    qv = qv.with_blocked(qm.obstacles.lifted(2))
    through = plan(qv, (0, 0, 0), (39, 0, 0), alpha=5.0)
    best = plan(qv.layer(0), (0, 0), (39, 0), alpha=5.0)

    class Pair:
        def __init__(self, name, source, destination):
            self.name, self.source, self.destination = name, source, destination

    figures = {
        "paths": plot_paths(qm, paths, title="three alphas"),
        "panels": plot_pair_panels(qm, [("(a) one", paths[:2]), ("(b) two", paths[1:])], title="t", note="n"),
        "focus": plot_focus_area(qm, [Pair("p1", (0, 0), (39, 0)), Pair("p2", (13, 5), (39, 19))]),
        "volume": plot_volume_path(qv, through),
        "altitudes": plot_altitude_study(AltitudeStudy(qv, [(60.0, best)], 60.0, best, through)),
    }
    for name, fig in figures.items():
        maps = [ax for ax in fig.axes if ax.images]
        assert maps, name
        for ax in maps:
            assert {p.get_gid() for p in ax.patches} >= {"blocked zone", "blocked building"}, name
            assert names <= {t.get_text() for t in ax.texts}, name
        assert layout_problems(fig) == [], name
        plt.close(fig)
