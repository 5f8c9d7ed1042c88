"""The sweep engine: a parameter grid, one model loaded once per worker process, one row per point.

    rows = dcsim.sweep("models/test_rig_4q.yaml", None, {"acc.V0": ["1 L", "2 L"], "load.m": ["500 kg", "1 t"]})
    rows.to_csv("sweep.csv"); rows.plot("load.m", "E_loss_J", by="acc.V0")
"""
from __future__ import annotations

import itertools
import math
import os
import pickle
import sys
import time
from pathlib import Path

import numpy as np

from dcsim.api import Model
from dcsim.cycles.cycle import Cycle
from dcsim.foundations.parallel import WorkerDied, WorkerPool, default_workers, main_not_reimported
from dcsim.studies.compare.fuel import FuelConstants
from dcsim.studies.sweep.metrics import (check_picklable, default_metrics, metric_unit, needs_main,
                                         normalise_metrics, reduce_metric)
from dcsim.studies.sweep.result import SweepResult


def grid_points(grid: dict, mode: str) -> tuple[list[tuple], list[dict]]:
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


class PointRunner:
    """One model, loaded once, run at many parameter points (in a worker process or in this one)."""

    def __init__(self, spec: dict, model=None):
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
        errors = self._user_metrics(sol, row)
        row["error"] = "; ".join(errors) or None
        row["point_s"] = time.perf_counter() - t0
        row["_units"] = self.units(sol)
        return row

    def _user_metrics(self, sol, row: dict) -> list[str]:
        """Add the user metrics to the row; a metric that fails is NaN and one message."""
        errors = []
        for name, metric in self.metrics.items():
            try:
                value = reduce_metric(metric, sol) if isinstance(metric, str) else metric(sol)
                if isinstance(value, dict):
                    row.update({f"{name}.{k}": float(v) for k, v in value.items()})
                else:
                    row[name] = float(value)
            except Exception as exc:
                row[name] = math.nan
                errors.append(f"metric {name}: {type(exc).__name__}: {exc}")
        return errors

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
                    units[name] = metric_unit(metric, sol)
                except Exception:
                    pass
        return units


# a worker process's own runner, built once by the pool's initializer
_WORKER: dict = {}


def _worker_init(spec):
    _WORKER.clear()
    try:
        _WORKER["runner"] = PointRunner(spec)
    except Exception as exc:  # reported with every point of this worker
        _WORKER["error"] = f"{type(exc).__name__}: {exc}"


def _worker_run(task):
    index, point = task
    if "error" in _WORKER:
        return {"point": index, **point, "error": f"worker could not load the model: {_WORKER['error']}"}
    return _WORKER["runner"].run(index, point)


class Progress:
    """A tqdm bar when tqdm is installed, else one line on stderr; nothing when disabled."""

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
          defaults: bool = True, **simulate_kw) -> SweepResult:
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
    keys, points = grid_points(grid or {}, mode)
    metric_specs = normalise_metrics(metrics)
    local_model, model_path, system_name, base_overrides = _model_source(model, system, overrides, processes)
    if local_model is not None:
        processes = 1
    spec = {"model": model_path, "system": system_name,
            "overrides": base_overrides, "cycle": _cycle_for_workers(cycle, processes), "keys": keys,
            "metrics": metric_specs, "simulate_kw": simulate_kw, "defaults": defaults, "cwd": os.getcwd()}
    n_proc = default_workers(len(points)) if processes is None else max(1, int(processes))
    bar = Progress(len(points), progress)
    try:
        if n_proc == 1:
            rows = _run_here(spec, points, local_model, bar)
        else:
            check_picklable(metric_specs)
            rows = _run_pool(spec, points, n_proc, bar)
    finally:
        bar.close()
    rows.sort(key=lambda r: r["point"])
    units: dict = {}
    for r in rows:
        units.update(r.pop("_units", {}) or {})
    return SweepResult(rows, [k[0] for k in keys], units, {k[0]: k[1] for k in keys})


def _model_source(model, system, overrides, processes):
    """(model to run here or None, YAML path, system, overrides) of what the workers load."""
    if not isinstance(model, Model):
        return None, str(Path(model).resolve()), system, dict(overrides or {})
    if model.source.startswith("<") or not Path(model.source).exists():
        if processes not in (None, 1):
            raise ValueError("sweep: a Model built in Python cannot be loaded by worker processes; give a YAML "
                             "path or processes=1")
        return model, None, model.variant, {}
    return None, model.source, model.variant, {**model.overrides, **(overrides or {})}


def _cycle_for_workers(cycle, processes):
    """A cycle path as an absolute path; a Cycle that does not pickle replaced by its YAML path."""
    if isinstance(cycle, (str, Path)):
        return str(Path(cycle).resolve())
    if isinstance(cycle, Cycle) and processes != 1:
        try:
            pickle.dumps(cycle)
        except Exception:
            if cycle.source and Path(cycle.source).exists():
                return str(Path(cycle.source).resolve())
            raise ValueError("sweep: this Cycle does not pickle for worker processes; pass its YAML path") from None
    return cycle


def _run_here(spec, points, local_model, bar) -> list[dict]:
    runner = PointRunner(spec, model=local_model)
    rows = []
    try:
        for i, point in enumerate(points):
            rows.append(runner.run(i, point))
            bar.update(rows[-1])
    finally:
        if local_model is not None:
            runner.restore()  # the caller's model keeps its own parameters
    return rows


def _run_pool(spec, points, n_proc, bar) -> list[dict]:
    needed = needs_main(spec["metrics"])
    rows: list = [None] * len(points)

    def collect(i, result):
        if isinstance(result, WorkerDied):
            result = {"point": i, **points[i], "error": f"{result} (a script whose metric functions sweep() uses "
                      f"must call it under `if __name__ == '__main__':`, since each worker imports the script "
                      f"again to find them; or use processes=1)"}
        elif isinstance(result, Exception):
            result = {"point": i, **points[i], "error": f"{type(result).__name__}: {result}"}
        rows[i] = result
        bar.update(result)

    # __main__ stays hidden while the pool runs: the pool spawns its workers as tasks arrive, and none of them
    # should run the calling script again (unless a metric lives there)
    with main_not_reimported(needed), WorkerPool(n_proc, _worker_init, (spec,), main_needed=needed) as pool:
        pool.map(_worker_run, list(enumerate(points)), collect)
    return rows
