"""Diagnosis: where a model and a measured record disagree, which physical effect is missing, and how much of the
gap it closes.

    from dcsim.studies.diagnosis import diagnose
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
3. Candidates. The effect library (effects.EFFECTS) as data: options to switch on, 1-2 physical
   parameters to fit. A candidate model is the user's YAML with the effect applied through Model.set.
4. Screening, then fitting. Every applicable candidate gets a finite-difference sensitivity of the IDAS run at its
   start guess (integrated at SCREEN_RTOL_FACTOR x the fit's rtol, as is the current model it is compared with)
   and one Gauss-Newton step linearised in the effect's natural coordinate (the deviation from the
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
5. Choice. Ranking by BIC = chi^2 + k ln N on the noise-normalised residuals; every decision by one criterion, the
   corrected BIC c chi^2 + k ln(c N) with c = N_eff / N (decide.criterion: N_eff = N (1 - rho_1) / (1 + rho_1) for
   the residuals' serial correlation). An effect is *significant* when its corrected BIC margin over the model as it
   is exceeds SIG_MARGIN, and the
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

import math
import time
from pathlib import Path

import numpy as np

from dcsim.core.component import nearest
from dcsim.foundations.blas import one_blas_thread
from dcsim.foundations.jsonfile import write_json
from dcsim.io.measured import read_measured
from dcsim.studies.diagnosis.augmented import write_augmented_yaml
from dcsim.studies.diagnosis.decide import Verdict, bic, criterion, decide, implausible, neff, screen_note, suggest_test
from dcsim.studies.diagnosis.effects import EFFECTS, LIBRARY, REFINEMENTS, applicability
from dcsim.studies.diagnosis.fit import Fitted, Problem, diagnosis_model
from dcsim.studies.diagnosis.machine import machine_source
from dcsim.studies.diagnosis.nuisance import nuisance_sensitivity
from dcsim.studies.diagnosis.reconstruction import reconstruction_sigma
from dcsim.studies.diagnosis.report import build_report, fmt_params, format_report, gap_text, rank_entry
from dcsim.studies.diagnosis.settings import N_FULL, REPLAY_RTOL, SIG_MARGIN, DiagnosisError, diagnosis_workers
from dcsim.studies.diagnosis.statistics import count, holdout_mask, regions, rms_table, where
from dcsim.studies.diagnosis.uncertainty import parameter_uncertainty
from dcsim.studies.diagnosis.workers import RecordFit, bind_pool, cached_here, open_pool, run_tasks


def diagnose(model_path, data_path, out_dir=None, max_effects: int = 1, effects=None, sidecar=None,
             allow_missing=False, plots=True, log=print, rtol=REPLAY_RTOL, overrides: dict | None = None,
             n_full: int = N_FULL, workers: int | None = None, system: str | None = None) -> dict:
    """Run the diagnosis. Returns the report dict (also written to out_dir/diagnosis.json when out_dir is given).

    effects: a subset of the library to consider (default all); workers: processes for the candidate fits
    (default min(2, cores), or the environment variable DCSIM_WORKERS); system: the system of a machine file
    ('dc', 'ls'; machine.py: the record's shaft speed is replayed where it carries one)."""
    with one_blas_thread():  # the fits' small dense algebra (J^T J, the nuisances' projection): foundations/blas.py
        return _diagnose(model_path, data_path, out_dir, max_effects, effects, sidecar, allow_missing, plots, log,
                         rtol, overrides, n_full, workers, system)


def _diagnose(model_path, data_path, out_dir, max_effects, effects, sidecar, allow_missing, plots, log, rtol,
              overrides, n_full, workers, system) -> dict:
    wall0 = time.perf_counter()
    log = log or (lambda *a, **k: None)
    model_path = machine_source(model_path, system, data_path)  # a Path, or a machine file's Recipe
    pool_ids = _library_subset(effects)
    data = probe_data(model_path, data_path, sidecar, allow_missing, overrides)
    log(f"dcsim diagnose: model {model_path}, data {data.path} ({data.t[-1] - data.t[0]:.3g} s, {len(data.t)} "
        f"samples, {len(data.names)} measured signals: {', '.join(data.names)})")
    for w in data.warnings:
        log(f"  warning: {w}")
    pool = open_pool(diagnosis_workers() if workers is None else workers)
    with pool:
        return _diagnose_record(pool, model_path, data, out_dir, max_effects, pool_ids, plots, log, rtol, overrides,
                                n_full, wall0)


def _diagnose_record(pool, model_path, data, out_dir, max_effects, pool_ids, plots, log, rtol, overrides, n_full,
                     wall0) -> dict:
    ctx, base, E_nominal = _baseline(model_path, data, overrides, rtol)
    fit0 = ctx.fitted(base, base.theta, "base")
    res0 = base.solution(base.theta)
    if fit0 is None or res0 is None:
        raise DiagnosisError(f"{model_path}: the model as it is does not simulate the record {data.path} (IDAS "
                             f"failed on the run with the nuisances profiled); check the inputs and the initial state")
    N = count(fit0.E)
    rms_before = rms_table(E_nominal, data.names)  # the model as given; the nuisances' share is in the report
    reg = regions(res0.sol, data, base.model)
    gap = where(fit0.E, data, reg)
    log("  " + gap_text(rms_before, gap))
    bind_pool(pool, ctx)
    stats = {"simulations": base.replay.runs, "sim_s": base.replay.wall, "steps": base.replay.steps,
             "jacobians": base.replay.jacobians, "jacobian_runs": base.replay.jacobian_runs, "candidates_screened": 0,
             "candidates_fitted": 0, "workers": pool.workers}
    search = _search(pool, ctx, base, fit0, reg, pool_ids, max_effects, n_full, N, stats, log)
    pool.close()  # the final model's uncertainty and the files need no workers
    chosen, current, verdict, rounds, overturned = search
    claimed = verdict is not None and verdict.claimed
    final_prob = after_res = None
    extra = {"nuisance_info": ctx.nuisance_info, "input_reconstruction": ctx.reconstruction}
    if claimed:
        final_prob = ctx.problem(tuple(chosen), current.values())
        rp = final_prob.replay
        counters = ("runs", "wall", "steps", "jacobians", "jacobian_runs")
        before = {c: getattr(rp, c) for c in counters}
        after_res = final_prob.solution(current.theta)
        extra["uncertainty"] = parameter_uncertainty(final_prob, current.theta, ctx.train, current.stderr)
        done = {c: getattr(rp, c) - before[c] for c in counters}
        done["sim_s"] = done.pop("wall")
        _count_runs(stats, done)
        if verdict.form_mismatch:
            extra["residue"] = where(current.E, data, reg)
    report = build_report(model_path, data, fit0, current, chosen, verdict, rounds, overturned, gap, rms_before, N,
                          base, res0, stats, extra)
    if out_dir is not None:
        _write_files(Path(out_dir), report, model_path, data, final_prob, current, fit0, gap, reg, res0, after_res,
                     plots)
    report["timing"]["wall_s"] = round(time.perf_counter() - wall0, 2)
    if out_dir is not None:
        write_json(Path(out_dir) / "diagnosis.json", report)
    log(format_report(report))
    return report


def _library_subset(effects) -> list:
    pool_ids = list(effects) if effects else list(LIBRARY)
    unknown = [e for e in pool_ids if e not in EFFECTS]
    if unknown:
        raise DiagnosisError(f"unknown effect(s) {', '.join(unknown)}{nearest(unknown[0], EFFECTS)}; the library: "
                             f"{', '.join(EFFECTS)}")
    return pool_ids


def probe_data(model_path, data_path, sidecar, allow_missing, overrides):
    """The measured record, read against the model's outputs (units) and inputs."""
    m = diagnosis_model(model_path, overrides)
    dae = m.dae
    units = dict(zip(dae.y_names, dae.y_units))
    return read_measured(data_path, units, dae.u_names, sidecar=sidecar, allow_missing=allow_missing)


def _baseline(model_path, data, overrides, rtol) -> tuple[RecordFit, Problem, np.ndarray]:
    """The record's fitting context, the model as is with the nuisances (load, bulk modulus, sensor offsets:
    nuisance.py) profiled out of every residual, and the residual of the model as given (only its initial states
    profiled): the gap the user's model leaves, reported as rms_before. Every residual is normalised by the sensor
    noise widened where the record's sampling leaves the inputs unknown (reconstruction.py)."""
    hold = holdout_mask(data.t)
    train_cols, hold_cols = np.flatnonzero(~hold), np.flatnonzero(hold)
    plain = RecordFit(model_path, data, overrides, rtol, train_cols, hold_cols)
    base = plain.problem((), None)
    E_raw = base.evaluate(base.theta)
    if E_raw is None:
        raise DiagnosisError(f"{model_path}: the model does not simulate the record {data.path} (IDAS failed); "
                             f"check the inputs and the initial state")
    sigma, recon = reconstruction_sigma(base)
    base.set_sigma(sigma)
    E_raw = base.evaluate(base.theta)
    nuis_names, S, priors, info = nuisance_sensitivity(base, E_raw)
    nuisance = (nuis_names, S, train_cols, priors) if nuis_names else None
    ctx = RecordFit(model_path, data, overrides, rtol, train_cols, hold_cols, nuisance, sigma)
    ctx.nuisance_info = info
    ctx.reconstruction = recon
    base.nuisance = nuisance
    base.set_sigma(sigma)  # its run renormalised with the nuisances profiled, not run again
    ctx.adopt(base)
    return ctx, base, E_raw


def _search(pool, ctx: RecordFit, base: Problem, fit0: Fitted, reg, pool_ids, max_effects, n_full, N, stats, log):
    """The rounds: each adds the effect that explains most of what is left, until one explains the gap, none is
    significant, or two are ambiguous. Returns (chosen, current fit, verdict, rounds, overturned)."""
    chosen: list[str] = []
    current = fit0
    rounds, overturned = [], []
    verdict = None
    for rnd in range(1, max(1, max_effects) + 1):
        ranking, fitted = _round(pool, ctx, base.model, chosen, current, pool_ids, n_full, N, stats, log)
        decision = decide(current, fitted, N, fit0, ctx.hold)
        if decision.verdict == "ambiguous":
            decision = decision.replace(suggested_test=suggest_test(decision.candidates, ctx, reg))
        rounds.append({"round": rnd, "base": list(chosen), "decision": decision.verdict,
                       "ranking": [rank_entry(r, current, N, ctx.train) for r in ranking]})
        if decision.verdict in ("none", "ambiguous"):
            if verdict is not None and verdict.form_mismatch:  # keep the graded claim
                verdict = verdict.replace(next_round=decision.reason or decision.verdict)
            else:
                verdict = decision
            break
        decision = _drop_redundant(pool, ctx, chosen, decision, N, stats, log, overturned)
        decision = _refine(pool, ctx, decision, current, fit0, N, stats, log)
        decision = _polish_mass(pool, ctx, decision, current, fit0, N, stats, log)
        verdict = decision
        chosen = list(decision.best.effects)
        current = decision.best
        if decision.explained:
            break
    return chosen, current, verdict, rounds, overturned


def _refine(pool, ctx: RecordFit, decision: Verdict, before: Fitted, fit0: Fitted, N, stats, log) -> Verdict:
    """Free-form and per-component variants of the newly chosen effect (effects.REFINEMENTS: the Stribeck curve's
    shape, the leakage exponent, one value per line or check valve): a variant replaces the effect when it is
    significantly better (corrected BIC margin over SIG_MARGIN); the verdict's grade is then taken again. Tried
    only when the library's form leaves a gap."""
    best = decision.best
    new = [e for e in best.effects if e not in before.effects]
    if decision.explained or len(new) != 1 or new[0] not in REFINEMENTS:
        return decision  # explained as it is: the library's form is enough
    vals = best.values()
    specs = []
    for variant in REFINEMENTS[new[0]]:
        effects = tuple(variant if e == new[0] else e for e in best.effects)
        try:
            prob = ctx.problem(effects, vals)
        except DiagnosisError:
            continue
        # up to 16 iterations: a variant frees 2-5 parameters at once, from the library form's optimum
        specs.append({"kind": "fit", "effects": effects, "values": vals, "max_iter": 16,
                      "theta": [vals.get(sl.keys[0], start_from_record(sl, ctx.data)) for sl in prob.slots]})
    c = neff(best)
    tried = []
    refined = None
    for _spec, out in zip(specs, run_tasks(pool, specs)):
        _count_runs(stats, out)
        alt = out.get("fitted")
        if alt is None:
            continue
        gain = criterion(best, alt, N, c)
        tried.append({"effects": list(alt.effects), "corrected_bic_gain": round(gain, 1)})
        log(f"  variant {' + '.join(alt.effects):40s} RMS {math.sqrt(alt.chi2_all / N):7.3f}  corrected BIC gain "
            f"{gain:.1f}")
        if gain > SIG_MARGIN and (refined is None or alt.chi2_all < best.chi2_all):
            best, refined = alt, list(alt.effects)
    decision = decision.replace(details={**decision.details, "variants": tried})
    if refined:
        decision = decision.graded(best, before, fit0, N, refined=refined)
    return decision


def _polish_mass(pool, ctx: RecordFit, decision: Verdict, before: Fitted, fit0: Fitted, N, stats, log) -> Verdict:
    """The chosen effect refitted with the load mass free (effects 'load_mass'), when it leaves a gap and the
    profiled mass sits more than 1 % off nominal: the linear mass correction is then not accurate (the load
    reversal). The joint fit replaces the effect's when it is significantly better (corrected BIC over
    SIG_MARGIN) and the mass stays inside its range; the mass is reported as a nominal refit, not an effect."""
    best = decision.best
    dx = best.nuisance.get("load_mass", 0.0)
    if decision.explained or "load_mass" in best.effects or abs(dx) < 0.01 \
            or applicability(ctx.problem((), None).model, EFFECTS["load_mass"]):
        return decision
    effects = tuple(best.effects) + ("load_mass",)
    vals = best.values()
    prob = ctx.problem(effects, vals)
    theta = [vals.get(sl.keys[0], sl.start * (1 + dx) if sl.effect == "load_mass" else sl.start)
             for sl in prob.slots]
    out = run_tasks(pool, [{"kind": "fit", "effects": effects, "values": vals, "theta": theta, "max_iter": 10}])[0]
    _count_runs(stats, out)
    alt = out.get("fitted")
    if alt is None:
        return decision
    gain = criterion(best, alt, N, neff(best))
    log(f"  with the load mass refitted {' + '.join(alt.effects):26s} RMS {math.sqrt(alt.chi2_all / N):7.3f}  "
        f"corrected BIC gain {gain:.1f}")
    refit = {"corrected_bic_gain": round(gain, 1), "kept": gain > SIG_MARGIN and not implausible(alt, best)}
    decision = decision.replace(details={**decision.details, "mass_refit": refit})
    return decision.graded(alt, before, fit0, N) if refit["kept"] else decision


def start_from_record(slot, data) -> float:
    """A variant parameter's start: where the record itself says, or the library's. A rate limit starts at the
    largest rate of the measured displacement (3-sample mean): a limit above every rate the record shows never
    acts, gives the fit no gradient and would keep it where it started."""
    if slot.param.name == "eps_rate_max":
        k = np.ones(3) / 3
        rates = [float(np.nanmax(np.abs(np.gradient(np.convolve(y, k, mode="valid"), data.t[1:-1]))))
                 for n, y in data.measurements.items() if n.endswith(".eps") and len(y) > 4]
        if rates:
            lo, hi = slot.param.bounds
            return min(max(max(rates), lo), hi)
    return slot.start


def _drop_redundant(pool, ctx: RecordFit, chosen, decision: Verdict, N, stats, log, overturned) -> Verdict:
    """Backward check: is each earlier pick still needed once the new effect is in? (a greedy first pick that the
    joint fit makes redundant, the joint fit not significantly better than the one without it, is dropped)"""
    best = decision.best
    new_effects = list(best.effects)
    for e in list(chosen):
        if len(new_effects) < 2:
            break
        rest = tuple(x for x in new_effects if x != e)
        vals = {k: v for k, v in best.values().items() if not any(k in s.keys for s in best.slots if s.effect == e)}
        spec = {"kind": "fit", "effects": rest, "values": vals,
                "theta": [vals.get(s.keys[0], s.start) for s in ctx.problem(rest, vals).slots]}
        out = run_tasks(pool, [spec])[0]
        alt = out.get("fitted")
        _count_runs(stats, out)
        if alt is not None and criterion(alt, best, N, neff(best)) <= SIG_MARGIN:
            overturned.append({"dropped": e, "after_adding": decision.effect, "bic_with": bic(best, N),
                               "bic_without": bic(alt, N)})
            log(f"  the joint fit makes {e} redundant: dropped")
            best, new_effects = alt, list(rest)
            decision = decision.replace(best=best)
    return decision


def _round(pool, ctx: RecordFit, model, chosen, current: Fitted, pool_ids, n_full, N, stats, log):
    """Screen every remaining effect added to the current set, fit the best few fully. Returns (ranking, fitted)."""
    t0 = time.perf_counter()
    values = current.values()
    entries, specs = _screen_specs(model, chosen, values, pool_ids)
    # the current model at the screening's tolerance: each candidate's screened gain is taken against it, and its
    # predicted chi^2 carried over to the current fit's tolerance by the difference
    baseline = {"kind": "screen_baseline", "effects": tuple(chosen), "values": values, "theta": list(current.theta)}
    here = cached_here(ctx, baseline)  # the first round's is the baseline's own run: not run again on a worker
    results = run_tasks(pool, specs + ([] if here else [baseline])) + ([here] if here else [])
    _count_runs(stats, results[-1])
    ref = results[-1].get("fitted")
    offset = 0.0 if ref is None else current.chi2_train - ref.chi2_train
    live = []
    for spec, res in zip(specs, results[:-1]):
        entry = next(e for e in entries if e["effect"] == spec["new"])
        _count_runs(stats, res)
        if "error" in res or res.get("fitted") is None:
            entry.update(status="failed", note=res.get("error", "the model does not run at the screening point"))
            continue
        entry["fitted"] = res["fitted"]
        sc = res["fitted"].screen
        sc["predicted"] = sc.get("predicted", math.inf) + offset
        entry["gain"] = current.chi2_train - min(res["fitted"].chi2_train + offset, sc["predicted"])
        entry["gain_screen"] = entry["gain"]
        live.append(entry)
    stats["candidates_screened"] += len(live)
    live.sort(key=lambda e: -e["gain"])
    best_gain = max([e["gain"] for e in live] + [0.0])
    excess = max(current.chi2_train - count(current.E, ctx.train), 1.0)
    to_fit = [e for i, e in enumerate(live) if i < n_full and e["gain"] > 0 and (i < 2 or e["gain"] > 0.25 * best_gain)]
    fit_specs = [{"kind": "fit", "effects": e["fitted"].effects, "values": values, "theta": list(e["fitted"].theta),
                  "screen": e["fitted"].screen} for e in to_fit]
    fitted = []
    for e, res in zip(to_fit, run_tasks(pool, fit_specs)):
        _count_runs(stats, res)
        if "error" in res or res.get("fitted") is None:
            e.update(status="failed", note=res.get("error", "the fit does not run"))
            continue
        f = res["fitted"]
        e["fitted"], e["status"] = f, "fitted"
        fitted.append(f)
        log(f"  fitted {' + '.join(f.effects):40s} RMS {math.sqrt(f.chi2_all / N):7.3f}  {fmt_params(f.params())}"
            f"  ({f.iterations} iterations)")
    for e in live:
        if e["status"] == "screened":
            e["status"] = "screened out"
            e["note"] = screen_note(e["fitted"].screen, e["gain"], excess, best_gain)
    stats["candidates_fitted"] += len(fitted)
    log(f"  round {len(chosen) + 1}: {len(live)} candidates screened, {len(fitted)} fitted in "
        f"{time.perf_counter() - t0:.1f} s")
    return entries, fitted


def _screen_specs(model, chosen, values, pool_ids) -> tuple[list, list]:
    """The ranking entries of every library effect not yet chosen (excluded, not applicable or to be screened) and
    the screening tasks of the applicable ones."""
    groups = {EFFECTS[e].group for e in chosen if EFFECTS[e].group}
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
        entries.append({"effect": eid, "status": "screened"})
        specs.append({"kind": "screen", "effects": tuple(chosen) + (eid,), "values": values, "new": eid})
    for eid in variants_of_pool(pool_ids, chosen):  # listed, so the ranking names every entry of the library
        base = EFFECTS[eid].refines
        entries.append({"effect": eid, "status": "variant",
                        "note": f"a free-form or per-component variant of {base}: tried only once {base} is "
                                f"chosen and its library form leaves a gap"})
    return entries, specs


def variants_of_pool(pool_ids, chosen) -> list:
    """The variants of the pool's effects that are not in the current set."""
    return [v for e in pool_ids for v in REFINEMENTS.get(e, []) if v not in chosen]


def _count_runs(stats, res):
    stats["simulations"] += res.get("runs", 0)
    stats["sim_s"] += res.get("sim_s", 0.0)
    stats["steps"] += res.get("steps", 0)
    stats["jacobians"] += res.get("jacobians", 0)
    stats["jacobian_runs"] += res.get("jacobian_runs", 0)


def _write_files(out: Path, report, model_path, data, final_prob, current, fit0, gap, reg, res0, after_res, plots):
    """model_augmented.yaml (only with an explaining effect; an older one removed otherwise) and the plots."""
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

        E_after = current.E if final_prob is not None else None
        report["files"]["residuals"] = str(plot_residuals(data, fit0.E, gap, reg, out / "residuals.png", E_after))
        report["files"]["before_after"] = str(plot_before_after(data, res0, after_res, report,
                                                                out / "before_after.png"))
