"""The component base: what a component declares, and nothing about how it is solved.

A component subclass lists its parameters (`params`, symbolic, changeable without rebuilding) and options
(`options`, structural: a file name, a model choice), and in `build()` declares states, algebraic unknowns, inputs,
ports, equations, outputs and power terms with CasADi SX expressions. Composite components add children and connect
their ports. The assembler (core/assembly.py, a list of passes) flattens the tree into one DAE.
"""
from __future__ import annotations

import difflib
import math
from dataclasses import dataclass
from typing import Any

import casadi as cs

from dcsim.core.ports import Domain, Port
from dcsim.foundations.units import UnitError, to_si

REQUIRED = object()

# Default nominal magnitudes by SI unit, for scaling and tolerances when a declaration gives none.
NOMINAL_BY_UNIT = {
    "Pa": 1e7, "m3/s": 1e-3, "m": 0.1, "m/s": 0.1, "m/s2": 1.0, "N": 1e4, "rad/s": 100.0, "N*m": 100.0,
    "rad": 1.0, "m3": 1e-3, "W": 1e4, "J": 1e4, "1": 1.0, "K": 300.0, "kg": 1e3, "s": 1.0,
}


class ModelError(ValueError):
    """A mistake in a model: the message names the component or key and what was expected."""


@dataclass
class Param:
    """A numeric parameter in SI `unit`. Becomes a CasADi symbol, so its value can change without a rebuild."""

    unit: str
    default: Any = REQUIRED
    doc: str = ""
    bounds: tuple | None = None  # physically valid range (SI), checked on input
    positive: bool = False  # physics needs > 0 (a volume, a bulk modulus, a mass): 0 is refused at load


@dataclass
class Option:
    """A structural choice fixed when the equations are built (a loss model, a data file, an order)."""

    default: Any = REQUIRED
    doc: str = ""
    choices: tuple | None = None


@dataclass
class Decl:
    """One declared quantity of a component (state, algebraic, input, parameter, output)."""

    name: str  # full dotted name
    sym: Any
    unit: str
    nominal: float
    owner: "Component"
    start: Any = 0.0  # states: value or SX expression of parameters; algebraics: initial guess
    steady: str = "free"  # states only: 'free' (solved for in a steady start) or 'fixed' (kept at start)
    value: float = 0.0  # parameters: SI value
    design: tuple | None = None  # parameters: (lower, upper) when a design variable
    expr: Any = None  # outputs
    der: Any = None  # states: right-hand side


@dataclass
class PowerTerm:
    """A power flow the energy ledger integrates. role: 'in' | 'out' | 'loss' | 'stored'."""

    role: str
    label: str  # 'shaft_in', 'actuator_out', or the loss kind ('pump', 'cylinder', ...)
    expr: Any
    owner: "Component"
    part: str = ""  # names one of several terms of the same kind in one component ('meter_in', 'meter_out')

    @property
    def name(self) -> str:
        return f"{self.owner.path}.P_{self.role}_{self.label}" + (f"_{self.part}" if self.part else "")

    @property
    def where(self) -> str:
        """The ledger's component key: the owner's path, and the part if there is one."""
        return f"{self.owner.path}.{self.part}" if self.part else self.owner.path


def nearest(word: str, candidates) -> str:
    """' (did you mean 'X'?)' for the candidate closest to `word`, ignoring case ('d_k' -> 'd_K'); '' if none."""
    by_lower = {}
    for name in map(str, candidates):
        by_lower.setdefault(name.lower(), name)
    match = difflib.get_close_matches(str(word).lower(), list(by_lower), n=1, cutoff=0.5)
    return f" (did you mean '{by_lower[match[0]]}'?)" if match else ""


