"""Argument handling shared by the commands: model selection, work budget, error reporting.

The commands add no logic of their own: they parse, check every input and
output target and the size of the work, call the public API, and write their
files as one transaction (:class:`stability.output.OutputSet`).  :func:`run`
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

import signal
import sys
import threading


def _early_signal(signum, frame):
    """SIGTERM before :func:`run` starts (while the command's modules load): exit 143.

    Nothing has been written yet, so there is nothing to clean up; a second run()
    replaces this handler by one that cleans up, and restores it afterwards.
    """
    import os
    os._exit(128 + signum)


def _interrupted_while_loading(prog: str | None = None) -> None:
    """A Ctrl-C while the command's modules load: one line, exit 130, no traceback."""
    import os
    if not prog:
        prog = os.path.basename(sys.argv[0]) if sys.argv and sys.argv[0] else "polywear"
    sys.stderr.write(f"{prog}: interrupted; no file was changed\n")
    raise SystemExit(130)


#: The commands' own code (the entry points and run() before its handlers are in place).
_COMMAND_FILES = ("stability/cli/", "simulate/cli.py", "reports/cli.py")


def _early_interrupt(signum, frame):
    """Ctrl-C outside :func:`run`'s handlers: in a command's own code (loading, main(), the
    first moment of run()), or in anything it called (an import it started), one line and
    exit 130; anywhere else KeyboardInterrupt, as usual.

    Parameters
    ----------
    signum : int
        The signal.
    frame : frame
        The interrupted frame.
    """
    f = frame                  # the command's code may be further out: inside an import it started
    while f is not None:
        name = f.f_code.co_filename.replace("\\", "/")
        if any(part in name for part in _COMMAND_FILES):
            _interrupted_while_loading(f.f_globals.get("PROG") or f.f_locals.get("prog"))
        f = f.f_back
    raise KeyboardInterrupt


# the commands' signal rules from the first moment: SIGTERM exits 143, Ctrl-C 130 (the
# standard handlers only are replaced; a library user's own handler is left alone)
if threading.current_thread() is threading.main_thread():
    if signal.getsignal(signal.SIGTERM) == signal.SIG_DFL:
        signal.signal(signal.SIGTERM, _early_signal)
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, _early_interrupt)
try:
    import argparse
    import math
    import re
    from typing import Callable
except KeyboardInterrupt:
    _interrupted_while_loading()

#: Exit status of an internal error (a defect of the package, not the input).
EXIT_INTERNAL = 4
#: The exit status paragraph of every command's --help (README "Exit status").
EXIT_STATUS_HELP = ("exit status: 0 success; 2 bad input or an unusable file (one line, nothing "
                    "written); 3 numerical trouble or not enough memory (the line says what); "
                    f"{EXIT_INTERNAL} internal error (a defect: please report); 130 interrupted; "
                    "143 terminated")

#: Work a command may start without --force [s].  The estimates below are
#: measured on a 2-core machine shared with other jobs (see each constant).
WORK_BUDGET_S = 60.0
#: Cost of one wear-chain root at one speed inside find_roots, counts and
#: certification included [s]: measured 1.4e-5 (kmax 15) to 1.9e-5 (kmax 50) on this
#: machine; x1.6 for a busy machine.
COST_PER_SPEED_ROOT_S = 3e-5
#: Cost of one sample of one revolution of the simulator [s]: measured 3e-8 (tyre)
#: and 0.7e-7 to 0.9e-7 (quarter car), plus the per-revolution harmonics.
COST_PER_SAMPLE_S = 1.5e-7
COST_PER_REVOLUTION_S = 2e-5
#: Bands of undamped mechanics (kb = 0, an undamped vehicle mode) come from certified roots
#: by bisection at trial speeds [s per band]: measured 0.75-0.9 s per band (the kb = 0 tyre,
#: 23 bands, 17-20 s whatever --dv); assumed 2 bands per spot number.
COST_PER_UNDAMPED_BAND_S = 1.0
#: Continuation of one spot number's boundary curves in a chart [s] (measured
#: about 0.45 s per k for the thesis tyre's kb chart).
COST_PER_TRACED_K_S = 0.8
#: Cost of one chain root of one track at one speed in a several-track map [s], bands included:
#: measured 1e-4 (equal radii, the wheelset, 301 speeds x 41 x 2) and 1.7e-4 (unequal radii,
#: bisected edges) on the 2-core machine under load.
COST_PER_TRACK_ROOT_S = {"equal": 1e-4, "unequal": 3e-4}
#: Memory a command may allocate for its result arrays without --force [bytes].
MEMORY_BUDGET_BYTES = 2e9

