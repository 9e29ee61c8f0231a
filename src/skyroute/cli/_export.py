"""``skyroute export``: a planned flight as a mission a ground station opens."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ._options import (
    AltOption,
    AnchorOption,
    CrsOption,
    FirmwareOption,
    LandOption,
    SmoothOption,
    TakeoffOption,
    console_for,
    export_options,
    frame_of,
    report_flight,
)


def export_command(
    flight_file: Annotated[Path, typer.Argument(help="A flight written by skyroute plan --json.", metavar="FLIGHT")],
    out: Annotated[Path, typer.Option("--out", help="The mission file; - for standard output.", metavar="FILE")],
    fmt: Annotated[
        str | None,
        typer.Option("--format", help="plan, wpl, geojson, kml or csv (default: from the suffix).", metavar="FORMAT"),
    ] = None,
    map_file: Annotated[
        Path | None, typer.Option("--map", help="The map planned on (needed by --smooth).", metavar="MAP")
    ] = None,
    smooth: SmoothOption = False,
    alt_m: AltOption = None,
    anchor: AnchorOption = None,
    crs: CrsOption = None,
    firmware: FirmwareOption = "px4",
    takeoff: TakeoffOption = False,
    land: LandOption = False,
) -> None:
    """Write a planned flight as a QGroundControl .plan, MAVLink WPL, GeoJSON, KML or CSV."""
    import dataclasses

    from .. import export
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
    qm = QualityMap.load(map_file) if map_file is not None else None
    frame = frame_of(anchor, crs)
    if frame is not None:
        plan = dataclasses.replace(plan, frame=frame)
    flight = export.build_flight(plan, qm=qm, smooth=smooth, alt_m=alt_m)
    export.write(flight, checked, name, options)
    report_flight(console_for(checked), flight, checked)
