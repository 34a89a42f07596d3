"""``delay-roots``: all roots of a delay system in a rectangle, counted and certified.

Input (JSON; other keys ignored)::

    {"delays": [0, 1.0, ...], "matrices": [A_0, A_1, ...], "region": [re_min, re_max, im_min, im_max]}

``A_i[r][c]`` is the list of coefficients of entry (r, c) in ascending powers of s,
e.g. s + e^(-s): ``{"delays": [0, 1], "matrices": [[[[0, 1]]], [[[1]]]]}``.
Exit 0: complete and every root certified; 2: bad input (nothing written);
3: numerical trouble (count does not match, a root not certified: results written).
"""
from __future__ import annotations

import json
import sys

from ..delay import DelayProblem, delay_roots, estimate_work
from ..delay.problem import check_region
from ..errors import ParameterError, WorkBudgetError
from ..output import check_outputs, write_json, write_plot
from .common import OneLineParser, run

PROG = "delay-roots"


def build_parser() -> OneLineParser:
    """The argument parser of ``delay-roots``.

    Returns
    -------
    OneLineParser
        Parser with the problem file, --region (Re and Im bounds of s [1/time unit of
        the delays]), --json, --out and --force.
    """
    p = OneLineParser(prog=PROG, description=(
        "All zeros of det(sum_i A_i(s) e^(-tau_i s)) in a rectangle: argument-principle count, "
        "every root with a disc proven to hold exactly its multiplicity of zeros, retarded or "
        "neutral (chain asymptotes and stability verdict)."))
    p.add_argument("problem", metavar="PROBLEM.json",
                   help="delays, matrices (ascending coefficients), region")
    p.add_argument("--region", type=float, nargs=4, metavar=("RE_MIN", "RE_MAX", "IM_MIN", "IM_MAX"),
                   help="rectangle of the s-plane (overrides the file's 'region')")
    p.add_argument("--json", metavar="F", help="write the result as JSON (- for stdout)")
    p.add_argument("--out", metavar="F.png", help="figure of the rectangle, roots and asymptotes")
    p.add_argument("--force", action="store_true", help="go on even if the work estimate exceeds ~1 min")
    return p


def _load(path):
    try:
        with open(path) as fh:
            data = json.load(fh)
    except json.JSONDecodeError as exc:
        raise ParameterError(f"{path}: not valid JSON ({exc.msg}, line {exc.lineno})") from None
    return data


def _main(argv) -> int:
    args = build_parser().parse_args(argv)
    data = _load(args.problem)
    problem = DelayProblem.from_json(data)
    region = args.region
    if region is None:
        region = data.get("region") if isinstance(data, dict) else None
    if region is None:
        raise ParameterError("no region: give --region RE_MIN RE_MAX IM_MIN IM_MAX or a 'region' key")
    region = check_region(region)
    check_outputs(args.out, args.json)
    est = estimate_work(problem, region)
    if est["seconds"] > 60 and not args.force:
        raise WorkBudgetError(f"about {est['roots']:.0f} roots, {est['points']:.2g} evaluations "
                              f"(~{est['seconds']:.0f} s) expected; use --force to go on")
    res = delay_roots(problem, region, force=True)
    if args.json:
        write_json(res.to_json(), args.json)
    if args.out:
        write_plot(res, args.out)
    if args.json != "-":
        print(res.summary())
        for z, m, c, sg in zip(res.roots, res.multiplicities, res.certified, res.sign):
            print(f"  {z.real:+.15g} {z.imag:+.15g}j  multiplicity {m}  "
                  f"{'certified' if c else 'NOT certified'}  "
                  f"sign {'+' if sg > 0 else '-' if sg < 0 else '0?'}")
    for note in res.notes:
        sys.stderr.write(f"{PROG}: note: {note}\n")
    if not res.complete or not res.certified.all():
        what = (res.failures[0]["message"] + f" (rectangle {res.failures[0]['rectangle']})"
                if res.failures else f"{int((~res.certified).sum())} roots not certified")
        sys.stderr.write(f"{PROG}: numerical failure: count {res.count}, found {res.found}: {what}\n")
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
