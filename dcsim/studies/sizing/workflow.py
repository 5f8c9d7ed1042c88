"""Sizing the low-pressure source (charge pump and accumulator) by optimal control on the simulator's own DAE.

The paper: "the size of the low pressure source (pump (4) and accumulator (5)) should be optimized according to
typical working cycles". The assembled DAE that IDAS integrates is transcribed by Radau collocation
(`dcsim.solve.collocation`), the parameters marked `design:` in the model become decision variables, and

    minimise   E_loss(charge pump) + E_loss(low-pressure relief) + w * V0_accumulator
    subject to p_min <= p_LP(t) <= p_max                     no cavitation / below the low-pressure relief
               V_gas(t) >= V0 (1 / r_max)^(1 / kappa)        the accumulator's compression ratio r_max (4 : 1)
               p0 <= 0.9 p_min                               precharge below the lowest working pressure
               p_LP(T) = p_LP(0)                             periodic: the thousandth cycle looks the same

A sweep over w gives the Pareto front of losses against accumulator size. Every optimum is re-simulated with
IDAS; the constraints are checked there and the largest collocation-IDAS difference is reported. Several cycles
make one NLP (one transcription per cycle sharing the design variables, the losses summed).

method: full collocates the whole DAE; staged tears the low-pressure source out of the machine, sizes it on the
flows the machine draws (recorded by IDAS) and iterates with IDAS runs of the whole machine (sizing_staged.py).

The model says what to size in a `sizing:` section (defaults in SIZING_DEFAULTS):

    sizing:
      line_pressure: acc.p            # the low-pressure line's pressure state
      accumulator: acc                # its accumulator component
      losses: [cp, rv_lp]             # components whose losses the objective counts
      p_min: 15 bar
      p_max: 28 bar
      weights: [0, 200, 1000]         # J per litre of accumulator volume
      mesh_dt: 20 ms
      method: full                    # or staged (source, line_port, outer_max, outer_tol)
"""
from __future__ import annotations

import time as _time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dcsim.core.component import ModelError, nearest
from dcsim.foundations.units import to_si
from dcsim.solve.simulate import SimulationError
from dcsim.studies.sizing.staged import TornSource, cycle_name, first_start, solve_from_starts

SIZING_DEFAULTS = {
    "line_pressure": "acc.p",
    "accumulator": "acc",
    "losses": [],
    "p_min": "15 bar",
    "p_max": "28 bar",
    "compression_ratio_max": 4.0,
    "weights": [0.0, 200.0, 1000.0],
    "mesh_dt": None,
    "degree": 3,
    "max_iter": 200,
    "method": "full",      # full: collocation of the whole DAE; staged: the torn-out source (sizing_staged)
    "source": None,        # staged: the source's components (default: the accumulator and the loss owners)
    "line_port": None,     # staged: the port whose node is the line (default: <accumulator>.A)
    "outer_max": 4,        # staged: largest number of machine runs per weight
    "outer_tol": 0.01,     # staged: design change and line-pressure gap (relative) that end the iterations
}
METHODS = ("full", "staged")


class SizingError(RuntimeError):
    """The bounds cannot be met: the message says which constraint binds and where in the cycle."""

    def __init__(self, message, report: dict | None = None):
        super().__init__(message)
        self.report = report or {}


