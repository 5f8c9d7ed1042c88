"""The work the candidate screening and fitting hands to worker processes, and the state each worker keeps.

A RecordFit holds what every task on one record needs (model path, record, training and held-out columns, the
profiled initial states) and caches the candidate Problems it built. The main process keeps its own; each spawned
worker builds one from the pool's initializer (init_worker) and runs run_task for every spec it is given.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from dcsim.foundations.blas import one_blas_thread
from dcsim.foundations.parallel import WorkerPool
from dcsim.foundations.progress import CountBar
from dcsim.solve.simulate import SimulationError
from dcsim.studies.diagnosis.effects import EFFECTS
from dcsim.studies.diagnosis.fit import Fitted, Problem, SubProblem
from dcsim.studies.diagnosis.settings import SCREEN_RTOL_FACTOR, DiagnosisError
from dcsim.studies.diagnosis.statistics import chi2

MAX_CACHED_PROBLEMS = 24  # candidate models kept per process (each holds a built DAE and integrator)


@dataclass
class RecordFit:
    """Everything a candidate's screening or fit on one record needs, and the Problems built so far."""

    model_path: object
    data: object  # MeasuredData
    overrides: dict | None
    rtol: float
    train: np.ndarray  # training columns (samples)
    hold: np.ndarray  # held-out columns
    nuisance: tuple | None = None  # (names, sensitivities, training columns, priors), see profile_initial_states
    sigma: np.ndarray | None = None  # per-sample noise with the input reconstruction (reconstruction.py)
    problems: dict = field(default_factory=dict)
    nuisance_info: dict = field(default_factory=dict)  # what each nuisance is (nuisance.nuisance_sensitivity)
    reconstruction: dict = field(default_factory=dict)  # how the input reconstruction widened the noise

    def init_args(self) -> tuple:
        """The arguments of init_worker that rebuild this (without its cache) in a worker process."""
        return (self.model_path, self.data, self.overrides, self.rtol, self.train, self.hold, self.nuisance, self.sigma)

    @staticmethod
    def problem_key(effects, values, rtol: float) -> tuple:
        """The key of `problems`: the candidate's effects, its start values and its tolerance."""
        return tuple(effects), tuple(sorted((values or {}).items())), rtol

    def problem(self, effects, values, rtol: float | None = None) -> Problem:
        """The candidate `effects` started from `values`, integrated at rtol (default the record's)."""
        rtol = self.rtol if rtol is None else rtol  # resolved here: the key and the replay's tolerance are one
        key = self.problem_key(effects, values, rtol)
        if key not in self.problems:
            if len(self.problems) > MAX_CACHED_PROBLEMS:
                self.problems.clear()
            prob = Problem(effects, self.model_path, self.data, values, self.overrides, rtol, sigma=self.sigma)
            prob.nuisance = self.nuisance
            self.problems[key] = prob
        return self.problems[key]

    def adopt(self, prob: Problem):
        """Keep a Problem built elsewhere (the baseline's, with its runs) as this record's."""
        self.problems[self.problem_key(prob.effects, None, self.rtol)] = prob

    def fitted(self, prob: Problem, theta, how, stderr=None, screen=None, iterations=0) -> Fitted | None:
        E = prob.evaluate(theta)
        if E is None:
            return None
        shift = getattr(prob.solution(theta), "x0_shift", {})
        return Fitted(prob.effects, prob.slots, np.asarray(theta, float), E, chi2(E, self.train),
                      chi2(E, self.hold), chi2(E), prob.k, how, list(stderr or []), dict(screen or {}), iterations,
                      dict(shift))


_WORKER: RecordFit | None = None  # this process's state as a worker (set by init_worker or use_in_process)


def init_worker(*args):
    """Pool initializer in a spawned worker: the record and settings, once."""
    global _WORKER
    _WORKER = RecordFit(*args)


def use_in_process(record_fit: RecordFit):
    """Pool initializer when the tasks run in this process: they share the main process's Problems."""
    global _WORKER
    _WORKER = record_fit


def open_pool(workers: int) -> WorkerPool:
    """The pool of a record's candidate tasks. Its worker processes start (and import this module) in the
    background while the main process runs the baseline; bind_pool gives them the record."""
    if workers > 1:
        pool = WorkerPool(workers, init_worker)
        pool.start_soon(preload=(__name__,))
        return pool
    return WorkerPool(1, use_in_process)


def bind_pool(pool: WorkerPool, record_fit: RecordFit) -> None:
    """The record every task of the pool works on (before its first map)."""
    pool.initargs = record_fit.init_args() if pool.initializer is init_worker else (record_fit,)


def run_tasks(pool: WorkerPool, specs: list) -> list:
    """The results of run_task for every spec, in the specs' order; an unexpected error in a task is raised here.
    The tasks are handed out longest first (task_cost): on two workers the three multimodal screenings (a grid
    scan each) would otherwise be taken last and leave one worker idle while the other finishes them."""
    if not specs:
        return []
    order = sorted(range(len(specs)), key=lambda i: -task_cost(specs[i]))  # stable: ties keep the specs' order
    bar = CountBar(len(specs), f"diagnosis: {specs[0]['kind']} candidates", "task")
    done = pool.map(run_task, [specs[i] for i in order],
                    lambda i, res: bar.update(res, failed=isinstance(res, BaseException)))
    bar.close()
    results = [None] * len(specs)
    for i, res in zip(order, done):
        results[i] = res
    for res in results:
        if isinstance(res, BaseException):
            raise res
    return results


