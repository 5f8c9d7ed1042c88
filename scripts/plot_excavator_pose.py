"""Draw the reference demolition excavator at a few instants of the 7 m shovel lift.

Usage: python scripts/plot_excavator_pose.py [mechanics.yaml] [out.png]
Writes data/figures/excavator_lift.png by default. Link outlines are the convex hull of each body's pins (drawing
only); the shovel and clam get a bucket-like outline for readability.
"""
from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from dcsim.io.mechanics import DEFAULT_YAML, load_mechanics  # noqa: E402
from dcsim.machines.task_space import inverse_kinematics, lift_path  # noqa: E402

# Drawing only: beam half-depth of each arm link [m], and outline points (body frame) of the shovel and its clam.
BEAM = {"boom": 0.35, "intermediate_boom": 0.30, "stick": 0.22}
OUTLINE = {
    "shovel": [(-0.15, 0.75), (-0.30, 0.0), (-0.25, -1.05), (0.25, -1.25), (0.85, 0.25)],
    "clam": [(0.0, 0.0), (0.55, -0.55), (0.70, -1.20), (0.40, -1.45), (-0.35, -1.35)],
}


def _cross(u, v):
    return u[0] * v[1] - u[1] * v[0]


def _hull(points):
    """Convex hull (Andrew's monotone chain) of 2-D points, counter-clockwise."""
    pts = sorted(set(map(tuple, np.round(points, 6))))
    if len(pts) < 3:
        return np.array(pts)

    def half(seq):
        out = []
        for p in seq:
            while len(out) >= 2 and _cross(np.subtract(out[-1], out[-2]), np.subtract(p, out[-2])) <= 0:
                out.pop()
            out.append(p)
        return out[:-1]

    return np.array(half(pts) + half(pts[::-1]))


def body_points(mech):
    """Local points of each moving body: its joint, child joints, cylinder pins, COM."""
    g = mech.chain.geometry
    pts = {b: [(0.0, 0.0), g.links[b - 1].com_xy] for b in range(1, g.n_joints + 1)}
    for k, link in enumerate(g.links[1:], start=1):
        pts[k].append(link.joint_xy)
        h = BEAM.get(g.links[k - 1].name, 0.0)
        pts[k] += [(0.0, h), (0.0, -h), (link.joint_xy[0], h), (link.joint_xy[0], -h)] if h else []
    for a in g.actuators:
        for body, p in ((a.body_a, a.point_a), (a.body_b, a.point_b)):
            if body:
                pts[body].append(p)
    for b, link in enumerate(g.links, start=1):
        pts[b] += OUTLINE.get(link.name, [])
    return pts


def draw_pose(ax, mech, q, alpha=1.0):
    ch = mech.chain
    for b, local in body_points(mech).items():
        world = np.array([ch.point(q, b, p) for p in local])
        hull = _hull(world)
        ax.fill(hull[:, 0], hull[:, 1], fc="#f2c14e", ec="#7a5c12", lw=1, alpha=0.85 * alpha, zorder=2)
    theta, pos = ch.body_frames(q)
    ax.plot(pos[1:, 0], pos[1:, 1], "o", ms=3, color="k", alpha=alpha, zorder=4)
    for a, cyl in zip(ch.geometry.actuators, mech.cylinders):
        pa, pb = ch.point(q, a.body_a, a.point_a), ch.point(q, a.body_b, a.point_b)
        u = (pb - pa) / np.linalg.norm(pb - pa)
        barrel = pa + u * (cyl.retracted_length - 0.15)
        ax.plot(*np.c_[pa, pb], color="#9aa0a6", lw=2.5, alpha=alpha, zorder=3, solid_capstyle="round")
        ax.plot(*np.c_[pa, barrel], color="#2f3b4c", lw=6, alpha=alpha, zorder=3, solid_capstyle="butt")


def draw_base(ax):
    ax.axhline(0, color="#6b4f2a", lw=2)
    ax.fill([-2.4, 2.4, 2.1, -2.1], [0.0, 0.0, 1.05, 1.05], fc="#555", ec="k", zorder=1)  # tracks
    ax.fill([-3.1, 1.3, 1.3, -3.1], [1.15, 1.15, 2.45, 2.45], fc="#f2c14e", ec="#7a5c12", zorder=1)  # upper carriage
    ax.fill([0.3, 1.3, 1.3, 0.2], [2.45, 2.45, 3.3, 3.3], fc="#cfe8f7", ec="k", zorder=1)  # cab (left of boom)


def main(yaml_path=DEFAULT_YAML, out=ROOT / "data" / "figures" / "excavator_lift.png"):
    mech = load_mechanics(yaml_path)
    t = np.linspace(0.0, 10.0, 201)
    ik = inverse_kinematics(mech, t, lift_path(t, mech.chain.tool_point(mech.start_pose)))
    fig, ax = plt.subplots(figsize=(9, 8))
    draw_base(ax)
    picks = [0, 100, 200]
    for k, i in enumerate(picks):
        draw_pose(ax, mech, ik["q"][i], alpha=0.35 + 0.65 * k / (len(picks) - 1))
        ax.annotate(f"t = {t[i]:.1f} s", ik["tool_xy"][i], xytext=(12, 0), textcoords="offset points", fontsize=8)
    ax.plot(ik["tool_xy"][:, 0], ik["tool_xy"][:, 1], "r--", lw=1.2, label="tool point path (7 m in 10 s)", zorder=5)
    ax.set_aspect("equal")
    ax.set_xlim(-3.5, 11.5)
    ax.set_ylim(-0.5, 11.0)
    ax.grid(alpha=0.3)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("Reference demolition excavator: level shovel lifted 7 m (boom + stick + tool move)")
    ax.legend(loc="upper left")
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=100, bbox_inches="tight")
    print(f"wrote {out}")


if __name__ == "__main__":
    main(*sys.argv[1:3])
