"""Exploring dcsim in Jupyter: the LS/DC comparison as an object, notebook plots of a Solution, parameter sweeps.

    import dcsim
    c = dcsim.compare()                          # the paper's comparison: excavator, 7 m lift, LS and DC
    c                                            # (in Jupyter) the table against the paper
    c.fig7(); c.sankey("ls"); c.plot_losses()    # matplotlib Figures, no file needed

    sol = dcsim.load_model("models/test_rig_4q.yaml").simulate()
    dcsim.plot_pressures(sol); dcsim.plot_flows(sol); dcsim.plot_powers(sol); dcsim.plot_sankey(sol)

    rows = dcsim.sweep("models/test_rig_4q.yaml", None, {"acc.V0": ["1 L", "2 L"], "load.m": ["500 kg", "1 t"]})
    rows.to_csv("sweep.csv"); rows.plot("load.m", "E_loss_J", by="acc.V0")

Every plot function returns a matplotlib Figure (Jupyter shows it once, as the cell's value) and writes a PNG
instead when given `path=`. Values in results are SI; tables and plots show display units (bar, L/min, kW, kJ).
"""
from __future__ import annotations

import contextlib
import html
import itertools
import math
import os
import pickle
import sys
import time
from pathlib import Path

import numpy as np

from dcsim.foundations.units import display_unit, to_display

__all__ = ["Comparison", "SweepResult", "compare", "plot_flows", "plot_motion", "plot_powers", "plot_pressures",
           "plot_sankey", "sweep"]


def _overrides(overrides: dict | None, kw: dict) -> dict:
    """Merge an overrides dict with keyword overrides, whose '__' stands for the dot: pump__V_max -> pump.V_max."""
    merged = dict(overrides or {})
    merged.update({k.replace("__", "."): v for k, v in kw.items()})
    return merged


