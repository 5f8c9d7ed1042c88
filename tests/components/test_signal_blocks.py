"""SignalGain, SignalSum, SignalIntegrator: a PI law built from them equals the PI law written out."""
from __future__ import annotations

import numpy as np
import pytest

from dcsim.api import Model
from dcsim.components import SignalGain, SignalIntegrator, SignalSource, SignalSum
from dcsim.core.component import System
from dcsim.cycles.cycle import Cycle
from dcsim.cycles.signals import Table

K_P, K_I = 2.0, 5.0


def _pi_of_a_ramp(t_end=1.0):
    """error = ref - meas with ref a ramp 0 -> 1 over 1 s and meas constant 0.25; out = K_P e + K_I int(e)."""
    s = System("pi")
    s.add(SignalSource("ref"))
    s.add(SignalSource("meas", s0=0.25))
    s.add(SignalSum("error"))  # defaults: u1 - u2
    s.add(SignalGain("gain_p", k=K_P))
    s.add(SignalIntegrator("integrator", y0=0.1))
    s.add(SignalGain("gain_i", k=K_I))
    s.add(SignalSum("add", k1=1.0, k2=1.0))
    s.connect("ref.y", "error.u1")
    s.connect("meas.y", "error.u2")
    s.connect("error.y", "gain_p.u", "integrator.u")
    s.connect("integrator.y", "gain_i.u")
    s.connect("gain_p.y", "add.u1")
    s.connect("gain_i.y", "add.u2")
    cycle = Cycle("c", t_end, 0.01, signals={"ref.s": Table([0.0, 1.0], [0.0, 1.0])})
    return Model(s).simulate(cycle, steady_start=False, rtol=1e-8, atol=1e-8)


def test_integrator_of_a_ramp_error_is_the_analytic_parabola():
    sol = _pi_of_a_ramp()
    t = np.asarray(sol.t)
    integral = 0.1 + 0.5 * t ** 2 - 0.25 * t  # y0 + int_0^t (tau - 0.25) dtau
    assert np.asarray(sol["integrator.y"]) == pytest.approx(integral, abs=1e-7)


def test_pi_output_is_gain_times_error_plus_gain_times_integral():
    sol = _pi_of_a_ramp()
    t = np.asarray(sol.t)
    error = t - 0.25
    expected = K_P * error + K_I * (0.1 + 0.5 * t ** 2 - 0.25 * t)
    assert np.asarray(sol["add.value"]) == pytest.approx(expected, abs=1e-6)
    assert np.asarray(sol["error.value"]) == pytest.approx(error, abs=1e-9)
    # the error crosses zero where the ramp passes the measurement, and the integral is smallest there
    i_min = int(np.argmin(np.asarray(sol["integrator.y"])))
    assert t[i_min] == pytest.approx(0.25, abs=0.011)
