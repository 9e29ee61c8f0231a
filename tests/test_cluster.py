"""Studies on a Dask cluster: the same rows as in-process, one sentence on failure, kernels compiled once."""

import sys

import numpy as np
import pytest
from conftest import run_cli as run

import skyroute
from skyroute.errors import SkyrouteError
from skyroute.experiments import cluster

distributed = pytest.importorskip("distributed")


def _pairs_file(tmp_path, qm, n_pairs, seed):
    rng = np.random.default_rng(seed)
    n, m = qm.shape
    lines = ["name,source_i,source_j,destination_i,destination_j"]
    for k in range(n_pairs):
        src = (k % 3, 0) if k % 2 else (int(rng.integers(0, n)), int(rng.integers(0, m)))  # some sources shared
        lines.append(f"p{k},{src[0]},{src[1]},{int(rng.integers(0, n))},{int(rng.integers(0, m))}")
    path = tmp_path / "pairs.csv"
    path.write_text("\n".join(lines) + "\n")
    return path


def test_a_sweep_on_a_two_worker_cluster_writes_the_in_process_metrics(capsys, tmp_path):
    from skyroute.synthetic import correlated_outage

    qm = correlated_outage((90, 80), seed=3)
    map_file = tmp_path / "m.npz"
    qm.save(map_file)
    pairs = _pairs_file(tmp_path, qm, 10, seed=4)
    # 10 pairs x 2 models x 2 algorithms x 5 alphas = 200 runs, some without a path (alpha = inf).
    common = ("sweep", "--map", map_file, "--pairs", pairs, "--alphas", "1,1.5,2,4,inf", "--quiet")
    code, _, err = run(capsys, *common, "--out", tmp_path / "here")
    assert code == 0, err
    code, out, err = run(capsys, *common, "--out", tmp_path / "there", "--workers", 2)
    assert code == 0, err
    here = (tmp_path / "here" / "metrics.csv").read_text()
    assert here.count("\n") == 201
    assert (tmp_path / "there" / "metrics.csv").read_text() == here
    assert (tmp_path / "there" / "runs.jsonl").read_text() == (tmp_path / "here" / "runs.jsonl").read_text()


def test_radio_maps_in_tiles_on_the_cluster_equal_the_in_process_maps(capsys, tmp_path):
    scenario = tmp_path / "s.toml"
    scenario.write_text("[area]\ncells = [40, 33]\nresolution_m = 50.0\n")
    code, _, err = run(capsys, "map", "--scenario", scenario, "--heights", "60,150", "--out", tmp_path / "a.npz")
    assert code == 0, err
    code, _, err = run(capsys, "map", "--scenario", scenario, "--heights", "60,150", "--out", tmp_path / "b.npz",
                       "--workers", 2)  # fmt: skip
    assert code == 0, err
    a, b = skyroute.QualityVolume.load(tmp_path / "a.npz"), skyroute.QualityVolume.load(tmp_path / "b.npz")
    assert np.array_equal(a.sinr_db, b.sinr_db) and np.array_equal(a.serving_cell, b.serving_cell)
    from skyroute.radio import Scenario, compute, prepare

    s = Scenario.paper().replace(area={"cells": (40, 33), "resolution_m": 50.0})
    inputs = prepare(s, altitude_m=60.0)
    tiled = inputs.assemble([inputs.tile(a, min(40, a + 7)) for a in range(0, 40, 7)])
    assert np.array_equal(tiled.sinr_db, compute(s, altitude_m=60.0).sinr_db)
    # Tiles of a fading map carry its outage probability, the same on the cluster as in-process.
    faded = Scenario.packaged("snarm").replace(area={"cells": (30, 20), "resolution_m": 50.0},
                                               propagation={"fading_samples": 50})  # fmt: skip
    with cluster.connect(workers=2) as client:
        there = cluster.compute_maps(client, faded, [100.0], rows_per_task=8)[0]
    here = compute(faded)
    assert np.array_equal(there.outage_probability, here.outage_probability)
    assert np.array_equal(there.outage_se, here.outage_se) and np.array_equal(there.sinr_db, here.sinr_db)


def _signatures():
    """Compiled signatures of every numba kernel loaded in this process."""
    import numba

    counts = {}
    for name, module in list(sys.modules.items()):
        if name.startswith("skyroute"):
            for attr, value in vars(module).items():
                if isinstance(value, numba.core.registry.CPUDispatcher):
                    counts[f"{name}.{attr}"] = len(value.signatures)
    return counts


def _boom():
    raise ValueError("a bug")


def _refuse():
    raise skyroute.InvalidInputError("this input is refused.")


def test_workers_load_the_kernels_once_and_tasks_compile_nothing():
    from skyroute.experiments.sweep import DEFAULT_RULES, Pair, jobs_of, run_jobs, settings_of
    from skyroute.synthetic import correlated_outage

    with cluster.connect(workers=2) as client:
        pids = client.run(cluster.warm_up)  # the warm-up that connect ran, once more: no new compilation
        assert len(set(pids.values())) == 2
        before = client.run(_signatures)
        qm = correlated_outage((40, 40), seed=1)
        settings = settings_of(qm)
        pairs = [Pair("a", (0, 0), (39, 39)), Pair("b", (0, 0), (20, 30)), Pair("c", (5, 5), (30, 2))]
        jobs = jobs_of(pairs, settings, [0.0], ["additive", "paper"], ["dijkstra", "astar"], [1.0, 2.0, np.inf])
        runs = [r for rs in run_jobs(settings, pairs, jobs, 10.0, DEFAULT_RULES, client) for r in rs]
        assert len(runs) == 36
        after = client.run(_signatures)
        assert before == after
        loaded = ("skyroute.search._kernel.grid_search", "skyroute.search._volume.volume_dijkstra_fifo",
                  "skyroute.radio._kernel.sinr_rows")  # fmt: skip
        assert all(counts[k] >= 1 for counts in after.values() for k in loaded)
        # A task that fails stops the study with one sentence.
        with pytest.raises(SkyrouteError, match="a task failed on the cluster: ValueError: a bug"):
            list(cluster._gather_in_order(client, [client.submit(_boom, pure=False)], None))
        with pytest.raises(skyroute.InvalidInputError, match="this input is refused"):
            list(cluster._gather_in_order(client, [client.submit(_refuse, pure=False)], None))


def test_cluster_options_are_checked_with_one_sentence(capsys, tmp_path, monkeypatch, map_file):
    pairs = tmp_path / "p.csv"
    pairs.write_text("name,source_i,source_j,destination_i,destination_j\na,0,0,1,1\n")
    base = ("sweep", "--map", map_file, "--pairs", pairs, "--out", tmp_path / "o", "--alphas", "1")
    code, _, err = run(capsys, *base, "--workers", 2, "--scheduler", "tcp://127.0.0.1:9")
    assert code == 1 and "give one of them" in err and err.count("\n") == 1
    code, _, err = run(capsys, *base, "--workers", 0)
    assert code == 1 and "--workers must be a whole number >= 1" in err
    with (
        pytest.raises(skyroute.InvalidInputError, match="cannot reach the Dask scheduler"),
        cluster.connect(scheduler="tcp://127.0.0.1:9", timeout_s=1),
    ):
        pass
    monkeypatch.setitem(sys.modules, "distributed", None)
    code, _, err = run(capsys, *base, "--workers", 2)
    assert code == 1 and 'pip install "skyroute[cluster]"' in err and err.count("\n") == 1
    assert not (tmp_path / "o").exists()
