"""The embedded pool started in the background: its workers start (and import the preloaded modules) while this
process goes on, the initializer's arguments may be set until the first map, and a pool closed before it was ever
used stops the worker processes it started."""
from __future__ import annotations

import os
import sys
import time

from dcsim.foundations.parallel import WorkerPool

_STATE: dict = {}


def remember(value):
    _STATE["value"] = value


def report(_item):
    """What a worker holds: the initializer's value, whether the preloaded module is imported, its process id."""
    return _STATE.get("value"), "json.tool" in sys.modules, os.getpid()


def alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def test_a_pool_started_in_the_background_takes_its_initargs_later_and_preloads():
    with WorkerPool(2, remember) as pool:
        pool.start_soon(preload=("json.tool",))
        pool.initargs = ("set after the start",)  # what the main process computed meanwhile
        out = pool.map(report, range(4))
    assert {value for value, _, _ in out} == {"set after the start"}
    assert all(preloaded for _, preloaded, _ in out)


def test_a_pool_closed_before_its_first_map_stops_its_workers():
    pool = WorkerPool(2, remember, (1,))
    pool.start_soon()
    client = pool.start()  # waits for the background start
    pids = [pid for pid in client.run(os.getpid).values()]
    assert len(pids) == 2 and all(alive(pid) for pid in pids)
    pool.close()
    deadline = time.monotonic() + 30
    while any(alive(pid) for pid in pids) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not any(alive(pid) for pid in pids)


def test_start_soon_does_nothing_for_a_pool_in_this_process():
    with WorkerPool(1, remember, ("here",)) as pool:
        pool.start_soon(preload=("json.tool",))
        assert pool.map(report, [0]) == [("here", "json.tool" in sys.modules, os.getpid())]
