"""`dcsim diagnose MODEL [--system dc|ls] --data DATA.csv [--out DIR] [--max-effects N]`: name and fit a missing
effect."""
from __future__ import annotations

import sys
import warnings
from pathlib import Path

from dcsim.cli.common import result_folder, whole_number


def register(subparsers):
    d = subparsers.add_parser(
        "diagnose", help="find where simulation and a measured record disagree, name the missing effect from the "
                         "library, fit it and show the gap shrink",
        description="Replays the record's input columns through MODEL, compares the measured columns (normalised by "
                    "the sensor noise), screens and fits the candidate effects of the library (friction, leakage, "
                    "line losses, check valve cracking, entrained air, pump losses, swash-plate lag, accumulator gas "
                    "law) and writes DIR/diagnosis.json, DIR/model_augmented.yaml (when an effect is chosen), "
                    "DIR/residuals.png and DIR/before_after.png.")
    d.add_argument("model", nargs="?", help="model YAML file (not needed with --list-effects); a machine file "
                   "(builder:, models/excavator.yaml) with --system")
    d.add_argument("--system", help="the system of a machine file: dc or ls (as dcsim run); a record column "
                   "engine.n_in replays the measured shaft speed")
    d.add_argument("--data", help="measured record CSV ('time [s]', columns 'dotted.name [unit]'); "
                   "its sidecar DATA.yaml says which columns are inputs and which measurements, with noise levels")
    d.add_argument("--sidecar", help="sidecar YAML (default: the CSV's name with .yaml)")
    d.add_argument("--out", help="output folder (default results/diagnosis_<data name>)")
    d.add_argument("--max-effects", type=whole_number("--max-effects"), default=1, metavar="N",
                   help="add up to N effects one after the other, with joint refits (default 1)")
    d.add_argument("--effects", help="comma-separated subset of the library to consider (default: all)")
    d.add_argument("--allow-missing", action="store_true",
                   help="leave NaN / empty measurement samples out of the comparison instead of stopping")
    d.add_argument("--workers", type=whole_number("--workers"),
                   help="processes for the candidate fits (default min(2, cores))")
    d.add_argument("--no-plots", action="store_true", help="skip residuals.png and before_after.png")
    d.add_argument("--list-effects", action="store_true", help="print the effect library and exit")
    d.add_argument("--quiet", action="store_true", help="no progress bar")
    d.set_defaults(func=cmd_diagnose)


def cmd_diagnose(args) -> int:
    from dcsim.io.csvdata import DataError
    from dcsim.io.measured import MeasuredDataWarning
    from dcsim.studies.diagnosis import EFFECTS, DiagnosisError, diagnose

    if args.list_effects:
        for e in EFFECTS.values():
            fitted = ", ".join(f"{p.name} [{p.display_unit}]" for p in e.params)
            print(f"{e.id:24s} {e.title}\n{'':24s} on {', '.join(e.components)}; options "
                  f"{e.options or '-'}; fits {fitted}")
        return 0
    from dcsim.foundations.progress import silence

    silence(args.quiet)
    if args.model is None or args.data is None:  # argparse cannot say 'required unless --list-effects'
        missing = " and ".join(n for n, v in (("MODEL", args.model), ("--data DATA.csv", args.data)) if v is None)
        print(f"error: dcsim diagnose: {missing} required (or --list-effects alone)", file=sys.stderr)
        return 2
    out = Path(args.out) if args.out else Path("results") / f"diagnosis_{Path(args.data).stem}"
    effects = [e.strip() for e in args.effects.split(",")] if args.effects else None
    with result_folder(out, "diagnosis.json") as folder:  # --out checked and locked before any replay
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", MeasuredDataWarning)  # they are printed by the report instead
                diagnose(args.model, args.data, out_dir=folder.path, max_effects=args.max_effects,
                         effects=effects, sidecar=args.sidecar, allow_missing=args.allow_missing,
                         plots=not args.no_plots, workers=args.workers, system=args.system)
        except (DataError, DiagnosisError) as exc:
            folder.finish("failed", str(exc))
            print(f"error: {exc}", file=sys.stderr)
            return 2
        folder.commit()
    return 0
