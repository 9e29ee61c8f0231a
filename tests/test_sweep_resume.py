"""A sweep stopped by Ctrl-C keeps its complete rows; resumed, it gives the same files as an unbroken run."""

import os
import subprocess
import sys

import pytest

from skyroute.cli import main

ALPHAS = "1:3:0.01,inf"  # 202 alphas: 1616 runs with 2 pairs, 2 models, 2 algorithms


@pytest.fixture
def inputs(sweep_inputs):
    return sweep_inputs


def _args(map_file, pairs, out, *extra):
    return ["sweep", "--map", str(map_file), "--pairs", str(pairs), "--alphas", ALPHAS, "--out", str(out), *extra]


def _rows(path):
    return path.read_text().count("\n") - 1 if path.exists() else 0


# The sweep's own process, stopped by a real Ctrl-C at a fixed point: right after its 100th row is logged,
# it sends SIGINT to its process group, as a terminal does, so the test never races the sweep's speed.
_INTERRUPTED_AT_100 = """
import os, signal, sys
from skyroute.cli import main
from skyroute.experiments.sweep import RunLog

add, added = RunLog.add, []

def add_then_interrupt(self, run):
    add(self, run)
    added.append(run)
    if len(added) == 100:
        os.killpg(os.getpgrp(), signal.SIGINT)

RunLog.add = add_then_interrupt
sys.exit(main(sys.argv[1:]))
"""


def test_interrupted_and_resumed_equals_unbroken(inputs, tmp_path, capsys):
    map_file, pairs = inputs
    assert main(_args(map_file, pairs, tmp_path / "whole")) == 0
    capsys.readouterr()
    broken = tmp_path / "broken"
    proc = subprocess.Popen(
        [sys.executable, "-c", _INTERRUPTED_AT_100, *_args(map_file, pairs, broken)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
        start_new_session=True,  # its own process group: the Ctrl-C reaches the sweep, not the tests
    )
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130
    assert len(err.strip().splitlines()) == 1 and "interrupted" in err and "--resume" in err
    kept = _rows(broken / "metrics.partial.csv")
    assert 100 <= kept < 1616
    assert not (broken / "metrics.json").exists()  # written only at the end, never half
    assert not (broken / "metrics.csv").exists() and not (broken / "runs.jsonl").exists()
    assert main(_args(map_file, pairs, broken, "--resume")) == 0
    assert f"{kept} of them from the earlier run" in capsys.readouterr().out
    for name in ("metrics.csv", "metrics.json", "runs.jsonl"):
        assert (broken / name).read_bytes() == (tmp_path / "whole" / name).read_bytes(), name


def test_resume_refuses_other_inputs(inputs, tmp_path, capsys):
    map_file, pairs = inputs
    out = tmp_path / "out"
    assert main(_args(map_file, pairs, out)) == 0
    code = main(
        ["sweep", "--map", str(map_file), "--pairs", str(pairs), "--alphas", "1,2", "--out", str(out), "--resume"]
    )
    assert code == 1 and "started with other inputs" in capsys.readouterr().err


def test_a_sweep_above_the_limits_is_refused_before_it_starts(inputs, tmp_path, capsys):
    map_file, pairs = inputs
    out = tmp_path / "big"
    code = main(["sweep", "--map", str(map_file), "--pairs", str(pairs), "--alphas", "1:1000:0.001", "--out", str(out)])
    captured = capsys.readouterr()
    assert code == 1 and "7,992,008 runs" in captured.out and "pass --yes" in captured.err
    assert not out.exists()


def test_a_sweep_stops_at_its_timeout_and_resumes(inputs, tmp_path, capsys):
    map_file, pairs = inputs
    out = tmp_path / "timed"
    code = main(_args(map_file, pairs, out, "--timeout", "0.3"))
    err = capsys.readouterr().err
    assert code == 1 and "stopped at its --timeout of 0.3 s" in err and "--resume" in err
    kept = _rows(out / "metrics.partial.csv")
    assert 0 < kept < 1616
    assert main(_args(map_file, pairs, out, "--resume")) == 0 and _rows(out / "metrics.csv") == 1616
    assert not (out / "metrics.partial.csv").exists() and not (out / "runs.partial.jsonl").exists()


def _stats(folder):
    return {p.name: (p.stat().st_ino, p.stat().st_mtime_ns) for p in folder.iterdir()}


@pytest.fixture
def work(monkeypatch):
    """Counts of the work a command does: plans (each pair of a plan_many call) and figures drawn."""
    import matplotlib.figure

    import skyroute.planning as planning  # a sweep imports plan and plan_many from here when it plans

    counts = {"planned": 0, "drawn": 0}
    real_plan, real_many, real_savefig = planning.plan, planning.plan_many, matplotlib.figure.Figure.savefig

    def plan(*args, **kwargs):
        counts["planned"] += 1
        return real_plan(*args, **kwargs)

    def plan_many(grid, pairs, **kwargs):
        counts["planned"] += len(pairs)
        return real_many(grid, pairs, **kwargs)

    def savefig(self, *args, **kwargs):
        counts["drawn"] += 1
        return real_savefig(self, *args, **kwargs)

    monkeypatch.setattr(planning, "plan", plan)
    monkeypatch.setattr(planning, "plan_many", plan_many)
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", savefig)
    return counts


SHORT = "1:2:0.25,inf"  # 6 alphas: 48 runs


def test_a_second_resume_of_a_finished_sweep_plans_draws_and_writes_nothing(inputs, tmp_path, capsys, work):
    map_file, pairs = inputs
    out = tmp_path / "out"
    args = ["sweep", "--map", str(map_file), "--pairs", str(pairs), "--alphas", SHORT, "--out", str(out), "--resume"]
    assert main(args) == 0
    assert work["planned"] >= 48 and work["drawn"] == 6  # 4 metric curves and 2 path figures
    files = {p.name: p.read_bytes() for p in out.iterdir()}
    before = _stats(out)
    capsys.readouterr()
    work.update(planned=0, drawn=0)
    assert main(args) == 0
    assert work == {"planned": 0, "drawn": 0}
    assert _stats(out) == before  # not one file rewritten, nor one added or removed
    assert {p.name: p.read_bytes() for p in out.iterdir()} == files
    assert "48 runs, every one done earlier and every file unchanged" in " ".join(capsys.readouterr().out.split())


def test_a_resume_of_a_finished_sweep_rewrites_only_the_files_that_changed(inputs, tmp_path, work):
    map_file, pairs = inputs
    out = tmp_path / "out"
    args = ["sweep", "--map", str(map_file), "--pairs", str(pairs), "--alphas", SHORT, "--out", str(out), "--resume"]
    assert main(args) == 0
    files = {p.name: p.read_bytes() for p in out.iterdir()}
    (out / "paths_a.png").unlink()
    (out / "metrics.csv").write_text("edited\n")
    before = _stats(out)
    work.update(planned=0, drawn=0)
    assert main(args) == 0
    assert work["planned"] == 0
    after = _stats(out)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == files
    rewritten = {name for name in after if before.get(name) != after[name]}
    assert rewritten == {"metrics.csv", "paths_a.png"}
