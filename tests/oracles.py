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


def volume_moves(vertical, neighbours=8):
    flat = [(di, dj, 0) for di in (-1, 0, 1) for dj in (-1, 0, 1) if (di, dj) != (0, 0)]
    flat = [d for d in flat if neighbours == 8 or d[0] == 0 or d[1] == 0]
    up_down = [(0, 0, 1), (0, 0, -1)]
    slanted = [(di, dj, dk) for dk in (1, -1) for di, dj, _ in flat]
    return flat + up_down + (slanted if vertical == "any" else [])


def volume_edges(outage, serving, altitudes, res, alpha, climb, descent, handover, vertical, cc, *, blocked=None,
                 neighbours=8, allowed=None):  # fmt: skip
    """Every move the volume cost of docs/planning.md allows, as ``(u, v, length, cost, outage distance)``.

    `u` and `v` are cells ``(i, j, k)``. No move enters a blocked cell, a layer
    outside `allowed` or (alpha = inf) an outage cell; none has a blocked cell
    in the box its two end cells span (docs/airspace.md); without corner
    cutting, no in-layer diagonal component passes an outage wall in either layer.
    """
    n, m, nk = outage.shape
    walls = outage if math.isinf(alpha) else np.zeros_like(outage)
    blocked = np.zeros_like(outage) if blocked is None else blocked
    allowed = np.ones(nk, dtype=bool) if allowed is None else allowed
    weight = np.where(outage, 1.0 if math.isinf(alpha) else alpha, 1.0)
    edges = []
    for i in range(n):
        for j in range(m):
            for k in range(nk):
                if walls[i, j, k] or blocked[i, j, k] or not allowed[k]:
                    continue
                for di, dj, dk in volume_moves(vertical, neighbours):
                    a, b, c = i + di, j + dj, k + dk
                    if not (0 <= a < n and 0 <= b < m and 0 <= c < nk) or walls[a, b, c] or not allowed[c]:
                        continue
                    if blocked[min(i, a) : max(i, a) + 1, min(j, b) : max(j, b) + 1, min(k, c) : max(k, c) + 1].any():
                        continue
                    if not cc and di and dj:
                        corners = [(i + di, j, k), (i, j + dj, k), (i + di, j, c), (i, j + dj, c)]
                        if any(walls[x] for x in corners):
                            continue
                    dz = altitudes[c] - altitudes[k]
                    step = math.sqrt((di * di + dj * dj) * res * res + dz * dz)
                    cost = step * (weight[i, j, k] + weight[a, b, c]) / 2
                    cost += climb * max(dz, 0.0) + descent * max(-dz, 0.0)
                    if serving is not None and serving[i, j, k] != serving[a, b, c]:
                        cost += handover
                    out = step * (int(outage[i, j, k]) + int(outage[a, b, c])) / 2
                    edges.append(((i, j, k), (a, b, c), step, cost, out))
    return edges


def volume_field(outage, serving, altitudes, res, src, alpha, climb, descent, handover, vertical, cc, **rules):
    """The least costs from `src` by the volume cost of docs/planning.md, through scipy's Dijkstra (N x M x K).

    `rules`: the keywords of `volume_edges` (blocked cells, neighbours, allowed layers).
    """
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import dijkstra

    index = np.arange(outage.size).reshape(outage.shape)
    edges = volume_edges(outage, serving, altitudes, res, alpha, climb, descent, handover, vertical, cc, **rules)
    rows = [index[u] for u, *_ in edges]
    cols = [index[v] for _, v, *_ in edges]
    costs = [cost + 1e-300 for *_, cost, _ in edges]  # scipy drops explicit zeros; costs here are > 0 anyway
    graph = csr_matrix((costs, (rows, cols)), shape=(index.size, index.size))
    return dijkstra(graph, indices=index[src]).reshape(outage.shape)


def pareto_front(edges, src, dst, tol=1e-7):
    """Every non-dominated (length, outage distance) from `src` to `dst` over `edges` (those of `volume_edges`).

    Label-correcting search (Martins): each node keeps the labels no other at it dominates.
    """
    out_of = {}
    for u, v, step, _, out in edges:
        out_of.setdefault(u, []).append((v, step, out))
    labels = {src: [(0.0, 0.0)]}
    queue = [(src, 0.0, 0.0)]
    while queue:
        node, g1, g2 = queue.pop()
        if (g1, g2) not in labels[node]:
            continue  # removed by a label that dominates it
        for v, step, out in out_of.get(node, []):
            c1, c2 = g1 + step, g2 + out
            here = labels.setdefault(v, [])
            if any(a <= c1 + tol and b <= c2 + tol for a, b in here):
                continue
            here[:] = [(a, b) for a, b in here if not (c1 <= a + tol and c2 <= b + tol)] + [(c1, c2)]
            queue.append((v, c1, c2))
    return sorted(labels.get(dst, []))
