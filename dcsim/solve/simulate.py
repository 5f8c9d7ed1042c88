"""IDAS simulation of a frozen DAE: the Simulator coordinates one job per module.

- solve/initial.py: consistent initial conditions at t0 from the real inputs (CasADi's own calc_ic ignores u).
- solve/steady.py: the optional steady-state start, x' = 0 for the states declared 'free' (pressures,
  velocities), keeping the 'fixed' ones (positions) at their start values.
- solve/integrate.py: the run integrated in chunks by one cached integrator (time enters through the t_offset
  parameter), so a long run shows progress, a failure keeps everything computed before it, and parameter changes
  never rebuild.
- solve/polish.py: the algebraics at the output times put back on g = 0; solve/failure.py: what a failure says.
Absolute tolerances are per variable through the nominal scaling: atol acts on x / x_nominal.
"""
from __future__ import annotations

import signal
import time as _time

import casadi as cs
import numpy as np

from dcsim.core.assembly import DAE
from dcsim.core.component import ModelError, nearest
from dcsim.foundations import interrupts
from dcsim.foundations.blas import one_blas_thread
from dcsim.solve import compiled, failure
from dcsim.solve.errors import NoStartError, SimulationError, SteadyStartError
from dcsim.solve.initial import InitialConditions
from dcsim.solve.integrate import IntegrationFailed, Integrators, Stopped, integrate
from dcsim.solve.newton import solver_output_to_log
from dcsim.solve.options import SolverOptions, per_variant
from dcsim.solve.polish import OutputPolish
from dcsim.solve.smooth import evaluate_map, output_map, segments
from dcsim.solve.solution import Solution
from dcsim.solve.steady import SteadyStart

__all__ = ["NoStartError", "SimulationError", "Simulator", "SolverOptions", "SteadyStartError", "per_variant"]


