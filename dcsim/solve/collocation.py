"""Direct collocation (Radau IIA) of the very same frozen DAE that IDAS integrates, in casadi.Opti with IPOPT.

    col = Collocation.from_model(model, t_end=2.0, free=["acc.V0"])   # or Collocation(dae, t_grid, inputs, params)
    col.steady_start()                                        # equilibrium start for the design IPOPT chooses
    col.add_path_bounds("acc.p", lower=15e5, upper=30e5)      # at every collocation point
    col.minimize(col.param("acc.V0"), scale=1e-3)             # or col.energy("shaft.P_in_shaft_in"), col.integral(..)
    res = col.solve()
    res["cyl.pA"], res.params, res.iterations, res.n_var, res.energy
    sol, dev = col.resimulate(res)                            # always check an optimum with IDAS
    mesh_check(model.dae, sol, dt=col.h[0])["text"]           # and that the mesh resolves its resonances

Transcription (Radau IIA, degree d, order 2d - 1, L-stable)
- The mesh is the input grid `t_grid` (the simulator's output grid), each interval split into `refine` equal
  mesh intervals, so the piecewise-linear inputs are linear inside every mesh interval and evaluated exactly.
- Decision variables are the DAE's own scaled variables xs = x / x_nom, zs = z / z_nom: differential states at the
  mesh points and at the d - 1 interior collocation points of each interval (the last Radau point is the next mesh
  point, so continuity holds by construction), algebraic variables only at the d collocation points. Free design
  parameters are scaled onto [0, 1] by their design bounds.
- One per-interval SX function calls `dae.dae_fun` at the d collocation points; `Function.map` evaluates it over
  the whole mesh. Rows: sum_r C[r, j] xs_r - h * ode_s(t_j) = 0 (the ODE rows are already divided by x_nom; the
  factor h keeps them O(1) whatever the step) and s_i * g_i = 0, where the algebraic rows (SI units: flows,
  forces, signals) are divided by their largest Jacobian entry w.r.t. the scaled unknowns at the initial guess.
- Quadratures (the energy ledger's power terms) are collocated integrals with the Radau weights.

Traps handled here: a warm start from an IDAS run (by default one is made) so IPOPT starts inside the steep regions
of the smooth valve laws; periodicity releases the initial value of the periodic states instead of adding x(T) =
x(0) on top of a fixed x0 (that would over-determine the problem); `mesh_check` tells whether a mesh step resolves
the oscillatory modes of the linearised DAE (the hydraulic natural frequency).
"""
from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, field

import casadi as cs
import numpy as np

from dcsim.core.assembly import DAE
from dcsim.core.component import ModelError, nearest

# mumps_permuting_scaling = 0: the closed-valve tails of the smooth laws (smooth_pos) leave Jacobian entries of
# 1e-70 and less; MUMPS's default maximum-transversal permutation/scaling (ICNTL(6) = 7) then produces delayed
# pivots whose fill-in explodes beyond ~30 000 variables (the rig on 2.4 s: minutes and "requires more memory"
# retries instead of 1 s). Without it the 10 s rig (108 000 variables) factorises in a second.
DEFAULT_IPOPT = {"print_level": 0, "sb": "yes", "tol": 1e-8, "max_iter": 300, "linear_solver": "mumps",
                 "mumps_permuting_scaling": 0}


# ------------------------------------------------------------------------------------------------ Radau IIA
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


# ------------------------------------------------------------------------------------------------ results
@dataclass
class CollocationResult:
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
    _value: object = field(default=None, repr=False)

    def __post_init__(self):
        self._index = {n: i for i, n in enumerate(self.dae.y_names)}

    @property
    def names(self):
        return list(self.dae.y_names)

    def __contains__(self, name):
        return name in self._index

    def __getitem__(self, name):
        if name in ("t", "time"):
            return self.t
        if name not in self._index:
            raise KeyError(f"no variable '{name}' in the collocation result{nearest(name, self._index)}")
        return self.Y[self._index[name]]

    def unit(self, name):
        return "s" if name in ("t", "time") else self.dae.y_units[self._index[name]]

    def colloc(self, name):
        """(times, values) of a state or algebraic at the collocation points."""
        if name in self.dae.x_names:
            return self.t_colloc, self.X_colloc[self.dae.x_names.index(name)]
        if name in self.dae.z_names:
            return self.t_colloc, self.Z_colloc[self.dae.z_names.index(name)]
        known = self.dae.x_names + self.dae.z_names
        raise KeyError(f"'{name}' is not a state or algebraic variable{nearest(name, known)}")

    def param(self, name):
        return float(self.p[self.dae.p_names.index(name)])

    def value(self, expr):
        """Numeric value at the solution of an expression of the Collocation (col.energy(...), col.integral(...))."""
        return np.array(self._value(expr)).squeeze()[()]

    @property
    def energy(self) -> dict:
        """Energy of every power term over the horizon (J), plus 'gross_in' (integral of |P_in|)."""
        names = [pt.name for pt in self.dae.powers] + ["gross_in"]
        return {n: float(self.E[i, -1]) for i, n in enumerate(names)}

    def energy_cumulative(self, term):
        return self.E[_quad_index(self.dae, term)]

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


def _quad_index(dae, term) -> int:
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


