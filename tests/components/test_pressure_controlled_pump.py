"""PressureControlledPump: the regulator's steady droop, its flow and stroke-rate limits, and the power balance."""
from __future__ import annotations

import numpy as np
import pytest

from dcsim.api import Model
from dcsim.components import LaminarOrifice, PressureControlledPump, PressureSource, Volume
from dcsim.core.component import System
from dcsim.cycles.cycle import Cycle
from dcsim.cycles.signals import Table

K_C, C_L, R_P, DP_REF, P_T = 1e-11, 1e-12, 1e9, 1e6, 1e5
Q_MAX, P_NOM, T_UP = 1.25e-3, 7e6, 0.15


def _circuit(K_c=K_C, **pump):
    """Pump from a tank into a 1 L volume drained by a laminar orifice; the reference port on a set pressure."""
    s = System("pcp")
    s.add(PressureSource("tank", p=P_T))
    s.add(PressureSource("drain", p=P_T))
    s.add(PressureSource("ref", p=0.0, actuation="input"))
    s.add(PressureControlledPump("pump", dp_ref=DP_REF, r_p=R_P, C_l=C_L, Q_max=Q_MAX, p_nom=P_NOM, t_up=T_UP,
                                 **pump))
    s.add(Volume("vol", V=1e-3, beta=1e9, p0=P_T))
    s.add(LaminarOrifice("orf", K_c=K_c))
    s.connect("tank.A", "pump.A")
    s.connect("ref.A", "pump.X")
    s.connect("pump.B", "vol.A", "orf.A")
    s.connect("orf.B", "drain.A")
    return Model(s)


def _steady_pressure(p_ref, K_c=K_C):
    """r_p q = p_ref + dp_ref - p and q = (K_c + C_l) (p - p_T): the regulator's droop against the load."""
    g = K_c + C_L
    return (p_ref + DP_REF + R_P * g * P_T) / (1 + R_P * g)


def test_steady_delivery_pressure_is_the_reference_plus_margin_less_the_droop():
    sol = _circuit().simulate(Cycle("c", 0.05, 1e-3, signals={"ref.p": Table([0, 1], [1e7, 1e7])}),
                              steady_start=True)
    p = float(sol["pump.B.p"][-1])
    assert p == pytest.approx(_steady_pressure(1e7), rel=1e-6)  # 108.814 bar
    q = float(sol["pump.q"][-1])
    assert q == pytest.approx((1e7 + DP_REF - p) / R_P, rel=1e-6)
    assert float(sol["pump.Q"][-1]) == pytest.approx(K_C * (p - P_T), rel=1e-6)  # delivered = drained


def test_a_reference_step_is_followed_at_no_more_than_the_stroke_rate_and_within_the_maximum_flow():
    step = Table([0, 0.01, 0.011], [0, 0, 2e7])
    sol = _circuit(K_c=1e-9).simulate(Cycle("c", 0.4, 1e-4, signals={"ref.p": step}), steady_start=True)
    t, q, p = np.asarray(sol.t), np.asarray(sol["pump.q"]), np.asarray(sol["pump.B.p"])
    assert q.max() <= Q_MAX * 1.001 and q.max() > 0.9 * Q_MAX  # the step saturates the pump at its stop
    y = np.asarray(sol["pump.y"])  # the regulator's state, y = gain q, gain = l_p sqrt(p_nom / p) + r_p tau_v
    gain = 7e7 * np.sqrt(P_NOM / p) + R_P * 1e-3
    assert y / gain == pytest.approx(q, rel=1e-9)
    dy = np.diff(y) / np.diff(t)
    v_up = gain[1:] * Q_MAX * np.sqrt(np.abs(p[1:] - P_T) / (P_NOM * T_UP))  # the stroke-rate limit on y
    assert (dy <= 1.01 * v_up).all()
    assert (dy > 0.95 * v_up).any()  # the limit is reached, not just respected
    # the open orifice takes more than the pump can give: it strokes towards its stop, the pressure below what the
    # stop's flow makes in the orifice (13.5 bar), far from the 211 bar asked
    assert q[-1] > 0.9 * Q_MAX and p.max() < P_T + Q_MAX / (1e-9 + C_L)


def test_shaft_power_is_the_delivered_power_plus_the_leakage():
    sol = _circuit().simulate(Cycle("c", 0.05, 1e-3, signals={"ref.p": Table([0, 1], [5e6, 5e6])}),
                              steady_start=True)
    p_b, p_a = float(sol["pump.B.p"][-1]), float(sol["pump.A.p"][-1])
    q, Q = float(sol["pump.q"][-1]), float(sol["pump.Q"][-1])
    assert q * (p_b - p_a) == pytest.approx(Q * (p_b - p_a) + C_L * (p_b - p_a) ** 2, rel=1e-9)
    assert Q < q and Q > 0  # the leakage returns part of the ideal flow to the suction side
