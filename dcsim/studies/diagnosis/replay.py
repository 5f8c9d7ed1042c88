"""Replaying a measured record on a model: the record's inputs become the cycle, the record's initial rest gives the
initial states, and every run starts with the same settling pre-roll (run_settled)."""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from dcsim.api import Model
from dcsim.core.component import nearest, walk
from dcsim.cycles.cycle import Cycle
from dcsim.cycles.signals import Samples
from dcsim.io.measured import MeasuredData
from dcsim.solve.simulate import SimulationError
from dcsim.studies.diagnosis.settings import REPLAY_ATOL, REPLAY_RTOL, DiagnosisError


@dataclass
class ReplayResult:
    Y: np.ndarray  # (n_signals, n_t) SI at the data times
    sol: object  # dcsim Solution on the simulation grid, pre-roll included (t >= t0 - t_pre)
    init: str  # how the run was initialised (run_settled)


class Replay:
    """Simulates one model on a measured record: inputs replayed, initial states from the record."""

    def __init__(self, model: Model, data: MeasuredData, rtol=REPLAY_RTOL, atol=REPLAY_ATOL, t_pre=0.5):
        self.model, self.data = model, data
        dae = model.dae
        self.dae = dae
        # the record's inputs are samples: replayed straight between them, as measured (a C2 spline through the
        # samples would add an overshoot at every fast ramp that the rig never saw). Interpreted: compiled, this
        # restarted path integrates only 1.6x faster (IDAS's own work per step dominates), not worth a compile per
        # candidate. The algebraics are IDAS's interpolated values (within its tolerance, far below sensor noise).
        # No energy ledger: a replay is compared with the record's signals only, and the quadratures (outside the
        # error test: the same trajectory) were a quarter of the work of every run. IDAS's error test on the states
        # only (in an index-1 DAE the algebraics follow from them): at every sample the straight inputs' kink puts
        # a jump in the algebraics' derivatives that their error test answers with tiny steps; a tighter rtol on
        # the states (settings.REPLAY_RTOL) is then both cheaper and closer to the exact trajectory
        self.opts = model.solver_options(rtol=rtol, atol=atol, chunk=250, inputs="linear", compile=False,
                                         polish_outputs=False, quadratures=False, algebraic_error_test=False)
        t = data.t
        self.t0, self.t_end = float(t[0]), float(t[-1])
        self.dt = data.dt
        self.uniform = data.uniform()
        n = int(round((self.t_end - self.t0) / self.dt))
        self.grid = self.t0 + self.dt * np.arange(n + 1)
        self.t_end = float(self.grid[-1])
        units = {d.name: d.unit for d in dae.u}
        signals = {name: Samples(t, v) for name, v in data.inputs.items()}
        self.cycle = Cycle("replay", self.t_end - self.t0, self.dt, source=str(data.path), signals=signals)
        self.inputs = self.cycle.bind(units)
        self.t_pre = t_pre
        self.names = data.names
        self.x0 = initial_states(dae, data)
        self.x0.update(measured_pose(model, data))
        self.base_params = {d.name: d.owner.values[d.name.rsplit(".", 1)[1]] for d in dae.p}
        self.wall = 0.0
        self.runs = 0
        self.steps = 0  # IDAS steps of every run (pre-rolls included)
        self.jacobians = 0  # Jacobians of a fit's residuals on this replay (fit.Problem.jacobian), and their runs
        self.jacobian_runs = 0

    def params(self, values: dict | None = None) -> dict:
        p = dict(self.base_params)
        for k, v in (values or {}).items():
            if k not in p:
                raise DiagnosisError(f"parameter {k} is not in the model's equations{nearest(k, p)}")
            p[k] = v
        return p

    def run(self, values: dict | None = None) -> ReplayResult | None:
        """Simulate with parameter values {dotted name: SI}. None when IDAS fails (a parameter far off)."""
        w0 = time.perf_counter()
        self.runs += 1
        try:
            sol, n_pre, init = run_settled(self.model, self.t0, self.t_end, self.dt, self.inputs,
                                           self.params(values), self.x0, self.opts, self.t_pre)
        except SimulationError:
            return None
        finally:
            self.wall += time.perf_counter() - w0
        self.steps += int(sol.solver.get("steps", 0)) + int(sol.solver.get("pre_roll_steps", 0))
        Y = np.empty((len(self.names), len(self.data.t)))
        for i, name in enumerate(self.names):
            y = sol[name][n_pre:]
            Y[i] = y if (self.uniform and len(y) == len(self.data.t)) else np.interp(self.data.t, sol.t[n_pre:], y)
        return ReplayResult(Y, sol, init)


