"""Cylinder friction (Eq. 3-5) and seal-gap leakage (Eq. 6-7) of the paper, with a Stribeck fit.

Conventions: x and v = xdot positive for extension (chamber A = piston side grows); A_K piston area [m2],
alpha = A_B / A_K; F the load force on the rod, positive against extension; F_R the friction force, positive
against positive v (so F_R ~ sign(v)). Q_L [m3/s] is positive from chamber A to chamber B.

Fit: for a fixed c_H, Eq. 4 is linear in (f_v, F_C, F_H), so fit_stribeck() does variable projection: a 1-D
search over log(c_H) (grid, then golden section) with a linear least-squares solve inside. Points with |v| below
v_min are left out: at standstill the friction force is anywhere within the breakaway band, not a function of v.

gamma (Eq. 5) is not fitted: it is a numerical choice. The default 1000 s/m gives tanh(gamma v) = 0.99 at
v = 2.6 mm/s, well below the velocities of a working cycle, and is larger than any plausible c_H.
"""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import yaml

from dcsim.core.smooth import exp, smooth_abs_tanh, smooth_sign
from dcsim.io.csvdata import DataError, fit_quality, write_yaml
from dcsim.foundations.units import to_si
from dcsim.solve.search import golden_section

GAMMA = 1000.0  # s/m


def friction_from_measurement(F, m, xdd, pA, pB, A_K, alpha):
    """Eq. 3: friction force F_R [N] from load F, moved mass m, acceleration xdd and chamber pressures."""
    return -F - m * xdd + pA * A_K - pB * A_K * alpha  # Eq. 3


def stribeck(v, f_v, F_C, F_H, c_H):
    """Eq. 4 with the true sign and |v| (numpy only: for plots and fitting)."""
    v = np.asarray(v, float)
    return f_v * v + np.sign(v) * (F_C + F_H * np.exp(-c_H * np.abs(v)))  # Eq. 4


def stribeck_smooth(v, f_v, F_C, F_H, c_H, gamma):
    """Eq. 5: Eq. 4 with sign(v) -> tanh(gamma v) and |v| -> v tanh(gamma v) (numpy or CasADi)."""
    return f_v * v + smooth_sign(v, gamma) * (F_C + F_H * exp(-c_H * smooth_abs_tanh(v, gamma)))  # Eq. 4 + 5


def gap_height(f_v, d_K, l_G, mu):
    """Eq. 6 solved for the gap height h [m]: f_v = pi d_K l_G mu / h (Couette shear of the seal gaps)."""
    return np.pi * d_K * l_G * mu / f_v  # Eq. 6


def gap_leakage(v, pA, pB, d_K, h, l_G, mu):
    """Eq. 7: leakage Q_L [m3/s] from A to B; Couette part pi d_K h v / 2 plus Poiseuille part."""
    return np.pi * d_K * h / 2.0 * (v + h * h / (6.0 * l_G * mu) * (pA - pB))  # Eq. 7


@dataclasses.dataclass
class StribeckParams:
    f_v: float  # N s/m, viscous
    F_C: float  # N, Coulomb
    F_H: float  # N, static (breakaway minus Coulomb)
    c_H: float  # s/m, decay of the static part
    gamma: float = GAMMA  # s/m, Eq. 5 smoothing
    source: str = ""

    def force(self, v):
        """Friction force for the DAE (Eq. 5), numpy or CasADi."""
        return stribeck_smooth(v, self.f_v, self.F_C, self.F_H, self.c_H, self.gamma)

    def force_exact(self, v):
        """Eq. 4 (numpy)."""
        return stribeck(v, self.f_v, self.F_C, self.F_H, self.c_H)

    def to_yaml(self, path, comment: str = "") -> None:
        doc = {"model": "Stribeck friction, Eq. 4 (Eq. 5 with gamma in the DAE), dcsim.losses.friction",
               "source": self.source,
               "f_v": f"{self.f_v:.6g} N*s/m", "F_C": f"{self.F_C:.6g} N", "F_H": f"{self.F_H:.6g} N",
               "c_H": f"{self.c_H:.6g} s/m", "gamma": f"{self.gamma:.6g} s/m"}
        write_yaml(path, doc, comment)

    @classmethod
    def from_yaml(cls, path) -> "StribeckParams":
        d = yaml.safe_load(Path(path).read_text())
        return cls(f_v=to_si(d["f_v"], "N*s/m"), F_C=to_si(d["F_C"], "N"), F_H=to_si(d["F_H"], "N"),
                   c_H=to_si(d["c_H"], "s/m"), gamma=to_si(d.get("gamma", GAMMA), "s/m"),
                   source=str(d.get("source", "")))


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
