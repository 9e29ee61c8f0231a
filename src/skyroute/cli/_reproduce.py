"""``skyroute reproduce``: the paper's study on the built-in scenario."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer


def reproduce_command(
    out: Annotated[Path, typer.Option("--out", help="Output folder.", metavar="DIR")] = Path("skyroute-reproduce"),
    seed: Annotated[int, typer.Option("--seed", help="Seed of the pair search.", metavar="N")] = 0,
) -> None:
    """Reproduce the paper: calibrated map, pairs, alpha sweeps, Figs. 2-6 and report.md."""
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from ..experiments.reproduce import run_study

    console = Console()
    with Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        TextColumn("{task.completed}/{task.total}"),
        TimeElapsedColumn(),
        console=console,
        transient=True,
    ) as bar:
        task = bar.add_task("starting", total=1)

        def progress(what, done, total):
            bar.update(task, description=what, completed=done, total=max(total, 1))

        study = run_study(out, progress=progress, seed=seed)
    cal = study.calibration
    console.print(
        f"network at full load: {100 * cal.full_load_share:.1f} % outage; load {cal.load:.3f} gives "
        f"{100 * cal.load_share:.1f} %, but outage-free detours need a load of at most "
        f"{study.detour.load:.3f}; study load {study.study_load:.3f}, focus area "
        f"{100 * study.focus_share:.1f} % in outage"
    )
    for p in study.pairs:
        console.print(f"{p.name}: {p.source} -> {p.destination}")
    console.print(
        f"{len(study.runs)} runs in {study.seconds:.1f} s; wrote {out / 'report.md'} and "
        f"{len(study.files) - 1} more files"
    )
    if study.checks.problems:
        raise typer.Exit(1)
