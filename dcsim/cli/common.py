"""What the commands share: --set parsing and the progress line on stderr."""
from __future__ import annotations

import sys


def parse_sets(items) -> dict:
    """['comp.param=value', ...] (repeated --set) -> {'comp.param': value}; values read as YAML ('90 mm', 3, true)."""
    import yaml  # the commands' modules stay light until a command runs (dcsim --help)

    from dcsim.core.component import ModelError

    out = {}
    for item in items or []:
        if "=" not in item:
            raise ModelError(f"--set {item}: expected component.parameter=value (e.g. cyl.d_K='90 mm')")
        key, value = item.split("=", 1)
        parsed = yaml.safe_load(value) if value.strip() else value
        out[key.strip()] = parsed
    return out


def progress(t, t_end):
    """Model.simulate's progress callback: one line on stderr, rewritten in place."""
    sys.stderr.write(f"\r  t = {t:7.3f} / {t_end:.3f} s")
    if t >= t_end - 1e-9:
        sys.stderr.write("\n")
    sys.stderr.flush()
