"""A sweep spec (YAML): what to vary, how to sample it, what to measure. Read and checked whole before any run.

    model: ../models/test_rig_dc.yaml          # paths relative to the spec file
    system: dc                                  # machine files only
    cycles: [../cycles/test_rig_sine.yaml]      # default: the model's run.cycle
    t_end: 2 s                                  # optional: the first seconds of every cycle
    parameters:
      load.m: {values: [800 kg, 1500 kg]}                          # values with units
      pump_size: {range: [24 cm3/rev, 36 cm3/rev], count: 3,       # a range with a count (grid) ...
                  set: [pump.V_max, ctrl.V_max]}                   # ... set on several parameters together
      lp.p: {distribution: normal, mean: 20 bar, std: 1 bar}       # lhs / random only
    method: grid                                # grid (full factorial), lhs or random
    samples: 20                                 # lhs / random
    seed: 1
    metrics: [E_loss_J, p_max_bar, {p_A_peak_bar: max(cyl.pA) / 1e5}]
    tolerances: {rtol: 1e-6, atol: 1e-6}
    low_pressure: lp.A.p                        # optional: the variable p_lp_min_bar reads
    batch: 2                                    # optional: points per dask task
    plot: {color: E_loss_J}                     # the metric that colours the design-space plot

Every mistake is one line `FILE: key: what was expected`; all of them are reported together.
"""
from __future__ import annotations

import hashlib
import json
import math
import re
import statistics
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dcsim.foundations.units import UnitError, factor, offset_aware_to_si
from dcsim.foundations.yamlfile import load_yaml
from dcsim.studies.sweep.metrics import check_metric_string

TOP_KEYS = ("model", "system", "cycles", "t_end", "parameters", "method", "samples", "seed", "metrics",
            "tolerances", "low_pressure", "batch", "plot")
METHODS = ("grid", "lhs", "random")
DISTRIBUTIONS = {"uniform": ("low", "high"), "normal": ("mean", "std"), "lognormal": ("median", "sigma")}
_QUANTITY = re.compile(r"\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*")


MAX_POINTS = 100_000  # simulations of one sweep: at about 1 s of CPU each, a day on two cores


class SpecError(ValueError):
    """A sweep spec with mistakes: one line per mistake, each naming the file and the key."""


@dataclass
class Parameter:
    column: str  # as the spec names it
    names: tuple  # the model parameters set to its value
    kind: str  # values | range | distribution
    unit: str = ""  # the unit the spec writes it in ('' for bare SI numbers or option values)
    values: list = field(default_factory=list)  # values: in `unit`; range: [low, high]
    count: int = 0
    distribution: str = ""
    args: tuple = ()  # distribution parameters in `unit` (sigma of lognormal: dimensionless)


@dataclass
class Spec:
    path: Path | None
    raw: dict
    model: str
    system: str | None
    cycles: list  # absolute paths, or [None] for the model's run.cycle
    parameters: list
    method: str
    samples: int
    seed: int
    metrics: dict  # name -> metric string
    simulate_kw: dict
    low_pressure: str | None
    batch: int | None
    color: str | None

    @property
    def digest(self) -> str:
        """A fingerprint of what decides the rows (a rerun into the same folder must be the same sweep)."""
        text = json.dumps({k: v for k, v in self.raw.items() if k not in ("batch", "plot")}, sort_keys=True,
                          default=str)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def design(self) -> list[dict]:
        """The points: {column: value in the spec's unit (or an option value)}, in a fixed order."""
        if self.method == "grid":
            axes = [p.values if p.kind == "values" else list(np.linspace(*p.values, p.count))
                    for p in self.parameters]
            grid = np.array(np.meshgrid(*[np.arange(len(a)) for a in axes], indexing="ij")).reshape(len(axes), -1).T
            return [{p.column: _plain(axes[j][i]) for j, (p, i) in enumerate(zip(self.parameters, idx))}
                    for idx in grid]
        rng = np.random.default_rng(self.seed)
        n, columns = self.samples, {}
        for p in self.parameters:
            if self.method == "lhs":  # one sample in each of n equal-probability strata, strata shuffled
                u = (rng.permutation(n) + rng.random(n)) / n
            else:
                u = rng.random(n)
            columns[p.column] = [_plain(v) for v in _from_unit_interval(p, np.clip(u, 1e-12, 1 - 1e-12))]
        return [{c: columns[c][i] for c in columns} for i in range(n)]

    def to_si(self, param: Parameter, value, si_unit: str):
        """A design value in the model's SI unit (option values unchanged)."""
        if not isinstance(value, (int, float)) or not param.unit:
            return value
        return offset_aware_to_si(float(value), param.unit, si_unit)


