"""Result folders that cannot lie: written aside, moved into place whole, one writer at a time.

    with ResultFolder("results/compare", status_files=("comparison.json",)) as folder:
        ... write everything into folder.path (a temporary folder beside the target) ...
        folder.commit()                      # status 'complete' stamped, then the target replaced as a whole

- `open` (entering the with) checks before any solving that the target can be written: not a file, not read-only,
  a name the file system accepts, holding no file dcsim did not write (a user's file, an input: replacing the
  folder would delete it; MANIFEST lists what dcsim wrote); and takes the lock DIR.lock (a second writer is
  refused with one line).
- `commit` stamps "status": "complete" into the status files and swaps the new folder in for the old one; the
  old one is kept until the new one is in place (signals are held back during the two renames).
- A run that fails or is interrupted (`finish(status)`, or any exception inside the with) never touches DIR: what it
  wrote goes to DIR.failed/ (replacing an earlier DIR.failed/), its status files marked 'failed' or 'interrupted'.
  A complete run removes a DIR.failed/ left by an earlier attempt, so the newest files always say what happened.
"""
from __future__ import annotations

import fcntl
import json
import os
import shutil
import signal
from contextlib import contextmanager
from pathlib import Path

from dcsim.foundations.interrupts import Interrupted

STATUSES = ("complete", "failed", "interrupted")
FAILED_SUFFIX = ".failed"
MANIFEST = ".dcsim-files"  # in every result folder: the files dcsim wrote there, one relative path a line


class OutputError(ValueError):
    """--out cannot be used: a file, read-only, a name too long, or another writer holds it."""


def _name_max(folder: Path) -> int:
    try:
        return os.pathconf(folder, "PC_NAME_MAX")
    except (OSError, ValueError):
        return 255


def failed_path(target) -> Path:
    target = Path(target)
    return target.with_name(target.name + FAILED_SUFFIX)


