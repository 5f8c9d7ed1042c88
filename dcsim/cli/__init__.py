"""dcsim command line: one module per command (run, check, fit, compare, size, diagnose).

The parser needs only each command's register(); a command's heavy modules (CasADi, matplotlib) are imported
when it runs, so that `dcsim --help` answers at once.
"""
from __future__ import annotations

import argparse
import sys

from dcsim.cli import check, compare, diagnose, fit, run, size

COMMANDS = (run, check, fit, compare, size, diagnose)  # in the order of `dcsim --help`


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="dcsim", description="Displacement-controlled hydraulic actuators: simulate, "
                                "compare with load sensing, size, diagnose.")
    sub = p.add_subparsers(dest="command", required=True)
    for command in COMMANDS:
        command.register(sub)
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    from dcsim.core.component import ModelError  # after parsing: `dcsim --help` loads no CasADi

    try:
        return args.func(args)
    except (ModelError, FileNotFoundError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2

