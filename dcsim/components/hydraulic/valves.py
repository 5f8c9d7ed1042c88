"""Check valves and relief valves with smooth characteristics.

Every valve computes its flow from its pressure drop through one characteristic function, chosen by the option
`characteristic`: 'linear' (a lossless-like large conductance, for ideal circuits) or 'fitted' (the measured
polynomial characteristic of a YAML file, Eq. 11 / Fig. 6). Flow is positive from port A to port B.
"""
from __future__ import annotations

from ...core.component import Component, Option, Param
from ...core.ports import HYDRAULIC
from .. import smooth


class PilotCheckValve(Component):
    """Pilot operated check valve: opens in the normal direction A -> B above the opening pressure; the pilot
    pressure at X opens it in both directions (so the low-pressure chamber of a differential cylinder is connected
    to the low-pressure line in every quadrant, paper Fig. 1 item 3).

    Poppet force balance relative to the A side: the pilot piston (area ratio r to the seat) pushes with
    r (p_X - p_A); pressure and spring hold the poppet on its seat with (p_B - p_A) + p_open. The higher chamber
    thus opens the other chamber's valve, and only a large rise of p_B closes it again.
    """

    params = {
        "p_open": Param("Pa", 1.5e5, "opening (spring) pressure, normal direction A -> B"),
        "G": Param("m3/s/Pa", 60 / 60000 / 1e5, "conductance of the open valve (linear characteristic)"),
        "ratio": Param("1", 3.0, "pilot area ratio (pilot piston / seat)"),
        "width": Param("Pa", 0.5e5, "smoothing width of the normal-direction opening"),
        "pilot_width": Param("Pa", 2e5, "smoothing width of the pilot opening"),
    }
    options = {"characteristic": Option("linear", "pressure-flow characteristic", ("linear", "fitted")),
               "data": Option(None, "YAML file of a fitted check valve characteristic")}
    ports_doc = {"A": "inlet side (A_E, the low-pressure line)", "B": "outlet side (B_E, the cylinder chamber)",
                 "X": "pilot pressure (no flow)"}

    def build(self):
        a, b = self.port("A", HYDRAULIC), self.port("B", HYDRAULIC)
        x = self.port("X", HYDRAULIC, through=0.0)
        dp = a.p - b.p
        pilot = smooth.smooth_step(self.par("ratio") * (x.p - a.p) - (b.p - a.p) - self.par("p_open"),
                                   self.par("pilot_width"))
        q_normal, q_open = self.characteristic(dp)
        q = pilot * q_open + (1 - pilot) * q_normal
        self.eq(a.Q - q, "valve flow")
        self.eq(a.Q + b.Q, "no storage")
        self.output("Q", q, "m3/s")
        self.output("pilot_open", pilot, "1")
        self.loss("check_valves", q * dp)  # Eq. 11

    def characteristic(self, dp):
        """(normal-direction flow with the spring, flow when pilot-opened) as functions of dp = p_A - p_B."""
        G, p_open, w = self.par("G"), self.par("p_open"), self.par("width")
        if self.opt("characteristic") == "linear":
            return G * smooth.smooth_pos(dp - p_open, w), G * dp
        from ...losses.check_valve import CheckValveCharacteristic

        cv = CheckValveCharacteristic.from_yaml(self.opt("data"))
        return cv.flow_normal(dp), cv.flow_reverse(dp)


class ReliefValve(Component):
    """Pressure relief valve A -> B: closed below p_set, then flow rising with the override gradient G."""

    params = {
        "p_set": Param("Pa", doc="cracking pressure"),
        "G": Param("m3/s/Pa", 100 / 60000 / 20e5, "override conductance (flow per pressure above setting)"),
        "width": Param("Pa", 2e5, "smoothing width of cracking"),
    }
    ports_doc = {"A": "protected side", "B": "discharge side"}

    def build(self):
        a, b = self.port("A", HYDRAULIC), self.port("B", HYDRAULIC)
        dp = a.p - b.p
        p_set = self.par("p_set")
        # the step factor keeps the soft tail of smooth_pos from flowing backwards when dp < 0
        q = self.par("G") * smooth.smooth_pos(dp - p_set, self.par("width")) * smooth.smooth_step(dp, 0.5 * p_set)
        self.eq(a.Q - q, "relief flow")
        self.eq(a.Q + b.Q, "no storage")
        self.output("Q", q, "m3/s")
        self.loss("relief", q * dp)