@dataclass
class SizingSetup:
    line_pressure: str
    accumulator: str
    loss_owners: list
    p_min: float
    p_max: float
    r_max: float
    weights: list
    mesh_dt: float | None
    degree: int
    max_iter: int
    design: dict = field(default_factory=dict)  # parameter name -> (lower, upper) SI
    method: str = "full"
    source: list = field(default_factory=list)
    line_port: str = ""
    outer_max: int = 4
    outer_tol: float = 0.01

    @classmethod
    def from_model(cls, model) -> "SizingSetup":
        raw = {**SIZING_DEFAULTS, **(model.data.get("sizing") or {})}
        unknown = set(raw) - set(SIZING_DEFAULTS)
        if unknown:
            key = sorted(unknown)[0]
            raise ModelError(f"{model.source}: sizing.{key}: unknown key{nearest(key, SIZING_DEFAULTS)}; valid: "
                             f"{', '.join(SIZING_DEFAULTS)}")
        dae = model.dae
        design = {d.name: d.design for d in dae.p if d.design is not None}
        if not design and model.data.get("design") and getattr(model, "variant", None) not in (None, "dc"):
            raise ModelError(f"{model.source}: the {model.variant} system has no low-pressure source to size; "
                             f"design: marks the DC machine's (drop --system {model.variant})")
        if not design:
            raise ModelError(f"{model.source}: no design variables: mark some under 'design:' (e.g. acc.V0: [1 L, "
                             f"20 L])")
        if raw["line_pressure"] not in dae.x_names:
            raise ModelError(f"{model.source}: sizing.line_pressure: '{raw['line_pressure']}' is not a state"
                             f"{nearest(raw['line_pressure'], dae.x_names)}")
        owners = {pt.where for pt in dae.powers}
        for o in raw["losses"]:
            if o not in owners:
                raise ModelError(f"{model.source}: sizing.losses: no losses booked by '{o}'{nearest(o, owners)}")
        if raw["method"] not in METHODS:
            raise ModelError(f"{model.source}: sizing.method: '{raw['method']}' is not one of {list(METHODS)}")
        dt = to_si(raw["mesh_dt"], "s") if raw["mesh_dt"] is not None else None
        source = list(raw["source"] or dict.fromkeys([raw["accumulator"], *raw["losses"]]))
        return cls(raw["line_pressure"], raw["accumulator"], list(raw["losses"]), to_si(raw["p_min"], "Pa"),
                   to_si(raw["p_max"], "Pa"), float(raw["compression_ratio_max"]),
                   [float(to_si(w, "J/L")) if isinstance(w, str) else float(w) for w in raw["weights"]], dt,
                   int(raw["degree"]), int(raw["max_iter"]), design, raw["method"], source,
                   raw["line_port"] or f"{raw['accumulator']}.A", int(raw["outer_max"]), float(raw["outer_tol"]))


def describe_sizing(model) -> str:
    """The model's sizing section checked without solving (for `dcsim check`): keys, design variables, and
    for the staged method the cut of the torn-out source. Raises ModelError naming the file and key."""
    setup = SizingSetup.from_model(model)
    text = (f"{setup.method}, design {', '.join(setup.design)}; band {setup.p_min / 1e5:g} .. "
            f"{setup.p_max / 1e5:g} bar on {setup.line_pressure}")
    if setup.method == "staged":
        torn = TornSource(model, setup)
        n = len(torn.dae.x_names)
        text += (f"; source {', '.join(setup.source)} torn out at {len(torn.cuts)} cuts "
                 f"({n} state{'s' if n != 1 else ''})")
    return text


def _loss_terms(dae, owners):
    return [pt.name for pt in dae.powers if pt.role == "loss" and (pt.where in owners or pt.owner.path in owners)]


def _pose(cols, dae, setup: SizingSetup, weight: float):
    """The sizing problem on one or several Collocations sharing one NLP (one per cycle; of the whole model or
    of its torn-out low-pressure source): periodic line, pressure band and compression ratio on each, precharge
    below the band, objective = the losses summed over the cycles + w V0. Returns the loss terms counted."""
    acc = setup.accumulator
    terms = _loss_terms(dae, setup.loss_owners)
    V0 = cols[0].param(f"{acc}.V0")
    loss = 0.0
    for col in cols:
        col.make_periodic([setup.line_pressure])
        col.add_path_bounds(setup.line_pressure, lower=setup.p_min, upper=setup.p_max)
        if f"{acc}.V_gas" in dae.y_names:
            # the compression ratio limit of a bladder accumulator: V_gas >= V0 (1 / r_max)^(1 / kappa)
            kappa = col.param(f"{acc}.kappa")
            col.opti.subject_to(col.signal(f"{acc}.V_gas") / V0 >= (1.0 / setup.r_max) ** (1.0 / kappa))
        loss = loss + (sum(col.energy(t) for t in terms) if terms else 0.0)
    if f"{acc}.p0" in setup.design:
        cols[0].opti.subject_to(cols[0].param(f"{acc}.p0") <= 0.9 * setup.p_min)  # precharge below the band
    cols[0].minimize(loss + weight * 1e3 * V0, 1e3)  # weight in J per litre; the objective in kJ for IPOPT
    return terms


