"""``stability-chart``: speed against one parameter, exact boundaries of the unstable regions."""
# PYTHON_ARGCOMPLETE_OK
from __future__ import annotations

import sys

from .common import (OneLineParser, add_model_arguments, add_progress_arguments, model_from_arguments,
                     progress_choice, run)
from .provenance import check_csv, provenance_lines, text_wanted, with_provenance

__all__ = ["PROG", "main"]

PROG = "stability-chart"


def _main(argv) -> int:
    p = OneLineParser(prog=PROG, description=(
        "Two-parameter stability chart: the unstable regions in the (parameter, speed) plane; "
        "one track: the curves Re s_k = 0 traced by continuation; several tracks: the exact bands "
        "of every slice, coloured by mode."))
    p.add_argument("--vary", required=True, metavar="NAME",
                   help="parameter to vary (thesis symbol, e.g. kb; several tracks e.g. rib_split, dr): "
                         + _vary_names())
    p.add_argument("--range", type=float, nargs=2, required=True, metavar=("LO", "HI"),
                   help="parameter range [unit of the parameter]")
    p.add_argument("--vmin", type=float, default=10.0, help="lowest speed [km/h] (default 10)")
    p.add_argument("--vmax", type=float, default=130.0, help="highest speed [km/h] (default 130)")
    p.add_argument("--kmax", type=int, default=15, help="highest spot number (default 15)")
    p.add_argument("--slices", type=int, default=13, help="seeding parameter slices (default 13)")
    add_model_arguments(p)
    p.add_argument("--out", default="stability-chart.png",
                   help="figure: .png, .svg or .pdf (default stability-chart.png)")
    p.add_argument("--json", metavar="FILE",
                   help="also write the curves as JSON (- for stdout, then no text)")
    p.add_argument("--csv", metavar="FILE.csv", help="also write the bands of every slice as CSV")
    add_progress_arguments(p)
    args = p.parse_args(argv)
    lo, hi = args.range
    # the slices' speed grid: 1 km/h, finer for a narrow speed range
    dv = min(1.0, (args.vmax - args.vmin) / 10) if args.vmax > args.vmin else 1.0
    model = model_from_arguments(args)
    from ..output import OutputSet, check_outputs
    check_outputs(args.out, args.json)
    check_csv(args.csv)
    from ..chart import stability_chart
    # the library checks --vary, --range, --slices and the sweep, and the work (--force: go on)
    ch = stability_chart(model, args.vary, (lo, hi), args.vmin, args.vmax, kmax=args.kmax,
                         slices=args.slices, dv=dv, progress=progress_choice(args), force=args.force)
    out = OutputSet()
    out.plot(ch, args.out)
    if args.json is not None:
        out.json(with_provenance(ch.to_dict(), args), args.json)
    if args.csv is not None:
        out.text(ch.bands_csv(), args.csv)
    out.commit()
    if text_wanted(args):
        print("\n".join(provenance_lines(args.sources)))
        print(f"{len(ch.curves)} boundary curve(s) for k = {sorted({c.k for c in ch.curves})}; "
              f"{sum(len(b) for b in ch.slice_bands)} band(s) at {len(ch.slices)} values of {args.vary}")
        print("\n".join(ch.closing_lines()))
        print("written: " + ", ".join(f for f in (args.out, args.json, args.csv) if f is not None))
    if ch.failed_slices:                # written, but a slice's map failed a check
        sys.stderr.write(f"{PROG}: warning: the map failed a check at {args.vary} = "
                         f"{', '.join(f'{x:g}' for x in ch.failed_slices)}\n")
        return 3
    if not ch.complete:                 # written, but not every boundary could be followed
        k, pv, v = ch.unresolved[0]
        sys.stderr.write(f"{PROG}: warning: the k = {k} wear-chain root could not be followed at "
                         f"{args.vary} = {pv:.6g}, {v:.6g} km/h ({len(ch.unresolved)} point(s), "
                         "listed in the JSON as 'unresolved'); the curves there may be incomplete\n")
        return 3
    return 0


def _vary_names() -> str:
    """The names --vary accepts, for --help (every numeric model parameter; MF coefficients)."""
    from ..parameters import MODEL_KEYS
    names = sorted({k for keys in MODEL_KEYS.values() for k in keys}, key=str.lower)
    return ("one of " + ", ".join(names) + ", patch_length, uniform_wear, or a Magic Formula "
            "coefficient (pCy1 ... pVy4, Fzn)")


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
