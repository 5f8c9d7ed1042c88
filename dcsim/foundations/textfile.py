"""Reading a user's text file (YAML, CSV, JSON) whole, bounded: the text back, or one error line that names the file.

Only a regular file is read: a pipe would block forever and a device (/dev/zero, /dev/urandom) never ends, so
both are refused before any byte is read (the file is opened non-blocking, then checked, so nothing can be swapped
in between). At most `limit` bytes are read, whatever the file system says its size is (/proc files say 0).
"""
from __future__ import annotations

import os
import stat
from pathlib import Path

MAX_BYTES = 64 * 2**20  # a model, cycle, map file or measured record is kilobytes to megabytes


def read_text(path, error: type[Exception] = ValueError, limit: int = MAX_BYTES, what: str = "file") -> str:
    """The UTF-8 text of the regular file `path` (a leading byte-order mark dropped, as spreadsheets write one).

    Raises `error` with a message that starts with the path: missing, a folder, not a regular file, larger than
    `limit` bytes, unreadable, or not UTF-8 (with the line of the first bad byte). `what` names the kind of file
    in the size message ("measured record")."""
    path = Path(path)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
    except FileNotFoundError:
        raise error(f"{path}: file not found") from None
    except IsADirectoryError:
        raise error(f"{path}: is a folder; expected a file") from None
    except OSError as exc:
        raise error(f"{path}: cannot be read: {exc.strerror or exc}") from None
    try:
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            raise error(f"{path}: is a folder; expected a file")
        if not stat.S_ISREG(info.st_mode):
            raise error(f"{path}: not a regular file (a pipe, socket or device, which may never end); expected a "
                        f"{what} on disk")
        if info.st_size > limit:
            raise error(f"{path}: {info.st_size / 2**20:.0f} MiB, larger than any {what} dcsim reads "
                        f"({limit / 2**20:.0f} MiB at most); refused")
    except BaseException:
        os.close(fd)
        raise
    with os.fdopen(fd, "rb") as fh:
        try:
            data = fh.read(limit + 1)
        except OSError as exc:
            raise error(f"{path}: cannot be read: {exc.strerror or exc}") from None
    if len(data) > limit:
        raise error(f"{path}: more than {limit / 2**20:.0f} MiB, larger than any {what} dcsim reads; refused")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[:exc.start].count(b"\n") + 1
        raise error(f"{path}: not a UTF-8 text file (line {line}, byte {exc.start}: {exc.reason}); save it as "
                    f"UTF-8") from None
