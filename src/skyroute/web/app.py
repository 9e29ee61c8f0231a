"""The FastAPI app of ``skyroute serve``: one page and a JSON API over one map.

The map is chosen when the app is made (:func:`create_app`); no request
names a file. pydantic checks a request's shape (its fields and their JSON
types); its values go to the same functions as the command line's, whose
one-sentence errors come back as HTTP 422 ``{"detail": sentence}``, word for
word (alpha 0.5: "alpha must be at least 1 (1 = shortest path), got 0.5.").
A request body above `max_body_bytes` is refused (413) before it is read, one
that has not arrived within the request's time gets 408, and every label
search runs within a per-request :class:`~skyroute.search.SearchBudget`: the
time left of `timeout_s` from the request's arrival, and `max_memory_bytes`.
A search that would pass either stops before it does, with a 422 sentence.
CORS is off: the page is served by the app itself.
"""

from __future__ import annotations

import asyncio
import io
import json
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, Literal

import numpy as np
from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, JSONResponse, Response
from fastapi.staticfiles import StaticFiles
from pydantic import BaseModel, ConfigDict, WithJsonSchema, create_model, model_validator

from .. import export
from .. import plan as plan_flight
from .._checks import check_unbounded_choices
from ..errors import InvalidInputError, SkyrouteError
from ..export.flight import _height_of
from ..metrics import Trajectory
from ..plot import BLOCKED_STYLES, blocked_outlines_m
from ..qmap import QualityMap
from ..rules import BOUNDS, Bound
from ..search import ALGORITHMS, MODELS, SearchBudget, _check_choice, check_timeout, parse_alpha
from ..search._checks import check_endpoints_free
from ..tradeoffs import pareto

__all__ = ["MapSource", "create_app", "STATIC"]

STATIC = Path(__file__).parent / "static"
#: Largest request body, bytes.
MAX_BODY_BYTES = 64 * 1024
#: Per-request limits (``skyroute serve --timeout`` and ``--max-memory``): the time from a request's
#: arrival to its answer, and the memory of its label searches (Pareto front, outage bounds).
REQUEST_TIMEOUT_S = 20.0
REQUEST_MEMORY_BYTES = 512 * 2**20
#: The plan document's download (what ``skyroute plan --json`` writes): its label, suffix and media type.
_DOCUMENT = ("JSON", ".json", "application/json")
#: The downloads, each (label, suffix, media type): the plan document, then the mission formats of
#: :data:`skyroute.export.FORMATS`, whose modules declare theirs.
DOWNLOADS = {
    "json": _DOCUMENT,
    **{name: (m.LABEL, m.SUFFIXES[0], m.MEDIA_TYPE) for name, m in export.FORMATS.items()},
}
EXPORT_FORMATS = tuple(DOWNLOADS)


@dataclass(frozen=True, eq=False)
class MapSource:
    """The map the app serves, with what the page draws on it."""

    qm: QualityMap
    name: str
    sites_m: list[dict]  # x_m, y_m and boresight_deg list of each site
    tile_url: str | None = None

    @classmethod
    def of(cls, qm: QualityMap, name: str, radio_map=None, tile_url: str | None = None) -> MapSource:
        sites: list[dict] = []
        if radio_map is not None:
            from ..radio.sites import network_cells

            cells = network_cells(radio_map.scenario)
            site_of = cells.site_of_cell()
            for k, (x, y) in enumerate(cells.site_xy_m):
                sites.append(
                    {
                        "x_m": float(x),
                        "y_m": float(y),
                        "boresight_deg": [float(b) for b in cells.boresight_deg[site_of == k]],
                    }
                )
        return cls(qm, name, sites, tile_url)


# -- Requests and responses -------------------------------------------------------------


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid")


