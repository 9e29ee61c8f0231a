"""A sweep into a folder, as ``skyroute sweep`` runs it: its inputs, estimate, limits, resume log, deadline and figures.

`SweepInputs` reads and checks what a sweep plans (the map, the pairs and
every axis, with the `FlightRules` every run flies by); `SweepFolder` runs
it into a folder: it reads back the log of an earlier run there
(``--resume``), states the sweep's size (:meth:`SweepFolder.estimate`,
:meth:`SweepFolder.summary`) and refuses one above the limits
(:meth:`SweepFolder.check_limits`), plans what is left within a deadline,
logging each run as it completes (:meth:`SweepFolder.plan`), then writes
``metrics.csv``, ``metrics.json`` and the figures of each (height, handover
cost) (:meth:`SweepFolder.write_outputs`). The command only parses its
options and prints.
"""

from __future__ import annotations

import functools
import hashlib
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._atomic import remove_leftovers
from .._memory import available_bytes
from .._text import duration_text, plural
from ..config import SWEEP_FIGURE_PAIRS, SWEEP_MAX_MEMORY_SHARE, SWEEP_MAX_RUNS, SWEEP_MAX_SECONDS
from ..errors import Interrupted, InvalidInputError, SearchLimitError
from ..metrics import check_speed
from ..qmap import QualityMap
from ..rules import FlightRules
from ..volume import QualityVolume
from .sweep import (
    Pair,
    Run,
    RunLog,
    Setting,
    SweepEstimate,
    check_choices,
    check_handovers,
    check_rules,
    count_runs,
    estimate,
    jobs_of,
    parse_alphas,
    parse_costs,
    parse_heights,
    read_pairs,
    run_jobs,
    select,
    settings_of,
    write_metrics,
)

__all__ = ["SweepFolder", "SweepInputs", "SweepOutputs", "figure_suffix", "write_sweep_figures"]


def _names(text: str) -> list[str]:
    return [part.strip() for part in text.split(",") if part.strip()]


@dataclass(frozen=True, eq=False)
class SweepInputs:
    """What a sweep plans, read and checked: the map, its pairs, every axis and the rules of every run.

    Build it with :meth:`read`, from the texts ``skyroute sweep`` takes.
    """

    map_path: Path
    grid: QualityMap | QualityVolume
    settings: list[Setting]
    pairs: list[Pair]
    alphas: list[float]
    algorithms: list[str]
    models: list[str]
    speed_mps: float
    heights: list[float] | None
    handover_costs: list[float]
    rules: FlightRules = field(default_factory=FlightRules)

    @classmethod
    def read(
        cls,
        map_path: Path,
        pairs_path: Path,
        *,
        grid: QualityMap | QualityVolume | None = None,
        alphas: str,
        algorithms: str,
        models: str,
        speed_mps: float,
        heights: str | None,
        handover_costs: str,
        rules: FlightRules | None = None,
    ) -> SweepInputs:
        """Read the map (unless `grid` is it, read with a command's map options) and the pairs, and parse the lists.

        The lists are comma-separated texts; `heights` None: every layer.

        Raises
        ------
        InvalidInputError
            The first input that is unreadable or out of range, in the
            order of the parameters.
        """
        from ..qmap import load_grid

        if grid is None:
            grid = load_grid(map_path)
        height_list = parse_heights(heights)
        settings = settings_of(grid, height_list)
        cost_list = parse_costs(handover_costs)
        pairs = read_pairs(pairs_path, settings[0].grid)
        alpha_list = parse_alphas(alphas)
        return cls(
            map_path=map_path,
            grid=grid,
            settings=settings,
            pairs=pairs,
            alphas=alpha_list,
            algorithms=_names(algorithms),
            models=_names(models),
            speed_mps=check_speed(speed_mps),
            heights=height_list,
            handover_costs=cost_list,
            rules=check_rules(FlightRules() if rules is None else rules),
        )

    def manifest(self) -> dict:
        """The inputs as ``sweep.json`` records them: a resume goes on only with the same."""
        doc = {
            "map": str(self.map_path),
            "map_bytes": self.map_path.stat().st_size,
            "pairs": [[p.name, list(p.source), list(p.destination)] for p in self.pairs],
            "alphas": ["inf" if math.isinf(a) else a for a in self.alphas],
            "algorithms": self.algorithms,
            "models": self.models,
            "speed_mps": self.speed_mps,
            "heights_m": [s.height_m for s in self.settings],
            "handover_costs": self.handover_costs,
        }
        if self.rules.changed():  # a sweep by the default rules keeps the manifest it always had
            doc["rules"] = {name: getattr(self.rules, name) for name in self.rules.changed()}
        obstacles = self.grid.obstacles
        if obstacles is not None and obstacles.items:  # the map's own or --no-fly's: a resume needs the same cells
            doc["blocked"] = {
                "by": [ob.name for ob in obstacles.items],
                "sha256": hashlib.sha256(np.packbits(obstacles.mask).tobytes()).hexdigest(),
            }
        return doc

    @property
    def runs(self) -> int:
        """How many runs the sweep plans."""
        return count_runs(self.pairs, self.settings, self.handover_costs, self.models, self.algorithms, self.alphas)


