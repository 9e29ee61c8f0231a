"""Speed and memory of the 3-D planner against scipy on the same graph.

A 512 x 512 x 8 volume (each layer a spatially correlated outage map, 45 %
outage, the layers 30 m apart from 60 m), planned corner to corner on the
lowest layer at alpha 1.3 with climb_cost 1. scipy's
``csgraph.dijkstra`` runs on the explicit graph of the same edge costs (26
moves; the graph's build is timed apart, and scipy's single-source query
has no target to stop at). Reports the times, their ratio, the cost
agreement and the planner's peak extra memory per cell (the process's peak
RSS growth during the plan, run in a fresh process).
Run: ``python benchmarks/bench_volume.py [--size 512] [--layers 8]``.

``--against COMMIT`` times this tree's volume searches (Dijkstra, A*, the
front on a smaller volume) against another commit's instead, in paired
rounds of fresh processes, as ``bench_planners.py --against`` does.
"""

from __future__ import annotations

import argparse
import math
import resource
import subprocess
import sys
import time

import numpy as np

import skyroute
from skyroute.synthetic import correlated_outage

ALPHA, CLIMB = 1.3, 1.0


def volume(size: int, layers: int) -> skyroute.QualityVolume:
    mask = np.stack([correlated_outage((size, size), seed=100 + k).outage for k in range(layers)], axis=2)
    return skyroute.QualityVolume.from_outage(mask, 10.0, 60.0 + 30.0 * np.arange(layers))


def explicit_graph(qv):
    from scipy.sparse import csr_matrix

    n, m, nk = qv.shape
    w = np.where(qv.outage, ALPHA, 1.0)
    idx = np.arange(n * m * nk).reshape(n, m, nk)
    rows, cols, data = [], [], []
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            for dk in (-1, 0, 1):
                if (di, dj, dk) == (0, 0, 0):
                    continue
                a = tuple(slice(max(0, -d), s - max(0, d)) for d, s in zip((di, dj, dk), (n, m, nk), strict=True))
                b = tuple(slice(max(0, d), s + min(0, d)) for d, s in zip((di, dj, dk), (n, m, nk), strict=True))
                dz = qv.altitudes_m[b[2]] - qv.altitudes_m[a[2]]
                step = np.sqrt((di * di + dj * dj) * qv.resolution_m**2 + dz**2)
                cost = step * (w[a] + w[b]) / 2 + CLIMB * np.maximum(dz, 0.0)
                rows.append(idx[a].ravel())
                cols.append(idx[b].ravel())
                data.append(cost.ravel())
    size = idx.size
    return csr_matrix((np.concatenate(data), (np.concatenate(rows), np.concatenate(cols))), shape=(size, size)), idx