def initial_states(dae, data: MeasuredData) -> dict:
    """Measured states at the start: the mean over the initial rest (inputs constant, at most 0.5 s)."""
    still = rest_samples(data)
    x0 = {}
    names = set(dae.x_names)
    for name, y in data.measurements.items():
        if name in names:
            seg = y[:still]
            seg = seg[np.isfinite(seg)]
            if seg.size:
                x0[name] = float(np.mean(seg))
    return x0


def measured_pose(model: Model, data: MeasuredData) -> dict:
    """A machine's linkage pose at the start from the measured cylinder strokes ('<drive>_cyl.rod.x', the mean
    over the initial rest): its joint angles are the held states, but a record measures strokes (empty for a
    component model, or a record without strokes)."""
    machine = model.machine
    if machine is None or not hasattr(machine, "pose_from_strokes"):
        return {}
    still = rest_samples(data)
    strokes = {}
    for drive in machine.mech.actuator_names:
        y = data.measurements.get(f"{drive}_cyl.rod.x")
        if y is not None and np.isfinite(y[:still]).any():
            strokes[drive] = float(np.nanmean(y[:still]))
    if not strokes:
        return {}
    names = set(model.dae.x_names)
    out = {}
    for c in walk(model.system):
        if type(c).__name__ == "PlanarLinkage":
            pose = machine.pose_from_strokes(strokes)
            out.update({f"{c.path}.q_{j}": q for j, q in pose.items() if f"{c.path}.q_{j}" in names})
    return out


def rest_samples(data: MeasuredData) -> int:
    """The samples of the record's initial rest: until the first input moves, at most 0.5 s."""
    t = data.t
    n = len(t)
    still = n
    for v in data.inputs.values():
        span = np.nanmax(v) - np.nanmin(v)
        moved = np.flatnonzero(np.abs(v - v[0]) > 1e-6 * max(span, 1e-12))
        if moved.size:
            still = min(still, int(moved[0]))
    return max(1, min(still, int(np.searchsorted(t, t[0] + 0.5)) + 1, n))


def run_settled(model: Model, t0, t_end, dt, inputs, params, x0, opts, t_pre=0.5):
    """(Solution from t0 - t_pre, number of pre-roll points, how it was initialised).

    One deterministic procedure for every run, so that a fit's objective stays continuous in the parameters and a
    synthetic record and its diagnosis start alike: the run starts t_pre seconds before the record with the inputs
    held at their t0 values and lets the model settle from its start values (measured states x0 in their place).
    The states a steady start would hold (positions, accumulator charge) drift a little while the rest settles; when
    x0 gives their measured values at t0, a first short pre-roll measures that drift and the run starts from
    x0 - drift, so they arrive at t0 where they were measured. The drift is measured at every parameter set: it
    depends on them (a leak drains the accumulator during the pre-roll), and a drift taken from other parameters
    would hand the fit a spurious knob on the initial state. (A Newton steady start would be exact, but with
    Stribeck friction, tanh(gamma v) with gamma = 1000 s/m, it fails from ordinary start values, and switching
    between two initialisations inside a fit makes the least-squares objective jump.)"""
    sim = model.simulator
    dae = model.dae
    x0 = dict(x0 or {})
    n_pre = max(1, int(round(t_pre / dt)))
    t_start = t0 - n_pre * dt

    def held(t):
        return inputs(np.maximum(np.asarray(t, float), t0))

    start = dict(x0)
    pre_steps = 0
    fixed = [d.name for d in dae.x if d.steady == "fixed" and d.name in x0]
    how = f"settled {n_pre * dt:g} s with the inputs held"
    if fixed:
        try:
            pre = sim.run(t0, dt, held, params, False, opts, x0=start, t0=t_start)
        except SimulationError as exc:
            raise SimulationError(f"no initial state for the record: the model does not settle with the inputs "
                                  f"held at their first values ({exc})") from None
        drift = {name: float(pre[name][-1]) - x0[name] for name in fixed}
        pre_steps = int(pre.solver.get("steps", 0))
        for name in fixed:
            start[name] = x0[name] - drift[name]
        how += ", " + ", ".join(fixed) + " started so as to reach their measured values at t0"
    try:
        sol = sim.run(t_end, dt, held, params, False, opts, x0=start, t0=t_start)
    except SimulationError as exc:
        if exc.partial is not None and exc.partial.t[-1] < t0:
            raise SimulationError(f"no initial state for the record: the model does not settle with the inputs "
                                  f"held at their first values ({exc})") from None
        raise
    sol.solver["pre_roll_steps"] = pre_steps
    return sol, n_pre, how


class SolutionTail:
    """A Solution seen from its n-th point on (the record after the pre-roll)."""

    def __init__(self, sol, n):
        self._sol, self._n = sol, n
        self.t = sol.t[n:]

    def __getitem__(self, name):
        return self._sol[name][self._n:]

    def __contains__(self, name):
        return name in self._sol
