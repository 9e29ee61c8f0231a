"""The paper's study, end to end: readings of its scenario, pairs, alpha sweeps, figures and a report.

Table 1 fixes every radio parameter but two: whether the 19-site network
wraps around, and where the 61 x 61 focus area lies in it. Each *reading*
makes those choices one way (`READINGS`); for each, every focus-area window
of the searched region is tried for pairs like the paper's
(:mod:`.windows`). The reading whose best window comes nearest the paper's
numbers is the main result, and the others are reported beside it, all
computed in the same run. Every number in the report comes from this run.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from .._atomic import remove_leftovers, write_text
from ..config import SAME_METRIC_ATOL, SAME_METRIC_RTOL
from ..errors import InvalidInputError, NoPathError
from ..metrics import evaluate
from ..qmap import QualityMap
from ..radio import RadioMap, Scenario, compute
from .sweep import Pair, Run, parse_alphas, sweep, write_metrics
from .windows import PairNote, ServedRegions, Window, search_windows, served_regions

__all__ = [
    "DENSE_ALPHAS",
    "READINGS",
    "Checks",
    "Reading",
    "ReadingResult",
    "Study",
    "run_reading",
    "run_study",
    "study",
]

#: The alpha grid of the metric curves (Figs. 4-6).
DENSE_ALPHAS = "1:3:0.05,3.5,4,5,6,8,10,15,20,50,100,inf"

#: Tolerance of a reproduced number, relative to the paper's.
REPRODUCED_WITHIN = 0.25

# Spacing of the focus-area windows tried, metres, and how many of the best the report lists.
_WINDOW_STRIDE_M = 100.0
_TOP_WINDOWS = 5


@dataclass(frozen=True)
class Reading:
    """One way of making the two choices the paper leaves open.

    `changes` are the scenario sections that differ from the paper's
    scenario; the focus-area windows are searched over a square of
    ``2 region_half_m`` metres centred on the central site.
    """

    name: str
    title: str
    why: str
    changes: dict
    region_half_m: float


READINGS = {
    r.name: r
    for r in (
        Reading(
            "extended-nowrap",
            "extended antenna, full load, one 19-site cluster without wrap-around",
            "A study of one 19-site cluster (the paper used MATLAB) need not wrap around; the focus area may then "
            "lie anywhere in the layout, its edge included, where fewer cells interfere.",
            {"network": {"wrap_around": False}},
            1500.0,
        ),
        Reading(
            "extended-wrap",
            "extended antenna, full load, wrap-around",
            "3GPP system-level practice: with wrap-around every site sees a full ring of interferers and the map "
            "repeats from site to site, so a 1.3 km square holds every distinct window.",
            {"network": {"wrap_around": True}},
            650.0,
        ),
        Reading(
            "column-0.407",
            "TR 38.901 calibration column, interference load 0.407, wrap-around",
            "The reading this study used before the extended antenna: the TR 38.901 section 7.8 column, whose side "
            "lobes put most of the area in outage at full load, at an interference load of 0.407, a value the "
            "paper does not state.",
            {
                "network": {"wrap_around": True},
                "antenna": {"model": "38.901-column"},
                "propagation": {"interference_load": 0.407},
            },
            650.0,
        ),
    )
}


@dataclass(frozen=True)
class Checks:
    """The re-evaluation of every trajectory: how many, and what failed."""

    trajectories: int
    problems: list[str]


@dataclass
class ReadingResult:
    """What one reading gave: the searched region, the best window and, where it holds pairs, the sweep.

    `region_share` is the outage share (0 to 1) of the searched region,
    `regions` its served regions, `windows` how many windows hold pairs of
    the `searched` ones; `focus` is the best of them (None without pairs),
    `top` the best few by score, and `scenario` has its focus area as the
    mapped area.
    """

    reading: Reading
    scenario: Scenario
    region_share: float
    regions: ServedRegions
    searched: int
    windows: int
    focus: Window | None
    top: list[Window] = field(default_factory=list)
    radio_map: RadioMap | None = None
    qm: QualityMap | None = None
    runs: list[Run] = field(default_factory=list)
    checks: Checks | None = None

    @property
    def pairs(self) -> list[Pair]:
        return [] if self.focus is None else [p for p, _ in self.focus.pairs]

    @property
    def pair_notes(self) -> dict[str, PairNote]:
        return {} if self.focus is None else {p.name: note for p, note in self.focus.pairs}


@dataclass
class Study:
    """Everything the reproduction computed; the report is written from it.

    `main` is the reading reported in full (also in `readings`, which holds
    every reading in the order of `READINGS`); `chosen_by` says why it is the
    main one. The other attributes are the main reading's.
    """

    readings: list[ReadingResult]
    main: ReadingResult
    chosen_by: str
    files: list[str] = field(default_factory=list)
    seconds: float = 0.0

    @property
    def scenario(self) -> Scenario:
        return self.main.scenario

    @property
    def qm(self) -> QualityMap:
        assert self.main.qm is not None
        return self.main.qm

    @property
    def radio_map(self) -> RadioMap:
        assert self.main.radio_map is not None
        return self.main.radio_map

    @property
    def pairs(self) -> list[Pair]:
        return self.main.pairs

    @property
    def pair_notes(self) -> dict[str, PairNote]:
        return self.main.pair_notes

    @property
    def runs(self) -> list[Run]:
        return self.main.runs

    @property
    def checks(self) -> Checks:
        assert self.main.checks is not None
        return self.main.checks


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


def run_reading(
    reading: Reading,
    base: Scenario,
    *,
    seed: int = 0,
    progress: Callable[[str, int, int], None] | None = None,
) -> ReadingResult:
    """Search one reading's windows for pairs like the paper's and, where it finds some, sweep them."""
    scenario = base
    for section, values in reading.changes.items():
        scenario = scenario.replace(**{section: values})
    res = scenario.area.resolution_m
    n = int(round(2 * reading.region_half_m / res))
    region = scenario.replace(area={"origin_m": (-n * res / 2, -n * res / 2), "cells": (n, n)})
    big = compute(region).quality_map()
    cells = scenario.area.cells
    stride = max(1, int(round(_WINDOW_STRIDE_M / res)))
    windows, searched = search_windows(big, cells, stride, seed)
    result = ReadingResult(
        reading=reading,
        scenario=region,
        region_share=big.outage_share,
        regions=served_regions(big),
        searched=searched,
        windows=len(windows),
        focus=windows[0] if windows else None,
        top=windows[:_TOP_WINDOWS],
    )
    if result.focus is None:
        return result
    result.scenario = scenario.replace(area={"origin_m": result.focus.origin_m})
    result.radio_map = compute(result.scenario)
    result.qm = result.radio_map.quality_map()
    step = progress or (lambda *_: None)
    result.runs = sweep(
        result.qm,
        result.pairs,
        parse_alphas(DENSE_ALPHAS),
        progress=lambda d, t: step(f"planning {reading.name}", d, t),
    )
    result.checks = validate(result.qm, result.runs)
    return result


def study(
    *,
    scenario: Scenario | None = None,
    progress: Callable[[str, int, int], None] | None = None,
    seed: int = 0,
    reading: str | None = None,
) -> Study:
    """Compute the paper's study over every reading (no files).

    The main reading is `reading` if given, else the one whose best window's
    pairs come nearest the paper's numbers.

    Raises
    ------
    InvalidInputError
        An unknown reading name.
    NoPathError
        The chosen reading, or every reading, holds no pairs like the paper's.
    """
    if reading is not None and reading not in READINGS:
        raise InvalidInputError(f"unknown reading {reading!r}; choose one of {', '.join(READINGS)}.")
    t0 = time.perf_counter()
    step = progress or (lambda *_: None)
    base = scenario or Scenario.paper()
    results = []
    for k, r in enumerate(READINGS.values()):
        step(f"searching windows: {r.name}", k, len(READINGS))
        results.append(run_reading(r, base, seed=seed, progress=progress))
    with_pairs = [r for r in results if r.focus is not None]
    if reading is not None:
        main = next(r for r in results if r.reading.name == reading)
        if main.focus is None:
            raise NoPathError(
                f"the reading {reading!r} holds no pairs like the paper's: its largest served region spans "
                f"{main.regions.largest_extent_m:.0f} m."
            )
        chosen_by = "chosen with --reading"
    elif with_pairs:
        main = min(with_pairs, key=lambda r: r.focus.score if r.focus else math.inf)
        chosen_by = "the reading whose pairs come nearest the paper's (the smallest score)"
    else:
        raise NoPathError("no reading holds pairs like the paper's.")
    return Study(readings=results, main=main, chosen_by=chosen_by, seconds=time.perf_counter() - t0)


def run_study(
    out_dir: str | os.PathLike,
    *,
    scenario: Scenario | None = None,
    progress: Callable[[str, int, int], None] | None = None,
    seed: int = 0,
    reading: str | None = None,
) -> Study:
    """Run the paper's study and write report.md, metrics.csv, metrics.json and the figures to `out_dir`.

    Every file is written whole or not at all, and one that already holds the
    same bytes is left untouched, so a run killed at any moment and run again
    gives the files of an unbroken run.
    """
    from .figures import write_figures
    from .report import render_report

    t0 = time.perf_counter()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    remove_leftovers(out)  # the temporary files of a killed run
    result = study(scenario=scenario, progress=progress, seed=seed, reading=reading)
    (progress or (lambda *_: None))("drawing figures", 0, 1)
    write_metrics(
        result.runs,
        out / "metrics.csv",
        out / "metrics.json",
        extra={
            "reading": result.main.reading.name,
            "scenario": result.scenario.to_dict(),
            "pairs": [p.__dict__ for p in result.pairs],
        },
    )
    result.files += ["metrics.csv", "metrics.json"]
    result.files += write_figures(result, out)
    result.seconds = time.perf_counter() - t0
    write_text(out / "report.md", render_report(result), keep_same=True)
    result.files.insert(0, "report.md")
    return result
