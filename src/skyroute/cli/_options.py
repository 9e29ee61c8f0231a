"""Options and helpers that several commands share, declared once.

Each option is an ``Annotated`` type that a command puts in its signature;
the help text, the flag and the metavar live here, so that ``--speed`` or
``--from`` read the same in every command.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
import typer.core

from .. import export  # the formats' registry, without the flight (no NumPy)
from ..config import DEFAULT_SPEED_MPS
from ..errors import InvalidInputError
from ._progress import ProgressOption as ProgressOption  # shared options live here for every command
from ._progress import QuietOption as QuietOption
from ._progress import duration_text as duration_text
from ._progress import make_console

MapArgument = Annotated[
    Path, typer.Argument(help="Map file: .npz, .npy, .csv, GeoTIFF .tif or MovingAI .map.", metavar="MAP")
]
MapOption = Annotated[
    Path, typer.Option("--map", help="Map file: .npz, .npy, .csv, GeoTIFF .tif or MovingAI .map.", metavar="FILE")
]
WorkersOption = Annotated[
    int | None,
    typer.Option(
        "--workers", help="Run the tasks on a local Dask cluster of this many processes (skyroute\\[cluster]).",
        metavar="N",
    ),
]  # fmt: skip
SchedulerOption = Annotated[
    str | None,
    typer.Option("--scheduler", help="Run the tasks on the Dask cluster of this scheduler.", metavar="ADDRESS"),
]
VerticalOption = Annotated[
    str, typer.Option("--vertical", help="Volume: any (26 moves) or column (straight climbs only).", metavar="MODE")
]
MinAltitudeOption = Annotated[
    float | None, typer.Option("--min-altitude-m", help="Volume: the lowest layer to use, m.", metavar="M")
]
MaxAltitudeOption = Annotated[
    float | None, typer.Option("--max-altitude-m", help="Volume: the highest layer to use, m.", metavar="M")
]
AltOption = Annotated[
    float | None,
    typer.Option(
        "--alt-m", help="Flight height above the take-off point for exports (default: the map's).", metavar="M"
    ),
]
FirmwareOption = Annotated[
    str, typer.Option("--firmware", help="Autopilot of a .plan: px4 or ardupilot.", metavar="NAME")
]
TakeoffOption = Annotated[bool, typer.Option("--takeoff", help="Start the mission with a take-off item.", metavar="")]
LandOption = Annotated[bool, typer.Option("--land", help="End the mission with a landing item.", metavar="")]
SmoothOption = Annotated[
    bool,
    typer.Option(
        "--smooth", help="Pull the string: fewer, straighter legs, never more outage than the grid path.", metavar=""
    ),
]
ExportFileOption = Annotated[
    Path | None,
    typer.Option("--export", help=f"Write the mission: {export.suffix_list()} (by suffix).", metavar="FILE"),
]
ExportFormatOption = Annotated[
    str | None,
    typer.Option("--format", help=f"{export.suffix_list(names=True)} (default: from the suffix).", metavar="FORMAT"),
]
SpeedOption = Annotated[float, typer.Option("--speed", help="Flight speed for the time metrics, m/s.", metavar="M/S")]
ScenarioOption = Annotated[
    str,
    typer.Option(
        "--scenario", help="A shipped scenario (skyroute scenario list) or a .toml file.", metavar="NAME|FILE"
    ),
]

DEFAULT_SPEED = DEFAULT_SPEED_MPS


def _no_value_column(option):
    # A flag takes no value: its help row shows none (Typer would write "<bool>").
    if option is not None:
        option.metavar = ""
    return option


#: Where :func:`help_panels` keeps a command's panels, on the command's function.
_PANELS_ATTRIBUTE = "skyroute_help_panels"


def help_panels(panels: dict[str, tuple[str, ...]]):
    """Decorator: group a command's options in these ``--help`` panels (typer's ``rich_help_panel``), in order.

    `panels` maps each panel's title to the parameter names of its options;
    :class:`Command` checks that every name is an option of the command and
    lists the panels in the order given.
    """

    def mark(command):
        setattr(command, _PANELS_ATTRIBUTE, panels)
        return command

    return mark


class Command(typer.core.TyperCommand):
    """A command whose ``--help`` row, like every flag's, shows no value to type, its options in panels."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        panels: dict[str, tuple[str, ...]] = getattr(self.callback, _PANELS_ATTRIBUTE, {})
        where = {name: panel for panel, names in panels.items() for name in names}
        options = [p for p in self.params if p.param_type_name == "option"]
        unknown = set(where) - {p.name for p in options}
        if unknown:
            raise TypeError(f"{self.name}: help panels name no option {', '.join(sorted(unknown))}")
        order = list(panels)
        for p in options:
            if p.name in where:
                p.rich_help_panel = where[p.name]  # type: ignore[attr-defined]
        # Typer lists the panels in the order of their first option: the order `panels` gives.
        arguments = [p for p in self.params if p not in options]
        self.params = arguments + sorted(
            options, key=lambda p: order.index(where[p.name]) if p.name in where else len(order)
        )

    def get_help_option(self, ctx):
        return _no_value_column(super().get_help_option(ctx))


