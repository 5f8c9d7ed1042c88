"""Fitting the pilot operated check valve's dp(Q) polynomials (Fig. 6) to measurements, and writing their YAML.

The curve, its smooth inverse for the DAE and its temperature interpolation are dcsim.losses.check_valve.
"""
from __future__ import annotations

import itertools

import numpy as np

from dcsim.io.csvdata import DataError, convert, fit_quality, group_by_temperature, write_yaml
from dcsim.losses.check_valve import COEFFICIENT_UNITS, COEFFICIENTS, CheckValveCurve


def _lstsq_nonneg(A, y):
    """Least squares with all coefficients >= 0: try every set of coefficients pinned to 0 (2-3 unknowns)."""
    best, n = None, A.shape[1]
    for k in range(n + 1):
        for free in itertools.combinations(range(n), n - k):
            coef = np.zeros(n)
            if free:
                coef[list(free)] = np.linalg.lstsq(A[:, free], y, rcond=None)[0]
            if np.all(coef >= 0):
                cost = float(np.sum((A @ coef - y) ** 2))
                if best is None or cost < best[0]:
                    best = (cost, coef)
    return best[1]  # every feasible candidate is admissible, so the cheapest one is the constrained optimum


def fit_check_valve(Q, dp, direction, T, p_open=None, temperatures=None, source=""):
    """Fit both characteristics per temperature. Q [m3/s], dp [Pa] magnitudes, direction +1 normal / -1 reverse.

    p_open [Pa]: None fits it, a number fixes it. Normal-direction points with Q <= 0 (valve closed) are ignored.
    Returns (CheckValveCurve, report) with R2/RMS/worst per 'dp_normal' and 'dp_reverse'.
    """
    Q, dp, direction, T = np.broadcast_arrays(*(np.asarray(x, float) for x in (Q, dp, direction, T)))
    Q, dp = np.abs(Q), np.abs(dp)
    nominal, group = group_by_temperature(T, temperatures)
    normal, reverse = (direction > 0) & (Q > 0), direction < 0
    coef = {n: np.zeros(len(nominal)) for n in COEFFICIENTS}
    for m, T_m in enumerate(nominal):
        at = group == m
        where = f"at T = {T_m - 273.15:.1f} degC"
        n_free = 3 if p_open is None else 2
        for sel, need, label in ((normal & at, n_free, "normal (+1)"), (reverse & at, 2, "reverse (-1)")):
            if sel.sum() < need + 1:
                raise DataError(f"{where}: {sel.sum()} points in the {label} direction, need at least {need + 1}")
        q, y = Q[normal & at], dp[normal & at]
        if p_open is None:
            coef["p_open"][m], coef["a1"][m], coef["a2"][m] = _lstsq_nonneg(np.column_stack([q ** 0, q, q * q]), y)
        else:
            coef["p_open"][m] = p_open
            coef["a1"][m], coef["a2"][m] = _lstsq_nonneg(np.column_stack([q, q * q]), y - p_open)
        q, y = Q[reverse & at], dp[reverse & at]
        coef["b1"][m], coef["b2"][m] = _lstsq_nonneg(np.column_stack([q, q * q]), y)
    curve = CheckValveCurve(nominal, **coef, source=source)
    stats = {}
    for name, sel, model in (("dp_normal", normal, curve.dp_normal), ("dp_reverse", reverse, curve.dp_reverse)):
        fitted = np.array([model(q, t) for q, t in zip(Q[sel], T[sel])])
        stats[name] = fit_quality(dp[sel], fitted, {"Q": Q[sel], "T": T[sel]})
    report = {"model": "pilot operated check valve dp(Q)", "n_points": int(normal.sum() + reverse.sum()),
              "n_params": (5 if p_open is None else 4) * len(nominal),
              **{key: {n: st[key] for n, st in stats.items()} for key in ("R2", "RMS", "worst")},
              "units": {"dp_normal": "Pa", "dp_reverse": "Pa", "Q": "m3/s", "T": "K"}}
    if p_open is not None:
        report["note"] = f"opening pressure fixed at {convert(p_open, 'Pa', 'bar'):.4g} bar"
    return curve, report


def write_check_valve_yaml(curve: CheckValveCurve, path, comment: str = "") -> None:
    """The curve's YAML file (CheckValveCurve.from_yaml reads it), `comment` as its leading '#' block."""
    doc = {"model": "pilot operated check valve, dp(Q) polynomials per direction (paper Fig. 6), "
                    "dcsim.losses.check_valve",
           "source": curve.source,
           "open_width": f"{convert(curve.open_width, 'Pa', 'bar'):.6g} bar",
           "reg_width": f"{convert(curve.reg_width, 'Pa', 'bar'):.6g} bar",
           "temperatures": [f"{convert(T, 'K', 'degC'):.6g} degC" for T in curve.temperatures]}
    for n in COEFFICIENTS:
        si, unit = COEFFICIENT_UNITS[n]
        doc[n] = [f"{convert(x, si, unit):.8g} {unit}" for x in getattr(curve, n)]
    write_yaml(path, doc, comment)
