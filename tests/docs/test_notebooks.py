"""Every example notebook in scripts/notebooks/ runs top to bottom without an error and draws at least one figure.

Needs nbclient, nbformat and ipykernel (the 'test' extra). Set DCSIM_NOTEBOOK_OUT=DIR to keep the executed
notebooks and their figures (DIR/<notebook>.ipynb, DIR/<notebook>_<cell>_<n>.png) for a look.
"""
from __future__ import annotations

import base64
import os
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOKS = sorted((ROOT / "scripts" / "notebooks").glob("*.ipynb"))

nbformat = pytest.importorskip("nbformat", reason="nbformat is not installed (pip install -e '.[test]')")
nbclient = pytest.importorskip("nbclient", reason="nbclient is not installed (pip install -e '.[test]')")
pytest.importorskip("ipykernel", reason="ipykernel (the python3 kernel) is not installed (pip install -e '.[test]')")


def execute(path: Path, timeout: int = 300):
    nb = nbformat.read(path, as_version=4)
    client = nbclient.NotebookClient(nb, kernel_name="python3", timeout=timeout,
                                     resources={"metadata": {"path": str(path.parent)}})
    client.execute()
    return nb


def images(nb) -> list[tuple[int, bytes]]:
    found = []
    for i, cell in enumerate(nb.cells):
        for out in cell.get("outputs", []):
            png = out.get("data", {}).get("image/png")
            if png:
                found.append((i, base64.b64decode(png)))
    return found


def test_notebooks_exist():
    assert len(NOTEBOOKS) >= 2, f"expected the example notebooks in {ROOT / 'scripts/notebooks'}"


# the sizing notebook (about 30 s) runs with the slow tests: `python -m pytest -q -m slow`
@pytest.mark.parametrize("path", [pytest.param(p, marks=pytest.mark.slow) if p.stem == "03_sizing" else p
                                  for p in NOTEBOOKS], ids=[p.stem for p in NOTEBOOKS])
def test_notebook_runs(path, monkeypatch):
    # the kernel inherits the environment: CI's MPLBACKEND=Agg would hide the figures (the notebooks also
    # select the inline backend themselves)
    monkeypatch.delenv("MPLBACKEND", raising=False)
    t0 = time.perf_counter()
    try:
        nb = execute(path)
    except nbclient.exceptions.CellExecutionError as exc:
        pytest.fail(f"{path.name}: a cell failed:\n{exc}")
    wall = time.perf_counter() - t0
    errors = [o for c in nb.cells for o in c.get("outputs", []) if o.get("output_type") == "error"]
    assert not errors, f"{path.name}: error outputs {errors}"
    figs = images(nb)
    assert figs, f"{path.name}: no cell produced a figure (image/png output)"
    keep = os.environ.get("DCSIM_NOTEBOOK_OUT")
    if keep:
        out = Path(keep)
        out.mkdir(parents=True, exist_ok=True)
        nbformat.write(nb, out / path.name)
        for n, (cell, png) in enumerate(figs):
            (out / f"{path.stem}_{cell:02d}_{n}.png").write_bytes(png)
    print(f"{path.name}: {len(figs)} figures in {wall:.1f} s")
