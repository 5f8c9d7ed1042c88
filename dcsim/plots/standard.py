"""The plots of a run: pressures, flows, motion, power (all written by every run), the power over time by kind,
and the energy flow (Sankey) from the ledger. `sol` is anything that reads like a Solution (t, [name], unit(name),
dae, ledger()).

Each plot_* function returns the Figure when called without a path (Jupyter) and writes a PNG when given one.
Pressures, flows and motion come one panel per drive with physical names (plots/drives.py): a quantity seen
from two components (a pump port and the hose on it) is drawn once, under the more telling name. Explicit `names`
are drawn in one plot under their dotted names, repeats named together ('cyl.A.Q = -line_a.B.Q').
"""
from __future__ import annotations

import contextlib
from pathlib import Path

from dcsim.plots import finish, fixed_layout, sparse_ticks, thinned, tight_layout, use_headless_backend

use_headless_backend()
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from dcsim.foundations.units import to_display  # noqa: E402
from dcsim.plots.drives import cylinder_positions, group_by_drive, reference_of  # noqa: E402
from dcsim.plots.sankey import plot_sankey, pretty  # noqa: E402

MAX_SERIES = 16


def merge_repeats(series, rel_tol=2e-3):
    """[(name, values)] -> [(label, values)]: a series equal to an earlier one (or to its negative) within rel_tol
    of the larger range joins that one's label instead of drawing a second, hidden curve."""
    kept: list[list] = []
    for name, v in series:
        scale = max(float(np.ptp(v)), float(np.max(np.abs(v))), 1e-30)
        for entry in kept:
            w = entry[1]
            tol = rel_tol * max(scale, float(np.ptp(w)), float(np.max(np.abs(w))))
            if np.max(np.abs(v - w)) <= tol:
                entry[0].append(name)
                break
            if np.max(np.abs(v + w)) <= tol:
                entry[0].append(f"-{name}")
                break
        else:
            kept.append([[name], v])
    return [(_label(names), v) for names, v in kept]


def _label(names):
    if len(names) <= 3:
        return " = ".join(names)
    return f"{names[0]} = {names[1]} (and {len(names) - 2} more equal)"


