"""A candidate's least-squares fit on a record: Problem (the candidate model, its replay, parameter scalings, the
screening step, Levenberg-Marquardt), SubProblem (only some parameters free) and Fitted (the result as plain data)."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from dcsim.api import load_model
from dcsim.core.component import ModelError
from dcsim.foundations.units import UnitError, factor
from dcsim.solve.search import golden_section
from dcsim.studies.diagnosis.effects import EFFECTS, FitParam, apply_effects
from dcsim.studies.diagnosis.replay import Replay
from dcsim.studies.diagnosis.settings import LOWPASS_S, REPLAY_ATOL, REPLAY_RTOL, DiagnosisError
from dcsim.studies.diagnosis.statistics import chi2, count, profile_initial_states


def diagnosis_model(model_path, overrides=None):
    """The model a diagnosis works on, freshly loaded (every candidate changes its own copy): model_path is what
    machine.machine_source returned, overrides the user's --set values. The one place the diagnosis loads it."""
    return load_model(model_path, overrides, refuse_machine="the diagnosis")


class Problem:
    """A candidate (a set of effects on the user's model) and its least-squares fit on a record."""

    def __init__(self, effects, model_path, data, slots_values=None, overrides=None, rtol=REPLAY_RTOL, t_pre=0.5,
                 sigma=None):
        self.effects = tuple(effects)
        self.label = " + ".join(self.effects) if self.effects else "model as is"
        self.model = diagnosis_model(model_path, overrides)
        self.slots = apply_effects(self.model, self.effects, slots_values)
        try:
            self.model.dae  # noqa: B018 (building it is the check)
        except ModelError as exc:
            raise DiagnosisError(f"{self.label}: the model does not build with this effect: {exc}") from None
        self.replay = Replay(self.model, data, rtol=rtol, atol=max(rtol, REPLAY_ATOL), t_pre=t_pre)
        for s in self.slots:
            for k in s.keys:
                if k not in self.replay.base_params:
                    raise DiagnosisError(f"{self.label}: parameter {k} does not enter the equations")
        self.data = data
        self.meas = np.array([data.measurements[n] for n in data.names])
        # the sensor noise, or per sample with the inputs' reconstruction uncertainty (reconstruction.py)
        self.sigma = np.array([data.noise[n] for n in data.names])[:, None] if sigma is None else sigma
        self._cache: dict = {}
        self.theta = np.array([s.start for s in self.slots])
        self.nuisance = None  # (names, S, train columns, priors): nuisances profiled out of every residual
        self.lowpass = 0  # samples of a moving average applied to the residuals (continuation for multimodal fits)

    # -- parameter transforms ----------------------------------------------------------------------------
    @property
    def k(self):
        return len(self.slots)

    @property
    def multimodal(self) -> bool:
        return any(EFFECTS[sl.effect].multimodal for sl in self.slots)

    @property
    def lowpass_samples(self) -> int:
        return max(3, int(round(LOWPASS_S / self.data.dt)))

    @staticmethod
    def _span(p: FitParam) -> float:
        """Unit of a linearly scaled parameter in u: the effect's typical size (so a step of 0.01 is 1 % of it)."""
        d = abs(p.typical - p.off) if math.isfinite(p.off) else 0.0
        return d if d > 0 else (p.bounds[1] - p.bounds[0]) / 10

    def bounds_u(self):
        lo, hi = [], []
        for s in self.slots:
            a, b = s.param.bounds
            if s.param.scale == "log":
                lo.append(math.log(a)), hi.append(math.log(b))
            else:
                lo.append(0.0), hi.append((b - a) / self._span(s.param))
        return np.array(lo), np.array(hi)

    def to_u(self, theta):
        u = []
        for s, th in zip(self.slots, theta):
            a, b = s.param.bounds
            th = min(max(th, a), b)
            u.append(math.log(th) if s.param.scale == "log" else (th - a) / self._span(s.param))
        return np.array(u)

    def from_u(self, u):
        th = []
        for s, v in zip(self.slots, u):
            a, b = s.param.bounds
            th.append(math.exp(v) if s.param.scale == "log" else a + v * self._span(s.param))
        return np.array(th)

    def natural(self, theta):
        """The coordinate in which the effect is about linear: deviation from its off value, or 1/f for a lag."""
        return np.array([1.0 / th if math.isinf(s.param.off) else th - s.param.off
                         for s, th in zip(self.slots, theta)])

    def from_natural(self, c):
        th = []
        for s, v in zip(self.slots, c):
            a, b = s.param.bounds
            if math.isinf(s.param.off):
                val = 1.0 / v if v > 0 else b
            else:
                val = s.param.off + v
            th.append(min(max(val, a), b))
        return np.array(th)

    def values(self, theta) -> dict:
        out = {}
        for s, th in zip(self.slots, theta):
            for k in s.keys:
                out[k] = float(th)
        return out

    # -- evaluation ---------------------------------------------------------------------------------------
    def evaluate(self, theta):
        """Normalised residuals E (n_signals, n_t), NaN where no measurement; None if the run fails."""
        key = self._key(theta)
        if key not in self._cache:
            res = self.replay.run(self.values(theta))
            self._cache[key] = None if res is None else (self.normalised(res), res)
        hit = self._cache[key]
        return None if hit is None else hit[0]

    def normalised(self, res):
        """A replay's residuals over the noise, with the nuisances profiled out (their shift kept on res)."""
        E = (res.Y - self.meas) / self.sigma
        if self.nuisance is not None:
            E, res.x0_shift = profile_initial_states(E, *self.nuisance)
        return E

    def set_sigma(self, sigma):
        """Normalise by another noise (per sample): the cached runs are renormalised, not run again."""
        self.sigma = sigma
        self._cache = {k: None if hit is None else (self.normalised(hit[1]), hit[1]) for k, hit in self._cache.items()}

    @staticmethod
    def _key(theta):
        return tuple(float(f"{v:.12g}") for v in np.asarray(theta, float))

    def solution(self, theta):
        self.evaluate(theta)
        hit = self._cache[self._key(theta)]
        return None if hit is None else hit[1]

    def view(self, E):
        """The residuals the fit sees: as they are, or low-pass filtered (moving average over `lowpass` samples,
        scaled by sqrt(lowpass) so that white noise keeps unit variance). Filtering makes the least squares of an
        effect that shifts a resonance or a valve event much less sensitive to the phase of the oscillations: the
        objective becomes unimodal around the right value, and the unfiltered fit then polishes it."""
        if E is None or self.lowpass <= 1:
            return E
        w = int(self.lowpass)
        k = np.ones(w) / w
        return np.array([np.convolve(np.nan_to_num(r), k, mode="same") for r in E]) * math.sqrt(w)

    def ssr(self, theta, cols):
        E = self.view(self.evaluate(theta))
        return math.inf if E is None else chi2(E, cols)

    def jacobian(self, theta, E0, cols, h=0.01):
        """Finite-difference Jacobian of the flattened training residuals in u (log or unit-interval scale)."""
        u0 = self.to_u(theta)
        lo, hi = self.bounds_u()
        E0 = self.view(E0)
        r0 = np.nan_to_num(E0[:, cols].ravel())
        J = np.zeros((r0.size, self.k))
        runs0 = self.replay.runs
        for j in range(self.k):
            step = h
            u = u0.copy()
            u[j] = u0[j] + step if u0[j] + step <= hi[j] else u0[j] - step
            E = self.view(self.evaluate(self.from_u(u)))
            if E is None:
                u[j] = u0[j] - step
                E = self.view(self.evaluate(self.from_u(u)))
                if E is None:
                    continue
            J[:, j] = (np.nan_to_num(E[:, cols].ravel()) - r0) / (u[j] - u0[j])
        self.replay.jacobians += 1
        self.replay.jacobian_runs += self.replay.runs - runs0
        return J, r0

    def screen(self, cols) -> dict:
        """The start guess (after a grid scan of the main parameter for multimodal effects), the finite-difference
        sensitivity there, and one Gauss-Newton step linearised in the natural coordinates (the deviation from the
        value at which the effect vanishes, or the lag 1/f): its predicted SSR says how much of the gap the effect
        can close. The step point itself is evaluated only if the candidate is fitted (step_start)."""
        theta = self.theta.copy()
        tried = []
        if self.multimodal:
            j = next(i for i, sl in enumerate(self.slots) if EFFECTS[sl.effect].multimodal)
            lo, hi = self.bounds_u()
            self.lowpass = self.lowpass_samples
            best = (self.ssr(theta, cols), theta)
            for u in np.linspace(lo[j], hi[j], self.GRID)[1:-1]:
                th = theta.copy()
                th[j] = self.from_u(np.where(np.arange(self.k) == j, u, self.to_u(theta)))[j]
                ssr_j = self.ssr(th, cols)
                tried.append([float(th[j]), ssr_j])
                if ssr_j < best[0]:
                    best = (ssr_j, th)
            theta = best[1]
            self.lowpass = 0
        E0 = self.evaluate(theta)
        if E0 is None:
            return {"ssr": math.inf, "theta": theta, "theta_step": theta, "predicted": math.inf, "sensitivity": {},
                    "grid": tried}
        ssr0 = chi2(E0, cols)
        J, r0 = self.jacobian(theta, E0, cols)
        c0 = self.natural(theta)
        dudc = []
        for sl, th in zip(self.slots, theta):
            if math.isinf(sl.param.off):
                dudc.append(-th)  # u = ln f, c = 1/f
            elif sl.param.scale == "log":
                dudc.append(1.0 / th)
            else:
                dudc.append(1.0 / self._span(sl.param))
        dc, pred = _gn_step(J * np.array(dudc)[None, :], r0)
        theta_step = self.from_natural(c0 + dc)
        Jr = J.reshape(len(self.data.names), -1, self.k)
        sens = {name: float(np.sqrt(np.sum(Jr[i] ** 2))) for i, name in enumerate(self.data.names)}
        return {"ssr": ssr0, "theta": theta, "theta_step": theta_step, "predicted": float(min(pred, ssr0)),
                "sensitivity": sens, "grid": tried}

    GRID = 7  # points of the log grid over the main parameter of a multimodal effect (ends excluded)

    def line_search(self, theta, cols, n=10) -> np.ndarray:
        """Golden-section search of the main (multimodal) parameter between the neighbours of its grid point, on
        the current view of the residuals (filtered in the first stage of a multimodal fit)."""
        j = next(i for i, sl in enumerate(self.slots) if EFFECTS[sl.effect].multimodal)
        lo, hi = self.bounds_u()
        u0 = self.to_u(theta)
        h = (hi[j] - lo[j]) / (self.GRID - 1)
        a, b = max(lo[j], u0[j] - h), min(hi[j], u0[j] + h)

        def f(x):
            u = u0.copy()
            u[j] = x
            return self.ssr(self.from_u(u), cols)

        x, fx = golden_section(f, a, b, n)
        best = min([(fx, x), (f(u0[j]), u0[j])])
        u = u0.copy()
        u[j] = best[1]
        return self.from_u(u)

    def step_start(self, sc: dict, cols) -> np.ndarray:
        """The better of the screening point and its one-step (or half-step) point, to start the full fit."""
        best_th, best = np.asarray(sc["theta"], float), self.ssr(sc["theta"], cols)
        step = np.asarray(sc["theta_step"], float)
        for frac in (1.0, 0.5):
            c = self.natural(best_th) + frac * (self.natural(step) - self.natural(np.asarray(sc["theta"], float)))
            th = self.from_natural(c)
            ssr_th = self.ssr(th, cols)
            if ssr_th < best:
                return th
        return best_th

    def fit(self, theta, cols, max_iter=10) -> dict:
        """Levenberg-Marquardt in u from theta; parameters at a bound that the step pushes outward are held there
        (projected step), the others take the reduced step."""
        lo, hi = self.bounds_u()
        u = self.to_u(theta)
        E = self.view(self.evaluate(self.from_u(u)))
        if E is None:
            raise DiagnosisError(f"{self.label}: the model does not run at the start of its fit")
        ssr = chi2(E, cols)
        lam = 1e-3
        it = 0
        history = [ssr]
        J = None
        for _ in range(1, max_iter + 1):
            J, r = self.jacobian(self.from_u(u), E, cols)
            A = J.T @ J
            g = J.T @ r
            D = np.maximum(np.diag(A), 1e-12 * (np.max(np.diag(A)) + 1e-30))
            improved = False
            for _ in range(6):
                free = np.ones(self.k, bool)
                step = np.zeros(self.k)
                for _pass in range(2):  # drop the parameters pinned at a bound, then solve for the rest
                    M = (A + lam * np.diag(D))[np.ix_(free, free)]
                    try:
                        step[:] = 0.0
                        step[free] = -np.linalg.solve(M, g[free])
                    except np.linalg.LinAlgError:
                        break
                    pinned = ((u <= lo + 1e-12) & (step < 0)) | ((u >= hi - 1e-12) & (step > 0))
                    if not (pinned & free).any():
                        break
                    free &= ~pinned
                if not free.any():
                    break
                u_new = np.clip(u + step, lo, hi)
                E_new = self.view(self.evaluate(self.from_u(u_new)))
                ssr_new = math.inf if E_new is None else chi2(E_new, cols)
                if ssr_new < ssr:
                    gain = ssr - ssr_new
                    u, E, ssr = u_new, E_new, ssr_new
                    lam = max(lam / 5, 1e-7)
                    improved = True
                    break
                lam *= 8
            history.append(ssr)
            if not improved or gain < max(1.0, 2e-4 * ssr):
                break
        theta = self.from_u(u)
        cov = None
        if J is not None and self.k:
            try:
                n = count(E, cols)
                s2 = max(1.0, ssr / max(n - self.k, 1))
                cov = np.linalg.inv(J.T @ J) * s2
            except np.linalg.LinAlgError:
                cov = None
        stderr = []
        for j, s in enumerate(self.slots):
            if cov is None or not np.isfinite(cov[j, j]) or cov[j, j] < 0:
                stderr.append(None)
                continue
            dth = theta[j] if s.param.scale == "log" else self._span(s.param)
            stderr.append(float(math.sqrt(cov[j, j]) * dth))
        self.theta = theta
        return {"theta": theta, "ssr": ssr, "iterations": it, "history": history, "stderr": stderr}