class Component:
    """Base of every component. Subclasses set `params`, `options` and implement `build()`."""

    params: dict[str, Param] = {}
    options: dict[str, Option] = {}
    ports_doc: dict[str, str] = {}  # port name -> what it is, for `dcsim check` and docs

    def __init__(self, name: str, **values):
        if not name or "." in name:
            raise ModelError(f"component name '{name}' must be non-empty and contain no '.'")
        self.name = name
        self.parent: Component | None = None
        self.children: dict[str, Component] = {}
        self.connections: list[tuple] = []  # made by the user (or the YAML loader)
        self._build_connections: list[tuple] = []  # made by build(), made anew at every assembly
        self._built_children: list[str] = []
        self._building = False
        self.design: dict[str, tuple] = {}
        self.values: dict[str, float] = {}
        self.option_values: dict[str, Any] = {}
        self._set_values(values)
        self._reset_declarations()

    # ----------------------------------------------------------------- values
    def _set_values(self, values: dict):
        for key in values:
            if key not in self.params and key not in self.options:
                valid = list(self.params) + list(self.options)
                raise ModelError(
                    f"{type(self).__name__} '{self.name}': unknown parameter '{key}'{nearest(key, valid)}; "
                    f"valid: {', '.join(valid) or 'none'}"
                )
        for key, decl in self.params.items():
            raw = values.get(key, decl.default)
            if raw is REQUIRED:
                raise ModelError(f"{type(self).__name__} '{self.name}': missing parameter '{key}' [{decl.unit}]"
                                 f"{' - ' + decl.doc if decl.doc else ''}")
            self.values[key] = self.convert(key, raw)
        for key, decl in self.options.items():
            raw = values.get(key, decl.default)
            if raw is REQUIRED:
                raise ModelError(f"{type(self).__name__} '{self.name}': missing option '{key}'"
                                 f"{' - ' + decl.doc if decl.doc else ''}")
            if decl.choices and raw not in decl.choices:
                raise ModelError(f"{type(self).__name__} '{self.name}': option '{key}' = {raw!r} is not one of "
                                 f"{list(decl.choices)}{nearest(str(raw), map(str, decl.choices))}")
            self.option_values[key] = raw
        self.check_values(self.values)

    def check_values(self, values: dict) -> None:
        """Raise a ModelError when values that are each valid are impossible together (a rod wider than its
        bore); a component with such a rule overrides this."""

    def convert(self, key: str, raw) -> float:
        decl = self.params[key]
        try:
            value = to_si(raw, decl.unit)
        except UnitError as exc:
            raise ModelError(f"{type(self).__name__} '{self.name}': parameter '{key}': {exc} "
                             f"(expected a value in {decl.unit})") from None
        if not math.isfinite(value):  # NaN passes every comparison below: refuse it by name
            raise ModelError(f"{type(self).__name__} '{self.name}': parameter '{key}' = {raw} is not a finite "
                             f"number (expected a value in {decl.unit})")
        if decl.positive and value <= 0:
            raise ModelError(f"{type(self).__name__} '{self.name}': parameter '{key}' = {raw} must be positive "
                             f"({decl.doc or decl.unit})")
        if decl.bounds is not None:
            lo, hi = decl.bounds
            if (lo is not None and value < lo) or (hi is not None and value > hi):
                raise ModelError(f"{type(self).__name__} '{self.name}': parameter '{key}' = {raw} is outside "
                                 f"its valid range [{lo}, {hi}] {decl.unit}")
        return value

    def set(self, key: str, raw):
        """Change a parameter value (SI number or unit string). Takes effect at the next simulation."""
        if key not in self.params:
            raise ModelError(f"{type(self).__name__} '{self.name}': unknown parameter '{key}'"
                             f"{nearest(key, self.params)}")
        value = self.convert(key, raw)
        self.check_values({**self.values, key: value})
        self.values[key] = value

    def mark_design(self, key: str, lower, upper):
        """Mark a parameter as a design variable with bounds (SI numbers or unit strings)."""
        if key not in self.params:
            raise ModelError(f"{type(self).__name__} '{self.name}': cannot mark unknown parameter '{key}' as "
                             f"design{nearest(key, self.params)}")
        lo, hi = self.convert(key, lower), self.convert(key, upper)
        if not lo < hi:
            raise ModelError(f"{type(self).__name__} '{self.name}': design bounds of '{key}' [{lower}, {upper}]: "
                             f"expected [lower, upper] with lower < upper")
        self.design[key] = (lo, hi)

    # ------------------------------------------------------------ hierarchy
    @property
    def path(self) -> str:
        """Dotted name from the root ('boom.cyl'); the root itself has the empty path."""
        if self.parent is None:
            return self.name
        return f"{self.parent.path}.{self.name}" if self.parent.path else self.name

    def add(self, child: "Component") -> "Component":
        if child.name in self.children:
            raise ModelError(f"'{self.path}' already has a component named '{child.name}'")
        child.parent = self
        self.children[child.name] = child
        return child

    def connect(self, *ports):
        """Connect ports (Port objects or dotted names relative to this component)."""
        if len(ports) < 2:
            raise ModelError(f"connect() in '{self.path}' needs at least two ports, got {list(ports)}")
        (self._build_connections if self._building else self.connections).append(ports)

    @property
    def all_connections(self) -> list[tuple]:
        """The user's connections and those the last build() made."""
        return self.connections + self._build_connections

    def __getitem__(self, name: str) -> "Component":
        comp = self
        for part in name.split("."):
            if part not in comp.children:
                raise ModelError(f"'{comp.path or 'model'}' has no component '{part}'{nearest(part, comp.children)}")
            comp = comp.children[part]
        return comp

    # -------------------------------------------------------- declarations
    def _reset_declarations(self):
        self._build_connections = []
        self.structural: set[str] = set()
        self.states: list[Decl] = []
        self.algebraics: list[Decl] = []
        self.inputs: list[Decl] = []
        self.outputs: list[Decl] = []
        self.param_decls: dict[str, Decl] = {}
        self.equations: list[tuple[Any, str]] = []
        self.ports: dict[str, Port] = {}
        self.powers: list[PowerTerm] = []

    def _full(self, name: str) -> str:
        return f"{self.path}.{name}" if self.path else name

    def _nominal(self, unit, nominal):
        return float(nominal if nominal is not None else NOMINAL_BY_UNIT.get(unit, 1.0))

    def par(self, name: str):
        """The symbol of parameter `name` (its value enters through the DAE's parameter vector)."""
        if name not in self.param_decls:
            if name not in self.params:
                raise ModelError(f"{type(self).__name__}: build() uses undeclared parameter '{name}'")
            decl = self.params[name]
            sym = cs.SX.sym(self._full(name))
            value = self.values[name]
            self.param_decls[name] = Decl(self._full(name), sym, decl.unit, abs(value) or 1.0, self,
                                          value=value, design=self.design.get(name))
        return self.param_decls[name].sym

    def opt(self, name: str):
        return self.option_values[name]

    def value(self, name: str) -> float:
        """The numeric value of a parameter, for structural decisions taken at build time.

        Such a parameter is frozen into the equations; it is remembered so that changing it rebuilds the DAE."""
        self.structural.add(name)
        return self.values[name]

    def state(self, name, unit, start=0.0, nominal=None, steady="free"):
        sym = cs.SX.sym(self._full(name))
        self.states.append(Decl(self._full(name), sym, unit, self._nominal(unit, nominal), self,
                                start=start, steady=steady))
        return sym

    def der(self, state_sym, rhs):
        for d in self.states:
            if cs.is_equal(d.sym, state_sym):
                if d.der is not None:
                    raise ModelError(f"state '{d.name}' got two derivative equations")
                d.der = rhs
                return
        raise ModelError(f"{self.path}: der() of a symbol that is not a state of this component")

    def var(self, name, unit, nominal=None, guess=0.0):
        sym = cs.SX.sym(self._full(name))
        self.algebraics.append(Decl(self._full(name), sym, unit, self._nominal(unit, nominal), self, start=guess))
        return sym

    def eq(self, residual, label: str = ""):
        """Algebraic equation 0 = residual."""
        self.equations.append((residual, label))

    def input(self, name, unit, nominal=None):
        """A time signal given by the cycle (piecewise linear in time between output points)."""
        sym = cs.SX.sym(self._full(name))
        self.inputs.append(Decl(self._full(name), sym, unit, self._nominal(unit, nominal), self))
        return sym

    def port(self, name: str, domain: Domain, through=None, guess: dict | None = None, **across) -> Port:
        """Declare a port. Across/through not given become new algebraic unknowns of this component.

        `guess` gives start guesses for those unknowns ({'p': 100e5}): the consistent initialisation starts there."""
        if name in self.ports:
            raise ModelError(f"{self.path}: port '{name}' declared twice")
        values = {}
        guess = guess or {}
        for v in domain.across:
            expr = across.pop(v.name, None)
            values[v.name] = expr if expr is not None else self.var(f"{name}.{v.name}", v.unit, v.nominal,
                                                                    guess=guess.get(v.name, 0.0))
        if across:
            raise ModelError(f"{self.path}: port '{name}' of domain {domain.name} has no variable(s) {list(across)}")
        if domain.through is not None and through is None:
            through = self.var(f"{name}.{domain.through.name}", domain.through.unit, domain.through.nominal)
        port = Port(self, name, domain, values, through)
        self.ports[name] = port
        return port

    def output(self, name, expr, unit):
        self.outputs.append(Decl(self._full(name), None, unit, 1.0, self, expr=expr))
        return expr

    def power_in(self, label, expr):
        """Power entering the ledgered system here from outside (a driven shaft, a pressure source)."""
        self.powers.append(PowerTerm("in", label, expr, self))

    def power_out(self, label, expr):
        """Power leaving the ledgered system here as useful output (work at a cylinder rod)."""
        self.powers.append(PowerTerm("out", label, expr, self))

    def loss(self, kind, expr, part: str = ""):
        """Power dissipated into heat, of a loss kind ('pump', 'cylinder', 'lines', ...); `part` tells apart several
        losses of one kind in one component (a valve's meter-in and meter-out edges)."""
        self.powers.append(PowerTerm("loss", kind, expr, self, part))

    def stored(self, label, expr):
        """Rate of change of energy stored inside (compressed oil, gas in an accumulator)."""
        self.powers.append(PowerTerm("stored", label, expr, self))

    def build(self):
        """Declare variables, ports and equations. Composite components add children here."""

    def describe(self) -> str:
        return f"{type(self).__name__} '{self.path}'"


class System(Component):
    """The root of a model: a composite with no physics of its own."""

    def __init__(self, name: str = "model", **kw):
        super().__init__(name, **kw)

    @property
    def path(self) -> str:
        return ""


def build_tree(comp: Component):
    """Run build() on the component and all its descendants, parents first. Children a previous build() added
    are dropped and made anew, so a tree can be built again after a structural change."""
    for name in comp._built_children:
        comp.children.pop(name, None)
    before = set(comp.children)
    comp._reset_declarations()
    comp._building = True
    try:
        comp.build()
    finally:
        comp._building = False
    comp._built_children = [n for n in comp.children if n not in before]
    for child in comp.children.values():
        build_tree(child)


def walk(comp: Component):
    """The component and all its descendants, depth first."""
    yield comp
    for child in comp.children.values():
        yield from walk(child)