def _solve_full(model, cycles, setup: SizingSetup, weight: float, bases, warms):
    """The collocation of the whole model, one transcription per cycle in one NLP; `bases` are the IDAS runs of
    the initial design (their initial states are the problem's, so the steady start is computed once)."""
    from dcsim.solve.collocation import Collocation

    cols = []
    for cycle, base, warm in zip(cycles, bases, warms):
        cols.append(Collocation.from_model(model, cycle, dt=setup.mesh_dt, degree=setup.degree, free=setup.design,
                                           x0=base, warm_start=warm, shared=cols[0] if cols else None))
    terms = _pose(cols, model.dae, setup, weight)
    first = cols[0].solve({"max_iter": setup.max_iter})
    return [first] + [c.result_of(first) for c in cols[1:]], cols, terms


def _checks(sol, dev: dict, setup: SizingSetup) -> dict:
    p = sol[setup.line_pressure]
    return {
        "p_lp_min_bar": float(np.min(p) / 1e5), "p_lp_max_bar": float(np.max(p) / 1e5),
        "within_bounds": bool(np.min(p) >= setup.p_min * (1 - 1e-3) and np.max(p) <= setup.p_max * (1 + 1e-3)),
        "collocation_vs_idas_max_rel": float(max(dev.values())) if dev else 0.0,
        "collocation_vs_idas_worst_state": max(dev, key=dev.get) if dev else None,
        "collocation_vs_idas_line_rel": float(dev.get(setup.line_pressure, 0.0)),
        "periodicity_error_bar": float((p[-1] - p[0]) / 1e5),
    }


def _combine(per_cycle: list[dict]) -> dict:
    """The checks of several cycles as one: the widest excursion, the worst agreement, all within bounds."""
    worst = max(per_cycle, key=lambda c: c["collocation_vs_idas_max_rel"])
    return {
        "p_lp_min_bar": min(c["p_lp_min_bar"] for c in per_cycle),
        "p_lp_max_bar": max(c["p_lp_max_bar"] for c in per_cycle),
        "within_bounds": all(c["within_bounds"] for c in per_cycle),
        "collocation_vs_idas_max_rel": worst["collocation_vs_idas_max_rel"],
        "collocation_vs_idas_worst_state": worst["collocation_vs_idas_worst_state"],
        "collocation_vs_idas_line_rel": max(c["collocation_vs_idas_line_rel"] for c in per_cycle),
        "periodicity_error_bar": max((c["periodicity_error_bar"] for c in per_cycle), key=abs),
    }


def _binding(res, col, setup: SizingSetup) -> str:
    """Which constraint binds and where: the last iterate's design simulated by IDAS (the physics, not the
    unconverged collocation), its line pressure against the band, and the design variables at their limits."""
    try:
        sol, _ = col.resimulate(res)
        p, t = sol[setup.line_pressure], sol.t
    except Exception:  # noqa: BLE001 - then the collocation iterate is all there is to show
        p, t = res[setup.line_pressure], res.t
    lines = []
    lo, hi = int(np.argmin(p)), int(np.argmax(p))
    if p[lo] < setup.p_min * (1 - 1e-3):
        lines.append(f"low-pressure line below p_min = {setup.p_min / 1e5:.1f} bar: {p[lo] / 1e5:.2f} bar at "
                     f"t = {t[lo]:.2f} s")
    if p[hi] > setup.p_max * (1 + 1e-3):
        lines.append(f"low-pressure line above p_max = {setup.p_max / 1e5:.1f} bar: {p[hi] / 1e5:.2f} bar at "
                     f"t = {t[hi]:.2f} s")
    at_bounds = [f"{n} at its {'upper' if abs(v - setup.design[n][1]) < 1e-6 * abs(setup.design[n][1]) else 'lower'}"
                 f" bound" for n, v in res.params.items()
                 if min(abs(v - setup.design[n][0]), abs(v - setup.design[n][1])) <= 1e-6 * max(abs(v), 1e-12)]
    if at_bounds:
        lines.append("design variables at their limits: " + ", ".join(at_bounds))
    return "; ".join(lines) or "no bound violated at the last iterate"


