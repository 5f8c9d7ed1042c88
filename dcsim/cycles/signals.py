"""Working-cycle signals: analytic profiles and time tables, each with its time derivative.

A cycle file maps model inputs to signals:

    duration: 10 s
    dt: 5 ms                      # output step (inputs are piecewise linear between output points)
    signals:
      ctrl.x_ref: {type: sine, offset: 250 mm, amplitude: 100 mm, frequency: 0.15 Hz, phase: -90 deg}
      ctrl.v_ref: {derivative_of: ctrl.x_ref}
      load.F_ext: {type: table, time: [0 s, 2 s, 4 s], values: [0 kN, 5 kN, 5 kN]}
      other: {type: ramp, from: 0, to: 1, start: 1 s, duration: 2 s}     # raised-cosine ramp
      sum_of: {type: sum, terms: [{...}, {...}]}
"""
from __future__ import annotations

import math

import numpy as np

from dcsim.core.component import ModelError, nearest
from dcsim.foundations.units import UnitError, to_si


class Signal:
    def value(self, t):
        raise NotImplementedError

    def derivative(self, t):
        raise NotImplementedError


class Constant(Signal):
    def __init__(self, value):
        self.v = value

    def value(self, t):
        return np.full_like(np.asarray(t, float), self.v)

    def derivative(self, t):
        return np.zeros_like(np.asarray(t, float))


class Sine(Signal):
    """offset + amplitude sin(2 pi f t + phase); phase -90 deg starts at rest at the bottom."""

    def __init__(self, offset, amplitude, frequency, phase=0.0):
        self.o, self.a, self.w, self.ph = offset, amplitude, 2 * math.pi * frequency, phase

    def value(self, t):
        return self.o + self.a * np.sin(self.w * np.asarray(t) + self.ph)

    def derivative(self, t):
        return self.a * self.w * np.cos(self.w * np.asarray(t) + self.ph)


class Ramp(Signal):
    """From `from` to `to` between start and start + duration with a raised-cosine (C1, zero end slopes) shape."""

    def __init__(self, v0, v1, start, duration):
        self.v0, self.v1, self.t0, self.T = v0, v1, start, max(duration, 1e-12)

    def _s(self, t):
        return np.clip((np.asarray(t, float) - self.t0) / self.T, 0.0, 1.0)

    def value(self, t):
        return self.v0 + (self.v1 - self.v0) * 0.5 * (1 - np.cos(math.pi * self._s(t)))

    def derivative(self, t):
        s = self._s(t)
        inside = (s > 0) & (s < 1)
        return np.where(inside, (self.v1 - self.v0) * 0.5 * math.pi / self.T * np.sin(math.pi * s), 0.0)


class Table(Signal):
    """Linear interpolation through (time, value) points; constant outside."""

    def __init__(self, times, values):
        self.t, self.v = np.asarray(times, float), np.asarray(values, float)

    def value(self, t):
        return np.interp(t, self.t, self.v)

    def derivative(self, t):
        slopes = np.diff(self.v) / np.diff(self.t)
        idx = np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, len(slopes) - 1)
        t = np.asarray(t, float)
        return np.where((t >= self.t[0]) & (t < self.t[-1]), slopes[idx], 0.0)


class Sum(Signal):
    def __init__(self, terms):
        self.terms = terms

    def value(self, t):
        return sum(s.value(t) for s in self.terms)

    def derivative(self, t):
        return sum(s.derivative(t) for s in self.terms)


class Derivative(Signal):
    def __init__(self, of: Signal):
        self.of = of

    def value(self, t):
        return self.of.derivative(t)

    def derivative(self, t):
        h = 1e-4
        return (self.of.derivative(np.asarray(t) + h) - self.of.derivative(np.asarray(t) - h)) / (2 * h)


class Samples(Signal):
    """Values given on a time grid (from measured data or inverse kinematics); linear in between."""

    def __init__(self, t, values, derivative=None):
        self.t, self.v = np.asarray(t, float), np.asarray(values, float)
        self.d = None if derivative is None else np.asarray(derivative, float)

    def value(self, t):
        return np.interp(t, self.t, self.v)

    def derivative(self, t):
        if self.d is not None:
            return np.interp(t, self.t, self.d)
        return np.interp(t, self.t, np.gradient(self.v, self.t))