def _plain(v):
    return v.item() if isinstance(v, np.generic) else v


def _from_unit_interval(p: Parameter, u: np.ndarray) -> list:
    """Map probabilities u to values: the inverse CDF of the distribution, a uniform range or a choice of values."""
    if p.kind == "values":
        return [p.values[int(k)] for k in np.minimum((u * len(p.values)).astype(int), len(p.values) - 1)]
    if p.kind == "range":
        low, high = p.values
        return list(low + u * (high - low))
    a, b = p.args
    if p.distribution == "uniform":
        return list(a + u * (b - a))
    if p.distribution == "normal":
        dist = statistics.NormalDist(a, b)
        return [dist.inv_cdf(float(x)) for x in u]
    dist = statistics.NormalDist(0.0, b)  # lognormal: median a, log standard deviation b
    return [a * float(np.exp(dist.inv_cdf(float(x)))) for x in u]


def split_quantity(value) -> tuple[float, str]:
    """'28 cm3/rev' -> (28.0, 'cm3/rev'); 3 -> (3.0, ''); raises ValueError."""
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise ValueError(f"expected a number or a quantity such as '28 cm3/rev', got {value!r}")
    if isinstance(value, (int, float)):
        return float(value), ""
    m = _QUANTITY.fullmatch(value)
    if not m:
        raise ValueError(f"cannot read {value!r} as a number with a unit")
    return float(m.group(1)), m.group(2)


def _same_unit(items: list, where: str, errors: list) -> tuple[list, str]:
    """Numbers of a list of quantities in the unit of the first one."""
    parsed = []
    for item in items:
        try:
            parsed.append(split_quantity(item))
        except ValueError as exc:
            errors.append(f"{where}: {exc}")
            return [], ""
    unit = parsed[0][1] if parsed else ""
    out = []
    for number, u in parsed:
        try:
            out.append(number if u == unit else number * factor(u or "1", unit or "1"))
        except UnitError as exc:
            errors.append(f"{where}: {exc} (every value of a parameter in units of one dimension)")
    return out, unit


