"""`dcsim check MODEL...`: the structural report of each model (a machine file: each of its systems)."""
from __future__ import annotations

import json

from dcsim.cli.common import parse_sets


def register(sub):
    c = sub.add_parser("check", help="structural report: states, algebraics, aliases, index-1 verdict, scales")
    c.add_argument("models", nargs="+", help="model YAML files")
    c.add_argument("--set", action="append", metavar="COMP.PARAM=VALUE")
    c.add_argument("--system", help="variant of a machine file: dc or ls")
    c.add_argument("--verbose", "-v", action="store_true", help="list the nominal scale of every unknown")
    c.add_argument("--json", action="store_true", help="print the report as JSON")
    c.set_defaults(func=cmd_check)


def check_targets(paths, system) -> list[tuple]:
    """(path, system) pairs to check: a mechanics file as 'mechanics', a machine file as its dc and ls systems."""
    from dcsim.foundations.resources import find_input
    from dcsim.io.model_yaml import load_yaml

    targets = []
    for path in paths:
        path = find_input(path, "models")  # a user's file, else the shipped one
        data = load_yaml(path)
        if set(data) == {"mechanics"}:
            targets.append((path, "mechanics"))
        elif "builder" in data and system is None:  # a machine file: check every system it builds
            targets += [(path, kind) for kind in ("dc", "ls")]
        else:
            targets.append((path, system))
    return targets


def cmd_check(args) -> int:
    from dcsim.api import Model
    from dcsim.core.component import ModelError

    status = 0
    for path, system in check_targets(args.models, args.system):
        label = f"{path}" + (f" [{system}]" if system else "")
        try:
            if system == "mechanics":
                from dcsim.io.mechanics import load_mechanics

                mech = load_mechanics(path)
                print(f"OK   {label}: {mech.chain.n} joints, {len(mech.actuator_names)} actuators, start pose inside "
                      f"every stroke; joint limits from the end stops")
                continue
            model = Model.load(path, parse_sets(args.set), system=system)
            report = model.check()
            sizing = None
            if "sizing" in model.data and system in (None, "dc"):
                from dcsim.studies.sizing import describe_sizing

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
