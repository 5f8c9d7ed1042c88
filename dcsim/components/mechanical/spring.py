"""A linear translational spring between two flanges, or between one flange and the fixed frame.

Its extension is s = x_a - x_b - x_free (x_b = 0 with end: fixed, the frame); it pulls flange a towards -x with
k s and flange b towards +x with k s. Through variables are positive into the component (the force the rest of the
circuit exerts on the spring), so F_a = k s and F_b = -k s (with end: fixed, the frame takes -k s). The power
F_a v_a + F_b v_b = d/dt (k s^2 / 2) is the spring's stored energy; mechanical energy stays outside the ledger, as
in Mass.

Hopsan's MechanicTranslationalSpring is a transmission-line element (a wave delay of one time step, impedance
k dt): in the continuous limit it is this spring.
"""
from __future__ import annotations

from dcsim.core.component import Component, Option, Param
from dcsim.core.ports import TRANSLATIONAL


class TranslationalSpring(Component):
    params = {"k": Param("N/m", doc="stiffness", bounds=(0, None)),
              "x_free": Param("m", 0.0, "x_a - x_b at which the spring is relaxed")}
    options = {"end": Option("fixed", "what flange b is: the fixed frame (x_b = 0) or a port 'b'",
                             ("fixed", "port"))}
    ports_doc = {"a": "flange a", "b": "flange b (end: port)"}

    def build(self):
        a = self.port("a", TRANSLATIONAL)
        x_b = 0.0
        if self.opt("end") == "port":
            b = self.port("b", TRANSLATIONAL)
            x_b = b.x
        extension = a.x - x_b - self.par("x_free")
        force = self.par("k") * extension
        self.eq(a.F - force, "spring force at a")
        if self.opt("end") == "port":
            self.eq(b.F + force, "spring force at b")
        self.output("F", force, "N")
        self.output("E", 0.5 * self.par("k") * extension * extension, "J")
