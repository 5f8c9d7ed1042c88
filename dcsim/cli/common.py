"""What the commands share: --set parsing, the result folder of --out, and the one
place where errors become one line and an exit code.

Exit codes: 0 done, 1 `dcsim check` found a fault or an internal error, 2 a user error (file, key, column, option),
3 the solver failed (partial result in DIR.failed/), 4 no sizing result, 5 the system refused a write (full disk,
permissions), 130 / 143 interrupted by SIGINT / SIGTERM.
"""
from __future__ import annotations

import math
import sys
import traceback

EXIT_USER, EXIT_SOLVER, EXIT_OS, EXIT_INTERNAL = 2, 3, 5, 1


def parse_sets(items) -> dict:
    """['comp.param=value', ...] (repeated --set) -> {'comp.param': value}; values read as YAML ('90 mm', 3, true)."""
    import yaml  # the commands' modules stay light until a command runs (dcsim --help)

    from dcsim.core.component import ModelError
    from dcsim.foundations.yamlfile import safe_load, yaml_problem

    out = {}
    for item in items or []:
        if "=" not in item:
            raise ModelError(f"--set {item}: expected component.parameter=value (e.g. cyl.d_K='90 mm')")
        key, value = item.split("=", 1)
        if not key.strip():
            raise ModelError(f"--set {item}: the component.parameter before '=' is empty")
        try:
            parsed = safe_load(value) if value.strip() else value
        except (yaml.YAMLError, RecursionError) as exc:
            raise ModelError(f"--set {item[:80]}: the value is not valid YAML{yaml_problem(exc, value)[:120]}; "
                             f"quote it for the shell, e.g. --set '{key.strip()}=90 mm'") from None
        if isinstance(parsed, (dict, list)):
            raise ModelError(f"--set {item}: expected one value (a number or 'number unit'), got a "
                             f"{type(parsed).__name__}")
        out[key.strip()] = parsed
    return out


def apply_sets(parameters, sets: dict):
    """--set values into a dcsim.Parameters; an unknown name or a bad value is one line that names --set."""
    from dcsim.core.component import ModelError

    for key, value in sets.items():
        try:
            parameters.update({key: value}, source="set: --set")
        except ModelError as exc:
            text = str(exc)
            raise ModelError(f"--set {text}" if text.startswith(f"{key}=") else f"--set {key}: {text}") from None
    return parameters


def parse_list(text: str, option: str, kind=float, count: int | None = None) -> list:
    """'a,b,c' of an option -> [kind(a), ...], or one line naming the option and what was expected."""
    parts = [p.strip() for p in str(text).split(",")]
    try:
        values = [kind(p) for p in parts]
    except ValueError:
        raise ValueError(f"{option} {text}: expected comma-separated {kind.__name__} values"
                         + (f", {count} of them" if count else "")) from None
    if count is not None and len(values) != count:
        raise ValueError(f"{option} {text}: expected {count} comma-separated values, got {len(values)}")
    return values


def check_file_target(path, option: str, inputs=(), ours=None):
    """A single output file (fit's YAML and plot): not a folder, not one of the `inputs`, its folder writable, its
    name not too long; an existing file only when `ours(first bytes)` says dcsim wrote it (else a user's file,
    e.g. a model, would be overwritten)."""
    import os
    from pathlib import Path

    from dcsim.foundations.outputs import OutputError

    path = Path(path)
    if path.is_dir():
        raise OutputError(f"{option} {path}: is a folder; give a file name")
    for given in inputs:
        if path.exists() and Path(given).exists() and path.resolve() == Path(given).resolve():
            raise OutputError(f"{option} {path}: is the input {given}; give another file name")
    if ours is not None and path.is_file():
        try:
            with open(path, "rb") as fh:
                head = fh.read(4096)
        except OSError:
            head = b""
        if not ours(head):
            raise OutputError(f"{option} {path}: exists and was not written by dcsim; give a new file name, or "
                              f"delete it first")
    parent = path.parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{option} {path}: cannot create the folder {parent}: {exc.strerror or exc}") from None
    if len(path.name.encode()) > os.pathconf(parent, "PC_NAME_MAX"):
        raise OutputError(f"{option} {path}: the file name is too long for the file system")
    if not os.access(parent, os.W_OK) or (path.exists() and not os.access(path, os.W_OK)):
        raise OutputError(f"{option} {path}: not writable")


def result_folder(out, *status_files):
    """The ResultFolder of --out (foundations/outputs.py): checked and locked on entering, before any solving."""
    from dcsim.foundations.outputs import ResultFolder

    return ResultFolder(out, status_files)


