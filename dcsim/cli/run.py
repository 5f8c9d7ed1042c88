"""`dcsim run MODEL [--cycle C]`: simulate; write timeseries.csv, summary.json, parameters.json and the plots.

`dcsim run --recipe DIR/parameters.json` runs a result's recipe again (the same summary.json, bit for bit)."""
from __future__ import annotations

import sys
from pathlib import Path

from dcsim.cli.common import add_solver_options, apply_sets, parse_sets, result_folder, solver_from_args
from dcsim.foundations.progress import TimeBar


def register(sub):
    r = sub.add_parser("run", help="simulate a model on a working cycle; writes timeseries.csv, summary.json, plots")
    r.add_argument("model", nargs="?", help="model YAML file, or a shipped model by name (excavator, test_rig_dc, "
                   "...; a file of that name here wins)")
    r.add_argument("--recipe", metavar="PARAMETERS_JSON", help="run a result's recipe again (DIR/parameters.json: "
                   "model, system, every value set, cycle, solver); --set, --cycle, --rtol, ... change it")
    r.add_argument("--cycle", help="cycle YAML file (default: the model's run.cycle)")
    r.add_argument("--out", help="output folder (default results/<model>_<cycle>)")
    r.add_argument("--set", action="append", metavar="COMP.PARAM=VALUE", help="override a parameter, e.g. "
                   "--set 'cyl.d_K=90 mm' (repeatable)")
    r.add_argument("--system", help="variant of a machine file: dc or ls (models/excavator.yaml)")
    r.add_argument("--no-steady", action="store_true", help="start from the start values, not a steady state")
    r.add_argument("--quiet", action="store_true", help="no progress output")
    add_solver_options(r)
    r.set_defaults(func=cmd_run)


def simulation_from_args(args):
    """The Simulation a `dcsim run` command line describes (MODEL or --recipe, then --set, --cycle, solver)."""
    from dataclasses import replace

    from dcsim.api import Model
    from dcsim.core.component import ModelError
    from dcsim.simulation import Recipe, Simulation

    if args.recipe:
        if args.model or args.system:
            raise ModelError("--recipe: the recipe names the model and its system; give no MODEL or --system")
        recipe = Recipe.read(args.recipe)
        try:
            sim = Simulation.from_recipe(recipe)
        except ModelError as exc:
            raise ModelError(f"--recipe {args.recipe}: {exc}") from None
        sim.solver = replace(recipe.solver, **solver_from_args(args).to_dict())
    elif not args.model:
        raise ModelError("dcsim run: give a MODEL (a YAML file or a shipped model's name) or --recipe "
                         "DIR/parameters.json")
    else:
        sim = Simulation(Model.load(args.model, system=args.system), None, None, solver_from_args(args))
    apply_sets(sim.parameters, parse_sets(args.set))
    if args.cycle:
        sim.cycle = args.cycle
    return sim


def cmd_run(args) -> int:
    from dcsim.solve.compiled import compile_in_background

    compile_in_background()  # a first run goes interpreted while its code compiles for the next ones
    from dcsim.foundations.interrupts import Interrupted
    from dcsim.foundations.jsonfile import write_json
    from dcsim.foundations.outputs import failed_path
    from dcsim.io.results import write_run
    from dcsim.solve.cavitation import cavitation_line
    from dcsim.solve.simulate import SimulationError

    sim = simulation_from_args(args)
    model = sim.run_model()  # built again here when a --set value is structural
    cycle = model.resolve_cycle(sim.cycle)
    recipe = sim.recipe(model)
    if cycle is None or (cycle.from_file and model.machine is None):  # before --out is touched: a cycle (or
        from dcsim.cycles.coverage import check_coverage  # none) leaves no input at 0 the model does not allow

        check_coverage(cycle, model.dae.u_names, model.default_inputs(), model.source)
        if cycle is not None:  # its signals parsed too: a typo in the cycle is one line, not a failed result
            cycle.bind(dict(zip(model.dae.u_names, (d.unit for d in model.dae.u))))
    out = Path(args.out or Path("results") / f"{model.name}_{cycle.name if cycle else 'free'}")
    sources = (recipe.model, cycle.source if cycle else "")
    with result_folder(out, "summary.json") as folder:  # --out checked and locked before solving
        print(f"dcsim run: model {model.source}, cycle {cycle.source if cycle else 'none'} -> {out}/")
        recipe.write(folder.path / "parameters.json")  # what this run is, before it runs (kept if it fails)
        try:
            sol = sim.solve(progress=TimeBar(model.name, enabled=not args.quiet))
        except Interrupted as exc:
            exc.note = f"{out}/ unchanged" + (f", partial result in {failed_path(out)}/" if exc.partial else "")
            if exc.partial is not None:
                write_run(exc.partial, folder.path, *sources, plots=False, status="interrupted",
                          error=f"interrupted by {exc.signal_name} at t = {exc.t} s")
            raise
        except SimulationError as exc:
            print(f"error: {exc}", file=sys.stderr)
            if exc.partial is not None:
                write_run(exc.partial, folder.path, *sources, plots=False, status="failed", error=str(exc))
                write_json(folder.path / "failure.json", {"error": str(exc),
                                                          "t_reached_s": float(exc.partial.t[-1])})
            dest = folder.finish("failed", str(exc))
            print(f"partial results{'' if exc.partial is None else f' up to t = {exc.partial.t[-1]:.4g} s'} "
                  f"written to {dest}/; {out}/ unchanged", file=sys.stderr)
            return 3
        try:
            summary = write_run(sol, folder.path, *sources)
        except Interrupted as exc:
            exc.t, exc.note = float(sol.t[-1]), f"while writing; {out}/ unchanged, partial files in {failed_path(out)}/"
            raise
        folder.commit()
    e = summary["energy_J"]
    print(sol.summary_text())
    if cavitation_line(summary["cavitation"]):
        print(cavitation_line(summary["cavitation"]))
    print(f"  shaft in {e['shaft_in'] / 1e3:.3f} kJ, actuator out {e['actuator_out'] / 1e3:.3f} kJ, "
          f"losses {e['losses']['total'] / 1e3:.3f} kJ, stored {e['stored'] / 1e3:.3f} kJ, "
          f"closure {e['closure_rel']:.2e}")
    for kind, value in e["losses"].items():
        if kind not in ("total", "by_component"):
            print(f"    loss {kind:14s} {value / 1e3:10.4f} kJ")
    print_quadrants(sol)
    print(f"wrote {out}/timeseries.csv, summary.json, parameters.json, "
          + ", ".join(Path(p).name for p in summary.get("plots", [])))
    return 0


def print_quadrants(sol):
    """For a single-actuator circuit of Fig. 1 (pump, cyl, cv_a, cv_b, acc): what each quadrant did."""
    needed = ("pump.eps", "cyl.F_hyd", "cv_a.Q", "cv_b.Q", "acc.Q")
    if not all(n in sol for n in needed):
        return
    from dcsim.studies.quadrants import quadrant_table, quadrant_text

    rows = quadrant_table(sol)
    if rows:
        print("operating quadrants (pump mode, check valve carrying (1 - alpha) A_K dx/dt, accumulator):")
        print(quadrant_text(rows))