class Point(_Model):
    """A point: metres of the map frame (x_m, y_m), a cell (i, j), or WGS84 (lat, lon) on a map with a frame."""

    x_m: float | None = None
    y_m: float | None = None
    i: int | None = None
    j: int | None = None
    lat: float | None = None
    lon: float | None = None

    @model_validator(mode="after")
    def _one_way(self):
        given = [
            ("x_m", "y_m") if self.x_m is not None or self.y_m is not None else None,
            ("i", "j") if self.i is not None or self.j is not None else None,
            ("lat", "lon") if self.lat is not None or self.lon is not None else None,
        ]
        ways = [w for w in given if w is not None]
        if len(ways) != 1 or any(getattr(self, k) is None for k in ways[0]):
            raise ValueError("a point is x_m and y_m, or i and j, or lat and lon: one pair")
        return self

    def cell(self, qm: QualityMap, name: str) -> tuple[int, int]:
        if self.i is not None and self.j is not None:
            return qm.check_cell((self.i, self.j), name)
        if self.lat is not None and self.lon is not None:
            return qm.cell_of_latlon(self.lat, self.lon)
        assert self.x_m is not None and self.y_m is not None
        return qm.cell_of(self.x_m, self.y_m)


# The values go to the library's checks (parse_alpha, check_speed, the bounds' and the export's), whose
# sentences the CLI prints; the schemas say what those checks accept.
Alpha = Annotated[
    float | str,
    WithJsonSchema({"anyOf": [{"type": "number", "minimum": 1}, {"const": "inf"}], "default": 1.0}),
]
Speed = Annotated[float, WithJsonSchema({"type": "number", "exclusiveMinimum": 0, "default": 10.0})]


class _PlanFields(_Model):
    """One flight: the endpoints, the model, and alpha or the bounds of `rules.BOUNDS`."""

    source: Point
    destination: Point
    model: Annotated[str, WithJsonSchema({"enum": list(MODELS), "default": "additive"})] = "additive"
    algorithm: Annotated[str, WithJsonSchema({"enum": list(ALGORITHMS), "default": "astar"})] = "astar"
    alpha: Alpha = 1.0
    speed_mps: Speed = 10.0


def _bound_field(b: Bound) -> Any:
    schema = {"type": "number", "minimum": 0, "description": f"{b.help} ({b.unit}); {b.effect}"}
    return (Annotated[float | None, WithJsonSchema(schema)], None)


# Every bound of the registry is a field, named as the library's keyword and checked by `Bounds`.
if TYPE_CHECKING:
    PlanRequest = _PlanFields
else:
    PlanRequest = create_model(
        "PlanRequest", __base__=_PlanFields, __doc__=_PlanFields.__doc__, **{b.name: _bound_field(b) for b in BOUNDS}
    )


class ExportRequest(PlanRequest):
    """A flight as a download; `smooth`, `takeoff`, `land`, `firmware` and `alt_m` as in ``skyroute plan --export``."""

    format: Annotated[str, WithJsonSchema({"enum": list(EXPORT_FORMATS), "default": "plan"})] = "plan"
    alt_m: Annotated[float | None, WithJsonSchema({"type": "number", "minimum": 0})] = None
    smooth: bool = False
    takeoff: bool = False
    land: bool = False
    firmware: Annotated[str, WithJsonSchema({"enum": list(export.FIRMWARES), "default": "px4"})] = "px4"


class ParetoRequest(_Model):
    source: Point
    destination: Point
    speed_mps: Speed = 10.0


class Metrics(_Model):
    length_m: float
    outage_m: float
    outage_s: float
    max_qod_s: float
    qor_pct: float
    max_qod: int
    flight_s: float
    cost: float
    n_states: int
    handovers: int | None = None


class Path_(_Model):
    cells: list[tuple[int, int]]
    waypoints_m: list[tuple[float, float]]
    latlon: list[tuple[float, float]] | None = None
    metrics: Metrics
    model: str
    algorithm: str | None
    alpha: float | Literal["inf"]


class FrontPoint(_Model):
    length_m: float
    outage_s: float
    outage_m: float
    waypoints_m: list[tuple[float, float]]


class FrontResponse(_Model):
    points: list[FrontPoint]


class Download(_Model):
    format: str
    label: str
    available: bool


class Blocked(_Model):
    """One obstacle of the map: what blocks its cells, and their outline for the page to draw."""

    name: str
    kind: str  # zone, building or cells (skyroute.obstacles.KINDS)
    label: str  # how a sentence names it: "the no-fly zone 'helipad'"
    key: str  # the page's key for its kind: "no-fly", "buildings", "blocked" (skyroute.plot.BLOCKED_STYLES)
    colour: str
    reason: str | None
    n_cells: int
    # The outline of its cells: closed rings (outer and holes, filled even-odd), x, y in metres of the map
    # frame, and lat, lon of the same corners on a map with a geo frame.
    rings_m: list[list[tuple[float, float]]]
    rings_latlon: list[list[tuple[float, float]]] | None


