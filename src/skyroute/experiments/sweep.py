"""Sweeps: every (pair, height, handover cost, model, algorithm, alpha) planned, metrics tabulated.

On a :class:`~skyroute.QualityVolume` each height is one of its layers, and a
pair is flown at that constant height on the layer's map. A handover cost
(metres of cost per change of serving cell) needs serving cells and the
additive model: the paper's model runs at handover cost 0 only. The other
rules of movement come as one :class:`~skyroute.FlightRules`, the same for
every run.
"""

from __future__ import annotations

import csv
import functools
import hashlib
import io
import json
import math
import os
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._atomic import write_text
from .._checks import ALGORITHMS, MODELS, check_choice, check_cost, parse_alpha
from .._memory import check_file_size
from .._version import __version__
from ..config import MAX_PAIRS_BYTES, RANGE_SLACK, SWEEP_JOB_PAIRS
from ..errors import InvalidInputError, NoPathError
from ..metrics import DEFAULT_SPEED_MPS, Trajectory, build_trajectory
from ..qmap import QualityMap
from ..rules import FlightRules
from ..volume import QualityVolume

__all__ = [
    "RunLog",
    "DEFAULT_RULES",
    "Setting",
    "SweepEstimate",
    "estimate",
    "iter_runs",
    "run_from_record",
    "run_key",
    "Pair",
    "Run",
    "METRIC_COLUMNS",
    "Job",
    "check_rules",
    "count_runs",
    "jobs_of",
    "run_job",
    "run_jobs",
    "parse_alphas",
    "parse_costs",
    "parse_heights",
    "read_pairs",
    "select",
    "settings_of",
    "sweep",
    "write_metrics",
]

#: The rules of a sweep that sets none: every rule at its default.
DEFAULT_RULES = FlightRules()

#: Columns of ``metrics.csv``, in order: the run (pair to handover cost), its metrics (empty
#: cells for a run without a path), and ``reason``, the sentence saying why a run has no path
#: (empty where it has one).
METRIC_COLUMNS = (
    "pair",
    "algorithm",
    "model",
    "alpha",
    "height_m",
    "handover_cost",
    "length_m",
    "qor_pct",
    "max_qod",
    "outage_m",
    "outage_s",
    "max_qod_s",
    "flight_s",
    "n_states",
    "cost",
    "expanded",
    "handovers",
    "reason",
)


@dataclass(frozen=True)
class Pair:
    """A named source-destination pair of cells."""

    name: str
    source: tuple[int, int]
    destination: tuple[int, int]


@dataclass(frozen=True, eq=False)
class Run:
    """One planned flight of a sweep; `trajectory` is None when no path exists (alpha = inf)."""

    pair: str
    algorithm: str
    model: str
    alpha: float
    trajectory: Trajectory | None
    error: str | None = None
    height_m: float | None = None
    handover_cost: float = 0.0

    @property
    def key(self) -> tuple[str, str, str, str, str, str]:
        return run_key(self.pair, self.algorithm, self.model, self.alpha, self.height_m, self.handover_cost)

    def row(self) -> dict[str, str | int]:
        """The run as one row of ``metrics.csv`` (``inf`` written as ``inf``).

        A run without a path has empty metric cells and, in ``reason``, the
        sentence that says why (the :class:`~skyroute.NoPathError`'s).
        """
        pair, algorithm, model, alpha, height, handover = self.key
        row: dict[str, str | int] = {
            "pair": pair,
            "algorithm": algorithm,
            "model": model,
            "alpha": alpha,
            "height_m": height,
            "handover_cost": handover,
        }
        t = self.trajectory
        if t is None:
            row.update({c: "" for c in METRIC_COLUMNS[6:]})
            row["reason"] = self.error or "no path"
            return row
        row.update(
            length_m=f"{t.length_m:.6f}",
            qor_pct=f"{t.qor_pct:.6f}",
            max_qod=t.max_qod,
            outage_m=f"{t.outage_m:.6f}",
            outage_s=f"{t.outage_s:.6f}",
            max_qod_s=f"{t.max_qod_s:.6f}",
            flight_s=f"{t.flight_s:.6f}",
            n_states=t.n_states,
            cost=f"{t.cost:.6f}",
            expanded=t.expanded,
            handovers="" if t.handovers is None else t.handovers,
            reason="",
        )
        return row


