"""Compiled DAE functions: CasADi's JIT through an on-disk cache of the generated C code's object and library.

The integrator is created with CasADi's top-level `jit` option (its residual, Jacobian and quadrature functions are
generated as one C file and compiled at -O1: each call about 10x cheaper than the interpreted virtual machine). The C
compiler is called through cc_cache.py, which keys the result by the generated code, the CasADi version, the flags
and the compiler, so a structure compiled once loads in milliseconds in every later process (sweep workers, the
sizing, the next `dcsim run`).

Where the cache lives: dcsim/foundations/cachedir.py ($DCSIM_CACHE_DIR, else the platform's cache folder). A run
asks for compiling through SolverOptions.compile; a process may forbid it (DCSIM_COMPILE=0, `--no-compile`,
allow(False)); without a C compiler one line says so and the interpreted functions run.

A first run need not wait for the compiler (`compile_in_background()`, which `dcsim compare` and `dcsim run` turn
on): a structure whose code is not in the cache yet runs interpreted, and a background process (a fork of this one,
at low priority, one at a time per cache) compiles the same code into the cache for the runs after it. Compiling the
excavator's two systems took 100 s of the first `dcsim compare`; its interpreted run takes a few seconds. Where
many runs follow (sweeps, sizing, diagnosis) compiling first still pays, so that stays the default.

A warm run need not generate the code either: each compiled function is also saved whole (CasADi's serialization,
`<key>.casadi` in the cache, linking to its library kept in lib/<key>-*/), keyed by a fingerprint its caller
computes from what determines the function (the serialized expressions, the options, the time grid) with the
CasADi version, the compiler and the flags. A later build with the same fingerprint loads that file (about a
third of the cost of generating the C code again to find its key, and no compiler front end started); any other
fingerprint, or a file or library that does not load, goes the way above. The library is only ever read where it
is kept ('link', not 'embed': an embedded library is written out again by each process that loads it, into one
path, which parallel workers would overwrite under each other).
"""
from __future__ import annotations

import contextlib
import hashlib
import os
import shlex
import shutil
import signal
import sys
import tempfile
import time
import warnings
from pathlib import Path

import casadi as cs

from dcsim.foundations.cachedir import cache_dir, compiler, compiling_allowed
from dcsim.solve import cc_cache

FLAGS = ["-O1"]  # -O1: most of -O3's speed on this generated straight-line code at a third of its compile time
_announced: set = set()
_background: list[bool] = [False]  # compile_in_background() sets it for this process
HIT_ONLY_ENV = "DCSIM_CC_HIT_ONLY"  # cc_cache.py: a miss is logged as 'absent' and fails instead of compiling


def compile_in_background(on: bool = True) -> None:
    """Builds of this process that miss the cache run interpreted while a background process compiles them."""
    _background[0] = bool(on)


# compiling allowed in this process (DCSIM_COMPILE=0 says no: foundations/cachedir.py; --no-compile and allow() too);
# a run asks for it through its SolverOptions.compile, and a Simulation's recipe records what it did
ALLOWED = compiling_allowed()


def allow(flag: bool):
    """Allow (or forbid) compiling in this process; a Simulation's recipe records what its run did."""
    global ALLOWED
    ALLOWED = bool(flag)


def enabled(requested: bool = True) -> bool:
    """Whether to compile: requested (SolverOptions.compile), allowed in this process, a compiler present."""
    if not requested or not ALLOWED:
        return False
    if compiler() is None:
        announce("no-compiler", "dcsim: no C compiler found ($CC, gcc, cc): the DAE functions run interpreted "
                                "(about 10x slower integration); install gcc or set CC to compile them")
        return False
    return True


def jit_options(library: str | None = None) -> dict:
    """Options for cs.integrator / cs.Function that compile through the cache, in a new temporary folder, or in
    `library` (library_folder: the function is to be saved, linking to its library kept there)."""
    folder = cache_dir()
    folder.mkdir(parents=True, exist_ok=True)
    # the process id goes to cc_cache.py as its log tag: this process's compiles, not others'
    # -S: the front uses the standard library only, and a venv's site start-up doubles its ~40 ms per call
    front = " ".join(shlex.quote(str(a)) for a in (sys.executable, "-S", Path(__file__).with_name("cc_cache.py"),
                                                    folder, cs.__version__, compiler(), os.getpid()))
    tmp = library or tempfile_folder()
    return {"jit": True, "compiler": "shell", "jit_name": "dcsim_jit", "jit_temp_suffix": False,
            **({"jit_serialize": "link"} if library else {}),  # saved: it loads its library where it was built
            "jit_cleanup": False,  # the folder goes as a whole (remove_folder), the loaded library stays mapped
            "jit_options": {"compiler": front, "linker": front, "flags": FLAGS, "directory": tmp + os.sep,
                            "cleanup": False}}


