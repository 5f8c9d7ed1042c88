"""The Python API: load a model and a cycle, change parameters, simulate, read results by name.

    import dcsim
    model = dcsim.load_model("models/test_rig_dc.yaml")
    model.set("cyl.d_K", "90 mm")              # a parameter: no rebuild, the next run uses it
    sol = model.simulate("cycles/test_rig_sine.yaml")
    sol["cyl.pA"], sol.unit("cyl.pA"), sol.ledger()
"""
from __future__ import annotations

import html

from dcsim.core.assembly import assemble
from dcsim.core.component import Component, ModelError, nearest
from dcsim.cycles.cycle import Cycle
from dcsim.io.model_yaml import YamlError, build_system, mark_design, merged_model_dict
from dcsim.foundations.units import to_si
from dcsim.solve.simulate import SimulationError, Simulator, SolverOptions

RUN_KEYS = {"cycle": None, "rtol": "1", "atol": "1", "steady_start": None, "chunk": None, "max_step": "s",
            "algebraic_error_test": None}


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
        data, path = merged_model_dict(path)
        machine = None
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
            built = build_system(data, path, overrides)
        run = data.get("run") or {}
        for key in run:
            if key not in RUN_KEYS:
                raise YamlError(f"{path}: run.{key}: unknown key; valid: {', '.join(RUN_KEYS)}")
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
                    raise YamlError(f"--set {key}: {exc}") from None
        return model

    machine = None
    variant = None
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
            self._sim = Simulator(self._dae)
        return self._dae

    @property
    def simulator(self) -> Simulator:
        self.dae
        return self._sim

    def component(self, path: str) -> Component:
        return self.system[path]

    def set(self, key: str, value):
        """Set 'comp.param' to a number (SI) or a unit string. Parameters change without a rebuild. Parameters
        linked to it (a machine's pump size and its controller's feedforward) are set to the same value."""
        self._set_one(key, value)
        for linked in self.links.get(key, ()):
            self._set_one(linked, value)

    def _set_one(self, key: str, value):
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

    @property
    def overrides(self) -> dict:
        """Every 'comp.param' (parameter or option) set on this model since it was loaded, with its value."""
        return dict(self._overrides)

    def get(self, key: str) -> float:
        comp_path, _, param = key.rpartition(".")
        return self.system[comp_path].values[param]

    def check(self) -> dict:
        dae = self.dae
        return {**dae.report, "model": self.source,
                "nominal_scales": {d.name: [d.nominal, d.unit] for d in dae.x + dae.z}}

    # ------------------------------------------------------------------------------ simulation
    def solver_options(self, **kw) -> SolverOptions:
        s = self.run_settings
        opts = SolverOptions(rtol=float(s.get("rtol", 1e-6)), atol=float(s.get("atol", 1e-6)),
                             chunk=int(s.get("chunk", 100)),
                             max_step=to_si(s["max_step"], "s") if "max_step" in s else 0.0,
                             algebraic_error_test=bool(s.get("algebraic_error_test", True)))
        for k, v in kw.items():
            if v is not None:
                setattr(opts, k, v)
        return opts

    def simulate(self, cycle=None, t_end=None, dt=None, steady_start=None, progress=None, x0=None, **solver_kw):
        """Run the model on a cycle (path, Cycle or None for the model's default). Returns a Solution.

        x0: {state: SI value} replacing start values; with a steady start they are where its search begins
        (the equilibrium of a neighbouring design is a better start than the start values)."""
        cycle = self.resolve_cycle(cycle)
        dae = self.dae
        if cycle is not None and self.machine is not None:
            cycle = self.machine.cycle_for(cycle, self.variant, dict(zip(dae.u_names, (d.unit for d in dae.u))))
        inputs = cycle.bind(dict(zip(dae.u_names, (d.unit for d in dae.u)))) if cycle else None
        t_end = t_end if t_end is not None else (cycle.duration if cycle else 1.0)
        dt = dt if dt is not None else (cycle.dt if cycle else 0.01)
        steady = self.run_settings.get("steady_start", True) if steady_start is None else steady_start
        params = {d.name: d.owner.values[d.name.rsplit(".", 1)[1]] for d in dae.p}
        sol = self.simulator.run(t_end, dt, inputs, params, bool(steady), self.solver_options(**solver_kw),
                                 x0=x0, progress=progress)
        sol.cycle = cycle
        sol.model = self
        return sol

    def resolve_cycle(self, cycle):
        if cycle is None and "cycle" in self.run_settings:
            cycle = self.run_settings["cycle"]
        if cycle is None or isinstance(cycle, Cycle):
            return cycle
        return Cycle.from_yaml(cycle)

    def _repr_html_(self):
        rows = "".join(
            f"<tr><td>{html.escape(c.path)}</td><td>{type(c).__name__}</td><td>"
            + ", ".join(f"{k}={v:.4g}" for k, v in c.values.items()) + "</td></tr>"
            for c in self.system.children.values())
        return f"<b>{html.escape(self.name)}</b> ({html.escape(self.source)})<table>{rows}</table>"


def load_model(path, overrides: dict | None = None, system: str | None = None,
               refuse_machine: str | None = None) -> Model:
    """Load a model YAML; `system` picks a machine file's variant ('dc' or 'ls' for models/excavator.yaml).
    refuse_machine: the name of a feature that takes component models only ('the diagnosis'): a machine file
    (builder:) is then refused with a ModelError that says so."""
    model = Model.load(path, overrides, system)
    if refuse_machine and model.machine is not None:
        raise ModelError(f"{path}: machine files (builder:) are not supported by {refuse_machine} yet; use a "
                         f"component model YAML")
    return model


__all__ = ["Model", "load_model", "SimulationError", "ModelError", "Cycle"]
