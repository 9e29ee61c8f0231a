"""Shared by the suite: the paired timing whose ratio a ``track_*`` benchmark returns."""

from __future__ import annotations

import statistics
import time

#: Paired repeats per ratio (the median is returned).
REPEATS = 5


def seconds(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def ratio(ours, peer, repeats: int = REPEATS) -> float:
    """Median over `repeats` of ``time(ours) / time(peer)``, the two run back to back each time."""
    return statistics.median(seconds(ours) / seconds(peer) for _ in range(repeats))


def missing(what: str) -> NotImplementedError:
    """The error a setup raises where the commit measured lacks `what` (asv skips the benchmark)."""
    return NotImplementedError(f"{what} is not in this version of skyroute")
