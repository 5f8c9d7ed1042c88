"""Physics of the load-sensing (LS) components on the two-actuator test circuit (models/ls_two_actuators.yaml):
the pump holds its margin over the highest load, the compensators make each actuator's flow load-independent,
the lighter actuator's compensator burns the pressure difference to the highest load, the energy ledger closes."""
import math

import numpy as np
import pytest

from dcsim.api import Model, load_model
from dcsim.components import LSNetwork, LSPump, Orifice, ShaftSpeed, SignalSource, Tank, Volume
from dcsim.core.component import System

BAR = 1e5
MARGIN = 20 * BAR
DP_COMP = 15 * BAR
A_A = math.pi / 4 * 0.063 ** 2  # both cylinders 63/36 mm
LIFT = (0.5, 4.5)  # s, the lifting phase of cycles/ls_two_lift.yaml
PLATEAUS = [(1.7, 3.4), (6.7, 7.9)]  # constant commanded velocity (lift, lowering)


@pytest.fixture(scope="module")
def ls():
    return load_model("models/ls_two_actuators.yaml").simulate()


def _window(sol, a, b):
    return (sol.t >= a) & (sol.t <= b)


def _moving(sol):
    return (np.abs(sol["ff_h.v_ref"]) > 0.01) | (np.abs(sol["ff_l.v_ref"]) > 0.01)


def _energy(sol, owner_path, role="loss", window=None):
    """Energy [J] of the power terms of one ledger entry (component path, or path.part), over the run or a window."""
    total = 0.0
    for pt, e in sol.energy_terms():
        if pt.where == owner_path and pt.role == role:
            if window is None:
                total += e[-1]
            else:
                i0, i1 = np.searchsorted(sol.t, window)
                total += e[min(i1, len(e) - 1)] - e[i0]
    return total


def test_margin_holds_20_bar_over_the_highest_load_while_moving(ls):
    margin = ls["pump.margin"]
    moving = _moving(ls) & (ls.t > 1.0)  # after the start transient (the pump leaves standby at 0.5 s)
    assert moving.sum() > 500
    dev = np.abs(margin[moving] - MARGIN)
    # within 2 bar while moving, except for the pump controller's (15 Hz) catch-up when the lowering heavy load
    # starts drawing make-up oil into its rod side (about 50 ms near t = 6.1 s, a dip of about 4 bar)
    assert np.mean(dev < 2 * BAR) > 0.97
    assert np.max(dev) < 5 * BAR
    for a, b in PLATEAUS:  # steady flow: the integral action holds it tightly
        w = _window(ls, a, b)
        assert np.max(np.abs(margin[w] - MARGIN)) < 0.5 * BAR
    # the LS signal is the heavy actuator's load pressure when lifting, so p_P = p_A,heavy + margin
    w = _window(ls, *PLATEAUS[0])
    assert np.allclose(ls["lsn.p_LS"][w], ls["cyl_h.pA"][w], atol=0.3 * BAR)
    assert np.allclose(ls["pump.p_P"][w], ls["cyl_h.pA"][w] + MARGIN, atol=0.6 * BAR)
    assert np.all(ls["pump.p_P"] < 230 * BAR + 3 * BAR)  # cut-off never exceeded, relief never needed


def test_actuator_flow_is_load_independent(ls):
    # the two load pressures differ by a factor of about 3, the velocities follow the commands all the same
    w = _window(ls, *PLATEAUS[0])
    assert np.mean(ls["cyl_h.pA"][w]) > 3 * np.mean(ls["cyl_l.pA"][w])
    for a, b in PLATEAUS:
        w = _window(ls, a, b)
        for side in ("h", "l"):
            v, v_ref = ls[f"load_{side}.v"][w], ls[f"ff_{side}.v_ref"][w]
            assert np.max(np.abs(v / v_ref - 1)) < 0.03, side
    # without compensation the light load would take most of the flow; with it, the flow ratio is commanded
    w = _window(ls, *PLATEAUS[0])
    ratio = np.mean(ls["sec_l.Q_A"][w]) / np.mean(ls["sec_h.Q_A"][w])
    assert ratio == pytest.approx(0.20 / 0.15, rel=0.02)
    # and the meter-in pressure drop sits at the compensator setting in both sections
    for side in ("h", "l"):
        assert np.allclose(ls[f"sec_{side}.dp_meter_in"][w], DP_COMP, atol=1.0 * BAR)


