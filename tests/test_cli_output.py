"""The command line off a terminal (full lines, --progress), its --help panels, and what its messages say."""

import io
import re
import threading
import time

import numpy as np
import pytest
from conftest import ROOT
from conftest import run_cli as run
from rich.console import Console

from skyroute import QualityMap
from skyroute.volume import QualityVolume

#: A progress line: ``skyroute CMD: stage [done[/total]], N s elapsed``.
PROGRESS_LINE = re.compile(r"^skyroute (plan|pareto|sweep|map|reproduce|snarm): .+, \d+ (s|min|h) elapsed$")


@pytest.fixture
def volume_file(tmp_path):
    """A 8 x 6 x 3 volume of 10 m cells, an outage wall at i = 4 on the lowest layer."""
    outage = np.zeros((8, 6, 3), dtype=bool)
    outage[4, 0:5, 0] = True
    path = tmp_path / "vol.npz"
    QualityVolume(outage, np.array([60.0, 90.0, 120.0]), resolution_m=10.0).save(path)
    return path


@pytest.fixture
def small_scenario(tmp_path):
    """The paper's scenario on a focus area of 5 x 5 cells, as a TOML file."""
    text = (ROOT / "scenarios" / "paper.toml").read_text()
    assert text.count("cells = [61, 61]") == 1
    path = tmp_path / "small.toml"
    path.write_text(text.replace("cells = [61, 61]", "cells = [5, 5]"))
    return path


# -- full lines off a terminal ---------------------------------------------------------------------------------------


def test_off_a_terminal_a_table_wider_than_80_columns_prints_in_full(capsys, volume_file):
    code, out, err = run(capsys, "pareto", volume_file, "--cells", "--from", 0, 0, 60, "--to", 7, 0, 60)
    assert code == 0, err
    header = next(line for line in out.splitlines() if "length m" in line)
    assert len(header) > 80
    for column in ("#", "length m", "outage m", "outage s", "longest outage s", "QOR %", "max QOD", "climb m"):
        assert column in header
    assert "descent m" in header and "…" not in out


def test_off_a_terminal_a_long_message_is_one_line(capsys, map_file, tmp_path):
    deep = tmp_path / ("a-folder-whose-name-is-long-enough-to-push-the-line-past-eighty-columns" * 2)
    deep.mkdir()
    png = deep / "flight.png"
    code, out, err = run(capsys, "plan", map_file, "--cells", "--from", 0, 0, "--to", 5, 0, "--png", png)
    assert code == 0, err
    assert f"wrote {png}: the map with the path" in out.splitlines()


# -- --help panels ---------------------------------------------------------------------------------------------------

PANELS = {
    "plan": ["Map", "Endpoints", "Cost model", "Flight rules", "Bounds", "Output", "Export", "Limits"],
    "pareto": ["Map", "Endpoints", "Cost model", "Flight rules", "Output", "Limits"],
    "sweep": ["Map and pairs", "Study", "Output", "Limits", "Cluster"],
    "map": ["Scenario", "Output", "Computation", "Airspace"],
    "reproduce": ["Study", "Output"],
}


@pytest.mark.parametrize("command", sorted(PANELS))
def test_help_groups_the_options_in_panels(capsys, command):
    import typer.main

    from skyroute.cli import app

    code, out, _ = run(capsys, command, "--help")
    assert code == 0
    titles = re.findall(r"^╭─ (.+?) ─+╮$", out, re.M)
    assert titles == ["Arguments", "Options", *PANELS[command]] or titles == ["Options", *PANELS[command]]
    click_command = typer.main.get_command(app).commands[command]  # type: ignore[attr-defined]
    unplaced = [p.name for p in click_command.params if p.param_type_name == "option" and not p.rich_help_panel]
    assert unplaced == []


