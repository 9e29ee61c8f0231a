"""skyroute serve: the API with FastAPI's TestClient, schemathesis against its schema, and the page in Chromium."""

import json
import os
import shutil
import socket
import threading
import time
from pathlib import Path

import numpy as np
import pytest

fastapi = pytest.importorskip("fastapi")
from fastapi.testclient import TestClient  # noqa: E402

import skyroute  # noqa: E402
from skyroute.geo import GeoFrame  # noqa: E402
from skyroute.web import MapSource, create_app  # noqa: E402

ARTEFACTS = Path(__file__).parent.parent / "test-artifacts"


@pytest.fixture(scope="module")
def paper():
    from skyroute.radio import Scenario, compute

    rm = compute(Scenario.paper())
    qm = rm.quality_map().with_frame(GeoFrame.at(48.137, 11.575))
    return MapSource.of(qm, "paper", rm)


@pytest.fixture(scope="module")
def client(paper):
    return TestClient(create_app(paper))


PLAN = {"source": {"i": 0, "j": 8}, "destination": {"i": 59, "j": 60}, "alpha": 1.3}


def test_map_plan_pareto_and_export_answer_as_the_library_does(client, paper):
    info = client.get("/api/map").json()
    assert info["shape"] == [61, 61] and info["bounds_latlon"] is not None and len(info["sites"]) == 19
    assert client.get(info["image"]).headers["content-type"] == "image/png"
    got = client.post("/api/plan", json=PLAN).json()
    t = skyroute.plan(paper.qm, (0, 8), (59, 60), alpha=1.3)
    assert got["cells"] == t.cells.tolist() and got["metrics"]["length_m"] == pytest.approx(t.length_m)
    assert got["metrics"]["cost"] == pytest.approx(t.cost) and len(got["latlon"]) == len(got["cells"])
    unbiased = {k: v for k, v in PLAN.items() if k != "alpha"}  # a bound takes no alpha
    bounded = client.post("/api/plan", json={**unbiased, "max_qod_s": 15}).json()
    assert bounded["model"] == "constrained" and bounded["metrics"]["max_qod_s"] <= 15 + 1e-9
    metres = client.post("/api/plan", json={**PLAN, "source": {"x_m": 805.0, "y_m": -1015.0}}).json()
    assert metres["cells"][0] == list(paper.qm.cell_of(805.0, -1015.0))
    front = client.post("/api/pareto", json={"source": PLAN["source"], "destination": PLAN["destination"]}).json()
    ref = skyroute.pareto(paper.qm, (0, 8), (59, 60))
    assert [p["length_m"] for p in front["points"]] == pytest.approx([x.length_m for x in ref])
    for fmt, check in (
        ("plan", lambda text: json.loads(text)["fileType"] == "Plan"),
        ("geojson", lambda text: json.loads(text)["type"] == "FeatureCollection"),
        ("kml", lambda text: "<kml" in text),
        ("wpl", lambda text: text.startswith("QGC WPL 110")),
        ("json", lambda text: json.loads(text)["cells"] == t.cells.tolist()),
    ):
        res = client.post("/api/export", json={**PLAN, "format": fmt})
        assert res.status_code == 200 and check(res.text), fmt
        assert "attachment" in res.headers["content-disposition"]
    page = client.get("/")
    assert "leaflet.js" in page.text and client.get("/static/leaflet/leaflet.js").status_code == 200
    assert client.get("/openapi.json").json()["paths"].keys() >= {"/api/map", "/api/plan", "/api/pareto", "/api/export"}


@pytest.mark.parametrize(
    "body, message",
    [
        ({**PLAN, "alpha": 0.5}, "alpha must be at least 1 (1 = shortest path), got 0.5."),
        ({**PLAN, "alpha": "big"}, "alpha must be a number >= 1 or 'inf', got 'big'."),
        ({**PLAN, "source": {"i": 0}}, "one pair"),
        ({**PLAN, "source": {"i": 0, "j": 1, "x_m": 3.0, "y_m": 1.0}}, "one pair"),
        ({**PLAN, "source": {"i": 500, "j": 8}}, "the source (500, 8) is outside"),
        ({**PLAN, "source": {"x_m": 1e7, "y_m": 0.0}}, "outside"),
        ({**PLAN, "model": "magic"}, "unknown model 'magic'; choose one of additive, paper."),
        ({**PLAN, "speed_mps": -1}, "the speed must be a positive number of m/s, got -1.0."),
        ({**PLAN, "alpha": 1.0, "max_qod_s": -1}, "max_qod_s must be a number >= 0, got -1.0."),
        ({**PLAN, "alpha": "inf", "source": {"i": 30, "j": 30}}, ""),
        ({**PLAN, "format": "docx"}, "format is not a field of this request."),
        ({"destination": PLAN["destination"]}, "the request needs source."),
        ([1, 2], "the request body must be a JSON object."),
    ],
)
def test_bad_requests_get_422_and_one_sentence(client, body, message):
    res = client.post("/api/plan", json=body)
    if res.status_code == 200:  # alpha = inf from a served cell may well find a path
        assert not message
        return
    assert res.status_code == 422
    detail = res.json()["detail"]
    assert isinstance(detail, str) and message in detail and detail.endswith(".") and "\n" not in detail


