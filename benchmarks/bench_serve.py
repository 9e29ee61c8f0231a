"""`skyroute serve` on the paper's map: how long it takes to answer, and how long a plan takes over HTTP.

Starts ``skyroute serve paper`` as a subprocess, polls ``GET /api/map`` until it
answers (the start-up time: scenario, radio map, kernels loaded, app up), then
times ``POST /api/plan`` corner to corner (A*, alpha 1.3) 50 times after one
warm-up request, and prints the start-up time and the median and 95th percentile
of the plans. Run: ``python benchmarks/bench_serve.py``.
"""

from __future__ import annotations

import json
import socket
import statistics
import subprocess
import sys
import time
import urllib.request


def main() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    base = f"http://127.0.0.1:{port}"
    t0 = time.perf_counter()
    proc = subprocess.Popen([sys.executable, "-m", "skyroute", "serve", "paper", "--port", str(port), "--quiet"])
    try:
        while True:
            try:
                urllib.request.urlopen(base + "/api/map", timeout=1).read()
                break
            except OSError:
                if time.perf_counter() - t0 > 60 or proc.poll() is not None:
                    print("the server did not start")
                    return 1
                time.sleep(0.02)
        start_s = time.perf_counter() - t0
        body = json.dumps({"source": {"i": 0, "j": 8}, "destination": {"i": 59, "j": 60}, "alpha": 1.3}).encode()

        def plan() -> float:
            req = urllib.request.Request(base + "/api/plan", data=body, headers={"Content-Type": "application/json"})
            t = time.perf_counter()
            urllib.request.urlopen(req, timeout=10).read()
            return time.perf_counter() - t

        plan()
        times = sorted(plan() for _ in range(50))
        print(f"start-up until GET /api/map answers: {start_s:.2f} s")
        print(
            f"POST /api/plan, 61 x 61, corner to corner: median {1e3 * statistics.median(times):.1f} ms, "
            f"95th percentile {1e3 * times[int(0.95 * len(times))]:.1f} ms"
        )
    finally:
        proc.terminate()
        proc.wait(timeout=10)
    return 0


if __name__ == "__main__":
    sys.exit(main())
