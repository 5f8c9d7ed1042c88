"""`dcsim size MODEL [--cycle C ... | --duty D]`: size the charge pump and accumulator by optimal control."""
from __future__ import annotations

import sys
from pathlib import Path

from dcsim.cli.common import apply_sets, parse_list, parse_sets, result_folder
from dcsim.foundations.progress import CountBar


def register(sub):
    c = sub.add_parser("size", help="size the low-pressure source (charge pump, accumulator) by optimal control "
                       "on the model's own DAE; re-simulates the optimum with IDAS")
    c.add_argument("model", nargs="?", help="model YAML with design: variables and a sizing: section (with --duty: "
                   "default the duty file's model)")
    c.add_argument("--cycle", action="append", help="cycle YAML (repeatable: the design must serve every cycle)")
    c.add_argument("--duty", help="duty mix YAML (dcsim compare --duty): the design must serve every cycle of the day")
    c.add_argument("--out", help="output folder (default results/<model>_sizing)")
    c.add_argument("--system", help="variant of a machine file (default dc)")
    c.add_argument("--weights", help="comma-separated weights in J per litre of accumulator (Pareto front)")
    c.add_argument("--set", action="append", metavar="COMP.PARAM=VALUE")
    c.add_argument("--quiet", action="store_true", help="no progress bar and stage lines")
    c.set_defaults(func=cmd_size)


def cmd_size(args) -> int:
    from dcsim.api import Model
    from dcsim.simulation import Simulation, model_of
    from dcsim.studies.sizing import SizingError, format_report, size_cycles

    if args.duty:
        from dcsim.foundations.resources import find_input
        from dcsim.studies.duty import load_duty

        if args.cycle:
            print("error: --cycle and --duty exclude each other (the duty file names its cycles)", file=sys.stderr)
            return 2
        spec = load_duty(find_input(args.duty, "cycles"))
        args.cycle = spec.cycle_paths  # every cycle of the day, idle included (it must hold the line too)
        args.model = args.model or spec.model
    if not args.model:
        print("error: dcsim size needs a MODEL (or --duty with a model: key)", file=sys.stderr)
        return 2
    sim = Simulation(Model.load(args.model, system=args.system))
    apply_sets(sim.parameters, parse_sets(args.set))
    model = model_of(sim)  # the model file with every --set value, for the sizing to change its design on
    out = Path(args.out or Path("results") / f"{model.name}_sizing")
    weights = parse_list(args.weights, "--weights") if args.weights else None
    if weights and not all(0 <= w < float("inf") for w in weights):  # NaN fails too
        raise ValueError(f"--weights {args.weights}: expected weights of 0 or more, in J per litre of accumulator")
    with result_folder(out, "sizing.json") as folder:  # --out checked and locked before solving
        print(f"dcsim size: {args.model} on {', '.join(args.cycle or ['the model cycle'])} -> {out}/")
        sim.recipe().write(folder.path / "parameters.json")  # the model the sizing started from
        try:
            bar = CountBar(len(weights) if weights else None, "sizing", "weight", enabled=not args.quiet)
            report = size_cycles(model, args.cycle or [None], folder.path, weights, progress=bar)
        except SizingError as exc:
            dest = folder.finish("failed", str(exc))
            print(f"no sizing result: {exc}", file=sys.stderr)
            print(f"wrote {dest}/sizing.json (feasible: false, status: failed); {out}/ unchanged", file=sys.stderr)
            return 4
        folder.commit()
    print(format_report(report))
    print(f"wrote {out}/sizing.json, pareto.png, lp_pressure.png")
    return 0
