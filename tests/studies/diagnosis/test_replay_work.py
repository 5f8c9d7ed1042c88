"""What makes a diagnosis cheaper must leave its numbers alone: a replay without the energy quadratures is the same
trajectory to the bit, a replay's error test on the states only stays far inside the sensor noise of an exact run,
and the candidate tasks, handed out longest first, come back in the order they were asked."""
from __future__ import annotations

import dataclasses

import numpy as np

from dcsim.foundations import resources
from dcsim.studies.diagnosis import DEFAULT_MODEL
from dcsim.studies.diagnosis import workers as workers_module
from dcsim.studies.diagnosis.fit import Problem
from dcsim.studies.diagnosis.run import probe_data
from dcsim.studies.diagnosis.settings import SENSOR_NOISE
from dcsim.studies.diagnosis.workers import run_tasks, task_cost

RECORD = resources.shipped("data/diagnosis/record.csv")


def test_a_replay_without_quadratures_is_the_same_trajectory():
    """The quadratures (energy integrals of the power terms) are outside IDAS's error test: switching them off
    (what every diagnosis replay does) must give the same steps and the same outputs, only no energy ledger."""
    data = probe_data(DEFAULT_MODEL, RECORD, None, False, None)
    prob = Problem((), DEFAULT_MODEL, data)
    replay = prob.replay
    assert replay.opts.quadratures is False
    lean = replay.run()
    replay.opts = dataclasses.replace(replay.opts, quadratures=True)
    full = replay.run()
    assert lean is not None and full is not None
    assert lean.sol.solver["steps"] == full.sol.solver["steps"] > 1000
    np.testing.assert_array_equal(lean.Y, full.Y)
    energies_lean = [e for _pt, e in lean.sol.energy_terms()]
    energies_full = [e for _pt, e in full.sol.energy_terms()]
    assert energies_full and all(np.isfinite(e[-1]) for e in energies_full)
    assert all(np.isnan(e[-1]) for e in energies_lean)  # no ledger rather than a wrong one


def test_a_replay_stays_within_a_twentieth_of_the_noise_of_an_exact_run():
    """A replay's error test covers the states only (replay.py says why): on the shipped record every measured
    signal stays within 0.05 x its sensor noise of a run at rtol 1e-8 with the algebraics in the error test, and
    it takes fewer IDAS steps than that run."""
    data = probe_data(DEFAULT_MODEL, RECORD, None, False, None)
    replay = Problem((), DEFAULT_MODEL, data).replay
    assert replay.opts.algebraic_error_test is False
    fast = replay.run()
    replay.opts = dataclasses.replace(replay.opts, rtol=1e-8, algebraic_error_test=True)
    exact = replay.run()
    assert fast is not None and exact is not None
    noise = np.array([SENSOR_NOISE[name] for name in replay.names])
    worst = np.max(np.abs(fast.Y - exact.Y), axis=1) / noise
    assert np.all(worst < 0.05), dict(zip(replay.names, worst.round(3)))
    assert fast.sol.solver["steps"] < exact.sol.solver["steps"]


def test_every_candidate_replays_at_the_records_tolerance_whoever_builds_it_first():
    """A candidate's Problem is cached by (effects, start values, rtol); a fit asks for the record's rtol by
    default (None) and a screening by value. Both must integrate at the record's tolerance: when the default
    reached the replay unresolved, a Problem built first by a fit ran at the model file's own rtol, so the same
    candidate integrated differently on one process and on two workers."""
    data = probe_data(DEFAULT_MODEL, RECORD, None, False, None)
    ctx = workers_module.RecordFit(DEFAULT_MODEL, data, None, 3e-7, np.arange(10), np.arange(10, 20))
    by_default = ctx.problem(("pump_leakage",), None)
    assert ctx.problem(("pump_leakage",), None, 3e-7) is by_default
    assert by_default.replay.opts.rtol == 3e-7
    assert by_default.replay.opts.atol == 1e-6  # settings.REPLAY_ATOL, not loosened by a tight rtol
    loose = ctx.problem(("pump_leakage",), None, 1e-5)
    assert loose is not by_default and loose.replay.opts.rtol == loose.replay.opts.atol == 1e-5


class RecordingPool:
    """A pool that runs the tasks here, in the order it is given them, and remembers that order."""

    def __init__(self):
        self.order = []

    def map(self, task, items, on_result=None):
        out = []
        for i, item in enumerate(items):
            self.order.append(item["new"])
            out.append(task(item))
            if on_result:
                on_result(i, out[-1])
        return out


def test_tasks_go_out_longest_first_and_come_back_in_order(monkeypatch):
    specs = [{"kind": "screen", "effects": (e,), "new": e}
             for e in ("pump_leakage", "entrained_air", "stribeck_friction", "swash_lag", "line_losses")]
    monkeypatch.setattr(workers_module, "run_task", lambda spec: {"spec": spec, "echo": spec["new"]})
    pool = RecordingPool()
    results = run_tasks(pool, specs)
    assert [r["echo"] for r in results] == [s["new"] for s in specs]  # the specs' order, whatever the handout
    # the multimodal screenings (a grid scan each) first, then the two-parameter one, then the rest as given
    assert pool.order == ["entrained_air", "swash_lag", "stribeck_friction", "pump_leakage", "line_losses"]


def test_task_cost_ranks_by_the_replays_a_task_takes():
    screen = {"kind": "screen", "effects": ("pump_leakage",), "new": "pump_leakage"}
    scan = {"kind": "screen", "effects": ("entrained_air",), "new": "entrained_air"}
    assert task_cost(scan) - task_cost(screen) == Problem.GRID - 2  # the grid's interior points
    two = {"kind": "fit", "effects": ("stribeck_friction",)}
    one = {"kind": "fit", "effects": ("pump_leakage",)}
    assert task_cost(two) > task_cost(one) > task_cost(screen)
