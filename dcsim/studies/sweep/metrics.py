"""What a sweep measures at each point: the default energy figures, and user metrics (functions or strings such
as 'max:cyl.pA'), checked before any run so that a mistake is reported at once."""
from __future__ import annotations

import pickle
import sys

import numpy as np

from dcsim.studies.compare.fuel import fuel_figures

REDUCTIONS = {
    "max": np.max, "min": np.min, "mean": np.mean, "ptp": np.ptp, "absmax": lambda v: np.max(np.abs(v)),
    "rms": lambda v: np.sqrt(np.mean(np.square(v))), "final": lambda v: v[-1], "initial": lambda v: v[0],
}


def reduce_metric(spec: str, sol) -> float:
    """'max:cyl.pA' -> max over the run of cyl.pA (SI); 'integral:name' integrates over time."""
    how, _, name = spec.partition(":")
    if how == "integral":
        return float(np.trapezoid(sol[name], sol.t))
    return float(REDUCTIONS[how](sol[name]))


def metric_unit(spec: str, sol) -> str:
    """The SI unit of a string metric: the variable's, or for an integral the variable's times seconds."""
    how, _, name = spec.partition(":")
    unit = sol.unit(name)
    return {"W": "J", "m3/s": "m3", "m/s": "m", "N": "N*s"}.get(unit, f"({unit})*s") if how == "integral" else unit


def normalise_metrics(metrics) -> dict:
    """None | [str | callable] | {name: str | callable} -> {name: str | callable}."""
    if metrics is None:
        return {}
    if isinstance(metrics, dict):
        items = dict(metrics)
    else:
        metrics = [metrics] if isinstance(metrics, str) or callable(metrics) else list(metrics)
        items = {m if isinstance(m, str) else getattr(m, "__name__", repr(m)): m for m in metrics}
    for name, m in items.items():
        if isinstance(m, str):
            how, sep, var = m.partition(":")
            if not sep or not var or (how not in REDUCTIONS and how != "integral"):
                raise ValueError(f"metric {name!r}: a string metric reads 'reduction:variable' with reduction one of "
                                 f"{', '.join([*REDUCTIONS, 'integral'])}, e.g. 'max:cyl.pA'")
        elif not callable(m):
            raise ValueError(f"metric {name!r}: expected a function f(sol) -> float or a string like 'max:cyl.pA'")
    return items


def check_picklable(metrics: dict):
    """Worker processes import each metric function by name: it must live at the top level of a module."""
    main = sys.modules.get("__main__")
    interactive = main is not None and not hasattr(main, "__file__")
    for name, m in metrics.items():
        if isinstance(m, str):
            continue
        module = getattr(m, "__module__", None)
        where = (f"metric {name!r}: worker processes cannot import it")
        if getattr(m, "__name__", "") == "<lambda>" or "<locals>" in getattr(m, "__qualname__", ""):
            raise ValueError(f"{where} (a lambda or a nested function). Define it at the top level of a .py module, "
                             f"use a string metric such as 'max:cyl.pA', or run with processes=1.")
        if module == "__main__" and interactive:
            raise ValueError(f"{where} (defined in the notebook or an interactive session). Put it in a .py module "
                             f"next to the notebook and import it, use a string metric such as 'max:cyl.pA', or "
                             f"run with processes=1.")
        try:
            pickle.dumps(m)
        except Exception as exc:
            raise ValueError(f"{where}: it does not pickle ({exc}). Use a top-level function.") from None


def needs_main(metrics: dict) -> bool:
    """Whether a metric function lives in the main script (then the workers must import that script)."""
    return any(getattr(m, "__module__", None) == "__main__" for m in metrics.values() if not isinstance(m, str))


def default_metrics(sol, constants=None) -> dict:
    """The energy balance of a run (J), losses by kind, closure, solver figures; V_S [ml] (Eq. 15) and the peak
    efficiency P_e / P for a machine (constants given)."""
    led = sol.ledger()
    row = {"E_in_J": led["in_total"], "E_out_J": led["out_total"], "E_loss_J": led["loss_total"],
           "E_stored_J": led["stored"]}
    row.update({f"loss_{k}_J": v for k, v in led["losses"].items()})
    row["closure_rel"] = led["closure_rel"]
    if constants is not None:
        fig = fuel_figures(sol, constants)
        row.update({"V_S_ml": fig["V_S_ml"], "eta_max": fig["eta_max"]})
    row.update({"wall_s": float(sol.solver["wall_s"]), "steps": int(sol.solver["steps"])})
    return row
