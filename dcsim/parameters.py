"""dcsim.Parameters: the table a run consumes, one entry per parameter, with its SI value, unit, doc and source.

    params = model.default_parameters()                  # what the model file, its sources and the classes give
    params.update({"cyl.d_K": "90 mm", "fluid.T": "60 degC"})
    params.search("d_K")                                 # entries whose name or doc contains the words
    params.table()                                       # the rows `dcsim params` prints
    params.to_dict(); Parameters.from_dict(d)

Entries:
- component parameters and options ('cyl.d_K', 'pump.loss_model'): a parameter that is a symbol of the DAE changes
  the parameter vector only; one frozen into the equations (a loss map's temperature) or an option is structural.
- 'fluid.beta', 'fluid.rho', 'fluid.T', 'fluid.nu_40', 'fluid.nu_100': the model's one fluid. Every component's
  oil properties follow it unless the model file sets them; changing it builds the model again (structural).
- a machine's 'mech.*' (masses, geometry, start pose) and 'fuel.*' (Eq. 15): structural (a machine file's builder
  derives controller gains, start pressures and the cycle's inverse kinematics from them).
Links: names that are one physical value in two places (a DC drive's pump size and its controller's feedforward)
are set together by `update`.

The sources come from the model YAML's `{value, source, range}` leaves and its `sources:` section
(dcsim/machines/params.py); a value set by `update` says so in its source.
"""
from __future__ import annotations

import difflib
import math
from dataclasses import asdict, dataclass, replace

from dcsim.core.component import ModelError, nearest
from dcsim.foundations.units import UnitError, to_display, to_si

FLUID_UNITS = {"beta": "Pa", "rho": "kg/m3", "T": "K", "nu_40": "m2/s", "nu_100": "m2/s"}
FLUID_DOCS = {"beta": "effective bulk modulus of the oil", "rho": "oil density", "T": "oil temperature",
              "nu_40": "kinematic viscosity at 40 degC", "nu_100": "kinematic viscosity at 100 degC"}


@dataclass(frozen=True)
class Entry:
    """One parameter: its value (SI float, or an option's name), unit ('' for an option), doc, source."""

    name: str
    value: object
    unit: str = ""
    doc: str = ""
    source: str = ""
    range: tuple | None = None  # (lo, hi) SI: an assumption's plausible range (the uncertainty band varies it)
    structural: bool = False  # True: a change builds the model again (the equations depend on it)
    kind: str = "parameter"  # parameter | option | fluid | machine
    origin: str | None = None  # the YAML key the value (and its range) comes from: one factor per key
    choices: tuple | None = None  # an option's valid values
    positive: bool = False
    bounds: tuple | None = None
    listed: bool = True  # in the table: used by the built equations, or a machine-level or fluid value

    def display(self) -> str:
        if self.kind == "option" or not isinstance(self.value, (int, float)):
            return f"{self.name} = {self.value}"
        shown, unit = to_display(self.value, self.unit)
        return f"{self.name} = {float(shown):.6g}" + ("" if unit in ("1", "") else f" {unit}")


