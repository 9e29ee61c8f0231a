"""The README's promises: its quick start and its Python example."""

import re

from conftest import ROOT

README = (ROOT / "README.md").read_text()


def test_quick_start_is_two_commands_install_and_reproduce_then_tests():
    block = re.search(r"```bash\n(.*?)```", README, re.S).group(1).strip().splitlines()
    assert block == ["pip install . && skyroute reproduce", 'pip install -e ".[test]" && python -m pytest']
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
