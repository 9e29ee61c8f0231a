"""The options of a command that reads a map file, declared once: the map, the endpoints, the rules, the bounds.

A command takes a group by naming it in :func:`with_options` and putting one
parameter of the group's type in its signature::

    @with_options(grid=GRID, ends=ENDPOINTS, rules=RULES)
    def pareto_command(map_file: MapArgument, grid: GridOptions, ends: Endpoints, rules: FlightRules, ...):
        g = grid.load(map_file)
        src, dst = ends.on(g)

The decorator puts every option of each group in the command's signature
(Typer reads it), and hands the command one value a group: the map options
(:class:`GridOptions`, whose `load` is :func:`skyroute.qmap.load_grid`), the
endpoints (:class:`Endpoints`), a :class:`~skyroute.rules.FlightRules` and a
:class:`~skyroute.rules.Bounds`, each built and checked once, here. The rules'
and the bounds' flags, help texts and defaults come from their registries
(`skyroute.rules.RULES`, `BOUNDS`): a new rule there is a new option of every
command that takes the group.

The library names its parameters in its messages (``max_qod``,
``threshold_db``), never a flag; a command with groups says them as its flags
(``--max-qod``, ``--threshold``) when it prints a refusal (:func:`say_flags`).
"""

from __future__ import annotations

import functools
import inspect
import re
import typing
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

import typer

from .. import rules as _rules
from ..errors import InvalidInputError, SkyrouteError

__all__ = [
    "BOUNDS",
    "ENDPOINTS",
    "GRID",
    "ZONES",
    "RULES",
    "Endpoints",
    "Flag",
    "GridOptions",
    "OptionGroup",
    "Zones",
    "say_flags",
    "with_options",
]


@dataclass(frozen=True)
class Flag:
    """One option: its parameter name, flag, type, default, help and metavar, and the library name it gives."""

    param: str
    flag: str
    type: Any
    default: Any
    help: str
    metavar: str
    name: str  # the library's name of what it sets (a parameter, or a field of FlightRules / Bounds)

    def parameter(self, panel: str) -> inspect.Parameter:
        option = typer.Option(self.flag, help=self.help, metavar=self.metavar, rich_help_panel=panel)
        return inspect.Parameter(
            self.param, inspect.Parameter.KEYWORD_ONLY, default=self.default, annotation=Annotated[self.type, option]
        )


@dataclass(frozen=True)
class OptionGroup:
    """Options that travel together, and the one value they make (`build`, from the values by parameter name)."""

    panel: str
    flags: tuple[Flag, ...]
    build: Callable[[dict[str, Any]], Any]
    together: str | None = None  # the library's name of these options at once ("max_*")

    @property
    def params(self) -> tuple[str, ...]:
        """The command's parameter names of these options, in order (for a ``--help`` panel)."""
        return tuple(f.param for f in self.flags)

    def names(self, values: dict[str, Any]) -> dict[str, str]:
        """The library's names of these options, and the flag of each (for :func:`say_flags`)."""
        said = {f.name: f.flag for f in self.flags}
        given = [f.flag for f in self.flags if values.get(f.param) not in (None, f.default)]
        if self.together is not None and given:  # "max_*" says the bounds given
            said[self.together] = " and ".join(given)
        return said


# -- No-fly zones (skyroute.airspace), on the map file or on a computed map ------------------------------


@dataclass(frozen=True)
class Zones:
    """``--no-fly`` files and ``--ground-amsl-m``: zones to block on a map (:mod:`skyroute.airspace`)."""

    files: tuple[Path, ...] = ()
    ground_amsl_m: float | None = None

    def read(self, more: tuple[Path, ...] = ()):
        """The zones of the files (and `more`), or None when none is given; ``--ground-amsl-m`` needs zones."""
        files = tuple(self.files) + tuple(more)
        if not files:
            if self.ground_amsl_m is not None:
                raise InvalidInputError(
                    "ground_amsl_m places the AMSL limits of no-fly zones; give it with zone_files."
                )
            return None
        from ..airspace import Airspace, read

        return sum((read(f) for f in files), Airspace(()))

    def on(self, grid, airspace=None, console=None):
        """`grid` with the zones blocked (`airspace`, else :meth:`read`'s), its report printed (standard error)."""
        from ..airspace import apply

        airspace = self.read() if airspace is None else airspace
        if airspace is None:
            return grid
        grid, report = apply(grid, airspace, ground_amsl_m=self.ground_amsl_m)
        console = console or _stderr()
        for line in report.lines():
            console.print(line)
        return grid


def _stderr():
    from ._progress import make_console

    return make_console(stderr=True)


