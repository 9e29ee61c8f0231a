"""Real networks: sites files (against the hex19 layout) and the OpenCelliD import."""

import csv
import math

import numpy as np
import pytest
from conftest import ROOT
from conftest import run_cli as run

from skyroute import ScenarioError
from skyroute.geo import GeoFrame
from skyroute.radio import Scenario, compute
from skyroute.radio import pathloss as pl
from skyroute.radio.noise import noise_power_dbm
from skyroute.radio.opencellid import from_opencellid
from skyroute.radio.sites import hex19_cells, read_sites, write_sites

OPENCELLID = ROOT / "tests" / "data" / "opencellid" / "cell_towers.csv"
BOX = (48.12, 11.55, 48.15, 11.59)


def _sites_scenario(tmp_path, base: Scenario, rows_file="cells.csv", area=""):
    toml = tmp_path / "s.toml"
    toml.write_text(f'[network]\nlayout = "sites"\nsites_file = "{rows_file}"\n{area}')
    return Scenario.from_toml(toml)


@pytest.mark.parametrize("model", ["3gpp-extended", "38.901-column", "36.814-3d", "isotropic"])
def test_a_sites_file_of_the_hex19_layout_gives_the_hex19_map(tmp_path, model):
    base = Scenario.paper().replace(antenna={"model": model}, area={"cells": (30, 24), "origin_m": (-700.0, -500.0)})
    write_sites(tmp_path / "cells.csv", hex19_cells(base.network, base.antenna))
    toml = tmp_path / "s.toml"
    toml.write_text(f'[network]\nlayout = "sites"\nsites_file = "cells.csv"\n[antenna]\nmodel = "{model}"\n'
                    '[area]\ncells = [30, 24]\norigin_m = [-700.0, -500.0]\n')  # fmt: skip
    a, b = compute(base, exact=True), compute(Scenario.from_toml(toml), exact=True)  # the float64 kernel
    assert np.max(np.abs(a.sinr_db - b.sinr_db)) < 1e-9
    assert np.array_equal(a.serving_cell, b.serving_cell)


def test_sites_in_degrees_give_the_same_map_through_the_frame(tmp_path):
    base = Scenario.paper().replace(area={"cells": (20, 20)})
    cells = hex19_cells(base.network, base.antenna)
    frame = GeoFrame.at(48.137, 11.575)
    write_sites(tmp_path / "m.csv", cells)
    with open(tmp_path / "m.csv") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        lat, lon = frame.to_latlon(float(r.pop("x_m")), float(r.pop("y_m")))
        r["lat"], r["lon"] = repr(float(lat)), repr(float(lon))
    with open(tmp_path / "cells.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    framed = _sites_scenario(tmp_path, base, area="[area]\ncells = [20, 20]\nanchor = [48.137, 11.575]\n")
    assert np.max(np.abs(compute(base, exact=True).sinr_db - compute(framed, exact=True).sinr_db)) < 1e-6


def test_one_isotropic_cell_without_interference_is_the_link_budget(tmp_path):
    (tmp_path / "cells.csv").write_text(
        "site,x_m,y_m,height_m,azimuth_deg,mechanical_tilt_deg,electrical_tilt_deg,tx_power_dbm\na,0,0,30,0,0,0,40\n"
    )
    toml = tmp_path / "s.toml"
    toml.write_text('[network]\nlayout = "sites"\nsites_file = "cells.csv"\n[antenna]\nmodel = "isotropic"\n'
                    '[area]\ncells = [5, 4]\norigin_m = [100.0, 200.0]\n')  # fmt: skip
    s = Scenario.from_toml(toml)
    m = compute(s, exact=True)  # the float64 kernel, to 1e-9 dB
    x, y = np.meshgrid(m.x_m, m.y_m, indexing="ij")
    d2 = np.hypot(x, y)
    d3 = np.hypot(d2, 200.0 - 30.0)
    row = pl.SCENARIOS[s.propagation.pathloss_model]
    loss = np.vectorize(lambda a, b: pl.pathloss_db(row.code, True, a, b, 200.0, 30.0, 28.0))(d2, d3)
    expected = 40.0 - loss - noise_power_dbm(s.carrier.bandwidth_mhz, s.ue.noise_figure_db)
    assert np.max(np.abs(m.sinr_db - expected)) < 1e-9 and (m.serving_cell == 0).all()


_HEADER = "site,x_m,y_m,height_m,azimuth_deg,mechanical_tilt_deg,electrical_tilt_deg,tx_power_dbm\n"


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("site,x_m,y_m,height_m,azimuth_deg,mechanical_tilt_deg,tx_power_dbm\na,0,0,25,0,0,46\n",
         "lacks the column electrical_tilt_deg"),
        (_HEADER + "a,0,0,25,north,0,6,46\n", "row 2: azimuth_deg must be a number, got 'north'"),
        (_HEADER + "a,0,0,-5,0,0,6,46\n", "row 2: height_m -5 is outside"),
        (_HEADER.replace("x_m,y_m", "lat,lon") + "a,48.1,11.5,25,0,0,6,46\n", "add [area] anchor"),
        (_HEADER, "lists no cells"),
        (_HEADER.replace("\n", ",antenna_preset\n") + "a,0,0,25,0,0,6,46,acme\n", "unknown antenna_preset 'acme'"),
        (_HEADER + "a,0,0,25,0,0,6,46\na,500,0,25,0,0,6,46\n", "more than 1 m apart"),
    ],
)  # fmt: skip
def test_bad_sites_files_are_one_sentence_and_no_map(capsys, tmp_path, content, message):
    (tmp_path / "cells.csv").write_text(content)
    (tmp_path / "s.toml").write_text('[network]\nlayout = "sites"\nsites_file = "cells.csv"\n')
    out = tmp_path / "m.npz"
    code, _, err = run(capsys, "map", "--scenario", tmp_path / "s.toml", "--out", out, "--quiet")
    assert code == 1 and message in err and err.count("\n") == 1 and not out.exists()


