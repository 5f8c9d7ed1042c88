"""Read a model YAML file into a component tree, with errors that name the file, the key path and the fix.

    name: test_rig_dc
    fluid: {beta: 1.4e9 Pa, rho: 860 kg/m3, T: 40 degC}
    include: [excavator_mechanics.yaml]       # optional, merged (components, connections, design)
    components:
      pump: {type: ServoPump, V_max: 28 cm3/rev}
    connections:
      - [pump.A, cyl.A, cv_a.B]
    design:                                   # parameters that optimisation may change, with bounds
      acc.V0: [1 L, 40 L]
    run: {cycle: ../cycles/test_rig_sine.yaml, rtol: 1e-6}

Strings ending in .yaml/.yml/.csv are paths relative to the file that names them.
"""
from __future__ import annotations

from pathlib import Path

from dcsim.components import COMPONENT_TYPES
from dcsim.components.fluid import Fluid
from dcsim.core.component import ModelError, System, nearest
from dcsim.core.nodes import repeated_ports
from dcsim.foundations.units import UnitError, to_si
from dcsim.foundations.yamlfile import load_yaml as read_yaml_file
from dcsim.io.mechanics import load_mechanics
from dcsim.io.sourced import parse_source, strip_sources

MODEL_KEYS = ("name", "description", "fluid", "include", "components", "connections", "design", "run", "notes",
              "builder", "sizing", "sources")
FLUID_KEYS = {"beta": "Pa", "rho": "kg/m3", "T": "K", "nu_40": "m2/s", "nu_100": "m2/s"}
# options a model YAML names a file for, which io reads into the object the component takes: (type, option) -> reader
FILE_OPTIONS = {("PlanarLinkage", "mechanics"): load_mechanics}


class YamlError(ModelError):
    pass


def load_yaml(path) -> dict:
    """The top-level mapping of a YAML file; a missing, unreadable or malformed file is a YamlError."""
    return read_yaml_file(path, YamlError)


def resolve_path(value, base: Path):
    """A string naming a .yaml/.yml/.csv file, relative to the directory `base`, as an absolute path; other values
    unchanged."""
    if isinstance(value, str) and value.endswith((".yaml", ".yml", ".csv")):
        return str((base / value).resolve())
    return value


def parse_fluid(raw, where: str) -> Fluid:
    if raw is None:
        return Fluid()
    if not isinstance(raw, dict):
        raise YamlError(f"{where}: expected a mapping of fluid properties")
    values = {}
    for key, value in raw.items():
        if key not in FLUID_KEYS:
            raise YamlError(f"{where}.{key}: unknown fluid property{nearest(key, FLUID_KEYS)}; valid: "
                            f"{', '.join(FLUID_KEYS)}")
        try:
            values[key] = to_si(value, FLUID_KEYS[key])
        except UnitError as exc:
            raise YamlError(f"{where}.{key}: {exc}") from None
    return Fluid(**values)


def merged_model_dict(path) -> tuple[dict, Path]:
    """The model mapping with its includes merged in (included first, the file's own entries win)."""
    path = Path(path)
    data, sources = strip_sources(load_yaml(path), error=YamlError)  # {value, source}: see io/sourced.py
    for key in data:
        if key not in MODEL_KEYS and "builder" not in data:  # a builder validates its own sections
            raise YamlError(f"{path}: unknown top-level key '{key}'{nearest(key, MODEL_KEYS)}; valid: "
                            f"{', '.join(MODEL_KEYS)}")
    section_types = {"components": dict, "connections": list, "design": dict, "include": list, "run": dict,
                     "fluid": dict}
    for key in ("name", "description"):
        if key in data and not isinstance(data[key], str):
            raise YamlError(f"{path}: {key}: expected text, got a {type(data[key]).__name__}")
    for key, kind in section_types.items():  # a section of the wrong type would fail later, far from its cause
        if data.get(key) is not None and not isinstance(data[key], kind):
            example = "name: {type: ..., ...}" if kind is dict else "- ..."
            raise YamlError(f"{path}: {key}: expected a {'mapping' if kind is dict else 'list'} ({example}), got "
                            f"a {type(data[key]).__name__}")
    merged = {"components": {}, "connections": [], "design": {}}
    for inc in data.get("include") or []:
        sub, _ = merged_model_dict(path.parent / inc)
        sources = {**sub.pop("_sources", {}), **sources}
        merged["components"].update(sub.get("components") or {})
        merged["connections"] += sub.get("connections") or []
        merged["design"].update(sub.get("design") or {})
        for k, v in sub.items():
            if k not in merged:
                merged[k] = v
    for comp_name, entry in (data.get("components") or {}).items():
        if isinstance(entry, dict) and entry.get("type") is None and comp_name in merged["components"]:
            merged["components"][comp_name] = {**merged["components"][comp_name], **entry}  # patch an include
        else:
            merged["components"][comp_name] = entry
    merged["connections"] += data.get("connections") or []
    merged["design"].update(data.get("design") or {})
    for k, v in data.items():
        if k not in ("components", "connections", "design", "include"):
            merged[k] = v
    merged["_base"] = str(path.parent)
    merged["_sources"] = sources
    for pattern, node in (data.get("sources") or {}).items():  # parameters no value above sets
        merged["_sources"][f"sources.{pattern}"] = parse_source(node, f"{path}: sources.{pattern}", YamlError)
    return merged, path


