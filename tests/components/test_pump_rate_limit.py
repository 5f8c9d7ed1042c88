"""ServoPump displacement 'rate_limited': a large command step becomes a ramp at eps_rate_max, a small one stays the
first-order lag of bandwidth f_bw (issue 15: the swash rate limit as a free form of swash_lag)."""
from __future__ import annotations

import math

import numpy as np

from dcsim.api import Model
from dcsim.components import PressureSource, ServoPump, ShaftSpeed, SignalSource
from dcsim.core.component import System
from dcsim.cycles.cycle import Cycle
from dcsim.cycles.signals import Table

F_BW, RATE = 20.0, 4.0  # Hz, 1/s


def pump_on_a_step(step, displacement="rate_limited"):
    s = System("rate_limit")
    s.add(ShaftSpeed("shaft", n=150.0))
    s.add(ServoPump("pump", V_max=28e-6 / (2 * math.pi), f_bw=F_BW, eps_rate_max=RATE, displacement=displacement,
                    eps_width=1e-6))
    s.add(PressureSource("pa", p=20e5))
    s.add(PressureSource("pb", p=20e5))
    s.add(SignalSource("cmd"))
    s.connect("shaft.flange", "pump.shaft")
    s.connect("pump.A", "pa.A")
    s.connect("pump.B", "pb.A")
    s.connect("cmd.y", "pump.eps_cmd")
    cyc = Cycle("step", 0.6, 1e-3, signals={"cmd.s": Table([0, 0.1 - 1e-6, 0.1], [0, 0, step])})
    sol = Model(s).simulate(cyc, steady_start=False, rtol=1e-8, atol=1e-8)
    return np.asarray(sol.t), np.asarray(sol["pump.eps"])


def test_a_large_step_is_a_ramp_at_the_rate_limit():
    t, eps = pump_on_a_step(0.8)
    mid = (eps > 0.1) & (eps < 0.5)  # far from the target: the first-order rate 2 pi f (0.8 - eps) > RATE
    slope = np.polyfit(t[mid], eps[mid], 1)[0]
    assert abs(slope / RATE - 1) < 0.01
    # it arrives later than the unlimited lag would (3 time constants: 24 ms after the step) but arrives
    assert np.interp(0.1 + 3 / (2 * math.pi * F_BW), t, eps) < 0.2
    assert abs(eps[-1] - 0.8) < 1e-3


def test_a_small_step_is_the_first_order_lag():
    step = 0.02  # largest first-order rate 2 pi 20 Hz * 0.02 = 2.5 1/s, below the limit
    t, eps = pump_on_a_step(step)
    after = t > 0.105  # the input step is drawn over one 1 ms output step: compared once it has passed
    exact = step * (1 - np.exp(-2 * math.pi * F_BW * (t[after] - 0.1)))
    assert np.max(np.abs(eps[after] - exact)) < 0.05 * step
    t1, eps1 = pump_on_a_step(step, displacement="first_order")
    assert np.max(np.abs(eps - eps1)) < 1e-3 * step  # the limit does not act
