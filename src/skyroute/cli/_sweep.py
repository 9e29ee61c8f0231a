"""``skyroute sweep``: every pair, height, handover cost, model, algorithm and alpha on one map or volume."""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Annotated

import typer

from ._mapoptions import GRID, GridOptions, with_options
from ._options import (
    DEFAULT_SPEED,
    MapOption,
    ProgressOption,
    QuietOption,
    SchedulerOption,
    SpeedOption,
    TimeoutOption,
    WorkersOption,
    duration_text,
    help_panels,
)
from ._progress import Progress, make_console, plural


@help_panels(
    {
        "Map and pairs": ("map_file", "pairs_file", *(f.param for f in GRID.flags)),
        "Study": ("alphas", "algorithms", "models", "speed", "heights", "handover_costs"),
        "Output": ("out", "resume", "quiet", "show_progress"),
        "Limits": ("yes", "timeout"),
        "Cluster": ("workers", "scheduler"),
    }
)
@with_options(grid=GRID)
def sweep_command(
    map_file: MapOption,
    grid: GridOptions,
    pairs_file: Annotated[
        Path,
        typer.Option(
            "--pairs",
            help="CSV: name,source_i,source_j,destination_i,destination_j (or ..._x_m, ..._y_m columns in metres).",
            metavar="FILE",
        ),
    ],
    out: Annotated[
        Path, typer.Option("--out", help="Output folder for metrics.csv, metrics.json and figures.", metavar="DIR")
    ],
    alphas: Annotated[
        str,
        typer.Option("--alphas", help="Alphas: values and start:stop:step ranges, comma-separated.", metavar="LIST"),
    ] = "1:3:0.1,5,10,inf",
    algorithms: Annotated[
        str, typer.Option("--algorithms", help="Comma-separated: dijkstra, astar.", metavar="LIST")
    ] = "dijkstra,astar",
    models: Annotated[
        str, typer.Option("--models", help="Comma-separated: paper, additive.", metavar="LIST")
    ] = "paper,additive",
    speed: SpeedOption = DEFAULT_SPEED,
    yes: Annotated[
        bool, typer.Option("--yes", help="Run a sweep even when it is larger than the limits.", metavar="")
    ] = False,
    resume: Annotated[
        bool,
        typer.Option(
            "--resume",
            help="Keep the runs already logged in --out and plan only the rest; a finished sweep rewrites only "
            "what changed.",
            metavar="",
        ),
    ] = False,
    heights: Annotated[
        str | None,
        typer.Option(
            "--heights", help="Volume: the heights to fly, m, comma-separated (default: every layer).", metavar="LIST"
        ),
    ] = None,
    handover_costs: Annotated[
        str,
        typer.Option(
            "--handover-costs",
            help="Metres of cost per change of serving cell, comma-separated (additive model; needs serving cells).",
            metavar="LIST",
        ),
    ] = "0",
    timeout: TimeoutOption = None,
    quiet: QuietOption = False,
    show_progress: ProgressOption = False,
    workers: WorkersOption = None,
    scheduler: SchedulerOption = None,
) -> None:
    """Plan every combination, logging each run as it completes; then write metrics.csv, metrics.json, figures.

    On a volume (skyroute map --heights) each height is flown as a constant-height flight on its layer.
    """
    from .._atomic import check_output_dir, remove_leftovers
    from .._checks import check_timeout
    from .._memory import available_bytes
    from ..config import SWEEP_FIGURE_PAIRS, SWEEP_MAX_MEMORY_SHARE, SWEEP_MAX_RUNS, SWEEP_MAX_SECONDS
    from ..errors import Interrupted, InvalidInputError, SearchLimitError
    from ..experiments.cluster import connect
    from ..experiments.sweep import (
        RunLog,
        check_choices,
        count_runs,
        estimate,
        iter_runs,
        parse_alphas,
        parse_costs,
        parse_heights,
        read_pairs,
        settings_of,
        write_metrics,
    )
    from ..metrics import check_speed
    from ..qmap import QualityMap
    from ..volume import QualityVolume

    deadline = math.inf if timeout is None else time.monotonic() + check_timeout(timeout)
    out = check_output_dir(out, "--out")
    qm: QualityMap | QualityVolume = grid.load(map_file)
    height_list = parse_heights(heights)
    settings = settings_of(qm, height_list)
    cost_list = parse_costs(handover_costs)
    pairs = read_pairs(pairs_file, settings[0].grid)
    alpha_list = parse_alphas(alphas)
    algos = [a.strip() for a in algorithms.split(",") if a.strip()]
    mods = [m.strip() for m in models.split(",") if m.strip()]
    check_speed(speed)
    console = make_console()
    manifest = {
        "map": str(map_file),
        "map_bytes": map_file.stat().st_size,
        "pairs": [[p.name, list(p.source), list(p.destination)] for p in pairs],
        "alphas": ["inf" if a == float("inf") else a for a in alpha_list],
        "algorithms": algos,
        "models": mods,
        "speed_mps": speed,
        "heights_m": [s.height_m for s in settings],
        "handover_costs": cost_list,
    }
    log = RunLog(out, manifest, resume=resume)
    check_choices(algos, mods)
    total = count_runs(pairs, settings, cost_list, mods, algos, alpha_list)
    no_cluster = "every run was done earlier: no cluster started"
    if log.outputs_current(total):  # a finished sweep whose files are as it wrote them: nothing to do
        remove_leftovers(out)
        if workers is not None or scheduler is not None:
            console.print(no_cluster)
        console.print(
            f"{plural(total, 'run')}, every one done earlier and every file unchanged: nothing to plan or write"
        )
        console.print(f"{plural(total, 'run')} ({log.recorded_missing} without a path) -> {out / 'metrics.csv'}")
        return
    done = log.done()
    cost = estimate(
        qm,
        pairs,
        alpha_list,
        algorithms=algos,
        models=mods,
        speed_mps=speed,
        heights=height_list,
        handover_costs=cost_list,
        done=len(done),
    )
    memory_limit = SWEEP_MAX_MEMORY_SHARE * available_bytes()
    extra_axes = "".join(
        f" x {n} {what}" for n, what in ((len(settings), "heights"), (len(cost_list), "handover costs")) if n > 1
    )
    paper_note = ", the paper's model at handover cost 0 only" if "paper" in mods and max(cost_list) > 0 else ""
    done_note = f"{len(done):,} done earlier, " if done else ""
    console.print(
        f"{plural(cost.runs, 'run')} ({plural(len(pairs), 'pair')}{extra_axes} x {plural(len(mods), 'model')} x "
        f"{plural(len(algos), 'algorithm')} x {plural(len(alpha_list), 'alpha')}{paper_note}), {done_note}"
        f"estimated {duration_text(cost.seconds)} and {cost.memory_bytes / 2**20:,.0f} MiB"
    )
    too_big = cost.runs > SWEEP_MAX_RUNS or cost.seconds > SWEEP_MAX_SECONDS or cost.memory_bytes > memory_limit
    if too_big and not yes:
        raise InvalidInputError(
            f"the sweep is larger than the limits ({SWEEP_MAX_RUNS:,} runs, {duration_text(SWEEP_MAX_SECONDS)}, "
            f"{memory_limit / 2**30:.1f} GiB of memory); narrow --alphas, --pairs, --models or --algorithms, "
            "or pass --yes."
        )
    remove_leftovers(out)  # the temporary files of a killed run
    if len(done) < cost.runs:
        # The cluster is checked and started before any file is opened.
        with connect(workers, scheduler) as client:
            log.start(settings)
            try:
                with Progress("skyroute sweep", quiet=quiet, lines=show_progress) as progress:
                    done_now = len(done)
                    progress.update("planning", done_now, cost.runs)
                    runs_in = iter_runs(
                        qm, pairs, alpha_list, algorithms=algos, models=mods, speed_mps=speed, skip=done,
                        heights=height_list, handover_costs=cost_list, client=client,
                    )  # fmt: skip
                    for run in runs_in:
                        log.add(run)
                        done_now += 1
                        progress.update("planning", done_now, cost.runs)
                        if time.monotonic() > deadline:
                            raise SearchLimitError(
                                f"the sweep stopped at its --timeout of {timeout:g} s with {done_now:,} of "
                                f"{cost.runs:,} runs in {out / RunLog.PARTIAL_CSV}; run it again with --resume to "
                                "plan the rest."
                            )
            except KeyboardInterrupt:
                raise Interrupted(
                    f"interrupted; the runs done so far are in {out / RunLog.PARTIAL_CSV}: run the same command "
                    "with --resume to plan the rest."
                ) from None
            finally:
                log.close()
    elif workers is not None or scheduler is not None:
        console.print(no_cluster)
    log.finish()
    drawn = pairs[:SWEEP_FIGURE_PAIRS]
    runs = log.runs(settings)
    write_metrics(runs, out / "metrics.csv", out / "metrics.json", extra={"map": str(map_file)})
    written = ["metrics.csv", "metrics.json"]
    groups = [(s, c) for s in settings for c in cost_list]
    names = {p.name for p in drawn}
    for setting, handover in groups:
        group = [r for r in runs if r.height_m == setting.height_m and r.handover_cost == handover and r.pair in names]
        suffix = "" if len(groups) == 1 else _suffix(setting.height_m, handover, len(settings), len(cost_list))
        written += _figures(group, drawn, setting.grid, algos, mods, alpha_list, speed, out, suffix)
    log.record_outputs(written, runs)
    missing = sum(r.trajectory is None for r in runs)
    if len(pairs) > len(drawn):
        console.print(f"figures of the first {len(drawn)} of {len(pairs)} pairs; metrics.csv holds every run")
    resumed = f", {len(done)} of them from the earlier run" if done else ""
    console.print(f"{plural(len(runs), 'run')} ({missing} without a path{resumed}) -> {out / 'metrics.csv'}")


