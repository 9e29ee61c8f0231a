"""``skyroute plan``: one flight on a map file."""

from __future__ import annotations

import json
import math
from pathlib import Path

import typer

from .. import plan as plan_flight
from .._atomic import write_text
from ..metrics import DEFAULT_SPEED_MPS, Trajectory
from ..qmap import QualityMap
from . import app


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


def cell_arg(qm: QualityMap, values: tuple[float, float], as_cells: bool, name: str) -> tuple[int, int]:
    if as_cells:
        return qm.check_cell(values, name)
    return qm.cell_of(*values)


@app.command("plan")
def plan_command(
    map_file: Path = typer.Argument(..., help="Map file: .npz, .npy, .csv or MovingAI .map."),
    source: tuple[float, float] = typer.Option(
        ..., "--from", help="Source x y in metres of the map frame (cells with --cells)."
    ),
    destination: tuple[float, float] = typer.Option(
        ..., "--to", help="Destination x y in metres (cells with --cells)."
    ),
    cells: bool = typer.Option(False, "--cells", help="Read --from and --to as cell indices i j."),
    alpha: str = typer.Option("1.0", "--alpha", help="Biasing factor of outage cells, >= 1, or 'inf'."),
    algorithm: str = typer.Option("astar", "--algorithm", help="astar or dijkstra."),
    model: str = typer.Option("additive", "--model", help="additive (exact trade-off) or paper (eqs. 10-13)."),
    no_corner_cutting: bool = typer.Option(
        False, "--no-corner-cutting", help="Forbid diagonal steps next to impassable cells."
    ),
    speed: float = typer.Option(DEFAULT_SPEED_MPS, "--speed", help="Flight speed for the time metrics, m/s."),
    threshold: float = typer.Option(
        None, "--threshold", help="SINR threshold in dB for maps with SINR (default: the map's, else -3)."
    ),
    resolution: float = typer.Option(
        None, "--resolution", help="Cell side in metres for formats without one (default 10; 1 for .map)."
    ),
    json_file: Path = typer.Option(None, "--json", help="Write the trajectory and its metrics as JSON."),
    png_file: Path = typer.Option(None, "--png", help="Draw the map with the path."),
    max_qod: float = typer.Option(
        None, "--max-qod", help="Shortest path whose outage runs last at most this many states."
    ),
    max_qod_s: float = typer.Option(
        None, "--max-qod-s", help="Shortest path whose outage runs last at most this many seconds."
    ),
    max_outage_s: float = typer.Option(
        None, "--max-outage-s", help="Shortest path with at most this much outage time, s."
    ),
    max_outage_m: float = typer.Option(
        None, "--max-outage-m", help="Shortest path with at most this much outage distance, m."
    ),
    max_qor_pct: float = typer.Option(
        None, "--max-qor-pct", help="Shortest path (on the length-outage front) with QOR at most this, %."
    ),
) -> None:
    """Plan one quality-aware flight and print its metrics.

    With a --max-* bound the flight is the shortest one that meets it.
    """
    from rich.console import Console

    qm = QualityMap.load(map_file, threshold_db=threshold, resolution_m=resolution)
    src = cell_arg(qm, source, cells, "source")
    dst = cell_arg(qm, destination, cells, "destination")
    t = plan_flight(
        qm,
        src,
        dst,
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
    Console().print(summary_table(t, f"skyroute plan: {map_file.name}"))
    if json_file is not None:
        doc = {"map": str(map_file), **t.to_dict()}
        write_text(json_file, json.dumps(doc, indent=2) + "\n")
    if png_file is not None:
        from ..plot import alpha_label, plot_paths, save_figure

        save_figure(plot_paths(qm, [t], title=f"{t.model} {t.algorithm}, alpha = {alpha_label(t.alpha)}"), png_file)
