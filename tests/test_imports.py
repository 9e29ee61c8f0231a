"""What ``import skyroute`` and the command line load before they need it.

The planners' compiled kernels (Numba), SciPy, matplotlib and Dask take most of
a second to import; the package imports them on first use, so that ``--help``
and a resume of a finished sweep start without them. Each check runs in a fresh
interpreter and reads its ``sys.modules``: what was imported, not how long it took.
"""

import json
import subprocess
import sys

import numpy as np
import pytest

import skyroute
from skyroute import QualityVolume
from skyroute.synthetic import correlated_outage

# The libraries that the start of a command must not load, and skyroute's modules that load them.
HEAVY = ("numba", "llvmlite", "scipy", "matplotlib", "dask", "distributed")
KERNELS = ("skyroute.search", "skyroute.planning", "skyroute.fields", "skyroute.tradeoffs", "skyroute.plot")


def _loaded(code: str, cwd=None) -> tuple[set[str], str]:
    """The modules loaded after `code` in a fresh interpreter, and what `code` printed."""
    script = f"{code}\nimport json, sys\nprint(json.dumps(sorted(sys.modules)))"
    proc = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=300, cwd=cwd, check=False
    )
    assert proc.returncode == 0, proc.stderr
    *printed, modules = proc.stdout.splitlines()
    return set(json.loads(modules)), "\n".join(printed)


def _heavy(modules: set[str]) -> list[str]:
    return sorted(m for m in modules if m.split(".")[0] in HEAVY or m.startswith(KERNELS))


def test_every_public_name_resolves_to_its_module_and_is_listed():
    for name in skyroute.__all__:
        value = getattr(skyroute, name)
        if name != "__version__":
            assert getattr(sys.modules[value.__module__], name) is value, name
    assert set(skyroute.__all__) <= set(dir(skyroute))
    namespace: dict = {}
    exec("from skyroute import *", namespace)
    assert set(skyroute.__all__) <= set(namespace)
    with pytest.raises(AttributeError, match="has no attribute 'no_such_name'"):
        _ = skyroute.no_such_name


def test_import_skyroute_loads_neither_numpy_nor_the_kernels_until_a_planner_is_used():
    modules, _ = _loaded("import skyroute")
    assert "numpy" not in modules and _heavy(modules) == []
    modules, _ = _loaded("import skyroute\nskyroute.plan")  # the check sees a kernel when one is loaded
    assert "numba" in modules and "skyroute.planning" in modules


@pytest.mark.parametrize("command", [[], ["plan"], ["sweep"], ["map"], ["serve"], ["scenario", "list"]])
def test_help_loads_neither_numpy_nor_the_kernels(command):
    code = f"from skyroute.cli import main\nassert main({[*command, '--help']!r}) == 0"
    modules, printed = _loaded(code)
    assert "Usage:" in printed and "--help" in printed
    assert "numpy" not in modules and _heavy(modules) == []


@pytest.fixture(params=["map", "volume"])
def finished_sweep(request, sweep_inputs, tmp_path, capsys):
    """The arguments of a sweep (on a map, or a volume of two layers) that has run to its end once."""
    from skyroute.cli import main

    map_file, pairs = sweep_inputs
    if request.param == "volume":
        layers = [correlated_outage((90, 90), outage_share=0.3, seed=s, resolution_m=10.0).outage for s in (4, 5)]
        map_file = tmp_path / "vol.npz"
        QualityVolume(np.stack(layers, axis=-1), np.array([60.0, 120.0]), resolution_m=10.0).save(map_file)
    args = ["sweep", "--map", str(map_file), "--pairs", str(pairs), "--alphas", "1:2:0.5,inf"]
    args += ["--out", str(tmp_path / "out"), "--resume"]
    assert main(args) == 0
    capsys.readouterr()
    return args


def test_a_resume_of_a_finished_sweep_loads_neither_the_kernels_nor_the_figures(finished_sweep):
    modules, printed = _loaded(f"from skyroute.cli import main\nassert main({finished_sweep!r}) == 0")
    assert "every one done earlier and every file unchanged" in " ".join(printed.split())
    assert _heavy(modules) == []
