"""DirectionalValve43 and LoadSensingValve43: the orifice law of each metering edge, the closed centre, the spool's
second-order response and its stroke limit, the sign conventions, the power balance and the load-sensing port."""
from __future__ import annotations

import math

import numpy as np
import pytest

from dcsim.api import Model
from dcsim.components import DirectionalValve43, LoadSensingValve43, PressureSource, SignalSource, Volume
from dcsim.core.component import System
from dcsim.cycles.cycle import Cycle
from dcsim.cycles.signals import Table

P_P, P_A, P_B, P_T = 100e5, 60e5, 30e5, 1e5
CQ, D, RHO = 0.67, 0.01, 890.0  # Hopsan's Hydraulic43Valve defaults, the oil of its test models


def _bench(x_cmd, valve=DirectionalValve43, pressures=(P_P, P_A, P_B, P_T), **params):
    """The valve between four ideal pressure sources, the spool commanded to the constant x_cmd."""
    s = System("bench")
    s.add(valve("v", rho=RHO, actuation="parameter", x_ref=x_cmd, x0=x_cmd, **params))
    _sources(s, pressures)
    return Model(s)


def _sources(s, pressures=(P_P, P_A, P_B, P_T)):
    """Ideal pressure sources on the valve v's ports P, A, B, T."""
    for port, p in zip("PABT", pressures):
        s.add(PressureSource(f"src{port}", p=p))
        s.connect(f"src{port}.A", f"v.{port}")


def _steady(model, t_end=0.01):
    sol = model.simulate(Cycle("c", t_end, 1e-3, signals={}), steady_start=True)
    return {key: float(sol[key][-1]) for key in ("v.Q_PA", "v.Q_PB", "v.Q_AT", "v.Q_BT", "v.P.Q", "v.A.Q", "v.B.Q",
                                                  "v.T.Q", "v.xv")}


def _orifice(opening, dp):
    """Q = Cq pi d x sqrt(2 dp / rho): the turbulent law of one edge opened by x over the full circumference."""
    return CQ * math.pi * D * opening * math.sqrt(2 * dp / RHO)


@pytest.mark.parametrize("x", [2e-3, -2e-3])
def test_each_open_edge_follows_the_orifice_equation_and_the_others_are_shut(x):
    lap = 1e-5  # a positive overlap on every edge: an edge on the wrong side is shut, an open one opened by |x| - lap
    q = _steady(_bench(x, x_PA=lap, x_PB=lap, x_AT=lap, x_BT=lap))
    assert q["v.xv"] == pytest.approx(x, rel=1e-9)
    if x > 0:  # P -> A and B -> T
        assert q["v.Q_PA"] == pytest.approx(_orifice(x - lap, P_P - P_A), rel=1e-4)
        assert q["v.Q_BT"] == pytest.approx(_orifice(x - lap, P_B - P_T), rel=1e-4)
        shut = (q["v.Q_PB"], q["v.Q_AT"])
    else:  # P -> B and A -> T
        assert q["v.Q_PB"] == pytest.approx(_orifice(-x - lap, P_P - P_B), rel=1e-4)
        assert q["v.Q_AT"] == pytest.approx(_orifice(-x - lap, P_A - P_T), rel=1e-4)
        shut = (q["v.Q_PA"], q["v.Q_BT"])
    assert max(map(abs, shut)) < 1e-12 * q["v.P.Q"]


def test_sign_conventions_flow_enters_at_p_and_leaves_at_the_fed_port_and_at_t():
    q = _steady(_bench(2e-3))
    assert q["v.P.Q"] > 0 and q["v.A.Q"] < 0 and q["v.T.Q"] < 0 and q["v.B.Q"] > 0  # into P and B, out of A and T
    assert q["v.P.Q"] == pytest.approx(q["v.Q_PA"] + q["v.Q_PB"], rel=1e-12)
    assert -q["v.A.Q"] == pytest.approx(q["v.Q_PA"] - q["v.Q_AT"], rel=1e-12)


def test_closed_centre_passes_no_flow_and_an_underlap_leaks_through_its_gap():
    lap = 1e-4
    q = _steady(_bench(0.0, x_PA=lap, x_PB=lap, x_AT=lap, x_BT=lap))
    assert max(abs(q[k]) for k in ("v.P.Q", "v.A.Q", "v.B.Q", "v.T.Q")) < 1e-15
    gap = 1e-6  # Hopsan's default: every edge underlapped by 1 um, open by 1 um at centre
    q = _steady(_bench(0.0))
    assert q["v.Q_PA"] == pytest.approx(_orifice(gap, P_P - P_A), rel=1e-3)
    assert q["v.Q_AT"] == pytest.approx(_orifice(gap, P_A - P_T), rel=1e-3)


