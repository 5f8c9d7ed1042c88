"""`dcsim sweep SPEC.yaml [--out DIR] [--scheduler ADDRESS [--security FILE] | --workers N]`: a parameter study
on dask."""
from __future__ import annotations

import sys

from dcsim.cli.common import whole_number


def register(sub):
    r = sub.add_parser("sweep", help="parameter sweep / design of experiments from a spec file, on dask; writes "
                       "results.csv, sweep.json, design_space.png (resumable)")
    r.add_argument("spec", help="sweep spec YAML (model, cycles, parameters, method, metrics)")
    r.add_argument("--out", help="output folder (default results/sweep_<spec name>); a rerun into it skips the "
                   "points already there")
    where = r.add_mutually_exclusive_group()
    where.add_argument("--scheduler", metavar="ADDRESS", help="a running dask scheduler, e.g. tcp://host:8786 "
                       "(default: $DCSIM_SCHEDULER, else a local cluster)")
    where.add_argument("--workers", type=whole_number("--workers"), metavar="N",
                       help="worker processes of the local cluster (default: "
                       "one per core; 1 runs in this process)")
    r.add_argument("--security", metavar="FILE", help="TLS certificates for a tls:// scheduler: a YAML file of "
                   "tls_ca_file, tls_client_cert, tls_client_key (default: $DCSIM_SECURITY, else dask's own "
                   "configuration); see docs/user/distributed.md")
    r.add_argument("--quiet", action="store_true", help="no progress output")
    r.set_defaults(func=cmd_sweep)


def cmd_sweep(args) -> int:
    from dcsim.studies.sweep import run_spec

    if args.security:
        import os

        from dcsim.foundations.parallel import SECURITY_ENV, SecurityFileError, load_security

        if args.workers is not None:
            print("error: --security: only with --scheduler (the local cluster listens on 127.0.0.1 only)",
                  file=sys.stderr)
            return 2
        try:
            load_security(args.security)  # checked here: one line naming the file, before any work
        except SecurityFileError as exc:
            print(f"error: --security {exc}", file=sys.stderr)
            return 2
        os.environ[SECURITY_ENV] = os.path.abspath(args.security)  # every pool of this command connects with it
    from pathlib import Path

    from dcsim.foundations.outputs import ResultFolder

    # resumable, so written in place (a rerun adds the points missing); --out is checked and locked first
    out = Path(args.out or Path("results") / f"sweep_{Path(args.spec).stem}")
    guard = ResultFolder(out, replaces=False)
    guard.check()
    guard.acquire()  # a second sweep into the same folder is refused: results.csv has one writer
    try:
        rows = run_spec(args.spec, out=out, scheduler=args.scheduler, workers=args.workers,
                        progress=not args.quiet)
    finally:
        guard.release()
    counts, timings = rows.info["counts"], rows.info["timings"]
    rate = timings.get("points_per_s")
    print(f"dcsim sweep: {counts['rows']} rows ({counts['points']} points x {counts['cycles']} cycles): "
          f"{counts['ok']} ok, {counts['failed']} failed, {counts['resumed']} from an earlier run; "
          f"{timings['run_s']:.1f} s" + (f", {rate:.2f} points/s" if rate else ""))
    for r in rows:
        if r.get("status") == "failed":
            print(f"  point {r['point']} ({r['cycle']}): {r['error']}", file=sys.stderr)
    print(f"wrote {rows.out}/results.csv, sweep.json, design_space.png")
    return 0 if counts["failed"] == 0 else 4
