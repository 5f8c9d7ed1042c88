"""Tearing a model: a part of it driven by what the rest did at the cut reproduces the whole model's run."""
import numpy as np
import pytest

from dcsim.api import Model, load_model
from dcsim.core.component import ModelError
from dcsim.core.tearing import cuts, record, subsystem

SOURCE = ["acc", "cp", "rv_lp"]  # the sizing rig's low-pressure source


@pytest.fixture(scope="module")
def rig():
    model = load_model("models/sizing_rig.yaml")
    return model, model.simulate()


def test_cuts_impose_the_flow_at_the_line_and_the_potential_elsewhere(rig):
    model, _ = rig
    found = {tuple(c.inside): c for c in cuts(model.system, SOURCE, ["acc.A"])}
    line = found[("cp.P", "rv_lp.A", "acc.A")]
    assert line.imposed == "through" and set(line.outside) == {"cv_a.A", "cv_b.A", "rv_a.B", "rv_b.B"}
    assert found[("cp.S", "rv_lp.B")].imposed == "across"  # the tank holds its pressure
    assert found[("cp.shaft",)].imposed == "across"  # the shaft holds its speed
    assert len(found) == 3


def test_the_recorded_flow_closes_the_mass_balance_of_the_line(rig):
    model, sol = rig
    cut_list = cuts(model.system, SOURCE, ["acc.A"])
    rec = record(sol, cut_list, model.system)
    line = next(c for c in cut_list if c.imposed == "through")
    # the node's balance leaves for the accumulator what neither the rest nor the pump and relief take; the gas
    # volume, computed by the accumulator from its pressure, must shrink by exactly that: dV_gas/dt = -Q_acc
    q_acc = -(rec[f"{line.name}.Q"] + sol["cp.P.Q"] + sol["rv_lp.A.Q"])
    dV = np.gradient(sol["acc.V_gas"], sol.t)
    assert np.max(np.abs(-dV - q_acc)) < 0.02 * np.max(np.abs(q_acc))


def test_the_torn_source_replays_the_line_pressure_of_the_whole_rig(rig):
    model, sol = rig
    cut_list = cuts(model.system, SOURCE, ["acc.A"])
    torn = Model(subsystem(model.system, SOURCE, cut_list), "torn")
    assert torn.dae.x_names == ["acc.p"]  # the source only: one state instead of the rig's
    assert len(model.dae.x_names) > 5
    rec = record(sol, cut_list, model.system)
    t = sol.t
    inputs = lambda tt: {k: np.interp(tt, t, v) for k, v in rec.items()}  # noqa: E731
    replay = torn.simulator.run(float(t[-1]), float(t[1] - t[0]), inputs, None, False,
                                x0={"acc.p": float(sol["acc.p"][0])})
    p, p_ref = replay["acc.p"], sol["acc.p"]
    assert np.ptp(p_ref) > 5e5  # the line really swings
    assert np.max(np.abs(p - p_ref)) < 0.005 * np.ptp(p_ref)
    # the copies keep the parameters and the design marks of the originals
    assert torn.get("cp.V") == model.get("cp.V")
    assert torn.system["acc"].design == model.system["acc"].design


def test_tearing_errors_name_what_is_wrong(rig):
    model, _ = rig
    with pytest.raises(ModelError, match="no component 'accu'.*did you mean 'acc'"):
        cuts(model.system, ["accu"], [])
    with pytest.raises(ModelError, match="'cp.X' is not a port of the members"):
        cuts(model.system, SOURCE, ["cp.X"])


def test_a_composite_member_must_be_listed_by_its_parts():
    model = load_model("models/excavator.yaml", system="dc")
    model.dae  # noqa: B018 - build
    with pytest.raises(ModelError, match="'boom_left_unit' is a composite: list its parts"):
        cuts(model.system, ["boom_left_unit"], [])