def test_no_storage_and_port_power_is_the_throttling_of_the_edges():
    q = _steady(_bench(1.5e-3, x_PA=-2e-5, x_AT=-2e-5))  # underlaps: all four edges pass flow
    assert q["v.P.Q"] + q["v.A.Q"] + q["v.B.Q"] + q["v.T.Q"] == pytest.approx(0.0, abs=1e-15)
    port_power = P_P * q["v.P.Q"] + P_A * q["v.A.Q"] + P_B * q["v.B.Q"] + P_T * q["v.T.Q"]
    throttling = (q["v.Q_PA"] * (P_P - P_A) + q["v.Q_PB"] * (P_P - P_B) + q["v.Q_AT"] * (P_A - P_T)
                  + q["v.Q_BT"] * (P_B - P_T))
    assert port_power == pytest.approx(throttling, rel=1e-9) and throttling > 0


def _step_response(delta_h, x_cmd, t_end=0.15, dt=2e-4, **params):
    """The spool from rest at 0 with the constant command x_cmd from t = 0 (a step)."""
    s = System("step")
    s.add(DirectionalValve43("v", rho=RHO, actuation="input", delta_h=delta_h, omega_h=100.0, **params))
    _sources(s)
    sol = Model(s).simulate(Cycle("c", t_end, dt, signals={"v.x_ref": Table([0, t_end], [x_cmd, x_cmd])}),
                                 steady_start=False)
    return np.asarray(sol.t), np.asarray(sol["v.xv"])


def test_spool_step_response_is_the_analytic_second_order_response():
    delta, omega, X = 0.4, 100.0, 2e-3
    t, xv = _step_response(delta, X)
    omega_d = omega * math.sqrt(1 - delta ** 2)
    exact = X * (1 - np.exp(-delta * omega * t) * (np.cos(omega_d * t) + delta / math.sqrt(1 - delta ** 2)
                                                     * np.sin(omega_d * t)))
    assert np.max(np.abs(xv - exact)) < 1e-3 * X
    overshoot = xv.max() / X - 1
    assert overshoot == pytest.approx(math.exp(-math.pi * delta / math.sqrt(1 - delta ** 2)), rel=1e-2)  # 25.4 %


def test_the_stroke_ends_at_x_vmax_even_for_a_command_beyond_it_and_an_underdamped_spool():
    x_vmax = 0.01
    t, xv = _step_response(0.2, 2 * x_vmax, x_vmax=x_vmax)
    # unlimited, the spool would go to 2 x_vmax and overshoot that by 53 %: it stops at the end instead
    assert xv.max() < 1.05 * x_vmax
    assert xv[-1] == pytest.approx(x_vmax, rel=1e-4)
    q = _steady(_bench(2 * x_vmax, x_vmax=x_vmax))  # the flow of a command beyond the stroke is the full opening's
    assert q["v.Q_PA"] == pytest.approx(_orifice(x_vmax + 1e-6, P_P - P_A), rel=1e-4)


@pytest.mark.parametrize("x, p_fed", [(2e-3, P_A), (-2e-3, P_B)])
def test_load_sensing_port_carries_the_pressure_of_the_fed_work_port(x, p_fed):
    s = System("ls")
    s.add(LoadSensingValve43("v", rho=RHO, actuation="parameter", x_ref=x, x0=x))
    _sources(s)
    s.add(Volume("ls_line", V=1e-3, beta=1e9, p0=P_T))  # the LS line of Hopsan's test model
    s.connect("v.LS", "ls_line.A")
    # from rest: the line fills from the tank pressure
    sol = Model(s).simulate(Cycle("c", 1.0, 1e-2, signals={}), steady_start=False)
    assert float(sol["v.p_load"][-1]) == pytest.approx(p_fed, rel=1e-9)
    assert float(sol["ls_line.p"][-1]) == pytest.approx(p_fed, rel=1e-6)
    # the pilot flow leaves the fed work port: the valve's four main ports lose what LS delivers
    q_ls = np.asarray(sol["v.Q_LS"])
    main = sum(np.asarray(sol[f"v.{p}.Q"]) for p in "PABT")
    assert main == pytest.approx(q_ls, rel=1e-9, abs=1e-15) and q_ls[0] > 0


def test_load_sensing_signal_port_is_the_same_pressure_without_flow():
    s = System("ls")
    s.add(LoadSensingValve43("v", rho=RHO, actuation="parameter", x_ref=-2e-3, x0=-2e-3, ls_port="signal"))
    _sources(s)
    sol = Model(s).simulate(Cycle("c", 0.01, 1e-3, signals={}), steady_start=True)
    assert float(sol["v.p_load"][-1]) == pytest.approx(P_B, rel=1e-9)


def test_a_signal_command_moves_the_spool_as_the_same_parameter_command_does():
    s = System("sig")
    s.add(DirectionalValve43("v", rho=RHO, actuation="signal", x_ref=1e-3))
    s.add(SignalSource("ctrl", s0=-3e-3))  # the command adds to x_ref: -2 mm
    s.connect("ctrl.y", "v.cmd")
    _sources(s)
    sol = Model(s).simulate(Cycle("c", 0.01, 1e-3, signals={}), steady_start=True)
    q = _steady(_bench(-2e-3))
    assert float(sol["v.xv"][-1]) == pytest.approx(-2e-3, rel=1e-9)
    assert float(sol["v.Q_PB"][-1]) == pytest.approx(q["v.Q_PB"], rel=1e-9)