def user_error_types() -> tuple:
    from dcsim.core.component import ModelError
    from dcsim.foundations.outputs import OutputError
    from dcsim.foundations.units import UnitError
    from dcsim.foundations.yamlfile import YamlFileError

    return (ModelError, OutputError, UnitError, YamlFileError, FileNotFoundError, ValueError)


def run_guarded(func, args, debug: bool = False) -> int:
    """Run a command; every error ends as one line on stderr and an exit code (`--debug`: with the traceback)."""
    import warnings

    from dcsim.foundations import interrupts

    def note(message, category, filename, lineno, file=None, line=None):  # a library's warning: one line
        print(f"note: {message}", file=sys.stderr)

    try:
        with interrupts.handled(), warnings.catch_warnings():
            warnings.showwarning = note
            return func(args)
    except interrupts.Interrupted as exc:
        if sys.stderr.isatty():
            sys.stderr.write("\n")
        where = f" at t = {exc.t:.4g} s" if exc.t is not None else ""
        note = getattr(exc, "note", "")
        print(f"interrupted{where} ({exc.signal_name}){'; ' + note if note else ''}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:  # outside handled() (should not happen): the SIGINT convention
        print("interrupted (SIGINT)", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - the one place that turns any error into one line
        if debug:
            traceback.print_exc()
        if isinstance(exc, OSError) and not isinstance(exc, FileNotFoundError):
            name = f"{exc.filename}: " if exc.filename else ""
            print(f"error: {name}{exc.strerror or exc}; an earlier complete result is kept", file=sys.stderr)
            return EXIT_OS
        if isinstance(exc, user_error_types()):  # a spec with several mistakes: one line each
            print("\n".join(f"error: {line}" for line in str(exc).splitlines() or [""]), file=sys.stderr)
            return EXIT_USER
        print(f"internal error: {type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''} "
              f"(dcsim --debug ... shows the traceback)", file=sys.stderr)
        return EXIT_INTERNAL


def add_solver_options(parser):
    """--rtol, --atol, --no-compile: the same for every command that integrates."""
    parser.add_argument("--rtol", type=positive_float("--rtol", below=1), help="IDAS relative tolerance (default: the "
                        "model file's run.rtol, else 1e-6)")
    parser.add_argument("--atol", type=positive_float("--atol", below=1), help="IDAS absolute tolerance on the scaled "
                        "variables, x / x_nominal (default: run.atol, else 1e-6)")
    parser.add_argument("--no-compile", action="store_true", help="run the DAE functions interpreted (no C "
                        "compiler, no cache)")


def solver_from_args(args, **kw):
    """The dcsim.Solver of a command: --rtol/--atol (else DCSIM_RTOL/DCSIM_ATOL, else the model file's run:),
    --no-compile (also forbids compiling in this process), --no-steady; `kw` above them. Its recipe carries the
    resolved values to every worker process."""
    import os

    from dcsim.simulation import Solver

    values = {}
    for key, env in (("rtol", "DCSIM_RTOL"), ("atol", "DCSIM_ATOL")):
        value = getattr(args, key, None)
        if value is None and os.environ.get(env):
            try:
                value = float(os.environ[env])
            except ValueError:
                raise ValueError(f"{env}={os.environ[env]}: expected a positive number, e.g. 1e-6") from None
        if value is not None:
            values[key] = value
    if getattr(args, "no_compile", False):
        from dcsim.solve import compiled

        compiled.allow(False)
        values["compile"] = False
    if getattr(args, "no_steady", False):
        values["steady_start"] = False
    values.update({k: v for k, v in kw.items() if v is not None})
    return Solver(**values)


def apply_solver_options(args):
    """The environment and --no-compile applied to this process (commands that build no Solver of their own)."""
    solver_from_args(args)


def positive_float(option: str, example: str = "1e-6", below: float = math.inf):
    """An argparse type: a finite number above 0 (and below `below`), else one line naming the option."""
    def parse(text):
        import argparse

        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not (0 < value < below and math.isfinite(value)):
            limit = f" below {below:g}" if math.isfinite(below) else ""
            raise argparse.ArgumentTypeError(f"{option} {text}: expected a positive number{limit}, e.g. {example}")
        return value
    return parse


def whole_number(option: str, minimum: int = 1):
    """An argparse type: a whole number >= minimum, else one line naming the option."""
    def parse(text):
        import argparse

        try:
            value = int(text)
        except ValueError:
            value = minimum - 1
        if value < minimum:
            raise argparse.ArgumentTypeError(f"{option} {text}: expected a whole number >= {minimum}")
        return value
    return parse
