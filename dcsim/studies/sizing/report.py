"""What a sizing reports: the sizing.json report, its text (format_report), its files and plots, and
`dcsim check`'s line about a model's sizing section (describe_sizing)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from dcsim.foundations.jsonfile import write_json
from dcsim.studies.sizing.methods import sizing_method
from dcsim.studies.sizing.problem import design_status, energy_of
from dcsim.studies.sizing.setup import SizingError, SizingSetup, cycle_name, loss_terms


def describe_sizing(model) -> str:
    """The model's sizing section checked without solving (for `dcsim check`): keys, design variables, and
    for the staged method the cut of the torn-out source. Raises ModelError naming the file and key."""
    setup = SizingSetup.from_model(model)
    text = (f"{setup.method}, design {', '.join(setup.design)}; band {setup.p_min / 1e5:g} .. "
            f"{setup.p_max / 1e5:g} bar on {setup.line_pressure}")
    return text + sizing_method(model, [], setup).describe()


def build_report(model, cycles, setup, method, best, bases, check, front, wall) -> dict:
    """The sizing.json report of the design found for the reported weight (`best`: its Pareto entry, results,
    IDAS runs and transcriptions)."""
    entry, results, sols, cols = best
    res = results[0]
    acc, line = setup.accumulator, setup.line_pressure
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
                                 "periodicity_error_bar", "cavitation") if k in entry},
        # which design variables bind and which do not (from the IDAS run of the design: physics, not the mesh)
        "design_status": design_status(res.params, sols[0][line], setup) if sols else {},
        "bounds_bar": [setup.p_min / 1e5, setup.p_max / 1e5],
        "p_lp_start_bar": float(res.x0[line] / 1e5),
        "per_cycle": entry["per_cycle"],
        "ipopt_status": res.status, "iterations": res.iterations, "problem_size": cols[0].size,
        "method": setup.method,
        "wall_s": wall, "mesh_check": check["text"], "mesh_ok": check["ok"],
        "initial_design": {k: model.dae.p_values()[model.dae.p_names.index(k)] for k in setup.design},
        "initial_losses_J": float(sum(energy_of(b, t) for b in bases
                                      for t in loss_terms(model.dae, setup.loss_owners))),
        "initial_p_lp_bar": [float(min(p.min() for p in p_base) / 1e5), float(max(p.max() for p in p_base) / 1e5)],
        "initial_periodicity_error_bar": float(max(((p[-1] - p[0]) / 1e5 for p in p_base), key=abs)),
        "pareto": front,
    }
    report.update(method.report(entry))
    return SizingResult(report, bases, sols, results, setup)


def no_design_error(setup, cycles, check, front, wall, out) -> SizingError:
    """The SizingError when no weight gave a design (its sizing.json written, feasible: false): whether the
    bounds cannot be met, the whole machine failed at the designs found, or IPOPT did not converge."""
    reasons = "; ".join(f"weight {e['weight_J_per_L']:g} J/L: {e['ipopt_status']}; {e.get('binding', '')}"
                        for e in front)
    report = {"ipopt_status": [e["ipopt_status"] for e in front], "binding": reasons, "wall_s": wall,
              "mesh_check": check["text"], "pareto": front, "method": setup.method}
    write_failed(out, report)
    converged = any("Infeasible" in e["ipopt_status"] for e in front)
    machine = any(s.get("machine_run_failed") for e in front for s in e.get("stages", []))
    what = ("no design in the bounds meets the constraints" if converged else
            "the whole machine could not be simulated at the designs found" if machine else
            "IPOPT found no optimum (not converged: the problem may be too large or badly started)")
    names = ", ".join(cycle_name(c) for c in cycles)
    return SizingError(f"{what} on {names}: {reasons}", report)


def write_failed(out, report: dict):
    """sizing.json of a sizing that gave no design: what is known, marked feasible: false."""
    if out:
        write_json(Path(out) / "sizing.json", {**report, "feasible": False})


class SizingResult(dict):
    """The sizing report (a dict, as written to sizing.json) that also keeps the runs it came from, so that a
    notebook can draw its plots: plot_pareto(), plot_lp_pressure(), and a table as its HTML view."""

    def __init__(self, report: dict, bases, sols, results, setup):
        super().__init__(report)
        self.bases, self.sols, self.results, self.setup = bases, sols, results, setup

    def plot_pareto(self, path=None):
        from dcsim.plots.sizing import plot_pareto  # matplotlib only when drawing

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


def write_outputs(report, bases, sols, results, setup, out):
    """sizing.json, pareto.png and lp_pressure.png (one panel per cycle) in `out`."""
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
              + (" (below 0 bar: the line runs dry)" if lo < 0 else ""),
              *(f"  {name:<28} {why}" for name, why in (r.get("design_status") or {}).items()),
              *([f"  CAVITATION: {r['cavitation']['where']} at t = {r['cavitation']['t_first_s']:.3f} s: infeasible"]
                if (r.get("cavitation") or {}).get("occurred") else []),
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
