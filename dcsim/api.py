"""The Python API: load a model and a cycle, change parameters, simulate, read results by name.

    import dcsim
    model = dcsim.load_model("models/test_rig_dc.yaml")
    model.set("cyl.d_K", "90 mm")              # a parameter: no rebuild, the next run uses it
    sol = model.simulate("cycles/test_rig_sine.yaml")
    sol["cyl.pA"], sol.unit("cyl.pA"), sol.ledger()

The notebook facade over the model's structure; dcsim.Simulation (dcsim/simulation.py) keeps a model, its
dcsim.Parameters, a cycle and a dcsim.Solver apart and gives the recipe that every study and worker runs.
"""
from __future__ import annotations

import html
import warnings

from dcsim.components import COMPONENT_TYPES
from dcsim.core.assembly import assemble
from dcsim.core.component import Component, ModelError, nearest, walk
from dcsim.cycles.coverage import check_coverage, default_inputs
from dcsim.cycles.cycle import Cycle
from dcsim.foundations.resources import find_input
from dcsim.foundations.units import UnitError, to_display, to_si
from dcsim.io.model_yaml import FLUID_KEYS, YamlError, build_system, mark_design, merged_model_dict, with_fluid
from dcsim.parameters import Parameters, nearest_name, parameters_of
from dcsim.solve.limits import check_start, check_travel
from dcsim.solve.options import TOLERANCE_EXPECTED, SolverOptions, is_tolerance, per_variant
from dcsim.solve.simulate import SimulationError, Simulator, SteadyStartError

RUN_KEYS = {"cycle": None, "rtol": "1", "atol": "1", "steady_start": None, "chunk": None, "max_step": "s",
            "algebraic_error_test": None, "default_inputs": None}


def check_run_settings(run: dict, path) -> None:
    """The model file's run: values, each of its kind, so that a typo is one line here and not a solver that fails
    at t = 0 (a negative rtol) or a Python error (rtol: abc)."""
    import math

    for key in ("rtol", "atol"):
        if key in run:
            value = run[key]
            try:  # YAML reads 1e-6 (no dot) as text
                number = float(value) if not isinstance(value, bool) else math.nan
            except (TypeError, ValueError):
                number = math.nan
            if not is_tolerance(number):
                raise YamlError(f"{path}: run.{key}: {value}: expected {TOLERANCE_EXPECTED}")
    if "chunk" in run and (isinstance(run["chunk"], bool) or not isinstance(run["chunk"], int) or run["chunk"] < 1):
        raise YamlError(f"{path}: run.chunk: {run['chunk']!r}: expected a whole number of output steps >= 1")
    if "max_step" in run:
        try:
            step = to_si(run["max_step"], "s")
        except (UnitError, TypeError, ValueError) as exc:
            raise YamlError(f"{path}: run.max_step: {exc}") from None
        if not (step > 0 and math.isfinite(step)):
            raise YamlError(f"{path}: run.max_step: {run['max_step']!r}: expected a positive time, e.g. 10 ms")
    if "steady_start" in run and not isinstance(run["steady_start"], bool):
        raise YamlError(f"{path}: run.steady_start: {run['steady_start']!r}: expected true or false")
    if "cycle" in run and not isinstance(run["cycle"], str):
        raise YamlError(f"{path}: run.cycle: expected the path of a cycle YAML file, got "
                        f"{type(run['cycle']).__name__}")


