"""Accuracy of learned maps on simulated campaigns: the accuracy table of docs/measurements.md.

Campaigns over the paper scenario with the campaign's stated shadow fading
(6 dB, 50 m across, 50 m in height: :mod:`skyroute.experiments.campaign`),
seeds 0-4, at 20, 60 and 100 m. The learned map (regression kriging) takes
as its trend a scenario that differs from the truth: each site's power
moved by up to +-3 dB, each cell's tilt by up to +-2 degrees
(:func:`skyroute.experiments.campaign.perturbed`).

A lawnmower of lines 50 m apart, a row every 10 m (about 20 % of the
cells), 2 dB noise. Spatial block cross-validation (100 m blocks, 5 folds)
and leave-one-altitude-out: RMSE of each method's mean against the true map
in the held-out blocks or layer; against the held-out measured values, the
50 % and 90 % interval coverage, the Brier score of outage at the
threshold and the CRPS. Planning on learned maps is measured by
``benchmarks/learn_planning.py``.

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

from skyroute.experiments.campaign import SHADOWING_SETTINGS, Shadowing, perturbed, simulate
from skyroute.learn.validate import validate
from skyroute.radio import Scenario

ALTITUDES_M = (20.0, 60.0, 100.0)
SPLITS = ("block CV", "held-out altitude")


def accuracy(seed: int, trend: Scenario, scenario: Scenario, shadowing: Shadowing) -> dict:
    meas, truth = simulate(
        scenario, altitudes_m=ALTITUDES_M, spacing_m=50.0, noise_db=2.0, seed=seed, shadowing=shadowing
    )
    v = validate(meas, threshold_db=truth.threshold_db, scenario=trend, truth=truth, block_m=100.0, folds=5, seed=seed)
    out = {"rows": len(meas), "share": len(meas) / truth.sinr_db.size}
    for split in SPLITS:
        for method in v.methods:
            t, m = v.get(split, method, "truth"), v.get(split, method, "measured")
            out[(split, method)] = (t.rmse_db, m.coverage_90, m.brier, m.coverage_50, m.crps_db)
    return out


def ceiling(seed: int, scenario: Scenario, shadowing: Shadowing) -> dict:
    """What the shadowing leaves to any learner: the rows without noise and the exact physics as the trend."""
    meas, truth = simulate(
        scenario, altitudes_m=ALTITUDES_M, spacing_m=50.0, noise_db=0.0, seed=seed, neighbours=0, shadowing=shadowing
    )
    v = validate(meas, threshold_db=truth.threshold_db, scenario=scenario, truth=truth, block_m=100.0, folds=5,
                 seed=seed, methods=["altitude mean", "kNN", "learned"])  # fmt: skip
    return {split: {m: v.get(split, m, "truth").rmse_db for m in v.methods} for split in SPLITS}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="0,1,2,3,4")
    parser.add_argument("--shadowing", default="issue", choices=list(SHADOWING_SETTINGS))
    parser.add_argument("--out", type=Path)
    args = parser.parse_args(argv)
    seeds = [int(s) for s in args.seeds.split(",")]
    scenario = Scenario.paper()
    shadowing = SHADOWING_SETTINGS[args.shadowing]
    started = time.perf_counter()
    acc, top = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for seed in seeds:
            trend = perturbed(scenario, Path(tmp) / f"sites{seed}.csv", seed=seed)
            acc.append(accuracy(seed, trend, scenario, shadowing))
            top.append(ceiling(seed, scenario, shadowing))
            print(f"seed {seed} done, {time.perf_counter() - started:.0f} s", file=sys.stderr)
    text = report(seeds, acc, top)
    if args.out is not None:
        args.out.write_text(text, encoding="utf-8")
    else:
        print(text)
    return 0


def report(seeds, acc, top) -> str:
    methods = ("altitude mean", "kNN", "scenario", "learned")
    lines = [
        f"Seeds {', '.join(map(str, seeds))}; campaigns of {np.mean([a['rows'] for a in acc]):.0f} rows "
        f"({100 * np.mean([a['share'] for a in acc]):.0f} % of the cells) at 20, 60 and 100 m.",
        "",
        "| split | method | RMSE vs truth dB | 90 % coverage | 50 % coverage | Brier | CRPS dB |",
        "|---|---|---:|---:|---:|---:|---:|",
    ]
    for split in SPLITS:
        for method in methods:
            vals = np.array([a[(split, method)] for a in acc])
            mean = vals.mean(axis=0)
            lo, hi = vals[:, 0].min(), vals[:, 0].max()
            lines.append(
                f"| {split} | {method} | {mean[0]:.2f} ({lo:.2f}-{hi:.2f}) | {mean[1]:.3f} | {mean[3]:.3f} | "
                f"{mean[2]:.3f} | {mean[4]:.2f} |"
            )
    lines.append("")
    for split in SPLITS:
        r = {m: np.mean([a[(split, m)][0] for a in acc]) for m in methods}
        lines.append(
            f"- {split}: the learned mean's RMSE is {100 * (1 - r['learned'] / r['kNN']):.0f} % below kNN's and "
            f"{100 * (1 - r['learned'] / r['altitude mean']):.0f} % below the altitude mean's."
        )
    lines += [
        "",
        "The ceiling: the same campaigns without measurement noise, the exact (unperturbed) physics as the trend "
        "(mean RMSE vs truth, dB):",
        "",
    ]
    for split in SPLITS:
        r = {m: np.mean([t[split][m] for t in top]) for m in top[0][split]}
        lines.append(
            f"- {split}: learned {r['learned']:.2f}, kNN {r['kNN']:.2f}, altitude mean {r['altitude mean']:.2f}: "
            f"{100 * (1 - r['learned'] / r['kNN']):.0f} % below kNN, "
            f"{100 * (1 - r['learned'] / r['altitude mean']):.0f} % below the altitude mean."
        )
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.exit(main())
