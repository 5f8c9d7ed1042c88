"""Translational mechanics: a mass with gravity and an external load, a position sensor."""
from __future__ import annotations

from dcsim.core.component import Component, Param
from dcsim.core.ports import SIGNAL, TRANSLATIONAL


class Mass(Component):
    """Point mass moving along x (x up when g_x = 9.81): m dv/dt = F - m g_x - d v - F_ext.

    The flange force F is the force acting on the mass (positive along +x). F_ext is a cycle input (a process
    load, positive against +x). The mass owns the position state; it is kept at its start in a steady start.
    """

    params = {
        "m": Param("kg", doc="moved mass", bounds=(1e-6, None)),
        "g_x": Param("m/s2", 9.81, "gravity component against +x (9.81: x vertical up; 0: horizontal)"),
        "x0": Param("m", 0.0, "initial position"),
        "v0": Param("m/s", 0.0, "initial velocity"),
        "d": Param("N*s/m", 0.0, "viscous damping of the load's guides (mechanical side, outside the ledger)"),
    }
    ports_doc = {"flange": "connection to the rod (v, x, F)"}

    def build(self):
        m = self.par("m")
        x = self.state("x", "m", start=self.par("x0"), nominal=0.1, steady="fixed")
        v = self.state("v", "m/s", start=self.par("v0"), nominal=0.1)
        f_ext = self.input("F_ext", "N", nominal=1e4)
        flange = self.port("flange", TRANSLATIONAL, v=v, x=x)
        self.der(x, v)
        self.der(v, (flange.F - m * self.par("g_x") - self.par("d") * v - f_ext) / m)
        self.output("E_kin", 0.5 * m * v * v, "J")
        self.output("E_pot", m * self.par("g_x") * x, "J")


class PositionSensor(Component):
    """Reads the position at a translational port (no force) as a signal."""

    ports_doc = {"flange": "where the position is measured", "x": "position signal [m]"}

    def build(self):
        flange = self.port("flange", TRANSLATIONAL, through=0.0)
        self.port("x", SIGNAL, s=flange.x)
        self.port("v", SIGNAL, s=flange.v)
