"""skyroute: quality-aware trajectory planning for cellular-connected UAVs.

The public names are declared here once; everything else is an implementation
detail. The radio-map generator lives in :mod:`skyroute.radio`.

The planners and the maps are imported on first use (PEP 562), so that
``import skyroute``, and the command line that reads only a few files, do not
load the compiled kernels before they are needed:

>>> import skyroute
>>> skyroute.plan.__module__, skyroute.QualityMap.__module__
('skyroute.planning', 'skyroute.qmap')
>>> [name for name in skyroute.__all__ if name not in dir(skyroute)]
[]
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from ._version import __version__
from .errors import (
    InfeasibleConstraintError,
    InvalidInputError,
    InvalidMapError,
    NoPathError,
    ScenarioError,
    SearchLimitError,
    SkyrouteError,
)

if TYPE_CHECKING:  # what `__getattr__` returns, for type checkers and editors
    from .fields import DistanceField, distance_field
    from .metrics import Trajectory, evaluate
    from .planning import plan, plan_many
    from .qmap import QualityMap, load_grid
    from .tradeoffs import pareto
    from .volume import QualityVolume

#: The public names imported on first use, and the module of each.
_LAZY = {
    "DistanceField": "fields",
    "distance_field": "fields",
    "Trajectory": "metrics",
    "evaluate": "metrics",
    "plan": "planning",
    "plan_many": "planning",
    "QualityMap": "qmap",
    "load_grid": "qmap",
    "pareto": "tradeoffs",
    "QualityVolume": "volume",
}

__all__ = [
    "__version__",
    "DistanceField",
    "InfeasibleConstraintError",
    "InvalidInputError",
    "InvalidMapError",
    "NoPathError",
    "QualityMap",
    "load_grid",
    "QualityVolume",
    "ScenarioError",
    "SearchLimitError",
    "SkyrouteError",
    "Trajectory",
    "distance_field",
    "evaluate",
    "pareto",
    "plan",
    "plan_many",
]


def __getattr__(name: str) -> Any:
    """A public name of :data:`_LAZY`, imported from its module on first use and kept here."""
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})
