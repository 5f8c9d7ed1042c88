"""The sizing methods by the name `sizing.method` gives them, chosen once per sizing."""
from __future__ import annotations

from dcsim.studies.sizing.full import FullSizing
from dcsim.studies.sizing.setup import METHODS
from dcsim.studies.sizing.staged import StagedSizing

METHOD_CLASSES = {cls.name: cls for cls in (FullSizing, StagedSizing)}
assert tuple(METHOD_CLASSES) == METHODS, "setup.METHODS validates sizing.method: keep both lists the same"


def sizing_method(model, cycles, setup):
    """The SizingMethod (problem.py) that setup.method names, for these cycles."""
    return METHOD_CLASSES[setup.method](model, cycles, setup)