# ------------------------------------------------------------------------------------------------ transcription
class Collocation:
    """The Radau IIA transcription of a frozen DAE over a mesh aligned with the input grid.

    dae        the frozen DAE (Model.dae)
    t_grid     input / output grid (s), increasing; the simulator's output grid
    inputs_fn  inputs(t_grid) -> {input name: SI values}, as for Simulator.run (None: all inputs zero)
    params     {parameter name: SI value} overrides of the DAE's parameter values
    degree     Radau degree d (order 2d - 1); 3 by default
    free       design parameters turned into decision variables: [names] (bounds from dae.p[i].design) or
               {name: (lower, upper)}
    refine     mesh intervals per input interval (the mesh step must divide the input step)
    x0         initial state: None (the DAE's start values, which may depend on free parameters), {name: SI}
               overriding some start values, an (nx,) SI vector, a Solution / CollocationResult (its state at
               t_grid[0]), or "free" (every initial state a decision variable)
    warm_start "simulate" (default: an IDAS run with the initial parameter values seeds every variable), a
               Solution / CollocationResult, or None (constant guess: x0 and consistent algebraics at t0)
    shared     another Collocation whose Opti and free parameters this one joins: one NLP over several cycles
               (or models) with the same design variables; solve the first, read the others with result_of()
    """

    def __init__(self, dae: DAE, t_grid, inputs_fn=None, params: dict | None = None, degree: int = 3, *,
                 free=None, refine: int = 1, x0=None, warm_start="simulate", parallelization: str = "serial",
                 simulator=None, shared: "Collocation | None" = None):
        self.dae = dae
        self.tab = radau_tableau(degree)
        self.d = degree
        self._sim = simulator
        t_grid = np.asarray(t_grid, dtype=float)
        if t_grid.ndim != 1 or len(t_grid) < 2 or np.any(np.diff(t_grid) <= 0):
            raise ValueError("t_grid must be an increasing 1-D array of at least two times")
        if not (isinstance(refine, (int, np.integer)) and refine >= 1):
            raise ValueError(f"refine must be a positive integer (mesh intervals per input interval), got {refine!r}")
        self.t_grid = t_grid
        self.refine = int(refine)
        frac = np.arange(self.refine) / self.refine
        self.t = np.concatenate([(t_grid[:-1, None] + np.diff(t_grid)[:, None] * frac[None, :]).ravel(),
                                 t_grid[-1:]])
        self.h = np.diff(self.t)
        self.N = N = len(self.h)
        self.t_colloc = (self.t[:-1, None] + self.h[:, None] * self.tab.tau[None, :]).ravel()  # interval-major
        nx, nz, nu = len(dae.x), len(dae.z), len(dae.u)
        self.nx, self.nz, self.nu = nx, nz, nu

        # inputs: sampled on the grid, piecewise linear in between (as in Simulator._input_segments)
        self.inputs_fn = inputs_fn
        values = inputs_fn(t_grid) if inputs_fn is not None else {}
        unknown = set(values) - set(dae.u_names)
        if unknown:
            raise ValueError(f"the inputs drive signals the model does not have: {sorted(unknown)}; model inputs: "
                             f"{dae.u_names}")
        self.u_grid = np.array([np.asarray(values.get(n, np.zeros_like(t_grid)), float) for n in dae.u_names]) \
            if nu else np.zeros((0, len(t_grid)))
        self.u_colloc = np.array([np.interp(self.t_colloc, t_grid, row) for row in self.u_grid]) if nu \
            else np.zeros((0, N * self.d))
        self.u_mesh = np.array([np.interp(self.t, t_grid, row) for row in self.u_grid]) if nu \
            else np.zeros((0, N + 1))

        # parameters: fixed numbers or scaled decision variables
        self.params_in = dict(params or {})
        self.p_num = dae.p_values(self.params_in)
        self.p_num[-1] = 0.0  # absolute time is passed; t_offset stays 0
        self.opti = opti = shared.opti if shared is not None else cs.Opti()
        self._primary = shared._primary if shared is not None else self
        self._joined: list[Collocation] = []  # on the primary: the transcriptions sharing its NLP
        if shared is not None:
            self._primary._joined.append(self)
        self.free = self._free_spec(free)
        self._free_vars = {}
        self._free_init = {}
        p_list = [cs.MX(float(v)) for v in self.p_num]
        for name, (lo, hi, nom) in self.free.items():
            i = dae.p_names.index(name)
            if shared is not None:  # the same decision variable as in the first transcription
                if name not in shared._free_vars:
                    raise ModelError(f"shared collocation: free parameter '{name}' is not free in the first one")
                self._free_vars[name] = shared._free_vars[name]
                self._free_init[name] = shared._free_init[name]
                p_list[i] = shared._free_vars[name][1]
                continue
            s = opti.variable()
            if lo is not None:
                expr = lo + (hi - lo) * s
                opti.subject_to(opti.bounded(0.0, s, 1.0))
                s0 = float(np.clip((self.p_num[i] - lo) / (hi - lo), 0.0, 1.0))
                self._free_init[name] = lo + (hi - lo) * s0
                opti.set_initial(s, s0)
            else:
                expr = nom * s
                self._free_init[name] = float(self.p_num[i])
                opti.set_initial(s, self.p_num[i] / nom)
            self._free_vars[name] = (s, expr)
            p_list[i] = expr
        self.p_mx = cs.vertcat(*p_list)

        # decision variables in the DAE's scaled variables
        self.Xs = opti.variable(nx, N + 1)  # mesh points
        self.Xi = opti.variable(nx * (self.d - 1), N) if self.d > 1 else cs.MX(0, N)  # interior points
        self.Zs = opti.variable(nz * self.d, N) if nz else cs.MX(0, N)
        self._x_nom = dae.x_nom
        self._z_nom = dae.z_nom if nz else np.zeros(0)

        # one mapped call over the mesh
        self._interval = self._interval_function()
        fmap = self._interval.map(N, parallelization)
        U = cs.DM(self.u2_colloc().reshape(2 * nu * self.d, N, order="F")) if nu else cs.DM(0, N)
        self.COLL, self.ALG, self.QINT = fmap(self.Xs[:, :-1], self.Xi, self.Xs[:, 1:], self.Zs,
                                              cs.DM(self.t[:-1]).T, cs.DM(self.h).T, U, self.p_mx)
        self._out_colloc = None

        # initial state
        self._x0_fixed: dict[int, object] = {}
        self._periodic: list[int] = []
        self._steady_idx: list[int] = []
        self.Z0 = None  # algebraics at t0 (a steady start only)
        self._set_x0(x0)
        self._objective = None
        self._finalised = False
        self._guess = None
        self._warm_start_spec = warm_start
        if warm_start is not None and not (isinstance(warm_start, str) and warm_start == "simulate"):
            self.warm_start(warm_start)

    # ---------------------------------------------------------------------------------------- construction
    @classmethod
    def from_model(cls, model, cycle=None, t_end=None, dt=None, params=None, x0="model", **kw) -> "Collocation":
        """A Collocation of a Model on a cycle, with the parameters and inputs Model.simulate would use.

        x0="model": the initial state Model.simulate would compute (a steady start unless the run settings
        say otherwise); any other x0 as in Collocation.
        """
        cycle = model.resolve_cycle(cycle)
        dae = model.dae
        inputs = cycle.bind(dict(zip(dae.u_names, (d.unit for d in dae.u)))) if cycle else None
        t_end = t_end if t_end is not None else (cycle.duration if cycle else 1.0)
        dt = dt if dt is not None else (cycle.dt if cycle else 0.01)
        n = int(round(t_end / dt))
        t_grid = dt * np.arange(n + 1)
        values = {d.name: d.owner.values[d.name.rsplit(".", 1)[1]] for d in dae.p}
        values.update(params or {})
        if isinstance(x0, str) and x0 == "model":
            sim = model.simulator
            p = dae.p_values(values)
            u0 = sim._input_segments(t_grid, inputs)[:, 0]
            steady = bool(model.run_settings.get("steady_start", True))
            xs, _ = sim.initial_state(p, 0.0, u0, steady)
            x0 = dict(zip(dae.x_names, xs * dae.x_nom))
        return cls(dae, t_grid, inputs, values, simulator=model.simulator, x0=x0, **kw)

    def _free_spec(self, free) -> dict:
        dae = self.dae
        if free is None:
            return {}
        items = free.items() if isinstance(free, dict) else ((n, None) for n in free)
        out = {}
        for name, bounds in items:
            if name not in dae.p_names:
                raise ModelError(f"free parameter '{name}' is not a model parameter{nearest(name, dae.p_names)}")
            i = dae.p_names.index(name)
            decl = dae.p[i]
            if decl.name.rsplit(".", 1)[-1] in getattr(decl.owner, "structural", ()):
                raise ModelError(f"free parameter '{name}': {decl.owner.describe()} froze its value into the "
                                 f"equations at build time (a structural parameter), so it cannot be a decision "
                                 f"variable")
            s = dae.sym
            if not cs.depends_on(cs.vertcat(s["ode"], s["alg"], s["quad"], dae.start_fun(s["p"])), s["p"][i]):
                raise ModelError(f"free parameter '{name}' does not enter the equations, the energy terms or the "
                                 f"start values: as a decision variable it would be undetermined")
            bounds = bounds if bounds is not None else decl.design
            nom = float(decl.nominal or 1.0)
            if bounds is None:
                out[name] = (None, None, nom)
                continue
            lo, hi = float(bounds[0]), float(bounds[1])
            if not hi > lo:
                raise ModelError(f"free parameter '{name}': design bounds [{lo}, {hi}] must have lower < upper")
            out[name] = (lo, hi, nom)
        return out

    def _interval_function(self) -> cs.Function:
        dae, d, nx, nz, nu, tab = self.dae, self.d, self.nx, self.nz, self.nu, self.tab
        n_p = dae.dae_fun.size1_in(4)
        xk, x1 = cs.SX.sym("xk", nx), cs.SX.sym("x1", nx)
        xi = cs.SX.sym("xi", nx * (d - 1))
        zc = cs.SX.sym("zc", nz * d)
        tk, h = cs.SX.sym("tk"), cs.SX.sym("h")
        u2 = cs.SX.sym("u2", 2 * nu * d)
        p = cs.SX.sym("p", n_p)
        X = [xk] + [xi[j * nx:(j + 1) * nx] for j in range(d - 1)] + [x1]
        coll, alg, q = [], [], 0
        for j in range(d):
            ode, g, qd = dae.dae_fun(tk + h * tab.tau[j], X[j + 1], zc[j * nz:(j + 1) * nz],
                                     u2[j * 2 * nu:(j + 1) * 2 * nu], p)
            xp = sum(tab.C[r, j] * X[r] for r in range(d + 1))
            coll.append(xp - h * ode)
            alg.append(g)
            q = q + tab.b[j] * h * qd
        return cs.Function("radau_interval", [xk, xi, x1, zc, tk, h, u2, p],
                           [cs.vertcat(*coll), cs.vertcat(*alg) if nz else cs.SX(0, 1), q],
                           ["xk", "xi", "x1", "zc", "tk", "h", "u2", "p"], ["coll", "alg", "q"])

    def u2_colloc(self) -> np.ndarray:
        """(2 nu, N d) the (offset, slope) input pairs at the collocation points: the exact value, slope 0."""
        out = np.zeros((2 * self.nu, self.N * self.d))
        out[0::2] = self.u_colloc
        return out

    # ---------------------------------------------------------------------------------------- accessors (SI)
    def _xi(self, name) -> int:
        if name not in self.dae.x_names:
            raise KeyError(f"'{name}' is not a differential state{nearest(name, self.dae.x_names)}; states: "
                           f"{self.dae.x_names}")
        return self.dae.x_names.index(name)

    def _zi(self, name) -> int:
        if name not in self.dae.z_names:
            raise KeyError(f"'{name}' is not an algebraic variable{nearest(name, self.dae.z_names)}")
        return self.dae.z_names.index(name)

    def state(self, name):
        """MX (1, N + 1): state `name` (SI) at the mesh points."""
        i = self._xi(name)
        return self._x_nom[i] * self.Xs[i, :]

    def x(self, k):
        """MX (nx,): the state vector (SI) at mesh point k."""
        return cs.DM(self._x_nom) * self.Xs[:, k]

    def _x_colloc_scaled(self, i):
        """MX (1, N d) scaled state i at the collocation points (interval-major)."""
        rows = [self.Xi[j * self.nx + i, :] for j in range(self.d - 1)] + [self.Xs[i, 1:]]
        return cs.reshape(cs.vertcat(*rows), 1, self.N * self.d)

    def state_colloc(self, name):
        """MX (1, N d): state `name` (SI) at the collocation points."""
        i = self._xi(name)
        return self._x_nom[i] * self._x_colloc_scaled(i)

    def z_at(self, name, k=None):
        """MX: algebraic `name` (SI) at all collocation points (1, N d), or at the d points of interval k."""
        i = self._zi(name)
        rows = cs.vertcat(*[self.Zs[j * self.nz + i, :] for j in range(self.d)])  # (d, N)
        if k is not None:
            return self._z_nom[i] * rows[:, k]
        return self._z_nom[i] * cs.reshape(rows, 1, self.N * self.d)

    def signal(self, name):
        """MX (1, N d): any variable or output of the model (SI) at the collocation points."""
        if name in self.dae.x_names:
            return self.state_colloc(name)
        if name in self.dae.z_names:
            return self.z_at(name)
        if name not in self.dae.y_names:
            raise KeyError(f"no variable or output '{name}'{nearest(name, self.dae.y_names)}")
        if self._out_colloc is None:
            Xc = cs.vertcat(*[self._x_colloc_scaled(i) for i in range(self.nx)])
            Zc = cs.vertcat(*[cs.reshape(cs.vertcat(*[self.Zs[j * self.nz + i, :] for j in range(self.d)]),
                                         1, self.N * self.d) for i in range(self.nz)]) if self.nz \
                else cs.MX(0, self.N * self.d)
            fmap = self.dae.out_fun.map(self.N * self.d)
            self._out_colloc = fmap(cs.DM(self.t_colloc).T, Xc, Zc, cs.DM(self.u2_colloc()), self.p_mx)
        return self._out_colloc[self.dae.y_names.index(name), :]

    def param(self, name):
        """The value of parameter `name` (SI): a float when fixed, an MX expression when free."""
        if name in self._free_vars:
            return self._free_vars[name][1]
        if name not in self.dae.p_names:
            raise KeyError(f"no parameter '{name}'{nearest(name, self.dae.p_names)}")
        return float(self.p_num[self.dae.p_names.index(name)])

    def energy(self, term=None):
        """MX scalar: collocated integral over the horizon (J) of a power term (index into the quadratures, a
        power-term name like 'cyl.P_out_actuator_out', or 'gross_in' for the integral of |P_in|); None: all."""
        total = cs.sum2(self.QINT)
        return total if term is None else total[_quad_index(self.dae, term)]

    def integral(self, values):
        """MX scalar: the Radau quadrature over the horizon of values (1, N d) given at the collocation points,
        e.g. col.integral(col.signal("ctrl.error") ** 2)."""
        w = cs.DM((self.h[:, None] * self.tab.b[None, :]).ravel()).T  # interval-major like t_colloc
        return cs.mtimes(w, cs.reshape(values, self.N * self.d, 1))

    def energy_role(self, role: str):
        """MX scalar: sum of the energies of every power term with role 'in' | 'out' | 'loss' | 'stored'."""
        total = cs.sum2(self.QINT)
        idx = [i for i, pt in enumerate(self.dae.powers) if pt.role == role]
        if not idx:
            raise KeyError(f"no power term with role '{role}'")
        return sum(total[i] for i in idx)

    # ---------------------------------------------------------------------------------------- constraints
    def add_path_bounds(self, name, lower=None, upper=None, scale=None):
        """lower <= name(t) <= upper (SI) at every collocation point (states: also at the start point).

        States and algebraics are bounded in their scaled form; other outputs are divided by `scale`
        (default: the larger magnitude of the bounds).
        """
        if lower is None and upper is None:
            raise ValueError("add_path_bounds needs a lower or an upper bound")
        if name in self.dae.x_names:
            i = self._xi(name)
            expr = cs.horzcat(self.Xs[i, :], *[self.Xi[j * self.nx + i, :] for j in range(self.d - 1)])
            s = self._x_nom[i]
        elif name in self.dae.z_names:
            i = self._zi(name)
            expr, s = self.z_at(name) / self._z_nom[i], self._z_nom[i]
        else:
            expr = self.signal(name)
            s = scale or max(abs(v) for v in (lower, upper) if v is not None) or 1.0
            expr = expr / s
        lo = -cs.inf if lower is None else lower / s
        hi = cs.inf if upper is None else upper / s
        self.opti.subject_to(self.opti.bounded(lo, expr, hi))

    def fix_initial(self, values: dict):
        """Fix initial states {name: SI value or MX}."""
        self._not_final()
        for name, v in values.items():
            i = self._xi(name)
            if i in self._periodic:
                raise ModelError(f"'{name}' is periodic: fixing its initial value too would over-determine x(0)")
            self._x0_fixed[i] = v

    def release_initial(self, names=None):
        """Make the initial value of the named states (None: all) decision variables."""
        self._not_final()
        for name in names if names is not None else self.dae.x_names:
            self._x0_fixed.pop(self._xi(name), None)

    def make_periodic(self, names=None):
        """x(T) = x(t0) for the named states (None: all). Their initial values become free (not fixed too)."""
        self._not_final()
        names = list(names) if names is not None else list(self.dae.x_names)
        for name in names:
            if self._xi(name) in self._steady_idx:
                raise ModelError(f"'{name}' has a steady start: x(T) = x(0) too would over-determine x(0)")
        self.release_initial(names)
        for name in names:
            i = self._xi(name)
            if i not in self._periodic:
                self._periodic.append(i)

    def steady_start(self, names=None):
        """Start in equilibrium for the current (possibly free) design: x'(t0) = 0 for the named states (None:
        those declared steady='free', i.e. pressures and velocities, not positions), their initial values free;
        the algebraics at t0 become variables too. Use it when free parameters move the equilibrium: a fixed
        x0 from another design starts with a transient that a coarse mesh does not resolve."""
        self._not_final()
        dae = self.dae
        names = list(names) if names is not None else [d.name for d in dae.x if d.steady == "free"]
        idx = [self._xi(n) for n in names]
        clash = [dae.x_names[i] for i in idx if i in self._periodic]
        if clash:
            raise ModelError(f"{clash} are periodic: a steady start too would over-determine their initial values")
        self.release_initial(names)
        self._steady_idx = sorted(set(self._steady_idx) | set(idx))

    def _not_final(self):
        if self._finalised:
            raise RuntimeError("the initial-state handling is fixed once the problem is built (solve() or .size); "
                               "call fix_initial / release_initial / make_periodic / steady_start before")

    def _set_x0(self, x0):
        dae = self.dae
        if isinstance(x0, str):
            if x0 != "free":
                raise ValueError(f"x0 = {x0!r}: expected None, 'free', a dict, a vector or a Solution")
            return
        start = dae.start_fun(self.p_mx)  # may depend on free parameters
        fixed = {i: start[i] for i in range(self.nx)}
        if x0 is None:
            pass
        elif isinstance(x0, dict):
            for name, v in x0.items():
                fixed[self._xi(name)] = float(v)
        elif hasattr(x0, "t") and hasattr(x0, "__getitem__") and not isinstance(x0, np.ndarray):
            for i, name in enumerate(dae.x_names):
                fixed[i] = float(np.interp(self.t[0], x0.t, x0[name]))
        else:
            v = np.asarray(x0, dtype=float).ravel()
            if v.size != self.nx:
                raise ValueError(f"x0 has {v.size} entries, the model has {self.nx} states {dae.x_names}")
            fixed = {i: float(v[i]) for i in range(self.nx)}
        self._x0_fixed = fixed

    def minimize(self, expr, scale: float = 1.0):
        """Objective expr / scale (choose scale so that the objective is O(1) at the optimum)."""
        self._objective = expr / scale
        self.opti.minimize(self._objective)

    # ---------------------------------------------------------------------------------------- initial guess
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
            from dcsim.solve.simulate import Simulator
            self._sim = Simulator(self.dae)
        return self._sim

    def _simulate_guess(self):
        """An IDAS run over the grid from the guessed x0 with the guessed parameters (None when impossible)."""
        from dcsim.solve.simulate import SimulationError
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

    # ---------------------------------------------------------------------------------------- solve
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

    def _finalise(self):
        if self._finalised:
            return
        if self._guess is None:
            self.warm_start(self._warm_start_spec if self._warm_start_spec == "simulate" else None)
        opti = self.opti
        opti.subject_to(self.COLL == 0)
        if self.nz:
            self.row_scale = self._row_scale()
            opti.subject_to(cs.DM(np.tile(self.row_scale, self.d)) * self.ALG == 0)
        for i, v in self._x0_fixed.items():
            opti.subject_to(self.Xs[i, 0] == v / self._x_nom[i])
        for i in self._periodic:
            opti.subject_to(self.Xs[i, -1] == self.Xs[i, 0])
        if self._steady_idx:
            u2 = np.zeros(2 * self.nu)
            u2[0::2] = self.u_mesh[:, 0] if self.nu else []
            self.Z0 = opti.variable(self.nz) if self.nz else cs.MX(0, 1)
            ode0, alg0, _ = self.dae.dae_fun(self.t[0], self.Xs[:, 0], self.Z0, u2, self.p_mx)
            opti.subject_to(self.h[0] * ode0[self._steady_idx] == 0)
            if self.nz:
                opti.subject_to(cs.DM(self.row_scale) * alg0 == 0)
                opti.set_initial(self.Z0, self._guess[2][:, 0])
        if self._objective is None and self._primary is self and not any(c._objective is not None
                                                                          for c in self._joined):
            opti.minimize(0)
        self._finalised = True

    def solve(self, ipopt_options: dict | None = None, expand: bool = False, raise_on_fail: bool = False,
              **plugin_options) -> CollocationResult:
        """Solve with IPOPT. ipopt_options override DEFAULT_IPOPT; a failed solve returns the last iterate with
        success False (or raises RuntimeError when raise_on_fail)."""
        if self._primary is not self:
            raise RuntimeError("solve the first of the shared collocations; read this one with result_of()")
        self._finalise()
        for joined in self._joined:
            joined._finalise()
        opti = self.opti
        opts = {**DEFAULT_IPOPT, **(ipopt_options or {})}
        opti.solver("ipopt", {"expand": expand, "print_time": False, "error_on_fail": False, **plugin_options},
                    opts)
        wall0 = _time.perf_counter()
        try:
            sol = opti.solve()
            value = sol.value
            stats = sol.stats()
        except RuntimeError as exc:  # e.g. a NaN in the evaluation
            if raise_on_fail:
                raise
            value = opti.debug.value
            stats = {**opti.stats(), "return_status": f"error: {str(exc).strip().splitlines()[-1][:200]}"}
        wall = _time.perf_counter() - wall0
        status = str(stats.get("return_status", "unknown"))
        success = bool(stats.get("success", False))
        if raise_on_fail and not success:
            raise RuntimeError(f"IPOPT did not converge: {status}")
        return self._result(value, stats, status, success, wall)

    def _result(self, value, stats, status, success, wall) -> CollocationResult:
        dae, N, d = self.dae, self.N, self.d
        X = np.array(value(self.Xs)).reshape(self.nx, N + 1)
        Xi = np.array(value(self.Xi)).reshape(self.nx * (d - 1), N) if d > 1 else np.zeros((0, N))
        Zs = np.array(value(self.Zs)).reshape(self.nz * d, N) if self.nz else np.zeros((0, N))
        p = self.p_num.copy()
        free_vals = {}
        for name, (s, expr) in self._free_vars.items():
            v = float(value(expr))
            p[dae.p_names.index(name)] = v
            free_vals[name] = v
        # collocation-point arrays (interval-major)
        Xc = np.zeros((self.nx, N, d))
        for j in range(d - 1):
            Xc[:, :, j] = Xi[j * self.nx:(j + 1) * self.nx]
        Xc[:, :, d - 1] = X[:, 1:]
        Zc = np.zeros((self.nz, N, d))
        for j in range(d):
            Zc[:, :, j] = Zs[j * self.nz:(j + 1) * self.nz]
        Xc, Zc = Xc.reshape(self.nx, N * d), Zc.reshape(self.nz, N * d)
        # algebraics at the mesh points: the last Radau point of each interval; at t0 a consistent solve
        Zm = np.zeros((self.nz, N + 1))
        Zm[:, 1:] = Zc[:, d - 1::d]
        u2m = np.zeros((2 * self.nu, N + 1))
        u2m[0::2] = self.u_mesh
        if self.nz and self.Z0 is not None:
            Zm[:, 0] = np.array(value(self.Z0)).ravel()
        elif self.nz:
            try:
                Zm[:, 0] = self._simulator().consistent_algebraics(self.t[0], X[:, 0], Zc[:, 0], u2m[:, 0], p)
            except Exception:  # noqa: BLE001 - fall back to the nearest collocation point
                Zm[:, 0] = Zc[:, 0]
        Y = np.array(dae.out_fun.map(N + 1)(self.t, X, Zm, u2m, np.tile(p[:, None], (1, N + 1))))
        q = np.array(value(self.QINT)).reshape(-1, N)
        E = np.concatenate([np.zeros((q.shape[0], 1)), np.cumsum(q, axis=1)], axis=1)
        x0 = dict(zip(dae.x_names, X[:, 0] * self._x_nom))
        obj = float(value(self.opti.f))
        return CollocationResult(dae, self.t.copy(), Y, self.t_colloc.copy(), Xc * self._x_nom[:, None],
                                 Zc * (self._z_nom[:, None] if self.nz else 1.0), E, p, free_vals, x0, status,
                                 success, int(stats.get("iter_count", -1)), wall, int(self.opti.nx),
                                 int(self.opti.ng), obj,
                                 {"iter_count": stats.get("iter_count"), "return_status": status,
                                  "t_wall_functions": float(sum(v for k, v in stats.items()
                                                                if k.startswith("t_wall_nlp")))}, value)

    def result_of(self, solved: CollocationResult) -> CollocationResult:
        """This transcription's part of the solution of the shared NLP that `solved` (the first one) came from."""
        self._finalise()
        return self._result(solved._value, solved.stats, solved.status, solved.success, solved.wall_s)

    @property
    def size(self) -> dict:
        self._finalise()
        return {"n_var": int(self.opti.nx), "n_con": int(self.opti.ng), "mesh_intervals": self.N,
                "degree": self.d}

    def resimulate(self, result: CollocationResult, options=None, names=None):
        """Re-run IDAS from the result's initial state with its parameters over the grid; returns
        (Solution, {name: max deviation / range})."""
        dt = np.diff(self.t_grid)
        if not np.allclose(dt, dt[0], rtol=1e-9, atol=0):
            raise ValueError("resimulate needs a uniform input grid")
        params = dict(zip(self.dae.p_names, result.p[:-1]))
        sol = self._simulator().run(float(self.t_grid[-1]), float(dt[0]), self._grid_inputs, params, False,
                                    options=options, x0=result.x0, t0=float(self.t_grid[0]))
        return sol, result.deviation(sol, names)


