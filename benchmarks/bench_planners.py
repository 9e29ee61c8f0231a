"""Planner speed against its peers, in one process, on the same maps.

Maps: spatially correlated outage (smoothed noise thresholded at 45 %
outage), planned corner to corner at several alpha. Peers:

- ``scipy.sparse.csgraph.dijkstra`` on the same additive edge weights (graph
  build timed apart from the query; a single-source search, it has no target);
- scikit-image ``MCP_Geometric`` with ``ends=`` (the same additive model);
- ``pyastar2d``: a simpler model (a step costs the weight of the cell entered,
  diagonals cost the same as straight steps), reported as such;
- networkx ``astar_path_length`` on small grids only.

Every run checks that skyroute's additive cost equals the exact oracles' to
1e-9 relative. Run: ``python benchmarks/bench_planners.py [--sizes 61 512]``.

``--against COMMIT`` times this tree's searches against another commit's
instead, on the first size's map: rounds of fresh processes, the two sides
alternating, and the median ratio of their times (``--rounds``, default 5).

``--peers`` times Dijkstra against SciPy's query and A* against pyastar2d on
the first size's map, paired (``--repeats`` pairs, CPU and wall time):
``python benchmarks/bench_planners.py --peers --sizes 2048 --alphas 1 2 inf``.
"""

from __future__ import annotations

import argparse
import gc
import math
import statistics
import sys
import time
import tracemalloc

import numpy as np

import skyroute
from skyroute.search import parse_alpha
from skyroute.synthetic import correlated_outage

SQRT2 = math.sqrt(2.0)
MOVES = [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)]


def cell_costs(qm, alpha):
    return np.where(qm.outage, alpha, 1.0)


def additive_graph(qm, alpha):
    """CSR graph of the additive model: c(u, v) = l (m(u) + m(v)) / 2."""
    from scipy.sparse import csr_matrix

    n, m = qm.shape
    cost = cell_costs(qm, alpha)
    idx = np.arange(n * m).reshape(n, m)
    rows, cols, data = [], [], []
    for di, dj in MOVES:
        a = (slice(max(0, -di), n - max(0, di)), slice(max(0, -dj), m - max(0, dj)))
        b = (slice(max(0, di), n + min(0, di)), slice(max(0, dj), m + min(0, dj)))
        step = qm.resolution_m * (SQRT2 if di and dj else 1.0)
        w = step * (cost[a] + cost[b]) / 2.0
        keep = np.isfinite(w)
        rows.append(idx[a][keep])
        cols.append(idx[b][keep])
        data.append(w[keep])
    return csr_matrix((np.concatenate(data), (np.concatenate(rows), np.concatenate(cols))), shape=(n * m, n * m))


def timed(fn, repeats):
    times, out = [], None
    for _ in range(repeats):
        gc.collect()
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def search_memory(qm, src, dst, alpha, algorithm, model):
    """Peak bytes a search allocates: NumPy arrays (traced) plus the open list."""
    tracemalloc.start()
    t = skyroute.plan(qm, src, dst, alpha=alpha, algorithm=algorithm, model=model)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak + t.extra["heap_bytes"]


def fmt_alpha(a):
    return "inf" if math.isinf(a) else f"{a:g}"


def bench_map(size):
    """The benchmark's map of `size` x `size` cells and its (source, destination)."""
    qm = correlated_outage((size, size), outage_share=0.45, correlation_cells=max(2.0, size / 60), seed=size)
    # Corner to corner, moved to the nearest cells of the largest served region
    # so that alpha = inf has a path too; the same pair for every alpha.
    from scipy.ndimage import label

    regions, _ = label(~qm.outage, structure=np.ones((3, 3)))
    largest = np.argmax(np.bincount(regions.ravel())[1:]) + 1
    served = np.argwhere(regions == largest)
    src = tuple(int(v) for v in served[np.argmin(served.sum(axis=1))])
    dst = tuple(int(v) for v in served[np.argmax(served.sum(axis=1))])
    return qm, src, dst


