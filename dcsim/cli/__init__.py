"""dcsim command line: one module per command, dcsim/cli/<command>.py with register(subparsers).

Only the command that runs is imported (its register() and, when it runs, its heavy modules: CasADi,
matplotlib), so that `dcsim --help` answers at once; the list below carries the one-line help of the others.
A new command: its module, and one line here.
"""
from __future__ import annotations

import argparse
import difflib
import importlib
import sys

COMMANDS = {  # command -> one-line help, in the order of `dcsim --help`; the module is dcsim.cli.<command>
    "run": "simulate a model on a working cycle; writes timeseries.csv, summary.json, plots",
    "compare": "run the LS and the DC system on one cycle: Eq. 14/15 fuel, Fig. 7",
    "check": "structural report: states, algebraics, aliases, index-1 verdict, scales",
    "fit": "fit a loss model to measurements: pump map, friction, check valve",
    "size": "size the low-pressure source (charge pump, accumulator) by optimal control",
    "diagnose": "name, fit and check the effect a model misses against a measured record",
    "sweep": "parameter sweep / design of experiments from a spec file, on dask (resumable)",
    "examples": "copy the shipped models, cycles and data into a folder, to edit and run",
    "params": "list every parameter a run uses: value, unit, description, source",
    "fmu": "export a model as an FMI 3.0 Model Exchange FMU; --check it with fmpy against IDAS",
}
GLOBAL_FLAGS = ("--debug",)


def command_in(argv) -> str | None:
    """The command word of an argument list: the first one that is not a global flag."""
    for word in argv:
        if word not in GLOBAL_FLAGS:
            return None if word.startswith("-") else word
    return None


class Parser(argparse.ArgumentParser):
    """argparse with dcsim's error form: one line 'error: ...' naming the option (argparse prints the usage, then
    'dcsim run: error: ...'), and exit code 2."""

    def error(self, message):
        print(f"error: {self.prog}: {message} ({self.prog} --help)", file=sys.stderr)
        sys.exit(2)


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser; `command` (one of COMMANDS) gets its full options, the others only their name and help."""
    p = Parser(prog="dcsim", description="Displacement-controlled hydraulic actuators: simulate, "
                                "compare with load sensing, size, diagnose.")
    p.add_argument("--debug", action="store_true", help="show the Python traceback of an error")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, help_line in COMMANDS.items():
        if name == command:
            importlib.import_module(f"dcsim.cli.{name}").register(sub)
        else:
            sub.add_parser(name, help=help_line)
    return p


def unknown_command(word: str) -> str:
    """One line for a mistyped command, with the nearest one (case-insensitive)."""
    lower = {name.lower(): name for name in COMMANDS}
    match = difflib.get_close_matches(word.lower(), lower, n=1, cutoff=0.5)
    hint = f" (did you mean '{lower[match[0]]}'?)" if match else ""
    return f"error: unknown command '{word}'{hint}; commands: {', '.join(COMMANDS)} (dcsim --help)"


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    command = command_in(argv)
    if command is not None and command not in COMMANDS:
        print(unknown_command(command), file=sys.stderr)
        return 2
    args = build_parser(command).parse_args(argv)
    from dcsim.cli.common import run_guarded  # after parsing: `dcsim --help` loads no CasADi

    return run_guarded(args.func, args, debug=args.debug)
