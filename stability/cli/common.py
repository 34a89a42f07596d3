"""Argument handling shared by the commands: model selection, flags, error reporting.

The commands add no logic of their own: they parse, check their output targets,
call the public API (which checks every input and refuses work above its budget,
:mod:`stability.budget`; ``--force`` is passed on as ``force=True``), and write
their files as one transaction (:class:`stability.output.OutputSet`).  The
library's errors name its arguments (``ParameterError.name``); :data:`FLAG_OF`
maps them to the flags the user typed (:func:`user_message`).  :func:`run`
turns every outcome into one line on stderr and an exit status:

* 0 success; 2 bad input (ParameterError, WorkBudgetError; an unusable file,
  OSError), nothing written or changed;
* 3 numerical trouble (:class:`~stability.errors.NumericalError`) or not enough
  memory (MemoryError): the line says what failed;
* 4 (:data:`EXIT_INTERNAL`) an internal error: any other exception (a bare
  ValueError or ArithmeticError included) is a defect of the package, never bad
  input: one line, nothing written;
* 130 interrupted (SIGINT), 143 terminated (SIGTERM): the old files stay as they
  were and no temporary file is left.

This module imports only the standard library at load time, so a Ctrl-C in
the first moments of a command is already handled.
"""
from __future__ import annotations

import os
import signal
import sys
import threading


from ..signals import install_early_handlers, interrupted_while_loading, process_is_command

__all__ = ["EXIT_INTERNAL", "EXIT_STATUS_HELP", "Terminated", "OneLineParser", "LIST_FLAG", "version_line",
           "enable_completion", "add_version_argument", "usage_message", "list_parameters", "INPUT_FILES",
           "OUTPUT_FILES", "check_outputs_not_inputs", "add_model_arguments", "add_speed_argument",
           "model_from_arguments", "add_progress_arguments", "progress_choice", "FLAG_OF", "flag_of",
           "user_message", "run"]

install_early_handlers()
try:
    import argparse
    import re
    from typing import Callable
except KeyboardInterrupt:
    interrupted_while_loading()

#: Exit status of an internal error (a defect of the package, not the input).
EXIT_INTERNAL = 4
#: The exit status paragraph of every command's --help (README "Exit status").
EXIT_STATUS_HELP = ("exit status: 0 success; 2 bad input or an unusable file (one line, nothing "
                    "written); 3 numerical trouble or not enough memory (the line says what); "
                    f"{EXIT_INTERNAL} internal error (a defect: please report); 130 interrupted; "
                    "143 terminated")

# a float in any notation (argparse alone takes "-1e-5" for an option)
_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|infinity|nan)$", re.IGNORECASE)


class Terminated(BaseException):
    """SIGTERM, raised in the main thread so every clean-up (temporary files) runs."""


class OneLineParser(argparse.ArgumentParser):
    """ArgumentParser whose errors are one line on stderr, exit status 2.

    Negative numbers in any notation (``--range -1e-5 1e-4``) are values, not options.
    Every command has ``--version``; a misspelt option gets a "did you mean" hint
    (:func:`usage_message`); a model command's ``--list-parameters`` prints the chosen
    model's parameters and exits (:func:`list_parameters`).
    """

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("epilog", EXIT_STATUS_HELP)      # every command's --help states them
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NUMBER
        add_version_argument(self)

    def parse_args(self, args=None, namespace=None):
        """Parse the arguments; ``--list-parameters`` prints the model's parameters and exits 0;
        an output that names an input is refused (:func:`check_outputs_not_inputs`).

        Parameters
        ----------
        args : list of str, optional
            The arguments (default ``sys.argv[1:]``).
        namespace : argparse.Namespace, optional
            As :meth:`argparse.ArgumentParser.parse_args`.

        Returns
        -------
        argparse.Namespace
        """
        enable_completion(self)
        argv = sys.argv[1:] if args is None else list(args)
        if LIST_FLAG in argv and LIST_FLAG in self._option_string_actions and "-h" not in argv \
                and "--help" not in argv:
            list_parameters(self.prog, argv)         # before the command's required flags
        args = super().parse_args(argv, namespace)
        if getattr(args, "list_parameters", False):  # the flag abbreviated (--list-par)
            list_parameters(self.prog, argv)
        check_outputs_not_inputs(args)               # an output is never an input
        return args

    def error(self, message: str):
        """Report a usage error as one line on stderr and exit with status 2.

        Parameters
        ----------
        message : str
            argparse's message; only its first line is printed, in the words of
            :func:`usage_message`.

        Raises
        ------
        SystemExit
            Always, with code 2 (bad input).
        """
        sys.stderr.write(f"{self.prog}: error: {usage_message(message.splitlines()[0], self)}\n")
        raise SystemExit(2)