# ------------------------------------------------------------------------------------------- the comparison
class Comparison:
    """The LS and the DC system of one machine on one cycle (the paper's Eq. 14/15 and Fig. 7).

    `c["V_S_DC_ml"]` reads the figures of `run_comparison` (keys as in comparison.json), `c.ls` / `c.dc` are the two
    Solutions, `c.table()` the text table, `c.fig7()`, `c.sankey(kind)`, `c.plot_losses()` Figures.
    """

    def __init__(self, data: dict):
        self.data = {k: v for k, v in data.items() if not k.startswith("_")}
        self.solutions = data.get("_sols", {})
        self._series = data.get("_series", {})

    def __getitem__(self, key):
        return self.data[key]

    def keys(self):
        return self.data.keys()

    @property
    def ls(self):
        return self.solutions["ls"]

    @property
    def dc(self):
        return self.solutions["dc"]

    def rows(self) -> list[tuple]:
        """(quantity, LS, DC, paper LS / DC) rows."""
        from dcsim.studies.compare.run import table_rows

        return table_rows(self.data)

    def table(self) -> str:
        from dcsim.studies.compare.run import format_table

        return format_table(self.data)

    def losses(self) -> dict:
        """{loss kind: {'ls': J, 'dc': J}} over the cycle, from the two energy ledgers."""
        by = self.data["losses_by_kind_J"]
        kinds = sorted(set(by["ls"]) | set(by["dc"]), key=lambda k: -(by["ls"].get(k, 0) + by["dc"].get(k, 0)))
        return {k: {s: by[s].get(k, 0.0) for s in ("ls", "dc")} for k in kinds}

    def _series_for(self, kind):
        if kind not in self._series:
            from dcsim.studies.compare.fuel import FuelConstants, fuel_figures

            self._series[kind] = fuel_figures(self.solutions[kind], FuelConstants(**self.data["fuel_constants"]))
        return self._series[kind]

    def fig7(self, path=None):
        """The paper's Fig. 7 (LS pressures, P and P_e of both systems) as a Figure, or written to `path`."""
        from dcsim.plots.fig7 import fig7

        name = getattr(self.dc.cycle, "name", "cycle")
        return fig7(self.ls, self._series_for("ls"), self._series_for("dc"), path, name)

    def sankey(self, kind: str = "dc", path=None):
        """The energy flow (Fig. 2) of one system, 'ls' or 'dc'."""
        if kind not in self.solutions:
            raise ValueError(f"sankey: kind must be 'ls' or 'dc', not {kind!r}")
        return plot_sankey(self.solutions[kind], path=path,
                           title=f"Energy flow, {kind.upper()} system: {self.solutions[kind].dae.name}")

    def plot_losses(self, path=None):
        """Loss energy by kind for both systems, side by side [kJ]."""
        import matplotlib.pyplot as plt

        from dcsim.plots import finish
        from dcsim.plots.sankey import pretty

        losses = self.losses()
        kinds = list(losses)
        x = np.arange(len(kinds))
        fig, ax = plt.subplots(figsize=(9, 4.2))
        for j, (kind, colour) in enumerate((("ls", "#d62728"), ("dc", "#1f77b4"))):
            values = [losses[k][kind] / 1e3 for k in kinds]
            bars = ax.bar(x + (j - 0.5) * 0.38, values, 0.38, label=f"{kind.upper()} (total "
                          f"{sum(values):.1f} kJ)", color=colour)
            ax.bar_label(bars, labels=[f"{v:.1f}" if v >= 0.05 else "" for v in values], fontsize=7, padding=2)
        ax.set_xticks(x, [pretty(k) for k in kinds], rotation=20, ha="right")
        ax.set_ylabel("loss energy over the cycle [kJ]")
        ax.set_title("Where the energy goes: losses by kind, LS against DC (energy ledgers)")
        ax.grid(True, axis="y", alpha=0.3)
        ax.legend()
        fig.tight_layout()
        return finish(fig, path)

    def to_json(self, path):
        from dcsim.io.results import write_json

        return write_json(path, self.data)

    def _repr_html_(self):
        def cell(v):
            return "" if v is None else f"{v:.3f}"

        body = "".join(
            f"<tr><td style='text-align:left'>{html.escape(name)}</td><td>{cell(a)}</td><td>{cell(b)}</td>"
            f"<td>{html.escape(paper)}</td></tr>" for name, a, b, paper in self.rows())
        d = self.data
        foot = (f"model {html.escape(str(d['model']))}, cycle {html.escape(str(d['cycle']))}; ledger closure LS "
                f"{d['closure_rel']['ls']:.1e}, DC {d['closure_rel']['dc']:.1e}; solver wall time LS "
                f"{d['solver']['ls']['wall_s']:.1f} s, DC {d['solver']['dc']['wall_s']:.1f} s")
        from dcsim.plots.sankey import pretty

        losses = self.losses()
        loss_rows = "".join(f"<tr><td style='text-align:left'>{html.escape(pretty(k))}</td><td>{e['ls'] / 1e3:.2f}</td>"
                            f"<td>{e['dc'] / 1e3:.2f}</td></tr>" for k, e in losses.items())
        totals = [sum(e[s] for e in losses.values()) / 1e3 for s in ("ls", "dc")]
        loss_rows += f"<tr><td style='text-align:left'><b>all losses</b></td><td><b>{totals[0]:.2f}</b></td>" \
                     f"<td><b>{totals[1]:.2f}</b></td></tr>"
        return (f"<div><b>LS against DC</b> ({html.escape(d['paper']['source'])})<table><thead><tr><th>quantity</th>"
                f"<th>LS</th><th>DC</th><th>paper (LS / DC)</th></tr></thead><tbody>{body}</tbody></table>"
                f"<b>Losses by kind over the cycle [kJ]</b> (energy ledgers; they differ from Eq. 14 by the change "
                f"of stored energy)<table><thead><tr><th>kind</th><th>LS</th><th>DC</th></tr></thead>"
                f"<tbody>{loss_rows}</tbody></table><small>{foot}</small></div>")

    def __repr__(self):
        return f"<Comparison\n{self.table()}\n>"