def plot_group(sol, names, path=None, title="", quantity="", merge=True, max_series=MAX_SERIES):
    """Variables sharing a unit, in display units; None when there is nothing to draw. More than max_series
    curves are split over stacked panels (in name order, so a drive's curves stay together): all are drawn."""
    if not names:
        return None
    series, unit = [], None
    for n in names:
        v, unit = to_display(sol[n], sol.unit(n))
        series.append((n, np.asarray(v, dtype=float)))
    if merge:
        series = merge_repeats(series)
    n_panels = -(-len(series) // max_series)
    if n_panels > 1:
        series = sorted(series, key=lambda s: s[0].lstrip("-"))
    per_panel = -(-len(series) // n_panels)
    outside = len(series) > 5  # a long legend goes to the right of the axis, not over the curves
    fig, axes = plt.subplots(n_panels, 1, figsize=(11.5 if outside else 9, 4.2 if n_panels == 1 else 3.4 * n_panels),
                             squeeze=False, sharex=True)
    styles = ["-", "--", ":", "-."]
    for k, ax in enumerate(axes[:, 0]):
        chunk = series[k * per_panel:(k + 1) * per_panel]
        for j, (label, v) in enumerate(chunk):
            ax.plot(*thinned(sol.t, v), styles[(j // 10) % len(styles)], label=label)
        ax.set_ylabel(f"{quantity} [{unit}]".strip())
        ax.grid(True, alpha=0.3)
        if outside:
            ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
        else:
            ax.legend(fontsize=8, loc="best")
    axes[0, 0].set_title(title + (f" ({len(series)} curves on {n_panels} panels)" if n_panels > 1 else ""))
    axes[-1, 0].set_xlabel("time [s]")
    tight_layout(fig)
    return finish(fig, path, dpi=100)


def pressure_names(sol):
    """Pressures that are states (chamber, line and accumulator pressures)."""
    return [d.name for d in sol.dae.x if d.unit == "Pa"]


def flow_names(sol):
    """Port flows that change during the run."""
    return [n for n in sol.dae.y_names if n.endswith((".Q", ".Q_A_out", ".Q_out"))
            and sol.unit(n) == "m3/s" and np.ptp(sol[n]) > 1e-9]


def motion_names(sol):
    return [d.name for d in sol.dae.x if d.unit == "m"] + [n for n in sol.dae.u_names if sol.unit(n) == "m"]


def power_names(sol):
    return [n for n in sol.dae.y_names if ".P_in_" in n or ".P_out_" in n]


class _Panels:
    """One drive-panel figure per panel count, drawn again for each file of standard_plots (pressures, flows and
    motion have one panel per drive): making the figure, its axes and their ticks was a sixth of a file's CPU.
    Only inside reused_panels(); the figure a plot function returns to a caller is always its own."""

    active = False
    grids: dict = {}


@contextlib.contextmanager
def reused_panels():
    _Panels.active, _Panels.grids = True, {}
    try:
        yield
    finally:
        for fig, _ in _Panels.grids.values():
            plt.close(fig)
        _Panels.active, _Panels.grids = False, {}


def _cleared(fig, axes):
    """The figure as drive_axes made it: the curves, legends, titles and labels of the last file removed, the
    axes' limits back to autoscaling on what is drawn next."""
    for ax in axes:
        for artist in [*ax.lines, *ax.collections, *ax.patches, *ax.texts]:
            artist.remove()
        if ax.get_legend() is not None:
            ax.get_legend().remove()
        ax.set_title("")
        ax.set_ylabel("")
        ax.relim()
        ax.set_autoscale_on(True)
    return fig, axes


def drive_axes(n: int, width=6.4, height=2.7):
    """A grid of n panels (one column up to three, else two), the unused ones hidden."""
    if _Panels.active and n in _Panels.grids:
        return _cleared(*_Panels.grids[n])
    ncols = 1 if n <= 3 else 2
    nrows = -(-n // ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(width * ncols, height * nrows + 0.9), squeeze=False,
                             sharex=True)
    fixed_layout(fig, nrows, ncols)
    flat = list(axes.ravel())
    for ax in flat[:n]:
        sparse_ticks(ax)
    for ax in flat[n:]:
        ax.set_visible(False)
    for ax in flat[max(0, n - ncols):n]:  # the lowest panel of each column carries the time axis
        ax.set_xlabel("time [s]")
        ax.xaxis.set_tick_params(labelbottom=True)
    if _Panels.active:
        _Panels.grids[n] = (fig, flat[:n])
    return fig, flat[:n]


def distinct_colours(n: int):
    cmap = plt.get_cmap("tab10" if n <= 10 else "tab20")
    return [cmap(k % cmap.N) for k in range(n)]


def plot_by_drive(sol, names, path=None, title="", quantity=""):
    """Variables of one unit, one panel per drive (and one for the common circuit), physical names, distinct
    colours and the legend inside each panel; None when there is nothing to draw."""
    groups = group_by_drive(sol, names)
    if not groups:
        return None
    unit = to_display(np.zeros(1), sol.unit(names[0]))[1]
    fig, axes = drive_axes(len(groups))
    for ax, (drive, series) in zip(axes, groups.items()):
        for colour, (label, v) in zip(distinct_colours(len(series)), series):
            ax.plot(*thinned(sol.t, to_display(v, sol.unit(names[0]))[0]), color=colour, lw=1.2, label=label)
        ax.set_title(drive, fontsize=10, y=1.0)  # y given: no measuring of the tick labels for its place
        ax.set_ylabel(f"{quantity} [{unit}]".strip())
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="best", framealpha=0.85, ncol=2 if len(series) > 5 else 1)
    fig.suptitle(f"{sol.dae.name}: {title}")
    return finish(fig, path, dpi=100)


def plot_pressures(sol, names=None, path=None, title="pressures"):
    """Pressures over time [bar], one panel per drive; default: every pressure that is a state (chambers, lines,
    accumulator). Given `names`, those in one plot under their dotted names."""
    if names:
        return plot_group(sol, names, path, title, "pressure")
    return plot_by_drive(sol, pressure_names(sol), path, title, "pressure")


def plot_flows(sol, names=None, path=None, title="flows (positive into the named port)"):
    """Flows over time [L/min], one panel per drive; default: every port flow that changes, each quantity once.
    Given `names`, those in one plot under their dotted names."""
    if names:
        return plot_group(sol, names, path, title, "flow")
    return plot_by_drive(sol, flow_names(sol), path, title, "flow")


def plot_motion(sol, names=None, path=None, title="rod positions against their references"):
    """Each cylinder's rod position against its reference [mm], one panel per drive: the controller's x_ref, or
    for an open-loop (LS) drive its velocity command integrated from the start position. Given `names`, those."""
    if names:
        return plot_group(sol, names, path, title, "position")
    drives = cylinder_positions(sol)
    if not drives:
        return plot_group(sol, motion_names(sol), path, title, "position")
    fig, axes = drive_axes(len(drives))
    for ax, (drive, name) in zip(axes, drives):
        x = np.asarray(sol[name], dtype=float)
        ref, how = reference_of(sol, drive, x, single=len(drives) == 1)
        ax.plot(*thinned(sol.t, 1e3 * x), color="tab:blue", lw=1.4, label="position")
        heading = drive
        if ref is not None:
            ax.plot(*thinned(sol.t, 1e3 * ref), "--", color="black", lw=1.0, label=f"reference ({how})")
            heading += f": largest |error| {1e3 * np.max(np.abs(x - ref)):.2f} mm"
        ax.set_title(heading, fontsize=10, y=1.0)
        ax.set_ylabel("rod position [mm]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="best", framealpha=0.85)
    fig.suptitle(f"{sol.dae.name}: {title}")
    return finish(fig, path, dpi=100)


def plot_power_terms(sol, names=None, path=None, title="Power in and out of the hydraulic system"):
    return plot_group(sol, names or power_names(sol), path, title, "power")


def plot_powers(sol, path=None, title=None):
    """Power over time [kW]: what enters (shaft, sources) and leaves (rod work) above, the loss power by kind
    (stacked, from the energy ledger's power terms) below."""
    groups: dict[tuple, np.ndarray] = {}
    for pt in sol.dae.powers:
        if pt.name in sol:
            key = (pt.role, pt.label)
            groups[key] = groups.get(key, 0.0) + sol[pt.name]
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(9, 6.2), sharex=True)
    for (role, label), p in groups.items():
        if role in ("in", "out") and np.max(np.abs(p)) > 0:
            top.plot(sol.t, p / 1e3, label=f"{pretty(label)}, {'in' if role == 'in' else 'out'}")
    top.axhline(0.0, color="k", lw=0.6)
    top.set_ylabel("power [kW]")
    top.set_title(title or f"{sol.dae.name}: power in and out (negative: energy flows back)")
    losses = sorted(((label, p) for (role, label), p in groups.items() if role == "loss"),
                    key=lambda lp: -float(np.trapezoid(lp[1], sol.t)))
    if losses:
        bottom.stackplot(sol.t, *[np.maximum(p, 0.0) / 1e3 for _, p in losses],
                         labels=[f"{pretty(k)} ({np.trapezoid(p, sol.t) / 1e3:.2f} kJ)" for k, p in losses], alpha=0.85)
    bottom.set_ylabel("loss power [kW]")
    bottom.set_xlabel("time [s]")
    bottom.set_title("Loss power by kind (stacked; energy over the run in the legend)")
    for ax in (top, bottom):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    tight_layout(fig)
    return finish(fig, path)


def standard_plots(sol, out: Path) -> list[Path]:
    out = Path(out)
    with reused_panels():
        made = [
            plot_pressures(sol, path=out / "pressures.png"),
            plot_flows(sol, path=out / "flows.png"),
            plot_motion(sol, path=out / "motion.png"),
        ]
    made += [
        plot_power_terms(sol, path=out / "power.png"),
        plot_sankey(sol, path=out / "sankey.png"),
    ]
    return [m for m in made if m is not None]
