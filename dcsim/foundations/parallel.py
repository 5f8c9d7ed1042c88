"""The one worker pool of dcsim: tasks in spawned processes that each initialise once, or in this process.

Spawn, not fork: a fresh interpreter per worker, since CasADi objects do not pickle and a fork would copy the
parent's threads and CasADi state. Each worker runs `initializer(*initargs)` once (load a model, build its
integrator) and keeps what it built in its own module state for all the tasks it is given.
"""
from __future__ import annotations

import contextlib
import os
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from typing import Callable, Iterable


def default_workers(n_tasks: int | None = None) -> int:
    """DCSIM_WORKERS if set, else the CPU count, never more than there are tasks."""
    env = os.environ.get("DCSIM_WORKERS")
    n = int(env) if env else (os.cpu_count() or 1)
    if n_tasks is not None:
        n = min(n, n_tasks)
    return max(1, n)


class WorkerDied(RuntimeError):
    """A worker process ended without returning its task's result."""


@contextlib.contextmanager
def main_not_reimported(needed: bool = False):
    """Keep spawned workers from re-running the main script, unless a task function lives there (`needed`).

    A spawned child imports the parent's __main__ (by path or module name) before it unpickles anything. Re-running
    it costs time and breaks scripts without an `if __name__ == '__main__':` guard and code run from stdin. While
    the pool starts its workers, __main__ is shown without __file__ and __spec__, which is how a child decides not
    to import it."""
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


class WorkerPool:
    """`workers` spawned processes (or this process for workers <= 1) that run tasks after one initialisation.

    map(task, items, on_result) returns the results in the order of `items`; a task that raises gives the
    exception object as its result (the caller decides what a failure means), a worker that dies gives WorkerDied.
    """

    def __init__(self, workers: int, initializer: Callable | None = None, initargs: tuple = (),
                 main_needed: bool = False):
        self.workers = max(1, int(workers))
        self.initializer, self.initargs, self.main_needed = initializer, tuple(initargs), main_needed
        self._pool = None
        self._local_ready = False

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _start(self):
        if self._pool is None:
            import multiprocessing

            ctx = multiprocessing.get_context("spawn")
            self._pool = ProcessPoolExecutor(max_workers=self.workers, mp_context=ctx,
                                             initializer=self.initializer, initargs=self.initargs)
        return self._pool

    def map(self, task: Callable, items: Iterable, on_result: Callable | None = None) -> list:
        items = list(items)
        results: list = [None] * len(items)
        if self.workers == 1:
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
        pool = self._start()
        # workers are spawned on demand inside submit(): keep __main__ hidden for every one of them
        with main_not_reimported(self.main_needed):
            futures = {pool.submit(task, item): i for i, item in enumerate(items)}
        for fut in as_completed(futures):
            i = futures[fut]
            try:
                results[i] = fut.result()
            except BrokenProcessPool as exc:
                results[i] = WorkerDied(f"worker process died: {exc}")
            except Exception as exc:  # noqa: BLE001
                results[i] = exc
            if on_result is not None:
                on_result(i, results[i])
        return results

    def close(self):
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

