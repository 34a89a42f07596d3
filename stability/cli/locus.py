"""``stability-locus``: the encirclement locus and its winding count at one speed."""
# PYTHON_ARGCOMPLETE_OK
from __future__ import annotations

import sys

import numpy as np

from .common import OneLineParser, add_model_arguments, add_speed_argument, model_from_arguments, run
from .provenance import provenance_lines, text_wanted, with_provenance

__all__ = ["PROG", "build_parser", "main"]

PROG = "stability-locus"


def build_parser() -> OneLineParser:
    """The argument parser of ``stability-locus``.

    Returns
    -------
    OneLineParser
        Parser with --speed [km/h], the model flags, --omega-max [-] (Im s, spots per
        revolution), --out and --json.
    """
    p = OneLineParser(prog=PROG, description=(
        "det A(j*omega) as the thesis plots it, a normalised view in which every pass near the "
        "origin is visible, and the exact winding count (= roots with Re s > 0)."))
    add_speed_argument(p)
    add_model_arguments(p)
    p.add_argument("--omega-max", type=float, default=None,
                   help="half-height of the contour, a half-integer (default 10.5 tyre, 15.5 quarter car and "
                        "several tracks)")
    p.add_argument("--out", default="stability-locus.png",
                   help="figure: .png, .svg or .pdf (default stability-locus.png)")
    p.add_argument("--json", metavar="FILE",
                   help="also write the counts as JSON (- for stdout, then no text)")
    p.add_argument("--quiet", action="store_true", help="no text on stdout")
    return p


def _main(argv) -> int:
    args = build_parser().parse_args(argv)
    from ..locus import encirclement_locus
    from ..output import OutputSet, check_outputs

    model = model_from_arguments(args)
    check_outputs(args.out, args.json)
    # the library checks --speed and --omega-max and the work (--force: go on)
    loc = encirclement_locus(model, args.speed, omega_max=args.omega_max, force=args.force)
    out = OutputSet()
    out.plot(loc, args.out)
    if args.json is not None:
        out.json(with_provenance(loc.to_dict(), args), args.json)
    out.commit()
    if text_wanted(args):
        print("\n".join(provenance_lines(args.sources)))
        print(f"{model.kind} model '{model.name}' at {args.speed:g} km/h, contour |Im s| < "
              f"{loc.omega_max:g}: winding {loc.winding} -> rhp_total {loc.rhp_total} "
              f"(rhp_upper {loc.rhp_upper}, rhp_real {loc.rhp_real}); certified roots "
              f"{int(np.ravel(loc.roots.rhp_total)[0])}; python-control counts "
              f"{loc.control_count}; closest approach of g to 0: {loc.min_distance_to_origin:.3g}; "
              f"{loc.points} points" + (f"; indented {loc.indentation}" if loc.indented else ""))
        print("written: " + ", ".join(f for f in (args.out, args.json) if f is not None))
    if not loc.converged:
        why = loc.message.splitlines()[0] if loc.message else "not converged"
        sys.stderr.write(f"{PROG}: warning: {why}\n")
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