SIGNAL_KEYS = {
    "constant": {"value"},
    "sine": {"offset", "amplitude", "frequency", "phase"},
    "ramp": {"from", "to", "start", "duration"},
    "table": {"time", "values"},
    "sum": {"terms"},
}
REQUIRED_KEYS = {"constant": ("value",), "sine": ("amplitude", "frequency"), "ramp": ("to",),
                 "table": ("time", "values"), "sum": ("terms",)}
EXAMPLES = {"constant": "{type: constant, value: 30 kN}",
            "sine": "{type: sine, offset: 250 mm, amplitude: 100 mm, frequency: 0.15 Hz}",
            "ramp": "{type: ramp, from: 0 mm, to: 200 mm, start: 1 s, duration: 2 s}",
            "table": "{type: table, time: [0 s, 2 s], values: [0 kN, 5 kN]}",
            "sum": "{type: sum, terms: [...]}"}


def parse_signal(raw, unit: str, where: str, resolve=None) -> Signal:
    """One signal entry -> Signal in SI. `resolve(name)` returns another signal (for derivative_of)."""

    def q(value, u, key):
        try:
            v = to_si(value, u)
        except UnitError as exc:
            raise ModelError(f"{where}.{key}: {exc}") from None
        if not math.isfinite(v):  # a NaN would reach the solver as a residual of NaN at the first step
            raise ModelError(f"{where}.{key}: {value!r} is not a finite number")
        return v

    if isinstance(raw, (int, float, str)):
        return Constant(q(raw, unit, "value"))
    if not isinstance(raw, dict):
        raise ModelError(f"{where}: expected a number, a quantity or a mapping with 'type'")
    if "derivative_of" in raw:
        if resolve is None:
            raise ModelError(f"{where}: derivative_of is not allowed here")
        return Derivative(resolve(raw["derivative_of"], where))
    kind = raw.get("type")
    if kind not in SIGNAL_KEYS:
        raise ModelError(f"{where}.type: unknown signal type {kind!r}{nearest(str(kind), SIGNAL_KEYS)}; valid: "
                         f"{', '.join(SIGNAL_KEYS)} or derivative_of")
    extra = set(raw) - SIGNAL_KEYS[kind] - {"type"}
    if extra:
        key = sorted(extra)[0]
        raise ModelError(f"{where}.{key}: unknown key for a {kind} signal{nearest(key, SIGNAL_KEYS[kind])}; "
                         f"valid: {', '.join(sorted(SIGNAL_KEYS[kind]))}")
    missing = [key for key in REQUIRED_KEYS.get(kind, ()) if key not in raw]
    if missing:  # a sine without a frequency or a constant without its value would be 0 without a word
        raise ModelError(f"{where}: a {kind} signal needs {' and '.join(repr(k) for k in missing)} (e.g. "
                         f"{EXAMPLES[kind]})")
    if kind == "constant":
        return Constant(q(raw.get("value", 0), unit, "value"))
    if kind == "sine":
        return Sine(q(raw.get("offset", 0), unit, "offset"), q(raw.get("amplitude", 0), unit, "amplitude"),
                    q(raw.get("frequency", 0), "Hz", "frequency"), q(raw.get("phase", 0), "rad", "phase"))
    if kind == "ramp":
        return Ramp(q(raw.get("from", 0), unit, "from"), q(raw.get("to", 0), unit, "to"),
                    q(raw.get("start", 0), "s", "start"), q(raw.get("duration", 0), "s", "duration"))
    if kind == "table":
        times = [q(v, "s", f"time[{i}]") for i, v in enumerate(raw.get("time", []))]
        values = [q(v, unit, f"values[{i}]") for i, v in enumerate(raw.get("values", []))]
        if len(times) < 2 or len(times) != len(values):
            raise ModelError(f"{where}: a table needs equally long 'time' and 'values' lists of 2 or more entries")
        if np.any(np.diff(times) <= 0):
            raise ModelError(f"{where}.time: times must increase strictly")
        return Table(times, values)
    return Sum([parse_signal(term, unit, f"{where}.terms[{i}]", resolve) for i, term in enumerate(raw["terms"])])