# The library's name of --no-fly is `zone_files`, not a word a file name would hold: a refusal names the file,
# and `say_flags` says a library name as its flag wherever it stands.
ZONE_FLAGS = (
    Flag("zone_files", "--no-fly", list[Path] | None, None,
         "No-fly zones (GeoJSON, ED-269, GeoPackage, Shapefile) whose cells no flight enters; the map needs a geo "
         "frame. Repeatable.", "FILE", "zone_files"),
    Flag("ground_amsl_m", "--ground-amsl-m", float | None, None,
         "The ground's elevation above mean sea level, m, for zones whose limits are AMSL.", "M", "ground_amsl_m"),
)  # fmt: skip

ZONES = OptionGroup("Airspace", ZONE_FLAGS, lambda v: Zones(tuple(v["zone_files"] or ()), v["ground_amsl_m"]))


# -- The map file -------------------------------------------------------------------------------------


@dataclass(frozen=True)
class GridOptions:
    """What a command does to the map file it reads: the options of :func:`skyroute.qmap.load_grid`."""

    threshold_db: float | None = None
    resolution_m: float | None = None
    band: int | None = None
    nodata: str | None = None
    anchor: tuple[float, float] | None = None
    crs: str | None = None
    sigma_db: float | None = None
    risk: float | None = None
    zone_files: tuple[Path, ...] | None = None
    ground_amsl_m: float | None = None

    def zones(self) -> Zones:
        """The no-fly zones to block on the map (``--no-fly``, ``--ground-amsl-m``)."""
        return Zones(tuple(self.zone_files or ()), self.ground_amsl_m)

    def frame(self):
        """The geo frame that the anchor or the CRS gives; None when neither is given."""
        from ._options import frame_of

        return frame_of(self.anchor, self.crs)

    def load(self, path: Path):
        """The map or the volume in the file at `path`, with these options (:func:`skyroute.qmap.load_grid`)."""
        from ..qmap import load_grid

        zones = self.zones()
        airspace = zones.read()  # a bad zones file is refused before the map is read
        grid = load_grid(
            path, threshold_db=self.threshold_db, resolution_m=self.resolution_m, band=self.band, nodata=self.nodata,
            frame=self.frame(), sigma_db=self.sigma_db,
        )  # fmt: skip
        # A learned map planned on a quantile of its quantity instead of its outage probability.
        grid = grid if self.risk is None else grid.at_risk(self.risk)
        return zones.on(grid, airspace)


GRID = OptionGroup(
    "Map",
    (
        Flag("threshold", "--threshold", float | None, None,
             "SINR threshold in dB of a map or volume of SINR (default: the file's, else -3).", "DB", "threshold_db"),
        Flag("resolution", "--resolution", float | None, None,
             "Cell side in metres for formats without one (.npy, .csv matrix, .map; default 10, 1 for .map).", "M",
             "resolution_m"),
        Flag("band", "--band", int | None, None, "GeoTIFF band holding the SINR.", "N", "band"),
        Flag("nodata", "--nodata", str | None, None, "GeoTIFF no-data cells: outage (default) or error.", "POLICY",
             "nodata"),
        Flag("anchor", "--anchor", tuple[float, float] | None, None,
             "Geo frame: the map frame's (0, 0) m is this WGS84 point (azimuthal equidistant).", "LAT LON", "anchor"),
        Flag("crs", "--crs", str | None, None,
             "Geo frame: a projected CRS whose easting and northing are the map frame.", "CODE", "crs"),
        Flag("sigma_db", "--sigma-db", float | None, None,
             "Soft outage: charge each cell's outage probability under this shadow fading, dB.", "DB", "sigma_db"),
        Flag("risk", "--risk", float | None, None,
             "Learned map (skyroute learn): plan on the Q-quantile of its quantity, binary; 0.1 is cautious.", "Q",
             "risk"),
        *ZONE_FLAGS,
    ),
    lambda v: GridOptions(
        threshold_db=v["threshold"], resolution_m=v["resolution"], band=v["band"], nodata=v["nodata"],
        anchor=v["anchor"], crs=v["crs"], sigma_db=v["sigma_db"], risk=v["risk"],
        zone_files=tuple(v["zone_files"]) if v["zone_files"] else None, ground_amsl_m=v["ground_amsl_m"],
    ),
)  # fmt: skip


