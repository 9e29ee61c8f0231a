"""The paper's reported numbers (section 5), as data for the side-by-side report."""

from __future__ import annotations

#: Per source-destination pair: shortest (alpha = 1) and detour (alpha = inf)
#: lengths of the modified Dijkstra, the QOR of the shortest paths, and the two
#: trade-offs the text quotes ("length increased by x %, QOR improved by y %").
PAIRS = {
    "pair1": {
        "shortest_m": 815.0,
        "detour_m": 945.0,
        "detour_pct": 15.9,
        "qor_shortest_pct": {"dijkstra": 44.6, "astar": 41.1},
        "tradeoffs": {("dijkstra", 1.1): (3.6, 90.2), ("astar", 2.0): (11.25, 108.0)},
        # "the path length already almost approaches the maximum for alpha = 1.4" (Dijkstra)
        "dijkstra_saturation_alpha": 1.4,
    },
    "pair2": {
        "shortest_m": 625.0,
        "detour_m": 776.0,
        "detour_pct": 24.2,
        "qor_shortest_pct": {"dijkstra": 50.7, "astar": 47.5},
        "tradeoffs": {("dijkstra", 1.1): (3.8, 122.0), ("astar", 2.0): (9.3, 134.0)},
        "dijkstra_saturation_alpha": 2.5,
    },
}

#: Outage share of the paper's focus area, read off Figs. 2-3 and consistent
#: with the 41-51 % QOR of its straight paths.
OUTAGE_SHARE = (0.40, 0.50)

#: The alphas drawn in Figs. 2-3.
FIGURE_ALPHAS = (1.0, 1.1, 1.3, 2.0, float("inf"))
