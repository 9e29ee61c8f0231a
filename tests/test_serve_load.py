"""``skyroute serve`` under load and faults: the real server (uvicorn, in a subprocess) and 8 clients.

500 requests in a fixed mix (plans, fronts, exports, malformed and oversize bodies, slow and
stalled clients) from 8 clients at once, on the default map: no answer is a server error,
every answer comes within the server's --timeout + 1 s, each refusal is one sentence, and the
server's memory (RSS, sampled all along) stays under 1 GB.
"""

from __future__ import annotations

import json
import queue
import random
import socket
import threading
import time

import pytest

httpx = pytest.importorskip("httpx")
psutil = pytest.importorskip("psutil")
pytest.importorskip("uvicorn")

from serving import cli_server  # noqa: E402

TIMEOUT_S = 4.0  # the server's --timeout here
CLIENTS = 8
REQUESTS = 500
RSS_LIMIT_BYTES = 1e9
N = 61  # the default map's cells a side

#: Statuses each kind of request may get: 422 is a sentence (no path, a bound that no path meets, a
#: search stopped at the timeout); no kind may get a 5xx.
ALLOWED = {
    "plan": {200, 422},
    "pareto": {200, 422},
    "export": {200, 422},
    "malformed": {422},
    "oversize": {413},
    "slow": {200, 422},
    "stalled": {408},
}


def _cell(rng):
    return {"i": rng.randrange(N), "j": rng.randrange(N)}


def _requests(seed: int = 20) -> list[tuple[str, str, object]]:
    """The fixed mix: (kind, path, body): a dict to send as JSON, or bytes as they are."""
    rng = random.Random(seed)
    alphas = [1.0, 1.3, 2.0, 5.0, "inf"]
    out: list[tuple[str, str, object]] = []
    malformed = [
        b'{"source": {"i": 0, "j": 8}, "destination": ',
        b"not json",
        b"[1, 2, 3]",
        json.dumps({"source": {"i": 0, "j": 8}, "destination": {"i": 59, "j": 60}, "alpha": 0.5}).encode(),
        json.dumps({"source": {"i": 0}, "destination": {"i": 59, "j": 60}}).encode(),
        json.dumps({"source": {"i": "a", "j": 8}, "destination": {"i": 59, "j": 60}}).encode(),
        json.dumps({"source": {"i": 0, "j": 8}, "destination": {"i": 99999, "j": 60}}).encode(),
        json.dumps({"source": {"i": 0, "j": 8}, "destination": {"i": 5, "j": 6}, "speed_mps": -3}).encode(),
        json.dumps({"source": {"i": 0, "j": 8}, "destination": {"i": 5, "j": 6}, "teleport": True}).encode(),
        b"\xff\xfe\x00garbage",
    ]
    for k in range(REQUESTS):
        roll = rng.random()
        ends = {"source": _cell(rng), "destination": _cell(rng)}
        if k % 125 == 7:
            out.append(("stalled", "/api/plan", b""))
        elif roll < 0.38:
            body = {**ends, "alpha": rng.choice(alphas), "model": rng.choice(["additive", "paper"]),
                    "algorithm": rng.choice(["astar", "dijkstra"])}  # fmt: skip
            if rng.random() < 0.2:
                body = {**ends, rng.choice(["max_qod_s", "max_outage_s"]): rng.choice([5.0, 20.0, 60.0])}
            out.append(("plan", "/api/plan", body))
        elif roll < 0.48:
            out.append(("pareto", "/api/pareto", ends))
        elif roll < 0.64:
            fmt = rng.choice(["json", "plan", "wpl", "geojson", "kml", "csv"])
            options = {o: rng.random() < 0.5 for o in ("smooth", "takeoff", "land")}
            out.append(("export", "/api/export", {**ends, "alpha": rng.choice(alphas), "format": fmt, **options}))
        elif roll < 0.80:
            out.append(("malformed", rng.choice(["/api/plan", "/api/pareto", "/api/export"]), rng.choice(malformed)))
        elif roll < 0.90:  # with its length announced, or chunked (counted by the server as it comes)
            big = b"{" + b" " * (70 * 1024) + b"}"
            out.append(("oversize", "/api/plan", big if rng.random() < 0.5 else ("chunked", big)))
        else:
            out.append(("slow", "/api/plan", {**ends, "alpha": rng.choice(alphas)}))
    return out


