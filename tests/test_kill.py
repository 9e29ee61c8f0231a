"""``kill -9`` of a sweep or of the reproduction at chosen points, then the same command again.

Each run is a real process, stopped by ``tests/killpoints.py`` at an exact
point (in the middle of a log line, inside the write of a named file) and
killed there with SIGKILL, so that where it dies does not depend on the
machine's speed. After each kill no file under a final name is half-written;
after the last, the finished folder is byte for byte the folder of an
unbroken run (the report's run-time line aside).
"""

from __future__ import annotations

import csv
import json
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from skyroute.experiments.sweep import RunLog

DRIVER = Path(__file__).with_name("killpoints.py")
ALPHAS = "1:2:0.1,inf"  # 12 alphas: 96 runs with 2 pairs, 2 models, 2 algorithms
TEMPORARY = re.compile(r"\..+\.[a-z0-9_]{8}\.tmp(\.[^.]*)?")  # atomic_path's temporary files
LOG = {RunLog.PARTIAL_JSONL, RunLog.PARTIAL_CSV}  # appended a line at a time: a torn last line is allowed


def _run(point: str, args: list[str], marker: Path, *driver_flags: str) -> subprocess.CompletedProcess:
    """Run the CLI under the driver; stopped at `point`, kill it there with SIGKILL."""
    marker.unlink(missing_ok=True)
    proc = subprocess.Popen(
        [sys.executable, str(DRIVER), point, str(marker), *driver_flags, "--", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    if point != "none":
        hang_guard = time.monotonic() + 600  # only against a hang: the point is reached at any speed
        while not marker.exists():
            if proc.poll() is not None:
                out, err = proc.communicate()
                pytest.fail(f"the run ended (exit {proc.returncode}) before {point}: {out}{err}")
            if time.monotonic() > hang_guard:
                proc.kill()
                pytest.fail(f"the run never reached {point}")
            time.sleep(0.01)
        proc.send_signal(signal.SIGKILL)
    out, err = proc.communicate(timeout=600)
    expected = -signal.SIGKILL if point != "none" else 0
    assert proc.returncode == expected, out + err
    return subprocess.CompletedProcess(proc.args, proc.returncode, out, err)


def _files(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def _no_half_written_file(folder: Path, whole: Path, same=lambda name, data, ref: data == ref) -> list[str]:
    """Check every file under a final name in `folder` against the unbroken run's; returns the temporaries."""
    temporaries = []
    for name, data in _files(folder).items():
        if TEMPORARY.fullmatch(name):
            temporaries.append(name)
        elif name not in LOG:
            assert (whole / name).exists(), f"{name}: not a file of the unbroken run"
            assert same(name, data, (whole / name).read_bytes()), f"{name} differs from the unbroken run's"
    return temporaries


def _same_inputs(name: str, data: bytes, ref: bytes) -> bool:
    """sweep.json holds the inputs, then the outputs' digests once they are all written."""
    if name != RunLog.MANIFEST:
        return data == ref
    manifest = json.loads(ref)
    manifest.pop("outputs")
    return json.loads(data) in (manifest, json.loads(ref))


@pytest.fixture
def sweep_args(sweep_inputs):
    map_file, pairs = sweep_inputs
    return lambda out, *extra: ["sweep", "--map", str(map_file), "--pairs", str(pairs), "--alphas", ALPHAS,
                                "--out", str(out), *extra]  # fmt: skip


def test_a_sweep_killed_at_five_points_and_resumed_equals_an_unbroken_one(sweep_args, tmp_path):
    marker = tmp_path / "stopped"
    whole, broken = tmp_path / "whole", tmp_path / "broken"
    _run("none", sweep_args(whole), marker)
    rows = list(csv.DictReader((whole / "metrics.csv").open()))
    assert len(rows) == 96 and any(r["reason"] for r in rows) and not all(r["reason"] for r in rows)
    # In the middle of the log, twice (the second time in a resumed run), then inside the writes of
    # metrics.json, of the last figure and of the manifest's record of the outputs.
    for k, (point, resume) in enumerate(
        [
            ("runs:10", ()),
            ("runs:30", ("--resume",)),
            ("write:metrics.json", ("--resume",)),
            ("write:paths_b.png", ("--resume",)),
            ("write:sweep.json", ("--resume",)),
        ]  # fmt: skip
    ):
        _run(point, sweep_args(broken, *resume), marker)
        temporaries = _no_half_written_file(broken, whole, _same_inputs)
        if k < 2:  # killed while planning: only the log and the manifest
            assert set(_files(broken)) == LOG | {RunLog.MANIFEST}
            assert _rows(broken / RunLog.PARTIAL_CSV) == (11 if k == 0 else 41) - 1  # the torn row is not a row
        else:  # killed inside a write: its temporary file is left, the file's name is not taken
            assert len(temporaries) == 1 and temporaries[0].startswith("." + point.split(":")[1].split(".")[0])
    done = _run("none", sweep_args(broken, "--resume"), marker)
    assert "96 runs" in done.stdout
    assert _files(broken) == _files(whole)
    # Once more: every run is done and every file as written, so nothing is planned or written.
    before = {p.name: (p.stat().st_ino, p.stat().st_mtime_ns) for p in broken.iterdir()}
    again = _run("none", sweep_args(broken, "--resume"), marker)
    assert "nothing to plan or write" in " ".join(again.stdout.split())
    assert {p.name: (p.stat().st_ino, p.stat().st_mtime_ns) for p in broken.iterdir()} == before


def _rows(path: Path) -> int:
    return path.read_text().count("\n") - 1


def _without_run_time(text: bytes) -> bytes:
    return re.sub(rb"- Run time: [0-9.]+ s\.", b"- Run time: (removed) s.", text)


def _same_report(name: str, data: bytes, ref: bytes) -> bool:
    return data == ref if name != "report.md" else _without_run_time(data) == _without_run_time(ref)


def test_the_reproduction_killed_at_three_points_and_run_again_equals_an_unbroken_one(tmp_path):
    marker = tmp_path / "stopped"
    whole, broken = tmp_path / "whole", tmp_path / "broken"
    _run("none", ["reproduce", "--out", str(whole), "--quiet"], marker, "--small-study")
    names = set(_files(whole))
    assert {"report.md", "metrics.csv", "metrics.json", "fig4_length_m.png"} <= names
    # The first file, a figure in the middle, the last file.
    for point in ("write:metrics.csv", "write:fig5_qor_pct.png", "write:report.md"):
        _run(point, ["reproduce", "--out", str(broken), "--quiet"], marker, "--small-study")
        temporaries = _no_half_written_file(broken, whole, _same_report)
        assert len(temporaries) == 1 and temporaries[0].startswith("." + point.split(":")[1].split(".")[0] + ".")
    _run("none", ["reproduce", "--out", str(broken), "--quiet"], marker, "--small-study")
    assert set(_files(broken)) == names  # the temporaries of the killed runs are gone
    for name in names:
        assert _same_report(name, (broken / name).read_bytes(), (whole / name).read_bytes()), name