# -- The endpoints ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Endpoints:
    """``--from`` and ``--to``: metres of the map frame, cells (`cells`) or WGS84 (`geo`); on a volume, altitudes."""

    source: tuple[float, float]
    destination: tuple[float, float]
    cells: bool = False
    geo: bool = False
    from_alt: float | None = None
    to_alt: float | None = None

    def on(self, grid) -> tuple[tuple[int, ...], tuple[int, ...]]:
        """The source and destination cells on `grid`: ``(i, j)`` on a map, ``(i, j, k)`` on a volume."""
        from ..qmap import QualityMap

        if self.cells and self.geo:
            raise InvalidInputError("--cells and --geo read --from and --to in two different ways; give one.")
        if isinstance(grid, QualityMap):
            if self.from_alt is not None or self.to_alt is not None:
                raise InvalidInputError(
                    "--from-alt and --to-alt (a third value of --from and --to) need a volume; "
                    "the map is of one height."
                )
            return self._cell(grid, self.source, "source"), self._cell(grid, self.destination, "destination")
        return (
            self._volume_cell(grid, self.source, self.from_alt, "source"),
            self._volume_cell(grid, self.destination, self.to_alt, "destination"),
        )

    def _cell(self, qm, values, name: str) -> tuple[int, int]:
        if self.cells:
            return qm.check_cell(values, name)
        if self.geo:
            return qm.cell_of_latlon(*values)
        return qm.cell_of(*values)

    def _volume_cell(self, qv, values, altitude_m: float | None, name: str) -> tuple[int, int, int]:
        from ..qmap import require_frame

        flag = "--from" if name == "source" else "--to"
        if altitude_m is None:
            raise InvalidInputError(f"the map is a volume: give the {name}'s altitude as a third value, {flag} X Y H.")
        if self.cells:
            return qv.check_cell((*values, qv.layer_at(altitude_m)), name)
        if self.geo:
            x, y = require_frame(qv.frame, "--geo").from_latlon(*values)
            return qv.cell_of(float(x), float(y), altitude_m)
        return qv.cell_of(values[0], values[1], altitude_m)


ENDPOINTS = OptionGroup(
    "Endpoints",
    (
        Flag("source", "--from", tuple[float, float], inspect.Parameter.empty,
             "Source x y in metres of the map frame (cells i j with --cells, LAT LON with --geo); on a volume, then "
             "its altitude H.", "X Y [H]", "source"),
        Flag("destination", "--to", tuple[float, float], inspect.Parameter.empty,
             "Destination x y in metres of the map frame (cells i j with --cells, LAT LON with --geo); on a volume, "
             "then its altitude H.", "X Y [H]", "destination"),
        Flag("cells", "--cells", bool, False, "Read --from and --to as cell indices i j.", "", "cells"),
        Flag("geo", "--geo", bool, False, "Read --from and --to as WGS84 LAT LON (the map needs a frame).", "", "geo"),
        # ``--from X Y H`` reaches the command as ``--from X Y --from-alt H`` (`_options.altitude_triples`).
        Flag("from_alt", "--from-alt", float | None, None, "Volume: the source's layer altitude, m.", "M", "from_alt"),
        Flag("to_alt", "--to-alt", float | None, None, "Volume: the destination's layer altitude, m.", "M", "to_alt"),
    ),
    lambda v: Endpoints(v["source"], v["destination"], v["cells"], v["geo"], v["from_alt"], v["to_alt"]),
)  # fmt: skip


# -- The flight rules and the bounds, from their registries ------------------------------------------------

_RULE_TYPES = typing.get_type_hints(_rules.FlightRules)
_DEFAULT_RULES = _rules.FlightRules()


def _rule_flag(rule: _rules.Rule) -> Flag:
    default = getattr(_DEFAULT_RULES, rule.name)
    kind = _RULE_TYPES[rule.name]
    words = rule.help[0].upper() + rule.help[1:] + "."
    if kind is bool:  # a rule that is on by default is turned off by its flag
        words = f"Turn {rule.name.replace('_', ' ')} off; the rule: {rule.help}."
        return Flag(f"no_{rule.name}", f"--no-{rule.name.replace('_', '-')}", bool, False, words, "", rule.name)
    metavar = "M" if rule.name.endswith("_m") else "N" if kind is int else "MODE" if kind is str else "X"
    return Flag(rule.name, f"--{rule.name.replace('_', '-')}", kind, default, words, metavar, rule.name)


def _preset_flag(preset: _rules.Preset) -> Flag:
    limits = " and ".join(f"a lower --{name.replace('_', '-')} is kept, a higher one refused" for name, _ in
                          preset.ceilings)  # fmt: skip
    words = f"The rules of {preset.help} ({preset.source}); {limits}."
    return Flag(preset.name, f"--{preset.name.replace('_', '-')}", bool, False, words, "", preset.name)


_RULE_FLAGS = tuple(_rule_flag(r) for r in _rules.RULES)


