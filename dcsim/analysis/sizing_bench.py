"""Benchmark of the low-pressure source sizing (scripts/bench.py --extra sizing)."""
from __future__ import annotations

import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def bench_sizing(models=("models/sizing_rig.yaml", "models/excavator.yaml")) -> list[dict]:
    from ..api import load_model
    from .sizing import SizingError, size

    out = []
    for path in models:
        t0 = time.perf_counter()
        model = load_model(ROOT / path, system="dc" if "excavator" in path else None)
        try:
            r = size(model, None, None, weights=[model.data["sizing"]["weights"][1]], progress=None)
            out.append({"model": path, "wall_s": round(time.perf_counter() - t0, 2), "ipopt_status": r["ipopt_status"],
                        "iterations": r["iterations"], **r["problem_size"],
                        "collocation_vs_idas_line_rel": r["collocation_vs_idas_line_rel"]})
        except SizingError as exc:
            out.append({"model": path, "wall_s": round(time.perf_counter() - t0, 2), "infeasible": str(exc)})
    return out
