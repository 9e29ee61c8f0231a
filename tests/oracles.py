"""Independent oracles for the additive model, written for the tests."""

import math

import numpy as np

MOVES = [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)]


def cell_costs(mask, alpha):
    return np.where(mask, alpha, 1.0)


def csgraph_cost(mask, res, alpha, src, dst, corner_cutting=True):
    """scipy.sparse.csgraph Dijkstra on the additive edge weights."""
    return float(csgraph_field(mask, res, alpha, src, corner_cutting)[dst])


def csgraph_field(mask, res, alpha, src, corner_cutting=True):
    """scipy.sparse.csgraph Dijkstra's costs from `src` to every cell (N x M, inf where unreached)."""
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
    return dist.reshape(n, m)


def mcp_cost(mask, res, alpha, src, dst):
    """scikit-image MCP_Geometric (length times the mean of the two cell costs)."""
    from skimage.graph import MCP_Geometric

    costs = cell_costs(mask, alpha)
    mcp = MCP_Geometric(costs, fully_connected=True, sampling=(res, res))
    cum, _ = mcp.find_costs([src], ends=[dst])
    return float(cum[dst])


def volume_moves(vertical):
    flat = [(di, dj, 0) for di in (-1, 0, 1) for dj in (-1, 0, 1) if (di, dj) != (0, 0)]
    up_down = [(0, 0, 1), (0, 0, -1)]
    slanted = [(di, dj, dk) for dk in (1, -1) for di, dj, _ in flat]
    return flat + up_down + (slanted if vertical == "any" else [])


def volume_field(outage, serving, altitudes, res, src, alpha, climb, descent, handover, vertical, cc):
    """The least costs from `src` by the volume cost of docs/planning.md, through scipy's Dijkstra (N x M x K)."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import dijkstra

    n, m, nk = outage.shape
    blocked = outage if math.isinf(alpha) else np.zeros_like(outage)
    weight = np.where(outage, 1.0 if math.isinf(alpha) else alpha, 1.0)
    index = np.arange(n * m * nk).reshape(n, m, nk)
    rows, cols, costs = [], [], []
    for i in range(n):
        for j in range(m):
            for k in range(nk):
                if blocked[i, j, k]:
                    continue
                for di, dj, dk in volume_moves(vertical):
                    a, b, c = i + di, j + dj, k + dk
                    if not (0 <= a < n and 0 <= b < m and 0 <= c < nk) or blocked[a, b, c]:
                        continue
                    if not cc and di and dj:
                        corners = [(i + di, j, k), (i, j + dj, k), (i + di, j, c), (i, j + dj, c)]
                        if any(blocked[x] for x in corners):
                            continue
                    dz = altitudes[c] - altitudes[k]
                    step = math.sqrt((di * di + dj * dj) * res * res + dz * dz)
                    cost = step * (weight[i, j, k] + weight[a, b, c]) / 2
                    cost += climb * max(dz, 0.0) + descent * max(-dz, 0.0)
                    if serving is not None and serving[i, j, k] != serving[a, b, c]:
                        cost += handover
                    rows.append(index[i, j, k])
                    cols.append(index[a, b, c])
                    costs.append(cost + 1e-300)  # scipy drops explicit zeros; costs here are > 0 anyway
    graph = csr_matrix((costs, (rows, cols)), shape=(index.size, index.size))
    return dijkstra(graph, indices=index[src]).reshape(n, m, nk)
