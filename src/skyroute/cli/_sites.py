"""``skyroute sites``: sites files for ``[network] layout = "sites"``, from a scenario or from OpenCelliD."""

from __future__ import annotations

from contextlib import nullcontext
from pathlib import Path
from typing import Annotated

import typer

from ._options import Command, Group, ScenarioOption, load_scenario
from ._progress import plural

sites_app = typer.Typer(
    cls=Group,
    help='Sites files (one row per cell) for \\[network] layout = "sites": write a scenario\'s, or import OpenCelliD.',
    no_args_is_help=True,
)

_OUT = Annotated[Path, typer.Option("--out", help="The sites CSV to write.", metavar="FILE")]


@sites_app.command("export", cls=Command)
def export_sites_command(out: _OUT, scenario: ScenarioOption = "paper") -> None:
    """Write the cells of a scenario's network as a sites file to edit (positions in metres, x_m and y_m)."""
    from .._atomic import check_output
    from ..radio.sites import network_cells, write_sites

    target = check_output(out, (".csv",), "--out")
    assert target is not None
    cells = network_cells(load_scenario(scenario))
    write_sites(target, cells)
    typer.echo(f"{target}: {plural(cells.n_cells, 'cell')} at {plural(len(cells.site_names), 'site')}")


@sites_app.command("from-opencellid", cls=Command)
def from_opencellid_command(
    source: Annotated[Path, typer.Argument(help="An OpenCelliD export (cell_towers.csv).", metavar="FILE")],
    box: Annotated[
        tuple[float, float, float, float],
        typer.Option("--bbox", help="Keep the cells inside this box, degrees.", metavar="SOUTH WEST NORTH EAST"),
    ],
    out: _OUT,
    radio: Annotated[
        str,
        typer.Option(
            "--radio", help="Technologies to keep, comma-separated (GSM, UMTS, CDMA, LTE, NR).", metavar="LIST"
        ),
    ] = "LTE,NR",
    height: Annotated[float, typer.Option("--height-m", help="Antenna height of every cell, m.", metavar="M")] = 25.0,
    tilt: Annotated[
        float, typer.Option("--electrical-tilt-deg", help="Electrical tilt of every cell, degrees.", metavar="DEG")
    ] = 6.0,
    power: Annotated[
        float, typer.Option("--tx-power-dbm", help="Transmit power of every cell, dBm.", metavar="DBM")
    ] = 46.0,
    radius: Annotated[
        float, typer.Option("--site-radius-m", help="Non-LTE cells this close form one site, m.", metavar="M")
    ] = 50.0,
) -> None:
    """Group OpenCelliD cells into sites and write a sites file, stating what it assumed."""
    from .._atomic import check_output
    from ..radio.opencellid import CellAssumptions, from_opencellid

    target = check_output(out, (".csv",), "--out")
    assert target is not None
    assumptions = CellAssumptions(height_m=height, electrical_tilt_deg=tilt, tx_power_dbm=power, site_radius_m=radius)
    radios = tuple(r.strip() for r in radio.split(",") if r.strip())
    from rich.console import Console

    console = Console(stderr=True)
    with console.status(f"importing {source}", spinner="dots") if console.is_terminal else nullcontext():
        report = from_opencellid(source, target, box, radios=radios, assumptions=assumptions)
    notes = [report.left_out_text(radios)] if report.left_out else []
    if report.skipped:
        notes.append(f"{plural(report.skipped, 'unreadable row')} skipped")
    typer.echo(
        f"{target}: {plural(report.cells, 'cell')} at {plural(report.sites, 'site')} from "
        f"{plural(report.rows, 'row')}" + (f" ({'; '.join(notes)})" if notes else "")
    )
    typer.echo(
        f"assumed, since OpenCelliD has none of it: height {height:g} m, azimuths 360 k / n over each site's n cells, "
        f"no mechanical tilt, electrical tilt {tilt:g} deg, {power:g} dBm; positions are OpenCelliD's estimates."
    )