def test_the_api_says_what_the_command_line_says_from_the_same_checks(client, capsys, map_file):
    from conftest import run_cli

    from skyroute.search import parse_alpha

    code, _, err = run_cli(capsys, "plan", map_file, "--from", 5, 5, "--to", 45, 5, "--alpha", "0.5")
    with pytest.raises(skyroute.InvalidInputError) as library:
        parse_alpha(0.5)
    api = client.post("/api/plan", json={**PLAN, "alpha": 0.5}).json()["detail"]
    # The same sentence, in the library's names on the API and with the flag on the command line.
    assert code == 1 and err.strip() == f"error: --{api}" and api == str(library.value)
    assert api == "alpha must be at least 1 (1 = shortest path), got 0.5."
    for bad in (b'{"source": {"i": 0, "j": 8}, "destination": }', b"{", b"not json"):
        res = client.post("/api/plan", content=bad, headers={"content-type": "application/json"})
        detail = res.json()["detail"]
        assert res.status_code == 422 and detail.startswith("the request body is not valid JSON (")
        assert detail.endswith(").") and "\n" not in detail and detail.count(". ") == 0
    res = client.post("/api/export", json={**PLAN, "format": "docx"})
    assert res.status_code == 422 and res.json()["detail"] == (
        "unknown export format 'docx'; choose one of json, plan, wpl, geojson, kml, csv."
    )
    res = client.post("/api/export", json={**PLAN, "firmware": "betaflight"})
    assert res.json()["detail"] == "unknown firmware 'betaflight'; choose one of: px4, ardupilot."


def test_export_takes_the_command_lines_smooth_takeoff_and_land(client, paper):
    from skyroute import export

    t = skyroute.plan(paper.qm, (0, 8), (59, 60), alpha=1.3)
    for fmt in ("plan", "wpl", "kml"):
        for options in ({}, {"smooth": True}, {"takeoff": True, "land": True}, {"smooth": True, "land": True}):
            flight = export.build_flight(export.plan_of(paper.qm, t), qm=paper.qm, smooth=options.get("smooth", False))
            want = export.render(
                flight, fmt, export.ExportOptions(**{k: v for k, v in options.items() if k != "smooth"})
            )
            res = client.post("/api/export", json={**PLAN, "format": fmt, **options})
            assert res.status_code == 200 and res.text == want, (fmt, options)
    smooth = json.loads(client.post("/api/export", json={**PLAN, "smooth": True}).text)["mission"]["items"]
    turns = json.loads(client.post("/api/export", json=PLAN).text)["mission"]["items"]
    assert len(smooth) < len(turns)  # the smoothing reached the file
    both = json.loads(client.post("/api/export", json={**PLAN, "takeoff": True, "land": True}).text)["mission"]
    assert [both["items"][0]["command"], both["items"][-1]["command"]] == [22, 21]


def test_the_map_says_which_downloads_it_supports_and_how_to_get_the_rest(client):
    plain = TestClient(create_app(MapSource.of(skyroute.QualityMap.from_outage(np.zeros((10, 10), bool)), "plain")))
    info = plain.get("/api/map").json()
    assert [d["format"] for d in info["downloads"]] == ["json", "plan", "wpl", "geojson", "kml", "csv"]
    assert [d["available"] for d in info["downloads"]] == [True] + [False] * 5
    assert info["downloads_note"] == (
        "This map has no geo frame, so only JSON downloads; .plan, WPL, GeoJSON, KML, CSV need one: "
        "restart with skyroute serve --anchor LAT LON or --crs CODE."
    )
    framed = client.get("/api/map").json()
    assert all(d["available"] for d in framed["downloads"]) and framed["downloads_note"] is None
    assert framed["latlon_grid"] is not None and info["latlon_grid"] is None


def test_the_favicon_is_served(client):
    from PIL import Image

    res = client.get("/favicon.ico")
    assert res.status_code == 200 and res.headers["content-type"] == "image/vnd.microsoft.icon"
    import io

    icon = Image.open(io.BytesIO(res.content))
    assert icon.format == "ICO" and (32, 32) in icon.info["sizes"]
    assert '<link rel="icon" href="/favicon.ico">' in client.get("/").text


