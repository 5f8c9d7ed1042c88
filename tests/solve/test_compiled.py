"""Compiled DAE functions through the on-disk cache (dcsim/solve/compiled.py, cc_cache.py): a second build of the
same structure hits the cache (counted in its log, not timed), and the compiled and interpreted runs agree."""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from dcsim.api import load_model
from dcsim.solve import compiled

ROOT = Path(__file__).resolve().parents[2]


def only_libraries_left(cache: Path) -> bool:
    """No build folder left but the saved functions' (lib/<key>-*/), and those hold their library only."""
    tmp = list((cache / "tmp").iterdir()) if (cache / "tmp").exists() else []
    kept = [p for p in (cache / "lib").glob("*/*")] if (cache / "lib").exists() else []
    return not tmp and all(p.suffix == ".so" for p in kept)


@pytest.mark.skipif(compiled.compiler() is None, reason="no C compiler")
def test_cache_hit_on_second_build_and_same_result_as_interpreted(tmp_path, monkeypatch):
    monkeypatch.setattr(compiled, "ALLOWED", True)
    monkeypatch.setattr(compiled, "_background", [False])  # compile here (an in-process CLI test may have set it)
    monkeypatch.setenv("DCSIM_CACHE_DIR", str(tmp_path / "cache"))
    work = tmp_path / "work"  # the user's folder: the generated C file, object and library must not land here
    work.mkdir()
    model = ROOT / "models/test_rig_dc.yaml"
    monkeypatch.chdir(work)
    first = load_model(model).simulate(t_end=0.5)
    assert first.solver["compiled"] and first.solver["compile_s"] > 0
    assert Path.cwd() == work and list(work.iterdir()) == []
    log = (tmp_path / "cache" / "log").read_text().split()
    misses = sum(1 for w in log if w == "miss")
    again = load_model(model).simulate(t_end=0.5)  # a new model and simulator, same structure
    assert list(work.iterdir()) == []
    assert only_libraries_left(tmp_path / "cache")  # each build's generated code and object are gone too
    monkeypatch.chdir(ROOT)
    rows = [line.split() for line in (tmp_path / "cache" / "log").read_text().splitlines()]
    assert sum(r[0] == "miss" for r in rows) == misses  # nothing compiled again
    # the integrator and the output map loaded whole (compiled.save), no C code generated for a compiler call
    assert [r[:2] for r in rows[len(log) // 5:]] == [["hit", "load"]] * 2  # (5 words a row)
    assert again.solver["compile_s"] == 0 and again.solver["compiled"]
    plain = load_model("models/test_rig_dc.yaml").simulate(t_end=0.5, compile=False)
    assert not plain.solver["compiled"]
    for name in plain.dae.x_names:  # the same equations: the same steps, the same numbers to round-off
        assert np.allclose(again[name], plain[name], rtol=1e-7, atol=1e-9 * (np.max(np.abs(plain[name])) + 1e-30))
    # the compiled output map: every reported signal of the same run as the interpreted out_fun gives it
    dae, n = again.dae, len(again.t)
    X, Z = (np.array([again[v] for v in names]) / nom[:, None] for names, nom in
            ((dae.x_names, dae.x_nom), (dae.z_names, dae.z_nom)))
    U = np.zeros((2 * len(dae.u), n))
    U[0::2] = [again[v] for v in dae.u_names]
    p = again.p.copy()
    p[-1] = 0.0
    reference = np.array(dae.out_fun.map(n)(again.t, X, Z, U, np.tile(p[:, None], (1, n))))
    assert np.allclose(again.Y, reference, rtol=1e-12, atol=1e-12 * np.abs(reference).max())
    assert again.solver["steps"] == plain.solver["steps"]


@pytest.mark.skipif(compiled.compiler() is None, reason="no C compiler")
def test_a_saved_function_is_found_by_its_fingerprint_and_only_by_it(tmp_path, monkeypatch):
    import casadi as cs

    monkeypatch.setattr(compiled, "_background", [False])
    monkeypatch.setenv("DCSIM_CACHE_DIR", str(tmp_path / "cache"))
    x = cs.SX.sym("x", 3)
    made = []

    def make(jit, power=3):
        made.append(power)
        return cs.Function("g", [x], [cs.sin(x) * x ** power], jit)

    F, _ = compiled.build(make, "k", "a test function", "test", b"g power 3")
    G, compile_s = compiled.build(make, "k", "a test function", "test", b"g power 3")
    assert made == [3] and compile_s == 0  # the second came from its saved file: make() never ran
    H, _ = compiled.build(lambda jit: make(jit, 2), "k", "a test function", "test", b"g power 2")
    assert made == [3, 2]  # another fingerprint: built, not the saved one
    v = np.array([0.3, -1.2, 2.5])
    assert np.array_equal(np.array(G(v)), np.array(F(v)))  # the same compiled code
    assert np.allclose(np.array(G(v)).ravel(), np.sin(v) * v ** 3, rtol=1e-14)
    assert np.allclose(np.array(H(v)).ravel(), np.sin(v) * v ** 2, rtol=1e-14)
    saved = compiled.saved_path(b"g power 3")
    assert saved.exists() and only_libraries_left(tmp_path / "cache")
    assert [p.suffix for p in (tmp_path / "cache" / "lib").glob(f"{saved.stem}-*/*")] == [".so"]
    saved.write_bytes(b"cut short")  # a damaged file is built again (and saved over), never an error
    K, _ = compiled.build(make, "k", "a test function", "test", b"g power 3")
    assert made == [3, 2, 3] and np.array_equal(np.array(K(v)), np.array(F(v)))
    for folder in (tmp_path / "cache" / "lib").glob(f"{saved.stem}-*"):  # the library gone: built again too
        shutil.rmtree(folder)
    # (in a new process: this one still has the library mapped under its name, and dlopen reuses it)
    script = ("import casadi as cs, numpy as np\nfrom dcsim.solve import compiled\nx = cs.SX.sym('x', 3)\n"
              "made = []\nF, _ = compiled.build(lambda jit: made.append(1) or cs.Function('g', [x], "
              "[cs.sin(x) * x ** 3], jit), 'k', 'a test function', 'test', b'g power 3')\n"
              "print(len(made), float(F(np.array([0.3, -1.2, 2.5]))[2]))")
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True,
                         env={**os.environ, "PYTHONPATH": str(ROOT)}).stdout.split()
    assert out[0] == "1" and np.isclose(float(out[1]), np.sin(2.5) * 2.5 ** 3, rtol=1e-14, atol=0)


def test_the_integrator_fingerprint_follows_the_equations_grid_and_options():
    """Two builds of one model give the same fingerprint (a warm run finds its saved integrator); another model,
    another input bucket, grid or option gives another (never a stale integrator)."""
    from dcsim.solve.smooth import integrator_fingerprint

    def problem(name, nb=64):
        return load_model(ROOT / "models" / name).simulator._smooth.problem(nb)

    grid, opts = 0.01 * np.arange(1, 11), {"abstol": 1e-6, "reltol": 1e-6}
    one = integrator_fingerprint(problem("test_rig_dc.yaml"), grid, opts)
    assert integrator_fingerprint(problem("test_rig_dc.yaml"), grid, dict(opts)) == one
    assert integrator_fingerprint(problem("test_rig_4q.yaml"), grid, opts) != one
    assert integrator_fingerprint(problem("test_rig_dc.yaml", nb=128), grid, opts) != one
    assert integrator_fingerprint(problem("test_rig_dc.yaml"), 2 * grid, opts) != one
    assert integrator_fingerprint(problem("test_rig_dc.yaml"), grid, {**opts, "reltol": 1e-7}) != one


def test_no_compile_without_compiler_says_so_once(monkeypatch, recwarn):
    monkeypatch.setattr(compiled, "ALLOWED", True)
    monkeypatch.setattr(compiled, "compiler", lambda: None)
    monkeypatch.setattr(compiled, "_announced", set())
    assert not compiled.enabled() and not compiled.enabled()
    notes = [w for w in recwarn if issubclass(w.category, compiled.CompileNote)]
    assert len(notes) == 1 and "no C compiler" in str(notes[0].message)


def test_output_map_through_the_buffer_equals_the_plain_call():
    """evaluate_map writes the mapped outputs in place; it must equal CasADi's ordinary call with the parameters
    tiled, column by column (layout: CasADi's column-major storage)."""
    from dcsim.solve.smooth import evaluate_map, output_map

    dae = load_model(ROOT / "models/test_rig_dc.yaml").dae
    n = 7
    rng = np.random.default_rng(1)
    t = np.linspace(0.0, 0.3, n)
    X, Z = rng.uniform(0.5, 1.5, (len(dae.x), n)), rng.uniform(0.5, 1.5, (len(dae.z), n))
    U = rng.uniform(-1, 1, (2 * len(dae.u), n))
    p = dae.p_values(None)
    mapped = evaluate_map(output_map(dae.out_fun, n), [t, X, Z, U, p])
    plain = np.array(dae.out_fun.map(n)(t, X, Z, U, np.tile(p[:, None], (1, n))))
    assert mapped.shape == (len(dae.y_names), n)
    assert np.array_equal(mapped, plain)
