"""PilotPoppetCheckValve: turbulent law when open, shut below its opening pressure, both opening criteria."""
from __future__ import annotations

import math

import pytest

from dcsim.api import Model
from dcsim.components import PilotPoppetCheckValve, PressureSource, Volume
from dcsim.core.component import System


def _flow(p1, p2, px, opening="pilot_over_outlet"):
    s = System("pcv")
    s.add(PressureSource("a", p=p1))
    s.add(PressureSource("x", p=px))
    s.add(PressureSource("b", p=p2, internal="conductance", G_int=1e-5))
    s.add(Volume("vol", V=1e-3, beta=1.4e9, p0=p2))
    s.add(PilotPoppetCheckValve("v", K_s=5e-7, p_f=10e5, phi=3.5, opening=opening))
    s.connect("a.A", "v.A")
    s.connect("v.B", "vol.A", "b.A")
    s.connect("x.A", "v.X")
    return Model(s).simulate(t_end=0.01, dt=1e-3, steady_start=True)["v.Q"][-1]


def test_open_in_the_normal_direction_follows_the_turbulent_law():
    assert _flow(31e5, 1e5, 1e5) == pytest.approx(5e-7 * math.sqrt(30e5), rel=1e-3)


def test_shut_below_the_opening_pressure_and_opened_by_the_pilot():
    assert abs(_flow(8e5, 1e5, 1e5)) < 1e-9  # 7 bar < p_f
    # pilot above (p1 - p2) / phi + p2 + p_f = 34.57 bar opens it; below it stays shut
    assert _flow(31e5, 22e5, 35.5e5) == pytest.approx(5e-7 * math.sqrt(9e5), rel=1e-3)
    assert abs(_flow(31e5, 22e5, 33.5e5)) < 1e-9
    # the summed force balance p1 + phi px - p2 > p_f opens at a low pilot already
    assert _flow(31e5, 25e5, 2e5, opening="summed") == pytest.approx(5e-7 * math.sqrt(6e5), rel=1e-3)