def test_a_search_that_would_pass_the_limits_is_stopped_with_one_sentence():
    rng = np.random.default_rng(0)
    big = MapSource.of(skyroute.QualityMap.from_outage(rng.random((300, 300)) < 0.3), "big")
    body = {"source": {"i": 0, "j": 0}, "destination": {"i": 299, "j": 299}}
    small = TestClient(create_app(big, max_memory_bytes=2**20))
    res = small.post("/api/pareto", json=body)
    assert res.status_code == 422 and "memory" in res.json()["detail"] and res.json()["detail"].endswith(".")
    # A deadline that has passed before the search starts: it stops at its first look at the clock.
    late = TestClient(create_app(big, timeout_s=1e-9))
    res = late.post("/api/plan", json={**body, "max_outage_s": 10.0})
    assert res.status_code == 422 and "time ran out" in res.json()["detail"]
    assert late.get("/api/map").json()["limits"]["timeout_s"] == 1e-9
    for kwargs, message in (({"timeout_s": 0}, "positive number of seconds"), ({"max_memory_bytes": -1}, "positive")):
        with pytest.raises(skyroute.InvalidInputError, match=message):
            create_app(big, **kwargs)


def test_serve_takes_the_frame_options_of_plan_and_refuses_a_volume_in_one_sentence(capsys, tmp_path, paper):
    from conftest import run_cli

    from skyroute.cli._mapoptions import GridOptions
    from skyroute.cli._serve import load_source
    from skyroute.volume import QualityVolume

    framed = load_source("paper", grid=GridOptions(anchor=(48.137, 11.575)))
    assert framed.qm.frame == GeoFrame.at(48.137, 11.575) and np.array_equal(framed.qm.outage, paper.qm.outage)
    assert load_source("paper").qm.frame is None
    QualityVolume.from_outage(np.zeros((4, 4, 2), bool), 10.0, [60.0, 90.0]).save(tmp_path / "vol.npz")
    for args, message in (
        ([tmp_path / "vol.npz"], "the page takes 2-D maps only"),
        (["paper", "--anchor", 48, 11, "--crs", "EPSG:32632"], "--anchor and --crs both give the geo frame"),
        (["paper", "--timeout", 0], "the timeout must be a positive number of seconds"),
        (["paper", "--max-memory", "lots"], "--max-memory takes a size such as 2G"),
        (["paper", "--tile-url", "http://127.0.0.1:9/{z}/{x}/{y}.png"], "give --anchor LAT LON or --crs CODE"),
    ):
        code, out, err = run_cli(capsys, "serve", *args)
        assert code == 1 and message in err and err.count("\n") == 1 and not out, args


def test_a_body_over_the_limit_is_refused_and_no_request_opens_a_file(paper):
    small = TestClient(create_app(paper, max_body_bytes=200))
    res = small.post("/api/plan", content=b"{" + b" " * 500 + b"}", headers={"content-type": "application/json"})
    assert res.status_code == 413 and "larger than 200 bytes" in res.json()["detail"]
    for path in ("/static/../../../etc/passwd", "/static/%2e%2e/%2e%2e/pyproject.toml"):
        assert small.get(path).status_code == 404
    assert "access-control-allow-origin" not in small.get("/api/map", headers={"Origin": "http://x"}).headers


def test_exports_need_a_frame_and_say_so():
    qm = skyroute.QualityMap.from_outage(np.zeros((10, 10), dtype=bool))
    c = TestClient(create_app(MapSource.of(qm, "plain")))
    body = {"source": {"i": 0, "j": 0}, "destination": {"i": 9, "j": 9}}
    res = c.post("/api/export", json={**body, "format": "plan"})
    assert res.status_code == 422 and "geo frame" in res.json()["detail"]
    assert c.post("/api/export", json={**body, "format": "json"}).status_code == 200
    assert c.get("/api/map").json()["bounds_latlon"] is None


schemathesis = pytest.importorskip("schemathesis")


@pytest.fixture(scope="module")
def schema(paper):
    return schemathesis.openapi.from_asgi("/openapi.json", create_app(paper))


def test_no_generated_request_gets_a_server_error(schema):
    from hypothesis import HealthCheck, given, settings
    from schemathesis.checks import not_a_server_error

    for operation in schema.get_all_operations():
        op = operation.ok()

        @settings(max_examples=40, deadline=None, suppress_health_check=list(HealthCheck))
        @given(case=op.as_strategy())
        def run(case):
            case.call_and_validate(checks=[not_a_server_error])

        run()


def _chromium() -> str | None:
    return next((p for p in (shutil.which("chromium"), shutil.which("chromium-browser")) if p), None)


def _serving(source):
    """Serve `source` on a free local port in a thread: yields its base URL."""
    uvicorn = pytest.importorskip("uvicorn")
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    srv = uvicorn.Server(uvicorn.Config(create_app(source), host="127.0.0.1", port=port, log_level="warning"))
    thread = threading.Thread(target=srv.run, daemon=True)
    thread.start()
    for _ in range(200):
        if srv.started:
            break
        time.sleep(0.05)
    yield f"http://127.0.0.1:{port}"
    srv.should_exit = True
    thread.join(timeout=10)


