"""Grid planners: the paper's modified Dijkstra and A*, the exact additive model, and the label searches.

A face: the searches live in their modules, and this one names what the
rest of the package imports.

- :mod:`._grid_run` -- :class:`GridRun`, one search of the compiled grid
  kernel (:mod:`._kernel`) to one destination, to many or over every cell,
  and the :class:`SearchResult` paths read off it.
- :mod:`._label_paths` -- :func:`pareto_paths`, :func:`run_bounded_path` and
  :func:`least_run_bound`, the label searches of :mod:`._labels` on a map,
  returning :class:`LabelPaths`.
- :mod:`._driver` -- the label-search driver: :class:`SearchBudget`, the
  rounds of :func:`label_search` (also the volume's, :mod:`.volume`).
- :mod:`._checks` -- the searches' own checks and refusals.
- :mod:`.graph` -- :class:`EdgeGraph`, a graph with costs on its edges, and
  its exact searches: :func:`shortest` (Dijkstra), :func:`front` (BOA*) and
  :func:`least_outage_within` (a length budget).

The user-facing :func:`skyroute.plan` and :func:`skyroute.pareto` add the
path metrics on top. The models: ``docs/planning.md`` and ``docs/tradeoffs.md``.
"""

from __future__ import annotations

from .._checks import ALGORITHMS, MODELS, check_timeout, parse_alpha
from .._checks import check_choice as _check_choice  # noqa: F401
from . import _kernel as _kernel
from . import _labels as _labels
from ._checks import NEIGHBOURS, check_neighbours, outage_endpoint
from ._driver import _MAX_LABELS as _MAX_LABELS
from ._driver import PAUSE_POPS as PAUSE_POPS
from ._driver import LabelRun, SearchBudget, label_search
from ._driver import _drive as _drive
from ._driver import _grown as _grown
from ._grid_run import _NO_TARGETS as _NO_TARGETS
from ._grid_run import GridRun, SearchResult
from ._label_paths import RUN_UNITS, LabelPaths, least_run_bound, pareto_paths, run_bounded_path

# Last: `.graph` imports `.volume`, which imports the names above from this package.
from .graph import EdgeGraph, GraphPath, front, least_outage_within, shortest, shortest_paths  # noqa: E402

# Besides these, the names imported "as" themselves (and `_check_choice`) are shared with `.volume`
# and the planners above: the label-search driver's rounds, the kernels and their constants.
__all__ = [
    "ALGORITHMS",
    "MODELS",
    "NEIGHBOURS",
    "EdgeGraph",
    "GraphPath",
    "RUN_UNITS",
    "GridRun",
    "LabelPaths",
    "LabelRun",
    "SearchBudget",
    "SearchResult",
    "check_neighbours",
    "check_timeout",
    "front",
    "label_search",
    "least_outage_within",
    "least_run_bound",
    "outage_endpoint",
    "pareto_paths",
    "parse_alpha",
    "run_bounded_path",
    "shortest",
    "shortest_paths",
]
