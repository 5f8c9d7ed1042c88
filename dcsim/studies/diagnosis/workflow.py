"""Diagnosis: where a model and a measured record disagree, which physical effect is missing, and how much of the
gap it closes.

    from dcsim.studies.diagnosis.workflow import diagnose
    report = diagnose("models/diagnosis_rig.yaml", "data/diagnosis/record.csv", out_dir="results/diag")

Workflow (`dcsim diagnose MODEL --data DATA.csv [--out DIR] [--max-effects N]`):

1. Replay. The record's input columns (commands, loads) become the cycle, `Samples` in a `Cycle(signals=...)`; the
   model is simulated on the record's time grid (run_settled: a 0.5 s settling pre-roll with the inputs held, the
   held states - positions, accumulator charge - arriving at t0 at their measured values, the mean over the
   record's initial rest). Those measured initial values carry the noise of a few samples; they are nuisance
   parameters, profiled out of every residual (linearised, the same for the model as is and every candidate), so
   that no candidate can "explain" an initial offset.
2. Gap. Residuals (simulated - measured) / sensor noise per measured signal; the normalised RMS is 1 at the noise
   floor. Where the excess over the noise sits: which signals, which time windows, which operating regions (low
   velocity and reversals, standstill, high pressure, high flow, pumping, motoring, accumulator charging and
   discharging, load reversal, fast transients), from the simulation of the model as it is.
3. Candidates. The effect library (diagnosis_effects.EFFECTS) as data: options to switch on, 1-2 physical
   parameters to fit. A candidate model is the user's YAML with the effect applied through Model.set.
4. Screening, then fitting. Every applicable candidate gets a finite-difference sensitivity of the IDAS run at its
   start guess and one Gauss-Newton step linearised in the effect's natural coordinate (the deviation from the
   value where it vanishes, or the lag 1/f_bw): the predicted gain says how much of the gap the effect can close at
   all (an effect that cannot change the signals where the gap is predicts nothing and is ruled out). The best few
   (N_FULL) are then fitted by Levenberg-Marquardt on the training part of the record (finite-difference Jacobians
   of whole IDAS runs, bounds by projection, log scaling for parameters spanning decades). Effects that shift a
   resonance or a valve event (entrained_air, swash_lag, check_valve_cracking) make the least squares multimodal:
   they are first scanned on a log grid and fitted on low-pass filtered residuals (a 0.3 s moving average, which
   makes the objective unimodal around the right value), then polished on the full residuals. Why not a
   multiple-shooting NLP: with 1-2 parameters a whole-record IDAS run takes 0.1-0.3 s and a Jacobian 1-2 more, the
   closed position loop keeps single shooting stable, and it converges in 2-6 iterations without hundreds of
   shooting states and a second initialisation; the filtered continuation does what short windows would.
   Candidates are screened and fitted in parallel processes (workers, default min(2, cores)).
5. Choice. Ranking by BIC = chi^2 + k ln N on the noise-normalised residuals. An effect is *significant* when its
   BIC margin over the model as it is exceeds SIG_MARGIN after correcting the sample count for the residuals'
   serial correlation (N_eff = N (1 - rho_1) / (1 + rho_1), i.e. the chi^2 gain is scaled by N_eff / N), and the
   improvement holds on the held-out blocks (every third HOLDOUT_BLOCK-second block of the record, not used in the
   fit): there it must gain at least a quarter of what it changes (a true effect gains about as much as it changes
   the prediction, a fit to noise loses); a candidate that hardly changes the held-out blocks is judged by the rest.
   It *explains* the gap when the normalised RMS after is within EXPLAINED_RMS of the noise floor and it removes at
   least EXPLAINED_SHARE of the excess chi^2 (or what is left is within the 3-sigma chi^2 scatter of white noise).
   A special case of a richer candidate (coulomb_friction in stribeck_friction) that explains the record as well
   is preferred (parsimony). Two significant candidates within AMBIG_MARGIN of each other are `ambiguous`: the
   report lists both, where their predictions differ most, the excitation that separates them and, if one exists,
   an unmeasured signal that would. A significant candidate that does not explain the gap is not claimed: the
   verdict is `none` with the best partial candidate named (an effect outside the library, or several effects: try
   --max-effects 2). With --max-effects N the chosen effect is kept and the search repeats with joint fits (all
   parameters of the chosen effects refitted together); after each addition every earlier pick is tested for
   removal, so a greedy first pick that the joint fit makes redundant is dropped.
6. Output: diagnosis.json, model_augmented.yaml (the user's YAML text with the options and fitted values written
   in, only when an effect is chosen), residuals.png, before_after.png, and a short printed report.

Synthetic records with a hidden effect: make_hidden_effect_record() (scripts/make_hidden_effect_data.py).
"""
from __future__ import annotations

import datetime as _dt
import json
import math
import os
import re
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from dcsim.api import Model
from dcsim.foundations import resources
from dcsim.core.component import Component, ModelError, nearest, walk
from dcsim.cycles.cycle import Cycle
from dcsim.cycles.signals import Samples
from dcsim.io.measured import MeasuredData, read_measured, write_measured
from dcsim.foundations.units import UnitError, factor
from dcsim.solve.search import golden_section
from dcsim.solve.simulate import SimulationError
from dcsim.studies.diagnosis.effects import EFFECTS, Effect, FitParam, value_from_magnitude

SIG_MARGIN = 10.0  # BIC units: "very strong" evidence (Kass & Raftery)
AMBIG_MARGIN = 10.0  # two candidates closer than this are not told apart by the record
EXPLAINED_RMS = 1.5  # normalised RMS after, in multiples of the noise floor
EXPLAINED_SHARE = 0.7  # share of the excess chi^2 an explaining effect removes
HOLDOUT_BLOCK = 0.05  # s; every third block is held out of the fit (short: a valve event lasts 0.1-0.3 s)
N_FULL = 3  # candidates fitted fully after screening
LOWPASS_S = 0.3  # s, moving average of the residuals in the first stage of a multimodal fit
ROOT = resources.ROOT
DEFAULT_MODEL = ROOT / "models" / "diagnosis_rig.yaml"
DEFAULT_CYCLE = ROOT / "cycles" / "diagnosis_excitation.yaml"

# what the diagnosis rig measures, with the sensor noise (standard deviation, SI) of the synthetic records
SENSOR_NOISE = {
    "load.x": 0.02e-3,  # linear encoder, 0.02 mm
    "cyl.pA": 0.2e5, "cyl.pB": 0.2e5,  # 400 bar transducers, 0.05 % FS
    "pump.A.p": 0.2e5, "pump.B.p": 0.2e5,
    "acc.p": 0.05e5,  # 40 bar transducer on the low-pressure line
    "pump.eps": 0.002,  # swash angle sensor, 0.2 % of full displacement
    "shaft.M": 0.2,  # torque meter, 0.2 N m
}
INPUTS = ("ctrl.x_ref", "ctrl.v_ref", "load.F_ext")


class DiagnosisError(ValueError):
    """A diagnosis that cannot run: the message says what is missing."""


# ============================================================================================ effects on a model
def components_of(model: Model, class_names) -> list[Component]:
    return [c for c in walk(model.system) if type(c).__name__ in class_names]


@dataclass
class Slot:
    """One fitted parameter of a candidate: the effect's FitParam and the model parameters (dotted) it sets."""

    effect: str
    param: FitParam
    keys: list  # 'cyl.F_C', one per target component (one shared value)
    start: float  # SI

    @property
    def label(self):
        return self.keys[0] if len(self.keys) == 1 else f"{self.param.name} ({', '.join(k.rsplit('.', 1)[0] for k in self.keys)})"


def applicability(model: Model, effect: Effect) -> str | None:
    """None if the effect can be applied to the model, else the reason it cannot."""
    comps = components_of(model, effect.components)
    if not comps:
        return f"the model has no {' or '.join(effect.components)}"
    for c in comps:
        for opt, val in effect.options.items():
            cur = c.option_values.get(opt)
            default = c.options[opt].default
            if cur != val and cur != default:
                return (f"{c.path}.{opt} is '{cur}' in the model; this effect needs '{val}' and would replace it")
    return None


def apply_effects(model: Model, effect_ids, values: dict | None = None) -> list[Slot]:
    """Switch the effects on (options, fixed parameters) and return their fitted-parameter slots. values: {key: SI}
    start values that override the effects' start guesses (e.g. earlier fits). An effect whose options the model
    already has on keeps the model's own values of the fixed parameters and starts its fit from the model's values."""
    slots = []
    values = values or {}
    for eid in effect_ids:
        eff = EFFECTS[eid]
        why = applicability(model, eff)
        if why:
            raise DiagnosisError(f"effect {eid}: {why}")
        comps = components_of(model, eff.components)
        already = bool(eff.options) and all(c.option_values.get(o) == v for c in comps for o, v in eff.options.items())
        for c in comps:
            for opt, val in eff.options.items():
                if val not in (c.options[opt].choices or (val,)):
                    raise DiagnosisError(f"effect {eid}: {c.describe()} option {opt} has no choice '{val}'")
                model.set(f"{c.path}.{opt}", val)
            if not already:
                for par, (val, _unit) in eff.fixed.items():
                    model.set(f"{c.path}.{par}", val)
        for p in eff.params:
            keys = [f"{c.path}.{p.name}" for c in comps]
            current = comps[0].values[p.name]
            if keys[0] in values:
                start = values[keys[0]]
            elif already and _inside(current, p.bounds):
                start = current  # the model already has this effect: refit from its value
            else:
                start = p.start
            slots.append(Slot(eid, p, keys, float(start)))
    return slots


