"""Every option of the faces, on a map and on a volume, with and without each bound: applied or refused aloud.

The CLI column: for every option of ``skyroute plan`` x {a 2-D map file, a
volume file} x {no bound, each ``--max-*``}, the run either shows the
option's effect on a named field of its output (the plan JSON, a file it
writes, the line it prints) or exits 1 with one sentence that names an option
of the run. The rows are checked against the command's own options: an option
without a row fails :func:`test_every_option_of_plan_has_a_row`. The web
column does the same for the fields of the API's requests.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pytest
from conftest import run_cli

from skyroute import QualityMap, QualityVolume
from skyroute.cli._mapoptions import BOUNDS
from skyroute.geo import GeoFrame
from skyroute.rules import BOUNDS as BOUND_REGISTRY

MAP = "map"
VOLUME = "volume"
KINDS = (MAP, VOLUME)
_BOUND = {b.name: b for b in BOUND_REGISTRY}
#: A run bound's flag (the longest outage: a binary map's only), refused on a volume.
RUN_FLAGS = frozenset(f.flag for f in BOUNDS.flags if _BOUND[f.name].run)
#: The bounds of the rows' runs: none, then each --max-* from the registry: an outage bound at 0 (no outage at all),
#: a length bound loose in metres (the least outage of any length) and 10 % over the shortest.
BOUND_ARGS: tuple[tuple[str, ...], ...] = (
    (),
    *(
        (f.flag, ("1e5" if _BOUND[f.name].unit == "m" else "10") if _BOUND[f.name].length else "0")
        for f in BOUNDS.flags
    ),
)
ANCHOR = (48.0, 11.0)


# -- The files ------------------------------------------------------------------------------------------------------


def _map(path):
    """8 x 6 cells of 10 m with SINR: an outage wall at i = 3 for j = 0..3; serving cell 1 on i = 6, j = 1..5."""
    sinr = np.full((8, 6), 5.0)
    sinr[3, 0:4] = -10.0
    serving = np.zeros((8, 6), dtype=np.int32)
    serving[6, 1:6] = 1
    QualityMap.from_sinr(sinr, resolution_m=10.0).with_serving_cells(serving).save(path)
    return path


def _volume(path, altitudes=(20.0, 60.0, 90.0)):
    """8 x 6 x 3 cells of 10 m: an outage wall at i = 3 across the middle layer, serving cell 1 on the top layer.

    At alpha = inf a flight at the middle layer climbs over the wall (30 m up at 60 -> 90, 40 m down to 20).
    """
    sinr = np.full((8, 6, 3), 5.0)
    sinr[3, :, 1] = -10.0
    serving = np.zeros((8, 6, 3), dtype=np.int32)
    serving[:, :, 2] = 1
    QualityVolume.from_sinr(sinr, 10.0, list(altitudes), serving_cell=serving).save(path)
    return path


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("faces")
    big = np.zeros((300, 300), dtype=bool)
    big[100:200, :290] = True  # a label search that grows its pool (tests/test_budget.py)
    QualityMap.from_outage(big).save(d / "big.npz")
    QualityVolume.from_map(QualityMap.from_outage(big), 60.0).save(d / "big-volume.npz")
    return {
        MAP: _map(d / "map.npz"),
        VOLUME: _volume(d / "volume.npz"),
        "low-volume": _volume(d / "low.npz", (30.0, 60.0, 100.0)),  # there, the dip under the wall is shorter
        "tall-volume": _volume(d / "tall.npz", (60.0, 100.0, 130.0)),  # at 100 m, the climb over the wall is shorter
        "big": d / "big.npz",
        "big-volume": d / "big-volume.npz",
    }


ENDS = {MAP: ("--from", 5, 5, "--to", 75, 55), VOLUME: ("--from", 5, 5, 60, "--to", 75, 55, 60)}


# -- A run and its outputs ------------------------------------------------------------------------------------------


@dataclass
class Run:
    code: int
    out: str
    err: str
    doc: dict | None
    dir: object

    def text(self, name: str) -> str:
        return (self.dir / name).read_text()


def _run(capsys, tmp_path, args, env=None) -> Run:
    out_dir = tmp_path / f"run{len(list(tmp_path.iterdir()))}"
    out_dir.mkdir()
    args = [a(out_dir) if callable(a) else a for a in args]
    code, out, err = run_cli(capsys, "plan", *args, "--json", out_dir / "plan.json")
    doc = json.loads((out_dir / "plan.json").read_text()) if code == 0 else None
    return Run(code, out, err, doc, out_dir)


@pytest.fixture(scope="module")
def references(tmp_path_factory):
    """The reference runs, each run once: many rows share one (the run without the row's option)."""
    return {"dir": tmp_path_factory.mktemp("references"), "runs": {}}


def _reference(capsys, references, args, env) -> Run:
    key = (tuple(str(a) if not callable(a) else a(references["dir"]).name for a in args), tuple(sorted(env.items())))
    if key not in references["runs"]:
        references["runs"][key] = _run(capsys, references["dir"], args)
    return references["runs"][key]


def _file(name: str) -> Callable:
    """An argument: the path `name` in the run's own folder."""
    return lambda d: d / name


def _steps(doc) -> np.ndarray:
    return np.diff(np.array(doc["cells"]), axis=0)


def _altitudes(doc, altitudes) -> np.ndarray:
    return np.asarray(altitudes)[np.array(doc["cells"])[:, 2]]


def _items(run: Run) -> list[int]:
    return [item["command"] for item in json.loads(run.text("f.plan"))["mission"]["items"]]


# -- The rows: one an option ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Row:
    """An option's runs: `args` (per kind) added to the base run, `check` of the effect against `reference` (a run
    of `ref_args`), and where it is refused, the flag its sentence names (`refused(kind, bound)`, None: applied)."""

    flag: str
    args: Callable[[str], tuple]
    check: Callable[[Run, Run, str], None]
    refused: Callable[[str, str | None], str | None] = lambda kind, bound: _bound_refused(kind, bound)
    ref_args: Callable[[str], tuple] = lambda kind: ()
    file: Callable[[str, str | None], str] = lambda kind, bound: kind
    env: dict = field(default_factory=dict)


def _bound_refused(kind, bound):
    """The bound, where this kind refuses it (a run bound on a volume), else None."""
    return bound if kind == VOLUME and bound in RUN_FLAGS else None


def _soft_refused(kind, bound):
    """What a soft grid refuses: the bounds that count outage states (by their flag), and no outage at all."""
    if bound in RUN_FLAGS or bound == "--max-qor-pct":
        return bound
    return "no path keeps the expected outage within 0" if bound in ("--max-outage-m", "--max-outage-s") else None


def _same(args):
    return lambda kind: tuple(args)


def _on(map_args, volume_args):
    return lambda kind: tuple(map_args if kind == MAP else volume_args)


def _volume_only(flag):
    """Refused on a map, by its own flag; on a volume with a run bound, by the bound."""
    return lambda kind, bound: flag if kind == MAP else _bound_refused(kind, bound)


def _with_bound_refused(by=None):
    """Applied without a bound; with one refused (by `by`, else by the bound)."""
    return lambda kind, bound: None if bound is None else (by or bound)


def _volume_rule(flag, *, at_alpha_inf=False):
    """A rule of a volume's search only: refused on a map, by its own flag, and with a bound: by its own flag where the
    bounded searches do not honour it, else (the row's run is at alpha = inf, which a bound refuses) by --alpha."""
    if at_alpha_inf:
        return lambda kind, bound: flag if kind == MAP else None if bound is None else "--alpha"
    return lambda kind, bound: flag if kind == MAP or bound is not None else None


def _never(flag):
    return lambda kind, bound: flag


def _export(suffix):
    """The arguments of an export: the map takes a frame and, having no flight height, a height."""
    return lambda kind: (
        ("--anchor", *ANCHOR, "--export", _file(f"f{suffix}")) + (("--alt-m", 50) if kind == MAP else ())  # fmt: skip
    )


def _check_threshold(run, ref, kind):
    assert run.doc["map"]["threshold_db"] == -20.0 and ref.doc["map"]["threshold_db"] == -3.0
    assert run.doc["metrics"]["qor_pct"] == 0.0


def _check_frame(expected):
    def check(run, ref, kind):
        assert ref.doc["frame"] is None and run.doc["frame"] == expected

    return check


def _check_sigma(run, ref, kind):
    assert ref.doc["metrics"].get("expected_outage_m") is None
    assert run.doc["metrics"]["expected_outage_m"] >= 0.0


def _check_end(end, expected_ij):
    def check(run, ref, kind):
        assert run.doc["inputs"][end][:2] == list(expected_ij) != ref.doc["inputs"][end][:2]

    return check


def _check_source(expected_ij):
    return _check_end("source", expected_ij)


def _check_layer(end, k):
    def check(run, ref, kind):
        assert run.doc["inputs"][end][2] == k and ref.doc["inputs"][end][2] == 1

    return check


def _check_input(name, value):
    def check(run, ref, kind):
        assert run.doc["inputs"][name] == value and ref.doc["inputs"][name] != value

    return check


def _check_speed(run, ref, kind):
    m = run.doc["metrics"]
    assert run.doc["inputs"]["speed_mps"] == 5.0 and m["flight_s"] == pytest.approx(m["length_m"] / 5.0)
    assert ref.doc["inputs"]["speed_mps"] == 10.0


def _check_four_moves(run, ref, kind):
    straight = lambda s: (np.abs(s[:, :2]).sum(axis=1) <= 1).all()  # noqa: E731
    assert straight(_steps(run.doc)) and not straight(_steps(ref.doc))


def _check_column(run, ref, kind):
    def leans(steps):  # a step that changes layer and moves in the layer at once
        return bool(((steps[:, 2] != 0) & (np.abs(steps[:, :2]).sum(axis=1) > 0)).any())

    assert not leans(_steps(run.doc)) and leans(_steps(ref.doc))


def _check_altitude(low, high, altitudes):
    def check(run, ref, kind):
        got, before = _altitudes(run.doc, altitudes), _altitudes(ref.doc, altitudes)
        if low is not None:
            assert got.min() >= low and before.min() < low
        if high is not None:
            assert got.max() <= high and before.max() > high

    return check


def _check_handovers(run, ref, kind):
    assert run.doc["metrics"]["handovers"] == 0 and ref.doc["metrics"]["handovers"] > 0


def _check_vertical_cost(name, metric):
    def check(run, ref, kind):
        climbed = run.doc["metrics"][metric]
        assert climbed > 0 and run.doc["cells"] == ref.doc["cells"]
        assert run.doc["metrics"]["cost"] == pytest.approx(ref.doc["metrics"]["cost"] + 5.0 * climbed)

    return check


def _check_png(run, ref, kind):
    assert (run.dir / "t.png").read_bytes()[:4] == b"\x89PNG" and not (ref.dir / "t.png").exists()


def _check_geojson(run, ref, kind):
    assert json.loads(run.text("f.geojson"))["type"] == "FeatureCollection"


def _check_smooth(run, ref, kind):
    assert "(smoothed)" in run.out and "(turns only)" in ref.out


def _check_alt(run, ref, kind):
    rows = list(csv.DictReader(run.text("f.csv").splitlines()))
    assert rows and {float(r["alt_m"]) for r in rows} == {50.0}


def _check_firmware(run, ref, kind):
    assert json.loads(run.text("f.plan"))["mission"]["firmwareType"] == 3
    assert json.loads(ref.text("f.plan"))["mission"]["firmwareType"] == 12


def _check_items(position, command):
    def check(run, ref, kind):
        assert _items(run)[position] == command and _items(ref)[position] != command

    return check


def _check_quiet(run, ref, kind):
    assert run.err == "" and ref.err != ""


def _check_progress(run, ref, kind):
    assert run.err.startswith("skyroute plan: planning") and ref.err == ""


def _check_stop(words):
    def check(run, ref, kind):
        raise AssertionError("the run was meant to stop")  # pragma: no cover

    check.stops = words  # type: ignore[attr-defined]
    return check


def _check_json(run, ref, kind):
    assert run.doc["format"] == "skyroute-flight-1" and run.doc["cells"]


ALPHA_INF = ("--alpha", "inf")
TALL_ENDS = ("--from-alt", 100, "--to-alt", 100)
GEO = GeoFrame.at(*ANCHOR)


def _latlon(x, y):
    lat, lon = GEO.to_latlon(np.array([x]), np.array([y]))
    return float(lat[0]), float(lon[0])


def _corner_zone(out_dir):
    """An argument: a zone file, written in the run's folder, whose zone lies in cell (7, 0), off every flight."""
    lat, lon = GEO.to_latlon(np.array([72.0, 73.0, 73.0, 72.0, 72.0]), np.array([2.0, 2.0, 3.0, 3.0, 2.0]))
    ring = [[float(a), float(b)] for a, b in zip(lon, lat, strict=True)]
    zone = {"type": "Feature", "properties": {"name": "corner"}, "geometry": {"type": "Polygon", "coordinates": [ring]}}
    path = out_dir / "zones.geojson"
    path.write_text(json.dumps({"type": "FeatureCollection", "features": [zone]}))
    return path


def _check_zone(run, ref, kind):
    assert "the no-fly zone 'corner' blocks" in run.err and "no-fly" not in ref.err
    assert [7, 0] not in [c[:2] for c in run.doc["cells"]]


ROWS = [
    Row("--threshold", _same(("--threshold", -20)), _check_threshold),
    Row("--resolution", _same(("--resolution", 5)), None, _never("--resolution")),  # an .npz has its cell size
    Row("--band", _same(("--band", 1)), None, _never("--band")),  # a GeoTIFF's option
    Row("--nodata", _same(("--nodata", "error")), None, _never("--nodata")),
    Row("--anchor", _same(("--anchor", *ANCHOR)), _check_frame({"anchor": list(ANCHOR)})),
    Row("--crs", _same(("--crs", "EPSG:32632")), _check_frame({"crs": "EPSG:32632"})),
    # A soft grid takes the total and length bounds (on its expected outage), not those that count outage states;
    # every cell's outage probability is above 0, so no path meets a total outage bound of 0, and the error says so.
    Row("--sigma-db", _same(("--sigma-db", 2)), _check_sigma, _soft_refused),
    # A learned map's option (its effect: tests/test_learn_validate.py); these maps have no mean and std layers.
    Row("--risk", _same(("--risk", 0.1)), None, _never("--risk")),
    Row("--no-fly", _same(("--anchor", *ANCHOR, "--no-fly", _corner_zone)), _check_zone),
    # Its effect, on AMSL limits: tests/test_airspace.py and tests/test_airspace_cli.py.
    Row("--ground-amsl-m", _same(("--ground-amsl-m", 340)), None, _never("--ground-amsl-m")),
    Row("--from", _on(("--from", 15, 5), ("--from", 15, 5, 60)), _check_source((1, 0))),
    Row("--to", _on(("--to", 15, 5), ("--to", 15, 5, 60)), _check_end("destination", (1, 0))),
    Row("--cells", _on(("--cells", "--from", 1, 0, "--to", 7, 5), ("--cells", "--from", 1, 0, 60, "--to", 7, 5, 60)),
        _check_source((1, 0))),
    Row("--geo", _on(("--geo", "--anchor", *ANCHOR, "--from", *_latlon(15, 5), "--to", *_latlon(75, 55)),
                     ("--geo", "--anchor", *ANCHOR, "--from", *_latlon(15, 5), 60, "--to", *_latlon(75, 55), 60)),
        _check_source((1, 0))),
    Row("--from-alt", _same(("--from-alt", 90)), _check_layer("source", 2), _volume_only("--from-alt")),
    Row("--to-alt", _same(("--to-alt", 20)), _check_layer("destination", 0), _volume_only("--to-alt")),
    Row("--alpha", _same(("--alpha", 3)), _check_input("alpha", 3.0), _with_bound_refused("--alpha")),
    Row("--algorithm", _same(("--algorithm", "dijkstra")), _check_input("algorithm", "dijkstra"),
        _with_bound_refused("--algorithm")),
    Row("--model", _same(("--model", "paper")), _check_input("model", "paper"),
        lambda kind, bound: "--model" if bound is not None else "model" if kind == VOLUME else None),
    Row("--speed", _same(("--speed", 5)), _check_speed),
    Row("--no-corner-cutting", _same(("--no-corner-cutting",)), _check_input("corner_cutting", False)),
    Row("--neighbours", _same(("--neighbours", 4)), _check_four_moves, _with_bound_refused("--neighbours")),
    Row("--vertical", _same(("--vertical", "column", *ALPHA_INF)), _check_column,
        _volume_rule("--vertical", at_alpha_inf=True), ref_args=_same(ALPHA_INF)),
    Row("--max-altitude-m", _same(("--max-altitude-m", 60, *ALPHA_INF)), _check_altitude(None, 60, (20, 60, 90)),
        _volume_rule("--max-altitude-m", at_alpha_inf=True), ref_args=_same(ALPHA_INF)),
    Row("--min-altitude-m", _same(("--min-altitude-m", 60, *ALPHA_INF)), _check_altitude(60, None, (30, 60, 100)),
        _volume_rule("--min-altitude-m", at_alpha_inf=True), ref_args=_same(ALPHA_INF),
        file=lambda kind, bound: "low-volume" if kind == VOLUME else kind),
    # The open category's ceiling (120 m): at 100 m the flight dips under the wall instead of climbing to 130 m.
    Row("--open-category", _on(("--open-category",), ("--open-category", *TALL_ENDS, *ALPHA_INF)),
        _check_altitude(None, 120, (60, 100, 130)), _volume_rule("--open-category", at_alpha_inf=True),
        ref_args=_same((*TALL_ENDS, *ALPHA_INF)), file=lambda kind, bound: "tall-volume" if kind == VOLUME else kind),
    Row("--climb-cost", _same(("--climb-cost", 5, "--to-alt", 90)), _check_vertical_cost("climb_cost", "climb_m"),
        _volume_rule("--climb-cost"), ref_args=_same(("--to-alt", 90))),
    Row("--descent-cost", _same(("--descent-cost", 5, "--to-alt", 20)),
        _check_vertical_cost("descent_cost", "descent_m"), _volume_rule("--descent-cost"),
        ref_args=_same(("--to-alt", 20))),
    Row("--handover-cost", _on(("--handover-cost", 100), ("--handover-cost", 100, *ALPHA_INF)), _check_handovers,
        _with_bound_refused("--handover-cost"), ref_args=_on((), ALPHA_INF)),
    Row("--json", _same(()), _check_json),
    Row("--png", _same(("--png", _file("t.png"))), _check_png),
    Row("--export", _export(".geojson"), _check_geojson),
    Row("--smooth", lambda kind: (*_export(".csv")(kind), "--smooth"), _check_smooth,
        lambda kind, bound: (_bound_refused(kind, bound) or "--smooth") if kind == VOLUME else None,
        ref_args=_export(".csv")),
    Row("--alt-m", lambda kind: (*_export(".csv")(kind), "--alt-m", 50), _check_alt,
        lambda kind, bound: (_bound_refused(kind, bound) or "--alt-m") if kind == VOLUME else None),
    Row("--firmware", lambda kind: (*_export(".plan")(kind), "--firmware", "ardupilot"), _check_firmware,
        ref_args=_export(".plan")),
    Row("--takeoff", lambda kind: (*_export(".plan")(kind), "--takeoff"), _check_items(0, 22),
        ref_args=_export(".plan")),
    Row("--land", lambda kind: (*_export(".plan")(kind), "--land"), _check_items(-1, 21), ref_args=_export(".plan")),
    Row("--quiet", _same(("--quiet",)), _check_quiet, env={"FORCE_COLOR": "1", "TTY_COMPATIBLE": "1"}),
    Row("--progress", _same(("--progress",)), _check_progress),
    Row("--max-memory", _same(("--max-memory", "1M")), _check_stop("memory limit"),
        lambda kind, bound: "--max-memory" if bound is None else _bound_refused(kind, bound),
        file=lambda kind, bound: kind if bound is None else "big" if kind == MAP else "big-volume"),
    Row("--timeout", _same(("--timeout", 1e-9)), _check_stop("time ran out"),
        lambda kind, bound: "--timeout" if bound is None else _bound_refused(kind, bound)),
]  # fmt: skip
BY_FLAG = {r.flag: r for r in ROWS}


def test_every_option_of_plan_has_a_row():
    import typer.main

    from skyroute.cli import app

    command = typer.main.get_command(app).commands["plan"]  # type: ignore[attr-defined]
    flags = {p.opts[0] for p in command.params if p.param_type_name == "option"} - {"--help"}
    assert flags == set(BY_FLAG) | {f.flag for f in BOUNDS.flags}


def _big_ends(kind, bound, row):
    big = {
        "big": ("--cells", "--from", 0, 0, "--to", 299, 0),
        "big-volume": ("--cells", "--from", 0, 0, 60, "--to", 299, 0, 60),
    }
    return big.get(row.file(kind, bound), ENDS[kind])


@pytest.mark.parametrize("bound", BOUND_ARGS, ids=["unbounded", *(f.flag for f in BOUNDS.flags)])
@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("flag", list(BY_FLAG))
def test_each_option_has_an_effect_or_is_refused_by_name(
    capsys, tmp_path, monkeypatch, files, references, flag, kind, bound
):
    row = BY_FLAG[flag]
    bound_flag = bound[0] if bound else None
    for name, value in row.env.items():
        monkeypatch.setenv(name, value)
    path = files[row.file(kind, bound_flag)]
    base = (path, *_big_ends(kind, bound_flag, row), *bound)
    run = _run(capsys, tmp_path, (*base, *row.args(kind)))
    refused = row.refused(kind, bound_flag)
    if refused is not None:
        # One sentence, after the progress lines of --progress if any.
        errors = [line for line in run.err.splitlines() if line.startswith("error: ")]
        assert run.code == 1 and errors == run.err.splitlines()[-1:], run.err
        assert refused in errors[0], run.err
        return
    stops = getattr(row.check, "stops", None)
    if stops is not None:
        assert run.code == 1 and stops in run.err and run.err.count("\n") == 1, run.err
        return
    assert run.code == 0, run.err
    ref = _reference(capsys, references, (*base, *row.ref_args(kind)), row.env)
    assert ref.code == 0, ref.err
    row.check(run, ref, kind)


# -- The web column -------------------------------------------------------------------------------------------------

# Every bound of the registry, each at a value the test map meets (an outage bound of 0: an outage-free path
# exists; a length bound that the shortest path meets).
WEB_BOUND_VALUES = {"max_length_m": 1e6, "max_length_pct": 0.0}
WEB_BOUNDS = (None, *(b.name for b in BOUND_REGISTRY))


@pytest.fixture(scope="module")
def client(files):
    from fastapi.testclient import TestClient

    from skyroute.web import MapSource, create_app

    qm = QualityMap.load(files[MAP]).with_frame(GEO)
    return TestClient(create_app(MapSource.of(qm, "faces")))


def _web_check(name):
    return {
        "model": lambda got, ref: got["model"] == "paper" != ref["model"],
        "algorithm": lambda got, ref: got["algorithm"] == "dijkstra" != ref["algorithm"],
        "alpha": lambda got, ref: got["alpha"] == 3.0 != ref["alpha"],
        "speed_mps": lambda got, ref: got["metrics"]["flight_s"] == pytest.approx(got["metrics"]["length_m"] / 5),
        "source": lambda got, ref: got["cells"][0] == [1, 0] != ref["cells"][0],
        "destination": lambda got, ref: got["cells"][-1] == [1, 0] != ref["cells"][-1],
    }[name]


WEB_PLAN_ROWS = {
    "model": ("paper", "model"),
    "algorithm": ("dijkstra", "algorithm"),
    "alpha": (3.0, "alpha"),
    "speed_mps": (5.0, None),
    "source": ({"i": 1, "j": 0}, None),
    "destination": ({"i": 1, "j": 0}, None),
}
WEB_BASE = {"source": {"i": 0, "j": 0}, "destination": {"i": 7, "j": 5}}


def test_every_field_of_the_plan_request_has_a_row():
    from skyroute.web.app import PlanRequest

    assert set(PlanRequest.model_fields) == set(WEB_PLAN_ROWS) | {b for b in WEB_BOUNDS if b}


@pytest.mark.parametrize("bound", WEB_BOUNDS, ids=lambda b: b or "unbounded")
@pytest.mark.parametrize("name", list(WEB_PLAN_ROWS))
def test_each_field_of_the_api_has_an_effect_or_is_refused_by_name(client, name, bound):
    value, refused_with_bound = WEB_PLAN_ROWS[name]
    base = {**WEB_BASE, **({bound: WEB_BOUND_VALUES.get(bound, 0.0)} if bound else {})}
    res = client.post("/api/plan", json={**base, name: value})
    if bound is not None and refused_with_bound is not None:
        detail = res.json()["detail"]
        assert res.status_code == 422 and (detail.startswith(f"{name} ") or f"; {name} " in detail), detail
        return
    assert res.status_code == 200, res.text
    ref = client.post("/api/plan", json=base).json()
    assert _web_check(name)(res.json(), ref)


def test_each_field_of_the_export_request_has_an_effect(client):
    base = {**WEB_BASE, "alt_m": 50.0}
    plan_doc = lambda body: json.loads(client.post("/api/export", json={**base, "format": "plan", **body}).text)  # noqa: E731
    items = lambda doc: [i["command"] for i in doc["mission"]["items"]]  # noqa: E731
    assert (
        plan_doc({"firmware": "ardupilot"})["mission"]["firmwareType"] == 3 != plan_doc({})["mission"]["firmwareType"]
    )
    assert items(plan_doc({"takeoff": True}))[0] == 22 != items(plan_doc({}))[0]
    assert items(plan_doc({"land": True}))[-1] == 21 != items(plan_doc({}))[-1]

    def rows(body):
        return list(
            csv.DictReader(client.post("/api/export", json={**base, "format": "csv", **body}).text.splitlines())
        )

    assert {float(r["alt_m"]) for r in rows({"alt_m": 70.0})} == {70.0}
    assert len(rows({"smooth": True})) <= len(rows({})) and rows({"smooth": True}) != rows({})
    # Each download's media type (RFC 7946, RFC 4180, OGC KML 2.2, JSON, MAVLink's plain text) and file name.
    for fmt, media, suffix in (
        ("json", "application/json", ".json"),
        ("plan", "application/json", ".plan"),
        ("wpl", "text/plain", ".waypoints"),
        ("geojson", "application/geo+json", ".geojson"),
        ("kml", "application/vnd.google-earth.kml+xml", ".kml"),
        ("csv", "text/csv", ".csv"),
    ):
        res = client.post("/api/export", json={**base, "format": fmt})
        assert res.status_code == 200 and res.headers["content-type"].split(";")[0] == media
        assert res.headers["content-disposition"] == f'attachment; filename="skyroute-flight{suffix}"'