# ------------------------------------------------------------------ version, hints, parameters
#: The flag of every model command that lists the model's parameters and exits.
LIST_FLAG = "--list-parameters"


def version_line(prog: str) -> str:
    """What ``--version`` prints: the command, the distribution and its version.

    Parameters
    ----------
    prog : str
        The command's name.

    Returns
    -------
    str
        e.g. ``"stability-map (polywear) 0.1.0"``.
    """
    from .. import __version__
    return f"{prog} (polywear) {__version__}"


def enable_completion(p: argparse.ArgumentParser, **options) -> None:
    """Answer the shell's completion request, if this run is one (argcomplete, optional).

    A shell with ``eval "$(register-python-argcomplete stability-map)"`` (argcomplete,
    ``pip install 'polywear[completion]'``) runs the command with ``_ARGCOMPLETE`` set to
    ask for completions of the line being typed; argcomplete prints them and exits.  Any
    other run returns at once, without importing argcomplete.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The command's parser.
    **options
        Passed to :func:`argcomplete.autocomplete` (tests give ``output_stream`` and
        ``exit_method``).
    """
    import os
    if "_ARGCOMPLETE" not in os.environ:
        return
    try:
        import argcomplete
    except ImportError:          # completion asked for, the optional package missing: no completions
        return
    argcomplete.autocomplete(p, **options)


def add_version_argument(p: argparse.ArgumentParser) -> None:
    """Add ``--version`` (prints :func:`version_line`, exit status 0).

    Parameters
    ----------
    p : argparse.ArgumentParser
        The command's parser; changed in place.
    """
    p.add_argument("--version", action="version", version=version_line(p.prog),
                   help="print the version and exit")


_INVALID_VALUE = re.compile(r"^(argument \S+: )invalid (int|float) value: '(.*)'$")
_UNRECOGNIZED = re.compile(r"^unrecognized arguments: (.*)$")
_BAD_CHOICE = re.compile(r"^(argument \S+: )invalid choice: '([^']*)' \(choose from (.*)\)$")


def usage_message(message: str, parser: argparse.ArgumentParser) -> str:
    """argparse's usage error in plain words, with the nearest option or choice where one is close.

    ``invalid int value: '15.5'`` becomes ``'15.5' is not an integer``, ``invalid float
    value`` ``... is not a number``; an unknown option gets ``did you mean --vmax?``
    (the parser's own options), an unknown choice the nearest choice.

    Parameters
    ----------
    message : str
        argparse's message (one line).
    parser : argparse.ArgumentParser
        The parser, for its option strings.

    Returns
    -------
    str
        The message to print.
    """
    import difflib
    m = _INVALID_VALUE.match(message)
    if m:
        what = "an integer" if m.group(2) == "int" else "a number"
        return f"{m.group(1)}'{m.group(3)}' is not {what}"
    m = _UNRECOGNIZED.match(message)
    if m:
        words = m.group(1).split()
        option = next((w for w in words if w.startswith("-") and not _NUMBER.match(w)), None)
        if option is None:
            return message
        name = option.split("=", 1)[0]
        options = [o for o in parser._option_string_actions if o.startswith("--")]
        near = difflib.get_close_matches(name, options, n=1, cutoff=0.6)
        hint = f"; did you mean {near[0]}?" if near else "; see --help"
        return f"unrecognized argument {name}{hint}"
    m = _BAD_CHOICE.match(message)
    if m:
        choices = [c.strip().strip("'") for c in m.group(3).split(",")]
        near = difflib.get_close_matches(m.group(2), choices, n=1, cutoff=0.5)
        if near:
            return f"{message}; did you mean '{near[0]}'?"
    return message


