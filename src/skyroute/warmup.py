"""Compiling skyroute's kernels ahead of the work that needs them.

The kernels are compiled by Numba on the first run on a machine and kept
on disk (``cache=True``), so every later run starts at once. The first run
pays about half a minute of compiling; this module lets it pay less:

- :func:`warm` compiles every group of :data:`GROUPS` in worker processes
  (``skyroute warmup``), one group per core;
- :func:`warm_in_background` starts one process that compiles the groups a
  job needs later while the job goes on with what it needs first (``skyroute
  reproduce`` compiles the radio kernels itself and lets a second core
  compile the planners meanwhile).

A kernel compiled twice (by the job and by a worker, at the same moment) is
only compiled twice: Numba writes its cache files whole, and results never
depend on which process compiled a kernel.

Examples
--------
>>> [g.name for g in GROUPS]
['radio', 'plan', 'front', 'volume', 'graph']
"""

from __future__ import annotations

import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

from .errors import InvalidInputError

__all__ = ["GROUPS", "KernelGroup", "WarmupReport", "cold_groups", "warm", "warm_in_background"]


def _radio() -> None:
    from .radio import Scenario, compute

    tiny = Scenario.paper().replace(area={"cells": (4, 3)})
    compute(tiny)  # the float32 kernel the scenario's maps use
    compute(tiny, exact=True)  # and the float64 one


def _maps():
    import numpy as np

    from .qmap import QualityMap

    sinr = np.random.default_rng(0).normal(0.0, 4.0, (12, 12))
    return QualityMap.from_sinr(sinr, 10.0), QualityMap.from_sinr(sinr, 10.0, sigma_db=2.0)


def _plan() -> None:
    from .fields import distance_field
    from .planning import plan, plan_many

    binary, soft = _maps()
    end = (11, 11)
    for model in ("additive", "paper"):
        for algorithm in ("astar", "dijkstra"):
            plan(binary, (0, 0), end, alpha=3.0, model=model, algorithm=algorithm)
            plan(binary, (0, 0), end, alpha="inf", model=model, algorithm=algorithm)
    for algorithm in ("astar", "dijkstra"):
        plan(soft, (0, 0), end, alpha=3.0, algorithm=algorithm)
    plan_many(binary, [((0, 0), end), ((0, 11), (11, 0))], alpha=3.0)
    distance_field(binary, (0, 0), alpha=3.0)


def _front() -> None:
    from .planning import plan
    from .tradeoffs import pareto

    binary, soft = _maps()
    for qm in (binary, soft):
        pareto(qm, (0, 0), (11, 11))
    plan(binary, (0, 0), (11, 11), max_qod=2)
    plan(binary, (0, 0), (11, 11), max_outage_m=30.0)


def _volume() -> None:
    import numpy as np

    from .planning import plan
    from .tradeoffs import pareto
    from .volume import QualityVolume

    sinr = np.random.default_rng(1).normal(0.0, 4.0, (8, 8, 3))
    qv = QualityVolume.from_sinr(sinr, 10.0, [60.0, 90.0, 120.0])
    for algorithm in ("astar", "dijkstra"):
        plan(qv, (0, 0, 0), (7, 7, 0), alpha=3.0, climb_cost=1.0, algorithm=algorithm)
    plan(qv, (0, 0, 0), (7, 7, 0), alpha="inf", algorithm="dijkstra")
    pareto(qv, (0, 0, 0), (7, 7, 2))


def _graph() -> None:
    import numpy as np

    from .search.graph import EdgeGraph, front, least_outage_within, shortest

    # A ring of 6 nodes with one chord, once without and once with coordinates (Dijkstra, then A*).
    u, v = np.array([0, 1, 2, 3, 4, 5, 0]), np.array([1, 2, 3, 4, 5, 0, 3])
    angle = np.arange(6) * np.pi / 3
    xyz = np.column_stack([np.cos(angle), np.sin(angle), np.zeros(6)]) * 10.0
    length = np.linalg.norm(xyz[u] - xyz[v], axis=1)
    outage = length * np.array([0.0, 1.0, 0.5, 0.0, 0.0, 0.2, 0.9])
    for coordinates in (None, xyz):
        g = EdgeGraph.from_edges(6, u, v, length, outage, xyz_m=coordinates)
        shortest(g, 0, 3, weight_outage=8.0)
    front(g, 0, 3)
    least_outage_within(g, 0, 3, 40.0)


