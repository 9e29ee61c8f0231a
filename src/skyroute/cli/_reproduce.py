"""``skyroute reproduce``: the paper's study on the built-in scenario."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ._options import QuietOption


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
) -> None:
    """Reproduce the paper: readings of its scenario, pairs, alpha sweeps, Figs. 2-8 and report.md."""
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from .._atomic import check_output_dir
    from ..errors import InvalidInputError
    from ..experiments.reproduce import READINGS, run_study

    if reading is not None and reading not in READINGS:
        raise InvalidInputError(f"unknown reading {reading!r}; choose one of {', '.join(READINGS)}.")
    out = check_output_dir(out, "--out")

    console = Console()
    with Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        TextColumn("{task.completed}/{task.total}"),
        TimeElapsedColumn(),
        console=console,
        transient=True,
        disable=quiet or not console.is_terminal,
    ) as bar:
        task = bar.add_task("starting", total=1)

        def progress(what, done, total):
            bar.update(task, description=what, completed=done, total=max(total, 1))

        study = run_study(out, progress=progress, seed=seed, reading=reading)
    for r in study.readings:
        found = (
            f"pairs in {r.windows} of {r.searched} windows, best score {r.focus.score:.1f}"
            if r.focus
            else f"no pairs (largest served region {r.regions.largest_extent_m:.0f} m)"
        )
        mark = "main" if r is study.main else "    "
        console.print(f"{mark} {r.reading.name}: {100 * r.region_share:.1f} % outage over the region; {found}")
    ox, oy = study.scenario.area.origin_m
    console.print(f"focus area from ({ox:g}, {oy:g}) m: {100 * study.qm.outage_share:.1f} % in outage")
    for p in study.pairs:
        console.print(f"{p.name}: {p.source} -> {p.destination}")
    console.print(
        f"{len(study.runs)} runs in {study.seconds:.1f} s; wrote {out / 'report.md'} and "
        f"{len(study.files) - 1} more files"
    )
    if study.checks.problems:
        raise typer.Exit(1)