@dataclass(frozen=True)
class SweepOutputs:
    """What :meth:`SweepFolder.write_outputs` wrote: the runs, those without a path, and the pairs drawn."""

    metrics_csv: Path
    runs: int
    without_path: int
    resumed: int
    drawn_pairs: int
    pairs: int
    files: tuple[str, ...]


class SweepFolder:
    """A sweep planned into `folder`, logged run by run so that ``resume`` goes on where a run stopped.

    Parameters
    ----------
    inputs : SweepInputs
        What to plan.
    folder : Path
        The output folder (checked by the caller).
    resume : bool
        Keep the runs logged in `folder` by an earlier run with the same
        inputs, and plan only the rest.
    timeout_s : float, optional
        The sweep stops, its runs so far logged, this many seconds after it
        was set up here (the estimate's timing included).

    Examples
    --------
    >>> import tempfile
    >>> import numpy as np
    >>> from skyroute import QualityMap
    >>> tmp = Path(tempfile.mkdtemp())
    >>> QualityMap.from_outage(np.arange(36).reshape(6, 6) // 6 == 3).save(tmp / "map.npz")  # a wall of outage
    >>> _ = (tmp / "pairs.csv").write_text("name,source_i,source_j,destination_i,destination_j\\na,0,0,5,5\\n")
    >>> inputs = SweepInputs.read(
    ...     tmp / "map.npz", tmp / "pairs.csv", alphas="1,2,inf", algorithms="dijkstra", models="additive",
    ...     speed_mps=10.0, heights=None, handover_costs="0",
    ... )
    >>> folder = SweepFolder(inputs, tmp / "out", resume=False)
    >>> folder.total, folder.left
    (3, 3)
    >>> folder.plan()
    >>> written = folder.write_outputs()
    >>> written.runs, written.without_path, written.files[:2]
    (3, 1, ('metrics.csv', 'metrics.json'))
    >>> SweepFolder(inputs, tmp / "out", resume=True).up_to_date()
    True
    """

    def __init__(self, inputs: SweepInputs, folder: Path, *, resume: bool, timeout_s: float | None = None) -> None:
        self.inputs = inputs
        self.folder = folder
        self.timeout_s = timeout_s
        self._deadline = math.inf if timeout_s is None else time.monotonic() + timeout_s
        self.log = RunLog(folder, inputs.manifest(), resume=resume)  # refuses a resume with other inputs
        check_choices(inputs.algorithms, inputs.models)
        check_handovers(inputs.settings, inputs.handover_costs, inputs.models)
        #: How many runs the sweep plans in all, done earlier or not.
        self.total = inputs.runs
        self._cleared = False

    def up_to_date(self) -> bool:
        """Whether a finished sweep's files are all as it wrote them: then there is nothing to plan or write.

        The temporary files of a killed run are removed either way once the sweep goes on.
        """
        if self.log.outputs_current(self.total):
            remove_leftovers(self.folder)
            return True
        return False

    @property
    def recorded_without_path(self) -> int:
        """The runs without a path, as the finished sweep wrote down (for a sweep that is :meth:`up_to_date`)."""
        return self.log.recorded_missing

    @functools.cached_property
    def done(self) -> set[tuple]:
        """The keys of the runs logged earlier."""
        return self.log.done()

    @property
    def left(self) -> int:
        """How many runs are left to plan."""
        return self.total - len(self.done)

    def estimate(self) -> SweepEstimate:
        """Time and memory of the sweep, from a few timed runs (:func:`~skyroute.experiments.sweep.estimate`)."""
        s = self.inputs
        return estimate(
            s.grid, s.pairs, s.alphas, algorithms=s.algorithms, models=s.models, speed_mps=s.speed_mps,
            heights=s.heights, handover_costs=s.handover_costs, done=len(self.done), rules=s.rules,
        )  # fmt: skip

    def summary(self, cost: SweepEstimate) -> str:
        """The sweep's size in one line: runs, their axes, what was done earlier, the estimated time and memory."""
        s = self.inputs
        extra_axes = "".join(
            f" x {n} {what}" for n, what in ((len(s.settings), "heights"), (len(s.handover_costs), "handover costs"))
            if n > 1
        )  # fmt: skip
        paper_note = (
            ", the paper's model at handover cost 0 only" if "paper" in s.models and max(s.handover_costs) > 0 else ""
        )
        done = len(self.done)
        done_note = f"{done:,} done earlier, " if done else ""
        return (
            f"{plural(cost.runs, 'run')} ({plural(len(s.pairs), 'pair')}{extra_axes} x "
            f"{plural(len(s.models), 'model')} x {plural(len(s.algorithms), 'algorithm')} x "
            f"{plural(len(s.alphas), 'alpha')}{paper_note}), {done_note}"
            f"estimated {duration_text(cost.seconds)} and {cost.memory_bytes / 2**20:,.0f} MiB"
        )

    def check_limits(self, cost: SweepEstimate, *, yes: bool) -> None:
        """Refuse a sweep above the limits of runs, time and memory, unless `yes`.

        Raises
        ------
        InvalidInputError
            The sweep is larger than the limits and `yes` is False.
        """
        memory_limit = SWEEP_MAX_MEMORY_SHARE * available_bytes()
        too_big = cost.runs > SWEEP_MAX_RUNS or cost.seconds > SWEEP_MAX_SECONDS or cost.memory_bytes > memory_limit
        if too_big and not yes:
            raise InvalidInputError(
                f"the sweep is larger than the limits ({SWEEP_MAX_RUNS:,} runs, "
                f"{duration_text(SWEEP_MAX_SECONDS)}, {memory_limit / 2**30:.1f} GiB of memory); narrow --alphas, "
                "--pairs, --models or --algorithms, or pass --yes."
            )

    def _clear_leftovers(self) -> None:
        """Remove the temporary files of a killed run, once, before the first file is written."""
        if not self._cleared:
            remove_leftovers(self.folder)
            self._cleared = True

    def plan(
        self,
        workers: int | None = None,
        scheduler: str | None = None,
        progress: Callable[[str, int, int], None] | None = None,
    ) -> None:
        """Plan the runs left, logging each as it completes, on a cluster for `workers` or `scheduler`.

        With no run left it starts no cluster. The cluster is checked and
        started before any file is opened.
        `progress` is told ``("planning", done, total)`` before the first
        run and after each.

        Raises
        ------
        SearchLimitError
            The deadline passed: the runs so far are logged, for a resume.
        Interrupted
            Ctrl-C: the runs so far are logged, for a resume.
        """
        from .cluster import connect

        s = self.inputs
        log = self.log
        self._clear_leftovers()
        if not self.left:
            return
        with connect(workers, scheduler) as client:
            log.start(s.settings)
            try:
                done_now = len(self.done)
                if progress is not None:
                    progress("planning", done_now, self.total)
                # The inputs were checked when read: the jobs left are run as they are.
                jobs = jobs_of(s.pairs, s.settings, s.handover_costs, s.models, s.algorithms, s.alphas, self.done)
                runs_in = (run for runs in run_jobs(s.settings, s.pairs, jobs, s.speed_mps, s.rules, client)
                           for run in runs)  # fmt: skip
                for run in runs_in:
                    log.add(run)
                    done_now += 1
                    if progress is not None:
                        progress("planning", done_now, self.total)
                    if time.monotonic() > self._deadline:
                        raise SearchLimitError(
                            f"the sweep stopped at its --timeout of {self.timeout_s:g} s with {done_now:,} of "
                            f"{self.total:,} runs in {self.folder / RunLog.PARTIAL_CSV}; run it again with "
                            "--resume to plan the rest."
                        )
            except KeyboardInterrupt:
                raise Interrupted(
                    f"interrupted; the runs done so far are in {self.folder / RunLog.PARTIAL_CSV}: run the same "
                    "command with --resume to plan the rest."
                ) from None
            finally:
                log.close()

    def write_outputs(self) -> SweepOutputs:
        """Finish the log, then write ``metrics.csv``, ``metrics.json`` and the figures; record their digests."""
        s = self.inputs
        log = self.log
        self._clear_leftovers()
        log.finish()
        drawn = s.pairs[:SWEEP_FIGURE_PAIRS]
        runs = log.runs(s.settings)
        write_metrics(runs, self.folder / "metrics.csv", self.folder / "metrics.json", extra={"map": str(s.map_path)})
        written = ["metrics.csv", "metrics.json"]
        groups = [(setting, cost) for setting in s.settings for cost in s.handover_costs]
        names = {p.name for p in drawn}
        for setting, handover in groups:
            group = [
                r for r in runs if r.height_m == setting.height_m and r.handover_cost == handover and r.pair in names
            ]
            suffix = "" if len(groups) == 1 else figure_suffix(setting, handover, s)
            written += write_sweep_figures(group, drawn, setting.grid, s, self.folder, suffix)
        log.record_outputs(written, runs)
        return SweepOutputs(
            metrics_csv=self.folder / "metrics.csv",
            runs=len(runs),
            without_path=sum(r.trajectory is None for r in runs),
            resumed=len(self.done),
            drawn_pairs=len(drawn),
            pairs=len(s.pairs),
            files=tuple(written),
        )


