"""DisplacementMachine and LaminarOrifice: ideal flow, cross-port leakage, torque, sign and the power balance."""
from __future__ import annotations

import math

import pytest

from dcsim.api import Model
from dcsim.components import DisplacementMachine, LaminarOrifice, PressureSource, ShaftSpeed, Volume
from dcsim.core.component import System
from dcsim.cycles.cycle import Cycle
from dcsim.cycles.signals import Table

D = 5e-5  # m3/rev
K_C = 3e-10  # m3/(s Pa)


def _pump_on_orifice(omega=10.0, eps=1.0, G_L=0.0, p_in=1e5):
    """Machine sucking at A from a source at p_in, delivering at B into a volume drained by a laminar orifice
    back to p_in: at steady state the flow through the orifice equals the machine's flow."""
    s = System("dm")
    s.add(ShaftSpeed("shaft", n=10.0, speed="input"))  # an input: the speed may be negative
    s.add(DisplacementMachine("m", D=D, eps0=eps, G_L=G_L))
    s.add(PressureSource("src", p=p_in))
    s.add(PressureSource("ret", p=p_in))
    s.add(Volume("vol", V=1e-3, beta=1e9, p0=p_in))
    s.add(LaminarOrifice("orf", K_c=K_C))
    s.connect("shaft.flange", "m.shaft")
    s.connect("src.A", "m.A")
    s.connect("m.B", "vol.A", "orf.A")
    s.connect("orf.B", "ret.A")
    sol = Model(s).simulate(Cycle("c", 0.05, 1e-3, signals={"shaft.n_in": Table([0, 1], [omega, omega])}),
                            steady_start=True)
    return {k: float(sol[k][-1]) for k in ("m.A.Q", "m.B.p", "m.M", "orf.Q", "shaft.M")}


def test_ideal_flow_sets_the_delivery_pressure_and_the_torque():
    r = _pump_on_orifice(omega=10.0, eps=0.5)
    q = 0.5 * D / (2 * math.pi) * 10.0  # 3.98e-5 m3/s
    assert r["m.A.Q"] == pytest.approx(q, rel=1e-6)  # oil enters at A
    assert r["orf.Q"] == pytest.approx(q, rel=1e-6)
    dp = q / K_C  # 1.33 bar above the inlet
    assert r["m.B.p"] - 1e5 == pytest.approx(dp, rel=1e-6)
    assert r["m.M"] == pytest.approx(0.5 * D / (2 * math.pi) * dp, rel=1e-6)  # pumping loads the shaft
    assert r["shaft.M"] == pytest.approx(r["m.M"], rel=1e-9)


def test_reversed_speed_reverses_the_flow_and_the_sign_of_eps_does_too():
    fwd = _pump_on_orifice(omega=10.0, eps=0.5)
    assert _pump_on_orifice(omega=-10.0, eps=0.5)["m.A.Q"] == pytest.approx(-fwd["m.A.Q"], rel=1e-6)
    assert _pump_on_orifice(omega=10.0, eps=-0.5)["m.A.Q"] == pytest.approx(-fwd["m.A.Q"], rel=1e-6)


def _between(p_a, p_b, omega, G_L):
    """Machine between a source at p_a (port A) and a stiff source at p_b on a volume (port B); steady state."""
    s = System("between")
    s.add(ShaftSpeed("shaft", n=omega))
    s.add(DisplacementMachine("m", D=D, G_L=G_L))
    s.add(PressureSource("a", p=p_a))
    s.add(PressureSource("b", p=p_b, internal="conductance", G_int=1e-5))
    s.add(Volume("vol", V=1e-4, beta=1e9, p0=p_b))  # the node's state
    s.connect("shaft.flange", "m.shaft")
    s.connect("a.A", "m.A")
    s.connect("m.B", "vol.A", "b.A")
    sol = Model(s).simulate(t_end=0.01, dt=1e-3, steady_start=True)
    return {k: float(sol[k][-1]) for k in ("m.A.Q", "m.Q_B_out", "m.B.p", "m.M")}


def test_cross_port_leakage_is_laminar_from_high_to_low_and_closes_the_power_balance():
    r = _between(100e5, 0.0, 0.0, 1e-11)  # at standstill the machine is a laminar gap
    assert r["m.A.Q"] == pytest.approx(1e-11 * (100e5 - r["m.B.p"]), rel=1e-9)
    assert r["m.A.Q"] == pytest.approx(1e-4, rel=1e-4)
    r = _between(0.0, 20e5, 150.0, 1e-11)  # pumping from 0 into 20 bar, the leak runs back from B to A
    dp = r["m.B.p"]
    q_ideal = D / (2 * math.pi) * 150.0
    q_leak = 1e-11 * dp
    assert r["m.Q_B_out"] == pytest.approx(q_ideal - q_leak, rel=1e-9)
    # shaft power = hydraulic power delivered + leakage heat
    assert r["m.M"] * 150.0 == pytest.approx(dp * r["m.Q_B_out"] + q_leak * dp, rel=1e-9)


def test_displacement_input_is_limited_to_full_displacement():
    s = System("clip")
    s.add(ShaftSpeed("shaft", n=10.0))
    s.add(DisplacementMachine("m", D=D, eps0=0.0, displacement="input"))
    s.add(PressureSource("a", p=0.0))
    s.add(PressureSource("b", p=0.0, internal="conductance", G_int=1e-5))
    s.add(Volume("vol", V=1e-4, beta=1e9, p0=0.0))
    s.connect("shaft.flange", "m.shaft")
    s.connect("a.A", "m.A")
    s.connect("m.B", "vol.A", "b.A")
    sol = Model(s).simulate(Cycle("c", 1.0, 0.01, signals={"m.eps": Table([0, 1], [0.5, 2.0])}),
                            steady_start=True)
    assert float(sol["m.eps_eff"][0]) == pytest.approx(0.5, abs=1e-6)
    assert float(sol["m.eps_eff"][-1]) == pytest.approx(1.0, abs=1e-6)  # 2.0 asked, full displacement given