def test_a_binary_sites_file_is_refused(tmp_path):
    (tmp_path / "cells.csv").write_bytes(b"\xff\xfe\x00\x01")
    with pytest.raises(ScenarioError, match="not a text file in UTF-8"):
        read_sites(tmp_path / "cells.csv")


def test_opencellid_import_groups_sites_and_states_its_assumptions(capsys, tmp_path):
    out = tmp_path / "cells.csv"
    code, text, err = run(capsys, "sites", "from-opencellid", OPENCELLID, "--bbox", *BOX, "--out", out)
    assert code == 0, err
    assert (
        "11 cells at 6 sites from 14 rows (1 UMTS cell left out; --radio UMTS,LTE,NR to keep it; "
        "1 unreadable row skipped)" in text
    )
    assert "assumed" in text
    with open(out) as f:
        rows = list(csv.DictReader(f))
    by_site: dict[str, list[dict]] = {}
    for r in rows:
        by_site.setdefault(r["site"], []).append(r)
    assert sorted(len(v) for v in by_site.values()) == [1, 1, 1, 2, 3, 3]
    three = [v for v in by_site.values() if len(v) == 3]
    assert all([float(r["azimuth_deg"]) for r in v] == [0.0, 120.0, 240.0] for v in three)
    assert {r["radio"] for r in rows} == {"LTE", "NR"} and all(float(r["height_m"]) == 25.0 for r in rows)
    assert all(BOX[0] <= float(r["lat"]) <= BOX[2] and BOX[1] <= float(r["lon"]) <= BOX[3] for r in rows)
    # Operator 262-02's eNodeB at the same place as 262-01's is a site of its own.
    assert any(v[0]["net"] == "2" for v in by_site.values() if len(v) == 1)
    toml = tmp_path / "s.toml"
    toml.write_text('[network]\nlayout = "sites"\nsites_file = "cells.csv"\n'
                    '[area]\nanchor = [48.135, 11.57]\norigin_m = [-500.0, -500.0]\ncells = [20, 20]\n'
                    'resolution_m = 50.0\n[ue]\naltitude_m = 120.0\n')  # fmt: skip
    m = compute(Scenario.from_toml(toml))
    assert np.isfinite(m.sinr_db).all() and m.serving_cell.max() < 11


def test_opencellid_import_keeps_the_technologies_asked_for_and_counts_the_rest(capsys, tmp_path):
    out = tmp_path / "cells.csv"
    code, text, err = run(
        capsys, "sites", "from-opencellid", OPENCELLID, "--bbox", *BOX, "--out", out, "--radio", "umts,LTE,NR"
    )
    assert code == 0, err
    assert "12 cells at 7 sites from 14 rows (1 unreadable row skipped)" in text and "left out" not in text
    with open(out) as f:
        assert sorted({r["radio"] for r in csv.DictReader(f)}) == ["LTE", "NR", "UMTS"]
    report = from_opencellid(OPENCELLID, tmp_path / "lte.csv", BOX, radios=("LTE",))
    assert report.left_out == {"NR": 3, "UMTS": 1} and report.in_box == report.cells + 4
    assert report.left_out_text(("LTE",)) == "4 UMTS/NR cells left out; --radio UMTS,LTE,NR to keep them"
    with pytest.raises(Exception, match=r"none of its 14 rows is a GSM cell .* \(12 UMTS/LTE/NR cells left out"):
        from_opencellid(OPENCELLID, tmp_path / "gsm.csv", BOX, radios=("GSM",))


def test_opencellid_bad_input(tmp_path):
    with pytest.raises(Exception, match="none of its 14 rows"):
        from_opencellid(OPENCELLID, tmp_path / "c.csv", (10.0, 10.0, 11.0, 11.0))
    with pytest.raises(Exception, match="SOUTH < NORTH"):
        from_opencellid(OPENCELLID, tmp_path / "c.csv", (48.2, 11.5, 48.1, 11.6))
    with pytest.raises(Exception, match="latitude of the box's south-west corner"):
        from_opencellid(OPENCELLID, tmp_path / "c.csv", (-95.0, 11.5, 48.1, 11.6))
    assert not (tmp_path / "c.csv").exists()


def test_sites_export_writes_the_scenarios_cells(capsys, tmp_path):
    code, text, _ = run(capsys, "sites", "export", "--scenario", "paper", "--out", tmp_path / "c.csv")
    cells = read_sites(tmp_path / "c.csv")
    assert code == 0 and "57 cells at 19 sites" in text and cells.n_cells == 57
    assert math.isclose(cells.boresight_deg[1], 150.0) or math.isclose(cells.boresight_deg[1] % 360, 150.0)
