import math
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from skyroute import InvalidInputError, QualityMap, evaluate


def test_worked_example_of_the_design_note(strip):
    t = evaluate(strip, [(0, 0), (1, 0), (2, 0)], speed_mps=10.0, alpha=3)
    assert t.length_m == 20.0
    assert t.qor_pct == pytest.approx(100 / 3)
    assert t.qods == (1,)
    assert t.max_qod == 1
    assert t.outage_m == 10.0
    assert t.outage_s == 1.0
    assert t.max_qod_s == 1.0
    assert t.flight_s == 2.0
    assert t.cost == 40.0  # 10 (1 + 3) / 2 + 10 (3 + 1) / 2


def test_single_state_path_has_zero_length(strip):
    t = evaluate(strip, [(1, 0)])
    assert (t.length_m, t.n_states, t.qor_pct, t.qods, t.outage_m, t.max_qod_s) == (0.0, 1, 100.0, (1,), 0.0, 0.0)


def test_outage_runs_at_the_ends_count_half_steps():
    qm = QualityMap.from_outage(np.array([[True], [True], [False], [True]]), resolution_m=10.0)
    t = evaluate(qm, [(0, 0), (1, 0), (2, 0), (3, 0)])
    assert t.qods == (2, 1)
    # First run: source (5 m out) + state 1 (5 + 5 m); last run: half a step.
    assert t.outage_m == 20.0
    assert t.max_qod_s == 1.5


def test_diagonal_steps_are_sqrt2_long():
    qm = QualityMap.from_outage(np.zeros((3, 3), dtype=bool), resolution_m=2.0)
    assert evaluate(qm, [(0, 0), (1, 1), (2, 2)]).length_m == pytest.approx(4 * math.sqrt(2))


@pytest.mark.parametrize(
    "cells, message",
    [
        ([(0, 0), (2, 0)], "not connected"),
        ([(0, 0), (0, 0)], "not connected"),
        ([(0, 0), (3, 0)], "outside the map"),
        ([], "(K + 1) x 2"),
        ([(0.5, 0)], "integers"),
    ],
)
def test_bad_paths_are_refused(strip, cells, message):
    with pytest.raises(InvalidInputError, match=re.escape(message)):
        evaluate(strip, cells)


def _recount(mask, cells, res, speed):
    """Direct recount from the definitions, one state at a time."""
    length = 0.0
    outage_m = 0.0
    runs, run, run_m, best_m = [], 0, 0.0, 0.0
    for k, (i, j) in enumerate(cells):
        out = mask[i, j]
        if k > 0:
            pi, pj = cells[k - 1]
            step = res * (math.sqrt(2) if (i != pi and j != pj) else 1.0)
            length += step
            outage_m += step / 2 * (int(mask[pi, pj]) + int(out))
            if mask[pi, pj]:
                run_m += step / 2
            if out:
                run_m += step / 2
        if out:
            run += 1
        else:
            if run:
                runs.append(run)
            best_m = max(best_m, run_m)
            run, run_m = 0, 0.0
    if run:
        runs.append(run)
    best_m = max(best_m, run_m)
    n_out = sum(mask[i, j] for i, j in cells)
    return length, 100 * n_out / len(cells), runs, outage_m, best_m / speed


@st.composite
def random_walk(draw):
    n = draw(st.integers(2, 8))
    m = draw(st.integers(2, 8))
    mask = np.array(draw(st.lists(st.booleans(), min_size=n * m, max_size=n * m))).reshape(n, m)
    i, j = draw(st.integers(0, n - 1)), draw(st.integers(0, m - 1))
    cells = [(i, j)]
    for _ in range(draw(st.integers(0, 25))):
        moves = [
            (di, dj) for di in (-1, 0, 1) for dj in (-1, 0, 1) if (di or dj) and 0 <= i + di < n and 0 <= j + dj < m
        ]
        di, dj = draw(st.sampled_from(moves))
        i, j = i + di, j + dj
        cells.append((i, j))
    return mask, cells


@settings(max_examples=200, deadline=None)
@given(random_walk(), st.floats(0.5, 20), st.floats(1, 30))
def test_metrics_agree_with_a_direct_recount(walk, res, speed):
    mask, cells = walk
    qm = QualityMap.from_outage(mask, resolution_m=res)
    t = evaluate(qm, cells, speed_mps=speed)
    length, qor, runs, outage_m, max_qod_s = _recount(mask, cells, res, speed)
    assert t.length_m == pytest.approx(length)
    assert t.qor_pct == pytest.approx(qor)
    assert list(t.qods) == runs
    assert t.max_qod == max(runs, default=0)
    assert t.outage_m == pytest.approx(outage_m)
    assert t.outage_s == pytest.approx(outage_m / speed)
    assert t.max_qod_s == pytest.approx(max_qod_s)
