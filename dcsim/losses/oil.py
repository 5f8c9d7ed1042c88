"""The oil a loss map was measured with, and the temperature at which a map is read for a model's fluid.

Viscosity follows the Ubbelohde-Walther relation of ASTM D341, log10(log10(nu + 0.7)) = A - B log10(T) (nu in cSt,
T in K), through two kinematic viscosities at 40 and 100 degC. The same relation gives the model fluid's viscosity
(dcsim.components.fluid.Fluid) and a map oil's.

Why a map is read at a viscosity-equivalent temperature: the losses of a pump or a valve follow the oil's viscosity
(gap leakage ~ 1/mu, viscous drag ~ mu), not its temperature as such. A map measured with oil M at temperatures T_i
describes the unit at the viscosities nu_M(T_i); a model running oil F at temperature T sees nu_F(T), and the map is
read at T_map with nu_M(T_map) = nu_F(T). When the map does not say its oil, T_map = T (the same oil assumed).
A T_map outside the measured temperatures is held at the nearest one (the maps interpolate linearly and clip), and
one warning per map and temperature names the map and its range.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

from dcsim.foundations.units import to_si

T_40, T_100 = 313.15, 373.15  # K, the two reference temperatures of ISO viscosity data


def walther_constants(nu_40: float, nu_100: float) -> tuple[float, float]:
    """(A, B) of log10(log10(nu[cSt] + 0.7)) = A - B log10(T[K]) through nu_40 and nu_100 [m2/s]."""
    y1 = math.log10(math.log10(nu_40 * 1e6 + 0.7))
    y2 = math.log10(math.log10(nu_100 * 1e6 + 0.7))
    b = (y1 - y2) / (math.log10(T_100) - math.log10(T_40))
    return y1 + b * math.log10(T_40), b


def walther_nu(T: float, nu_40: float, nu_100: float) -> float:
    """Kinematic viscosity [m2/s] at T [K]."""
    a, b = walther_constants(nu_40, nu_100)
    return (10 ** (10 ** (a - b * math.log10(T))) - 0.7) * 1e-6


def walther_temperature(nu: float, nu_40: float, nu_100: float) -> float:
    """The temperature [K] at which the oil (nu_40, nu_100) has the kinematic viscosity nu [m2/s]."""
    a, b = walther_constants(nu_40, nu_100)
    return 10 ** ((a - math.log10(math.log10(nu * 1e6 + 0.7))) / b)


@dataclass(frozen=True)
class MapOil:
    """The oil of a measurement: its name and its viscosities at 40 and 100 degC [m2/s]."""
    name: str
    nu_40: float
    nu_100: float

    @classmethod
    def from_mapping(cls, raw, where: str) -> "MapOil | None":
        """`oil: {name: HLP32, nu_40: 32 cSt, nu_100: 5.4 cSt}` of a map file; None when the file has none."""
        if raw is None:
            return None
        if not isinstance(raw, dict) or not {"nu_40", "nu_100"} <= set(raw):
            raise ValueError(f"{where}: oil: expected {{name, nu_40, nu_100}} (viscosities at 40 and 100 degC), "
                             f"got {raw!r}")
        return cls(str(raw.get("name", "")), to_si(raw["nu_40"], "m2/s"), to_si(raw["nu_100"], "m2/s"))

    def describe(self) -> str:
        return f"{self.name} ({self.nu_40 * 1e6:.3g} cSt at 40 degC, {self.nu_100 * 1e6:.3g} cSt at 100 degC)"


def map_temperature(oil: MapOil | None, T: float, nu: float | None) -> float:
    """The temperature [K] at which a map measured with `oil` is read for a fluid at T [K] of viscosity nu [m2/s]
    (module docstring): viscosity-equivalent when both the map's oil and the fluid's viscosity are known."""
    if oil is None or nu is None:
        return float(T)
    return walther_temperature(nu, oil.nu_40, oil.nu_100)


_WARNED: set = set()


def check_range(what: str, source: str, temperatures, T_map: float, oil: MapOil | None = None,
                T_fluid: float | None = None) -> bool:
    """Warn once per (map, temperature) when T_map lies outside the measured temperatures; True when inside."""
    lo, hi = float(min(temperatures)), float(max(temperatures))
    if lo - 1e-6 <= T_map <= hi + 1e-6:
        return True
    key = (what, source, round(T_map, 3))
    if key not in _WARNED:
        _WARNED.add(key)
        oil_txt = f" with {oil.describe()}" if oil else ""
        equiv = (f" (the fluid at {T_fluid - 273.15:.1f} degC has the viscosity the map's oil has at "
                 f"{T_map - 273.15:.1f} degC)" if oil and T_fluid is not None else "")
        warnings.warn(f"{what} {source or '(no file)'}: measured{oil_txt} at {lo - 273.15:g}-{hi - 273.15:g} degC; "
                      f"the model reads it at {T_map - 273.15:.1f} degC{equiv}, outside that range: the map is held "
                      f"at {(lo if T_map < lo else hi) - 273.15:g} degC", UserWarning, stacklevel=3)
    return False