def measure_memory(size: int, layers: int, algorithm: str) -> float:
    """Peak RSS growth during one plan, bytes a cell, in a fresh process."""
    # Linux: writing 5 to clear_refs resets the peak RSS (VmHWM), so that the volume's own making
    # does not count; the peak is then read after the plan.
    code = (
        "import gc, sys; sys.path.insert(0, 'benchmarks'); import bench_volume as b, skyroute; "
        f"qv = b.volume({size}, {layers}); n, m, k = qv.shape; "
        "skyroute.plan(b.volume(4, 2), (0, 0, 0), (3, 3, 0), alpha=b.ALPHA, climb_cost=b.CLIMB, "
        f"algorithm='{algorithm}'); gc.collect(); "
        "kb = lambda key: int(next(l for l in open('/proc/self/status') if l.startswith(key)).split()[1]); "
        "open('/proc/self/clear_refs', 'w').write('5'); base = kb('VmRSS:'); "
        f"skyroute.plan(qv, (0, 0, 0), (n - 1, m - 1, 0), alpha=b.ALPHA, climb_cost=b.CLIMB, algorithm='{algorithm}'); "
        "print((kb('VmHWM:') - base) * 1024 / (n * m * k))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return float(out.stdout.strip())


# One side of a paired run, in a fresh process: each search once outside the timing, then the least
# CPU time of `repeats` calls.
_PAIRED_CHILD = """
import json, sys, time
sys.path.insert(0, sys.argv[1])
import skyroute
from bench_volume import ALPHA, CLIMB, volume
size, layers, repeats = int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
qv, small = volume(size, layers), volume(max(8, size // 5), 4)
n, m, _ = qv.shape
cases = {
    f"{a} alpha {ALPHA}": lambda a=a: skyroute.plan(qv, (0, 0, 0), (n - 1, m - 1, 0), alpha=ALPHA, climb_cost=CLIMB,
                                                    algorithm=a)
    for a in ("dijkstra", "astar")
}
s = small.shape[0]
cases[f"front {s} x {s} x 4"] = lambda: skyroute.pareto(small, (0, 0, 0), (s - 1, s - 1, 0))
out = {}
for name, call in cases.items():
    call()
    cpu = []
    for _ in range(repeats):
        c = time.process_time()
        call()
        cpu.append(time.process_time() - c)
    out[name] = min(cpu)
print(json.dumps(out))
"""


def paired(commit: str, size: int, layers: int, rounds: int, repeats: int) -> int:
    """This tree's volume searches against `commit`'s: `rounds` pairs of fresh processes, order flipped each round."""
    import statistics
    import tempfile

    from bench_radio_commits import REPO, run_child, source_at

    args = [str(REPO / "benchmarks"), str(size), str(layers), str(repeats)]
    ratios: dict[str, list[float]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        sides = {"old": source_at(commit, tmp), "new": str(REPO / "src")}
        order = ["old", "new"]
        for r in range(rounds):
            times = {side: run_child(_PAIRED_CHILD, args, sides[side], 1) for side in order}
            for name, new in times["new"].items():
                ratios.setdefault(name, []).append(new / times["old"][name])
            order.reverse()
            print(f"round {r + 1} of {rounds} done", file=sys.stderr, flush=True)
    print(f"{size} x {size} x {layers} volume; this tree's CPU time / {commit}'s, median of {rounds} paired rounds")
    for name, values in ratios.items():
        print(f"  {name:32s} {statistics.median(values):6.3f}   ({', '.join(f'{v:.3f}' for v in values)})")
    return 0


def main() -> int:
    from rich.console import Console
    from rich.table import Table

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--layers", type=int, default=8)
    parser.add_argument("--against", metavar="COMMIT", help="time this tree's searches against COMMIT's instead")
    parser.add_argument("--rounds", type=int, default=5, help="paired rounds with --against")
    parser.add_argument("--repeats", type=int, default=3, help="calls per search in each process with --against")
    args = parser.parse_args()
    if args.against:
        return paired(args.against, args.size, args.layers, args.rounds, args.repeats)
    qv = volume(args.size, args.layers)
    n, m, nk = qv.shape
    src, dst = (0, 0, 0), (n - 1, m - 1, 0)
    for algorithm in ("dijkstra", "astar"):  # compile or load the cache
        skyroute.plan(volume(4, 2), (0, 0, 0), (3, 3, 0), alpha=ALPHA, climb_cost=CLIMB, algorithm=algorithm)
    times, costs = {}, {}
    for algorithm in ("dijkstra", "astar"):
        t0 = time.perf_counter()
        t = skyroute.plan(qv, src, dst, alpha=ALPHA, climb_cost=CLIMB, algorithm=algorithm)
        times[algorithm], costs[algorithm] = time.perf_counter() - t0, t.cost
    from scipy.sparse.csgraph import dijkstra

    t0 = time.perf_counter()
    graph, idx = explicit_graph(qv)
    build_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    ref = float(dijkstra(graph, indices=idx[src])[idx[dst]])
    scipy_s = time.perf_counter() - t0
    del graph
    table = Table(title=f"3-D plan, {n} x {m} x {nk}, alpha {ALPHA}, climb_cost {CLIMB}, corner to corner")
    for col in ("planner", "seconds", "vs scipy query", "cost", "|cost - scipy| / scipy", "peak extra B/cell"):
        table.add_column(col, justify="right" if col != "planner" else "left")
    for algorithm in ("dijkstra", "astar"):
        table.add_row(
            f"skyroute {algorithm}",
            f"{times[algorithm]:.3f}",
            f"{times[algorithm] / scipy_s:.2f}x",
            f"{costs[algorithm]:.4f}",
            f"{abs(costs[algorithm] - ref) / ref:.1e}",
            f"{measure_memory(args.size, args.layers, algorithm):.1f}",
        )
    table.add_row("scipy dijkstra (query)", f"{scipy_s:.3f}", "1.00x", f"{ref:.4f}", "0", "")
    table.add_row("scipy graph build", f"{build_s:.3f}", "", "", "", "")
    Console(width=160).print(table)
    ok = all(math.isclose(c, ref, rel_tol=1e-9) for c in costs.values())
    print("costs agree with scipy to 1e-9:", ok)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"this process's peak: {peak:,.0f} MiB")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