# a float in any notation (argparse alone takes "-1e-5" for an option)
_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|infinity|nan)$", re.IGNORECASE)


class Terminated(BaseException):
    """SIGTERM, raised in the main thread so every clean-up (temporary files) runs."""


class OneLineParser(argparse.ArgumentParser):
    """ArgumentParser whose errors are one line on stderr, exit status 2.

    Negative numbers in any notation (``--range -1e-5 1e-4``) are values, not options.
    """

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("epilog", EXIT_STATUS_HELP)      # every command's --help states them
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NUMBER

    def error(self, message: str):
        """Report a usage error as one line on stderr and exit with status 2.

        Parameters
        ----------
        message : str
            argparse's message; only its first line is printed.

        Raises
        ------
        SystemExit
            Always, with code 2 (bad input).
        """
        sys.stderr.write(f"{self.prog}: error: {message.splitlines()[0]}\n")
        raise SystemExit(2)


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
                   help="override one parameter (thesis symbol, names as in --help of the "
                        "package's README; case matters); repeatable.  SI units except: alpha, "
                        "gamma [deg], uniform_wear [mm per 1000 km], a_s, a_c [1/rad]; strings: "
                        "wear_law=veen|sueoka, patch_pressure=uniform|parabolic, "
                        "mf_variant=thesis|pacejka2002")
    p.add_argument("--force", action="store_true",
                   help=f"start even when the estimated work exceeds about {WORK_BUDGET_S:g} s")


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
    if tir and hasattr(model, "radii"):
        raise ParameterError(f"--tir applies to one-track tyre sets; '{model.name}' is a {model.kind} "
                             "model (set its parameters with --set)")
    if tir:
        from ..tir import load_tir
        sources.tir = load_tir(tir, base=model, fn=args.tir_fn, speed=args.tir_speed)
        model = sources.tir.model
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
    sources.set_names = list(changes)
    args.sources = sources                  # for the provenance lines (cli/provenance.py)
    _warn_about(model, sources)
    return model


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


def one_track_only(model, command: str) -> None:
    """Refuse a several-track model (:theory:`tracks`) in a command that takes one track.

    Parameters
    ----------
    model : object
        The model of :func:`model_from_arguments`.
    command : str
        The command's name, for the message.

    Raises
    ------
    ParameterError
        For a several-track model (one line: which command takes it).
    """
    from ..errors import ParameterError
    if hasattr(model, "radii"):
        raise ParameterError(f"{command} takes one-track models; '{model.name}' is a {model.kind} model "
                             f"with {model.m} wear tracks (stability-map takes it)")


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


# ------------------------------------------------------------------ work budget
def _duration(seconds: float) -> str:
    if not math.isfinite(seconds) or seconds > 3.15e9:
        return "more than a century"
    for unit, size in (("days", 86400.0), ("h", 3600.0), ("min", 60.0)):
        if seconds >= 2 * size:
            return f"about {seconds / size:.3g} {unit}"
    return f"about {seconds:.2g} s"


def check_work(seconds: float, flag: str, what: str, force: bool = False,
               memory_bytes: float = 0.0) -> None:
    """Refuse, before it starts, work estimated to exceed the budget.

    Parameters
    ----------
    seconds : float
        Estimated run time [s] on this kind of machine.
    flag : str
        The flag(s) that set the size, named in the message (e.g. ``"--dv 1e-09"``).
    what : str
        The estimate in words (e.g. ``"1.2e+11 speeds x 16 roots"``).
    force : bool
        ``--force``: go on anyway, unless the memory needed exceeds the
        machine's physical memory (that cannot succeed).
    memory_bytes : float
        Estimated memory of the result arrays [bytes].

    Raises
    ------
    WorkBudgetError
        One line naming the flag and the estimate.
    """
    from ..errors import WorkBudgetError

    left = _memory_left()
    if not memory_bytes <= left:       # a ulimit (-v, -d): it would run out, slowly; say so now
        raise MemoryError(f"{flag}: {what} would need {memory_bytes / 1e9:.3g} GB of memory, more "
                          f"than this process may still allocate ({left / 1e9:.3g} GB under its "
                          "ulimit), even with --force")
    ram = _physical_memory()
    if ram and not memory_bytes <= ram:
        raise WorkBudgetError(f"{flag}: {what} would need {memory_bytes / 1e9:.3g} GB of memory, "
                              f"more than this machine has ({ram / 1e9:.3g} GB), even with --force")
    if not force and not seconds <= WORK_BUDGET_S:
        raise WorkBudgetError(f"{flag}: {what} would take {_duration(seconds)}, more than the "
                              f"{WORK_BUDGET_S:g} s budget; reduce it or add --force")
    if not force and not memory_bytes <= MEMORY_BUDGET_BYTES:
        raise WorkBudgetError(f"{flag}: {what} would need {memory_bytes / 1e9:.3g} GB of memory, "
                              f"more than {MEMORY_BUDGET_BYTES / 1e9:g} GB; reduce it or add --force")


