"""The integration loop: one cached IDAS integrator advanced chunk by chunk (time enters through the t_offset
parameter), so a long run shows progress, a failure keeps everything computed before it, and parameter changes
never rebuild. A chunk IDAS fails on is gone through again one output step at a time, every step that succeeds
kept; if that fails too, the failure reported is the chunk's (the first, usually the informative one) with the
retry's added. What IDAS writes to stderr goes to the log (newton.solver_output_to_log).

Each chunk starts IDAS afresh from the last output point, whose z IDAS interpolated: it meets 0 = g(x, z) only to
the interpolation error (solve/polish.py). Where a small conductance joins a pressure to a flow (a pilot-opened
check valve at rest, about 3e-8 m3/s/Pa: a pressure's tolerance of 1e-6 x 100 bar = 10 Pa is 290x a flow's 1e-6 x
1e-3 m3/s), an interpolation error well inside the pressure's tolerance is a flow several times off its own; the
algebraic error test of the fresh start then sees a jump that no step size shrinks (the 4q rig with a 10 L
accumulator, t = 8 s: the A side's flows 8x their weight off, IDA_ERR_FAIL at h = 5e-11 s). So a chunk that fails
is first run again from z put back on g = 0 with the states held (a few Newton steps); runs that never fail are
unchanged.
"""
from __future__ import annotations

import time as _time
from dataclasses import dataclass, field

import casadi as cs
import numpy as np

from dcsim.foundations import interrupts
from dcsim.solve.newton import solver_output_to_log
from dcsim.solve.smooth import SmoothIntegrators


class Integrators:
    """IDAS integrators of one DAE cached by (output step, count, options): piecewise-linear inputs through u,
    or the inputs' spline inside the residual (solve/smooth.py)."""

    def __init__(self, dae):
        self.dae = dae
        self.linear: dict = {}
        self.smooth = SmoothIntegrators(dae)
        self._consistent: dict = {}  # {spline bucket or None: (g, dg/dz) of the integrator's problem}

    def __len__(self) -> int:
        return len(self.linear) + len(self.smooth._cache)

    def integrator(self, dt: float, n: int, opts) -> cs.Function:
        key = (round(dt, 12), n, opts.key())
        if key not in self.linear:
            s = self.dae.sym
            dae = {"t": s["t"], "x": s["xs"], "z": s["zs"], "u": s["u2"], "p": s["p"], "ode": s["ode"],
                   "alg": s["alg"]}
            if opts.quadratures:
                dae["quad"] = s["quad"]
            o = {"abstol": opts.atol, "reltol": opts.rtol, "calc_ic": False, "max_num_steps": opts.max_num_steps,
                 "quad_err_con": False, "suppress_algebraic": not opts.algebraic_error_test}
            if opts.max_step > 0:
                o["max_step_size"] = opts.max_step
            grid = dt * np.arange(1, n + 1)
            self.linear[key] = cs.integrator("F", "idas", dae, 0.0, grid, o)
        return self.linear[key]

    def consistent_z(self, x, z, p, nb=None, u=None, iterations: int = 8):
        """z with 0 = g(x, z) at the integrator's t = 0 (p: its parameters, u: the linear inputs' (value, slope)
        pairs, None with the spline), by Newton's method from z with x held; z as it was where Newton does not
        bring the residual down by 1e-3."""
        if nb not in self._consistent:
            if nb is None:
                s = self.dae.sym
                args, alg, zs = [s["zs"], s["xs"], s["p"], s["u2"], s["t"]], s["alg"], s["zs"]
            else:
                pr = self.smooth.problem(nb)
                args, alg, zs = [pr["z"], pr["x"], pr["p"], cs.SX.sym("u2", 0), pr["t"]], pr["alg"], pr["z"]
            self._consistent[nb] = cs.Function("g_restart", args, [alg, cs.jacobian(alg, zs)])
        g = self._consistent[nb]
        u = np.zeros(0) if u is None else u
        z_new = np.array(z, float)
        for _ in range(iterations):
            r, J = (np.array(v) for v in g(z_new, x, p, u, 0.0))
            try:
                step = np.linalg.solve(J, r.ravel())
            except np.linalg.LinAlgError:  # a singular dg/dz: no better start than IDAS's own
                return z
            if not np.all(np.isfinite(step)):
                return z
            z_new = z_new - step
            if np.abs(step).max() < 1e-12:
                return z_new
        r = np.array(g(z_new, x, p, u, 0.0)[0]).ravel()
        return z_new if np.abs(r).max() < np.abs(np.array(g(z, x, p, u, 0.0)[0])).max() * 1e-3 else z


@dataclass
class Record:
    """What the loop computed: states, algebraics, quadratures and inputs per output point (scaled)."""

    X: list
    Z: list
    Q: list
    U: list
    k: int = 0  # output points done after the first
    steps: int = 0
    counts: dict = field(default_factory=lambda: {"n_res": 0, "n_jac": 0, "cpu_s": 0.0})
    retried: list = field(default_factory=list)  # start times of chunks that failed once (run again from z on g = 0)


