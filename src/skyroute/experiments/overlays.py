"""The alpha sweeps drawn over a length-outage front: one list of alphas, one way to gather them.

``skyroute pareto --png`` plans them (:func:`planned_sweeps`); the study's
Fig. 8 takes them from the runs it already has (:func:`swept_runs`). Both go
through :func:`alpha_sweeps`, at :data:`FRONT_OVERLAY_ALPHAS`, so the two
figures show the same curves in the same order, and
:func:`skyroute.plot.plot_front` draws them.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from ..metrics import Trajectory
from ..qmap import QualityMap
from ..rules import FlightRules
from ..volume import QualityVolume
from .sweep import Run

__all__ = [
    "FRONT_OVERLAY_ALPHAS",
    "OVERLAY_ALGORITHMS",
    "OVERLAY_MODELS",
    "alpha_sweeps",
    "planned_sweeps",
    "swept_runs",
]

#: The alphas whose paths are overlaid on a Pareto front (``skyroute pareto --png``, the study's Fig. 8).
FRONT_OVERLAY_ALPHAS = (1.0, 1.1, 1.3, 1.5, 2.0, 3.0, 5.0, 10.0)
#: The models and the algorithms of the overlays, one curve for each pair of them, in this order.
OVERLAY_MODELS = ("additive", "paper")
OVERLAY_ALGORITHMS = ("dijkstra", "astar")


def alpha_sweeps(
    trajectory_at: Callable[[str, str, float], Trajectory | None],
    models: Sequence[str] = OVERLAY_MODELS,
    algorithms: Sequence[str] = OVERLAY_ALGORITHMS,
    alphas: Sequence[float] = FRONT_OVERLAY_ALPHAS,
) -> dict[str, list[Trajectory]]:
    """The overlays of a front: for each model and algorithm, the trajectories at `alphas`, in that order.

    `trajectory_at(model, algorithm, alpha)` gives one trajectory, or None
    where there is none (no path, or no such run); those are left out.

    Returns
    -------
    dict of str to list of Trajectory
        ``"{model} model, {algorithm}"`` to its trajectories, models first,
        as :func:`skyroute.plot.plot_front` takes them.

    Examples
    --------
    >>> import numpy as np
    >>> from skyroute import QualityMap, plan
    >>> qm = QualityMap.from_outage(np.eye(5, dtype=bool)[::-1])
    >>> sweeps = alpha_sweeps(lambda m, a, alpha: plan(qm, (0, 0), (4, 4), alpha=alpha, model=m, algorithm=a),
    ...                       models=["additive"], alphas=[1.0, 10.0])
    >>> {label: [round(t.length_m, 1) for t in trajs] for label, trajs in sweeps.items()}
    {'additive model, dijkstra': [56.6, 62.4], 'additive model, astar': [56.6, 62.4]}
    """
    sweeps: dict[str, list[Trajectory]] = {}
    for model in models:
        for algorithm in algorithms:
            found = (trajectory_at(model, algorithm, alpha) for alpha in alphas)
            sweeps[f"{model} model, {algorithm}"] = [t for t in found if t is not None]
    return sweeps


def planned_sweeps(
    grid: QualityMap | QualityVolume,
    source,
    destination,
    *,
    speed_mps: float,
    rules: FlightRules | None = None,
    progress: Callable[[str], None] | None = None,
) -> dict[str, list[Trajectory]]:
    """The overlays of the front from `source` to `destination`, each planned (:func:`skyroute.plan`) by `rules`.

    An alpha without a path is left out. On a volume only the additive
    model is planned: the paper's model is 2-D only. `progress` is told the
    curve being planned before each plan.
    """
    from ..errors import NoPathError
    from ..planning import plan

    # The models a grid takes: the library refuses the paper's model on a volume, so it is not asked for.
    models = ("additive",) if isinstance(grid, QualityVolume) else OVERLAY_MODELS

    def at(model: str, algorithm: str, alpha: float) -> Trajectory | None:
        if progress is not None:
            progress(f"alpha sweeps over the front, {model} {algorithm}")
        try:
            return plan(
                grid, source, destination, alpha=alpha, model=model, algorithm=algorithm, rules=rules,
                speed_mps=speed_mps,
            )  # fmt: skip
        except NoPathError:
            return None

    return alpha_sweeps(at, models)


def swept_runs(runs: Sequence[Run], pair: str) -> dict[str, list[Trajectory]]:
    """The overlays of the front of `pair`, from the runs of a sweep that has them (runs without a path left out)."""
    found = {(r.model, r.algorithm, r.alpha): r.trajectory for r in runs if r.pair == pair}
    return alpha_sweeps(lambda model, algorithm, alpha: found.get((model, algorithm, alpha)))
