"""``stability-chart``: speed against one parameter, exact boundaries of the unstable regions."""
from __future__ import annotations

import sys

from ..design import stability_chart
from ..output import check_outputs, write_plot, write_json
from .common import (OneLineParser, add_model_arguments, add_progress_arguments,
                     model_from_arguments, progress_choice, run)

PROG = "stability-chart"


def _main(argv) -> int:
    p = OneLineParser(prog=PROG, description=(
        "Two-parameter stability chart: the curves Re s_k = 0 in the (parameter, speed) plane, "
        "traced by continuation."))
    p.add_argument("--vary", required=True, help="parameter to vary (thesis symbol, e.g. kb)")
    p.add_argument("--range", type=float, nargs=2, required=True, metavar=("LO", "HI"),
                   help="parameter range [unit of the parameter]")
    p.add_argument("--vmin", type=float, default=10.0, help="lowest speed [km/h] (default 10)")
    p.add_argument("--vmax", type=float, default=130.0, help="highest speed [km/h] (default 130)")
    p.add_argument("--kmax", type=int, default=15, help="highest spot number (default 15)")
    p.add_argument("--slices", type=int, default=13, help="seeding parameter slices (default 13)")
    add_model_arguments(p)
    p.add_argument("--out", default="stability-chart.png", help="figure: .png, .svg or .pdf")
    p.add_argument("--json", metavar="FILE", help="curves as JSON (- for stdout)")
    add_progress_arguments(p)
    args = p.parse_args(argv)
    if args.slices < 2:
        raise ValueError(f"--slices {args.slices} is outside the allowed range >= 2")
    model = model_from_arguments(args)
    check_outputs(args.out, args.json)
    ch = stability_chart(model, args.vary, args.range, args.vmin, args.vmax, kmax=args.kmax,
                         slices=args.slices, progress=progress_choice(args))
    write_plot(ch, args.out)
    if args.json:
        write_json(ch.to_json(), args.json)
    else:
        print(f"{len(ch.curves)} boundary curve(s) for k = "
              f"{sorted({c.k for c in ch.curves})}; figure: {args.out}")
    return 0


def main(argv=None) -> int:
    return run(_main, PROG, argv)


if __name__ == "__main__":
    sys.exit(main())
