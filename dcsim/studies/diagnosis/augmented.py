"""model_augmented.yaml: the user's model file with the diagnosed effect's options and fitted values written in."""
from __future__ import annotations

import datetime as _dt
from pathlib import Path

import yaml

from dcsim.foundations.yamlfile import safe_load
from dcsim.io.yaml_edit import absolute_paths, edited_as_intended, rebase_paths, set_component_keys
from dcsim.studies.diagnosis.effects import EFFECTS, components_of, yaml_quantity
from dcsim.studies.diagnosis.fit import Problem
from dcsim.studies.diagnosis.machine import write_machine_sets


def augmented_changes(problem: Problem, theta) -> dict:
    """{component: {key: YAML value}} that turn the user's model into the diagnosed one."""
    changes: dict = {}
    for eid in problem.effects:
        eff = EFFECTS[eid]
        for c in components_of(problem.model, eff.components):
            for opt, val in eff.options.items():
                changes.setdefault(c.path, {})[opt] = val
            for par, (val, unit) in eff.fixed.items():
                changes.setdefault(c.path, {})[par] = f"{val:g} {unit}" if unit not in ("1", "") else val
    for s, th in zip(problem.slots, theta):
        for k in s.keys:
            comp, par = k.rsplit(".", 1)
            changes.setdefault(comp, {})[par] = yaml_quantity(float(th), s.param)
    return changes


def write_augmented_yaml(model_path, problem: Problem, theta, out_path, data_path=None) -> Path:
    """The user's model file with the effect's options and fitted values written in: the original text is kept
    (comments, order, layout); changed keys are edited in place, new ones added to the component's mapping, and
    relative paths are rewritten for the new location. The result is checked by reading it back. A machine file
    builds its components: its diagnosed model is written as --set values (machine.write_machine_sets)."""
    if problem.model.machine is not None:
        return write_machine_sets(model_path, problem.model, augmented_changes(problem, theta), out_path, data_path)
    model_path, out_path = Path(model_path), Path(out_path)
    text = model_path.read_text()
    changes = augmented_changes(problem, theta)
    new = text
    for comp, kv in changes.items():
        new = set_component_keys(new, comp, kv)
    new = rebase_paths(new, model_path.parent.resolve(), out_path.parent.resolve())
    head = [f"# model_augmented.yaml, written by `dcsim diagnose` on {_dt.date.today().isoformat()}:",
            f"#   model {model_path}", f"#   data  {data_path}" if data_path else None,
            f"#   effect: {' + '.join(problem.effects)} -> "
            + "; ".join(f"{c}: " + ", ".join(f"{k}: {v}" for k, v in kv.items()) for c, kv in changes.items()),
            "# Everything else is the original file (relative paths adjusted to this folder).", ""]
    new = "\n".join(h for h in head if h is not None) + "\n" + new
    if not edited_as_intended(new, text, changes, model_path, out_path):
        data = safe_load(text)  # the bounded parser (foundations/yamlfile.py), as every read
        for comp, kv in changes.items():
            data["components"][comp].update(kv)
        new = ("\n".join(h for h in head if h is not None)
               + "\n# (the original layout could not be kept: the file was re-written from its parsed content)\n"
               + yaml.safe_dump(absolute_paths(data, model_path.parent), sort_keys=False, default_flow_style=None,
                                width=120))
    out_path.parent.mkdir(parents=True, exist_ok=True)
    out_path.write_text(new)
    return out_path