def list_parameters(prog: str, argv: list[str]) -> None:
    """Print the parameters of the model the model flags of ``argv`` choose, then exit 0.

    Only the model flags (--model, --preset/--params, --tir, --set) are read; the
    command's other flags are ignored, so ``stability-chart --preset railway-wheelset
    --list-parameters`` works without --vary.

    Parameters
    ----------
    prog : str
        The command's name (the prefix of its messages).
    argv : list of str
        The command line.

    Raises
    ------
    SystemExit
        Code 0 after printing (bad model flags: ParameterError, as for any command).
    """
    q = OneLineParser(prog=prog, add_help=False)
    add_model_arguments(q)
    args, _ = q.parse_known_args(argv)
    model = model_from_arguments(args)
    from ..parameter_list import parameter_table
    print("\n".join(_provenance(args)))
    print(parameter_table(model))
    raise SystemExit(0)


def _provenance(args) -> list:
    from .provenance import provenance_lines
    return provenance_lines(args.sources)


#: The arguments of the commands that name files they read, with the words for a message.
INPUT_FILES = {"params": "--params", "tir": "--tir", "init_profile": "--init-profile",
               "problem": "the problem file"}
#: The arguments of the commands that name files they write (``-``: stdout).
OUTPUT_FILES = {"out": "--out", "json": "--json", "csv": "--csv"}


def check_outputs_not_inputs(args: argparse.Namespace) -> None:
    """Refuse an output file that is one of the command's input files, or another output.

    The rule of every command (:class:`OneLineParser` applies it to what it parsed):
    writing a result over the parameter file, the .tir file, the initial profile or
    the delay problem would destroy the input at exit 0.  "The same file" is
    :func:`stability.output.same_file` (``./``, ``..``, symbolic and hard links resolved).

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments; the names of :data:`INPUT_FILES` and :data:`OUTPUT_FILES` it
        has are compared (missing or None ones are skipped, ``-`` is stdout).

    Raises
    ------
    ParameterError
        An output names an input or another output (one line; nothing was read or written).
    """
    from ..errors import ParameterError
    from ..output import same_file
    inputs = [(flag, getattr(args, k)) for k, flag in INPUT_FILES.items()
              if isinstance(getattr(args, k, None), str)]
    outputs = [(flag, getattr(args, k)) for k, flag in OUTPUT_FILES.items()
               if isinstance(getattr(args, k, None), str) and getattr(args, k) != "-"]
    for i, (flag, target) in enumerate(outputs):
        for what, path in inputs:
            if same_file(path, target):
                named = what if what.startswith("the ") else f"the {what} file '{path}'"
                raise ParameterError(f"{flag} '{target}' is {named}; an output is never the input: "
                                     "choose another name")
        for other, path in outputs[:i]:
            if same_file(path, target):
                raise ParameterError(f"{other} and {flag} name the same file '{target}'; give each "
                                     "output its own name")


def add_model_arguments(p: argparse.ArgumentParser) -> None:
    """Add the model-selection flags (--model, --params/--preset, --tir, --set, --force).

    Parameters
    ----------
    p : argparse.ArgumentParser
        The command's parser; changed in place.
    """
    p.add_argument("--model", choices=["tyre", "quarter-car", "two-rib-tyre", "railway-wheelset"],
                   default=None,
                   help="model (default tyre; implied by --preset/--params)")
    src = p.add_mutually_exclusive_group()
    src.add_argument("--params", metavar="FILE.toml", help="parameter file (TOML)")
    src.add_argument("--preset", metavar="NAME", help="shipped parameter set: " + _preset_names())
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
                   help="override one parameter (thesis symbol; case matters; " + LIST_FLAG + " shows "
                        "the chosen model's names, values, units and ranges); repeatable.  SI units "
                        "except: alpha, gamma [deg], uniform_wear [mm per 1000 km], a_s, a_c [1/rad]; "
                        "names: " + _choice_help())
    p.add_argument(LIST_FLAG, action="store_true",
                   help="print the parameters of the model chosen by --model/--preset/--params/--tir/"
                        "--set (name, value, unit, allowed range, meaning) and exit")
    p.add_argument("--force", action="store_true",
                   help="start even when the estimated work exceeds the budget (about "
                        f"{_budget_seconds():g} s)")


