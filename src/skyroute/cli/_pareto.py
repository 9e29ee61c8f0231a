"""``skyroute pareto``: every best compromise between length and outage."""

from __future__ import annotations

import contextlib
import csv
import io
import json
from pathlib import Path
from typing import Annotated

import typer

from ..errors import InvalidInputError
from ._options import (
    DEFAULT_SPEED,
    FIGURE_SUFFIXES,
    CellsOption,
    FromOption,
    MapArgument,
    MaxMemoryOption,
    QuietOption,
    SpeedOption,
    TimeoutOption,
    ToOption,
    cell_arg,
    console_for,
    search_budget,
)

_OVERLAY_ALPHAS = (1.0, 1.1, 1.3, 1.5, 2.0, 3.0, 5.0, 10.0, float("inf"))


def pareto_command(
    map_file: MapArgument,
    source: FromOption,
    destination: ToOption,
    cells: CellsOption = False,
    speed: SpeedOption = DEFAULT_SPEED,
    csv_file: Annotated[Path | None, typer.Option("--csv", help="Write the front as CSV.", metavar="FILE")] = None,
    json_file: Annotated[
        Path | None, typer.Option("--json", help="Write the front, with the paths, as JSON.", metavar="FILE")
    ] = None,
    png_file: Annotated[
        Path | None,
        typer.Option("--png", help="Plot length against outage time, alpha sweeps overlaid.", metavar="FILE"),
    ] = None,
    max_memory: MaxMemoryOption = None,
    timeout: TimeoutOption = None,
    quiet: QuietOption = False,
) -> None:
    """The Pareto front of (path length, outage) between two points, exact."""
    from rich.table import Table

    from .._atomic import check_output, write_text
    from ..errors import NoPathError
    from ..planning import plan
    from ..qmap import QualityMap
    from ..tradeoffs import pareto

    csv_file = check_output(csv_file, (".csv",), "--csv", allow_stdout=True)
    json_file = check_output(json_file, (".json",), "--json", allow_stdout=True)
    png_file = check_output(png_file, FIGURE_SUFFIXES, "--png")
    if csv_file is not None and json_file is not None and str(csv_file) == str(json_file) == "-":
        raise InvalidInputError("--csv and --json cannot both write to standard output.")
    qm = QualityMap.load(map_file)
    src = cell_arg(qm, source, cells, "source")
    dst = cell_arg(qm, destination, cells, "destination")
    console = console_for(csv_file, json_file)
    budget, progress = search_budget(max_memory, timeout, console, quiet)
    with progress:
        front = pareto(qm, src, dst, speed_mps=speed, budget=budget)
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
    console.print(table)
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
                    with contextlib.suppress(NoPathError):
                        points.append(
                            plan(qm, src, dst, alpha=alpha, model=model, algorithm=algorithm, speed_mps=speed)
                        )
                sweeps[f"{model} model, {algorithm}"] = points
        save_figure(plot_front(front, sweeps), png_file)
