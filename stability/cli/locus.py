"""``stability-locus``: the encirclement locus and its winding count at one speed."""
from __future__ import annotations

import sys

from ..locus import encirclement_locus
from ..output import check_outputs, write_plot, write_json
from .common import OneLineParser, add_model_arguments, model_from_arguments, run

PROG = "stability-locus"


def build_parser() -> OneLineParser:
    p = OneLineParser(prog=PROG, description=(
        "det A(j*omega) as the thesis plots it, a normalised view in which every pass near the "
        "origin is visible, and the exact winding count (= roots with Re s > 0)."))
    p.add_argument("--speed", type=float, required=True, help="speed [km/h]")
    add_model_arguments(p)
    p.add_argument("--omega-max", type=float, default=None,
                   help="half-height of the contour, a half-integer (default 10.5 tyre, 15.5 quarter car)")
    p.add_argument("--out", default="stability-locus.png", help="figure: .png, .svg or .pdf")
    p.add_argument("--json", metavar="FILE", help="write the counts as JSON (- for stdout)")
    return p


def _main(argv) -> int:
    args = build_parser().parse_args(argv)
    if not args.speed > 0:
        raise ValueError(f"--speed {args.speed:g} km/h is outside the allowed range: speed > 0")
    model = model_from_arguments(args)
    check_outputs(args.out, args.json)
    loc = encirclement_locus(model, args.speed, omega_max=args.omega_max)
    write_plot(loc, args.out)
    if args.json:
        write_json(loc.to_json(), args.json)
    else:
        print(f"{model.kind} model '{model.name}' at {args.speed:g} km/h, contour |Im s| < "
              f"{loc.omega_max:g}: winding {loc.winding} -> rhp_total {loc.rhp_total} "
              f"(rhp_upper {loc.rhp_upper}, rhp_real {loc.rhp_real}); python-control counts "
              f"{loc.control_count}; closest approach of g to 0: {loc.min_distance_to_origin:.3g}; "
              f"{loc.points} points" + ("; indented around s = 0" if loc.indented else ""))
        print(f"figure: {args.out}")
    if not loc.converged:
        sys.stderr.write(f"{PROG}: warning: {loc.message}\n")
        return 3
    return 0


def main(argv=None) -> int:
    return run(_main, PROG, argv)


if __name__ == "__main__":
    sys.exit(main())
