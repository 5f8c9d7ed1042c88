"""Partial components: the hydraulic ports (and the equation) that many components share.

The idea of ModelingToolkitStandardLibrary's OnePort / TwoPort (and Modelica's partial models): a partial declares
the ports and the equations every component of its kind has, the component adds only its own law. Flow through a
port is positive into the component; dp = p_A - p_B.

- HydraulicOnePort: one hydraulic port A (a volume, a pressure or flow source, an accumulator).
- HydraulicTwoPort: hydraulic ports A and B (an orifice, a valve, a line, a pump's two ports). One that stores no
  oil writes its one constitutive equation with `flow_law()`, which adds the 'no storage' balance Q_A + Q_B = 0.
"""
from __future__ import annotations

from dcsim.core.component import Component
from dcsim.core.ports import HYDRAULIC, Port


class HydraulicOnePort(Component):
    """Partial: one hydraulic port A."""

    ports_doc = {"A": "hydraulic port"}

    def oil_port(self, p=None, through=None) -> Port:
        """Port A; `p` / `through` given make the pressure / the flow into A that expression (else unknowns)."""
        return self.port("A", HYDRAULIC, through=through, **({} if p is None else {"p": p}))


class HydraulicTwoPort(Component):
    """Partial: two hydraulic ports, A and B unless a component names them otherwise (a charge pump's S and P)."""

    ports_doc = {"A": "inlet (positive flow A -> B)", "B": "outlet"}

    def oil_ports(self, first: str = "A", second: str = "B", guess: dict | None = None) -> tuple[Port, Port]:
        """The two ports, pressures and flows unknown; `guess` gives both the same start guesses ({'p': ...})."""
        return self.port(first, HYDRAULIC, guess=guess), self.port(second, HYDRAULIC, guess=guess)

    def flow_law(self, a: Port, b: Port, residual, label: str):
        """For a two-port that holds no oil: its one constitutive equation 0 = residual (e.g. a.Q - q(dp)), then
        the flow balance Q_A + Q_B = 0 (in this order, the order of the DAE's rows)."""
        self.eq(residual, label)
        self.eq(a.Q + b.Q, "no storage")