def _memory_left() -> float:
    """Bytes this process may still allocate under its address-space or data ulimit (inf: none)."""
    try:
        import resource
    except ImportError:                # not on POSIX
        return math.inf
    limits = []
    for name in ("RLIMIT_AS", "RLIMIT_DATA"):
        soft = resource.getrlimit(getattr(resource, name))[0] if hasattr(resource, name) else -1
        if soft not in (resource.RLIM_INFINITY, -1) and soft > 0:
            limits.append(float(soft))
    if not limits:
        return math.inf
    used = 0.0
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("VmSize:"):
                    used = float(line.split()[1]) * 1024.0
    except OSError:
        pass
    return max(min(limits) - used, 0.0)


def map_memory(vmin: float, vmax: float, dv: float, kmax: int) -> float:
    """Estimated memory of one stability map's result arrays [bytes] (80 per speed and root).

    Parameters
    ----------
    vmin, vmax : float
        Speed range [km/h].
    dv : float
        Grid step [km/h], > 0.
    kmax : int
        Highest spot number [-].

    Returns
    -------
    float
        Bytes.
    """
    return sweep_speeds(vmin, vmax, dv) * (kmax + 1) * 80.0


def _physical_memory() -> float:
    """Physical memory of this machine [bytes], 0 where unknown."""
    import os
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, ValueError, OSError):
        return 0.0


def sweep_speeds(vmin: float, vmax: float, dv: float) -> float:
    """Number of grid speeds of a sweep, computed without building the grid.

    Parameters
    ----------
    vmin, vmax : float
        First and last speed of the sweep [km/h].
    dv : float
        Grid step [km/h], > 0.

    Returns
    -------
    float
        ``floor((vmax - vmin)/dv) + 2`` [-] (the grid plus the end point; a float so that
        absurd steps do not overflow an int).
    """
    return math.floor((vmax - vmin) / dv + 1e-9) + 2.0


def map_seconds(vmin: float, vmax: float, dv: float, kmax: int,
                undamped: bool = False) -> tuple[float, str]:
    """Estimated run time of one stability map, and the estimate in words.

    Uses :data:`COST_PER_SPEED_ROOT_S` per (speed, root) plus about 300 extra chain
    roots per spot number for the band-edge search.

    Parameters
    ----------
    vmin, vmax : float
        Speed range of the map [km/h].
    dv : float
        Grid step [km/h], > 0.
    kmax : int
        Highest spot number [-].
    undamped : bool
        The model has undamped mechanics (:func:`stability.sweep.undamped_mechanics`):
        add :data:`COST_PER_UNDAMPED_BAND_S` for each of about 2 bands per spot number.

    Returns
    -------
    seconds : float
        Estimated time [s].
    what : str
        The size in words, e.g. ``"1.2e+03 speeds x 31 roots"``.
    """
    n = sweep_speeds(vmin, vmax, dv)
    roots = n * (kmax + 1)
    # the band search adds a few chain roots per k and candidate speed: ~ (kmax + 1) * 300
    seconds = (roots + (kmax + 1) * 300) * COST_PER_SPEED_ROOT_S
    if undamped:
        seconds += 2 * kmax * COST_PER_UNDAMPED_BAND_S
    return seconds, f"{n:.3g} speeds x {kmax + 1} roots" + (" (undamped mechanics: bands by "
                                                             "bisection)" if undamped else "")


