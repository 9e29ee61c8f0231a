"""``skyroute pareto``: every best compromise between length and outage."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import typer

from . import app
from ._plan import cell_arg

_OVERLAY_ALPHAS = (1.0, 1.1, 1.3, 1.5, 2.0, 3.0, 5.0, 10.0, float("inf"))


@app.command("pareto")
def pareto_command(
    map_file: Path = typer.Argument(..., help="Map file: .npz, .npy, .csv or MovingAI .map."),
    source: tuple[float, float] = typer.Option(..., "--from", help="Source x y in metres (cells with --cells)."),
    destination: tuple[float, float] = typer.Option(
        ..., "--to", help="Destination x y in metres (cells with --cells)."
    ),
    cells: bool = typer.Option(False, "--cells", help="Read --from and --to as cell indices i j."),
    speed: float = typer.Option(10.0, "--speed", help="Flight speed for the time metrics, m/s."),
    csv_file: Path = typer.Option(None, "--csv", help="Write the front as CSV."),
    json_file: Path = typer.Option(None, "--json", help="Write the front, with the paths, as JSON."),
    png_file: Path = typer.Option(None, "--png", help="Plot length against outage time, alpha sweeps overlaid."),
) -> None:
    """The Pareto front of (path length, outage) between two points, exact."""
    from rich.console import Console
    from rich.table import Table

    from .._atomic import write_text
    from ..errors import NoPathError
    from ..planning import plan
    from ..qmap import QualityMap
    from ..tradeoffs import pareto

    qm = QualityMap.load(map_file)
    src = cell_arg(qm, source, cells, "source")
    dst = cell_arg(qm, destination, cells, "destination")
    front = pareto(qm, src, dst, speed_mps=speed)
    table = Table(title=f"Pareto front {src} -> {dst}: {len(front)} points")
    for col in ("#", "length m", "outage m", "outage s", "longest outage s", "QOR %", "max QOD"):
        table.add_column(col, justify="right")
    for n, t in enumerate(front):
        table.add_row(
            str(n),
            f"{t.length_m:.1f}",
            f"{t.outage_m:.1f}",
            f"{t.outage_s:.1f}",
            f"{t.max_qod_s:.1f}",
            f"{t.qor_pct:.1f}",
            str(t.max_qod),
        )
    Console().print(table)
    columns = ("point", "length_m", "outage_m", "outage_s", "max_qod_s", "qor_pct", "max_qod", "n_states")
    if csv_file is not None:
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(columns)
        for n, t in enumerate(front):
            w.writerow(
                [
                    n,
                    f"{t.length_m:.6f}",
                    f"{t.outage_m:.6f}",
                    f"{t.outage_s:.6f}",
                    f"{t.max_qod_s:.6f}",
                    f"{t.qor_pct:.6f}",
                    t.max_qod,
                    t.n_states,
                ]
            )
        write_text(csv_file, buf.getvalue())
    if json_file is not None:
        write_text(
            json_file, json.dumps({"map": str(map_file), "front": [t.to_dict() for t in front]}, indent=1) + "\n"
        )
    if png_file is not None:
        from ..plot import plot_front, save_figure

        sweeps = {}
        for model in ("additive", "paper"):
            for algorithm in ("dijkstra", "astar"):
                points = []
                for alpha in _OVERLAY_ALPHAS:
                    try:
                        points.append(
                            plan(qm, src, dst, alpha=alpha, model=model, algorithm=algorithm, speed_mps=speed)
                        )
                    except NoPathError:
                        pass
                sweeps[f"{model} model, {algorithm}"] = points
        save_figure(plot_front(front, sweeps), png_file)
