"""A rod driven past its stroke: an end stop holds it; without one the run stops naming the cylinder and the time,
its partial result kept (issue 13)."""
from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from dcsim.api import SimulationError, load_model

ROOT = Path(__file__).resolve().parents[2]
G = 9.80665
OVER = """\
    # test cycle: test_rig_dc's reference ramps 100 mm past its 500 mm stroke
    duration: 4 s
    dt: 10 ms
    signals:
      ctrl.x_ref: {type: table, time: [0 s, 1 s, 3 s, 4 s], values: [150 mm, 150 mm, 600 mm, 600 mm]}
      ctrl.v_ref: {derivative_of: ctrl.x_ref}
    """


@pytest.fixture
def over(tmp_path, monkeypatch):
    monkeypatch.setenv("DCSIM_COMPILE", "0")  # a small model: interpreted is quicker than compiling it
    path = tmp_path / "over.yaml"
    path.write_text(textwrap.dedent(OVER))
    return path


def test_without_end_stops_the_run_stops_at_the_stroke_naming_cylinder_and_time(over):
    model = load_model(ROOT / "models" / "test_rig_dc.yaml")
    assert model.component("cyl").opt("end_stops") == "none"
    with pytest.raises(SimulationError) as err:
        model.simulate(over)
    msg, partial = str(err.value), err.value.partial
    assert "DifferentialCylinder 'cyl'" in msg and "upper end" in msg and "end_stops: smooth" in msg
    t_cut = partial.t[-1]
    assert f"t = {t_cut:.4g} s" in msg
    x = partial["cyl.rod.x"]
    assert x[-1] > 0.5 and np.all(x[:-1] <= 0.5 * (1 + 1e-3))  # cut at the first sample past the stroke
    # the reference asks 0.225 m/s; the pump at full stroke gives v_max = V_max n / A_A = 0.139 m/s, so the rod
    # leaves 150 mm at 1 s and reaches 500 mm at 1 s + 0.35 m / v_max (pump-limited, not the reference's 2.56 s)
    v_max = model.get("pump.V_max") * model.get("shaft.n") / (np.pi / 4 * model.get("cyl.d_K") ** 2)
    assert abs(t_cut - (1.0 + 0.35 / v_max)) < 0.1
    assert partial.ledger()["closure_rel"] < 1e-6  # what is kept is a consistent run up to the cut


def test_an_end_stop_holds_the_rod_against_the_pump(over):
    model = load_model(ROOT / "models" / "test_rig_dc.yaml")
    model.set("cyl.end_stops", "smooth")
    sol = model.simulate(over)
    x, stroke = sol["cyl.rod.x"], model.get("cyl.stroke")
    assert x.max() - stroke < 1e-3  # held within 1 mm (k_stop 1e9 N/m under at most 350 bar x A_A = 176 kN)
    # at rest on the stop: stop force + hydraulic force carry the weight (force balance on the load, Eq. of motion)
    end = slice(-20, None)
    residual = sol["cyl.F_stop"][end] + sol["cyl.F_hyd"][end] - model.get("load.m") * G
    assert np.max(np.abs(residual)) < 1e-3 * np.max(np.abs(sol["cyl.F_hyd"][end]))
    assert abs(sol["cyl.F_stop"][-1]) > 1e4  # the stop, not the reference, holds it: the pump pushes on


def test_dcsim_run_past_the_stroke_exits_3_and_keeps_the_partial_result(over, tmp_path):
    out = tmp_path / "res"
    res = subprocess.run([sys.executable, "-m", "dcsim.cli", "run", str(ROOT / "models" / "test_rig_dc.yaml"),
                          "--cycle", str(over), "--out", str(out), "--quiet", "--no-compile"],
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 3, res.stderr
    assert "cyl.rod.x" in res.stderr and "Traceback" not in res.stderr
    assert not out.exists()
    failed = out.with_name("res.failed")
    summary = json.loads((failed / "summary.json").read_text())
    assert summary["status"] == "failed" and "past the upper end" in summary["error"]
    assert 3.0 < json.loads((failed / "failure.json").read_text())["t_reached_s"] < 4.0


@pytest.mark.parametrize("x0, where", [("900 mm", "900.0 mm"), ("-20 mm", "-20.0 mm")])
def test_a_start_position_outside_the_stroke_is_a_fault_of_the_values_before_solving(over, x0, where):
    """It was a steady-start failure ('the load cannot be held'), exit 3: now one line naming the cylinder, the
    state and the stroke, a ModelError (exit 2), before IDAS runs."""
    from dcsim.core.component import ModelError

    model = load_model(ROOT / "models" / "test_rig_dc.yaml")
    model.component("load").set("x0", x0)
    with pytest.raises(ModelError) as err:
        model.simulate(over)
    assert str(err.value) == (f"{ROOT / 'models' / 'test_rig_dc.yaml'}: DifferentialCylinder 'cyl': cyl.rod.x starts "
                              f"at {where} (the start value of load.x), outside its travel 0 .. 500 mm; give a start "
                              f"position inside the stroke")
