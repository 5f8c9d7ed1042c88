"""Physical domains and ports.

A domain lists the across variables (equal at a connection: pressure, velocity, angular speed, a signal value) and
the through variable (summing to zero at a connection: flow, force, torque). Sign convention, as in Modelica: a
through variable is positive *into* the component. The core knows domains only as this data; it never asks what a
domain means physically.
"""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Variable:
    """Name, SI unit and nominal magnitude of one port variable."""

    name: str
    unit: str
    nominal: float


@dataclass(frozen=True)
class Domain:
    name: str
    across: tuple[Variable, ...]
    through: Variable | None  # None: a signal, connections only equate values


HYDRAULIC = Domain("hydraulic", (Variable("p", "Pa", 1e7),), Variable("Q", "m3/s", 1e-3))
# The position travels with the velocity so that a massless part (a cylinder) can read the stroke of the body
# that owns it; both are equated at a connection.
TRANSLATIONAL = Domain(
    "translational", (Variable("v", "m/s", 0.1), Variable("x", "m", 0.1)), Variable("F", "N", 1e4)
)
ROTATIONAL = Domain("rotational", (Variable("omega", "rad/s", 100.0),), Variable("M", "N*m", 100.0))
SIGNAL = Domain("signal", (Variable("s", "1", 1.0),), None)


@dataclass
class Port:
    """A port of a component: its across expressions (by variable name) and its through expression."""

    owner: object  # the Component
    name: str
    domain: Domain
    across: dict = field(default_factory=dict)  # variable name -> casadi SX expression
    through: object = None  # casadi SX expression, positive into the component; None for signals

    @property
    def path(self) -> str:
        return f"{self.owner.path}.{self.name}"

    def __getattr__(self, item):
        # port.p, port.Q, port.v ... read like the physics
        across = self.__dict__.get("across", {})
        if item in across:
            return across[item]
        dom = self.__dict__.get("domain")
        if dom is not None and dom.through is not None and item == dom.through.name:
            return self.__dict__["through"]
        raise AttributeError(item)
