"""Shared by the suite: the paired timing whose ratio a ``track_*`` benchmark returns."""

from __future__ import annotations

import statistics
import time

#: Paired repeats per ratio (the median is returned).
REPEATS = 5


def seconds(fn, clock=time.perf_counter) -> float:
    t0 = clock()
    fn()
    return clock() - t0


def ratio(ours, peer, repeats: int = REPEATS, clock=time.perf_counter) -> float:
    """Median over `repeats` of ``time(ours) / time(peer)``, the two run back to back each time.

    The order within a pair flips every repeat, so that neither side always
    runs second (warmer caches, or a load that changed in between). Give
    ``clock=time.process_time`` where both sides run on one thread: CPU time
    moves far less than wall time when other work shares the machine.
    """
    out = []
    for k in range(repeats):
        if k % 2:
            peer_s = seconds(peer, clock)
            ours_s = seconds(ours, clock)
        else:
            ours_s = seconds(ours, clock)
            peer_s = seconds(peer, clock)
        out.append(ours_s / peer_s)
    return statistics.median(out)


def missing(what: str) -> NotImplementedError:
    """The error a setup raises where the commit measured lacks `what` (asv skips the benchmark)."""
    return NotImplementedError(f"{what} is not in this version of skyroute")