def add_speed_argument(p: argparse.ArgumentParser) -> None:
    """Add --speed [km/h] of a one-speed command, defaulting to the one detail speed.

    Every command runs with its defaults: ``stability-locus``, ``wear-sim`` and
    ``wear-study`` take :data:`stability.parameters.DETAIL_SPEED` when no speed is given.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The command's parser; changed in place.
    """
    from ..parameters import DETAIL_SPEED
    p.add_argument("--speed", type=float, default=DETAIL_SPEED,
                   help=f"speed [km/h] (default {DETAIL_SPEED:g})")


def _preset_names() -> str:
    """The shipped model presets, for --help."""
    from ..presets import list_presets, preset_kind
    return ", ".join(n for n in list_presets() if preset_kind(n) != "magic-formula")


def _choice_help() -> str:
    """The keys that take a name and their names, for --help (wear_law=veen|sueoka|combined, ...)."""
    from ..parameter_list import CHOICES
    return ", ".join(f"{k}={'|'.join(v)}" for k, v in CHOICES.items())


def _budget_seconds() -> float:
    from ..budget import WORK_BUDGET_S         # the library's budget, stated once
    return WORK_BUDGET_S


def _parse_value(text: str):
    try:
        return float(text)
    except ValueError:
        return text


def model_from_arguments(args: argparse.Namespace):
    """Build the model the parsed arguments describe (:theory:`conventions` names).

    The base set is --params, --preset or the default preset of --model; a .tir
    file (:theory:`tir`) is applied on top of it, then each --set
    ``NAME=VALUE`` (thesis symbol, SI units, angles in deg).  ``Cwear`` (eq. 3.22)
    is evaluated at once so a bad parameter fails before any work.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of :func:`add_model_arguments`.

    Returns
    -------
    TyreModel or QuarterCarModel or VehicleModel
        The frozen model.

    Raises
    ------
    ParameterError
        A preset that is not a model, --model disagreeing with the set, --tir-fn or
        --tir-speed without --tir, a --set item without ``=``, or any parameter out
        of its range.
    """
    from ..errors import ParameterError

    try:                  # a bad value in a file is the file's, not a --set flag's
        model, sources = _base_model(args)
    except ParameterError as exc:
        exc.name = None
        raise
    changes = {}
    for item in args.set:
        if "=" not in item:
            raise ParameterError(f"--set needs NAME=VALUE, got '{item}'")
        name, value = item.split("=", 1)
        changes[name.strip()] = _parse_value(value.strip())
    if changes:
        model = model.replace(**changes)
    _ = model.cwear        # evaluate now so a bad parameter fails before any work
    sources.set_names = list(changes)
    args.sources = sources                  # for the provenance lines (cli/provenance.py)
    _warn_about(model, sources)
    return model


def _base_model(args: argparse.Namespace):
    """The model of --params, --preset or --model with the .tir file on top, and its sources."""
    from ..errors import ParameterError
    from ..presets import DEFAULT_BASE, load_params, load_preset

    from .provenance import Sources

    if args.params:
        model = load_params(args.params)
        sources = Sources(base=model.name, base_kind="file", base_path=args.params)
    elif args.preset:
        model = load_preset(args.preset)
        if not hasattr(model, "kind"):
            raise ParameterError(f"preset '{args.preset}' is a Magic Formula set, not a model")
        sources = Sources(base=args.preset, base_kind="preset")
    else:
        model = load_preset(DEFAULT_BASE[args.model or "tyre"])
        sources = Sources(base=DEFAULT_BASE[args.model or "tyre"], base_kind="default preset")
    if args.model and args.model != model.kind:
        raise ParameterError(f"--model {args.model} disagrees with the parameter set "
                             f"'{model.name}', which is a {model.kind} set")
    tir = getattr(args, "tir", None)
    if tir:
        from ..tir import load_tir
        sources.tir = load_tir(tir, base=model, fn=args.tir_fn, speed=args.tir_speed)
        model = sources.tir.model
    elif getattr(args, "tir_fn", None) is not None or getattr(args, "tir_speed", None) is not None:
        raise ParameterError("--tir-fn and --tir-speed need --tir FILE")
    return model, sources