def _raw(base: str, path: str, body: bytes, pieces: int, pause_s: float, stall: bool) -> tuple[int, bytes]:
    """A client that sends its body slowly, in `pieces` with `pause_s` between; with `stall`, never all of it."""
    host, port = base.removeprefix("http://").split(":")
    with socket.create_connection((host, int(port)), timeout=TIMEOUT_S + 5) as s:
        length = len(body) + (50 if stall else 0)
        head = f"POST {path} HTTP/1.1\r\nHost: {host}\r\nContent-Type: application/json\r\nContent-Length: {length}\r\n"
        s.sendall(head.encode() + b"Connection: close\r\n\r\n")
        step = max(1, len(body) // pieces)
        for k in range(0, len(body), step):
            time.sleep(pause_s)
            s.sendall(body[k : k + step])
        data = b""
        while chunk := s.recv(65536):
            data += chunk
    status = int(data.split(b" ", 2)[1])
    return status, data.split(b"\r\n\r\n", 1)[1]


def test_the_server_under_8_clients_and_500_mixed_requests_answers_each_in_time_without_a_server_error():
    work: queue.Queue = queue.Queue()
    for item in _requests():
        work.put(item)
    results: list[tuple[str, int, float, bytes]] = []
    lock = threading.Lock()
    with cli_server("paper", "--anchor", "48.137", "11.575", "--timeout", f"{TIMEOUT_S:g}") as (base, proc):
        server = psutil.Process(proc.pid)
        peak = [server.memory_info().rss]
        done = threading.Event()

        def sample() -> None:
            while not done.is_set():
                peak[0] = max(peak[0], server.memory_info().rss)
                time.sleep(0.05)

        def client() -> None:
            with httpx.Client(base_url=base, timeout=TIMEOUT_S + 5) as http:
                while True:
                    try:
                        kind, path, body = work.get_nowait()
                    except queue.Empty:
                        return
                    t0 = time.monotonic()
                    if kind in ("slow", "stalled"):
                        raw = json.dumps(body).encode() if isinstance(body, dict) else b'{"source": '
                        status, content = _raw(base, path, raw, 3, 0.2, stall=kind == "stalled")
                    elif isinstance(body, dict):
                        res = http.post(path, json=body)
                        status, content = res.status_code, res.content
                    elif isinstance(body, tuple):
                        data = body[1]
                        pieces = (data[k : k + 8192] for k in range(0, len(data), 8192))
                        res = http.post(path, content=pieces, headers={"content-type": "application/json"})
                        status, content = res.status_code, res.content
                    else:
                        res = http.post(path, content=body, headers={"content-type": "application/json"})
                        status, content = res.status_code, res.content
                    with lock:
                        results.append((kind, status, time.monotonic() - t0, content))

        watcher = threading.Thread(target=sample, daemon=True)
        watcher.start()
        clients = [threading.Thread(target=client) for _ in range(CLIENTS)]
        for c in clients:
            c.start()
        for c in clients:
            c.join()
        assert httpx.get(base + "/api/map").status_code == 200  # still up
        done.set()
        watcher.join()
    assert len(results) == REQUESTS
    kinds = {kind for kind, *_ in results}
    assert kinds == set(ALLOWED)
    for kind, status, elapsed_s, content in results:
        assert status in ALLOWED[kind], (kind, status, content[:200])
        assert elapsed_s <= TIMEOUT_S + 1.0, (kind, status, elapsed_s)
        if status != 200:
            detail = json.loads(content)["detail"]
            assert isinstance(detail, str) and detail.endswith(".") and "\n" not in detail, detail
    assert sum(status == 200 for kind, status, *_ in results if kind in ("plan", "pareto", "export")) > 100
    assert peak[0] < RSS_LIMIT_BYTES, f"{peak[0] / 2**20:.0f} MiB"
    counts: dict[tuple[str, int], int] = {}
    for kind, status, *_ in results:
        counts[kind, status] = counts.get((kind, status), 0) + 1
    slowest = max(elapsed_s for kind, _, elapsed_s, _ in results if kind != "stalled")
    print(f"statuses {sorted(counts.items())}; peak RSS {peak[0] / 2**20:.0f} MiB; slowest {slowest:.2f} s")