def _parameter(column: str, entry, method: str, where: str, errors: list) -> Parameter | None:
    if not isinstance(entry, dict):
        errors.append(f"{where}: expected a mapping {{values: [...]}}, {{range: [low, high], count: N}} or "
                      f"{{distribution: normal, mean: ..., std: ...}}")
        return None
    names = entry.get("set", [column])
    names = [names] if isinstance(names, str) else names
    if not isinstance(names, list) or not names or not all(isinstance(n, str) and "." in n for n in names):
        errors.append(f"{where}.set: expected a list of 'component.parameter' names")
        return None
    kinds = [k for k in ("values", "range", "distribution") if k in entry]
    known = {"set", "values", "range", "count", "distribution", *sum(DISTRIBUTIONS.values(), ())}
    for key in entry:
        if key not in known:
            errors.append(f"{where}.{key}: unknown key; valid: set, values, range, count, distribution")
    if len(kinds) != 1:
        errors.append(f"{where}: give exactly one of values, range or distribution")
        return None
    p = Parameter(column, tuple(names), kinds[0])
    if p.kind == "values":
        vals = entry["values"]
        if not isinstance(vals, list) or not vals:
            errors.append(f"{where}.values: expected a non-empty list")
            return None
        if all(isinstance(v, str) and not _QUANTITY.fullmatch(v) for v in vals):
            p.values = list(vals)  # option values (e.g. first_order), taken as they are
        else:
            p.values, p.unit = _same_unit(vals, f"{where}.values", errors)
    elif p.kind == "range":
        rng = entry["range"]
        if not isinstance(rng, list) or len(rng) != 2:
            errors.append(f"{where}.range: expected [low, high]")
            return None
        p.values, p.unit = _same_unit(rng, f"{where}.range", errors)
        if method == "grid":
            count = entry.get("count")
            if not isinstance(count, int) or isinstance(count, bool) or count < 1:
                errors.append(f"{where}.count: a range on a grid needs a whole number of points >= 1")
                return None
            p.count = count
        elif "count" in entry and method in METHODS:  # an unknown method is its own error, not this one
            errors.append(f"{where}.count: only for method grid (lhs and random sample the range uniformly)")
    else:
        p.distribution = entry["distribution"]
        if method == "grid":
            errors.append(f"{where}.distribution: needs method lhs or random (a grid takes values or a range)")
            return None
        if p.distribution not in DISTRIBUTIONS:
            errors.append(f"{where}.distribution: {p.distribution!r} is not one of {', '.join(DISTRIBUTIONS)}")
            return None
        keys = DISTRIBUTIONS[p.distribution]
        missing = [k for k in keys if k not in entry]
        if missing:
            errors.append(f"{where}: a {p.distribution} distribution needs {' and '.join(keys)}")
            return None
        if p.distribution == "lognormal":
            nums, p.unit = _same_unit([entry["median"]], f"{where}.median", errors)
            sigma = entry["sigma"]
            if isinstance(sigma, bool) or not isinstance(sigma, (int, float)):
                errors.append(f"{where}.sigma: expected the standard deviation of the log, a plain number")
                return None
            p.args = (nums[0] if nums else 1.0, float(sigma))
        else:
            p.values, p.unit = _same_unit([entry[k] for k in keys], where, errors)
            p.args = tuple(p.values)
            p.values = []
        if p.distribution != "uniform" and len(p.args) == 2 and p.args[1] <= 0:
            errors.append(f"{where}: the spread ({keys[1]}) must be positive")
    return p


def _metrics(raw, where: str, errors: list) -> dict:
    items = raw.items() if isinstance(raw, dict) else None
    if items is None:
        if not isinstance(raw, list) or not raw:
            errors.append(f"{where}: expected a list of metric names or {{name: expression}} entries")
            return {}
        pairs = []
        for item in raw:
            if isinstance(item, str):
                pairs.append((item, item))
            elif isinstance(item, dict) and len(item) == 1:
                pairs.extend(item.items())
            else:
                errors.append(f"{where}: {item!r}: expected a name or a one-entry mapping name: expression")
        items = pairs
    out = {}
    for name, text in items:
        if not isinstance(text, str):
            errors.append(f"{where}.{name}: expected a metric name or an expression string")
            continue
        try:
            check_metric_string(name, text)
        except ValueError as exc:
            errors.append(f"{where}.{name}: {exc}")
            continue
        out[str(name)] = text
    return out


