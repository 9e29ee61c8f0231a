"""`Grid`: what the code that only reads a map or a volume may rely on, and the one cost-per-metre formula.

A :class:`~skyroute.QualityMap` (cells ``(i, j)``) and a
:class:`~skyroute.QualityVolume` (cells ``(i, j, k)``) both are a `Grid`.
The metrics, the exports and the plots read a grid through this protocol
only; which search a grid gets is decided once, in :mod:`skyroute.route`.

`blocked` is the slot for cells no flight may enter whatever their quality
(no-fly airspace): a boolean array of the grid's shape, or None. Every grid
has None today; a layer that fills it adds a value here, not a branch in
each reader.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from .geo import GeoFrame

__all__ = ["Grid", "cell_cost_per_m"]


@runtime_checkable
class Grid(Protocol):
    """A grid of cells, each served or in outage, on a metric frame.

    Attributes
    ----------
    outage : ndarray of bool
        N x M, or N x M x K through a volume.
    resolution_m : float
        Side of a cell, metres.
    origin_m : tuple of float
        ``(x, y)`` of the grid's lower-left corner, metres.
    frame : GeoFrame or None
        Where the metric frame lies on the Earth, if known.
    serving_cell : ndarray of int or None
        Each cell's serving cell (-1 unknown), where known.
    outage_probability : ndarray of float or None
        Each cell's probability of outage, where kept.
    blocked : ndarray of bool or None
        Cells no flight may enter (None: none).
    """

    @property
    def outage(self) -> np.ndarray: ...

    @property
    def resolution_m(self) -> float: ...

    @property
    def origin_m(self) -> tuple[float, float]: ...

    @property
    def frame(self) -> GeoFrame | None: ...

    @property
    def serving_cell(self) -> np.ndarray | None: ...

    @property
    def outage_probability(self) -> np.ndarray | None: ...

    @property
    def blocked(self) -> np.ndarray | None: ...

    def cell_cost_per_m(self, alpha: float) -> np.ndarray | None:
        """Each cell's cost per metre at `alpha`; None for the binary model (1 served, alpha in outage)."""
        ...


def cell_cost_per_m(
    alpha: float, outage_probability: np.ndarray | None, cost_per_m: np.ndarray | None = None
) -> np.ndarray | None:
    """Each cell's cost per metre flown: a cost map as given, else ``1 + (alpha - 1) p``; None for the binary model.

    The one home of the formula (``docs/planning.md``): with an outage
    probability p, a metre in a cell costs its length plus alpha - 1 times
    its expected outage.

    Examples
    --------
    >>> cell_cost_per_m(3.0, np.array([0.0, 0.5])).tolist()
    [1.0, 2.0]
    >>> cell_cost_per_m(3.0, None) is None
    True
    """
    if cost_per_m is not None:
        return cost_per_m
    if outage_probability is not None:
        return 1.0 + (alpha - 1.0) * outage_probability
    return None