def tempfile_folder() -> str:
    """A new folder for CasADi's generated C file and library. The file names inside are fixed (a random suffix
    would change the code and defeat the cache), so each integrator gets its own folder: a library in use is never
    overwritten by the next one, nor by another process. Empty folders older than a day are removed."""
    root = cache_dir() / "tmp"
    root.mkdir(parents=True, exist_ok=True)
    for old in root.iterdir():
        with contextlib.suppress(OSError):
            if time.time() - old.stat().st_mtime > 86400:
                old.rmdir()  # fails, harmlessly, on a folder still holding a library
    return tempfile.mkdtemp(dir=root)


@contextlib.contextmanager
def building_in(options: dict):
    """Run CasADi's code generation inside the integrator's temporary folder.

    CasADi writes the generated C file of an integrator's JIT (its `jit_dependencies`) relative to the current
    working folder, whatever jit_options' `directory` says (that one only places the object and the library). A
    path in `jit_name` would end up inside the C code's symbol prefix (and change it per folder, defeating the
    cache), so the working folder is changed for the build instead and restored at once: the user's folder never
    sees a generated file."""
    here = os.getcwd()
    os.chdir(options["jit_options"]["directory"])
    try:
        yield
    finally:
        os.chdir(here)


def remove_folder(options: dict, keep_library: bool = False):
    """After the library is loaded: its temporary folder is no longer needed (an unlinked library stays mapped).
    keep_library: the library stays (a saved function links to it), the generated code and the object go."""
    folder = options["jit_options"]["directory"]
    if not keep_library:
        shutil.rmtree(folder, ignore_errors=True)
        return
    for item in Path(folder).iterdir():
        if item.suffix != ".so":
            with contextlib.suppress(OSError):
                item.unlink()


def library_folder(saved: Path) -> str:
    """A new folder to build a function to be saved as `saved` in: its library stays there (lib/<key>-*)."""
    root = cache_dir() / "lib"
    root.mkdir(parents=True, exist_ok=True)
    return tempfile.mkdtemp(prefix=f"{saved.stem}-", dir=root)


def log_position() -> int:
    log = cache_dir() / "log"
    return log.stat().st_size if log.exists() else 0


def log_since(position: int, with_keys: bool = False) -> list[tuple]:
    """(hit|miss|absent|interrupted, compile|link, seconds) of every compiler call of this process logged after
    `position` (bytes); with_keys: (status, step, seconds, key)."""
    log = cache_dir() / "log"
    if not log.exists():
        return []
    with open(log) as fh:
        fh.seek(position)
        rows = [line.split() for line in fh.read().splitlines()]
    tag = str(os.getpid())
    return [(r[0], r[1], float(r[3])) + ((r[2],) if with_keys else ()) for r in rows
            if len(r) == 5 and r[4] == tag]


def saved_path(fingerprint: bytes) -> Path:
    """Where the whole compiled function of this fingerprint is saved: the key covers the fingerprint (what the
    caller's make() builds from), the CasADi version, the compiler and the flags, as cc_cache.py's key does."""
    digest = hashlib.sha256(f"{cs.__version__}\0{compiler()}\0{' '.join(FLAGS)}\0link\0".encode())
    digest.update(fingerprint)
    return cache_dir() / f"{digest.hexdigest()[:32]}.casadi"


def load_saved(path: Path) -> cs.Function | None:
    """The saved function, logged 'hit load' like a compiler call of this process; None if absent or unreadable."""
    if not path.exists():
        return None
    t0 = time.perf_counter()
    try:
        F = cs.Function.load(str(path))
    except RuntimeError:  # cut short, its library gone, another build of CasADi: built (and saved) again
        return None
    with contextlib.suppress(OSError):  # a row of the cache's log in the compiler front's format, tagged by pid
        cc_cache.log(str(cache_dir()), "hit", "load", path.stem, time.perf_counter() - t0, str(os.getpid()))
    return F


def save(F: cs.Function, path: Path) -> bool:
    """Save F atomically (it links to its library, which stays in its build folder); whether it was saved. A
    failure costs the next run the code generation, nothing else."""
    tmp = path.with_name(f"{path.stem}.{os.getpid()}.part")
    try:
        F.save(str(tmp))
        os.replace(tmp, path)
        return True
    except (OSError, RuntimeError):
        with contextlib.suppress(OSError):
            tmp.unlink()
        return False


