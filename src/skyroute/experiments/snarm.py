"""The SNARM head-to-head: the city of Zeng et al. rebuilt, and the exact optimum of their own objective.

SNARM's reward for each 0.5 s step is ``-1 - 40 P_out``: its policy learns
to minimise the flight time plus 40 times the expected outage time. On the
outage probability map that is skyroute's additive model with
``alpha - 1 = 40`` on a soft map (``c = 1 + 40 p`` per metre), whose optimum
Dijkstra finds exactly. `run_snarm` builds the scenario (``snarm.toml``),
its outage probability map under fading, draws the starts, and plans every
start to the destination disk three ways (docs/snarm.md):

- ``shortest``: the shortest path (every cell costs 1 a metre);
- ``binary``: the path planned on the binary map ``P_out > 0.5`` with the same alpha;
- ``optimal``: the exact optimum of ``T + 40 T_out``.

Each is judged by SNARM's objective on the probability map. The three maps
keep out of the cells the city's buildings block at the study's altitude,
with the default clearances (``docs/airspace.md``); at SNARM's 100 m, above
its tallest roof (90 m) plus 3 m, they block none. The episode ends
within `GOAL_RADIUS_M` of the destination, so a start's cost-to-go is the
least, over the disk's cells, of a distance field from that cell (the
costs are symmetric, so a field from the disk cell gives the path to it).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..fields import distance_field
from ..metrics import Trajectory, evaluate
from ..qmap import QualityMap
from ..radio import RadioMap, Scenario, compute
from ..rules import ROOF_CLEARANCE_M, WALL_CLEARANCE_M

__all__ = ["SnarmMethod", "SnarmStudy", "run_snarm", "PAPER_RETURNS", "METHODS"]

SPEED_MPS = 20.0
STEP_S = 0.5
OUTAGE_WEIGHT = 40.0  # the reward's weight of P_out: alpha - 1
DESTINATION_M = (1400.0, 1600.0)
GOAL_RADIUS_M = 30.0
MAX_STEPS = 200
START_RANGE_M = (50.0, 1950.0)
#: The learned returns after 5000 episodes that the paper reports (its Fig. 8, moving average of 200).
PAPER_RETURNS = {"SNARM (paper)": -1089.0, "direct RL (paper)": -1486.0}
METHODS = ("shortest", "binary", "optimal")


@dataclass(frozen=True)
class SnarmMethod:
    """One planner's results over the starts, judged by SNARM's objective."""

    name: str
    mean_t_s: float
    mean_t_out_s: float
    mean_weighted_s: float  # T + 40 T_out
    mean_return: float  # -(T + 40 T_out) / 0.5 s, SNARM's return
    reach_share: float  # share of starts that reach the disk within MAX_STEPS steps
    returns: np.ndarray = field(repr=False)


@dataclass(frozen=True, eq=False)
class SnarmStudy:
    """Everything the SNARM report and figures show, computed by `run_snarm`."""

    scenario: Scenario
    radio_map: RadioMap
    quality_map: QualityMap
    starts: np.ndarray  # (S, 2) cells
    goal_cells: np.ndarray  # (G, 2) the destination disk
    methods: list[SnarmMethod]
    examples: dict[str, list[Trajectory]]  # a few starts' paths, by method
    seconds: dict[str, float]
    samples: int

    def method(self, name: str) -> SnarmMethod:
        return next(m for m in self.methods if m.name == name)


def _goal_cells(qm: QualityMap) -> np.ndarray:
    """The cells whose centres lie within GOAL_RADIUS_M of the destination."""
    n, m = qm.shape
    i, j = np.meshgrid(np.arange(n), np.arange(m), indexing="ij")
    x = qm.origin_m[0] + (i + 0.5) * qm.resolution_m
    y = qm.origin_m[1] + (j + 0.5) * qm.resolution_m
    inside = np.hypot(x - DESTINATION_M[0], y - DESTINATION_M[1]) <= GOAL_RADIUS_M
    return np.column_stack(np.nonzero(inside))


def _plans(grid: QualityMap, judge: QualityMap, goals: np.ndarray, starts: np.ndarray, alpha: float):
    """Each start's path to the nearest goal cell by the cost of `grid`, judged on `judge`."""
    fields = [distance_field(grid, tuple(int(v) for v in g), alpha=alpha, neighbours=4) for g in goals]
    costs = np.stack([f.cost for f in fields])  # (G, N, M)
    out = []
    for s in starts:
        k = int(np.argmin(costs[:, s[0], s[1]]))
        cells = fields[k].path_to(tuple(int(v) for v in s))[::-1]  # from the start to the disk
        out.append(evaluate(judge, cells, speed_mps=SPEED_MPS, alpha=1.0 + OUTAGE_WEIGHT))
    return out


