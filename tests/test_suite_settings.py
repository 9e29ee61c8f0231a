"""The suite runs the same Hypothesis examples on every clone, with or without the CI variable set."""

import os
import subprocess
import sys

import pytest
from conftest import DETERMINISTIC_EXAMPLES, ROOT
from hypothesis import settings


def test_the_default_run_is_derandomized_without_a_database(request):
    if request.config.getoption("--hypothesis-profile", None):
        pytest.skip("a Hypothesis profile was chosen on the command line")
    assert settings.get_current_profile_name() == "deterministic"
    active = settings.default
    assert active.derandomize is True
    assert active.database is None
    assert active.max_examples == DETERMINISTIC_EXAMPLES


@pytest.mark.parametrize("ci", [None, "true"], ids=["CI unset", "CI set"])
def test_the_readmes_test_command_loads_the_same_profile_with_and_without_ci(ci):
    # Hypothesis loads its own "ci" profile when CI is set; the suite's conftest must win either way.
    env = {k: v for k, v in os.environ.items() if k not in ("CI", "PYTEST_ADDOPTS")}
    if ci is not None:
        env["CI"] = ci
    test = f"{__file__}::test_the_default_run_is_derandomized_without_a_database"
    run = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", test],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert run.returncode == 0, run.stdout + run.stderr
    assert "1 passed" in run.stdout
