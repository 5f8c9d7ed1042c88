"""What a sweep measures at each point: the default energy figures, named metrics (E_loss_J, p_max_bar, ...),
expressions over the solution ('max(cyl.pA) / 1e5', 'E_out_J / E_in_J') and user functions or strings such as
'max:cyl.pA', checked before any run so that a mistake is reported at once."""
from __future__ import annotations

import pickle

import numpy as np

from dcsim.core.component import walk
from dcsim.studies.compare.fuel import fuel_figures
from dcsim.studies.sweep.expressions import REDUCE, Expression, is_expression

REDUCTIONS = REDUCE  # 'reduction:variable' strings use the same reductions as expressions
STRING_FORMS = ", ".join([*REDUCTIONS, "integral"])


class PointMetrics:
    """The named metrics of one solution, each computed once: the ledger and Eq. 14/15 are shared by several."""

    def __init__(self, sol, constants=None, low_pressure: str | None = None):
        self.sol, self.constants, self.low_pressure = sol, constants, low_pressure
        self._cache: dict = {}

    def ledger(self) -> dict:
        if "ledger" not in self._cache:
            self._cache["ledger"] = self.sol.ledger()
        return self._cache["ledger"]

    def fuel(self) -> dict:
        if "fuel" not in self._cache:
            self._cache["fuel"] = fuel_figures(self.sol, self.constants)
        return self._cache["fuel"]

    def named(self, name: str) -> float:
        led = self.ledger
        if name in LEDGER_METRICS:
            return float(led()[LEDGER_METRICS[name]])
        if name.startswith("loss_") and name.endswith("_J"):
            kind = name[5:-2]
            if kind not in led()["losses"]:
                raise KeyError(f"no loss kind '{kind}' in this model; kinds: {', '.join(led()['losses'])}")
            return float(led()["losses"][kind])
        if name == "V_S_ml":  # Eq. 15, with the model's fuel constants (the paper's by default)
            return float(self.fuel()["V_S_ml"])
        if name == "eta_max":
            return float(self.fuel()["eta_max"])
        if name == "p_max_bar":
            return max(float(np.max(self.sol[n])) for n in port_pressures(self.sol)) / 1e5
        if name == "p_lp_min_bar":
            line = self.line_pressure()
            return float(np.min(self.sol[line] if isinstance(line, str) else line)) / 1e5
        if name == "steps":
            return float(self.sol.solver["steps"])
        if name == "solver_wall_s":
            return float(self.sol.solver["wall_s"])
        raise KeyError(name)

    def line_pressure(self) -> str | float:
        """The low-pressure line's variable: the spec's `low_pressure`, the model's sizing.line_pressure, else the
        pressure of its (first) accumulator or low-pressure source (a source's set pressure, if that is constant)."""
        if self.low_pressure:
            return self.low_pressure
        model = getattr(self.sol, "model", None)
        sizing = (getattr(model, "data", None) or {}).get("sizing") or {}
        if sizing.get("line_pressure"):
            return sizing["line_pressure"]
        if model is not None:
            for kind in ("Accumulator", "PressureSource"):
                for comp in walk(model.system):
                    if type(comp).__name__ == kind:
                        for name in (f"{comp.path}.p", f"{comp.path}.A.p"):
                            if name in self.sol:
                                return name
                        if "p" in comp.values:
                            return float(comp.values["p"])
        raise KeyError("p_lp_min_bar: the model has no accumulator or pressure source; name the low-pressure "
                       "line's variable with `low_pressure:` in the spec")


LEDGER_METRICS = {"E_in_J": "in_total", "E_out_J": "out_total", "E_loss_J": "loss_total", "E_stored_J": "stored",
                  "closure_rel": "closure_rel"}
NAMED = [*LEDGER_METRICS, "V_S_ml", "eta_max", "p_max_bar", "p_lp_min_bar", "steps", "solver_wall_s",
         "loss_<kind>_J"]


def is_named(name: str) -> bool:
    return name in NAMED or (name.startswith("loss_") and name.endswith("_J") and len(name) > 7)


def port_pressures(sol) -> list[str]:
    """Every pressure at a hydraulic port or node ('*.p' in Pa): what p_max_bar takes the largest of."""
    return [n for n in sol.names if n.endswith(".p") and sol.unit(n) == "Pa"]


def reduce_metric(spec: str, sol) -> float:
    """'max:cyl.pA' -> max over the run of cyl.pA (SI); 'integral:name' integrates over time."""
    how, _, name = spec.partition(":")
    if how == "integral":
        return float(np.trapezoid(sol[name], sol.t))
    return float(REDUCTIONS[how](sol[name]))


def metric_value(metric, ctx: PointMetrics) -> float | dict:
    """The value of one metric (a named one, an expression, 'reduction:variable' or a function f(sol))."""
    if callable(metric):
        return metric(ctx.sol)
    if is_named(metric):
        return ctx.named(metric)
    if is_expression(metric):
        return Expression(metric).evaluate(lambda n: ctx.named(n) if is_named(n) else ctx.sol[n], ctx.sol.t)
    return reduce_metric(metric, ctx.sol)


def metric_unit(spec: str, sol) -> str:
    """The SI unit of a 'reduction:variable' metric: the variable's, or for an integral the variable's times
    seconds. Named metrics and expressions carry theirs in their name ('' here)."""
    if is_named(spec) or is_expression(spec):
        return ""
    how, _, name = spec.partition(":")
    unit = sol.unit(name)
    return {"W": "J", "m3/s": "m3", "m/s": "m", "N": "N*s"}.get(unit, f"({unit})*s") if how == "integral" else unit


def check_metric_string(name: str, text: str):
    """A ValueError that says what a metric string may be, if it is none of them."""
    if is_named(text):
        return
    if is_expression(text):
        Expression(text)  # raises with the reason
        return
    how, sep, var = text.partition(":")
    if not sep or not var or (how not in REDUCTIONS and how != "integral"):
        raise ValueError(f"metric {name!r}: {text!r} is not a named metric ({', '.join(NAMED)}), an expression "
                         f"such as 'max(cyl.pA) / 1e5', or 'reduction:variable' with reduction one of "
                         f"{STRING_FORMS}, e.g. 'max:cyl.pA'")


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
            check_metric_string(name, m)
        elif not callable(m):
            raise ValueError(f"metric {name!r}: expected a function f(sol) -> float or a string like 'max:cyl.pA'")
    return items


def check_picklable(metrics: dict):
    """Metric functions travel to the dask workers by (cloud)pickle: lambdas and notebook functions too."""
    import cloudpickle  # comes with dask

    for name, m in metrics.items():
        if isinstance(m, str):
            continue
        try:
            cloudpickle.dumps(m)
        except (pickle.PicklingError, TypeError, AttributeError) as exc:
            raise ValueError(f"metric {name!r}: cannot be sent to the workers ({exc}); use a top-level function, a "
                             f"string metric such as 'max(cyl.pA)', or processes=1") from None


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
