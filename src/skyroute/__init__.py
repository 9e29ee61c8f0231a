"""skyroute: quality-aware trajectory planning for cellular-connected UAVs.

The public names are declared here once; everything else is an implementation
detail. The radio-map generator lives in :mod:`skyroute.radio`.
"""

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
from .fields import DistanceField, distance_field
from .metrics import Trajectory, evaluate
from .planning import plan, plan_many
from .qmap import QualityMap
from .tradeoffs import pareto
from .volume import QualityVolume

__all__ = [
    "__version__",
    "DistanceField",
    "InfeasibleConstraintError",
    "InvalidInputError",
    "InvalidMapError",
    "NoPathError",
    "QualityMap",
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
