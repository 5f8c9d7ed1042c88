"""Every registered component type is locally balanced: a component that forgets an equation fails here by name.

The assembler checks that the whole model has as many equations as algebraic unknowns (core/assembly.py). Locally,
as in Modelica's balanced models, a component built alone must have

    its equations (with the across equalities of the connections it makes inside itself)
        = its algebraic unknowns - what the connections of its ports supply.

A connection supplies, per port (or per node a composite makes of its children's ports):
- one equation for a domain with a through variable: the node's flow (force, torque) balance shared with the
  across variable it is paired with (p with Q, v with F, omega with M);
- one equation per further across variable the component only reads: the stroke x of a translational port when
  the component does not give it (a cylinder, a sensor), the value s of a signal port it takes as an input (a
  value the component already has from another port, as a sensor passing its flange's x on, is not counted again).
Each type is checked with its defaults and with every other choice of each option, one at a time.
"""
import casadi as cs
import pytest

from dcsim.components import COMPONENT_TYPES
from dcsim.core.component import REQUIRED, build_tree, walk
from dcsim.core.nodes import connection_nodes
from dcsim.foundations.resources import shipped
from dcsim.io.mechanics import load_mechanics

# options a type cannot be built without; files an option choice needs (a loss map, a fitted characteristic)
REQUIRED_OPTIONS = {"PlanarLinkage": {"mechanics": load_mechanics(shipped("models/excavator_mechanics.yaml"))},
                    "ServoPumpUnit": {"pump": {"V_max": 1e-6}}}
# values each valid alone that are not valid together at 1 (a rod as wide as its bore leaves no annulus)
TOGETHER = {"DifferentialCylinder": {"d_R": 0.5}}
DATA_FILES = {"loss_map": str(shipped("data/pump_map_10cc.yaml")), "data": str(shipped("data/check_valve_NG10.yaml"))}


def _required_params(cls) -> dict:
    """A valid value for every parameter without a default (1, or the lower bound when that is larger)."""
    out = {}
    for key, decl in cls.params.items():
        if decl.default is REQUIRED:
            lower = decl.bounds[0] if decl.bounds and decl.bounds[0] is not None else 0.0
            out[key] = max(1.0, lower)
    return out


def _variants():
    for type_name, cls in sorted(COMPONENT_TYPES.items()):
        base = {**_required_params(cls), **TOGETHER.get(type_name, {}), **REQUIRED_OPTIONS.get(type_name, {}),
                **{k: v for k, v in DATA_FILES.items() if k in cls.options}}
        yield pytest.param(cls, base, id=f"{type_name}-defaults")
        for opt, decl in cls.options.items():
            for choice in decl.choices or ():
                if choice != decl.default:
                    yield pytest.param(cls, {**base, opt: choice}, id=f"{type_name}-{opt}={choice}")


def _symbol(expr, unknowns: set):
    """The name of the component's own algebraic unknown `expr` is, or None (a state, parameter, expression)."""
    expr = cs.SX(expr)
    return expr.name() if expr.is_symbolic() and expr.name() in unknowns else None


def local_balance(comp):
    """(equations, algebraic unknowns, equations its ports' connections supply) of a component built alone."""
    build_tree(comp)
    comps = list(walk(comp))
    unknowns = {d.name for c in comps for d in c.algebraics}
    equations = sum(len(c.equations) for c in comps)
    nodes, loose = connection_nodes(comps)
    groups = nodes + [[port] for port in loose]
    supplied, known = 0, set()  # known: unknowns a connection gives the value of
    for group in groups:
        domain = group[0].domain
        equations += len(domain.across) * (len(group) - 1)  # across equalities of the component's own connections
        if domain.through is not None:  # the flow balance, with the across variable it is paired with
            supplied += 1
            known |= {_symbol(port.across[domain.across[0].name], unknowns) for port in group}
    for group in groups:  # the across variables a port only reads (a stroke, a signal input)
        domain = group[0].domain
        for var in domain.across[1 if domain.through is not None else 0:]:
            names = [_symbol(port.across[var.name], unknowns) for port in group]
            if None not in names and not known & set(names):
                supplied += 1
            known |= set(names)
    return equations, len(unknowns), supplied


@pytest.mark.parametrize("cls, values", list(_variants()))
def test_component_is_locally_balanced(cls, values):
    comp = cls("c", **values)
    equations, unknowns, supplied = local_balance(comp)
    assert equations == unknowns - supplied, (
        f"{cls.__name__} ({values}): {equations} equations for {unknowns} algebraic unknowns, of which the "
        f"connections of its ports supply {supplied}: {'too many' if equations > unknowns - supplied else 'missing'}"
        f" {abs(equations - unknowns + supplied)} equation(s)")


def test_a_forgotten_equation_fails_by_name():
    class Leaky(COMPONENT_TYPES["Orifice"]):
        def build(self):
            super().build()
            self.equations.pop()  # forget 'no storage'

    equations, unknowns, supplied = local_balance(Leaky("c", A=1e-5))
    assert equations == unknowns - supplied - 1
