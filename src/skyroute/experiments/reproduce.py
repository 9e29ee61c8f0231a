"""The paper's study, end to end: map, pairs, alpha sweeps, figures and a side-by-side report.

Every choice the paper leaves open is made here in code, stated in the
report, and every number in the report is computed from this run.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.ndimage import label

from .._atomic import write_text
from ..config import SAME_METRIC_ATOL, SAME_METRIC_RTOL
from ..errors import NoPathError
from ..metrics import evaluate
from ..planning import plan
from ..qmap import QualityMap
from ..radio import RadioMap, Scenario, compute
from . import paper_values as paper
from .sweep import Pair, Run, parse_alphas, sweep, write_metrics

__all__ = ["DENSE_ALPHAS", "Calibration", "Checks", "DetourLoad", "PairNote", "Study", "run_study", "study"]

#: The alpha grid of the metric curves (Figs. 4-6).
DENSE_ALPHAS = "1:3:0.05,3.5,4,5,6,8,10,15,20,50,100,inf"

#: Middle of the paper's outage share, the calibration target.
TARGET_OUTAGE = sum(paper.OUTAGE_SHARE) / 2

#: Tolerance of a reproduced number, relative to the paper's.
REPRODUCED_WITHIN = 0.25

#: Pairs' alpha = 1 length must match the paper's within this fraction (2 %: near enough to call a pair the paper's).
LENGTH_TOLERANCE = 0.02

_CANDIDATES = 400
# Focus-area windows tried, best outage share first, and the search region's half-width (m).
_WINDOWS = 10
_REGION_HALF_M = 650.0


@dataclass(frozen=True)
class Calibration:
    """The single parameters that bring the network to the paper's outage share.

    Shares are fractions (0 to 1) of the region around the central site
    (`region_cells` cells a side), or of the focus area centred on the central
    site where the name says so.
    """

    full_load_share: float
    full_load_share_focus_centred: float
    load: float
    load_share: float
    threshold_db: float
    threshold_share: float
    centred_load: float
    centred_threshold_db: float
    region_cells: int


@dataclass(frozen=True)
class DetourLoad:
    """The highest interference load at which outage-free paths as long as the paper's exist.

    `extent_at_target_m` is the octile extent of the largest served region at
    the calibrated load, and the shares are those at `load` and at the
    calibrated load.
    """

    load: float
    extent_at_target_m: float
    share: float
    share_at_target: float


@dataclass(frozen=True)
class PairNote:
    """How a pair was chosen: candidates checked, the score, and the chosen numbers."""

    candidates: int
    score: float
    shortest_m: float
    qor_pct: float
    detour_pct: float


@dataclass(frozen=True)
class Checks:
    """The re-evaluation of every trajectory: how many, and what failed."""

    trajectories: int
    problems: list[str]


@dataclass
class Study:
    """Everything the reproduction computed; the report is written from it.

    `study_load` is the interference load of the study's map and
    `focus_share` the outage share of its focus area (0 to 1).
    """

    scenario: Scenario
    calibration: Calibration
    detour: DetourLoad
    study_load: float
    focus_share: float
    radio_map: RadioMap
    qm: QualityMap
    pairs: list[Pair]
    pair_notes: dict[str, PairNote]
    runs: list[Run]
    checks: Checks
    files: list[str] = field(default_factory=list)
    seconds: float = 0.0


def _bisect(
    share_of: Callable[[float], float], lo: float, hi: float, target: float, increasing: bool, digits: int
) -> float:
    """The parameter value, rounded to `digits`, whose outage share is nearest `target`."""
    for _ in range(40):
        mid = (lo + hi) / 2
        if (share_of(mid) < target) == increasing:
            lo = mid
        else:
            hi = mid
    candidates = {
        round(lo, digits),
        round(hi, digits),
        round(lo, digits) + 10**-digits,
        round(lo, digits) - 10**-digits,
    }
    return min(candidates, key=lambda v: (abs(share_of(v) - target), v))


def _region(scenario: Scenario) -> Scenario:
    """A square around the central site, several site cells wide, at the scenario's resolution."""
    res = scenario.area.resolution_m
    n = int(round(2 * _REGION_HALF_M / res))
    return scenario.replace(area={"origin_m": (-n * res / 2, -n * res / 2), "cells": (n, n)})


