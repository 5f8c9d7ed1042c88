"""An IPOPT solution of a Collocation, read by name like an IDAS Solution (both are a Trajectory)."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from dcsim.core.assembly import DAE
from dcsim.core.component import nearest
from dcsim.solve.solution import Trajectory


@dataclass
class CollocationResult(Trajectory):
    """An IPOPT solution of a Collocation, read by name like an IDAS Solution (SI, at the mesh points)."""

    dae: DAE
    t: np.ndarray
    Y: np.ndarray  # (n_y, N + 1): dae.out_fun at the mesh points
    t_colloc: np.ndarray
    X_colloc: np.ndarray  # (nx, N d) states at the collocation points (SI)
    Z_colloc: np.ndarray  # (nz, N d) algebraics at the collocation points (SI)
    E: np.ndarray  # (n_quad, N + 1) cumulative collocated quadratures (J)
    p: np.ndarray  # full parameter vector (SI, trailing t_offset = 0)
    params: dict  # free parameter values (SI)
    x0: dict  # initial state (SI)
    status: str
    success: bool
    iterations: int
    wall_s: float
    n_var: int
    n_con: int
    objective: float
    stats: dict = field(default_factory=dict)
    value_fn: object = field(default=None, repr=False)  # the Opti solution's value(): the shared NLP's values

    kind = "collocation result"

    def __post_init__(self):
        Trajectory.__init__(self, self.dae, self.t, self.Y, self.p)

    def value(self, expr):
        """Numeric value at the solution of an expression of the Collocation (col.energy(...), col.integral(...))."""
        return np.array(self.value_fn(expr)).squeeze()[()]

    @property
    def energy(self) -> dict:
        """Energy of every power term over the horizon (J), plus 'gross_in' (integral of |P_in|)."""
        names = [pt.name for pt in self.dae.powers] + ["gross_in"]
        return {n: float(self.E[i, -1]) for i, n in enumerate(names)}

    def deviation(self, other, names=None) -> dict:
        """max |self - other| / range(other) per name (default: the states), `other` an IDAS Solution.

        Compared at the times both share (the input grid when the mesh refines it), so that no interpolation
        error of either side enters; without shared times self is interpolated onto other.t."""
        names = names or self.dae.x_names
        t_o = np.asarray(other.t)
        k = np.clip(np.searchsorted(self.t, t_o), 0, len(self.t) - 1)
        km = np.clip(k - 1, 0, len(self.t) - 1)
        k = np.where(np.abs(self.t[km] - t_o) < np.abs(self.t[k] - t_o), km, k)
        shared = np.abs(self.t[k] - t_o) <= 1e-9 * max(1.0, float(np.max(np.abs(t_o))))
        out = {}
        for n in names:
            ref = np.asarray(other[n])
            if shared.sum() >= 2:
                mine, ref = self[n][k[shared]], ref[shared]
            else:
                inside = (t_o >= self.t[0]) & (t_o <= self.t[-1])
                mine, ref = np.interp(t_o[inside], self.t, self[n]), ref[inside]
            span = float(np.ptp(ref)) or max(float(np.max(np.abs(ref))), 1e-30)
            out[n] = float(np.max(np.abs(mine - ref)) / span)
        return out

    def summary(self) -> dict:
        return {"status": self.status, "success": self.success, "iterations": self.iterations,
                "wall_s": self.wall_s, "n_var": self.n_var, "n_con": self.n_con, "objective": self.objective,
                "params": self.params, "mesh_intervals": len(self.t) - 1,
                "horizon_s": float(self.t[-1] - self.t[0])}

    def __repr__(self):
        return (f"<CollocationResult {self.status} in {self.iterations} iterations, {self.wall_s:.2f} s, "
                f"{self.n_var} variables, {self.n_con} constraints, params {self.params}>")


def quad_index(dae, term) -> int:
    """Row of a power term in the quadratures: an index, a power-term name, or 'gross_in' (the last row)."""
    n_pow = len(dae.powers)
    if isinstance(term, (int, np.integer)):
        if not -1 - n_pow <= term <= n_pow:
            raise IndexError(f"quadrature index {term} out of range 0..{n_pow} ({n_pow} = gross |P_in|)")
        return int(term) % (n_pow + 1)
    if term == "gross_in":
        return n_pow
    names = [pt.name for pt in dae.powers]
    if term not in names:
        raise KeyError(f"no power term '{term}'{nearest(term, names)}; power terms: {names}")
    return names.index(term)
