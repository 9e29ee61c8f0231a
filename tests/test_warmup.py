"""Compiling ahead: the kernel groups, telling a cold cache from a warm one, and the faces."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
from conftest import run_cli

from skyroute.errors import InvalidInputError
from skyroute.warmup import GROUPS, cold_groups, warm, warm_in_background


def test_a_fresh_cache_is_cold_for_every_group(tmp_path):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    code = "from skyroute.warmup import cold_groups; print(','.join(cold_groups()))"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ",".join(g.name for g in GROUPS)


def test_a_warmed_group_is_cached_and_reported():
    report = warm(["plan"], workers=1)
    assert list(report.seconds) == ["plan"] and report.wall_s >= report.seconds["plan"] > 0
    assert "plan" not in cold_groups()


def test_the_background_process_compiles_and_exits_cleanly():
    assert warm_in_background([]) is None
    proc = warm_in_background(["plan"])
    assert proc is not None and proc.wait(timeout=300) == 0


@pytest.mark.parametrize("bad", [["nope"], ["plan", "radar"]])
def test_an_unknown_group_is_one_sentence(capsys, bad):
    with pytest.raises(InvalidInputError, match="unknown kernel group"):
        warm(bad)
    code, _, err = run_cli(capsys, "warmup", *bad)
    assert code == 1 and "unknown kernel group" in err and "Traceback" not in err


def test_workers_must_be_a_whole_number(capsys):
    with pytest.raises(InvalidInputError, match="workers must be"):
        warm(["plan"], workers=0)
    code, _, err = run_cli(capsys, "warmup", "--workers", "-1")
    assert code == 1 and "--workers" in err


def test_warmup_on_a_warm_cache_says_so(capsys):
    warm(["plan"], workers=1)
    code, out, _ = run_cli(capsys, "warmup", "plan")
    assert code == 0 and "compiled already" in out