class Model:
    """A model from YAML (or a System built in Python), its frozen DAE and a cached simulator."""

    def __init__(self, system: Component, source: str = "<python>", run_settings: dict | None = None,
                 data: dict | None = None):
        self.system = system
        self.source = source
        self.run_settings = run_settings or {}
        self.data = data or {}
        self._dae = None
        self._sim = None
        self._overrides: dict[str, float] = {}

    @classmethod
    def load(cls, path, overrides: dict | None = None, system: str | None = None) -> "Model":
        """Load a model YAML. `system` picks the variant of a machine file (e.g. 'dc' or 'ls')."""
        data, path = merged_model_dict(find_input(path, "models"))  # a user's file, else the shipped one
        machine = None
        check_fluid(overrides, path)
        data, overrides = with_fluid(data, overrides)  # the one fluid, before anything is built from it
        if "builder" in data:
            from dcsim.machines import BUILDERS

            if data["builder"] not in BUILDERS:
                raise YamlError(f"{path}: builder: unknown builder '{data['builder']}'; known: {', '.join(BUILDERS)}")
            machine = BUILDERS[data["builder"]](data, path)
            variant = system or machine.default_system
            built = machine.system(variant)
            if variant == "dc":  # the design variables are the DC machine's low-pressure source
                mark_design(built, data.get("design"), path)
        else:
            if system is not None:
                raise YamlError(f"{path}: --system {system}: this model has no system variants")
            variant = None
            check_overrides(data, path, overrides)
            built = build_system(data, path, overrides)
        run = data.get("run") or {}  # a mapping: merged_model_dict checks each section's type
        for key in run:
            if key not in RUN_KEYS:
                raise YamlError(f"{path}: run.{key}: unknown key; valid: {', '.join(RUN_KEYS)}")
        check_run_settings(run, path)
        if "cycle" in run:
            run = {**run, "cycle": str((path.parent / run["cycle"]).resolve())}
        model = cls(built, str(path), run, data)
        model.machine, model.variant = machine, variant
        if machine is not None:
            model.links = machine.parameter_links(variant)
        if machine is not None:
            for key, value in (overrides or {}).items():
                try:
                    model.set(key, value)
                except ModelError as exc:
                    raise YamlError(f"--set {key}: {exc}") from None  # named as the user's --set
        return model

    machine = None
    variant = None
    _default_parameters = None
    links: dict = {}  # 'comp.param' -> the parameters that are the same value elsewhere (set together)

    # ------------------------------------------------------------------------------ structure
    @property
    def name(self) -> str:
        return self.system.name

    @property
    def dae(self):
        if self._dae is None:
            try:
                self._dae = assemble(self.system, self.name)
            except ModelError as exc:
                raise ModelError(f"{self.source}: {exc}") from None
            refuse_open_ports(self._dae.report, self.data, self.source)
            self._sim = Simulator(self._dae)
        return self._dae

    @property
    def simulator(self) -> Simulator:
        self.dae  # noqa: B018 (builds the DAE and its simulator on first use)
        return self._sim

    def component(self, path: str) -> Component:
        return self.system[path]

    def set(self, key: str, value):
        """Set 'comp.param' to a number (SI) or a unit string. Parameters change without a rebuild. Parameters
        linked to it (a machine's pump size and its controller's feedforward) are set to the same value."""
        names = self.settable_names()
        if key not in names:  # the suggestion comes from every name, ignoring case ('cyl.d_k' -> 'cyl.d_K')
            raise ModelError(f"no parameter '{key}' in {self.source}{nearest_name(key, names)}")
        self._default_parameters = None  # the table a Simulation reads (dcsim/simulation.py) is made anew
        self._set_one(key, value)
        for linked in self.links.get(key, ()):
            self._set_one(linked, value)

    def _set_one(self, key: str, value):
        if self.machine is not None and self.machine.owns(key):
            return self._set_machine(key, value)
        comp_path, _, param = key.rpartition(".")
        comp = self.system[comp_path]
        if param in comp.params:
            comp.set(param, value)
            self._overrides[key] = comp.values[param]
            if param in comp.structural:
                self._dae = None  # a value frozen at build time (a loss-map temperature): rebuild
        elif param in comp.options:
            decl = comp.options[param]
            if decl.choices and value not in decl.choices:
                raise ModelError(f"{comp.describe()}: option '{param}' = {value!r} is not one of "
                                 f"{list(decl.choices)}{nearest(str(value), map(str, decl.choices))}")
            comp.option_values[param] = value
            self._overrides[key] = value  # remembered like a parameter (sweep workers replay them)
            self._dae = None  # an option changes the equations
        else:
            comp.set(param, value)  # raises with the nearest valid name

    def settable_names(self) -> list[str]:
        """Every name `set` (and --set) takes: each component's parameters and options as 'comp.param'."""
        return [f"{c.path}.{name}" for c in walk(self.system) if c.path for name in (*c.params, *c.options)]

    def default_parameters(self) -> Parameters:
        """dcsim.Parameters of this model as it stands: every settable name and the fluid's entries, with
        values, units, docs, sources and structural flags (a new table each call)."""
        return parameters_of(self)

    def _set_machine(self, key: str, value):
        """A machine-level parameter (mech.*, fuel.*; dcsim/machines/params.py): the machine is built again with
        it, and every parameter set before is set again on the new system."""
        machine = self.machine.with_parameter(key, value)
        if machine is self.machine:  # a fuel constant, or the value it has: no rebuild
            comp_path, _, param = key.rpartition(".")
            self.system[comp_path].set(param, value)
            self._overrides[key] = self.get(key)
            return
        self.machine = machine
        self.system = self.machine.system(self.variant)
        if self.variant == "dc":
            mark_design(self.system, self.data.get("design"), self.source)
        self._overrides[key] = self.get(key)
        for other, v in list(self._overrides.items()):
            if not self.machine.owns(other):
                self._set_one(other, v)
        self._dae = self._sim = None

    @property
    def overrides(self) -> dict:
        """Every 'comp.param' (parameter or option) set on this model since it was loaded, with its value."""
        return dict(self._overrides)

    def get(self, key: str) -> float:
        comp_path, _, param = key.rpartition(".")
        return self.system[comp_path].values[param]

    def display_value(self, key: str, value: float | None = None) -> str:
        """'cp.V = 0.3831 cm3/rev': a parameter (its current value, or `value` in SI) in display units."""
        comp_path, _, param = key.rpartition(".")
        value = self.get(key) if value is None else value
        decl = self.system[comp_path].params.get(param) if comp_path else None
        if decl is None:
            return f"{key} = {value:.4g}"
        shown, unit = to_display(value, decl.unit)
        return f"{key} = {float(shown):.4g}" + ("" if unit == "1" else f" {unit}")

    def default_inputs(self) -> set[str]:
        """The inputs a cycle may leave out (held at 0): the model file's run.default_inputs, checked."""
        return default_inputs(self.run_settings, self.variant, self.dae.u_names, self.source)

    def component_values(self) -> dict:
        """{DAE parameter: SI value} as the components hold them (a run's parameter_values go above)."""
        return {d.name: d.owner.values[d.name.rsplit(".", 1)[1]] for d in self.dae.p}

    def check(self) -> dict:
        dae = self.dae
        self.default_inputs()  # names that are no input of the model are a fault `dcsim check` reports
        try:
            check_start(self.system, dae, self.component_values())
        except ModelError as exc:
            raise ModelError(f"{self.source}: {exc}") from None
        return {**dae.report, "model": self.source,
                "nominal_scales": {d.name: [d.nominal, d.unit] for d in dae.x + dae.z}}

    # ------------------------------------------------------------------------------ simulation
    def solver_options(self, **kw) -> SolverOptions:
        """The model file's run: settings (rtol, atol, chunk, max_step, algebraic_error_test) as SolverOptions,
        keyword arguments that are not None above them (dcsim.Solver resolves through here)."""
        s = self.run_settings
        opts = SolverOptions(rtol=float(s.get("rtol", 1e-6)), atol=float(s.get("atol", 1e-6)),
                             chunk=int(s.get("chunk", 100)),
                             max_step=to_si(s["max_step"], "s") if "max_step" in s else 0.0,
                             algebraic_error_test=per_variant(s.get("algebraic_error_test", True), self.variant))
        for k, v in kw.items():
            if v is not None:
                setattr(opts, k, v)
        return opts

    def simulate(self, cycle=None, t_end=None, dt=None, steady_start=None, progress=None, x0=None,
                 parameter_values: dict | None = None, options: SolverOptions | None = None, **solver_kw):
        """Run the model on a cycle (path, Cycle or None for the model's default). Returns a Solution.

        x0: {state: SI value} replacing start values; with a steady start they are where its search begins
        (the equilibrium of a neighbouring design is a better start than the start values).
        parameter_values: {name: SI value} of DAE parameters used instead of the components' values (a
        Simulation's non-structural values: straight into the parameter vector, nothing rebuilt).
        options: SolverOptions as they are (else the model's run: settings with solver_kw above them)."""
        cycle = self.resolve_cycle(cycle)
        dae = self.dae
        from_file = cycle is not None and cycle.from_file
        if cycle is not None and self.machine is not None:
            cycle = self.machine.cycle_for(cycle, self.variant, dict(zip(dae.u_names, (d.unit for d in dae.u))))
        if from_file:  # a cycle file leaves no input at 0 unless the model says so (run.default_inputs)
            check_coverage(cycle, dae.u_names, self.default_inputs(), self.source)
        inputs = cycle.bind(dict(zip(dae.u_names, (d.unit for d in dae.u)))) if cycle else None
        t_end = t_end if t_end is not None else (cycle.duration if cycle else 1.0)
        dt = dt if dt is not None else (cycle.dt if cycle else 0.01)
        steady = self.run_settings.get("steady_start", True) if steady_start is None else steady_start
        params = self.component_values()
        for name, value in (parameter_values or {}).items():
            if name not in params:  # a value that would change nothing is an error, not ignored
                raise ModelError(f"{self.source}: parameter_values: '{name}' is no DAE parameter of this model"
                                 f"{nearest(name, params)} (a machine-level value such as a payload goes through "
                                 f"Simulation.parameters, which derives what follows from it)")
            params[name] = float(value)
        opts = options if options is not None else self.solver_options(**solver_kw)
        try:
            check_start(self.system, dae, params, x0)
        except ModelError as exc:
            raise ModelError(f"{self.source}: {exc}") from None
        try:
            sol = self.simulator.run(t_end, dt, inputs, params, bool(steady), opts, x0=x0, progress=progress)
        except SteadyStartError as exc:
            if steady_start:  # asked for explicitly: the caller decides
                raise
            # an ordinary change (a heavier payload, another pump) may move the equilibrium out of the search's
            # reach: start from the start values, as --no-steady would, and say so (the CLI shows warnings)
            warnings.warn(f"{self.source}: {str(exc).split('. ')[0]}; started from the start values instead "
                          f"(as --no-steady)", SteadyStartFallback, stacklevel=2)
            sol = self.simulator.run(t_end, dt, inputs, params, False, opts, x0=x0, progress=progress)
            sol.solver["steady_start"] = f"fell back to the start values: {exc}"
        sol.cycle = cycle
        sol.model = self
        check_travel(self.system, sol)  # a rod past its stroke with no end stop: a solver failure, partial kept
        return sol

    def resolve_cycle(self, cycle):
        if cycle is None and "cycle" in self.run_settings:
            cycle = self.run_settings["cycle"]
        if cycle is None or isinstance(cycle, Cycle):
            return cycle
        return Cycle.from_yaml(find_input(cycle, "cycles"))  # a user's file, else the shipped one

    def _repr_html_(self):
        rows = "".join(
            f"<tr><td>{html.escape(c.path)}</td><td>{type(c).__name__}</td><td>"
            + ", ".join(f"{k}={v:.4g}" for k, v in c.values.items()) + "</td></tr>"
            for c in self.system.children.values())
        return f"<b>{html.escape(self.name)}</b> ({html.escape(self.source)})<table>{rows}</table>"


