"""``skyroute sweep``: every pair, height, handover cost, model, algorithm and alpha on one map or volume."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ._mapoptions import GRID, GridOptions, with_options
from ._options import (
    DEFAULT_SPEED,
    MapOption,
    ProgressOption,
    QuietOption,
    SchedulerOption,
    SpeedOption,
    TimeoutOption,
    WorkersOption,
    help_panels,
)
from ._progress import Progress, make_console, plural


@help_panels(
    {
        "Map and pairs": ("map_file", "pairs_file", *GRID.params),
        "Study": ("alphas", "algorithms", "models", "speed", "heights", "handover_costs"),
        "Output": ("out", "resume", "quiet", "show_progress"),
        "Limits": ("yes", "timeout"),
        "Cluster": ("workers", "scheduler"),
    }
)
@with_options(grid=GRID)
def sweep_command(
    map_file: MapOption,
    grid: GridOptions,
    pairs_file: Annotated[
        Path,
        typer.Option(
            "--pairs",
            help="CSV: name,source_i,source_j,destination_i,destination_j (or ..._x_m, ..._y_m columns in metres).",
            metavar="FILE",
        ),
    ],
    out: Annotated[
        Path, typer.Option("--out", help="Output folder for metrics.csv, metrics.json and figures.", metavar="DIR")
    ],
    alphas: Annotated[
        str,
        typer.Option("--alphas", help="Alphas: values and start:stop:step ranges, comma-separated.", metavar="LIST"),
    ] = "1:3:0.1,5,10,inf",
    algorithms: Annotated[
        str, typer.Option("--algorithms", help="Comma-separated: dijkstra, astar.", metavar="LIST")
    ] = "dijkstra,astar",
    models: Annotated[
        str, typer.Option("--models", help="Comma-separated: paper, additive.", metavar="LIST")
    ] = "paper,additive",
    speed: SpeedOption = DEFAULT_SPEED,
    yes: Annotated[
        bool, typer.Option("--yes", help="Run a sweep even when it is larger than the limits.", metavar="")
    ] = False,
    resume: Annotated[
        bool,
        typer.Option(
            "--resume",
            help="Keep the runs already logged in --out and plan only the rest; a finished sweep rewrites only "
            "what changed.",
            metavar="",
        ),
    ] = False,
    heights: Annotated[
        str | None,
        typer.Option(
            "--heights", help="Volume: the heights to fly, m, comma-separated (default: every layer).", metavar="LIST"
        ),
    ] = None,
    handover_costs: Annotated[
        str,
        typer.Option(
            "--handover-costs",
            help="Metres of cost per change of serving cell, comma-separated (additive model; needs serving cells).",
            metavar="LIST",
        ),
    ] = "0",
    timeout: TimeoutOption = None,
    quiet: QuietOption = False,
    show_progress: ProgressOption = False,
    workers: WorkersOption = None,
    scheduler: SchedulerOption = None,
) -> None:
    """Plan every combination, logging each run as it completes; then write metrics.csv, metrics.json, figures.

    On a volume (skyroute map --heights) each height is flown as a constant-height flight on its layer.
    """
    from .._atomic import check_output_dir
    from .._checks import check_timeout
    from ..experiments.sweep_folder import SweepFolder, SweepInputs
    from ..rules import FlightRules

    timeout_s = None if timeout is None else check_timeout(timeout)
    out = check_output_dir(out, "--out")
    inputs = SweepInputs.read(
        map_file, pairs_file, grid=grid.load(map_file), alphas=alphas, algorithms=algorithms, models=models,
        speed_mps=speed, heights=heights, handover_costs=handover_costs, rules=FlightRules(),
    )  # fmt: skip
    folder = SweepFolder(inputs, out, resume=resume, timeout_s=timeout_s)
    console = make_console()
    cluster_asked = workers is not None or scheduler is not None
    if folder.up_to_date():
        if cluster_asked:
            console.print(_NO_CLUSTER)
        console.print(
            f"{plural(folder.total, 'run')}, every one done earlier and every file unchanged: nothing to plan or write"
        )
        console.print(f"{plural(folder.total, 'run')} ({folder.recorded_without_path} without a path) -> "
                      f"{out / 'metrics.csv'}")  # fmt: skip
        return
    cost = folder.estimate()
    console.print(folder.summary(cost))
    folder.check_limits(cost, yes=yes)
    if folder.left:
        with Progress("skyroute sweep", quiet=quiet, lines=show_progress) as progress:
            folder.plan(workers, scheduler, progress=progress.update)
    elif cluster_asked:
        console.print(_NO_CLUSTER)
    written = folder.write_outputs()
    if written.pairs > written.drawn_pairs:
        console.print(
            f"figures of the first {written.drawn_pairs} of {written.pairs} pairs; metrics.csv holds every run"
        )
    resumed = f", {written.resumed} of them from the earlier run" if written.resumed else ""
    console.print(
        f"{plural(written.runs, 'run')} ({written.without_path} without a path{resumed}) -> {written.metrics_csv}"
    )


_NO_CLUSTER = "every run was done earlier: no cluster started"
