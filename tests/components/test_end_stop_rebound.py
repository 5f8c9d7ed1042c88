"""End stops: the rebound of a load driven into a stop follows the stop's coefficient of restitution (issue 18).

A 1 t load moving horizontally at 0.59 m/s hits the extended end of a cylinder whose chambers are vented to the
tank through wide orifices (the oil barely brakes it). A linear spring-damper contact of damping ratio zeta
returns it with e = exp(-pi zeta / sqrt(1 - zeta^2)); the softplus onset of the smooth stop leaves a small rebound
even when overdamped (the cylinder's docstring lists e against zeta_stop).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from dcsim.api import Model
from dcsim.components import DifferentialCylinder, Mass, Orifice, Tank
from dcsim.core.component import System

V_IN, M, STROKE = 0.59, 1000.0, 0.5


def _rebound(**stop) -> float:
    s = System("stop")
    s.add(DifferentialCylinder("cyl", d_K=0.08, d_R=0.056, stroke=STROKE, beta=1.4e9, pA0=0.0, pB0=0.0,
                               end_stops="smooth", **stop))
    s.add(Mass("m", m=M, g_x=0.0, x0=STROKE - 0.03, v0=V_IN))
    s.add(Tank("tank"))
    s.add(Orifice("vent_a", A=5e-4))
    s.add(Orifice("vent_b", A=5e-4))
    s.connect("cyl.A", "vent_a.A")
    s.connect("cyl.B", "vent_b.A")
    s.connect("vent_a.B", "vent_b.B", "tank.A")
    s.connect("cyl.rod", "m.flange")
    sol = Model(s).simulate(t_end=0.12, dt=2e-4, steady_start=False, rtol=1e-6, atol=1e-6)
    v, x = sol["m.v"], sol["m.x"]
    hit = np.argmax(x > STROKE - 1e-3)  # just before contact
    v_hit = v[hit]
    assert v_hit > 0.95 * V_IN  # the vents barely brake it on the way
    return -v[hit:].min() / v_hit  # the largest speed back, as a fraction of the impact speed


def test_default_stop_is_near_inelastic():
    assert _rebound() < 0.05  # default zeta_stop = 2 (the cylinder's docstring: e = 0.03)


def test_lightly_damped_stop_follows_the_linear_contact():
    """Lightly damped, the contact is nearly the linear spring-damper: e = exp(-pi zeta / sqrt(1 - zeta^2))."""
    zeta = 0.1
    e_linear = math.exp(-math.pi * zeta / math.sqrt(1 - zeta ** 2))
    assert _rebound(zeta_stop=zeta, m_stop=M) == pytest.approx(e_linear, rel=0.06)
    assert _rebound(zeta_stop=0.0, m_stop=M) > 0.99  # undamped: elastic (the vents take a little)


def test_rebound_falls_with_the_damping_ratio():
    e = [_rebound(zeta_stop=z, m_stop=M) for z in (0.3, 1.0, 4.0)]
    assert e[0] > e[1] > e[2] and e[2] < 0.015


def test_the_former_damping_coefficient_bounces():
    """stop_damping: coefficient with d_stop = 1e6 N s/m (zeta 0.5 for 1 t): a quarter of the speed comes back."""
    assert 0.15 < _rebound(stop_damping="coefficient", d_stop=1e6) < 0.35
