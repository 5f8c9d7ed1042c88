"""Cylinder friction (Eq. 3-5) and gap leakage (Eq. 6-7)."""
import casadi as cs
import numpy as np
import pytest

from dcsim.io.csvdata import DataError
from dcsim.losses.friction import StribeckParams, gap_height, gap_leakage, stribeck, stribeck_smooth
from dcsim.studies.fitting import fit_stribeck, friction_from_measurement, write_stribeck_yaml

TRUE = dict(f_v=2000.0, F_C=500.0, F_H=700.0, c_H=40.0)
A_K, ALPHA, MASS = np.pi / 4 * 0.08 ** 2, 0.51, 180.0


def rig_measurement(rng, n_pass=2):
    """Friction-rig records around the Stribeck curve: Eq. 3 solved for p_A, then noise on the signals."""
    speeds = np.geomspace(0.002, 0.5, 50)
    v = np.tile(np.concatenate([-speeds, speeds]), n_pass)
    F, xdd, pB = rng.uniform(5e3, 40e3, v.size), rng.normal(0, 0.3, v.size), rng.uniform(10e5, 25e5, v.size)
    pA = (stribeck(v, **TRUE) + F + MASS * xdd + pB * A_K * ALPHA) / A_K
    noise = lambda s: rng.normal(0.0, s, v.size)  # noqa: E731
    return v, friction_from_measurement(F + noise(20.0), MASS, xdd + noise(0.05), pA + noise(5e3), pB + noise(5e3),
                                        A_K, ALPHA)


def test_fit_recovers_stribeck_parameters_from_rig_data():
    v, F_R = rig_measurement(np.random.default_rng(11))
    p, report = fit_stribeck(v, F_R)
    for name, tol in (("f_v", 0.03), ("F_C", 0.05), ("F_H", 0.05), ("c_H", 0.08)):
        assert getattr(p, name) == pytest.approx(TRUE[name], rel=tol), name
    assert report["R2"]["F_R"] > 0.99 and report["RMS"]["F_R"] < 50.0  # noise is ~35 N
    assert "v" in report["worst"]["F_R"]["point"]


def test_eq3_is_zero_in_static_balance_and_has_the_friction_sign():
    pB = 15e5
    F, xdd = 20e3, 0.4
    pA = (F + MASS * xdd + pB * A_K * ALPHA) / A_K
    assert friction_from_measurement(F, MASS, xdd, pA, pB, A_K, ALPHA) == pytest.approx(0.0, abs=1e-8)
    # more piston pressure than load and inertia need: the difference is friction (against extension)
    assert friction_from_measurement(F, MASS, xdd, pA + 1e5, pB, A_K, ALPHA) == pytest.approx(1e5 * A_K)


def test_tanh_form_approaches_eq4_as_gamma_grows():
    v = np.concatenate([-np.geomspace(0.01, 0.5, 300), np.geomspace(0.01, 0.5, 300)])
    gammas = [10.0, 30.0, 100.0, 300.0, 1000.0, 3000.0]
    err = [np.max(np.abs(stribeck_smooth(v, **TRUE, gamma=g) - stribeck(v, **TRUE))) for g in gammas]
    assert all(b < a for a, b in zip(err, err[1:])), err
    assert err[0] > 100.0 and err[-1] < 1e-3 * TRUE["F_C"]
    # and it is smooth and finite at v = 0, unlike Eq. 4
    x = cs.SX.sym("v")
    dF = cs.Function("dF", [x], [cs.jacobian(stribeck_smooth(x, **TRUE, gamma=1000.0), x)])
    assert np.isfinite(float(dF(0.0))) and float(dF(0.0)) > 0


def test_gap_height_and_leakage_are_consistent_with_the_gap_flow():
    d_K, l_G, mu, f_v = 0.08, 0.03, 0.018, 2000.0
    h = gap_height(f_v, d_K, l_G, mu)  # Eq. 6
    assert 1e-8 < h < 1e-6  # kN s/m of viscous friction means a sub-micrometre seal film
    # Eq. 7 equals the integral of the Couette + Poiseuille velocity profile over the annular gap
    for v, dp in ((0.2, 0.0), (0.0, 50e5), (-0.1, 200e5)):
        y = np.linspace(0.0, h, 2001)
        u = v * y / h + dp / (2 * mu * l_G) * y * (h - y)
        Q_profile = np.pi * d_K * np.trapezoid(u, y)
        assert gap_leakage(v, dp, 0.0, d_K, h, l_G, mu) == pytest.approx(Q_profile, rel=1e-6, abs=0)
    assert gap_leakage(0.0, 100e5, 0.0, d_K, h, l_G, mu) > 0 > gap_leakage(0.0, 0.0, 100e5, d_K, h, l_G, mu)
    assert gap_leakage(0.1, 0.0, 0.0, d_K, h, l_G, mu) > 0
    # a twice stiffer viscous friction means half the gap: Couette part / 2, Poiseuille part / 8
    h2 = gap_height(2 * f_v, d_K, l_G, mu)
    assert gap_leakage(0.1, 0, 0, d_K, h2, l_G, mu) == pytest.approx(gap_leakage(0.1, 0, 0, d_K, h, l_G, mu) / 2, abs=0)
    assert gap_leakage(0, 1e7, 0, d_K, h2, l_G, mu) == pytest.approx(gap_leakage(0, 1e7, 0, d_K, h, l_G, mu) / 8, abs=0)


def test_fit_needs_both_directions():
    v = np.geomspace(0.01, 0.5, 30)
    with pytest.raises(DataError, match="both signs"):
        fit_stribeck(v, stribeck(v, **TRUE))


def test_yaml_round_trip(tmp_path):
    p = StribeckParams(**TRUE, gamma=800.0, source="test")
    write_stribeck_yaml(p, tmp_path / "f.yaml", comment="hello")
    text = (tmp_path / "f.yaml").read_text()
    assert text.startswith("# hello") and "N*s/m" in text
    back = StribeckParams.from_yaml(tmp_path / "f.yaml")
    v = np.linspace(-0.5, 0.5, 101)
    np.testing.assert_allclose(back.force(v), p.force(v), rtol=1e-6)


def test_generalised_stribeck_decay_is_eq4_at_delta_1_and_gaussian_at_delta_2():
    """stribeck_smooth's shape exponent: delta = 1 is Eq. 4's exponential decay, delta = 2 a Gaussian one."""
    v = np.linspace(0.005, 0.2, 40)  # m/s, where tanh(gamma v) = 1 to 1e-4
    f_v, F_C, F_H, c_H = 800.0, 300.0, 700.0, 1 / 0.015
    exponential = stribeck_smooth(v, f_v, F_C, F_H, c_H, 1000.0)
    np.testing.assert_allclose(stribeck_smooth(v, f_v, F_C, F_H, c_H, 1000.0, 1.0), exponential, rtol=1e-12)
    gauss = f_v * v + F_C + F_H * np.exp(-(v * c_H) ** 2)
    np.testing.assert_allclose(stribeck_smooth(v, f_v, F_C, F_H, c_H, 1000.0, 2.0), gauss, rtol=1e-3)
    # odd in v, like Eq. 4
    np.testing.assert_allclose(stribeck_smooth(-v, f_v, F_C, F_H, c_H, 1000.0, 2.0), -gauss, rtol=1e-3)