def test_help_panels_name_only_options_of_the_command():
    import typer
    import typer.main

    from skyroute.cli._options import Command, help_panels

    app = typer.Typer()

    @help_panels({"Output": ("nowhere",)})
    def command(out: str = "x") -> None:
        """A command."""

    app.command("c", cls=Command)(command)
    with pytest.raises(TypeError, match="help panels name no option nowhere"):
        typer.main.get_command(app)


def test_root_help_says_reproduce_writes_fig9(capsys):
    code, out, _ = run(capsys, "--help")
    assert code == 0
    assert "Figs. 2-8 and fig9" in " ".join(out.split())


# -- progress --------------------------------------------------------------------------------------------------------


class Clock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def _off_terminal():
    return Console(file=io.StringIO())


def Progress(*args, **kwargs):
    from skyroute.cli._progress import Progress

    return Progress(*args, **kwargs)


def test_progress_lines_come_every_few_seconds_and_end_with_the_last_state():
    clock, stream = Clock(), io.StringIO()
    with Progress(
        "skyroute sweep", _off_terminal(), lines=True, every_s=5.0, clock=clock, stream=stream, heartbeat=False
    ) as p:
        for now, done in ((1.0, 1), (2.0, 2), (4.0, 3), (6.0, 4), (7.0, 5), (8.0, 6)):
            clock.now = now
            p.update("planning", done, 6)
        clock.now = 9.0
    assert stream.getvalue().splitlines() == [
        "skyroute sweep: planning 1/6, 1 s elapsed",
        "skyroute sweep: planning 4/6, 6 s elapsed",
        "skyroute sweep: planning 6/6, 9 s elapsed",
    ]


def test_progress_writes_nothing_without_the_flag_nor_the_last_state_after_an_error():
    clock, stream = Clock(), io.StringIO()
    with Progress("skyroute map", _off_terminal(), clock=clock, stream=stream, heartbeat=False) as p:
        p.update("rows", 1, 2)
    assert stream.getvalue() == ""
    with (
        pytest.raises(ValueError),
        Progress("skyroute map", _off_terminal(), lines=True, clock=clock, stream=stream, heartbeat=False) as p,
    ):
        p.update("rows", 1, 3)
        clock.now = 1.0
        p.update("rows", 2, 3)
        raise ValueError
    assert stream.getvalue().splitlines() == ["skyroute map: rows 1/3, 0 s elapsed"]


def test_progress_repeats_the_line_of_a_long_stage():
    stream = io.StringIO()
    with Progress("skyroute snarm", _off_terminal(), lines=True, every_s=0.01, stream=stream) as p:
        p.update("the city's outage probability map")
        deadline = time.monotonic() + 60.0
        while stream.getvalue().count("\n") < 3 and time.monotonic() < deadline:
            time.sleep(0.01)
    lines = stream.getvalue().splitlines()
    assert len(lines) >= 3 and all(
        line.startswith("skyroute snarm: the city's outage probability map, ") for line in lines
    )
    assert not any(t.name == "skyroute-progress" for t in threading.enumerate())


def _progress_lines(err: str) -> list[str]:
    lines = err.splitlines()
    assert lines and all(PROGRESS_LINE.match(line) for line in lines), err
    return lines


def test_plan_and_pareto_write_progress_lines_only_with_progress(capsys, map_file):
    args = ("--cells", "--from", 0, 0, "--to", 5, 0)
    for command, stage in (("plan", "planning"), ("pareto", "Pareto front")):
        code, _, err = run(capsys, command, map_file, *args)
        assert code == 0 and err == ""
        code, _, err = run(capsys, command, map_file, *args, "--progress")
        assert code == 0
        assert _progress_lines(err)[0].startswith(f"skyroute {command}: {stage}")


