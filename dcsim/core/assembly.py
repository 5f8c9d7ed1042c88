"""Flatten a component tree into one semi-explicit index-1 DAE, as an ordered list of named passes.

    x' = f(t, x, z, u, p),   0 = g(t, x, z, u, p)

Each pass takes the FlatModel the previous ones left and refines it; a failing pass raises a ModelError that names
the components involved. Nothing here knows what a component is physically.
"""
from __future__ import annotations

from dcsim.core.aliases import remove_aliases
from dcsim.core.component import Component
from dcsim.core.dae import DAE, freeze
from dcsim.core.nodes import FlatModel, add_node_equations, build_components, collect_declarations, connection_nodes
from dcsim.core.structure import check_balance, check_index_one

__all__ = ["PASSES", "assemble", "DAE", "connection_nodes"]

PASSES = (
    ("build", build_components),  # every build(), the components depth first (core/nodes.py)
    ("collect", collect_declarations),  # states, unknowns, inputs, parameters, outputs, equations
    ("connect", add_node_equations),  # across equal, through summing to zero, unconnected through zero
    ("aliases", remove_aliases),  # a = +-b and a = 0 removed with one unknown each (core/aliases.py)
    ("balance", check_balance),  # equations == algebraic unknowns (core/structure.py)
    ("index", check_index_one),  # dg/dz of full structural rank
    ("freeze", freeze),  # scaled by nominal values, frozen into CasADi functions (core/dae.py)
)


def assemble(root: Component, name: str | None = None) -> DAE:
    """The frozen DAE of the tree under `root` (built anew)."""
    flat = FlatModel(root, name or root.name)
    for _, run_pass in PASSES:
        run_pass(flat)
    return flat.dae