# ------------------------------------------------------------------------------------------------ mesh check
def _linearisation_functions(dae):
    s = dae.sym
    args = [s["t"], s["xs"], s["zs"], s["u2"], s["p"]]
    return cs.Function("lin", args, [cs.jacobian(s["ode"], s["xs"]), cs.jacobian(s["ode"], s["zs"]),
                                     cs.jacobian(s["alg"], s["xs"]), cs.jacobian(s["alg"], s["zs"])])


def reduced_jacobian(dae, t, xs, zs, u2, p, lin=None) -> np.ndarray:
    """A = f_x - f_z g_z^-1 g_x of the scaled DAE (the ODE after eliminating z by the implicit function theorem)."""
    lin = lin or _linearisation_functions(dae)
    fx, fz, gx, gz = (np.array(m) for m in lin(t, xs, zs, u2, p))
    if fz.size == 0 or gz.size == 0:
        return fx
    try:
        return fx - fz @ np.linalg.solve(gz, gx)
    except np.linalg.LinAlgError:
        raise ModelError(f"mesh_check: dg/dz is singular at t = {t:.4g} s (not index 1 there)") from None


def _points(dae, src, n_points, params):
    """[(t, xs, zs, u2, p)] sample points of a Solution-like source or of one state dict."""
    nu = len(dae.u)
    if hasattr(src, "t") and hasattr(src, "__getitem__") and not isinstance(src, dict):
        t = np.asarray(src.t)
        idx = np.unique(np.linspace(0, len(t) - 1, max(1, n_points)).round().astype(int))
        p = np.asarray(src.p, float).copy()
        out = []
        for k in idx:
            xs = np.array([src[n][k] for n in dae.x_names]) / dae.x_nom
            zs = np.array([src[n][k] for n in dae.z_names]) / dae.z_nom if dae.z else np.zeros(0)
            u2 = np.zeros(2 * nu)
            u2[0::2] = [src[n][k] for n in dae.u_names]
            pk = p.copy()
            pk[-1] = 0.0
            out.append((float(t[k]), xs, zs, u2, pk))
        return out
    if isinstance(src, dict):  # one operating point {name: SI} of states (algebraics solved if not given)
        from dcsim.solve.simulate import Simulator
        p = dae.p_values(params)
        xs = np.array(dae.start_fun(p)).ravel() / dae.x_nom
        for n, v in src.items():
            if n in dae.x_names:
                xs[dae.x_names.index(n)] = v / dae.x_nom[dae.x_names.index(n)]
        u2 = np.zeros(2 * nu)
        u2[0::2] = [src.get(n, 0.0) for n in dae.u_names]
        zs = np.array([src.get(d.name, d.start) for d in dae.z], float) / dae.z_nom if dae.z else np.zeros(0)
        if dae.z and not all(n in src for n in dae.z_names):
            zs = Simulator(dae).consistent_algebraics(0.0, xs, zs, u2, p)
        return [(float(src.get("t", 0.0)), xs, zs, u2, p)]
    raise TypeError("mesh_check needs a Solution (or CollocationResult) or a dict of state values")


