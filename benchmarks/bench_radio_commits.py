"""The pinned radio map at another commit and here, side by side: rounds of fresh processes, alternating.

Each round runs, each in a fresh process with ``NUMBA_NUM_THREADS`` pinned:
the map of ``paper_b76e915.toml`` (2000 x 2000 points, 57 cells) at the
other commit (default b76e915, its ``src`` taken with ``git archive``), then
this tree's float32 kernel, then its float64 kernel; the arithmetic ceiling
(``radio_ceiling.py``) last. Reports wall and CPU seconds, point-cells per
second (wall and CPU) and peak resident memory, as medians over the rounds, and
the float32 kernel's fraction of the ceiling by wall and by CPU time.
Run: ``python benchmarks/bench_radio_commits.py [--commit b76e915] [--rounds 3] [--threads 2]``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

BENCH = Path(__file__).resolve().parent
REPO = BENCH.parent
PINNED = BENCH / "paper_b76e915.toml"

_CHILD = """
import json, resource, sys, time
from skyroute.radio import Scenario, compute
s = Scenario.from_toml(sys.argv[1])
kw = {} if sys.argv[2] == "old" else {"exact": sys.argv[2] == "exact"}
compute(s.replace(area={"cells": (8, 8)}), **kw)  # compiled, or loaded from the cache, outside the timing
w, c = time.perf_counter(), time.process_time()
m = compute(s, **kw)
w, c = time.perf_counter() - w, time.process_time() - c
n = s.area.cells[0] * s.area.cells[1] * 57
rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(json.dumps({"wall_s": w, "cpu_s": c, "rate": n / w, "cpu_rate": n / c, "rss_mb": rss}))
"""

_CEILING = """
import json, sys
sys.path.insert(0, sys.argv[1])
from radio_ceiling import ceiling_rates
print(json.dumps(ceiling_rates()))
"""


def run_child(code, args, pythonpath, threads):
    """Run `code` in a fresh process with `pythonpath` first and `threads` Numba threads; its last line's JSON."""
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads), PYTHONPATH=pythonpath)
    out = subprocess.run([sys.executable, "-c", code, *args], env=env, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def source_at(commit: str, into: str) -> str:
    """Extract the package's ``src`` at `commit` (``git archive``) under the folder `into`; the path to it."""
    archive = subprocess.run(["git", "-C", str(REPO), "archive", commit, "src"], capture_output=True, check=True)
    subprocess.run(["tar", "-x", "-C", into], input=archive.stdout, check=True)
    return str(Path(into) / "src")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--commit", default="b76e915")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        paths = {"old": source_at(args.commit, tmp), "fast": str(REPO / "src"), "exact": str(REPO / "src")}
        runs: dict[str, list[dict]] = {k: [] for k in (*paths, "ceiling")}
        for r in range(args.rounds):
            for kind, path in paths.items():
                runs[kind].append(run_child(_CHILD, [str(PINNED), kind], path, args.threads))
            runs["ceiling"].append(run_child(_CEILING, [str(BENCH)], str(REPO / "src"), args.threads))
            print(f"round {r + 1} of {args.rounds} done", file=sys.stderr, flush=True)
    med = {k: {f: statistics.median(x[f] for x in v) for f in v[0]} for k, v in runs.items()}
    names = {"old": f"{args.commit} kernel", "fast": "float32 kernel (default)", "exact": "float64 kernel (exact=True)"}
    print(f"pinned map {PINNED.name}, NUMBA_NUM_THREADS={args.threads}, medians of {args.rounds} alternating rounds")
    print(
        f"{'':30s} {'wall s':>8s} {'CPU s':>8s} {'M point-cells/s':>16s} {'vs ' + args.commit:>12s}"
        f" {'peak RSS MB':>12s}"
    )
    for k, label in names.items():
        m = med[k]
        speed = med["old"]["wall_s"] / m["wall_s"]
        print(
            f"{label:30s} {m['wall_s']:8.2f} {m['cpu_s']:8.2f} {m['rate'] / 1e6:16.1f} {speed:11.2f}x"
            f" {m['rss_mb']:12.0f}"
        )
    ceiling = med["ceiling"]["rate"]
    cpu_ceiling = med["ceiling"]["cpu_rate"]
    fast_cpu_rate = med["fast"]["cpu_rate"]
    print(
        f"arithmetic ceiling: {ceiling / 1e6:.1f} M point-cells/s;"
        f" float32 kernel at {med['fast']['rate'] / ceiling:.0%} of it"
    )
    print(
        f"by CPU time: ceiling {cpu_ceiling / 1e6:.1f} M point-cells per CPU second,"
        f" float32 kernel {fast_cpu_rate / 1e6:.1f} M ({fast_cpu_rate / cpu_ceiling:.0%} of it)"
    )
    for k in runs:
        print(k, json.dumps(runs[k]), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
