"""The Radau IIA collocation scheme of degree d (order 2d - 1, L-stable, stiffly accurate) on [0, 1]."""
from __future__ import annotations

from dataclasses import dataclass

import casadi as cs
import numpy as np


@dataclass(frozen=True)
class RadauTableau:
    """Radau IIA collocation of degree d on [0, 1]."""

    d: int
    tau: np.ndarray  # (d,) collocation points, tau[-1] = 1
    C: np.ndarray  # (d + 1, d): d/dtau of the Lagrange basis on [0, tau] evaluated at tau_j
    A: np.ndarray  # (d, d) Butcher matrix
    b: np.ndarray  # (d,) quadrature weights (= last row of A)

    def stability(self, z):
        """R(z) = 1 + z b^T (I - z A)^-1 1: one step of y' = lambda y with z = h lambda (vectorised)."""
        z = np.atleast_1d(np.asarray(z, dtype=complex))
        one = np.ones(self.d)
        out = np.empty_like(z)
        for k, zk in enumerate(z):
            out[k] = 1.0 + zk * self.b @ np.linalg.solve(np.eye(self.d) - zk * self.A, one)
        return out


def radau_tableau(d: int) -> RadauTableau:
    if not (isinstance(d, int) and 1 <= d <= 9):
        raise ValueError(f"collocation degree must be an integer 1..9, got {d!r}")
    tau = np.array(cs.collocation_points(d, "radau"), dtype=float)
    nodes = np.concatenate([[0.0], tau])
    P = np.polynomial.polynomial
    C = np.zeros((d + 1, d))
    for r in range(d + 1):
        coef = np.array([1.0])
        for m in range(d + 1):
            if m != r:
                coef = P.polymul(coef, np.array([-nodes[m], 1.0]) / (nodes[r] - nodes[m]))
        dcoef = P.polyder(coef)
        C[r] = P.polyval(tau, dcoef)
    A = np.zeros((d, d))
    for j in range(d):  # Lagrange basis on the collocation points only (degree d - 1)
        coef = np.array([1.0])
        for m in range(d):
            if m != j:
                coef = P.polymul(coef, np.array([-tau[m], 1.0]) / (tau[j] - tau[m]))
        icoef = P.polyint(coef)
        A[:, j] = P.polyval(tau, icoef)
    return RadauTableau(d, tau, C, A, A[-1].copy())