def _build_rules(values: dict[str, Any]) -> _rules.FlightRules:
    given: dict[str, Any] = {f.name: (not values[f.param]) if f.type is bool else values[f.param] for f in _RULE_FLAGS}
    presets = [p for p in _rules.PRESETS if values[p.name]]
    if len(presets) > 1:
        raise InvalidInputError(f"{' and '.join(p.name for p in presets)} are presets of the rules; give one.")
    return presets[0].rules(**given) if presets else _rules.FlightRules(**given)


@dataclass(frozen=True)
class _RuleGroup(OptionGroup):
    """The rules' options; a rule that a preset sets and that was not given on its own is said as the preset's flag."""

    def names(self, values: dict[str, Any]) -> dict[str, str]:
        said = super().names(values)
        for preset in _rules.PRESETS:
            if values.get(preset.name):
                for name, _ in preset.ceilings:
                    if values.get(name) is None:
                        said[name] = said[preset.name]
        return said


RULES = _RuleGroup("Flight rules", _RULE_FLAGS + tuple(_preset_flag(p) for p in _rules.PRESETS), _build_rules)

_BOUND_METAVARS = {"states": "STATES", "s": "S", "m": "M", "%": "PCT"}

BOUNDS = OptionGroup(
    "Bounds",
    tuple(
        Flag(b.name, f"--{b.name.replace('_', '-')}", float | None, None,
             f"A bound on {b.help} ({b.unit}): {b.effect}.", _BOUND_METAVARS[b.unit],
             b.name)
        for b in _rules.BOUNDS
    ),
    lambda v: _rules.Bounds(**{b.name: v[b.name] for b in _rules.BOUNDS}),
    together="max_*",
)  # fmt: skip


# -- The decorator, and the flags in the library's sentences ---------------------------------------------


def say_flags(message: str, names: dict[str, str]) -> str:
    """`message` with each library name of `names` said as its flag.

    A name with an underscore is an identifier wherever it stands; a plain
    word (``band``, ``vertical``) only where a sentence names it as one: at
    the start of a clause, or in parentheses.

    Examples
    --------
    >>> say_flags("max_qod must be >= 0 (states), got -1.", {"max_qod": "--max-qod"})
    '--max-qod must be >= 0 (states), got -1.'
    >>> say_flags("vertical is for a volume; a band (band) of it", {"vertical": "--vertical", "band": "--band"})
    '--vertical is for a volume; a band (--band) of it'
    >>> say_flags("give it one (anchor or crs).", {"anchor": "--anchor", "crs": "--crs"})
    'give it one (--anchor or --crs).'
    """
    for name, flag in sorted(names.items(), key=lambda kv: -len(kv[0])):
        if name == flag:
            continue
        if "_" in name:
            message = re.sub(rf"(?<![\w-]){re.escape(name)}(?!\w)", flag, message)
        else:
            message = re.sub(rf"(^|; ){re.escape(name)}\b", rf"\g<1>{flag}", message)
            word = re.compile(rf"(?<![\w-]){re.escape(name)}(?![\w-])")
            message = re.sub(r"\([^()]*\)", functools.partial(_said_within, word, flag), message)
    return message


def _said_within(word: re.Pattern, flag: str, parenthesis: re.Match) -> str:
    return word.sub(flag, parenthesis.group(0))


def with_options(*, flags: dict[str, str] | None = None, **groups: OptionGroup):
    """Decorator: give a command every option of each of `groups`, and one value a group, in its parameter.

    `groups` maps a parameter of the command to its :class:`OptionGroup`;
    `flags` adds the library names of the command's own options
    (``{"speed_mps": "--speed"}``) to those its refusals say as flags.
    """

    def decorate(command):
        signature = inspect.signature(command, eval_str=True)
        for param in groups:
            if param not in signature.parameters:
                raise TypeError(f"{command.__name__} has no parameter {param} for its option group")
        kept = [p for p in signature.parameters.values() if p.name not in groups]
        added = [f.parameter(g.panel) for g in groups.values() for f in g.flags]
        parameters = kept + added

        @functools.wraps(command)
        def run(**kwargs):
            values = {param: {f.param: kwargs.pop(f.param) for f in g.flags} for param, g in groups.items()}
            names = dict(flags or {})
            for param, g in groups.items():
                names.update(g.names(values[param]))
            try:
                built = {param: g.build(values[param]) for param, g in groups.items()}
                return command(**kwargs, **built)
            except SkyrouteError as err:
                said = say_flags(str(err), names)
                if said == str(err):
                    raise
                raise type(err)(said) from None

        run.__signature__ = signature.replace(parameters=parameters)  # type: ignore[attr-defined]
        run.__annotations__ = {p.name: p.annotation for p in parameters}
        return run

    return decorate