class Parameters:
    """name -> Entry, with the values set since the defaults (`changes`) kept apart from the defaults."""

    def __init__(self, entries: dict[str, Entry] | list[Entry], links: dict | None = None, where: str = "model"):
        items = entries.values() if isinstance(entries, dict) else entries
        self._entries: dict[str, Entry] = {e.name: e for e in items}
        self.links = {k: tuple(v) for k, v in (links or {}).items()}
        self.where = where
        self._changes: dict[str, object] = {}
        # component path -> its check_values (values valid alone, impossible together: a rod wider than its bore)
        self.checks: dict = {}

    # ------------------------------------------------------------------------------------------- reading
    def __getitem__(self, name: str):
        return self.entry(name).value

    def entry(self, name: str) -> Entry:
        if name not in self._entries:
            raise ModelError(f"no parameter '{name}' in {self.where}{nearest_name(name, self._entries)}")
        return self._entries[name]

    def __contains__(self, name) -> bool:
        return name in self._entries

    def __iter__(self):
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)

    def keys(self):
        return self._entries.keys()

    def entries(self) -> list[Entry]:
        return list(self._entries.values())

    def values(self) -> dict:
        """{name: value} of every entry (SI floats, option names)."""
        return {n: e.value for n, e in self._entries.items()}

    @property
    def changes(self) -> dict:
        """{name: value} set by `update` since the defaults, in the order set (links included)."""
        return dict(self._changes)

    def structural_changes(self) -> dict:
        return {k: v for k, v in self._changes.items() if self._entries[k].structural}

    def search(self, words: str) -> list[Entry]:
        """The entries whose name or doc contains every word (case-insensitive)."""
        terms = words.lower().split()
        return [e for e in self._entries.values() if all(t in f"{e.name} {e.doc}".lower() for t in terms)]

    # ------------------------------------------------------------------------------------------- changing
    def update(self, values: dict, source: str = "set: Parameters.update / --set") -> Parameters:
        """Set values (SI numbers or unit strings; an option by its name). Unknown names, units that do not
        convert and options outside their choices are one ModelError each. Linked names follow."""
        converted = {name: (self.convert(name, raw), raw) for name, raw in dict(values).items()}
        self._check_together(converted)  # all of them at once: a smaller bore with a smaller rod is fine
        for name, (si, _) in converted.items():
            for target in (name, *self.links.get(name, ())):
                if target in self._entries:
                    self._set(target, si, source)
        return self

    def _check_together(self, converted: dict):
        """The components' check_values on their values as this update leaves them."""
        def of(name):
            return name.rpartition(".")[0]

        for comp in {of(name) for name in converted} & set(self.checks):
            values = {k.rpartition(".")[2]: e.value for k, e in self._entries.items() if of(k) == comp}
            values.update({k.rpartition(".")[2]: si for k, (si, _) in converted.items() if of(k) == comp})
            try:
                self.checks[comp](values)
            except ModelError as exc:
                given = ", ".join(f"{k}={raw}" for k, (_, raw) in converted.items() if of(k) == comp)
                raise ModelError(f"{given}: {exc}") from None

    def _set(self, name: str, value, source: str):
        e = self._entries[name]
        was = e.source if not e.source.startswith("set:") else e.source.split("(the model file's: ", 1)[-1][:-1]
        self._entries[name] = replace(e, value=value, source=f"{source} (the model file's: {was or 'none'})",
                                      range=None)
        self._changes[name] = value

    def convert(self, name: str, raw):
        """The SI value (or option name) `raw` means for the parameter `name`, checked."""
        e = self.entry(name)
        if e.kind == "option":
            if e.choices and raw not in e.choices:
                raise ModelError(f"{name}: option value {raw!r} is not one of {list(e.choices)}"
                                 f"{nearest(str(raw), map(str, e.choices))}")
            return raw
        if isinstance(raw, bool):
            raise ModelError(f"{name}: expected a value in {e.unit}, got {raw!r}")
        try:
            value = float(to_si(raw, e.unit))
        except (UnitError, ValueError, TypeError) as exc:
            raise ModelError(f"{name}={raw}: expected a value in {e.unit} ({exc})") from None
        if not math.isfinite(value):
            raise ModelError(f"{name}={raw}: not a finite number (expected a value in {e.unit})")
        if e.positive and value <= 0:
            raise ModelError(f"{name}={raw}: must be positive ({e.doc or e.unit})")
        if e.bounds is not None:
            lo, hi = e.bounds
            if (lo is not None and value < lo) or (hi is not None and value > hi):
                raise ModelError(f"{name}={raw}: outside its valid range [{lo}, {hi}] {e.unit}")
        return value

    def copy(self) -> Parameters:
        new = Parameters(dict(self._entries), self.links, self.where)
        new._changes = dict(self._changes)
        new.checks = dict(self.checks)
        return new

    # ------------------------------------------------------------------------------------------- tables
    def table(self, kinds=("parameter", "machine", "fluid")) -> list[dict]:
        """One row per numeric parameter: name, value (SI), unit, doc, source; `range` [lo, hi] (SI) and `from`
        (the YAML key) for an assumption with a plausible range. What `dcsim params` prints."""
        rows = []
        for e in self._entries.values():
            if e.kind not in kinds or e.kind == "option" or not e.listed:
                continue
            row = {"name": e.name, "value": e.value, "unit": e.unit, "doc": e.doc, "source": e.source}
            if e.range is not None:
                row["range"] = list(e.range)
                row["from"] = e.origin
            rows.append(row)
        return rows

    def uncertain_factors(self) -> dict[str, dict]:
        """The assumptions with a plausible range, one factor per YAML key: {key: {"names", "low", "high",
        "central", "unit", "source"}} (a key that sets several parameters, every hose's zeta, varies them
        together)."""
        factors: dict[str, dict] = {}
        carried = {e.origin for e in self._entries.values() if e.kind != "fluid"}
        for e in self._entries.values():
            if e.range is None or (e.kind == "fluid" and e.origin in carried):
                continue  # the fluid's range acts through the components that carry its value (no rebuild)
            f = factors.setdefault(e.origin or e.name, {"names": [], "low": e.range[0], "high": e.range[1],
                                                        "central": e.value, "unit": e.unit, "source": e.source})
            f["names"].append(e.name)
        return factors

    def to_dict(self) -> dict:
        """{name: {value, unit, doc, source, range, structural, kind, ...}}: JSON-ready, floats exact (repr)."""
        out = {}
        for e in self._entries.values():
            d = {k: v for k, v in asdict(e).items() if k != "name" and v not in (None, "", False)}
            d["value"] = e.value
            for k in ("range", "choices", "bounds"):
                if k in d:
                    d[k] = list(d[k])
            out[e.name] = d
        return {"entries": out, "links": {k: list(v) for k, v in self.links.items()}, "changes": self.changes}

    @classmethod
    def from_dict(cls, d: dict, where: str = "parameters") -> Parameters:
        entries = []
        for name, fields in d["entries"].items():
            f = dict(fields)
            for k in ("range", "choices", "bounds"):
                if f.get(k) is not None:
                    f[k] = tuple(f[k])
            entries.append(Entry(name, **f))
        p = cls(entries, d.get("links"), where)
        p._changes = dict(d.get("changes") or {})
        return p

    def __repr__(self) -> str:
        return f"<Parameters of {self.where}: {len(self)} entries, {len(self._changes)} changed>"

    def _repr_html_(self):
        import html

        rows = "".join(f"<tr><td>{html.escape(r['name'])}</td><td>{r['value']:.6g}</td><td>{html.escape(r['unit'])}"
                       f"</td><td>{html.escape(r['source'])}</td></tr>" for r in self.table())
        return f"<table><tr><th>name</th><th>SI value</th><th>unit</th><th>source</th></tr>{rows}</table>"