def compare(model="models/excavator.yaml", cycle="cycles/lift_7m.yaml", out=None, progress=None,
            overrides: dict | None = None, **kw) -> Comparison:
    """Run the LS and the DC system of a machine on one cycle; returns a Comparison.

    overrides: {'comp.param': value} for both systems, or 'ls:comp.param' / 'dc:comp.param' for one of them;
    keyword overrides write the dot as '__' (ls_pump__dp_margin='25 bar' is 'ls_pump.dp_margin').
    out: a folder to also write what `dcsim compare` writes (comparison.json, fig7.png, ls/, dc/); None writes
    nothing. progress: a callback progress(t, t_end), as Model.simulate takes.
    """
    from dcsim.studies.compare.run import run_comparison

    return Comparison(run_comparison(model, cycle, out, progress, _overrides(overrides, kw)))


def size(model, cycle=None, out=None, weights=None, progress=None, system=None):
    """Size the low-pressure source of a model (a Model or a YAML path; a machine file sizes its DC system) on
    one cycle or a list of cycles; returns a SizingResult: the report dict of sizing.json, printable, with
    plot_pareto() and plot_lp_pressure() Figures and an HTML table in Jupyter. out: also write what `dcsim size`
    writes; progress: print (or any callable taking a line) to follow the stages."""
    from dcsim.studies.sizing.workflow import size as _size
    from dcsim.api import Model

    if not isinstance(model, Model):
        model = Model.load(model, system=system)
    return _size(model, cycle, out, weights, progress)


# ------------------------------------------------------------------------------------- Solution plots
def plot_pressures(sol, names=None, path=None, title="Pressures"):
    """Pressures over time [bar]; default: every pressure that is a state (chambers, lines, accumulator).

    Curves that coincide (a chamber and the short hose to it) are drawn once and named together."""
    from dcsim.plots.standard import plot_pressures as _plot

    return _plot(sol, path, names, title)


def plot_flows(sol, names=None, path=None, title="Flows (positive into the named component's port)"):
    """Flows over time [L/min]; default: every port flow that changes (repeats merged)."""
    from dcsim.plots.standard import plot_flows as _plot

    return _plot(sol, path, names, title)


def plot_motion(sol, names=None, path=None, title="Positions and references"):
    """Positions and position references over time [m]."""
    from dcsim.plots.standard import plot_motion as _plot

    return _plot(sol, path, names, title)


def plot_powers(sol, path=None, title=None):
    """Power over time [kW]: what enters (shaft, sources) and leaves (rod work) above, the loss power by kind
    (stacked, from the energy ledger's power terms) below."""
    import matplotlib.pyplot as plt

    from dcsim.plots import finish
    from dcsim.plots.sankey import pretty

    groups: dict[tuple, np.ndarray] = {}
    for pt in sol.dae.powers:
        if pt.name in sol:
            key = (pt.role, pt.label)
            groups[key] = groups.get(key, 0.0) + sol[pt.name]
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(9, 6.2), sharex=True)
    for (role, label), p in groups.items():
        if role in ("in", "out") and np.max(np.abs(p)) > 0:
            top.plot(sol.t, p / 1e3, label=f"{pretty(label)}, {'in' if role == 'in' else 'out'}")
    top.axhline(0.0, color="k", lw=0.6)
    top.set_ylabel("power [kW]")
    top.set_title(title or f"{sol.dae.name}: power in and out (negative: energy flows back)")
    losses = sorted(((label, p) for (role, label), p in groups.items() if role == "loss"),
                    key=lambda lp: -float(np.trapezoid(lp[1], sol.t)))
    if losses:
        bottom.stackplot(sol.t, *[np.maximum(p, 0.0) / 1e3 for _, p in losses],
                         labels=[f"{pretty(k)} ({np.trapezoid(p, sol.t) / 1e3:.2f} kJ)" for k, p in losses], alpha=0.85)
    bottom.set_ylabel("loss power [kW]")
    bottom.set_xlabel("time [s]")
    bottom.set_title("Loss power by kind (stacked; energy over the run in the legend)")
    for ax in (top, bottom):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    fig.tight_layout()
    return finish(fig, path)


