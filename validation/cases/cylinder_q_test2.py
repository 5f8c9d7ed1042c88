"""Hopsan case HydraulicCylinderQTest2 rebuilt in dcsim: a light piston driven by a 4/3 valve between its stops.

Hopsan's circuit (Models/Component Test/HydraulicComponent Test/HydraulicCylinderQTest2.hmf, restated): a 4/3
valve (Hydraulic43Valve: C_q = 0.67, rho = 890 kg/m3, d = 0.01 m, f_pa = f_pb = f_at = f_bt = 1, x_pa = x_pb =
x_at = x_bt = -1e-6 m, x_vmax = 0.01 m, omega_h = 300 rad/s, delta_h = 1) between a C-type pressure source of
100 bar (1e7 Pa) on P and a C-type tank of 1 bar (1e5 Pa) on T, its spool commanded by a sine (SignalSineWave:
y_A = 5e-4 m, f = 1 Hz, no offset, from t = 0). PA feeds the piston chamber P1 through a 0.1 L volume
(HydraulicVolume, V = 1e-4 m3, Beta_e = 1e9 Pa, alpha = 0.1, at 1e5 Pa), PB the annulus P2 through another
(HydraulicVolumeMultiPort, the same values). The piston (HydraulicCylinderQ): A_1 = 1.5e-4 m2, A_2 = 1e-4 m2,
B_p = 0, B_l = 0, k_l = 0, m_l = 0.05 kg, s_l = 1 m; its rod on a force source of 0 N (MechanicForceTransformer).
10 s, time step 1 ms, 2048 samples: column 1 the position, column 2 the velocity (sensors on the rod, P3).

Laws (Hopsan's components in our words): the valve as in dcsim's DirectionalValve43 (turbulent edges, second-order
spool). The Q-type cylinder has no oil of its own: its chambers are the two volumes; it is a mass m_l driven by
p_1 A_1 - p_2 A_2 with viscous friction B_p + B_l and a load spring k_l (both 0 here), and the stroke ends are a
hard limit: the position is clipped to 0..s_l and the velocity set to 0 there (an inelastic stop).

dcsim: DirectionalValve43 (the same parameters; dp_lin = 1e3 Pa, a laminar core far below the drops of the
motion); DifferentialCylinder (areas from d_K, d_R: A_A = 1.5e-4, A_B = 1e-4 m2; stroke 1 m; friction none,
leakage none) on a Mass of 0.05 kg (g_x = 0, no load: F_ext = 0). Where the laws differ:

- chamber volumes: Hopsan's are fixed at 0.1 L each; dcsim's cylinder owns its chambers, V_A = V_A0 + A_A x and
  V_B = V_B0 + A_B (s - x), with V_A0 = V_B0 = 0.1 L (Hopsan's volumes as dead volumes), so its chambers hold
  0.1 .. 0.25 L (A) and 0.2 .. 0.1 L (B) over the stroke. The chambers' compliance acts in the fast transients
  only (the 0.05 kg piston on the oil springs: above 300 Hz); the motion is flow-controlled by the valve, so the
  velocity is set by the edges, not by the volumes.
- end stops: Hopsan's are a hard clip; dcsim's are the cylinder's stiff spring-damper (end_stops: smooth,
  k_stop = 1e8 N/m: 15 um under the full supply force of 1500 N; w_stop = 1e-5 m; zeta_stop = 2 for m_stop =
  0.05 kg, near inelastic). A stop is reached within a sample in both, but the velocity's jump from 8 m/s to 0
  falls into different 5 ms samples as soon as the impact instants differ by a fraction of a millisecond:
  +-10 ms around each impact and each release of a stop in Hopsan's record are left out of the score
  (`STOP_EVENTS`, found from the record: where the logged position reaches or leaves 0 or 1 m).
- start: Hopsan's piston starts at x = 0 on its stop; dcsim's mass starts 0.1 mm off it (x0 = 1e-4 m), outside
  the stop's softplus contact, which at x = 0 itself would push with 700 N at t = 0.
- Hopsan's volumes are TLM nodes (alpha = 0.1: a low-pass on their wave variables against standing waves) and its
  Q-type piston takes their characteristic impedance as damping; dcsim's chambers are capacitances. Hopsan clamps
  negative pressures to 0; none occur in dcsim (the lowest chamber pressure is 0.83 bar, in A).

Figures (validation/run.py): position RMS 0.41 %, velocity 0.40 % of range in the window (92 % of the record);
over the whole record the velocity's RMS is 2.6 % and its largest error 55 % of range, at the impact samples. In
the extension dcsim runs up to 1.4 % of the stroke ahead and reaches the extended stop about 3.5 ms before Hopsan.

Steady values: the position at rest on the stops (0.3 s and 0.9 s: on the extended and retracted stop).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from dcsim.api import Model
from dcsim.components import DifferentialCylinder, DirectionalValve43, Mass, PressureSource
from dcsim.core.component import System
from dcsim.cycles.cycle import Cycle
from dcsim.cycles.signals import Sine

RUN_S = 45.0  # s, interpreted, on one core of a 2-core machine: longer than run.py --quick takes
NAME = "Q-type cylinder on a 4/3 valve (HydraulicCylinderQTest2)"
DATA = "HydraulicCylinderQTest2.hvd"
COLUMNS = {"load.x": 1, "load.v": 2}  # dcsim variable -> .hvd column
SCORED = {"load.x": "position", "load.v": "velocity"}
SIGN = {}  # x and v along the extension in both
STEADY = {"load.x": [0.3, 0.9]}
EXCLUDE = 0.01  # s around each stop event

A_1, A_2 = 1.5e-4, 1e-4  # Hopsan's piston and annulus areas
STROKE = 1.0


def model() -> Model:
    s = System("hopsan_cylinder_q2")
    s.add(PressureSource("supply", p=1e7))
    s.add(PressureSource("tank", p=1e5))
    s.add(DirectionalValve43("valve", Cq=0.67, rho=890.0, d=0.01, x_vmax=0.01, omega_h=300.0, delta_h=1.0,
                             x_PA=-1e-6, x_PB=-1e-6, x_AT=-1e-6, x_BT=-1e-6, dp_lin=1e3, actuation="input"))
    d_K = math.sqrt(4 * A_1 / math.pi)
    d_R = math.sqrt(4 * (A_1 - A_2) / math.pi)
    s.add(DifferentialCylinder("cyl", d_K=d_K, d_R=d_R, stroke=STROKE, V_A0=1e-4, V_B0=1e-4, beta=1e9,
                               pA0=1e5, pB0=1e5, end_stops="smooth", k_stop=1e8, w_stop=1e-5, m_stop=0.05))
    s.add(Mass("load", m=0.05, g_x=0.0, x0=1e-4))
    s.connect("supply.A", "valve.P")
    s.connect("tank.A", "valve.T")
    s.connect("valve.A", "cyl.A")
    s.connect("valve.B", "cyl.B")
    s.connect("cyl.rod", "load.flange")
    return Model(s)


def simulate():
    cycle = Cycle("hopsan_cylinder_q2", 10.0, 1e-3, signals={"valve.x_ref": Sine(0.0, 5e-4, 1.0)})
    return model().simulate(cycle, steady_start=False, rtol=1e-6, atol=1e-8)


def stop_events() -> list[float]:
    """Times where Hopsan's logged position reaches or leaves a stroke end (0 or 1 m)."""
    ref = np.loadtxt(Path(__file__).resolve().parent.parent / "hopsan_data" / DATA, delimiter=",")
    t, x = ref[:, 0], ref[:, 1]
    on_stop = (x <= 1e-9) | (x >= STROKE - 1e-9)
    change = np.nonzero(on_stop[1:] != on_stop[:-1])[0]
    return [0.5 * (t[i] + t[i + 1]) for i in change]


def window(t: np.ndarray) -> np.ndarray:
    keep = np.ones_like(t, dtype=bool)
    for ts in stop_events():
        keep &= np.abs(t - ts) > EXCLUDE
    return keep
