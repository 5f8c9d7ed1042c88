"""`dcsim fit KIND DATA --out FILE`: fit a loss model (pump map, friction, check valve) to measurements."""
from __future__ import annotations

from pathlib import Path

from dcsim.cli.common import check_file_target, parse_list


def register(sub):
    f = sub.add_parser("fit", help="fit a loss model to measurements: pump map (Eq. 1-2), friction (Eq. 3-5), "
                       "check valve (Fig. 6)")
    f.add_argument("kind", choices=["pump", "friction", "check-valve"])
    f.add_argument("data", help="measurement CSV (columns 'name [unit]')")
    f.add_argument("--out", required=True, help="fitted parameters YAML to write")
    f.add_argument("--plot", help="plot of data against fit (default: next to --out)")
    f.add_argument("--orders", help="pump only: polynomial orders q,r,s of displacement, speed, pressure")
    f.add_argument("--p-open", help="check valve only: fix the cracking pressure (e.g. '1.5 bar') instead of "
                   "fitting it")
    f.set_defaults(func=cmd_fit)


def cmd_fit(args) -> int:
    from dcsim.studies import fitting

    fn = {"pump": fitting.fit_pump_file, "friction": fitting.fit_friction_file,
          "check-valve": fitting.fit_check_valve_file}[args.kind]
    out = Path(args.out)
    plot = Path(args.plot) if args.plot else out.with_suffix(".png")
    kwargs = {}
    if args.orders and args.kind != "pump":
        raise ValueError("--orders applies to 'dcsim fit pump' only")
    if args.p_open is not None and args.kind != "check-valve":
        raise ValueError("--p-open applies to 'dcsim fit check-valve' only")
    if args.kind == "pump" and args.orders:
        kwargs["orders"] = tuple(parse_list(args.orders, "--orders", int, count=3))
        if min(kwargs["orders"]) < 0:
            raise ValueError(f"--orders {args.orders}: polynomial orders must be 0 or more")
    if args.kind == "check-valve" and args.p_open is not None:
        from dcsim.foundations.units import UnitError, to_si

        try:  # fixed, e.g. the spring setting of the data sheet
            kwargs["p_open"] = to_si(args.p_open, "Pa")
        except UnitError as exc:
            raise ValueError(f"--p-open {args.p_open}: {exc} (a pressure, e.g. '1.5 bar')") from None
    for option, path, ours in (("--out", out, lambda head: head.startswith(b"# Fitted by dcsim")),
                               ("--plot", plot, lambda head: b"Matplotlib" in head)):  # before fitting
        check_file_target(path, option, inputs=[args.data], ours=ours)
    report = fn(args.data, out, plot, **kwargs)
    print(fitting.format_report(report))
    print(f"wrote {out} and {plot}")
    return 0
