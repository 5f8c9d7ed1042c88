"""A working cycle: duration, output step and the signals that drive a model's inputs."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dcsim.core.component import ModelError, nearest
from dcsim.cycles.signals import Signal, parse_signal
from dcsim.foundations.units import UnitError, to_si
from dcsim.foundations.yamlfile import load_yaml

# output steps of one run: every variable (a few hundred) is kept at each, so 2e6 steps are some GB; a working day
# at 10 ms is 2.9e6, run as its cycles
MAX_OUTPUT_STEPS = 2_000_000
CYCLE_KEYS = ("name", "description", "duration", "dt", "signals", "task_space", "notes")
# task_space: a tool path that a machine builder turns into drive signals (dcsim/machines/excavator.py)


def non_finite_entry(value, where: str):
    """(where, text) of the first NaN or infinite number in a parsed YAML tree (plain numbers, and the number of a
    quantity string such as 'nan bar' or '1e999 kN'), None if every number is finite."""
    if isinstance(value, dict):
        items = ((f"{where}.{k}" if where else str(k), v) for k, v in value.items())
    elif isinstance(value, (list, tuple)):
        items = ((f"{where}[{i}]", v) for i, v in enumerate(value))
    else:
        if isinstance(value, float) and not math.isfinite(value):
            return where, repr(value)
        if isinstance(value, str) and value.strip():
            head = value.split()[0]
            try:
                number = float(head)
            except ValueError:
                return None
            if not math.isfinite(number):
                return where, repr(value)
        return None
    for key, item in items:
        found = non_finite_entry(item, key)
        if found:
            return found
    return None


def refuse_non_finite(data: dict, source: str):
    """One line naming the entry (signals.NAME.values[i], task_space...) when a cycle holds a NaN or an infinity:
    it would reach the solver as a residual of NaN at the first step."""
    found = non_finite_entry(data, "")
    if found:
        raise ModelError(f"{source}: {found[0]}: {found[1]} is not a finite number")


def refuse_non_finite_samples(sig, where: str):
    """A table or sampled signal with a NaN or infinite time or value: one line naming the signal and the entry."""
    for attr, label in (("t", "time"), ("v", "values"), ("d", "derivative")):
        values = getattr(sig, attr, None)
        if isinstance(values, np.ndarray) and values.size:
            bad = np.flatnonzero(~np.isfinite(values))
            if bad.size:
                t = getattr(sig, "t", None)
                at = (f" (t = {t[bad[0]]:.6g} s)" if label != "time" and isinstance(t, np.ndarray)
                      and np.isfinite(t[bad[0]]) else "")
                raise ModelError(f"{where}: {label}[{bad[0]}]{at} is {values[bad[0]]} ({bad.size} non-finite "
                                 f"entries): every entry must be a finite number")
    for i, term in enumerate(getattr(sig, "terms", []) or []):
        refuse_non_finite_samples(term, f"{where}.terms[{i}]")
    if hasattr(sig, "of"):
        refuse_non_finite_samples(sig.of, where)


@dataclass
class Cycle:
    name: str
    duration: float
    dt: float
    raw_signals: dict = field(default_factory=dict)
    source: str = ""
    description: str = ""
    signals: dict = field(default_factory=dict)  # ready Signal objects (from code or task-space builders)
    raw: dict = field(default_factory=dict)
    from_file: bool = False  # a cycle file must drive every model input (cycles/coverage.py); code may leave some

    @classmethod
    def from_yaml(cls, path) -> "Cycle":
        path = Path(path)
        data = load_yaml(path, ModelError)
        refuse_non_finite(data, str(path))
        for key in data:
            if key not in CYCLE_KEYS:
                raise ModelError(f"{path}: unknown key '{key}'{nearest(key, CYCLE_KEYS)}; "
                                 f"valid: {', '.join(CYCLE_KEYS)}")
        try:
            duration = to_si(data.get("duration", "10 s"), "s")
            dt = to_si(data.get("dt", "10 ms"), "s")
        except UnitError as exc:
            raise ModelError(f"{path}: duration/dt: {exc}") from None
        if not (math.isfinite(duration) and math.isfinite(dt)) or duration <= 0 or dt <= 0 or dt > duration:
            raise ModelError(f"{path}: need 0 < dt <= duration, got dt = {dt} s, duration = {duration} s")
        if duration / dt > MAX_OUTPUT_STEPS:
            raise ModelError(f"{path}: duration / dt = {duration:g} s / {dt:g} s = {duration / dt:.3g} output steps, "
                             f"more than the {MAX_OUTPUT_STEPS:,} a run keeps in memory; a larger dt, or a shorter "
                             f"cycle")
        for key in ("name", "description"):
            if key in data and not isinstance(data[key], str):
                raise ModelError(f"{path}: {key}: expected text, got {type(data[key]).__name__}")
        return cls(data.get("name", path.stem), duration, dt, data.get("signals") or {}, str(path),
                   data.get("description", ""), raw=data, from_file=True)

    def bind(self, input_units: dict[str, str]):
        """Signals for a model's inputs {name: SI unit} -> inputs(t) function. Unknown signal names are errors."""
        parsed: dict[str, Signal] = dict(self.signals)
        for name in list(self.raw_signals) + list(self.signals):
            if name not in input_units:
                raise ModelError(f"{self.source}: signals.{name}: the model has no input '{name}'"
                                 f"{nearest(name, input_units)}; model inputs: {', '.join(input_units)}")

        def resolve(name, where):
            if name not in self.raw_signals and name not in parsed:
                raise ModelError(f"{where}.derivative_of: no signal '{name}'{nearest(name, self.raw_signals)}")
            if name not in parsed:
                parsed[name] = parse_signal(self.raw_signals[name], input_units[name], f"{self.source}: signals.{name}",
                                            resolve)
            return parsed[name]

        for name in self.raw_signals:
            resolve(name, f"{self.source}: signals")
        for name, sig in parsed.items():  # signals made in code (measured records, inverse kinematics) too
            refuse_non_finite_samples(sig, f"{self.source or self.name}: signals.{name}")

        def inputs(t):
            return {name: sig.value(t) for name, sig in parsed.items()}

        return inputs
