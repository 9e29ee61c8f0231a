"""The buildings' grid index: the same line of sight as the brute-force segment-box test."""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit

from skyroute.radio.buildings import Buildings, _boxes_blocked, box_grid, line_of_sight, p1410_city


@njit(cache=True)
def _brute_all(boxes, a, b):
    out = np.empty(a.shape[0], dtype=np.bool_)
    for k in range(a.shape[0]):
        out[k] = _boxes_blocked(boxes, a[k, 0], a[k, 1], a[k, 2], b[k, 0], b[k, 1], b[k, 2])
    return out


def _brute(city, a, b):
    return _brute_all(city.boxes, np.ascontiguousarray(a), np.ascontiguousarray(b))


def _indexed(city, a, b):
    return ~line_of_sight(city, a, b)


def _segments(rng, n, lo, hi, z_hi):
    a = np.column_stack([rng.uniform(lo, hi, (n, 2)), rng.uniform(0.0, z_hi, n)])
    b = np.column_stack([rng.uniform(lo, hi, (n, 2)), rng.uniform(0.0, z_hi, n)])
    return a, b


@pytest.mark.parametrize("z_hi", [0.2, 60.0, 200.0], ids=["compat-heights", "among-roofs", "above"])
def test_grid_walk_agrees_with_the_brute_force_test_on_the_snarm_city(z_hi):
    city = p1410_city(seed=0)
    rng = np.random.default_rng(int(z_hi * 10))
    a, b = _segments(rng, 200_000, -100.0, 2100.0, z_hi)
    brute = _brute(city, a, b)
    assert 0.05 < brute.mean() < 0.99 or z_hi == 200.0  # both outcomes occur
    assert np.array_equal(_indexed(city, a, b), brute)


def test_grid_walk_on_axis_aligned_grazing_and_vertical_segments():
    city = p1410_city(seed=2)
    rng = np.random.default_rng(5)
    b0 = city.boxes[rng.integers(0, len(city.boxes), 3000)]
    # Along box faces and edges, straight up, through corners, and from inside a box.
    x = np.where(rng.random(3000) < 0.5, b0[:, 0], rng.uniform(b0[:, 0], b0[:, 2]))
    y = np.where(rng.random(3000) < 0.5, b0[:, 1], rng.uniform(b0[:, 1], b0[:, 3]))
    a = np.column_stack([x, y, rng.uniform(0.0, 100.0, 3000)])
    kind = rng.integers(0, 3, 3000)
    far = np.column_stack([rng.uniform(-50.0, 2050.0, (3000, 2)), rng.uniform(0.0, 100.0, 3000)])
    b = np.where((kind == 0)[:, None], a + [0.0, 0.0, 30.0], np.where((kind == 1)[:, None], far, a + [200.0, 0.0, 0.0]))
    assert np.array_equal(_indexed(city, a, b), _brute(city, a, b))


def test_grid_of_random_overlapping_boxes():
    rng = np.random.default_rng(9)
    lo = rng.uniform(0.0, 500.0, (300, 2))
    boxes = np.column_stack([lo, lo + rng.uniform(0.5, 80.0, (300, 2)), rng.uniform(0.0, 50.0, 300)])
    city = Buildings(boxes)
    a, b = _segments(rng, 200_000, -50.0, 650.0, 60.0)
    assert np.array_equal(_indexed(city, a, b), _brute(city, a, b))


def test_every_box_is_in_the_cells_its_footprint_covers():
    city = p1410_city(seed=1)
    grid, items = box_grid(city.boxes)
    x0, y0, side, nx, ny = grid[:5]
    n = int(nx * ny)
    for k in range(0, len(city.boxes), 37):
        bx0, by0, bx1, by1, h = city.boxes[k]
        for x in np.linspace(bx0, bx1, 4):
            for y in np.linspace(by0, by1, 4):
                c = int(min((y - y0) // side, ny - 1) * nx + min((x - x0) // side, nx - 1))
                assert k in items[items[c] : items[c + 1]]
                assert grid[5 + c] >= h
    assert items[n] == items.size
