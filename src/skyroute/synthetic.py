"""Synthetic quality maps for tests, benchmarks and examples."""

from __future__ import annotations

import numpy as np

from .errors import InvalidInputError
from .qmap import QualityMap

__all__ = ["correlated_outage"]


def correlated_outage(
    shape: tuple[int, int],
    *,
    outage_share: float = 0.45,
    correlation_cells: float = 8.0,
    seed: int = 0,
    resolution_m: float = 10.0,
) -> QualityMap:
    """A spatially correlated outage map: smoothed white noise, thresholded.

    The paper's maps show coverage holes tens of cells across covering about
    40-50 % of the area; this is a stand-in of that kind for large grids.

    Parameters
    ----------
    shape : tuple of int
        ``(N, M)`` cells.
    outage_share : float, optional
        Fraction of cells in outage, 0 to 1 (exact up to ties).
    correlation_cells : float, optional
        Standard deviation of the Gaussian smoothing, in cells.
    seed : int, optional
        Seed of the noise: the same seed gives the same map.
    resolution_m : float, optional
        Cell side, metres.

    Examples
    --------
    >>> qm = correlated_outage((64, 64), outage_share=0.45, seed=1)
    >>> round(qm.outage_share, 2)
    0.45
    """
    from scipy.ndimage import gaussian_filter

    if not 0.0 <= outage_share <= 1.0:
        raise InvalidInputError(f"outage_share must lie in [0, 1], got {outage_share!r}.")
    rng = np.random.default_rng(seed)
    field = gaussian_filter(rng.standard_normal(shape), correlation_cells, mode="wrap")
    cut = np.quantile(field, outage_share) if 0 < outage_share < 1 else (np.inf if outage_share == 1 else -np.inf)
    return QualityMap.from_outage(
        field < cut,
        resolution_m=resolution_m,
        metadata={
            "synthetic": "correlated_outage",
            "seed": seed,
            "outage_share": outage_share,
            "correlation_cells": correlation_cells,
        },
    )