def refuse_open_ports(report: dict, data: dict, source: str):
    """A model file names every node: a hydraulic, mechanical or shaft port it leaves open would be silently
    plugged (flow, force or torque 0), so it is refused by name (models built in Python may leave ends free)."""
    loose = {n: d for n, d in report.get("unconnected_ports", {}).items() if d != "signal"}
    if loose and "components" in data and "builder" not in data:
        raise ModelError(f"{source}: unconnected port{'s' if len(loose) > 1 else ''} "
                         f"{', '.join(f'{n} ({d})' for n, d in sorted(loose.items()))}: add each to its node in "
                         f"connections: (a hydraulic port closed on purpose goes to a Volume)")


def check_overrides(data: dict, path, overrides: dict | None):
    """--set names and values of a component model, checked before it is built: an error names --set, not the
    file, with the nearest of all its parameter names."""
    names, units = [f"fluid.{k}" for k in FLUID_KEYS], dict.fromkeys((f"fluid.{k}" for k in FLUID_KEYS))
    for comp, entry in (data.get("components") or {}).items():
        cls = COMPONENT_TYPES.get(entry.get("type")) if isinstance(entry, dict) else None
        for name, decl in (getattr(cls, "params", {}) | getattr(cls, "options", {})).items():
            names.append(f"{comp}.{name}")
            units[f"{comp}.{name}"] = getattr(decl, "unit", None)
    for key, value in (overrides or {}).items():
        if key not in units:
            raise YamlError(f"--set {key}: no parameter '{key}' in {path}{nearest_name(key, names)}")
        if units[key] is not None and not isinstance(value, bool):
            try:
                to_si(value, units[key])
            except (UnitError, ValueError, TypeError) as exc:
                raise YamlError(f"--set {key}={value}: expected a value in {units[key]} ({exc})") from None


