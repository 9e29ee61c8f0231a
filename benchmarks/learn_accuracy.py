"""Accuracy of learned maps on simulated campaigns, and planning on them: the table of docs/measurements.md.

Campaigns over the paper scenario (shadow fading on, TR 36.777's standard
deviation, 50 m decorrelation), seeds 0-4, at 20, 60 and 100 m. The
learned map (regression kriging) takes as its trend a scenario that differs
from the truth: each site's power moved by up to +-3 dB, each cell's tilt
by up to +-2 degrees (:func:`skyroute.experiments.campaign.perturbed`).

1. Accuracy: a lawnmower of lines 50 m apart, a row every 10 m (about 20 %
   of the cells), 2 dB noise. Spatial block cross-validation (100 m blocks,
   5 folds) and leave-one-altitude-out: RMSE of each method's mean against
   the true map in the held-out blocks or layer, the 90 % interval coverage
   of held-out measured values, and the Brier score of outage at -3 dB.
2. Planning: a sparse campaign (lines 100 m apart, a row every 50 m: about
   2 % of the cells), the 60 m layer learned; 20 seeded pairs per seed,
   planned at alpha = 9 on the learned outage probability, on the learned
   map at risk q = 0.1, and on the learned mean thresholded, against the
   shortest path and the flight planned on the true map itself (the best
   any map can do at this alpha): each flight's outage share on the true map.

Run: ``python benchmarks/learn_accuracy.py [--seeds 0,1,2,3,4] [--out FILE]``
(the Markdown section goes to standard output, or to FILE).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from skyroute import QualityMap
from skyroute.experiments.campaign import perturbed, simulate
from skyroute.learn import learn
from skyroute.learn.validate import validate
from skyroute.metrics import evaluate
from skyroute.planning import plan
from skyroute.radio import Scenario

ALTITUDES_M = (20.0, 60.0, 100.0)
PLAN_ALT_M = 60.0
ALPHA = 9.0
PAIRS = 20
MIN_PAIR_M = 300.0
RISK_Q = 0.1


def accuracy(seed: int, trend: Scenario, scenario: Scenario) -> dict:
    meas, truth = simulate(scenario, altitudes_m=ALTITUDES_M, spacing_m=50.0, noise_db=2.0, seed=seed)
    v = validate(meas, threshold_db=truth.threshold_db, scenario=trend, truth=truth, block_m=100.0, folds=5, seed=seed)
    out = {"rows": len(meas), "share": len(meas) / truth.sinr_db.size}
    for split in ("block CV", "held-out altitude"):
        for method in v.methods:
            t, m = v.get(split, method, "truth"), v.get(split, method, "measured")
            out[(split, method)] = (t.rmse_db, m.coverage_90, m.brier, m.coverage_50)
    return out


def pairs(truth_qm: QualityMap, seed: int) -> list[tuple[tuple[int, int], tuple[int, int]]]:
    rng = np.random.default_rng([seed, 0x9A12])
    n, m = truth_qm.shape
    r = truth_qm.resolution_m
    out: list[tuple[tuple[int, int], tuple[int, int]]] = []
    while len(out) < PAIRS:
        a, b = rng.integers(0, (n, m)), rng.integers(0, (n, m))
        if np.hypot(*(a - b)) * r >= MIN_PAIR_M:
            out.append(((int(a[0]), int(a[1])), (int(b[0]), int(b[1]))))
    return out


def planning(seed: int, trend: Scenario, scenario: Scenario) -> dict:
    meas, truth = simulate(scenario, altitudes_m=ALTITUDES_M, spacing_m=100.0, sample_every_m=50.0, seed=seed)
    k = ALTITUDES_M.index(PLAN_ALT_M)
    true_qm = QualityMap.from_sinr(truth.sinr_db[:, :, k], truth.resolution_m, truth.threshold_db,
                                   truth.scenario.area.origin_m)  # fmt: skip
    lm = learn(meas, "sinr_db", method="kriging", trend="scenario", scenario=trend)
    (x0, y0), (n, m), r = scenario.area.origin_m, scenario.area.cells, scenario.area.resolution_m
    learned = lm.to_map(PLAN_ALT_M, r, truth.threshold_db, (x0, x0 + n * r, y0, y0 + m * r))
    assert learned.mean is not None
    binary = QualityMap.from_sinr(learned.mean, r, truth.threshold_db, learned.origin_m)
    maps = {"shortest": (learned, 1.0), "learned P": (learned, ALPHA), f"at risk {RISK_Q:g}": (
        learned.at_risk(RISK_Q), ALPHA), "mean thresholded": (binary, ALPHA), "true map": (true_qm, ALPHA)}  # fmt: skip
    share: dict[str, list[float]] = {name: [] for name in maps}
    for src, dst in pairs(true_qm, seed):
        for name, (qm, alpha) in maps.items():
            t = plan(qm, src, dst, alpha=alpha)
            share[name].append(evaluate(true_qm, t.cells).qor_pct)
    per_layer = sum(np.isclose(meas.values("alt_m"), PLAN_ALT_M))
    return {"share": per_layer / (n * m), **{name: float(np.mean(v)) for name, v in share.items()}}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="0,1,2,3,4")
    parser.add_argument("--out", type=Path)
    args = parser.parse_args(argv)
    seeds = [int(s) for s in args.seeds.split(",")]
    scenario = Scenario.paper()
    started = time.perf_counter()
    acc, plans = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for seed in seeds:
            trend = perturbed(scenario, Path(tmp) / f"sites{seed}.csv", seed=seed)
            acc.append(accuracy(seed, trend, scenario))
            plans.append(planning(seed, trend, scenario))
            print(f"seed {seed} done, {time.perf_counter() - started:.0f} s", file=sys.stderr)
    text = report(seeds, acc, plans)
    if args.out is not None:
        args.out.write_text(text, encoding="utf-8")
    else:
        print(text)
    return 0


def report(seeds, acc, plans) -> str:
    methods = ("altitude mean", "kNN", "scenario", "learned")
    lines = [
        f"Seeds {', '.join(map(str, seeds))}; campaigns of {np.mean([a['rows'] for a in acc]):.0f} rows "
        f"({100 * np.mean([a['share'] for a in acc]):.0f} % of the cells) at 20, 60 and 100 m.",
        "",
        "| split | method | RMSE vs truth dB | 90 % coverage | 50 % coverage | Brier |",
        "|---|---|---:|---:|---:|---:|",
    ]
    for split in ("block CV", "held-out altitude"):
        for method in methods:
            vals = np.array([a[(split, method)] for a in acc])
            mean = vals.mean(axis=0)
            lo, hi = vals[:, 0].min(), vals[:, 0].max()
            lines.append(
                f"| {split} | {method} | {mean[0]:.2f} ({lo:.2f}-{hi:.2f}) | {mean[1]:.3f} | {mean[3]:.3f} | "
                f"{mean[2]:.3f} |"
            )
    lines.append("")
    for split in ("block CV", "held-out altitude"):
        r = {m: np.mean([a[(split, m)][0] for a in acc]) for m in methods}
        lines.append(
            f"- {split}: the learned mean's RMSE is {100 * (1 - r['learned'] / r['kNN']):.0f} % below kNN's and "
            f"{100 * (1 - r['learned'] / r['altitude mean']):.0f} % below the altitude mean's."
        )
    lines += [
        "",
        f"Planning at alpha = {ALPHA:g} on the {PLAN_ALT_M:g} m layer learned from "
        f"{100 * np.mean([p['share'] for p in plans]):.1f} % of its cells, {PAIRS} pairs a seed (at least "
        f"{MIN_PAIR_M:g} m apart): mean outage share on the true map, %.",
        "",
        "| seed | shortest | learned P | at risk 0.1 | mean thresholded | true map (the best) |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    names = ("shortest", "learned P", f"at risk {RISK_Q:g}", "mean thresholded", "true map")
    for seed, p in zip(seeds, plans, strict=True):
        lines.append(f"| {seed} | " + " | ".join(f"{p[n]:.1f}" for n in names) + " |")
    lines.append("| mean | " + " | ".join(f"{np.mean([p[n] for p in plans]):.1f}" for n in names) + " |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.exit(main())
