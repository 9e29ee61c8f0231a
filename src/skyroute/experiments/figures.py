"""The figures of the paper's study (Figs. 2-8 and the focus-area map), drawn from a finished `Study`."""

from __future__ import annotations

from pathlib import Path

from .. import plot
from ..metrics import DEFAULT_SPEED_MPS
from ..tradeoffs import pareto
from . import paper_values as paper
from .altitudes import CLIMB_COST, plan_across_altitudes
from .overlays import swept_runs
from .reproduce import Study
from .sweep import select

__all__ = ["write_figures"]


def write_figures(study: Study, out: Path) -> list[str]:
    """Draw every figure of `study` into `out`; returns the file names, in order."""
    qm, pairs, runs, studied = study.qm, study.pairs, study.runs, study.scenario
    files: list[str] = []
    fig = plot.plot_focus_area(
        qm,
        pairs,
        title=f"Focus area at {studied.ue.altitude_m:g} m: "
        f"{100 * qm.outage_share:.1f} % below {studied.quality.threshold_db:g} dB",
    )
    plot.save_figure(fig, out / "fig_map.png")
    files.append("fig_map.png")
    for k, pair in enumerate(pairs, start=2):
        for model in ("paper", "additive"):
            panels: list[tuple[str, list]] = []
            for algorithm in ("dijkstra", "astar"):
                trajs = [
                    r.trajectory
                    for r in select(runs, pair=pair.name, model=model, algorithm=algorithm)
                    if r.alpha in paper.FIGURE_ALPHAS and r.trajectory is not None
                ]
                label = "modified Dijkstra" if algorithm == "dijkstra" else "modified A*"
                panels.append((f"({'ab'[len(panels)]}) {label}, {model} model", trajs))
            name = f"fig{k}_{pair.name}_{model}.png"
            shown = ", ".join(plot.alpha_label(a) for a in paper.FIGURE_ALPHAS)
            plot.save_figure(
                plot.plot_pair_panels(
                    qm,
                    panels,
                    title=f"UAV trajectories for {pair.name}",
                    note=f"alphas shown: {shown} (the paper's Figs. 2-3; alphas with the same path share a line); "
                    "every alpha is in metrics.csv",
                ),
                out / name,
            )
            files.append(name)
    for num, (metric, label) in enumerate(plot.METRIC_CURVES, start=4):  # Figs. 4-7, at the study's speed
        name = f"fig{num}_{metric}.png"
        text = label.format(speed_mps=DEFAULT_SPEED_MPS)
        plot.save_figure(plot.plot_metric_curves(runs, metric, text), out / name)
        files.append(name)
    for pair in pairs:
        front = pareto(qm, pair.source, pair.destination)
        fig = plot.plot_front(
            front,
            swept_runs(runs, pair.name),
            title=f"{pair.name}: the exact length-outage front and the alpha-swept paths",
        )
        name = f"fig8_front_{pair.name}.png"
        plot.save_figure(fig, out / name)
        files.append(name)
    if pairs:
        first = pairs[0]
        altitudes = plan_across_altitudes(studied, first.source, first.destination)
        name = f"fig9_altitudes_{first.name}.png"
        title = (
            f"{first.name} from {altitudes.volume.altitudes_m[0]:g} to {altitudes.volume.altitudes_m[-1]:g} m: "
            f"climbing costs {CLIMB_COST:g} m a metre"
        )
        plot.save_figure(plot.plot_altitude_study(altitudes, title), out / name)
        files.append(name)
    return files
