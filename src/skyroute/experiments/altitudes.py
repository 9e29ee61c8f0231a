"""A pair of the study planned across altitudes: the best constant height against a path that climbs.

The paper fixes the height at 200 m. Here the study's scenario is computed
at `HEIGHTS_M`; the pair is planned at each constant height (a 2-D plan on
that layer) and once through the volume of all of them, from and to the
lowest layer (a take-off and a landing), where the metres climbed and
descended are flown and climbing costs `CLIMB_COST` metres more a metre.
Both use the additive model at `ALPHA`, so their costs compare directly.
Where the scenario has buildings, the volume and each constant-height map
keep out of the cells they block, with the default clearances
(:meth:`~skyroute.QualityVolume.from_radio_maps`, ``docs/airspace.md``).
"""

from __future__ import annotations

from dataclasses import dataclass

from .. import plan
from ..metrics import Trajectory
from ..radio import Scenario, compute
from ..volume import QualityVolume

__all__ = ["AltitudeStudy", "HEIGHTS_M", "ALPHA", "CLIMB_COST", "plan_across_altitudes"]

#: Layers from 60 m to 300 m (the UMa-AV model's upper end, TR 36.777 Table B-1).
HEIGHTS_M = (60.0, 90.0, 120.0, 150.0, 200.0, 250.0, 300.0)
ALPHA = 5.0
CLIMB_COST = 1.0


@dataclass(frozen=True, eq=False)
class AltitudeStudy:
    """The pair at each constant height, the best of them, and the path through the volume."""

    volume: QualityVolume
    constant: list[tuple[float, Trajectory]]
    best_height_m: float
    best: Trajectory
    through: Trajectory


def plan_across_altitudes(scenario: Scenario, source, destination) -> AltitudeStudy:
    """Plan `source` -> `destination` (cells) at every height of `HEIGHTS_M` and through their volume."""
    maps = [compute(scenario, altitude_m=h) for h in HEIGHTS_M]
    qv = QualityVolume.from_radio_maps(maps)
    constant = [
        (h, plan(r.quality_map(), source, destination, alpha=ALPHA)) for h, r in zip(HEIGHTS_M, maps, strict=True)
    ]
    best_height, best = min(constant, key=lambda c: c[1].cost)
    through = plan(qv, (*source, 0), (*destination, 0), alpha=ALPHA, climb_cost=CLIMB_COST)
    return AltitudeStudy(qv, constant, best_height, best, through)