def _inside(v, bounds):
    return bounds[0] <= v <= bounds[1]


def load_model(model_path, overrides: dict | None = None) -> Model:
    model = Model.load(model_path, overrides)
    if model.machine is not None:
        raise DiagnosisError(f"{model_path}: machine files (builder:) are not supported by the diagnosis yet; "
                             f"use a component model YAML")
    return model


# ============================================================================================ replay
@dataclass
class ReplayResult:
    Y: np.ndarray  # (n_signals, n_t) SI at the data times
    sol: object  # dcsim Solution on the simulation grid, pre-roll included (t >= t0 - t_pre)
    init: str  # how the run was initialised (run_settled)


class Replay:
    """Simulates one model on a measured record: inputs replayed, initial states from the record."""

    def __init__(self, model: Model, data: MeasuredData, rtol=1e-6, atol=1e-6, t_pre=0.5):
        self.model, self.data = model, data
        dae = model.dae
        self.dae = dae
        self.opts = model.solver_options(rtol=rtol, atol=atol, chunk=250)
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
        self._base_params = {d.name: d.owner.values[d.name.rsplit(".", 1)[1]] for d in dae.p}
        self.wall = 0.0
        self.runs = 0

    def params(self, values: dict | None = None) -> dict:
        p = dict(self._base_params)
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
        Y = np.empty((len(self.names), len(self.data.t)))
        for i, name in enumerate(self.names):
            y = sol[name][n_pre:]
            Y[i] = y if (self.uniform and len(y) == len(self.data.t)) else np.interp(self.data.t, sol.t[n_pre:], y)
        return ReplayResult(Y, sol, init)


def initial_states(dae, data: MeasuredData) -> dict:
    """Measured states at the start: the mean over the initial rest (inputs constant, at most 0.5 s)."""
    t = data.t
    n = len(t)
    still = n
    for v in data.inputs.values():
        span = np.nanmax(v) - np.nanmin(v)
        moved = np.flatnonzero(np.abs(v - v[0]) > 1e-6 * max(span, 1e-12))
        if moved.size:
            still = min(still, int(moved[0]))
    still = max(1, min(still, int(np.searchsorted(t, t[0] + 0.5)) + 1, n))
    x0 = {}
    names = set(dae.x_names)
    for name, y in data.measurements.items():
        if name in names:
            seg = y[:still]
            seg = seg[np.isfinite(seg)]
            if seg.size:
                x0[name] = float(np.mean(seg))
    return x0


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
    fixed = [d.name for d in dae.x if d.steady == "fixed" and d.name in x0]
    how = f"settled {n_pre * dt:g} s with the inputs held"
    drift = {}
    if fixed:
        try:
            pre = sim.run(t0, dt, held, params, False, opts, x0=start, t0=t_start)
        except SimulationError as exc:
            raise SimulationError(f"no initial state for the record: the model does not settle with the inputs "
                                  f"held at their first values ({exc})") from None
        drift = {name: float(pre[name][-1]) - x0[name] for name in fixed}
        for name in fixed:
            start[name] = x0[name] - drift.get(name, 0.0)
        how += ", " + ", ".join(fixed) + " started so as to reach their measured values at t0"
    try:
        sol = sim.run(t_end, dt, held, params, False, opts, x0=start, t0=t_start)
    except SimulationError as exc:
        if exc.partial is not None and exc.partial.t[-1] < t0:
            raise SimulationError(f"no initial state for the record: the model does not settle with the inputs "
                                  f"held at their first values ({exc})") from None
        raise
    sol.drift = drift
    return sol, n_pre, how


class _Tail:
    """A Solution seen from its n-th point on (the record after the pre-roll)."""

    def __init__(self, sol, n):
        self._sol, self._n = sol, n
        self.t = sol.t[n:]

    def __getitem__(self, name):
        return self._sol[name][self._n:]

    def __contains__(self, name):
        return name in self._sol


# ============================================================================================ statistics
def chi2(E, cols=None) -> float:
    E = E if cols is None else E[:, cols]
    return float(np.nansum(E * E))


def count(E, cols=None) -> int:
    E = E if cols is None else E[:, cols]
    return int(np.isfinite(E).sum())


def rms_table(E, names, cols=None) -> dict:
    E = E if cols is None else E[:, cols]
    per = {n: float(np.sqrt(np.nanmean(E[i] ** 2))) for i, n in enumerate(names)}
    return {"overall": float(np.sqrt(np.nanmean(E ** 2))), "signals": per}


def lag1(E) -> float:
    """Mean lag-1 autocorrelation of the residual rows (NaN-safe)."""
    vals = []
    for row in E:
        r = row[np.isfinite(row)]
        if len(r) > 10:
            r = r - r.mean()
            d = float(np.dot(r, r))
            if d > 0:
                vals.append(float(np.dot(r[1:], r[:-1]) / d))
    return float(np.mean(vals)) if vals else 0.0


def whiteness(E, names, inputs: dict, lags=20) -> dict:
    """Per signal: lag-1 autocorrelation, normalised Ljung-Box statistic (Q - m) / sqrt(2 m) (about N(0, 1) for
    white residuals), and the largest cross-correlation with the input rates within +-lags samples (white and
    uncorrelated: |.| < 2 / sqrt(N))."""
    out = {}
    rates = {k: np.gradient(v) for k, v in inputs.items() if np.ptp(v) > 0}
    for i, n in enumerate(names):
        r = E[i]
        ok = np.isfinite(r)
        r = r[ok] - np.mean(r[ok])
        N = len(r)
        d = float(np.dot(r, r)) or 1.0
        rho = np.array([np.dot(r[k:], r[:-k]) / d for k in range(1, lags + 1)])
        q = N * (N + 2) * np.sum(rho ** 2 / (N - np.arange(1, lags + 1)))
        xc = 0.0
        for u in rates.values():
            u = u[ok] - np.mean(u[ok])
            du = float(np.sqrt(np.dot(u, u) * d)) or 1.0
            for k in range(-lags, lags + 1, 2):
                a, b = (r[k:], u[:N - k]) if k >= 0 else (r[:N + k], u[-k:])
                xc = max(xc, abs(float(np.dot(a, b))) / du)
        out[n] = {"rho1": round(float(rho[0]), 4), "ljung_box_z": round(float((q - lags) / math.sqrt(2 * lags)), 2),
                  "max_xcorr_inputs": round(xc, 4), "white": bool(abs(rho[0]) < 3 / math.sqrt(N) + 0.05
                                                                  and xc < 3 / math.sqrt(N) + 0.05)}
    return out


# ============================================================================================ where
def regions(sol, data: MeasuredData, model: Model) -> dict:
    """Boolean masks over the data times for the operating regions, from the simulation of the model."""
    t = data.t

    def at(name):
        if name not in sol:
            return None
        return np.interp(t, sol.t, sol[name])

    out = {}
    cyls = components_of(model, ("DifferentialCylinder",))
    pumps = components_of(model, ("ServoPump",))
    accs = components_of(model, ("Accumulator",))
    if cyls:
        c = cyls[0].path
        v = at(f"{c}.rod.v")
        if v is not None:
            vmax = np.max(np.abs(v)) or 1.0
            sign = np.where(v > 0.01 * vmax, 1, np.where(v < -0.01 * vmax, -1, 0))
            nz = np.flatnonzero(sign)
            rev = np.zeros_like(v, bool)
            for a, b in zip(nz[:-1], nz[1:]):
                if sign[a] != sign[b]:
                    rev |= (t >= t[a] - 0.2) & (t <= t[b] + 0.2)
            slow = (np.abs(v) < 0.2 * vmax) & (np.abs(v) > 0.01 * vmax)
            out["low_velocity_and_reversals"] = slow | rev
            out["standstill"] = (np.abs(v) <= 0.01 * vmax) & ~rev
            acc = np.gradient(v, t)
            pA, pB = at(f"{c}.pA"), at(f"{c}.pB")
            ph = np.maximum(pA, pB)
            dp = np.abs(np.gradient(pA - pB, t))
            out["fast_transients"] = (np.abs(acc) > 0.5 * (np.max(np.abs(acc)) or 1)) | \
                                     (dp > np.quantile(dp, 0.95))
            lo, hi = np.min(ph), np.max(ph)
            if hi > lo:
                out["high_pressure"] = ph > lo + 0.6 * (hi - lo)
            out["load_reversal"] = np.abs(pA - pB) < 0.1 * (np.max(np.abs(pA - pB)) or 1)
    if pumps:
        p = pumps[0].path
        q, mode = at(f"{p}.Q_ideal"), at(f"{p}.mode")
        if q is not None and mode is not None:
            qmax = np.max(np.abs(q)) or 1.0
            moving = np.abs(q) > 0.1 * qmax
            out["high_flow"] = np.abs(q) > 0.6 * qmax
            out["pumping"] = moving & (mode > 0)
            out["motoring"] = moving & (mode < 0)
    if accs:
        qa = at(f"{accs[0].path}.Q")
        if qa is not None:
            qmax = np.max(np.abs(qa)) or 1.0
            out["accumulator_charging"] = qa > 0.1 * qmax
            out["accumulator_discharging"] = qa < -0.1 * qmax
    return out


