"""dcsim.Simulation: a model, its parameters, a cycle and a solver kept apart; its recipe is what every study runs.

    model  = dcsim.load_model("models/test_rig_dc.yaml")          # structure (and its default parameters)
    params = model.default_parameters().update({"cyl.d_K": "90 mm", "fluid.T": "60 degC"})
    sim    = dcsim.Simulation(model, params, "cycles/test_rig_sine.yaml", dcsim.Solver(rtol=1e-6))
    sol    = sim.solve()
    recipe = sim.recipe()                      # frozen, picklable: Simulation.from_recipe(recipe).solve() again
    recipe.write("results/x/parameters.json"); Recipe.read("results/x/parameters.json")

How a value reaches the run: a non-structural parameter (a symbol of the DAE) goes straight into the parameter
vector, so a sweep over such values reuses one built model, one integrator and one compiled library; a structural
one (an option, a value frozen into the equations, the fluid, a machine's mechanics) builds the model again from
its file with the value given at load, and the Simulation says so (`rebuilt`, logged).
"""
from __future__ import annotations

import hashlib
import json
import logging
import math
import numbers
from collections import OrderedDict
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

import numpy as np

from dcsim.api import Model, load_model
from dcsim.core.component import ModelError
from dcsim.cycles.cycle import Cycle
from dcsim.foundations.textfile import read_text
from dcsim.parameters import Parameters
from dcsim.solve import compiled
from dcsim.solve.options import TOLERANCE_EXPECTED, SolverOptions, is_tolerance
from dcsim.solve.simulate import SimulationError

log = logging.getLogger("dcsim.simulation")
RECIPE_FORMAT = 1


@dataclass(frozen=True)
class Solver:
    """The integrator's settings: None takes the model file's `run:` value, else the SolverOptions default.

    rtol, atol (on x / x_nominal), max_step [s] (0: IDAS chooses), chunk (output points per integrator call),
    max_num_steps, algebraic_error_test, inputs ('spline' | 'linear'), compile (C through the cache; a process
    may forbid it: solve/compiled.allow), polish_outputs (the algebraics at the output times put back on g = 0),
    quadratures (the energy integrals; False: no ledger, a diagnosis replay), steady_start (None: the model's
    run.steady_start, else True). Every SolverOptions field has its field here (tests/api/test_parameter_values.py)."""

    rtol: float | None = None
    atol: float | None = None
    max_step: float | None = None
    chunk: int | None = None
    max_num_steps: int | None = None
    algebraic_error_test: bool | None = None
    inputs: str | None = None
    compile: bool | None = None
    polish_outputs: bool | None = None
    quadratures: bool | None = None
    steady_start: bool | None = None

    def __post_init__(self):
        """Each setting of its kind (a recipe or a script may carry any value): a ValueError naming it, not an
        integrator that fails at t = 0."""
        def bad(name, expected):
            raise ValueError(f"Solver {name}={getattr(self, name)!r}: expected {expected}")

        for name in ("rtol", "atol"):
            if getattr(self, name) is not None and not is_tolerance(getattr(self, name)):
                bad(name, TOLERANCE_EXPECTED)
        v = self.max_step
        if v is not None and (isinstance(v, bool) or not isinstance(v, numbers.Real) or not 0 <= v < math.inf):
            bad("max_step", "a time in s >= 0 (0: IDAS chooses)")
        for name in ("chunk", "max_num_steps"):
            v = getattr(self, name)
            if v is not None and (isinstance(v, bool) or not isinstance(v, numbers.Integral) or v < 1):
                bad(name, "a whole number >= 1")
        for name in ("algebraic_error_test", "compile", "polish_outputs", "quadratures", "steady_start"):
            v = getattr(self, name)
            if v is not None and not isinstance(v, (bool, np.bool_)) and not (name == "algebraic_error_test" and
                                                                   isinstance(v, dict)):
                bad(name, "true or false")
        if self.inputs is not None and self.inputs not in ("spline", "linear"):
            bad("inputs", "'spline' or 'linear'")

    def options(self, model: Model) -> SolverOptions:
        """The SolverOptions of a run of `model`; compile as this process will do it (recorded in the recipe)."""
        kw = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "steady_start"}
        opts = model.solver_options(**kw)
        opts.compile = bool(opts.compile and compiled.ALLOWED)
        return opts

    def resolved(self, model: Model) -> Solver:
        """Every integrator setting given: what a recipe keeps (a worker with other defaults runs the same).
        steady_start stays as given: None is the model's run.steady_start, with the fallback to the start values
        (a warning) when no equilibrium is found; True asks for it without the fallback."""
        return Solver(**self.options(model).to_dict(), steady_start=self.steady_start)

    def to_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self) if getattr(self, f.name) is not None}


