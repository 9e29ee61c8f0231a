"""Label searches within a memory budget and a deadline: they stop with one sentence, never an out-of-memory kill."""

import resource
import subprocess
import sys

import numpy as np
import pytest

from skyroute import InvalidInputError, QualityMap, SearchLimitError, pareto, plan
from skyroute.search import SearchBudget
from skyroute.synthetic import correlated_outage


@pytest.fixture(scope="module")
def big_map(tmp_path_factory):
    path = tmp_path_factory.mktemp("budget") / "big.npz"
    correlated_outage((600, 600), seed=3).save(path)
    return path


def test_a_small_memory_budget_stops_the_front_with_a_sentence():
    qm = correlated_outage((200, 200), seed=3)
    with pytest.raises(SearchLimitError, match=r"memory limit of 2 MiB, at [\d,]+ labels"):
        pareto(qm, (0, 0), (199, 199), budget=SearchBudget(max_memory_bytes=2 * 2**20))
    # The same search with room to spare finishes and gives a front.
    assert pareto(qm, (0, 0), (199, 199), budget=SearchBudget(max_memory_bytes=2**30))


def test_a_deadline_stops_a_bounded_plan_and_progress_is_reported():
    qm = correlated_outage((600, 600), seed=3)
    seen = []
    budget = SearchBudget.with_timeout(0.05, progress=lambda labels, s: seen.append(labels))
    with pytest.raises(SearchLimitError, match="when its time ran out"):
        pareto(qm, (0, 0), (599, 599), budget=budget)
    assert seen and seen == sorted(seen)
    with pytest.raises(InvalidInputError, match="positive number of seconds"):
        SearchBudget.with_timeout(0)


def test_budget_reaches_the_bounded_plans_too():
    mask = np.zeros((300, 300), dtype=bool)
    mask[100:200, :290] = True
    qm = QualityMap.from_outage(mask)
    with pytest.raises(SearchLimitError):
        plan(qm, (0, 0), (299, 0), max_qod_s=1.0, budget=SearchBudget(max_memory_bytes=2**20))


def _peak_rss_mib(args):
    """Peak resident memory of a child process running the CLI, MiB."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    proc = subprocess.run([sys.executable, "-m", "skyroute", *args], capture_output=True, text=True, timeout=300)
    after = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    assert after >= before
    return proc, after / 1024


def test_the_budget_holds_for_the_whole_process(big_map):
    # The baseline: the interpreter, skyroute, the map and a front between two neighbouring cells.
    base, base_mib = _peak_rss_mib(["pareto", str(big_map), "--cells", "--from", "0", "0", "--to", "1", "1"])
    assert base.returncode == 0, base.stderr
    budget_mib = 64
    proc, peak_mib = _peak_rss_mib(
        ["pareto", str(big_map), "--cells", "--from", "0", "0", "--to", "599", "599", "--max-memory", f"{budget_mib}M"]
    )
    assert proc.returncode == 1
    assert proc.stderr.startswith("error: the label search stopped before passing the memory limit of 64 MiB")
    assert len(proc.stderr.strip().splitlines()) == 1
    assert peak_mib < base_mib + budget_mib, (peak_mib, base_mib)
