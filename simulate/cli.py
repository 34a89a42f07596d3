"""``wear-sim`` and ``wear-study``: thin commands over :func:`simulate` and :func:`parameter_study`."""
# PYTHON_ARGCOMPLETE_OK
from __future__ import annotations

import sys

from stability.cli.common import (OneLineParser, add_model_arguments, add_speed_argument,
                                  model_from_arguments, run)
from stability.cli.provenance import check_csv, provenance_lines, text_wanted, with_provenance

__all__ = ["add_initiation_arguments", "initiation_from_arguments", "sim_main", "study_main"]


def _add_run_arguments(p):
    add_speed_argument(p)
    p.add_argument("--duration", type=float, default=100.0, help="time [s] (default 100)")
    p.add_argument("--nonlinear", action="store_true",
                   help="the wear law itself: Veen eq. 3.7 (Magic Formula) or Sueoka C.1 "
                   "(wear_law=sueoka), not its linearisation")
    p.add_argument("--no-clip", action="store_true",
                   help="allow negative wear increments (the linear model becomes exactly linear)")
    add_initiation_arguments(p)
    p.add_argument("--samples-per-rev", type=int, default=4096,
                   help="samples per revolution, 16..1048576 (default 4096)")
    add_model_arguments(p)


def add_initiation_arguments(p) -> None:
    """Add the initiation flags (``wear-sim``, ``wear-study``, ``stability-report``).

    Parameters
    ----------
    p : argparse.ArgumentParser
        The command's parser.
    """
    p.add_argument("--init-source", choices=["tyre", "road"], default="tyre",
                   help="tyre: repeats every revolution; road: once (default tyre)")
    p.add_argument("--init-length", type=float, default=None,
                   help="step length [m] (default the model's: 0.01)")
    p.add_argument("--init-height", type=float, default=None,
                   help="step height [m] (default the model's: 0.001 for a tyre, micrometres for a "
                        "steel wheel, scaled to the contact's static deflection)")
    p.add_argument("--init-profile", metavar="FILE.csv",
                   help="height profile instead of the step: angle [deg], height [m] per row")
    p.add_argument("--init-track", type=int, default=None, metavar="I",
                   help="several tracks: put the initiation on track I only (default: on every track)")


def initiation_from_arguments(args):
    """The :class:`~simulate.simulator.Initiation` of the initiation flags (None: the model's own).

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of :func:`add_initiation_arguments`.

    Returns
    -------
    Initiation
        Length and height None where not given (the model's scale, :meth:`Initiation.for_model`).
    """
    from .simulator import Initiation, read_profile_csv
    profile = read_profile_csv(args.init_profile) if args.init_profile else None
    return Initiation(source=args.init_source, length=args.init_length, height=args.init_height,
                      profile=profile, track=args.init_track)