def test_sweep_writes_progress_lines_only_with_progress(capsys, map_file, tmp_path):
    pairs = tmp_path / "pairs.csv"
    pairs.write_text("name,source_i,source_j,destination_i,destination_j\np1,0,0,5,0\n")
    common = ("--map", map_file, "--pairs", pairs, "--alphas", "1,2", "--models", "additive")
    code, out, err = run(capsys, "sweep", *common, "--algorithms", "astar", "--out", tmp_path / "a")
    assert code == 0 and err == ""
    assert "2 runs (1 pair x 1 model x 1 algorithm x 2 alphas)" in out
    code, _, err = run(capsys, "sweep", *common, "--out", tmp_path / "b", "--progress")
    assert code == 0
    lines = _progress_lines(err)
    assert lines[0].startswith("skyroute sweep: planning 0/4, ") and lines[-1].startswith(
        "skyroute sweep: planning 4/4, "
    )


def test_map_writes_progress_lines_only_with_progress_and_says_which_png(capsys, small_scenario, tmp_path):
    common = ("map", "--scenario", small_scenario, "--out", tmp_path / "m.npz")
    code, out, err = run(capsys, *common, "--png", tmp_path / "m.png")
    assert code == 0 and err == ""
    assert f"wrote {tmp_path / 'm.png'}: the SINR map, outage cells, sites and boresights" in out
    code, _, err = run(capsys, *common, "--progress")
    assert code == 0
    assert _progress_lines(err)[-1].startswith("skyroute map: rows of the 200 m map 5/5, ")


def test_map_of_several_heights_draws_each_layer_it_is_asked_to(capsys, small_scenario, tmp_path):
    code, out, err = run(
        capsys, "map", "--scenario", small_scenario, "--heights", "100,200", "--out", tmp_path / "v.npz",
        "--png", tmp_path / "v.png",
    )  # fmt: skip
    assert code == 0, err
    for h in (100, 200):
        png = tmp_path / f"v_h{h}m.png"
        assert png.read_bytes()[:4] == b"\x89PNG" and f"wrote {png}: the SINR map of the {h} m layer" in out


@pytest.mark.parametrize(
    ("command", "module", "function"),
    [
        ("reproduce", "skyroute.experiments.reproduce", "run_study"),
        ("snarm", "skyroute.experiments.snarm", "run_snarm"),
    ],
)
def test_long_studies_report_progress_and_an_error_stays_one_sentence(
    capsys, monkeypatch, tmp_path, command, module, function
):
    import importlib

    from skyroute.errors import NoPathError

    def study(*args, progress, **kwargs):
        # The study's own progress hook, called as the real study calls it, then a failure.
        if command == "reproduce":
            progress("searching windows: extended-nowrap", 0, 3)
        else:
            progress("the city's outage probability map under fading")
        raise NoPathError("no reading holds pairs like the paper's.")

    monkeypatch.setattr(importlib.import_module(module), function, study)
    code, _, err = run(capsys, command, "--out", tmp_path / "a")
    assert code == 1 and err == "error: no reading holds pairs like the paper's.\n"
    code, _, err = run(capsys, command, "--out", tmp_path / "b", "--progress")
    *progress, error = err.splitlines()
    assert code == 1 and error == "error: no reading holds pairs like the paper's."
    assert len(progress) >= 1 and all(PROGRESS_LINE.match(line) for line in progress)
    assert "Traceback" not in err


# -- scenarios -------------------------------------------------------------------------------------------------------


def test_scenario_list_shows_each_scenarios_own_one_line_description(capsys):
    from skyroute.radio.scenario import packaged_scenario_path, packaged_scenarios

    code, out, _ = run(capsys, "scenario", "list")
    assert code == 0
    rows = [line.split("\t") for line in out.splitlines()]
    assert [name for name, _ in rows] == packaged_scenarios()
    descriptions = [text for _, text in rows]
    assert len(set(descriptions)) == len(descriptions)
    for name, text in rows:
        lines = packaged_scenario_path(name).read_text().splitlines()
        assert text.endswith(".") and 20 < len(text) <= 120, name
        assert lines[0] == f"# {text}" and lines[1] == "#", name  # a line of its own, not a paragraph's start


