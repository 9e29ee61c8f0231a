"""Options and helpers that several commands share, declared once.

Each option is an ``Annotated`` type that a command puts in its signature;
the help text, the flag and the metavar live here, so that ``--speed`` or
``--from`` read the same in every command.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ..metrics import DEFAULT_SPEED_MPS
from ..qmap import QualityMap

MapArgument = Annotated[Path, typer.Argument(help="Map file: .npz, .npy, .csv or MovingAI .map.", metavar="MAP")]
MapOption = Annotated[Path, typer.Option("--map", help="Map file: .npz, .npy, .csv or MovingAI .map.", metavar="FILE")]
FromOption = Annotated[
    tuple[float, float],
    typer.Option("--from", help="Source x y in metres of the map frame (cells i j with --cells).", metavar="X Y"),
]
ToOption = Annotated[
    tuple[float, float],
    typer.Option("--to", help="Destination x y in metres of the map frame (cells i j with --cells).", metavar="X Y"),
]
CellsOption = Annotated[bool, typer.Option("--cells", help="Read --from and --to as cell indices i j.")]
SpeedOption = Annotated[float, typer.Option("--speed", help="Flight speed for the time metrics, m/s.", metavar="M/S")]
ScenarioOption = Annotated[
    str,
    typer.Option(
        "--scenario", help="A shipped scenario (skyroute scenario list) or a .toml file.", metavar="NAME|FILE"
    ),
]

DEFAULT_SPEED = DEFAULT_SPEED_MPS

#: Suffixes of the figure outputs (matplotlib picks the format from the suffix).
FIGURE_SUFFIXES = (".png", ".svg", ".pdf")


def console_for(*outputs):
    """A Rich console on standard output, or on standard error when an output is ``-`` (standard output)."""
    from rich.console import Console

    from .._atomic import STDOUT

    return Console(stderr=any(o is not None and str(o) == STDOUT for o in outputs))


def load_scenario(name: str):
    """The scenario named on the command line: a shipped one by name, or a TOML file."""
    from ..radio import Scenario

    if name.lower().endswith(".toml"):
        return Scenario.from_toml(Path(name))
    return Scenario.packaged(name)


def cell_arg(qm: QualityMap, values: tuple[float, float], as_cells: bool, name: str) -> tuple[int, int]:
    """The cell of a ``--from`` / ``--to`` value: metres of the map frame, or cells with ``--cells``."""
    if as_cells:
        return qm.check_cell(values, name)
    return qm.cell_of(*values)