class BoundInfo(_Model):
    """One bound of `rules.BOUNDS` as the page offers it: the request field, its unit and what it bounds."""

    name: str
    unit: str
    help: str


class MapInfo(_Model):
    name: str
    shape: tuple[int, int]
    resolution_m: float
    bounds_m: tuple[float, float, float, float]  # x0, y0, x1, y1
    bounds_latlon: tuple[float, float, float, float] | None  # south, west, north, east
    threshold_db: float | None
    sinr_range_db: tuple[float, float] | None  # the image's colour scale, viridis from the first to the second
    outage_share: float
    sites: list[dict]
    tile_url: str | None
    image: str
    limits: dict
    downloads: list[Download]
    downloads_note: str | None  # why some downloads are off, and how to turn them on
    height_m: float | None  # the flight height of the mission downloads, if the map knows it
    latlon_grid: list[list[tuple[float, float]]] | None  # lat, lon at GRID_STEPS + 1 points a side (see `_latlon_grid`)
    blocked: list[Blocked]  # the cells no flight may enter, by obstacle (none: an empty list)
    bounds: list[BoundInfo]  # the bounds a plan request takes (`rules.BOUNDS`), in the registry's order


# -- The app ------------------------------------------------------------------------------


def _path(qm: QualityMap, t: Trajectory) -> Path_:
    latlon = None
    if qm.frame is not None:
        lat, lon = qm.frame.to_latlon(t.waypoints_m[:, 0], t.waypoints_m[:, 1])
        latlon = [(float(a), float(b)) for a, b in zip(np.atleast_1d(lat), np.atleast_1d(lon), strict=True)]
    return Path_(
        cells=[(int(i), int(j)) for i, j in t.cells],
        waypoints_m=[(float(x), float(y)) for x, y in t.waypoints_m],
        latlon=latlon,
        metrics=Metrics(
            length_m=t.length_m,
            outage_m=t.outage_m,
            outage_s=t.outage_s,
            max_qod_s=t.max_qod_s,
            qor_pct=t.qor_pct,
            max_qod=t.max_qod,
            flight_s=t.flight_s,
            cost=t.cost,
            n_states=t.n_states,
            handovers=t.handovers,
        ),  # fmt: skip
        model=t.model,
        algorithm=t.algorithm,
        alpha="inf" if math.isinf(t.alpha) else t.alpha,
    )


def _sinr_range(qm: QualityMap) -> tuple[float, float] | None:
    """The SINR range of the image's colour scale: the 1st to the 99th percentile, dB."""
    if qm.sinr_db is None:
        return None
    lo, hi = np.percentile(qm.sinr_db, [1, 99])
    return float(lo), float(hi)


def map_image(qm: QualityMap) -> bytes:
    """The map as a PNG: SINR in viridis (or served cells light), outage cells red, north up."""
    from matplotlib import colormaps
    from matplotlib.image import imsave

    scale = _sinr_range(qm)
    if qm.sinr_db is not None and scale is not None:
        lo, hi = scale
        rgba = colormaps["viridis"](np.clip((qm.sinr_db - lo) / max(hi - lo, 1e-9), 0, 1))
    else:
        rgba = np.ones(qm.shape + (4,))
        rgba[..., :3] = 0.85
    rgba[qm.outage] = 0.6 * rgba[qm.outage] + 0.4 * np.array([0.85, 0.1, 0.1, 1.0])
    buf = io.BytesIO()
    imsave(buf, np.flipud(np.transpose(rgba, (1, 0, 2))), format="png")  # rows: y from the top
    return buf.getvalue()


#: Points a side of the lat/lon grid the page interpolates the cursor's lat/lon in (a map of 100 km has
#: 6.25 km between two points, where the bilinear interpolation of a projection errs by about 1 m).
GRID_STEPS = 16


