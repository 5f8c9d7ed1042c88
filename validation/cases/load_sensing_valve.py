"""Hopsan case Hydraulic43LoadSensingValveTest rebuilt in dcsim.

Hopsan's circuit (Models/Component Test/HydraulicComponent Test/Hydraulic43LoadSensingValveTest.hmf, restated):
a 4/3 load-sensing valve (Hydraulic43LoadSensingValve) between a C-type pressure source of 100 bar (1e7 Pa) on P
and a C-type tank of 1 bar (1e5 Pa) on T. Its work ports A and B each feed a 0.1 L volume (HydraulicVolumeMultiPort,
V = 1e-4 m3, Beta_e = 1e9 Pa, alpha = 0.1, starting at 0 Pa), the two volumes joined by a laminar orifice
(HydraulicLaminarOrifice, Kc = 1e-10 m3/(s Pa), its P1 on B's volume, P2 on A's). The LS port PL feeds a 1 L volume
(V = 1e-3 m3, Beta_e = 1e9 Pa) on which a Q-type flow source delivers q = 0. The spool command is a soft step
(SignalSoftStep: y_0 = -5e-3 m, rising by y_A = 1e-2 m over t_start = 1 s .. t_end = 10 s, a half cosine). Valve:
C_q = 0.67, rho = 890 kg/m3, d = 0.01 m, f_pa = f_pb = f_at = f_bt = 1, x_pa = x_pb = x_at = x_bt = -1e-6 m (a
1 um underlap), x_vmax = 0.01 m, omega_h = 100 rad/s, delta_h = 1. 10 s, time step 1 ms, 2048 logged samples.
Pressure sensors on PA (column 1), PB (2) and PL (3); column 4 the spool position xv.

Laws (Hopsan's component in our words): each metering edge is a turbulent orifice of area C_q pi d x_open, the
spool a second-order lag (omega_h, delta_h) of the command limited to +-x_vmax; the LS port takes the pressure of
the work port fed from P (p_A for xv >= 0, p_B below). dcsim: LoadSensingValve43 with the same parameters, every
law the same except: (i) the edge law has a laminar core below dp_lin = 1e3 Pa (1 % of the smallest drop of the
test, 0.39 bar, so it changes no flow by more than 1e-4); (ii) the LS selection is a smooth step over x_ls = 1e-5 m,
where at the switch itself p_A = p_B (the symmetric underlapped centre), so nothing jumps; (iii) Hopsan's LS port
imposes p_load on its 1 L volume and makes the flow for that out of nothing; dcsim's LS port is taken as a signal
(ls_port: signal), the pressure Hopsan's sensor reads there, and the volume with its zero flow source is left out
(it influences nothing in Hopsan either); (iv) Hopsan's volumes are TLM nodes with a numerical damping alpha = 0.1,
dcsim's are capacitances (Volume: dp/dt = beta / V sum Q). Hopsan clamps negative pressures to 0 (none occur).

Start: Hopsan's spool filter starts at xv = 0 with its previous input 0, and its trapezoidal (Tustin) update turns
the command's value of -5e-3 m at t = 0 into a ramp from 0 over the first step (1 ms); the dcsim command does the
same (a 1 ms ramp), so the first 50 ms of xv are Hopsan's. Volumes start at 0 Pa as in the model file.

Window: all of 0..10 s; steady values at 0.9 s (xv = -5 mm) and 9.99 s (xv = +5 mm, the soft step's end).

Figures (validation/run.py): RMS 0.28 % (p_A), 0.085 % (p_B, p_LS), 0.006 % (xv) of range; steady values within
0.01 %. The largest errors, 12.7 % (p_A) and 3.6 % (p_B, p_LS) of range, are the first logged sample (t = 5 ms,
the empty volumes filling while the spool has moved 0.4 mm; Hopsan's TLM volumes and its log times, rounded to
1 ms); after 0.1 s no error exceeds 0.27 % of range (at the switch of p_LS from B to A, t = 5.5 s).
"""
from __future__ import annotations

import numpy as np

from dcsim.api import Model
from dcsim.components import LaminarOrifice, LoadSensingValve43, PressureSource, Volume
from dcsim.core.component import System
from dcsim.cycles.cycle import Cycle
from dcsim.cycles.signals import Table

NAME = "4/3 load-sensing valve (Hydraulic43LoadSensingValveTest)"
DATA = "Hydraulic43LoadSensingValveTest.hvd"
COLUMNS = {"volA.p": 1, "volB.p": 2, "valve.p_load": 3, "valve.xv": 4}  # dcsim variable -> .hvd column
SCORED = {"volA.p": "p_A", "volB.p": "p_B", "valve.p_load": "p_LS", "valve.xv": "spool position"}
SIGN = {}  # same conventions: pressures; xv > 0 opens P -> A in both
STEADY = {var: [0.9, 9.99] for var in SCORED}

X0, X_STEP, T0, T1 = -5e-3, 1e-2, 1.0, 10.0  # the soft step of the model file


def command() -> Table:
    """The spool command as Hopsan's filter sees it: 0 at t = 0, -5 mm from 1 ms on, the soft step from 1 s."""
    t = np.linspace(T0, T1, 200)
    soft = X0 + 0.5 * X_STEP * (1 - np.cos(np.pi * (t - T0) / (T1 - T0)))
    return Table([0.0, 1e-3, *t], [0.0, X0, *soft])


def model() -> Model:
    s = System("hopsan_ls_valve")
    s.add(PressureSource("supply", p=1e7))
    s.add(PressureSource("tank", p=1e5))
    s.add(LoadSensingValve43("valve", Cq=0.67, rho=890.0, d=0.01, x_vmax=0.01, omega_h=100.0, delta_h=1.0,
                             x_PA=-1e-6, x_PB=-1e-6, x_AT=-1e-6, x_BT=-1e-6, dp_lin=1e3, actuation="input",
                             ls_port="signal"))
    s.add(Volume("volA", V=1e-4, beta=1e9, p0=0.0))
    s.add(Volume("volB", V=1e-4, beta=1e9, p0=0.0))
    s.add(LaminarOrifice("orifice", K_c=1e-10))
    s.connect("supply.A", "valve.P")
    s.connect("tank.A", "valve.T")
    s.connect("valve.A", "volA.A", "orifice.B")
    s.connect("valve.B", "volB.A", "orifice.A")
    return Model(s)


def simulate():
    cycle = Cycle("hopsan_ls_valve", 10.0, 1e-3, signals={"valve.x_ref": command()})
    return model().simulate(cycle, steady_start=False, rtol=1e-7, atol=1e-8)


def window(t: np.ndarray) -> np.ndarray:
    return np.ones_like(t, dtype=bool)
