"""Uncertainty of the fitted parameters: the statistical standard error (from the Levenberg-Marquardt Jacobian) and
the sensitivity to the secondary parameters an effect fixes rather than fits (f_v and c_H of the friction
effects, the air's polytropic exponent), combined into a 95 % interval for the report.

A fixed secondary parameter phi biases the fitted ones: linearised, d theta / d phi = -(J^T J)^-1 J^T dr/dphi, with
dr/dphi from one extra run at phi moved across its plausible range (SECONDARY). The interval is
theta +- sqrt((1.96 stderr)^2 + sum_phi (d theta / d phi * half range)^2).
"""
from __future__ import annotations

import math

import numpy as np

from dcsim.studies.diagnosis.effects import EFFECTS, components_of

# plausible range of the parameters each effect fixes (factor on the fixed value, or absolute for an exponent)
SECONDARY = {
    "f_v": ("factor", 2.0, "viscous friction: within a factor of 2 of the bench fit"),
    "c_H": ("factor", 2.0, "Stribeck decay: within a factor of 2 of the bench fit"),
    "n_air": ("absolute", (1.0, 1.4), "air bubbles between isothermal and adiabatic"),
}
FIXED_BY_EFFECT = {"entrained_air": {"n_air": 1.0}}  # fixed at the component's default, not set by the effect


def secondary_of(effects, fitted_names) -> dict:
    """{param name: fixed value} of the secondary parameters of the chosen effects that are not fitted."""
    out = {}
    for e in effects:
        for par, (val, _unit) in EFFECTS[e].fixed.items():
            if par in SECONDARY and par not in fitted_names:
                out[par] = val
        for par, val in FIXED_BY_EFFECT.get(e, {}).items():
            if par not in fitted_names:
                out[par] = val
    return out


def parameter_uncertainty(prob, theta, cols, stderr=None) -> dict:
    """{key: {value, stderr, sensitivity_to_fixed: {phi: change of the value across phi's range}, ci95: [lo, hi]}}"""
    theta = np.asarray(theta, float)
    E0 = prob.evaluate(theta)
    if E0 is None:
        return {}
    J, r0 = prob.jacobian(theta, E0, cols)
    dthdu = np.array([th if s.param.scale == "log" else prob._span(s.param) for s, th in zip(prob.slots, theta)])
    A = J.T @ J
    try:
        Ainv = np.linalg.inv(A)
    except np.linalg.LinAlgError:
        return {}
    n = int(np.isfinite(E0[:, cols]).sum())
    s2 = max(1.0, float(r0 @ r0) / max(n - prob.k, 1))
    se = np.sqrt(np.maximum(np.diag(Ainv) * s2, 0.0)) * dthdu
    fitted_names = {s.param.name for s in prob.slots}
    sens = {}
    comps = {c.path for e in prob.effects for c in components_of(prob.model, EFFECTS[e].components)}
    for par, val in secondary_of(prob.effects, fitted_names).items():
        kind, rng, _doc = SECONDARY[par]
        lo, hi = (val / rng, val * rng) if kind == "factor" else rng
        keys = [f"{c}.{par}" for c in sorted(comps) if f"{c}.{par}" in prob.replay.base_params]
        if not keys:
            continue
        moved = hi if abs(hi - val) >= abs(val - lo) else lo
        res = prob.replay.run({**prob.values(theta), **{k: moved for k in keys}})
        if res is None:
            continue
        E1 = prob.normalised(res)
        dr = np.nan_to_num((E1 - E0)[:, cols].ravel())
        du = -Ainv @ (J.T @ dr)  # the shift of the fit if phi were `moved` instead of val (linearised)
        half = 0.5 * (hi - lo) / abs(moved - val)  # scale to half the plausible range
        sens[par] = {"fixed": val, "range": [lo, hi], "shift": du * dthdu * half}
    out = {}
    for j, s in enumerate(prob.slots):
        sys2 = sum(float(v["shift"][j]) ** 2 for v in sens.values())
        err = stderr[j] if stderr and j < len(stderr) and stderr[j] is not None else float(se[j])
        half = math.sqrt((1.96 * err) ** 2 + sys2)
        out[s.keys[0]] = {"value": float(theta[j]), "stderr": float(err), "unit": s.param.unit,
                          "sensitivity_to_fixed": {p: {"fixed": v["fixed"], "range": v["range"],
                                                       "change": float(v["shift"][j])} for p, v in sens.items()},
                          "ci95": [float(theta[j] - half), float(theta[j] + half)]}
    return out


__all__ = ["parameter_uncertainty", "SECONDARY", "secondary_of"]
