"""Every reader turns truncated, binary, wrongly encoded or mutated input into skyroute's own error.

Hypothesis feeds each reader random bytes and valid files mutated at random
(cut short, bytes overwritten, bytes inserted); the property is that nothing
but a :class:`skyroute.SkyrouteError` escapes.
"""

import contextlib
import json

import numpy as np
import pytest
from conftest import MOVINGAI, ROOT
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import skyroute
from skyroute import QualityMap, SkyrouteError
from skyroute.experiments import read_pairs
from skyroute.export import flight_document, read_flight_document
from skyroute.geo import GeoFrame
from skyroute.io import read_movingai_scen
from skyroute.radio import Scenario
from skyroute.radio.opencellid import from_opencellid
from skyroute.radio.sites import read_sites

_QM = QualityMap.from_sinr(np.linspace(-10.0, 10.0, 30).reshape(6, 5), resolution_m=10.0)


def _seed_files(tmp_path_factory):
    d = tmp_path_factory.mktemp("seeds")
    seeds = {}
    for suffix in (".npz", ".npy", ".csv"):
        _QM.save(d / f"a{suffix}")
        seeds[suffix] = (d / f"a{suffix}").read_bytes()
    seeds[".map"] = b"type octile\nheight 2\nwidth 3\nmap\n@..\n..T\n"
    seeds[".scen"] = (MOVINGAI / "arena.map.scen").read_bytes()[:400]
    seeds[".toml"] = (ROOT / "scenarios" / "paper.toml").read_bytes()
    seeds["pairs"] = b"name,source_i,source_j,destination_i,destination_j\np1,0,0,5,4\n"
    framed = _QM.with_frame(GeoFrame.at(48.0, 11.0))
    framed.save(d / "a.tif")
    seeds[".tif"] = (d / "a.tif").read_bytes()
    doc = flight_document(framed, skyroute.plan(framed, (0, 0), (5, 4)))
    seeds["flight"] = json.dumps(doc).encode()
    seeds["sites"] = (
        b"site,x_m,y_m,height_m,azimuth_deg,mechanical_tilt_deg,electrical_tilt_deg,tx_power_dbm,antenna_preset\n"
        b"a,0,0,25,60,0,6,46,\na,0,0,25,180,0,6,46,36.814\n"
    )
    seeds["opencellid"] = (ROOT / "tests" / "data" / "opencellid" / "cell_towers.csv").read_bytes()
    return seeds


READERS = {
    ".npz": QualityMap.load,
    ".npy": QualityMap.load,
    ".csv": QualityMap.load,
    ".map": QualityMap.load,
    ".scen": read_movingai_scen,
    ".toml": Scenario.from_toml,
    "pairs": lambda path: read_pairs(path, _QM),
    ".tif": QualityMap.load,
    "flight": read_flight_document,
    "sites": read_sites,
    "opencellid": lambda path: from_opencellid(path, path.with_name("out.csv"), (48.0, 11.0, 48.5, 12.0)),
}


@pytest.fixture(scope="module")
def seeds(tmp_path_factory):
    return _seed_files(tmp_path_factory)


@st.composite
def mutated(draw, seed: bytes):
    data = bytearray(seed)
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["cut", "overwrite", "insert"]))
        at = draw(st.integers(0, len(data)))
        if kind == "cut":
            data = data[:at]
        elif kind == "overwrite" and data:
            data[min(at, len(data) - 1)] = draw(st.integers(0, 255))
        else:
            data[at:at] = draw(st.binary(min_size=1, max_size=16))
    return bytes(data)


def _only_our_errors(reader, path, content: bytes):
    path.write_bytes(content)
    with contextlib.suppress(SkyrouteError):
        reader(path)


@pytest.mark.parametrize("kind", list(READERS))
def test_random_and_mutated_bytes_give_only_skyroute_errors(kind, seeds, tmp_path):
    suffix = {"pairs": ".csv", "flight": ".json", "sites": ".csv", "opencellid": ".csv"}.get(kind, kind)
    path = tmp_path / f"input{suffix}"
    reader = READERS[kind]

    @settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
    @given(content=st.one_of(st.binary(max_size=400), mutated(seeds[kind])))
    def check(content):
        _only_our_errors(reader, path, content)

    check()


def test_a_binary_scenario_and_pairs_file_get_one_sentence(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_bytes(b"\xff\xfe\x00binary")
    with pytest.raises(SkyrouteError, match="not a text file in UTF-8"):
        Scenario.from_toml(bad)
    pairs = tmp_path / "pairs.csv"
    pairs.write_bytes(b"name,\xff\xfe\n")
    with pytest.raises(SkyrouteError, match="not a text file in UTF-8"):
        read_pairs(pairs, _QM)
