"""Hydraulic capacitances, restrictions and boundaries.

Hopsan's rule keeps the DAE index 1: every node owns a capacitance (a volume with a pressure state) or is algebraic
with a non-vanishing conductance. Flow through a port is positive into the component.
"""
from __future__ import annotations

from dcsim.core.component import Component, Param
from dcsim.core.ports import ROTATIONAL
from dcsim.core import smooth
from dcsim.components.fluid import BULK_MODULUS_OPTION, BULK_MODULUS_PARAMS, effective_bulk_modulus, fluid_param
from dcsim.components.partials import HydraulicOnePort, HydraulicTwoPort


class Volume(HydraulicOnePort):
    """A fixed oil volume with a pressure state: dp/dt = beta_eff(p) / V * sum(Q in).

    Option bulk_modulus: 'constant' (beta_eff = beta) or 'entrained_air' (fluid.bulk_modulus_entrained_air with
    the air fraction x_air at atmospheric pressure). Stored power p V / beta_eff dp/dt = p * sum(Q in) exactly.
    """

    params = {
        "V": Param("m3", doc="oil volume", bounds=(1e-9, None)),
        "beta": fluid_param("beta", "effective bulk modulus (of the liquid, with entrained_air)", required=True),
        "p0": Param("Pa", 1e5, "initial pressure"),
        **BULK_MODULUS_PARAMS,
    }
    options = {**BULK_MODULUS_OPTION}

    def build(self):
        V = self.par("V")
        p = self.state("p", "Pa", start=self.par("p0"), nominal=1e7)
        beta = effective_bulk_modulus(self, p)
        a = self.oil_port(p=p)
        dp = beta / V * a.Q
        self.der(p, dp)
        self.stored("compression", p * V / beta * dp)
        if self.opt("bulk_modulus") != "constant":
            self.output("beta_eff", beta, "Pa")


class Orifice(HydraulicTwoPort):
    """Sharp-edged orifice Q = Cd A sqrt(2 |dp| / rho) sign(dp), regular below dp_lin (laminar core)."""

    params = {
        "A": Param("m2", doc="opening area", bounds=(0, None)),
        "Cd": Param("1", 0.7, "discharge coefficient"),
        "rho": fluid_param("rho"),
        "dp_lin": Param("Pa", 0.2e5, "pressure drop below which the law turns laminar (regularisation)"),
    }

    def build(self):
        a, b = self.oil_ports()
        dp = a.p - b.p
        q = self.par("Cd") * self.par("A") * smooth.sqrt(2 / self.par("rho")) * smooth.reg_sqrt(dp, self.par("dp_lin"))
        self.flow_law(a, b, a.Q - q, "orifice law")
        self.loss("lines", a.Q * dp)


class PressureSource(HydraulicOnePort):
    """An ideal pressure source (a tank at 0 bar gauge is one): fixes the pressure at its port."""

    params = {"p": Param("Pa", 0.0, "pressure")}

    def build(self):
        a = self.oil_port(p=self.par("p"))
        self.power_in("pressure_source", -a.p * a.Q)  # flow leaving the source carries p*Q into the system
        self.output("Q_out", -a.Q, "m3/s")


class Tank(PressureSource):
    """Reservoir at ambient pressure (0 Pa gauge)."""

    params = {"p": Param("Pa", 0.0, "tank pressure (gauge)")}


class ShaftSpeed(Component):
    """A driving shaft held at speed n (the diesel engine with its gearbox); every pump on it shares its torque."""

    params = {"n": Param("rad/s", doc="shaft speed", bounds=(0, None))}
    ports_doc = {"flange": "rotational port to the pumps"}

    def build(self):
        omega = self.par("n")
        f = self.port("flange", ROTATIONAL, omega=omega)
        torque = -f.M  # torque the shaft delivers to the pumps
        self.output("M", torque, "N*m")
        self.power_in("shaft_in", torque * omega)


class FlowSource(HydraulicOnePort):
    """An ideal flow source: delivers Q (parameter Q0 plus the cycle input Q) out of its port A."""

    params = {"Q0": Param("m3/s", 0.0, "constant part of the delivered flow")}
    ports_doc = {"A": "hydraulic port (flow leaves here)"}

    def build(self):
        q = self.par("Q0") + self.input("Q", "m3/s", nominal=1e-3)
        a = self.oil_port(through=-q)
        self.power_in("flow_source", a.p * q)
