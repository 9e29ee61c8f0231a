"""``skyroute plan``: one flight on a map file."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from .._atomic import check_output, write_text
from ..errors import InvalidInputError
from ._options import (
    DEFAULT_SPEED,
    FIGURE_SUFFIXES,
    AltOption,
    AnchorOption,
    CellsOption,
    CrsOption,
    FirmwareOption,
    FromAltOption,
    FromOption,
    GeoOption,
    LandOption,
    MapArgument,
    MaxAltitudeOption,
    MaxMemoryOption,
    MinAltitudeOption,
    ProgressOption,
    QuietOption,
    SmoothOption,
    SpeedOption,
    TakeoffOption,
    TimeoutOption,
    ToAltOption,
    ToOption,
    VerticalOption,
    cell_arg,
    console_for,
    export_options,
    frame_of,
    help_panels,
    report_flight,
    search_budget,
    volume_cell_arg,
    with_frame,
)
from ._progress import Progress, plural

if TYPE_CHECKING:
    from ..export import ExportOptions
    from ..metrics import Trajectory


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
        ("max QOD", plural(t.max_qod, "state")),
        ("outage", f"{t.outage_m:.1f} m = {t.outage_s:.1f} s"),
        ("longest outage", f"{t.max_qod_s:.1f} s"),
        ("flight time", f"{t.flight_s:.1f} s at {t.speed_mps:g} m/s"),
        ("model cost", f"{t.cost:.3f}"),
        ("nodes expanded", str(t.expanded)),
    ]
    if t.cells.shape[1] == 3:
        rows[4:4] = [("climb / descent", f"{t.climb_m:.1f} m / {t.descent_m:.1f} m")]
    if t.handovers is not None:
        rows.append(("handovers", f"{t.handovers} ({t.handover_rate_per_km:.2f} per km)"))
    if t.expected_outage_m is not None:
        rows.append(("expected outage", f"{t.expected_outage_m:.1f} m = {t.expected_outage_s:.1f} s"))
    for name, value in rows:
        table.add_row(name, value)
    return table


@dataclass(frozen=True)
class _Outputs:
    """The files ``skyroute plan`` writes, checked before it plans."""

    json_file: Path | None
    png_file: Path | None
    export_file: Path | None
    fmt: str | None
    options: ExportOptions
    smooth: bool
    alt_m: float | None

    @classmethod
    def check(cls, json_file, png_file, export_file, firmware, takeoff, land, smooth, alt_m) -> _Outputs:
        from .. import export

        json_file = check_output(json_file, (".json",), "--json", allow_stdout=True)
        png_file = check_output(png_file, FIGURE_SUFFIXES, "--png")
        export_file = check_output(export_file, export.suffixes(), "--export", allow_stdout=True)
        fmt = export.format_of(export_file) if export_file is not None and str(export_file) != "-" else None
        if export_file is not None and fmt is None:
            raise InvalidInputError("--export to standard output needs a format; use skyroute export --format.")
        if smooth and export_file is None:
            raise InvalidInputError("--smooth shapes the exported waypoints; give --export FILE too.")
        return cls(json_file, png_file, export_file, fmt, export_options(firmware, takeoff, land), smooth, alt_m)

    def write(self, grid, t: Trajectory, map_file: Path, console) -> None:
        """The plan document and the exported flight of `t` on `grid` (a map or a volume)."""
        from .. import export
        from ..qmap import QualityMap

        if self.json_file is not None:
            doc = export.flight_document(grid, t, source=str(map_file))
            write_text(self.json_file, json.dumps(doc, indent=2) + "\n")
        if self.export_file is not None:
            qm = grid if isinstance(grid, QualityMap) else None
            flight = export.build_flight(export.plan_of(grid, t), qm=qm, smooth=self.smooth, alt_m=self.alt_m)
            export.write(flight, self.export_file, self.fmt, self.options)
            report_flight(console, flight, self.export_file)


def _plan_volume(
    path, source, destination, as_cells, from_alt, to_alt, alpha, algorithm, speed, outputs: _Outputs, frame, shown,
    *, sigma_db, **costs,
) -> None:  # fmt: skip
    """``skyroute plan`` on a QualityVolume file."""
    import dataclasses

    from ..planning import plan as plan_flight
    from ..qmap import outage_probability, require_frame
    from ..volume import QualityVolume

    qv = QualityVolume.load(path)
    if frame is not None:
        qv = dataclasses.replace(qv, frame=frame)
    if outputs.export_file is not None:
        require_frame(qv.frame, "--export")
    if sigma_db is not None:
        if qv.sinr_db is None or qv.threshold_db is None:
            raise InvalidInputError(f"--sigma-db needs a volume of SINR values, and {path} holds only outage.")
        p = outage_probability(qv.sinr_db, qv.threshold_db, sigma_db)
        qv = dataclasses.replace(qv, outage_probability=p)
    src = volume_cell_arg(qv, source, from_alt, as_cells, "source")
    dst = volume_cell_arg(qv, destination, to_alt, as_cells, "destination")
    console = console_for(outputs.json_file, outputs.export_file)
    with Progress("skyroute plan", **shown) as progress:
        progress.update("planning")
        t = plan_flight(qv, src, dst, alpha=alpha, algorithm=algorithm, speed_mps=speed, **costs)
    console.print(summary_table(t, f"skyroute plan: {path.name}"))
    outputs.write(qv, t, path, console)
    if outputs.png_file is not None:
        from ..plot import plot_volume_path, save_figure

        save_figure(plot_volume_path(qv, t), outputs.png_file)
        console.print(f"wrote {outputs.png_file}: the flight over the volume's layers")


@help_panels(
    {
        "Map": ("threshold", "resolution", "band", "nodata", "anchor", "crs"),
        "Endpoints": ("source", "destination", "cells", "geo", "from_alt", "to_alt"),
        "Cost model": ("alpha", "algorithm", "model", "no_corner_cutting", "speed"),
        "Bounds": ("max_qod", "max_qod_s", "max_outage_s", "max_outage_m", "max_qor_pct"),
        "3-D": ("climb_cost", "descent_cost", "handover_cost", "vertical", "min_altitude", "max_altitude"),
        "Soft outage": ("sigma_db",),
        "Output": ("json_file", "png_file", "quiet", "show_progress"),
        "Export": ("export_file", "smooth", "alt_m", "firmware", "takeoff", "land"),
        "Limits": ("max_memory", "timeout"),
    }
)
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
    show_progress: ProgressOption = False,
    from_alt: FromAltOption = None,
    to_alt: ToAltOption = None,
    climb_cost: Annotated[
        float, typer.Option("--climb-cost", help="Volume: metres of cost per metre climbed.", metavar="X")
    ] = 0.0,
    descent_cost: Annotated[
        float, typer.Option("--descent-cost", help="Volume: metres of cost per metre descended.", metavar="X")
    ] = 0.0,
    handover_cost: Annotated[
        float, typer.Option("--handover-cost", help="Volume: metres of cost per change of serving cell.", metavar="M")
    ] = 0.0,
    vertical: VerticalOption = "any",
    min_altitude: MinAltitudeOption = None,
    max_altitude: MaxAltitudeOption = None,
    sigma_db: Annotated[
        float | None,
        typer.Option(
            "--sigma-db",
            help="Soft outage: charge each cell's outage probability under this shadow fading, dB.",
            metavar="DB",
        ),
    ] = None,
) -> None:
    """Plan one quality-aware flight and print its metrics.

    With a --max-* bound the flight is the shortest one that meets it. On a
    volume (skyroute map --heights) the endpoints take their altitude: --from X Y H.
    """
    from ..planning import plan as plan_flight
    from ..qmap import QualityMap
    from ..volume import is_volume_file

    outputs = _Outputs.check(json_file, png_file, export_file, firmware, takeoff, land, smooth, alt_m)
    if is_volume_file(map_file):
        _plan_volume(
            map_file, source, destination, cells, from_alt, to_alt, alpha, algorithm, speed, outputs,
            frame_of(anchor, crs), {"quiet": quiet, "lines": show_progress}, climb_cost=climb_cost,
            descent_cost=descent_cost, handover_cost=handover_cost, vertical=vertical, min_altitude_m=min_altitude,
            max_altitude_m=max_altitude, sigma_db=sigma_db,
        )  # fmt: skip
        return
    if from_alt is not None or to_alt is not None:
        raise InvalidInputError(f"{map_file} is a map of one height; an altitude for --from and --to needs a volume.")
    qm = with_frame(
        QualityMap.load(map_file, threshold_db=threshold, resolution_m=resolution, band=band, nodata=nodata),
        anchor,
        crs,
    )
    if sigma_db is not None:
        if qm.sinr_db is None:
            raise InvalidInputError(f"--sigma-db needs a map of SINR values, and {map_file} holds only outage.")
        qm = QualityMap.from_sinr(
            qm.sinr_db, qm.resolution_m, qm.threshold_db or -3.0, qm.origin_m, qm.metadata, qm.frame,
            sigma_db=sigma_db,
        )  # fmt: skip
    if outputs.export_file is not None:
        qm.require_frame("--export")
    src = cell_arg(qm, source, cells, "source", geo)
    dst = cell_arg(qm, destination, cells, "destination", geo)
    console = console_for(outputs.json_file, outputs.export_file)
    if qm.metadata.get("nodata_cells"):
        console.print(f"{map_file}: {qm.metadata['nodata_cells']:,} no-data cells taken as outage")
    with Progress("skyroute plan", quiet=quiet, lines=show_progress) as progress:
        progress.update("planning")
        budget = search_budget(max_memory, timeout, progress)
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
    outputs.write(qm, t, map_file, console)
    if outputs.png_file is not None:
        from ..plot import alpha_label, plot_paths, save_figure

        title = f"shortest path with {bound}" if bound else f"{t.model} {t.algorithm}, alpha = {alpha_label(t.alpha)}"
        save_figure(plot_paths(qm, [t], title=title), outputs.png_file)
        console.print(f"wrote {outputs.png_file}: the map with the path")
