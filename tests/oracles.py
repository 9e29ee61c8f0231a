"""Independent oracles for the additive model, written for the tests."""

import heapq
import itertools
import math

import numpy as np

MOVES = [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)]
SQ2 = math.sqrt(2)


def cell_costs(mask, alpha):
    return np.where(mask, alpha, 1.0)


def grid_moves(shape, *, blocked=None, walls=None, corner_cutting=True, neighbours=8):
    """Every move a 2-D search may take, by the rules written out: {cell: [(next cell, step in cells)]}.

    No move enters a blocked cell or a wall. A diagonal is refused when a cell
    of the 2 x 2 box its two end cells span is blocked (docs/airspace.md),
    whatever `corner_cutting` says; without corner cutting it is refused when
    one of them is a wall too (docs/planning.md). `neighbours=4` keeps the
    straight moves.
    """
    n, m = shape
    blocked = np.zeros(shape, dtype=bool) if blocked is None else np.asarray(blocked, dtype=bool)
    walls = np.zeros(shape, dtype=bool) if walls is None else np.asarray(walls, dtype=bool)
    closed = blocked | walls
    out = {}
    for i in range(n):
        for j in range(m):
            out[(i, j)] = []
            if closed[i, j]:
                continue
            for di, dj in MOVES[:neighbours]:
                a, b = i + di, j + dj
                if not (0 <= a < n and 0 <= b < m) or closed[a, b]:
                    continue
                if di and dj:
                    box = [(a, j), (i, b)]
                    if any(blocked[c] for c in box) or (not corner_cutting and any(walls[c] for c in box)):
                        continue
                out[(i, j)].append(((a, b), math.sqrt(2) if di and dj else 1.0))
    return out


def moves_graph(moves, shape, weight):
    """The CSR graph of `moves` (:func:`grid_moves`), an edge u -> v weighing ``weight(u, v, step)``."""
    from scipy.sparse import coo_matrix

    m = shape[1]
    rows, cols, data = [], [], []
    for (i, j), steps in moves.items():
        for (a, b), step in steps:
            rows.append(i * m + j)
            cols.append(a * m + b)
            data.append(weight((i, j), (a, b), step))
    size = shape[0] * shape[1]
    return coo_matrix((data, (rows, cols)), shape=(size, size)).tocsr()


def csgraph_cost(mask, res, alpha, src, dst, corner_cutting=True):
    """scipy.sparse.csgraph Dijkstra on the additive edge weights."""
    return float(csgraph_field(mask, res, alpha, src, corner_cutting)[dst])


def csgraph_field(mask, res, alpha, src, corner_cutting=True, *, blocked=None, neighbours=8):
    """scipy.sparse.csgraph Dijkstra's additive costs from `src` to every cell (N x M, inf where unreached).

    With alpha = inf outage cells are walls; `blocked` cells and the moves of
    :func:`grid_moves` that they refuse are left out of the graph.
    """
    from scipy.sparse.csgraph import dijkstra

    cost = cell_costs(mask, alpha)
    walls = np.isinf(cost)
    moves = grid_moves(mask.shape, blocked=blocked, walls=walls, corner_cutting=corner_cutting, neighbours=neighbours)
    graph = moves_graph(moves, mask.shape, lambda u, v, step: res * step * (cost[u] + cost[v]) / 2)
    dist = dijkstra(graph, directed=True, indices=src[0] * mask.shape[1] + src[1])
    return dist.reshape(mask.shape)


def neighbours(mask, cell):
    """The 8 king's moves from `cell` inside the grid of `mask`'s shape, with their lengths in cells."""
    n, m = mask.shape
    for di, dj in MOVES:
        a, b = cell[0] + di, cell[1] + dj
        if 0 <= a < n and 0 <= b < m:
            yield (a, b), (SQ2 if di and dj else 1.0)


def _steps(mask, moves):
    """The moves of a search: `moves` (:func:`grid_moves`) where given, else every king's move."""
    return (lambda u: moves[u]) if moves is not None else (lambda u: neighbours(mask, u))


def front_by_label_correcting(mask, res, src, dst, moves=None):
    """Every non-dominated (length, outage) label at every cell, until nothing changes."""
    steps = _steps(mask, moves)
    labels = {src: [(0.0, 0.0)]}
    queue = [(src, (0.0, 0.0))]
    while queue:
        u, (g1, g2) = queue.pop()
        if (g1, g2) not in labels.get(u, []):
            continue
        for v, step in steps(u):
            c = (g1 + res * step, g2 + res * step * (int(mask[u]) + int(mask[v])) / 2)
            here = labels.setdefault(v, [])
            if any(a <= c[0] + 1e-9 and b <= c[1] + 1e-9 for a, b in here):
                continue
            here[:] = [(a, b) for a, b in here if not (c[0] <= a + 1e-9 and c[1] <= b + 1e-9)] + [c]
            queue.append((v, c))
    return sorted(labels[dst])


