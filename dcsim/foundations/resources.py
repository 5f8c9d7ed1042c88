"""Where the shipped models, cycles and data are: the one place that knows the repository layout."""
from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]  # the repository (models/, cycles/, data/ beside dcsim/)


def shipped(relative: str) -> Path:
    """The path of a shipped file, e.g. shipped('models/excavator.yaml')."""
    return ROOT / relative