def _sim_main(argv) -> int:
    p = OneLineParser(prog="wear-sim", description="Simulate the wear feedback at one speed.")
    _add_run_arguments(p)
    p.add_argument("--out", default="wear-sim.png",
                   help="figure: .png, .svg or .pdf (default wear-sim.png)")
    p.add_argument("--json", metavar="FILE",
                   help="also write the results as JSON (- for stdout, then no text)")
    p.add_argument("--csv", metavar="FILE.csv",
                   help="also write the wear after the last revolution as CSV: angle [deg], wear [m] "
                        "per track (one track: the form --init-profile reads)")
    p.add_argument("--quiet", action="store_true", help="no text on stdout")
    args = p.parse_args(argv)
    from stability.output import OutputSet, check_outputs
    from .simulator import ContactLossError, simulate

    model = model_from_arguments(args)
    init = initiation_from_arguments(args)
    check_outputs(args.out, args.json)
    check_csv(args.csv)
    try:            # the library checks the run flags and the work (--force: go on)
        res = simulate(model, args.speed, args.duration, nonlinear=args.nonlinear,
                       clip=not args.no_clip, initiation=init, samples_per_rev=args.samples_per_rev,
                       force=args.force)
    except ContactLossError as exc:
        sys.stderr.write(f"wear-sim: error: {exc}; nothing written\n")
        return 3
    out = OutputSet()
    out.plot(res, args.out)
    if args.json is not None:
        out.json(with_provenance(res.to_dict(), args), args.json)
    if args.csv is not None:
        out.text(res.table_csv(), args.csv)
    out.commit()
    if text_wanted(args):
        print("\n".join(provenance_lines(args.sources)))
        import numpy as np
        uniform = ", ".join(f"{u:.4e}" for u in np.atleast_1d(res.uniform_wear_m))
        what = (f"uniform wear {uniform} m; material removed beyond it: mean"
                if res.sueoka else "mean wear")
        print(f"{'nonlinear' if args.nonlinear else 'linear'} {model.kind} model, {args.speed:g} km/h, "
              f"{res.duration_s:.2f} s ({res.revolutions} revolutions): {what} "
              f"{res.mean_wear_m:.4e} m, max {res.max_wear_m:.4e} m, {res.spots_text()}")
        if res.has_pattern and res.m == 1:
            from stability.errors import ParameterError
            try:                # a run too short to fit a rate has none (its JSON says null too)
                print(f"harmonic growth: {res.growth_estimate().method}")
            except ParameterError:
                pass
        print("written: " + ", ".join(f for f in (args.out, args.json, args.csv) if f is not None))
    return 0


def _study_main(argv) -> int:
    p = OneLineParser(prog="wear-study", description="Thesis chapter 5 parameter study.")
    p.add_argument("--vary", required=True, metavar="NAME",
                   help="parameter (thesis symbol) or run setting: " + _study_names())
    g = p.add_mutually_exclusive_group()
    g.add_argument("--factors", type=float, nargs="+",
                   help="multiples of the reference (default 0.8 1.0 1.2)")
    g.add_argument("--values", type=float, nargs="+", help="absolute values")
    _add_run_arguments(p)
    p.add_argument("--json", metavar="FILE",
                   help="also write the results as JSON (- for stdout, then no table)")
    p.add_argument("--quiet", action="store_true", help="no table on stdout")
    args = p.parse_args(argv)
    from stability.output import OutputSet, check_outputs
    from .simulator import ContactLossError
    from .study import parameter_study

    model = model_from_arguments(args)
    init = initiation_from_arguments(args)
    check_outputs(json_path=args.json)
    try:
        st = parameter_study(model, args.vary, factors=args.factors, values=args.values,
                             speed=args.speed, duration=args.duration, initiation=init,
                             nonlinear=args.nonlinear, clip=not args.no_clip,
                             samples_per_rev=args.samples_per_rev, force=args.force)
    except ContactLossError as exc:
        sys.stderr.write(f"wear-study: error: {exc}; nothing written\n")
        return 3
    if args.json is not None:
        out = OutputSet()
        out.json(with_provenance(st.to_dict(), args), args.json)
        out.commit()
    if text_wanted(args):
        print("\n".join(provenance_lines(args.sources)))
        print(st.table())
    return 0


def _study_names() -> str:
    """The names --vary accepts in a study, for --help."""
    from stability.parameters import MODEL_KEYS
    from .study import RUN_SETTINGS
    names = sorted({k for keys in MODEL_KEYS.values() for k in keys}, key=str.lower)
    return ("a model parameter (" + ", ".join(names) + ", a Magic Formula coefficient) or a run "
            "setting (" + ", ".join(RUN_SETTINGS) + ")")


def sim_main(argv: list[str] | None = None) -> int:
    """Console entry point of ``wear-sim``; see ``--help``.

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit status: 0 success, 2 bad input, 3 numerical trouble or contact loss.
    """
    return run(_sim_main, "wear-sim", argv)


def study_main(argv: list[str] | None = None) -> int:
    """Console entry point of ``wear-study``; see ``--help``.

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit status: 0 success, 2 bad input, 3 numerical trouble or contact loss.
    """
    return run(_study_main, "wear-study", argv)
