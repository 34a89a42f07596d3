"""``stability-report``: the PDF report (a thin layer over :func:`reports.build_report`)."""
# PYTHON_ARGCOMPLETE_OK
from __future__ import annotations

# the commands' signal rules first (stability.cli.common loads only the standard library)
from stability.cli.common import (OneLineParser, add_model_arguments, add_progress_arguments,
                                  model_from_arguments, progress_choice, run)
from stability.cli.provenance import provenance_lines
import argparse
import sys

__all__ = ["PROG", "main"]

PROG = "stability-report"


def _main(argv) -> int:
    from stability.parameters import DETAIL_SPEED
    p = OneLineParser(prog=PROG, description="Write the PDF stability report.")
    p.add_argument("--vmin", type=float, default=10.0, help="lowest speed [km/h] (default 10)")
    p.add_argument("--vmax", type=float, default=130.0, help="highest speed [km/h] (default 130)")
    p.add_argument("--dv", type=float, default=0.1, help="map grid step [km/h] (default 0.1)")
    p.add_argument("--kmax", type=int, default=15, help="highest spot number (default 15)")
    p.add_argument("--speeds", type=float, nargs="+", default=None,
                   help="speeds [km/h] for the detail and cross-check pages (default: where the "
                        f"map's fastest band peaks, {DETAIL_SPEED:g} when none grows; tracks with "
                        "unequal radii: none)")
    p.add_argument("--study", action="store_true",
                   help="add the parameter study (thesis chapter 5; several tracks: the map's bands)")
    from simulate.cli import add_initiation_arguments
    add_initiation_arguments(p)
    add_model_arguments(p)
    # 'both' is a report-only choice
    for a in p._actions:
        if a.dest == "model":
            a.choices = ["tyre", "quarter-car", "both"]
    p.add_argument("--out", default="report.pdf", help="report file (.pdf) (default report.pdf)")
    add_progress_arguments(p)
    args = p.parse_args(argv)
    from stability.errors import ParameterError
    from stability.output import check_output_path

    if args.model == "both":
        if args.params or args.preset:
            raise ParameterError("--model both uses the thesis sets; drop --params/--preset")
        models, provenance = [], []
        for kind in ("tyre", "quarter-car"):
            ns = argparse.Namespace(**{**vars(args), "model": kind})
            models.append(model_from_arguments(ns))
            provenance.append(provenance_lines(ns.sources))
    else:
        models = [model_from_arguments(args)]
        provenance = [provenance_lines(args.sources)]
    check_output_path(args.out, (".pdf",), "--out")
    from simulate.cli import initiation_from_arguments
    from simulate.simulator import ContactLossError
    from .pdf import PEAK, build_report
    init = initiation_from_arguments(args)
    try:
        build_report(models, args.out, args.vmin, args.vmax, study=args.study,
                     speeds=PEAK if args.speeds is None else args.speeds,   # PEAK: each model's fastest band
                     dv=args.dv, kmax=args.kmax, progress=progress_choice(args),
                     provenance=provenance, force=args.force,
                     initiation=init)                             # the library checks the work
    except ContactLossError as exc:
        sys.stderr.write(f"{PROG}: error: a simulation of the report lost contact: {exc}; "
                         "nothing written\n")
        return 3
    if not args.quiet:
        for lines in provenance:
            print("\n".join(lines))
        print(f"written: {args.out}")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Console entry point of ``stability-report``; see ``--help``.

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit status: 0 success, 2 bad input, 3 numerical trouble or contact loss.
    """
    return run(_main, PROG, argv)


if __name__ == "__main__":
    sys.exit(main())
