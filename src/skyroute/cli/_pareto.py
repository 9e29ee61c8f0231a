"""``skyroute pareto``: every best compromise between length and outage."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path
from typing import Annotated

import typer

from ..errors import InvalidInputError
from ..rules import FlightRules
from ._mapoptions import ENDPOINTS, GRID, RULES, Endpoints, GridOptions, with_options
from ._options import (
    DEFAULT_SPEED,
    FIGURE_SUFFIXES,
    MapArgument,
    MaxMemoryOption,
    ProgressOption,
    QuietOption,
    SpeedOption,
    TimeoutOption,
    console_for,
    help_panels,
    search_budget,
)
from ._progress import Progress, plural


@help_panels(
    {
        "Map": GRID.params,
        "Endpoints": ENDPOINTS.params,
        "Cost model": ("speed",),
        "Flight rules": RULES.params,
        "Output": ("csv_file", "json_file", "png_file", "quiet", "show_progress"),
        "Limits": ("max_memory", "timeout"),
    }
)
@with_options(grid=GRID, ends=ENDPOINTS, rules=RULES)
def pareto_command(
    map_file: MapArgument,
    grid: GridOptions,
    ends: Endpoints,
    rules: FlightRules,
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
    show_progress: ProgressOption = False,
) -> None:
    """The Pareto front of (path length, outage) between two points, exact.

    On a volume (skyroute map --heights) the endpoints take their altitude,
    --from X Y H, and the lengths are 3-D. On a soft map or volume (--sigma-db,
    a learned map) the outage is the expected one.
    """
    from rich.table import Table

    from .._atomic import check_output, write_text
    from ..experiments.overlays import planned_sweeps
    from ..qmap import QualityMap
    from ..tradeoffs import pareto
    from ..volume import QualityVolume

    csv_file = check_output(csv_file, (".csv",), "--csv", allow_stdout=True)
    json_file = check_output(json_file, (".json",), "--json", allow_stdout=True)
    png_file = check_output(png_file, FIGURE_SUFFIXES, "--png")
    if csv_file is not None and json_file is not None and str(csv_file) == str(json_file) == "-":
        raise InvalidInputError("--csv and --json cannot both write to standard output.")
    qm: QualityMap | QualityVolume = grid.load(map_file)
    if png_file is not None and qm.outage_probability is not None:
        # The figure draws outage time and the binary models' alpha sweeps; a soft grid's front is in expected outage.
        raise InvalidInputError(
            "--png draws the front of a binary map or volume against its alpha sweeps; a soft one's front is in "
            "expected outage: write it with --csv or --json."
        )
    src, dst = ends.on(qm)
    console = console_for(csv_file, json_file)
    with Progress("skyroute pareto", quiet=quiet, lines=show_progress) as progress:
        progress.update("Pareto front")
        budget = search_budget(max_memory, timeout, progress)
        front = pareto(qm, src, dst, rules=rules, speed_mps=speed, budget=budget)
        sweeps = {}
        if png_file is not None:
            sweeps = planned_sweeps(qm, src, dst, speed_mps=speed, rules=rules, progress=progress.update)
    deep = isinstance(qm, QualityVolume)
    # On a soft grid the front trades length against the expected outage: shown beside the binary metrics.
    soft = qm.outage_probability is not None
    table = Table(title=f"Pareto front {src} -> {dst}: {plural(len(front), 'point')}")
    heads = ["#", "length m"] + (["expected outage m"] if soft else [])
    heads += ["outage m", "outage s", "longest outage s", "QOR %", "max QOD"]
    for col in heads + (["climb m", "descent m"] if deep else []):
        table.add_column(col, justify="right")
    for n, t in enumerate(front):
        cells_shown = [
            str(n),
            f"{t.length_m:.1f}",
            *([f"{t.expected_outage_m:.1f}"] if soft else []),
            f"{t.outage_m:.1f}",
            f"{t.outage_s:.1f}",
            f"{t.max_qod_s:.1f}",
            f"{t.qor_pct:.1f}",
            str(t.max_qod),
        ]
        table.add_row(*cells_shown, *([f"{t.climb_m:.1f}", f"{t.descent_m:.1f}"] if deep else []))
    console.print(table)
    columns = ("point", "length_m", *(("expected_outage_m",) if soft else ()), "outage_m", "outage_s", "max_qod_s",
               "qor_pct", "max_qod", "n_states")  # fmt: skip
    if csv_file is not None:
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(columns)
        for n, t in enumerate(front):
            w.writerow(
                [
                    n,
                    f"{t.length_m:.6f}",
                    *([f"{t.expected_outage_m:.6f}"] if soft else []),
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

        save_figure(plot_front(front, sweeps), png_file)
        console.print(f"wrote {png_file}: length against outage time, the alpha sweeps overlaid")
