"""`dcsim size MODEL [--cycle C ...]`: size the charge pump and accumulator by optimal control."""
from __future__ import annotations

import sys
from pathlib import Path

from dcsim.cli.common import parse_sets


def register(sub):
    c = sub.add_parser("size", help="size the low-pressure source (charge pump, accumulator) by optimal control "
                       "on the model's own DAE; re-simulates the optimum with IDAS")
    c.add_argument("model", help="model YAML with design: variables and a sizing: section")
    c.add_argument("--cycle", action="append", help="cycle YAML (repeatable: the design must serve every cycle)")
    c.add_argument("--out", help="output folder (default results/<model>_sizing)")
    c.add_argument("--system", help="variant of a machine file (default dc)")
    c.add_argument("--weights", help="comma-separated weights in J per litre of accumulator (Pareto front)")
    c.add_argument("--set", action="append", metavar="COMP.PARAM=VALUE")
    c.set_defaults(func=cmd_size)


def cmd_size(args) -> int:
    from dcsim.api import Model
    from dcsim.studies.sizing import SizingError, format_report, size_cycles

    model = Model.load(args.model, parse_sets(args.set), system=args.system)
    out = Path(args.out or Path("results") / f"{model.name}_sizing")
    weights = [float(w) for w in args.weights.split(",")] if args.weights else None
    print(f"dcsim size: {args.model} on {', '.join(args.cycle or ['the model cycle'])} -> {out}/")
    try:
        report = size_cycles(model, args.cycle or [None], out, weights)
    except SizingError as exc:
        print(f"no sizing result: {exc}", file=sys.stderr)
        print(f"wrote {out}/sizing.json (feasible: false)", file=sys.stderr)
        return 4
    print(format_report(report))
    print(f"wrote {out}/sizing.json, pareto.png, lp_pressure.png")
    return 0
