"""dcsim command line: run, check, fit (and the commands later issues add)."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import yaml

from dcsim.core.component import ModelError


def _parse_sets(items) -> dict:
    out = {}
    for item in items or []:
        if "=" not in item:
            raise ModelError(f"--set {item}: expected component.parameter=value (e.g. cyl.d_K='90 mm')")
        key, value = item.split("=", 1)
        parsed = yaml.safe_load(value) if value.strip() else value
        out[key.strip()] = parsed
    return out


def _progress(t, t_end):
    sys.stderr.write(f"\r  t = {t:7.3f} / {t_end:.3f} s")
    if t >= t_end - 1e-9:
        sys.stderr.write("\n")
    sys.stderr.flush()


def cmd_run(args) -> int:
    from dcsim.api import Model
    from dcsim.io.results import write_json, write_run
    from dcsim.solve.simulate import SimulationError

    model = Model.load(args.model, _parse_sets(args.set), system=args.system)
    cycle = model.resolve_cycle(args.cycle)
    out = Path(args.out or Path("results") / f"{model.name}_{cycle.name if cycle else 'free'}")
    print(f"dcsim run: model {args.model}, cycle {cycle.source if cycle else 'none'} -> {out}/")
    try:
        sol = model.simulate(cycle, steady_start=False if args.no_steady else None,
                             progress=None if args.quiet else _progress)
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
    _print_quadrants(sol)
    print(f"wrote {out}/timeseries.csv, summary.json, " + ", ".join(Path(p).name for p in summary.get("plots", [])))
    return 0


def _print_quadrants(sol):
    """For a single-actuator circuit of Fig. 1 (pump, cyl, cv_a, cv_b, acc): what each quadrant did."""
    needed = ("pump.eps", "cyl.F_hyd", "cv_a.Q", "cv_b.Q", "acc.Q")
    if not all(n in sol for n in needed):
        return
    from dcsim.studies.quadrants import quadrant_table, quadrant_text

    rows = quadrant_table(sol)
    if rows:
        print("operating quadrants (pump mode, check valve carrying (1 - alpha) A_K dx/dt, accumulator):")
        print(quadrant_text(rows))


def cmd_check(args) -> int:
    from dcsim.api import Model

    from dcsim.io.model_yaml import load_yaml

    status = 0
    targets = []
    for path in args.models:
        data = load_yaml(path)
        if set(data) == {"mechanics"}:
            targets.append((path, "mechanics"))
        elif "builder" in data and args.system is None:  # a machine file: check every system it builds
            targets += [(path, kind) for kind in ("dc", "ls")]
        else:
            targets.append((path, args.system))
    for path, system in targets:
        label = f"{path}" + (f" [{system}]" if system else "")
        try:
            if system == "mechanics":
                from dcsim.machines.excavator_geometry import load_mechanics

                mech = load_mechanics(path)
                print(f"OK   {label}: {mech.chain.n} joints, {len(mech.actuator_names)} actuators, start pose inside "
                      f"every stroke; joint limits from the end stops")
                continue
            model = Model.load(path, _parse_sets(args.set), system=system)
            report = model.check()
            sizing = None
            if "sizing" in model.data and system in (None, "dc"):
                from dcsim.studies.sizing.workflow import describe_sizing

                sizing = describe_sizing(model)
        except (ModelError, ValueError) as exc:
            print(f"FAIL {label}: {exc}")
            status = 1
            continue
        print(f"OK   {label}: {report['states']} states, {report['algebraics']} algebraics, "
              f"{report['equations']} equations, {report['aliases_removed']} aliases removed, "
              f"{report['inputs']} inputs, {report['parameters']} parameters, index 1: {report['index1']} "
              f"(structural rank {report['structural_rank']} of {report['algebraics']})")
        if sizing:
            print(f"     sizing: {sizing}")
        if args.verbose:
            for name, (nom, unit) in report["nominal_scales"].items():
                print(f"       {name:40s} nominal {nom:.3g} {unit}")
        if args.json:
            print(json.dumps(report, indent=2))
    return status


def cmd_fit(args) -> int:
    from dcsim.losses import fitting

    fn = {"pump": fitting.fit_pump_file, "friction": fitting.fit_friction_file,
          "check-valve": fitting.fit_check_valve_file}[args.kind]
    out = Path(args.out)
    plot = Path(args.plot) if args.plot else out.with_suffix(".png")
    kwargs = {}
    if args.orders and args.kind != "pump":
        raise ValueError("--orders applies to 'dcsim fit pump' only")
    if args.p_open is not None and args.kind != "check-valve":
        raise ValueError("--p-open applies to 'dcsim fit check-valve' only")
    if args.kind == "pump" and args.orders:
        kwargs["orders"] = tuple(int(v) for v in args.orders.split(","))
    if args.kind == "check-valve" and args.p_open is not None:
        from dcsim.foundations.units import to_si

        kwargs["p_open"] = to_si(args.p_open, "Pa")  # fixed, e.g. the spring setting of the data sheet
    report = fn(args.data, out, plot, **kwargs)
    print(fitting.format_report(report))
    print(f"wrote {out} and {plot}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="dcsim", description="Displacement-controlled hydraulic actuators: simulate, "
                                "compare with load sensing, size, diagnose.")
    sub = p.add_subparsers(dest="command", required=True)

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

    c = sub.add_parser("check", help="structural report: states, algebraics, aliases, index-1 verdict, scales")
    c.add_argument("models", nargs="+", help="model YAML files")
    c.add_argument("--set", action="append", metavar="COMP.PARAM=VALUE")
    c.add_argument("--system", help="variant of a machine file: dc or ls")
    c.add_argument("--verbose", "-v", action="store_true", help="list the nominal scale of every unknown")
    c.add_argument("--json", action="store_true", help="print the report as JSON")
    c.set_defaults(func=cmd_check)

    f = sub.add_parser("fit", help="fit a loss model to measurements: pump map (Eq. 1-2), friction (Eq. 3-5), "
                       "check valve (Fig. 6)")
    f.add_argument("kind", choices=["pump", "friction", "check-valve"])
    f.add_argument("data", help="measurement CSV (columns 'name [unit]')")
    f.add_argument("--out", required=True, help="fitted parameters YAML to write")
    f.add_argument("--plot", help="plot of data against fit (default: next to --out)")
    f.add_argument("--orders", help="pump only: polynomial orders q,r,s of displacement, speed, pressure")
    f.add_argument("--p-open", help="check valve only: fix the cracking pressure (e.g. '1.5 bar') instead of "
                   "fitting it")
    f.set_defaults(func=cmd_fit)
    for extra in _extra_commands():
        extra(sub)
    return p


def _extra_commands():
    """Commands that live in their own modules (compare, size, diagnose), registered when present."""
    import importlib
    import importlib.util

    found = []
    for mod in ("dcsim.cli.compare", "dcsim.cli.size", "dcsim.cli.diagnose"):
        if importlib.util.find_spec(mod) is not None:
            found.append(importlib.import_module(mod).register)
    return found


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except ModelError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except (FileNotFoundError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