def where(E, data: MeasuredData, region_masks: dict, n_windows=None) -> dict:
    """Where the excess over the noise (e^2 - 1) concentrates: signals, time windows, operating regions."""
    names = data.names
    ex = np.where(np.isfinite(E), E * E - 1.0, 0.0)
    total = float(ex.sum())
    out = {"excess_chi2": round(total, 1), "signals": [], "windows": [], "regions": []}
    if total <= 0:
        return out
    per = ex.sum(axis=1)
    for i in np.argsort(-per):
        if per[i] > 0.02 * total:
            out["signals"].append({"signal": names[i], "share": round(float(per[i] / total), 3)})
    t = data.t
    span = t[-1] - t[0]
    n_windows = n_windows or int(min(max(span / 1.0, 4), 40))
    edges = np.linspace(t[0], t[-1] + 1e-9, n_windows + 1)
    col = ex.sum(axis=0)
    shares = []
    for a, b in zip(edges[:-1], edges[1:]):
        m = (t >= a) & (t < b)
        shares.append((float(col[m].sum() / total), a, b))
    acc = 0.0
    for s, a, b in sorted(shares, reverse=True):
        if acc >= 0.6 or s < 0.03:
            break
        top = names[int(np.argmax(ex[:, (t >= a) & (t < b)].sum(axis=1)))]
        out["windows"].append({"t": [round(a, 3), round(b, 3)], "share": round(s, 3), "signal": top})
        acc += s
    out["windows"].sort(key=lambda w: w["t"][0])
    for name, m in region_masks.items():
        tshare = float(m.mean())
        if tshare <= 0.01:
            continue
        eshare = float(col[m].sum() / total)
        out["regions"].append({"region": name, "time_share": round(tshare, 3), "excess_share": round(eshare, 3),
                               "concentration": round(eshare / tshare, 2)})
    out["regions"].sort(key=lambda r: -r["concentration"])
    return out


def holdout_mask(t, block=HOLDOUT_BLOCK) -> np.ndarray:
    """True for the held-out samples: every third block of `block` seconds (the 2nd, 5th, 8th, ...)."""
    k = np.floor((t - t[0]) / block).astype(int)
    return (k % 3) == 1


def initial_state_sensitivity(prob, E0, steps=None):
    """Sensitivities of the normalised residuals to the measured initial values of the held states (positions,
    accumulator charge): {state: dE/dx0} by finite differences of the model as it is. Those initial values come
    from a few noisy samples at the start of the record; left as they are, their error leaves a small systematic
    residual over the whole record (an accumulator pressure 0.03 bar off stays off) that a candidate effect could
    absorb. They are therefore profiled out of every residual, for the model as is and every candidate alike."""
    dae = prob.replay.dae
    fixed = [d for d in dae.x if d.steady == "fixed" and d.name in prob.replay.x0]
    names, cols = [], []
    for d in fixed:
        h = (steps or {}).get(d.name) or 0.5 * prob.data.noise.get(d.name, 1e-3 * d.nominal)
        x0 = dict(prob.replay.x0)
        prob.replay.x0 = {**x0, d.name: x0[d.name] + h}
        try:
            res = prob.replay.run(prob.values(prob.theta))
        finally:
            prob.replay.x0 = x0
        if res is None:
            continue
        names.append(d.name)
        cols.append(((res.Y - prob.meas) / prob.sigma - E0) / h)
    return names, (np.stack(cols, axis=-1) if cols else None)


def profile_initial_states(E, names, S, train_cols):
    """E with the best (linearised, least squares on the training samples) shift of the initial states applied:
    (E + S dx0, {state: dx0})."""
    if S is None or not names:
        return E, {}
    A = np.nan_to_num(S[:, train_cols, :]).reshape(-1, len(names))
    b = np.nan_to_num(E[:, train_cols]).ravel()
    try:
        dx, *_ = np.linalg.lstsq(A, -b, rcond=None)
    except np.linalg.LinAlgError:
        return E, {}
    return E + np.tensordot(S, dx, axes=([2], [0])), dict(zip(names, map(float, dx)))


# ============================================================================================ fitting
class Problem:
    """A candidate (a set of effects on the user's model) and its least-squares fit on a record."""

    def __init__(self, effects, model_path, data, slots_values=None, overrides=None, rtol=1e-6, t_pre=0.5):
        self.effects = tuple(effects)
        self.label = " + ".join(self.effects) if self.effects else "model as is"
        self.model = load_model(model_path, overrides)
        self.slots = apply_effects(self.model, self.effects, slots_values)
        try:
            self.model.dae
        except ModelError as exc:
            raise DiagnosisError(f"{self.label}: the model does not build with this effect: {exc}") from None
        self.replay = Replay(self.model, data, rtol=rtol, atol=rtol, t_pre=t_pre)
        for s in self.slots:
            for k in s.keys:
                if k not in self.replay._base_params:
                    raise DiagnosisError(f"{self.label}: parameter {k} does not enter the equations")
        self.data = data
        self.sigma = np.array([data.noise[n] for n in data.names])[:, None]
        self.meas = np.array([data.measurements[n] for n in data.names])
        self._cache: dict = {}
        self.theta = np.array([s.start for s in self.slots])
        self.nuisance = None  # (S, train columns): initial-state sensitivities profiled out of every residual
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
            if res is None:
                self._cache[key] = None
            else:
                E = (res.Y - self.meas) / self.sigma
                if self.nuisance is not None:
                    E, shift = profile_initial_states(E, *self.nuisance)
                    res.x0_shift = shift
                self._cache[key] = (E, res)
        hit = self._cache[key]
        return None if hit is None else hit[0]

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
        for j in range(self.k):
            step = h if self.slots[j].param.scale == "log" else h
            u = u0.copy()
            u[j] = u0[j] + step if u0[j] + step <= hi[j] else u0[j] - step
            E = self.view(self.evaluate(self.from_u(u)))
            if E is None:
                u[j] = u0[j] - step
                E = self.view(self.evaluate(self.from_u(u)))
                if E is None:
                    continue
            J[:, j] = (np.nan_to_num(E[:, cols].ravel()) - r0) / (u[j] - u0[j])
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
        for it in range(1, max_iter + 1):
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
                cov_u = np.linalg.inv(J.T @ J) * s2
                cov = cov_u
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


# ============================================================================================ the workflow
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


def _fmt_params(params: dict) -> str:
    def label(k, v):
        keys = v.get("keys") or [k]
        if len(keys) == 1:
            return keys[0]
        return f"{k.rsplit('.', 1)[1]} ({', '.join(x.rsplit('.', 1)[0] for x in keys)})"
    return ", ".join(f"{label(k, v)} = {v['display']}" for k, v in params.items())


# ---------------------------------------------------------------------------------- tasks (in worker processes)
_W: dict = {}


def _init_worker(model_path, data, overrides, rtol, train_cols, hold_cols, nuisance=None):
    _W.clear()
    _W.update(model_path=model_path, data=data, overrides=overrides, rtol=rtol, train=train_cols, hold=hold_cols,
              problems={}, nuisance=nuisance)


def _problem(effects, values) -> Problem:
    key = (tuple(effects), tuple(sorted((values or {}).items())))
    cache = _W["problems"]
    if key not in cache:
        if len(cache) > 24:
            cache.clear()
        prob = Problem(effects, _W["model_path"], _W["data"], values, _W["overrides"], _W["rtol"])
        prob.nuisance = _W.get("nuisance")
        cache[key] = prob
    return cache[key]


def _fitted(prob: Problem, theta, how, stderr=None, screen=None, iterations=0) -> Fitted | None:
    E = prob.evaluate(theta)
    if E is None:
        return None
    tr, ho = _W["train"], _W["hold"]
    return Fitted(prob.effects, prob.slots, np.asarray(theta, float), E, chi2(E, tr), chi2(E, ho), chi2(E), prob.k,
                  how, list(stderr or []), dict(screen or {}), iterations)


