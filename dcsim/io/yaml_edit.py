"""Editing a user's model YAML text in place: set keys of a component, keep comments, order and layout.

Used to write a changed model beside the original (`dcsim diagnose` writes model_augmented.yaml this way): the
text is edited rather than re-dumped so that the user's comments survive, relative paths are rebased for the new
folder, and the result is checked by reading both files back (edited_as_intended).
"""
from __future__ import annotations

import os
import re
from pathlib import Path

import yaml

from dcsim.foundations.yamlfile import safe_load


def component_line(lines, comp):
    """(line index of 'comp:', indentation) inside the top-level 'components:' mapping."""
    in_comps = False
    ind = None
    for i, line in enumerate(lines):
        s = line.split("#", 1)[0].rstrip() if not line.lstrip().startswith("#") else ""
        if not s:
            continue
        if re.match(r"^components\s*:", s):
            in_comps = True
            continue
        if in_comps and re.match(r"^\S", s):
            in_comps = False
        if in_comps:
            m = re.match(r"^(\s+)([\w-]+)\s*:", s)
            if m:
                if ind is None:
                    ind = len(m.group(1))
                if len(m.group(1)) == ind and m.group(2) == comp:
                    return i, ind
    return None, None


def flow_mapping_span(text, pos):
    """(start, end) character offsets of the flow mapping that opens at text[pos] == '{' (end: its '}')."""
    depth, quote, i = 0, None, pos
    while i < len(text):
        ch = text[i]
        if quote:
            quote = None if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif ch == "#" and text[i - 1] in " \t\n":
            i = text.find("\n", i)
            if i < 0:
                return None
            continue
        elif ch == "{":
            depth += 1
        elif ch == "}":
            depth -= 1
            if depth == 0:
                return pos, i
        i += 1
    return None


def set_component_keys(text, comp, kv) -> str:
    """Set keys of one component entry in a model YAML text, keeping everything else as written."""
    lines = text.split("\n")
    i, ind = component_line(lines, comp)
    if i is None:
        return text
    line_start = sum(len(line) + 1 for line in lines[:i])
    after_colon = line_start + lines[i].index(":") + 1
    brace = text.find("{", after_colon)
    if brace >= 0 and not text[after_colon:brace].strip():
        span = flow_mapping_span(text, brace)
        if span is None:
            return text
        a, b = span
        body = text[a + 1:b]
        for key, val in kv.items():
            sval = yaml_scalar(val)
            m = re.search(rf"(^|[,{{\s]){re.escape(key)}\s*:[ \t]*([^,}}\n]*?)([ \t]*)(?=[,}}\n]|$)", body)
            if m:
                body = body[:m.start(2)] + sval + body[m.end(2):]
            else:
                body = body.rstrip() + f", {key}: {sval}"
        return text[:a + 1] + body + text[b:]
    # block mapping: the lines indented below 'comp:'
    last, child_ind = i, None
    for j in range(i + 1, len(lines)):
        s = lines[j]
        if s.strip() and not s.lstrip().startswith("#"):
            cur = len(s) - len(s.lstrip())
            if cur <= ind:
                break
            child_ind = child_ind or cur
            last = j
    child_ind = child_ind or ind + 2
    for key, val in kv.items():
        sval = yaml_scalar(val)
        for k in range(i + 1, last + 1):
            m = re.match(rf"^(\s{{{child_ind}}}){re.escape(key)}\s*:\s*([^#]*?)(\s*#.*)?$", lines[k])
            if m:
                lines[k] = f"{m.group(1)}{key}: {sval}{m.group(3) or ''}"
                break
        else:
            last += 1
            lines.insert(last, f"{' ' * child_ind}{key}: {sval}  # dcsim diagnose")
    return "\n".join(lines)


def yaml_scalar(val) -> str:
    """A value as YAML text on one line (a string quoted only where YAML needs it)."""
    if isinstance(val, str):
        s = yaml.safe_dump(val, default_flow_style=True).strip()
        return s[:-4].strip() if s.endswith("...") else s
    return f"{val:g}" if isinstance(val, float) else str(val)


PATH_PATTERN = re.compile(r"(?<![\w/.~-])((?:\.{1,2}/)?[\w.-]+(?:/[\w.-]+)*\.(?:ya?ml|csv))\b")


def rebase_paths(text, src_dir: Path, dst_dir: Path) -> str:
    """The text with its relative .yaml/.yml/.csv paths (outside comments) rewritten from src_dir to dst_dir."""
    if src_dir == dst_dir:
        return text
    out = []
    for line in text.split("\n"):
        if line.lstrip().startswith("#"):
            out.append(line)
            continue
        code, sep, comment = split_comment(line)

        def repl(m):
            p = m.group(1)
            if os.path.isabs(p):
                return p
            target = (src_dir / p).resolve()
            if os.path.commonpath([str(target), str(dst_dir)]) == os.path.sep:
                return str(target)  # different trees: an absolute path reads better than ../../../
            return os.path.relpath(target, dst_dir)
        out.append(PATH_PATTERN.sub(repl, code) + sep + comment)
    return "\n".join(out)


def split_comment(line):
    """(code, '#' or '', comment) of one YAML line; a '#' inside quotes is not a comment."""
    quote = None
    for i, ch in enumerate(line):
        if quote:
            quote = None if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif ch == "#" and (i == 0 or line[i - 1] in " \t"):
            return line[:i], "#", line[i + 1:]
    return line, "", ""


def absolute_paths(data, base: Path):
    """Parsed YAML data with its relative file paths made absolute against base."""
    if isinstance(data, dict):
        return {k: absolute_paths(v, base) for k, v in data.items()}
    if isinstance(data, list):
        return [absolute_paths(v, base) for v in data]
    if isinstance(data, str) and data.endswith((".yaml", ".yml", ".csv")) and not os.path.isabs(data):
        return str((base / data).resolve())
    return data


def edited_as_intended(new, old, changes, model_path, out_path) -> bool:
    """Whether the edited text `new` (at out_path) reads back as the original `old` (at model_path) with exactly
    `changes` ({component: {key: value}}) applied: same keys, same connections, paths pointing at the same files."""
    try:
        a, b = safe_load(new), safe_load(old)
    except yaml.YAMLError:
        return False
    if not isinstance(a, dict) or set(a) != set(b):
        return False
    for comp, entry in b["components"].items():
        got = a["components"].get(comp)
        if not isinstance(got, dict):
            return False
        want = dict(entry)
        want.update({k: safe_load(yaml_scalar(v)) for k, v in changes.get(comp, {}).items()})
        for k, v in want.items():
            gv = got.get(k)
            if isinstance(v, str) and v.endswith((".yaml", ".yml", ".csv")):
                if (model_path.parent / v).resolve() != (out_path.parent / str(gv)).resolve():
                    return False
            elif gv != v:
                return False
        if set(got) != set(want):
            return False
    return a.get("connections") == b.get("connections")


__all__ = ["set_component_keys", "component_line", "flow_mapping_span", "yaml_scalar", "rebase_paths",
           "split_comment", "absolute_paths", "edited_as_intended", "PATH_PATTERN"]