def _gn_step(J, r):
    """(step, predicted SSR) of min |r + J d|^2 (lightly regularised)."""
    if J.size == 0:
        return np.zeros(J.shape[1]), float(r @ r)
    A = J.T @ J
    reg = 1e-9 * (np.trace(A) + 1e-30)
    try:
        d = -np.linalg.solve(A + reg * np.eye(len(A)), J.T @ r)
    except np.linalg.LinAlgError:
        d = np.zeros(J.shape[1])
    res = r + J @ d
    return d, float(res @ res)


class SubProblem(Problem):
    """A view of a Problem that varies only some of its parameters (the others held at their current values)."""

    def __init__(self, prob: Problem, idx):  # super().__init__ is not called: this shares prob's model
        self.__dict__.update(prob.__dict__)
        self.parent, self.idx = prob, list(idx)
        self.base_theta = prob.theta.copy()
        self.slots = [prob.slots[j] for j in self.idx]
        self.theta = self.base_theta[self.idx]
        self._cache = {}

    def full(self, theta_sub):
        th = self.base_theta.copy()
        th[self.idx] = theta_sub
        return th

    def values(self, theta) -> dict:
        return self.parent.values(self.full(theta))


@dataclass
class Fitted:
    """A candidate's fit, as plain data (it travels back from a worker process)."""

    effects: tuple
    slots: list
    theta: np.ndarray
    E: np.ndarray | None  # normalised residuals, all samples
    chi2_train: float
    chi2_hold: float
    chi2_all: float
    k: int
    how: str  # 'fit' | 'screened' | 'base'
    stderr: list = field(default_factory=list)
    screen: dict = field(default_factory=dict)
    iterations: int = 0
    nuisance: dict = field(default_factory=dict)  # the profiled nuisance values {name: dx} at theta

    def values(self) -> dict:
        return {k: float(th) for s, th in zip(self.slots, self.theta) for k in s.keys}

    def params(self) -> dict:
        out = {}
        for j, s in enumerate(self.slots):
            unit = s.param.display_unit
            try:
                f = factor(s.param.unit, unit) if unit != s.param.unit else 1.0
            except UnitError:
                f, unit = 1.0, s.param.unit
            shown = f"{self.theta[j] * f:.4g}" + ("" if unit in ("1", "") else f" {unit}")
            entry = {"value": float(self.theta[j]), "unit": s.param.unit, "display": shown, "keys": s.keys,
                     "effect": s.effect, "main": s.param is EFFECTS[s.effect].main}
            if self.stderr and j < len(self.stderr) and self.stderr[j] is not None:
                entry["stderr"] = float(self.stderr[j])
            out[s.keys[0]] = entry
        return out