def _task(spec: dict) -> dict:
    """One unit of work: 'screen' a candidate (one linearised step), or 'fit' it (Levenberg-Marquardt)."""
    t0 = time.perf_counter()
    out = {"spec": {k: v for k, v in spec.items() if k != "values"}}
    try:
        prob = _problem(spec["effects"], spec.get("values"))
        runs0, wall0 = prob.replay.runs, prob.replay.wall
        if spec["kind"] == "screen":
            idx = [j for j, s in enumerate(prob.slots) if s.effect == spec["new"]]
            sub = _Sub(prob, idx) if len(idx) < prob.k else prob
            sc = sub.screen(_W["train"])
            full = sub.full if sub is not prob else (lambda th: np.asarray(th, float))
            sc["theta"], sc["theta_step"] = list(full(sc["theta"])), list(full(sc["theta_step"]))
            out["fitted"] = _fitted(prob, sc["theta"], "screened", screen=sc)
        else:
            start = np.asarray(spec["theta"], float)
            if prob.multimodal:  # continuation: the low-pass filtered objective first, then the full one from there
                prob.lowpass = prob.lowpass_samples
                try:
                    start = prob.line_search(start, _W["train"])
                    if prob.k > 1:
                        start = prob.fit(start, _W["train"], max_iter=4)["theta"]
                finally:
                    prob.lowpass = 0
            elif spec.get("screen") and "theta_step" in spec["screen"]:
                start = prob.step_start(spec["screen"], _W["train"])
            res = prob.fit(start, _W["train"], max_iter=spec.get("max_iter", 10))
            out["fitted"] = _fitted(prob, res["theta"], "fit", res["stderr"], spec.get("screen"), res["iterations"])
        out["runs"], out["sim_s"] = prob.replay.runs - runs0, prob.replay.wall - wall0
    except DiagnosisError as exc:
        out["error"] = str(exc)
    except SimulationError as exc:
        out["error"] = f"the model does not simulate the record: {exc}"
    out["wall_s"] = time.perf_counter() - t0
    return out


class _Pool:
    """Runs tasks in `workers` forked processes (or in this one), each holding its own models and integrators."""

    def __init__(self, workers, init_args):
        self.workers = max(1, int(workers))
        self.pool = None
        if self.workers > 1:
            import multiprocessing as mp

            try:
                ctx = mp.get_context("fork")
                self.pool = ctx.Pool(self.workers, initializer=_init_worker, initargs=init_args)
            except (ValueError, OSError):
                self.pool, self.workers = None, 1
        if self.pool is None and _W.get("model_path") != init_args[0]:
            _init_worker(*init_args)

    def map(self, specs):
        if not specs:
            return []
        if self.pool is None:
            return [_task(s) for s in specs]
        return self.pool.map(_task, specs, chunksize=1)

    def close(self):
        if self.pool is not None:
            self.pool.close()
            self.pool.join()
            self.pool = None


def default_workers() -> int:
    env = os.environ.get("DCSIM_WORKERS")
    if env:
        return max(1, int(env))
    return max(1, min(2, os.cpu_count() or 1))


# ---------------------------------------------------------------------------------------------- diagnose
def diagnose(model_path, data_path, out_dir=None, max_effects: int = 1, effects=None, sidecar=None,
             allow_missing=False, plots=True, log=print, rtol=1e-6, overrides: dict | None = None,
             n_full: int = N_FULL, workers: int | None = None) -> dict:
    """Run the diagnosis. Returns the report dict (also written to out_dir/diagnosis.json when out_dir is given).

    effects: a subset of the library to consider (default all); workers: processes for the candidate fits
    (default min(2, cores), or the environment variable DCSIM_WORKERS)."""
    wall0 = time.perf_counter()
    log = log or (lambda *a, **k: None)
    model_path = Path(model_path)
    pool_ids = list(effects) if effects else list(EFFECTS)
    unknown = [e for e in pool_ids if e not in EFFECTS]
    if unknown:
        raise DiagnosisError(f"unknown effect(s) {', '.join(unknown)}{nearest(unknown[0], EFFECTS)}; the library: "
                             f"{', '.join(EFFECTS)}")
    data = _probe_data(model_path, data_path, sidecar, allow_missing, overrides)
    names = data.names
    hold = holdout_mask(data.t)
    train_cols, hold_cols = np.flatnonzero(~hold), np.flatnonzero(hold)
    log(f"dcsim diagnose: model {model_path}, data {data.path} ({data.t[-1] - data.t[0]:.3g} s, {len(data.t)} "
        f"samples, {len(names)} measured signals: {', '.join(names)})")
    for w in data.warnings:
        log(f"  warning: {w}")
    _init_worker(model_path, data, overrides, rtol, train_cols, hold_cols)
    base = _problem((), None)
    E_raw = base.evaluate(base.theta)
    if E_raw is None:
        raise DiagnosisError(f"{model_path}: the model does not simulate the record {data.path} (IDAS failed); "
                             f"check the inputs and the initial state")
    nuis_names, S = initial_state_sensitivity(base, E_raw)
    nuisance = (nuis_names, S, train_cols) if nuis_names else None
    init_args = (model_path, data, overrides, rtol, train_cols, hold_cols, nuisance)
    _init_worker(*init_args)
    base = _problem((), None)
    fit0 = _fitted(base, base.theta, "base")
    res0 = base.solution(base.theta)
    N = count(fit0.E)
    rms_before = rms_table(fit0.E, names)
    reg = regions(res0.sol, data, base.model)
    gap = where(fit0.E, data, reg)
    log("  " + _gap_text(rms_before, gap))
    workers = default_workers() if workers is None else workers
    pool = _Pool(workers, init_args)
    stats = {"simulations": 1, "sim_s": base.replay.wall, "candidates_screened": 0, "candidates_fitted": 0,
             "workers": pool.workers}
    try:
        chosen: list[str] = []
        current = fit0
        rounds, overturned = [], []
        verdict = None
        for rnd in range(1, max(1, max_effects) + 1):
            ranking, fitted = _round(pool, base.model, chosen, current, pool_ids, n_full, N, stats, log)
            decision = _decide(current, fitted, N, fit0)
            if decision["verdict"] == "ambiguous":
                decision["suggested_test"] = _suggest(decision["candidates"], data, reg, names, model_path,
                                                      overrides, rtol)
            rounds.append({"round": rnd, "base": list(chosen), "decision": decision["verdict"],
                           "ranking": [_rank_entry(r, current, N) for r in ranking]})
            verdict = decision
            if decision["verdict"] in ("none", "ambiguous"):
                break
            best = decision["best"]
            new_effects = list(best.effects)
            # backward check: is each earlier pick still needed once the new effect is in? (a greedy first pick
            # that the joint fit makes redundant is dropped)
            for e in list(chosen):
                if len(new_effects) < 2:
                    break
                rest = tuple(x for x in new_effects if x != e)
                vals = {k: v for k, v in best.values().items() if not any(k in s.keys for s in best.slots
                                                                          if s.effect == e)}
                out = pool.map([{"kind": "fit", "effects": rest, "values": vals,
                                 "theta": [vals.get(s.keys[0], s.start) for s in _problem(rest, vals).slots]}])[0]
                alt = out.get("fitted")
                stats["simulations"] += out.get("runs", 0)
                if alt is not None and _eff_gain(alt, best, lag1(best.E)) < SIG_MARGIN + (best.k - alt.k) * math.log(N):
                    overturned.append({"dropped": e, "after_adding": decision["effect"], "bic_with": _bic(best, N),
                                       "bic_without": _bic(alt, N)})
                    log(f"  the joint fit makes {e} redundant: dropped")
                    best, new_effects = alt, list(rest)
                    decision = dict(decision, best=best, effect=" + ".join(rest))
                    verdict = decision
            chosen = new_effects
            current = best
            if decision.get("explained"):
                break
    finally:
        pool.close()
    after_res = None
    final_prob = None
    explained = bool(verdict and verdict.get("verdict") == "effect" and verdict.get("explained"))
    if explained:
        final_prob = Problem(tuple(chosen), model_path, data, current.values(), overrides, rtol)
        final_prob.nuisance = nuisance
        after_res = final_prob.solution(current.theta)
        stats["simulations"] += 1
    report = _report(model_path, data, fit0, current, chosen, verdict, rounds, overturned, gap, rms_before, names,
                     N, base, res0, stats)
    if out_dir is not None:
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        report["files"] = {"diagnosis": str(out / "diagnosis.json")}
        aug = out / "model_augmented.yaml"
        if final_prob is not None:
            write_augmented_yaml(model_path, final_prob, current.theta, aug, data.path)
            report["files"]["model_augmented"] = str(aug)
        elif aug.exists():
            aug.unlink()  # an earlier run's augmented model would contradict this report
        if plots:
            from dcsim.plots.diagnosis import plot_before_after, plot_residuals

            E_after = current.E if explained else None
            report["files"]["residuals"] = str(plot_residuals(data, fit0.E, gap, reg, out / "residuals.png",
                                                              E_after))
            report["files"]["before_after"] = str(plot_before_after(data, res0, after_res, report,
                                                                    out / "before_after.png"))
    report["timing"]["wall_s"] = round(time.perf_counter() - wall0, 2)
    if out_dir is not None:
        (Path(out_dir) / "diagnosis.json").write_text(json.dumps(_jsonable(report), indent=2) + "\n")
    log(format_report(report))
    return report


