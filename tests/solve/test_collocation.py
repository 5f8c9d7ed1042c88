"""Radau collocation (casadi.Opti + IPOPT) of the same DAE that IDAS integrates: agreement with IDAS, a known
optimum, periodicity, and the mesh check against the hydraulic resonance."""
import math
from pathlib import Path

import numpy as np
import pytest

from dcsim.api import Model, load_model
from dcsim.components import DifferentialCylinder, FlowSource, Mass, Orifice, Tank, Volume
from dcsim.components.fluid import P_ATM, P_VAP, X_NUCLEI, bulk_modulus_entrained_air
from dcsim.components.hydraulic.accumulator import Accumulator
from dcsim.core.component import Component, ModelError, System
from dcsim.solve.collocation import Collocation, mesh_check, radau_tableau
from dcsim.solve.simulate import SolverOptions

ROOT = Path(__file__).resolve().parents[2]
SIGNALS = ["cyl.pA", "cyl.pB", "load.x", "load.v"]


@pytest.fixture(scope="module")
def rig():
    model = load_model(ROOT / "models/test_rig_dc.yaml")
    return model, model.simulate(t_end=2.0)


# ------------------------------------------------------------------------------------------------ the scheme
def test_radau_tableau_is_the_collocation_of_degree_d():
    for d in (1, 2, 3, 4):
        tab = radau_tableau(d)
        nodes = np.concatenate([[0.0], tab.tau])
        assert tab.tau[-1] == pytest.approx(1.0)
        assert np.allclose(tab.b, tab.A[-1])  # stiffly accurate
        for k in range(d + 1):  # the derivative of the interpolating polynomial is exact up to degree d
            assert np.allclose(nodes ** k @ tab.C, k * tab.tau ** (k - 1) if k else 0.0, atol=1e-12)
        for k in range(2 * d - 1):  # the quadrature is exact up to degree 2d - 2 (Radau)
            assert tab.b @ tab.tau ** k == pytest.approx(1.0 / (k + 1), rel=1e-12)
    # degree 3: R(z) is the (2, 3) Pade approximant of exp(z)
    z = np.array([-0.5, 1j, -3 + 2j])
    pade = (1 + 2 * z / 5 + z ** 2 / 20) / (1 - 3 * z / 5 + 3 * z ** 2 / 20 - z ** 3 / 60)
    assert np.allclose(radau_tableau(3).stability(z), pade, rtol=1e-12)


# ------------------------------------------------------------------------------------------------ rig vs IDAS
def test_rig_collocation_agrees_with_idas_within_one_percent(rig):
    model, sol = rig
    col = Collocation.from_model(model, t_end=2.0, x0=sol, warm_start=None)  # not seeded with the IDAS answer
    res = col.solve()
    assert res.success, res.status
    assert res.n_var == res.n_con  # fixed design, fixed x0: a square system
    dev = res.deviation(sol, SIGNALS)
    assert max(dev.values()) < 0.01, dev
    # the collocated energy quadratures reproduce the IDAS ledger
    led = sol.ledger()
    assert res.energy["cyl.P_out_actuator_out"] == pytest.approx(led["out"]["actuator_out"], rel=0.01)
    assert res.energy["shaft.P_in_shaft_in"] == pytest.approx(led["in"]["shaft_in"], rel=0.01)
    # the outputs at the mesh points come from the same out_fun
    assert np.allclose(res["pump.eps"], np.interp(res.t, sol.t, sol["pump.eps"]), atol=0.01)


def test_rig_implicit_euler_on_the_same_mesh_misses_the_one_percent(rig):
    """The 1 % comparison discriminates: degree 1 (implicit Euler, order 1) damps the 25 Hz mode visibly."""
    model, sol = rig
    res = Collocation.from_model(model, t_end=2.0, x0=sol, degree=1).solve()
    assert res.success
    assert res.deviation(sol, ["cyl.pA"])["cyl.pA"] > 0.03