def build(make, key, what: str, name: str, fingerprint: bytes | None = None) -> tuple:
    """(make(jit options), compile seconds) built inside a temporary folder with the C compiler going through the
    cache; compile seconds are 0 on a cache hit. With a `fingerprint` (bytes that determine what make() builds), a
    function saved under it is loaded instead, and a built one is saved. (None, 0) where it runs interpreted
    instead: compiling failed (one line says so), or the code is not cached yet and compile_in_background() is on
    (a background process compiles it; one line says so). A stop (Ctrl-C) that ended the compiler ends the build
    as Interrupted."""
    from dcsim.foundations import interrupts

    saved = saved_path(fingerprint) if fingerprint is not None else None
    F = load_saved(saved) if saved is not None else None
    if F is not None:
        return F, 0.0
    position = log_position()
    t0 = time.perf_counter()
    jit = jit_options(library_folder(saved) if saved is not None else None)
    background = _background[0]
    stored = False
    try:
        with building_in(jit), _environment({HIT_ONLY_ENV: "1"} if background else {}):
            F = make(jit)
            stored = saved is not None and save(F, saved)
    except RuntimeError as exc:
        rows = log_since(position, with_keys=True)
        if interrupts.requested() or any(r[0] == "interrupted" for r in rows):
            raise interrupts.Interrupted(interrupts.requested() or signal.SIGINT) from None
        absent = [r[3] for r in rows if r[0] == "absent"]
        if background and absent:
            compile_later(make, key, what, name, absent[0], saved)
        else:
            announce("compile-failed", f"dcsim: compiling {what} failed ({str(exc).strip()[:200]}); running them "
                                       f"interpreted")
        return None, 0.0
    finally:
        remove_folder(jit, keep_library=stored)
    compile_s = sum(s for status, _, s in log_since(position) if status == "miss")
    if compile_s > 0:
        announce(key, f"dcsim: compiled {what} of {name} in {time.perf_counter() - t0:.1f} s (once: cached in "
                      f"{cache_dir()})")
    return F, compile_s


@contextlib.contextmanager
def _environment(values: dict):
    saved = {k: os.environ.get(k) for k in values}
    os.environ.update(values)
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def pending_dir() -> Path:
    """Where a background compile leaves '<code key>.pid' while it runs (scripts/bench_first_run.py waits on it)."""
    return cache_dir() / "pending"


def compiling_pid(code_key: str) -> int | None:
    """The pid of the background process compiling `code_key`, if one is alive."""
    try:
        pid = int((pending_dir() / f"{code_key}.pid").read_text())
        os.kill(pid, 0)
        return pid
    except (OSError, ValueError):
        return None


def compile_later(make, key, what: str, name: str, code_key: str, saved: Path | None = None) -> None:
    """make(jit options) in a background process (a double fork: nobody waits for it), at low priority and one
    at a time per cache (a lock file), so that the next run finds the code compiled. This process goes on
    interpreted at once. A Ctrl-C in the terminal stops the compile with the run (the same process group); the
    cache is written atomically, so a compile cut short is simply done again later."""
    pid = compiling_pid(code_key)
    if pid is None and hasattr(os, "fork"):
        sys.stdout.flush(), sys.stderr.flush()
        read, write = os.pipe()
        first = os.fork()
        if first == 0:  # the intermediate child: fork the compiler's process and leave at once
            try:
                os.close(read)
                grandchild = os.fork()
                if grandchild == 0:
                    _compile_here(make, code_key, write, saved)
                os.write(write, str(grandchild).encode())
            finally:
                os._exit(0)
        os.close(write)
        with os.fdopen(read) as fh:
            text = fh.read()
        os.waitpid(first, 0)
        pid = int(text) if text.strip().isdigit() else None
    if pid is None:
        announce(("not-compiled", name), f"dcsim: {name}: not compiled yet and no background process could "
                                         f"compile it: running interpreted")
        return
    announce(("not-compiled", name), f"dcsim: {name}: not compiled yet; this run goes interpreted while a "
                                     f"background process (pid {pid}) compiles it for the runs after it (cached "
                                     f"in {cache_dir()})")


def _compile_here(make, code_key: str, report_fd: int, saved: Path | None = None):
    """In the background process: compile, store in the cache (the whole function too, under `saved`), exit
    (never back into the caller's code)."""
    code = 1
    try:
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        os.close(report_fd)  # (the pid is reported by this process's parent)
        devnull = os.open(os.devnull, os.O_RDWR)
        for fd in (0, 1, 2):
            os.dup2(devnull, fd)
        os.closerange(3, 1 << 16)  # no file of the caller stays open here (a result folder's lock, a pipe)
        with contextlib.suppress(OSError):
            os.nice(10)
        pending_dir().mkdir(parents=True, exist_ok=True)
        marker = pending_dir() / f"{code_key}.pid"
        marker.write_text(str(os.getpid()))
        try:
            import fcntl

            with open(cache_dir() / "compile.lock", "w") as lock:
                fcntl.flock(lock, fcntl.LOCK_EX)  # one background compile at a time: the run keeps a core
                os.environ.pop(HIT_ONLY_ENV, None)
                jit = jit_options(library_folder(saved) if saved is not None else None)
                stored = False
                try:
                    with building_in(jit):
                        F = make(jit)
                        stored = saved is not None and save(F, saved)
                finally:
                    remove_folder(jit, keep_library=stored)
            code = 0
        finally:
            marker.unlink(missing_ok=True)
    except BaseException:  # noqa: BLE001 - nothing to report to: the next run tries again
        code = 1
    finally:
        os._exit(code)


class CompileNote(UserWarning):
    """A note about compiling: done (how long, where cached), impossible (no compiler) or failed."""


def announce(key: str, line: str):
    """Say `line` once per process (a CompileNote warning: the command line shows it as a note)."""
    if key not in _announced:
        _announced.add(key)
        warnings.warn(line, CompileNote, stacklevel=3)
