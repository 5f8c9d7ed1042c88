"""Issue 15 item 6 (part): a measured shaft speed replayed as an input (ShaftSpeed option speed: input)."""
from __future__ import annotations

import math

import numpy as np

from dcsim.api import Model
from dcsim.cycles.cycle import Cycle
from dcsim.cycles.signals import Constant, Ramp, Sum
from dcsim.studies.diagnosis import DEFAULT_MODEL


def test_replayed_shaft_speed_drives_the_pumps_and_the_ledger_uses_it():
    m = Model.load(DEFAULT_MODEL, {"shaft.speed": "input"})
    assert "shaft.n_in" in m.dae.u_names
    n_in = Sum([Constant(1500 * math.pi / 30), Ramp(0.0, -300 * math.pi / 30, 0.1, 0.2)])  # a 300 rpm droop
    cyc = Cycle("droop", 0.4, 0.01, signals={"shaft.n_in": n_in, "load.F_ext": Constant(30e3),
                                             "ctrl.x_ref": Constant(0.1), "ctrl.v_ref": Constant(0.0)})
    sol = m.simulate(cyc)
    t = np.asarray(sol.t)
    omega = np.asarray(n_in.value(t))
    # the pump's ideal flow is eps V_max omega with the replayed omega (1500 -> 1200 rpm), not the parameter n
    q = np.asarray(sol["pump.Q_ideal"])
    eps = np.asarray(sol["pump.eps"])
    V = m.component("pump").values["V_max"]
    assert np.allclose(q, eps * V * omega, rtol=1e-6, atol=1e-12)
    assert omega[-1] / omega[0] < 0.81  # the speed fell by 20 %
    # the charge pump delivers V_cp omega: at the lower speed it no longer makes up its 0.3 L/min leakage, and
    # the low-pressure line (the accumulator) starts to fall
    acc = np.asarray(sol["acc.p"])
    assert acc[-1] < acc[np.searchsorted(t, 0.1)] - 50.0
    # the default keeps the parameter: no input, the same speed throughout
    assert "shaft.n_in" not in Model.load(DEFAULT_MODEL).dae.u_names
