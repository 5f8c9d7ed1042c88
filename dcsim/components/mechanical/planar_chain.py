"""Planar serial chain of revolute joints driven by linear actuators (cylinders) between two bodies.

Numbering: body 0 is the fixed base; link k (k = 0..n-1) is body k+1 and hangs on joint k, whose relative angle is
q[k]. Each body has its own frame; joint k sits at ``links[k].joint_xy`` in the frame of body k (its parent), and
the absolute angle of body k+1 is ``theta[k+1] = theta[k] + q[k] + links[k].angle_offset``. Gravity acts in -y.

Dynamics (Lagrange). With p_k(q) the COM of body k and theta_k(q) its angle, the kinetic energy is
    T = sum_k 1/2 m_k |dp_k/dt|^2 + 1/2 I_k (dtheta_k/dt)^2 = 1/2 qd^T M(q) qd,
    M(q) = sum_k m_k Jv_k^T Jv_k + I_k Jw_k^T Jw_k,   Jv_k = dp_k/dq (2 x n),  Jw_k = dtheta_k/dq (1 x n),
the potential energy is V = g sum_k m_k y_k, and an actuator of length L_i(q) pushing with force F_i (positive =
extending) does the virtual work F_i dL_i = F_i (L_q)_i dq. Lagrange's equation d/dt(dT/dqd) - dT/dq + dV/dq = Q gives
    M qdd + C(q, qd) qd + G(q) = L_q^T F,   C qd = d(M qd)/dq qd - dT/dq,   G = dV/dq.
The payload point mass enters T and V like a body without rotational inertia.

Kinematics is written once with a trig dispatch, so it runs on numpy floats (returns numpy) and on CasADi SX/MX
(returns CasADi expressions). The dynamics terms are built once per chain on SX with ``casadi.jacobian`` and wrapped
in ``casadi.Function``s: numeric inputs get numpy arrays back, symbolic inputs get the inlined expressions (the DAE
calls them on SX). No import of dcsim.core.

A machine's mechanics (`ExcavatorMechanics`) is a chain plus one cylinder size per actuator and a start pose; cylinder
stroke x = L(q) - L_min runs over [0, stroke], which is what the DC and LS cylinder models use. Joint limits are not
entered separately: each joint is spanned by one cylinder group, so its limits are where that cylinder reaches its
end stops (one place per fact). Reading it from a YAML file is dcsim/io/mechanics.py.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import casadi as cs
import numpy as np

GRAVITY = 9.81  # m/s2, in -y


@dataclass(frozen=True)
class Link:
    """One moving body and the joint it hangs on (SI: m, kg, kg m2, rad)."""
    name: str
    joint_xy: tuple[float, float]  # joint position in the parent's frame
    com_xy: tuple[float, float]  # centre of mass in this link's frame
    mass: float
    inertia: float  # about the centre of mass
    angle_offset: float = 0.0  # theta_child = theta_parent + q + angle_offset


@dataclass(frozen=True)
class Actuator:
    """A linear drive between a point on body_a and a point on body_b; F > 0 pushes the two points apart."""
    name: str
    body_a: int
    point_a: tuple[float, float]
    body_b: int
    point_b: tuple[float, float]
    group: str | None = None  # drives of one group (left/right pair) share a held load equally; None = own group


@dataclass(frozen=True)
class PointMass:
    body: int  # -1 = last body
    xy: tuple[float, float]
    mass: float = 0.0


@dataclass(frozen=True)
class ChainGeometry:
    links: tuple[Link, ...]
    actuators: tuple[Actuator, ...]
    payload: PointMass = field(default_factory=lambda: PointMass(-1, (0.0, 0.0), 0.0))  # also the tool point
    gravity: float = GRAVITY

    @property
    def n_joints(self) -> int:
        return len(self.links)

    @property
    def payload_body(self) -> int:
        return self.payload.body % (self.n_joints + 1)

    def groups(self) -> list[str]:
        """Group names in order of first appearance."""
        return list(dict.fromkeys(a.group or a.name for a in self.actuators))


def _symbolic(*args) -> bool:
    return any(isinstance(a, (cs.SX, cs.MX)) for a in args)


def _trig(sym: bool):
    return (cs.cos, cs.sin) if sym else (np.cos, np.sin)


def _scalars(q, n: int, sym: bool):
    """Indexable scalars of a vector: SX/MX elements or floats."""
    if sym:
        return [q[k] for k in range(n)]
    return [float(v) for v in np.asarray(q, dtype=float).ravel()]


class PlanarChain:
    """Kinematics and dynamics of one ChainGeometry. Methods accept numpy (-> numpy) or CasADi SX/MX (-> CasADi)."""

    def __init__(self, geometry: ChainGeometry):
        self.geometry = geometry
        self.n = geometry.n_joints
        self.n_act = len(geometry.actuators)
        names = geometry.groups()
        # share (n_act, n_groups): actuator forces F = share @ f_group, equal sharing inside a left/right group
        self.share = np.zeros((self.n_act, len(names)))
        for i, a in enumerate(geometry.actuators):
            self.share[i, names.index(a.group or a.name)] = 1.0
        self._f = self._build_functions()

    # ---- kinematics (trig dispatch, numpy or CasADi) ----------------------------------------------------------

    def _frames(self, q):
        """(theta, positions) as lists of scalars; positions[b] is the origin (joint) of body b."""
        sym = _symbolic(q)
        cos, sin = _trig(sym)
        qs = _scalars(q, self.n, sym)
        theta, pos = [0.0], [(0.0, 0.0)]
        for k, link in enumerate(self.geometry.links):
            c, s = cos(theta[k]), sin(theta[k])
            x, y = link.joint_xy
            pos.append((pos[k][0] + c * x - s * y, pos[k][1] + s * x + c * y))
            theta.append(theta[k] + qs[k] + link.angle_offset)
        return theta, pos

    @staticmethod
    def _local_to_world(theta, origin, xy, sym):
        cos, sin = _trig(sym)
        c, s = cos(theta), sin(theta)
        return origin[0] + c * xy[0] - s * xy[1], origin[1] + s * xy[0] + c * xy[1]

    def body_frames(self, q):
        """Absolute angles theta (n+1,) [rad] and joint positions (n+1, 2) [m] of bodies 0..n (base first)."""
        theta, pos = self._frames(q)
        if _symbolic(q):
            return cs.vertcat(*theta), cs.vertcat(*[cs.horzcat(*p) for p in pos])
        return np.array(theta), np.array(pos)

    def point(self, q, body: int, local_xy):
        """World position (2,) of a point given in the frame of `body`."""
        sym = _symbolic(q)
        theta, pos = self._frames(q)
        xy = self._local_to_world(theta[body], pos[body], local_xy, sym)
        return cs.vertcat(*xy) if sym else np.array(xy)

    def tool_point(self, q):
        """World position (2,) of the payload point, which is the tool point the task-space cycles steer."""
        p = self.geometry.payload
        return self.point(q, self.geometry.payload_body, p.xy)

    def actuator_lengths(self, q):
        """Pin-to-pin lengths L(q) (n_act,) [m]."""
        sym = _symbolic(q)
        theta, pos = self._frames(q)
        out = []
        for a in self.geometry.actuators:
            pa = self._local_to_world(theta[a.body_a], pos[a.body_a], a.point_a, sym)
            pb = self._local_to_world(theta[a.body_b], pos[a.body_b], a.point_b, sym)
            d2 = (pb[0] - pa[0]) ** 2 + (pb[1] - pa[1]) ** 2
            out.append(cs.sqrt(d2) if sym else np.sqrt(d2))
        return cs.vertcat(*out) if sym else np.array(out)

    # ---- dynamics (built once on SX, evaluated numerically or inlined symbolically) --------------------------

    def _build_functions(self) -> dict[str, cs.Function]:
        g = self.geometry
        q, qd = cs.SX.sym("q", self.n), cs.SX.sym("qd", self.n)
        qdd, F = cs.SX.sym("qdd", self.n), cs.SX.sym("F", self.n_act)
        theta, pos = self._frames(q)
        # (body, COM in body frame, mass, inertia) of every body and the payload point
        masses = [(k + 1, L.com_xy, L.mass, L.inertia) for k, L in enumerate(g.links)]
        masses.append((g.payload_body, g.payload.xy, g.payload.mass, 0.0))
        M, V = cs.SX.zeros(self.n, self.n), 0
        for body, com, m, inertia in masses:
            p = cs.vertcat(*self._local_to_world(theta[body], pos[body], com, True))
            Jv = cs.jacobian(p, q)
            Jw = cs.jacobian(cs.SX(theta[body]), q)
            M += m * (Jv.T @ Jv) + inertia * (Jw.T @ Jw)
            V += m * g.gravity * p[1]
        T = 0.5 * cs.dot(qd, M @ qd)
        G = cs.gradient(V, q)
        h = cs.jacobian(M @ qd, q) @ qd - cs.gradient(T, q)  # C(q, qd) qd
        L = self.actuator_lengths(q)
        Lq = cs.jacobian(L, q)
        A = Lq.T @ self.share  # joint torques per unit group force
        tau = M @ qdd + h + G
        f = cs.solve(A, tau) if A.shape[0] == A.shape[1] else cs.pinv(A) @ tau
        F_ = cs.Function
        return {
            "M": F_("mass_matrix", [q], [M], ["q"], ["M"]),
            "G": F_("gravity_torques", [q], [G], ["q"], ["G"]),
            "h": F_("coriolis", [q, qd], [h], ["q", "qd"], ["h"]),
            "Lq": F_("actuator_jacobian", [q], [Lq], ["q"], ["Lq"]),
            "E": F_("energy", [q, qd], [T, V], ["q", "qd"], ["T", "V"]),
            "fd": F_("forward_dynamics", [q, qd, F], [cs.solve(M, Lq.T @ F - h - G)], ["q", "qd", "F"], ["qdd"]),
            "id": F_("inverse_dynamics", [q, qd, qdd], [self.share @ f], ["q", "qd", "qdd"], ["F"]),
        }

    def _call(self, name: str, *args):
        if _symbolic(*args):
            return self._f[name](*args)
        res = self._f[name](*[np.asarray(a, dtype=float).ravel() for a in args])
        res = res if isinstance(res, tuple) else (res,)
        arrs = [np.array(r) for r in res]
        arrs = [a.ravel() if a.shape[1] == 1 else a for a in arrs]
        return tuple(arrs) if len(arrs) > 1 else arrs[0]

    def actuator_jacobian(self, q):
        """dL/dq (n_act, n). Actuator velocities are L_q @ qd."""
        return self._call("Lq", q)

    def actuator_velocities(self, q, qd):
        """dL/dt = L_q qd (n_act,) [m/s]: the stroke velocities of the cylinders."""
        return self.actuator_jacobian(q) @ qd

    def mass_matrix(self, q):
        """M(q) (n, n) [kg m2], symmetric positive definite: T = 1/2 qd^T M qd."""
        return self._call("M", q)

    def gravity_torques(self, q):
        """G = dV/dq (n,) [N m]: the torques the actuators must supply to hold the chain still."""
        return self._call("G", q)

    def coriolis(self, q, qd):
        """C(q, qd) qd (n,) [N m]."""
        return self._call("h", q, qd)

    def energies(self, q, qd):
        """(kinetic T, potential V = g sum m y) [J]: floats for numeric input."""
        T, V = self._call("E", q, qd)
        return (T, V) if _symbolic(q, qd) else (float(T[0]), float(V[0]))

    def forward_dynamics(self, q, qd, F_act):
        """qdd from M qdd = L_q^T F - C qd - G; F_act (n_act,) [N], positive pushes the cylinder longer."""
        return self._call("fd", q, qd, F_act)

    def inverse_dynamics_forces(self, q, qd, qdd):
        """Actuator forces (n_act,) [N] that produce qdd; the drives of a group share equally.

        With as many groups as joints the solution is exact; otherwise it is the least-norm (or least-squares) one.
        """
        return self._call("id", q, qd, qdd)

    def actuator_forces_static(self, q):
        """Actuator forces (n_act,) [N] that hold the chain still at q (qd = qdd = 0)."""
        z = cs.DM.zeros(self.n) if _symbolic(q) else np.zeros(self.n)
        return self.inverse_dynamics_forces(q, z, z)


# ---- a machine's mechanics: the chain, its cylinders and the start pose ----------------------------------------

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


class MechanicsError(ValueError):
    """Bad mechanics: the message names the key path of the YAML or the joint."""


@dataclass(frozen=True)
class ExcavatorMechanics:
    """A planar chain with one cylinder per actuator and the pose the machine starts in."""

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