class Simulator:
    """Owns the cached CasADi functions of one DAE (integrators, start solvers, output maps) and runs it."""

    def __init__(self, dae: DAE):
        self.dae = dae
        self._integrators = Integrators(dae)
        self._smooth = self._integrators.smooth
        self._ic = None
        self._steady = None
        self._out_maps: dict = {}
        self._polish = None
        self._starts: dict = {}  # (parameters, t0, inputs at t0, x0, steady) -> (xs, zs): a repeated run's start
        self.last_spline = None  # the SplineRun of the last run (None: piecewise-linear inputs)
        self.last_start: dict = {}  # how the last start was found (solver counts, method)

    # ------------------------------------------------------------------------------- functions
    def integrator(self, dt: float, n: int, opts: SolverOptions) -> cs.Function:
        return self._integrators.integrator(dt, n, opts)

    @property
    def initial(self) -> InitialConditions:
        if self._ic is None:
            self._ic = InitialConditions(self.dae)
        return self._ic

    @property
    def steady(self) -> SteadyStart:
        if self._steady is None:
            self._steady = SteadyStart(self.dae, self.initial, self._settle)
        return self._steady

    def out_map(self, n: int, compile_requested: bool = True) -> cs.Function:
        key = (n, compiled.enabled(compile_requested))
        if key not in self._out_maps:
            self._out_maps[key] = output_map(self._smooth.output_function(compile_requested), n)
        return self._out_maps[key]

    # ------------------------------------------------------------------------------- initial conditions
    def initial_state(self, p: np.ndarray, t0: float, u0: np.ndarray, steady: bool, x0: dict | None = None):
        dae = self.dae
        x_si = np.array(dae.start_fun(p)).ravel()
        for name, value in (x0 or {}).items():
            if name not in dae.x_names:
                raise ModelError(f"x0: '{name}' is no state of {dae.name}{nearest(name, dae.x_names)}; states: "
                                 f"{', '.join(dae.x_names[:12])}{', ...' if len(dae.x_names) > 12 else ''}")
            x_si[dae.x_names.index(name)] = value
        xs = x_si / dae.x_nom
        zs_guess = self.initial.guess()
        for solver in (self.initial, self.steady) if steady else (self.initial,):
            solver.counts = dict.fromkeys(solver.counts, 0)  # last_start: the counts of this start alone
        with solver_output_to_log("start"):
            if steady:
                xs, zs_guess = self.steady.solve(xs, u0, p, t0)
            zs = self.consistent_algebraics(t0, xs, zs_guess, u0, p)
        self.last_start = {"initial": dict(self.initial.counts),
                           **({"steady": dict(self.steady.counts), "steady_method": self.steady.last_method}
                              if steady else {})}
        return xs, zs

    def _settle(self, xs, zs, u0, p, t0, duration=2.0, n=20):
        """Integrate `duration` seconds with the inputs held at their t0 values; None if that fails too."""
        u_frozen = u0.copy()
        u_frozen[0::2] = u0[0::2] + u0[1::2] * t0  # offset at t0, zero slope
        u_frozen[1::2] = 0.0
        F = self.integrator(duration / n, n, SolverOptions(rtol=1e-4, atol=1e-4))
        p_settle = p.copy()
        p_settle[-1] = t0
        try:
            with solver_output_to_log("settle"):
                res = F(x0=xs, z0=zs, p=p_settle, u=np.tile(u_frozen[:, None], (1, n)))
        except RuntimeError:
            return None
        return np.array(res["xf"])[:, -1].copy(), np.array(res["zf"])[:, -1].copy()

    def consistent_algebraics(self, t0, xs, zs_guess, u0, p):
        return self.initial.consistent(t0, xs, zs_guess, u0, p)

    # ------------------------------------------------------------------------------- run
    def run(self, t_end: float, dt: float, inputs=None, params: dict | None = None, steady_start=False,
            options: SolverOptions | None = None, x0: dict | None = None, progress=None, t0: float = 0.0) -> Solution:
        """Integrate from t0 to t_end, output every dt. `inputs(t_grid) -> {input name: values}` (SI)."""
        with one_blas_thread():  # the start's and the polish's small dense solves (foundations/blas.py)
            return self._run(t_end, dt, inputs, params, steady_start, options, x0, progress, t0)

    def _run(self, t_end, dt, inputs, params, steady_start, options, x0, progress, t0) -> Solution:
        dae = self.dae
        opts = options or SolverOptions()
        p = dae.p_values(params)
        n_total = int(round((t_end - t0) / dt))
        if n_total < 1:
            raise ValueError(f"t_end {t_end} must exceed t0 {t0} by at least one output step {dt}")
        grid = t0 + dt * np.arange(n_total + 1)
        spline = self._smooth.prepare(grid, self.sample_inputs(grid, inputs), opts)
        self._smooth.take_ran_compiled()  # forget the integrators of an earlier run (one that failed kept them)
        self.last_spline = spline  # what the last run fed the DAE (scripts/bench.py reruns it on other solvers)
        u_pl = self.input_segments(grid, inputs) if spline is None else spline.segments
        wall0 = _time.perf_counter()
        xs, zs = self.start(p, t0, u_pl[:, 0], steady_start, x0)
        n_quad = dae.dae_fun.size1_out(2)

        def solution(rec, upto):
            return self._solution(grid[:upto], rec.X, rec.Z, rec.Q, rec.U, p, opts, rec.steps,
                                  _time.perf_counter() - wall0)

        try:
            rec = integrate(self._integrators, grid, u_pl, spline, p, opts, xs, zs, n_quad, progress)
        except Stopped as stop:
            signum = stop.signum or signal.SIGINT
            raise interrupts.Interrupted(signum, float(grid[stop.record.k]), solution(stop.record, stop.record.k + 1)) \
                from None
        except IntegrationFailed as failed:
            k = failed.record.k
            raise SimulationError(failure.explain(dae, failed, u_pl[:, k], p),
                                  solution(failed.record, k + 1)) from None
        sol = solution(rec, len(grid))
        sol.solver["retried_chunks_from_s"] = rec.retried
        sol.solver["start"] = dict(self.last_start)  # which solvers found the start, with their iterations
        # cpu_s: process CPU inside IDAS (the integration proper); compile_s: C compile of this run's integrators
        # (0 on a cache hit); inputs: how the cycle entered the DAE
        ran_compiled = self._smooth.take_ran_compiled()  # False for a background compile's interpreted run
        sol.solver.update({**rec.counts, "compile_s": self._smooth.take_compile_s(), "inputs": opts.inputs if spline
                           is not None else "linear", "compiled": bool(spline is not None and ran_compiled),
                           "algebraic_error_test": opts.algebraic_error_test})
        return sol

    def sample_inputs(self, grid, inputs) -> np.ndarray:
        """(n_u, len(grid)) the cycle's input values (SI) on the grid; inputs the cycle does not drive are 0."""
        dae = self.dae
        values = inputs(grid) if inputs is not None else {}
        unknown = set(values) - set(dae.u_names)
        if unknown:
            raise ValueError(f"the cycle drives signals the model does not have: {sorted(unknown)}; model inputs: "
                             f"{dae.u_names}")
        return np.array([np.broadcast_to(np.asarray(values.get(name, 0.0), dtype=float), grid.shape)
                         for name in dae.u_names]).reshape(len(dae.u), len(grid))

    def input_segments(self, grid, inputs) -> np.ndarray:
        """(2 n_u, N): per interval the offset and slope of the piecewise-linear input through the grid values."""
        return segments(grid, self.sample_inputs(grid, inputs))

    def start(self, p, t0, u0, steady, x0):
        """initial_state, remembered: repeated runs of one design on one cycle (a benchmark, a sweep's repeat)
        start from the same consistent point without solving for it again."""
        key = (p.tobytes(), t0, np.asarray(u0).tobytes(), bool(steady), tuple(sorted((x0 or {}).items())))
        if key not in self._starts:
            if len(self._starts) > 64:
                self._starts.clear()
            self._starts[key] = self.initial_state(p, t0, u0, steady, x0)
        xs, zs = self._starts[key]
        return xs.copy(), zs.copy()

    def _solution(self, grid, X, Z, Q, U, p, opts, steps, wall) -> Solution:
        n = len(X)
        X = np.array(X).T
        Z = np.array(Z).T if self.dae.z else np.zeros((0, n))
        U = np.array(U).T if self.dae.u else np.zeros((0, n))
        tt = grid[:n]
        if n and Z.shape[0] and opts.polish_outputs:
            Z = self.consistent_outputs(tt, X, Z, U, p)
        Y = evaluate_map(self.out_map(n, opts.compile), [tt, X, Z, U, p]) if n else None
        return Solution(self.dae, tt, Y, np.array(Q), p,
                        {"name": "idas", "wall_s": wall, "steps": steps, "rtol": opts.rtol, "atol": opts.atol})

    def consistent_outputs(self, tt, X, Z, U, p) -> np.ndarray:
        """The algebraics at the output times, made consistent with the states there (solve/polish.py)."""
        if self._polish is None:
            self._polish = OutputPolish(self.dae, self.initial.newton, self.initial.damped)
        return self._polish(tt, X, Z, U, p)
