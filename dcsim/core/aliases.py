"""The alias pass: remove equations a = +-b and a = 0 together with one of their unknowns.

Connections make many such equations (every across variable of a node equals the first port's). Each alias class
keeps one representative: a state, input, parameter or zero if the class holds one, else an algebraic unknown. Two
states in one class are two energy stores joined without a restriction (index > 1): an error that says so.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import casadi as cs

from dcsim.core.component import ModelError
from dcsim.core.nodes import FlatModel

ZERO = "<zero>"


def alias_pair(residual):
    """(a, sign, b) when residual is a -/+ b, -a, or a with a, b symbols; b None means a = 0."""
    r = residual
    if not isinstance(r, cs.SX):  # a plain number (an open port's equation with nothing on it): not an alias
        return None
    if r.is_symbolic():
        return r, 1.0, None
    if r.n_dep() == 1 and r.is_op(cs.OP_NEG) and r.dep(0).is_symbolic():
        return r.dep(0), 1.0, None
    if r.n_dep() == 2 and (r.is_op(cs.OP_SUB) or r.is_op(cs.OP_ADD)):
        a, b = r.dep(0), r.dep(1)
        if a.is_symbolic() and b.is_symbolic():
            return a, (1.0 if r.is_op(cs.OP_SUB) else -1.0), b
    return None


@dataclass
class SignedSets:
    """Signed union-find: value(v) = sign(v) * value(root(v))."""

    parent: dict = field(default_factory=dict)
    sign: dict = field(default_factory=dict)

    def add(self, key):
        self.parent.setdefault(key, key)
        self.sign.setdefault(key, 1.0)

    def find(self, key):
        s = 1.0
        while self.parent[key] != key:
            s *= self.sign[key]
            key = self.parent[key]
        return key, s

    def union(self, a, b, sign) -> bool:
        """Record a = sign * b. False when they were already related (the equation is not an alias)."""
        ra, sa = self.find(a)
        rb, sb = self.find(b)
        if ra == rb:
            return False
        self.parent[ra] = rb
        self.sign[ra] = sign * sb / sa
        return True


def eliminate_aliases(equations, kinds: dict[str, str]):
    """Return (kept equations, {eliminated name: (sign, representative name or ZERO)}).

    kinds: variable name -> 'x' (state), 'z' (algebraic), 'u' (input) or 'p' (parameter)."""
    sets = SignedSets()
    kept = []
    for residual, owner, label in equations:
        pair = alias_pair(residual)
        if pair is None:
            kept.append((residual, owner, label))
            continue
        a, sign, b = pair
        a_name = a.name()
        b_name = b.name() if b is not None else ZERO
        if kinds.get(a_name) != "z" and kinds.get(b_name) != "z":
            if kinds.get(a_name) == "x" and kinds.get(b_name, "x") == "x":
                other = f"state {b_name}" if b is not None else "zero"
                raise ModelError(
                    f"states {a_name}, {b_name} alias each other ({owner.describe()}, {label or 'equation'}): "
                    f"state {a_name} is tied to {other} algebraically (index > 1). Put a restriction (orifice, "
                    f"line) between two energy stores or merge them into one.")
            kept.append((residual, owner, label))  # no algebraic to remove: a real constraint
            continue
        sets.add(a_name)
        sets.add(b_name)
        if not sets.union(a_name, b_name, sign):
            kept.append((residual, owner, label))
    return kept, _representatives(sets, kinds)


def _representatives(sets: SignedSets, kinds: dict[str, str]) -> dict:
    """{member: (sign, representative)} for every alias class, the representative left out."""
    classes: dict[str, list[str]] = {}
    for key in sets.parent:
        classes.setdefault(sets.find(key)[0], []).append(key)
    rank = {"x": 0, "zero": 1, "u": 2, "p": 2, "z": 3}
    aliases = {}
    for members in classes.values():
        fixed = [m for m in members if m == ZERO or kinds[m] != "z"]
        states = [m for m in fixed if m != ZERO and kinds[m] == "x"]
        if len(fixed) > 1:
            what = ", ".join(fixed)
            if len(states) > 1:
                raise ModelError(f"states {what} alias each other through connections: two energy stores are "
                                 f"joined without a restriction between them (index > 1). Put a restriction "
                                 f"(orifice, line) between them or merge them into one volume.")
            raise ModelError(f"{what} are forced equal by connections; at most one of them may be a state, "
                             f"input, parameter or zero")
        rep = fixed[0] if fixed else min(members, key=lambda m: rank[kinds[m]])
        _, s_rep = sets.find(rep)
        for m in members:
            if m == rep or m == ZERO:
                continue
            _, s_m = sets.find(m)
            aliases[m] = (s_m / s_rep, rep)
    return aliases


def remove_aliases(flat: FlatModel):
    """The pass: drop alias equations and their unknowns, substitute the representatives into what is left."""
    kinds = {d.name: "x" for d in flat.x} | {d.name: "z" for d in flat.z} | {d.name: "u" for d in flat.u} | \
        {d.name: "p" for d in flat.p}
    syms = {d.name: d.sym for d in flat.x + flat.z + flat.u + flat.p}
    equations, aliases = eliminate_aliases(flat.equations, kinds)
    by_name = {d.name: d for d in flat.z}
    for removed, (sign, rep) in aliases.items():  # a removed unknown's start guess goes to its representative
        if rep in by_name and by_name[rep].start == 0.0 and by_name[removed].start != 0.0:
            by_name[rep].start = sign * by_name[removed].start
    flat.z = [d for d in flat.z if d.name not in aliases]
    flat.aliases = aliases
    flat.alias_from = [syms[n] for n in aliases]
    flat.alias_to = [sign * (syms[rep] if rep != ZERO else 0) for sign, rep in aliases.values()]
    residuals = flat.substitute([e for e, _, _ in equations])
    flat.equations = [(r, owner, label) for r, (_, owner, label) in zip(residuals, equations)]
