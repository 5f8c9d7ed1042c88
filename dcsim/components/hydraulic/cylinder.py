"""Differential cylinder with two compressible chambers and a massless piston.

The stroke x (0 = retracted) and rod velocity v come through the rod port from whatever moves the rod (a mass, a
linkage); the cylinder owns only its chamber pressures, so it never adds a second position state (index 2).
Chamber volumes V_A = V_A0 + A_A x, V_B = V_B0 + A_B (stroke - x); alpha = A_B / A_A. The rod port force F is the
force the load exerts on the rod (positive along +x, into the component).

Options
- friction: 'none'; 'stribeck', F_R = f_v v + sign(v) (F_C + F_H exp(-c_H |v|)) (Eq. 4); 'stribeck_shaped', the
  decay exp(-(c_H |v|)^delta_S) (1: Eq. 4, 2: Gaussian); sign(v) -> tanh(gamma v), |v| -> v tanh(gamma v) (Eq. 5).
- leakage: 'none'; 'gap', seal gap h from f_v = pi d_K l_G mu / h (Eq. 6) and Q_L = pi d_K h / 2 (v + h^2 /
  (6 l_G mu) (p_A - p_B)) from A to B (Eq. 7); 'laminar', Q_L = G_leak (p_A - p_B) (a worn seal, independent of
  f_v); 'power', Q_L = G_leak dp (|dp| / dp_leak_ref)^(n_leak - 1) (1 laminar, 0.5 turbulent: a broken seal).
- end_stops: 'none' or 'smooth': spring k_stop (s_0 - s_1) on the penetrations s_0 = smooth_pos(-x, w_stop),
  s_1 = smooth_pos(x - stroke, w_stop), and damping -d v weighted by ds/dx of each stop (engaged exactly where the
  spring's stiffness is). stop_damping 'restitution' (default): d = 2 zeta_stop sqrt(k_stop m_stop), zeta_stop = 2
  near inelastic (a cushioned end); 'coefficient': d = d_stop.
- bulk_modulus: 'constant' or 'entrained_air' (dcsim.components.fluid), for both chambers.

Energy (Eq. 8, with the chamber pressures): loss 'cylinder' = F_R v + Q_L (p_A - p_B) + end-stop damping;
stored = compression of both chambers + end-stop spring ('end_stop'); out = rod power -F v. The end stops'
rebound against zeta_stop: docs/developer/modelling_notes.md#differentialcylinder.
"""
from __future__ import annotations

import math

import casadi as cs

from dcsim.components.fluid import BULK_MODULUS_OPTION, BULK_MODULUS_PARAMS, effective_bulk_modulus, fluid_param
from dcsim.core import smooth
from dcsim.core.component import Component, ModelError, Option, Param
from dcsim.core.ports import HYDRAULIC, SIGNAL, TRANSLATIONAL


