import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(autouse=True)
def _in_repo_root(monkeypatch):
    monkeypatch.chdir(ROOT)


@pytest.fixture(scope="session")
def rig_solution():
    from dcsim.api import load_model

    os.chdir(ROOT)
    return load_model(ROOT / "models/test_rig_dc.yaml").simulate()
