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
    bounded = client.post("/api/plan", json={**PLAN, "max_qod_s": 15}).json()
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
        ({**PLAN, "alpha": 0.5}, "alpha"),
        ({**PLAN, "alpha": "big"}, "alpha"),
        ({**PLAN, "source": {"i": 0}}, "one pair"),
        ({**PLAN, "source": {"i": 0, "j": 1, "x_m": 3.0, "y_m": 1.0}}, "one pair"),
        ({**PLAN, "source": {"i": 500, "j": 8}}, "the source (500, 8) is outside"),
        ({**PLAN, "source": {"x_m": 1e7, "y_m": 0.0}}, "outside"),
        ({**PLAN, "model": "magic"}, "model"),
        ({**PLAN, "speed_mps": -1}, "speed_mps"),
        ({**PLAN, "alpha": "inf", "source": {"i": 30, "j": 30}}, ""),
        ({**PLAN, "format": "docx"}, "format: Extra inputs"),
        ({"destination": PLAN["destination"]}, "source"),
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


def _click(page, lat, lng):
    """Click the map at Leaflet coordinates (lat, lng): metres (y, x) in CRS.Simple, degrees on the Earth."""
    pt = page.evaluate(
        "([a, b]) => { const p = window.skyroute.map.latLngToContainerPoint(L.latLng(a, b));"
        " const r = document.getElementById('map').getBoundingClientRect();"
        " return [p.x + r.left, p.y + r.top]; }",
        [float(lat), float(lng)],
    )
    page.mouse.click(pt[0], pt[1])


@pytest.fixture(scope="module")
def server(paper):
    yield from _serving(paper)


@pytest.mark.skipif(_chromium() is None, reason="Chromium is not installed (apt-get install chromium)")
def test_the_page_plans_with_two_clicks_and_the_slider_and_downloads_a_plan(server, client):
    sync_api = pytest.importorskip("playwright.sync_api")
    ARTEFACTS.mkdir(exist_ok=True)
    with sync_api.sync_playwright() as p:
        browser = _launch(p)
        page = browser.new_page(viewport={"width": 1200, "height": 800}, accept_downloads=True)
        page.goto(server + "/")
        page.wait_for_function("window.skyroute && window.skyroute.ready === true")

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
        before = page.evaluate("window.skyroute.lastPlan.cells")
        page.evaluate("""() => { const s = document.getElementById('alpha'); s.value = String(s.max);
                                 s.dispatchEvent(new Event('input')); }""")
        page.wait_for_function("window.skyroute.planCount >= 2 && window.skyroute.pending === 0")
        after = page.evaluate("window.skyroute.lastPlan")
        assert after["alpha"] == "inf" and after["cells"] != before
        page.click("#front")
        page.wait_for_function("window.skyroute.front !== null && window.skyroute.pending === 0")
        assert page.locator("#front-current").count() == 1
        with page.expect_download() as download:
            page.click("#downloads button[data-format='plan']")
        doc = json.loads(Path(download.value.path()).read_text())
        assert doc["fileType"] == "Plan" and len(doc["mission"]["items"]) >= 2
        page.screenshot(path=str(ARTEFACTS / "serve.png"))
        browser.close()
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
