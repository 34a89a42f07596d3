"""``delay-roots``: all roots of a delay system in a rectangle, counted and certified.

Input (JSON; other keys ignored)::

    {"delays": [0, 1.0, ...], "matrices": [A_0, A_1, ...], "region": [re_min, re_max, im_min, im_max]}

``A_i[r][c]`` is the list of coefficients of entry (r, c) in ascending powers of s,
e.g. s + e^(-s): ``{"delays": [0, 1], "matrices": [[[[0, 1]]], [[[1]]]]}``.
Exit 0: complete and every root certified; 2: bad input (nothing written);
3: numerical trouble (count does not match, a root not certified: results written).
"""
# PYTHON_ARGCOMPLETE_OK
from __future__ import annotations

import os
import sys

from .common import OneLineParser, run

__all__ = ["PROG", "MAX_INPUT_BYTES", "build_parser", "main"]

PROG = "delay-roots"
#: Largest problem file read [bytes] (a problem of the largest size and degree is ~10 MB).
MAX_INPUT_BYTES = 64_000_000


def build_parser() -> OneLineParser:
    """The argument parser of ``delay-roots``.

    Returns
    -------
    OneLineParser
        Parser with the problem file, --region (Re and Im bounds of s [1/time unit of
        the delays]), --json, --out, --csv and --force.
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
    p.add_argument("--csv", metavar="F.csv", help="write the roots as CSV (re, im, multiplicity, "
                   "certified, radius, sign, on_boundary, certificate)")
    p.add_argument("--force", action="store_true", help="go on even if the work estimate exceeds ~1 min")
    return p


def _load(path: str):
    """The parsed problem file; every unusable file is a ParameterError (one line, exit 2).

    A file that is not a regular file (a FIFO, a device, a folder) is refused before it
    is opened, so reading never blocks.
    """
    import json
    import stat

    from ..errors import ParameterError

    try:
        st = os.stat(path)
    except OSError as exc:
        raise ParameterError(f"{path}: cannot read the problem file ({exc.strerror})") from None
    if not stat.S_ISREG(st.st_mode):
        raise ParameterError(f"{path}: the problem must be a regular file (not a folder, FIFO "
                             "or device)")
    if st.st_size > MAX_INPUT_BYTES:
        raise ParameterError(f"{path}: {st.st_size} bytes is above the allowed size "
                             f"{MAX_INPUT_BYTES} bytes of a problem file")
    try:
        with open(path, encoding="utf-8-sig") as fh:
            from ..delay.problem import json_object          # a key given twice is refused
            return json.load(fh, object_pairs_hook=json_object)
    except json.JSONDecodeError as exc:
        raise ParameterError(f"{path}: not valid JSON ({exc.msg}, line {exc.lineno})") from None
    except UnicodeDecodeError:
        raise ParameterError(f"{path}: not a UTF-8 text file") from None
    except RecursionError:
        raise ParameterError(f"{path}: JSON nested too deeply for a problem file (delays, "
                             "matrices of rows of coefficient lists)") from None


def _main(argv) -> int:
    args = build_parser().parse_args(argv)
    from ..errors import ParameterError, WorkBudgetError
    data = _load(args.problem)

    from ..delay import DelayProblem, delay_roots
    from ..delay.problem import check_region
    from ..output import OutputSet, check_outputs

    problem = DelayProblem.from_dict(data)
    region = args.region
    if region is None:
        region = data.get("region") if isinstance(data, dict) else None
    if region is None:
        raise ParameterError("no region: give --region RE_MIN RE_MAX IM_MIN IM_MAX or a 'region' key")
    region = check_region(region)
    check_outputs(args.out, args.json)
    from .provenance import check_csv
    check_csv(args.csv)
    try:
        res = delay_roots(problem, region, force=args.force)     # refuses work above the budget
    except WorkBudgetError as exc:
        if args.region is not None:
            raise
        # the region is the file's, not the --region flag's
        raise WorkBudgetError(str(exc).replace("region = ", "the file's region ", 1),
                              seconds=exc.seconds, memory_bytes=exc.memory_bytes) from None
    out = OutputSet()
    if args.out:
        out.plot(res, args.out)
    if args.json:
        out.json(res.to_dict(), args.json)
    if args.csv:
        out.text(res.table_csv(), args.csv)
    out.commit()
    if args.json != "-":
        print(res.summary())
        for z, m, c, sg, b in zip(res.roots, res.multiplicities, res.certified, res.sign,
                                  res.on_boundary):
            print(f"  {z.real:+.15g} {z.imag:+.15g}j  multiplicity {m}  "
                  f"{'certified' if c else 'NOT certified'}  "
                  f"sign {'+' if sg > 0 else '-' if sg < 0 else '0?'}"
                  + ("  on the boundary" if b else ""))
    for note in res.notes:
        sys.stderr.write(f"{PROG}: note: {note}\n")
    if res.failed:
        what = (res.failures[0]["message"] + f" (rectangle {res.failures[0]['rectangle']})"
                if res.failures else f"{int((~res.certified).sum())} roots not certified")
        sys.stderr.write(f"{PROG}: numerical failure ({res.status}): count {res.count}, "
                         f"found {res.found}: {what}\n")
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