# ------------------------------------------------------------------------------------------------ known optimum
@pytest.mark.parametrize("bounded", ["acc.p", "acc.p_gas"])  # a state, and an output evaluated by out_fun
def test_smallest_accumulator_for_a_volume_swing_in_a_pressure_band(bounded):
    """Oil volume swing dV between p_min (start) and p_max; polytropic gas law with absolute pressures:
    V0 ((P0/P_min)^(1/k) - (P0/P_max)^(1/k)) + V_dead/beta (p_max - p_min) = dV."""
    p0, p_min, p_max, kappa, p_atm, v_dead, beta = 10e5, 20e5, 30e5, 1.4, 101325.0, 0.05e-3, 1.4e9
    T, q_a = 2.0, 1e-3
    dV = q_a * T / math.pi  # volume of the positive half of a sine flow
    s = System("acc_sizing")
    s.add(FlowSource("src"))
    acc = s.add(Accumulator("acc", V0=5e-3, p0=p0, kappa=kappa, p_init=p_min, V_dead=v_dead, beta=beta,
                              state="pressure"))  # the collocation bounds the pressure state
    acc.mark_design("V0", "0.1 L", "50 L")
    s.connect("src.A", "acc.A")
    dae = Model(s).dae
    P0, Pmin, Pmax = p0 + p_atm, p_min + p_atm, p_max + p_atm
    V0_star = (dV - v_dead / beta * (p_max - p_min)) / ((P0 / Pmin) ** (1 / kappa) - (P0 / Pmax) ** (1 / kappa))

    col = Collocation(dae, np.linspace(0, T, 201), lambda t: {"src.Q": q_a * np.sin(2 * math.pi * t / T)},
                      free=["acc.V0"])
    assert col.param("acc.kappa") == kappa and not isinstance(col.param("acc.V0"), float)
    col.add_path_bounds(bounded, upper=p_max)
    col.minimize(col.param("acc.V0"), scale=1e-3)
    res = col.solve()
    assert res.success, res.status
    assert res.params["acc.V0"] == pytest.approx(V0_star, rel=0.02)
    assert res["acc.p"].max() == pytest.approx(p_max, rel=1e-3)  # the band is used up
    # the optimum re-simulated by IDAS (tight tolerances) follows the same pressure
    _, dev = col.resimulate(res, options=SolverOptions(rtol=1e-9, atol=1e-9), names=["acc.p"])
    assert dev["acc.p"] < 1e-3


def test_steady_start_with_a_free_orifice_recovers_the_smallest_area():
    """Constant flow Q through an orifice from a volume: in steady state p = dp with
    Q = Cd A sqrt(2 / rho) dp (dp^2 + dp_lin^2)^(-1/4); the smallest A keeping p <= p_max follows."""
    Q, cd, rho, dp_lin, p_max = 1e-4, 0.7, 860.0, 0.2e5, 50e5
    s = System("orifice_sizing")
    s.add(FlowSource("src", Q0=Q))
    s.add(Volume("vol", V=1e-3, beta=1.4e9, p0=0.0))
    orf = s.add(Orifice("orf", A=5e-6, Cd=cd, rho=rho, dp_lin=dp_lin))
    orf.mark_design("A", 1e-7, 1e-4)
    s.add(Tank("tank"))
    s.connect("src.A", "vol.A", "orf.A")
    s.connect("orf.B", "tank.A")
    A_star = Q / (cd * math.sqrt(2 / rho) * p_max * (p_max ** 2 + dp_lin ** 2) ** -0.25)
    col = Collocation(Model(s).dae, np.linspace(0, 0.1, 21), free=["orf.A"])
    col.steady_start()  # the start value p0 = 0 of another design would ring through the horizon
    col.add_path_bounds("vol.p", upper=p_max)
    col.minimize(col.param("orf.A"), scale=1e-6)
    with pytest.raises(ModelError, match="over-determine"):
        col.make_periodic(["vol.p"])
    res = col.solve()
    assert res.success, res.status
    assert res.params["orf.A"] == pytest.approx(A_star, rel=1e-4)
    assert np.allclose(res["vol.p"], p_max, rtol=1e-6)  # in equilibrium from t0 on
    assert res.x0["vol.p"] == pytest.approx(p_max, rel=1e-6)
    with pytest.raises(RuntimeError, match="before"):  # the problem is built: too late to change x0 handling
        col.release_initial(["vol.p"])


def test_free_parameter_errors_name_the_parameter():
    s = System("v")
    s.add(FlowSource("src", Q0=1e-4))
    s.add(Volume("vol", V=1e-3, beta=1.4e9))
    s.connect("src.A", "vol.A")
    dae = Model(s).dae
    with pytest.raises(ModelError, match=r"vol\.VV.*did you mean 'vol\.V'"):
        Collocation(dae, np.linspace(0, 0.1, 11), free=["vol.VV"])


# ------------------------------------------------------------------------------------------------ periodicity
def _pulsed_volume():
    s = System("pulsed")
    s.add(FlowSource("src", Q0=1e-4))
    s.add(Volume("vol", V=20e-3, beta=1.4e9, p0=0.0))
    s.add(Orifice("orf", A=2e-6))
    s.add(Tank("tank"))
    s.connect("src.A", "vol.A", "orf.A")
    s.connect("orf.B", "tank.A")
    return Model(s)


def test_periodic_steady_state_of_a_pulsed_volume():
    model = _pulsed_volume()
    T = 1.0

    def inputs(t):
        return {"src.Q": 0.5e-4 * np.sin(2 * math.pi * t / T)}

    col = Collocation(model.dae, np.linspace(0, T, 101), inputs)  # x0 fixed at the start value 0 ...
    col.make_periodic(["vol.p"])  # ... and released here: x(T) = x(0) does not over-determine x(0)
    with pytest.raises(ModelError, match="periodic"):
        col.fix_initial({"vol.p": 0.0})
    res = col.solve()
    assert res.success, res.status
    assert res.n_var == res.n_con
    assert res["vol.p"][-1] == pytest.approx(res["vol.p"][0], rel=1e-9)
    assert res.x0["vol.p"] > 1e6  # far from the start value 0
    # over a period the orifice passes exactly what the source delivered (collocated integral of an algebraic)
    assert res.value(col.integral(col.z_at("orf.A.Q"))) == pytest.approx(1e-4 * T, rel=1e-8)
    # IDAS from the periodic state comes back to it after one period, and a long run from 0 converges to it
    sol, dev = col.resimulate(res, options=SolverOptions(rtol=1e-9, atol=1e-9), names=["vol.p"])
    assert dev["vol.p"] < 1e-3
    assert sol["vol.p"][-1] == pytest.approx(res.x0["vol.p"], rel=1e-3)
    long = model.simulator.run(8 * T, 0.01, inputs, None, False)
    assert long["vol.p"][-1] == pytest.approx(res.x0["vol.p"], rel=2e-3)


