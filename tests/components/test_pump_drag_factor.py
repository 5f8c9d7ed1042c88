"""The loss map's drag factor: it scales the zero-stroke torque loss linearly and nothing else (issue 12)."""
from __future__ import annotations

import casadi as cs
import numpy as np
import pytest

from dcsim.components import ServoPump
from dcsim.components.fluid import Fluid
from dcsim.components.hydraulic.load_sensing import LSPump
from dcsim.components.hydraulic.pump_losses import load_pump_map, pump_loss_terms
from dcsim.foundations.resources import shipped

MAP = str(shipped("data/pump_map_10cc.yaml"))
V_MAX = 71e-6 / (2 * np.pi)  # the boom's servo pump
T = 323.15  # inside the map's 40-60 degC
OMEGA = np.array([1000.0, 1800.0, 2500.0]) * np.pi / 30
DP = np.array([0.0, 50e5, 200e5, -200e5])  # no load, part and high load, both port sides
FACTORS = (0.05, 0.36, 2.0)  # the documented range's ends and one above the map


def torque(eps, drag_factor):
    """Eq. 1's torque polynomial [N*m] before the map's positivity floor (smooth_pos, a softplus of width
    floor_M), recovered by inverting that softplus: the factor acts on the polynomial, linearly."""
    loss_map = load_pump_map(MAP, V_MAX)
    w, dp = np.meshgrid(OMEGA, DP)
    M = np.asarray(loss_map.torque_loss(eps, w, dp, T, drag_factor), float)
    return loss_map.floor_M * np.log(np.expm1(M / loss_map.floor_M))


@pytest.mark.parametrize("f", FACTORS)
def test_the_zero_stroke_torque_loss_scales_with_the_factor(f):
    M1 = torque(0.0, 1.0)
    assert np.all(M1 > 1.0)  # N*m: a real drag on a 71 cm3/rev pump at 100-260 rad/s, not the floor
    np.testing.assert_allclose(torque(0.0, f), f * M1, rtol=1e-6)


@pytest.mark.parametrize("eps", [0.3, 0.7, 1.0, -0.5])
@pytest.mark.parametrize("f", FACTORS)
def test_the_terms_in_displacement_are_left_as_they_are(eps, f):
    M1, drag = torque(eps, 1.0), torque(0.0, 1.0)
    # only the zero-stroke part changes: M(eps; f) - M(eps; 1) = (f - 1) M(0; 1)
    np.testing.assert_allclose(torque(eps, f) - M1, (f - 1.0) * drag, rtol=1e-6, atol=1e-6 * np.max(M1))
    if eps == 1.0:  # the terms in eps carry a real part of the loss at full stroke under load (not a void check)
        assert np.all((M1 - drag)[DP != 0] > 0.05 * M1[DP != 0])


def test_the_flow_loss_does_not_change():
    loss_map = load_pump_map(MAP, V_MAX)
    q = loss_map.flow_loss(0.5, 188.5, 200e5, T)
    assert loss_map.torque_loss(0.5, 188.5, 200e5, T, 0.36) != loss_map.torque_loss(0.5, 188.5, 200e5, T)
    assert loss_map.flow_loss(0.5, 188.5, 200e5, T) == q  # drag_factor reaches the torque only


def oil():
    d = Fluid(T=T).defaults()  # VG46 at 50 degC: the map is read at its viscosity-equivalent 41.6 degC
    return {k: d[k] for k in ("T", "mu", "rho")}


@pytest.mark.parametrize("make", [
    lambda: ServoPump("p", V_max=V_MAX, losses="map", loss_map=MAP, **oil()),
    lambda: LSPump("p", V_max=V_MAX, losses="map", loss_map=MAP, **oil()),
])
def test_the_pumps_take_it_as_a_parameter_set_without_a_rebuild(make):
    pump = make()
    _, m = pump_loss_terms(pump, 0.0, 188.5, 50e5)
    sym = pump.param_decls["drag_factor"].sym  # a DAE parameter, not a value frozen into the equations
    assert "drag_factor" not in pump.structural
    floor = load_pump_map(MAP, V_MAX).floor_M
    f = cs.Function("m", [sym], [m])

    def poly(factor):  # before the positivity floor, as in torque()
        return floor * np.log(np.expm1(float(f(factor)) / floor))

    assert float(f(1.0)) > 1.0  # N*m of drag at 1800 rpm and 50 bar
    for factor in (0.05, 0.36, 2.0):
        assert poly(factor) == pytest.approx(factor * poly(1.0), rel=1e-9)
