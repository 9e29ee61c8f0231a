"""``skyroute serve``: the map in a browser, planned by clicks, on this machine."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from .. import export
from ..errors import InvalidInputError
from ._mapoptions import GRID, GridOptions, with_options
from ._options import QuietOption, load_scenario, parse_size

WEB_HINT = 'skyroute serve needs the web extra; install it with pip install "skyroute[web]".'


def load_source(what: str, tile_url: str | None = None, grid: GridOptions | None = None):
    """The :class:`~skyroute.web.MapSource` of a map file, a scenario file or a shipped scenario's name.

    `grid` holds the map options (``--threshold``, ``--anchor``, ...), as in ``skyroute plan``; a
    scenario takes the threshold and the frame, and refuses the options of a file.
    """
    from ..qmap import QualityMap
    from ..web import MapSource

    grid = grid or GridOptions()
    path = Path(what)
    if path.suffix.lower() != ".toml" and path.exists():
        g = grid.load(path)
        if not isinstance(g, QualityMap):
            raise InvalidInputError(
                f"{what} is a volume (a map of several heights), and the page takes 2-D maps only: serve a map of "
                f"one height (skyroute map --scenario NAME --height M --out map.npz), or plan the volume with "
                f"skyroute plan {what} --from X Y H --to X Y H."
            )
        return MapSource.of(g, path.name, tile_url=tile_url)
    if path.suffix.lower() not in ("", ".toml"):
        raise InvalidInputError(f"{what}: no such map file.")
    taken = ("anchor", "crs", "threshold_db", "zone_files", "ground_amsl_m")
    file_only = [f.flag for f in GRID.flags if f.name not in taken and getattr(grid, f.name) is not None]
    if file_only:
        raise InvalidInputError(f"{file_only[0]} reads a map file; {what} is a scenario, whose map is computed.")
    from ..radio import compute

    zones = grid.zones()
    airspace = zones.read()  # a bad zones file is refused before the map is computed
    radio_map = compute(load_scenario(what))
    frame = grid.frame()
    qm = radio_map.quality_map(grid.threshold_db)
    qm = zones.on(qm if frame is None else qm.with_frame(frame), airspace)
    return MapSource.of(qm, path.stem or what, radio_map, tile_url)


def warm_up(source) -> None:
    """One plan of each kind, so that the first request finds the kernels compiled."""
    from .. import plan

    qm = source.qm
    n, m = qm.shape
    for model in ("additive",) if qm.is_weighted else ("additive", "paper"):  # a soft map has no paper model
        for algorithm in ("astar", "dijkstra"):
            plan(qm, (0, 0), (n - 1, m - 1), alpha=1.3, model=model, algorithm=algorithm)


@with_options(grid=GRID)
def serve_command(
    grid: GridOptions,
    source: Annotated[
        str,
        typer.Argument(help="A map file, a scenario .toml, or a shipped scenario's name.", metavar="MAP_OR_SCENARIO"),
    ] = "paper",
    host: Annotated[
        str, typer.Option("--host", help="Address to listen on (default: this machine only).", metavar="HOST")
    ] = "127.0.0.1",
    port: Annotated[int, typer.Option("--port", help="Port to listen on.", metavar="PORT")] = 8000,
    tile_url: Annotated[
        str | None,
        typer.Option("--tile-url", help="A tile server's URL template, for a map with a geo frame.", metavar="URL"),
    ] = None,
    max_memory: Annotated[
        str,
        typer.Option(
            "--max-memory",
            help="A request's label search memory, e.g. 2G or 500M; one that would need more stops with a sentence.",
            metavar="SIZE",
        ),
    ] = "512M",
    timeout: Annotated[
        float,
        typer.Option(
            "--timeout",
            help="Seconds a request may take from its arrival; one that would take longer stops with a sentence.",
            metavar="S",
        ),
    ] = 20.0,
    quiet: QuietOption = False,
) -> None:
    """Serve the map's page and its JSON API: click two points, see the flight, its metrics and front.

    The downloads ({labels}) need the map's geo frame: a GeoTIFF's, a
    scenario's area anchor, or --anchor LAT LON / --crs CODE.
    """
    try:
        import uvicorn

        from ..web import create_app
    except ImportError:
        raise InvalidInputError(WEB_HINT) from None
    if not 0 < port < 65536:
        raise InvalidInputError(f"--port must be between 1 and 65535, got {port}.")
    from .._checks import check_timeout

    timeout_s, max_memory_bytes = check_timeout(timeout), parse_size(max_memory)
    assert max_memory_bytes is not None  # a size was given: the option has a default
    src = load_source(source, tile_url, grid)
    if tile_url is not None and src.qm.frame is None:
        raise InvalidInputError(
            "--tile-url draws a map in its place on the Earth, and this map has no geo frame; "
            "give --anchor LAT LON or --crs CODE."
        )
    warm_up(src)
    app = create_app(src, timeout_s=timeout_s, max_memory_bytes=max_memory_bytes)
    if not quiet:
        typer.echo(f"skyroute serve: {src.name} at http://{host}:{port}/ (Ctrl-C stops it)")
    uvicorn.run(app, host=host, port=port, log_level="warning")


serve_command.__doc__ = (serve_command.__doc__ or "").replace(
    "{labels}", ", ".join(m.LABEL for m in export.FORMATS.values())
)
