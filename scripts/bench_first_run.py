"""Benchmark (figures, not pass/fail): the first `dcsim compare` on a new machine and the warm one after it.

    python scripts/bench_first_run.py                 # cold (an empty compile cache), then warm, then --no-compile
    python scripts/bench_first_run.py --plots         # also a warm compare's CPU by part (plots' share), in process
    python scripts/bench_first_run.py --interrupt     # also how long a Ctrl-C takes to stop compare, by phase

"A new machine" is an empty compile cache (a temporary DCSIM_CACHE_DIR); each run is a fresh `dcsim compare`
process (start-up included) writing into a temporary folder. Per run it prints wall seconds, CPU seconds (the
command and every process it waited for: the LS writer, compilers called in the foreground), the compiler calls
of the cache's log (compiled, loaded from the cache, left to a background compile; 'hit_load': a compiled
function loaded whole, no code generated) with the compiler's own seconds, and the IDAS steps of each system.
Before the warm run it waits for the background compiles the cold run started (their compiler seconds are printed
too: they are CPU the cold run did not wait for). --plots adds a warm comparison's CPU by part, in this process.
On a shared machine read CPU seconds and counts, not wall seconds. Targets (issue 26): cold < 30 s wall and warm
< 3 s wall on a quiet 2-core machine.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def log_rows(cache: Path, since: int) -> list[list[str]]:
    log = cache / "log"
    if not log.exists():
        return []
    with open(log) as fh:
        fh.seek(since)
        return [line.split() for line in fh.read().splitlines() if len(line.split()) == 5]


def log_size(cache: Path) -> int:
    log = cache / "log"
    return log.stat().st_size if log.exists() else 0


def compiler_calls(rows) -> dict:
    out = {}
    for status, step, _key, seconds, _tag in rows:
        entry = out.setdefault(f"{status}_{step}", {"calls": 0, "seconds": 0.0})
        entry["calls"] += 1
        entry["seconds"] = round(entry["seconds"] + float(seconds), 2)
    return out


def wait_for_background(cache: Path, timeout: float = 1800.0) -> float:
    """Wait until no background compile of this cache is pending; returns the seconds waited."""
    t0 = time.monotonic()
    pending = cache / "pending"
    while pending.exists() and any(pending.iterdir()) and time.monotonic() - t0 < timeout:
        time.sleep(0.5)
    return time.monotonic() - t0


def compare(cache: Path, out: Path, *extra) -> dict:
    env = {**os.environ, "DCSIM_CACHE_DIR": str(cache), "MPLBACKEND": "Agg"}
    env.pop("DCSIM_COMPILE", None)
    position = log_size(cache)
    cpu0, t0 = children_cpu(), time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "dcsim.cli", "compare", "--quiet", "--out", str(out), *extra],
                       capture_output=True, text=True, env=env, cwd=out.parent, check=False)
    wall, cpu = time.perf_counter() - t0, children_cpu() - cpu0
    if r.returncode != 0:
        raise SystemExit(f"dcsim compare failed ({r.returncode}): {r.stderr.strip()[-2000:]}")
    solver = json.loads((out / "comparison.json").read_text()).get("solver", {})
    return {"wall_s": round(wall, 2), "cpu_s": round(cpu, 2),
            "compiler": compiler_calls(log_rows(cache, position)),
            "steps": {k: v.get("steps") for k, v in solver.items()},
            "said": [line for line in r.stderr.splitlines() if "dcsim:" in line]}


class PartTimer:
    """CPU seconds (process time) per part, exclusive: a wrapped call's time excludes the wrapped calls inside it,
    so that the parts add up to the whole."""

    def __init__(self):
        self.cpu: dict[str, float] = {}
        self.calls: dict[str, int] = {}
        self._stack: list[list] = []

    def wrap(self, owner, name: str, label: str):
        inner = getattr(owner, name)

        def timed(*args, **kw):
            frame = [label, time.process_time(), 0.0]  # label, start, time in wrapped callees
            self._stack.append(frame)
            try:
                return inner(*args, **kw)
            finally:
                self._stack.pop()
                spent = time.process_time() - frame[1]
                self.cpu[label] = self.cpu.get(label, 0.0) + spent - frame[2]
                self.calls[label] = self.calls.get(label, 0) + 1
                if self._stack:
                    self._stack[-1][2] += spent

        setattr(owner, name, timed)


PLOT_PARTS = ("plots: five per system", "plots: fig7")


def warm_parts(cache: Path) -> dict:
    """CPU seconds of a warm comparison's parts, in this process (the files written here, not in forked children,
    so that their CPU is counted): imports, the model build, each solver phase, the files and the plots."""
    os.environ["DCSIM_CACHE_DIR"] = str(cache)
    os.environ["MPLBACKEND"] = "Agg"
    sys.path.insert(0, str(ROOT))
    c0 = time.process_time()
    import dcsim.plots.fig7 as fig7_module
    import dcsim.plots.standard as standard
    import dcsim.studies.compare.run as run
    from dcsim.solve import compiled, simulate
    from dcsim.studies.compare import background

    imports = time.process_time() - c0
    background.can_fork = lambda: False  # every file written in this process
    timer = PartTimer()
    for owner, name, label in (
            (run, "comparison_simulations", "model build: YAML, components, DAE (both systems)"),
            (run, "periodic_run", "run bookkeeping (periodic start, Solution)"),
            (simulate.Simulator, "initial_state", "start: steady state and consistent algebraics"),
            (compiled, "build", "compiled functions: load (or build)"),
            (simulate, "integrate", "integration (IDAS)"),
            (simulate.Simulator, "consistent_outputs", "output polish (algebraics on g = 0)"),
            (simulate, "evaluate_map", "outputs (compiled output map)"),
            (background, "write_run", "files: summary, parameters, timeseries.csv"),
            (standard, "standard_plots", PLOT_PARTS[0]),
            (fig7_module, "fig7", PLOT_PARTS[1])):
        timer.wrap(owner, name, label)
    out = Path(tempfile.mkdtemp(prefix="dcsim_bench_parts_"))
    position = log_size(cache)
    c0 = time.process_time()
    result = run.run_comparison(ROOT / "models/excavator.yaml", ROOT / "cycles/lift_7m.yaml", out)
    whole = time.process_time() - c0
    cpu = {"imports": imports, **timer.cpu}
    cpu["comparison figures (Eq. 14/15, ledger, loss split)"] = whole - sum(timer.cpu.values())
    total = sum(cpu.values())
    plots = sum(cpu.get(k, 0.0) for k in PLOT_PARTS)
    rows = [r for r in log_rows(cache, position) if r[4] == str(os.getpid())]
    return {"cpu_s": {k: round(v, 3) for k, v in sorted(cpu.items(), key=lambda kv: -kv[1])},
            "calls": timer.calls, "total_cpu_s": round(total, 3), "plots_cpu_s": round(plots, 3),
            "plots_share_of_cpu": round(plots / total, 3), "compiler": compiler_calls(rows),
            "V_S_ml": {"LS": round(result["V_S_LS_ml"], 2), "DC": round(result["V_S_DC_ml"], 2)},
            "output_points": {k: len(sol.t) for k, sol in result["_sols"].items()}}


def interrupt_latency(cache: Path, delays=(1.0, 3.0, 6.0, 10.0, 15.0, 25.0), *extra) -> list[dict]:
    """SIGINT to the compare's process group (a terminal's Ctrl-C) after each delay: seconds until it ended."""
    rows = []
    env = {**os.environ, "DCSIM_CACHE_DIR": str(cache), "MPLBACKEND": "Agg"}
    for d in delays:
        out = Path(tempfile.mkdtemp(prefix="dcsim_bench_sigint_")) / "out"
        p = subprocess.Popen([sys.executable, "-m", "dcsim.cli", "compare", "--quiet", "--out", str(out), *extra],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                             start_new_session=True)
        time.sleep(d)
        if p.poll() is not None:
            rows.append({"after_s": d, "note": "finished before the signal"})
            continue
        t0 = time.monotonic()
        os.killpg(p.pid, signal.SIGINT)
        _, err = p.communicate()
        last = err.strip().splitlines()[-1] if err.strip() else ""
        rows.append({"after_s": d, "stop_s": round(time.monotonic() - t0, 2), "exit": p.returncode, "said": last})
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cache", help="compile cache folder to start from (default: a new empty one)")
    ap.add_argument("--plots", action="store_true", help="also a warm compare's CPU by part and the plots' share")
    ap.add_argument("--interrupt", action="store_true", help="also the stop latency after Ctrl-C, by phase")
    ap.add_argument("--no-runs", action="store_true", help="with --cache: skip the cold and warm runs (only "
                    "--plots / --interrupt)")
    args = ap.parse_args(argv)
    cache = Path(args.cache) if args.cache else Path(tempfile.mkdtemp(prefix="dcsim_bench_cache_"))
    work = Path(tempfile.mkdtemp(prefix="dcsim_bench_"))
    report: dict = {"cache": str(cache)}

    def stage(name, value):  # each figure as soon as it is measured (a long run keeps what it measured)
        report[name] = value
        print(json.dumps({name: value}), flush=True)

    if not args.no_runs:
        stage("cold", compare(cache, work / "cold"))
        position = log_size(cache)
        stage("background_wait_s", round(wait_for_background(cache), 1))
        stage("background_compiler", compiler_calls(log_rows(cache, position)))
        stage("warm", compare(cache, work / "warm"))
        stage("warm_again", compare(cache, work / "warm2"))
        stage("no_compile", compare(cache, work / "nc", "--no-compile"))
    if args.plots:
        stage("plots", warm_parts(cache))
    if args.interrupt:
        stage("interrupt_no_compile", interrupt_latency(cache, (1.0, 3.0, 6.0, 10.0, 15.0, 25.0), "--no-compile"))
        stage("interrupt_compiled", interrupt_latency(cache, (3.0, 10.0, 20.0, 30.0)))
    print(json.dumps(report, indent=2))  # all of it once more
    return 0


if __name__ == "__main__":
    sys.exit(main())