def figure_suffix(setting: Setting, handover_cost: float, inputs: SweepInputs) -> str:
    """The file-name tag of one (height, handover cost) of a sweep over several: ``_h60m_ho20``."""
    parts = []
    if len(inputs.settings) > 1:
        parts.append(f"h{setting.height_m:g}m")
    if len(inputs.handover_costs) > 1:
        parts.append(f"ho{handover_cost:g}")
    return "_" + "_".join(parts)


def write_sweep_figures(
    runs: Sequence[Run], pairs: Sequence[Pair], grid: QualityMap, inputs: SweepInputs, out: Path, suffix: str
) -> list[str]:
    """The metric curves and the path panels of one (height, handover cost) of a sweep; returns their names."""
    from .. import plot  # here, not at the top: a finished sweep is checked without matplotlib
    from ..config import SWEEP_FIGURE_PATHS

    algorithms = inputs.algorithms
    models_here = [m for m in inputs.models if any(r.model == m for r in runs)]
    names: list[str] = []
    for metric, label in plot.METRIC_CURVES:
        figure = plot.plot_metric_curves(runs, metric, label.format(speed_mps=inputs.speed_mps), algorithms=algorithms)
        names.append(f"{metric}{suffix}.png")
        plot.save_figure(figure, out / names[-1])
    for pair in pairs:
        panels = []
        for m in models_here:
            for a in algorithms:
                here = select(runs, pair=pair.name, model=m, algorithm=a)
                panels.append((f"{m} model, {a}", [r.trajectory for r in here if r.trajectory is not None]))
        note = plot.sweep_paths_note([trajs for _, trajs in panels], inputs.alphas, SWEEP_FIGURE_PATHS)
        figure = plot.plot_pair_panels(
            grid, panels, title=pair.name + suffix.replace("_", " "), note=note, max_paths=SWEEP_FIGURE_PATHS
        )
        names.append(f"paths_{pair.name}{suffix}.png")
        plot.save_figure(figure, out / names[-1])
    return names
