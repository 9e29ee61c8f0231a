"""The faces of the sweep and the Pareto front hold no algorithm; one alpha list for every front's overlays.

``skyroute sweep`` and ``skyroute pareto`` parse their options and print:
what they compute lives in :mod:`skyroute.experiments`, which hands the
`FlightRules` it is given to every run. The overlays of ``pareto --png`` and
of the study's Fig. 8 come from one function at one list of alphas, and the
Dask module runs the job function it is given without knowing the sweep.
"""

import ast
import math
from pathlib import Path

import numpy as np
import pytest

import skyroute
from skyroute import InvalidInputError, QualityMap, plan
from skyroute.experiments import Pair, sweep
from skyroute.experiments.overlays import FRONT_OVERLAY_ALPHAS, planned_sweeps, swept_runs
from skyroute.rules import FlightRules
from skyroute.synthetic import correlated_outage

SOURCE = Path(skyroute.__file__).parent


def _tree(relative: str) -> ast.Module:
    return ast.parse((SOURCE / relative).read_text(encoding="utf-8"))


def _imports(tree: ast.Module) -> set[str]:
    """Every module `tree` imports from, relative ones as written (``..planning``, ``.sweep``)."""
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            found.add("." * node.level + (node.module or ""))
        elif isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
    return found


@pytest.mark.parametrize(
    ("face", "command"), [("cli/_sweep.py", "sweep_command"), ("cli/_pareto.py", "pareto_command")]
)
def test_the_sweep_and_pareto_faces_define_only_their_command_and_plan_nothing(face, command):
    tree = _tree(face)
    functions = [n.name for n in ast.walk(tree) if isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda)]
    assert functions == [command], f"{face} defines more than its command: {functions}"
    assert not [n for n in ast.walk(tree) if isinstance(n, ast.ClassDef)]
    # The planners are reached through experiments (and the front through tradeoffs), never called from here.
    assert not {"..planning", "..search", "..experiments.sweep", "..experiments.cluster"} & _imports(tree)
    names = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)}
    assert not {"plan", "plan_many", "iter_runs", "estimate", "RunLog", "time", "math"} & names


def test_the_sweep_face_holds_no_loop_and_tells_no_map_from_a_volume():
    tree = _tree("cli/_sweep.py")
    assert not [n for n in ast.walk(tree) if isinstance(n, ast.For | ast.While | ast.comprehension)]
    calls = {n.func.id for n in ast.walk(tree) if isinstance(n, ast.Call) and isinstance(n.func, ast.Name)}
    assert "isinstance" not in calls


def test_the_cluster_module_does_not_know_the_sweep():
    assert not {".sweep", "..experiments.sweep", ".sweep_folder"} & _imports(_tree("experiments/cluster.py"))
    names = {n.id for n in ast.walk(_tree("experiments/cluster.py")) if isinstance(n, ast.Name)}
    assert not {"run_job", "Job", "Setting"} & names


def _numeric_sequences(tree: ast.Module) -> list[list[float]]:
    """The literal tuples and lists of three or more numbers in `tree` (``float("inf")`` counted as a number)."""

    def number(node) -> bool:
        if isinstance(node, ast.Constant):
            return isinstance(node.value, int | float) and not isinstance(node.value, bool)
        return isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "float"

    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Tuple | ast.List) and len(node.elts) >= 3 and all(number(e) for e in node.elts):
            found.append([ast.unparse(e) for e in node.elts])
    return found


def test_one_alpha_list_for_the_overlays_of_every_front():
    for where in ("cli/_pareto.py", "experiments/figures.py"):
        assert _numeric_sequences(_tree(where)) == [], f"{where} spells a list of alphas of its own"
    assert list(FRONT_OVERLAY_ALPHAS) == sorted(set(FRONT_OVERLAY_ALPHAS)) and FRONT_OVERLAY_ALPHAS[0] == 1.0
    assert all(math.isfinite(a) for a in FRONT_OVERLAY_ALPHAS)


@pytest.fixture(scope="module")
def patchy():
    return correlated_outage((30, 30), outage_share=0.35, seed=7, resolution_m=10.0)


def test_the_pareto_command_overlays_the_study_s_curves_at_the_one_alpha_list(patchy, tmp_path, capsys, monkeypatch):
    """``pareto --png`` draws, curve for curve and path for path, what Fig. 8 takes from a sweep's runs."""
    from skyroute import plot
    from skyroute.cli import main

    drawn = []
    real = plot.plot_front

    def plot_front(front, sweeps=None, **kw):
        drawn.append(sweeps)
        return real(front, sweeps, **kw)

    monkeypatch.setattr(plot, "plot_front", plot_front)
    patchy.save(tmp_path / "map.npz")
    code = main(["pareto", str(tmp_path / "map.npz"), "--cells", "--from", "0", "0", "--to", "29", "25",
                 "--png", str(tmp_path / "front.png")])  # fmt: skip
    assert code == 0, capsys.readouterr().err
    (command,) = drawn
    # The study's runs: a sweep over a denser grid that holds the overlay's alphas, and inf.
    alphas = sorted({*FRONT_OVERLAY_ALPHAS, 1.05, 1.2, 4.0, 20.0, math.inf})
    runs = sweep(patchy, [Pair("p", (0, 0), (29, 25))], alphas)
    study = swept_runs(runs, "p")
    assert list(command) == list(study) == [
        "additive model, dijkstra", "additive model, astar", "paper model, dijkstra", "paper model, astar",
    ]  # fmt: skip
    for label in command:
        assert [t.alpha for t in command[label]] == [t.alpha for t in study[label]] == list(FRONT_OVERLAY_ALPHAS)
        for mine, theirs in zip(command[label], study[label], strict=True):
            assert np.array_equal(mine.cells, theirs.cells), label