def test_light_compensator_burns_the_difference_to_the_highest_load(ls):
    w = _window(ls, *LIFT)
    t = ls.t[w]
    q_light = A_A * ls["load_l.v"][w]  # flow the light piston swallows
    # hand calculation: the compensator takes what the pump pressure (highest load + margin) has in excess of
    # the light load pressure and the meter-in drop
    dp_hand = ls["lsn.p_LS"][w] + MARGIN - ls["cyl_l.pA"][w] - DP_COMP
    e_hand = np.trapezoid(dp_hand * q_light, t)
    e_ledger = _energy(ls, "sec_l.compensator", window=LIFT)
    assert e_ledger == pytest.approx(e_hand, rel=0.03)
    assert e_hand > 10e3  # about 70 bar times 38 L/min for 3 s: the dominant loss of the lift
    # the heavy actuator's compensator only burns margin - setting (about 5 bar)
    e_heavy = _energy(ls, "sec_h.compensator", window=LIFT)
    assert e_heavy < 0.15 * e_ledger
    # the section's outputs are the same powers the ledger integrates
    assert np.trapezoid(ls["sec_l.P_compensator"][w], t) == pytest.approx(e_ledger, rel=1e-3)


def test_energy_ledger_closes_and_each_section_books_its_port_power(ls):
    led = ls.ledger()
    assert abs(led["closure_rel"]) < 5e-3
    for side in ("h", "l"):
        sec = f"sec_{side}"
        port_power = sum(ls[f"{sec}.{p}.p"] * ls[f"{sec}.{p}.Q"] for p in ("P", "T", "A", "B"))
        booked = ls[f"{sec}.P_compensator"] + ls[f"{sec}.P_meter_in"] + ls[f"{sec}.P_meter_out"]
        # equal up to the solver tolerance on the internal node P' (the identity is exact at a solved balance)
        assert np.max(np.abs(port_power - booked)) < 1e-4 * np.max(np.abs(port_power))
        for part in ("compensator", "meter_in", "meter_out"):
            assert led["losses_by_component"][f"{sec}.{part}"]["valves"] > 0


def test_ls_efficiency_is_well_below_one_and_throttling_dominates(ls):
    led = ls.ledger()
    assert "valves" in led["losses"]
    assert led["losses"]["valves"] > 0.8 * led["loss_total"]
    i0, i1 = np.searchsorted(ls.t, LIFT)
    rod = sum(_energy(ls, c, "out", LIFT) for c in ("cyl_h", "cyl_l"))
    shaft = _energy(ls, "shaft", "in", LIFT)
    lift_work = 9.81 * (3000 * (ls["load_h.x"][i1] - ls["load_h.x"][i0]) +
                        800 * (ls["load_l.x"][i1] - ls["load_l.x"][i0]))
    assert rod == pytest.approx(lift_work, rel=0.02)  # the rods deliver the potential energy gained
    eta = rod / shaft
    assert 0.2 < eta < 0.6
    assert led["out_total"] / led["in_total"] < 0.3  # lowering throttles the loads' energy away


def test_ls_network_passes_the_highest_of_its_inputs():
    s = System("net")
    s.add(LSNetwork("lsn", n=3, width=0.5 * BAR))
    for i, p in enumerate((80 * BAR, 120 * BAR, 30 * BAR), start=1):
        s.add(SignalSource(f"p{i}", s0=p))
        s.connect(f"p{i}.y", f"lsn.in{i}")
    s.add(Volume("v", V=1e-3, beta=1.4e9))  # a state, so that there is something to integrate
    sol = Model(s).simulate(t_end=0.01, dt=0.005, steady_start=False)
    assert sol["lsn.p_LS"][-1] == pytest.approx(120 * BAR, abs=0.01 * BAR)


def test_pump_pressure_cut_off_overrides_the_margin():
    s = System("cut")
    s.add(ShaftSpeed("shaft", n=188.5))
    s.add(LSPump("pump", V_max=45e-6 / (2 * math.pi), p_cut=150 * BAR))
    s.add(Tank("tank"))
    s.add(Orifice("load", A=3e-6))
    s.add(SignalSource("ls", s0=200 * BAR))  # a load pressure above the cut-off
    s.connect("shaft.flange", "pump.shaft")
    s.connect("pump.P", "load.A")
    s.connect("pump.S", "tank.A", "load.B")
    s.connect("ls.y", "pump.LS")
    sol = Model(s).simulate(t_end=1.0, dt=0.01, steady_start=True)
    assert sol["pump.p_P"][-1] == pytest.approx(150 * BAR, abs=2 * BAR)
    assert 0 < sol["pump.eps"][-1] < 1


def test_pump_loss_map_option_adds_pump_losses_and_keeps_closure():
    model = load_model("models/ls_two_actuators.yaml")
    model.set("pump.losses", "map")
    model.set("pump.loss_map", "data/pump_map_10cc.yaml")
    sol = model.simulate(t_end=3.0)
    led = sol.ledger()
    assert led["losses"]["pump"] > 0.05 * led["in_total"]
    assert abs(led["closure_rel"]) < 5e-3
    w = _window(sol, *PLATEAUS[0])
    assert np.max(np.abs(sol["pump.margin"][w] - MARGIN)) < 0.5 * BAR  # the controller covers the leakage