def _file_hash(path) -> str:
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        return ""


def _versions() -> dict:
    from importlib.metadata import PackageNotFoundError, version

    import casadi

    try:
        own = version("dcsim")
    except PackageNotFoundError:
        own = "(not installed)"
    return {"dcsim": own, "casadi": casadi.__version__}


@dataclass(frozen=True)
class Recipe:
    """Everything a run needs, frozen and picklable: the model file (and its SHA-256), the system of a machine
    file, the parameter values set on the model's defaults (in order; SI numbers or option names), the cycle (a
    path, None for the model's run.cycle, or a picklable Cycle), the resolved solver, x0, t_end, dt.
    `table`: every parameter's value, unit and source at the time (written to parameters.json, not needed to run).
    """

    model: str
    system: str | None = None
    changes: tuple = ()
    cycle: object = None
    solver: Solver = field(default_factory=Solver)
    t_end: float | None = None
    dt: float | None = None
    x0: tuple = ()
    model_sha256: str = ""
    versions: tuple = ()
    table: tuple = field(default=(), compare=False, repr=False)

    # the diagnosis and any code that takes a model path read a Recipe as one (dcsim.api.load_model)
    def load_args(self):
        return self.model, self.system, dict(self.changes)

    @property
    def path(self) -> str:
        return self.model

    def __fspath__(self) -> str:
        return self.model

    def __str__(self) -> str:
        return self.model + (f" (system {self.system})" if self.system else "")

    def with_changes(self, values: dict) -> Recipe:
        """This recipe with more values set (later ones win), the table dropped (a sweep point)."""
        merged = dict(self.changes)
        merged.update(values)
        return replace(self, changes=tuple(merged.items()), table=())

    def with_(self, **kw) -> Recipe:
        return replace(self, **kw)

    # ------------------------------------------------------------------------------------------- JSON
    def to_json(self) -> dict:
        cycle = self.cycle
        if isinstance(cycle, Cycle):
            cycle = cycle.source if cycle.from_file else None
            if cycle is None:
                raise ModelError("recipe: a Cycle built in Python has no file to name in parameters.json; "
                                 "save it as YAML and give its path")
        return {"format": RECIPE_FORMAT, "model": self.model, "model_sha256": self.model_sha256,
                "system": self.system, "cycle": None if cycle is None else str(cycle),
                "set": {k: v for k, v in self.changes}, "solver": self.solver.to_dict(),
                "t_end": self.t_end, "dt": self.dt, "x0": dict(self.x0), "versions": dict(self.versions),
                "parameters": {r["name"]: {k: v for k, v in r.items() if k != "name"} for r in self.table}}

    def write(self, path) -> Path:
        """parameters.json: floats written exactly (repr), keys in a fixed order."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(self.to_json(), indent=1, allow_nan=False) + "\n")
        return path

    @classmethod
    def from_json(cls, d: dict, where: str = "recipe") -> Recipe:
        if not isinstance(d, dict) or "model" not in d:
            raise ModelError(f"{where}: not a dcsim recipe (expected a mapping with 'model'; written as "
                             f"parameters.json beside a run's summary.json)")
        if d.get("format", 1) != RECIPE_FORMAT:
            raise ModelError(f"{where}: format {d.get('format')}: this dcsim reads format {RECIPE_FORMAT}")
        for key in ("set", "solver", "x0", "versions", "parameters"):
            if d.get(key) is not None and not isinstance(d[key], dict):
                raise ModelError(f"{where}: {key}: expected a mapping, got {type(d[key]).__name__}")
        for key in ("model", "system", "cycle"):
            if d.get(key) is not None and not isinstance(d[key], str):
                raise ModelError(f"{where}: {key}: expected text, got {type(d[key]).__name__}")
        for key in ("t_end", "dt"):
            v = d.get(key)
            if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 < v < math.inf):
                raise ModelError(f"{where}: {key}: {v!r}: expected a positive time in s (or null: the cycle's)")
        try:
            solver = Solver(**(d.get("solver") or {}))
        except (TypeError, ValueError) as exc:
            raise ModelError(f"{where}: solver: {exc}") from None
        if any(not isinstance(v, dict) for v in (d.get("parameters") or {}).values()):
            raise ModelError(f"{where}: parameters: expected a mapping name -> {{value, unit, source, ...}}")
        table = tuple({"name": k, **v} for k, v in (d.get("parameters") or {}).items())
        return cls(d["model"], d.get("system"), tuple((d.get("set") or {}).items()), d.get("cycle"), solver,
                   d.get("t_end"), d.get("dt"), tuple((d.get("x0") or {}).items()), d.get("model_sha256", ""),
                   tuple((d.get("versions") or {}).items()), table)

    @classmethod
    def read(cls, path) -> Recipe:
        path = Path(path)
        text = read_text(path, ModelError, what="recipe (parameters.json)")
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ModelError(f"{path}: not valid JSON ({exc})") from None
        except RecursionError:
            raise ModelError(f"{path}: nested too deeply to be a dcsim recipe") from None
        return cls.from_json(data, str(path))


# built models of this process, by (model file, system, structural values): a worker that runs many points of one
# structure builds (and compiles) it once
_BUILT: OrderedDict = OrderedDict()
_BUILT_SIZE = 4


def built_model(path: str, system: str | None, structural: tuple = ()) -> Model:
    """The model file built with these structural values at load (cached per process)."""
    key = (str(path), system, repr(structural))
    if key in _BUILT:
        _BUILT.move_to_end(key)
        return _BUILT[key]
    if structural:
        log.info("building %s%s again for the structural value(s) %s", path, f" ({system})" if system else "",
                 ", ".join(f"{k}={v!r}" for k, v in structural))
    model = load_model(path, dict(structural), system)
    _BUILT[key] = model
    while len(_BUILT) > _BUILT_SIZE:
        _BUILT.popitem(last=False)
    return model


def defaults_of(model: Model) -> Parameters:
    """The model's default Parameters, built once per Model object (read through copies)."""
    cache = getattr(model, "_default_parameters", None)
    if cache is None:
        cache = model.default_parameters()
        model._default_parameters = cache
    return cache


