"""Rotational mechanics: a rotor inertia with viscous friction, a torque source, a torsion spring.

All three use the rotational port of dcsim's shafts (core.ports.ROTATIONAL: across omega in rad/s, through M in
N m, positive into the component), the port of ShaftSpeed's `flange` and DisplacementMachine's `shaft`, so a
machine can drive a rotor or be driven through one. Signs: M at a port is the torque the outside applies to the
component, counted positive in the direction of +omega; M omega is the power entering the component there.

Energy: the rotor's kinetic and spring energy are 'stored' terms, its friction a loss of kind 'shaft_friction'; a
torque source's power enters the ledger as 'torque_source'. A chain of a pressure source, a machine and a rotor
therefore closes its ledger without a ShaftSpeed.
"""
from __future__ import annotations

from dcsim.core.component import Component, Option, Param
from dcsim.core.ports import ROTATIONAL


class RotationalInertia(Component):
    """A rigid rotor: J domega/dt = M_a + M_b - B omega - k phi, dphi/dt = omega (Hopsan's
    MechanicRotationalInertia: moment of inertia J, viscous friction B and a spring k to the frame).

    Both flanges turn at the rotor's speed omega: a torque source or a machine on either flange accelerates it when
    its torque into the rotor is positive. The angle phi is kept at its start in a steady start (it only matters
    through k)."""

    params = {
        "J": Param("kg*m2", doc="moment of inertia", bounds=(1e-12, None)),
        "B": Param("N*m*s/rad", 0.0, "viscous friction to the frame (Hopsan's B)", bounds=(0, None)),
        "k": Param("N*m/rad", 0.0, "torsion spring to the frame (Hopsan's k; 0: a free rotor)", bounds=(0, None)),
        "omega0": Param("rad/s", 0.0, "initial speed"),
        "phi0": Param("rad", 0.0, "initial angle (the spring is relaxed at phi = 0)"),
    }
    ports_doc = {"flange_a": "rotor flange (omega, M into the rotor)", "flange_b": "second flange, same speed"}

    def build(self):
        omega = self.state("omega", "rad/s", start=self.par("omega0"), nominal=100.0)
        phi = self.state("phi", "rad", start=self.par("phi0"), nominal=1.0, steady="fixed")
        a = self.port("flange_a", ROTATIONAL, omega=omega)
        b = self.port("flange_b", ROTATIONAL, omega=omega)
        friction = self.par("B") * omega
        spring = self.par("k") * phi
        accel = (a.M + b.M - friction - spring) / self.par("J")
        self.der(phi, omega)
        self.der(omega, accel)
        self.stored("rotor_kinetic", self.par("J") * omega * accel)  # d/dt (J omega^2 / 2)
        self.stored("rotor_spring", spring * omega)  # d/dt (k phi^2 / 2)
        self.loss("shaft_friction", friction * omega)
        self.output("E_kin", 0.5 * self.par("J") * omega * omega, "J")
        self.output("M_friction", friction, "N*m")


class TorqueSource(Component):
    """An ideal torque source: applies T = T0 (+ the cycle input `<name>.T` with torque: input) to its flange, in
    the direction of +omega, whatever the speed (Hopsan's MechanicTorqueTransformer)."""

    params = {"T0": Param("N*m", 0.0, "torque applied to the flange (torque: input: its constant part)")}
    options = {"torque": Option("parameter", "the torque: the parameter T0, or T0 plus the cycle input '<name>.T'",
                                ("parameter", "input"))}
    ports_doc = {"flange": "where the torque is applied"}

    def build(self):
        torque = self.par("T0")
        if self.opt("torque") == "input":
            torque = torque + self.input("T", "N*m", nominal=100.0)
        f = self.port("flange", ROTATIONAL, through=-torque)  # the flange pushes back on the source with -T
        self.power_in("torque_source", torque * f.omega)
        self.output("T", torque, "N*m")
        self.output("omega", f.omega, "rad/s")


class RotationalSpring(Component):
    """A massless torsion shaft between two flanges: M = k phi + d (omega_a - omega_b), dphi/dt = omega_a -
    omega_b (the twist); flange_a takes the torque M in, flange_b hands it on (M_b = -M)."""

    params = {
        "k": Param("N*m/rad", doc="torsional stiffness", bounds=(1e-9, None)),
        "d": Param("N*m*s/rad", 0.0, "torsional damping", bounds=(0, None)),
        "phi0": Param("rad", 0.0, "initial twist"),
    }
    ports_doc = {"flange_a": "input flange", "flange_b": "output flange"}

    def build(self):
        twist = self.state("phi", "rad", start=self.par("phi0"), nominal=0.01)
        a = self.port("flange_a", ROTATIONAL)
        b = self.port("flange_b", ROTATIONAL)
        slip = a.omega - b.omega
        spring = self.par("k") * twist
        self.der(twist, slip)
        self.eq(a.M - (spring + self.par("d") * slip), "torsion law")
        self.eq(a.M + b.M, "no inertia")
        self.stored("shaft_spring", spring * slip)
        self.loss("shaft_friction", self.par("d") * slip * slip)
        self.output("M", a.M, "N*m")