class ResultFolder:
    """One writer's result folder: see the module docstring. `option` names the CLI option in messages."""

    def __init__(self, target, status_files=(), option: str = "--out", replaces: bool = True):
        self.target = Path(target)
        self.replaces = replaces  # False: a folder written in place (a resumable sweep), never replaced whole
        self.status_files = tuple(status_files)
        self.option = option
        self.parent = self.target.parent if str(self.target.parent) else Path(".")
        self.path = self.parent / f".{self.target.name}.tmp-{os.getpid()}"
        self.lock_path = self.parent / f"{self.target.name}.lock"
        self._lock_fd = None
        self.status = None  # set by commit / finish

    # ---------------------------------------------------------------- checks and lock
    def _refuse(self, what: str):
        raise OutputError(f"{self.option} {self.target}: {what}")

    def check(self):
        """Everything that can be known before solving: the target is usable as a result folder."""
        t = self.target
        if t.exists() and not t.is_dir():
            self._refuse("exists and is a file, not a folder; give a folder name")
        longest = max(len(self.path.name), len(failed_path(t).name), len(self.lock_path.name))
        try:
            self.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            self._refuse(f"cannot create the folder {self.parent}: {exc.strerror or exc}")
        if not self.parent.is_dir():
            self._refuse(f"{self.parent} is not a folder")
        limit = _name_max(self.parent)
        if len(t.name.encode()) + (longest - len(t.name)) > limit:
            self._refuse(f"the name '{t.name[:40]}...' is {len(t.name.encode())} bytes; the file system allows "
                         f"{limit} (dcsim adds up to {longest - len(t.name)} for its temporary folder)")
        for folder in (self.parent, t) if t.exists() else (self.parent,):
            if not os.access(folder, os.W_OK | os.X_OK):
                self._refuse(f"{folder} is not writable")
        for folder in (t, failed_path(t)) if self.replaces else ():
            foreign = foreign_files(folder, self.status_files)
            if foreign:
                shown = ", ".join(f"'{name}'" for name in foreign[:3]) + (" ..." if len(foreign) > 3 else "")
                self._refuse(f"{folder} holds {len(foreign)} file(s) dcsim did not write there ({shown}); a "
                             f"result replaces its folder as a whole, so give a new or empty folder, or move "
                             f"those files out")

    def acquire(self):
        """Take DIR.lock (flock: a crashed writer's lock is released by the kernel); refuse a live second writer."""
        while True:
            fd = os.open(self.lock_path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = os.read(fd, 200).decode(errors="replace").strip() or "another process"
                os.close(fd)
                self._refuse(f"another dcsim ({holder}) is writing this folder (lock {self.lock_path}); wait for "
                             f"it to finish or give another {self.option}")
            try:
                same = os.fstat(fd).st_ino == os.stat(self.lock_path).st_ino
            except FileNotFoundError:
                same = False
            if same:  # not a lock file its previous holder removed while we opened it
                break
            os.close(fd)
        os.ftruncate(fd, 0)
        os.write(fd, f"pid {os.getpid()}".encode())
        self._lock_fd = fd
        self._clean_leftovers()

    def _clean_leftovers(self):
        """Under the lock no one else writes here: remove temporary folders of killed writers, and put back a
        previous result a killed writer had moved aside."""
        for stale in self.parent.glob(f".{self.target.name}.tmp-*"):
            shutil.rmtree(stale, ignore_errors=True)
        for old in sorted(self.parent.glob(f".{self.target.name}.old-*")):
            if not self.target.exists():
                os.rename(old, self.target)
            else:
                shutil.rmtree(old, ignore_errors=True)

    def release(self):
        if self._lock_fd is not None:
            try:
                os.unlink(self.lock_path)
            except FileNotFoundError:
                pass
            os.close(self._lock_fd)
            self._lock_fd = None

    def __enter__(self) -> "ResultFolder":
        self.check()
        self.acquire()
        try:
            self.path.mkdir()
        except OSError as exc:
            self.release()
            self._refuse(f"cannot create {self.path}: {exc.strerror or exc}")
        return self

    def __exit__(self, exc_type, exc, tb):
        try:
            if self.status is None and self.path.exists():
                interrupted = exc_type is not None and issubclass(exc_type, (Interrupted, KeyboardInterrupt))
                self.finish("interrupted" if interrupted else "failed",
                            None if interrupted or exc is None else str(exc))
        finally:
            shutil.rmtree(self.path, ignore_errors=True)
            self.release()
        return False

    # ---------------------------------------------------------------- ending
    def stamp(self, status: str, error: str | None = None):
        """Write `status` into each status file present (only over no status or 'writing': a part that finished
        keeps its own 'complete'); a missing first status file is created with the status alone."""
        for i, name in enumerate(self.status_files):
            path = self.path / name
            if path.exists():
                try:
                    data = json.loads(path.read_text())
                except (OSError, ValueError):
                    data = {"unreadable_partial_file": True}
            elif i == 0:
                data = {}
            else:
                continue
            data = _renamed(data, str(self.path), str(self.target if status == "complete" else
                                                      failed_path(self.target)))
            own = data.get("status")
            if own not in STATUSES or (i == 0 and (status == "complete" or own == "complete")):
                data["status"] = status  # the first file speaks for the whole folder
            if error and i == 0:
                data.setdefault("error", error)
            tmp = path.with_name(path.name + ".part")
            tmp.write_text(json.dumps(data, indent=2, allow_nan=False) + "\n")
            os.replace(tmp, path)

    def commit(self):
        """The run is complete: stamp it and replace the target as a whole."""
        self.stamp("complete")
        write_manifest(self.path)
        with _signals_held():
            old = self.parent / f".{self.target.name}.old-{os.getpid()}"
            if self.target.exists():
                os.rename(self.target, old)
            os.rename(self.path, self.target)
            self.status = "complete"
        shutil.rmtree(old, ignore_errors=True)
        shutil.rmtree(failed_path(self.target), ignore_errors=True)

    def finish(self, status: str, error: str | None = None):
        """The run failed or was interrupted: what it wrote goes to DIR.failed/, marked; DIR stays as it was."""
        assert status in ("failed", "interrupted")
        self.status = status
        try:
            self.stamp(status, error)
            write_manifest(self.path)
        except OSError:
            pass  # a full disk: the folder's name still says it failed
        dest = failed_path(self.target)
        with _signals_held():
            shutil.rmtree(dest, ignore_errors=True)
            os.rename(self.path, dest)
        return dest


def _files_in(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if not p.is_dir() and p.name != MANIFEST)


def write_manifest(folder: Path):
    """MANIFEST of `folder`: what dcsim wrote, so that a later run can tell a user's file from its own."""
    tmp = folder / (MANIFEST + ".part")
    tmp.write_text("".join(f"{name}\n" for name in _files_in(folder)))
    os.replace(tmp, folder / MANIFEST)


def foreign_files(folder: Path, status_files=()) -> list[str]:
    """Files in an existing `folder` that no dcsim run wrote there (a user's, or an input), which replacing the
    folder would delete. A folder without MANIFEST counts as dcsim's only when its first status file says so (a
    result of a dcsim before MANIFEST); otherwise everything in it is foreign."""
    if not folder.is_dir():
        return []
    present = _files_in(folder)
    manifest = folder / MANIFEST
    if manifest.is_file():
        try:
            written = set(manifest.read_text(encoding="utf-8").splitlines())
        except (OSError, UnicodeDecodeError):
            written = set()
        return [name for name in present if name not in written]
    if present and status_files:
        try:
            if json.loads((folder / status_files[0]).read_text()).get("status") in STATUSES:
                return []
        except (OSError, ValueError, AttributeError):
            pass
    return present


def _renamed(obj, old: str, new: str):
    """obj with the temporary folder's path in its strings replaced by where the files end up."""
    if isinstance(obj, dict):
        return {k: _renamed(v, old, new) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_renamed(v, old, new) for v in obj]
    return obj.replace(old, new) if isinstance(obj, str) else obj


@contextmanager
def _signals_held():
    """SIGINT and SIGTERM wait (blocked, not lost) while folders are renamed, so a swap is never cut in half."""
    held = {signal.SIGINT, signal.SIGTERM}
    try:
        previous = signal.pthread_sigmask(signal.SIG_BLOCK, held)
    except (AttributeError, ValueError):  # not the main thread or no pthreads: rename unguarded
        yield
        return
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)
