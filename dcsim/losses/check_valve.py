"""Pilot operated check valve: pressure-flow characteristic in both directions (paper Fig. 6, used in Eq. 11).

Measured (ISO 4411) dp(Q) curves are described by polynomials of the flow, per direction and per temperature:
    normal direction A_E -> B_E (spring loaded poppet):   dp = p_open + a1 Q + a2 Q^2   for Q > 0
    reverse direction B_E -> A_E (poppet pilot-opened):   dp = b1 Q + b2 Q^2            for Q >= 0
Q and dp are magnitudes [m3/s, Pa]; coefficients are kept non-negative (a1, a2, b1, b2 >= 0) so that each curve
rises monotonically and has a unique inverse. Coefficients are interpolated linearly in T and clipped outside; a
file that names its oil (`oil:`) is read at the viscosity-equivalent temperature (dcsim.losses.oil).

For the DAE the inverse is given in closed form, smooth, for numpy and CasADi:
    flow_normal(dp)  = step(y) * 2 y+ / (a1 + sqrt(a1^2 + 4 a2 y+)),  y = dp - p_open,  y+ = smooth_pos(y, w)
        zero (exponentially) below p_open, opening smoothly over w = open_width (0.05 bar, 1/30 of the NG10
        opening pressure): the step closes the valve, y+ keeps the root real; above the opening it inverts the
        polynomial to within w^2 / (4 y) in pressure (about 0.7 % of the flow at 10 L/min, 0.05 % at 30 L/min).
    flow_reverse(dp) = 2 dp / (b1 + sqrt(b1^2 + 4 b2 sqrt(dp^2 + w_r^2)))
        the odd inverse of dp = b1 Q + b2 Q |Q|: flow in either direction through the opened valve, with a
        linear core |dp| < w_r = reg_width (1 mbar) that keeps it regular at 0 even for b1 = 0; elsewhere |dp|
        is overestimated by w_r^2 / (2 |dp|) (0.2 % of the flow at 2 L/min for the NG10 data).
The rationalised root 2y/(a + sqrt(a^2 + 4 b y)) is the quadratic's root without the 0/0 of (-a + sqrt(...))/2b.

The fit of the coefficients to measurements and the writing of the curve's YAML are in
dcsim.studies.fitting.check_valve.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from dcsim.core.smooth import smooth_pos, smooth_step, sqrt
from dcsim.foundations.units import to_si
from dcsim.foundations.yamlfile import load_yaml
from dcsim.losses.oil import MapOil

OPEN_WIDTH = 0.05e5  # Pa
REG_WIDTH = 100.0  # Pa
COEFFICIENTS = ("p_open", "a1", "a2", "b1", "b2")
# (SI unit, unit of the YAML file) of each coefficient
COEFFICIENT_UNITS = {"p_open": ("Pa", "bar"), "a1": ("Pa*s/m3", "bar/(L/min)"),
                     "a2": ("Pa*s2/m6", "bar/(L/min)^2"), "b1": ("Pa*s/m3", "bar/(L/min)"),
                     "b2": ("Pa*s2/m6", "bar/(L/min)^2")}


@dataclasses.dataclass
class CheckValveCurve:
    temperatures: np.ndarray  # K, increasing
    p_open: np.ndarray  # Pa, one per temperature
    a1: np.ndarray  # Pa s/m3
    a2: np.ndarray  # Pa s2/m6
    b1: np.ndarray  # Pa s/m3
    b2: np.ndarray  # Pa s2/m6
    open_width: float = OPEN_WIDTH
    reg_width: float = REG_WIDTH
    source: str = ""
    oil: MapOil | None = None  # the oil it was measured with (dcsim.losses.oil), None: the model's own oil

    def __post_init__(self):
        self.temperatures = np.atleast_1d(np.asarray(self.temperatures, float))
        for name in COEFFICIENTS:
            setattr(self, name, np.broadcast_to(np.asarray(getattr(self, name), float), self.temperatures.shape))

    def coefficients(self, T) -> dict[str, float]:
        """Coefficients at temperature T [K] (a number), linear in T, clipped to the measured range."""
        return {n: float(np.interp(T, self.temperatures, getattr(self, n))) for n in COEFFICIENTS}

    def dp_normal(self, Q, T):
        c = self.coefficients(T)
        return c["p_open"] + c["a1"] * Q + c["a2"] * Q * Q

    def dp_reverse(self, Q, T):
        c = self.coefficients(T)
        return c["b1"] * Q + c["b2"] * Q * Q

    def flow_normal(self, dp, T):
        """Flow A_E -> B_E [m3/s] >= 0 for a pressure drop dp = p_AE - p_BE [Pa]; smooth inverse of dp_normal."""
        c = self.coefficients(T)
        y = dp - c["p_open"]
        y_pos = smooth_pos(y, self.open_width)
        return smooth_step(y, self.open_width) * 2.0 * y_pos / (c["a1"] + sqrt(c["a1"] ** 2 + 4.0 * c["a2"] * y_pos))

    def flow_reverse(self, dp, T):
        """Flow B_E -> A_E [m3/s] through the pilot-opened valve for dp = p_BE - p_AE [Pa]; odd in dp."""
        c = self.coefficients(T)
        mag = sqrt(dp * dp + self.reg_width ** 2)
        return 2.0 * dp / (c["b1"] + sqrt(c["b1"] ** 2 + 4.0 * c["b2"] * mag))

    @classmethod
    def from_yaml(cls, path) -> "CheckValveCurve":
        """The curve a fit wrote (dcsim.studies.fitting.write_check_valve_yaml)."""
        d = load_yaml(path)
        coef = {n: [to_si(x, COEFFICIENT_UNITS[n][0]) for x in d[n]] for n in COEFFICIENTS}
        return cls(temperatures=[to_si(T, "K") for T in d["temperatures"]], **coef,
                   open_width=to_si(d.get("open_width", OPEN_WIDTH), "Pa"),
                   reg_width=to_si(d.get("reg_width", REG_WIDTH), "Pa"), source=str(d.get("source", "")),
                   oil=MapOil.from_mapping(d.get("oil"), str(path)))