def _probe_data(model_path, data_path, sidecar, allow_missing, overrides):
    m = load_model(model_path, overrides)
    dae = m.dae
    units = dict(zip(dae.y_names, dae.y_units))
    return read_measured(data_path, units, dae.u_names, sidecar=sidecar, allow_missing=allow_missing)


def _round(pool: _Pool, model: Model, chosen, current: Fitted, pool_ids, n_full, N, stats, log):
    """Screen every remaining effect added to the current set, fit the best few fully. Returns (ranking, fitted)."""
    t0 = time.perf_counter()
    groups = {EFFECTS[e].group for e in chosen if EFFECTS[e].group}
    values = current.values()
    entries, specs = [], []
    for eid in pool_ids:
        if eid in chosen:
            continue
        eff = EFFECTS[eid]
        if eff.group and eff.group in groups:
            others = ", ".join(e for e in chosen if EFFECTS[e].group == eff.group)
            entries.append({"effect": eid, "status": "excluded", "note": f"excludes the chosen {others}"})
            continue
        why = applicability(model, eff)
        if why:
            entries.append({"effect": eid, "status": "not applicable", "note": why})
            continue
        entry = {"effect": eid, "status": "screened"}
        entries.append(entry)
        specs.append({"kind": "screen", "effects": tuple(chosen) + (eid,), "values": values, "new": eid})
    results = pool.map(specs)
    live = []
    for spec, res in zip(specs, results):
        entry = next(e for e in entries if e["effect"] == spec["new"])
        stats["simulations"] += res.get("runs", 0)
        stats["sim_s"] += res.get("sim_s", 0.0)
        if "error" in res or res.get("fitted") is None:
            entry.update(status="failed", note=res.get("error", "the model does not run at the screening point"))
            continue
        entry["fitted"] = res["fitted"]
        sc = res["fitted"].screen
        entry["gain"] = current.chi2_train - min(res["fitted"].chi2_train, sc.get("predicted", math.inf))
        entry["gain_screen"] = entry["gain"]
        live.append(entry)
    stats["candidates_screened"] += len(live)
    live.sort(key=lambda e: -e["gain"])
    best_gain = max([e["gain"] for e in live] + [0.0])
    excess = max(current.chi2_train - count(current.E, _W["train"]), 1.0)
    to_fit = [e for i, e in enumerate(live) if i < n_full and e["gain"] > 0 and (i < 2 or e["gain"] > 0.25 * best_gain)]
    fit_specs = [{"kind": "fit", "effects": e["fitted"].effects, "values": values, "theta": list(e["fitted"].theta),
                  "screen": e["fitted"].screen} for e in to_fit]
    fitted = []
    for e, res in zip(to_fit, pool.map(fit_specs)):
        stats["simulations"] += res.get("runs", 0)
        stats["sim_s"] += res.get("sim_s", 0.0)
        if "error" in res or res.get("fitted") is None:
            e.update(status="failed", note=res.get("error", "the fit does not run"))
            continue
        f = res["fitted"]
        e["fitted"], e["status"] = f, "fitted"
        fitted.append(f)
        log(f"  fitted {' + '.join(f.effects):40s} RMS {math.sqrt(f.chi2_all / N):7.3f}  {_fmt_params(f.params())}"
            f"  ({f.iterations} iterations)")
    for e in live:
        if e["status"] == "screened":
            e["status"] = "screened out"
            e["note"] = _screen_note(e["fitted"].screen, e["gain"], excess, best_gain)
    stats["candidates_fitted"] += len(fitted)
    log(f"  round {len(chosen) + 1}: {len(live)} candidates screened, {len(fitted)} fitted in "
        f"{time.perf_counter() - t0:.1f} s")
    return entries, fitted


class _Sub(Problem):
    """A view of a Problem that varies only some of its parameters (the others held at their current values)."""

    def __init__(self, prob: Problem, idx):  # noqa: super().__init__ is not called: this shares prob's model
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


def _screen_note(sc, gain, excess, best_gain):
    sens = sc.get("sensitivity", {})
    total = sum(sens.values()) or 1.0
    acts = [n for n, v in sorted(sens.items(), key=lambda kv: -kv[1]) if v > 0.1 * total][:3]
    if excess <= 1.0:
        return (f"the model is at the noise floor; this candidate (acting on {', '.join(acts) or '-'}) predicts "
                f"a chi2 change of {-gain:+.3g} after one step")
    if gain <= 0.01 * excess:
        return (f"cannot close the gap: it acts on {', '.join(acts) or 'no measured signal'}, and its best step "
                f"removes {max(gain, 0):.3g} of the excess chi2 {excess:.4g}")
    return f"one-step gain {gain:.4g} against {best_gain:.4g} of the best candidate: not fitted further"


def _bic(f: Fitted, N) -> float:
    return f.chi2_all + f.k * math.log(N)


def _neff_fraction(rho) -> float:
    """N_eff / N for AR(1)-like residuals with lag-1 autocorrelation rho."""
    return max(0.02, min(1.0, (1 - rho) / (1 + rho))) if rho > 0 else 1.0


def _eff_gain(worse: Fitted, better: Fitted, rho) -> float:
    """chi^2 gain of `better` over `worse`, corrected for serially correlated residuals (N_eff / N)."""
    return _neff_fraction(rho) * (worse.chi2_all - better.chi2_all)


def _explains(f: Fitted, fit0: Fitted, N) -> tuple[bool, float]:
    rms_after = math.sqrt(f.chi2_all / N)
    excess0 = fit0.chi2_all - N
    left = f.chi2_all - N
    floor_scatter = 3 * math.sqrt(2 * N)  # 3 sigma of chi^2 for white noise
    return bool(rms_after <= EXPLAINED_RMS and left <= max((1 - EXPLAINED_SHARE) * excess0, floor_scatter)), rms_after


def _nested(a: Fitted, b: Fitted, current: Fitted) -> bool:
    new_a = [e for e in a.effects if e not in current.effects]
    new_b = [e for e in b.effects if e not in current.effects]
    return any(x in EFFECTS[y].nested_in or y in EFFECTS[x].nested_in for x in new_a for y in new_b)


def _decide(current: Fitted, fitted: list, N, fit0: Fitted) -> dict:
    """Significance (BIC margin with N_eff, held-out gain), parsimony among nested candidates, ambiguity,
    explanation."""
    if not fitted:
        return {"verdict": "none", "reason": "no candidate improves on the model", "explained": False}
    fitted = sorted(fitted, key=lambda f: _bic(f, N))
    best = fitted[0]
    c = _neff_fraction(lag1(best.E))
    lnN = math.log(max(c * N, 2))

    def margin(f):  # corrected BIC of f minus the corrected BIC of best (>= 0 for f worse)
        return c * (f.chi2_all - best.chi2_all) + (f.k - best.k) * lnN

    out = {"effective_sample_fraction": round(c, 4)}
    # parsimony: a simpler special case of the best that is as good wins
    for f in fitted[1:]:
        if f.k < best.k and _nested(f, best, current) and margin(f) < AMBIG_MARGIN:
            out["parsimony"] = (f"{' + '.join(f.effects)} is a special case of {' + '.join(best.effects)} and "
                                f"explains the record as well: the simpler one is kept")
            best = f
            break
    sig = c * (current.chi2_all - best.chi2_all) - (best.k - current.k) * lnN
    dk = best.k - current.k
    # held-out confirmation: the candidate must improve the held-out blocks by a good part of what it changes there
    # (a true effect gains about as much as it changes, a fit to noise loses); a candidate that hardly changes the
    # held-out prediction cannot be tested there and is judged by the rest
    hold = _W["hold"]
    change = float(np.nansum((best.E[:, hold] - current.E[:, hold]) ** 2))
    hold_gain = c * (current.chi2_hold - best.chi2_hold)
    testable = change > 10.0 + 2 * dk
    hold_ok = (not testable) or hold_gain > 0.25 * c * change
    explained, rms_after = _explains(best, fit0, N)
    out.update(best=best, effect=" + ".join(best.effects), significance=round(sig, 1),
               holdout_gain=round(hold_gain, 1), holdout_change=round(c * change, 1), holdout_testable=bool(testable),
               holdout_ok=bool(hold_ok), explained=explained,
               rms_after=round(rms_after, 4))
    if sig <= SIG_MARGIN or not hold_ok:
        out.update(verdict="none", explained=False,
                   reason=("no candidate is significant against the noise" if sig <= SIG_MARGIN else
                           "the best candidate's improvement does not hold on the held-out part of the record"))
        return out
    rivals = []
    for f in fitted:
        if f is best or f.effects == best.effects or _nested(f, best, current):
            continue
        d = margin(f)
        sig_f = c * (current.chi2_all - f.chi2_all) - (f.k - current.k) * lnN
        if abs(d) < AMBIG_MARGIN and sig_f > SIG_MARGIN:
            rivals.append((round(d, 1), f))
    if rivals:
        out.update(verdict="ambiguous", candidates=[best] + [f for _, f in rivals],
                   margins=[0.0] + [d for d, _ in rivals], explained=False)
        return out
    out["verdict"] = "effect"
    return out


