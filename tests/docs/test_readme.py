"""The ```python blocks of README.md run as written: in order, in one shared namespace, with the Agg backend.

The working directory looks like the repository root (its top-level folders are linked into a temporary folder),
so the paths the README uses work, and the files the README writes (p.png, run.csv, ...) land in the temporary
folder, not in the checkout. A block whose fence reads ```python skip is shown but not run.
"""
from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
FENCE = re.compile(r"^```python([^\n]*)\n(.*?)^```", re.S | re.M)


def python_blocks(text: str) -> list[tuple[int, str]]:
    """[(line number of the fence, code)] of the ```python blocks not marked skip."""
    blocks = []
    for m in FENCE.finditer(text):
        if "skip" in m.group(1).split():
            continue
        blocks.append((text.count("\n", 0, m.start()) + 1, m.group(2)))
    return blocks


def test_fence_parser():
    text = "a\n```python\nx = 1\n```\n```bash\nls\n```\n```python skip\ny = 2\n```\n```python\nz = x\n```\n"
    assert python_blocks(text) == [(2, "x = 1\n"), (11, "z = x\n")]


@pytest.fixture
def repo_like_cwd(tmp_path, monkeypatch):
    for entry in ROOT.iterdir():
        if entry.name in (".git", "results", ".venv") or entry.name.startswith("."):
            continue
        (tmp_path / entry.name).symlink_to(entry, target_is_directory=entry.is_dir())
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    import matplotlib

    matplotlib.use("Agg")
    return tmp_path


def test_readme_python_blocks_run(repo_like_cwd):
    import matplotlib.pyplot as plt

    blocks = python_blocks((ROOT / "README.md").read_text())
    assert blocks, "README.md has no ```python block"
    namespace: dict = {"__name__": "__readme__"}
    for line, code in blocks:
        try:
            exec(compile(code, f"README.md, block at line {line}", "exec"), namespace)
        except Exception as exc:
            pytest.fail(f"README.md block at line {line} failed: {type(exc).__name__}: {exc}\n\n{code}")
        finally:
            plt.close("all")
    assert os.getcwd() == str(repo_like_cwd)
