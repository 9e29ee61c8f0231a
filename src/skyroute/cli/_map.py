"""``skyroute map``: the aerial SINR map of a scenario."""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Annotated

import typer

from ..errors import InvalidInputError
from ..rules import ROOF_CLEARANCE_M, WALL_CLEARANCE_M
from ._mapoptions import ZONES, Zones, with_options
from ._options import (
    FIGURE_SUFFIXES,
    ProgressOption,
    QuietOption,
    ScenarioOption,
    SchedulerOption,
    WorkersOption,
    help_panels,
    load_scenario,
)
from ._progress import Progress, make_console


def _advance(progress: Progress, stage: str, done: int, total: int) -> None:
    progress.update(stage, done, total)


def _computed(s, heights, client, progress: Progress, exact: bool = False):
    """The radio map at each of `heights`, in order: in-process, or as row tiles on a Dask cluster."""
    from ..radio import compute

    if client is None:
        for h in heights:
            yield compute(
                s, altitude_m=h, progress=partial(_advance, progress, f"rows of the {h:g} m map"), exact=exact
            )
        return
    from ..experiments.cluster import compute_maps

    yield from compute_maps(client, s, heights, progress=partial(_advance, progress, "tiles on the cluster"))


def _set_threads(threads: int | None, cluster: bool) -> None:
    """Run the radio kernel on `threads` threads, or refuse the number in one sentence."""
    if threads is None:
        return
    import numba

    most = int(numba.config.NUMBA_NUM_THREADS)  # type: ignore[attr-defined]
    if cluster:
        raise InvalidInputError("--threads sets the in-process kernel's threads; a cluster's workers set their own.")
    if not 1 <= threads <= most:
        raise InvalidInputError(f"--threads {threads}: choose 1 to {most} (the threads Numba was started with).")
    numba.set_num_threads(threads)


def _out_path(out: Path, height_m: float, several: bool) -> Path:
    return out.with_name(f"{out.stem}_h{height_m:g}m{out.suffix}") if several else out