class SteadyStartFallback(UserWarning):
    """The steady-state start found no equilibrium and the run started from the start values."""


def check_fluid(overrides: dict | None, path):
    """'fluid.*' names and values of --set, checked before anything is built: one line naming --set."""
    for key, value in (overrides or {}).items():
        head, _, prop = key.partition(".")
        if head != "fluid":
            continue
        if prop not in FLUID_KEYS:
            raise YamlError(f"--set {key}: no fluid property '{prop}' in {path}"
                            f"{nearest_name(key, [f'fluid.{k}' for k in FLUID_KEYS])}")
        try:
            to_si(value, FLUID_KEYS[prop])
        except (UnitError, ValueError, TypeError) as exc:
            raise YamlError(f"--set {key}={value}: expected a value in {FLUID_KEYS[prop]} ({exc})") from None


def load_model(path, overrides: dict | None = None, system: str | None = None,
               refuse_machine: str | None = None) -> Model:
    """Load a model YAML; `system` picks a machine file's variant ('dc' or 'ls' for models/excavator.yaml). `path`
    may be a dcsim.Recipe (its model file, system and set values; `overrides` are set after them).
    refuse_machine: the name of a feature that needs one model ('the diagnosis'): a machine file (builder:) with
    several systems and none chosen is then refused with a ModelError that names them."""
    if hasattr(path, "load_args"):  # a Recipe (dcsim/simulation.py, a layer above: read by its method)
        path, recipe_system, changes = path.load_args()
        system = system or recipe_system
        overrides = {**changes, **(overrides or {})}
    model = Model.load(path, overrides, system)
    systems = tuple(getattr(model.machine, "systems", ()))
    if refuse_machine and model.machine is not None and system is None and len(systems) > 1:
        raise ModelError(f"{path}: a machine file with the systems {', '.join(systems)}: {refuse_machine} needs "
                         f"one; add --system {' or --system '.join(systems)}")
    return model


__all__ = ["Model", "load_model", "SimulationError", "ModelError", "Cycle", "Parameters"]