def nearest_name(key: str, names) -> str:
    """' (did you mean 'X'?)' for the name closest to `key`, ignoring case; when no whole name is near, the
    parameter part alone decides ('payload.mass' or 'mass' -> 'arm.payload_mass')."""
    names = list(names)
    hint = nearest(key, names)
    if hint:
        return hint
    by_param = {}
    for name in names:
        by_param.setdefault(name.rsplit(".", 1)[-1].lower(), name)
    word = key.rsplit(".", 1)[-1].lower()
    match = difflib.get_close_matches(word, list(by_param), n=1, cutoff=0.6)
    return f" (did you mean '{by_param[match[0]]}'?)" if match else ""


def parameters_of(model) -> Parameters:
    """The Parameters of a loaded dcsim.api.Model: every name Model.set takes, the fluid's entries, sources from
    the model file (the table of dcsim/machines/params.py), structural flags from the built equations."""
    from dcsim.core.component import Component, walk
    from dcsim.machines.params import ParameterGroup, parameter_table

    rows = {r["name"]: r for r in parameter_table(model)}
    entries: list[Entry] = []
    machine = model.machine
    for comp in walk(model.system):
        if not comp.path:
            continue
        group = isinstance(comp, ParameterGroup)
        for name, decl in comp.params.items():
            full = f"{comp.path}.{name}"
            row = rows.get(full, {})
            rng = tuple(row["range"]) if "range" in row else None
            entries.append(Entry(full, float(comp.values[name]), decl.unit, decl.doc, row.get("source", ""), rng,
                                 structural=group or name in comp.structural,
                                 kind="machine" if group else "parameter", origin=row.get("from"),
                                 positive=decl.positive, bounds=tuple(decl.bounds) if decl.bounds else None,
                                 listed=full in rows))
        for name, decl in comp.options.items():
            entries.append(Entry(f"{comp.path}.{name}", comp.option_values.get(name), "", decl.doc, "",
                                 structural=True, kind="option", choices=tuple(decl.choices) if decl.choices else None))
    fluid = getattr(model.system, "fluid", None)
    if fluid is not None:
        sources = model.data.get("_sources") or {}
        for key, unit in FLUID_UNITS.items():
            src = sources.get(f"fluid.{key}")
            given = key in (model.data.get("fluid") or {})
            text = src.text if src else ("" if given else "dcsim default (components/fluid.py Fluid)")
            rng = tuple(to_si(v, unit) for v in src.range) if src is not None and src.range else None
            entries.append(Entry(f"fluid.{key}", float(getattr(fluid, key)), unit, FLUID_DOCS[key], text, rng,
                                 structural=True, kind="fluid", origin=f"fluid.{key}", positive=True))
    links = machine.parameter_links(model.variant) if machine is not None else {}
    out = Parameters(entries, links, model.source)
    out.checks = {comp.path: comp.check_values for comp in walk(model.system)
                  if comp.path and type(comp).check_values is not Component.check_values}
    return out
