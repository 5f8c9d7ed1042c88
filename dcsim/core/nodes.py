"""The first assembly passes: build the tree, collect what every component declared, and resolve connections into
nodes (across variables equal, through variables summing to zero, an unconnected through variable zero).

`FlatModel` is the working state the passes of core/assembly.py refine one after another.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import casadi as cs

from dcsim.core.component import Component, Decl, ModelError, PowerTerm, build_tree, nearest, walk
from dcsim.core.ports import Port


@dataclass
class FlatModel:
    """The component tree flattened: declarations and equations (residual, owner component, label)."""

    root: Component
    name: str
    components: list[Component] = field(default_factory=list)
    x: list[Decl] = field(default_factory=list)
    z: list[Decl] = field(default_factory=list)  # algebraic unknowns; after the alias pass only the kept ones
    u: list[Decl] = field(default_factory=list)
    p: list[Decl] = field(default_factory=list)
    outputs: list[Decl] = field(default_factory=list)
    powers: list[PowerTerm] = field(default_factory=list)
    equations: list[tuple] = field(default_factory=list)
    z_declared: list[Decl] = field(default_factory=list)  # every algebraic unknown, removed ones included
    aliases: dict = field(default_factory=dict)  # removed name -> (sign, representative name or ZERO)
    alias_from: list = field(default_factory=list)  # removed symbols ...
    alias_to: list = field(default_factory=list)  # ... and what replaces them
    report: dict = field(default_factory=dict)
    dae: object = None  # the frozen DAE, set by the last pass

    def substitute(self, exprs) -> list:
        """Expressions with every removed alias replaced by its signed representative."""
        exprs = [cs.SX(e) for e in exprs]
        if not exprs:
            return []
        if not self.alias_from:
            return exprs
        return cs.substitute(exprs, self.alias_from, self.alias_to)


# ------------------------------------------------------------------------------------------------ passes
def build_components(flat: FlatModel):
    """Run every build() and list the components depth first."""
    build_tree(flat.root)
    flat.components = list(walk(flat.root))


def collect_declarations(flat: FlatModel):
    """Gather states, unknowns, inputs, parameters, outputs, power terms and equations of all components."""
    for comp in flat.components:
        flat.x += comp.states
        flat.z += comp.algebraics
        flat.u += comp.inputs
        flat.p += list(comp.param_decls.values())
        flat.outputs += comp.outputs
        flat.powers += comp.powers
        flat.equations += [(res, comp, label) for res, label in comp.equations]
        for d in comp.states:
            if d.der is None:
                raise ModelError(f"{comp.describe()}: state '{d.name}' has no derivative equation (use der())")
    flat.z_declared = list(flat.z)
    for d in flat.x + flat.z + flat.u + flat.p:
        if d.sym.name() != d.name:
            raise ModelError(f"internal: symbol {d.sym.name()} declared as {d.name}")


def add_node_equations(flat: FlatModel):
    """One equation per across variable and one through balance per node; a loose through variable is zero."""
    nodes, loose = connection_nodes(flat.components)
    for node in nodes:
        first = node[0]
        for var in first.domain.across:
            for other in node[1:]:
                flat.equations.append((first.across[var.name] - other.across[var.name], other.owner, "connect"))
        if first.domain.through is not None:
            flat.equations.append((sum(port.through for port in node), first.owner, "connect"))
    for port in loose:
        if port.domain.through is not None:
            flat.equations.append((port.through, port.owner, "unconnected"))
    # named in the report, and by the structural passes when the system they leave does not hold together
    flat.report["unconnected_ports"] = {port.path: port.domain.name for port in loose}


def unconnected_text(flat: FlatModel, physical_only: bool = False) -> str:
    """'cyl.A (hydraulic), ctrl.x (signal)': the ports no connection reaches, physical (through) ones first."""
    loose = flat.report.get("unconnected_ports", {})
    names = sorted(loose, key=lambda n: (loose[n] == "signal", n))
    if physical_only:
        names = [n for n in names if loose[n] != "signal"]
    return ", ".join(f"{n} ({loose[n]})" for n in names)


def repeated_ports(entries) -> list[str]:
    """Lines for every port name that appears in more than one connection entry, or twice in one: a model file
    gives each node as one list, so a port in two lists joins two nodes the author meant to keep apart."""
    seen: dict[str, list[int]] = {}
    for i, entry in enumerate(entries):
        for name in entry:
            seen.setdefault(str(name), []).append(i)
    lines = []
    for name, where in seen.items():
        if len(where) > 1:
            places = sorted(set(where))
            lines.append(f"port {name} is listed twice in connections[{places[0]}]" if len(places) == 1 else
                         f"port {name} is in {len(places)} nodes: " + ", ".join(f"connections[{i}]" for i in places))
    return lines


# ------------------------------------------------------------------------------------------- connections
def resolve_port(scope: Component, ref) -> Port:
    """A Port, or a dotted name relative to `scope` ('pump.A'), as the Port it names."""
    if isinstance(ref, Port):
        return ref
    if not isinstance(ref, str) or "." not in ref:
        raise ModelError(f"connection in '{scope.path or 'model'}': '{ref}' is not a port name like 'pump.A'")
    comp_path, port_name = ref.rsplit(".", 1)
    comp = scope[comp_path]
    if port_name not in comp.ports:
        raise ModelError(f"connection in '{scope.path or 'model'}': {comp.describe()} has no port '{port_name}'"
                         f"{nearest(port_name, comp.ports)}; its ports: {', '.join(comp.ports) or 'none'}")
    return comp.ports[port_name]


def connection_nodes(components) -> tuple[list[list[Port]], list[Port]]:
    """Union-find over ports: the connection sets, and the ports connected to nothing."""
    parent: dict[str, str] = {}
    ports: dict[str, Port] = {}

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    for comp in components:
        for port in comp.ports.values():
            parent[port.path] = port.path
            ports[port.path] = port
    for comp in components:
        for conn in comp.all_connections:
            resolved = [resolve_port(comp, ref) for ref in conn]
            first = resolved[0]
            for other in resolved[1:]:
                if other.domain is not first.domain:
                    raise ModelError(
                        f"cannot connect {first.path} ({first.domain.name}) with {other.path} "
                        f"({other.domain.name}): ports of different kinds")
                parent[find(other.path)] = find(first.path)
    groups: dict[str, list[Port]] = {}
    for path in ports:
        groups.setdefault(find(path), []).append(ports[path])
    nodes = [g for g in groups.values() if len(g) > 1]
    loose = [g[0] for g in groups.values() if len(g) == 1]
    return nodes, loose
