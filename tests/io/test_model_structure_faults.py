"""Structural faults in a model file are named by port: unconnected ports, a port in two nodes (issue 13)."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from dcsim.api import load_model
from dcsim.core.component import ModelError

ROOT = Path(__file__).resolve().parents[2]
BASE = (ROOT / "models" / "test_rig_dc.yaml").read_text().replace("../cycles/", str(ROOT / "cycles") + "/")
LP_NODE = "  - [lp.A, cv_a.A, cv_b.A, rv_a.B, rv_b.B]"


def variant(tmp_path, old, new, name="m.yaml") -> Path:
    assert old in BASE
    path = tmp_path / name
    path.write_text(BASE.replace(old, new))
    return path


def refusal(path) -> str:
    with pytest.raises(ModelError) as err:
        load_model(path).check()
    return str(err.value)


@pytest.mark.parametrize("old, new, port", [
    ("  - [pump.B, cyl.B, cv_b.B, rv_b.A, cv_a.X]", "  - [pump.B, cv_b.B, rv_b.A, cv_a.X]", "cyl.B (hydraulic)"),
    (LP_NODE, "  - [lp.A, cv_a.A, cv_b.A, rv_a.B]", "rv_b.B (hydraulic)"),
    ("  - [shaft.flange, pump.shaft]\n", "", "pump.shaft (rotational)"),
    ("  - [cyl.rod, load.flange, sensor.flange]", "  - [cyl.rod, sensor.flange]", "load.flange (translational)"),
    ("  - [sensor.x, ctrl.x]\n", "", "ctrl.x (signal)"),
])
def test_an_unconnected_port_is_named(tmp_path, old, new, port):
    msg = refusal(variant(tmp_path, old, new))
    assert "unconnected port" in msg and port in msg


def test_a_port_in_two_nodes_or_twice_in_one_is_named(tmp_path):
    msg = refusal(variant(tmp_path, LP_NODE, LP_NODE + "\n  - [cv_b.A, rv_b.A]"))
    assert "port cv_b.A is in 2 nodes: connections[3], connections[4]" in msg and "port rv_b.A is in 2 nodes" in msg
    msg = refusal(variant(tmp_path, LP_NODE, "  - [lp.A, cv_a.A, cv_b.A, rv_a.B, rv_b.B, lp.A]"))
    assert "port lp.A is listed twice in connections[3]" in msg


def test_dcsim_check_fails_with_the_port_name(tmp_path):
    bad = variant(tmp_path, "  - [pump.A, cyl.A, cv_a.B, rv_a.A, cv_b.X]", "  - [pump.A, cyl.A, rv_a.A, cv_b.X]")
    res = subprocess.run([sys.executable, "-m", "dcsim.cli", "check", str(bad)], capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 1
    assert "FAIL" in res.stdout and "cv_a.B (hydraulic)" in res.stdout and "Traceback" not in res.stderr
