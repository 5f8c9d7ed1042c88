"""The initial guess of every decision variable of a Collocation, and the scaling of its algebraic rows.

A warm start from an IDAS run (made by default) lets IPOPT start inside the steep regions of the smooth valve
laws; the algebraic rows (SI units: flows, forces, signals) are divided by their largest Jacobian entry w.r.t. the
scaled unknowns at that guess. WarmStart is a part of Collocation (transcription.py), which owns the attributes.
"""
from __future__ import annotations

import casadi as cs
import numpy as np

from dcsim.solve.simulate import SimulationError, Simulator


class WarmStart:
    """The initial-guess methods of Collocation."""

    def _p_guess(self) -> np.ndarray:
        """The parameter vector at the initial guess (free parameters at their initial values)."""
        p = self.p_num.copy()
        for name, v in self._free_init.items():
            p[self.dae.p_names.index(name)] = v
        return p

    def _x0_guess(self, p) -> np.ndarray:
        xs = np.array(self.dae.start_fun(p)).ravel() / self._x_nom  # also the value of symbolic start entries
        for i, v in self._x0_fixed.items():
            if isinstance(v, (int, float, np.floating)):
                xs[i] = v / self._x_nom[i]
        return xs

    def warm_start(self, source="simulate"):
        """Initial guess for every decision variable: "simulate" (an IDAS run from x0 with the initial parameter
        values), or a Solution / CollocationResult interpolated at the mesh and collocation times."""
        if isinstance(source, str):
            if source != "simulate":
                raise ValueError(f"warm_start({source!r}): expected 'simulate' or a Solution")
            source = self._simulate_guess()
        if source is None:
            return self._constant_guess()
        X = np.array([np.interp(self.t, source.t, source[n]) for n in self.dae.x_names]) / self._x_nom[:, None]
        Xc = np.array([np.interp(self.t_colloc, source.t, source[n]) for n in self.dae.x_names]) / \
            self._x_nom[:, None]
        Zc = np.array([np.interp(self.t_colloc, source.t, source[n]) for n in self.dae.z_names]) / \
            self._z_nom[:, None] if self.nz else np.zeros((0, self.N * self.d))
        self._apply_guess(X, Xc, Zc)

    def _apply_guess(self, X, Xc, Zc):
        """X (nx, N+1), Xc (nx, N d), Zc (nz, N d) scaled."""
        d, N = self.d, self.N
        self.opti.set_initial(self.Xs, X)
        Xc3 = Xc.reshape(self.nx, N, d)  # [i, k, j]
        if d > 1:
            self.opti.set_initial(self.Xi, np.transpose(Xc3[:, :, :-1], (2, 0, 1)).reshape(self.nx * (d - 1), N))
        Zc3 = Zc.reshape(self.nz, N, d)
        if self.nz:
            self.opti.set_initial(self.Zs, np.transpose(Zc3, (2, 0, 1)).reshape(self.nz * d, N))
        self._guess = (X, Xc, Zc)

    def _simulator(self):
        if self._sim is None:
            self._sim = Simulator(self.dae)
        return self._sim

    def _simulate_guess(self):
        """An IDAS run over the grid from the guessed x0 with the guessed parameters (None when impossible)."""
        dt = np.diff(self.t_grid)
        if not np.allclose(dt, dt[0], rtol=1e-9, atol=0):
            return None
        p = self._p_guess()
        xs0 = self._x0_guess(p)
        params = dict(zip(self.dae.p_names, p[:-1]))
        x0 = dict(zip(self.dae.x_names, xs0 * self._x_nom))
        try:
            steady = bool(self._steady_idx)  # the simulator's own steady start (states declared steady='free')
            return self._simulator().run(float(self.t_grid[-1]), float(dt[0]), self._grid_inputs, params, steady,
                                         x0=x0, t0=float(self.t_grid[0]))
        except SimulationError as exc:
            return exc.partial if exc.partial is not None and len(exc.partial.t) > 1 else None

    def _grid_inputs(self, t):
        return {n: np.interp(t, self.t_grid, self.u_grid[k]) for k, n in enumerate(self.dae.u_names)}

    def _constant_guess(self):
        p = self._p_guess()
        xs0 = self._x0_guess(p)
        u2 = np.zeros(2 * self.nu)
        u2[0::2] = self.u_mesh[:, 0] if self.nu else []
        zs0 = np.array([d.start for d in self.dae.z], float) / self._z_nom if self.nz else np.zeros(0)
        try:
            zs0 = self._simulator().consistent_algebraics(self.t[0], xs0, zs0, u2, p)
        except Exception:  # noqa: BLE001 - a guess only
            pass
        X = np.tile(xs0[:, None], (1, self.N + 1))
        Xc = np.tile(xs0[:, None], (1, self.N * self.d))
        Zc = np.tile(zs0[:, None], (1, self.N * self.d))
        self._apply_guess(X, Xc, Zc)

    def _row_scale(self) -> np.ndarray:
        """1 / largest |d g_i / d (xs, zs)| over the initial guess at the collocation points."""
        if not self.nz:
            return np.zeros(0)
        s = self.dae.sym
        w = cs.vertcat(s["xs"], s["zs"])
        J = cs.Function("gjac", [s["t"], s["xs"], s["zs"], s["u2"], s["p"]], [cs.jacobian(s["alg"], w)])
        X, Xc, Zc = self._guess
        p = self._p_guess()
        n = self.N * self.d
        stride = max(1, n // 200)
        idx = np.arange(0, n, stride)
        Jm = J.map(len(idx))(self.t_colloc[idx], Xc[:, idx], Zc[:, idx], self.u2_colloc()[:, idx],
                             np.tile(p[:, None], (1, len(idx))))
        Jm = np.abs(np.array(Jm)).reshape(self.nz, len(idx), self.nx + self.nz)
        row_max = Jm.max(axis=(1, 2))
        row_max = np.where(np.isfinite(row_max) & (row_max > 0), row_max, 1.0)
        return 1.0 / np.clip(row_max, 1e-9, 1e9)
