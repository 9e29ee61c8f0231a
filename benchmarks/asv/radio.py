"""Radio maps: the pinned paper map of b76e915, the scenario's options, and the NumPy implementation as peer."""

from __future__ import annotations

import sys
from pathlib import Path

from ._paired import missing, ratio, seconds

BENCH = Path(__file__).resolve().parents[1]
REPO = BENCH.parent
#: The pinned scenario: valid, and the same map, at b76e915 and today.
PINNED = BENCH / "paper_b76e915.toml"
N_CELLS = 57


def pinned(cells: int | None = None):
    """The pinned scenario, or its central `cells` x `cells` points."""
    from skyroute.radio import Scenario

    s = Scenario.from_toml(PINNED)
    if cells is not None:
        half = cells * s.area.resolution_m / 2
        s = s.replace(area={"cells": (cells, cells), "origin_m": (-half, -half)})
    return s


class PinnedMap:
    """The pinned 2000 x 2000 map: seconds, and nanoseconds per point-cell."""

    timeout = 900
    number = 1
    repeat = (1, 3, 120.0)
    warmup_time = 0.0

    def setup(self):
        from skyroute.radio import compute

        self.compute = compute
        self.scenario = pinned()
        compute(pinned(8))  # compiled, or loaded from Numba's cache, outside the timing

    def time_map(self):
        self.compute(self.scenario)

    def track_ns_per_point_cell(self):
        # Time per point-cell, not point-cells per second: asv reads a larger tracked value as worse.
        n, m = self.scenario.area.cells
        return 1e9 * seconds(lambda: self.compute(self.scenario)) / (n * m * N_CELLS)

    track_ns_per_point_cell.unit = "ns/point-cell"  # type: ignore[attr-defined]


def _variant(name: str, cells: int = 64):
    """A `cells` x `cells` map of the pinned scenario with one option on, or of the SNARM city (buildings)."""
    from skyroute.radio import Scenario

    base = pinned(cells)
    try:
        if name == "plain":
            return base
        if name == "shadowing":
            return base.replace(propagation={"shadow_fading": True})
        if name == "fading":  # a thousand fading draws a point and cell: a smaller map
            return pinned(24).replace(propagation={"fading": "rician-rayleigh"})
        snarm = Scenario.from_toml(REPO / "scenarios" / "snarm.toml").replace(area={"cells": (cells, cells)})
        return snarm if name == "buildings" else snarm.replace(buildings={"compat": "snarm-code"})
    except Exception as err:  # the option or the scenario file is not in this version
        raise missing(f"the scenario option {name!r}") from err


class MapOptions:
    """A map with each option that adds work: shadowing, fading, buildings (SNARM city; its compat mode)."""

    params = ["plain", "shadowing", "fading", "buildings", "buildings-compat"]
    param_names = ["option"]
    timeout = 900
    number = 1
    repeat = (1, 3, 60.0)
    warmup_time = 0.0

    def setup(self, option):
        from skyroute.radio import compute

        self.compute = compute
        self.scenario = _variant(option)
        compute(self.scenario.replace(area={"cells": (4, 4)}))

    def time_map(self, option):
        self.compute(self.scenario)


class BuildingsCompat:
    """The SNARM city's map (100 x 100 points) in the SNARM code's compat mode against the default mode."""

    timeout = 900
    number = 1
    repeat = 1
    warmup_time = 0.0

    def setup(self):
        from skyroute.radio import compute

        self.compute = compute
        self.default = _variant("buildings", 100)
        self.compat = _variant("buildings-compat", 100)
        compute(self.default.replace(area={"cells": (4, 4)}))

    def track_compat_over_default(self):
        return ratio(lambda: self.compute(self.compat), lambda: self.compute(self.default), repeats=3)

    track_compat_over_default.unit = "ratio"  # type: ignore[attr-defined]


class AgainstNumPy:
    """The pinned scenario's central 200 x 200 points against the straightforward NumPy implementation."""

    timeout = 900
    number = 1
    repeat = 1
    warmup_time = 0.0

    def setup(self):
        sys.path.insert(0, str(REPO / "tests"))
        from numpy_radio import sinr_map_numpy

        from skyroute.radio import compute

        self.compute = compute
        self.numpy = sinr_map_numpy
        self.scenario = pinned(200)
        compute(pinned(8))
        try:  # the reference reads today's scenario fields, which an older version's scenario lacks
            sinr_map_numpy(pinned(8))
        except AttributeError as err:
            raise missing("a scenario the NumPy reference reads") from err

    def track_skyroute_over_numpy(self):
        return ratio(lambda: self.compute(self.scenario), lambda: self.numpy(self.scenario), repeats=3)

    track_skyroute_over_numpy.unit = "ratio"  # type: ignore[attr-defined]