# typical sensor noise by unit, to say how far apart two candidates' predictions are on a signal not measured
SENSOR_BY_UNIT = {"Pa": 0.2e5, "m": 0.02e-3, "m/s": 1e-3, "1": 0.002, "N*m": 0.2, "m3/s": 0.1e-3 / 60, "N": 100.0}


def _suggest(candidates, data, reg, names, model_path=None, overrides=None, rtol=1e-6) -> str:
    """Where the predictions of the ambiguous candidates differ most, the excitation that separates them, and the
    unmeasured signal that would (both fitted models simulated on the record, compared against a typical sensor)."""
    a, b = candidates[0], candidates[1]
    D = np.nan_to_num(a.E - b.E)  # both normalised by the same noise: the difference of predictions in noise units
    per_signal = np.sqrt(np.mean(D ** 2, axis=1))
    sig = names[int(np.argmax(per_signal))]
    col = np.sum(D ** 2, axis=0)
    total = col.sum() or 1.0
    best_reg, best_c = None, 0.0
    for name, m in reg.items():
        if m.mean() > 0.01:
            conc = col[m].sum() / total / m.mean()
            if conc > best_c:
                best_reg, best_c = name, conc
    ea = [EFFECTS[e] for e in a.effects if e not in b.effects] or [EFFECTS[a.effects[-1]]]
    eb = [EFFECTS[e] for e in b.effects if e not in a.effects] or [EFFECTS[b.effects[-1]]]
    text = (f"{' + '.join(a.effects)} and {' + '.join(b.effects)} reproduce the record about equally well; their "
            f"predictions differ most in {sig}"
            + (f" during {best_reg.replace('_', ' ')} ({best_c:.1f}x concentrated there)" if best_reg else "")
            + f" (RMS difference {per_signal.max():.2g} x noise). A test that tells them apart: {ea[0].reveal} "
              f"(shows {ea[0].id}); {eb[0].reveal} (shows {eb[0].id}).")
    if model_path is not None:
        try:
            sols = []
            for f in (a, b):
                prob = Problem(f.effects, model_path, data, f.values(), overrides, rtol)
                prob.nuisance = _W.get("nuisance")
                sols.append(prob.solution(f.theta))
            if all(r is not None for r in sols):
                dae = sols[0].sol.dae
                pumps = [n for n in dae.y_names if n.endswith((".eps", "shaft.M", ".Q_A_out", ".Q_S"))]
                pool = [n for n in list(dae.x_names) + pumps if n not in names and n in sols[1].sol]
                scores = []
                for n in pool:
                    unit = sols[0].sol.unit(n)
                    if unit not in SENSOR_BY_UNIT:
                        continue
                    d = np.asarray(sols[0].sol[n]) - np.asarray(sols[1].sol[n])
                    scores.append((float(np.sqrt(np.mean(d ** 2)) / SENSOR_BY_UNIT[unit]), n, unit))
                scores.sort(reverse=True)
                top = [x for x in scores if x[0] > 3.0][:2]
                if top:
                    text += " A sensor not in this record would separate them: " + "; ".join(
                        f"{n} (the two predictions differ by {v:.3g} x the noise of a typical "
                        f"{_sensor_text(u)} sensor)" for v, n, u in top) + "."
        except (DiagnosisError, SimulationError, ModelError):
            pass
    return text


def _sensor_text(unit):
    return {"Pa": "0.2 bar pressure", "m": "0.02 mm position", "m/s": "1 mm/s velocity", "1": "0.2 % displacement",
            "N*m": "0.2 N m torque", "m3/s": "0.1 L/min flow", "N": "100 N force"}.get(unit, unit)


def _rank_entry(e, current: Fitted, N):
    entry = {"effect": e["effect"], "effects": list(current.effects) + [e["effect"]], "status": e["status"]}
    if "note" in e:
        entry["note"] = e["note"]
    f = e.get("fitted")
    if f is None:
        return entry
    chi2_all = f.chi2_all
    if f.how == "screened":
        # the criterion a one-step linearised fit predicts (the training gain scaled to the whole record)
        pred = f.screen.get("predicted")
        if pred is not None and math.isfinite(pred):
            n_train = max(count(f.E, _W["train"]), 1)
            chi2_all = pred * N / n_train  # the held-out blocks taken to behave like the training ones
            entry["predicted_gain"] = round(current.chi2_train - pred, 2)
        entry["criterion"] = "BIC predicted by one linearised step (not fitted)"
    else:
        entry["criterion"] = "BIC"
    bic = chi2_all + f.k * math.log(N)
    entry.update({"bic": round(bic, 2), "delta_bic": round(bic - _bic(current, N), 2), "chi2": round(chi2_all, 2),
                  "chi2_holdout": round(f.chi2_hold, 2), "k": f.k, "fit": f.how,
                  "rms": round(math.sqrt(max(chi2_all, 0.0) / N), 4),
                  "params": f.params() if f.how == "fit" else {}})
    if f.how == "screened":
        entry["start"] = f.params()
    return entry


def _report(model_path, data, fit0, current, chosen, verdict, rounds, overturned, gap, rms_before, names, N, base,
            res0, stats) -> dict:
    v = verdict or {"verdict": "none", "explained": False}
    if v["verdict"] == "ambiguous":
        effect = "ambiguous"
    elif v["verdict"] == "effect" and v.get("explained") and chosen:
        effect = " + ".join(chosen)
    else:
        effect = "none"
    changed = effect not in ("none", "ambiguous")
    after = current if changed else fit0
    def order(r):
        if r.get("fit") == "fit":
            return (0, r["bic"])
        if "bic" in r:
            return (1, r["bic"])
        return (2, 0.0)
    ranking = sorted(rounds[-1]["ranking"], key=order) if rounds else []
    hold_cols = np.flatnonzero(holdout_mask(data.t))
    n_hold = max(count(fit0.E, hold_cols), 1)
    report = {
        "model": str(model_path), "data": str(data.path), "sidecar": str(data.sidecar) if data.sidecar else None,
        "created": _dt.datetime.now().isoformat(timespec="seconds"),
        "effect": effect,
        "effects": list(chosen) if changed else [],
        "verdict": ("effect" if changed else "ambiguous" if effect == "ambiguous" else
                    "unexplained" if v["verdict"] == "effect" else "none"),
        "explained": changed,
        "reason": v.get("reason", ""),
        "params": after.params() if changed else {},
        "fixed": _fixed_params(chosen) if changed else {},
        "ranking": ranking,
        "rms_before": rms_before, "rms_after": rms_table(after.E, names),
        "chi2": {"N": N, "before": round(fit0.chi2_all, 2), "after": round(after.chi2_all, 2)},
        "holdout": {"share": round(float(len(hold_cols) / len(data.t)), 3), "block_s": HOLDOUT_BLOCK,
                    "rms_before": round(math.sqrt(fit0.chi2_hold / n_hold), 4),
                    "rms_after": round(math.sqrt(after.chi2_hold / n_hold), 4)},
        "where": gap,
        "whiteness": {"before": whiteness(fit0.E, names, data.inputs), "after": whiteness(after.E, names, data.inputs)},
        "noise": {n: {"sigma": data.noise[n], "unit": data.units[n], "source": data.noise_source[n]} for n in names},
        "decision": {k: val for k, val in v.items() if k not in ("best", "candidates")},
        "rounds": rounds, "overturned": overturned,
        "initial_states": {"measured": base.replay.x0, "profiled_shift": getattr(res0, "x0_shift", {}),
                           "note": "held states start at their measured values; the shift that fits the record "
                                   "best is profiled out of every residual (nuisance parameters)"},
        "init": res0.init,
        "warnings": list(data.warnings),
        "timing": {"wall_s": None, **{k: (round(val, 2) if isinstance(val, float) else val) for k, val in stats.items()}},
        "settings": {"SIG_MARGIN": SIG_MARGIN, "AMBIG_MARGIN": AMBIG_MARGIN, "EXPLAINED_RMS": EXPLAINED_RMS,
                     "EXPLAINED_SHARE": EXPLAINED_SHARE, "HOLDOUT_BLOCK": HOLDOUT_BLOCK},
    }
    if effect == "ambiguous":
        report["ambiguous"] = [{"effects": list(f.effects), "params": f.params(), "delta_bic_eff": m,
                                "rms": round(math.sqrt(f.chi2_all / N), 4)}
                               for f, m in zip(v["candidates"], v["margins"])]
        report["suggested_test"] = v.get("suggested_test", "")
    if not changed and v.get("best") is not None and v["verdict"] == "effect":
        b = v["best"]
        report["best_partial"] = {"effects": list(chosen) or list(b.effects), "params": b.params(),
                                  "rms": round(math.sqrt(b.chi2_all / N), 4)}
    return report


