"""Hydraulic fluid properties: effective bulk modulus, density, viscosity as a function of temperature.

Viscosity follows the Ubbelohde-Walther relation used in ASTM D341, log10(log10(nu + 0.7)) = A - B log10(T), fitted
through two kinematic viscosities (by default ISO VG 46: 46 cSt at 40 degC and 6.8 cSt at 100 degC). This is the
one place where fluid properties are defined; components receive beta, rho and mu as parameters.
"""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass
class Fluid:
    beta: float = 1.4e9  # effective bulk modulus with hoses [Pa] (REFERENCE.md: 1.0-1.4e9 with hoses)
    rho: float = 860.0  # density [kg/m3]
    T: float = 313.15  # oil temperature [K]
    nu_40: float = 46e-6  # kinematic viscosity at 40 degC [m2/s]
    nu_100: float = 6.8e-6  # kinematic viscosity at 100 degC [m2/s]

    def _walther(self):
        t1, t2 = 313.15, 373.15
        y1 = math.log10(math.log10(self.nu_40 * 1e6 + 0.7))
        y2 = math.log10(math.log10(self.nu_100 * 1e6 + 0.7))
        b = (y1 - y2) / (math.log10(t2) - math.log10(t1))
        a = y1 + b * math.log10(t1)
        return a, b

    def nu(self, T: float | None = None) -> float:
        """Kinematic viscosity [m2/s] at temperature T [K]."""
        a, b = self._walther()
        T = self.T if T is None else T
        return (10 ** (10 ** (a - b * math.log10(T))) - 0.7) * 1e-6

    def mu(self, T: float | None = None) -> float:
        """Dynamic viscosity [Pa s]."""
        return self.nu(T) * self.rho

    def defaults(self) -> dict:
        """Values handed to components that declare these parameters."""
        return {"beta": self.beta, "rho": self.rho, "mu": self.mu(), "T": self.T}