@help_panels(
    {
        "Scenario": ("scenario", "height", "layer_heights", "roof_clearance", "wall_clearance"),
        "Output": ("out", "png", "quiet", "show_progress"),
        "Computation": ("workers", "scheduler", "threads", "exact"),
        "Airspace": ZONES.params,
    }
)
@with_options(zones=ZONES)
def map_command(
    zones: Zones,
    out: Annotated[
        Path,
        typer.Option(
            "--out",
            help="Output .npz, or .tif (GeoTIFF: SINR, serving cell and outage; needs \\[area] anchor or crs); "
            "one per height, suffixed, if the scenario lists several.",
            metavar="FILE",
        ),
    ],
    scenario: ScenarioOption = "paper",
    height: Annotated[
        float | None, typer.Option("--height", help="UAV height in metres (default: the scenario's).", metavar="M")
    ] = None,
    layer_heights: Annotated[
        str | None,
        typer.Option(
            "--heights",
            help="Several heights, comma-separated (60,90,120): one QualityVolume .npz of their layers.",
            metavar="M,M,...",
        ),
    ] = None,
    roof_clearance: Annotated[
        float | None,
        typer.Option(
            "--roof-clearance-m",
            help="Where the scenario has buildings: how far above a roof the cells are still blocked, m "
            f"(default {ROOF_CLEARANCE_M:g}).",
            metavar="M",
        ),
    ] = None,
    wall_clearance: Annotated[
        float | None,
        typer.Option(
            "--wall-clearance-m",
            help="Where the scenario has buildings: how far out from a footprint the cells are still blocked, m "
            f"(default {WALL_CLEARANCE_M:g}).",
            metavar="M",
        ),
    ] = None,
    png: Annotated[
        Path | None,
        typer.Option(
            "--png",
            help="Draw the SINR map, outage and blocked cells, sites and boresights (one per height, suffixed, "
            "for several).",
            metavar="FILE",
        ),
    ] = None,
    quiet: QuietOption = False,
    show_progress: ProgressOption = False,
    workers: WorkersOption = None,
    scheduler: SchedulerOption = None,
    threads: Annotated[
        int | None,
        typer.Option(
            "--threads",
            help="Threads of the in-process radio kernel (default: every core Numba sees, NUMBA_NUM_THREADS).",
            metavar="N",
        ),
    ] = None,
    exact: Annotated[
        bool,
        typer.Option(
            "--exact",
            help="Always the float64 kernel (by default the float32 one, within 1e-4 dB, wherever it applies).",
            metavar="",
        ),
    ] = False,
) -> None:
    """Compute the aerial SINR map of a scenario and print its summary.

    Where the scenario has buildings, the cells they stand in (out to --wall-clearance-m, up to --roof-clearance-m
    above the roofs) are blocked: the file keeps them, and no plan on it enters them.
    With --workers or --scheduler the rows are computed in tiles as tasks on a Dask cluster (the same values).
    """
    from rich.table import Table

    from .._atomic import check_output
    from ..experiments.cluster import connect

    checked = check_output(out, (".npz", ".tif", ".tiff"), "--out")
    assert checked is not None
    png = check_output(png, FIGURE_SUFFIXES, "--png")
    cluster = workers is not None or scheduler is not None
    _set_threads(threads, cluster)
    if exact and cluster:
        raise InvalidInputError("--exact runs the map in-process; give it without --workers or --scheduler.")
    s = load_scenario(scenario)
    clearances = _clearances(s, roof_clearance, wall_clearance)
    airspace = zones.read()  # every zones file read before any work
    if airspace is not None:
        _check_zones(s, checked)
    # The computed map with the zones' cells blocked, its report printed (None: no zones).
    block = None if airspace is None else partial(zones.on, airspace=airspace)
    if layer_heights is not None:
        if height is not None:
            raise InvalidInputError("--height and --heights both choose the heights; give one.")
        if checked.suffix.lower() != ".npz":
            raise InvalidInputError(f"{out}: a volume of several heights is written as .npz.")
        with connect(workers, scheduler) as client:
            _volume(
                s, _parse_heights(layer_heights), checked, png, quiet, show_progress, client, exact, clearances, block
            )
        return
    geotiff = checked.suffix.lower() in (".tif", ".tiff")
    if geotiff and s.area.frame is None:
        raise InvalidInputError(
            f'{out}: a GeoTIFF needs the area\'s geo frame; add [area] anchor = [lat, lon] or crs = "EPSG:..." '
            "to the scenario, or write .npz."
        )
    heights = (height,) if height is not None else s.ue.altitudes_m
    if height is not None:
        s = s.replace(ue={"altitude_m": float(height)})
    console = make_console()
    table = Table(title=f"skyroute map: {scenario}")
    for col in ("height", "SINR p5", "p50", "p95", f"outage < {s.quality.threshold_db:g} dB", "file"):
        table.add_column(col, justify="right")
    figures, blocked = [], []
    with (
        connect(workers, scheduler) as client,
        Progress("skyroute map", quiet=quiet, lines=show_progress) as progress,
    ):
        for h, radio_map in zip(heights, _computed(s, heights, client, progress, exact), strict=True):
            path = _out_path(out, h, len(heights) > 1)
            grid = None  # the map whose blocked cells the figure draws: the zones' or the buildings'
            if geotiff:
                radio_map.save_geotiff(path)
            elif block is not None:  # a quality map: its SINR, serving cells, scenario, and the zones' cells
                grid = block(radio_map.quality_map(**clearances), console=console)
                grid.save(path)
            else:
                radio_map.save(path, **clearances)
                grid = radio_map.quality_map(**clearances) if clearances else None
            if clearances:
                ob = radio_map.buildings_blocked(**clearances)
                blocked.append((h, path, 0 if ob is None else ob.n_cells))
            if png is not None:
                figures.append(_draw(radio_map, _out_path(png, h, len(heights) > 1), grid))
            sm = radio_map.summary()
            table.add_row(
                f"{h:g} m",
                f"{sm['sinr_p5_db']:.2f} dB",
                f"{sm['sinr_p50_db']:.2f} dB",
                f"{sm['sinr_p95_db']:.2f} dB",
                f"{100 * sm['outage_share']:.1f} %",
                str(path),
            )
    console.print(table)
    for figure in figures:
        console.print(
            f"wrote {figure}: the SINR map, outage cells, sites and boresights{_and_blocked(block, clearances)}"
        )
    for h, path, n in blocked:
        kept = "not kept: a GeoTIFF has no blocked layer, write .npz to keep them" if geotiff else f"kept in {path}"
        console.print(f"buildings block {n:,} cells at {h:g} m ({_said(clearances)}); {kept}")
    console.print(f"antenna: {s.antenna.summary()}")
    console.print(
        f"{s.propagation.pathloss_model}, LOS {s.propagation.los}, load {s.propagation.interference_load:g}, "
        f"wrap-around {'on' if s.network.wrap_around else 'off'}"
    )