def _warn_about(model, sources) -> None:
    """The one-line warnings of a legal but suspicious set (sanity, .tir).

    The wear-rate warning (stability.calibration) comes from the commands that show a
    growth per 1000 km (stability-map, stability-report).
    """
    import warnings

    from ..sanity import SanityWarning, warn_sanity
    from .provenance import source_warnings
    warn_sanity(model, sources.set_names)
    for line in source_warnings(sources, model):
        warnings.warn(line, SanityWarning, stacklevel=2)


def add_progress_arguments(p: argparse.ArgumentParser) -> None:
    """Add the mutually exclusive --quiet and --progress flags.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The command's parser; changed in place.
    """
    g = p.add_mutually_exclusive_group()
    g.add_argument("--quiet", action="store_true", help="no progress bar and no table")
    g.add_argument("--progress", action="store_true",
                   help="show the progress bar even when stderr is not a terminal")


def progress_choice(args: argparse.Namespace) -> bool | None:
    """The progress-bar choice of the parsed arguments.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of :func:`add_progress_arguments` (missing flags count as unset).

    Returns
    -------
    bool or None
        True (--progress), False (--quiet) or None (show the bar only on a terminal).
    """
    if getattr(args, "progress", False):
        return True
    return False if getattr(args, "quiet", False) else None


# ------------------------------------------------------------------ names -> flags
#: The flag of each argument name a library :class:`~stability.errors.ParameterError`
#: carries (its ``name``; a :class:`~stability.errors.WorkBudgetError` its ``names``).
#: Any other name is a model parameter (thesis symbol), set with ``--set NAME=VALUE``.
FLAG_OF = {
    "vmin": "--vmin", "vmax": "--vmax", "dv": "--dv", "kmax": "--kmax",
    "speed": "--speed", "speeds": "--speeds", "duration": "--duration",
    "samples_per_rev": "--samples-per-rev", "init_source": "--init-source",
    "init_length": "--init-length", "init_height": "--init-height", "init_track": "--init-track",
    "omega_max": "--omega-max", "parameter": "--vary", "vary": "--vary", "prange": "--range",
    "slices": "--slices", "values": "--values", "factors": "--factors", "region": "--region",
}


def flag_of(name: str) -> str:
    """The command-line flag that sets a library argument or model parameter.

    Parameters
    ----------
    name : str
        The argument's name as the library spells it (``"kmax"``, ``"samples_per_rev"``)
        or a model parameter (``"kb"``).

    Returns
    -------
    str
        ``FLAG_OF[name]`` (e.g. ``"--kmax"``), else ``"--set NAME"``.
    """
    return FLAG_OF.get(name, f"--set {name}")


def user_message(exc: BaseException) -> str:
    """The one line a command shows for a library error, naming flags, not arguments.

    Each ``name = value`` of the error's own names (``exc.names``, else ``exc.name``)
    becomes ``--flag value`` (``--set name=value`` for a model parameter), and
    ``force=True`` becomes ``--force``; where the message does not spell the name so,
    the flag comes first (``--set kb: parameter 'kb' = -1 N/m is outside ...``).

    Parameters
    ----------
    exc : BaseException
        The error (a ParameterError with ``name``, a WorkBudgetError with ``names``, or
        any other exception: its first line only).

    Returns
    -------
    str
        The first line of the message, in the command's words.
    """
    text = _one_line(exc)
    name = getattr(exc, "name", None)
    names = tuple(getattr(exc, "names", ()) or ((name,) if isinstance(name, str) else ()))
    found = False
    for nm in names:
        flag = flag_of(nm)
        text, n = re.subn(rf"(?<![\w'\".-]){re.escape(nm)} = ",
                          f"{flag}=" if flag.startswith("--set ") else f"{flag} ", text)
        found = found or (n > 0 and nm == names[0])
    text = text.replace("force=True", "--force")
    if names and not found and flag_of(names[0]) not in text:
        text = f"{flag_of(names[0])}: {text}"
    return text

