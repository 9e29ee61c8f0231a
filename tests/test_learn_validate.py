"""Validation of learned maps: the splits, the scores against hand-worked values, and the ratios on a campaign."""

import math

import numpy as np
import pytest
from conftest import run_cli as run
from figure_checks import layout_problems
from scipy.stats import norm

from skyroute.errors import InvalidInputError
from skyroute.experiments.campaign import Shadowing, perturbed, simulate, write_logs
from skyroute.learn.validate import Forecast, altitude_folds, block_folds, figures, score, validate
from skyroute.radio import Scenario

pytest.importorskip("gstools")
pytest.importorskip("scoringrules")

SMALL = Scenario.paper().replace(area={"origin_m": (900.0, -1000.0), "cells": (30, 30)})


def test_block_folds_keep_each_block_whole_and_use_every_fold():
    rng = np.random.default_rng(0)
    x, y = rng.uniform(0, 1000, 500), rng.uniform(0, 1000, 500)
    fold = block_folds(x, y, block_m=200.0, folds=5, seed=1)
    block = (x // 200).astype(int) * 100 + (y // 200).astype(int)
    for b in np.unique(block):
        assert np.unique(fold[block == b]).size == 1
    assert sorted(np.unique(fold)) == [0, 1, 2, 3, 4]
    assert np.bincount([fold[block == b][0] for b in np.unique(block)]).tolist() == [5, 5, 5, 5, 5]  # 25 blocks
    np.testing.assert_array_equal(fold, block_folds(x, y, block_m=200.0, folds=5, seed=1))
    with pytest.raises(InvalidInputError, match="fewer than the 5 folds"):
        block_folds(x, y, block_m=600.0, folds=5)
    assert altitude_folds([60.0, 20.0, 60.0, 100.0]).tolist() == [1, 0, 1, 2]


def test_scores_against_hand_worked_values():
    values = np.array([0.0, 1.0, -4.0, 2.0])
    mean = np.array([1.0, 1.0, -2.0, 2.0])
    std = np.array([1.0, 2.0, 1.0, 0.5])
    p = np.array([0.2, 0.0, 0.9, 0.1])
    s = score(values, Forecast(mean, std, std, p, p), threshold_db=-3.0)
    assert s.n == 4
    assert s.rmse_db == pytest.approx(math.sqrt((1 + 0 + 4 + 0) / 4))
    assert s.mae_db == pytest.approx(3 / 4) and s.bias_db == pytest.approx(3 / 4)
    assert s.brier == pytest.approx((0.2**2 + 0 + 0.1**2 + 0.1**2) / 4)
    # |error| / std = 1, 0, 2, 0: inside the 50 % interval (z 0.674) twice, the 90 % one (z 1.645) three times.
    assert s.coverage_50 == 0.5 and s.coverage_90 == 0.75
    # The CRPS of a Gaussian, closed form (Gneiting & Raftery 2007, eq. 21).
    w = (values - mean) / std
    crps = std * (w * (2 * norm.cdf(w) - 1) + 2 * norm.pdf(w) - 1 / math.sqrt(math.pi))
    assert s.crps_db == pytest.approx(crps.mean())


@pytest.fixture(scope="module")
def validation(tmp_path_factory):
    # TR 36.777's shadowing (3-3.7 dB here), one 2-D field at every height: a map the rows can teach
    # (the campaign's stated 6 dB, decorrelating with height too, leaves less to learn: docs/measurements.md).
    meas, truth = simulate(SMALL, altitudes_m=(30.0, 60.0, 90.0), spacing_m=30.0, noise_db=2.0, seed=0,
                           shadowing=Shadowing(None, vertical_decorrelation_m=None))  # fmt: skip
    trend = perturbed(SMALL, tmp_path_factory.mktemp("sites") / "sites.csv", seed=0)
    return validate(meas, threshold_db=-3.0, scenario=trend, truth=truth, block_m=60.0, folds=4, seed=0), meas


def test_learned_map_beats_the_baselines_on_a_small_campaign(validation):
    v, _ = validation
    for split in ("block CV", "held-out altitude"):
        learned = v.get(split, "learned", "truth").rmse_db
        assert learned < 0.8 * v.get(split, "altitude mean", "truth").rmse_db
        assert learned < 0.9 * v.get(split, "scenario", "truth").rmse_db  # the data correct the wrong trend
        m = v.get(split, "learned")
        assert 0.8 <= m.coverage_90 <= 0.97 and 0.35 <= m.coverage_50 <= 0.65
        assert m.brier < v.get(split, "altitude mean").brier
    # Across blocks it also beats kNN; on a held-out layer 30 m from the flown ones, not here (docs/measurements.md).
    assert v.get("block CV", "learned", "truth").rmse_db < v.get("block CV", "kNN", "truth").rmse_db
    assert v.get("block CV", "learned").n == len(validation[1])


def test_report_table_and_figures_are_readable(validation, tmp_path):
    from skyroute.learn import learn
    from skyroute.learn.validate import slice_of, write_report

    v, meas = validation
    table = v.table()
    assert table.count("\n") == 2 + 2 * 2 * 4 - 1 and "| block CV | truth | learned |" in table
    lm = learn(meas, method="knn")
    sliced = slice_of(lm, meas, 10.0)
    assert sliced[3] == pytest.approx(60.0)
    figs = figures(v, sliced)
    assert set(figs) == {"predicted_vs_measured.png", "residuals_by_altitude.png", "learned_slice.png",
                         "error_by_distance.png"}  # fmt: skip
    for name, fig in figs.items():
        fig.canvas.draw()
        assert layout_problems(fig) == [], name
    written = write_report(v, tmp_path / "report", sliced)
    assert (tmp_path / "report" / "report.md").read_text().count("| held-out altitude |") == 8
    assert len(written) == 5


def test_learn_command_validates_and_plans(capsys, tmp_path):
    meas, _ = simulate(SMALL, altitudes_m=(30.0, 60.0), spacing_m=30.0, seed=1)
    write_logs(meas, tmp_path / "logs")
    code, out, err = run(capsys, "learn", tmp_path / "logs", "--out", tmp_path / "learned.npz", "--validate",
                         "--block-m", "60", "--folds", "3")  # fmt: skip
    assert code == 0, err
    assert "| block CV | measured | learned |" in out and "trend altitude" in out
    from skyroute import QualityVolume

    qv = QualityVolume.load(tmp_path / "learned.npz")
    assert qv.outage_probability is not None and qv.altitudes_m.tolist() == [30.0, 60.0]
    ends = ("--from", 910, -980, 60, "--to", 1180, -720, 60)
    code, out, err = run(capsys, "plan", tmp_path / "learned.npz", *ends, "--alpha", 9)
    assert code == 0, err
    # --risk q plans on the q-quantile of the learned SINR, binary: as the library's at_risk volume does.
    import json

    import skyroute

    code, _, err = run(capsys, "plan", tmp_path / "learned.npz", *ends, "--alpha", 9, "--risk", 0.1, "--json",
                       tmp_path / "risk.json")  # fmt: skip
    assert code == 0, err
    doc = json.loads((tmp_path / "risk.json").read_text())
    cautious = qv.at_risk(0.1)
    src, dst = (qv.cell_of(910, -980, 60), qv.cell_of(1180, -720, 60))
    direct = skyroute.plan(cautious, src, dst, alpha=9)
    assert doc["cells"] == direct.cells.tolist() and doc["metrics"]["cost"] == pytest.approx(direct.cost)
    assert cautious.outage.sum() != (qv.outage_probability > 0.5).sum()


def test_learn_command_keeps_a_known_noise_in_the_map(capsys, tmp_path):
    meas, _ = simulate(SMALL, altitudes_m=(30.0, 60.0), spacing_m=30.0, seed=1)
    write_logs(meas, tmp_path / "logs")
    code, out, err = run(capsys, "learn", tmp_path / "logs", "--out", tmp_path / "learned.npz", "--noise-db", "2")
    assert code == 0, err
    assert "noise sd 2.00" in out
    from skyroute import QualityVolume

    assert QualityVolume.load(tmp_path / "learned.npz").metadata["noise_db"] == 2.0


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--method", "svm"), "--method is one of kriging, knn"),
        (("--trend", "scenario"), "--trend scenario needs --scenario"),
        (("--method", "knn", "--trend", "altitude"), "--trend applies to kriging"),
        (("--altitudes", "a"), "--altitudes takes metres"),
        (("--method", "knn", "--noise-db", "1"), "--noise-db applies to kriging"),
    ],
)
def test_learn_command_refuses_bad_input_in_one_sentence(capsys, tmp_path, args, message):
    code, _, err = run(capsys, "learn", tmp_path, "--out", tmp_path / "learned.npz", *args)
    assert code == 1 and message in err and "Traceback" not in err
    assert not (tmp_path / "learned.npz").exists()


def test_readme_from_your_own_measurements_runs(capsys, tmp_path, monkeypatch):
    """The three commands of the README's "From your own measurements", as written, in an empty folder."""
    import re
    import shlex

    from conftest import ROOT

    section = re.search(r"## From your own measurements\n(.*?)\n## ", (ROOT / "README.md").read_text(), re.S).group(1)
    commands = re.search(r"```bash\n(.*?)```", section, re.S).group(1).strip().splitlines()
    assert [c.split()[1] for c in commands] == ["campaign", "learn", "plan"]
    monkeypatch.chdir(tmp_path)
    for command in commands:
        code, out, err = run(capsys, *shlex.split(command)[1:])
        assert code == 0, f"{command}: {err}"
    assert "QOR" in out and "expected outage" in out