def _clearances(s, roof: float | None, wall: float | None) -> dict[str, float]:
    """The buildings' clearances, checked (empty without buildings); refused by flag where the scenario has none."""
    from ..radio.buildings import check_clearances
    from ._mapoptions import say_flags

    if s.buildings.source == "none":
        for flag, value in (("--roof-clearance-m", roof), ("--wall-clearance-m", wall)):
            if value is not None:
                raise InvalidInputError(
                    f"{flag} applies where the scenario has buildings (a [buildings] source); this one has none."
                )
        return {}
    try:
        r, w = check_clearances(ROOF_CLEARANCE_M if roof is None else roof, WALL_CLEARANCE_M if wall is None else wall)
    except InvalidInputError as err:
        names = {"roof_clearance_m": "--roof-clearance-m", "wall_clearance_m": "--wall-clearance-m"}
        raise InvalidInputError(say_flags(str(err), names)) from None
    return {"roof_clearance_m": r, "wall_clearance_m": w}


def _said(clearances: dict[str, float]) -> str:
    return f"{clearances['roof_clearance_m']:g} m above the roofs, {clearances['wall_clearance_m']:g} m from the walls"


def _check_zones(s, out: Path) -> None:
    """Refuse, before any work, --no-fly on a map that cannot place or keep its zones."""
    if out.suffix.lower() != ".npz":
        raise InvalidInputError(f"{out}: a map keeps its no-fly zones' cells in .npz; write .npz with --no-fly.")
    if s.area.frame is None:
        raise InvalidInputError(
            "--no-fly places zones by latitude and longitude, and the scenario's area has no geo frame; add "
            '[area] anchor = [lat, lon] or crs = "EPSG:..." to the scenario.'
        )


def _parse_heights(text: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise InvalidInputError(
            f"--heights takes metres separated by commas, such as 60,90,120; got {text!r}."
        ) from None
    if len(values) < 2 or len(set(values)) != len(values):
        raise InvalidInputError(f"--heights needs at least two different heights, got {text!r}.")
    return sorted(values)


def _and_blocked(block, clearances: dict) -> str:
    """The figure's blocked cells, in the sentence that says it was written."""
    return ", and the blocked cells" if block is not None or clearances else ""


def _draw(radio_map, png: Path, grid=None) -> Path:
    """The SINR figure of `radio_map`, with the blocked cells of `grid` (a map of its cells, or None)."""
    from ..plot import plot_radio_map, save_figure

    save_figure(plot_radio_map(radio_map, grid=grid), png)
    return png


def _volume(
    s, heights: list[float], out: Path, png: Path | None, quiet: bool, show_progress: bool, client, exact: bool = False,
    clearances: dict[str, float] | None = None, block: Callable | None = None,
) -> None:  # fmt: skip
    """Compute the scenario at each height and write the QualityVolume."""
    from ..volume import QualityVolume

    s.replace(ue={"altitude_m": tuple(heights)})  # every height within the model's range, before any work
    console = make_console()
    with Progress("skyroute map", quiet=quiet, lines=show_progress) as progress:
        maps = list(_computed(s, heights, client, progress, exact))
    c = clearances or {"roof_clearance_m": ROOF_CLEARANCE_M, "wall_clearance_m": WALL_CLEARANCE_M}
    qv = QualityVolume.from_radio_maps(
        maps, roof_clearance_m=c["roof_clearance_m"], wall_clearance_m=c["wall_clearance_m"]
    )
    if block is not None:
        qv = block(qv, console=console)
    qv.save(out)
    shares = ", ".join(f"{h:g} m {100 * qv.outage[:, :, k].mean():.1f} %" for k, h in enumerate(qv.altitudes_m))
    console.print(f"{out}: {qv.shape[0]} x {qv.shape[1]} cells x {qv.shape[2]} layers; outage {shares}")
    if clearances:
        n = 0 if qv.obstacles is None else qv.obstacles.n_blocked
        console.print(f"buildings block {n:,} cells of the volume ({_said(clearances)}); kept in {out}")
    if png is not None:
        for h, radio_map in zip(heights, maps, strict=True):
            layer = qv.layer(qv.layer_at(h)) if qv.obstacles is not None else None
            figure = _draw(radio_map, _out_path(png, h, True), layer)
            console.print(
                f"wrote {figure}: the SINR map of the {h:g} m layer, outage cells, sites and boresights"
                + (
                    ""
                    if layer is None or layer.blocked is None or not layer.blocked.any()
                    else ", and its blocked cells"
                )
            )
