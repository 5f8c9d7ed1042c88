"""The one worker pool of dcsim, on dask.distributed: tasks on workers that each initialise once, or in this process.

Embedded default: a LocalCluster of worker processes (one thread each: CasADi objects do not pickle, so each
process keeps its own model) sized to the machine. With a scheduler address (`scheduler=` or the environment
variable DCSIM_SCHEDULER) the same tasks go to an existing cluster (`dask scheduler` / `dask worker`,
dask-jobqueue, Kubernetes). The embedded cluster and its dashboard listen on 127.0.0.1 only. A remote scheduler is
reached with TLS when a security file is given (`security=`, $DCSIM_SECURITY, `dcsim sweep --security`) or dask's own
configuration holds certificates (distributed.comm.tls.*); docs/user/distributed.md shows the setup. A worker runs
`initializer(*initargs)` once per pool (load a model, build its integrator) and keeps what it built in its own module
state for every task of that pool it is given. Tasks go in batches; a worker that dies has its batches rescheduled on
the others by the scheduler.
"""
from __future__ import annotations

import contextlib
import importlib
import logging
import os
import pickle
import re
import sys
import threading
import uuid
import warnings
from pathlib import Path
from typing import Callable, Iterable
from urllib.parse import urlsplit

SCHEDULER_ENV = "DCSIM_SCHEDULER"  # a scheduler address every pool connects to when none is given
SECURITY_ENV = "DCSIM_SECURITY"  # a security file (TLS certificates) every pool connects with when none is given
LOCALHOST = "127.0.0.1"  # where the embedded cluster, its workers and its dashboard listen
# the keys of a security file: dask's Security arguments that a client needs (the scheduler's and workers' own
# certificates are given to `dask scheduler` / `dask worker` on their machines)
SECURITY_KEYS = ("tls_ca_file", "tls_client_cert", "tls_client_key", "require_encryption", "tls_ciphers")
_TLS_FILES = ("tls_ca_file", "tls_client_cert", "tls_client_key")


class SecurityFileError(ValueError):
    """A security file that is missing, not a mapping, has an unknown key or names a certificate that is not there."""


def default_workers(n_tasks: int | None = None) -> int:
    """DCSIM_WORKERS if set, else the CPU count, never more than there are tasks."""
    env = os.environ.get("DCSIM_WORKERS")
    n = int(env) if env else (os.cpu_count() or 1)
    if n_tasks is not None:
        n = min(n, n_tasks)
    return max(1, n)


# [protocol://]host:port (host a name, an IPv4 or a [bracketed] IPv6 address), or dask's in-process inproc://...
_ADDRESS = re.compile(r"^(([a-z0-9]+://)?(\[[0-9a-fA-F:.]+\]|[^\s:/\[\]]+):\d{1,5}|inproc://\S+)$")


def scheduler_address(explicit: str | None = None) -> str | None:
    """The scheduler to submit to: the one given, else $DCSIM_SCHEDULER, else None (an embedded LocalCluster);
    an address that is not [protocol://]host:port is a ValueError naming where it came from."""
    address = explicit or os.environ.get(SCHEDULER_ENV) or None
    if address is not None and not _ADDRESS.match(address):
        where = "--scheduler" if explicit else f"${SCHEDULER_ENV}="
        raise ValueError(f"{where}{'' if where.endswith('=') else ' '}{address}: expected a scheduler address "
                         f"[protocol://]host:port, e.g. tcp://10.0.0.5:8786")
    return address


def load_security(path):
    """dask's Security from a YAML file of SECURITY_KEYS (certificate paths relative to the file's folder).

        tls_ca_file: ca.pem            # the CA that signed the scheduler's and the workers' certificates
        tls_client_cert: client.pem    # this client's certificate ...
        tls_client_key: client.key     # ... and its key (may be appended to the certificate instead)
        require_encryption: true       # default: true (refuse plain tcp:// addresses)
    """
    from distributed import Security

    from dcsim.foundations.yamlfile import load_yaml

    path = Path(path)
    data = load_yaml(path, SecurityFileError)
    unknown = sorted(set(data) - set(SECURITY_KEYS))
    if unknown:
        raise SecurityFileError(f"{path}: unknown key {unknown[0]!r}; expected some of {', '.join(SECURITY_KEYS)}")
    kwargs = {"require_encryption": True, **data}
    for key in _TLS_FILES:
        if key in kwargs:
            file = (path.parent / str(kwargs[key])).expanduser()
            if not file.is_file():
                raise SecurityFileError(f"{path}: {key}: {file} not found")
            kwargs[key] = str(file.resolve())
    if "tls_ca_file" not in kwargs or "tls_client_cert" not in kwargs:
        raise SecurityFileError(f"{path}: expected tls_ca_file and tls_client_cert (and tls_client_key unless "
                                f"the key is in the certificate file)")
    return Security(**kwargs)


