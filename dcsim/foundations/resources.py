"""Where the shipped models, cycles and data are: the one place that knows.

They are package data under dcsim/shipped/ (models/, cycles/, data/), read through importlib.resources: in a
wheel they are copies inside the installed package; in an editable checkout dcsim/shipped/ links to the
repository's own models/, cycles/ and data/, so an edit there is what the next run reads.

A user names a shipped file the way the repository does ('models/excavator.yaml', 'cycles/lift_7m.yaml') or by
its short name ('excavator' for a model, 'lift_7m' for a cycle); a file of that name in the current folder always
wins over the shipped one (see `find_input`).
"""
from __future__ import annotations

from importlib import resources
from pathlib import Path

KINDS = ("models", "cycles", "data")  # the shipped folders


def shipped_root() -> Path:
    """The folder holding the shipped models/, cycles/ and data/."""
    return Path(str(resources.files("dcsim") / "shipped"))


ROOT = shipped_root()  # shipped('models/x.yaml') == ROOT / 'models/x.yaml'


def shipped(relative: str) -> Path:
    """The path of a shipped file, e.g. shipped('models/excavator.yaml')."""
    return shipped_root() / relative


def shipped_names(kind: str) -> list[str]:
    """Short names of the shipped files of one kind ('models' -> ['diagnosis_rig', 'excavator', ...])."""
    folder = shipped_root() / kind
    return sorted(p.stem for p in folder.glob("*.yaml")) if folder.is_dir() else []


def find_input(name, kind: str) -> str:
    """A model or cycle the user named: a file that exists as given (the user's own) wins; else the shipped file
    of that relative path ('models/excavator.yaml') or short name ('excavator'); else the name unchanged, so that
    the reader reports it as not found."""
    text = str(name)
    if Path(text).exists():
        return text
    candidates = [shipped(text)]
    if "/" not in text and "\\" not in text:
        stem = text[:-5] if text.endswith(".yaml") else text
        candidates.append(shipped(f"{kind}/{stem}.yaml"))
    for candidate in candidates:
        if candidate.is_file():
            return str(candidate)
    return text
