"""Hopsan case HydraulicPilotControlledCheckValve rebuilt in dcsim.

Hopsan's circuit (parameters from its model file, restated): a pilot-controlled check valve between three C-type
pressure sources. P1 ramps 1 -> 31 bar over 0..3 s, P2 steps 1 -> 21 bar at t = 4 s, the pilot ramps 1 -> 41 bar
over 5..7 s; 10 s. Valve: phi = 3.5, p_f = 10 bar (1e6 Pa), K_s = 5e-7 m3/(s Pa^0.5).

Laws (Hopsan's component in our words): the valve is a turbulent restriction, Q = K_s sqrt(|p1 - p2|) signed,
fully open or shut. The stored reference results follow the opening test "p1 above p2 + p_f, or the pilot above
(p1 - p2) / phi + p2 + p_f" (the pilot then opens at 33.86 bar); Hopsan's source since its 2018 change writes
"p1 + phi p_pilot - p2 > p_f", which would have kept the valve open from 4 s on. dcsim: PilotPoppetCheckValve
with opening 'pilot_over_outlet', a smooth step of 0.05 bar instead of the switch.

dcsim circuit: P1 and P2 are ideal pressure sources set by the cycle; the pilot is a stiff source (internal
conductance 1e-7 m3/(s Pa)) on a 1 L volume, so that the DAE has a state (Hopsan's source is a C-type node with a
characteristic impedance). The pilot port takes no flow, so the volume follows the pilot source within
V / (beta G) = 7 us and nothing else changes.

Windows where the laws agree: everywhere but 10 ms around each switch (Hopsan opens or shuts within one step)
and 4.0 .. 6.64 s. There the test holds p1 - p2 at exactly p_f (31 - 21 = 10 bar): Hopsan's strict inequality
keeps the valve shut, a smooth step centred on p_f opens it half (0.125 L/s). The reference sits on the
threshold itself, where no smooth law can agree with a switch, so that window is left out of the score (and
reported: `degenerate_window`).
"""
from __future__ import annotations

import numpy as np

from dcsim.api import Model
from dcsim.components import PilotPoppetCheckValve, PressureSource, Volume
from dcsim.core.component import System
from dcsim.cycles.cycle import Cycle
from dcsim.cycles.signals import Table

NAME = "Pilot-controlled check valve (HydraulicPilotControlledCheckValve)"
DATA = "HydraulicPilotControlledCheckValve.hvd"
COLUMNS = {"valve.B.Q": 1, "vol.p": 2, "p1.p_set": 3, "p2.p_set": 4}  # dcsim variable -> column of the .hvd file
SCORED = {"valve.B.Q": "P2 flow"}  # the valve's output; the pressures are imposed
SIGN = {"valve.B.Q": -1.0}  # dcsim: positive into the valve at B; Hopsan's P2 flow is positive from P1 to P2
STEADY = {"valve.B.Q": [2.0, 3.5, 9.0]}  # times of steady values [s]
SWITCH_TIMES = [1.0, 4.0, 6.64]  # opening and shutting instants; +-10 ms around them are left out
EXCLUDE = 0.01


def model() -> Model:
    s = System("hopsan_pilot_check")
    s.add(PressureSource("p1", p=1e5, actuation="input"))
    s.add(PressureSource("pilot", p=1e5, actuation="input", internal="conductance", G_int=1e-7))
    s.add(PressureSource("p2", p=1e5, actuation="input"))
    s.add(Volume("vol", V=1e-3, beta=1.4e9, p0=1e5))
    s.add(PilotPoppetCheckValve("valve", K_s=5e-7, p_f=10e5, phi=3.5))
    s.connect("p1.A", "valve.A")
    s.connect("valve.B", "p2.A")
    s.connect("pilot.A", "vol.A", "valve.X")
    return Model(s)


def cycle() -> Cycle:
    signals = {  # the added part above the 1 bar of each source, piecewise linear like Hopsan's ramp and step
        "p1.p": Table([0, 3], [0, 30e5]),
        "p2.p": Table([0, 4 - 5e-4, 4 + 5e-4], [0, 0, 20e5]),  # Hopsan's step within one 1 ms step
        "pilot.p": Table([0, 5, 7], [0, 0, 40e5]),
    }
    return Cycle("hopsan_pilot_check", 10.0, 1e-3, signals=signals)


def simulate():
    return model().simulate(cycle(), steady_start=False, rtol=1e-6, atol=1e-6)


DEGENERATE = (4.0, 6.64)  # p1 - p2 = p_f exactly: Hopsan shut, a smooth step half open


def window(t: np.ndarray) -> np.ndarray:
    keep = (t < DEGENERATE[0] - EXCLUDE) | (t > DEGENERATE[1] + EXCLUDE)
    for ts in SWITCH_TIMES:
        keep &= np.abs(t - ts) > EXCLUDE
    return keep