def parse_alphas(text: str) -> list[float]:
    """Parse a list of alphas: values and ranges ``start:stop:step`` (stop included), comma-separated.

    Examples
    --------
    >>> parse_alphas("1:1.3:0.1,2,inf")
    [1.0, 1.1, 1.2, 1.3, 2.0, inf]
    """
    values: list[float] = []
    for part in (p.strip() for p in str(text).split(",")):
        if not part:
            continue
        if ":" in part:
            bits = part.split(":")
            if len(bits) != 3:
                raise InvalidInputError(f"an alpha range is start:stop:step, got {part!r}.")
            start, stop, step = (parse_alpha(b) if i < 2 else _positive(b, part) for i, b in enumerate(bits))
            if math.isinf(start) or math.isinf(stop):
                raise InvalidInputError(f"an alpha range needs finite ends, got {part!r}.")
            n = int(math.floor((stop - start) / step + RANGE_SLACK))
            values.extend(round(start + k * step, 12) for k in range(n + 1))
        else:
            values.append(parse_alpha(part))
    if not values:
        raise InvalidInputError("the alpha list is empty.")
    return sorted(set(values))


def _positive(text: str, part: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise InvalidInputError(f"the step of the alpha range {part!r} is not a number.") from None
    if not (math.isfinite(v) and v > 0):
        raise InvalidInputError(f"the step of the alpha range {part!r} must be positive.")
    return v


def read_pairs(path: str | os.PathLike, qm: QualityMap) -> list[Pair]:
    """Read source-destination pairs from a CSV file.

    The header names the columns: ``name,source_i,source_j,destination_i,destination_j``
    (cells) or ``name,source_x_m,source_y_m,destination_x_m,destination_y_m``
    (metres of the map frame). Every cell is checked against `qm`.
    """
    path = Path(path)
    try:
        check_file_size(path, MAX_PAIRS_BYTES, "a pairs file", InvalidInputError)
        text = path.read_text(encoding="utf-8")
    except OSError as err:
        raise InvalidInputError(f"{path}: cannot read the pairs file ({err.strerror}).") from None
    except UnicodeDecodeError:
        raise InvalidInputError(f"{path}: not a text file in UTF-8, so not a pairs CSV.") from None
    try:
        rows = [r for r in csv.reader(io.StringIO(text)) if r and any(c.strip() for c in r)]
    except csv.Error as err:
        raise InvalidInputError(f"{path}: not a readable CSV file ({err}).") from None
    if len(rows) < 2:
        raise InvalidInputError(f"{path}: the pairs file needs a header and at least one pair.")
    header = [c.strip() for c in rows[0]]
    cells = ["name", "source_i", "source_j", "destination_i", "destination_j"]
    metres = ["name", "source_x_m", "source_y_m", "destination_x_m", "destination_y_m"]
    if header not in (cells, metres):
        raise InvalidInputError(f"{path}: the header must be {','.join(cells)} or {','.join(metres)}.")
    pairs = []
    for n, row in enumerate(rows[1:], start=2):
        if len(row) != 5:
            raise InvalidInputError(f"{path}:{n}: expected 5 values, found {len(row)}.")
        try:
            values = [float(v) for v in row[1:]]
        except ValueError:
            raise InvalidInputError(f"{path}:{n}: a coordinate is not a number.") from None
        try:
            if header == cells:
                src = qm.check_cell(values[:2], "source")
                dst = qm.check_cell(values[2:], "destination")
            else:
                src, dst = qm.cell_of(*values[:2]), qm.cell_of(*values[2:])
        except InvalidInputError as err:
            raise InvalidInputError(f"{path}:{n}: {err}") from None
        pairs.append(Pair(row[0].strip() or f"pair{n - 1}", src, dst))
    names = [p.name for p in pairs]
    if len(set(names)) != len(names):
        raise InvalidInputError(f"{path}: pair names must be unique.")
    return pairs


def check_choices(algorithms: Sequence[str], models: Sequence[str]) -> None:
    """Raise :class:`InvalidInputError` for an unknown algorithm or model name."""
    for a in algorithms:
        check_choice(a, ALGORITHMS, "algorithm")
    for m in models:
        check_choice(m, MODELS, "model")


def run_key(
    pair: str, algorithm: str, model: str, alpha: float, height_m: float | None = None, handover_cost: float = 0.0
) -> tuple[str, str, str, str, str, str]:
    """The identity of a run, as ``metrics.csv`` writes it (numbers formatted as in the file)."""
    return (
        pair,
        algorithm,
        model,
        "inf" if math.isinf(alpha) else f"{alpha:g}",
        "" if height_m is None else f"{height_m:g}",
        f"{handover_cost:g}",
    )


@dataclass(frozen=True, eq=False)
class Setting:
    """One height of a sweep: the map flown there (`height_m` None for a map of unknown height)."""

    height_m: float | None
    grid: QualityMap


def settings_of(qm: QualityMap | QualityVolume, heights: Sequence[float] | None = None) -> list[Setting]:
    """The maps a sweep flies: `qm` itself, or the layers of a volume at `heights` (default: every layer).

    This is the one place where a sweep tells a map from a volume: every run
    after it plans on a 2-D map (a volume's layer is flown at its height),
    through :func:`skyroute.plan_many`.
    """
    if isinstance(qm, QualityVolume):
        chosen = list(qm.altitudes_m) if heights is None else list(heights)
        if not chosen:
            raise InvalidInputError("the list of heights is empty.")
        layers = [qm.layer_at(h) for h in chosen]
        if len(set(layers)) != len(layers):
            raise InvalidInputError("a height is listed twice.")
        return [Setting(float(qm.altitudes_m[k]), qm.layer(k)) for k in layers]
    if heights is not None:
        raise InvalidInputError("sweeping heights needs a volume (skyroute map --heights); this map has one height.")
    height = qm.metadata.get("height_m") if isinstance(qm.metadata, dict) else None
    return [Setting(None if height is None else float(height), qm)]


def parse_heights(text: str | None) -> list[float] | None:
    """Parse a comma-separated list of heights, m (None or empty: every layer)."""
    if text is None or not text.strip():
        return None
    try:
        return [float(part) for part in text.split(",") if part.strip()]
    except ValueError:
        raise InvalidInputError(f"the heights must be numbers of metres separated by commas, got {text!r}.") from None


def parse_costs(text: str) -> list[float]:
    """Parse a comma-separated list of handover costs, metres a handover (each >= 0)."""
    values = sorted({check_cost("a handover cost", part.strip()) for part in str(text).split(",") if part.strip()})
    if not values:
        raise InvalidInputError("the list of handover costs is empty.")
    return values


def _combinations(settings, handover_costs, models, algorithms, alphas):
    """(setting, handover cost, model, algorithm, alpha) in sweep order; the paper's model only at cost 0."""
    for setting in settings:
        for handover in handover_costs:
            for model in models:
                if handover > 0 and model != "additive":
                    continue
                for algorithm in algorithms:
                    for alpha in alphas:
                        yield setting, handover, model, algorithm, alpha


def count_runs(pairs, settings, handover_costs, models, algorithms, alphas) -> int:
    """How many runs a sweep plans."""
    return len(pairs) * sum(1 for _ in _combinations(settings, handover_costs, models, algorithms, alphas))


def check_rules(rules: FlightRules) -> FlightRules:
    """`rules` when a sweep can fly by them, or raise: rules for a 2-D map, the handover cost left to its axis.

    Raises
    ------
    InvalidInputError
        A rule of a volume (each height is flown on its layer), or a
        handover cost in `rules` (a sweep takes its handover costs as one
        of its axes).
    """
    if rules.handover_cost:
        raise InvalidInputError(
            "a sweep takes its handover costs as one of its axes (handover_costs, --handover-costs); "
            "leave handover_cost at 0 in its rules."
        )
    return rules.check_for("map", "plan")


def check_handovers(settings: Sequence[Setting], handover_costs: Sequence[float], models: Sequence[str]) -> None:
    if any(c > 0 for c in handover_costs):
        if any(s.grid.serving_cell is None for s in settings):
            raise InvalidInputError(
                "a handover cost needs the serving cells, and this map has none; use a radio map or a volume from "
                "skyroute map."
            )
        if "additive" not in models:
            raise InvalidInputError("handover costs apply to the additive model; add it to --models.")


@dataclass(frozen=True)
class Job:
    """One task of a sweep: a (height, handover cost, model, algorithm, alpha) over the pairs it lists.

    Its pairs are planned by one :func:`skyroute.plan_many` call, so pairs
    that share a source share one Dijkstra search.
    """

    setting: int  # index into the sweep's settings
    handover_cost: float
    model: str
    algorithm: str
    alpha: float
    pairs: tuple[int, ...]  # indices into the sweep's pairs


def jobs_of(
    pairs: Sequence[Pair],
    settings: Sequence[Setting],
    handover_costs: Sequence[float],
    models: Sequence[str],
    algorithms: Sequence[str],
    alphas: Sequence[float],
    skip: frozenset[tuple] | set[tuple] = frozenset(),
) -> list[Job]:
    """The sweep's jobs in order, over the pairs not in `skip`.

    Each combination's pairs are cut, in their order, into jobs of about
    `SWEEP_JOB_PAIRS`: a job ends at the first change of source past that
    many, so that consecutive pairs from one source share one search.
    """
    jobs = []
    for setting, handover, model, algorithm, alpha in _combinations(
        settings, handover_costs, models, algorithms, alphas
    ):
        todo = [
            n
            for n, p in enumerate(pairs)
            if run_key(p.name, algorithm, model, alpha, setting.height_m, handover) not in skip
        ]
        chunk: list[int] = []
        for n in todo:
            if len(chunk) >= SWEEP_JOB_PAIRS and pairs[n].source != pairs[chunk[-1]].source:
                jobs.append(Job(settings.index(setting), handover, model, algorithm, alpha, tuple(chunk)))
                chunk = []
            chunk.append(n)
        if chunk:
            jobs.append(Job(settings.index(setting), handover, model, algorithm, alpha, tuple(chunk)))
    return jobs


def run_job(
    grid: QualityMap, pairs: Sequence[Pair], job: Job, height_m: float | None, speed_mps: float, rules: FlightRules
) -> list[Run]:
    """Plan one job on the map of its height, by `rules` at the job's handover cost.

    The same runs in-process and on a cluster's worker (:func:`run_jobs`).
    """
    from ..planning import plan_many  # here, not at the top: a finished sweep is checked without the kernels

    chosen = [pairs[n] for n in job.pairs]
    results = plan_many(
        grid,
        [(p.source, p.destination) for p in chosen],
        alpha=job.alpha,
        algorithm=job.algorithm,
        model=job.model,
        speed_mps=speed_mps,
        return_errors=True,
        rules=rules.replace(handover_cost=job.handover_cost),
    )
    runs = []
    for p, t in zip(chosen, results, strict=True):
        where = dict(height_m=height_m, handover_cost=job.handover_cost)
        if isinstance(t, NoPathError):
            runs.append(Run(p.name, job.algorithm, job.model, job.alpha, None, str(t), **where))  # type: ignore[arg-type]
        else:
            runs.append(Run(p.name, job.algorithm, job.model, job.alpha, t, **where))  # type: ignore[arg-type]
    return runs


def run_jobs(
    settings: Sequence[Setting],
    pairs: Sequence[Pair],
    jobs: Sequence[Job],
    speed_mps: float,
    rules: FlightRules,
    client=None,
) -> Iterator[list[Run]]:
    """Each job's runs (:func:`run_job`), in job order: in this process, or with a Dask `client` as its tasks.

    On a cluster, each height's map and the pairs are sent to every worker
    once, and :func:`skyroute.experiments.cluster.run_tasks` runs
    :func:`run_job` on each job.
    """
    if client is None:
        for job in jobs:
            setting = settings[job.setting]
            yield run_job(setting.grid, pairs, job, setting.height_m, speed_mps, rules)
        return
    from . import cluster

    grids = [cluster.share(client, s.grid) for s in settings]
    shared_pairs = cluster.share(client, list(pairs))
    calls = [(grids[j.setting], shared_pairs, j, settings[j.setting].height_m, speed_mps, rules) for j in jobs]
    yield from cluster.run_tasks(client, run_job, calls)


def iter_runs(
    qm: QualityMap | QualityVolume,
    pairs: Sequence[Pair],
    alphas: Iterable[float],
    *,
    algorithms: Sequence[str] = ALGORITHMS,
    models: Sequence[str] = MODELS,
    speed_mps: float = DEFAULT_SPEED_MPS,
    rules: FlightRules = DEFAULT_RULES,
    heights: Sequence[float] | None = None,
    handover_costs: Sequence[float] = (0.0,),
    client=None,
) -> Iterator[Run]:
    """Plan every combination in the order height, handover cost, model, algorithm, alpha, pair.

    A missing outage-free path is recorded in the run, not raised (a resumed
    sweep leaves out the runs it has: :class:`~skyroute.experiments.sweep_folder.SweepFolder`).
    Every run flies by `rules` (:func:`check_rules`), at its own handover
    cost. With a Dask `client` the jobs run as tasks on its cluster
    (:func:`run_jobs`), and the runs come back in the same order with the
    same values.
    """
    alphas = [parse_alpha(a) for a in alphas]
    check_choices(algorithms, models)
    check_rules(rules)
    settings = settings_of(qm, heights)
    handover_costs = [check_cost("a handover cost", c) for c in handover_costs]
    check_handovers(settings, handover_costs, models)
    jobs = jobs_of(pairs, settings, handover_costs, models, algorithms, alphas)
    for runs in run_jobs(settings, pairs, jobs, speed_mps, rules, client):
        yield from runs


def sweep(
    qm: QualityMap | QualityVolume,
    pairs: Sequence[Pair],
    alphas: Iterable[float],
    *,
    algorithms: Sequence[str] = ALGORITHMS,
    models: Sequence[str] = MODELS,
    speed_mps: float = DEFAULT_SPEED_MPS,
    rules: FlightRules = DEFAULT_RULES,
    progress: Callable[[int, int], None] | None = None,
    heights: Sequence[float] | None = None,
    handover_costs: Sequence[float] = (0.0,),
) -> list[Run]:
    """Plan every combination; a missing outage-free path is recorded, not raised.

    Returns the runs in the order height, handover cost, model, algorithm, alpha, pair.
    """
    alphas = [parse_alpha(a) for a in alphas]
    total = count_runs(pairs, settings_of(qm, heights), handover_costs, models, algorithms, alphas)
    runs: list[Run] = []
    for run in iter_runs(
        qm, pairs, alphas, algorithms=algorithms, models=models, speed_mps=speed_mps, rules=rules, heights=heights,
        handover_costs=handover_costs,
    ):  # fmt: skip
        runs.append(run)
        if progress is not None:
            progress(len(runs), total)
    return runs


@dataclass(frozen=True)
class SweepEstimate:
    """What a sweep will cost, measured on its first pair before it starts.

    `seconds` and `memory_bytes` extrapolate the timed runs and the size of
    their trajectories to all `runs` (the figures keep every trajectory).
    """

    runs: int
    seconds: float
    memory_bytes: float


def estimate(
    qm: QualityMap | QualityVolume,
    pairs: Sequence[Pair],
    alphas: Sequence[float],
    *,
    algorithms: Sequence[str],
    models: Sequence[str],
    speed_mps: float = DEFAULT_SPEED_MPS,
    heights: Sequence[float] | None = None,
    handover_costs: Sequence[float] = (0.0,),
    done: int = 0,
    rules: FlightRules = DEFAULT_RULES,
) -> SweepEstimate:
    """Time one plan per model and algorithm on the first pair and height (the middle alpha) and extrapolate.

    `done` runs (of a resumed sweep) take no time; with nothing left to plan nothing is timed.
    """
    check_choices(algorithms, models)
    check_rules(rules)
    settings = settings_of(qm, heights)
    runs = count_runs(pairs, settings, handover_costs, models, algorithms, alphas)
    qm = settings[0].grid
    if not runs:
        return SweepEstimate(0, 0.0, 0.0)
    if done >= runs:
        return SweepEstimate(runs, 0.0, runs * (32 * (qm.shape[0] + qm.shape[1]) + 2048))
    from ..planning import plan

    alpha = sorted(alphas)[len(alphas) // 2]
    per_run, states = [], []
    for model in models:
        for algorithm in algorithms:
            for _ in range(2):  # the first call may compile or load the kernel
                t0 = time.perf_counter()
                try:
                    t = plan(
                        qm, pairs[0].source, pairs[0].destination, alpha=alpha, algorithm=algorithm, model=model,
                        rules=rules,
                    )  # fmt: skip
                    states.append(t.n_states)
                except NoPathError:
                    pass
                elapsed = time.perf_counter() - t0
            per_run.append(elapsed)
    # A kept trajectory: cells and waypoints (32 bytes a state) and about 2 KiB of objects.
    state_bytes = 32 * (sum(states) / len(states) if states else qm.shape[0] + qm.shape[1])
    return SweepEstimate(runs, (runs - done) * sum(per_run) / len(per_run), runs * (state_bytes + 2048))


def _record(r: Run) -> dict:
    return {
        "pair": r.pair,
        "algorithm": r.algorithm,
        "model": r.model,
        "alpha": "inf" if math.isinf(r.alpha) else r.alpha,
        "height_m": r.height_m,
        "handover_cost": r.handover_cost,
        **({"error": r.error} if r.trajectory is None else r.trajectory.to_dict()),
    }


def run_from_record(settings: Sequence[Setting], record: dict) -> Run:
    """The `Run` that `_record` wrote (its metrics recomputed from the cells, which gives the same numbers)."""
    alpha = parse_alpha(record["alpha"])
    height = record.get("height_m")
    height_m = None if height is None else float(height)
    handover = float(record["handover_cost"])
    if "error" in record:
        return Run(
            record["pair"], record["algorithm"], record["model"], alpha, None, record["error"], height_m, handover
        )
    grid = next(s.grid for s in settings if s.height_m == height_m)
    inputs, metrics = record["inputs"], record["metrics"]
    t = build_trajectory(
        grid,
        np.asarray(record["cells"], dtype=np.int64).reshape(-1, 2),
        speed_mps=float(inputs["speed_mps"]),
        alpha=alpha,
        cost=float(metrics["cost"]),
        expanded=int(metrics["expanded"]),
        algorithm=inputs["algorithm"],
        model=inputs["model"],
        corner_cutting=bool(inputs["corner_cutting"]),
    )
    return Run(record["pair"], record["algorithm"], record["model"], alpha, t, None, height_m, handover)


class RunLog:
    """The log of a sweep's runs, streamed as they complete, for ``--resume``.

    While the sweep runs, each run is appended to ``runs.partial.jsonl`` (its
    record, with the path) and ``metrics.partial.csv`` (its row), both flushed
    a line at a time; an interrupted or killed sweep leaves complete lines
    there, and at most one torn last line, which a resume drops. When every
    run is in, :meth:`finish` renames the log to ``runs.jsonl`` and removes
    the partial CSV: no file under a final name is ever half-written. The
    manifest (``sweep.json``) records the inputs, so that a sweep is resumed
    only with the inputs it was started with, and, once the outputs are
    written, their SHA-256 (:meth:`record_outputs`), so that a resume of a
    finished sweep finds them up to date without redrawing them.
    """

    PARTIAL_CSV, PARTIAL_JSONL, JSONL, MANIFEST = (
        "metrics.partial.csv",
        "runs.partial.jsonl",
        "runs.jsonl",
        "sweep.json",
    )

    def __init__(self, folder: Path, manifest: dict, *, resume: bool):
        """Read back the log in `folder` where `resume` (nothing is written until :meth:`start`)."""
        self.folder = folder
        self.manifest = manifest
        partial, final = folder / self.PARTIAL_JSONL, folder / self.JSONL
        #: Whether the runs read back come from a finished log (``runs.jsonl``).
        self.finished = False
        self._source: Path | None = None  # the log read back, when first needed
        self._outputs: dict | None = None
        if resume and (partial.exists() or final.exists()):
            previous = self._read_manifest()
            self._outputs = previous.pop("outputs", None) if isinstance(previous, dict) else None
            if previous != manifest:
                raise InvalidInputError(
                    f"{folder}: the sweep there was started with other inputs; resume it with the same map, "
                    "pairs, alphas, models, algorithms and speed, or drop --resume."
                )
            self.finished = not partial.exists()
            self._source = final if self.finished else partial
        self._csv: io.TextIOWrapper | None = None
        self._jsonl: io.TextIOWrapper | None = None
        self._writer: csv.DictWriter | None = None

    @functools.cached_property
    def _lines(self) -> list[str]:
        return [] if self._source is None else _complete_lines(self._source)

    @functools.cached_property
    def _records(self) -> list[dict]:
        return [json.loads(line) for line in self._lines]

    def _read_manifest(self) -> dict | None:
        try:
            return json.loads((self.folder / self.MANIFEST).read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None

    def done(self) -> set[tuple]:
        """The keys of the runs already in the log."""
        return {
            run_key(
                r["pair"],
                r["algorithm"],
                r["model"],
                parse_alpha(r["alpha"]),
                None if r.get("height_m") is None else float(r["height_m"]),
                float(r["handover_cost"]),
            )  # fmt: skip
            for r in self._records
        }

    @property
    def missing(self) -> int:
        """How many runs in the log have no path."""
        return sum("error" in r for r in self._records)

    def start(self, settings: Sequence[Setting]) -> None:
        """Open the partial log for more runs: the runs read back are kept, each with its row."""
        folder = self.folder
        folder.mkdir(parents=True, exist_ok=True)
        write_text(folder / self.MANIFEST, json.dumps(self.manifest, indent=1) + "\n", keep_same=True)
        header = ",".join(METRIC_COLUMNS) + "\n"
        if self._lines:
            kept = _complete_lines(folder / self.PARTIAL_CSV) if not self.finished else []
            rows = kept[1 : len(self._lines) + 1] if kept[:1] == [header] else []
            if len(rows) < len(self._lines):  # rows rebuilt from the records they lack
                buf = io.StringIO()
                writer = csv.DictWriter(buf, fieldnames=METRIC_COLUMNS, lineterminator="\n")
                for record in self._records[len(rows) :]:
                    writer.writerow(run_from_record(settings, record).row())
                rows.append(buf.getvalue())
            # Each file is replaced whole, so a kill here leaves the old log or the new one.
            write_text(folder / self.PARTIAL_JSONL, "".join(self._lines), keep_same=True)
            write_text(folder / self.PARTIAL_CSV, header + "".join(rows), keep_same=True)
        else:
            write_text(folder / self.PARTIAL_JSONL, "")
            write_text(folder / self.PARTIAL_CSV, header)
        (folder / self.JSONL).unlink(missing_ok=True)  # the partial log holds its runs now
        self.finished = False
        self._csv = open(folder / self.PARTIAL_CSV, "a", newline="", encoding="utf-8")  # noqa: SIM115 (held open)
        self._jsonl = open(folder / self.PARTIAL_JSONL, "a", encoding="utf-8")  # noqa: SIM115
        self._writer = csv.DictWriter(self._csv, fieldnames=METRIC_COLUMNS, lineterminator="\n")

    def add(self, run: Run) -> None:
        assert self._jsonl is not None and self._csv is not None and self._writer is not None, "call start() first"
        line = json.dumps(_record(run), default=_json_default) + "\n"
        self._jsonl.write(line)
        self._jsonl.flush()
        self._writer.writerow(run.row())
        self._csv.flush()
        self._lines.append(line)

    def close(self) -> None:
        for f in (self._csv, self._jsonl):
            if f is not None:
                f.close()

    def finish(self) -> None:
        """Close the log and, every run being in, make it ``runs.jsonl`` (call once the sweep is done)."""
        self.close()
        if self.finished:
            return
        partial, final = self.folder / self.PARTIAL_JSONL, self.folder / self.JSONL
        if self._jsonl is None:  # nothing planned here: the complete lines read back are the log
            write_text(final, "".join(self._lines))
            partial.unlink(missing_ok=True)
        else:
            os.replace(partial, final)
        (self.folder / self.PARTIAL_CSV).unlink(missing_ok=True)
        self.finished = True

    def runs(self, settings: Sequence[Setting]) -> list[Run]:
        """Every run in the log, in file order, rebuilt on the maps of `settings` (call after :meth:`finish`)."""
        with open(self.folder / self.JSONL, encoding="utf-8") as f:
            return [run_from_record(settings, json.loads(line)) for line in f]

    def outputs_current(self, runs: int) -> bool:
        """Whether the log is finished, with its `runs`, and the files :meth:`record_outputs` listed are unchanged.

        The log's own SHA-256 is among them, so a finished sweep is found
        complete without parsing its log.
        """
        recorded = self._outputs
        if not (
            self.finished
            and self._source is not None
            and isinstance(recorded, dict)
            and recorded.get("skyroute") == __version__
            and recorded.get("runs") == runs
            and isinstance(recorded.get("files"), dict)
            and self.JSONL in recorded["files"]
        ):
            return False
        return all(_sha256(self.folder / n) == digest for n, digest in recorded["files"].items())

    @property
    def recorded_missing(self) -> int:
        """How many runs have no path, as :meth:`record_outputs` wrote down."""
        return int((self._outputs or {}).get("without_path", 0))

    def record_outputs(self, names: Iterable[str], runs: Sequence[Run]) -> None:
        """Write down, in the manifest, the SHA-256 of the files `names` and of the log, and the runs' count."""
        self._outputs = {
            "skyroute": __version__,
            "runs": len(runs),
            "without_path": sum(r.trajectory is None for r in runs),
            "files": {n: _sha256(self.folder / n) for n in sorted({*names, self.JSONL})},
        }
        doc = {**self.manifest, "outputs": self._outputs}
        write_text(self.folder / self.MANIFEST, json.dumps(doc, indent=1) + "\n", keep_same=True)


def _complete_lines(path: Path) -> list[str]:
    """The lines of `path` that end in a newline (a torn last line is dropped); none for a missing file."""
    try:
        lines = path.read_text(encoding="utf-8").splitlines(keepends=True)
    except FileNotFoundError:
        return []
    except UnicodeDecodeError:  # a multi-byte character torn at the end
        data = path.read_bytes()
        lines = data[: data.rfind(b"\n") + 1].decode("utf-8").splitlines(keepends=True)
    return [line for line in lines if line.endswith("\n")]


def _sha256(path: Path) -> str | None:
    try:
        with open(path, "rb") as f:
            return hashlib.file_digest(f, "sha256").hexdigest()
    except OSError:
        return None


def write_metrics(
    runs: Sequence[Run],
    csv_path: str | os.PathLike,
    json_path: str | os.PathLike | None = None,
    extra: dict | None = None,
) -> None:
    """Write the runs' metrics as CSV (one row a run) and, optionally, JSON with the paths.

    A file that already holds the same bytes is left untouched.
    """
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=METRIC_COLUMNS, lineterminator="\n")
    writer.writeheader()
    for r in runs:
        writer.writerow(r.row())
    write_text(csv_path, buf.getvalue(), keep_same=True)
    if json_path is not None:
        doc = {**(extra or {}), "runs": [_record(r) for r in runs]}
        write_text(json_path, json.dumps(doc, indent=1, default=_json_default) + "\n", keep_same=True)


def _json_default(value):
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, float) and math.isinf(value):
        return "inf"
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def select(runs: Sequence[Run], **where) -> list[Run]:
    """The runs whose attributes equal `where` (e.g. ``pair="pair1", model="paper"``)."""
    return [r for r in runs if all(getattr(r, k) == v for k, v in where.items())]