def calibrate(scenario: Scenario) -> Calibration:
    """The single parameters that bring the network to the paper's outage share.

    The share is taken over a region several site cells wide around the
    central site (with wrap-around, every site's surroundings are the same).
    Returns the full-load share, and the interference load and, as the
    alternative, the SINR threshold that give `TARGET_OUTAGE`.
    """
    region = _region(scenario)

    def load_share(load):
        return compute(region.replace(propagation={"interference_load": min(1.0, max(0.0, load))})).outage_share()

    def centred_load_share(load):
        return compute(scenario.replace(propagation={"interference_load": min(1.0, max(0.0, load))})).outage_share()

    full = compute(region)
    centred = compute(scenario)
    load = _bisect(load_share, 0.0, 1.0, TARGET_OUTAGE, increasing=True, digits=3)
    threshold = _bisect(full.outage_share, -20.0, 0.0, TARGET_OUTAGE, increasing=True, digits=2)
    return Calibration(
        full_load_share=full.outage_share(),
        full_load_share_focus_centred=centred.outage_share(),
        centred_load=_bisect(centred_load_share, 0.0, 1.0, TARGET_OUTAGE, increasing=True, digits=3),
        centred_threshold_db=_bisect(centred.outage_share, -20.0, 0.0, TARGET_OUTAGE, increasing=True, digits=2),
        load=load,
        load_share=load_share(load),
        threshold_db=threshold,
        threshold_share=full.outage_share(threshold),
        region_cells=region.area.cells[0],
    )


def _largest_served_extent_m(qm: QualityMap) -> float:
    """Octile extent of the bounding box of the largest 8-connected served region, metres."""
    labels, n = label(~qm.outage, structure=np.ones((3, 3)))
    if n == 0:
        return 0.0
    best = 0.0
    for region in range(1, n + 1):
        ij = np.argwhere(labels == region)
        di, dj = np.ptp(ij[:, 0]), np.ptp(ij[:, 1])
        best = max(best, qm.resolution_m * (max(di, dj) + (math.sqrt(2) - 1) * min(di, dj)))
    return best


def detour_load(scenario: Scenario, upper: float) -> DetourLoad:
    """The highest interference load at which outage-free paths as long as the paper's exist.

    Below some load the served cells join into one region across the network
    (they percolate); above it every served region is enclosed by outage.
    Found by bisection on the extent of the largest served region against the
    paper's longer pair (815 m less the 2 % tolerance).
    """
    region = _region(scenario)
    need = paper.PAIRS["pair1"].shortest_m * (1 - LENGTH_TOLERANCE)

    def extent(load):
        return _largest_served_extent_m(compute(region.replace(propagation={"interference_load": load})).quality_map())

    lo, hi = 0.0, upper
    for _ in range(16):
        mid = (lo + hi) / 2
        if extent(mid) >= need:
            lo = mid
        else:
            hi = mid
    load = math.floor(lo * 1000) / 1000
    at_target = region.replace(propagation={"interference_load": upper})
    return DetourLoad(
        load=load,
        extent_at_target_m=extent(upper),
        share=compute(region.replace(propagation={"interference_load": load})).outage_share(),
        share_at_target=compute(at_target).outage_share(),
    )


