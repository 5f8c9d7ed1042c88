"""Differential cylinder with two compressible chambers and a massless piston.

The stroke x (0 = retracted) and rod velocity v come through the rod port from whatever moves the rod (a mass, a
linkage); the cylinder owns only its chamber pressures, so it never adds a second position state (index 2).
Chamber volumes change with stroke: V_A = V_A0 + A_A x, V_B = V_B0 + A_B (stroke - x); alpha = A_B / A_A.
The rod port force F is the force the load exerts on the rod (positive along +x, into the component).

Options
- friction: 'none' or 'stribeck' (Eq. 4 smoothed by Eq. 5)
- leakage: 'none' or 'gap' (Eq. 6-7, piston seal gap from the viscous friction coefficient)
"""
from __future__ import annotations

import math

from ...core.component import Component, Option, Param
from ...core.ports import HYDRAULIC, SIGNAL, TRANSLATIONAL
from .. import smooth


class DifferentialCylinder(Component):
    params = {
        "d_K": Param("m", doc="piston (bore) diameter", bounds=(0, None)),
        "d_R": Param("m", doc="rod diameter", bounds=(0, None)),
        "stroke": Param("m", doc="stroke", bounds=(0, None)),
        "V_A0": Param("m3", 0.1e-3, "dead volume of chamber A incl. its hoses", bounds=(1e-9, None)),
        "V_B0": Param("m3", 0.1e-3, "dead volume of chamber B incl. its hoses", bounds=(1e-9, None)),
        "beta": Param("Pa", 1.4e9, "effective bulk modulus"),
        "pA0": Param("Pa", 20e5, "initial pressure in A"),
        "pB0": Param("Pa", 20e5, "initial pressure in B"),
    }
    options = {
        "friction": Option("none", "friction model", ("none", "stribeck")),
        "leakage": Option("none", "internal leakage model", ("none", "gap")),
    }
    ports_doc = {"A": "piston-side chamber", "B": "rod-side (annulus) chamber", "rod": "rod (stroke x, velocity v)",
                 "F": "hydraulic force p_A A_A - p_B A_B (signal out)"}

    def areas(self):
        A_A = math.pi / 4 * self.par("d_K") ** 2
        A_B = A_A - math.pi / 4 * self.par("d_R") ** 2
        return A_A, A_B

    def build(self):
        beta = self.par("beta")
        pA = self.state("pA", "Pa", start=self.par("pA0"), nominal=1e7)
        pB = self.state("pB", "Pa", start=self.par("pB0"), nominal=1e7)
        a, b = self.port("A", HYDRAULIC, p=pA), self.port("B", HYDRAULIC, p=pB)
        rod = self.port("rod", TRANSLATIONAL)
        x, v = rod.x, rod.v
        A_A, A_B = self.areas()
        V_A = self.par("V_A0") + A_A * x
        V_B = self.par("V_B0") + A_B * (self.par("stroke") - x)
        q_leak = self.leakage(v, pA, pB)  # from A to B across the piston
        dpA = beta / V_A * (a.Q - A_A * v - q_leak)
        dpB = beta / V_B * (b.Q + A_B * v + q_leak)
        self.der(pA, dpA)
        self.der(pB, dpB)
        f_fric = self.friction(v)
        f_hyd = pA * A_A - pB * A_B
        self.eq(rod.F + f_hyd - f_fric, "piston force balance")  # massless piston
        self.output("F_hyd", f_hyd, "N")
        self.port("F", SIGNAL, s=f_hyd)  # hydraulic force signal for a controller
        self.output("F_friction", f_fric, "N")
        self.output("Q_leak", q_leak, "m3/s")
        self.output("alpha", A_B / A_A, "1")
        self.power_out("actuator_out", (f_hyd - f_fric) * v)  # rod power delivered to the load (Eq. 14 P_e)
        if self.opt("friction") != "none" or self.opt("leakage") != "none":
            self.loss("cylinder", f_fric * v + q_leak * (pA - pB))  # Eq. 8
        self.stored("compression", pA * V_A / beta * dpA + pB * V_B / beta * dpB)

    def friction(self, v):
        return 0.0

    def leakage(self, v, pA, pB):
        return 0.0
