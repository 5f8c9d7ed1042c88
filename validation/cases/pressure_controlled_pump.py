"""Hopsan case "Variable Pump with Pressure Control" (its pressure controlled pump) rebuilt in dcsim.

Hopsan's circuit (parameters from its model file, restated): a HydraulicPressureControlledPump sucks from a tank
at 1e5 Pa (P1) and delivers (P2) into a volume (V = 1 L, beta_e = 1e9 Pa, starting at 0 Pa) drained by a laminar
orifice K_c = 1e-11 m3/(s Pa) to a tank at 1e5 Pa. Its reference port PREF sits on a pressure source stepped from
0 to 1e7 Pa at t = 1 s. Pump: p_dif = 1e6 Pa, omega_p = 125 rad/s (= the nominal speed), q_max = 1.25e-3 m3/s,
q_min = 0, l_p = 7e7, r_p = 1e9, omega_p1 = 200 rad/s, C_lp = 1e-12 m3/(s Pa), tao_v = 1 ms, t_p = 0.15 s,
t_m = 0.12 s, starting at zero displacement. 0..3 s, step 1 ms, 2048 samples. Scored: the volume's pressure.

Laws (Hopsan's component in our words; dcsim's PressureControlledPump states them in full): the pump's flow q
follows the error p_ref + p_dif - p_P2 through a control-valve lag (tao_v), a lead (omega_p1) and a servo
inductance that falls as sqrt(p_nom / p_P2), with a static droop r_p; its stroke rate is limited by a supply that
rises as sqrt(|p_P2 - 1 bar|), its flow by 0..q_max; a cross-port leakage C_lp returns oil from P2 to P1. The
volume integrates the net flow (dp/dt = beta_e / V (q_in - q_out)), the orifice passes K_c dp.

Steady state (from the laws, no simulation): r_p q = p_ref + p_dif - p and q = (K_c + C_lp) (p - 1e5) give
p = (p_ref + p_dif + r_p (K_c + C_lp) 1e5) / (1 + r_p (K_c + C_lp)) = 0.990208 MPa before the step and
10.8814 MPa after; Hopsan holds 990208 and 1.08814e7 Pa.

Hopsan's regulator state is the flow times its gain (l_pe + r_p tao_v + Zc/omega_p1), whose rate it limits;
dcsim keeps the same state (PressureControlledPump's y), so the flow also rises as the gain falls with pressure
(with the flow itself as state the overshoot after the step came out 25 % low: RMS 4.7 %). Zc/omega_p1 (the
volume's transmission-line impedance over the lead frequency, 5.6e6 at Hopsan's 1 ms step) depends on Hopsan's
time step; it cancels from the unlimited regulator and is left out: it is 5-10 % of the gain near 100 bar, and
the likely reason dcsim's overshoot after the step peaks 8 bar (5 % of range) above Hopsan's.

Window: the whole record except 5 ms at the start (Hopsan's first sample starts the volume at 1 Pa).
"""
from __future__ import annotations

import numpy as np

from dcsim.api import Model
from dcsim.components import LaminarOrifice, PressureControlledPump, PressureSource, Volume
from dcsim.core.component import System
from dcsim.cycles.cycle import Cycle
from dcsim.cycles.signals import Table

NAME = "Pressure controlled pump (Variable Pump with Pressure Control)"
DATA = "Variable Pump with Pressure Control.csv"
COLUMNS = {"pump.B.p": 1}  # Hydraulic_Volume P1 pressure
SCORED = {"pump.B.p": "delivery volume pressure"}
SIGN: dict = {}
STEADY = {"pump.B.p": [0.95, 2.9]}  # settled before and after the reference step [s]
T_STEP = 1.0


def model() -> Model:
    s = System("hopsan_pressure_controlled_pump")
    s.add(PressureSource("tank", p=1e5))
    s.add(PressureSource("tank_out", p=1e5))
    s.add(PressureSource("ref", p=0.0, actuation="input"))
    s.add(PressureControlledPump("pump", dp_ref=1e6, omega=125.0, omega_nom=125.0, Q_max=1.25e-3, Q_min=0.0,
                                 l_p=7e7, r_p=1e9, p_nom=7e6, omega_lead=200.0, tau_v=1e-3, t_up=0.15,
                                 t_down=0.12, C_l=1e-12))
    s.add(Volume("vol", V=1e-3, beta=1e9, p0=0.0))
    s.add(LaminarOrifice("orifice", K_c=1e-11))
    s.connect("tank.A", "pump.A")
    s.connect("ref.A", "pump.X")
    s.connect("pump.B", "vol.A", "orifice.A")
    s.connect("orifice.B", "tank_out.A")
    return Model(s)


def cycle() -> Cycle:
    step = Table([0, T_STEP - 5e-4, T_STEP + 5e-4], [0, 0, 1e7])  # Hopsan's step within one 1 ms step
    return Cycle("hopsan_pressure_controlled_pump", 3.0, 1e-3, signals={"ref.p": step})


def simulate():
    return model().simulate(cycle(), steady_start=False, rtol=1e-6, atol=1e-6)


def window(t: np.ndarray) -> np.ndarray:
    return t > 5e-3
