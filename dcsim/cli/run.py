"""`dcsim run MODEL [--cycle C]`: simulate; write timeseries.csv, summary.json and the standard plots."""
from __future__ import annotations

import sys
from pathlib import Path

from dcsim.cli.common import parse_sets, progress


def register(sub):
    r = sub.add_parser("run", help="simulate a model on a working cycle; writes timeseries.csv, summary.json, plots")
    r.add_argument("model", help="model YAML file")
    r.add_argument("--cycle", help="cycle YAML file (default: the model's run.cycle)")
    r.add_argument("--out", help="output folder (default results/<model>_<cycle>)")
    r.add_argument("--set", action="append", metavar="COMP.PARAM=VALUE", help="override a parameter, e.g. "
                   "--set 'cyl.d_K=90 mm' (repeatable)")
    r.add_argument("--system", help="variant of a machine file: dc or ls (models/excavator.yaml)")
    r.add_argument("--no-steady", action="store_true", help="start from the start values, not a steady state")
    r.add_argument("--quiet", action="store_true", help="no progress output")
    r.set_defaults(func=cmd_run)


def cmd_run(args) -> int:
    from dcsim.api import Model
    from dcsim.foundations.jsonfile import write_json
    from dcsim.io.results import write_run
    from dcsim.solve.simulate import SimulationError

    model = Model.load(args.model, parse_sets(args.set), system=args.system)
    cycle = model.resolve_cycle(args.cycle)
    out = Path(args.out or Path("results") / f"{model.name}_{cycle.name if cycle else 'free'}")
    print(f"dcsim run: model {args.model}, cycle {cycle.source if cycle else 'none'} -> {out}/")
    try:
        sol = model.simulate(cycle, steady_start=False if args.no_steady else None,
                             progress=None if args.quiet else progress)
    except SimulationError as exc:
        print(f"error: {exc}", file=sys.stderr)
        if exc.partial is not None:
            write_run(exc.partial, out, model.source, cycle.source if cycle else "", plots=False)
            write_json(out / "failure.json", {"error": str(exc), "t_reached_s": float(exc.partial.t[-1])})
            print(f"partial results up to t = {exc.partial.t[-1]:.4g} s written to {out}/", file=sys.stderr)
        return 3
    summary = write_run(sol, out, model.source, cycle.source if cycle else "")
    e = summary["energy_J"]
    print(sol.summary_text())
    print(f"  shaft in {e['shaft_in'] / 1e3:.3f} kJ, actuator out {e['actuator_out'] / 1e3:.3f} kJ, "
          f"losses {e['losses']['total'] / 1e3:.3f} kJ, stored {e['stored'] / 1e3:.3f} kJ, "
          f"closure {e['closure_rel']:.2e}")
    for kind, value in e["losses"].items():
        if kind not in ("total", "by_component"):
            print(f"    loss {kind:14s} {value / 1e3:10.4f} kJ")
    print_quadrants(sol)
    print(f"wrote {out}/timeseries.csv, summary.json, " + ", ".join(Path(p).name for p in summary.get("plots", [])))
    return 0


def print_quadrants(sol):
    """For a single-actuator circuit of Fig. 1 (pump, cyl, cv_a, cv_b, acc): what each quadrant did."""
    needed = ("pump.eps", "cyl.F_hyd", "cv_a.Q", "cv_b.Q", "acc.Q")
    if not all(n in sol for n in needed):
        return
    from dcsim.studies.quadrants import quadrant_table, quadrant_text

    rows = quadrant_table(sol)
    if rows:
        print("operating quadrants (pump mode, check valve carrying (1 - alpha) A_K dx/dt, accumulator):")
        print(quadrant_text(rows))
