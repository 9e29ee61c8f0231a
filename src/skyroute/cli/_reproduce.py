"""``skyroute reproduce``: the paper's study on the built-in scenario."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ._options import ProgressOption, QuietOption, help_panels
from ._progress import Progress, make_console, plural


@help_panels({"Study": ("seed", "reading"), "Output": ("out", "quiet", "show_progress")})
def reproduce_command(
    out: Annotated[Path, typer.Option("--out", help="Output folder.", metavar="DIR")] = Path("skyroute-reproduce"),
    seed: Annotated[int, typer.Option("--seed", help="Seed of the pair search.", metavar="N")] = 0,
    reading: Annotated[
        str | None,
        typer.Option(
            "--reading",
            help="Report this reading in full: extended-nowrap, extended-wrap or column-0.407 "
            "(default: the one nearest the paper).",
            metavar="NAME",
        ),
    ] = None,
    quiet: QuietOption = False,
    show_progress: ProgressOption = False,
) -> None:
    """Reproduce the paper: readings of its scenario, pairs, alpha sweeps, report.md, Figs. 2-8 and fig9.

    Figs. 2-8 are the paper's (trajectories, metric curves, and the exact
    front beside the alpha sweeps); fig_map.png shows the focus area and its
    pairs, and fig9 the first pair's flight across altitudes.
    """
    from .._atomic import check_output_dir
    from ..errors import InvalidInputError
    from ..experiments.reproduce import READINGS, run_study
    from ..warmup import cold_groups, warm_in_background

    if reading is not None and reading not in READINGS:
        raise InvalidInputError(f"unknown reading {reading!r}; choose one of {', '.join(READINGS)}.")
    out = check_output_dir(out, "--out")

    console = make_console()
    cold = cold_groups()
    if cold and not quiet:
        console.print(
            "first run on this machine: compiling the kernels as the study needs them (cached for later runs; "
            "`skyroute warmup` compiles them ahead)"
        )
    # The study computes its radio maps first, compiling their kernels itself; a second process
    # compiles the planners meanwhile, so that they are ready when the study reaches them.
    helper = warm_in_background([g for g in cold if g != "radio"])
    try:
        with Progress("skyroute reproduce", quiet=quiet, lines=show_progress) as progress:
            study = run_study(out, progress=progress.update, seed=seed, reading=reading)
    finally:
        if helper is not None:
            helper.terminate()
            helper.wait()
    why = "chosen with --reading" if reading is not None else "its pairs come nearest the paper's"
    for r in study.readings:
        found = (
            f"pairs like the paper's in {plural(r.windows, 'window')} of {r.searched:,}, best score {r.focus.score:.1f}"
            if r.focus
            else f"no pairs like the paper's (its largest served region spans {r.regions.largest_extent_m:.0f} m)"
        )
        role = f", reported in full ({why})" if r is study.main else ""
        console.print(
            f"reading {r.reading.name}{role}: {100 * r.region_share:.1f} % of the searched region in outage; {found}"
        )
    ox, oy = study.scenario.area.origin_m
    console.print(
        f"focus area of {study.main.reading.name}, from ({ox:g}, {oy:g}) m: {100 * study.qm.outage_share:.1f} % "
        "in outage"
    )
    for p in study.pairs:
        console.print(f"{p.name}: cells {p.source} -> {p.destination}")
    console.print(
        f"{plural(len(study.runs), 'run')} in {study.seconds:.1f} s; wrote {out / 'report.md'} and "
        f"{plural(len(study.files) - 1, 'more file')}"
    )
    if study.checks.problems:
        raise typer.Exit(1)
