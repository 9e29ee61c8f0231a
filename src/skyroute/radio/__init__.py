"""Aerial radio maps: 3GPP SINR maps of a 19-site network at any UAV height.

One module per concept: :mod:`.layout` (sites, sectors, wrap-around),
:mod:`.antenna` (BS patterns), :mod:`.pathloss` (TR 36.777 Annex B and its
TR 38.901 fall-backs), :mod:`.shadowing`, :mod:`.noise`, :mod:`.scenario`
(validated parameters), and :mod:`.radiomap` (the map itself).

Examples
--------
>>> from skyroute import radio
>>> m = radio.compute(radio.Scenario.paper().replace(area={"cells": (8, 8)}))
>>> qm = m.quality_map()
>>> qm.shape
(8, 8)
"""

from .radiomap import MapInputs, RadioMap, compute, compute_all, describe, prepare
from .scenario import Scenario

__all__ = ["MapInputs", "RadioMap", "Scenario", "compute", "compute_all", "describe", "prepare"]