def _write_failed(out, report: dict):
    """sizing.json of a sizing that gave no design: what is known, marked feasible: false."""
    if out:
        from dcsim.io.results import write_json

        write_json(Path(out) / "sizing.json", {**report, "feasible": False})


def size(model, cycle=None, out=None, weights=None, progress=print) -> dict:
    """Size the low-pressure source on one cycle or several at once (a list: one NLP, the losses summed over
    the cycles, the band kept on each); returns the report (also written to out/sizing.json)."""
    from dcsim.solve.collocation import mesh_check

    setup = SizingSetup.from_model(model)
    weights = list(weights) if weights is not None else setup.weights
    cycles = [model.resolve_cycle(c) for c in (cycle if isinstance(cycle, (list, tuple)) else [cycle])]
    wall0 = _time.perf_counter()
    try:  # the initial design: warm starts, mesh check, comparison
        bases = [model.simulate(c) for c in cycles]
    except SimulationError as exc:
        message = (f"the initial design could not be simulated, and the sizing starts from its run: {exc} "
                   f"Give design values (or bounds) the model runs with.")
        _write_failed(out, {"error": message, "method": setup.method})
        raise SizingError(message) from None
    staged = setup.method == "staged"
    line, p_init = setup.line_pressure, f"{setup.accumulator}.p_init"
    if staged:
        torn = TornSource(model, setup)
        base_torn = [torn.simulate(b, {}) for b in bases]  # the torn-out source on the machine's flows
        dt = setup.mesh_dt or float(bases[0].t[1] - bases[0].t[0])
        check = mesh_check(torn.dae, base_torn[0], dt, degree=setup.degree, n_points=3)
        saved = {n: model.get(n) for n in [*setup.design, p_init]}
        check_names = torn.dae.x_names
    else:
        dt = setup.mesh_dt or (cycles[0].dt if cycles[0] else 0.01)
        check = mesh_check(model.dae, bases[0], dt, degree=setup.degree, n_points=3)
        warms = bases
    front, found = [], []
    try:
        if staged:
            start = first_start(model, cycles, setup, torn, bases, base_torn)
        for w in weights:
            if progress:
                progress(f"  weight {w:g} J/L:")
            if staged:
                starts = [start]
                if found:  # and the previous weight's optimum
                    _, prev_results, prev_runs, _ = found[-1]
                    starts.insert(0, ("previous weight's optimum", dict(prev_results[0].params), prev_runs,
                                      prev_results))
                results, cols, runs, stages, tried = solve_from_starts(model, cycles, setup, w, torn, starts,
                                                                       _pose, progress)
                terms = _loss_terms(torn.dae, setup.loss_owners)
            else:
                results, cols, terms = _solve_full(model, cycles, setup, w, bases, warms)
            res = results[0]
            entry = {"weight_J_per_L": w, "ipopt_status": res.status, "success": res.success,
                     "iterations": res.iterations, "params": res.params, "objective_kJ": res.objective,
                     "loss_J": float(sum(r.energy[t] for r in results for t in terms)), "size": cols[0].size}
            if progress:
                progress(f"    {res.status} in {res.iterations} IPOPT iterations, "
                         + ", ".join(f"{k} = {v:.4g}" for k, v in res.params.items()))
            if staged:
                entry.update({"stages": stages, "starts": tried, "converged_stages": bool(
                    stages and stages[-1].get("design_change_rel", 1.0) <= setup.outer_tol
                    and stages[-1]["line_collocation_vs_idas_rel"] <= setup.outer_tol)})
            failed_run = staged and res.success and runs is None
            if failed_run:  # the collocation found a design, but the whole machine could not be run there
                entry["success"] = False
                entry["binding"] = stages[-1]["machine_run_failed"]
            if not res.success:
                entry["binding"] = "; ".join(f"{cycle_name(c)}: {_binding(r, col, setup)}"
                                             for c, r, col in zip(cycles, results, cols))
            if not entry["success"]:
                front.append(entry)
                continue
            if staged:  # the whole machine's IDAS runs at the optimum, one per cycle
                sols = runs
                per_cycle = [_checks(s, r.deviation(s, check_names), setup) for s, r in zip(sols, results)]
                entry["loss_J_machine_idas"] = float(sum(_energy(s, t) for s in sols for t in terms))
            else:
                sols, per_cycle = [], []
                for col, r in zip(cols, results):
                    s, dev = col.resimulate(r)
                    sols.append(s)
                    per_cycle.append(_checks(s, dev, setup))
            for c, r, pc in zip(cycles, results, per_cycle):
                pc.update({"cycle": cycle_name(c), "p_lp_start_bar": float(r.x0[line] / 1e5),
                           "loss_J": float(sum(r.energy[t] for t in terms))})
            entry.update(_combine(per_cycle))
            entry["per_cycle"] = per_cycle
            front.append(entry)
            found.append((entry, results, sols, cols))
            warms = results
    finally:
        if staged:  # the model the caller gave stays as it was
            for n, v in saved.items():
                model.set(n, v)
    wall = _time.perf_counter() - wall0
    names = ", ".join(cycle_name(c) for c in cycles)
    # the design reported is the one for the middle weight of the front (the others are its trade-off)
    target = weights[len(weights) // 2]
    best = min(found, key=lambda f: abs(f[0]["weight_J_per_L"] - target)) if found else None
    if best is None:
        reasons = "; ".join(f"weight {e['weight_J_per_L']:g} J/L: {e['ipopt_status']}; {e.get('binding', '')}"
                            for e in front)
        report = {"ipopt_status": [e["ipopt_status"] for e in front], "binding": reasons, "wall_s": wall,
                  "mesh_check": check["text"], "pareto": front, "method": setup.method}
        _write_failed(out, report)
        converged = any("Infeasible" in e["ipopt_status"] for e in front)
        machine = any(s.get("machine_run_failed") for e in front for s in e.get("stages", []))
        what = ("no design in the bounds meets the constraints" if converged else
                "the whole machine could not be simulated at the designs found" if machine else
                "IPOPT found no optimum (not converged: the problem may be too large or badly started)")
        raise SizingError(f"{what} on {names}: {reasons}", report)
    entry, results, sols, cols = best
    res = results[0]
    acc = setup.accumulator
    p_base = [b[line] for b in bases]
    report = {
        "model": model.source, "cycle": ", ".join(str(getattr(c, "source", "")) for c in cycles),
        "cycles": [cycle_name(c) for c in cycles], "feasible": True,
        "accumulator_volume_l": res.param(f"{acc}.V0") * 1e3,
        "precharge_bar": res.param(f"{acc}.p0") / 1e5,
        "charge_pump_cm3": next((v * 2 * np.pi * 1e6 for k, v in res.params.items() if k.endswith(".V")
                                 and k != f"{acc}.V0"), None),
        "design": {k: v for k, v in res.params.items()},
        "objective": res.objective, "objective_unit": "kJ (losses + weight x volume)",
        "weight_J_per_L": entry["weight_J_per_L"], "loss_J": entry["loss_J"],
        **{k: entry[k] for k in ("p_lp_min_bar", "p_lp_max_bar", "within_bounds", "collocation_vs_idas_max_rel",
                                 "collocation_vs_idas_worst_state", "collocation_vs_idas_line_rel",
                                 "periodicity_error_bar")},
        "bounds_bar": [setup.p_min / 1e5, setup.p_max / 1e5],
        "p_lp_start_bar": float(res.x0[line] / 1e5),
        "per_cycle": entry["per_cycle"],
        "ipopt_status": res.status, "iterations": res.iterations, "problem_size": cols[0].size,
        "method": setup.method,
        "wall_s": wall, "mesh_check": check["text"], "mesh_ok": check["ok"],
        "initial_design": {k: model.dae.p_values()[model.dae.p_names.index(k)] for k in setup.design},
        "initial_losses_J": float(sum(_energy(b, t) for b in bases
                                      for t in _loss_terms(model.dae, setup.loss_owners))),
        "initial_p_lp_bar": [float(min(p.min() for p in p_base) / 1e5), float(max(p.max() for p in p_base) / 1e5)],
        "initial_periodicity_error_bar": float(max(((p[-1] - p[0]) / 1e5 for p in p_base), key=abs)),
        "pareto": front,
    }
    if staged:
        report.update({"stages": entry["stages"], "converged_stages": entry["converged_stages"],
                       "loss_J_machine_idas": entry["loss_J_machine_idas"], "torn_source": torn.describe()})
    report = SizingResult(report, bases, sols, results, setup)
    if out:
        write_outputs(report, bases, sols, results, setup, out)
    return report


class SizingResult(dict):
    """The sizing report (a dict, as written to sizing.json) that also keeps the runs it came from, so that a
    notebook can draw its plots: plot_pareto(), plot_lp_pressure(), and a table as its HTML view."""

    def __init__(self, report: dict, bases, sols, results, setup):
        super().__init__(report)
        self.bases, self.sols, self.results, self.setup = bases, sols, results, setup

    def plot_pareto(self, path=None):
        from dcsim.plots.sizing import plot_pareto

        return plot_pareto(self["pareto"], path)

    def plot_lp_pressure(self, path=None):
        from dcsim.plots.sizing import plot_lp_pressure

        return plot_lp_pressure(self.results, self.sols, self.bases, self.setup, path, titles=self["cycles"])

    def __str__(self):
        return format_report(self)

    def _repr_html_(self):
        import html

        rows = [("accumulator nominal volume", f"{self['accumulator_volume_l']:.2f} L"),
                ("precharge", f"{self['precharge_bar']:.2f} bar")]
        if self.get("charge_pump_cm3") is not None:
            rows.append(("charge pump displacement", f"{self['charge_pump_cm3']:.2f} cm3/rev"))
        rows += [("losses counted", f"{self['loss_J'] / 1e3:.3f} kJ (initial design "
                                    f"{self['initial_losses_J'] / 1e3:.3f} kJ)"),
                 ("line pressure (IDAS)", f"{self['p_lp_min_bar']:.2f} .. {self['p_lp_max_bar']:.2f} bar in "
                                          f"{self['bounds_bar'][0]:g} .. {self['bounds_bar'][1]:g} bar: "
                                          f"{'yes' if self['within_bounds'] else 'NO'}"),
                 ("collocation vs IDAS (line)", f"{100 * self['collocation_vs_idas_line_rel']:.2f} % of its range"),
                 ("method, IPOPT", f"{self['method']}, {self['ipopt_status']}, {self['wall_s']:.1f} s")]
        body = "".join(f"<tr><td style='text-align:left'>{html.escape(k)}</td><td style='text-align:left'>"
                       f"{html.escape(v)}</td></tr>" for k, v in rows)
        front = "".join(
            f"<tr><td>{e['weight_J_per_L']:g}</td><td>{e['loss_J'] / 1e3:.3f}</td><td>"
            f"{next((v for k, v in e['params'].items() if k.endswith('.V0')), float('nan')) * 1e3:.2f}</td>"
            f"<td>{html.escape(e['ipopt_status'])}</td></tr>" for e in self["pareto"])
        return (f"<div><b>Sizing of the low-pressure source</b> ({html.escape(', '.join(self['cycles']))})"
                f"<table><tbody>{body}</tbody></table><b>Pareto front</b><table><thead><tr><th>weight [J/L]</th>"
                f"<th>losses [kJ]</th><th>accumulator [L]</th><th>IPOPT</th></tr></thead><tbody>{front}</tbody>"
                f"</table></div>")


def _energy(sol, term):
    for pt, e in sol.energy_terms():
        if pt.name == term:
            return float(e[-1])
    return 0.0


def write_outputs(report, bases, sols, results, setup, out):
    """sizing.json, pareto.png and lp_pressure.png (one panel per cycle) in `out`."""
    from dcsim.io.results import write_json
    from dcsim.plots.sizing import plot_lp_pressure, plot_pareto

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "sizing.json", report)
    plot_pareto(report["pareto"], out / "pareto.png")
    plot_lp_pressure(results, sols, bases, setup, out / "lp_pressure.png", titles=report["cycles"])