def front_by_brute_force(mask, res, src, dst, moves=None):
    """All simple paths, then their non-dominated (length, outage) pairs."""
    steps = _steps(mask, moves)
    pairs = []

    def walk(path, g1, g2):
        u = path[-1]
        if u == dst:
            pairs.append((g1, g2))
            return
        for v, step in steps(u):
            if v not in path:
                path.append(v)
                walk(path, g1 + res * step, g2 + res * step * (int(mask[u]) + int(mask[v])) / 2)
                path.pop()

    walk([src], 0.0, 0.0)
    return sorted(
        p
        for p in set((round(a, 9), round(b, 9)) for a, b in pairs)
        if not any(
            q[0] <= p[0] + 1e-9 and q[1] <= p[1] + 1e-9 and q != p
            for q in set((round(a, 9), round(b, 9)) for a, b in pairs)
        )
    )


def _run_step(mask, res, u, v, step, run, in_states):
    """The outage run in progress after the step u -> v, and the longest it gets in the step.

    A run is a count of states (`in_states`), or exact counts of straight and
    diagonal half steps in outage, closed when the step enters a served cell.
    """
    if in_states:
        nrun = (run[0] + 1, 0) if mask[v] else (0, 0)
        return nrun, float(nrun[0])
    halves = int(mask[u]) + int(mask[v])
    nrun = (run[0], run[1] + halves) if step > 1 else (run[0] + halves, run[1])
    peak = 0.5 * res * (nrun[0] + nrun[1] * SQ2)
    return ((0, 0) if mask[u] and not mask[v] else nrun), peak


def run_bounded_shortest(mask, res, src, dst, bound, in_states, moves=None):
    """Dijkstra over (cell, run in progress); the run in exact half-step counts or states."""
    steps = _steps(mask, moves)
    start_run = (1, 0) if in_states and mask[src] else (0, 0)
    if in_states and start_run[0] > bound:
        return math.inf
    best = {}
    heap = [(0.0, 0, src, start_run)]
    tick = itertools.count(1)
    while heap:
        g, _, u, run = heapq.heappop(heap)
        if (u, run) in best:
            continue
        best[(u, run)] = g
        if u == dst:
            return g
        for v, step in steps(u):
            nrun, peak = _run_step(mask, res, u, v, step, run, in_states)
            if peak > bound + (0.0 if in_states else 1e-9):
                continue
            if (v, nrun) not in best:
                heapq.heappush(heap, (g + res * step, next(tick), v, nrun))
    return math.inf


def least_run_oracle(mask, res, src, dst, in_states, moves=None):
    """The least longest outage run of any path: Dijkstra on (longest run so far) over (cell, run in progress)."""
    steps = _steps(mask, moves)
    start_run = (1, 0) if in_states and mask[src] else (0, 0)

    def length(run):
        return float(run[0]) if in_states else 0.5 * res * (run[0] + run[1] * SQ2)

    seen = set()
    heap = [(length(start_run), 0, src, start_run)]
    tick = itertools.count(1)
    while heap:
        worst, _, u, run = heapq.heappop(heap)
        if (u, run) in seen:
            continue
        seen.add((u, run))
        if u == dst:
            return worst
        for v, step in steps(u):
            nrun, peak = _run_step(mask, res, u, v, step, run, in_states)
            if (v, nrun) not in seen:
                heapq.heappush(heap, (max(worst, peak), next(tick), v, nrun))
    return math.inf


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


def soft_pareto_front(prob, altitudes, res, src, dst, *, vertical="any", blocked=None, tol=1e-7):
    """Every non-dominated (length, expected outage distance) over the volume's moves (`volume_edges`).

    A move of length l costs ``l (p(u) + p(v)) / 2``, `prob` the cells' outage
    probabilities (N x M x K; 0 and 1 for a binary grid).
    """
    moves = volume_edges(
        np.zeros(prob.shape, dtype=bool), None, altitudes, res, 1.0, 0.0, 0.0, 0.0, vertical, True, blocked=blocked
    )
    edges = [(u, v, step, step, step * (prob[u] + prob[v]) / 2) for u, v, step, _, _ in moves]
    return pareto_front(edges, src, dst, tol=tol)


def random_soft_case(rng, shape, blocked_share):
    """Outage probabilities of `shape` (a fifth of the cells exactly 0), blocked cells, layer altitudes and two free
    cells: (prob, blocked, altitudes, src, dst)."""
    prob = rng.random(shape)
    prob[rng.random(shape) < 0.2] = 0.0
    blocked = rng.random(shape) < blocked_share
    altitudes = np.cumsum(rng.uniform(5.0, 40.0, shape[2])) + 30.0
    src = tuple(int(rng.integers(0, s)) for s in shape)
    dst = tuple(int(rng.integers(0, s)) for s in shape)
    blocked[src] = blocked[dst] = False
    return prob, blocked, altitudes, src, dst
