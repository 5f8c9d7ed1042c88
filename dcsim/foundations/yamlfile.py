"""Reading a YAML file: a mapping back, or one clear error line that names the file."""
from __future__ import annotations

from pathlib import Path

import yaml


class YamlFileError(ValueError):
    """A YAML file that is missing, unreadable, not valid YAML or not a mapping at the top level."""


def load_yaml(path, error: type[Exception] = YamlFileError) -> dict:
    """The top-level mapping of the YAML file at `path`.

    `error` is the exception class raised (with a message that starts with the path), so that each caller keeps
    the error type its own callers catch (a model error in a model loader)."""
    path = Path(path)
    if not path.exists():
        raise error(f"{path}: file not found")
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError as exc:
        raise error(f"{path}: not a UTF-8 text file (byte {exc.start}: {exc.reason})") from None
    except OSError as exc:
        raise error(f"{path}: cannot be read: {exc.strerror or exc}") from None
    except yaml.YAMLError as exc:
        raise error(f"{path}: not valid YAML: {' '.join(str(exc).split())}") from None
    if not isinstance(data, dict):
        raise error(f"{path}: expected a mapping at the top level, got {type(data).__name__}")
    return data