# ------------------------------------------------------------------ running
def _one_line(exc) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


#: Warnings about a legal input, shown once each at the end and only when the command
#: succeeded (stability.sanity, stability.calibration, cli/provenance.py): a failure's
#: message comes alone.
_AT_THE_END = ("SanityWarning", "WearRateWarning")


class _Warnings:
    """One line per distinct warning.

    The package's own warnings (e.g. Cwear <= 0) are shown at once.  Floating-point
    RuntimeWarnings from numpy are held back and shown once each at the end, and
    only when the command succeeded (an error or a failure comes as its one line alone).
    """

    def __init__(self, prog):
        self.prog = prog
        self.seen = set()
        self.held = []
        self.advice = []            # about the input (sanity, provenance, wear rate): at the end
        self.pending = []           # the package's other warnings, shown after a success

    def show(self, message, category, filename, lineno, file=None, line=None):
        """Replacement for :func:`warnings.showwarning`: print or hold one warning.

        Parameters
        ----------
        message : Warning or str
            The warning; only its first line is used.
        category : type
            Warning class; RuntimeWarnings are held for :meth:`flush`.
        filename, lineno, file, line
            As in :func:`warnings.showwarning`; unused.
        """
        text = str(message).strip().splitlines()[0] if str(message).strip() else category.__name__
        if text in self.seen:
            return
        self.seen.add(text)
        if issubclass(category, RuntimeWarning):
            self.held.append(text)
        elif category.__name__ in _AT_THE_END:
            self.advice.append(text)
        else:                          # held: a refusal or a failure comes as its one line alone
            self.pending.append(text)

    def flush(self, status):
        """Print the held floating-point warnings as one line, unless the input was refused.

        Parameters
        ----------
        status : int
            Exit status of the command; printed only for 0 (a failure's line comes alone).
        """
        if status == 0:                 # a failed run's message comes alone
            for text in self.pending + self.advice:
                sys.stderr.write(f"{self.prog}: warning: {text}\n")
        if status == 0 and self.held:      # a failure or a defect comes as its one line alone
            sys.stderr.write(f"{self.prog}: warning: floating-point trouble in the computation "
                             f"({'; '.join(self.held[:3])}"
                             f"{'; ...' if len(self.held) > 3 else ''})\n")


