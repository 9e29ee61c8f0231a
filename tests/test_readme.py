"""The README's promises: its quick start and its Python example."""

import re

from conftest import ROOT

README = (ROOT / "README.md").read_text()


def test_quick_start_is_two_commands_install_and_reproduce_then_tests():
    block = re.search(r"```bash\n(.*?)```", README, re.S).group(1).strip().splitlines()
    assert block == ["pip install . && skyroute reproduce", 'pip install -e ".[test]" && python -m pytest -n auto']
    ci = (ROOT / ".ci" / "run").read_text()
    assert block[1] in ci


def test_python_example_runs(capsys):
    code = re.search(r"```python\n(.*?)```", README, re.S).group(1)
    exec(compile(code, "README.md", "exec"), {})
    assert "of the focus area is in outage" in capsys.readouterr().out


def test_python_geo_example_runs(capsys):
    code = re.findall(r"```python\n(.*?)```", README, re.S)[1]
    exec(compile(code, "README.md", "exec"), {})
    assert "waypoints" in capsys.readouterr().out


def test_real_flights_example_runs(capsys, tmp_path, monkeypatch):
    """Every command of the sites-to-mission example, in an empty folder, with the test OpenCelliD file."""
    import json
    import shlex
    import shutil

    from conftest import run_cli

    block = re.search(r"## Real flights.*?```bash\n(.*?)```", README, re.S).group(1)
    monkeypatch.chdir(tmp_path)
    shutil.copy(ROOT / "tests" / "data" / "opencellid" / "cell_towers.csv", tmp_path / "cell_towers.csv")
    heredoc = re.search(r"cat > (\S+) <<'EOF'\n(.*?)\nEOF\n", block, re.S)
    (tmp_path / heredoc.group(1)).write_text(heredoc.group(2) + "\n")
    lines = (block[: heredoc.start()] + block[heredoc.end() :]).replace("\\\n", " ").splitlines()
    commands = [line for line in lines if line.startswith("skyroute ")]
    assert len(commands) == 7
    for command in commands:
        code, _, err = run_cli(capsys, *shlex.split(command)[1:])
        assert code == 0, f"{command}: {err}"
    plan = json.loads((tmp_path / "flight.plan").read_text())
    assert plan["fileType"] == "Plan" and plan["mission"]["items"][0]["command"] == 22


def _command_line_block() -> list[str]:
    """The commands of the README's "Command line" section, continuation lines joined."""
    section = re.search(r"## Command line\n(.*?)\n## ", README, re.S).group(1)
    blocks = re.findall(r"```bash\n(.*?)```", section, re.S)
    return "".join(blocks).replace("\\\n", " ").splitlines()


def test_the_flight_that_may_climb_does_climb(capsys, tmp_path, monkeypatch):
    """The README's volume and its 3-D flight, run as written: the flight climbs, and its figure is written."""
    import shlex

    from conftest import run_cli

    lines = _command_line_block()
    volume = next(line for line in lines if line.startswith("skyroute map --heights"))
    flight = next(line for line in lines if line.startswith("skyroute plan vol.npz"))
    monkeypatch.chdir(tmp_path)
    for command in (volume, flight):
        code, out, err = run_cli(capsys, *shlex.split(command)[1:])
        assert code == 0, f"{command}: {err}"
    climb_m, descent_m = (float(v) for v in re.search(r"climb / descent\s*│\s*([\d.]+) m / ([\d.]+) m", out).groups())
    said = re.search(r"\(climb (\d+) m in its table\)", README)
    assert climb_m > 0 and said and climb_m == float(said.group(1))
    assert (tmp_path / "vol.png").read_bytes()[:4] == b"\x89PNG" and "wrote vol.png" in out


def test_scenarios_are_named_as_shipped_or_written_by_the_readme():
    from skyroute.radio.scenario import packaged_scenarios

    named = re.findall(r"--scenario (\S+)", README)
    written = set(re.findall(r"cat > (\S+\.toml)", README)) | set(re.findall(r"> (\S+\.toml)", README))
    assert named and all(name in packaged_scenarios() or name in written for name in named), named


def test_the_flight_goes_round_the_no_fly_zone_as_the_readme_says(capsys, tmp_path, monkeypatch):
    """The README's no-fly example, run as written on the paper's map: the flight avoids the zone, as long as said."""
    import json
    import shlex
    import shutil

    import numpy as np
    from conftest import run_cli

    from skyroute.qmap import load_grid

    section = re.search(r"## No-fly zones.*?```bash\n(.*?)```", README, re.S).group(1)
    commands = [line for line in section.replace("\\\n", " ").splitlines() if line.startswith("skyroute ")]
    without, with_zone = (float(v) for v in re.search(r"(\d+) m long instead of (\d+) m", README).groups()[::-1])
    monkeypatch.chdir(tmp_path)
    (tmp_path / "tests" / "data" / "airspace").mkdir(parents=True)
    shutil.copy(ROOT / "tests" / "data" / "airspace" / "helipad.geojson", tmp_path / "tests" / "data" / "airspace")
    map_line = next(line for line in _command_line_block() if line.startswith("skyroute map --scenario paper --out"))
    straight = next(line for line in _command_line_block() if line.startswith("skyroute plan map.npz --from 805"))
    for command in (map_line.split(" --png")[0], *commands):
        code, _, err = run_cli(capsys, *shlex.split(command)[1:])
        assert code == 0, f"{command}: {err}"
    flight = json.loads((tmp_path / "round.json").read_text())
    zoned = load_grid(tmp_path / "zoned.npz")
    cells = np.array(flight["cells"])
    assert zoned.blocked is not None and zoned.blocked.sum() > 0
    assert not zoned.blocked[cells[:, 0], cells[:, 1]].any()
    assert round(flight["metrics"]["length_m"]) == with_zone
    code, out, _ = run_cli(capsys, *shlex.split(straight.split(" --json")[0])[1:])
    assert code == 0 and re.search(rf"length\s*│\s*{without:.0f}\.\d m", out)
    assert (tmp_path / "nofly.png").read_bytes()[:4] == b"\x89PNG"