def _fixed_params(chosen):
    out = {}
    for e in chosen:
        for k, (val, unit) in EFFECTS[e].fixed.items():
            out[f"{e}.{k}"] = f"{val:g} {unit}"
    return out


def _gap_text(rms, gap) -> str:
    sigs = ", ".join(f"{s['signal']} {100 * s['share']:.0f} %" for s in gap["signals"][:4])
    regs = ", ".join(f"{r['region'].replace('_', ' ')} x{r['concentration']:.1f}" for r in gap["regions"][:3]
                     if r["concentration"] > 1.2)
    wins = ", ".join(f"{w['t'][0]:.1f}-{w['t'][1]:.1f} s" for w in gap["windows"][:4])
    return (f"gap: normalised RMS {rms['overall']:.3g} (noise floor 1); excess in {sigs or '-'}"
            + (f"; concentrated in {regs}" if regs else "") + (f"; windows {wins}" if wins else ""))


def format_report(r: dict) -> str:
    lines = []
    rb, ra = r["rms_before"], r["rms_after"]
    lines.append(f"diagnosis of {r['data']} against {r['model']}")
    lines.append("  " + _gap_text(rb, r["where"]))
    prev = r["rounds"][-1]["base"] if r.get("rounds") else []
    against = "the model as is" if not prev else "the model with " + " + ".join(prev)
    lines.append(f"  candidates (BIC = chi2 + k ln N, lower is better; dBIC against {against}):")
    for i, e in enumerate(r["ranking"], 1):
        label = " + ".join(e.get("effects") or [e["effect"]])
        if e.get("fit") == "fit":
            lines.append(f"   {i:2d} {label:24s} dBIC {e['delta_bic']:11.1f}  RMS {e['rms']:6.3f}  "
                         f"{_fmt_params(e['params'])}")
        else:
            lines.append(f"    - {e['effect']:24s} {e['status']}: {e.get('note', '')}")
    eff = r["effect"]
    if eff == "ambiguous":
        lines.append(f"  verdict: ambiguous between {', '.join(' + '.join(a['effects']) for a in r['ambiguous'])}. "
                     f"The model is not changed.")
        lines.append(f"  {r['suggested_test']}")
    elif eff == "none":
        if r.get("best_partial"):
            bp = r["best_partial"]
            lines.append(f"  verdict: none. The best candidate, {' + '.join(bp['effects'])} "
                         f"({_fmt_params(bp['params'])}), is significant but leaves RMS {bp['rms']:.3g}: it does not "
                         f"explain the gap (an effect outside the library, or several: try --max-effects 2). The "
                         f"model is not changed.")
        else:
            lines.append(f"  verdict: none ({r.get('reason') or 'no significant gap'}). The model is not changed.")
    else:
        lines.append(f"  verdict: {eff} explains the gap: RMS {rb['overall']:.3g} -> {ra['overall']:.3g} "
                     f"(held-out part {r['holdout']['rms_before']:.3g} -> {r['holdout']['rms_after']:.3g})")
        lines.append(f"    fitted: {_fmt_params(r['params'])}"
                     + (f"; fixed: {', '.join(f'{k} = {v}' for k, v in r['fixed'].items())}" if r["fixed"] else ""))
        worst = sorted(rb["signals"].items(), key=lambda kv: -kv[1])[:3]
        lines.append("    RMS per signal before -> after: " + ", ".join(
            f"{n} {v:.2f} -> {ra['signals'][n]:.2f}" for n, v in worst))
    for o in r.get("overturned", []):
        lines.append(f"  note: {o['dropped']} was dropped once {o['after_adding']} joined (joint fit)")
    if r.get("files"):
        lines.append("  wrote " + ", ".join(Path(p).name for p in r["files"].values()))
    t = r["timing"]
    lines.append(f"  ({t['wall_s']:.1f} s, {t.get('simulations', '?')} simulations, "
                 f"{t.get('candidates_fitted', '?')} candidates fitted, {t.get('workers', 1)} worker(s))")
    return "\n".join(lines)


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, Path):
        return str(obj)
    return obj


# ============================================================================================ augmented YAML
def _quantity(value: float, p: FitParam):
    """A fitted value for the YAML file: a number with the parameter's display unit, a bare number if
    dimensionless."""
    unit = p.display_unit
    if unit in ("1", ""):
        return float(f"{value:.5g}")
    try:
        v = value * factor(p.unit, unit)
    except UnitError:
        v, unit = value, p.unit
    return f"{v:.5g} {unit}"


def augmented_changes(problem: Problem, theta) -> dict:
    """{component: {key: YAML value}} that turn the user's model into the diagnosed one."""
    changes: dict = {}
    for eid in problem.effects:
        eff = EFFECTS[eid]
        for c in components_of(problem.model, eff.components):
            for opt, val in eff.options.items():
                changes.setdefault(c.path, {})[opt] = val
            for par, (val, unit) in eff.fixed.items():
                changes.setdefault(c.path, {})[par] = f"{val:g} {unit}" if unit not in ("1", "") else val
    for s, th in zip(problem.slots, theta):
        for k in s.keys:
            comp, par = k.rsplit(".", 1)
            changes.setdefault(comp, {})[par] = _quantity(float(th), s.param)
    return changes


def write_augmented_yaml(model_path, problem: Problem, theta, out_path, data_path=None) -> Path:
    """The user's model file with the effect's options and fitted values written in: the original text is kept
    (comments, order, layout); changed keys are edited in place, new ones added to the component's mapping, and
    relative paths are rewritten for the new location. The result is checked by reading it back."""
    model_path, out_path = Path(model_path), Path(out_path)
    text = model_path.read_text()
    changes = augmented_changes(problem, theta)
    new = text
    for comp, kv in changes.items():
        new = _edit_component(new, comp, kv)
    new = _rebase_paths(new, model_path.parent.resolve(), out_path.parent.resolve())
    head = [f"# model_augmented.yaml, written by `dcsim diagnose` on {_dt.date.today().isoformat()}:",
            f"#   model {model_path}", f"#   data  {data_path}" if data_path else None,
            f"#   effect: {' + '.join(problem.effects)} -> "
            + "; ".join(f"{c}: " + ", ".join(f"{k}: {v}" for k, v in kv.items()) for c, kv in changes.items()),
            "# Everything else is the original file (relative paths adjusted to this folder).", ""]
    new = "\n".join(h for h in head if h is not None) + "\n" + new
    if not _verify_augmented(new, text, changes, model_path, out_path):
        data = yaml.safe_load(text)
        for comp, kv in changes.items():
            data["components"][comp].update(kv)
        new = ("\n".join(h for h in head if h is not None)
               + "\n# (the original layout could not be kept: the file was re-written from its parsed content)\n"
               + yaml.safe_dump(_abs_paths(data, model_path.parent), sort_keys=False, default_flow_style=None,
                                width=120))
    out_path.parent.mkdir(parents=True, exist_ok=True)
    out_path.write_text(new)
    return out_path


def _find_component_span(lines, comp):
    """(line index of 'comp:', indentation) inside the top-level 'components:' mapping."""
    in_comps = False
    ind = None
    for i, line in enumerate(lines):
        s = line.split("#", 1)[0].rstrip() if not line.lstrip().startswith("#") else ""
        if not s:
            continue
        if re.match(r"^components\s*:", s):
            in_comps = True
            continue
        if in_comps and re.match(r"^\S", s):
            in_comps = False
        if in_comps:
            m = re.match(r"^(\s+)([\w-]+)\s*:", s)
            if m:
                if ind is None:
                    ind = len(m.group(1))
                if len(m.group(1)) == ind and m.group(2) == comp:
                    return i, ind
    return None, None


def _flow_span(text, pos):
    """(start, end) character offsets of the flow mapping that opens at text[pos] == '{' (end: its '}')."""
    depth, quote, i = 0, None, pos
    while i < len(text):
        ch = text[i]
        if quote:
            quote = None if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif ch == "#" and text[i - 1] in " \t\n":
            i = text.find("\n", i)
            if i < 0:
                return None
            continue
        elif ch == "{":
            depth += 1
        elif ch == "}":
            depth -= 1
            if depth == 0:
                return pos, i
        i += 1
    return None


