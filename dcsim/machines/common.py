"""What every machine builder needs: a component from the library by type name, with errors that say where in the
machine YAML it came from, and file names in a section resolved against the YAML's directory."""
from __future__ import annotations

from pathlib import Path

from dcsim.components import COMPONENT_TYPES
from dcsim.core.component import Component, ModelError
from dcsim.io.model_yaml import YamlError, resolve_path


def make_component(type_name: str, name: str, values: dict, where: str) -> Component:
    """COMPONENT_TYPES[type_name](name, **values); a bad value is a YamlError that starts with `where`."""
    try:
        return COMPONENT_TYPES[type_name](name, **values)
    except ModelError as exc:
        raise YamlError(f"{where}: {exc}") from None
    except KeyError:
        raise YamlError(f"{where}: component type '{type_name}' is not available") from None


def resolve_paths(values: dict | None, base: Path) -> dict:
    """A section's values with every file name (.yaml/.yml/.csv) made absolute against the directory `base`."""
    return {k: resolve_path(v, base) for k, v in (values or {}).items()}
