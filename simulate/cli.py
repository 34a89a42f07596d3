"""``wear-sim`` and ``wear-study``: thin commands over :func:`simulate` and :func:`parameter_study`."""
from __future__ import annotations

import sys
from typing import TYPE_CHECKING

from stability.cli.common import (COST_PER_REVOLUTION_S, COST_PER_SAMPLE_S, OneLineParser,
                                  add_model_arguments, check_speed, check_work,
                                  model_from_arguments, run)
from stability.cli.provenance import provenance_lines, text_wanted, with_provenance

if TYPE_CHECKING:
    from stability.models import QuarterCarModel, TyreModel

#: Harmonics each revolution records (simulate's default kmax) and their bytes.
BYTES_PER_REVOLUTION = (30 + 1) * 16 + 2 * 8


def _add_run_arguments(p):
    p.add_argument("--speed", type=float, default=112.0, help="speed [km/h] (default 112)")
    p.add_argument("--duration", type=float, default=100.0, help="time [s] (default 100)")
    p.add_argument("--nonlinear", action="store_true",
                   help="the wear law itself: Veen eq. 3.7 (Magic Formula) or Sueoka C.1 "
                   "(wear_law=sueoka), not its linearisation")
    p.add_argument("--no-clip", action="store_true",
                   help="allow negative wear increments (the linear model becomes exactly linear)")
    p.add_argument("--init-source", choices=["tyre", "road"], default="tyre",
                   help="tyre: repeats every revolution; road: once (default tyre)")
    p.add_argument("--init-length", type=float, default=0.01, help="step length [m] (default 0.01)")
    p.add_argument("--init-height", type=float, default=0.001, help="step height [m] (default 0.001)")
    p.add_argument("--init-profile", metavar="FILE.csv",
                   help="height profile instead of the step: angle [deg], height [m] per row")
    p.add_argument("--init-track", type=int, default=None, metavar="I",
                   help="several tracks: put the initiation on track I only (default: on every track)")
    p.add_argument("--samples-per-rev", type=int, default=4096,
                   help="samples per revolution, 16..1048576 (default 4096)")
    add_model_arguments(p)


def _check_run_flags(args) -> None:
    """Range checks of the run flags, each message naming its flag."""
    import math
    from stability.errors import ParameterError
    from .simulator import SAMPLES_RANGE

    check_speed("--speed", args.speed)
    if not (math.isfinite(args.duration) and args.duration > 0):
        raise ParameterError(f"--duration {args.duration:g} s is outside the allowed range: "
                             "a finite duration > 0")
    lo, hi = SAMPLES_RANGE
    if not lo <= args.samples_per_rev <= hi:
        raise ParameterError(f"--samples-per-rev {args.samples_per_rev} is outside the allowed "
                             f"range {lo}..{hi}")
    for flag, v in (("--init-length", args.init_length), ("--init-height", args.init_height)):
        if not math.isfinite(v):
            raise ParameterError(f"{flag} {v:g} m must be a finite number")
    if args.init_length < 0:
        raise ParameterError(f"--init-length {args.init_length:g} m is outside the allowed range >= 0")


def _initiation(args):
    from .simulator import Initiation, read_profile_csv
    profile = read_profile_csv(args.init_profile) if args.init_profile else None
    return Initiation(source=args.init_source, length=args.init_length, height=args.init_height,
                      profile=profile, track=args.init_track)


def simulation_cost(model: TyreModel | QuarterCarModel, speed: float, duration: float,
                    samples_per_rev: int) -> tuple[float, float, int]:
    """Estimated time, memory and revolutions of one simulation (for the work budget).

    Parameters
    ----------
    model : TyreModel or QuarterCarModel
        The model (gives the revolution time).
    speed : float
        Forward speed [km/h].
    duration : float
        Time [s].
    samples_per_rev : int
        Samples per revolution [-].

    Returns
    -------
    seconds : float
        Estimated run time [s] (``COST_PER_SAMPLE_S``, ``COST_PER_REVOLUTION_S``).
    memory : float
        Estimated memory [bytes].
    revolutions : int
        Revolutions simulated [-].
    """
    from .simulator import revolutions_for
    revs = revolutions_for(model, speed, duration)
    seconds = revs * (samples_per_rev * COST_PER_SAMPLE_S + COST_PER_REVOLUTION_S)
    memory = revs * BYTES_PER_REVOLUTION + 8 * 8 * samples_per_rev
    return seconds, memory, revs