def _launch(p):
    """Debian's Chromium, headless, with no background traffic."""
    return p.chromium.launch(
        executable_path=_chromium(), headless=True,
        args=["--disable-background-networking", "--no-first-run", "--disable-gpu"]
        + (["--no-sandbox"] if os.geteuid() == 0 else []),
    )  # fmt: skip


def _on_page(page, lat, lng):
    """The page's pixel of Leaflet coordinates (lat, lng): metres (y, x) in CRS.Simple, degrees on the Earth."""
    return page.evaluate(
        "([a, b]) => { const p = window.skyroute.map.latLngToContainerPoint(L.latLng(a, b));"
        " const r = document.getElementById('map').getBoundingClientRect();"
        " return [p.x + r.left, p.y + r.top]; }",
        [float(lat), float(lng)],
    )


def _click(page, lat, lng):
    """Click the map at Leaflet coordinates (lat, lng)."""
    page.mouse.click(*_on_page(page, lat, lng))


def _move(page, lat, lng):
    """Move the mouse over the map to Leaflet coordinates (lat, lng)."""
    page.mouse.move(*_on_page(page, lat, lng))


@pytest.fixture(scope="module")
def server(paper):
    yield from _serving(paper)


@pytest.mark.skipif(_chromium() is None, reason="Chromium is not installed (apt-get install chromium)")
def test_the_page_plans_with_two_clicks_and_the_slider_and_downloads_a_plan(server, client, paper):
    sync_api = pytest.importorskip("playwright.sync_api")
    ARTEFACTS.mkdir(exist_ok=True)
    with sync_api.sync_playwright() as p:
        browser = _launch(p)
        page = browser.new_page(viewport={"width": 1200, "height": 800}, accept_downloads=True)
        failed = []
        page.on("response", lambda r: failed.append(r.url) if r.status >= 400 else None)
        page.goto(server + "/")
        page.wait_for_function("window.skyroute && window.skyroute.ready === true")
        assert not page.locator("#front-chart").is_visible()  # no empty box before a front is asked for
        assert not page.locator("#bound-value").is_visible()

        _click(page, -1015.0, 805.0)
        _click(page, -495.0, 1395.0)
        page.wait_for_function("window.skyroute.planCount >= 1 && window.skyroute.pending === 0")
        sent = page.evaluate("window.skyroute.lastRequest")
        shown = page.evaluate("window.skyroute.lastPlan")
        direct = client.post("/api/plan", json=sent).json()
        assert shown["cells"] == direct["cells"] and shown["metrics"] == direct["metrics"]
        table = page.inner_text("#metrics")
        assert f"{direct['metrics']['length_m']:.1f} m" in table
        assert page.locator("path.leaflet-interactive").count() >= 1  # the drawn path
        # The from/to fields and the cursor's readout in lat/lon on a map with a frame, as the frame converts.
        frame = paper.qm.frame
        x, y = sent["source"]["x_m"], sent["source"]["y_m"]
        lat, lon = (float(v[0]) for v in frame.to_latlon(np.array([x]), np.array([y])))
        field = [float(v) for v in page.input_value("#src").split()]
        assert field == pytest.approx([lat, lon], abs=2e-6)
        _move(page, -700.0, 1000.0)
        readout = page.inner_text("#cursor")
        lat, lon = (float(v[0]) for v in frame.to_latlon(np.array([1000.0]), np.array([-700.0])))
        assert f"{lat:.5f}" in readout and f"{lon:.5f}" in readout and "x 1000 m, y -700 m" in readout
        # The scale bar: its label in metres over its width in pixels is the map's scale (CRS.Simple: 2**zoom px a m).
        scale = page.locator(".leaflet-control-scale-line")
        text, width = scale.inner_text(), scale.evaluate("e => e.getBoundingClientRect().width")
        metres = float(text.split()[0]) * (1000 if text.endswith(" km") else 1)
        zoom = page.evaluate("window.skyroute.map.getZoom()")
        assert metres * 2**zoom == pytest.approx(width, abs=1.5) and text.endswith("m")
        before = page.evaluate("window.skyroute.lastPlan.cells")
        page.evaluate("""() => { const s = document.getElementById('alpha'); s.value = String(s.max);
                                 s.dispatchEvent(new Event('input')); }""")
        page.wait_for_function("window.skyroute.planCount >= 2 && window.skyroute.pending === 0")
        after = page.evaluate("window.skyroute.lastPlan")
        assert after["alpha"] == "inf" and after["cells"] != before
        page.click("#front")
        page.wait_for_function("window.skyroute.front !== null && window.skyroute.pending === 0")
        assert page.locator("#front-current").count() == 1 and page.locator("#front-chart").is_visible()
        # Tick values on both axes, round numbers that span the front's outage times and lengths.
        front = page.evaluate("window.skyroute.front")
        for cls, key in (("tick-x", "outage_s"), ("tick-y", "length_m")):
            ticks = [float(t) for t in page.locator(f"#front-chart text.{cls}").all_text_contents()]
            values = [q[key] for q in front] + [after["metrics"][key]]
            step = ticks[1] - ticks[0]
            assert len(ticks) >= 2 and ticks == sorted(ticks) and min(values) - step < ticks[0], cls
            assert ticks[-1] < max(values) + step and ticks[0] <= max(values) and ticks[-1] >= min(values), cls
        # The bound's value box has a label, and shows only with a bound.
        page.select_option("#bound", "max_qod_s")
        assert page.locator("#bound-value").is_visible()
        assert page.inner_text("#bound-value-label").startswith("at most")
        page.wait_for_function("window.skyroute.pending === 0")
        page.select_option("#bound", "")
        page.wait_for_function("window.skyroute.pending === 0")
        with page.expect_download() as download:
            page.click("#downloads button[data-format='plan']")
        doc = json.loads(Path(download.value.path()).read_text())
        assert doc["fileType"] == "Plan" and len(doc["mission"]["items"]) >= 2
        _move(page, -760.0, 1150.0)  # the cursor's readout in the picture (docs/images/serve.png)
        page.screenshot(path=str(ARTEFACTS / "serve.png"))
        browser.close()
    assert not failed  # the favicon included: no request of the page went unanswered
    assert (ARTEFACTS / "serve.png").stat().st_size > 10_000


