"""Synthetic measured records with a hidden effect, for testing and studying the diagnosis
(scripts/make_hidden_effect_data.py): the record says it is synthetic, its truth file holds the hidden values."""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import yaml

from dcsim.api import load_model
from dcsim.core.component import nearest
from dcsim.cycles.cycle import Cycle
from dcsim.foundations.jsonfile import jsonable
from dcsim.io.measured import write_measured
from dcsim.studies.diagnosis.effects import EFFECTS, apply_effects, value_from_magnitude, yaml_quantity
from dcsim.studies.diagnosis.replay import SolutionTail, run_settled
from dcsim.studies.diagnosis.settings import DEFAULT_CYCLE, DEFAULT_MODEL, SENSOR_NOISE, DiagnosisError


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
    m = load_model(model, None, refuse_machine="the diagnosis")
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
    dae = m.dae
    sol, init, t_end, step = settled_run(m, Cycle.from_yaml(cycle), duration, dt, rtol, atol)
    rng = np.random.default_rng(seed)
    units = dict(zip(dae.y_names, dae.y_units))
    ins = {n: np.asarray(sol[n], float) for n in dae.u_names}
    meas, sig = {}, {}
    for n, s in measured.items():
        sig[n] = s * noise
        meas[n] = np.asarray(sol[n], float) + rng.normal(0.0, sig[n], len(sol.t))
    rel = os.path.relpath(Path(model).resolve(), out_csv.parent.resolve())
    rel_cycle = os.path.relpath(Path(cycle).resolve(), out_csv.parent.resolve())
    header = record_header(out_csv, rel, rel_cycle, t_end, step, effect, blind, bool(sets), noise, seed, rtol, atol,
                            init, dae.u_names)
    display = {"load.x": "mm", "ctrl.x_ref": "mm", "ctrl.v_ref": "mm/s", "load.F_ext": "kN"}
    write_measured(out_csv, sol.t, ins, meas, units, sig, header, display, model=rel)
    truth = {"effect": effect, "magnitude": magnitude if effect != "none" else 0.0, "values": truth_values,
             "display": {k: yaml_quantity(v, next(p for p in EFFECTS[effect].params if k.endswith("." + p.name)))
                         for k, v in truth_values.items()} if effect != "none" else {},
             "deviations": {k: v for k, v in (sets or {}).items()}, "noise_scale": noise, "seed": seed,
             "model": rel, "cycle": rel_cycle}
    truth_path = out_csv.parent / f"{out_csv.stem}.truth.yaml"
    truth_path.write_text("# TRUTH of a synthetic record: the hidden effect and its values. dcsim diagnose never "
                          "reads this file.\n" + yaml.safe_dump(jsonable(truth), sort_keys=False))
    return truth


def settled_run(m, cyc, duration, dt, rtol, atol, t_pre=0.5):
    """(solution from t = 0, how it was initialised, t_end, output step) of model m on cycle cyc, run as the
    diagnosis replays a record (run_settled, straight inputs, interpreted): a synthetic record and its replay start
    alike."""
    dae = m.dae
    inputs = cyc.bind({d.name: d.unit for d in dae.u})
    t_end = float(duration if duration is not None else cyc.duration)
    step = float(dt if dt is not None else cyc.dt)
    params = {d.name: d.owner.values[d.name.rsplit(".", 1)[1]] for d in dae.p}
    opts = m.solver_options(rtol=rtol, atol=atol, chunk=250, inputs="linear", compile=False)
    sol_full, n_pre, init = run_settled(m, 0.0, t_end, step, inputs, params, None, opts, t_pre)
    return SolutionTail(sol_full, n_pre), init, t_end, step


def record_header(out_csv, rel, rel_cycle, t_end, step, effect, blind, deviations, noise, seed, rtol, atol, init,
                   inputs) -> str:
    """The comment block of a synthetic record: what made it, but none of the hidden values."""
    lines = [
        "SYNTHETIC measured record (not measured): made by scripts/make_hidden_effect_data.py (dcsim).",
        f"model: {rel}",
        f"cycle: {rel_cycle} ({t_end:g} s, output step {step * 1e3:g} ms)",
        ("hidden effect: (not stated: blind record)" if blind else
         f"hidden effect: {effect}" + ("" if effect == "none" else " (its parameter values are in the truth file)")),
        "deviations outside the effect library: " + ("see the truth file" if deviations else "none"),
        f"sensor noise: white Gaussian, {noise:g} x the sensors' noise (standard deviations in the sidecar)",
        f"seed: {seed}; solver: IDAS rtol {rtol:g}, atol {atol:g} (of the nominal scales); initialisation: {init}",
        f"inputs (replayed, noise-free): {', '.join(inputs)}",
        f"truth: {out_csv.with_suffix('').name}.truth.yaml (never read by dcsim diagnose)",
    ]
    return "\n".join(lines)