def bench(size, alphas, repeats, rows, check):
    from scipy.sparse.csgraph import dijkstra as csgraph_dijkstra
    from skimage.graph import MCP_Geometric

    qm, src, dst = bench_map(size)
    n_cells = size * size
    for alpha in alphas:
        label = f"{size}^2 alpha={fmt_alpha(alpha)}"
        results = {}
        for model in ("additive", "paper"):
            for algorithm in ("dijkstra", "astar"):
                skyroute.plan(qm, src, dst, alpha=alpha, algorithm=algorithm, model=model)  # compile / warm
                sec, t = timed(
                    lambda: skyroute.plan(qm, src, dst, alpha=alpha, algorithm=algorithm, model=model), repeats
                )
                mem = search_memory(qm, src, dst, alpha, algorithm, model)
                results[f"skyroute {model} {algorithm}"] = dict(
                    sec=sec, expanded=t.expanded, cost=t.cost, bytes_per_cell=mem / n_cells
                )
        ref = results["skyroute additive dijkstra"]["cost"]
        # scipy: graph build and query timed apart.
        if size <= 4096:
            build, graph = timed(lambda: additive_graph(qm, alpha), 1)
            s = src[0] * size + src[1]
            d = dst[0] * size + dst[1]
            sec, dist = timed(lambda: csgraph_dijkstra(graph, directed=True, indices=s), max(1, repeats // 2))
            results["scipy csgraph dijkstra (query)"] = dict(
                sec=sec, expanded=int(np.isfinite(dist).sum()), cost=float(dist[d])
            )
            results["scipy csgraph graph build"] = dict(sec=build, expanded=0, cost=math.nan)
            del graph, dist
        costs = cell_costs(qm, alpha)

        def mcp():
            m = MCP_Geometric(costs, fully_connected=True, sampling=(qm.resolution_m, qm.resolution_m))
            cum, _ = m.find_costs([src], ends=[dst])
            return float(cum[dst])

        sec, c = timed(mcp, repeats)
        results["skimage MCP_Geometric"] = dict(sec=sec, expanded=0, cost=c)
        try:
            import pyastar2d

            weights = np.where(qm.outage, np.float32(alpha) if math.isfinite(alpha) else np.inf, 1.0).astype(np.float32)
            sec, path = timed(lambda: pyastar2d.astar_path(weights, src, dst, allow_diagonal=True), repeats)
            results["pyastar2d (simpler model)"] = dict(sec=sec, expanded=0, cost=math.nan)
        except ImportError:
            pass
        if size <= 128:
            import networkx as nx

            graph = additive_graph(qm, alpha)
            G = nx.from_scipy_sparse_array(graph, create_using=nx.DiGraph)

            def nx_astar():
                return nx.astar_path_length(
                    G,
                    src[0] * size + src[1],
                    dst[0] * size + dst[1],
                    heuristic=lambda a, b: qm.resolution_m * math.hypot(a // size - b // size, a % size - b % size),
                )

            sec, c = timed(nx_astar, repeats)
            results["networkx astar"] = dict(sec=sec, expanded=0, cost=c)
        for name in ("scipy csgraph dijkstra (query)", "skimage MCP_Geometric", "networkx astar"):
            if name in results and math.isfinite(ref):
                other = results[name]["cost"]
                ok = abs(other - ref) <= 1e-9 * max(1.0, abs(ref))
                a_cost = results["skyroute additive astar"]["cost"]
                ok &= abs(a_cost - ref) <= 1e-9 * max(1.0, abs(ref))
                check.append((label, name, ref, other, ok))
        for name, r in results.items():
            rows.append((label, name, r))


def print_table(rows):
    from rich.console import Console
    from rich.table import Table

    table = Table(title="Planner benchmark (median wall time of one call)")
    for col in (
        "map",
        "method",
        "median s",
        "expanded",
        "M exp/s",
        "B/cell",
        "vs sky dijkstra",
        "vs sky astar",
        "cost m",
    ):
        table.add_column(col, justify="right" if col not in ("map", "method") else "left")
    by_map = {}
    for label, name, r in rows:
        by_map.setdefault(label, {})[name] = r
    for label, res in by_map.items():
        dj = res["skyroute additive dijkstra"]["sec"]
        asr = res["skyroute additive astar"]["sec"]
        for name, r in res.items():
            sec = r["sec"]
            rate = r["expanded"] / sec / 1e6 if r["expanded"] and sec > 0 else math.nan
            table.add_row(
                label,
                name,
                f"{sec:.4f}",
                str(r["expanded"] or "-"),
                "-" if math.isnan(rate) else f"{rate:.1f}",
                f"{r['bytes_per_cell']:.1f}" if "bytes_per_cell" in r else "-",
                f"{dj / sec:.2f}" if sec > 0 else "-",
                f"{asr / sec:.2f}" if sec > 0 else "-",
                "-" if math.isnan(r["cost"]) else f"{r['cost']:.3f}",
            )
        table.add_section()
    Console(width=160).print(table)
    print("'vs sky X' = skyroute additive X time / this method's time (below 1: skyroute is faster).")
    ratios = Table(title="skyroute's time as a share of its peers' (additive model)")
    for col in (
        "map",
        "dijkstra / scipy query",
        "dijkstra / MCP_Geometric",
        "astar / pyastar2d",
        "dijkstra M exp/s",
        "peak B/cell (dijkstra, astar)",
    ):
        ratios.add_column(col, justify="right" if col != "map" else "left")
    for label, res in by_map.items():
        dj, a = res["skyroute additive dijkstra"], res["skyroute additive astar"]
        scipy_q = res.get("scipy csgraph dijkstra (query)", {}).get("sec", math.nan)
        py = res.get("pyastar2d (simpler model)", {}).get("sec", math.nan)
        ratios.add_row(
            label,
            f"{dj['sec'] / scipy_q:.2f}",
            f"{dj['sec'] / res['skimage MCP_Geometric']['sec']:.2f}",
            f"{a['sec'] / py:.2f}",
            f"{dj['expanded'] / dj['sec'] / 1e6:.1f}",
            f"{dj['bytes_per_cell']:.1f}, {a['bytes_per_cell']:.1f}",
        )
    Console(width=160).print(ratios)


def paired_cases(alphas):
    """The searches a paired run times: (name, keywords of `skyroute.plan`; with ``field``, a distance field)."""
    cases = []
    for a in alphas:
        for model in ("additive", "paper"):
            for algorithm in ("dijkstra", "astar"):
                cases.append((f"plan {model} {algorithm} alpha={a}", dict(alpha=a, model=model, algorithm=algorithm)))
        if a == "inf":
            cases.append(("plan additive astar alpha=inf no corner cutting", dict(alpha=a, corner_cutting=False)))
    cases.append((f"distance field alpha={alphas[0]}", dict(alpha=alphas[0], field=True)))
    return cases


# One side of a paired run, in a fresh process: every case of `paired_cases` once outside the
# timing (compiled, or loaded from the cache), then `repeats` times, the least kept: CPU seconds
# of the process (a machine shared with other work stretches wall time far more) and wall seconds.
# A case whose API the commit lacks (a keyword, distance_field) is left out, and named.
_PAIRED_CHILD = """
import json, sys, time
sys.path.insert(0, sys.argv[1])
import skyroute
from bench_planners import bench_map, paired_cases
qm, src, dst = bench_map(int(sys.argv[2]))
out = {}
for name, kwargs in paired_cases(sys.argv[4].split(",")):
    if kwargs.pop("field", False):
        call = lambda: skyroute.distance_field(qm, src, **kwargs)
    else:
        call = lambda: skyroute.plan(qm, src, dst, **kwargs)
    try:
        call()
    except (AttributeError, TypeError) as error:
        print(f"{name}: not in this commit's API ({error})", file=sys.stderr)
        continue
    cpu, wall = [], []
    for _ in range(int(sys.argv[3])):
        c, w = time.process_time(), time.perf_counter()
        call()
        cpu.append(time.process_time() - c)
        wall.append(time.perf_counter() - w)
    out[name] = {"cpu": min(cpu), "wall": min(wall)}
print(json.dumps(out))
"""


def paired(commit, size, alphas, rounds, repeats, threads):
    """This tree's searches against `commit`'s on the same map: `rounds` pairs of fresh processes, alternating.

    Each round runs both sides, the order flipped every round (so that a
    drift of the machine's speed falls on both alike); the ratio of a round is
    this tree's median time over `commit`'s, and the report is the median
    ratio over the rounds. Below 1: this tree is faster.
    """
    import tempfile

    from bench_radio_commits import REPO, run_child, source_at

    bench_dir = str(REPO / "benchmarks")
    args = [bench_dir, str(size), str(repeats), ",".join(alphas)]
    ratios: dict[str, dict[str, list[float]]] = {"cpu": {}, "wall": {}}
    with tempfile.TemporaryDirectory() as tmp:
        sides = {"old": source_at(commit, tmp), "new": str(REPO / "src")}
        order = ["old", "new"]
        for r in range(rounds):
            times = {side: run_child(_PAIRED_CHILD, args, sides[side], threads) for side in order}
            for clock, by_name in ratios.items():
                for name, new in times["new"].items():
                    if name in times["old"]:  # the cases both commits' API has
                        by_name.setdefault(name, []).append(new[clock] / times["old"][name][clock])
            order.reverse()
            print(f"round {r + 1} of {rounds} done", file=sys.stderr, flush=True)
    print(
        f"{size} x {size} map; this tree's time / {commit}'s (the least of {repeats} calls in each process), "
        f"median of {rounds} paired rounds (below 1: faster)"
    )
    for clock, by_name in ratios.items():
        print(f"{clock} time:")
        for name, values in by_name.items():
            print(f"  {name:52s} {statistics.median(values):6.3f}   ({', '.join(f'{v:.3f}' for v in values)})")
        overall = statistics.median(statistics.median(v) for v in by_name.values())
        print(f"  {'median over the searches':52s} {overall:6.3f}")
    return 0


def clocked(fn):
    """(CPU seconds of the process, wall seconds, result) of one call of `fn`."""
    gc.collect()
    c, w = time.process_time(), time.perf_counter()
    out = fn()
    return time.process_time() - c, time.perf_counter() - w, out


def peers_paired(size, alphas, repeats):
    """skyroute against its peers on the `size` map, paired: each repeat runs both sides back to back.

    Per alpha and repeat: skyroute's additive Dijkstra and SciPy's csgraph
    query (graph built once, outside the timing), skyroute's additive A* and
    pyastar2d, the order within each pair flipped every repeat so that a
    drift of the machine's speed falls on both alike. The ratio of a repeat is
    skyroute's time over the peer's, on CPU time (``time.process_time``) and
    on wall time; the report is the median over the repeats, with the closed
    nodes per second of skyroute's searches at their median times.
    """
    import pyastar2d
    from scipy.sparse.csgraph import dijkstra as csgraph_dijkstra

    qm, src, dst = bench_map(size)
    s = src[0] * size + src[1]
    print(f"{size} x {size} map, medians of {repeats} paired repeats (skyroute / peer; below 1: skyroute is faster)")
    print(f"{'alpha':>6s} {'search':10s} {'peer':16s} {'CPU ratio':>9s} {'wall ratio':>10s} {'closed':>9s}"
          f" {'M closed/s CPU':>14s} {'M closed/s wall':>15s} {'sky CPU s':>9s} {'peer CPU s':>10s}")  # fmt: skip
    bad = 0
    for alpha in alphas:
        graph = additive_graph(qm, alpha)
        weights = np.where(qm.outage, np.float32(alpha) if math.isfinite(alpha) else np.inf, 1.0).astype(np.float32)
        pairs = {
            "dijkstra": (
                "scipy csgraph",
                lambda: skyroute.plan(qm, src, dst, alpha=alpha, algorithm="dijkstra"),
                lambda: csgraph_dijkstra(graph, directed=True, indices=s),
            ),
            "astar": (
                "pyastar2d",
                lambda: skyroute.plan(qm, src, dst, alpha=alpha, algorithm="astar"),
                lambda: pyastar2d.astar_path(weights, src, dst, allow_diagonal=True),
            ),
        }
        for search, (peer_name, ours, peer) in pairs.items():
            t, ref = ours(), peer()  # compiled, or loaded from the cache, outside the timing
            if search == "dijkstra":
                other = float(ref[dst[0] * size + dst[1]])
                if not abs(other - t.cost) <= 1e-9 * max(1.0, abs(other)):
                    print(f"  MISMATCH alpha={fmt_alpha(alpha)}: skyroute {t.cost!r} vs scipy {other!r}")
                    bad += 1
            runs = {"ours": [], "peer": []}
            for r in range(repeats):
                order = ("ours", "peer") if r % 2 == 0 else ("peer", "ours")
                for side in order:
                    cpu, wall, _ = clocked(ours if side == "ours" else peer)
                    runs[side].append((cpu, wall))
            cpu_ratio = statistics.median(a[0] / b[0] for a, b in zip(runs["ours"], runs["peer"], strict=True))
            wall_ratio = statistics.median(a[1] / b[1] for a, b in zip(runs["ours"], runs["peer"], strict=True))
            cpu_s = statistics.median(a[0] for a in runs["ours"])
            wall_s = statistics.median(a[1] for a in runs["ours"])
            peer_cpu_s = statistics.median(a[0] for a in runs["peer"])
            print(
                f"{fmt_alpha(alpha):>6s} {search:10s} {peer_name:16s} {cpu_ratio:9.3f} {wall_ratio:10.3f}"
                f" {t.expanded:9d} {t.expanded / cpu_s / 1e6:14.1f} {t.expanded / wall_s / 1e6:15.1f}"
                f" {cpu_s:9.4f} {peer_cpu_s:10.4f}"
            )
    return 1 if bad else 0


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[61, 512, 2048, 4096])
    parser.add_argument("--alphas", type=str, nargs="+", default=["1", "1.3", "2", "inf"])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument(
        "--against", metavar="COMMIT", help="time this tree's searches against COMMIT's instead (paired rounds)"
    )
    parser.add_argument("--rounds", type=int, default=5, help="paired rounds with --against")
    parser.add_argument("--threads", type=int, default=1, help="NUMBA_NUM_THREADS of the paired processes")
    parser.add_argument(
        "--peers",
        action="store_true",
        help="Dijkstra against SciPy's query and A* against pyastar2d on the first size, paired repeats",
    )
    args = parser.parse_args(argv)
    if args.peers:
        return peers_paired(args.sizes[0], [parse_alpha(a) for a in args.alphas], args.repeats)
    if args.against:
        return paired(args.against, args.sizes[0], args.alphas, args.rounds, args.repeats, args.threads)
    alphas = [parse_alpha(a) for a in args.alphas]
    rows, check = [], []
    for size in args.sizes:
        repeats = args.repeats if size <= 512 else max(1, min(args.repeats, 3 if size <= 2048 else 1))
        print(f"benchmarking {size} x {size} ...", file=sys.stderr, flush=True)
        bench(size, alphas, repeats, rows, check)
    print_table(rows)
    bad = [c for c in check if not c[4]]
    print(f"cost checks against exact oracles: {len(check) - len(bad)} of {len(check)} equal to 1e-9 relative")
    for label, name, ref, other, _ in bad:
        print(f"  MISMATCH {label} {name}: skyroute {ref!r} vs {other!r}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
