"""Does a cycle drive every input of a model? An input no signal drives would be held at 0 without a word (a
cylinder with no load force, a controller with no reference), so it is refused unless the model file says so:

    run: {cycle: ../cycles/test_rig_sine.yaml, default_inputs: [load.F_ext]}   # held at 0 when a cycle omits it

`default_inputs` is a list of input names, or one list per system variant of a machine file ({dc: [...], ls: [...]}).
"""
from __future__ import annotations

from dcsim.core.component import ModelError, nearest


def default_inputs(run_settings: dict, variant, input_names, source: str) -> set[str]:
    """The model's run.default_inputs, checked: a list of names, each an input of the model."""
    value = (run_settings or {}).get("default_inputs")
    where = f"{source}: run.default_inputs"
    if value is None:
        return set()
    if isinstance(value, dict):  # per variant of a machine file
        value = value.get(variant, [])
        where += f".{variant}"
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise ModelError(f"{where}: expected a list of model input names, e.g. [load.F_ext], got {value!r}")
    names = list(input_names)
    for name in value:
        if name not in names:
            raise ModelError(f"{where}: '{name}' is not an input of the model{nearest(name, names)}; "
                             f"inputs: {', '.join(names) or 'none'}")
    return set(value)


def driven_inputs(cycle) -> set[str]:
    """The names a cycle gives a signal to (from its file, or built by a machine from a task-space path)."""
    return set(cycle.raw_signals) | set(cycle.signals)


def check_coverage(cycle, input_names, may_default: set[str], model_source: str):
    """Refuse a cycle (None: no cycle at all) that leaves a model input undriven unless the model allows it.
    A signal for an input the model does not have is named first: a misspelt name is the likelier cause of both."""
    for name in sorted(driven_inputs(cycle) - set(input_names)) if cycle is not None else ():
        raise ModelError(f"{cycle.source or cycle.name}: signals.{name}: the model has no input '{name}'"
                         f"{nearest(name, input_names)}; model inputs: {', '.join(input_names)}")
    missing = [n for n in input_names if n not in may_default and (cycle is None or n not in driven_inputs(cycle))]
    if not missing:
        return
    what = f"{cycle.source or cycle.name}: the cycle" if cycle is not None else f"{model_source}: no cycle given;"
    plural = len(missing) > 1
    them = "them" if plural else "it"
    raise ModelError(f"{what} drives no signal for the model input{'s' if plural else ''} {', '.join(missing)} of "
                     f"{model_source} ({'they' if plural else 'it'} would be held at 0); add signals, or list {them} "
                     f"in the model's run.default_inputs to hold {them} at 0 on purpose")