def _method(name: str, trajectories: list[Trajectory]) -> SnarmMethod:
    t = np.array([x.flight_s for x in trajectories])
    t_out = np.array([x.expected_outage_s for x in trajectories], dtype=float)
    weighted = t + OUTAGE_WEIGHT * t_out
    steps = np.array([x.n_states - 1 for x in trajectories])
    returns = -weighted / STEP_S
    return SnarmMethod(
        name=name,
        mean_t_s=float(t.mean()),
        mean_t_out_s=float(t_out.mean()),
        mean_weighted_s=float(weighted.mean()),
        mean_return=float(returns.mean()),
        reach_share=float((steps <= MAX_STEPS).mean()),
        returns=returns,
    )


def run_snarm(
    scenario: Scenario | None = None,
    *,
    starts: int = 2000,
    seed: int = 0,
    progress: Callable[[str], None] | None = None,
    examples: int = 6,
) -> SnarmStudy:
    """Build the SNARM city and its outage map, and plan `starts` seeded starts three ways (see the module)."""
    say = progress or (lambda _msg: None)
    s = scenario or Scenario.packaged("snarm")
    seconds: dict[str, float] = {}
    t0 = time.perf_counter()
    say("the city's outage probability map under fading")
    radio_map = compute(s)
    seconds["radio map (LOS, path loss, fading draws)"] = time.perf_counter() - t0
    soft = radio_map.quality_map()
    assert soft.outage_probability is not None
    # The buildings' blocked cells (soft.obstacles, from the radio map) bound every planner alike.
    binary = QualityMap.from_outage(soft.outage_probability > 0.5, soft.resolution_m, soft.origin_m)
    binary = binary.with_blocked(soft.obstacles)
    plain = QualityMap.from_outage(np.zeros(soft.shape, dtype=bool), soft.resolution_m, soft.origin_m)
    plain = plain.with_blocked(soft.obstacles)
    rng = np.random.default_rng(seed)
    points = rng.uniform(*START_RANGE_M, size=(starts, 2))
    cells = np.floor((points - np.array(soft.origin_m)) / soft.resolution_m).astype(np.int64)
    goals = _goal_cells(soft)
    t1 = time.perf_counter()
    say(f"planning {starts} starts three ways")
    alpha = 1.0 + OUTAGE_WEIGHT
    planned = {
        "shortest": _plans(plain, soft, goals, cells, 1.0),
        "binary": _plans(binary, soft, goals, cells, alpha),
        "optimal": _plans(soft, soft, goals, cells, alpha),
    }
    fields, paths = len(planned) * len(goals), len(planned) * starts
    seconds[f"searches and metrics ({fields} distance fields, {paths} paths)"] = time.perf_counter() - t1
    return SnarmStudy(
        scenario=s,
        radio_map=radio_map,
        quality_map=soft,
        starts=cells,
        goal_cells=goals,
        methods=[_method(name, planned[name]) for name in METHODS],
        examples={name: planned[name][:examples] for name in METHODS},
        seconds=seconds,
        samples=int(s.propagation.fading_samples),
    )


def _n_blocked(qm: QualityMap) -> int:
    return 0 if qm.obstacles is None else qm.obstacles.n_blocked