def _latlon_grid(qm: QualityMap) -> list[list[tuple[float, float]]] | None:
    """Lat, lon of ``(GRID_STEPS + 1)**2`` points evenly over the map's bounds: ``grid[a][b]`` at x = a, y = b steps."""
    if qm.frame is None:
        return None
    x0, x1, y0, y1 = qm.extent_m
    x, y = np.meshgrid(np.linspace(x0, x1, GRID_STEPS + 1), np.linspace(y0, y1, GRID_STEPS + 1), indexing="ij")
    lat, lon = qm.frame.to_latlon(x.ravel(), y.ravel())
    lat, lon = np.reshape(lat, x.shape), np.reshape(lon, x.shape)
    return [[(float(lat[a, b]), float(lon[a, b])) for b in range(x.shape[1])] for a in range(x.shape[0])]


def _blocked(qm: QualityMap) -> list[Blocked]:
    """The map's obstacles as the page draws them: each one's name, kind, style and outline."""
    if qm.obstacles is None:
        return []
    out = []
    for ob in qm.obstacles.items:
        if not ob.n_cells:
            continue
        rings = blocked_outlines_m(qm, ob)
        latlon = None
        if qm.frame is not None:
            latlon = []
            for r in rings:
                lat, lon = qm.frame.to_latlon(r[:, 0], r[:, 1])
                latlon.append([(float(a), float(b)) for a, b in zip(lat, lon, strict=True)])
        style = BLOCKED_STYLES[ob.kind]
        reason = ob.info.get("reason")
        out.append(
            Blocked(
                name=ob.name, kind=ob.kind, label=ob.label, key=style["label"], colour=style["colour"],
                reason=None if reason is None else str(reason), n_cells=ob.n_cells,
                rings_m=[[(float(x), float(y)) for x, y in r] for r in rings], rings_latlon=latlon,
            )
        )  # fmt: skip
    return out


def _downloads(qm: QualityMap) -> tuple[list[Download], str | None]:
    """The page's download buttons, each on or off, and the sentence that says how to turn on those that are off.

    The mission formats need the map's geo frame (else they are off), and a flight height: the map's, or the
    one typed in the page's height box (the page keeps them off while a map without one has an empty box).
    """
    framed = qm.frame is not None
    downloads = [
        Download(format=f, label=label, available=framed or f == "json") for f, (label, _, _) in DOWNLOADS.items()
    ]
    missions = ", ".join(d.label for d in downloads if d.format != "json")
    if not framed:
        return downloads, (
            f"This map has no geo frame, so only JSON downloads; {missions} need one: "
            "restart with skyroute serve --anchor LAT LON or --crs CODE."
        )
    if _height_of(qm) is None:
        return downloads, f"This map gives no flight height: type one in the height box for {missions}."
    return downloads, None


def _sentence(error: dict) -> str:
    """One sentence for a request that pydantic refused (its first error), in the command line's words."""
    loc = [str(p) for p in error.get("loc", ()) if p != "body"]
    where = ".".join(loc)
    kind = error.get("type", "")
    cause = (error.get("ctx") or {}).get("error")
    if isinstance(cause, SkyrouteError):  # a skyroute check ran inside a validator: its own sentence
        return str(cause)
    if kind == "json_invalid":
        at = f" at character {loc[0]}" if loc else ""
        return f"the request body is not valid JSON ({cause or 'decode error'}{at})."
    if kind == "missing":
        return f"the request needs {where}." if where else "the request needs a JSON body."
    if kind == "extra_forbidden":
        return f"{where} is not a field of this request."
    if kind in ("model_attributes_type", "dict_type", "model_type"):
        return f"{where} must be a JSON object." if where else "the request body must be a JSON object."
    msg = str(error.get("msg", "invalid value")).removeprefix("Value error, ").rstrip(".")
    return f"{where}: {msg}." if where else f"{msg}."


def _json_refusal(status: int, detail: str):
    return JSONResponse({"detail": detail}, status)


