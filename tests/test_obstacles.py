"""The blocked layer's bookkeeping: masks, names, bordering obstacles, layers and the .npz round trip."""

from __future__ import annotations

import numpy as np
import pytest

from skyroute import QualityMap
from skyroute.errors import InvalidInputError, InvalidMapError
from skyroute.obstacles import Obstacle, Obstacles
from skyroute.qmap import load_grid
from skyroute.search._checks import check_endpoints_free, cut_off
from skyroute.volume import QualityVolume


def _two_zones() -> QualityMap:
    a = np.zeros((6, 8), bool)
    a[1:3, 1:3] = True
    b = np.zeros((6, 8), bool)
    b[4, 2:7] = True
    b[1, 2] = True  # overlaps zone a at (1, 2)
    qm = QualityMap.from_outage(np.zeros((6, 8), bool))
    return qm.with_blocked(a, name="school", kind="zone").with_blocked(b, name="prison", kind="zone")


def test_the_mask_is_the_union_and_each_cell_names_its_zones():
    qm = _two_zones()
    assert qm.blocked is not None
    assert int(qm.blocked.sum()) == 4 + 5  # (1, 2) counted once
    assert qm.obstacles.names_at((1, 2)) == ["school", "prison"]
    assert qm.obstacles.names_at((4, 6)) == ["prison"]
    assert qm.obstacles.names_at((0, 0)) == []
    assert QualityMap.from_outage(np.zeros((2, 2), bool)).blocked is None


def test_bordering_names_only_the_obstacles_next_to_the_region():
    qm = _two_zones()
    region = np.zeros((6, 8), bool)
    region[0, 0] = True  # diagonal to the school's (1, 1): a neighbour in the 8-move sense
    assert [ob.name for ob in qm.obstacles.bordering(region)] == ["school"]
    region[:] = False
    region[5, 7] = True  # diagonal to the prison's (4, 6)
    assert [ob.name for ob in qm.obstacles.bordering(region)] == ["prison"]


def test_the_sentences_name_what_blocks():
    qm = _two_zones()
    with pytest.raises(InvalidInputError, match=r"source \(1, 1\) lies in the no-fly zone 'school'"):
        check_endpoints_free(qm.obstacles, source=(1, 1), destination=(0, 0))
    check_endpoints_free(qm.obstacles, source=(0, 0), destination=(5, 0))
    reached = np.zeros((6, 8), bool)
    reached[2:4, 0] = True
    err = cut_off((2, 0), (5, 7), qm.obstacles, reached, also=("the ceiling",))
    assert err is not None and "the no-fly zone 'school' and the ceiling" in str(err)
    assert cut_off((5, 0), (5, 7), None, reached) is None


def test_a_mask_of_the_wrong_shape_or_kind_is_refused():
    qm = QualityMap.from_outage(np.zeros((3, 3), bool))
    with pytest.raises(InvalidMapError, match="boolean array of the grid's shape"):
        qm.with_blocked(np.zeros((2, 3), bool))
    with pytest.raises(InvalidMapError, match="boolean array"):
        qm.with_blocked(np.zeros((3, 3), int))
    with pytest.raises(InvalidMapError, match="kind must be one of"):
        Obstacle("x", "lake", (0, 0), np.ones((1, 1), bool))
    with pytest.raises(InvalidMapError, match="outside the grid"):
        Obstacles.of((3, 3), [Obstacle("x", "cells", (2, 2), np.ones((2, 2), bool))])


def test_npz_round_trip_keeps_every_obstacle(tmp_path):
    qm = _two_zones()
    qm.save(tmp_path / "m.npz")
    back = load_grid(tmp_path / "m.npz")
    assert np.array_equal(back.blocked, qm.blocked)
    assert [(o.name, o.kind, o.start) for o in back.obstacles.items] == [
        (o.name, o.kind, o.start) for o in qm.obstacles.items
    ]


def test_a_volume_lifts_slices_and_keeps_its_obstacles(tmp_path):
    qm = _two_zones()
    qv = QualityVolume.from_map(qm, 60.0)
    assert qv.blocked.shape == (6, 8, 1) and np.array_equal(qv.blocked[:, :, 0], qm.blocked)
    mask = np.zeros((6, 8, 3), bool)
    mask[2, 2, 1] = True
    qv3 = QualityVolume.from_outage(np.zeros((6, 8, 3), bool), 10.0, [30.0, 60.0, 90.0]).with_blocked(mask, "mast")
    assert qv3.layer(0).blocked is not None and not qv3.layer(0).blocked.any()
    assert qv3.layer(1).obstacles.names_at((2, 2)) == ["mast"]
    qv3.save(tmp_path / "v.npz")
    assert np.array_equal(load_grid(tmp_path / "v.npz").blocked, mask)


def test_a_learned_map_at_risk_keeps_its_blocked_cells():
    p = np.full((2, 3), 0.2)
    qm = QualityMap.from_probability(p, mean=np.zeros((2, 3)), std=np.ones((2, 3)), threshold_db=-3.0)
    qm = qm.with_blocked(np.eye(2, 3, dtype=bool))
    assert np.array_equal(qm.at_risk(0.1).blocked, qm.blocked)


def test_reprs_are_short():
    qm = _two_zones()
    assert repr(qm.obstacles) == "Obstacles(6 x 8, 9 cells blocked by 2: 'school', 'prison')"
    assert repr(qm.obstacles.items[0]) == "Obstacle('school', zone, 4 cells)"
    assert "9 cells blocked" in repr(qm)


def test_a_missing_extra_is_one_sentence_naming_it():
    from skyroute.errors import MissingExtraError, extra_module

    assert extra_module("json", "geo", "nothing needs") is __import__("json")
    with pytest.raises(MissingExtraError) as err:
        extra_module("no_such_module.sub", "geo", "no-fly zones need")
    assert str(err.value) == "no-fly zones need no_such_module, which is not installed: pip install 'skyroute[geo]'."
