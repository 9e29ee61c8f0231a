"""Independent oracles for the additive model, written for the tests."""

import math

import numpy as np

MOVES = [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)]


def cell_costs(mask, alpha):
    return np.where(mask, alpha, 1.0)


def csgraph_cost(mask, res, alpha, src, dst, corner_cutting=True):
    """scipy.sparse.csgraph Dijkstra on the additive edge weights."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    n, m = mask.shape
    cost = cell_costs(mask, alpha)
    rows, cols, data = [], [], []
    for i in range(n):
        for j in range(m):
            for di, dj in MOVES:
                a, b = i + di, j + dj
                if not (0 <= a < n and 0 <= b < m):
                    continue
                if math.isinf(cost[i, j]) or math.isinf(cost[a, b]):
                    continue
                if di and dj and not corner_cutting and (math.isinf(cost[a, j]) or math.isinf(cost[i, b])):
                    continue
                step = res * (math.sqrt(2) if di and dj else 1.0)
                rows.append(i * m + j)
                cols.append(a * m + b)
                data.append(step * (cost[i, j] + cost[a, b]) / 2)
    graph = coo_matrix((data, (rows, cols)), shape=(n * m, n * m)).tocsr()
    dist = dijkstra(graph, directed=True, indices=src[0] * m + src[1])
    return float(dist[dst[0] * m + dst[1]])


def mcp_cost(mask, res, alpha, src, dst):
    """scikit-image MCP_Geometric (length times the mean of the two cell costs)."""
    from skimage.graph import MCP_Geometric

    costs = cell_costs(mask, alpha)
    mcp = MCP_Geometric(costs, fully_connected=True, sampling=(res, res))
    cum, _ = mcp.find_costs([src], ends=[dst])
    return float(cum[dst])
