"""Pilot operated check valve: pressure-flow characteristic in both directions (paper Fig. 6, used in Eq. 11).

Measured (ISO 4411) dp(Q) curves are described by polynomials of the flow, per direction and per temperature:
    normal direction A_E -> B_E (spring loaded poppet):   dp = p_open + a1 Q + a2 Q^2   for Q > 0
    reverse direction B_E -> A_E (poppet pilot-opened):   dp = b1 Q + b2 Q^2            for Q >= 0
Q and dp are magnitudes [m3/s, Pa]; coefficients are kept non-negative (a1, a2, b1, b2 >= 0) so that each curve
rises monotonically and has a unique inverse. Coefficients are interpolated linearly in T and clipped outside.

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
"""
from __future__ import annotations

import dataclasses
import itertools
from pathlib import Path

import numpy as np
import yaml

from dcsim.core.smooth import smooth_pos, smooth_step, sqrt
from dcsim.io.csvdata import DataError, convert, fit_quality, group_by_temperature, write_yaml
from dcsim.foundations.units import to_si

OPEN_WIDTH = 0.05e5  # Pa
REG_WIDTH = 100.0  # Pa
_NAMES = ("p_open", "a1", "a2", "b1", "b2")
_UNITS = {"p_open": ("Pa", "bar"), "a1": ("Pa*s/m3", "bar/(L/min)"), "a2": ("Pa*s2/m6", "bar/(L/min)^2"),
          "b1": ("Pa*s/m3", "bar/(L/min)"), "b2": ("Pa*s2/m6", "bar/(L/min)^2")}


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

    def __post_init__(self):
        self.temperatures = np.atleast_1d(np.asarray(self.temperatures, float))
        for name in _NAMES:
            setattr(self, name, np.broadcast_to(np.asarray(getattr(self, name), float), self.temperatures.shape))

    def coefficients(self, T) -> dict[str, float]:
        """Coefficients at temperature T [K] (a number), linear in T, clipped to the measured range."""
        return {n: float(np.interp(T, self.temperatures, getattr(self, n))) for n in _NAMES}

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

    def to_yaml(self, path, comment: str = "") -> None:
        doc = {"model": "pilot operated check valve, dp(Q) polynomials per direction (paper Fig. 6), "
                        "dcsim.losses.check_valve",
               "source": self.source,
               "open_width": f"{convert(self.open_width, 'Pa', 'bar'):.6g} bar",
               "reg_width": f"{convert(self.reg_width, 'Pa', 'bar'):.6g} bar",
               "temperatures": [f"{convert(T, 'K', 'degC'):.6g} degC" for T in self.temperatures]}
        for n in _NAMES:
            si, unit = _UNITS[n]
            doc[n] = [f"{convert(x, si, unit):.8g} {unit}" for x in getattr(self, n)]
        write_yaml(path, doc, comment)

    @classmethod
    def from_yaml(cls, path) -> "CheckValveCurve":
        d = yaml.safe_load(Path(path).read_text())
        coef = {n: [to_si(x, _UNITS[n][0]) for x in d[n]] for n in _NAMES}
        return cls(temperatures=[to_si(T, "K") for T in d["temperatures"]], **coef,
                   open_width=to_si(d.get("open_width", OPEN_WIDTH), "Pa"),
                   reg_width=to_si(d.get("reg_width", REG_WIDTH), "Pa"), source=str(d.get("source", "")))


def _lstsq_nonneg(A, y):
    """Least squares with all coefficients >= 0: try every set of coefficients pinned to 0 (2-3 unknowns)."""
    best, n = None, A.shape[1]
    for k in range(n + 1):
        for free in itertools.combinations(range(n), n - k):
            coef = np.zeros(n)
            if free:
                coef[list(free)] = np.linalg.lstsq(A[:, free], y, rcond=None)[0]
            if np.all(coef >= 0):
                cost = float(np.sum((A @ coef - y) ** 2))
                if best is None or cost < best[0]:
                    best = (cost, coef)
    return best[1]  # every feasible candidate is admissible, so the cheapest one is the constrained optimum


def fit_check_valve(Q, dp, direction, T, p_open=None, temperatures=None, source=""):
    """Fit both characteristics per temperature. Q [m3/s], dp [Pa] magnitudes, direction +1 normal / -1 reverse.

    p_open [Pa]: None fits it, a number fixes it. Normal-direction points with Q <= 0 (valve closed) are ignored.
    Returns (CheckValveCurve, report) with R2/RMS/worst per 'dp_normal' and 'dp_reverse'.
    """
    Q, dp, direction, T = np.broadcast_arrays(*(np.asarray(x, float) for x in (Q, dp, direction, T)))
    Q, dp = np.abs(Q), np.abs(dp)
    nominal, group = group_by_temperature(T, temperatures)
    normal, reverse = (direction > 0) & (Q > 0), direction < 0
    coef = {n: np.zeros(len(nominal)) for n in _NAMES}
    for m, T_m in enumerate(nominal):
        at = group == m
        where = f"at T = {T_m - 273.15:.1f} degC"
        n_free = 3 if p_open is None else 2
        for sel, need, label in ((normal & at, n_free, "normal (+1)"), (reverse & at, 2, "reverse (-1)")):
            if sel.sum() < need + 1:
                raise DataError(f"{where}: {sel.sum()} points in the {label} direction, need at least {need + 1}")
        q, y = Q[normal & at], dp[normal & at]
        if p_open is None:
            coef["p_open"][m], coef["a1"][m], coef["a2"][m] = _lstsq_nonneg(np.column_stack([q ** 0, q, q * q]), y)
        else:
            coef["p_open"][m] = p_open
            coef["a1"][m], coef["a2"][m] = _lstsq_nonneg(np.column_stack([q, q * q]), y - p_open)
        q, y = Q[reverse & at], dp[reverse & at]
        coef["b1"][m], coef["b2"][m] = _lstsq_nonneg(np.column_stack([q, q * q]), y)
    curve = CheckValveCurve(nominal, **coef, source=source)
    stats = {}
    for name, sel, model in (("dp_normal", normal, curve.dp_normal), ("dp_reverse", reverse, curve.dp_reverse)):
        fitted = np.array([model(q, t) for q, t in zip(Q[sel], T[sel])])
        stats[name] = fit_quality(dp[sel], fitted, {"Q": Q[sel], "T": T[sel]})
    report = {"model": "pilot operated check valve dp(Q)", "n_points": int(normal.sum() + reverse.sum()),
              "n_params": (5 if p_open is None else 4) * len(nominal),
              **{key: {n: st[key] for n, st in stats.items()} for key in ("R2", "RMS", "worst")},
              "units": {"dp_normal": "Pa", "dp_reverse": "Pa", "Q": "m3/s", "T": "K"}}
    if p_open is not None:
        report["note"] = f"opening pressure fixed at {convert(p_open, 'Pa', 'bar'):.4g} bar"
    return curve, report