def check_sweep(args: argparse.Namespace, force: bool, dv: float | None = None,
                work_flag: str | None = None, model=None) -> None:
    """Validate --vmin/--vmax/--dv/--kmax (flags named) and the size of the sweep.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments with ``vmin``, ``vmax`` [km/h], ``dv`` [km/h] and ``kmax`` [-].
    force : bool
        ``--force``: skip the time and memory budget (not the physical-memory limit).
    dv : float, optional
        Grid step [km/h] overriding ``args.dv``, for commands that choose the grid themselves.
    work_flag : str, optional
        When given, the caller checks the work itself and no map budget is applied here.
    model : model, optional
        The model, for its cost (undamped mechanics cost more; see :func:`map_seconds`).

    Raises
    ------
    ParameterError
        A non-finite value, a speed outside ``SPEED_MIN .. SPEED_MAX`` km/h,
        ``vmax <= vmin``, ``dv`` outside ``0 < dv <= vmax - vmin`` or ``kmax`` outside
        1..``roots.KMAX_LIMIT`` (200).
    WorkBudgetError
        The map would exceed :data:`WORK_BUDGET_S` or :data:`MEMORY_BUDGET_BYTES`
        (see :func:`check_work`).
    """
    from ..errors import ParameterError
    from ..parameters import SPEED_MAX, SPEED_MIN

    dv = args.dv if dv is None else dv
    for flag, v in (("--vmin", args.vmin), ("--vmax", args.vmax), ("--dv", dv)):
        if not math.isfinite(v):
            raise ParameterError(f"{flag} {v:g} km/h must be a finite number")
    if not SPEED_MIN <= args.vmin <= SPEED_MAX:
        raise ParameterError(f"--vmin {args.vmin:g} km/h is outside the allowed range "
                             f"{SPEED_MIN:g} .. {SPEED_MAX:g} km/h")
    if not args.vmin < args.vmax <= SPEED_MAX:
        raise ParameterError(f"--vmax {args.vmax:g} km/h is outside the allowed range "
                             f"--vmin {args.vmin:g} < vmax <= {SPEED_MAX:g} km/h")
    if not 0 < dv <= args.vmax - args.vmin:
        raise ParameterError(f"--dv {dv:g} km/h is outside the allowed range "
                             f"0 < dv <= vmax - vmin = {args.vmax - args.vmin:g} km/h")
    from ..roots import KMAX_LIMIT                    # the library's limit, the one limit
    if not 1 <= args.kmax <= KMAX_LIMIT:
        raise ParameterError(f"--kmax {args.kmax} is outside the allowed range 1..{KMAX_LIMIT}")
    if work_flag is None:
        from ..sweep import undamped_mechanics
        undamped = model is not None and undamped_mechanics(model)
        seconds, what = map_seconds(args.vmin, args.vmax, dv, args.kmax, undamped)
        check_work(seconds, f"--dv {dv:g} over {args.vmin:g}..{args.vmax:g} km/h with --kmax "
                   f"{args.kmax}", what, force,
                   memory_bytes=map_memory(args.vmin, args.vmax, dv, args.kmax))


def check_speed(flag: str, v: float) -> None:
    """Check a single speed against the models' speed range, the flag named.

    Parameters
    ----------
    flag : str
        The command-line flag, named in the message (e.g. ``"--speed"``).
    v : float
        Speed [km/h].

    Raises
    ------
    ParameterError
        ``v`` not finite or outside ``SPEED_MIN .. SPEED_MAX`` km/h.
    """
    from ..errors import ParameterError
    from ..parameters import SPEED_MAX, SPEED_MIN

    if not (math.isfinite(v) and SPEED_MIN <= v <= SPEED_MAX):
        raise ParameterError(f"{flag} {v:g} km/h is outside the allowed range "
                             f"{SPEED_MIN:g} .. {SPEED_MAX:g} km/h")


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

    try:
        try:
            main_thread = threading.current_thread() is threading.main_thread()
            if main_thread:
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
            status, message = 3, (f"{prog}: numerical failure: {why}; no result was written; "
                                  "reduce the request")
        except (ParameterError, OSError) as exc:
            status, message = 2, f"{prog}: error: {_one_line(exc)}"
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
    if main_thread:
        signal.signal(signal.SIGINT, old_int if old_int is not None else signal.default_int_handler)
        signal.signal(signal.SIGTERM, old_term if old_term is not None else signal.SIG_DFL)
    return status


def _files_note() -> str:
    output = sys.modules.get(__name__.rsplit(".", 2)[0] + ".output")
    written = output.written if output is not None else []
    return "; no file was changed" if not written else f"; written before: {', '.join(written)}"


def _cleanup() -> None:
    from ..output import remove_temporaries
    remove_temporaries()
