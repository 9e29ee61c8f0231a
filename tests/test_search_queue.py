"""The open lists of the grid search (`skyroute.search._queue`) and the grid layout, against plain oracles."""

import numpy as np
import pytest

from skyroute import QualityMap
from skyroute.search import _queue as q
from skyroute.search._grid import BLOCKED, OUTAGE, SERVED, WALL, PaddedGrid


def order(entry):
    """The documented pop order (docs/planning.md, tie-breaking): smaller key, then larger g, then earlier push."""
    key, g, tag = entry
    return (key, -g, tag)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_heap_pops_in_the_documented_order_through_pushes_pops_and_root_replacements(seed):
    # Few distinct keys and g, so that most comparisons fall to the tie-breaks; the oracle is a sorted list.
    rng = np.random.default_rng(seed)
    cap = 64
    hk, hg, hs = np.empty(cap), np.empty(cap), np.empty(cap, dtype=np.int64)
    size, tag, held = 0, 0, []
    for _ in range(3000):
        op = rng.integers(3) if size else 0
        if op == 0 and size == cap:
            op = 1
        if op in (0, 2):
            entry = (float(rng.integers(4)), float(rng.integers(3)), tag)
            tag += 1
        if op == 0:
            q.heap_push(hk, hg, hs, size, *entry)
            size += 1
            held.append(entry)
            continue
        least = min(held, key=order)
        assert (hk[0], hg[0], hs[0]) == least
        held.remove(least)
        if op == 1:
            size -= 1
            if size:
                q.heap_pop_root(hk, hg, hs, size)
        else:
            q.heap_replace_root(hk, hg, hs, size, *entry)
            held.append(entry)
        assert size == len(held)


def test_the_layout_gives_each_cell_its_class_inside_a_wall_border():
    rng = np.random.default_rng(5)
    outage = rng.random((7, 9)) < 0.4
    blocked = np.zeros_like(outage)
    blocked[2:4, 3:6] = True
    qm = QualityMap.from_outage(outage).with_blocked(blocked)
    for impassable in (False, True):
        grid = PaddedGrid.of(qm, outage_impassable=impassable)
        expected = np.full((9, 11), WALL, dtype=np.uint8)
        expected[1:-1, 1:-1] = np.where(blocked, BLOCKED, np.where(outage, WALL if impassable else OUTAGE, SERVED))
        assert grid.cls.dtype == np.uint8 and grid.width == 11 and grid.has_blocked
        assert np.array_equal(grid.cls.reshape(9, 11), expected)