def choose_focus_area(scenario: Scenario, rng: np.random.Generator):
    """The focus-area position and the two pairs, from a map of the region around the central site.

    Windows of the paper's size are ranked by how near their outage share is
    to `TARGET_OUTAGE`; the first `_WINDOWS` are searched for pairs, and the
    window whose pairs come nearest the paper's (see `choose_pair`) is taken.
    """
    region = _region(scenario)
    big = compute(region).quality_map()
    n, m = scenario.area.cells
    csum = np.pad(big.outage.astype(np.int64).cumsum(0).cumsum(1), ((1, 0), (1, 0)))
    shares = (csum[n:, m:] - csum[:-n, m:] - csum[n:, :-m] + csum[:-n, :-m]) / (n * m)
    order = [tuple(int(v) for v in ij) for ij in np.argwhere(np.ones_like(shares, dtype=bool))]
    order.sort(key=lambda ij: (abs(shares[ij] - TARGET_OUTAGE), ij))
    best = None
    for i, j in order[:_WINDOWS]:
        origin = (big.origin_m[0] + i * big.resolution_m, big.origin_m[1] + j * big.resolution_m)
        qm = QualityMap.from_outage(big.outage[i : i + n, j : j + m], resolution_m=big.resolution_m, origin_m=origin)
        try:
            found: list[tuple[Pair, PairNote]] = []
            used: set[tuple[int, int]] = set()
            total = 0.0
            for name in paper.PAIRS:
                pair, note = choose_pair(qm, name, rng, used)
                found.append((pair, note))
                used |= {pair.source, pair.destination}
                total += note.score
        except NoPathError:
            continue
        if best is None or total < best[0]:
            best = (total, origin, float(shares[i, j]), found)
    if best is None:
        raise NoPathError("no focus area of the paper's size holds pairs like the paper's on this map.")
    return best[1], best[2], best[3]


def choose_pair(qm: QualityMap, name: str, rng: np.random.Generator, exclude: set) -> tuple[Pair, PairNote]:
    """A pair like the paper's: alpha = 1 length within 2 %, crossing holes, with an outage-free detour.

    Among random served candidates that qualify, the one whose shortest-path
    QOR (modified Dijkstra) and detour lengthening are nearest the paper's is
    taken; those two numbers are therefore matched by the choice.
    """
    target = paper.PAIRS[name]
    res = qm.resolution_m
    served = np.argwhere(~qm.outage)
    # Every served pair whose alpha = 1 length (the octile distance, since no
    # cell is impassable at alpha = 1) is within tolerance; a seeded sample of them.
    di = np.abs(served[:, None, 0] - served[None, :, 0])
    dj = np.abs(served[:, None, 1] - served[None, :, 1])
    octile = res * (np.maximum(di, dj) + (math.sqrt(2) - 1) * np.minimum(di, dj))
    ok = np.abs(octile - target.shortest_m) <= LENGTH_TOLERANCE * target.shortest_m
    # An outage-free path exists only inside one 8-connected served region.
    labels = label(~qm.outage, structure=np.ones((3, 3)))[0][served[:, 0], served[:, 1]]
    ok &= labels[:, None] == labels[None, :]
    a_idx, b_idx = np.nonzero(np.triu(ok))
    order = rng.permutation(a_idx.size)[:_CANDIDATES]
    best, best_score, tried = None, math.inf, 0
    for k in order:
        a = (int(served[a_idx[k], 0]), int(served[a_idx[k], 1]))
        b = (int(served[b_idx[k], 0]), int(served[b_idx[k], 1]))
        if {a, b} & exclude:
            continue
        tried += 1
        shortest = plan(qm, a, b, alpha=1.0, algorithm="dijkstra", model="paper")
        if shortest.qor_pct == 0:
            continue
        try:
            detour = plan(qm, a, b, alpha="inf", algorithm="dijkstra", model="paper")
        except NoPathError:
            continue
        detour_pct = 100 * (detour.length_m / shortest.length_m - 1)
        score = abs(shortest.qor_pct - target.qor_shortest_pct["dijkstra"]) + abs(detour_pct - target.detour_pct)
        if score < best_score:
            best, best_score = (a, b, shortest, detour_pct), score
    if best is None:
        raise NoPathError(f"no source-destination pair like the paper's {name} exists on this map.")
    a, b, shortest, detour_pct = best
    return Pair(name, a, b), PairNote(
        candidates=tried,
        score=best_score,
        shortest_m=shortest.length_m,
        qor_pct=shortest.qor_pct,
        detour_pct=detour_pct,
    )


