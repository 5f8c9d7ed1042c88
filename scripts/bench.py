"""Benchmarks (figures, not pass/fail): build and integration times, IDAS steps, real-time factor, peak memory.

    python scripts/bench.py            # the excavator, both systems, on lift_7m
    python scripts/bench.py --only dc

Prints one JSON object. Aims: each 10 s excavator cycle integrates in under 1 s on one core; the sizing run on the
excavator lift and a diagnosis of a 20 s test-rig record each under 2 minutes.
"""
from __future__ import annotations

import argparse
import json
import resource
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def bench_system(kind: str, model_path: Path, cycle_path: Path) -> dict:
    from dcsim.api import Model

    t0 = time.perf_counter()
    model = Model.load(model_path, system=kind)
    dae = model.dae
    build = time.perf_counter() - t0
    sol = model.simulate(cycle_path)  # first run: builds the integrator too
    first = time.perf_counter() - t0 - build
    t1 = time.perf_counter()
    sol = model.simulate(cycle_path)  # second run: cached integrator, what a sweep pays per point
    again = time.perf_counter() - t1
    span = float(sol.t[-1] - sol.t[0])
    return {
        "system": kind, "states": dae.report["states"], "algebraics": dae.report["algebraics"],
        "build_s": round(build, 3), "first_run_s": round(first, 3), "integrate_s": round(sol.solver["wall_s"], 3),
        "rerun_total_s": round(again, 3), "idas_steps": sol.solver["steps"],
        "real_time_factor": round(span / sol.solver["wall_s"], 2),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default=str(ROOT / "models/excavator.yaml"))
    ap.add_argument("--cycle", default=str(ROOT / "cycles/lift_7m.yaml"))
    ap.add_argument("--only", choices=["dc", "ls"])
    ap.add_argument("--extra", nargs="*", default=["sizing", "diagnosis"],
                    help="further benchmarks if their modules exist (sizing, diagnosis)")
    args = ap.parse_args()
    out = {"excavator": []}
    for kind in ([args.only] if args.only else ["dc", "ls"]):
        out["excavator"].append(bench_system(kind, Path(args.model), Path(args.cycle)))
    import importlib
    import importlib.util

    for name in args.extra:  # dcsim/studies/<name>/bench.py provides bench_<name>() -> dict
        module = f"dcsim.studies.{name}.bench"
        if importlib.util.find_spec(module) is not None:
            out[name] = getattr(importlib.import_module(module), f"bench_{name}")()
    out["peak_rss_MB"] = round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1)
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
