"""Values with their sources in a model YAML: `V_max: {value: 28 cm3/rev, source: "...", range: [lo, hi]}`.

Any leaf of a model or mechanics YAML may be written in this form; the loaders strip it to the plain value (what
the builders read) and keep the source by the leaf's key path ('drives.boom_left.V_max'). A source says where the
value comes from: a paper figure or equation, a datasheet or standard, a scaling law with its origin, or
`assumption: <the argument>`; only an assumption may carry a plausible `range` (the uncertainty study varies it).

A `sources:` section of the model gives sources of parameters that no YAML value sets (a component's defaults,
values a builder derives), keyed by a parameter-name pattern ('*_unit.cv_*.width'); read by dcsim.machines.params.
"""
from __future__ import annotations

from dataclasses import dataclass

SOURCED_KEYS = {"value", "source", "range"}


@dataclass
class Source:
    text: str
    range: list | None = None  # [lo, hi] as written (unit strings), only for an assumption

    @property
    def is_assumption(self) -> bool:
        return self.text.strip().lower().startswith("assumption")


def is_sourced(node) -> bool:
    return isinstance(node, dict) and "value" in node and "source" in node and set(node) <= SOURCED_KEYS


def parse_source(node, where: str, error=ValueError) -> Source:
    """A {source, range} (or a bare string) -> Source; a range on a value that is not an assumption is refused."""
    if isinstance(node, str):
        return Source(node)
    if not isinstance(node, dict) or not isinstance(node.get("source"), str):
        raise error(f"{where}: expected a source text, or {{source: '...', range: [lo, hi]}}")
    src = Source(node["source"], node.get("range"))
    if src.range is not None:
        if not (isinstance(src.range, list) and len(src.range) == 2):
            raise error(f"{where}.range: expected [lo, hi] with units, got {src.range!r}")
        if not src.is_assumption:
            raise error(f"{where}.range: only a value whose source starts with 'assumption:' has a plausible range")
    return src


def strip_sources(node, path: str = "", error=ValueError):
    """(the mapping with every {value, source, range} replaced by its value, {key path: Source})."""
    sources: dict[str, Source] = {}

    def walk(n, p):
        if is_sourced(n):
            sources[p] = parse_source(n, p, error)
            return walk(n["value"], p)
        if isinstance(n, dict):
            return {k: walk(v, f"{p}.{k}" if p else str(k)) for k, v in n.items()}
        if isinstance(n, list):
            return [walk(v, f"{p}[{i}]") for i, v in enumerate(n)]
        return n

    return walk(node, path), sources