def _probe_radio():
    from .radio import _fast

    return _fast.fast_rows


def _probe_plan():
    from .search import _kernel

    return _kernel._run_heap


def _probe_front():
    from .search import _labels

    return _labels.run


def _probe_graph():
    from .search import _graph

    return _graph.boa_run


def _probe_volume():
    from .search import _volume

    return _volume.volume_search


@dataclass(frozen=True)
class KernelGroup:
    """A group of kernels compiled together: a tiny job that calls each, and one kernel that tells if it is cached."""

    name: str
    what: str
    run: Callable[[], None]
    probe: Callable[[], object]

    def __repr__(self) -> str:
        return f"KernelGroup({self.name!r}: {self.what})"


#: Every group, in the order a study needs them.
GROUPS: tuple[KernelGroup, ...] = (
    KernelGroup("radio", "the radio-map kernels (float32 and float64)", _radio, _probe_radio),
    KernelGroup("plan", "the grid searches, distance fields and plan_many", _plan, _probe_plan),
    KernelGroup("front", "the label searches: Pareto fronts and bounded plans", _front, _probe_front),
    KernelGroup("volume", "the volume searches and their fronts", _volume, _probe_volume),
    KernelGroup("graph", "the searches on explicit graphs (the SKYMAP study's)", _graph, _probe_graph),
)
_BY_NAME = {g.name: g for g in GROUPS}


@dataclass(frozen=True)
class WarmupReport:
    """What :func:`warm` compiled: each group's name and seconds, and the wall time."""

    seconds: dict[str, float]
    wall_s: float

    def __repr__(self) -> str:
        return f"WarmupReport({len(self.seconds)} groups in {self.wall_s:.1f} s)"


def _groups(names: Sequence[str] | None) -> list[KernelGroup]:
    if names is None:
        return list(GROUPS)
    unknown = [n for n in names if n not in _BY_NAME]
    if unknown:
        raise InvalidInputError(f"unknown kernel group {unknown[0]!r}; choose among {', '.join(_BY_NAME)}.")
    return [_BY_NAME[n] for n in names]


def is_cached(group: KernelGroup) -> bool:
    """True when the group's probe kernel has a compiled version in Numba's cache for this source."""
    try:
        return bool(group.probe()._cache._cache_file._load_index())  # type: ignore[attr-defined]
    except Exception:  # a Numba without this layout: say cached, and announce nothing
        return True


def cold_groups(names: Sequence[str] | None = None) -> list[str]:
    """The groups (of `names`, default all) whose kernels are not compiled yet on this machine."""
    return [g.name for g in _groups(names) if not is_cached(g)]


def _run_group(name: str) -> tuple[str, float]:
    t0 = time.perf_counter()
    _BY_NAME[name].run()
    return name, time.perf_counter() - t0


def warm(
    names: Sequence[str] | None = None,
    *,
    workers: int = 2,
    progress: Callable[[str, int, int], None] | None = None,
) -> WarmupReport:
    """Compile the groups `names` (default all) in `workers` processes; return the seconds each took.

    `progress(group, done, total)` is called as each group finishes.
    """
    groups = _groups(names)
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InvalidInputError(f"workers must be a whole number >= 1, got {workers!r}.")
    t0 = time.perf_counter()
    seconds: dict[str, float] = {}
    if workers == 1:
        for g in groups:
            seconds[g.name] = _run_group(g.name)[1]
            if progress:
                progress(g.name, len(seconds), len(groups))
    else:
        with ProcessPoolExecutor(max_workers=min(workers, len(groups))) as pool:
            for name, s in pool.map(_run_group, [g.name for g in groups]):
                seconds[name] = s
                if progress:
                    progress(name, len(seconds), len(groups))
    return WarmupReport(seconds, time.perf_counter() - t0)


def warm_in_background(names: Sequence[str]) -> subprocess.Popen | None:
    """Start one quiet process that compiles the groups `names` in turn; None when there is nothing to do.

    The caller ends it (``terminate``) when its own work is done: by then the
    process has compiled what it could, and the caller compiled the rest.
    """
    groups = [g.name for g in _groups(names)]
    if not groups:
        return None
    return subprocess.Popen(
        [sys.executable, "-m", "skyroute.warmup", *groups],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )


if __name__ == "__main__":  # the background process of warm_in_background
    for _name in sys.argv[1:]:
        _run_group(_name)
