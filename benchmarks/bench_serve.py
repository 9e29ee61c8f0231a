"""`skyroute serve` on the paper's map: start-up, the latency of a plan over HTTP, and plans a second under load.

Starts ``skyroute serve paper`` as a subprocess on 127.0.0.1 (loopback only), polls
``GET /api/map`` until it answers (the start-up time: scenario, radio map, kernels
loaded, app up), then

- times ``POST /api/plan`` corner to corner (A*, alpha 1.3), one client, `ROUNDS`
  requests after `WARM_UP`: median (p50) and 99th percentile (p99);
- runs `CLIENTS` clients at once, each with its own keep-alive connection, sending
  `PER_CLIENT` plans of random endpoints (a fixed seed): requests a second over the
  whole run, and p50 / p99 of those requests' latencies;

and the server's peak memory (RSS) over the run. Every loop is bounded. Run:
``python benchmarks/bench_serve.py`` (about 15 s).
"""

from __future__ import annotations

import http.client
import json
import random
import socket
import statistics
import subprocess
import sys
import threading
import time
import urllib.request

ROUNDS = 400
WARM_UP = 20
CLIENTS = 8
PER_CLIENT = 100
N = 61  # cells a side of the paper's map
START_LIMIT_S = 120.0


def percentile(values: list[float], q: float) -> float:
    """The `q` quantile (0..1) of `values`, nearest rank."""
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))]


def post(conn: http.client.HTTPConnection, body: dict) -> float:
    """One ``POST /api/plan`` on `conn`; its latency in seconds (raises unless 200 or 422)."""
    data = json.dumps(body).encode()
    t = time.perf_counter()
    conn.request("POST", "/api/plan", body=data, headers={"Content-Type": "application/json"})
    res = conn.getresponse()
    res.read()
    elapsed = time.perf_counter() - t
    if res.status not in (200, 422):
        raise RuntimeError(f"POST /api/plan answered {res.status}")
    return elapsed


def main() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    base = f"http://127.0.0.1:{port}"
    t0 = time.perf_counter()
    cmd = [sys.executable, "-m", "skyroute", "serve", "paper", "--port", str(port), "--quiet"]
    proc = subprocess.Popen(cmd)
    try:
        while True:
            try:
                urllib.request.urlopen(base + "/api/map", timeout=1).read()
                break
            except OSError:
                if time.perf_counter() - t0 > START_LIMIT_S or proc.poll() is not None:
                    print("the server did not start")
                    return 1
                time.sleep(0.02)
        start_s = time.perf_counter() - t0
        import psutil

        server = psutil.Process(proc.pid)
        corner = {"source": {"i": 0, "j": 8}, "destination": {"i": 59, "j": 60}, "alpha": 1.3}
        conn = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
        for _ in range(WARM_UP):
            post(conn, corner)
        one = [post(conn, corner) for _ in range(ROUNDS)]
        conn.close()

        rng = random.Random(7)
        bodies = [
            [
                {
                    "source": {"i": rng.randrange(N), "j": rng.randrange(N)},
                    "destination": {"i": rng.randrange(N), "j": rng.randrange(N)},
                    "alpha": 1.3,
                }  # fmt: skip
                for _ in range(PER_CLIENT)
            ]
            for _ in range(CLIENTS)
        ]
        latencies: list[float] = []
        lock = threading.Lock()

        def client(mine: list[dict]) -> None:
            c = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
            got = [post(c, b) for b in mine]
            c.close()
            with lock:
                latencies.extend(got)

        threads = [threading.Thread(target=client, args=(b,)) for b in bodies]
        t = time.perf_counter()
        for th in threads:
            th.start()
        for th in threads:
            th.join()
        wall_s = time.perf_counter() - t
        rss = server.memory_info().rss
        print(f"start-up until GET /api/map answers: {start_s:.2f} s")
        print(
            f"POST /api/plan, 61 x 61, corner to corner, one client: p50 {1e3 * statistics.median(one):.1f} ms, "
            f"p99 {1e3 * percentile(one, 0.99):.1f} ms ({ROUNDS} requests)"
        )
        print(
            f"{CLIENTS} clients at once, {len(latencies)} plans of random endpoints: "
            f"{len(latencies) / wall_s:.0f} requests/s, p50 {1e3 * statistics.median(latencies):.1f} ms, "
            f"p99 {1e3 * percentile(latencies, 0.99):.1f} ms; server RSS {rss / 2**20:.0f} MiB"
        )
    finally:
        proc.terminate()
        proc.wait(timeout=10)
    return 0


if __name__ == "__main__":
    sys.exit(main())
