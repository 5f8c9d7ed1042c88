"""Cylinder friction (Eq. 4-5) and seal-gap leakage (Eq. 6-7) of the paper.

Conventions: x and v = xdot positive for extension (chamber A = piston side grows); A_K piston area [m2],
alpha = A_B / A_K; F the load force on the rod, positive against extension; F_R the friction force, positive
against positive v (so F_R ~ sign(v)). Q_L [m3/s] is positive from chamber A to chamber B.

The friction force from measured signals (Eq. 3), the Stribeck fit and the writing of its YAML are in
dcsim.studies.fitting.friction.

gamma (Eq. 5) is not fitted: it is a numerical choice. The default 1000 s/m gives tanh(gamma v) = 0.99 at
v = 2.6 mm/s, well below the velocities of a working cycle, and is larger than any plausible c_H.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from dcsim.core.smooth import exp, smooth_abs_tanh, smooth_sign
from dcsim.foundations.units import to_si
from dcsim.foundations.yamlfile import load_yaml

GAMMA = 1000.0  # s/m


def stribeck(v, f_v, F_C, F_H, c_H):
    """Eq. 4 with the true sign and |v| (numpy only: for plots and fitting)."""
    v = np.asarray(v, float)
    return f_v * v + np.sign(v) * (F_C + F_H * np.exp(-c_H * np.abs(v)))  # Eq. 4


def stribeck_smooth(v, f_v, F_C, F_H, c_H, gamma, delta=None):
    """Eq. 5: Eq. 4 with sign(v) -> tanh(gamma v) and |v| -> v tanh(gamma v) (numpy or CasADi).

    delta: the shape exponent of the generalised Stribeck curve, F_H exp(-(c_H |v|)^delta) (Armstrong-Helouvry,
    Dupont, Canudas de Wit 1994: delta = 1 is Eq. 4's exponential decay, 2 a Gaussian); None keeps Eq. 4."""
    decay = c_H * smooth_abs_tanh(v, gamma)
    shaped = decay if delta is None else decay ** delta
    return f_v * v + smooth_sign(v, gamma) * (F_C + F_H * exp(-shaped))  # Eq. 4 + 5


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

    @classmethod
    def from_yaml(cls, path) -> "StribeckParams":
        """The parameters a fit wrote (dcsim.studies.fitting.write_stribeck_yaml)."""
        d = load_yaml(path)
        return cls(f_v=to_si(d["f_v"], "N*s/m"), F_C=to_si(d["F_C"], "N"), F_H=to_si(d["F_H"], "N"),
                   c_H=to_si(d["c_H"], "s/m"), gamma=to_si(d.get("gamma", GAMMA), "s/m"),
                   source=str(d.get("source", "")))