class _Limits:
    """ASGI middleware: the body's size (413) and arrival (408) limits, and the request's arrival time.

    A body is read here, within `max_body_bytes` and the time left of the
    request's `timeout_s`, and replayed to the app: a body that announces no
    length (chunked) is counted as it comes, so no request holds more.
    """

    def __init__(self, app, max_body_bytes: int, timeout_s: float):
        self.app, self.max_body_bytes, self.timeout_s = app, max_body_bytes, timeout_s

    def _too_large(self):
        return _json_refusal(413, f"the request body is larger than {self.max_body_bytes} bytes.")

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        scope[ARRIVED] = time.monotonic()
        length = dict(scope["headers"]).get(b"content-length")
        if length is not None and (not length.isdigit() or int(length) > self.max_body_bytes):
            return await self._too_large()(scope, receive, send)
        if scope["method"] not in ("POST", "PUT", "PATCH"):
            return await self.app(scope, receive, send)
        chunks: list[bytes] = []
        size = 0

        async def read() -> bool:
            nonlocal size
            while True:
                message = await receive()
                if message["type"] == "http.disconnect":
                    return False
                chunks.append(message.get("body", b""))
                size += len(chunks[-1])
                if size > self.max_body_bytes:
                    return False
                if not message.get("more_body", False):
                    return True

        try:
            complete = await asyncio.wait_for(read(), self.timeout_s)
        except TimeoutError:
            detail = f"the request body did not arrive within {self.timeout_s:g} s."
            return await _json_refusal(408, detail)(scope, receive, send)
        if size > self.max_body_bytes:
            return await self._too_large()(scope, receive, send)
        if not complete:
            return None  # the client has gone
        body, sent = b"".join(chunks), False

        async def replay():
            nonlocal sent
            if sent:
                return await receive()
            sent = True
            return {"type": "http.request", "body": body, "more_body": False}

        return await self.app(scope, replay, send)


#: The scope key of a request's arrival, ``time.monotonic()``.
ARRIVED = "skyroute.arrived_s"


