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
