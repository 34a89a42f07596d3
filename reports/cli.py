"""``stability-report``: the PDF report (a thin layer over :func:`reports.build_report`)."""
from __future__ import annotations

import argparse
import sys

from stability.cli.common import (OneLineParser, add_model_arguments, add_progress_arguments,
                                  model_from_arguments, progress_choice, run)
from stability.parameters import ParameterError
from .pdf import build_report

PROG = "stability-report"


def _main(argv) -> int:
    p = OneLineParser(prog=PROG, description="Write the PDF stability report.")
    p.add_argument("--vmin", type=float, default=10.0, help="lowest speed [km/h] (default 10)")
    p.add_argument("--vmax", type=float, default=130.0, help="highest speed [km/h] (default 130)")
    p.add_argument("--dv", type=float, default=0.1, help="map grid step [km/h] (default 0.1)")
    p.add_argument("--kmax", type=int, default=15, help="highest spot number (default 15)")
    p.add_argument("--speeds", type=float, nargs="+", default=[112.0],
                   help="speeds [km/h] for the detail and cross-check pages (default 112)")
    p.add_argument("--study", action="store_true", help="add the chapter-5 parameter study")
    add_model_arguments(p)
    # 'both' is a report-only choice
    for a in p._actions:
        if a.dest == "model":
            a.choices = ["tyre", "quarter-car", "both"]
    p.add_argument("--out", default="report.pdf", help="report file (.pdf)")
    add_progress_arguments(p)
    args = p.parse_args(argv)
    if args.model == "both":
        if args.params or args.preset:
            raise ParameterError("--model both uses the thesis sets; drop --params/--preset")
        models = []
        for kind in ("tyre", "quarter-car"):
            models.append(model_from_arguments(argparse.Namespace(**{**vars(args), "model": kind})))
    else:
        models = [model_from_arguments(args)]
    build_report(models, args.out, args.vmin, args.vmax, speeds=args.speeds, study=args.study,
                 dv=args.dv, kmax=args.kmax, progress=progress_choice(args))
    print(f"report: {args.out}")
    return 0


def main(argv=None) -> int:
    return run(_main, PROG, argv)


if __name__ == "__main__":
    sys.exit(main())
