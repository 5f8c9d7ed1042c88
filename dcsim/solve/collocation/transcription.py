"""Direct collocation (Radau IIA) of the very same frozen DAE that IDAS integrates, in casadi.Opti with IPOPT.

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
  forces, signals) are divided by their largest Jacobian entry w.r.t. the scaled unknowns at the initial guess
  (warm_start.py).
- Quadratures (the energy ledger's power terms) are collocated integrals with the Radau weights.

Periodicity releases the initial value of the periodic states instead of adding x(T) = x(0) on top of a fixed x0
(that would over-determine the problem).
"""
from __future__ import annotations

import casadi as cs
import numpy as np

from dcsim.core.assembly import DAE
from dcsim.core.component import ModelError, nearest
from dcsim.solve.collocation.ipopt import IpoptSolve
from dcsim.solve.collocation.result import quad_index
from dcsim.solve.collocation.tableau import radau_tableau
from dcsim.solve.collocation.warm_start import WarmStart


class Collocation(WarmStart, IpoptSolve):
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
        self.nx, self.nz, self.nu = len(dae.x), len(dae.z), len(dae.u)
        self._make_mesh(t_grid, refine)
        self._sample_inputs(inputs_fn)
        self._make_parameters(params, free, shared)
        self._make_variables(parallelization)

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

    def _make_mesh(self, t_grid, refine):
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
        self.N = len(self.h)
        self.t_colloc = (self.t[:-1, None] + self.h[:, None] * self.tab.tau[None, :]).ravel()  # interval-major

    def _sample_inputs(self, inputs_fn):
        """The inputs sampled on the grid, piecewise linear in between (as in Simulator.input_segments)."""
        dae, t_grid, N, nu = self.dae, self.t_grid, self.N, self.nu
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

    def _make_parameters(self, params, free, shared):
        """Parameters: fixed numbers, or decision variables scaled onto [0, 1] by their design bounds (shared
        with the first transcription of a joint NLP)."""
        dae = self.dae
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

    def _make_variables(self, parallelization):
        """The decision variables in the DAE's scaled variables and one mapped call of the interval over the mesh."""
        dae, opti, nx, nz, nu, N = self.dae, self.opti, self.nx, self.nz, self.nu, self.N
        self.Xs = opti.variable(nx, N + 1)  # mesh points
        self.Xi = opti.variable(nx * (self.d - 1), N) if self.d > 1 else cs.MX(0, N)  # interior points
        self.Zs = opti.variable(nz * self.d, N) if nz else cs.MX(0, N)
        self._x_nom = dae.x_nom
        self._z_nom = dae.z_nom if nz else np.zeros(0)
        self._interval = self._interval_function()
        fmap = self._interval.map(N, parallelization)
        U = cs.DM(self.u2_colloc().reshape(2 * nu * self.d, N, order="F")) if nu else cs.DM(0, N)
        self.COLL, self.ALG, self.QINT = fmap(self.Xs[:, :-1], self.Xi, self.Xs[:, 1:], self.Zs,
                                              cs.DM(self.t[:-1]).T, cs.DM(self.h).T, U, self.p_mx)
        self._out_colloc = None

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
            u0 = sim.input_segments(t_grid, inputs)[:, 0]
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
        return total if term is None else total[quad_index(self.dae, term)]

    def integral(self, values):
        """MX scalar: the Radau quadrature over the horizon of values (1, N d) given at the collocation points,
        e.g. col.integral(col.signal("ctrl.error") ** 2)."""
        w = cs.DM((self.h[:, None] * self.tab.b[None, :]).ravel()).T  # interval-major like t_colloc
        return cs.mtimes(w, cs.reshape(values, self.N * self.d, 1))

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

    # ---------------------------------------------------------------------------------------- the NLP
    def _finalise(self):
        """Add the collocation, algebraic, initial-state, periodicity and steady-start rows (once)."""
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

    @property
    def size(self) -> dict:
        self._finalise()
        return {"n_var": int(self.opti.nx), "n_con": int(self.opti.ng), "mesh_intervals": self.N,
                "degree": self.d}