# ------------------------------------------------------------------------------------------------ mesh check
def test_mesh_check_flags_a_mesh_too_coarse_for_the_rig_resonance(rig):
    model, sol = rig
    coarse = mesh_check(model.dae, sol, 0.02)
    fine = mesh_check(model.dae, sol, 0.002)
    assert not coarse["ok"] and fine["ok"]
    assert "TOO COARSE" in coarse["text"] and "OK" in fine["text"]
    mode = fine["fastest_oscillatory"]
    assert 10 < mode["f_Hz"] < 60 and "load.v" in mode["states"]  # the oil spring against the mass
    assert 0.002 < fine["dt_max"] < 0.02
    assert mesh_check(model.dae, sol, 0.005)["ok"]  # the cycle's own 5 ms grid is fine for degree 3 ...
    assert not mesh_check(model.dae, sol, 0.005, degree=1)["ok"]  # ... but not for implicit Euler


def test_mesh_check_finds_the_hydraulic_natural_frequency():
    beta, m, x0 = 1.4e9, 500.0, 0.2
    A_A = math.pi / 4 * 0.08 ** 2
    A_B = A_A - math.pi / 4 * 0.056 ** 2
    s = System("osc")
    s.add(DifferentialCylinder("cyl", d_K=0.08, d_R=0.056, stroke=0.5, V_A0=0.4e-3, V_B0=0.3e-3, beta=beta,
                               pA0=50e5, pB0=50e5 * A_A / A_B))
    s.add(Mass("m", m=m, g_x=0.0, x0=x0))
    s.connect("cyl.rod", "m.flange")
    dae = Model(s).dae
    # the 'constant' bulk modulus holds the cavitation nuclei's free gas (dcsim.components.fluid): at 50 bar it is
    # beta (1 - 5e-7), at the higher rod-side pressure beta (1 - 1.4e-7). The linearisation at rest sees exactly
    # these (the slope of beta_eff(p) multiplies the net chamber flow, zero at equilibrium)
    b_A, b_B = (bulk_modulus_entrained_air(p, beta, X_NUCLEI, 1.0, P_ATM, P_VAP) for p in (50e5, 50e5 * A_A / A_B))
    w_h = math.sqrt(b_A * A_A ** 2 / ((0.4e-3 + A_A * x0) * m) + b_B * A_B ** 2 / ((0.3e-3 + A_B * (0.5 - x0)) * m))
    check = mesh_check(dae, {"m.x": x0, "m.v": 0.0}, 1e-3)
    mode = check["fastest_oscillatory"]
    assert mode["im"] == pytest.approx(w_h, rel=1e-6)
    assert mode["zeta"] == pytest.approx(0.0, abs=1e-9)
    assert mode["points_per_period"] == pytest.approx(3 * 2 * math.pi / (w_h * 1e-3), rel=1e-9)


# ------------------------------------------------------------------------------------------------ long horizon
@pytest.mark.slow
def test_rig_full_cycle_collocation_agrees_with_idas():
    model = load_model(ROOT / "models/test_rig_dc.yaml")
    sol = model.simulate()
    res = Collocation.from_model(model, x0=sol).solve()
    assert res.success, res.status
    assert max(res.deviation(sol, SIGNALS).values()) < 0.01


class _Modes(Component):
    """x'' = -w^2 x + 2 zeta w x' with zeta > 0 (a growing oscillation) and y' = a y (a real growing mode)."""

    def build(self):
        w, zeta, a = 2 * math.pi, 0.05, 0.3
        x, v, y = self.state("x", "m", 0.01), self.state("v", "m/s", 0.0), self.state("y", "1", 1.0)
        self.der(x, v)
        self.der(v, -w ** 2 * x + 2 * zeta * w * v)
        self.der(y, a * y)


def test_mesh_check_alarms_on_a_growing_oscillation_and_only_notes_a_real_growing_mode():
    s = System("modes")
    s.add(_Modes("m"))
    model = Model(s)
    sol = model.simulate(t_end=2.0, dt=0.01, steady_start=False)
    check = mesh_check(model.dae, sol, 0.01, n_points=2)
    text = check["text"]
    alarm = next(line for line in text.splitlines() if "WARNING" in line)
    assert "growing modes" in alarm and "0.314+6.28j 1/s (m.v" in alarm  # zeta w = 0.1 pi, w = 2 pi
    assert "m.y" not in alarm  # the real mode is not in the alarm ...
    assert "real growing mode Re = 0.3 1/s (m.y)" in text  # ... it is reported as what it is
