"""Reading a YAML file: a mapping back, or one clear error line that names the file.

Aliases are bounded: a document whose aliases expand to more than MAX_ALIAS_NODES nodes beyond its own (the
"billion laughs" shape: a few lines of nested aliases that stand for 10^9 values) is refused before anything walks
it. PyYAML builds such a document as shared references at once; what hangs is every later walk over it (a copy,
unit parsing, a JSON dump), which sees the full expansion.
"""
from __future__ import annotations

from pathlib import Path

import yaml

from dcsim.foundations.textfile import MAX_BYTES, read_text

MAX_ALIAS_NODES = 100_000  # nodes reached through aliases beyond the document's own; real files use a few dozen


class YamlFileError(ValueError):
    """A YAML file that is missing, unreadable, not valid YAML or not a mapping at the top level."""


class AliasBombError(yaml.YAMLError):
    """A document whose aliases expand beyond MAX_ALIAS_NODES."""


def expanded_size(node, memo: dict) -> int:
    """Nodes in the tree `node` stands for, every alias expanded (each distinct node counted once: linear time)."""
    key = id(node)
    if key in memo:
        return memo[key]
    memo[key] = 1  # a node that contains itself (a recursive alias) counts once
    if isinstance(node, yaml.SequenceNode):
        size = 1 + sum(expanded_size(v, memo) for v in node.value)
    elif isinstance(node, yaml.MappingNode):
        size = 1 + sum(expanded_size(k, memo) + expanded_size(v, memo) for k, v in node.value)
    else:
        size = 1
    memo[key] = size
    return size


# libyaml's parser where PyYAML has it (about 10x faster than the pure-Python one on the model files)
_SafeLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class BoundedLoader(_SafeLoader):
    """yaml's safe loader that refuses a document whose aliases expand to more than MAX_ALIAS_NODES extra nodes."""

    def construct_mapping(self, node, deep=False):
        """A key written twice in one mapping is an error: YAML keeps the last silently, so a pasted second
        `lp:` or `d_K:` would change a model without a word (keys brought in by a `<<:` merge may be overridden)."""
        if isinstance(node, yaml.MappingNode):
            seen = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge" or not isinstance(key_node, yaml.ScalarNode):
                    continue
                key = (self.resolve(yaml.ScalarNode, key_node.value, (True, False))
                       if key_node.tag is None else key_node.tag, key_node.value)
                if key in seen:
                    raise yaml.constructor.ConstructorError(
                        None, None, f"key '{key_node.value}' appears twice in this mapping (first at line "
                        f"{seen[key] + 1}); YAML would keep the second silently", key_node.start_mark)
                seen[key] = key_node.start_mark.line
        return super().construct_mapping(node, deep=deep)

    def get_single_node(self):
        node = super().get_single_node()
        if node is not None:
            memo: dict = {}
            expanded = expanded_size(node, memo)
            if expanded - len(memo) > MAX_ALIAS_NODES:
                raise AliasBombError(f"its aliases (*name) expand to {expanded:.3g} values from {len(memo)} "
                                     f"written ones (more than {MAX_ALIAS_NODES} repeated through aliases): "
                                     f"refused as an alias bomb")
        return node


def safe_load(text: str):
    """yaml.safe_load with bounded aliases (BoundedLoader)."""
    loader = BoundedLoader(text)
    try:
        return loader.get_single_data()
    finally:
        loader.dispose()


def yaml_problem(exc: Exception, text: str = "") -> str:
    """' at line L, column C: what' of a YAML error (its own text repeats '<unicode string>' and the context)."""
    if isinstance(exc, yaml.reader.ReaderError):  # a character YAML does not allow, e.g. a NUL byte
        return (f" at line {text[:exc.position].count(chr(10)) + 1}: character #x{exc.character:04x} is not "
                f"allowed ({exc.reason})")
    mark = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None) or " ".join(str(exc).split())
    where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
    return f"{where}: {problem}"


def load_yaml(path, error: type[Exception] = YamlFileError) -> dict:
    """The top-level mapping of the YAML file at `path`.

    `error` is the exception class raised (with a message that starts with the path), so that each caller keeps
    the error type its own callers catch (a model error in a model loader)."""
    path = Path(path)
    text = read_text(path, error, MAX_BYTES, "YAML file")
    try:
        data = safe_load(text)
    except AliasBombError as exc:
        raise error(f"{path}: {exc}") from None
    except yaml.YAMLError as exc:
        raise error(f"{path}: not valid YAML{yaml_problem(exc, text)}") from None
    except RecursionError:
        raise error(f"{path}: nested too deeply to be a dcsim file; refused") from None
    if data is None:
        raise error(f"{path}: empty (no YAML content); expected a mapping of 'key: value' lines")
    if not isinstance(data, dict):
        raise error(f"{path}: expected a mapping at the top level, got {type(data).__name__}")
    return data