def _edit_component(text, comp, kv) -> str:
    """Set keys of one component entry in a model YAML text, keeping everything else as written."""
    lines = text.split("\n")
    i, ind = _find_component_span(lines, comp)
    if i is None:
        return text
    line_start = sum(len(line) + 1 for line in lines[:i])
    after_colon = line_start + lines[i].index(":") + 1
    brace = text.find("{", after_colon)
    if brace >= 0 and not text[after_colon:brace].strip():
        span = _flow_span(text, brace)
        if span is None:
            return text
        a, b = span
        body = text[a + 1:b]
        for key, val in kv.items():
            sval = _yaml_scalar(val)
            m = re.search(rf"(^|[,{{\s]){re.escape(key)}\s*:[ \t]*([^,}}\n]*?)([ \t]*)(?=[,}}\n]|$)", body)
            if m:
                body = body[:m.start(2)] + sval + body[m.end(2):]
            else:
                body = body.rstrip() + f", {key}: {sval}"
        return text[:a + 1] + body + text[b:]
    # block mapping: the lines indented below 'comp:'
    last, child_ind = i, None
    for j in range(i + 1, len(lines)):
        s = lines[j]
        if s.strip() and not s.lstrip().startswith("#"):
            cur = len(s) - len(s.lstrip())
            if cur <= ind:
                break
            child_ind = child_ind or cur
            last = j
    child_ind = child_ind or ind + 2
    for key, val in kv.items():
        sval = _yaml_scalar(val)
        for k in range(i + 1, last + 1):
            m = re.match(rf"^(\s{{{child_ind}}}){re.escape(key)}\s*:\s*([^#]*?)(\s*#.*)?$", lines[k])
            if m:
                lines[k] = f"{m.group(1)}{key}: {sval}{m.group(3) or ''}"
                break
        else:
            last += 1
            lines.insert(last, f"{' ' * child_ind}{key}: {sval}  # dcsim diagnose")
    return "\n".join(lines)


def _yaml_scalar(val) -> str:
    if isinstance(val, str):
        s = yaml.safe_dump(val, default_flow_style=True).strip()
        return s[:-4].strip() if s.endswith("...") else s
    return f"{val:g}" if isinstance(val, float) else str(val)


_PATH = re.compile(r"(?<![\w/.~-])((?:\.{1,2}/)?[\w.-]+(?:/[\w.-]+)*\.(?:ya?ml|csv))\b")


def _rebase_paths(text, src_dir: Path, dst_dir: Path) -> str:
    if src_dir == dst_dir:
        return text
    out = []
    for line in text.split("\n"):
        if line.lstrip().startswith("#"):
            out.append(line)
            continue
        code, sep, comment = _split_comment(line)

        def repl(m):
            p = m.group(1)
            if os.path.isabs(p):
                return p
            target = (src_dir / p).resolve()
            if os.path.commonpath([str(target), str(dst_dir)]) == os.path.sep:
                return str(target)  # different trees: an absolute path reads better than ../../../
            return os.path.relpath(target, dst_dir)
        out.append(_PATH.sub(repl, code) + sep + comment)
    return "\n".join(out)


def _split_comment(line):
    quote = None
    for i, ch in enumerate(line):
        if quote:
            quote = None if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif ch == "#" and (i == 0 or line[i - 1] in " \t"):
            return line[:i], "#", line[i + 1:]
    return line, "", ""


def _abs_paths(data, base: Path):
    if isinstance(data, dict):
        return {k: _abs_paths(v, base) for k, v in data.items()}
    if isinstance(data, list):
        return [_abs_paths(v, base) for v in data]
    if isinstance(data, str) and data.endswith((".yaml", ".yml", ".csv")) and not os.path.isabs(data):
        return str((base / data).resolve())
    return data


def _verify_augmented(new, old, changes, model_path, out_path) -> bool:
    try:
        a, b = yaml.safe_load(new), yaml.safe_load(old)
    except yaml.YAMLError:
        return False
    if not isinstance(a, dict) or set(a) != set(b):
        return False
    for comp, entry in b["components"].items():
        got = a["components"].get(comp)
        if not isinstance(got, dict):
            return False
        want = dict(entry)
        want.update({k: yaml.safe_load(_yaml_scalar(v)) for k, v in changes.get(comp, {}).items()})
        for k, v in want.items():
            gv = got.get(k)
            if isinstance(v, str) and v.endswith((".yaml", ".yml", ".csv")):
                if (model_path.parent / v).resolve() != (out_path.parent / str(gv)).resolve():
                    return False
            elif gv != v:
                return False
        if set(got) != set(want):
            return False
    return a.get("connections") == b.get("connections")


# ============================================================================================ synthetic records
def make_hidden_effect_record(out_csv, effect: str = "none", magnitude: float = 1.0, noise: float = 1.0,
                              seed: int = 0, model=DEFAULT_MODEL, cycle=DEFAULT_CYCLE, sets: dict | None = None,
                              values: dict | None = None, duration=None, dt=None, measured: dict | None = None,
                              blind: bool = False, rtol: float = 1e-8, atol: float = 1e-6) -> dict:
    """Write a SYNTHETIC measured record from `model` with `effect` switched on (or 'none').

    magnitude scales the effect's typical size (diagnosis_effects.value_from_magnitude); values {param: SI}
    overrides single hidden values; sets {'comp.param': value} adds deviations outside the library (the truth
    file lists them). noise scales SENSOR_NOISE. Writes DATA.csv (comment block: SYNTHETIC, model, cycle, effect
    (unless blind), noise, seed, but no hidden values), DATA.yaml (the sidecar) and DATA.truth.yaml (the hidden
    values; `dcsim diagnose` never reads it). Returns the truth dict."""
    out_csv = Path(out_csv)
    measured = dict(measured or SENSOR_NOISE)
    m = load_model(model, None)
    truth_values = {}
    if effect != "none":
        if effect not in EFFECTS:
            raise DiagnosisError(f"unknown effect '{effect}'{nearest(effect, EFFECTS)}; library: {', '.join(EFFECTS)}")
        slots = apply_effects(m, [effect])
        for s in slots:
            v = value_from_magnitude(s.param, magnitude)
            if values and s.param.name in values:
                v = float(values[s.param.name])
            for k in s.keys:
                m.set(k, v)
                truth_values[k] = v
    for k, v in (sets or {}).items():
        m.set(k, v)
    cyc = Cycle.from_yaml(cycle)
    dae = m.dae
    inputs = cyc.bind({d.name: d.unit for d in dae.u})
    t_end = float(duration if duration is not None else cyc.duration)
    step = float(dt if dt is not None else cyc.dt)
    params = {d.name: d.owner.values[d.name.rsplit(".", 1)[1]] for d in dae.p}
    opts = m.solver_options(rtol=rtol, atol=atol, chunk=250)
    sol_full, n_pre, init = run_settled(m, 0.0, t_end, step, inputs, params, None, opts)
    sol = _Tail(sol_full, n_pre)
    rng = np.random.default_rng(seed)
    units = dict(zip(dae.y_names, dae.y_units))
    ins = {n: np.asarray(sol[n], float) for n in dae.u_names}
    meas, sig = {}, {}
    for n, s in measured.items():
        sig[n] = s * noise
        meas[n] = np.asarray(sol[n], float) + rng.normal(0.0, sig[n], len(sol.t))
    rel = os.path.relpath(Path(model).resolve(), out_csv.parent.resolve())
    rel_cycle = os.path.relpath(Path(cycle).resolve(), out_csv.parent.resolve())
    lines = [
        "SYNTHETIC measured record (not measured): made by scripts/make_hidden_effect_data.py (dcsim).",
        f"model: {rel}",
        f"cycle: {rel_cycle} ({t_end:g} s, output step {step * 1e3:g} ms)",
        ("hidden effect: (not stated: blind record)" if blind else
         f"hidden effect: {effect}" + ("" if effect == "none" else " (its parameter values are in the truth file)")),
        "deviations outside the effect library: " + ("see the truth file" if sets else "none"),
        f"sensor noise: white Gaussian, {noise:g} x the rig's sensor noise (standard deviations in the sidecar)",
        f"seed: {seed}; solver: IDAS rtol {rtol:g}, atol {atol:g} (of the nominal scales); initialisation: {init}",
        f"inputs (replayed, noise-free): {', '.join(dae.u_names)}",
        f"truth: {out_csv.with_suffix('').name}.truth.yaml (never read by dcsim diagnose)",
    ]
    display = {"load.x": "mm", "ctrl.x_ref": "mm", "ctrl.v_ref": "mm/s", "load.F_ext": "kN"}
    write_measured(out_csv, sol.t, ins, meas, units, sig, "\n".join(lines), display, model=rel)
    truth = {"effect": effect, "magnitude": magnitude if effect != "none" else 0.0, "values": truth_values,
             "display": {k: _quantity(v, next(p for p in EFFECTS[effect].params if k.endswith("." + p.name)))
                         for k, v in truth_values.items()} if effect != "none" else {},
             "deviations": {k: v for k, v in (sets or {}).items()}, "noise_scale": noise, "seed": seed,
             "model": rel, "cycle": rel_cycle}
    truth_path = out_csv.parent / f"{out_csv.stem}.truth.yaml"
    truth_path.write_text("# TRUTH of a synthetic record: the hidden effect and its values. dcsim diagnose never "
                          "reads this file.\n" + yaml.safe_dump(_jsonable(truth), sort_keys=False))
    return truth


__all__ = ["diagnose", "format_report", "make_hidden_effect_record", "write_augmented_yaml", "Replay", "Problem",
           "DiagnosisError", "SENSOR_NOISE", "EFFECTS"]
