"""Install anywhere: the wheel (not the checkout) runs `dcsim compare`, `dcsim run` and `dcsim examples` from an
empty folder, its shipped models, cycles and data found as package data.

The wheel is built from a clean copy of the sources (no stale build/ folder), installed into a fresh virtual
environment whose only link to /work/main/.venv is a .pth line for the dependencies (casadi, numpy, ...: nothing is
downloaded); the test checks that the dcsim imported there is the wheel's. About 15-20 s of CPU, most of it the
excavator's two systems; the cycle is a 1 m lift of 3 s written into the empty folder, as a user's own file.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SHORT_LIFT = """name: short_lift
description: the tool point lifted 1 m in 3 s (a shortened lift_7m, for the wheel test)
duration: 3 s
dt: 20 ms
task_space: {path: vertical_lift, height: 1 m, motion_time: 3 s, profile: raised_cosine, ramp: 1 s,
             hold: [intermediate_boom, clam], level: shovel}
"""


def run(cmd, cwd, env, timeout=240) -> subprocess.CompletedProcess:
    """Run one process and wait for it (subprocess.run stops exactly the one it started on a timeout)."""
    done = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert done.returncode == 0, f"{cmd} failed ({done.returncode}):\n{done.stdout[-2000:]}\n{done.stderr[-2000:]}"
    return done


def clean_copy(dest: Path):
    """The files a wheel is built from; dcsim/shipped/ keeps its links to models/, cycles/, data/."""
    skip = shutil.ignore_patterns("__pycache__", "*.egg-info", "*.pyc")
    shutil.copytree(REPO / "dcsim", dest / "dcsim", symlinks=True, ignore=skip)
    for folder in ("models", "cycles", "data"):
        shutil.copytree(REPO / folder, dest / folder, ignore=skip)
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(REPO / name, dest / name)


@pytest.fixture(scope="module")
def wheel_env(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("wheel")
    clean_copy(tmp / "src")
    run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", str(tmp / "src"),
         "-w", str(tmp / "dist")], tmp, dict(os.environ))
    wheel = next((tmp / "dist").glob("dcsim-*.whl"))
    venv = tmp / "venv"
    run([sys.executable, "-m", "venv", "--without-pip", str(venv)], tmp, dict(os.environ))
    python = venv / "bin" / "python"
    purelib = run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], tmp,
                  dict(os.environ)).stdout.strip()
    # the dependencies of the development venv, after the new venv's own site-packages on sys.path
    Path(purelib, "deps_from_dev_venv.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    # DCSIM_COMPILE=0: the installed package is what is tested, not the C compiler (a cold compile of both
    # excavator systems takes minutes; the compiled path has its own tests in tests/solve)
    env.update(MPLBACKEND="Agg", DCSIM_COMPILE="0", PATH=f"{venv / 'bin'}{os.pathsep}{env.get('PATH', '')}")
    run([str(python), "-m", "pip", "install", "--no-deps", "--ignore-installed", "-q", str(wheel)], tmp, env)
    empty = tmp / "empty"
    empty.mkdir()
    return {"python": python, "dcsim": venv / "bin" / "dcsim", "venv": venv, "env": env, "cwd": empty}


def test_the_installed_wheel_is_what_runs_and_carries_its_files(wheel_env):
    probe = run([str(wheel_env["python"]), "-c",
                 "import dcsim, json; from dcsim.foundations.resources import find_input, shipped_names; "
                 "print(json.dumps([dcsim.__file__, find_input('models/excavator.yaml', 'models'), "
                 "find_input('lift_7m', 'cycles'), shipped_names('models')]))"],
                wheel_env["cwd"], wheel_env["env"]).stdout
    module, model, cycle, models = json.loads(probe)
    venv = str(wheel_env["venv"].resolve())
    assert Path(module).resolve().as_posix().startswith(venv)  # not the checkout
    assert Path(model).resolve().as_posix().startswith(venv) and Path(model).is_file()
    assert Path(cycle).resolve().as_posix().startswith(venv) and Path(cycle).name == "lift_7m.yaml"
    assert {"excavator", "test_rig_dc", "test_rig_4q"} <= set(models)


def test_examples_then_run_and_compare_from_an_empty_folder(wheel_env):
    cwd, env, dcsim = wheel_env["cwd"], wheel_env["env"], str(wheel_env["dcsim"])
    run([dcsim, "examples", "ex"], cwd, env)
    copied = cwd / "ex"
    assert (copied / "models" / "excavator.yaml").is_file() and (copied / "data" / "pump_map_10cc.yaml").is_file()
    # a shipped model by its short name, from a folder that has no models/
    done = run([dcsim, "run", "test_rig_dc", "--quiet", "--out", "rig"], cwd, env)
    summary = json.loads((cwd / "rig" / "summary.json").read_text())
    assert abs(summary["energy_J"]["closure_rel"]) < 1e-4 and summary["energy_J"]["shaft_in"] > 0
    assert "test_rig_dc.yaml" in done.stdout
    (cwd / "short_lift.yaml").write_text(SHORT_LIFT)
    run([dcsim, "compare", "--cycle", "short_lift.yaml", "--quiet"], cwd, env, timeout=400)
    out = cwd / "results" / "compare"
    c = json.loads((out / "comparison.json").read_text())
    assert c["E_loss_LS_J"] > c["E_loss_DC_J"] > 0  # LS throttles what DC avoids
    assert c["tool_lift_m"]["dc"] == pytest.approx(1.0, abs=0.05)
    for name in ("fig7.png", "ls/summary.json", "dc/summary.json", "dc/motion.png"):
        assert (out / name).is_file(), name
