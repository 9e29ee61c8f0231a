"""``skyroute export``: a planned flight as a mission a ground station opens."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from .. import export
from ._mapoptions import GRID, GridOptions, with_options
from ._options import (
    AltOption,
    ExportFormatOption,
    FirmwareOption,
    LandOption,
    SmoothOption,
    TakeoffOption,
    console_for,
    export_options,
    report_flight,
)

#: The library's names of the options of `export`, said as their flags in a refusal.
EXPORT_FLAGS = {"smooth": "--smooth", "alt_m": "--alt-m", "qm": "--map", "fmt": "--format", "firmware": "--firmware"}


@with_options(grid=GRID, flags=EXPORT_FLAGS)
def export_command(
    flight_file: Annotated[Path, typer.Argument(help="A flight written by skyroute plan --json.", metavar="FLIGHT")],
    out: Annotated[Path, typer.Option("--out", help="The mission file; - for standard output.", metavar="FILE")],
    grid: GridOptions,
    fmt: ExportFormatOption = None,
    map_file: Annotated[
        Path | None, typer.Option("--map", help="The map planned on (needed by --smooth).", metavar="MAP")
    ] = None,
    smooth: SmoothOption = False,
    alt_m: AltOption = None,
    firmware: FirmwareOption = "px4",
    takeoff: TakeoffOption = False,
    land: LandOption = False,
) -> None:
    """Write a planned flight as a mission file: a format of skyroute.export.FORMATS, chosen by --format or the suffix.

    --anchor or --crs gives the flight (and the map) a geo frame; the map options read --map as skyroute plan does.
    """
    import dataclasses

    from .._atomic import check_output
    from ..errors import InvalidInputError
    from ..qmap import QualityMap

    checked = check_output(out, export.suffixes(), "--out", allow_stdout=True)
    assert checked is not None
    if str(checked) == "-" and fmt is None:
        raise InvalidInputError("writing to standard output needs --format.")
    name = export.format_of(checked, fmt)
    options = export_options(firmware, takeoff, land)
    plan = export.read_flight_document(flight_file)
    frame = grid.frame()
    if map_file is None:
        given = [f.flag for f in GRID.flags if f.name not in ("anchor", "crs") and getattr(grid, f.name) is not None]
        if given:
            raise InvalidInputError(f"{given[0]} reads the map file; give it with --map.")
    g = grid.load(map_file) if map_file is not None else None
    if g is not None and not isinstance(g, QualityMap):
        raise InvalidInputError(f"{map_file} is a volume; --map gives the map of one height that --smooth shapes on.")
    if frame is not None:
        plan = dataclasses.replace(plan, frame=frame)
    flight = export.build_flight(plan, qm=g, smooth=smooth, alt_m=alt_m)
    export.write(flight, checked, name, options)
    report_flight(console_for(checked), flight, checked, export.notes(flight, name, options))