def plot_sankey(sol, path=None, title=None):
    """The energy flow of the run (the paper's Fig. 2) from its ledger."""
    from dcsim.plots.sankey import sankey_plot

    return sankey_plot(sol.ledger(), path, title=title or f"Energy flow: {sol.dae.name}")


# --------------------------------------------------------------------------------------------- sweeps
_REDUCTIONS = {
    "max": np.max, "min": np.min, "mean": np.mean, "ptp": np.ptp, "absmax": lambda v: np.max(np.abs(v)),
    "rms": lambda v: np.sqrt(np.mean(np.square(v))), "final": lambda v: v[-1], "initial": lambda v: v[0],
}


def _reduce_metric(spec: str, sol) -> float:
    """'max:cyl.pA' -> max over the run of cyl.pA (SI); 'integral:name' integrates over time."""
    how, _, name = spec.partition(":")
    if how == "integral":
        return float(np.trapezoid(sol[name], sol.t))
    return float(_REDUCTIONS[how](sol[name]))


def _metric_unit(spec: str, sol) -> str:
    how, _, name = spec.partition(":")
    unit = sol.unit(name)
    return {"W": "J", "m3/s": "m3", "m/s": "m", "N": "N*s"}.get(unit, f"({unit})*s") if how == "integral" else unit


def _normalise_metrics(metrics) -> dict:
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
            if not sep or not var or (how not in _REDUCTIONS and how != "integral"):
                raise ValueError(f"metric {name!r}: a string metric reads 'reduction:variable' with reduction one of "
                                 f"{', '.join([*_REDUCTIONS, 'integral'])}, e.g. 'max:cyl.pA'")
        elif not callable(m):
            raise ValueError(f"metric {name!r}: expected a function f(sol) -> float or a string like 'max:cyl.pA'")
    return items


def _check_picklable(metrics: dict):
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


def _grid_points(grid: dict, mode: str) -> tuple[list[tuple], list[dict]]:
    """([(column, (names...))], [ {column: value} ]) for the full-factorial ('product') or zipped grid."""
    if not grid:
        raise ValueError("sweep: the grid is empty; give {'comp.param': [values, ...]}")
    keys, values = [], []
    for key, vals in grid.items():
        names = (key,) if isinstance(key, str) else tuple(key)
        if not names or not all(isinstance(n, str) for n in names):
            raise ValueError(f"sweep: grid key {key!r}: expected 'comp.param' or a tuple of them (set together)")
        vals = list(vals) if isinstance(vals, (list, tuple, np.ndarray, range)) else [vals]
        if not vals:
            raise ValueError(f"sweep: grid {names[0]}: no values")
        keys.append((names[0], names))
        values.append(vals)
    if mode == "product":
        combos = itertools.product(*values)
    elif mode == "zip":
        lengths = {len(v) for v in values}
        if len(lengths) != 1:
            raise ValueError(f"sweep(mode='zip'): every parameter needs as many values; got "
                             + ", ".join(f"{k[0]}: {len(v)}" for k, v in zip(keys, values)))
        combos = zip(*values)
    else:
        raise ValueError(f"sweep: mode must be 'product' or 'zip', not {mode!r}")
    return keys, [dict(zip((k[0] for k in keys), combo)) for combo in combos]


