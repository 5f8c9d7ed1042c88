"""Sweeps over every --set name, through recipes: fluid.* (structural, the model built again per value and said
so), a grid over a dcsim.Simulation, and a spec file that varies the oil temperature."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import dcsim
from dcsim.simulation import Simulation

ROOT = Path(__file__).resolve().parents[3]
RIG = str(ROOT / "models/test_rig_dc.yaml")
CYCLE = str(ROOT / "cycles/test_rig_sine.yaml")
RIG_4Q = str(ROOT / "models/test_rig_4q.yaml")  # every loss model on: the pump's map is read at the oil's state


def test_a_grid_over_the_oil_temperature_runs_and_the_viscous_losses_follow(caplog):
    with caplog.at_level("WARNING", logger="dcsim.sweep"):
        rows = dcsim.sweep(RIG_4Q, None, {"fluid.T": ["40 degC", "55 degC"]}, processes=1, progress=False,
                           t_end=0.5)
    assert [r["status"] for r in rows] == ["ok", "ok"]
    assert [r["fluid.T"] for r in rows] == pytest.approx([313.15, 328.15])
    assert all(r["rebuilt"] == "fluid.T" for r in rows)
    assert "fluid.T is structural" in caplog.text  # said once, not per point
    assert caplog.text.count("structural") == 1
    # the same run at each temperature as a Simulation with that value gives
    sim = Simulation(dcsim.load_model(RIG_4Q), {"fluid.T": "55 degC"}, None, t_end=0.5).solve()
    assert rows[1]["E_loss_J"] == pytest.approx(sim.ledger()["loss_total"], rel=1e-12)
    assert rows[0]["E_loss_J"] != rows[1]["E_loss_J"]


def test_a_sweep_over_a_simulation_keeps_its_values():
    base = Simulation(dcsim.load_model(RIG), {"load.m": "1.5 t"}, CYCLE, t_end=0.5)
    rows = dcsim.sweep(base, None, {"cyl.d_K": ["80 mm", "90 mm"]}, processes=1, progress=False)
    assert [r["status"] for r in rows] == ["ok", "ok"] and all("rebuilt" not in r for r in rows)
    ref = Simulation(dcsim.load_model(RIG), {"load.m": "1.5 t", "cyl.d_K": "90 mm"}, CYCLE, t_end=0.5).solve()
    assert rows[1]["E_loss_J"] == pytest.approx(ref.ledger()["loss_total"], rel=1e-12)
    assert base.parameters.changes == {"load.m": 1500.0}  # the base simulation is not changed by its points


def test_a_spec_file_may_vary_the_fluid(tmp_path):
    spec = {"model": RIG_4Q, "t_end": "0.5 s", "metrics": ["E_loss_J"],
            "parameters": {"fluid.T": {"values": ["40 degC", "55 degC"]}}}
    result = dcsim.sweep(spec, out=tmp_path / "fluid", processes=1, progress=False)
    assert [r["status"] for r in result] == ["ok", "ok"]
    losses = [float(r["E_loss_J"]) for r in result]
    assert np.all(np.isfinite(losses)) and losses[0] != losses[1]


@pytest.mark.skipif(__import__("dcsim.solve.compiled", fromlist=["compiler"]).compiler() is None,
                    reason="no C compiler")
def test_a_sweep_of_parameters_compiles_once(tmp_path, monkeypatch):
    """Non-structural values enter the compiled code as parameters: after the first point's compile, the points
    of a new process (the built-model cache emptied, as in a fresh worker) find every library in the cache."""
    from dcsim.simulation import _BUILT
    from dcsim.solve import compiled

    monkeypatch.setattr(compiled, "ALLOWED", True)
    monkeypatch.setenv("DCSIM_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setattr("dcsim.simulation._BUILT", type(_BUILT)())
    grid = {"load.m": ["800 kg", "1.2 t", "1.5 t"]}
    pos = compiled.log_position()
    rows = dcsim.sweep(RIG, CYCLE, grid, processes=1, progress=False, t_end=0.2, compile=True)
    first = compiled.log_since(pos)
    assert [r["status"] for r in rows] == ["ok"] * 3
    misses = [step for status, step, _ in first if status == "miss"]
    # one run's functions (the integrator, the output map), each compiled and linked at most once for all three
    # points (fewer when an earlier test of this process filled the same cache folder: the folder is a process fact)
    assert misses.count("compile") == misses.count("link") <= 2
    monkeypatch.setattr("dcsim.simulation._BUILT", type(_BUILT)())  # a new worker: nothing built in it yet
    pos = compiled.log_position()
    rows = dcsim.sweep(RIG, CYCLE, {"load.m": ["900 kg", "1.1 t"]}, processes=1, progress=False, t_end=0.2,
                       compile=True)
    again = compiled.log_since(pos)
    assert [r["status"] for r in rows] == ["ok"] * 2
    # nothing compiled: the integrator and the output map loaded whole (no code generated, no compiler called)
    assert [(s, step) for s, step, _ in again] == [("hit", "load")] * 2
