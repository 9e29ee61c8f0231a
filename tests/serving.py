"""The real ``skyroute serve`` in a subprocess on a free local port, for the page's and the load tests."""

from __future__ import annotations

import contextlib
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request

#: Seconds a server may take to answer its first request (radio map, kernels loaded, warm-up; a loaded CI box).
START_S = 180.0


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def cli_server(*args: str):
    """``skyroute serve ARGS --port P --quiet`` until the block ends: yields (base URL, the process)."""
    port = free_port()
    cmd = [sys.executable, "-m", "skyroute", "serve", *args, "--port", str(port), "--quiet"]
    log = tempfile.TemporaryFile(mode="w+")  # noqa: SIM115 (closed in the finally); a file: a full pipe would stall the server
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=log, text=True)
    base = f"http://127.0.0.1:{port}"

    def stderr() -> str:
        log.seek(0)
        return log.read()

    try:
        t0 = time.monotonic()
        while True:
            try:
                urllib.request.urlopen(base + "/api/map", timeout=5).read()
                break
            except OSError:
                if proc.poll() is not None:
                    raise RuntimeError(f"skyroute serve {' '.join(args)} stopped: {stderr()}") from None
                if time.monotonic() - t0 > START_S:
                    raise RuntimeError(f"skyroute serve {' '.join(args)} did not answer in {START_S:g} s") from None
                time.sleep(0.1)
        yield base, proc
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        log.close()