class _Runner:
    """One model, loaded once, run at many parameter points (in a worker process or in this one)."""

    def __init__(self, spec: dict, model=None):
        from dcsim.api import Model

        if spec.get("cwd"):
            os.chdir(spec["cwd"])
        if model is None:
            # fluid.* changes the YAML's fluid defaults at load; everything else (parameters and options, nested
            # paths too) is set as Model.set set it in the caller's model
            over = spec.get("overrides") or {}
            model = Model.load(spec["model"], {k: v for k, v in over.items() if k.startswith("fluid.")},
                               system=spec.get("system"))
            for key, value in over.items():
                if not key.startswith("fluid."):
                    model.set(key, value)
        self.model = model
        self.cycle = self.model.resolve_cycle(spec.get("cycle"))
        self.keys = dict(spec["keys"])  # column -> names set together
        self.sim_kw = spec.get("simulate_kw") or {}
        self.metrics = spec.get("metrics") or {}
        self.defaults = spec.get("defaults", True)
        self.base: dict = {}
        self.constants = None
        if self.model.machine is not None:
            from dcsim.studies.compare.fuel import FuelConstants

            self.constants = FuelConstants.from_mapping(self.model.data.get("fuel"))

    def _current(self, name):
        comp_path, _, param = name.rpartition(".")
        comp = self.model.system[comp_path]
        return comp.values[param] if param in comp.params else comp.option_values.get(param)

    def restore(self):
        for name, value in self.base.items():
            self.model.set(name, value)

    def run(self, index: int, point: dict) -> dict:
        row: dict = {"point": index}
        errors = []
        t0 = time.perf_counter()
        try:
            for column, value in point.items():
                for name in self.keys[column]:
                    if name not in self.base:
                        self.base[name] = self._current(name)
                    self.model.set(name, value)
                    row[column] = self._current(self.keys[column][0])
            sol = self.model.simulate(self.cycle, **self.sim_kw)
        except Exception as exc:  # one point's failure is that row's message, not the sweep's end
            for column, value in point.items():
                row.setdefault(column, value)
            message = f"{type(exc).__name__}: {exc}"
            partial = getattr(exc, "partial", None)
            if partial is not None:
                message += f" (reached t = {partial.t[-1]:.4g} s)"
            row["error"] = message
            row["point_s"] = time.perf_counter() - t0
            return row
        if self.defaults:
            row.update(default_metrics(sol, self.constants))
        for name, metric in self.metrics.items():
            try:
                value = _reduce_metric(metric, sol) if isinstance(metric, str) else metric(sol)
                if isinstance(value, dict):
                    row.update({f"{name}.{k}": float(v) for k, v in value.items()})
                else:
                    row[name] = float(value)
            except Exception as exc:
                row[name] = math.nan
                errors.append(f"metric {name}: {type(exc).__name__}: {exc}")
        row["error"] = "; ".join(errors) or None
        row["point_s"] = time.perf_counter() - t0
        row["_units"] = self.units(sol)
        return row

    def units(self, sol) -> dict:
        """SI units of the parameter columns and the string metrics (the others carry theirs in the name)."""
        units = {}
        for column, names in self.keys.items():
            comp_path, _, param = names[0].rpartition(".")
            comp = self.model.system[comp_path]
            if param in comp.params:
                units[column] = comp.params[param].unit
        for name, metric in self.metrics.items():
            if isinstance(metric, str):
                try:
                    units[name] = _metric_unit(metric, sol)
                except Exception:
                    pass
        return units


def default_metrics(sol, constants=None) -> dict:
    """The energy balance of a run (J), losses by kind, closure, solver figures; V_S [ml] (Eq. 15) and the peak
    efficiency P_e / P for a machine (constants given)."""
    led = sol.ledger()
    row = {"E_in_J": led["in_total"], "E_out_J": led["out_total"], "E_loss_J": led["loss_total"],
           "E_stored_J": led["stored"]}
    row.update({f"loss_{k}_J": v for k, v in led["losses"].items()})
    row["closure_rel"] = led["closure_rel"]
    if constants is not None:
        from dcsim.studies.compare.fuel import fuel_figures

        fig = fuel_figures(sol, constants)
        row.update({"V_S_ml": fig["V_S_ml"], "eta_max": fig["eta_max"]})
    row.update({"wall_s": float(sol.solver["wall_s"]), "steps": int(sol.solver["steps"])})
    return row