@pytest.fixture(scope="module")
def geo_server(paper):
    # Tiles from a port where nothing listens: the page must work without them, and nothing leaves the machine.
    yield from _serving(MapSource(paper.qm, "paper on the Earth", paper.sites_m, "http://127.0.0.1:9/{z}/{x}/{y}.png"))


@pytest.mark.skipif(_chromium() is None, reason="Chromium is not installed (apt-get install chromium)")
def test_with_a_tile_url_the_page_plans_in_latitude_and_longitude(geo_server, client, paper):
    sync_api = pytest.importorskip("playwright.sync_api")
    with sync_api.sync_playwright() as p:
        browser = _launch(p)
        page = browser.new_page(viewport={"width": 1200, "height": 800})
        page.goto(geo_server + "/")
        page.wait_for_function("window.skyroute && window.skyroute.ready === true")
        lat, lon = paper.qm.frame.to_latlon(np.array([805.0, 1395.0]), np.array([-1015.0, -495.0]))
        for a, b in zip(lat, lon, strict=True):
            _click(page, a, b)
        page.wait_for_function("window.skyroute.planCount >= 1 && window.skyroute.pending === 0")
        sent = page.evaluate("window.skyroute.lastRequest")
        assert set(sent["source"]) == {"lat", "lon"}
        shown = page.evaluate("window.skyroute.lastPlan")
        assert shown["cells"] == client.post("/api/plan", json=sent).json()["cells"]
        assert shown["cells"][0] == list(paper.qm.cell_of(805.0, -1015.0))
        assert page.locator("path.leaflet-interactive").count() >= 1
        browser.close()


KML = "{http://www.opengis.net/kml/2.2}"


def _check_download(fmt: str, path: Path, shown: dict, oracle) -> None:
    """The file of the `fmt` download of the flight `shown` (the page's plan): its reader's rules, and its ends
    where `oracle` (x_m, y_m -> lat, lon, by pyproj) puts the flight's first and last waypoints."""
    import csv
    import xml.etree.ElementTree as ET

    import geojson
    from pymavlink import mavwp
    from test_export import check_qgc_plan

    first, last = oracle(*shown["waypoints_m"][0]), oracle(*shown["waypoints_m"][-1])
    text = path.read_text()
    if fmt == "json":
        assert json.loads(text)["cells"] == shown["cells"]
        return
    if fmt == "plan":
        items = [i for i in check_qgc_plan(json.loads(text)) if i["command"] == 16]
        ends = [items[0]["params"][4:6], items[-1]["params"][4:6]]
    elif fmt == "wpl":
        loader = mavwp.MAVWPLoader()
        n = loader.load(str(path))
        points = [loader.wp(k) for k in range(1, n) if loader.wp(k).command == 16]
        ends = [[points[0].x, points[0].y], [points[-1].x, points[-1].y]]
    elif fmt == "geojson":
        doc = geojson.loads(text)
        assert doc.is_valid, doc.errors()
        route = doc["features"][0]["geometry"]["coordinates"]
        ends = [route[0][1::-1], route[-1][1::-1]]
    elif fmt == "kml":
        root = ET.fromstring(text)
        assert root.tag == KML + "kml"
        line = root.find(f".//{KML}LineString/{KML}coordinates").text.split()
        ends = [[float(v) for v in c.split(",")[1::-1]] for c in (line[0], line[-1])]
    else:
        rows = list(csv.DictReader(text.splitlines()))
        ends = [[float(r["lat"]), float(r["lon"])] for r in (rows[0], rows[-1])]
    assert np.allclose(ends, [first, last], atol=1e-7), fmt  # 1e-7 degree: about a centimetre


