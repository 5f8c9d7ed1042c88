"""A first run on an empty compile cache with compile_in_background() on (what `dcsim compare` and `dcsim run`
do): it runs interpreted at once and says so in one line; a background process compiles the same code into the
cache; the next run loads it (cache hits, nothing compiled in the foreground) and gives the same steps."""
from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

from dcsim.api import load_model
from dcsim.solve import compiled

ROOT = Path(__file__).resolve().parents[2]


def rows(cache: Path) -> list[list[str]]:
    log = cache / "log"
    return [line.split() for line in log.read_text().splitlines()] if log.exists() else []


@pytest.mark.skipif(compiled.compiler() is None or not hasattr(os, "fork"), reason="needs a C compiler and fork")
def test_a_cold_run_goes_interpreted_while_the_cache_is_filled_for_the_next(tmp_path, monkeypatch):
    cache = tmp_path / "cache"
    monkeypatch.setattr(compiled, "ALLOWED", True)
    monkeypatch.setenv("DCSIM_CACHE_DIR", str(cache))
    monkeypatch.setattr(compiled, "_announced", set())
    monkeypatch.setattr(compiled, "_background", [False])
    compiled.compile_in_background()
    with pytest.warns(compiled.CompileNote) as notes:
        first = load_model(ROOT / "models/test_rig_dc.yaml").simulate(t_end=0.5)
    said = [str(w.message) for w in notes if "not compiled yet" in str(w.message)]
    assert len(said) == 1 and "test_rig_dc" in said[0] and "background process (pid " in said[0]
    assert first.solver["compile_s"] == 0 and not first.solver["compiled"]  # it ran interpreted, and says so
    assert {r[0] for r in rows(cache)} == {"absent"}  # nothing was compiled by this process
    # the background processes (one per function: the DAE's and the output map's) end by themselves
    end = time.monotonic() + 600
    pending = cache / "pending"
    while pending.exists() and any(pending.iterdir()) and time.monotonic() < end:
        time.sleep(0.2)
    assert not any(pending.iterdir()), "the background compile did not finish"
    assert sum(r[0] == "miss" and r[1] == "compile" for r in rows(cache)) == 2
    position = len(rows(cache))
    again = load_model(ROOT / "models/test_rig_dc.yaml").simulate(t_end=0.5)
    new = rows(cache)[position:]
    assert new and all(r[0] == "hit" for r in new)  # loaded, not compiled
    assert again.solver["compiled"]
    assert again.solver["steps"] == first.solver["steps"]
    for name in first.dae.x_names:
        scale = max(abs(first[name]).max(), 1e-30)
        assert abs(again[name] - first[name]).max() <= 1e-7 * scale


@pytest.mark.skipif(compiled.compiler() is None or not hasattr(os, "fork"), reason="needs a C compiler and fork")
def test_the_command_line_says_that_a_first_run_goes_interpreted(tmp_path, monkeypatch, capsys):
    """The note is printed, not swallowed with IDAS's own output into the log (the integrator is built before
    that output is captured)."""
    from dcsim.cli import main

    cache = tmp_path / "cache"
    monkeypatch.setattr(compiled, "ALLOWED", True)
    monkeypatch.setenv("DCSIM_CACHE_DIR", str(cache))
    monkeypatch.setattr(compiled, "_announced", set())
    monkeypatch.setattr(compiled, "_background", [False])  # `dcsim run` turns it on; restored after the test
    cycle = tmp_path / "short.yaml"
    cycle.write_text((ROOT / "cycles/test_rig_sine.yaml").read_text().replace("duration: 10 s", "duration: 0.5 s"))
    assert main(["run", str(ROOT / "models/test_rig_dc.yaml"), "--cycle", str(cycle), "--out",
                 str(tmp_path / "out"), "--quiet"]) == 0
    said = [line for line in capsys.readouterr().err.splitlines() if "not compiled yet" in line]
    assert len(said) == 1 and said[0].startswith("note: dcsim: test_rig_dc: not compiled yet") and str(cache) in said[0]
    end = time.monotonic() + 600  # the background compile ends by itself; wait, so that tmp_path can go
    while (cache / "pending").exists() and any((cache / "pending").iterdir()) and time.monotonic() < end:
        time.sleep(0.2)