def test_the_overlays_of_a_volume_plan_the_additive_model_by_the_rules_given():
    mask = np.zeros((12, 12, 2), dtype=bool)
    mask[4:8, :10, 0] = True
    qv = skyroute.QualityVolume.from_outage(mask, 10.0, [60.0, 120.0])
    low = planned_sweeps(qv, (0, 0, 0), (11, 0, 0), speed_mps=10.0, rules=FlightRules(max_altitude_m=60.0))
    free = planned_sweeps(qv, (0, 0, 0), (11, 0, 0), speed_mps=10.0)
    assert list(low) == list(free) == ["additive model, dijkstra", "additive model, astar"]
    assert all((t.cells[:, 2] == 0).all() for trajs in low.values() for t in trajs)  # held under the ceiling
    assert any((t.cells[:, 2] == 1).any() for trajs in free.values() for t in trajs)  # climbs over the outage


@pytest.fixture
def wall():
    mask = np.zeros((9, 9), dtype=bool)
    mask[4, 1:8] = True
    return QualityMap.from_outage(mask, resolution_m=10.0)


def test_a_sweep_flies_every_run_by_its_rules(wall):
    pairs = [Pair("a", (0, 0), (8, 8)), Pair("b", (8, 0), (0, 8))]
    rules = FlightRules(neighbours=4, corner_cutting=False)
    runs = sweep(wall, pairs, [1.0, 3.0, "inf"], rules=rules)
    assert len(runs) == 2 * 2 * 2 * 3
    for r in runs:
        pair = next(p for p in pairs if p.name == r.pair)
        expected = plan(wall, pair.source, pair.destination, alpha=r.alpha, model=r.model, algorithm=r.algorithm,
                        neighbours=4, corner_cutting=False)  # fmt: skip
        assert r.trajectory is not None and np.array_equal(r.trajectory.cells, expected.cells)
        assert (np.abs(np.diff(r.trajectory.cells, axis=0)).sum(axis=1) == 1).all()  # straight moves only
    default = sweep(wall, pairs, [1.0], models=["additive"], algorithms=["dijkstra"])
    assert any((np.abs(np.diff(r.trajectory.cells, axis=0)).sum(axis=1) == 2).any() for r in default)


@pytest.mark.parametrize(
    ("rules", "message"),
    [
        (FlightRules(climb_cost=1.0), "climb_cost applies to a volume, not to a map"),
        (FlightRules(vertical="column"), "vertical applies to a volume, not to a map"),
        (FlightRules(handover_cost=5.0), "takes its handover costs as one of its axes"),
    ],
)
def test_a_sweep_refuses_a_rule_it_cannot_fly_by_name(wall, rules, message):
    with pytest.raises(InvalidInputError, match=message):
        sweep(wall, [Pair("a", (0, 0), (8, 8))], [1.0], rules=rules)


def test_a_sweep_by_other_rules_records_them_so_that_a_resume_needs_the_same(wall, tmp_path):
    from skyroute.experiments.sweep_folder import SweepFolder, SweepInputs

    wall.save(tmp_path / "map.npz")
    (tmp_path / "pairs.csv").write_text("name,source_i,source_j,destination_i,destination_j\na,0,0,8,8\n")

    def inputs(rules):
        return SweepInputs.read(
            tmp_path / "map.npz", tmp_path / "pairs.csv", alphas="1,2", algorithms="dijkstra", models="additive",
            speed_mps=10.0, heights=None, handover_costs="0", rules=rules,
        )  # fmt: skip

    assert "rules" not in inputs(FlightRules()).manifest()  # the manifest of a default sweep as it always was
    four = inputs(FlightRules(neighbours=4))
    assert four.manifest()["rules"] == {"neighbours": 4}
    folder = SweepFolder(four, tmp_path / "out", resume=False)
    folder.plan()
    written = folder.write_outputs()
    assert (written.runs, written.without_path) == (2, 0)
    with pytest.raises(InvalidInputError, match="started with other inputs"):
        SweepFolder(inputs(FlightRules()), tmp_path / "out", resume=True)
    again = SweepFolder(inputs(FlightRules(neighbours=4)), tmp_path / "out", resume=True)
    assert again.up_to_date() and again.left == 0