class IntegrationFailed(Exception):
    """IDAS failed: the record up to the last good output point, the chunk's failure and the retry's (or None)."""

    def __init__(self, record: Record, first: Exception, t_first: float, retry: Exception | None = None,
                 t_retry: float | None = None):
        super().__init__(str(first))
        self.record, self.first, self.t_first, self.retry, self.t_retry = record, first, t_first, retry, t_retry


class Stopped(Exception):
    """A stop request (SIGINT / SIGTERM) during the loop: the record so far."""

    def __init__(self, record: Record, signum):
        super().__init__("stopped")
        self.record, self.signum = record, signum


def integrate(integrators: Integrators, grid, u_pl, spline, p, opts, xs, zs, n_quad, progress=None) -> Record:
    """Integrate from grid[0] to grid[-1] from (xs, zs); raises IntegrationFailed or Stopped with the record."""
    rec = Record([xs], [zs], [np.zeros(n_quad)], [u_pl[:, 0]])
    dt = float(grid[1] - grid[0])
    n_total = len(grid) - 1

    def advance(n, consistent=False):
        k = rec.k
        p_chunk = p.copy()
        p_chunk[-1] = grid[k]
        if consistent:  # a fresh start from z on g = 0 (the module's docstring says why)
            if spline is None:  # u_pl: the (value, slope) pairs of the linear inputs
                rec.Z[-1] = integrators.consistent_z(rec.X[-1], rec.Z[-1], p_chunk, None, u_pl[:, k])
            else:
                rec.Z[-1] = integrators.consistent_z(rec.X[-1], rec.Z[-1], np.concatenate([p_chunk, spline.params]),
                                                     spline.nb)
        # built (or loaded) before IDAS's output is captured: what the build says (compiled, not compiled yet and
        # compiling in the background) is a note for the user, not a line in the log
        if spline is None:
            F = integrators.integrator(dt, n, opts)
        else:
            F = integrators.smooth.integrator(dt, n, spline.nb, opts)
        with solver_output_to_log("IDAS"):
            cpu = _time.process_time()
            if spline is None:
                res = F(x0=rec.X[-1], z0=rec.Z[-1], p=p_chunk, u=u_pl[:, k:k + n])
            else:
                res = F(x0=rec.X[-1], z0=rec.Z[-1], p=np.concatenate([p_chunk, spline.params]))
        rec.counts["cpu_s"] += _time.process_time() - cpu
        stats = F.stats()
        rec.counts["n_res"] += int(stats.get("n_call_daeF", 0))
        rec.counts["n_jac"] += int(stats.get("n_call_jacF", 0))
        xf, zf, qf = (np.array(res[key]) for key in ("xf", "zf", "qf"))
        if qf.shape[0] < n_quad:  # quadratures off (SolverOptions.quadratures): no energy ledger
            qf = np.full((n_quad, n), np.nan)
        if not (np.all(np.isfinite(xf)) and np.all(np.isfinite(zf))):
            raise RuntimeError("non-finite values in the solution")
        rec.X.extend(xf.T)
        rec.Z.extend(zf.T)
        rec.Q.extend(qf.T + rec.Q[-1])
        rec.U.extend(u_pl[:, k:k + n].T)
        rec.steps += int(stats.get("nsteps", 0))
        rec.k += n

    def stop_requested(exc) -> bool:
        return bool(interrupts.requested()) or "KeyboardInterrupt" in str(exc)

    try:
        while rec.k < n_total:
            n = min(opts.chunk, n_total - rec.k)
            t_chunk = float(grid[rec.k])
            try:
                advance(n)
            except RuntimeError as exc:
                if stop_requested(exc):
                    raise KeyboardInterrupt from None  # a stop request, never a numerical failure to retry
                rec.retried.append(t_chunk)
                try:  # the same chunk from a consistent z
                    advance(n, consistent=True)
                except RuntimeError as again:
                    if stop_requested(again):
                        raise KeyboardInterrupt from None
                    if n == 1:
                        raise IntegrationFailed(rec, exc, t_chunk) from None
                    # find the failing output step: one step at a time, each from a consistent z, keeping every
                    # step that succeeds
                    end = rec.k + n
                    while rec.k < end:
                        try:
                            advance(1, consistent=True)
                        except RuntimeError as again:
                            if stop_requested(again):
                                raise KeyboardInterrupt from None
                            raise IntegrationFailed(rec, exc, t_chunk, again, float(grid[rec.k])) from None
            interrupts.check()
            if progress:
                progress(grid[rec.k], grid[-1])
    except KeyboardInterrupt as exc:  # SIGINT / SIGTERM (interrupts.Interrupted): keep what was computed
        raise Stopped(rec, getattr(exc, "signum", None) or interrupts.requested()) from None
    return rec
