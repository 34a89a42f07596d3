"""``wear-sim`` and ``wear-study``: thin commands over :func:`simulate` and :func:`parameter_study`."""
from __future__ import annotations

import sys

from stability.cli.common import OneLineParser, add_model_arguments, model_from_arguments, run
from stability.output import check_outputs, write_plot, write_json
from .simulator import ContactLossError, Initiation, read_profile_csv, simulate
from .study import parameter_study


def _add_run_arguments(p):
    p.add_argument("--speed", type=float, default=112.0, help="speed [km/h] (default 112)")
    p.add_argument("--duration", type=float, default=100.0, help="time [s] (default 100)")
    p.add_argument("--nonlinear", action="store_true", help="Magic Formula wear law (eq. 3.7)")
    p.add_argument("--no-clip", action="store_true",
                   help="allow negative wear increments (the linear model becomes exactly linear)")
    p.add_argument("--init-source", choices=["tyre", "road"], default="tyre",
                   help="tyre: repeats every revolution; road: once (default tyre)")
    p.add_argument("--init-length", type=float, default=0.01, help="step length [m] (default 0.01)")
    p.add_argument("--init-height", type=float, default=0.001, help="step height [m] (default 0.001)")
    p.add_argument("--init-profile", metavar="FILE.csv",
                   help="height profile instead of the step: angle [deg], height [m] per row")
    p.add_argument("--samples-per-rev", type=int, default=4096, help="samples per revolution (default 4096)")
    add_model_arguments(p)


def _initiation(args):
    profile = read_profile_csv(args.init_profile) if args.init_profile else None
    return Initiation(source=args.init_source, length=args.init_length, height=args.init_height,
                      profile=profile)


def _sim_main(argv) -> int:
    p = OneLineParser(prog="wear-sim", description="Simulate the wear feedback at one speed.")
    _add_run_arguments(p)
    p.add_argument("--out", default="wear-sim.png", help="figure: .png, .svg or .pdf")
    p.add_argument("--json", metavar="FILE", help="results as JSON (- for stdout)")
    args = p.parse_args(argv)
    model = model_from_arguments(args)
    init = _initiation(args)
    check_outputs(args.out, args.json)
    try:
        res = simulate(model, args.speed, args.duration, nonlinear=args.nonlinear,
                       clip=not args.no_clip, initiation=init, samples_per_rev=args.samples_per_rev)
    except ContactLossError as exc:
        sys.stderr.write(f"wear-sim: error: {exc}\n")
        return 3
    write_plot(res, args.out)
    if args.json:
        write_json(res.to_json(), args.json)
    else:
        print(f"{'nonlinear' if args.nonlinear else 'linear'} {model.kind} model, {args.speed:g} km/h, "
              f"{res.duration_s:.2f} s ({res.revolutions} revolutions): mean wear "
              f"{res.mean_wear_m:.4e} m, max {res.max_wear_m:.4e} m, dominant harmonic {res.spots} spots")
        print(f"figure: {args.out}")
    return 0


def _study_main(argv) -> int:
    p = OneLineParser(prog="wear-study", description="Thesis chapter 5 parameter study.")
    p.add_argument("--vary", required=True, help="parameter (thesis symbol) or run setting")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--factors", type=float, nargs="+", help="multiples of the reference (default 0.8 1.0 1.2)")
    g.add_argument("--values", type=float, nargs="+", help="absolute values")
    _add_run_arguments(p)
    p.add_argument("--json", metavar="FILE", help="results as JSON (- for stdout)")
    args = p.parse_args(argv)
    model = model_from_arguments(args)
    init = _initiation(args)
    check_outputs(json_path=args.json)
    try:
        st = parameter_study(model, args.vary, factors=args.factors, values=args.values,
                             speed=args.speed, duration=args.duration, initiation=init,
                             nonlinear=args.nonlinear, clip=not args.no_clip,
                             samples_per_rev=args.samples_per_rev)
    except ContactLossError as exc:
        sys.stderr.write(f"wear-study: error: {exc}\n")
        return 3
    if args.json:
        write_json(st.to_json(), args.json)
    else:
        print(st.table())
    return 0


def sim_main(argv=None) -> int:
    return run(_sim_main, "wear-sim", argv)


def study_main(argv=None) -> int:
    return run(_study_main, "wear-study", argv)
