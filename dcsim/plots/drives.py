"""A run's variables grouped by drive, with the names a hydraulics engineer uses.

A drive is one cylinder and what is named after it ('boom_left_cyl', 'boom_left_unit', 'boom_left_hose_a', ...);
what belongs to no drive (engine, tank, accumulator, LS pump) is the common circuit. A model with one cylinder
is one drive. Labels come from the component's type and side: 'boom_left_unit.cv_a.A.Q' is 'check valve A',
'boom_left_cyl.pB' is 'cylinder B (rod side)'. Curves that are the same quantity seen from two components (a
pump port and the hose on it) are drawn once, under the name of the component that matters most (PRIORITY).
"""
from __future__ import annotations

import numpy as np

from dcsim.core.component import walk

COMMON = "common circuit"
ROLE = {  # component type -> what it is
    "DifferentialCylinder": "cylinder", "ServoPump": "pump", "LSPump": "LS pump", "LSValveSection": "valve section",
    "PilotCheckValve": "check valve", "CheckValve": "check valve", "ReliefValve": "relief valve", "Line": "hose",
    "Accumulator": "accumulator", "ChargePump": "charge pump", "Volume": "volume", "Tank": "tank",
    "PressureSource": "low-pressure source", "ShutOffValve": "shut-off valve", "LSNetwork": "LS signal",
}
PRIORITY = ("cylinder", "pump", "LS pump", "valve section", "check valve", "relief valve", "charge pump",
            "accumulator", "shut-off valve", "low-pressure source", "hose", "volume")
CYLINDER_SIDES = {"A": "A (piston side)", "B": "B (rod side)", "pA": "A (piston side)", "pB": "B (rod side)"}


def component_types(sol) -> dict[str, str]:
    """Component path -> type name, from the run's model (or, without one, from the owners of its states)."""
    system = getattr(getattr(sol, "model", None), "system", None)
    if system is not None:
        return {c.path: type(c).__name__ for c in walk(system) if c.path}
    return {d.owner.path: type(d.owner).__name__ for d in sol.dae.x}


def drive_names(types: dict[str, str]) -> list[str]:
    """One name per cylinder: its path without a trailing '_cyl'."""
    paths = [p for p, t in types.items() if t == "DifferentialCylinder"]
    return [p[:-4] if p.endswith("_cyl") else p for p in paths]


def drive_of(name: str, drives: list[str]) -> str:
    """The drive a variable belongs to (the longest drive name it starts with), else the common circuit."""
    if len(drives) == 1:
        return drives[0]
    found = [d for d in drives if name.startswith((f"{d}_", f"{d}."))]
    return max(found, key=len) if found else COMMON


def owner_of(name: str, types: dict[str, str]) -> str:
    """The component path a variable name starts with (the longest one)."""
    parts = name.split(".")
    for k in range(len(parts) - 1, 0, -1):
        path = ".".join(parts[:k])
        if path in types:
            return path
    return ""


def physical_label(name: str, types: dict[str, str], drive: str) -> tuple[str, int]:
    """('check valve A', priority) for 'boom_left_unit.cv_a.A.Q'; the dotted name when nothing better is known."""
    owner = owner_of(name, types)
    role = ROLE.get(types.get(owner, ""))
    if role is None:
        return name, len(PRIORITY)
    local = owner.rsplit(".", 1)[-1]
    var = name[len(owner) + 1:]
    port = var.split(".")[0] if "." in var else var
    side = local[-1].upper() if local[-2:] in ("_a", "_b") else ""
    if role == "cylinder":
        label = f"cylinder {CYLINDER_SIDES.get(port, port)}"
    elif role == "pump":
        label = f"pump port {port}" if port in ("A", "B") else f"pump {var}"
    elif role == "volume" and owner.rsplit(".", 1)[0].endswith("unit"):  # the pump's port volume
        label = f"pump side {side}".strip()
    else:
        label = f"{role} {side}".strip()
        plain = local.lower() in (role.replace(" ", "_").lower(), drive) or role in ("tank", "accumulator")
        if not side and not plain:  # a second element of the same kind: its own name tells them apart
            label += f" ({local})"
    if drive == COMMON and role not in ("tank", "accumulator", "LS pump") and "." in owner:
        label += f" [{owner.split('.')[0]}]"  # which drive's housing it sits in
    return label, PRIORITY.index(role) if role in PRIORITY else len(PRIORITY)


def merged_by_physics(series, rel_tol=2e-3):
    """[(label, priority, values)] -> [(label, values)]: a curve equal to an earlier one (or its negative) within
    rel_tol of the larger range is not drawn again; the kept curve carries the most telling name."""
    kept: list[tuple[str, np.ndarray]] = []
    for label, _, v in sorted(series, key=lambda s: s[1]):
        scale = max(float(np.ptp(v)), float(np.max(np.abs(v))), 1e-30)
        if any(np.max(np.abs(v - s * w)) <= rel_tol * max(scale, float(np.max(np.abs(w))))
               for _, w in kept for s in (1.0, -1.0)):
            continue
        if any(label == k for k, _ in kept):
            label = f"{label} ({len(kept)})"
        kept.append((label, v))
    return kept


def group_by_drive(sol, names) -> dict[str, list[tuple[str, np.ndarray]]]:
    """{drive: [(physical label, SI values)]}, the drives in model order and the common circuit last."""
    types = component_types(sol)
    drives = drive_names(types)
    raw: dict[str, list] = {}
    for n in names:
        drive = drive_of(n, drives)
        label, prio = physical_label(n, types, drive)
        raw.setdefault(drive, []).append((label, prio, np.asarray(sol[n], dtype=float)))
    order = [d for d in drives if d in raw] + ([COMMON] if COMMON in raw else [])
    return {d: merged_by_physics(raw[d]) for d in order}


def cylinder_positions(sol) -> list[tuple[str, str]]:
    """(drive, 'cyl.rod.x') for every cylinder whose rod position the run recorded."""
    types = component_types(sol)
    out = []
    for path, kind in types.items():
        if kind == "DifferentialCylinder" and f"{path}.rod.x" in sol:
            out.append((path[:-4] if path.endswith("_cyl") else path, f"{path}.rod.x"))
    return out


def reference_of(sol, drive: str, position: np.ndarray, single: bool):
    """(reference [m], how it was found) of one drive, or (None, '') when the run has none.

    The position input of the drive's controller (x_ref) when there is one; else its velocity command (an
    open-loop LS spool: v_ref) integrated from the start position, which is where the operator asks the rod to be.
    """
    inputs = list(sol.dae.u_names)
    mine = [n for n in inputs if single or n.startswith((f"{drive}_", f"{drive}."))]
    for suffix, how in ((".x_ref", "x_ref"), (".v_ref", "start + integral of v_ref")):
        match = [n for n in mine if n.endswith(suffix)]
        if match:
            v = np.asarray(sol[match[0]], dtype=float)
            if suffix == ".v_ref":
                t = np.asarray(sol.t, dtype=float)
                v = position[0] + np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
            return v, how
    return None, ""
