"""Outputs: validated before any work, regular files only, standard output for text, the usual permissions."""

import json
import os
import stat

import pytest
from conftest import run_cli as run


def _plan(map_file, *extra):
    return ("plan", map_file, "--cells", "--from", 0, 0, "--to", 5, 0, *extra)


def _listing(folder):
    return sorted(p.name for p in folder.iterdir())


def test_a_fifo_target_is_refused_and_left_alone(capsys, tmp_path, map_file):
    fifo = tmp_path / "flight.json"
    os.mkfifo(fifo)
    code, _, err = run(capsys, *_plan(map_file, "--json", fifo))
    assert code == 1 and err.strip() == f"error: {fifo} is a FIFO, not a regular file; give a file name to write."
    assert stat.S_ISFIFO(fifo.stat().st_mode) and _listing(tmp_path) == ["flight.json", "map.npz"]


def test_a_folder_as_output_file_is_refused(capsys, tmp_path, map_file):
    folder = tmp_path / "out.json"
    folder.mkdir()
    for option in ("--json", "--png"):
        target = folder if option == "--json" else tmp_path / "pic.png"
        if option == "--png":
            target.mkdir()
        code, _, err = run(capsys, *_plan(map_file, option, target))
        assert code == 1 and "is a folder, not a regular file" in err and "Traceback" not in err
    assert not any(folder.iterdir())


def test_an_output_inside_a_regular_file_is_refused_for_every_writing_command(capsys, tmp_path, map_file):
    blocker = tmp_path / "notes.txt"
    blocker.write_text("keep me\n")
    inside = blocker / "x"
    cases = [
        _plan(map_file, "--json", inside.with_suffix(".json")),
        ("pareto", map_file, "--cells", "--from", 0, 0, "--to", 5, 0, "--csv", inside.with_suffix(".csv")),
        ("map", "--out", inside.with_suffix(".npz")),
        ("antenna", "--png", inside.with_suffix(".png")),
        ("sweep", "--map", map_file, "--pairs", tmp_path / "p.csv", "--out", inside),
        ("reproduce", "--out", inside),
    ]
    (tmp_path / "p.csv").write_text("name,source_i,source_j,destination_i,destination_j\na,0,0,5,0\n")
    for args in cases:
        code, _, err = run(capsys, *args)
        assert code == 1, args
        assert f"{blocker} is a file" in err or "is a file, not a folder" in err, (args, err)
        assert "Traceback" not in err
    assert blocker.read_text() == "keep me\n"


@pytest.mark.parametrize("option, name", [("--png", "x.txt"), ("--json", "x.png")])
def test_a_suffix_that_does_not_fit_is_refused_before_any_work(capsys, tmp_path, map_file, option, name):
    code, out, err = run(capsys, *_plan(map_file, option, tmp_path / name))
    assert code == 1 and f"{option} must name a" in err and out == ""
    assert not (tmp_path / name).exists()


def test_dash_writes_json_to_standard_output_and_the_table_to_standard_error(capsys, map_file):
    code, out, err = run(capsys, *_plan(map_file, "--alpha", "inf", "--json", "-"))
    assert code == 0
    doc = json.loads(out)
    assert doc["metrics"]["qor_pct"] == 0.0 and "QOR" in err
    code, _, err = run(capsys, *_plan(map_file, "--png", "-"))
    assert code == 1 and "--png cannot write to standard output" in err


def test_new_files_get_the_usual_permissions_and_replaced_files_keep_theirs(capsys, tmp_path, map_file):
    old = os.umask(0o027)
    try:
        new = tmp_path / "new.json"
        assert run(capsys, *_plan(map_file, "--json", new))[0] == 0
        assert stat.S_IMODE(new.stat().st_mode) == 0o640
    finally:
        os.umask(old)
    kept = tmp_path / "kept.json"
    kept.write_text("{}")
    kept.chmod(0o604)
    assert run(capsys, *_plan(map_file, "--json", kept))[0] == 0
    assert stat.S_IMODE(kept.stat().st_mode) == 0o604 and json.loads(kept.read_text())["cells"]