def format_report(r: dict) -> str:
    lines = [f"sizing of the low-pressure source ({r['ipopt_status']}, {r['iterations']} IPOPT iterations, "
             f"{r['wall_s']:.1f} s, {r['problem_size']['n_var']} variables)",
             f"  accumulator nominal volume   {r['accumulator_volume_l']:8.2f} L",
             f"  precharge                    {r['precharge_bar']:8.2f} bar"]
    if r.get("charge_pump_cm3") is not None:
        lines.append(f"  charge pump displacement     {r['charge_pump_cm3']:8.2f} cm3/rev")
    lo, hi = r["initial_p_lp_bar"]
    lines += [f"  losses counted               {r['loss_J'] / 1e3:8.3f} kJ over the "
              f"{'cycle' if len(r.get('cycles', [])) < 2 else str(len(r['cycles'])) + ' cycles'}",
              f"  low-pressure line (IDAS)     {r['p_lp_min_bar']:.2f} .. {r['p_lp_max_bar']:.2f} bar within "
              f"{r['bounds_bar'][0]:.1f} .. {r['bounds_bar'][1]:.1f} bar: {'yes' if r['within_bounds'] else 'NO'}; "
              f"starts at {r['p_lp_start_bar']:.2f} bar, ends {r['periodicity_error_bar']:+.3f} bar from it",
              f"  initial design               {r['initial_losses_J'] / 1e3:8.3f} kJ, line {lo:.2f} .. {hi:.2f} bar, "
              f"ends {r['initial_periodicity_error_bar']:+.2f} bar from its start"
              + (" (below 0 bar: the line runs dry; the model has no cavitation, read it as empty)" if lo < 0 else ""),
              f"  collocation vs IDAS          line pressure {100 * r['collocation_vs_idas_line_rel']:.2f} % of its "
              f"range; largest {100 * r['collocation_vs_idas_max_rel']:.2f} % ({r['collocation_vs_idas_worst_state']})",
              "  Pareto front (weight J/L: losses kJ, accumulator L):"]
    if len(r.get("per_cycle", [])) > 1:  # a joint sizing: what each cycle sees of the one design
        for c in r["per_cycle"]:
            lines.insert(-1, f"  on {c['cycle']:<24} line {c['p_lp_min_bar']:.2f} .. {c['p_lp_max_bar']:.2f} bar "
                             f"(starts at {c['p_lp_start_bar']:.2f}), losses {c['loss_J'] / 1e3:.3f} kJ")
    if r.get("method") == "staged":
        st = r["stages"]
        members = sorted({m.rsplit(".", 1)[0] for c in r["torn_source"] for m in c["members"]})
        lines.insert(-1, f"  staged: {', '.join(members)} torn out; {len(st)} machine run(s) for this weight, last "
                         f"design change {100 * st[-1]['design_change_rel']:.2f} % "
                         f"({'converged' if r['converged_stages'] else 'NOT converged'}); the line above is the "
                         f"whole machine's IDAS run; collocation vs IDAS: the torn source against that run")
    for e in r["pareto"]:
        V = next((v for k, v in e["params"].items() if k.endswith(".V0")), float("nan"))
        lines.append(f"    {e['weight_J_per_L']:8.1f}: {e['loss_J'] / 1e3:8.3f} kJ, {V * 1e3:7.2f} L  "
                     f"[{e['ipopt_status']}]")
    lines.append(r["mesh_check"])
    return "\n".join(lines)


def size_cycles(model, cycles, out=None, weights=None, progress=print) -> dict:
    """`dcsim size` with one or more --cycle: one NLP over all of them (see size)."""
    cycles = list(cycles)
    return size(model, cycles if len(cycles) > 1 else cycles[0], out, weights, progress)
