"""``skyroute plan``: one flight on a map file."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from .._atomic import check_output, write_text
from .._checks import check_unbounded_choices
from ..errors import InvalidInputError
from ..rules import BOUNDS as BOUND_REGISTRY
from ..rules import Bounds, FlightRules
from ._mapoptions import BOUNDS, ENDPOINTS, GRID, RULES, Endpoints, GridOptions, with_options
from ._options import (
    DEFAULT_SPEED,
    FIGURE_SUFFIXES,
    AltOption,
    ExportFileOption,
    FirmwareOption,
    LandOption,
    MapArgument,
    MaxMemoryOption,
    ProgressOption,
    QuietOption,
    SmoothOption,
    SpeedOption,
    TakeoffOption,
    TimeoutOption,
    console_for,
    export_options,
    help_panels,
    report_flight,
    search_budget,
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

    def write(self, grid, t: Trajectory, map_file: Path, console, rules: FlightRules) -> None:
        """The plan document and the exported flight of `t` on `grid` (a map or a volume), with the floor and
        ceiling of `rules`."""
        from .. import export
        from ..qmap import QualityMap

        flight = None
        if self.export_file is not None:
            # Built first: a refused flight (a waypoint above the ceiling) leaves no file written.
            qm = grid if isinstance(grid, QualityMap) else None
            plan = export.plan_of(grid, t, rules=rules)
            flight = export.build_flight(plan, qm=qm, smooth=self.smooth, alt_m=self.alt_m)
        if self.json_file is not None:
            doc = export.flight_document(grid, t, source=str(map_file), rules=rules)
            write_text(self.json_file, json.dumps(doc, indent=2) + "\n")
        if flight is not None:
            assert self.export_file is not None
            name = export.write(flight, self.export_file, self.fmt, self.options)
            report_flight(console, flight, self.export_file, export.notes(flight, name, self.options))


#: The library's names of `plan`'s own options, said as their flags in a refusal.
PLAN_FLAGS = {
    "alpha": "--alpha",
    "algorithm": "--algorithm",
    "model": "--model",
    "speed_mps": "--speed",
    "smooth": "--smooth",
    "alt_m": "--alt-m",
}


def _check_search(bounds: Bounds, algorithm: str, model: str, max_memory: str | None, timeout: float | None) -> None:
    """Refuse what the search that runs would not use: a grid search's choices with a bound, a label search's limits
    without one."""
    if bounds:
        bound = next(iter(bounds.given()))
        check_unbounded_choices(bound, algorithm=(algorithm, "astar"), model=(model, "additive"))
        return
    for flag, value in (("--max-memory", max_memory), ("--timeout", timeout)):
        if value is not None:
            raise InvalidInputError(
                f"{flag} limits the label search that a --max-* bound runs; a plan at a fixed alpha runs none "
                "(its memory is checked before it starts)."
            )


@help_panels(
    {
        "Map": GRID.params,
        "Endpoints": ENDPOINTS.params,
        "Cost model": ("alpha", "algorithm", "model", "speed"),
        "Flight rules": RULES.params,
        "Bounds": BOUNDS.params,
        "Output": ("json_file", "png_file", "quiet", "show_progress"),
        "Export": ("export_file", "smooth", "alt_m", "firmware", "takeoff", "land"),
        "Limits": ("max_memory", "timeout"),
    }
)
@with_options(grid=GRID, ends=ENDPOINTS, rules=RULES, bounds=BOUNDS, flags=PLAN_FLAGS)
def plan_command(
    map_file: MapArgument,
    grid: GridOptions,
    ends: Endpoints,
    rules: FlightRules,
    bounds: Bounds,
    alpha: Annotated[
        str, typer.Option("--alpha", help="Biasing factor of outage cells, >= 1, or 'inf'.", metavar="ALPHA")
    ] = "1.0",
    algorithm: Annotated[str, typer.Option("--algorithm", help="astar or dijkstra.", metavar="NAME")] = "astar",
    model: Annotated[
        str, typer.Option("--model", help="additive (exact trade-off) or paper (eqs. 10-13).", metavar="NAME")
    ] = "additive",
    speed: SpeedOption = DEFAULT_SPEED,
    json_file: Annotated[
        Path | None,
        typer.Option(
            "--json", help="Write the flight (trajectory, metrics, frame, SINR of each state) as JSON.", metavar="FILE"
        ),
    ] = None,
    export_file: ExportFileOption = None,
    smooth: SmoothOption = False,
    alt_m: AltOption = None,
    firmware: FirmwareOption = "px4",
    takeoff: TakeoffOption = False,
    land: LandOption = False,
    png_file: Annotated[Path | None, typer.Option("--png", help="Draw the map with the path.", metavar="FILE")] = None,
    max_memory: MaxMemoryOption = None,
    timeout: TimeoutOption = None,
    quiet: QuietOption = False,
    show_progress: ProgressOption = False,
) -> None:
    """Plan one quality-aware flight and print its metrics.

    With a --max-* outage bound the flight is the shortest one that meets it;
    with --max-length-m or --max-length-pct, the least (expected) outage
    within that length. On a volume (skyroute map --heights) the endpoints
    take their altitude: --from X Y H.
    """
    from ..planning import plan as plan_flight
    from ..qmap import QualityMap, require_frame

    outputs = _Outputs.check(json_file, png_file, export_file, firmware, takeoff, land, smooth, alt_m)
    g = grid.load(map_file)
    on_map = isinstance(g, QualityMap)
    # The library's own check of the rules against the map kind and the search (planning runs it too).
    rules.check_for("map" if on_map else "volume", "bounded" if bounds else "plan")
    _check_search(bounds, algorithm, model, max_memory, timeout)
    if outputs.export_file is not None:
        require_frame(g.frame, "--export")
    src, dst = ends.on(g)
    console = console_for(outputs.json_file, outputs.export_file)
    if g.metadata.get("nodata_cells"):
        console.print(f"{map_file}: {g.metadata['nodata_cells']:,} no-data cells taken as outage")
    with Progress("skyroute plan", quiet=quiet, lines=show_progress) as progress:
        progress.update("planning")
        budget = search_budget(max_memory, timeout, progress)
        t = plan_flight(
            g, src, dst, alpha=alpha, algorithm=algorithm, model=model, speed_mps=speed, budget=budget, rules=rules,
            bounds=bounds,
        )  # fmt: skip
    console.print(summary_table(t, f"skyroute plan: {map_file.name}"))
    outputs.write(g, t, map_file, console, rules)
    if outputs.png_file is None:
        return
    if not on_map:
        from ..plot import plot_volume_path, save_figure

        save_figure(plot_volume_path(g, t), outputs.png_file)
        console.print(f"wrote {outputs.png_file}: the flight over the volume's layers")
        return
    from ..plot import alpha_label, plot_paths, save_figure

    given = bounds.given()
    bound = next((f"{f.flag} {given[f.name]:g}" for f in BOUNDS.flags if f.name in given), None)
    length_bound = any(b.length and b.name in given for b in BOUND_REGISTRY)
    lead = "least outage" if length_bound else "shortest path"
    title = f"{lead} with {bound}" if bound else f"{t.model} {t.algorithm}, alpha = {alpha_label(t.alpha)}"
    save_figure(plot_paths(g, [t], title=title), outputs.png_file)
    console.print(f"wrote {outputs.png_file}: the map with the path")
