"""Every command that writes checks --out before any solving and turns the mistake into one line (issue 13):
run, compare, size, diagnose and sweep (result folders), fit (files), examples (a folder of copies)."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
COMMANDS = {
    "run": ["run", str(ROOT / "models/test_rig_dc.yaml")],
    "compare": ["compare"],
    "size": ["size", str(ROOT / "models/sizing_rig.yaml")],
    "diagnose": ["diagnose", str(ROOT / "models/diagnosis_rig.yaml"),
                 "--data", str(ROOT / "data/diagnosis/record.csv")],
    "sweep": ["sweep", str(ROOT / "studies/rig_sweep.yaml"), "--workers", "1"],
    "fit": ["fit", "friction", str(ROOT / "data/friction_cylinder_100kN.csv")],
}


def dcsim(args, cwd, timeout=120):
    return subprocess.run([sys.executable, "-m", "dcsim.cli", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout)


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_out_onto_an_existing_file_is_one_line_before_solving(tmp_path, command):
    target = tmp_path / "taken"
    target.write_text("keep me\n")
    out = ["--out", str(target / "fit.yaml") if command == "fit" else str(target)]
    res = dcsim([*COMMANDS[command], *out, "--quiet"] if command != "fit" else [*COMMANDS[command], *out],
                tmp_path)
    assert res.returncode == 2, (res.returncode, res.stderr)
    errors = [line for line in res.stderr.splitlines() if line.startswith("error")]
    assert len(errors) == 1 and str(target.name) in errors[0] and "Traceback" not in res.stderr
    assert target.read_text() == "keep me\n"  # nothing the user had is touched
    assert sorted(p.name for p in tmp_path.iterdir()) == ["taken"]  # no .failed/.tmp/.lock left beside it
    assert "dcsim: compiled" not in res.stderr  # refused before anything was built or solved


def test_examples_onto_a_file_and_a_second_sweep_writer(tmp_path):
    (tmp_path / "f").write_text("x")
    res = dcsim(["examples", str(tmp_path / "f")], tmp_path)
    assert res.returncode == 2 and res.stderr.count("\n") == 1 and "examples" in res.stderr

    from dcsim.foundations.outputs import ResultFolder

    holder = ResultFolder(tmp_path / "sweep_out")
    holder.acquire()  # another writer holds the sweep's folder
    try:
        res = dcsim([*COMMANDS["sweep"], "--out", str(tmp_path / "sweep_out"), "--quiet"], tmp_path)
    finally:
        holder.release()
    assert res.returncode == 2 and "is writing this folder" in res.stderr and "Traceback" not in res.stderr


def test_a_cycle_mistake_is_one_line_and_leaves_no_folder(tmp_path):
    partial = tmp_path / "partial.yaml"
    partial.write_text("duration: 1 s\ndt: 10 ms\nsignals:\n  ctrl.x_ref: 150 mm\n  ctrl.v_ref: 0 m/s\n")
    typo = tmp_path / "typo.yaml"
    typo.write_text(partial.read_text() + "  load.F_ext: {type: table, time: [0 s, 1 s], value: [0 N, 1 N]}\n")
    for cycle, words in ((partial, "drives no signal for the model input load.F_ext"), (typo, "'values'")):
        res = dcsim(["run", str(ROOT / "models/test_rig_4q.yaml"), "--cycle", str(cycle), "--out",
                     str(tmp_path / "res"), "--quiet"], tmp_path)
        assert res.returncode == 2 and words in res.stderr and cycle.name in res.stderr
        assert not any(p.name.startswith(("res", ".res")) for p in tmp_path.iterdir())