def run(main_body: Callable[[list[str] | None], int], prog: str,
        argv: list[str] | None = None) -> int:
    """Run a command body and map every outcome to one line and an exit status.

    NumericalError is numerical trouble and MemoryError a request too large for the
    memory: exit 3.  ParameterError (WorkBudgetError included) and OSError are bad
    input: exit 2.  SIGINT exits 130 and SIGTERM 143, after removing every temporary
    file (the targets are untouched).  Any other exception (a bare ValueError or
    ArithmeticError too) is a defect: one line, exit :data:`EXIT_INTERNAL` (4).

    Parameters
    ----------
    main_body : callable
        ``main_body(argv) -> int``: parses, checks and runs the command.
    prog : str
        Command name, the prefix of every line on stderr.
    argv : list of str, optional
        Arguments (default ``sys.argv[1:]``, as argparse takes ``None``).

    Returns
    -------
    int
        Exit status: 0, 2, 3, 4, 130 or 143 (or the body's own status).
    """
    main_thread = old_int = old_term = shown = None
    status, message = 1, None
    from ..errors import NumericalError, ParameterError   # stdlib only, needed by the handlers
    received: list[int] = []           # signals this run received, in order

    def on_signal(signum, frame):
        """Record the signal, then raise it as KeyboardInterrupt (SIGINT) or Terminated.

        Parameters
        ----------
        signum : int
            The signal.
        frame : frame
            Unused.
        """
        received.append(signum)
        raise KeyboardInterrupt() if signum == signal.SIGINT else Terminated()

    old_hook = sys.unraisablehook

    def quiet_signal(unraisable):
        """A recorded signal raised where Python cannot propagate it (a garbage collector's
        weakref callback): the interpreter would print "Exception ignored in ..." and a
        traceback; the outcome is the recorded signal's all the same, so say nothing.

        Parameters
        ----------
        unraisable : object
            What :data:`sys.unraisablehook` receives.
        """
        if received and isinstance(unraisable.exc_value, (KeyboardInterrupt, Terminated)):
            return
        old_hook(unraisable)

    try:
        try:
            main_thread = threading.current_thread() is threading.main_thread()
            if main_thread:
                sys.unraisablehook = quiet_signal
                old_int = signal.signal(signal.SIGINT, on_signal)
                old_term = signal.signal(signal.SIGTERM, on_signal)
            import warnings

            from .. import output
            output.written.clear()             # this run's files, for the interruption message
            shown = _Warnings(prog)
            with warnings.catch_warnings():
                warnings.simplefilter("always")
                warnings.showwarning = shown.show
                try:
                    status = main_body(argv)
                finally:
                    _cleanup()
        except SystemExit as exc:          # argparse: --help (0) or a usage error (2)
            status = exc.code if isinstance(exc.code, int) else 2
        except NumericalError as exc:
            status, message = 3, f"{prog}: numerical failure: {_one_line(exc)}"
        except MemoryError as exc:
            why = _one_line(exc) if str(exc).strip() else "not enough memory for this request"
            status, message = 3, (f"{prog}: numerical failure: {why.replace('force=True', '--force')}; "
                                  "no result was written; reduce the request")
        except (ParameterError, OSError) as exc:      # named arguments -> the command's flags
            status, message = 2, f"{prog}: error: {user_message(exc)}"
        except KeyboardInterrupt:
            status = 130
        except Terminated:
            status = 143
        except Exception as exc:           # a defect, not the input: one line all the same
            status, message = EXIT_INTERNAL, (f"{prog}: internal error ({type(exc).__name__}): "
                                  f"{_one_line(exc)}; no result was written; please report "
                                  "this command line")
    except (KeyboardInterrupt, Terminated):   # a signal while an outcome above was mapped
        pass
    finally:
        if main_thread:                    # from here to the return: signals are recorded only
            for sig in (signal.SIGINT, signal.SIGTERM):
                signal.signal(sig, lambda signum, frame: received.append(signum))
    # a signal explains whatever followed it (a library may wrap the KeyboardInterrupt it
    # met while importing, e.g. in an ImportError): the outcome is the signal's
    if received:
        status, message = (130 if received[0] == signal.SIGINT else 143), None
    if status in (130, 143):
        sys.stderr.write(f"{prog}: {'interrupted' if status == 130 else 'terminated'}"
                         f"{_files_note()}\n")
    else:
        if message is not None:
            sys.stderr.write(message + "\n")
        if shown is not None:
            shown.flush(status)
    if main_thread and (received or process_is_command()):
        # the outputs are settled and the temporaries gone: leave now, with the recording
        # handlers in place.  After a real signal (possibly inside a C extension's set-up)
        # the interpreter's finalisation may crash on a half-built module (-6 instead of
        # 130); after a normal end it puts the default actions back, so a signal in its
        # last moments killed the process (-15 instead of 143), and its atexit callbacks
        # could be interrupted ("Exception ignored in atexit callback").  A signal that
        # comes after the outcome's line is recorded and ignored: the command has ended.
        _leave(status)
    if main_thread:
        signal.signal(signal.SIGINT, old_int if old_int is not None else signal.default_int_handler)
        signal.signal(signal.SIGTERM, old_term if old_term is not None else signal.SIG_DFL)
        sys.unraisablehook = old_hook
    return status


def _leave(status: int) -> None:
    """End the process with ``status`` after flushing stdout and stderr (no finalisation)."""
    if hasattr(signal, "pthread_sigmask"):        # from here on nothing can interrupt the exit
        signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):              # a closed pipe: nothing more can be said
            pass
    os._exit(status)


def _files_note() -> str:
    output = sys.modules.get(__name__.rsplit(".", 2)[0] + ".output")
    written = output.written if output is not None else []
    return "; no file was changed" if not written else f"; written before: {', '.join(written)}"


def _cleanup() -> None:
    from ..output import remove_temporaries
    remove_temporaries()
