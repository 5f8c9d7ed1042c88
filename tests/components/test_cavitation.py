"""Cavitation (issue 12, point 6): no oil volume falls below the vapour pressure, and the books still close."""
from __future__ import annotations

import numpy as np
import pytest

from dcsim.api import Model
from dcsim.components import FlowSource, Volume
from dcsim.components.fluid import P_ATM, P_VAP, bulk_modulus_entrained_air
from dcsim.core.component import System
from dcsim.solve.cavitation import cavitation_report

BETA = 1.4e9


def drained_volume(Q=-1e-3 / 60, V=0.5e-3, p0=10e5, t_end=2.0):
    """A closed 0.5 L volume at 10 bar drained by 1 L/min: the liquid alone reaches vapour pressure after
    V (p0 + p_atm) / (beta |Q|) = 24 ms; then a cavity grows by 1 L/min while the pressure stays at p_vap."""
    s = System("drained")
    s.add(Volume("vol", V=V, beta=BETA, p0=p0))
    s.add(FlowSource("src", Q0=Q))
    s.connect("vol.A", "src.A")
    return Model(s).simulate(t_end=t_end, dt=1e-3, steady_start=False)


def test_a_drained_volume_stops_at_vapour_pressure_and_the_ledger_closes():
    sol = drained_volume()
    p_abs = sol["vol.p"] + P_ATM
    assert p_abs.min() > P_VAP - 20.0  # never below the vapour pressure (to the solver's 10 Pa on a pressure)
    assert p_abs[-1] == pytest.approx(P_VAP, abs=20.0)  # and it settles there: a 33 ml cavity, not -1e5 bar
    # the liquid alone would have gone to p0 + beta Q t / V = -920 bar
    assert 10e5 + BETA * (-1e-3 / 60) * 2.0 / 0.5e-3 < -900e5
    led = sol.ledger()
    assert abs(led["residual"]) < 1e-6 * max(abs(led["stored"]), 1.0)
    # no work at negative absolute pressure: the source takes p Q out, and p >= p_vap - p_atm throughout
    assert np.all(sol["src.A.p"] + P_ATM > P_VAP - 20.0)
    rep = cavitation_report(sol)
    assert rep["occurred"] and rep["where"] == "vol.p"
    # onset when the liquid has expanded to 0.1 bar absolute: V (p0 + p_atm - 0.1 bar) / (beta |Q|) = 23.6 ms
    assert rep["t_first_s"] == pytest.approx(0.5e-3 * (10e5 + P_ATM - 0.1e5) / (BETA * 1e-3 / 60), abs=1.5e-3)
    assert rep["p_min_abs_bar"] == pytest.approx(P_VAP / 1e5, abs=2e-4)


def test_no_cavitation_reported_above_onset():
    rep = cavitation_report(drained_volume(Q=-1e-3 / 60, p0=10e5, t_end=0.01))  # 10 -> ~6 bar only
    assert not rep["occurred"] and rep["t_first_s"] is None and rep["p_min_abs_bar"] > 5.0


def test_nuclei_leave_the_stiffness_above_one_bar_alone_and_vanish_at_vapour_pressure():
    p = np.array([0.0, 20e5, 200e5])  # gauge
    beta = bulk_modulus_entrained_air(p, BETA, 1e-7)
    assert np.all(beta / BETA > 0.998)
    near = bulk_modulus_entrained_air(P_VAP - P_ATM + np.array([1e3, 1e2, 10.0]), BETA, 1e-7)
    # p_g^2 / (x p_atm) while the bubbles are small, then n p_g: zero at the vapour pressure
    assert np.all(np.diff(near) < 0) and near[-1] < 1e-5 * BETA
