"""Studies on a Dask cluster: sweep jobs and radio-map tiles as tasks (``pip install "skyroute[cluster]"``).

Dask distributed is the engine. :func:`connect` gives a client: to an
existing scheduler (``--scheduler ADDRESS``), to a ``LocalCluster`` of N
worker processes it starts (``--workers N``), or none (the same code runs
in-process). :func:`run_tasks` runs a function it is given on each of a
list of argument tuples, one task each; it knows nothing of what the tasks
are, so a study hands it the units its in-process code already has and the
cluster computes the same values:

- a sweep's :class:`~skyroute.experiments.sweep.Job` (one ``plan_many``
  call), by :func:`~skyroute.experiments.sweep.run_job`, which
  :func:`~skyroute.experiments.sweep.iter_runs` passes in;
- a tile of rows of a radio map (with its fading outage probability), by
  :meth:`skyroute.radio.MapInputs.tile` (:func:`compute_maps`).

Results are gathered in task order, whatever order the workers finish in,
so the output is the in-process output, row for row. What every task reads
(a map, the pairs) is sent to each worker once, by :func:`share`.

Numba kernels are compiled once per machine, not per task. They are cached
on disk (``cache=True``: next to the installed sources, or in
``NUMBA_CACHE_DIR`` where the installation is read-only; point it at a
folder that all workers of a machine can write), and :func:`connect` warms
every worker up once by loading them all (:func:`warm_up`); a task then finds
them in its process.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable, Iterator, Sequence
from typing import Any, TypeVar

from ..errors import InvalidInputError, SkyrouteError

__all__ = ["connect", "run_tasks", "share", "compute_maps", "warm_up", "INSTALL_HINT"]

T = TypeVar("T")

INSTALL_HINT = 'the cluster options need Dask distributed; install it with pip install "skyroute[cluster]".'


def _distributed():
    try:
        import distributed
    except ImportError:
        raise InvalidInputError(INSTALL_HINT) from None
    return distributed


def warm_up() -> int:
    """Load (or compile) every search and radio kernel in this process; returns the process id.

    A tiny plan of each kind touches each kernel once, so that numba loads
    it from its disk cache here and the tasks that follow run compiled code.
    """
    import numpy as np

    from .. import distance_field, plan, plan_many
    from ..qmap import QualityMap
    from ..radio import Scenario, compute
    from ..volume import QualityVolume

    mask = np.zeros((4, 4), dtype=bool)
    mask[1, 1] = True
    qm = QualityMap.from_outage(mask).with_serving_cells(np.arange(16).reshape(4, 4) % 2)
    for model in ("additive", "paper"):
        for algorithm in ("dijkstra", "astar"):
            plan(qm, (0, 0), (3, 3), alpha=2.0, model=model, algorithm=algorithm)
    plan_many(qm, [((0, 0), (3, 3)), ((0, 0), (2, 3))], alpha=2.0)
    plan(qm, (0, 0), (3, 3), alpha=2.0, handover_cost=1.0)
    distance_field(qm, (0, 0))
    qv = QualityVolume.from_outage(np.stack([mask, mask], axis=2), 10.0, [60.0, 90.0])
    for algorithm in ("dijkstra", "astar"):
        plan(qv, (0, 0, 0), (3, 3, 1), alpha=2.0, algorithm=algorithm)
    tiny = Scenario.paper().replace(area={"cells": (2, 2)})
    compute(tiny)  # the float32 kernel
    compute(tiny, exact=True)  # the float64 one, which buildings, fading and the terrestrial formulas use
    return os.getpid()


@contextlib.contextmanager
def connect(
    workers: int | None = None, scheduler: str | None = None, *, timeout_s: float = 30.0
) -> Iterator[object | None]:
    """A Dask client for ``--workers N`` or ``--scheduler ADDRESS``, its workers warmed up; None for neither."""
    if workers is not None and scheduler is not None:
        raise InvalidInputError("--workers starts a cluster and --scheduler uses one; give one of them.")
    if workers is None and scheduler is None:
        yield None
        return
    distributed = _distributed()
    with contextlib.ExitStack() as stack:
        if workers is not None:
            if not (isinstance(workers, int) and workers >= 1):
                raise InvalidInputError(f"--workers must be a whole number >= 1, got {workers!r}.")
            cluster = stack.enter_context(
                distributed.LocalCluster(
                    n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
                )
            )
            client = stack.enter_context(distributed.Client(cluster))
        else:
            try:
                client = stack.enter_context(distributed.Client(scheduler, timeout=timeout_s))
            except (OSError, TimeoutError) as err:
                raise InvalidInputError(f"cannot reach the Dask scheduler at {scheduler} ({err}).") from None
        if not client.scheduler_info().get("workers"):
            client.wait_for_workers(1, timeout=timeout_s)
        try:
            client.run(warm_up)
        except Exception as err:
            raise SkyrouteError(f"a worker could not load skyroute's kernels: {_reason(err)}") from None
        yield client


def _reason(err: BaseException) -> str:
    text = str(err).strip().rstrip(".")
    return f"{type(err).__name__}: {text}" if not isinstance(err, SkyrouteError) else text


def _gather_in_order(client, futures: list, progress: Callable[[int], None] | None) -> Iterator:
    """The results of `futures`, in their order, as soon as each and all before it are done.

    A task that raises fails the study with its sentence; a worker lost for
    good (Dask retries a task whose worker dies) becomes one sentence too.
    """
    distributed = _distributed()
    done: dict[int, object] = {}
    index = {f.key: n for n, f in enumerate(futures)}
    next_out = 0
    try:
        for future in distributed.as_completed(futures):
            n = index[future.key]
            try:
                done[n] = future.result()
            except SkyrouteError:
                raise
            except distributed.KilledWorker:
                raise SkyrouteError(
                    "a worker died while running a task (out of memory?); the study stopped, nothing half-written."
                ) from None
            except Exception as err:
                raise SkyrouteError(f"a task failed on the cluster: {_reason(err)}.") from None
            if progress is not None:
                progress(n)
            while next_out in done:
                yield done.pop(next_out)
                next_out += 1
    finally:
        for f in futures:
            f.cancel()


def share(client, value: Any) -> Any:
    """`value` sent once to every worker of `client`: a handle that tasks take in its place."""
    return client.scatter(value, broadcast=True)


def run_tasks(
    client, fn: Callable[..., T], calls: Sequence[tuple], progress: Callable[[int], None] | None = None
) -> Iterator[T]:
    """``fn(*call)`` for each of `calls`, each a task on the cluster of `client`, yielded in the order of `calls`.

    `fn` is any function a worker can import (defined at the top of a
    module); the arguments may be handles from :func:`share`. `progress`
    is told the index of each task as it finishes.
    """
    futures = [client.submit(fn, *call, pure=False) for call in calls]
    yield from _gather_in_order(client, futures, progress)


def compute_maps(
    client,
    scenario,
    heights: Sequence[float],
    *,
    rows_per_task: int = 64,
    progress: Callable[[int, int], None] | None = None,
):
    """The radio map of `scenario` at each of `heights`, its rows computed in tiles as tasks."""
    from ..radio import prepare

    maps = []
    total = 0
    plans = []
    for h in heights:
        inputs = prepare(scenario, altitude_m=h)
        n = inputs.n_rows
        tiles = [(a, min(n, a + rows_per_task)) for a in range(0, n, rows_per_task)]
        plans.append((inputs, tiles))
        total += len(tiles)
    finished = 0

    def advance(_n: int) -> None:
        nonlocal finished
        finished += 1
        if progress is not None:
            progress(finished, total)

    for inputs, tiles in plans:
        shared = share(client, inputs)
        parts = list(run_tasks(client, _tile, [(shared, a, b) for a, b in tiles], advance))
        maps.append(inputs.assemble(parts))
    return maps


def _tile(inputs, start: int, stop: int):
    return inputs.tile(start, stop)
