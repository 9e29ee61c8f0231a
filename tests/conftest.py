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


def run_cli(capsys, *args):
    """Run ``skyroute ARGS`` in-process: (exit code, standard output, standard error)."""
    from skyroute.cli import main

    code = main([str(a) for a in args])
    out = capsys.readouterr()
    return code, out.out, out.err
