"""``skyroute sweep``: every pair, model, algorithm and alpha on one map."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ._options import DEFAULT_SPEED, MapOption, SpeedOption


def sweep_command(
    map_file: MapOption,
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
) -> None:
    """Plan every combination; write metrics.csv, metrics.json and the figures."""
    from rich.console import Console
    from rich.progress import Progress

    from .. import plot
    from .._atomic import check_output_dir
    from ..experiments.sweep import parse_alphas, read_pairs, select, sweep, write_metrics
    from ..metrics import check_speed
    from ..qmap import QualityMap

    out = check_output_dir(out, "--out")
    qm = QualityMap.load(map_file)
    pairs = read_pairs(pairs_file, qm)
    alpha_list = parse_alphas(alphas)
    algos = [a.strip() for a in algorithms.split(",") if a.strip()]
    mods = [m.strip() for m in models.split(",") if m.strip()]
    check_speed(speed)
    console = Console()
    with Progress(console=console, transient=True) as bar:
        task = bar.add_task("planning", total=len(pairs) * len(algos) * len(mods) * len(alpha_list))
        runs = sweep(
            qm,
            pairs,
            alpha_list,
            algorithms=algos,
            models=mods,
            speed_mps=speed,
            progress=lambda done, total: bar.update(task, completed=done),
        )
    out.mkdir(parents=True, exist_ok=True)
    write_metrics(runs, out / "metrics.csv", out / "metrics.json", extra={"map": str(map_file)})
    for metric, label in (
        ("length_m", "path length (m)"),
        ("qor_pct", "QOR (%)"),
        ("max_qod", "max QOD (states)"),
        ("max_qod_s", f"longest outage (s) at {speed:g} m/s"),
    ):
        plot.save_figure(plot.plot_metric_curves(runs, metric, label, algorithms=algos), out / f"{metric}.png")
    for pair in pairs:
        panels = [
            (
                f"{m} model, {a}",
                [r.trajectory for r in select(runs, pair=pair.name, model=m, algorithm=a) if r.trajectory is not None][
                    :8
                ],
            )
            for m in mods
            for a in algos
        ]
        plot.save_figure(plot.plot_pair_panels(qm, panels, title=pair.name), out / f"paths_{pair.name}.png")
    missing = sum(r.trajectory is None for r in runs)
    console.print(f"{len(runs)} runs ({missing} without a path) -> {out / 'metrics.csv'}")
