"""Closed-loop position control of a displacement-controlled actuator.

The pump displacement is commanded from the reference velocity (feedforward: the flow the moving piston needs), a
proportional position loop, and a high-pass filtered load force feedback that damps the hydraulic resonance:

    v_cmd = v_ref + K_v (x_ref - x) - K_pf (F_hyd - F_lp),    eps = v_cmd A_ff / (V_max omega)

A pump-controlled cylinder is an oil spring driving a mass with almost no damping; a position loop alone is then
unstable (the resonance peak is unbounded), so the dynamic force feedback acts as an adjustable leakage that
vanishes in steady state (F_lp follows F_hyd with time constant tau_pf). For damping ratio zeta of a drive with
hydraulic stiffness K_h and mass m: K_pf = 2 zeta / sqrt(K_h m).
"""
from __future__ import annotations

from ...core.component import Component, Param
from ...core.ports import SIGNAL


class PositionController(Component):
    params = {
        "K_v": Param("1/s", 10.0, "position loop gain"),
        "K_pf": Param("m/(s*N)", 0.0, "dynamic force feedback gain (0: off)"),
        "tau_pf": Param("s", 0.05, "time constant of the force feedback's high-pass filter"),
        "A_ff": Param("m2", doc="feedforward area"),
        "V_max": Param("m3/rad", doc="pump maximum displacement"),
        "n": Param("rad/s", doc="pump shaft speed"),
    }
    ports_doc = {"x": "measured position [m] (signal in)", "F": "hydraulic force [N] (signal in)",
                 "eps_cmd": "displacement command (signal out)"}

    def build(self):
        x_ref = self.input("x_ref", "m", nominal=0.1)
        v_ref = self.input("v_ref", "m/s", nominal=0.1)
        meas = self.port("x", SIGNAL)
        force = self.port("F", SIGNAL)
        f_lp = self.state("F_lp", "N", start=0.0, nominal=1e4)
        self.der(f_lp, (force.s - f_lp) / self.par("tau_pf"))
        v_cmd = v_ref + self.par("K_v") * (x_ref - meas.s) - self.par("K_pf") * (force.s - f_lp)
        eps = v_cmd * self.par("A_ff") / (self.par("V_max") * self.par("n"))
        self.port("eps_cmd", SIGNAL, s=eps)
        self.output("error", x_ref - meas.s, "m")
        self.output("v_cmd", v_cmd, "m/s")


class SignalSource(Component):
    """A signal set by a parameter plus a cycle input: value = s0 + s(t)."""

    params = {"s0": Param("1", 0.0, "constant part")}
    ports_doc = {"y": "signal out"}

    def build(self):
        self.port("y", SIGNAL, s=self.par("s0") + self.input("s", "1"))
