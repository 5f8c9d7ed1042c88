"""IDAS integrators of a frozen DAE whose inputs are a C2 spline of time inside the residual (solve/inputs.py).

The cycle's spline coefficients, its t0 and h are parameters appended after the DAE's own (whose last is t_offset),
so one integrator serves every chunk of a run, every parameter change and every cycle that fits the same spline
bucket. The residual is one SX expression (the DAE function inlined, the spline one call node): expanded, since an
MX Jacobian is about 10x slower. Compiled to C where a compiler exists (solve/compiled.py).
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as cs
import numpy as np

from dcsim.core.assembly import DAE
from dcsim.solve import compiled, inputs


def segments(grid: np.ndarray, samples: np.ndarray) -> np.ndarray:
    """(2 n_u, N): per interval the offset and slope of the piecewise-linear signal through the samples, so that
    offset + slope * t is the sample at both ends of the interval (the DAE's u2 form)."""
    out = np.zeros((2 * samples.shape[0], len(grid)))
    for k, v in enumerate(samples):
        slope = np.zeros_like(grid)
        if len(grid) > 1:
            slope[:-1] = np.diff(v) / np.diff(grid)
            slope[-1] = slope[-2]
        out[2 * k] = v - slope * grid
        out[2 * k + 1] = slope
    return out


@dataclass
class SplineRun:
    """One run's spline: the bucket, the parameter tail (t0, h, coefficients), what the model saw on the grid."""

    nb: int
    params: np.ndarray
    segments: np.ndarray  # (2 n_u, N + 1) u2 form through the spline's values at the output points


class SmoothIntegrators:
    def __init__(self, dae: DAE):
        self.dae = dae
        self._cache: dict = {}
        self._compile_s = 0.0
        self._interpreted: set = set()  # integrator keys that fell back to interpreted (no cache yet, failed)
        self._used: set = set()  # integrator keys this run used (take_compile_s resets it)
        self._out = None  # the compiled output function, built on first use

    def prepare(self, grid: np.ndarray, samples: np.ndarray, opts) -> SplineRun | None:
        """The spline of the sampled inputs for a run on `grid`; None for the piecewise-linear path."""
        if opts.inputs == "linear":
            return None
        if opts.inputs != "spline":
            raise ValueError(f"solver option inputs: expected 'spline' or 'linear', got {opts.inputs!r}")
        n = len(grid) - 1
        h = float(grid[1] - grid[0])
        nb = inputs.bucket(n)
        n_u = samples.shape[0]
        coef = inputs.coefficients(samples, nb) if n_u else np.zeros(0)
        seen = inputs.evaluate(coef, n_u, grid, grid[0], h) if n_u else samples
        return SplineRun(nb, np.concatenate([[grid[0], h], coef]), segments(grid, seen))

    def take_compile_s(self) -> float:
        """Seconds spent compiling since the last call (0 when every library came from the cache)."""
        value, self._compile_s = self._compile_s, 0.0
        return value

    def take_ran_compiled(self) -> bool:
        """Whether every integrator used since the last call ran compiled (not a background compile's
        interpreted stand-in, not a failed compile's)."""
        used, self._used = self._used, set()
        return bool(used) and not (used & self._interpreted)

    def integrator(self, dt: float, n: int, nb: int, opts) -> cs.Function:
        key = (round(dt, 12), n, nb, opts.key())
        if key not in self._cache:
            self._cache[key] = self._build(key, dt, n, nb, opts)
        self._used.add(key)
        return self._cache[key]

    def _build(self, key, dt, n, nb, opts) -> cs.Function:
        problem = self.problem(nb)
        o = {"abstol": opts.atol, "reltol": opts.rtol, "calc_ic": False, "max_num_steps": opts.max_num_steps,
             "quad_err_con": False, "suppress_algebraic": not opts.algebraic_error_test}
        if opts.max_step > 0:
            o["max_step_size"] = opts.max_step
        grid = dt * np.arange(1, n + 1)
        F = None
        if compiled.enabled(opts.compile):
            F = self._jit_build(lambda jit: cs.integrator("F", "idas", problem, 0.0, grid, {**o, **jit}),
                                ("compiled", self.dae.name, nb), "the DAE functions",
                                integrator_fingerprint(problem, grid, o))
        if F is None:
            self._interpreted.add(key)
            F = cs.integrator("F", "idas", problem, 0.0, grid, o)
        return F

    def output_function(self, compile_requested: bool) -> cs.Function:
        """The DAE's output function (every reported signal from t, x, z, u, p), compiled through the cache where
        compiling is on: it runs once per output point, and interpreted it cost as much as the integration."""
        if not compiled.enabled(compile_requested):
            return self.dae.out_fun
        if self._out is None:
            f = self.dae.out_fun
            args = f.sx_in()
            self._out = self._jit_build(
                lambda jit: cs.Function("out_c", args, f.call(args), f.name_in(), f.name_out(), jit),
                ("compiled-out", self.dae.name), "the output map", b"out_c\0" + f.serialize().encode()) or f
        return self._out

    def _jit_build(self, make, key, what: str, fingerprint: bytes) -> cs.Function | None:
        """make(jit options) compiled through the cache (compiled.build); None where it runs interpreted."""
        F, compile_s = compiled.build(make, key, what, self.dae.name, fingerprint)
        self._compile_s += compile_s
        return F

    def problem(self, nb: int) -> dict:
        """The integrator's DAE dict: inputs from the spline at t + t_offset, no u."""
        s = self.dae.sym
        n_u = len(self.dae.u)
        t0 = cs.SX.sym("spline_t0")
        h = cs.SX.sym("spline_h")
        c = cs.SX.sym("spline_c", n_u * inputs.n_coefficients(nb) if n_u else 0)
        if n_u:
            u = inputs.spline_function(n_u, nb)((s["t"] + s["p"][-1] - t0) / h, c)
            u2 = cs.vertcat(*[v for k in range(n_u) for v in (u[k], 0)])
        else:
            u2 = cs.SX(0, 1)
        ode, alg, quad = self.dae.dae_fun(s["t"], s["xs"], s["zs"], u2, s["p"])
        return {"t": s["t"], "x": s["xs"], "z": s["zs"], "p": cs.vertcat(s["p"], t0, h, c), "ode": ode, "alg": alg,
                "quad": quad}


def integrator_fingerprint(problem: dict, grid: np.ndarray, options: dict) -> bytes:
    """What determines the integrator cs.integrator("F", "idas", problem, 0.0, grid, options) builds: its
    expressions serialized, the grid's bits and the options (compiled.build saves and finds the whole function by
    it, before any C code is generated)."""
    f = cs.Function("dae", [problem[k] for k in ("t", "x", "z", "p")], [problem[k] for k in ("ode", "alg", "quad")],
                    ["t", "x", "z", "p"], ["ode", "alg", "quad"])
    return b"\0".join([b"F idas 0.0", f.serialize().encode(), np.asarray(grid, dtype=float).tobytes(),
                        repr(sorted(options.items())).encode()])


def output_map(f: cs.Function, n: int) -> cs.Function:
    """f mapped over n output points; the parameters (f's last input) are one column for all of them."""
    return f.map(f"{f.name()}_map", "serial", n, [f.n_in() - 1], [])


def evaluate_map(F: cs.Function, args: list) -> np.ndarray:
    """F(*args)[0] as a numpy array, read and written in place through CasADi's function buffer: converting the
    (n_y x n) result to and from CasADi matrices cost several times the evaluation itself."""
    if not (F.sparsity_out(0).is_dense() and all(F.sparsity_in(i).is_dense() for i in range(F.n_in()))):
        return np.array(F(*args)[0] if F.n_out() > 1 else F(*args))
    flat = [np.array(a, dtype=float).ravel(order="F") for a in args]  # column-major, like CasADi's storage
    out = np.zeros(F.numel_out(0))
    buf, trigger = F.buffer()
    for i, a in enumerate(flat):
        buf.set_arg(i, memoryview(a))
    buf.set_res(0, memoryview(out))
    trigger()
    return out.reshape(F.size_out(0), order="F")