@pytest.fixture(scope="module")
def geotiff(tmp_path_factory):
    """A GeoTIFF map in UTM zone 32N (its frame from the file), 40 x 30 cells of 25 m, an outage band across."""
    rasterio = pytest.importorskip("rasterio")
    from rasterio.transform import Affine

    sinr = np.full((30, 40), 6.0)  # rows north to south
    sinr[10:18, 5:35] = -9.0
    path = tmp_path_factory.mktemp("tif") / "munich.tif"
    transform = Affine(25.0, 0, 690_000.0, 0, -25.0, 5_336_000.0)
    with rasterio.open(path, "w", driver="GTiff", width=40, height=30, count=1, dtype="float64",
                       crs="EPSG:32632", transform=transform) as dst:  # fmt: skip
        dst.write(sinr, 1)
    return path


@pytest.mark.skipif(_chromium() is None, reason="Chromium is not installed (apt-get install chromium)")
def test_every_download_of_the_page_opens_in_its_reader(geotiff):
    """skyroute serve (the default map with --anchor, and a GeoTIFF), each download button clicked, each file read."""
    sync_api = pytest.importorskip("playwright.sync_api")
    pyproj = pytest.importorskip("pyproj")
    from serving import cli_server

    anchor = "+proj=aeqd +lat_0=48.137 +lon_0=11.575 +x_0=0 +y_0=0 +ellps=WGS84 +units=m +no_defs"
    cases = [  # the default map flies at its scenario's height; a GeoTIFF knows none: the page asks for one
        (["paper", "--anchor", "48.137", "11.575"], anchor, [], None),
        ([str(geotiff)], "EPSG:32632", ["takeoff", "land", "smooth"], 80.0),
    ]
    with sync_api.sync_playwright() as p:
        browser = _launch(p)
        for args, crs, boxes, height_m in cases:
            to_latlon = pyproj.Transformer.from_crs(crs, "EPSG:4326", always_xy=True)

            def oracle(x, y, to_latlon=to_latlon):
                lon, lat = to_latlon.transform(x, y)
                return lat, lon

            with cli_server(*args) as (base, _):
                page = browser.new_page(viewport={"width": 1200, "height": 800}, accept_downloads=True)
                page.goto(base + "/")
                page.wait_for_function("window.skyroute && window.skyroute.ready === true")
                info = page.evaluate("window.skyroute.info")
                off = page.eval_on_selector_all("#downloads button", "bs => bs.filter(b => b.disabled).length")
                if height_m is None:
                    assert info["downloads_note"] is None and page.inner_text("#downloads-note") == "" and off == 0
                    assert float(page.input_value("#alt")) == info["height_m"]
                    height_m = info["height_m"]
                else:
                    assert off == 5 and page.inner_text("#downloads-note") == info["downloads_note"]
                    assert info["downloads_note"].startswith("This map gives no flight height: type one")
                    page.fill("#alt", f"{height_m:g}")
                    assert page.inner_text("#downloads-note") == ""
                x0, y0, x1, y1 = info["bounds_m"]
                _click(page, y0 + 0.1 * (y1 - y0), x0 + 0.1 * (x1 - x0))
                _click(page, y0 + 0.9 * (y1 - y0), x0 + 0.85 * (x1 - x0))
                page.wait_for_function("window.skyroute.planCount >= 1 && window.skyroute.pending === 0")
                for box in boxes:
                    page.check(f"#{box}")
                shown = page.evaluate("window.skyroute.lastPlan")
                buttons = page.locator("#downloads button")
                formats = [buttons.nth(k).get_attribute("data-format") for k in range(buttons.count())]
                assert formats == ["json", "plan", "wpl", "geojson", "kml", "csv"]
                for fmt in formats:
                    with page.expect_download() as download:
                        page.click(f"#downloads button[data-format='{fmt}']")
                    path = Path(download.value.path())
                    _check_download(fmt, path, shown, oracle)
                    if fmt == "plan":
                        items = json.loads(path.read_text())["mission"]["items"]
                        assert all(i["params"][6] == height_m for i in items if i["command"] == 16)
                        assert ([items[0]["command"], items[-1]["command"]] == [22, 21]) == bool(boxes)
                page.close()
        browser.close()