def _sim_main(argv) -> int:
    p = OneLineParser(prog="wear-sim", description="Simulate the wear feedback at one speed.")
    _add_run_arguments(p)
    p.add_argument("--out", default="wear-sim.png",
                   help="figure: .png, .svg or .pdf (default wear-sim.png)")
    p.add_argument("--json", metavar="FILE",
                   help="also write the results as JSON (- for stdout, then no text)")
    p.add_argument("--quiet", action="store_true", help="no text on stdout")
    args = p.parse_args(argv)
    _check_run_flags(args)
    from stability.output import OutputSet, check_outputs
    from .simulator import ContactLossError, simulate

    model = model_from_arguments(args)
    init = _initiation(args)
    check_outputs(args.out, args.json)
    seconds, memory, revs = simulation_cost(model, args.speed, args.duration, args.samples_per_rev)
    check_work(seconds, f"--duration {args.duration:g} at --speed {args.speed:g} with "
               f"--samples-per-rev {args.samples_per_rev}",
               f"{revs:.3g} revolutions x {args.samples_per_rev} samples", args.force, memory)
    try:
        res = simulate(model, args.speed, args.duration, nonlinear=args.nonlinear,
                       clip=not args.no_clip, initiation=init, samples_per_rev=args.samples_per_rev)
    except ContactLossError as exc:
        sys.stderr.write(f"wear-sim: error: {exc}; nothing written\n")
        return 3
    out = OutputSet()
    out.plot(res, args.out)
    if args.json is not None:
        out.json(with_provenance(res.to_json(), args), args.json)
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
        if res.has_pattern and res.revolutions >= 4 and res.m == 1:
            print(f"harmonic growth: {res.growth_estimate().method}")
        print("written: " + ", ".join(f for f in (args.out, args.json) if f is not None))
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
    _check_run_flags(args)
    import math
    from stability.errors import ParameterError
    from stability.output import OutputSet, check_outputs
    from .simulator import ContactLossError
    from .study import RUN_SETTINGS, parameter_study

    model = model_from_arguments(args)
    init = _initiation(args)
    check_outputs(json_path=args.json)
    numbers = args.factors if args.factors is not None else args.values
    flag = "--factors" if args.factors is not None else "--values"
    for v in numbers or []:
        if not math.isfinite(v):
            raise ParameterError(f"{flag} {v:g} must be a finite number")
    # the work: one run per value (and the reference), each as long as its settings say
    if args.vary in RUN_SETTINGS and args.vary in ("speed", "duration"):
        ref = args.speed if args.vary == "speed" else args.duration
        vals = [ref * f for f in (args.factors or [0.8, 1.0, 1.2])] if args.values is None \
            else list(args.values)
        runs = [(v, args.duration) if args.vary == "speed" else (args.speed, v) for v in vals]
        runs.append((args.speed, args.duration))
    else:
        runs = [(args.speed, args.duration)] * (len(numbers or [0.8, 1.0, 1.2]) + 1)
    seconds = memory = 0.0
    for speed, duration in runs:
        if args.vary == "speed":
            check_speed("--values/--factors: speed", speed)
        if not (math.isfinite(duration) and duration > 0):
            raise ParameterError(f"{flag}: duration {duration:g} s is outside the allowed range > 0")
        t, m, _ = simulation_cost(model, speed, duration, args.samples_per_rev)
        seconds += t
        memory = max(memory, m)
    check_work(seconds, f"--duration {args.duration:g} with {len(runs)} runs of "
               f"--samples-per-rev {args.samples_per_rev}", f"{len(runs)} simulations",
               args.force, memory)
    try:
        st = parameter_study(model, args.vary, factors=args.factors, values=args.values,
                             speed=args.speed, duration=args.duration, initiation=init,
                             nonlinear=args.nonlinear, clip=not args.no_clip,
                             samples_per_rev=args.samples_per_rev)
    except ContactLossError as exc:
        sys.stderr.write(f"wear-study: error: {exc}; nothing written\n")
        return 3
    if args.json is not None:
        out = OutputSet()
        out.json(with_provenance(st.to_json(), args), args.json)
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
