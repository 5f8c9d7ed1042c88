"""`dcsim compare [MODEL] [--cycle C]`: the paper's LS against DC comparison."""
from __future__ import annotations

from pathlib import Path

from dcsim.cli.common import parse_sets, progress
from dcsim.foundations.resources import shipped as shipped_path

DEFAULT_MODEL = "models/excavator.yaml"
DEFAULT_CYCLE = "cycles/lift_7m.yaml"


def shipped(relative: str) -> str:
    """A default file: as given when it exists here, else the one shipped with dcsim's repository."""
    if Path(relative).exists():
        return relative
    repo = shipped_path(relative)
    return str(repo) if repo.exists() else relative


def register(sub):
    c = sub.add_parser("compare", help="run the LS and the DC system on one cycle: Eq. 14/15 fuel, Fig. 7")
    c.add_argument("model", nargs="?", help=f"machine YAML (default {DEFAULT_MODEL}, the shipped one when this "
                   f"folder has none)")
    c.add_argument("--cycle", help=f"cycle YAML (default {DEFAULT_CYCLE})")
    c.add_argument("--out", default="results/compare", help="output folder (default %(default)s)")
    c.add_argument("--set", action="append", metavar="COMP.PARAM=VALUE", help="override a parameter (both systems)")
    c.add_argument("--quiet", action="store_true")
    c.set_defaults(func=cmd_compare)


def cmd_compare(args) -> int:
    from dcsim.studies.compare.run import format_table, run_comparison

    args.model = args.model or shipped(DEFAULT_MODEL)
    args.cycle = args.cycle or shipped(DEFAULT_CYCLE)
    print(f"dcsim compare: {args.model} on {args.cycle} -> {args.out}/")
    c = run_comparison(args.model, args.cycle, args.out, None if args.quiet else progress, parse_sets(args.set))
    print(format_table(c))
    out = Path(args.out)
    print(f"wrote {out}/comparison.json, {out}/fig7.png, {out}/ls/, {out}/dc/")
    return 0
