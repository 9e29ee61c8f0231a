"""``skyroute plan``: one flight on a map file."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated

import typer

from .. import plan as plan_flight
from .._atomic import check_output, write_text
from ..errors import InvalidInputError
from ..metrics import Trajectory
from ..qmap import QualityMap
from ._options import (
    DEFAULT_SPEED,
    FIGURE_SUFFIXES,
    AltOption,
    AnchorOption,
    CellsOption,
    CrsOption,
    FirmwareOption,
    FromOption,
    GeoOption,
    LandOption,
    MapArgument,
    MaxMemoryOption,
    QuietOption,
    SmoothOption,
    SpeedOption,
    TakeoffOption,
    TimeoutOption,
    ToOption,
    cell_arg,
    console_for,
    export_options,
    report_flight,
    search_budget,
    with_frame,
)


def summary_table(t: Trajectory, title: str):
    from rich.table import Table

    table = Table(title=title, show_header=False)
    table.add_column("metric")
    table.add_column("value", justify="right")
    rows = [
        ("source -> destination (cells)", f"{t.source} -> {t.destination}"),
        ("model / algorithm", f"{t.model} / {t.algorithm}"),
        ("alpha", "inf" if math.isinf(t.alpha) else f"{t.alpha:g}"),
        ("length", f"{t.length_m:.1f} m"),
        ("states (K + 1)", str(t.n_states)),
        ("QOR", f"{t.qor_pct:.2f} %"),
        ("max QOD", f"{t.max_qod} states"),
        ("outage", f"{t.outage_m:.1f} m = {t.outage_s:.1f} s"),
        ("longest outage", f"{t.max_qod_s:.1f} s"),
        ("flight time", f"{t.flight_s:.1f} s at {t.speed_mps:g} m/s"),
        ("model cost", f"{t.cost:.3f}"),
        ("nodes expanded", str(t.expanded)),
    ]
    for name, value in rows:
        table.add_row(name, value)
    return table


def plan_command(
    map_file: MapArgument,
    source: FromOption,
    destination: ToOption,
    cells: CellsOption = False,
    geo: GeoOption = False,
    anchor: AnchorOption = None,
    crs: CrsOption = None,
    alpha: Annotated[
        str, typer.Option("--alpha", help="Biasing factor of outage cells, >= 1, or 'inf'.", metavar="ALPHA")
    ] = "1.0",
    algorithm: Annotated[str, typer.Option("--algorithm", help="astar or dijkstra.", metavar="NAME")] = "astar",
    model: Annotated[
        str, typer.Option("--model", help="additive (exact trade-off) or paper (eqs. 10-13).", metavar="NAME")
    ] = "additive",
    no_corner_cutting: Annotated[
        bool, typer.Option("--no-corner-cutting", help="Forbid diagonal steps next to impassable cells.", metavar="")
    ] = False,
    speed: SpeedOption = DEFAULT_SPEED,
    threshold: Annotated[
        float | None,
        typer.Option(
            "--threshold", help="SINR threshold in dB for maps with SINR (default: the map's, else -3).", metavar="DB"
        ),
    ] = None,
    resolution: Annotated[
        float | None,
        typer.Option(
            "--resolution", help="Cell side in metres for formats without one (default 10; 1 for .map).", metavar="M"
        ),
    ] = None,
    json_file: Annotated[
        Path | None,
        typer.Option(
            "--json", help="Write the flight (trajectory, metrics, frame, SINR of each state) as JSON.", metavar="FILE"
        ),
    ] = None,
    export_file: Annotated[
        Path | None,
        typer.Option(
            "--export", help="Write the mission: .plan, .waypoints, .geojson, .kml or .csv (by suffix).", metavar="FILE"
        ),
    ] = None,
    smooth: SmoothOption = False,
    alt_m: AltOption = None,
    firmware: FirmwareOption = "px4",
    takeoff: TakeoffOption = False,
    land: LandOption = False,
    band: Annotated[int | None, typer.Option("--band", help="GeoTIFF band holding the SINR.", metavar="N")] = None,
    nodata: Annotated[
        str, typer.Option("--nodata", help="GeoTIFF no-data cells: outage or error.", metavar="POLICY")
    ] = "outage",
    png_file: Annotated[Path | None, typer.Option("--png", help="Draw the map with the path.", metavar="FILE")] = None,
    max_qod: Annotated[
        float | None,
        typer.Option(
            "--max-qod", help="Shortest path whose outage runs last at most this many states.", metavar="STATES"
        ),
    ] = None,
    max_qod_s: Annotated[
        float | None,
        typer.Option(
            "--max-qod-s", help="Shortest path whose outage runs last at most this many seconds.", metavar="S"
        ),
    ] = None,
    max_outage_s: Annotated[
        float | None,
        typer.Option("--max-outage-s", help="Shortest path with at most this much outage time, s.", metavar="S"),
    ] = None,
    max_outage_m: Annotated[
        float | None,
        typer.Option("--max-outage-m", help="Shortest path with at most this much outage distance, m.", metavar="M"),
    ] = None,
    max_qor_pct: Annotated[
        float | None,
        typer.Option(
            "--max-qor-pct", help="Shortest path (on the length-outage front) with QOR at most this, %.", metavar="PCT"
        ),
    ] = None,
    max_memory: MaxMemoryOption = None,
    timeout: TimeoutOption = None,
    quiet: QuietOption = False,
) -> None:
    """Plan one quality-aware flight and print its metrics.

    With a --max-* bound the flight is the shortest one that meets it.
    """
    from .. import export

    json_file = check_output(json_file, (".json",), "--json", allow_stdout=True)
    png_file = check_output(png_file, FIGURE_SUFFIXES, "--png")
    export_file = check_output(export_file, export.suffixes(), "--export", allow_stdout=True)
    fmt = export.format_of(export_file) if export_file is not None and str(export_file) != "-" else None
    if export_file is not None and fmt is None:
        raise InvalidInputError("--export to standard output needs a format; use skyroute export --format.")
    options = export_options(firmware, takeoff, land)
    if smooth and export_file is None:
        raise InvalidInputError("--smooth shapes the exported waypoints; give --export FILE too.")
    qm = with_frame(
        QualityMap.load(map_file, threshold_db=threshold, resolution_m=resolution, band=band, nodata=nodata),
        anchor,
        crs,
    )
    if export_file is not None:
        qm.require_frame("--export")
    src = cell_arg(qm, source, cells, "source", geo)
    dst = cell_arg(qm, destination, cells, "destination", geo)
    console = console_for(json_file, export_file)
    if qm.metadata.get("nodata_cells"):
        console.print(f"{map_file}: {qm.metadata['nodata_cells']:,} no-data cells taken as outage")
    budget, progress = search_budget(max_memory, timeout, console, quiet)
    with progress:
        t = plan_flight(
            qm,
            src,
            dst,
            budget=budget,
            alpha=alpha,
            algorithm=algorithm,
            model=model,
            corner_cutting=not no_corner_cutting,
            speed_mps=speed,
            max_qod=max_qod,
            max_qod_s=max_qod_s,
            max_outage_s=max_outage_s,
            max_outage_m=max_outage_m,
            max_qor_pct=max_qor_pct,
        )
    bound = next(
        (
            f"{flag} {value:g}"
            for flag, value in (
                ("--max-qod", max_qod),
                ("--max-qod-s", max_qod_s),
                ("--max-outage-s", max_outage_s),
                ("--max-outage-m", max_outage_m),
                ("--max-qor-pct", max_qor_pct),
            )
            if value is not None
        ),
        None,
    )
    console.print(summary_table(t, f"skyroute plan: {map_file.name}"))
    if json_file is not None:
        doc = export.flight_document(qm, t, source=str(map_file))
        write_text(json_file, json.dumps(doc, indent=2) + "\n")
    if export_file is not None:
        flight = export.build_flight(export.plan_of(qm, t), qm=qm, smooth=smooth, alt_m=alt_m)
        export.write(flight, export_file, fmt, options)
        report_flight(console, flight, export_file)
    if png_file is not None:
        from ..plot import alpha_label, plot_paths, save_figure

        title = f"shortest path with {bound}" if bound else f"{t.model} {t.algorithm}, alpha = {alpha_label(t.alpha)}"
        save_figure(plot_paths(qm, [t], title=title), png_file)
