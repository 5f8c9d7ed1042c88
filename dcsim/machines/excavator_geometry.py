"""Mechanics of the reference demolition excavator: the planar chain, its cylinders and their strokes.

The YAML (``models/excavator_mechanics.yaml``) gives every value with a unit string; this module turns it into a
``ChainGeometry`` (SI) plus per-actuator cylinder sizes. Cylinder stroke x = L(q) - L_min runs over [0, stroke], which
is what the DC and LS cylinder models use. Joint limits are not entered separately: each joint is spanned by one
cylinder group, so its limits are where that cylinder reaches its end stops (one place per fact).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from dcsim.components.mechanical.planar_chain import Actuator, ChainGeometry, Link, PlanarChain, PointMass
from dcsim.foundations.resources import shipped
from dcsim.foundations.units import to_si

DEFAULT_YAML = shipped("models/excavator_mechanics.yaml")


@dataclass(frozen=True)
class CylinderSize:
    """Differential cylinder: piston side A, rod (annulus) side B. SI."""
    bore: float
    rod: float
    stroke: float
    retracted_length: float  # L_min, pin-to-pin when fully retracted

    @property
    def area_A(self) -> float:
        return math.pi / 4 * self.bore ** 2

    @property
    def area_B(self) -> float:
        return math.pi / 4 * (self.bore ** 2 - self.rod ** 2)

    @property
    def alpha(self) -> float:
        """Area ratio A_B / A_A."""
        return self.area_B / self.area_A

    @property
    def extended_length(self) -> float:
        return self.retracted_length + self.stroke


class MechanicsError(ValueError):
    """A bad mechanics YAML: the message names the key path."""


@dataclass(frozen=True)
class ExcavatorMechanics:
    chain: PlanarChain
    joint_names: tuple[str, ...]
    cylinders: tuple[CylinderSize, ...]  # one per actuator, in actuator order
    start_pose: np.ndarray  # q at the start of the reference lift [rad]

    @property
    def actuator_names(self) -> tuple[str, ...]:
        return tuple(a.name for a in self.chain.geometry.actuators)

    @property
    def retracted_lengths(self) -> np.ndarray:
        return np.array([c.retracted_length for c in self.cylinders])

    @property
    def strokes(self) -> np.ndarray:
        return np.array([c.stroke for c in self.cylinders])

    def cylinder_strokes(self, q):
        """x = L(q) - L_min (n_act,) [m]; numpy or CasADi like PlanarChain."""
        return self.chain.actuator_lengths(q) - self.retracted_lengths

    def stroke_violations(self, q, margin: float = 0.0) -> list[str]:
        """Human-readable list of cylinders outside [margin, stroke - margin] at pose q (empty = fine)."""
        x = self.cylinder_strokes(q)
        return [f"{n}: x = {xi:.3f} m not in [{margin:.3f}, {s - margin:.3f}] m"
                for n, xi, s in zip(self.actuator_names, x, self.strokes) if not margin <= xi <= s - margin]

    def joint_limits(self) -> np.ndarray:
        """(n, 2) [rad]: the joint angle range where the cylinder group spanning that joint stays inside its stroke.

        Found by bisection on the one joint (the length of a cylinder between a body and its parent depends on that
        joint only); the bracket is the continuous interval around the start pose.
        """
        lims = np.zeros((self.chain.n, 2))
        for j in range(self.chain.n):
            i = self._actuator_of_joint(j)
            s = self.cylinders[i].stroke
            inside = lambda qj, i=i, j=j, s=s: min(x := self.cylinder_strokes(self._with(j, qj))[i], s - x)  # noqa: E731
            ends = [_first_crossing(inside, self.start_pose[j], d) for d in (-1, 1)]
            if None in ends:
                raise MechanicsError(f"joint '{self.joint_names[j]}': cylinder {self.actuator_names[i]} never reaches "
                                     "an end stop within +-180 deg (dead centre?)")
            lims[j] = ends
        return lims

    def _with(self, j, qj):
        q = self.start_pose.copy()
        q[j] = qj
        return q

    def _actuator_of_joint(self, j: int) -> int:
        for i, a in enumerate(self.chain.geometry.actuators):
            if {a.body_a, a.body_b} == {j, j + 1}:
                return i
        raise MechanicsError(f"joint '{self.joint_names[j]}' is not spanned by any cylinder")


def _first_crossing(fun, q0, direction, span=math.pi, steps=360):
    """First root of fun along q0 + direction * s, s in (0, span], by a scan then bisection; None if none."""
    s_prev, f_prev = 0.0, fun(q0)
    for s in np.linspace(0, span, steps + 1)[1:]:
        f = fun(q0 + direction * s)
        if f_prev == 0 or f_prev * f < 0:
            a, b, fa = s_prev, s, f_prev
            for _ in range(60):
                m = 0.5 * (a + b)
                fm = fun(q0 + direction * m)
                a, b, fa = (m, b, fm) if fa * fm > 0 else (a, m, fa)
            return q0 + direction * 0.5 * (a + b)
        s_prev, f_prev = s, f
    return None


# ---- YAML -------------------------------------------------------------------------------------------------------

def _get(node: dict, key: str, path: str):
    if not isinstance(node, dict) or key not in node:
        raise MechanicsError(f"missing key '{path}.{key}'")
    return node[key]


def _si(node, key, unit, path):
    try:
        return to_si(_get(node, key, path), unit)
    except ValueError as exc:
        raise MechanicsError(f"{path}.{key}: {exc}") from exc


def _xy(node, key, path):
    v = _get(node, key, path)
    if not isinstance(v, (list, tuple)) or len(v) != 2:
        raise MechanicsError(f"{path}.{key}: expected [x, y] with units, e.g. [0.5 m, 2.0 m]")
    try:
        return to_si(v[0], "m"), to_si(v[1], "m")
    except ValueError as exc:
        raise MechanicsError(f"{path}.{key}: {exc}") from exc


def mechanics_from_mapping(data: dict, source: str = "mechanics") -> ExcavatorMechanics:
    """Build from a parsed YAML mapping (the layout of models/excavator_mechanics.yaml)."""
    link_nodes = _get(data, "links", source)
    names = list(link_nodes)
    bodies = {"base": 0, **{n: k + 1 for k, n in enumerate(names)}}

    def body(node, path):
        b = _get(node, "body", path)
        if b not in bodies:
            raise MechanicsError(f"{path}.body: unknown body '{b}', expected one of {list(bodies)}")
        return bodies[b]

    links = []
    for n in names:
        p, nd = f"{source}.links.{n}", link_nodes[n]
        links.append(Link(n, _xy(nd, "joint", p), _xy(nd, "com", p), _si(nd, "mass", "kg", p),
                          _si(nd, "inertia", "kg*m**2", p), _si(nd, "angle_offset", "rad", p) if "angle_offset" in nd else 0.0))
    acts, cyls = [], []
    for n, nd in _get(data, "actuators", source).items():
        p = f"{source}.actuators.{n}"
        a, b, c = _get(nd, "a", p), _get(nd, "b", p), _get(nd, "cylinder", p)
        acts.append(Actuator(n, body(a, p + ".a"), _xy(a, "point", p + ".a"), body(b, p + ".b"), _xy(b, "point", p + ".b"),
                             nd.get("group")))
        cp = p + ".cylinder"
        cyls.append(CylinderSize(_si(c, "bore", "m", cp), _si(c, "rod", "m", cp), _si(c, "stroke", "m", cp),
                                 _si(c, "retracted_length", "m", cp)))
        if cyls[-1].retracted_length < cyls[-1].stroke:
            raise MechanicsError(f"{cp}: retracted_length shorter than the stroke cannot be built")
    pl = _get(data, "payload", source)
    payload = PointMass(body(pl, source + ".payload"), _xy(pl, "point", source + ".payload"), _si(pl, "mass", "kg", source + ".payload"))
    geom = ChainGeometry(tuple(links), tuple(acts), payload, _si(data, "gravity", "m/s**2", source) if "gravity" in data else 9.81)
    sp = _get(data, "start_pose", source)
    q0 = np.array([_si(sp, n, "rad", source + ".start_pose") for n in names])
    mech = ExcavatorMechanics(PlanarChain(geom), tuple(names), tuple(cyls), q0)
    bad = mech.stroke_violations(q0)
    if bad:
        raise MechanicsError(f"{source}.start_pose puts cylinders outside their stroke: {'; '.join(bad)}")
    return mech


def load_mechanics(path: str | Path = DEFAULT_YAML) -> ExcavatorMechanics:
    """Read a mechanics YAML; a top-level 'mechanics:' key is accepted so the file can be included in a machine YAML."""
    with open(path) as fh:
        data = yaml.safe_load(fh)
    data = data.get("mechanics", data)
    return mechanics_from_mapping(data, source=str(path))
