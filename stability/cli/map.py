"""``stability-map``: the velocity sweep, the unstable bands and Sueoka's chart."""
# PYTHON_ARGCOMPLETE_OK
from __future__ import annotations

import sys

import numpy as np

from .common import (OneLineParser, add_model_arguments, add_progress_arguments, model_from_arguments,
                     progress_choice, run)
from .provenance import check_csv, provenance_lines, text_wanted, with_provenance

__all__ = ["PROG", "build_parser", "main"]

PROG = "stability-map"


def build_parser() -> OneLineParser:
    """The argument parser of ``stability-map``.

    Returns
    -------
    OneLineParser
        Parser with --vmin, --vmax, --dv [km/h], --kmax [-], the model flags, --out,
        --json and the progress flags.
    """
    p = OneLineParser(prog=PROG, description=(
        "Sweep the speed, find the certified characteristic roots and the exact speed bands "
        "in which a k-spot polygonal wear pattern grows; draw Sueoka's chart."))
    p.add_argument("--vmin", type=float, default=10.0, help="lowest speed [km/h] (default 10)")
    p.add_argument("--vmax", type=float, default=130.0, help="highest speed [km/h] (default 130)")
    p.add_argument("--dv", type=float, default=0.1, help="grid step [km/h] (default 0.1)")
    p.add_argument("--kmax", type=int, default=15, help="highest spot number (default 15)")
    add_model_arguments(p)
    p.add_argument("--out", default="stability-map.png",
                   help="chart file: .png, .svg or .pdf (default stability-map.png)")
    p.add_argument("--json", metavar="FILE",
                   help="also write the results as JSON (- for stdout, then no table)")
    p.add_argument("--csv", metavar="FILE.csv", help="also write the band table as CSV")
    add_progress_arguments(p)
    return p


def _main(argv) -> int:
    args = build_parser().parse_args(argv)
    from ..output import OutputSet, check_outputs
    from ..sweep import stability_map

    model = model_from_arguments(args)
    check_outputs(args.out, args.json)
    check_csv(args.csv)
    # the library checks the flags' values and refuses work above its budget (--force: go on)
    result = stability_map(model, args.vmin, args.vmax, dv=args.dv, kmax=args.kmax,
                           progress=progress_choice(args), force=args.force)
    out = OutputSet()
    out.plot(result, args.out)
    if args.json is not None:
        out.json(with_provenance(result.to_dict(), args), args.json)
    if args.csv is not None:
        out.text(result.bands_csv(), args.csv)
    out.commit()
    if text_wanted(args):
        print("\n".join(provenance_lines(args.sources)))
        each = lambda x, fmt: ", ".join(format(float(v), fmt) for v in np.ravel(x))   # track 1 first
        wear = (f"{model.m} track(s), r = {each(model.radii, 'g')} m, Cwear = {each(model.cwear, '.6g')}, "
                f"kappa = {each(model.kappa, '.4g')} m/N")
        print(f"{model.kind} model '{model.name}', {wear}, "
              f"{result.velocities.size} speeds {args.vmin:g}..{args.vmax:g} km/h, "
              f"k = 1..{args.kmax}")
        print(result.bands_table())
        print("written: " + ", ".join(f for f in (args.out, args.json, args.csv) if f is not None))
    if not result.converged:
        sys.stderr.write(f"{PROG}: warning: {len(result.failed_velocities)} speed(s) failed a check "
                         f"(convergence, completeness or bands against counts), {result.uncertified} "
                         "root(s) uncertified (see failed_velocities/failures in --json)\n")
        return 3
    return 0


def main(argv: list[str] | None = None) -> int:
    """Console entry point; see the module docstring and ``--help``.

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit status: 0 success, 2 bad input, 3 numerical trouble (see
        :func:`stability.cli.common.run`).
    """
    return run(_main, PROG, argv)


if __name__ == "__main__":
    sys.exit(main())
