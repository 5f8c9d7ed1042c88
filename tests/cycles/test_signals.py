"""Cycle signals: each profile's value and derivative against its closed form and against a numerical derivative."""
from __future__ import annotations

import math

import numpy as np
import pytest

from dcsim.core.component import ModelError
from dcsim.cycles.signals import parse_signal

T = np.linspace(0.0, 6.0, 6001)


def _numerical_derivative(sig, t, h=1e-6):
    return (sig.value(t + h) - sig.value(t - h)) / (2 * h)


@pytest.mark.parametrize("raw, unit", [
    ({"type": "sine", "offset": "250 mm", "amplitude": "100 mm", "frequency": "0.15 Hz", "phase": "-90 deg"}, "m"),
    ({"type": "ramp", "from": "0 bar", "to": "200 bar", "start": "1 s", "duration": "2 s"}, "Pa"),
    ({"type": "sum", "terms": [{"type": "sine", "amplitude": 1, "frequency": "1 Hz"},
                               {"type": "ramp", "from": 0, "to": 3, "start": "2 s", "duration": "1 s"}]}, "1"),
])
def test_derivative_is_the_slope_of_the_value(raw, unit):
    sig = parse_signal(raw, unit, "test")
    t = T[1:-1]
    assert np.allclose(sig.derivative(t), _numerical_derivative(sig, t), rtol=1e-5, atol=1e-6 * np.ptp(sig.value(T)))


def test_sine_in_display_units_is_converted_to_si():
    sig = parse_signal({"type": "sine", "offset": "250 mm", "amplitude": "100 mm", "frequency": "0.5 Hz",
                        "phase": "-90 deg"}, "m", "test")
    assert sig.value(0.0) == pytest.approx(0.15)        # starts at rest at the bottom: 250 - 100 mm
    assert sig.value(1.0) == pytest.approx(0.35)        # half a period later at the top
    assert sig.derivative(0.0) == pytest.approx(0.0, abs=1e-12)
    assert sig.derivative(0.5) == pytest.approx(0.1 * 2 * math.pi * 0.5)   # amplitude x omega at mid-stroke


def test_raised_cosine_ramp_ends_at_rest_and_meets_its_end_values():
    sig = parse_signal({"type": "ramp", "from": 1.0, "to": 3.0, "start": "1 s", "duration": "2 s"}, "1", "test")
    assert sig.value(0.5) == 1.0 and sig.value(3.5) == 3.0
    assert sig.value(2.0) == pytest.approx(2.0)                          # half way at half time
    assert sig.derivative(np.array([1.0, 3.0])) == pytest.approx([0.0, 0.0], abs=1e-12)
    assert sig.derivative(2.0) == pytest.approx(2.0 * math.pi / 4)     # peak slope (v1 - v0) pi / (2 T)
    area = np.sum(0.5 * (sig.derivative(T)[1:] + sig.derivative(T)[:-1]) * np.diff(T))
    assert area == pytest.approx(2.0, rel=1e-5)                         # the slope integrates to the rise


def test_table_interpolates_and_holds_outside():
    sig = parse_signal({"type": "table", "time": ["0 s", "2 s", "4 s"], "values": ["0 kN", "5 kN", "5 kN"]}, "N",
                       "test")
    assert sig.value([-1.0, 1.0, 3.0, 9.0]) == pytest.approx([0.0, 2500.0, 5000.0, 5000.0])
    assert sig.derivative([1.0, 3.0, 9.0]) == pytest.approx([2500.0, 0.0, 0.0])


@pytest.mark.parametrize("raw, key", [
    ({"type": "sinus"}, "type"),
    ({"type": "sine", "amplitde": 1}, "amplitde"),
    ({"type": "table", "time": ["0 s", "0 s"], "values": [1, 2]}, "time"),
    ({"type": "ramp", "from": "2 m", "to": "3 Pa"}, "from"),
    ({"type": "constant"}, r"p: a constant signal needs 'value'"),  # was 0 without a word
    ({"type": "sine", "amplitude": "2 bar"}, r"p: a sine signal needs 'frequency'"),
    ({"type": "ramp", "from": "2 bar"}, r"p: a ramp signal needs 'to'"),
])
def test_bad_signal_entries_name_the_key(raw, key):
    with pytest.raises(ModelError, match=key):
        parse_signal(raw, "Pa", "cycles/c.yaml: signals.p")