@pytest.mark.skipif(_chromium() is None, reason="Chromium is not installed (apt-get install chromium)")
def test_on_a_map_without_a_frame_the_page_says_how_to_turn_the_downloads_on(paper):
    sync_api = pytest.importorskip("playwright.sync_api")
    plain = MapSource(paper.qm.with_frame(None), "paper without a frame", paper.sites_m)
    for base in _serving(plain):
        with sync_api.sync_playwright() as p:
            browser = _launch(p)
            page = browser.new_page(viewport={"width": 1200, "height": 800})
            page.goto(base + "/")
            page.wait_for_function("window.skyroute && window.skyroute.ready === true")
            note = page.inner_text("#downloads-note")
            assert "--anchor LAT LON or --crs CODE" in note and page.locator("#downloads-note").is_visible()
            enabled = page.eval_on_selector_all(
                "#downloads button", "bs => bs.map(b => [b.dataset.format, !b.disabled])"
            )
            assert enabled == [["json", True]] + [[f, False] for f in ("plan", "wpl", "geojson", "kml", "csv")]
            assert page.get_attribute("#downloads button[data-format='kml']", "title") == note
            _click(page, -1015.0, 805.0)
            _click(page, -495.0, 1395.0)
            page.wait_for_function("window.skyroute.planCount >= 1 && window.skyroute.pending === 0")
            assert page.input_value("#src") == "805 -1015"  # metres, on a map without a frame
            _move(page, -700.0, 1000.0)
            assert page.inner_text("#cursor") == "x 1000 m, y -700 m"
            browser.close()


# -- The airspace: the map's blocked cells drawn, and an endpoint in one refused ----------------------------------


def _zoned(paper):
    """The paper's map (with its frame) with two no-fly zones: a helipad and a stadium (cells of 10 m)."""
    from skyroute.obstacles import Obstacle

    qm = paper.qm
    helipad, stadium = np.zeros(qm.shape, dtype=bool), np.zeros(qm.shape, dtype=bool)
    helipad[20:30, 20:30] = True  # x 1000 to 1100 m, y -900 to -800 m
    stadium[40:48, 5:15] = True  # x 1200 to 1280 m, y -1050 to -950 m
    stadium[43:45, 9:11] = False  # a hole, where a flight may go
    zone = Obstacle.from_mask(helipad, "helipad", "zone", {"reason": "hospital helipad"})
    return MapSource(qm.with_blocked(zone).with_blocked(stadium, name="stadium", kind="zone"), "zoned", paper.sites_m)


def test_the_api_gives_the_zones_and_refuses_an_endpoint_in_one_with_the_librarys_sentence(paper):
    from skyroute.search._checks import check_endpoints_free

    zoned = _zoned(paper)
    client = TestClient(create_app(zoned))
    info = client.get("/api/map").json()
    helipad, stadium = info["blocked"]
    assert (helipad["name"], helipad["kind"], helipad["key"], helipad["reason"]) == (
        "helipad", "zone", "no-fly", "hospital helipad"
    )  # fmt: skip
    assert helipad["label"] == "the no-fly zone 'helipad'" and helipad["n_cells"] == 100
    assert helipad["rings_m"] == [[[1000, -900], [1100, -900], [1100, -800], [1000, -800], [1000, -900]]]
    outer, hole = stadium["rings_m"]
    assert outer == [[1200, -1050], [1280, -1050], [1280, -950], [1200, -950], [1200, -1050]]
    assert sorted(map(tuple, hole[:-1])) == [(1230, -1010), (1230, -990), (1250, -1010), (1250, -990)]
    assert stadium["n_cells"] == 76 and stadium["reason"] is None
    # The same corners in lat/lon, as the frame converts them.
    frame = zoned.qm.frame
    for ring, latlon in zip(stadium["rings_m"], stadium["rings_latlon"], strict=True):
        lat, lon = frame.to_latlon(np.array(ring)[:, 0], np.array(ring)[:, 1])
        assert np.array(latlon) == pytest.approx(np.column_stack([lat, lon]), abs=1e-12)
    assert TestClient(create_app(paper)).get("/api/map").json()["blocked"] == []  # a map without any
    inside = {"x_m": 1050.0, "y_m": -850.0}  # cell (25, 25), in the helipad
    with pytest.raises(skyroute.InvalidInputError) as library:
        check_endpoints_free(zoned.qm.obstacles, source=(25, 25))
    assert str(library.value) == "the source (25, 25) lies in the no-fly zone 'helipad', which no flight may enter."
    for path, body in (
        ("/api/plan", {**PLAN, "source": inside}),
        ("/api/pareto", {"source": inside, "destination": PLAN["destination"]}),
        ("/api/export", {**PLAN, "source": inside, "format": "plan"}),
    ):
        res = client.post(path, json=body)
        assert res.status_code == 422 and res.json()["detail"] == str(library.value), path
    res = client.post("/api/plan", json={**PLAN, "destination": {"i": 41, "j": 6}})
    assert res.json()["detail"] == (
        "the destination (41, 6) lies in the no-fly zone 'stadium', which no flight may enter."
    )
    # The stadium's hole is free but enclosed: a flight may not reach it, and the refusal names every zone that
    # borders the cells the source reaches (both, here).
    res = client.post("/api/plan", json={**PLAN, "destination": {"i": 43, "j": 9}})
    assert res.status_code == 422 and res.json()["detail"] == (
        "no path from (0, 8) to (43, 9): every cell reachable from (0, 8) is closed off by the no-fly zone 'helipad' "
        "and the no-fly zone 'stadium'."
    )
    assert client.post("/api/plan", json={**PLAN, "destination": {"i": 35, "j": 20}}).status_code == 200


