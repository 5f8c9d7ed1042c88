"""`dcsim compare [MODEL] [--cycle C | --duty D]`: the paper's LS against DC comparison, on one cycle or a duty mix."""
from __future__ import annotations

import sys
from pathlib import Path

from dcsim.cli.common import add_solver_options, parse_sets, result_folder, solver_from_args, whole_number
from dcsim.foundations.progress import TimeBar
from dcsim.foundations.resources import find_input

DEFAULT_MODEL = "models/excavator.yaml"
DEFAULT_CYCLE = "cycles/lift_7m.yaml"


def shipped(relative: str) -> str:
    """A file the user named: as given when it exists here, else the shipped one (by path or short name)."""
    return find_input(relative, "cycles" if relative.startswith("cycles") else "models")


def register(sub):
    c = sub.add_parser("compare", help="run the LS and the DC system on one cycle: Eq. 14/15 fuel, Fig. 7")
    c.add_argument("model", nargs="?", help=f"machine YAML (default {DEFAULT_MODEL}, the shipped one when this "
                   f"folder has none)")
    c.add_argument("--cycle", help=f"cycle YAML (default {DEFAULT_CYCLE})")
    c.add_argument("--duty", help="duty mix YAML (cycles with their share of the hour, and idle): fuel per hour, "
                   "the saving in L/h and %%, the heat to reject (e.g. cycles/working_day_duty.yaml)")
    c.add_argument("--factors", help="with --duty --uncertainty: comma-separated factor keys to vary (default all; "
                   "dcsim params lists them)")
    c.add_argument("--out", default="results/compare", help="output folder (default %(default)s; with --duty "
                   "results/duty)")
    c.add_argument("--set", action="append", metavar="COMP.PARAM=VALUE", help="override a parameter (on each "
                   "system that has it)")
    c.add_argument("--no-steady", action="store_true", help="start both systems from the start values, not a "
                   "steady state")
    c.add_argument("--uncertainty", action="store_true", help="also vary every assumption over its documented "
                   "range (dcsim params): the band of the ratio, tornado.png")
    c.add_argument("--processes", type=whole_number("--processes"),
                   help="worker processes of the uncertainty study (default: one per CPU)")
    c.add_argument("--quiet", action="store_true", help="no progress bar")
    add_solver_options(c)
    c.set_defaults(func=cmd_compare)


def run_kept(folder, out: Path, run):
    """(run(), 0) in a result folder; a solver failure keeps what was computed beside OUT and gives (None, 3), an
    interrupt says where its files went. OUT itself stays as it was in both cases."""
    from dcsim.foundations.interrupts import Interrupted
    from dcsim.foundations.outputs import failed_path
    from dcsim.solve.simulate import SimulationError

    try:
        return run(), 0
    except SimulationError as exc:
        dest = folder.finish("failed", str(exc))
        print(f"error: {exc}\nwhat was computed is in {dest}/; {out}/ unchanged", file=sys.stderr)
        return None, 3
    except Interrupted as exc:
        exc.note = f"{out}/ unchanged, what was written is in {failed_path(out)}/"
        raise


def cmd_compare(args) -> int:
    if args.factors is not None and not (args.duty and args.uncertainty):
        raise ValueError(f"--factors {args.factors}: only with --duty and --uncertainty (the factors of the "
                         f"uncertainty band of a duty mix)")
    solver = solver_from_args(args)
    from dcsim.solve.compiled import compile_in_background

    compile_in_background()  # a first run goes interpreted while its code compiles for the next ones
    if args.duty:
        return cmd_duty(args, solver)
    from dcsim.studies.compare.run import format_table, run_comparison

    args.model = find_input(args.model or DEFAULT_MODEL, "models")
    args.cycle = find_input(args.cycle or DEFAULT_CYCLE, "cycles")
    out = Path(args.out)
    sets = parse_sets(args.set)
    # ls/, dc/ and comparison.json are one unit: written aside, moved into place together
    with result_folder(out, "comparison.json", "ls/summary.json", "dc/summary.json") as folder:
        print(f"dcsim compare: {args.model} on {args.cycle} -> {args.out}/")
        c, code = run_kept(folder, out, lambda: run_comparison(args.model, args.cycle, folder.path,
                                                                TimeBar(enabled=not args.quiet), sets, solver=solver))
        if code:
            return code
        if args.uncertainty:
            add_uncertainty(c, args, folder.path)
        folder.commit()
    print(format_table(c))
    if args.uncertainty:
        from dcsim.studies.compare.uncertainty import format_band

        print(format_band(c["uncertainty"]))
        print(f"wrote {out}/tornado.png")
    print(f"wrote {out}/comparison.json, {out}/fig7.png, {out}/ls/, {out}/dc/")
    return 0


def add_uncertainty(c: dict, args, out: Path):
    """The uncertainty band into the comparison (and comparison.json), tornado.png beside it."""
    from dcsim.foundations.jsonfile import write_json
    from dcsim.plots.tornado import plot_tornado
    from dcsim.studies.compare.uncertainty import uncertainty_study

    print("uncertainty: every assumption with a range, one at a time and jointly (worker processes) ...")
    # the two systems as the comparison ran them (their recipes: values set, periodic start, solver)
    c["uncertainty"] = uncertainty_study(c["_sims"], None, None, args.processes, central=c)
    write_json(out / "comparison.json", {k: v for k, v in c.items() if not k.startswith("_")})
    plot_tornado(c["uncertainty"], out / "tornado.png")


def cmd_duty(args, solver) -> int:
    """`dcsim compare --duty D`: every cycle of the mix LS against DC, per hour (studies/duty)."""
    from dcsim.studies.duty import format_duty, load_duty, run_duty

    if args.cycle:
        print("error: --cycle and --duty exclude each other (the duty file names its cycles)", file=sys.stderr)
        return 2
    spec = load_duty(find_input(args.duty, "cycles"))
    model = find_input(args.model, "models") if args.model else (spec.model or find_input(DEFAULT_MODEL, "models"))
    out = Path(args.out if args.out != "results/compare" else "results/duty")
    factors = [f.strip() for f in args.factors.split(",") if f.strip()] if args.factors else None
    if factors:  # before any run: a mistyped factor would be left out of the band without a word
        from dcsim.core.component import nearest
        from dcsim.studies.compare.uncertainty import collect_factors

        known, _ = collect_factors(model, parse_sets(args.set))
        for name in factors:
            if name not in known:
                raise ValueError(f"--factors {args.factors}: no factor '{name}'{nearest(name, known)}; factors: "
                                 f"{', '.join(sorted(known))} (dcsim params)")
    with result_folder(out, "duty.json") as folder:
        print(f"dcsim compare --duty: {spec.source} ({len(spec.entries)} cycles) on {model} -> {out}/")
        bar = TimeBar(enabled=not args.quiet)
        result, code = run_kept(folder, out, lambda: run_duty(
            spec, model, folder.path, bar, parse_sets(args.set), solver=solver, uncertainty=args.uncertainty,
            factors=factors, processes=args.processes,
            on_cycle=lambda name, i, n: print(f"  cycle {i + 1}/{n}: {name}", flush=True)))
        if code:
            return code
        folder.commit()
    print(format_duty(result))
    print(f"wrote {out}/duty.json, {out}/duty_table.txt, {out}/duty_table.csv, {out}/duty.png and one compare "
          f"folder per cycle")
    return 0
