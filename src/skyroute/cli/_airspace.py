"""``skyroute airspace``: no-fly zones added to a map file, and the blocked cells of a map shown."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Annotated

import typer

from ._mapoptions import GRID, GridOptions, with_options
from ._options import Command, Group, MapArgument, help_panels

airspace_app = typer.Typer(
    cls=Group,
    help="No-fly zones: block the cells of zones read from files on a map, or show what a map blocks.",
    no_args_is_help=True,
)

#: The outputs `airspace add` writes: the one map format that keeps the zones with the cells they block.
_OUT_SUFFIXES = (".npz",)


@airspace_app.command("add", cls=Command)
@help_panels({"Zones": ("zone_paths", "out"), "Map": GRID.params})
@with_options(grid=GRID)
def add_command(
    map_file: MapArgument,
    grid: GridOptions,
    zone_paths: Annotated[
        list[Path],
        typer.Option(
            "--zones",
            help="Zones file: GeoJSON, ED-269 (UASZoneList), GeoPackage or Shapefile. Repeatable.",
            metavar="FILE",
        ),
    ],
    out: Annotated[
        Path, typer.Option("--out", help="The map with the zones' cells blocked, .npz (may be MAP).", metavar="FILE")
    ],
) -> None:
    """Block the cells each zone touches on MAP (between its floor and ceiling) and write the map to --out.

    The map needs a geo frame (its own, --anchor or --crs); a zone above sea level needs --ground-amsl-m.
    """
    from .._atomic import check_output
    from ..qmap import save_grid
    from ._progress import make_console

    checked = check_output(out, _OUT_SUFFIXES, "--out")
    assert checked is not None
    zones = grid.zones()
    airspace = zones.read(tuple(zone_paths))  # every zones file read before the map
    g = dataclasses.replace(grid, zone_files=None, ground_amsl_m=None).load(map_file)  # the zones once, below
    console = make_console()
    g = zones.on(g, airspace, console)
    save_grid(g, checked)
    blocked = 0 if g.blocked is None else int(g.blocked.sum())
    console.print(f"wrote {checked}: {blocked:,} of {g.outage.size:,} cells blocked")


@airspace_app.command("show", cls=Command)
@help_panels({"Map": GRID.params})
@with_options(grid=GRID)
def show_command(map_file: MapArgument, grid: GridOptions) -> None:
    """Print the zones and other obstacles of MAP: the cells each blocks, its area, floor and ceiling."""
    from rich.table import Table

    from ._progress import make_console

    g = grid.load(map_file)
    console = make_console()
    if g.obstacles is None or not g.obstacles.items:
        console.print(f"{map_file}: no blocked cells.")
        return
    cell_m2 = g.resolution_m**2
    table = Table(title=f"{map_file}: blocked cells")
    for col, justify in (
        ("obstacle", "left"),
        ("kind", "left"),
        ("cells", "right"),
        ("ground area", "right"),
        ("zone area", "right"),
        ("floor", "right"),
        ("ceiling", "right"),
        ("reason", "left"),
    ):
        table.add_column(col, justify=justify)  # type: ignore[arg-type]
    for ob in g.obstacles.items:
        ground = ob.cells if ob.cells.ndim == 2 else ob.cells.any(axis=2)
        info = ob.info
        table.add_row(
            ob.name, ob.kind, f"{ob.n_cells:,}", _area(int(ground.sum()) * cell_m2), _area(info.get("area_m2")),
            _height(info, "lower_m", "ground"), _height(info, "upper_m", "none"), str(info.get("reason") or ""),
        )  # fmt: skip
    console.print(table)
    share = 100.0 * g.obstacles.n_blocked / g.outage.size
    console.print(f"{g.obstacles.n_blocked:,} of {g.outage.size:,} cells blocked ({share:.1f} %)")


def _area(m2) -> str:
    """An area as a table shows it: m² below a hectare, then km²."""
    if m2 is None:
        return ""
    m2 = float(m2)
    return f"{m2:,.0f} m²" if m2 < 1e4 else f"{m2 / 1e6:,.3f} km²"


def _height(info: dict, key: str, none: str) -> str:
    """A zone's floor or ceiling above the ground, or what no limit means; empty for an obstacle without limits."""
    if key not in info:
        return ""
    value = info[key]
    return none if value is None else f"{float(value):g} m AGL"