def security_for(explicit=None):
    """The Security to connect with: the one given (a Security or a file), else $DCSIM_SECURITY's file, else None
    (dask's own configuration decides)."""
    if explicit is None and os.environ.get(SECURITY_ENV):
        explicit = os.environ[SECURITY_ENV]
    if explicit is None or not isinstance(explicit, (str, os.PathLike)):
        return explicit
    return load_security(explicit)


def is_local_address(address: str) -> bool:
    host = urlsplit(address if "://" in address else f"tcp://{address}").hostname or ""
    return host in ("localhost", "::1") or host.startswith("127.")


def warn_if_open(address: str, security) -> None:
    """A plain tcp:// scheduler on another machine: anyone who reaches its port can run code on the workers, and
    results come back as pickles, so the connection should be TLS (a warning, once per address)."""
    if address.startswith("tls://") or is_local_address(address):
        return
    if security is not None and getattr(security, "require_encryption", False):
        return
    warnings.warn(f"scheduler {address}: plain tcp without TLS; anyone who can reach it can run code on its "
                  f"workers and in this process. Use a tls:// address and a security file (--security, "
                  f"${SECURITY_ENV}; docs/user/distributed.md)", stacklevel=3)


class WorkerDied(RuntimeError):
    """A worker process ended without returning its task's result (and the scheduler gave up rescheduling)."""


@contextlib.contextmanager
def main_not_reimported(needed: bool = False):
    """Keep spawned worker processes from re-running the main script while a LocalCluster starts them.

    A spawned child imports the parent's __main__ (by path or module name) before it unpickles anything. Re-running
    it costs time and breaks scripts without an `if __name__ == '__main__':` guard and code run from stdin. While
    the cluster starts its workers, __main__ is shown without __file__ and __spec__, which is how a child decides
    not to import it. (Task functions defined in __main__ still reach the workers: dask pickles them by value.)"""
    main = sys.modules.get("__main__")
    if main is None or needed:
        yield
        return
    saved = {k: main.__dict__[k] for k in ("__file__", "__spec__") if k in main.__dict__}
    main.__dict__.pop("__file__", None)
    main.__dict__["__spec__"] = None
    try:
        yield
    finally:
        main.__dict__.pop("__spec__", None)
        main.__dict__.update(saved)


# in a worker process: the key of the pool whose initializer ran last (its state is what the module globals hold)
_INITIALISED: dict = {}


def _portable(exc: BaseException) -> BaseException:
    """The exception itself if it pickles (to travel back to the client), else a RuntimeError with its text."""
    try:
        pickle.dumps(exc)
        return exc
    except Exception:  # noqa: BLE001 - e.g. an exception that holds CasADi objects
        return RuntimeError(f"{type(exc).__name__}: {exc}")


def _run_batch(pool_key: str, initializer, initargs, task, items) -> list:
    """On a worker: initialise for this pool if another pool's (or no) state is loaded, then run the batch.
    Each item's result, or its exception."""
    if _INITIALISED.get("key") != pool_key:
        _INITIALISED.clear()
        if initializer is not None:
            try:
                initializer(*initargs)
            except Exception as exc:  # noqa: BLE001 - every item of the batch reports it
                return [_portable(exc)] * len(items)
        _INITIALISED["key"] = pool_key
    out = []
    for item in items:
        try:
            out.append(task(item))
        except Exception as exc:  # noqa: BLE001 - handed back to the caller, who decides what a failure means
            out.append(_portable(exc))
    return out