def _suffix(height_m: float | None, handover_cost: float, n_heights: int, n_costs: int) -> str:
    """The file-name tag of one (height, handover cost) of a sweep over several."""
    parts = []
    if n_heights > 1:
        parts.append(f"h{height_m:g}m")
    if n_costs > 1:
        parts.append(f"ho{handover_cost:g}")
    return "_" + "_".join(parts)


def _figures(runs, pairs, grid, algos, mods, alpha_list, speed, out: Path, suffix: str) -> list[str]:
    """The metric curves and the path panels of one (height, handover cost) of a sweep; returns their names."""
    from .. import plot
    from ..config import SWEEP_FIGURE_PATHS
    from ..experiments.sweep import select

    models_here = [m for m in mods if any(r.model == m for r in runs)]
    names: list[str] = []
    for metric, label in (
        ("length_m", "path length (m)"),
        ("qor_pct", "QOR (%)"),
        ("max_qod", "max QOD (states)"),
        ("max_qod_s", f"longest outage (s) at {speed:g} m/s"),
    ):
        figure = plot.plot_metric_curves(runs, metric, label, algorithms=algos)
        names.append(f"{metric}{suffix}.png")
        plot.save_figure(figure, out / names[-1])
    for pair in pairs:
        panels = []
        for m in models_here:
            for a in algos:
                here = select(runs, pair=pair.name, model=m, algorithm=a)
                panels.append((f"{m} model, {a}", [r.trajectory for r in here if r.trajectory is not None]))
        note = plot.sweep_paths_note([trajs for _, trajs in panels], alpha_list, SWEEP_FIGURE_PATHS)
        figure = plot.plot_pair_panels(
            grid, panels, title=pair.name + suffix.replace("_", " "), note=note, max_paths=SWEEP_FIGURE_PATHS
        )
        names.append(f"paths_{pair.name}{suffix}.png")
        plot.save_figure(figure, out / names[-1])
    return names