class Group(typer.core.TyperGroup):
    """A command group whose ``--help`` row shows no value to type."""

    def get_help_option(self, ctx):
        return _no_value_column(super().get_help_option(ctx))


MaxMemoryOption = Annotated[
    str | None,
    typer.Option(
        "--max-memory",
        help="Memory the label search may take, e.g. 2G or 500M (default: half the available memory).",
        metavar="SIZE",
    ),
]
TimeoutOption = Annotated[
    float | None, typer.Option("--timeout", help="Stop with a message after this many seconds.", metavar="S")
]

_SIZE_UNITS = {
    "": 1,
    "B": 1,
    "K": 2**10,
    "KB": 2**10,
    "KIB": 2**10,
    "M": 2**20,
    "MB": 2**20,
    "MIB": 2**20,
    "G": 2**30,
    "GB": 2**30,
    "GIB": 2**30,
    "T": 2**40,
    "TB": 2**40,
    "TIB": 2**40,
}


def parse_size(text: str | None, option: str = "--max-memory") -> float | None:
    """Bytes of a size such as ``2G``, ``500M`` or ``1.5GiB`` (binary units); None stays None."""
    if text is None:
        return None
    raw = text.strip().upper().replace(" ", "")
    number = raw.rstrip("BKMGTI")
    unit = raw[len(number) :]
    try:
        value = float(number) * _SIZE_UNITS[unit]
    except (KeyError, ValueError):
        raise InvalidInputError(f"{option} takes a size such as 2G or 500M, got {text!r}.") from None
    if not value > 0:
        raise InvalidInputError(f"{option} must be a positive size, got {text!r}.")
    return value


def search_budget(max_memory: str | None, timeout: float | None, progress=None):
    """The label searches' budget from the options, reporting to `progress` (a :class:`._progress.Progress`)."""
    from ..search import SearchBudget

    return SearchBudget.with_timeout(
        timeout, max_memory_bytes=parse_size(max_memory), progress=None if progress is None else progress.searching
    )


#: Suffixes of the figure outputs (matplotlib picks the format from the suffix).
FIGURE_SUFFIXES = (".png", ".svg", ".pdf")


def console_for(*outputs):
    """A Rich console on standard output, or on standard error when an output is ``-`` (standard output)."""
    from .._atomic import STDOUT

    return make_console(stderr=any(o is not None and str(o) == STDOUT for o in outputs))


def load_scenario(name: str):
    """The scenario named on the command line: a shipped one by name, or a TOML file."""
    from ..radio import Scenario

    if name.lower().endswith(".toml"):
        return Scenario.from_toml(Path(name))
    return Scenario.packaged(name)


def altitude_triples(argv: list[str]) -> list[str]:
    """`argv` with each ``--from X Y H`` / ``--to X Y H`` written as ``--from X Y --from-alt H``.

    A Typer option takes a fixed number of values; a volume's endpoints take a
    third, so three numbers after ``--from`` or ``--to`` carry the altitude.
    """
    out: list[str] = []
    i = 0
    while i < len(argv):
        token = argv[i]
        if token == "--":
            return out + argv[i:]
        out.append(token)
        if token in ("--from", "--to") and len(argv) > i + 3 and all(_is_number(t) for t in argv[i + 1 : i + 4]):
            out += [argv[i + 1], argv[i + 2], f"{token}-alt", argv[i + 3]]
            i += 4
        else:
            i += 1
    return out


def _is_number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def frame_of(anchor: tuple[float, float] | None, crs: str | None):
    """The geo frame that ``--anchor`` or ``--crs`` give; None when neither is given."""
    from ..geo import GeoFrame

    if anchor is not None and crs is not None:
        raise InvalidInputError("--anchor and --crs both give the geo frame; give one.")
    if anchor is not None:
        return GeoFrame.at(*anchor)
    if crs is not None:
        return GeoFrame.of_crs(crs)
    return None


def export_options(firmware: str, takeoff: bool, land: bool):
    from ..export import ExportOptions

    return ExportOptions(firmware=firmware.lower(), takeoff=takeoff, land=land)


def _heights(flight) -> str:
    if flight.height_m is not None:
        return f"{flight.height_m:g} m"
    return f"{flight.alt_m.min():g} to {flight.alt_m.max():g} m"


def report_flight(console, flight, path, notes=()) -> None:
    """One line on an exported flight: states -> waypoints, metres saved, outage; then each of `notes`."""
    how = "smoothed" if flight.smoothed else "turns only"
    console.print(
        f"{path}: {flight.states} states -> {flight.n_waypoints} waypoints ({how}), {flight.length_m:.1f} m "
        f"({flight.saved_m:.1f} m saved), {flight.outage_m:.1f} m in outage, at {_heights(flight)}",
        soft_wrap=True,
    )
    for note in notes:
        console.print(f"{path}: {note}", soft_wrap=True)