class Simulation:
    """A model, the Parameters it runs with, a cycle and a Solver; `solve()` runs them, `recipe()` freezes them.

    model: a Model (from dcsim.load_model) or a model file path (with `system` for a machine file).
    parameters: dcsim.Parameters (model.default_parameters() updated), a {name: value} dict of changes, or None.
    cycle: a cycle file, a Cycle, or None (the model's run.cycle). solver: dcsim.Solver (None: the model's run:)."""

    def __init__(self, model, parameters=None, cycle=None, solver: Solver | None = None, *, system=None,
                 t_end=None, dt=None, x0: dict | None = None):
        if isinstance(model, Recipe):  # as from_recipe, the arguments given above the recipe's
            recipe, model = model, built_model(model.model, model.system)
            parameters = {**dict(recipe.changes), **dict(parameters or {})}
            cycle = recipe.cycle if cycle is None else cycle
            solver = solver or recipe.solver
            t_end, dt = recipe.t_end if t_end is None else t_end, recipe.dt if dt is None else dt
            x0 = dict(recipe.x0) if x0 is None else x0
        elif not isinstance(model, Model):
            model = load_model(model, None, system)
        self.model = model
        self._defaults: Parameters | None = None
        if isinstance(parameters, Parameters):
            self.parameters = parameters
        else:
            self.parameters = self.default_parameters()
            if parameters:
                self.parameters.update(parameters)
        self.cycle = cycle
        self.solver = solver or Solver()
        self.t_end, self.dt = t_end, dt
        self.x0 = dict(x0 or {})
        self.rebuilt: list[str] = []  # the structural values the last solve() built the model for
        self.derived: dict = {}  # DAE parameters that carry machine-level values without a rebuild
        self.solution = None

    def copy(self) -> Simulation:
        """Another Simulation of the same model, its own copy of the parameters (the model is shared)."""
        return Simulation(self.model, self.parameters.copy(), self.cycle, self.solver, t_end=self.t_end,
                          dt=self.dt, x0=self.x0)

    def default_parameters(self) -> Parameters:
        if self._defaults is None:
            self._defaults = defaults_of(self.model)
        return self._defaults.copy()

    # ------------------------------------------------------------------------------------------- running
    def run_model(self) -> Model:
        """The model this simulation runs: the given one, or (for structural changes) the file built with them.
        Machine-level values the machine can give the built system as DAE parameters (the payload mass and what
        its builder derives from it) are no rebuild: they are in `derived` and go into the parameter vector."""
        structural = self.parameters.structural_changes()
        self.derived = {}
        machine = self.model.machine
        if structural and machine is not None and hasattr(machine, "as_parameters") and not self._build_again:
            key = repr(sorted(structural.items()))
            if getattr(self, "_taken", (None,))[0] != key:  # a repeated solve (the periodic start) derives once
                self._taken = (key, machine.as_parameters(structural, self.model.variant, self.model.system))
            taken = self._taken[1]
            names = {d.name for d in self.model.dae.p}
            steady = self.solver.steady_start
            steady = self.model.run_settings.get("steady_start", True) if steady is None else steady
            # start values the builder derives too (a hose's start pressure) are only the steady start's first
            # guess: its equilibrium does not depend on them; without a steady start the model is built again
            rest = set(taken or ()) - names
            if taken is not None and (not rest or (steady and all(k.endswith(".p0") for k in rest))):
                self.derived = {k: v for k, v in taken.items() if k in names}
                structural = {}
        structural = tuple(structural.items())
        self.rebuilt = [k for k, _ in structural]
        if not structural:
            return self.model
        if self.model.source.startswith("<"):
            raise ModelError(f"{', '.join(self.rebuilt)}: structural, and a Model built in Python cannot be built "
                             f"again from a file; set them on its components before building it")
        return built_model(self.model.source, self.model.variant, structural)

    _build_again = False  # the machine's values as parameters found no start: build the model with them

    def solve(self, progress=None):
        """Run; returns the Solution (sol.recipe: the recipe that made it)."""
        try:
            return self._solve(progress)
        except SimulationError as exc:
            if not self.derived or exc.partial is not None:
                raise
            # the start guesses the built system keeps (a line's end pressures) are too far from the new
            # equilibrium: build the model with the machine's values instead (as a structural change)
            log.info("%s as parameters: %s; building the model with them instead",
                     ", ".join(sorted(self.parameters.structural_changes())), str(exc).split(":")[0])
            self._build_again = True
            return self._solve(progress)

    def _solve(self, progress=None):
        model = self.run_model()
        opts = self.solver.options(model)
        steady = self.solver.steady_start
        values = {**self.derived,
                  **{k: v for k, v in self.parameters.changes.items() if not self.parameters.entry(k).structural}}
        sol = model.simulate(self.cycle, t_end=self.t_end, dt=self.dt, steady_start=steady, progress=progress,
                             x0=self.x0 or None, parameter_values=values, options=opts)
        if self.rebuilt:
            sol.solver["rebuilt_for"] = list(self.rebuilt)
        if self.derived:
            sol.solver["as_parameters"] = sorted(self.parameters.structural_changes())
        sol.recipe = self.recipe(model)
        self.solution = sol
        return sol

    # ------------------------------------------------------------------------------------------- recipe
    def recipe(self, model: Model | None = None, table: bool = True) -> Recipe:
        """The frozen recipe of this simulation: Simulation.from_recipe(recipe).solve() runs it again."""
        model = model or self.model
        cycle = self.cycle
        if cycle is None and "cycle" in model.run_settings:
            cycle = model.run_settings["cycle"]
        if isinstance(cycle, Path):
            cycle = str(cycle)
        if isinstance(cycle, str):
            from dcsim.foundations.resources import find_input

            cycle = str(Path(find_input(cycle, "cycles")).resolve())
        rows = tuple(self.table(model)) if table else ()
        return Recipe(str(Path(self.model.source).resolve()) if not self.model.source.startswith("<")
                      else self.model.source, self.model.variant, tuple(self.parameters.changes.items()), cycle,
                      self.solver.resolved(model), self.t_end, self.dt, tuple(sorted(self.x0.items())),
                      _file_hash(self.model.source), tuple(_versions().items()), rows)

    def table(self, model: Model | None = None) -> list[dict]:
        """The rows of every parameter as this simulation runs them (`dcsim params`, parameters.json): for
        structural values the table of the model built with them, every value set on top."""
        model = model or self.run_model()
        if model is self.model:
            if not self.derived:
                return self.parameters.table()
            ran = self.parameters.copy()
            ran.links = {}
            origin = ", ".join(sorted(self.parameters.structural_changes()))
            for name, value in self.derived.items():
                if name in ran and ran[name] != value:
                    ran._set(name, value, f"derived from {origin} by the machine's builder")
            return ran.table()
        ran = defaults_of(model).copy()
        ran.links = {}  # the values set are complete (their links included)
        for name, value in self.parameters.changes.items():
            source = self.parameters.entry(name).source
            ran._set(name, value, source.split(" (the model file's: ")[0]) if name in ran else None
        return ran.table()

    @classmethod
    def from_recipe(cls, recipe: Recipe) -> Simulation:
        """The Simulation a recipe describes; the model file is built once per process and structure."""
        if recipe.model_sha256 and _file_hash(recipe.model) not in ("", recipe.model_sha256):
            log.warning("%s: the model file changed since the recipe was written (SHA-256 differs)", recipe.model)
        model = built_model(recipe.model, recipe.system)
        sim = cls(model, None, recipe.cycle, recipe.solver, t_end=recipe.t_end, dt=recipe.dt, x0=dict(recipe.x0))
        if recipe.changes:
            try:
                sim.parameters.update(dict(recipe.changes), source="set: recipe")
            except ModelError as exc:
                raise ModelError(f"set: {exc}") from None  # the caller names the recipe's file
        return sim

    def __repr__(self) -> str:
        return (f"<Simulation of {self.model.source}{f' ({self.model.variant})' if self.model.variant else ''}: "
                f"{len(self.parameters.changes)} values set, cycle {self.cycle or 'the model default'}>")


def model_of(source, system: str | None = None) -> Model:
    """A Model for a study that sets values on the model itself (the sizing's design, the FMU's export): a Model
    as it is; a Simulation's or a Recipe's model file loaded anew with every value set at load; a path loaded."""
    if isinstance(source, Model):
        return source
    if isinstance(source, Simulation):
        if not source.parameters.changes:
            return source.model
        if source.model.source.startswith("<"):
            for name, value in source.parameters.changes.items():
                source.model.set(name, value)
            return source.model
        source = source.recipe(table=False)
    if isinstance(source, Recipe):
        return load_model(source)
    return load_model(source, None, system)


def run_recipe(recipe: Recipe, progress=None):
    """Simulation.from_recipe(recipe).solve(): what a worker runs."""
    return Simulation.from_recipe(recipe).solve(progress)


__all__ = ["Recipe", "Simulation", "Solver", "built_model", "model_of", "run_recipe"]