def _mode_error(tab, lam, h, kind):
    """Relative error of one Radau step per natural time unit of the mode: per period (oscillatory) or per
    e-folding time (unstable)."""
    z = h * lam
    rel = abs(tab.stability(z)[0] * np.exp(-z) - 1.0)
    if kind == "oscillatory":
        steps = 2 * math.pi / (abs(lam.imag) * h)
    else:
        steps = 1.0 / (abs(lam.real) * h)
    return rel * max(steps, 1.0)


def _dt_max(tab, lam, kind, tol, h_start):
    """Largest step whose error per period (per e-folding) stays within tol: bracket by doubling, then bisect."""
    lo, hi = 0.0, max(h_start, 1e-12)
    while _mode_error(tab, lam, hi, kind) <= tol:
        lo, hi = hi, 2 * hi
        if hi > 1e6:
            return lo
    if lo == 0.0:
        lo = hi
        while lo > 1e-15 and _mode_error(tab, lam, lo, kind) > tol:
            lo /= 2
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if _mode_error(tab, lam, mid, kind) <= tol:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-4 * hi:
            break
    return lo


def mesh_check(dae, sol_or_state, dt, degree: int = 3, n_points: int = 5, tol: float = 0.01,
               zeta_max: float = 0.5, params: dict | None = None) -> dict:
    """Does a collocation mesh step dt resolve the dynamics of the linearised DAE?

    At n_points points of a Solution (or one operating point {name: SI value}) the reduced Jacobian
    A = f_x - f_z g_z^-1 g_x is formed and its eigenvalues classified:
    - oscillatory (Im != 0 and damping ratio zeta < zeta_max; the hydraulic resonance is one): must be resolved.
      (zeta_max = 0.5: a mode damped more loses over 97 % of its amplitude within one period, so its error cannot
      accumulate; it is treated like a real mode.)
      Rule: the relative error of the Radau IIA step amplification R(h lambda) against exp(h lambda), accumulated
      over one period, (T / h) |R(h lambda) exp(-h lambda) - 1| <= tol. R is the (d-1, d) Pade approximant, so
      the rule follows the collocation order; it also reports collocation points per period, d T / h.
    - unstable (Re > 0, growing by more than 10 % over the sampled run): same rule per e-folding time.
    - well damped or real and stable: Radau IIA is L-stable, so a step longer than their time constant damps them
      (they are then quasi-steady on this mesh); reported, never failing.
    Returns a dict with ok, dt_max (largest step passing every resolved mode), the modes and a text.
    """
    tab = radau_tableau(degree)
    lin = _linearisation_functions(dae)
    t_src = getattr(sol_or_state, "t", None)
    span = float(np.ptp(t_src)) if t_src is not None and np.size(t_src) > 1 else 0.0
    modes = []
    for (t, xs, zs, u2, p) in _points(dae, sol_or_state, n_points, params):
        A = reduced_jacobian(dae, t, xs, zs, u2, p, lin)
        lam, vec = np.linalg.eig(A)
        for k, lk in enumerate(lam):
            if lk.imag < 0:
                continue  # one of each conjugate pair
            mag = abs(lk)
            if mag == 0:
                continue
            zeta = -lk.real / mag
            # growing: by more than 10 % over the sampled run (a drift slower than that is neutral, e.g. a position)
            growing = lk.real > (0.1 / span if span > 0 else 1e-9 * max(1.0, mag))
            if lk.imag > 0 and zeta < zeta_max:
                kind = "oscillatory"
            elif growing:
                kind = "unstable"
            else:
                kind = "damped"
            v = np.abs(vec[:, k])
            part = [dae.x_names[i] for i in np.argsort(-v)[:3] if v[i] > 0.2 * v.max()]
            entry = {"t": t, "re": float(lk.real), "im": float(lk.imag), "abs": float(mag),
                     "f_Hz": float(lk.imag / (2 * math.pi)), "zeta": float(zeta), "kind": kind, "states": part,
                     "h_abs_lambda": float(dt * mag), "growing": bool(growing)}
            if kind == "damped":
                entry["ok"] = True
                entry["quasi_steady"] = bool(dt * mag > 1.0)
            else:
                err = _mode_error(tab, lk, dt, kind)
                entry["err"] = float(err)
                entry["ok"] = bool(err <= tol)
                entry["dt_max"] = float(_dt_max(tab, lk, kind, tol, dt))
                if kind == "oscillatory":
                    entry["points_per_period"] = float(degree * 2 * math.pi / (lk.imag * dt))
            modes.append(entry)
    resolved = [m for m in modes if m["kind"] != "damped"]
    ok = all(m["ok"] for m in resolved)
    dt_max = min((m["dt_max"] for m in resolved), default=float("inf"))
    osc = sorted([m for m in modes if m["kind"] == "oscillatory"], key=lambda m: -m["abs"])
    damped = sorted([m for m in modes if m["kind"] == "damped"], key=lambda m: -m["abs"])
    lines = [f"mesh check: Radau IIA degree {degree} (order {2 * degree - 1}), step {dt * 1e3:.4g} ms, "
             f"tolerance {tol:g} amplitude/phase error per period: {'OK' if ok else 'TOO COARSE'}"]
    if osc:
        m = osc[0]
        lines.append(f"  fastest oscillatory mode: {m['f_Hz']:.4g} Hz, zeta {m['zeta']:.3f} at t = {m['t']:.3g} s "
                     f"({', '.join(m['states'])}): {m['points_per_period']:.1f} collocation points per period, error "
                     f"per period {m['err']:.2e}; needs dt <= {m['dt_max'] * 1e3:.4g} ms")
    else:
        lines.append("  no lightly damped oscillatory mode found")
    growing = [m for m in modes if m["growing"]]
    # a real growing mode off equilibrium is what a moving state with a nonlinear spring shows (a spring that
    # stiffens as it is loaded); an oscillatory growing mode is a loop going unstable: only that one alarms
    drift = [m for m in growing if abs(m["im"]) < 1e-9 * m["abs"]]
    alarm = [m for m in growing if m not in drift]
    for m in [m for m in modes if m["kind"] == "unstable"][:3]:
        lines.append(f"  {'unstable' if m in alarm else 'real growing'} mode Re = {m['re']:.4g} 1/s "
                     f"({', '.join(m['states'])}): error per e-folding {m['err']:.2e}, needs dt <= "
                     f"{m['dt_max'] * 1e3:.4g} ms")
    if alarm:
        at = sorted({round(m["t"], 6) for m in alarm})
        lines.append(f"  WARNING: the linearised DAE has growing modes (Re > 0) at t = {at[:5]} s, e.g. "
                     + ", ".join(f"{m['re']:.3g}{m['im']:+.3g}j 1/s ({', '.join(m['states'])})" for m in alarm[:2])
                     + ": the loop is unstable or drifts there (not a mesh problem)")
    if drift:
        m = max(drift, key=lambda m: m["re"])
        lines.append(f"  note: real modes with Re > 0 (largest {m['re']:.3g} 1/s, {', '.join(m['states'])}) where states "
                     f"move off equilibrium, e.g. a nonlinear spring stiffening as it is loaded; not "
                     f"oscillatory, and the IDAS check shows whether anything really grows")
    if damped:
        m = damped[0]
        lines.append(f"  fastest damped mode |lambda| = {m['abs']:.4g} 1/s ({', '.join(m['states'])}): "
                     + ("quasi-steady on this mesh (L-stable Radau damps it; its transient is not resolved)"
                        if m["quasi_steady"] else "resolved"))
    if np.isfinite(dt_max):
        lines.append(f"  largest step passing every resolved mode: {dt_max * 1e3:.4g} ms")
    return {"ok": ok, "dt": dt, "degree": degree, "tol": tol, "dt_max": dt_max, "modes": modes,
            "growing": bool(growing),
            "fastest_oscillatory": osc[0] if osc else None, "text": "\n".join(lines)}