def validate(qm: QualityMap, runs: list[Run]) -> Checks:
    """Check every trajectory: connected, inside the map, outage-free at alpha = inf, metrics as `evaluate`."""
    problems = []
    n = 0
    for r in runs:
        t = r.trajectory
        if t is None:
            continue
        n += 1
        again = evaluate(qm, t.cells, speed_mps=t.speed_mps)  # raises if not connected or outside
        same = all(
            math.isclose(getattr(again, k), getattr(t, k), rel_tol=SAME_METRIC_RTOL, abs_tol=SAME_METRIC_ATOL)
            for k in ("length_m", "qor_pct", "outage_m", "outage_s", "max_qod_s", "flight_s")
        )
        same &= again.qods == t.qods and again.max_qod == t.max_qod
        if not same:
            problems.append(f"{r.pair} {r.model} {r.algorithm} alpha={r.alpha}: metrics differ from evaluate")
        if math.isinf(r.alpha) and qm.outage[t.cells[:, 0], t.cells[:, 1]].any():
            problems.append(f"{r.pair} {r.model} {r.algorithm} alpha=inf enters outage")
    return Checks(trajectories=n, problems=problems)


def study(
    *,
    scenario: Scenario | None = None,
    progress: Callable[[str, int, int], None] | None = None,
    seed: int = 0,
) -> Study:
    """Compute the paper's study: calibration, focus area, pairs, alpha sweeps and checks (no files)."""
    t0 = time.perf_counter()
    step = progress or (lambda *_: None)
    scenario = scenario or Scenario.paper()
    step("calibrating the radio map", 0, 1)
    cal = calibrate(scenario)
    detour = detour_load(scenario, cal.load)
    step("choosing the focus area and the pairs", 0, 1)
    load = detour.load
    for _ in range(20):
        loaded = scenario.replace(propagation={"interference_load": load})
        try:
            origin, _, found = choose_focus_area(loaded, np.random.default_rng(seed))
            break
        except NoPathError:
            load = round(load - 0.005, 3)
    else:
        raise NoPathError("no focus area holds pairs like the paper's at any load tried.")
    studied = loaded.replace(area={"origin_m": origin})
    radio_map = compute(studied)
    qm = radio_map.quality_map()
    pairs = [p for p, _ in found]
    runs = sweep(qm, pairs, parse_alphas(DENSE_ALPHAS), progress=lambda d, t: step("planning", d, t))
    return Study(
        scenario=studied,
        calibration=cal,
        detour=detour,
        study_load=load,
        focus_share=radio_map.outage_share(),
        radio_map=radio_map,
        qm=qm,
        pairs=pairs,
        pair_notes={p.name: note for p, note in found},
        runs=runs,
        checks=validate(qm, runs),
        seconds=time.perf_counter() - t0,
    )


def run_study(
    out_dir: str | os.PathLike,
    *,
    scenario: Scenario | None = None,
    progress: Callable[[str, int, int], None] | None = None,
    seed: int = 0,
) -> Study:
    """Run the paper's study and write report.md, metrics.csv, metrics.json and the figures to `out_dir`."""
    from .figures import write_figures
    from .report import render_report

    t0 = time.perf_counter()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    result = study(scenario=scenario, progress=progress, seed=seed)
    (progress or (lambda *_: None))("drawing figures", 0, 1)
    write_metrics(
        result.runs,
        out / "metrics.csv",
        out / "metrics.json",
        extra={"scenario": result.scenario.to_dict(), "pairs": [p.__dict__ for p in result.pairs]},
    )
    result.files += ["metrics.csv", "metrics.json"]
    result.files += write_figures(result, out)
    result.seconds = time.perf_counter() - t0
    write_text(out / "report.md", render_report(result))
    result.files.insert(0, "report.md")
    return result
