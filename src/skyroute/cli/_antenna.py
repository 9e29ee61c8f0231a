"""``skyroute antenna``: the configured BS antenna pattern, as numbers and as a picture."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from .._atomic import check_output
from ._options import FIGURE_SUFFIXES, ScenarioOption, load_scenario
from ._progress import make_console

if TYPE_CHECKING:
    import numpy as np


def _beamwidth_deg(angles: np.ndarray, gains: np.ndarray, peak: float) -> float:
    """Width of the region around the peak within 3 dB of it, degrees (on the sampled cut)."""
    inside = angles[gains >= peak - 3.0 - 1e-9]
    return float(inside.max() - inside.min()) if inside.size else 0.0


def antenna_command(
    scenario: ScenarioOption = "paper",
    png: Annotated[
        Path | None, typer.Option("--png", help="Draw the horizontal and vertical cuts.", metavar="FILE")
    ] = None,
) -> None:
    """Show the BS antenna pattern of a scenario: its parameters, key values and cuts."""
    import numpy as np
    from rich.table import Table

    png = check_output(png, FIGURE_SUFFIXES, "--png")
    ant = load_scenario(scenario).antenna
    tilt = ant.electrical_tilt_deg or 0.0
    peak = ant.peak_gain_dbi
    phi = np.linspace(-180.0, 180.0, 3601)
    theta = np.linspace(0.0, 180.0, 1801)
    h_cut = np.array([ant.gain_dbi(90.0 + tilt, p) for p in phi])
    v_cut = np.array([ant.gain_dbi(t, 0.0) for t in theta])
    table = Table(title=f"skyroute antenna: {scenario}", show_header=False)
    table.add_column("quantity")
    table.add_column("value", justify="right")
    rows = [
        ("pattern", ant.model + (f" ({ant.preset})" if ant.preset else "")),
        ("peak gain", f"{peak:.2f} dBi at {tilt:g} deg below the horizon"),
        ("horizontal -3 dB beamwidth", f"{_beamwidth_deg(phi, h_cut, peak):.1f} deg"),
        ("vertical -3 dB beamwidth", f"{_beamwidth_deg(theta, v_cut, peak):.1f} deg"),
        ("front-to-back (horizontal cut)", f"{peak - float(h_cut[0]):.1f} dB"),
        ("straight up / straight down", f"{ant.gain_dbi(0.0, 0.0):.2f} / {ant.gain_dbi(180.0, 0.0):.2f} dBi"),
    ]
    for name, value in rows:
        table.add_row(name, value)
    console = make_console()
    console.print(table)
    console.print(f"antenna: {ant.summary()}")
    if png is not None:
        from ..plot import plot_antenna, save_figure

        save_figure(plot_antenna(ant), png)
        console.print(f"wrote {png}")
