"""Cylinder friction from measured signals (Eq. 3), the Stribeck fit (Eq. 4), and writing the fitted YAML file.

Fit: for a fixed c_H, Eq. 4 is linear in (f_v, F_C, F_H), so fit_stribeck() does variable projection: a 1-D
search over log(c_H) (grid, then golden section) with a linear least-squares solve inside. Points with |v| below
v_min are left out: at standstill the friction force is anywhere within the breakaway band, not a function of v.
The friction equations themselves are dcsim.losses.friction.
"""
from __future__ import annotations

import numpy as np

from dcsim.io.csvdata import DataError, fit_quality, write_yaml
from dcsim.losses.friction import GAMMA, StribeckParams
from dcsim.solve.search import golden_section


def friction_from_measurement(F, m, xdd, pA, pB, A_K, alpha):
    """Eq. 3: friction force F_R [N] from load F, moved mass m, acceleration xdd and chamber pressures."""
    return -F - m * xdd + pA * A_K - pB * A_K * alpha  # Eq. 3


def _linear_part(v, F_R, c_H):
    A = np.column_stack([v, np.sign(v), np.sign(v) * np.exp(-c_H * np.abs(v))])
    coef, *_ = np.linalg.lstsq(A, F_R, rcond=None)
    return coef, float(np.sum((A @ coef - F_R) ** 2))


def fit_stribeck(v, F_R, gamma=GAMMA, v_min=1e-3, c_H_range=(0.1, 1e4), source=""):
    """Fit Eq. 4 to measured (v [m/s], F_R [N]) by variable projection over c_H. Returns (StribeckParams, report)."""
    v, F_R = np.broadcast_arrays(np.asarray(v, float), np.asarray(F_R, float))
    use = np.abs(v) >= v_min
    v, F_R = v[use], F_R[use]
    if v.size < 5 or np.all(v > 0) or np.all(v < 0):
        raise DataError(f"{v.size} points with |v| >= {v_min} m/s: need at least 5, with both signs of v")

    def cost(log_c):
        return _linear_part(v, F_R, np.exp(log_c))[1]

    grid = np.linspace(*np.log(c_H_range), 61)
    best = int(np.argmin([cost(g) for g in grid]))
    lo, hi = grid[max(best - 1, 0)], grid[min(best + 1, len(grid) - 1)]
    log_c, _ = golden_section(cost, lo, hi, 62)  # on the bracket around the best grid point
    c_H = float(np.exp(log_c))
    (f_v, F_C, F_H), _ = _linear_part(v, F_R, c_H)
    params = StribeckParams(float(f_v), float(F_C), float(F_H), c_H, gamma, source)
    stats = fit_quality(F_R, params.force_exact(v), {"v": v})
    report = {"model": "Stribeck friction (Eq. 4)", "n_points": int(v.size), "n_excluded": int((~use).sum()),
              "n_params": 4, **{key: {"F_R": stats[key]} for key in ("R2", "RMS", "worst")},
              "units": {"F_R": "N", "v": "m/s"}}
    if best in (0, len(grid) - 1):
        report["note"] = f"c_H at the end of the search range {c_H_range} s/m: the static part is not resolved"
    return params, report


def write_stribeck_yaml(params: StribeckParams, path, comment: str = "") -> None:
    """The parameters' YAML file (StribeckParams.from_yaml reads it), `comment` as its leading '#' block."""
    doc = {"model": "Stribeck friction, Eq. 4 (Eq. 5 with gamma in the DAE), dcsim.losses.friction",
           "source": params.source,
           "f_v": f"{params.f_v:.6g} N*s/m", "F_C": f"{params.F_C:.6g} N", "F_H": f"{params.F_H:.6g} N",
           "c_H": f"{params.c_H:.6g} s/m", "gamma": f"{params.gamma:.6g} s/m"}
    write_yaml(path, doc, comment)
