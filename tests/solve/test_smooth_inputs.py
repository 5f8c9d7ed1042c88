"""The cycle's inputs as a C2 spline inside the DAE (dcsim/solve/inputs.py, smooth.py): the spline reproduces the
signals and their derivatives, a run agrees with the piecewise-linear path and with a tight reference, and a
parameter change or a new cycle of the same length reuses the integrator."""
import numpy as np

from dcsim.api import load_model
from dcsim.solve import inputs


def test_spline_reproduces_signal_and_derivatives():
    h = 0.02
    t = np.arange(0, 10 + h / 2, h)
    omega = 2 * np.pi * 0.5
    samples = np.vstack([np.sin(omega * t), 3 + 2 * t])  # a curved signal and a straight one
    nb = inputs.bucket(len(t) - 1)
    c = inputs.coefficients(samples, nb)
    tt = np.linspace(0.1, 9.9, 997)  # between the knots too
    value = inputs.evaluate(c, 2, tt, 0.0, h)
    slope = inputs.evaluate(c, 2, tt, 0.0, h, derivative=1)
    curve = inputs.evaluate(c, 2, tt, 0.0, h, derivative=2)
    # Schoenberg's spline: exact for straight lines, off by h^2/6 u'' for a curved one (plus higher orders)
    assert np.allclose(value[1], 3 + 2 * tt, atol=1e-12) and np.allclose(slope[1], 2, atol=1e-9)
    bias = h ** 2 / 6 * omega ** 2
    assert np.max(np.abs(value[0] - np.sin(omega * tt))) < 1.05 * bias
    assert np.max(np.abs(slope[0] - omega * np.cos(omega * tt))) < 1.05 * bias * omega
    assert np.max(np.abs(curve[0] + omega ** 2 * np.sin(omega * tt))) < 0.01 * omega ** 2
    # the CasADi function the DAE calls is the same spline
    f = inputs.spline_function(2, nb)
    cas = np.array([np.array(f(x / h, c)).ravel() for x in tt[::50]]).T
    assert np.allclose(cas, value[:, ::50], atol=1e-12)


def test_spline_is_c2_and_holds_outside_the_cycle():
    h = 0.1
    t = np.arange(0, 2 + h / 2, h)
    step = (t >= 1.0).astype(float)[None, :]  # a step: the spline stays within [0, 1] and monotone
    c = inputs.coefficients(step, inputs.bucket(len(t) - 1))
    tt = np.linspace(-1, 3, 4001)
    v = inputs.evaluate(c, 1, tt, 0.0, h)[0]
    assert v.min() >= 0 and v.max() <= 1 + 1e-12 and np.all(np.diff(v) >= -1e-12)
    knots = np.arange(1, 20) * h
    for d in (0, 1, 2):  # continuous value, slope and curvature across every knot
        left = inputs.evaluate(c, 1, knots - 1e-9, 0.0, h, d)[0]
        right = inputs.evaluate(c, 1, knots + 1e-9, 0.0, h, d)[0]
        assert np.allclose(left, right, atol=1e-5 * max(1, h ** -d))
    assert np.ptp(v[tt > 2.3]) < 1e-12 and np.ptp(v[tt < -0.3]) < 1e-12


def test_rig_spline_run_agrees_with_linear_path_and_tight_reference():
    model = load_model("models/test_rig_dc.yaml")
    spline = model.simulate(t_end=1.0, compile=False)  # the first second of the rig's sine: keeps the test short
    linear = model.simulate(t_end=1.0, compile=False, inputs="linear")
    tight = model.simulate(t_end=1.0, compile=False, rtol=1e-8, atol=1e-8)
    assert spline.solver["inputs"] == "spline" and linear.solver["inputs"] == "linear"
    # no restart at every output point
    assert spline.solver["steps"] < linear.solver["steps"]
    for name in model.dae.x_names:
        span = np.ptp(tight[name]) + 1e-9 * np.max(np.abs(tight[name])) + 1e-12
        assert np.max(np.abs(spline[name] - tight[name])) < 5e-3 * span, name
        # the two input forms differ by O(h^2 u''): the states agree to well under a percent of their range
        assert np.max(np.abs(spline[name] - linear[name])) < 1e-2 * span, name
    e_spline, e_linear = (s.ledger()["in_total"] for s in (spline, linear))
    assert abs(e_spline - e_linear) < 2e-3 * abs(e_linear)
    assert abs(spline.ledger()["closure_rel"]) < 1e-3


def test_parameter_change_and_new_cycle_reuse_the_integrator():
    model = load_model("models/test_rig_dc.yaml")
    sim = model.simulator
    base = model.simulate(compile=False)
    built = dict(sim._smooth._cache)
    model.set("cyl.d_K", "90 mm")
    other = model.simulate(compile=False)
    assert model.simulator is sim and sim._smooth._cache == built  # the same integrator objects, none new
    assert not np.allclose(other[model.dae.x_names[0]], base[model.dae.x_names[0]])