def cached_here(ctx: RecordFit, spec: dict) -> dict | None:
    """A 'screen_baseline' task's result from this process's own cache, when it holds that run (the model as is
    in the first round: its run is the baseline's); None otherwise (then it goes to the pool like any task)."""
    if spec["kind"] != "screen_baseline":
        return None
    prob = ctx.problems.get(ctx.problem_key(spec["effects"], spec.get("values"), ctx.rtol * SCREEN_RTOL_FACTOR))
    if prob is None or Problem._key(spec["theta"]) not in prob._cache:
        return None
    return {"spec": {k: v for k, v in spec.items() if k != "values"}, "runs": 0, "sim_s": 0.0, "steps": 0,
            "jacobians": 0, "jacobian_runs": 0, "wall_s": 0.0, "fitted": ctx.fitted(prob, spec["theta"], "screened")}


def task_cost(spec: dict) -> int:
    """About how many replays a task takes (only its rank matters): a multimodal screening scans Problem.GRID - 2
    points before its step, a fit some iterations of 1 + k runs, a screening 1 + k runs."""
    effects = [EFFECTS[e] for e in spec.get("effects", ()) if e in EFFECTS]
    new = [EFFECTS[spec["new"]]] if spec.get("new") in EFFECTS else effects
    k = sum(len(e.params) for e in new)
    if spec["kind"] == "screen":
        return 1 + k + (Problem.GRID - 2 if any(e.multimodal for e in new) else 0)
    if spec["kind"] == "fit":
        return 4 * (1 + k) + (10 if any(e.multimodal for e in effects) else 0)
    return 1


def run_task(spec: dict) -> dict:
    """One unit of work: 'screen' a candidate (one linearised step), 'fit' it (Levenberg-Marquardt), or evaluate the
    current model at the screening's tolerance ('screen_baseline': what the screened candidates are compared with).
    Numpy's BLAS on one thread, as in the main process (foundations/blas.py)."""
    with one_blas_thread():
        return _run_task(spec)


def _run_task(spec: dict) -> dict:
    ctx = _WORKER
    t0 = time.perf_counter()
    out = {"spec": {k: v for k, v in spec.items() if k != "values"}}
    try:
        screening = spec["kind"] in ("screen", "screen_baseline")
        prob = ctx.problem(spec["effects"], spec.get("values"), ctx.rtol * SCREEN_RTOL_FACTOR if screening else None)
        runs0, wall0, steps0 = prob.replay.runs, prob.replay.wall, prob.replay.steps
        jac0, jruns0 = prob.replay.jacobians, prob.replay.jacobian_runs
        if spec["kind"] == "screen":
            out["fitted"] = _screen(ctx, prob, spec)
        elif spec["kind"] == "screen_baseline":
            out["fitted"] = ctx.fitted(prob, spec["theta"], "screened")
        else:
            out["fitted"] = _fit(ctx, prob, spec)
        out["runs"], out["sim_s"] = prob.replay.runs - runs0, prob.replay.wall - wall0
        out["steps"] = prob.replay.steps - steps0
        out["jacobians"], out["jacobian_runs"] = prob.replay.jacobians - jac0, prob.replay.jacobian_runs - jruns0
    except DiagnosisError as exc:
        out["error"] = str(exc)
    except SimulationError as exc:
        out["error"] = f"the model does not simulate the record: {exc}"
    out["wall_s"] = time.perf_counter() - t0
    return out


def _screen(ctx: RecordFit, prob: Problem, spec: dict) -> Fitted | None:
    """Screen the newly added effect only (the ones chosen before held at their current values)."""
    idx = [j for j, s in enumerate(prob.slots) if s.effect == spec["new"]]
    sub = SubProblem(prob, idx) if len(idx) < prob.k else prob
    sc = sub.screen(ctx.train)
    full = sub.full if sub is not prob else (lambda th: np.asarray(th, float))
    sc["theta"], sc["theta_step"] = list(full(sc["theta"])), list(full(sc["theta_step"]))
    return ctx.fitted(prob, sc["theta"], "screened", screen=sc)


def _fit(ctx: RecordFit, prob: Problem, spec: dict) -> Fitted | None:
    start = np.asarray(spec["theta"], float)
    if prob.multimodal:  # continuation: the low-pass filtered objective first, then the full one from there
        prob.lowpass = prob.lowpass_samples
        try:
            start = prob.line_search(start, ctx.train)
            if prob.k > 1:
                start = prob.fit(start, ctx.train, max_iter=4)["theta"]
        finally:
            prob.lowpass = 0
    elif spec.get("screen") and "theta_step" in spec["screen"]:
        start = prob.step_start(spec["screen"], ctx.train)
    res = prob.fit(start, ctx.train, max_iter=spec.get("max_iter", 10))
    return ctx.fitted(prob, res["theta"], "fit", res["stderr"], spec.get("screen"), res["iterations"])