_WORKER: dict = {}


def _worker_init(spec):
    _WORKER.clear()
    try:
        _WORKER["runner"] = _Runner(spec)
    except Exception as exc:  # reported with every point of this worker
        _WORKER["error"] = f"{type(exc).__name__}: {exc}"


def _worker_run(index, point):
    if "error" in _WORKER:
        return {"point": index, **point, "error": f"worker could not load the model: {_WORKER['error']}"}
    return _WORKER["runner"].run(index, point)


class _Progress:
    def __init__(self, n: int, enabled: bool):
        self.n, self.done, self.failed, self.t0 = n, 0, 0, time.perf_counter()
        self.enabled, self.bar = enabled, None
        if enabled:
            try:
                from tqdm import tqdm

                self.bar = tqdm(total=n, desc="sweep", unit="point", file=sys.stderr)
            except ImportError:
                self.bar = None

    def update(self, row):
        self.done += 1
        self.failed += bool(row.get("error"))
        if not self.enabled:
            return
        if self.bar is not None:
            self.bar.update(1)
            self.bar.set_postfix(failed=self.failed)
            return
        sys.stderr.write(f"\r  sweep: {self.done}/{self.n} points, {self.failed} failed, "
                         f"{time.perf_counter() - self.t0:.1f} s")
        if self.done == self.n:
            sys.stderr.write("\n")
        sys.stderr.flush()

    def close(self):
        if self.bar is not None:
            self.bar.close()


def sweep(model, cycle=None, grid: dict | None = None, metrics=None, processes: int | None = None,
          progress: bool = True, mode: str = "product", system: str | None = None, overrides: dict | None = None,
          defaults: bool = True, **simulate_kw) -> "SweepResult":
    """Simulate a model at every point of a parameter grid, each point in a worker process; returns the rows.

    model: a model YAML path (or a Model loaded from one: its path, system and the parameters set on it are used).
    cycle: a cycle path or Cycle (None: the model's run.cycle). grid: {'comp.param': [values]} with SI numbers or
    unit strings ('80 cm3/rev'); a tuple key sets several parameters to each value (both boom pumps, say).
    mode: 'product' (full factorial) or 'zip' (the i-th values together).
    metrics: added to the defaults (energy in/out/losses by kind [J], closure, V_S [ml] for a machine, wall time):
    functions f(sol) -> float (or a dict of floats), top-level in an importable module, or strings
    'reduction:variable' with reduction max, min, mean, ptp, absmax, rms, final, initial or integral.
    processes: worker processes (default: one per point up to the CPU count); 1 runs here, in this process.
    Each worker loads the model once and changes parameters with Model.set, so nothing is rebuilt between points
    (except for a structural parameter, which Model.set rebuilds by itself).
    simulate_kw: passed to Model.simulate (t_end, dt, steady_start, rtol, ...).
    A point that fails keeps its row with the message in 'error' and NaN metrics; the sweep goes on.
    """
    from dcsim.api import Model
    from dcsim.cycles.cycle import Cycle

    keys, points = _grid_points(grid or {}, mode)
    metric_specs = _normalise_metrics(metrics)
    local_model = None
    if isinstance(model, Model):
        if model.source.startswith("<") or not Path(model.source).exists():
            local_model = model
            if processes not in (None, 1):
                raise ValueError("sweep: a Model built in Python cannot be loaded by worker processes; give a YAML "
                                 "path or processes=1")
            processes = 1
            model_path, system_name, base_overrides = None, model.variant, {}
        else:
            model_path, system_name = model.source, model.variant
            base_overrides = {**dict(model._overrides), **(overrides or {})}
    else:
        model_path, system_name, base_overrides = str(Path(model).resolve()), system, dict(overrides or {})
    if isinstance(cycle, (str, Path)):
        cycle = str(Path(cycle).resolve())
    elif isinstance(cycle, Cycle) and processes != 1:
        try:
            pickle.dumps(cycle)
        except Exception:
            if cycle.source and Path(cycle.source).exists():
                cycle = str(Path(cycle.source).resolve())
            else:
                raise ValueError("sweep: this Cycle does not pickle for worker processes; pass its YAML path") from None
    spec = {"model": model_path, "system": system_name,
            "overrides": base_overrides, "cycle": cycle, "keys": keys, "metrics": metric_specs,
            "simulate_kw": simulate_kw, "defaults": defaults, "cwd": os.getcwd()}
    n_proc = min(len(points), os.cpu_count() or 1) if processes is None else max(1, int(processes))
    bar = _Progress(len(points), progress)
    rows: list[dict] = []
    try:
        if n_proc == 1:
            runner = _Runner(spec, model=local_model)
            try:
                for i, point in enumerate(points):
                    rows.append(runner.run(i, point))
                    bar.update(rows[-1])
            finally:
                runner.restore() if local_model is not None else None
        else:
            _check_picklable(metric_specs)
            rows = _run_pool(spec, points, n_proc, bar)
    finally:
        bar.close()
    rows.sort(key=lambda r: r["point"])
    units: dict = {}
    for r in rows:
        units.update(r.pop("_units", {}) or {})
    return SweepResult(rows, [k[0] for k in keys], units, {k[0]: k[1] for k in keys})


