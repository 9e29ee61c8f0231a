"""Run ``skyroute ARGS`` in this process and stop for good at one chosen point, for a test to ``kill -9`` it there.

    python tests/killpoints.py POINT MARKER [--small-study] -- ARGS...

POINT is where the process stops:

- ``none``: nowhere (an unbroken run);
- ``runs:N``: once this process has logged N runs of a sweep and the next one,
  with the last line of both halves of the log then cut in two, as a kill in
  the middle of their writes leaves them;
- ``write:NAME``: inside the atomic write of the file NAME, the temporary file
  holding half its bytes, before it is renamed.

Once stopped, the process creates MARKER and sleeps until it is killed: the
kill lands exactly at the point, whatever the machine's speed.
``--small-study`` makes ``skyroute reproduce`` study a coarse 31 x 31 map of
20 m cells under one reading with a few alphas: the same code, quicker.
"""

from __future__ import annotations

import contextlib
import os
import sys
import time
from pathlib import Path


def _stop(marker: Path) -> None:
    marker.touch()
    while True:
        time.sleep(60)


def _cut_last_line(path: Path) -> None:
    data = path.read_bytes()
    start = data.rstrip(b"\n").rfind(b"\n") + 1
    os.truncate(path, start + (len(data) - start) // 2)


def _stop_after_runs(n: int, marker: Path) -> None:
    from skyroute.experiments.sweep import RunLog

    real_add = RunLog.add
    logged = 0

    def add(self, run):
        nonlocal logged
        real_add(self, run)
        logged += 1
        if logged > n:
            for name in (RunLog.PARTIAL_JSONL, RunLog.PARTIAL_CSV):
                _cut_last_line(self.folder / name)
            _stop(marker)

    RunLog.add = add


def _stop_in_write(name: str, marker: Path) -> None:
    from skyroute import _atomic

    real_atomic_path = _atomic.atomic_path

    @contextlib.contextmanager
    def atomic_path(path):
        with real_atomic_path(path) as tmp:
            yield tmp
            if Path(path).name == name:
                os.truncate(tmp, tmp.stat().st_size // 2)
                _stop(marker)

    _atomic.atomic_path = atomic_path


def _small_study() -> None:
    from skyroute.experiments import reproduce
    from skyroute.radio import Scenario

    small = Scenario.paper().replace(area={"resolution_m": 20.0, "cells": (31, 31)})
    Scenario.paper = classmethod(lambda cls: small)  # type: ignore[method-assign]
    reproduce.READINGS = {"column-0.407": reproduce.READINGS["column-0.407"]}
    reproduce.DENSE_ALPHAS = "1:2:0.25,3,inf"


def main(argv: list[str]) -> int:
    point, marker = argv[0], Path(argv[1])
    rest = argv[2:]
    if rest[:1] == ["--small-study"]:
        _small_study()
        rest = rest[1:]
    assert rest[:1] == ["--"], "usage: killpoints.py POINT MARKER [--small-study] -- ARGS..."
    kind, _, value = point.partition(":")
    if kind == "runs":
        _stop_after_runs(int(value), marker)
    elif kind == "write":
        _stop_in_write(value, marker)
    else:
        assert kind == "none", f"unknown point {point!r}"
    from skyroute.cli import main as skyroute

    return skyroute(rest[1:])


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
