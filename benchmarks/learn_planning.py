"""Planning on a learned map: issue 22's planning target, and why it is met or missed.

Campaigns over the paper scenario with the campaign's stated shadowing
(:mod:`skyroute.experiments.campaign`: 6 dB, 50 m across, 50 m in height),
seeds 0-4, flown at 20, 60 and 100 m; the learned map (regression kriging
on a trend scenario whose sites' powers differ by up to +-3 dB and tilts by
up to +-2 degrees, :func:`~skyroute.experiments.campaign.perturbed`) is
planned on at its 60 m layer. For each seed, 20 seeded pairs at least 300 m
apart are planned:

- ``shortest``: alpha = 1 (the length alone);
- ``learned P``: alpha = 9 on the learned outage probability (the target:
  less than half the shortest's mean true outage share);
- ``at risk 0.1``: alpha = 9 on the learned map's 0.1-quantile thresholded
  (``plan --risk 0.1``; the target: below the next one);
- ``mean thresholded``: alpha = 9 on the learned mean thresholded (binary);
- ``learned P, noise known``: as ``learned P``, learned with the campaign's
  measurement noise stated (``learn(..., noise_db=2)``): the nugget beyond
  that noise stays in the latent standard deviation;
- ``by cell P``: alpha = 9 on the SINR's outage probability from each cell's
  power learned apart on its own scenario trend (``learn(..., "rsrp_dbm",
  by="pci", trend="scenario", noise_db=2)`` and ``LearnedMap.sinr``);
- ``physics P``: alpha = 9 on the probability from the *exact* scenario's
  noiseless SINR and the true residual spread (an oracle no campaign has:
  what the physics alone gives without data);
- ``true map``: alpha = 9 on the true map itself (the best any map can do).

Each flight's outage share is evaluated on the true map. The campaigns
(:data:`CAMPAIGNS`) sample the issue's 2 % of the cells along lawnmower lines
(100 m apart, a row every 50 m), the same share on random tracks, and 20 %
(lines 50 m apart, a row every 10 m) to show how the result moves with the
data. The calibration of the learned P on the true 60 m layer is reported as
its Brier score and a reliability table (the true outage share of the cells
in each band of P).

Run: ``python benchmarks/learn_planning.py [--seeds 0,1,2,3,4] [--campaigns lawnmower-2,random-2,lawnmower-20]``
(the Markdown section goes to standard output, or to ``--out FILE``).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.special import ndtr

from skyroute import QualityMap
from skyroute.experiments.campaign import SHADOWING_SETTINGS, Shadowing, perturbed, simulate
from skyroute.learn import learn
from skyroute.metrics import evaluate
from skyroute.planning import plan
from skyroute.radio import Scenario, compute

ALTITUDES_M = (20.0, 60.0, 100.0)
PLAN_ALT_M = 60.0
ALPHA = 9.0
PAIRS = 20
MIN_PAIR_M = 300.0
RISK_Q = 0.1
#: The campaigns compared: pattern, line spacing m, distance between rows m.
CAMPAIGNS = {
    "lawnmower-2": ("lawnmower", 100.0, 50.0),
    "random-2": ("random", 100.0, 50.0),
    "lawnmower-20": ("lawnmower", 50.0, 10.0),
}
NOISE_DB = 2.0
NAMES = ("shortest", "learned P", f"at risk {RISK_Q:g}", "mean thresholded", "learned P, noise known", "by cell P",
         "physics P", "true map")  # fmt: skip
#: The bands of the reliability table.
BANDS = (0.0, 0.1, 0.3, 0.5, 0.7, 0.9, 1.0)


def pairs(shape: tuple[int, int], resolution_m: float, seed: int) -> list[tuple[tuple[int, int], tuple[int, int]]]:
    """`PAIRS` seeded pairs of cells at least `MIN_PAIR_M` apart."""
    rng = np.random.default_rng([seed, 0x9A12])
    n, m = shape
    out: list[tuple[tuple[int, int], tuple[int, int]]] = []
    while len(out) < PAIRS:
        a, b = rng.integers(0, (n, m)), rng.integers(0, (n, m))
        if np.hypot(*(a - b)) * resolution_m >= MIN_PAIR_M:
            out.append(((int(a[0]), int(a[1])), (int(b[0]), int(b[1]))))
    return out


def run(seed: int, trend: Scenario, scenario: Scenario, campaign: str, shadowing: Shadowing) -> dict:
    pattern, spacing_m, every_m = CAMPAIGNS[campaign]
    meas, truth = simulate(
        scenario, altitudes_m=ALTITUDES_M, pattern=pattern, spacing_m=spacing_m, sample_every_m=every_m, seed=seed,
        noise_db=NOISE_DB, shadowing=shadowing,
    )  # fmt: skip
    k = ALTITUDES_M.index(PLAN_ALT_M)
    (x0, y0), (n, m), r = scenario.area.origin_m, scenario.area.cells, scenario.area.resolution_m
    t = truth.threshold_db
    true_sinr = truth.sinr_db[:, :, k]
    true_qm = QualityMap.from_sinr(true_sinr, r, t, (x0, y0))
    lm = learn(meas, "sinr_db", method="kriging", trend="scenario", scenario=trend)
    learned = lm.to_map(PLAN_ALT_M, r, t, (x0, x0 + n * r, y0, y0 + m * r))
    assert learned.mean is not None and learned.outage_probability is not None
    binary = QualityMap.from_sinr(learned.mean, r, t, learned.origin_m)
    box = (x0, x0 + n * r, y0, y0 + m * r)
    known = learn(meas, "sinr_db", method="kriging", trend="scenario", scenario=trend, noise_db=NOISE_DB)
    known_map = known.to_map(PLAN_ALT_M, r, t, box)
    by_cell = learn(meas, "rsrp_dbm", by="pci", trend="scenario", scenario=trend, noise_db=NOISE_DB)
    cell_map = by_cell.to_map(PLAN_ALT_M, r, t, box)
    physics = compute(scenario, altitude_m=PLAN_ALT_M).sinr_db
    spread = float(np.sqrt(np.mean((true_sinr - physics) ** 2)))
    physics_p = ndtr((t - physics) / spread)
    maps = {
        "shortest": (learned, 1.0),
        "learned P": (learned, ALPHA),
        f"at risk {RISK_Q:g}": (learned.at_risk(RISK_Q), ALPHA),
        "mean thresholded": (binary, ALPHA),
        "learned P, noise known": (known_map, ALPHA),
        "by cell P": (cell_map, ALPHA),
        "physics P": (QualityMap.from_probability(physics_p, r, (x0, y0)), ALPHA),
        "true map": (true_qm, ALPHA),
    }
    share: dict[str, list[float]] = {name: [] for name in maps}
    for src, dst in pairs((n, m), r, seed):
        for name, (qm, alpha) in maps.items():
            share[name].append(evaluate(true_qm, plan(qm, src, dst, alpha=alpha).cells).qor_pct)
    out = true_sinr < t
    p = learned.outage_probability
    extra = {}
    for name, qm in (("noise known", known_map), ("by cell", cell_map)):
        assert qm.outage_probability is not None
        extra[f"{name} brier"] = float(np.mean((qm.outage_probability - out) ** 2))
    bands = np.digitize(p.ravel(), BANDS[1:-1])
    reliability = [
        (int((bands == b).sum()), float(p.ravel()[bands == b].mean()) if (bands == b).any() else np.nan,
         float(out.ravel()[bands == b].mean()) if (bands == b).any() else np.nan)
        for b in range(len(BANDS) - 1)
    ]  # fmt: skip
    per_layer = int(np.isclose(meas.values("alt_m"), PLAN_ALT_M).sum())
    return {
        "share": per_layer / (n * m),
        "brier": float(np.mean((p - out) ** 2)),
        "physics brier": float(np.mean((physics_p - out) ** 2)),
        **extra,
        "outage": float(out.mean()),
        "mean p": float(p.mean()),
        "reliability": reliability,
        **{name: float(np.mean(v)) for name, v in share.items()},
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="0,1,2,3,4")
    parser.add_argument("--shadowing", default="issue", choices=list(SHADOWING_SETTINGS))
    parser.add_argument("--campaigns", default=",".join(CAMPAIGNS))
    parser.add_argument("--out", type=Path)
    args = parser.parse_args(argv)
    seeds = [int(s) for s in args.seeds.split(",")]
    campaigns = [c for c in args.campaigns.split(",") if c]
    unknown = [c for c in campaigns if c not in CAMPAIGNS]
    if unknown:
        parser.error(f"unknown campaign {unknown[0]!r}; choose from {', '.join(CAMPAIGNS)}")
    scenario = Scenario.paper()
    shadowing = SHADOWING_SETTINGS[args.shadowing]
    started = time.perf_counter()
    results: dict[str, list[dict]] = {c: [] for c in campaigns}
    with tempfile.TemporaryDirectory() as tmp:
        for seed in seeds:
            trend = perturbed(scenario, Path(tmp) / f"sites{seed}.csv", seed=seed)
            for c in campaigns:
                results[c].append(run(seed, trend, scenario, c, shadowing))
            print(f"seed {seed} done, {time.perf_counter() - started:.0f} s", file=sys.stderr)
    text = report(seeds, results)
    if args.out is not None:
        args.out.write_text(text, encoding="utf-8")
    else:
        print(text)
    return 0


def report(seeds, results: dict[str, list[dict]]) -> str:
    lines = [
        f"Planning at alpha = {ALPHA:g} on the {PLAN_ALT_M:g} m layer, seeds {', '.join(map(str, seeds))}, "
        f"{PAIRS} pairs a seed at least {MIN_PAIR_M:g} m apart: mean outage share of the flights on the true map, %.",
        "",
        "| campaign | cells sampled at 60 m | " + " | ".join(NAMES) + " | learned P / shortest |",
        "|---|---:|" + "---:|" * (len(NAMES) + 1),
    ]
    for c, rows in results.items():
        mean = {n: np.mean([r[n] for r in rows]) for n in NAMES}
        lines.append(
            f"| {c} | {100 * np.mean([r['share'] for r in rows]):.1f} % | "
            + " | ".join(f"{mean[n]:.1f}" for n in NAMES)
            + f" | {mean['learned P'] / mean['shortest']:.2f} |"
        )
    lines += ["", "Per seed (" + ", ".join(NAMES) + "):", ""]
    for c, rows in results.items():
        for seed, r in zip(seeds, rows, strict=True):
            lines.append(f"- {c}, seed {seed}: " + ", ".join(f"{r[n]:.1f}" for n in NAMES))
    lines += [
        "",
        "Calibration of the learned outage probability on the true 60 m layer (all its cells):",
        "",
        "| campaign | true outage share | mean P | Brier, learned P | Brier, noise known | Brier, by cell | "
        "Brier, physics P | "
        + " | ".join(f"P in [{a:g}, {b:g}{']' if b == 1 else ')'}" for a, b in zip(BANDS[:-1], BANDS[1:], strict=True))
        + " |",
        "|---|---:|---:|---:|---:|---:|---:|" + "---:|" * (len(BANDS) - 1),
    ]
    for c, rows in results.items():
        cells = []
        for b in range(len(BANDS) - 1):
            count = sum(r["reliability"][b][0] for r in rows)
            if count == 0:
                cells.append("-")
                continue
            p = sum(r["reliability"][b][0] * r["reliability"][b][1] for r in rows if r["reliability"][b][0]) / count
            o = sum(r["reliability"][b][0] * r["reliability"][b][2] for r in rows if r["reliability"][b][0]) / count
            cells.append(f"{o:.2f} (P {p:.2f}, {count})")
        lines.append(
            f"| {c} | {np.mean([r['outage'] for r in rows]):.3f} | {np.mean([r['mean p'] for r in rows]):.3f} | "
            f"{np.mean([r['brier'] for r in rows]):.3f} | {np.mean([r['noise known brier'] for r in rows]):.3f} | "
            f"{np.mean([r['by cell brier'] for r in rows]):.3f} | {np.mean([r['physics brier'] for r in rows]):.3f} | "
            + " | ".join(cells)
            + " |"
        )
    lines.append("")
    lines.append("Each band's cell: the true outage share of its cells (their mean P, their count over the seeds).")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.exit(main())
