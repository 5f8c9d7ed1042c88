"""Benchmark the Radau collocation of the test rig against IDAS; prints JSON.

    python scripts/bench_collocation.py                       # 2 s and 10 s of test_rig_sine, degree 3
    python scripts/bench_collocation.py --horizons 2 --degree 2 --refine 2 --cold

For each horizon: the IDAS run (wall time), the transcription (build time, variables, constraints), the IPOPT solve
(iterations, wall time including the NLP construction, of which function evaluations, status), the largest
deviation from IDAS relative to each signal's range, and the mesh check of the mesh step.
--cold starts IPOPT from a constant guess instead of the IDAS warm start.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from dcsim.api import load_model
from dcsim.solve.collocation import Collocation, mesh_check

ROOT = Path(__file__).resolve().parents[1]
SIGNALS = ["cyl.pA", "cyl.pB", "load.x", "load.v"]


def bench(model, t_end, degree, refine, cold, expand):
    t0 = time.perf_counter()
    sol = model.simulate(t_end=t_end)
    idas_wall = time.perf_counter() - t0
    t0 = time.perf_counter()
    col = Collocation.from_model(model, t_end=t_end, x0=sol, degree=degree, refine=refine,
                                 warm_start=None if cold else sol)
    size = col.size  # builds every constraint
    build_wall = time.perf_counter() - t0
    res = col.solve(expand=expand)
    dt_mesh = float(col.h[0])
    check = mesh_check(model.dae, sol, dt_mesh, degree=degree)
    return {
        "horizon_s": t_end, "degree": degree, "refine": refine, "mesh_step_s": dt_mesh,
        "mesh_intervals": size["mesh_intervals"], "n_var": res.n_var, "n_con": res.n_con,
        "build_wall_s": round(build_wall, 3), "solve_wall_s": round(res.wall_s, 3),
        "function_eval_wall_s": round(res.stats["t_wall_functions"], 3),
        "iterations": res.iterations, "status": res.status, "warm_start": "constant" if cold else "idas",
        "expand": expand, "idas_wall_s": round(idas_wall, 3), "idas_steps": sol.solver.get("steps"),
        "max_dev_rel_range": {k: float(f"{v:.3g}") for k, v in res.deviation(sol, SIGNALS).items()},
        "mesh_check_ok": check["ok"], "mesh_dt_max_s": float(f"{check['dt_max']:.3g}"),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--horizons", type=float, nargs="+", default=[2.0, 10.0])
    ap.add_argument("--degree", type=int, default=3)
    ap.add_argument("--refine", type=int, default=1)
    ap.add_argument("--cold", action="store_true", help="constant initial guess instead of the IDAS run")
    ap.add_argument("--expand", action="store_true", help="expand the NLP to SX (slower to build here)")
    args = ap.parse_args()
    model = load_model(ROOT / "models/test_rig_dc.yaml")
    out = {"model": "models/test_rig_dc.yaml", "cycle": "cycles/test_rig_sine.yaml", "runs": []}
    for t_end in args.horizons:
        out["runs"].append(bench(model, t_end, args.degree, args.refine, args.cold, args.expand))
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