@contextlib.contextmanager
def _main_not_reimported(metrics: dict):
    """Keep spawned workers from re-running the main script, unless a metric function lives there.

    A spawned child imports the parent's __main__ (by path or module name) before it unpickles anything. Only a
    metric defined in __main__ needs that; otherwise re-running it costs time and breaks scripts that call sweep()
    without an `if __name__ == '__main__':` guard, code run from stdin, and the like. While the pool starts its
    workers, __main__ is shown without __file__ and __spec__, which is how a child decides not to import it."""
    main = sys.modules.get("__main__")
    needed = any(getattr(m, "__module__", None) == "__main__" for m in metrics.values() if not isinstance(m, str))
    if main is None or needed:
        yield
        return
    saved = {k: main.__dict__[k] for k in ("__file__", "__spec__") if k in main.__dict__}
    main.__dict__.pop("__file__", None)
    main.__dict__["__spec__"] = None
    try:
        yield
    finally:
        main.__dict__.pop("__spec__", None)
        main.__dict__.update(saved)


def _run_pool(spec, points, n_proc, bar) -> list[dict]:
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool

    # spawn: a fresh interpreter per worker (CasADi objects do not pickle, and fork would copy the parent's
    # threads and CasADi state); each worker loads the model once in the initializer
    ctx = multiprocessing.get_context("spawn")
    rows = []
    with _main_not_reimported(spec["metrics"]), ProcessPoolExecutor(
            max_workers=n_proc, mp_context=ctx, initializer=_worker_init, initargs=(spec,)) as pool:
        futures = {pool.submit(_worker_run, i, p): (i, p) for i, p in enumerate(points)}
        for fut in as_completed(futures):
            i, p = futures[fut]
            try:
                row = fut.result()
            except BrokenProcessPool as exc:
                row = {"point": i, **p, "error": f"worker process died: {exc} (a script whose metric functions "
                       f"sweep() uses must call it under `if __name__ == '__main__':`, since each worker imports "
                       f"the script again to find them; or use processes=1)"}
            except Exception as exc:
                row = {"point": i, **p, "error": f"{type(exc).__name__}: {exc}"}
            rows.append(row)
            bar.update(row)
    return rows


