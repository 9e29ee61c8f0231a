"""The FastAPI app of ``skyroute serve``: one page and a JSON API over one map.

The map is chosen when the app is made (:func:`create_app`); no request
names a file. Every request is checked by pydantic models and then by the
same functions as the command line, whose one-sentence errors come back as
HTTP 422 ``{"detail": sentence}``. A request body above `max_body_bytes` is
refused (413) before it is read, and every label search runs within a
per-request :class:`~skyroute.search.SearchBudget` (time and memory). CORS
is off: the page is served by the app itself.
"""

from __future__ import annotations

import io
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, JSONResponse, Response
from fastapi.staticfiles import StaticFiles
from pydantic import BaseModel, ConfigDict, Field, model_validator

from .. import plan as plan_flight
from ..errors import SkyrouteError
from ..metrics import Trajectory
from ..qmap import QualityMap
from ..search import SearchBudget
from ..tradeoffs import pareto

__all__ = ["MapSource", "create_app", "STATIC"]

STATIC = Path(__file__).parent / "static"
#: Largest request body, bytes.
MAX_BODY_BYTES = 64 * 1024
#: Per-request limits of the label searches (Pareto front, outage bounds).
REQUEST_TIMEOUT_S = 20.0
REQUEST_MEMORY_BYTES = 512 * 2**20
EXPORT_FORMATS = ("json", "plan", "wpl", "geojson", "kml", "csv")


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


Alpha = Annotated[float, Field(ge=1.0)] | Literal["inf"]


class PlanRequest(_Model):
    """One flight: the endpoints, the model, and alpha or an outage bound."""

    source: Point
    destination: Point
    model: Literal["additive", "paper"] = "additive"
    algorithm: Literal["dijkstra", "astar"] = "astar"
    alpha: Alpha = 1.0
    max_qod_s: Annotated[float, Field(gt=0, le=1e6)] | None = None
    max_outage_s: Annotated[float, Field(ge=0, le=1e6)] | None = None
    speed_mps: Annotated[float, Field(gt=0, le=1000)] = 10.0


class ExportRequest(PlanRequest):
    format: Literal["json", "plan", "wpl", "geojson", "kml", "csv"] = "plan"
    alt_m: Annotated[float, Field(ge=0, le=10_000)] | None = None


class ParetoRequest(_Model):
    source: Point
    destination: Point
    speed_mps: Annotated[float, Field(gt=0, le=1000)] = 10.0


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


def _budget() -> SearchBudget:
    return SearchBudget.with_timeout(REQUEST_TIMEOUT_S, max_memory_bytes=REQUEST_MEMORY_BYTES)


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


def create_app(source: MapSource, *, max_body_bytes: int = MAX_BODY_BYTES) -> FastAPI:
    """The app for `source`; see the module's text."""
    qm = source.qm
    image = map_image(qm)
    app = FastAPI(title="skyroute", version="1", description="Quality-aware UAV flights over one map.")

    @app.middleware("http")
    async def _limit_body(request: Request, call_next):
        length = request.headers.get("content-length")
        if length is not None and (not length.isdigit() or int(length) > max_body_bytes):
            return JSONResponse({"detail": f"the request body is larger than {max_body_bytes} bytes."}, 413)
        if request.method in ("POST", "PUT") and length is None:
            body = await request.body()
            if len(body) > max_body_bytes:
                return JSONResponse({"detail": f"the request body is larger than {max_body_bytes} bytes."}, 413)
        return await call_next(request)

    @app.exception_handler(SkyrouteError)
    async def _sentence(_request: Request, err: SkyrouteError):
        return JSONResponse({"detail": str(err)}, 422)

    @app.exception_handler(RequestValidationError)
    async def _invalid(_request: Request, err: RequestValidationError):
        first = err.errors()[0] if err.errors() else {"loc": (), "msg": "invalid request"}
        where = ".".join(str(p) for p in first.get("loc", ()) if p != "body")
        msg = str(first.get("msg", "invalid value")).removeprefix("Value error, ")
        return JSONResponse({"detail": f"{where}: {msg}." if where else f"{msg}."}, 422)

    @app.get("/", include_in_schema=False)
    def page() -> FileResponse:
        return FileResponse(STATIC / "index.html")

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
            limits={"timeout_s": REQUEST_TIMEOUT_S, "memory_bytes": REQUEST_MEMORY_BYTES, "body_bytes": max_body_bytes},
        )

    @app.get("/api/map.png", include_in_schema=False)
    def get_image() -> Response:
        return Response(image, media_type="image/png")

    def _plan(req: PlanRequest) -> Trajectory:
        bounded = req.max_qod_s is not None or req.max_outage_s is not None
        src, dst = req.source.cell(qm, "source"), req.destination.cell(qm, "destination")
        return plan_flight(
            qm, src, dst, alpha=1.0 if bounded else req.alpha, model=req.model, algorithm=req.algorithm,
            speed_mps=req.speed_mps, budget=_budget(), max_qod_s=req.max_qod_s, max_outage_s=req.max_outage_s,
        )  # fmt: skip

    @app.post("/api/plan", response_model=Path_)
    def post_plan(req: PlanRequest) -> Path_:
        return _path(qm, _plan(req))

    @app.post("/api/pareto", response_model=FrontResponse)
    def post_pareto(req: ParetoRequest) -> FrontResponse:
        front = pareto(
            qm,
            req.source.cell(qm, "source"),
            req.destination.cell(qm, "destination"),
            speed_mps=req.speed_mps,
            budget=_budget(),
        )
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
    def post_export(req: ExportRequest) -> Response:
        import json

        from .. import export

        t = _plan(req)
        if req.format == "json":
            text = json.dumps(export.flight_document(qm, t, source=source.name), indent=2) + "\n"
            media, suffix = "application/json", ".json"
        else:
            qm.require_frame("an export to a mission format")
            flight = export.build_flight(export.plan_of(qm, t), qm=qm, alt_m=req.alt_m)
            text = export.render(flight, req.format, export.ExportOptions())
            suffix = {"plan": ".plan", "wpl": ".waypoints", "geojson": ".geojson", "kml": ".kml", "csv": ".csv"}[
                req.format
            ]
            media = "application/json" if req.format in ("plan", "geojson") else "text/plain"
        headers = {"Content-Disposition": f'attachment; filename="skyroute-flight{suffix}"'}
        return Response(text, media_type=media, headers=headers)

    app.mount("/static", StaticFiles(directory=STATIC), name="static")
    return app
