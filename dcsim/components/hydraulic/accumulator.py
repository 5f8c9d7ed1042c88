"""Gas (bladder / piston) accumulator: the low-pressure source of Fig. 1 (item 5), with the charge pump.

Gas law, polytropic, with absolute pressures (model pressures are gauge, p_abs = p + p_atm):

    (p_gas + p_atm) V_gas^kappa = (p0 + p_atm) V0^kappa,   kappa = 1 isothermal ... 1.4 adiabatic (nitrogen)

p0 is the precharge (gas pressure when the accumulator holds no oil), V0 the gas volume at precharge (the nominal
size). Above precharge the oil volume is V_oil = V0 - V_gas = V0 (1 - ((p0 + p_atm) / (p + p_atm))^(1/kappa)).
Below precharge the accumulator is empty and only a small oil volume V_dead (the port and the fitting, bulk
modulus beta) sets the port pressure. Both parts in one smooth, strictly increasing function of the pressure:

    V(p) = V0 (1 - (P0 / P)^(1/kappa)) + V_dead / beta (p - p0),   P = P0 + smooth_pos(p + p_atm - P0, dp_knee)

with P0 = p0 + p_atm. smooth_pos is a softplus: P differs from the absolute pressure by dp_knee exp(-(p - p0) /
dp_knee) above precharge (exact gas law a few dp_knee above p0) and the gas part vanishes exponentially below it,
so the oil volume in the accumulator never goes negative; the dead-volume part is the compression of the port
oil.

State. The accumulator owns its port pressure p as the state (nominal 1e7 Pa, like every other node), not the oil
volume: dp/dt = Q / C(p) with the capacitance C = dV/dp > 0 written out analytically. Then dV/dt = Q holds
exactly (oil volume is conserved), the gas volume V_gas = V0 (P0 / P)^(1/kappa) stays positive for any pressure
without a separate limit, the knee at precharge is resolved by the pressure tolerance (an oil-volume state would
need a tolerance of 1e-12 m3 there), and the start is simply p_init. Outputs: p, V_oil, V_gas, p_gas, Q, C.

Energy: stored power p Q = p dV/dt (the gas compression work, reversible in this model, plus the tiny
compression of the dead volume), so the ledger closes exactly. In a steady start the pressure is kept at p_init
(the charge state is a choice, like a position).

Design variables: V0 and p0 (bounds in the model's `design:` mapping, e.g. acc.V0: [0.5 L, 10 L]).
"""
from __future__ import annotations

from dcsim.core.component import Param
from dcsim.core import smooth
from dcsim.components.fluid import P_ATM, fluid_param
from dcsim.components.partials import HydraulicOnePort


class Accumulator(HydraulicOnePort):
    params = {
        "V0": Param("m3", doc="nominal size: gas volume at precharge (design variable)", bounds=(1e-6, None)),
        "p0": Param("Pa", doc="precharge (gauge) gas pressure of the empty accumulator (design variable)",
                    bounds=(0.0, None)),
        "kappa": Param("1", 1.0, "polytropic exponent: 1 isothermal .. 1.4 adiabatic", bounds=(1.0, 1.4)),
        "p_init": Param("Pa", doc="initial (gauge) pressure"),
        "V_dead": Param("m3", 0.05e-3, "oil volume of port and fitting (sets the pressure when empty)",
                        bounds=(1e-9, None)),
        "beta": fluid_param("beta", "bulk modulus of the dead oil volume"),
        "p_atm": Param("Pa", P_ATM, "atmospheric pressure (the gas law uses absolute pressures)"),
        "dp_knee": Param("Pa", 0.2e5, "smoothing width of the transition at precharge", bounds=(1.0, None)),
    }
    ports_doc = {"A": "oil port"}

    def build(self):
        V0, kappa, p_atm = self.par("V0"), self.par("kappa"), self.par("p_atm")
        P0 = self.par("p0") + p_atm
        V_d_beta = self.par("V_dead") / self.par("beta")
        w = self.par("dp_knee")
        p = self.state("p", "Pa", start=self.par("p_init"), nominal=1e7, steady="fixed")
        a = self.oil_port(p=p)
        # P = P0 + softplus(p_abs - P0) over dp_knee, and its derivative (the logistic function)
        diff = p + p_atm - P0
        P = P0 + smooth.smooth_pos(diff, w)
        dP_dp = 0.5 * (1 + smooth.tanh(0.5 * diff / w))
        ratio = (P0 / P) ** (1 / kappa)
        V_gas = V0 * ratio  # > 0 for every p
        V_oil = V0 - V_gas  # >= 0: oil in the accumulator
        C = V0 / kappa * ratio / P * dP_dp + V_d_beta  # dV/dp of V(p) above
        dp = a.Q / C
        self.der(p, dp)
        self.stored("accumulator", p * C * dp)  # = p dV/dt = p Q (gas compression work)
        self.output("Q", a.Q, "m3/s")  # into the accumulator
        self.output("V_oil", V_oil, "m3")
        self.output("V_gas", V_gas, "m3")
        self.output("p_gas", P - p_atm, "Pa")  # gas pressure (gauge); p0 while empty
        self.output("C", C, "m3/Pa")