class WorkerPool:
    """`workers` dask worker processes (or this process for workers <= 1 without a scheduler) that run tasks after
    one initialisation per worker.

    map(task, items, on_result) returns the results in the order of `items`, calling on_result(i, result) as each
    arrives; a task that raises gives the exception object as its result, a task whose workers kept dying gives
    WorkerDied. `scheduler`: an address such as tcp://host:8786 (default $DCSIM_SCHEDULER, else a LocalCluster of
    `workers` processes). `security`: TLS for that scheduler, a dask Security or a security file (default
    $DCSIM_SECURITY, else dask's configuration). `batch`: items per dask task (fewer, larger tasks when there are
    many short ones).
    `main_needed` is kept for callers of the former process pool; dask needs no import of the main script."""

    def __init__(self, workers: int, initializer: Callable | None = None, initargs: tuple = (),
                 main_needed: bool = False, scheduler: str | None = None, batch: int = 1,
                 dashboard: bool = True, security=None):
        self.workers = max(1, int(workers))
        self.initializer, self.initargs, self.main_needed = initializer, tuple(initargs), main_needed
        self.scheduler = scheduler_address(scheduler)
        self.security = security_for(security) if self.scheduler is not None else None
        self.batch = max(1, int(batch))
        self.dashboard = dashboard
        self.key = uuid.uuid4().hex[:12]
        self._client = self._cluster = self._initargs = None
        self._local_ready = False
        self._starting: threading.Thread | None = None
        self._start_error: BaseException | None = None

    @property
    def local(self) -> bool:
        """Whether tasks run in this process (one worker and no scheduler)."""
        return self.workers == 1 and self.scheduler is None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def start_soon(self, preload: Iterable[str] = ()):
        """Start the workers in a background thread (and import the `preload` modules on each), so that their
        start-up overlaps what this process computes before its first map; the initializer's arguments may still
        be set (self.initargs) until then. Nothing to do for a pool in this process."""
        if self.local or self._client is not None or self._starting is not None:
            return

        def run():
            try:
                client = self._connect()
                for name in preload:
                    client.run(importlib.import_module, name)
            except BaseException as exc:  # noqa: BLE001 - raised where the pool is first used (start)
                self._start_error = exc

        self._starting = threading.Thread(target=run, name="dcsim-pool-start", daemon=True)
        self._starting.start()

    def start(self):
        """Connect to the scheduler or start the LocalCluster (map does it when needed); returns the dask Client."""
        if self._starting is not None:
            self._starting.join()
            self._starting = None
            if self._start_error is not None:
                error, self._start_error = self._start_error, None
                raise error
        if self._initargs is None and not self.local:
            client = self._connect()
            # the initializer's arguments travel once to each worker, not with every task
            self._initargs = client.scatter([self.initargs], broadcast=True, hash=False)[0]
        return self._client

    def _connect(self):
        """The dask Client: connected to the scheduler, or to a LocalCluster started here."""
        if self._client is None and not self.local:
            from distributed import Client, LocalCluster

            if self.scheduler is not None:
                warn_if_open(self.scheduler, self.security)
                self._client = Client(self.scheduler, timeout="30s", security=self.security)
            else:
                with main_not_reimported(self.main_needed):
                    self._cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1, processes=True,
                                                 host=LOCALHOST,
                                                 dashboard_address=f"{LOCALHOST}:0" if self.dashboard else None,
                                                 silence_logs=logging.CRITICAL)
                self._client = Client(self._cluster)
        return self._client

    @property
    def dashboard_link(self) -> str | None:
        """The dask dashboard's address (None in this process or without bokeh installed)."""
        if self._client is None:
            return None
        try:
            return self._client.dashboard_link
        except Exception:  # noqa: BLE001 - no dashboard on this scheduler
            return None

    def map(self, task: Callable, items: Iterable, on_result: Callable | None = None) -> list:
        items = list(items)
        results: list = [None] * len(items)
        if self.local:
            return self._map_here(task, items, on_result, results)
        from distributed import as_completed

        client = self.start()
        batches = [list(range(i, min(i + self.batch, len(items)))) for i in range(0, len(items), self.batch)]
        futures = {client.submit(_run_batch, self.key, self.initializer, self._initargs, task,
                                 [items[j] for j in b], pure=False): b for b in batches}
        for fut in as_completed(futures):
            idx = futures.pop(fut)
            try:
                outs = fut.result()
            except Exception as exc:  # noqa: BLE001 - KilledWorker after repeated deaths, a lost scheduler
                died = type(exc).__name__ in ("KilledWorker", "CommClosedError")
                outs = [WorkerDied(f"worker process died: {exc}") if died else exc] * len(idx)
            for j, out in zip(idx, outs):
                results[j] = out
                if on_result is not None:
                    on_result(j, out)
        return results

    def _map_here(self, task, items, on_result, results):
        if not self._local_ready and self.initializer is not None:
            self.initializer(*self.initargs)
        self._local_ready = True
        for i, item in enumerate(items):
            try:
                results[i] = task(item)
            except Exception as exc:  # noqa: BLE001 - handed back to the caller, as in a worker
                results[i] = exc
            if on_result is not None:
                on_result(i, results[i])
        return results

    def close(self):
        if self._starting is not None:  # a background start still running: let it finish, then close what it made
            self._starting.join()
            self._starting = None
        if self._client is not None:
            self._client.close()
            self._client = None
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None
        self._initargs = None