class DifferentialCylinder(Component):
    params = {
        "d_K": Param("m", doc="piston (bore) diameter", bounds=(0, None), positive=True),
        "d_R": Param("m", doc="rod diameter", bounds=(0, None)),
        "stroke": Param("m", doc="stroke", bounds=(0, None), positive=True),
        "V_A0": Param("m3", 0.1e-3, "dead volume of chamber A incl. its hoses", bounds=(1e-9, None)),
        "V_B0": Param("m3", 0.1e-3, "dead volume of chamber B incl. its hoses", bounds=(1e-9, None)),
        "beta": fluid_param("beta"),
        "pA0": Param("Pa", 20e5, "initial pressure in A"),
        "pB0": Param("Pa", 20e5, "initial pressure in B"),
        # friction: stribeck (Eq. 4-5)
        "f_v": Param("N*s/m", 5e3, "viscous friction coefficient (Eq. 4; also sets the gap height, Eq. 6)",
                     bounds=(1e-6, None)),
        "F_C": Param("N", 500.0, "Coulomb friction force (Eq. 4)", bounds=(0, None)),
        "F_H": Param("N", 500.0, "static friction force above Coulomb (Eq. 4)", bounds=(0, None)),
        "c_H": Param("s/m", 50.0, "decay of the static friction with speed (Eq. 4)", bounds=(0, None)),
        "delta_S": Param("1", 1.0, "shape exponent of the Stribeck decay exp(-(c_H |v|)^delta_S) (friction: "
                                   "stribeck_shaped; 1 is Eq. 4, 2 a Gaussian curve; Armstrong-Helouvry 1994)",
                         bounds=(1.0, 3.0)),
        "gamma": Param("s/m", 1000.0, "sign smoothing of Eq. 5, tanh(gamma v)", bounds=(1.0, None)),
        # leakage: gap (Eq. 6-7)
        "l_G": Param("m", 0.02, "total seal gap length (Eq. 6-7)", bounds=(1e-6, None)),
        "mu": fluid_param("mu", "dynamic oil viscosity (Eq. 6-7)"),
        # leakage: laminar
        "G_leak": Param("m3/s/Pa", 0.0, "internal leakage conductance A -> B (leakage: laminar; power: at dp_leak_ref)",
                        bounds=(0, None)),
        # leakage: power (between laminar, n = 1, and turbulent, n = 0.5)
        "n_leak": Param("1", 1.0, "leakage exponent Q ~ |dp|^n (leakage: power): 1 laminar .. 0.5 turbulent",
                        bounds=(0.3, 1.2)),
        "dp_leak_ref": Param("Pa", 100e5, "pressure difference at which G_leak holds (leakage: power)",
                             bounds=(1.0, None)),
        # end stops
        "k_stop": Param("N/m", 1e9, "end-stop stiffness", bounds=(0, None)),
        "d_stop": Param("N*s/m", 1e6, "end-stop damping inside the contact zone (stop_damping: coefficient)",
                        bounds=(0, None)),
        "zeta_stop": Param("1", 2.0, "end-stop damping ratio for m_stop (stop_damping: restitution): 2 is near "
                                     "inelastic (restitution 0.03), a cushioned end", bounds=(0.0, None)),
        "m_stop": Param("kg", 1000.0, "moving mass reduced to the rod that the stop brakes (stop_damping: "
                                      "restitution)", bounds=(1e-6, None)),
        "w_stop": Param("m", 1e-4, "end-stop smoothing width (softplus of the penetration)", bounds=(1e-9, None)),
        **BULK_MODULUS_PARAMS,
    }
    options = {
        "friction": Option("none", "friction model", ("none", "stribeck", "stribeck_shaped")),
        "leakage": Option("none", "internal leakage model", ("none", "gap", "laminar", "power")),
        "end_stops": Option("none", "end stops at x = 0 and x = stroke", ("none", "smooth")),
        "stop_damping": Option("restitution", "end-stop damping from zeta_stop and m_stop, or d_stop as given",
                               ("restitution", "coefficient")),
        **BULK_MODULUS_OPTION,
    }
    ports_doc = {"A": "piston-side chamber", "B": "rod-side (annulus) chamber", "rod": "rod (stroke x, velocity v)",
                 "F": "hydraulic force p_A A_A - p_B A_B (signal out)"}

    def check_values(self, values: dict) -> None:
        if values["d_R"] >= values["d_K"]:  # the annulus area A_B = pi/4 (d_K^2 - d_R^2) would be <= 0
            raise ModelError(f"{self.describe()}: rod d_R = {values['d_R'] * 1e3:g} mm is not smaller than the bore "
                             f"d_K = {values['d_K'] * 1e3:g} mm (the annulus area would be <= 0)")

    def areas(self):
        A_A = math.pi / 4 * self.par("d_K") ** 2
        A_B = A_A - math.pi / 4 * self.par("d_R") ** 2
        return A_A, A_B

    def build(self):
        pA = self.state("pA", "Pa", start=self.par("pA0"), nominal=1e7)
        pB = self.state("pB", "Pa", start=self.par("pB0"), nominal=1e7)
        a, b = self.port("A", HYDRAULIC, p=pA), self.port("B", HYDRAULIC, p=pB)
        rod = self.port("rod", TRANSLATIONAL)
        x, v = rod.x, rod.v
        A_A, A_B = self.areas()
        V_A = self.par("V_A0") + A_A * x
        V_B = self.par("V_B0") + A_B * (self.par("stroke") - x)
        beta_A, beta_B = effective_bulk_modulus(self, pA), effective_bulk_modulus(self, pB)
        q_leak = self.leakage(v, pA, pB)  # from A to B across the piston
        dpA = beta_A / V_A * (a.Q - A_A * v - q_leak)
        dpB = beta_B / V_B * (b.Q + A_B * v + q_leak)
        self.der(pA, dpA)
        self.der(pB, dpB)
        f_fric = self.friction(v)
        f_spring, f_damp = self.end_stop(x, v)
        f_stop = f_spring + f_damp
        f_hyd = pA * A_A - pB * A_B
        self.eq(rod.F + f_hyd - f_fric + f_stop, "piston force balance")  # massless piston
        self.output("F_hyd", f_hyd, "N")
        self.port("F", SIGNAL, s=f_hyd)  # hydraulic force signal for a controller
        self.output("F_friction", f_fric, "N")
        self.output("Q_leak", q_leak, "m3/s")
        self.output("alpha", A_B / A_A, "1")
        self.output("Q_diff", (A_A - A_B) * v, "m3/s")  # differential flow (1 - alpha) A_K xdot
        if self.opt("end_stops") != "none":
            self.output("F_stop", f_stop, "N")
            self.stored("end_stop", -f_spring * v)  # conservative spring: -F v = dE/dt
        # rod power delivered to the load (Eq. 14 P_e): -F_rod v = (f_hyd - f_fric + f_stop) v
        self.power_out("actuator_out", (f_hyd - f_fric + f_stop) * v)
        if self.opt("friction") != "none" or self.opt("leakage") != "none" or self.opt("end_stops") != "none":
            self.loss("cylinder", f_fric * v + q_leak * (pA - pB) - f_damp * v)  # Eq. 8 (+ end-stop damping)
        self.stored("compression", pA * V_A / beta_A * dpA + pB * V_B / beta_B * dpB)
        if self.opt("bulk_modulus") != "constant":
            self.output("beta_A", beta_A, "Pa")
            self.output("beta_B", beta_B, "Pa")

    def friction(self, v):
        """Friction force F_R on the piston against positive v [N] (Eq. 4 smoothed by Eq. 5)."""
        if self.opt("friction") == "none":
            return 0.0
        from dcsim.losses.friction import stribeck_smooth

        shape = self.par("delta_S") if self.opt("friction") == "stribeck_shaped" else None
        return stribeck_smooth(v, self.par("f_v"), self.par("F_C"), self.par("F_H"), self.par("c_H"),
                               self.par("gamma"), shape)  # Eq. 4 + 5 (a generalised decay when shaped)

    def leakage(self, v, pA, pB):
        """Internal leakage Q_L from A to B [m3/s] through the seal gap (Eq. 6-7)."""
        if self.opt("leakage") == "none":
            return 0.0
        if self.opt("leakage") == "laminar":
            return self.par("G_leak") * (pA - pB)
        if self.opt("leakage") == "power":  # Q = G dp (|dp| / dp_ref)^(n - 1): laminar at n = 1, turbulent at 0.5
            dp = pA - pB
            dp_abs = smooth.smooth_abs(dp, 1e5) + 1e5  # rounded |dp|, >= 1 bar: finite slope through dp = 0
            return self.par("G_leak") * dp * (dp_abs / self.par("dp_leak_ref")) ** (self.par("n_leak") - 1.0)
        from dcsim.losses.friction import gap_height, gap_leakage

        d_K, l_G, mu = self.par("d_K"), self.par("l_G"), self.par("mu")
        h = gap_height(self.par("f_v"), d_K, l_G, mu)  # Eq. 6
        self.output("h_gap", h, "m")
        return gap_leakage(v, pA, pB, d_K, h, l_G, mu)  # Eq. 7

    def end_stop(self, x, v):
        """(spring force, damping force) of the end stops on the piston, positive along +x [N]."""
        if self.opt("end_stops") == "none":
            return 0.0, 0.0
        k, w = self.par("k_stop"), self.par("w_stop")
        if self.opt("stop_damping") == "coefficient":
            d = self.par("d_stop")
        else:  # from the damping ratio of the contact for the braked mass
            d = 2 * self.par("zeta_stop") * cs.sqrt(k * self.par("m_stop"))
        s0 = smooth.smooth_pos(-x, w)  # penetration beyond the retracted end
        s1 = smooth.smooth_pos(x - self.par("stroke"), w)  # beyond the extended end
        f_spring = k * (s0 - s1)
        # sqrt of d(softplus)/d(penetration), the local stiffness fraction: the local damping ratio is then the same
        # everywhere in the contact (0 exponentially far outside, 1 deep in contact)
        # (sqrt(logistic(z)) = exp(-softplus(-z) / 2), in a form without 0 * inf in its derivative)
        engaged = cs.exp(-0.5 * smooth.smooth_pos(x, w) / w) + cs.exp(
            -0.5 * smooth.smooth_pos(self.par("stroke") - x, w) / w)
        self.output("stop_penetration", s0 + s1, "m")
        return f_spring, -d * engaged * v

    def travel_limits(self) -> list[tuple]:
        """(variable, lower, upper, what to change) a run must stay within, a bound given as a number or as the
        name of a parameter (read from the run's own values): without end stops nothing in the
        equations holds the rod at 0 or stroke (the chamber volumes would go on shrinking), so the run layer
        stops a run that leaves the stroke (solve/limits.py). With end stops the stop force holds it."""
        if self.opt("end_stops") != "none":
            return []
        return [(f"{self.path}.rod.x", 0.0, f"{self.path}.stroke",
                 f"set {self.path}.end_stops: smooth (a stop then holds the rod) or keep the motion inside the "
                 f"stroke")]