def with_fluid(data: dict, overrides: dict | None) -> tuple[dict, dict]:
    """(the model mapping with the 'fluid.*' values of `overrides` in its fluid section, the other overrides).

    The fluid is the model's one source of the oil's state: a component or a machine builder takes its oil
    properties from the fluid section unless the file sets them, so a fluid value is given before anything is
    built from it (a structural entry of dcsim.Parameters)."""
    fluid, rest = {}, {}
    for key, value in (overrides or {}).items():
        head, _, prop = key.partition(".")
        (fluid if head == "fluid" else rest)[prop if head == "fluid" else key] = value
    if not fluid:
        return data, rest
    return {**data, "fluid": {**(data.get("fluid") or {}), **fluid}}, rest


def build_system(data: dict, path: Path, overrides: dict | None = None) -> System:
    """Components and connections of a merged model mapping -> System. overrides: {'comp.param': value} (the
    fluid's values are in `data`: with_fluid)."""
    base = Path(data["_base"])
    fluid = parse_fluid(data.get("fluid"), f"{path}: fluid")
    system = System(data.get("name", path.stem))
    system.fluid = fluid
    comps = data.get("components")
    if not isinstance(comps, dict) or not comps:
        raise YamlError(f"{path}: 'components' must be a non-empty mapping of name -> {{type: ..., ...}}")
    by_comp: dict[str, dict] = {}
    for key, value in (overrides or {}).items():
        if "." not in key:
            raise YamlError(f"--set {key}: expected component.parameter=value")
        comp_name, param = key.rsplit(".", 1)
        if comp_name not in comps:
            raise YamlError(f"--set {key}: no component '{comp_name}' in {path}{nearest(comp_name, comps)}")
        by_comp.setdefault(comp_name, {})[param] = value
    for name, entry in comps.items():
        where = f"{path}: components.{name}"
        if not isinstance(entry, dict) or "type" not in entry:
            got = "no 'type' key" if isinstance(entry, dict) else f"a {type(entry).__name__}"
            raise YamlError(f"{where}: expected a mapping with a 'type' key, e.g. {{type: Volume, V: 1 L}}, got "
                            f"{got} (the types: docs/components/README.md)")
        type_name = entry["type"]
        cls = COMPONENT_TYPES.get(type_name)
        if cls is None:
            raise YamlError(f"{where}.type: unknown component type '{type_name}'{nearest(type_name, COMPONENT_TYPES)}")
        values = {k: resolve_path(v, base) for k, v in entry.items() if k != "type"}
        for (file_type, option), read in FILE_OPTIONS.items():
            if type_name == file_type and isinstance(values.get(option), str):
                try:
                    values[option] = read(values[option])
                except ValueError as exc:
                    raise YamlError(f"{where}.{option}: {exc}") from None
        for fk, fv in fluid.defaults().items():
            if fk in cls.params and fk not in values:
                values[fk] = fv
        values.update(by_comp.get(name, {}))
        try:
            comp = cls(name, **values)
        except ModelError as exc:
            raise YamlError(f"{where}: {exc}") from None
        system.add(comp)
    if not data.get("connections") and len(comps) > 1:
        raise YamlError(f"{path}: connections: missing or empty; {len(comps)} components need their ports joined, "
                        f"e.g. connections: [[pump.A, cyl.A]]")
    for i, conn in enumerate(data.get("connections") or []):
        if not isinstance(conn, list) or len(conn) < 2:
            raise YamlError(f"{path}: connections[{i}]: expected a list of at least two port names, got {conn!r}")
        system.connect(*conn)
    repeated = repeated_ports(data.get("connections") or [])
    if repeated:  # one node is one list: merge the lists into one if they are one node
        raise YamlError(f"{path}: {'; '.join(repeated)} (one node is one list; merge them if they are one node)")
    mark_design(system, data.get("design"), path)
    return system


def mark_design(system: System, design: dict | None, path):
    """Mark the `design:` parameters ({'acc.V0': [lower, upper]}) of a built system as design variables."""
    for key, bounds in (design or {}).items():
        comp_path, _, param = key.rpartition(".")
        try:
            comp = system[comp_path]
        except ModelError as exc:
            raise YamlError(f"{path}: design.{key}: {exc}") from None
        if not (isinstance(bounds, list) and len(bounds) == 2):
            raise YamlError(f"{path}: design.{key}: expected [lower, upper] with units, got {bounds!r}")
        try:
            comp.mark_design(param, *bounds)
        except ModelError as exc:
            raise YamlError(f"{path}: design.{key}: {exc}") from None