def test_the_scenarios_folder_at_the_top_holds_the_packaged_scenarios():
    packaged = ROOT / "src" / "skyroute" / "scenarios"
    names = sorted(p.name for p in packaged.iterdir() if p.suffix in (".toml", ".csv"))
    top = sorted(p.name for p in (ROOT / "scenarios").iterdir() if p.suffix in (".toml", ".csv"))
    assert top == names
    assert all((ROOT / "scenarios" / n).read_bytes() == (packaged / n).read_bytes() for n in names)


def test_an_unreadable_scenario_file_names_the_shipped_scenarios(capsys, tmp_path):
    code, _, err = run(capsys, "map", "--scenario", tmp_path / "scenarios" / "paper.toml", "--out", tmp_path / "m.npz")
    assert code == 1 and err.count("\n") == 1
    assert "cannot read the scenario file" in err and "paper, paper-wraparound, skymap, snarm" in err


# -- counts and figures ----------------------------------------------------------------------------------------------


def test_counts_of_one_read_in_the_singular(capsys, tmp_path):
    strip = QualityMap.from_outage(np.array([[False], [True], [False]]), resolution_m=10.0)
    strip.save(tmp_path / "strip.npz")
    code, out, err = run(capsys, "plan", tmp_path / "strip.npz", "--cells", "--from", 0, 0, "--to", 2, 0)
    assert code == 0, err
    assert re.search(r"max QOD\s*│\s*1 state\s*│", out)
    served = QualityMap.from_outage(np.zeros((4, 1), dtype=bool), resolution_m=10.0)
    served.save(tmp_path / "served.npz")
    code, out, err = run(capsys, "pareto", tmp_path / "served.npz", "--cells", "--from", 0, 0, "--to", 3, 0)
    assert code == 0, err
    assert "Pareto front (0, 0) -> (3, 0): 1 point" in out and "1 points" not in out


# -- geo points ------------------------------------------------------------------------------------------------------


def _framed(tmp_path):
    from skyroute.geo import GeoFrame

    qm = QualityMap.from_outage(np.zeros((20, 20), dtype=bool), 10.0).with_frame(GeoFrame.at(48.0, 11.0))
    qm.save(tmp_path / "geo.npz")
    return tmp_path / "geo.npz", qm


def test_a_geo_point_outside_the_map_is_told_in_latitude_and_longitude(capsys, tmp_path):
    path, qm = _framed(tmp_path)
    lat, lon = (float(v) for v in qm.frame.to_latlon(100.0, 100.0))
    code, _, err = run(capsys, "plan", path, "--geo", "--from", 48.5, 11.0, "--to", lat, lon)
    assert code == 1 and err.count("\n") == 1
    assert "the point (48.5, 11) (lat, lon)" in err and "lies outside the map, which spans latitude 48.0" in err
    assert "longitude 11.0" in err and "swap" not in err


def test_a_geo_point_with_latitude_and_longitude_swapped_is_asked_about(capsys, tmp_path):
    path, qm = _framed(tmp_path)
    lat, lon = (float(v) for v in qm.frame.to_latlon(100.0, 100.0))
    code, _, err = run(capsys, "plan", path, "--geo", "--from", lon, lat, "--to", lat, lon)
    assert code == 1 and err.count("\n") == 1
    assert "did you swap latitude and longitude?" in err and f"({lat:g}, {lon:g}) lies inside" in err


def test_a_flight_with_one_handover_says_so_in_the_singular():
    import skyroute
    from skyroute.plot import plot_volume_path

    serving = np.zeros((8, 1, 2), dtype=np.int64)
    serving[4:] = 1
    qv = QualityVolume(np.zeros((8, 1, 2), dtype=bool), np.array([60.0, 90.0]), serving_cell=serving)
    t = skyroute.plan(qv, (0, 0, 0), (7, 0, 0))
    assert t.handovers == 1
    figure = plot_volume_path(qv, t)
    texts = [a.get_title() for a in figure.axes] + [t.get_text() for t in figure.texts]
    assert any(", 1 handover" in text and "1 handovers" not in text for text in texts), texts