@pytest.mark.skipif(_chromium() is None, reason="Chromium is not installed (apt-get install chromium)")
def test_the_page_draws_the_zones_and_refuses_a_click_inside_one(paper):
    sync_api = pytest.importorskip("playwright.sync_api")
    zoned = _zoned(paper)
    frame = zoned.qm.frame
    on_earth = MapSource(zoned.qm, "zoned on the Earth", zoned.sites_m, "http://127.0.0.1:9/{z}/{x}/{y}.png")
    with sync_api.sync_playwright() as p:
        browser = _launch(p)
        for source in (zoned, on_earth):
            geo = source.tile_url is not None

            def at(x_m, y_m, geo=geo):  # Leaflet's (lat, lng) of a point in metres
                if not geo:
                    return y_m, x_m
                lat, lon = frame.to_latlon(np.array([x_m]), np.array([y_m]))
                return float(lat[0]), float(lon[0])

            for url in _serving(source):
                page = browser.new_page(viewport={"width": 1200, "height": 800})
                sent = []
                page.on("request", lambda r, sent=sent: sent.append(r.url) if "/api/plan" in r.url else None)
                page.goto(url + "/")
                page.wait_for_function("window.skyroute && window.skyroute.ready === true")
                assert page.locator("path.blocked-zone").count() == 2
                assert sorted(page.locator(".zone-name").all_inner_texts()) == ["helipad", "stadium"]
                assert "helipad and stadium" in page.inner_text("#legend")
                _click(page, *at(1050.0, -850.0))  # in the helipad
                message = page.inner_text("#status")
                assert message == (
                    "The source would lie in the no-fly zone 'helipad', which no flight may enter: click outside it."
                )
                assert page.evaluate("window.skyroute.source") is None
                _click(page, *at(805.0, -1015.0))  # cell (0, 8)
                assert page.evaluate("window.skyroute.source") is not None and page.inner_text("#status") == ""
                _click(page, *at(1215.0, -1035.0))  # in the stadium
                assert "the no-fly zone 'stadium'" in page.inner_text("#status") and "destination" in page.inner_text(
                    "#status"
                )
                assert page.evaluate("window.skyroute.destination") is None and not sent
                _click(page, *at(1245.0, -995.0))  # in the stadium's hole: free, but enclosed by the stadium
                page.wait_for_function("window.skyroute.pending === 0 && document.querySelector('#status').textContent")
                assert page.inner_text("#status").endswith(
                    "closed off by the no-fly zone 'helipad' and the no-fly zone 'stadium'."
                )
                _click(page, *at(805.0, -1015.0))  # the source again, then a free cell beside the helipad
                _click(page, *at(1155.0, -895.0))
                page.wait_for_function("window.skyroute.planCount >= 1 && window.skyroute.pending === 0")
                assert page.evaluate("window.skyroute.lastPlan.cells").pop() == [35, 20]
                page.close()
        browser.close()


def test_every_bound_of_the_registry_is_a_request_field_and_plans_as_the_library(client, paper):
    from skyroute.rules import BOUNDS

    schema = client.get("/openapi.json").json()["components"]["schemas"]["PlanRequest"]["properties"]
    assert [b.name for b in BOUNDS if b.name in schema] == [b.name for b in BOUNDS]
    info = client.get("/api/map").json()
    assert [b["name"] for b in info["bounds"]] == [b.name for b in BOUNDS]
    unbiased = {k: v for k, v in PLAN.items() if k != "alpha"}
    got = client.post("/api/plan", json={**unbiased, "max_length_pct": 10}).json()
    t = skyroute.plan(paper.qm, (0, 8), (59, 60), max_length_pct=10)
    shortest = skyroute.plan(paper.qm, (0, 8), (59, 60))
    assert got["model"] == "constrained" and got["cells"] == t.cells.tolist()
    assert got["metrics"]["length_m"] <= 1.1 * shortest.length_m + 1e-6
    bad = client.post("/api/plan", json={**unbiased, "max_length_m": -3})
    assert bad.status_code == 422 and "max_length_m must be a number >= 0" in bad.json()["detail"]
