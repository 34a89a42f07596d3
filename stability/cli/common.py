"""Argument handling shared by the commands: model selection and error reporting.

The commands add no logic of their own: they parse, call the public API, and
turn a ValueError into one line on stderr with exit status 2.
"""
from __future__ import annotations

import argparse
import sys

from ..errors import NumericalError, ParameterError
from ..presets import DEFAULT_BASE, load_params, load_preset


class OneLineParser(argparse.ArgumentParser):
    """ArgumentParser whose errors are one line on stderr, exit status 2."""

    def error(self, message):
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        raise SystemExit(2)


def add_model_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--model", choices=["tyre", "quarter-car"], default=None,
                   help="model (default tyre; implied by --preset/--params)")
    src = p.add_mutually_exclusive_group()
    src.add_argument("--params", metavar="FILE.toml", help="parameter file (TOML)")
    src.add_argument("--preset", metavar="NAME", help="shipped parameter set, e.g. thesis-tyre")
    p.add_argument("--tir", metavar="FILE.tir",
                   help="MF-Tyre property file (FITTYP 6/21/52, 61, 62): Magic Formula, belt mass, "
                        "radius; applied on top of --preset/--params, --set on top of it")
    p.add_argument("--tir-fn", metavar="HZ", type=float,
                   help="measured belt frequency [Hz]: with the file's load curve gives cb and cr "
                        "(eqs. 4.4-4.5); without it cb, cr stay the base set's")
    p.add_argument("--tir-speed", metavar="KMH", type=float,
                   help="speed [km/h] at which the file's rolling radius and load curve are "
                        "evaluated (default the file's LONGVL)")
    p.add_argument("--set", metavar="NAME=VALUE", action="append", default=[],
                   help="override one parameter (thesis symbol, SI units, angles in deg); repeatable")


def _parse_value(text: str):
    try:
        return float(text)
    except ValueError:
        return text


def model_from_arguments(args):
    """Build the model the arguments describe; raises ParameterError/ValueError."""
    if args.params:
        model = load_params(args.params)
    elif args.preset:
        model = load_preset(args.preset)
        if not hasattr(model, "kind"):
            raise ParameterError(f"preset '{args.preset}' is a Magic Formula set, not a model")
    else:
        model = load_preset(DEFAULT_BASE[args.model or "tyre"])
    if args.model and args.model != model.kind:
        raise ParameterError(f"--model {args.model} disagrees with the parameter set "
                             f"'{model.name}', which is a {model.kind} set")
    tir = getattr(args, "tir", None)
    if tir:
        from ..tir import load_tir
        model = load_tir(tir, base=model, fn=args.tir_fn, speed=args.tir_speed).model
    elif getattr(args, "tir_fn", None) is not None or getattr(args, "tir_speed", None) is not None:
        raise ParameterError("--tir-fn and --tir-speed need --tir FILE")
    changes = {}
    for item in args.set:
        if "=" not in item:
            raise ParameterError(f"--set needs NAME=VALUE, got '{item}'")
        name, value = item.split("=", 1)
        changes[name.strip()] = _parse_value(value.strip())
    if changes:
        model = model.replace(**changes)
    _ = model.cwear        # evaluate now so a bad parameter fails before any work
    return model


def add_progress_arguments(p: argparse.ArgumentParser) -> None:
    g = p.add_mutually_exclusive_group()
    g.add_argument("--quiet", action="store_true", help="no progress bar and no table")
    g.add_argument("--progress", action="store_true",
                   help="show the progress bar even when stderr is not a terminal")


def progress_choice(args):
    """None (only on a terminal), True (--progress) or False (--quiet)."""
    if getattr(args, "progress", False):
        return True
    return False if getattr(args, "quiet", False) else None


def run(main_body, prog: str, argv=None) -> int:
    """Run a command body: bad input -> one line, exit 2; numerical trouble -> exit 3.

    :class:`~stability.errors.NumericalError` (a non-converged iteration, an
    uncertifiable root) is not bad input: one line saying what failed, exit 3.
    ValueError (ParameterError included) and OSError are bad input: exit 2.

    Warnings (e.g. Cwear <= 0) are printed as one line each: ``prog: warning: ...``.
    """
    import warnings

    def one_line(message, category, filename, lineno, file=None, line=None):
        sys.stderr.write(f"{prog}: warning: {str(message).splitlines()[0]}\n")

    old = warnings.showwarning
    warnings.showwarning = one_line
    try:
        return main_body(argv)
    except SystemExit as exc:          # argparse: --help (0) or a usage error (2)
        return exc.code if isinstance(exc.code, int) else 2
    except NumericalError as exc:
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        sys.stderr.write(f"{prog}: numerical failure: {msg}\n")
        return 3
    except (ValueError, OSError) as exc:
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        sys.stderr.write(f"{prog}: error: {msg}\n")
        return 2
    except KeyboardInterrupt:
        sys.stderr.write(f"{prog}: interrupted\n")
        return 130
    finally:
        warnings.showwarning = old