class SweepResult(list):
    """The rows of a sweep (a list of dicts, one per point, in grid order), with a table view and CSV.

    Each row: 'point', the parameter columns (SI values as the model used them), the metrics, 'error' (None or
    the message) and 'point_s' (wall time of the point). `units` holds the SI unit of the parameter columns and
    string metrics; metric names end in their unit (_J, _ml, _s)."""

    def __init__(self, rows, params, units, linked=None):
        super().__init__(rows)
        self.params = list(params)
        self.units = dict(units)
        self.linked = dict(linked or {})

    @property
    def columns(self) -> list[str]:
        cols = ["point", *self.params]
        for r in self:
            cols += [k for k in r if k not in cols and k not in ("error", "point_s")]
        return cols + ["point_s", "error"]

    @property
    def errors(self) -> list[dict]:
        """The rows whose point failed."""
        return [r for r in self if r.get("error")]

    def column(self, name) -> np.ndarray:
        """One column over all points (NaN where a point has no value)."""
        return np.array([_as_float(r.get(name)) for r in self])

    def _display(self, name, value):
        """(header, shown value) in display units: parameters and string metrics by their unit, _J in kJ."""
        if name in self.units:
            unit = self.units[name]
            du = display_unit(unit)
            if isinstance(value, (int, float)) and not isinstance(value, bool) and du != unit:
                value = float(to_display(np.asarray(value, dtype=float), unit)[0])
            return f"{name} [{du}]", value
        if name.endswith("_J"):
            return f"{name[:-2]} [kJ]", value / 1e3 if isinstance(value, (int, float)) else value
        return name, value

    def to_csv(self, path, display_units: bool = True):
        """One line per point; headers carry the display units ('acc.V0 [L]', 'E_loss [kJ]') unless
        display_units=False (SI values, the row keys as headers)."""
        import csv

        cols = self.columns
        heads = [self._display(c, 0.0)[0] if display_units else c for c in cols]
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(heads)
            for r in self:
                w.writerow([_csv_value(self._display(c, r[c])[1] if display_units else r[c]) if r.get(c) is not None
                            else "" for c in cols])
        return path

    def plot(self, x: str, y: str, by: str | None = None, path=None, ax=None):
        """y against parameter x, one line per value of parameter `by`, in display units; failed points left out."""
        import matplotlib.pyplot as plt

        from dcsim.plots import finish

        own = ax is None
        if own:
            fig, ax = plt.subplots(figsize=(6.5, 4))
        else:
            fig = ax.figure
        groups: dict = {}
        for r in self:
            if r.get("error") or not isinstance(r.get(y), (int, float)):
                continue
            groups.setdefault(r.get(by) if by else None, []).append((self._display(x, r[x])[1],
                                                                    self._display(y, r[y])[1]))
        for g, pts in groups.items():
            pts.sort()
            label = None if by is None else f"{self._display(by, g)[0]} = {self._display(by, g)[1]:.4g}"
            ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", label=label)
        ax.set_xlabel(self._display(x, 0.0)[0])
        ax.set_ylabel(self._display(y, 0.0)[0])
        ax.grid(True, alpha=0.3)
        if by is not None:
            ax.legend(fontsize=8)
        if own:
            fig.tight_layout()
            return finish(fig, path)
        return fig

    def _repr_html_(self):
        cols = self.columns
        def head(c):
            text = self._display(c, 0.0)[0]
            n = len(self.linked.get(c, ()))
            return text + (f" (and {n - 1} set with it)" if n > 1 else "")

        heads = "".join(f"<th>{html.escape(head(c))}</th>" for c in cols)

        def fmt(c, v):
            if v is None:
                return ""
            if isinstance(v, float):
                return "nan" if math.isnan(v) else f"{v:.4g}"
            return html.escape(str(v))

        body = "".join("<tr>" + "".join(f"<td>{fmt(c, self._display(c, r[c])[1] if c in r else None)}</td>"
                                        for c in cols) + "</tr>" for r in self)
        failed = len(self.errors)
        return (f"<div><b>sweep</b>: {len(self)} points, {failed} failed<table><thead><tr>{heads}</tr></thead>"
                f"<tbody>{body}</tbody></table></div>")

    def __repr__(self):
        return f"<SweepResult {len(self)} points over {', '.join(self.params)}, {len(self.errors)} failed>"


def _csv_value(v):
    return f"{v:.10g}" if isinstance(v, float) else v


def _as_float(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan
