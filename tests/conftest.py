from pathlib import Path

import numpy as np
import pytest
from hypothesis import settings

from skyroute import QualityMap

#: Examples per property test in the default run; a test may ask for fewer or more with
#: ``@settings(max_examples=...)``, except the fuzz tests, which take theirs from the profile.
DETERMINISTIC_EXAMPLES = 100
#: Examples per fuzz test in a run before a release (CONTRIBUTING.md, "Fuzzing before a release").
EXPLORE_EXAMPLES = 20_000

# The suite runs the same examples on every clone, with or without the CI variable (under which
# Hypothesis would load its own "ci" profile): derandomized, and with no example database, so that a
# failure once seen is not replayed on every later run. `--hypothesis-profile=explore` chooses the
# long randomised run, which keeps what it finds in .hypothesis/ to replay while it is being fixed.
settings.register_profile(
    "deterministic", derandomize=True, database=None, max_examples=DETERMINISTIC_EXAMPLES, deadline=None,
    print_blob=True,
)  # fmt: skip
settings.register_profile("explore", derandomize=False, max_examples=EXPLORE_EXAMPLES, deadline=None, print_blob=True)
settings.load_profile("deterministic")

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(__file__).resolve().parent / "data"
MOVINGAI = DATA / "movingai"


@pytest.fixture
def strip():
    """The worked example of docs/planning.md: 3 x 1 cells, the middle one in outage."""
    return QualityMap.from_outage(np.array([[False], [True], [False]]), resolution_m=10.0)


@pytest.fixture
def wall_map():
    """5 x 5, an outage wall across x = 2 with a gap at the top row."""
    mask = np.zeros((5, 5), dtype=bool)
    mask[2, 0:4] = True
    return QualityMap.from_outage(mask, resolution_m=10.0)


@pytest.fixture
def map_file(tmp_path):
    """A map file of 6 x 5 cells of 10 m: an outage wall at i = 3 for j = 0..3, a hole at (1, 4)."""
    sinr = np.full((6, 5), 5.0)
    sinr[3, 0:4] = -10.0
    sinr[1, 4] = -8.0
    path = tmp_path / "map.npz"
    QualityMap.from_sinr(sinr, resolution_m=10.0).save(path)
    return path


@pytest.fixture
def sweep_inputs(tmp_path):
    """A sweep's map (90 x 90 cells of 10 m, 30 % outage) and pairs file (pairs a and b, some runs without a path)."""
    from skyroute.synthetic import correlated_outage

    map_file = tmp_path / "map.npz"
    correlated_outage((90, 90), outage_share=0.3, seed=4, resolution_m=10.0).save(map_file)
    pairs = tmp_path / "pairs.csv"
    pairs.write_text("name,source_i,source_j,destination_i,destination_j\na,0,0,89,89\nb,5,80,85,3\n")
    return map_file, pairs


def run_cli(capsys, *args):
    """Run ``skyroute ARGS`` in-process: (exit code, standard output, standard error)."""
    from skyroute.cli import main

    code = main([str(a) for a in args])
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.fixture(scope="session")
def small_study(tmp_path_factory):
    """The whole study on a coarse map (20 m cells, 31 x 31): the same code path, quicker.

    One per test session: the study's tests and the figures' test share it.
    """
    from skyroute.experiments.reproduce import run_study
    from skyroute.radio import Scenario

    out = tmp_path_factory.mktemp("study")
    scenario = Scenario.paper().replace(area={"resolution_m": 20.0, "cells": (31, 31)})
    return out, run_study(out, scenario=scenario)