def load_spec(source) -> Spec:
    """Read and check a sweep spec (a YAML path or a dict; a dict's paths are relative to the working folder)."""
    if isinstance(source, dict):
        raw, path, base, label = dict(source), None, Path.cwd(), "sweep spec"
    else:
        path = Path(source)
        raw = load_yaml(path, SpecError)
        base, label = path.resolve().parent, str(path)
    errors: list[str] = []
    for key in raw:
        if key not in TOP_KEYS:
            errors.append(f"{key}: unknown key; valid: {', '.join(TOP_KEYS)}")
    model = raw.get("model")
    if not isinstance(model, str):
        errors.append("model: expected the path of a model YAML")
    elif not (base / model).is_file():
        errors.append(f"model: {model}: file not found (paths are relative to the spec file)")
    cycles = raw.get("cycles", [None])
    if not isinstance(cycles, list) or not cycles:
        errors.append("cycles: expected a list of cycle YAML paths")
        cycles = []
    resolved = []
    for i, c in enumerate(cycles):
        if c is not None and not (base / str(c)).is_file():
            errors.append(f"cycles[{i}]: {c}: file not found")
        resolved.append(None if c is None else str((base / str(c)).resolve()))
    method = raw.get("method", "grid")
    if method not in METHODS:
        errors.append(f"method: {method!r} is not one of {', '.join(METHODS)}")
    samples = raw.get("samples", 0)
    if method in ("lhs", "random") and (not isinstance(samples, int) or isinstance(samples, bool) or samples < 1):
        errors.append(f"samples: method {method} needs a whole number of samples >= 1")
    elif method == "grid" and "samples" in raw:
        errors.append("samples: only for methods lhs and random (a grid's size follows from its parameters)")
    seed = raw.get("seed", 0)
    if not isinstance(seed, int) or isinstance(seed, bool):
        errors.append("seed: expected a whole number")
    params_raw = raw.get("parameters")
    parameters = []
    if not isinstance(params_raw, dict) or not params_raw:
        errors.append("parameters: expected a mapping of parameters to vary (name: {values: [...]})")
    else:
        for column, entry in params_raw.items():
            p = _parameter(str(column), entry, method, f"parameters.{column}", errors)
            if p is not None:
                parameters.append(p)
    size = math.prod(len(p.values) if p.kind == "values" else p.count for p in parameters) if method == "grid" \
        else samples if isinstance(samples, int) else 0
    if size > MAX_POINTS:
        errors.append(f"parameters: {size:,} points, more than the {MAX_POINTS:,} a sweep runs (each is a "
                      f"simulation); fewer values, a smaller count or fewer samples")
    before = len(errors)
    metrics = _metrics(raw.get("metrics"), "metrics", errors)
    metrics_ok = len(errors) == before  # else plot.color below would repeat the metrics' mistake
    simulate_kw = _simulate_kw(raw, errors)
    batch = raw.get("batch")
    if batch is not None and (not isinstance(batch, int) or isinstance(batch, bool) or batch < 1):
        errors.append("batch: expected a whole number of points per task >= 1")
    color = (raw.get("plot") or {}).get("color") if isinstance(raw.get("plot"), dict) else None
    if color is not None and color not in metrics and metrics_ok:
        errors.append(f"plot.color: {color!r} is not one of the metrics ({', '.join(metrics)})")
    if errors:
        raise SpecError("\n".join(f"{label}: {e}" for e in errors))
    return Spec(path, raw, str((base / model).resolve()), raw.get("system"), resolved, parameters, method,
                int(samples or 0), int(seed), metrics, simulate_kw, raw.get("low_pressure"), batch, color)


def _simulate_kw(raw: dict, errors: list) -> dict:
    kw = {}
    if "t_end" in raw:
        try:
            value, unit = split_quantity(raw["t_end"])
            kw["t_end"] = value * factor(unit, "s") if unit else value
            if not (kw["t_end"] > 0 and math.isfinite(kw["t_end"])):
                errors.append(f"t_end: {raw['t_end']}: expected a positive time, e.g. 2 s")
        except (ValueError, UnitError) as exc:
            errors.append(f"t_end: {exc}")
    tol = raw.get("tolerances") or {}
    if not isinstance(tol, dict):
        errors.append("tolerances: expected a mapping {rtol: 1e-6, atol: 1e-6}")
        tol = {}
    for key, value in tol.items():
        if key not in ("rtol", "atol"):
            errors.append(f"tolerances.{key}: unknown key; valid: rtol, atol")
        elif isinstance(value, bool) or not isinstance(value, (int, float, str)):
            errors.append(f"tolerances.{key}: expected a positive number")
        else:
            try:
                kw[key] = float(value)
                if kw[key] <= 0:
                    raise ValueError
            except ValueError:
                errors.append(f"tolerances.{key}: expected a positive number, got {value!r}")
    return kw
