"""Tearing a model: a part of it as a model of its own, the rest replaced by what it did at the cut.

A subsystem keeps copies of the member components (their own equations, parameters and design marks, at the same
dotted paths) and, at every node where members meet the rest of the model, one boundary component that imposes a
recorded trajectory of the rest:

    across   the node's across variables (the rest holds the potential: a tank's pressure, an engine's speed)
    through  the sum of the through variables of the rest (the rest delivers a flow into a node whose potential
             the subsystem decides)

The recording comes from a run of the whole model (`record`). Nothing here knows what a domain means; the caller
says at which nodes the through variable is imposed. This is the block-Gauss-Seidel step of a staged problem: solve
the small part with the rest frozen, then run the whole model again to see what the rest does with the answer.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dcsim.core.component import Component, ModelError, System, nearest, walk
from dcsim.core.nodes import connection_nodes
from dcsim.core.ports import Domain


class Group(Component):
    """A container that only carries a path (the parents of copied members)."""


class BoundaryAcross(Component):
    """Imposes the node's across variables as inputs; its through variable is whatever the node needs."""

    def __init__(self, name: str, domain: Domain):
        self.domain = domain
        super().__init__(name)

    def build(self):
        self.port("B", self.domain, **{v.name: self.input(v.name, v.unit, v.nominal) for v in self.domain.across})


class BoundaryThrough(Component):
    """Takes the recorded through variable of the rest (positive into the rest); the across variables are free."""

    def __init__(self, name: str, domain: Domain):
        if domain.through is None:
            raise ModelError(f"{name}: a {domain.name} node has no through variable to impose")
        self.domain = domain
        super().__init__(name)

    def build(self):
        v = self.domain.through
        self.port("B", self.domain, through=self.input(v.name, v.unit, v.nominal))


@dataclass
class Cut:
    """One node where the members meet the rest: which ports are on which side and what is imposed."""

    name: str  # the boundary component's name in the subsystem
    domain: Domain
    inside: list  # port paths of the members
    outside: list  # port paths of the rest
    imposed: str  # "across" | "through"

    @property
    def inputs(self) -> list[str]:
        """The subsystem's input names this cut drives."""
        names = [v.name for v in self.domain.across] if self.imposed == "across" else [self.domain.through.name]
        return [f"{self.name}.{n}" for n in names]


def cuts(root: Component, members, through_at=()) -> list[Cut]:
    """The nodes of the (built) model `root` where members meet the rest. `through_at`: port paths of members
    whose node gets the rest's through variable imposed; every other cut gets its across variables imposed."""
    comps = list(walk(root))
    by_path = {c.path: c for c in comps}
    member_set = set()
    for m in members:
        if m not in by_path:
            raise ModelError(f"no component '{m}' to cut out{nearest(m, by_path)}")
        if by_path[m].children:
            raise ModelError(f"'{m}' is a composite: list its parts ({', '.join(by_path[m].children)})")
        member_set.add(m)
    through_at = set(through_at)
    member_ports = {p.path for m in member_set for p in by_path[m].ports.values()}
    unknown = through_at - member_ports
    if unknown:
        bad = sorted(unknown)[0]
        raise ModelError(f"'{bad}' is not a port of the members{nearest(bad, member_ports)}")
    nodes, _ = connection_nodes(comps)
    out = []
    for node in nodes:
        inside = [p for p in node if p.owner.path in member_set]
        outside = [p for p in node if p.owner.path not in member_set]
        if not inside or not outside:
            continue
        imposed = "through" if any(p.path in through_at for p in inside) else "across"
        out.append(Cut(f"cut_{len(out) + 1}", inside[0].domain, [p.path for p in inside], [p.path for p in outside],
                       imposed))
    for p in through_at:
        if not any(p in c.inside for c in out):
            raise ModelError(f"'{p}' is not at a node shared with the rest of the model: nothing to impose there")
    return out


def _copy(comp: Component) -> Component:
    values = {**comp.values, **comp.option_values}
    try:
        twin = type(comp)(comp.name, **values)
    except TypeError as exc:  # a component built from more than its parameters and options
        raise ModelError(f"{comp.describe()} cannot be copied into a subsystem: {exc}") from None
    twin.design = dict(comp.design)
    return twin


def subsystem(root: Component, members, cut_list: list[Cut], name: str = "subsystem") -> System:
    """A System of copies of the members at their paths, connected as in `root`, plus one boundary component
    per cut. Nodes that join members only are connected as they were."""
    by_path = {c.path: c for c in walk(root)}
    sub = System(name)
    for m in members:
        parent = sub
        parts = m.split(".")
        for part in parts[:-1]:
            parent = parent.children[part] if part in parent.children else parent.add(Group(part))
        parent.add(_copy(by_path[m]))
    member_set = set(members)
    nodes, _ = connection_nodes(list(walk(root)))
    for node in nodes:
        inside = [p.path for p in node if p.owner.path in member_set]
        if len(inside) > 1 and len(inside) == len(node):
            sub.connect(*inside)
    for cut in cut_list:
        boundary = (BoundaryAcross if cut.imposed == "across" else BoundaryThrough)(cut.name, cut.domain)
        sub.add(boundary)
        sub.connect(f"{cut.name}.B", *cut.inside)
    return sub


def _port(root: Component, path: str):
    comp, name = path.rsplit(".", 1)
    return root[comp].ports[name]


def record(solution, cut_list: list[Cut], root: Component) -> dict[str, np.ndarray]:
    """The inputs of the subsystem's boundary components along a run of the whole model `root` (SI, at
    solution.t). The ports are looked up in root's current build, the one that made solution.dae."""
    exprs, names = [], []
    for cut in cut_list:
        if cut.imposed == "across":
            for v in cut.domain.across:
                exprs.append(_port(root, cut.inside[0]).across[v.name])
                names.append(f"{cut.name}.{v.name}")
        else:
            exprs.append(sum(_port(root, p).through for p in cut.outside))
            names.append(f"{cut.name}.{cut.domain.through.name}")
    values = solution.evaluate(exprs)
    return dict(zip(names, values))

