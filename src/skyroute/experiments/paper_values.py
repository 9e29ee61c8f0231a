"""The paper's reported numbers (section 5), as data for the side-by-side report."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class PaperPair:
    """What the paper reports for one source-destination pair.

    Attributes
    ----------
    shortest_m, detour_m : float
        Lengths of the modified Dijkstra's path at alpha = 1 and alpha = inf, metres.
    detour_pct : float
        The detour's lengthening over the shortest path, percent.
    qor_shortest_pct : dict of str to float
        QOR of the shortest path by algorithm (``"dijkstra"``, ``"astar"``), percent.
    tradeoffs : dict of (str, float) to (float, float)
        ``(algorithm, alpha)`` to the quoted ("length increased by x %, QOR
        improved by y %") pair ``(x, y)``.
    dijkstra_saturation_alpha : float
        The alpha at which the text says Dijkstra's length almost reaches its maximum.
    """

    shortest_m: float
    detour_m: float
    detour_pct: float
    qor_shortest_pct: dict[str, float]
    tradeoffs: dict[tuple[str, float], tuple[float, float]]
    dijkstra_saturation_alpha: float


PAIRS = {
    "pair1": PaperPair(
        shortest_m=815.0,
        detour_m=945.0,
        detour_pct=15.9,
        qor_shortest_pct={"dijkstra": 44.6, "astar": 41.1},
        tradeoffs={("dijkstra", 1.1): (3.6, 90.2), ("astar", 2.0): (11.25, 108.0)},
        # "the path length already almost approaches the maximum for alpha = 1.4" (Dijkstra)
        dijkstra_saturation_alpha=1.4,
    ),
    "pair2": PaperPair(
        shortest_m=625.0,
        detour_m=776.0,
        detour_pct=24.2,
        qor_shortest_pct={"dijkstra": 50.7, "astar": 47.5},
        tradeoffs={("dijkstra", 1.1): (3.8, 122.0), ("astar", 2.0): (9.3, 134.0)},
        dijkstra_saturation_alpha=2.5,
    ),
}

#: Outage share of the paper's focus area, read off Figs. 2-3 and consistent
#: with the 41-51 % QOR of its straight paths.
OUTAGE_SHARE = (0.40, 0.50)

#: The alphas drawn in Figs. 2-3.
FIGURE_ALPHAS = (1.0, 1.1, 1.3, 2.0, float("inf"))