def create_app(
    source: MapSource,
    *,
    max_body_bytes: int = MAX_BODY_BYTES,
    timeout_s: float = REQUEST_TIMEOUT_S,
    max_memory_bytes: float = REQUEST_MEMORY_BYTES,
) -> FastAPI:
    """The app for `source`; see the module's text.

    Parameters
    ----------
    max_body_bytes : int
        Largest request body, bytes (413 above).
    timeout_s : float
        Seconds from a request's arrival to its answer: a body not read by
        then gets 408, and a label search that would run past it stops with
        a 422 sentence.
    max_memory_bytes : float
        Memory of a request's label searches, bytes; a search stops with a
        422 sentence before it would take more.
    """
    timeout_s = check_timeout(timeout_s)
    if not max_memory_bytes > 0:
        raise InvalidInputError(f"the memory limit must be a positive number of bytes, got {max_memory_bytes!r}.")
    qm = source.qm
    image = map_image(qm)
    downloads, downloads_note = _downloads(qm)
    latlon_grid = _latlon_grid(qm)
    blocked = _blocked(qm)
    app = FastAPI(title="skyroute", version="1", description="Quality-aware UAV flights over one map.")
    app.add_middleware(_Limits, max_body_bytes=max_body_bytes, timeout_s=timeout_s)

    def budget(request: Request) -> SearchBudget:
        arrived = request.scope.get(ARRIVED, time.monotonic())
        return SearchBudget(max_memory_bytes=max_memory_bytes, deadline_s=arrived + timeout_s)

    @app.exception_handler(SkyrouteError)
    async def _sentence_of(_request: Request, err: SkyrouteError):
        return JSONResponse({"detail": str(err)}, 422)

    @app.exception_handler(RequestValidationError)
    async def _invalid(_request: Request, err: RequestValidationError):
        errors = err.errors()
        return JSONResponse({"detail": _sentence(errors[0]) if errors else "invalid request."}, 422)

    @app.get("/", include_in_schema=False)
    def page() -> FileResponse:
        return FileResponse(STATIC / "index.html")

    @app.get("/favicon.ico", include_in_schema=False)
    def favicon() -> FileResponse:
        return FileResponse(STATIC / "favicon.ico", media_type="image/vnd.microsoft.icon")

    @app.get("/api/map", response_model=MapInfo)
    def get_map() -> MapInfo:
        x0, y0 = qm.origin_m
        x1, y1 = x0 + qm.shape[0] * qm.resolution_m, y0 + qm.shape[1] * qm.resolution_m
        bounds_latlon = None
        sites = [dict(s) for s in source.sites_m]
        if qm.frame is not None:
            lat, lon = qm.frame.to_latlon(np.array([x0, x1]), np.array([y0, y1]))
            bounds_latlon = (float(lat[0]), float(lon[0]), float(lat[1]), float(lon[1]))
            for s in sites:
                a, b = qm.frame.to_latlon(np.array([s["x_m"]]), np.array([s["y_m"]]))
                s["lat"], s["lon"] = float(a[0]), float(b[0])
        return MapInfo(
            name=source.name,
            shape=qm.shape,
            resolution_m=qm.resolution_m,
            bounds_m=(x0, y0, x1, y1),
            bounds_latlon=bounds_latlon,
            threshold_db=qm.threshold_db,
            sinr_range_db=_sinr_range(qm),
            outage_share=float(qm.outage.mean()),
            sites=sites,
            tile_url=source.tile_url,
            image="/api/map.png",
            limits={"timeout_s": timeout_s, "memory_bytes": max_memory_bytes, "body_bytes": max_body_bytes},
            downloads=downloads,
            downloads_note=downloads_note,
            height_m=_height_of(qm),
            latlon_grid=latlon_grid,
            blocked=blocked,
            bounds=[BoundInfo(name=b.name, unit=b.unit, help=b.help) for b in BOUNDS],
        )

    @app.get("/api/map.png", include_in_schema=False)
    def get_image() -> Response:
        return Response(image, media_type="image/png")

    def _ends(source: Point, destination: Point) -> tuple[tuple[int, int], tuple[int, int]]:
        # An endpoint in a blocked cell is refused with the library's sentence, naming what blocks it.
        src, dst = source.cell(qm, "source"), destination.cell(qm, "destination")
        check_endpoints_free(qm.obstacles, source=src, destination=dst)
        return src, dst

    def _plan(req: PlanRequest, request: Request) -> Trajectory:
        # Checked by the library's own checks; with a bound, a choice of the grid search is refused by name.
        parse_alpha(req.alpha)
        _check_choice(req.model, MODELS, "model")
        _check_choice(req.algorithm, ALGORITHMS, "algorithm")
        bounds = {b.name: getattr(req, b.name) for b in BOUNDS if getattr(req, b.name) is not None}
        check_unbounded_choices(next(iter(bounds), None), model=(req.model, "additive"),
                                algorithm=(req.algorithm, "astar"))  # fmt: skip
        src, dst = _ends(req.source, req.destination)
        return plan_flight(
            qm, src, dst, alpha=req.alpha, model=req.model, algorithm=req.algorithm, speed_mps=req.speed_mps,
            budget=budget(request), **bounds,
        )  # fmt: skip

    @app.post("/api/plan", response_model=Path_)
    def post_plan(req: PlanRequest, request: Request) -> Path_:
        return _path(qm, _plan(req, request))

    @app.post("/api/pareto", response_model=FrontResponse)
    def post_pareto(req: ParetoRequest, request: Request) -> FrontResponse:
        src, dst = _ends(req.source, req.destination)
        front = pareto(qm, src, dst, speed_mps=req.speed_mps, budget=budget(request))
        return FrontResponse(
            points=[
                FrontPoint(
                    length_m=t.length_m,
                    outage_s=t.outage_s,
                    outage_m=t.outage_m,
                    waypoints_m=[(float(x), float(y)) for x, y in t.waypoints_m],
                )  # fmt: skip
                for t in front
            ]
        )

    @app.post("/api/export")
    def post_export(req: ExportRequest, request: Request) -> Response:
        _check_choice(req.format, EXPORT_FORMATS, "export format")
        options = export.ExportOptions(firmware=req.firmware, takeoff=req.takeoff, land=req.land)
        t = _plan(req, request)
        label, suffix, media = DOWNLOADS[req.format]
        if req.format == "json":
            text = json.dumps(export.flight_document(qm, t, source=source.name), indent=2) + "\n"
        else:
            qm.require_frame(f"the {label} download")
            flight = export.build_flight(export.plan_of(qm, t), qm=qm, smooth=req.smooth, alt_m=req.alt_m)
            text = export.render(flight, req.format, options)
        headers = {"Content-Disposition": f'attachment; filename="skyroute-flight{suffix}"'}
        return Response(text, media_type=media, headers=headers)

    app.mount("/static", StaticFiles(directory=STATIC), name="static")
    return app
