"""`dcsim fmu MODEL --out FILE.fmu [--check CYCLE]`: export the model as an FMI 3.0 Model Exchange FMU."""
from __future__ import annotations

from dcsim.cli.common import apply_sets, parse_sets, positive_float


def register(sub):
    f = sub.add_parser("fmu", help="export a model as an FMI 3.0 Model Exchange FMU; --check it with fmpy against IDAS")
    f.add_argument("model", help="model YAML file")
    f.add_argument("--out", required=True, help="the FMU to write (FILE.fmu)")
    f.add_argument("--system", help="variant of a machine file: dc or ls (models/excavator.yaml)")
    f.add_argument("--outputs", nargs="+", metavar="NAME", help="variables the FMU outputs (default: pressures, "
                   "positions and velocities among the states, shaft and rod powers)")
    f.add_argument("--set", action="append", metavar="COMP.PARAM=VALUE", help="override a parameter before export")
    f.add_argument("--cycle", help="cycle whose inputs at t = 0 give the steady start (default: --check's cycle, "
                   "else the model's run.cycle)")
    f.add_argument("--check", metavar="CYCLE", help="simulate the FMU with fmpy on this cycle and compare with IDAS")
    f.add_argument("--t-end", type=positive_float("--t-end", "2 (seconds)"),
                   help="--check: only the first seconds of the cycle")
    f.add_argument("--tol", type=positive_float("--tol", "0.1 (%)"), default=0.1,
                   help="--check: largest deviation allowed, %% of each output's "
                   "range (default 0.1)")
    f.add_argument("--rtol", type=positive_float("--rtol", below=1), default=1e-6,
                   help="--check: relative tolerance of both integrators (CVode "
                   "for the FMU, IDAS for dcsim; absolute: rtol x each state's nominal value; default 1e-6)")
    f.add_argument("-O", dest="optimize", default="0", choices=["0", "1", "2"], help="C optimisation level "
                   "(default 0: fastest compile)")
    f.set_defaults(func=cmd_fmu)


def cmd_fmu(args) -> int:
    from dcsim.api import Model
    from dcsim.simulation import Simulation, model_of
    from dcsim.studies.fmu.check import check_fmu
    from dcsim.studies.fmu.export import export_fmu

    sim = Simulation(Model.load(args.model, system=args.system))
    apply_sets(sim.parameters, parse_sets(args.set))
    model = model_of(sim)
    exported = export_fmu(model, args.out, args.outputs, args.cycle or args.check, optimize=f"-O{args.optimize}")
    lay = exported.layout
    print(f"wrote {exported.path}: FMI 3.0 Model Exchange, {len(lay.states)} states, {len(lay.inputs)} inputs "
          f"({', '.join(lay.inputs)}), {len(lay.parameters)} tunable parameters, {len(lay.outputs)} outputs "
          f"({exported.wall_s:.1f} s)")
    if not args.check:
        return 0
    result = check_fmu(exported.path, model, lay, args.check, t_end=args.t_end, tol_pct=args.tol,
                        rtol=args.rtol)
    print("\n".join(result.lines()))
    return 0 if result.passed else 1