def report_markdown(study: SnarmStudy) -> str:
    """The study's report: every number in it computed from `study`."""
    s, rm, qm = study.scenario, study.radio_map, study.quality_map
    assert qm.outage_probability is not None and rm.outage_se is not None
    p = qm.outage_probability
    city = s.city()
    lines = [
        "# SNARM head to head: the exact optimum of SNARM's own objective",
        "",
        f"The city: {len(city)} buildings (ITU-R P.1410, alpha {s.buildings.built_fraction:g}, beta "
        f"{s.buildings.beta_per_km2:g} per km^2, gamma {s.buildings.gamma_m:g} m, heights clipped at "
        f"{s.buildings.max_height_m:g} m, seed {s.buildings.seed}), "
        f"{100 * city.coverage / s.buildings.side_m**2:.1f} % of the area built on; LOS compat mode: "
        f"{s.buildings.compat}. At {s.ue.altitude_m:g} m they block {_n_blocked(qm)} of the map's cells (the cells "
        f"within {WALL_CLEARANCE_M:g} m of a footprint and below its roof + {ROOF_CLEARANCE_M:g} m), which no "
        "planner enters.",
        f"The map: {qm.shape[0]} x {qm.shape[1]} cells of {qm.resolution_m:g} m at {s.ue.altitude_m:g} m; outage "
        f"probability by {study.samples} fading draws a point (standard error at most {rm.outage_se.max():.4f}); "
        f"mean {p.mean():.3f}, {100 * (p > 0.5).mean():.1f} % of the cells above 0.5.",
        f"The task: {len(study.starts)} starts uniform in [{START_RANGE_M[0]:g}, {START_RANGE_M[1]:g}]^2 m (seeded), "
        f"the destination {DESTINATION_M} m reached within {GOAL_RADIUS_M:g} m ({len(study.goal_cells)} cells), "
        f"{SPEED_MPS:g} m/s, 4 moves of {qm.resolution_m:g} m, one step {STEP_S:g} s.",
        "",
        "| planner | mean T (s) | mean T_out (s) | mean T + 40 T_out (s) | mean return | reach within "
        f"{MAX_STEPS} steps |",
        "|---|---|---|---|---|---|",
    ]
    for m in study.methods:
        lines.append(
            f"| {m.name} | {m.mean_t_s:.1f} | {m.mean_t_out_s:.2f} | {m.mean_weighted_s:.1f} | {m.mean_return:.1f} | "
            f"{100 * m.reach_share:.1f} % |"
        )
    for name, value in PAPER_RETURNS.items():
        lines.append(f"| {name}, learned after 5000 episodes | | | | {value:.0f} | |")
    best = study.method("optimal")
    lines += [
        "",
        f"The optimum's mean return is {best.mean_return:.0f}; the paper's learned policies reach "
        f"{PAPER_RETURNS['SNARM (paper)']:.0f} (SNARM) and {PAPER_RETURNS['direct RL (paper)']:.0f} (direct RL).",
        "Caveats: the paper's returns are moving averages of 200 training episodes that end after 200 steps (a "
        "truncated episode's return omits the rest of its flight), over starts and fading draws of its own; its "
        "training measured the outage by Monte Carlo too. The optimum here is over the same 4-move lattice and "
        "charges each step half of each end's probability (the half-step rule), where SNARM's reward charges the "
        "probability where a step ends. Flights here are never truncated; the last column says how many would "
        "have been.",
        "",
        "Time: " + ", ".join(f"{name} {sec:.1f} s" for name, sec in study.seconds.items()) + ".",
        "",
    ]
    return "\n".join(lines)


def write_outputs(study: SnarmStudy, out) -> list:
    """The report, the tables, the map and the figures of `study` in the folder `out`; returns the paths."""
    import csv
    import io
    from pathlib import Path

    from .._atomic import write_text
    from ..plot import plot_snarm_city, plot_snarm_map, plot_snarm_returns, save_figure

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    names = ("report.md", "methods.csv", "returns.csv", "outage_map.npz", "city.png", "outage_map.png", "returns.png")
    write_text(out / "report.md", report_markdown(study))
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["planner", "mean_t_s", "mean_t_out_s", "mean_weighted_s", "mean_return", "reach_share"])
    for m in study.methods:
        w.writerow([m.name, f"{m.mean_t_s:.6f}", f"{m.mean_t_out_s:.6f}", f"{m.mean_weighted_s:.6f}",
                    f"{m.mean_return:.6f}", f"{m.reach_share:.6f}"])  # fmt: skip
    write_text(out / "methods.csv", buf.getvalue())
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["start", "i", "j", *(f"return_{m.name}" for m in study.methods)])
    for k, (i, j) in enumerate(study.starts):
        w.writerow([k, int(i), int(j), *(f"{m.returns[k]:.6f}" for m in study.methods)])
    write_text(out / "returns.csv", buf.getvalue())
    study.radio_map.save(out / "outage_map.npz")
    save_figure(plot_snarm_city(study, DESTINATION_M, GOAL_RADIUS_M), out / "city.png")
    save_figure(plot_snarm_map(study, DESTINATION_M, GOAL_RADIUS_M), out / "outage_map.png")
    save_figure(plot_snarm_returns(study, PAPER_RETURNS), out / "returns.png")
    return [out / name for name in names]
