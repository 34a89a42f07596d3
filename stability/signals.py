"""The commands' signal rules from their first moment: SIGTERM exits 143, Ctrl-C 130.

A command (a console script of pyproject.toml) loads this module before numpy, scipy and
matplotlib (``stability/__init__.py`` imports it when the process is one of the commands),
so a Ctrl-C while the command's modules load is one line and exit 130, not a traceback.  Only
the standard handlers are replaced; a library user's own handler is left alone.
:func:`stability.cli.common.run` then installs the handlers that also clean up.

This module imports only the standard library.
"""
from __future__ import annotations

import signal
import sys
import threading

__all__ = ["early_signal", "early_interrupt", "interrupted_while_loading", "entry_line",
           "runs_a_command", "process_is_command", "install_early_handlers", "COMMAND_FILES",
           "COMMAND_MODULES"]


def early_signal(signum, frame):
    """SIGTERM before :func:`stability.cli.common.run` starts (while the command's modules load): exit 143.

    Nothing has been written yet, so there is nothing to clean up; a second :func:`~stability.cli.common.run`
    replaces this handler by one that cleans up, and restores it afterwards.

    Parameters
    ----------
    signum : int
        The signal.
    frame : frame
        The interrupted frame.
    """
    import os
    os._exit(128 + signum)


def interrupted_while_loading(prog: str | None = None) -> None:
    """A Ctrl-C while the command's modules load: one line, exit 130, no traceback.

    Parameters
    ----------
    prog : str, optional
        The command's name (default: from ``sys.argv[0]``).
    """
    import os
    if not prog:
        prog = os.path.basename(sys.argv[0]) if sys.argv and sys.argv[0] else "polywear"
    sys.stderr.write(f"{prog}: interrupted; no file was changed\n")
    raise SystemExit(130)


#: The commands' own code (the entry points and run() before its handlers are in place).
COMMAND_FILES = ("stability/cli/", "stability/__main__.py", "simulate/cli.py", "reports/cli.py")


def early_interrupt(signum, frame):
    """Ctrl-C outside :func:`stability.cli.common.run`'s handlers: in a command's own code
    (loading, main(), the first moment of run()), or in anything it called (an import it
    started), one line and exit 130; anywhere else KeyboardInterrupt, as usual.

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
        if any(part in name for part in COMMAND_FILES):
            interrupted_while_loading(f.f_globals.get("PROG") or f.f_locals.get("prog"))
        f = f.f_back
    if entry_line(frame):
        interrupted_while_loading()
    raise KeyboardInterrupt


COMMAND_MODULES = ("stability.cli.", "simulate.cli", "reports.cli")


def entry_line(frame) -> bool:
    """True when ``frame`` is the top-level line of a script that runs a command's main()
    (a console script's ``sys.exit(main())``: the moment before main() starts or after it
    returned).

    Parameters
    ----------
    frame : frame or None
        The interrupted frame.
    """
    if frame is None or frame.f_code.co_name != "<module>" or frame.f_globals.get("__name__") != "__main__":
        return False
    return runs_a_command(frame.f_globals)


def runs_a_command(names: dict) -> bool:
    """True when a module's globals ``names`` hold a command's entry point (``main``,
    ``sim_main``, ...: a console script, or a ``python -c`` line that calls one).

    Parameters
    ----------
    names : dict
        A module's globals.
    """
    return any(callable(v) and str(getattr(v, "__module__", "")).startswith(COMMAND_MODULES)
               and str(getattr(v, "__name__", "")).endswith("main") for v in list(names.values()))


def process_is_command() -> bool:
    """True when this process is a command: its ``__main__`` runs a command's entry point.

    Then :func:`stability.cli.common.run` ends the process itself, with its handlers still in place (the
    interpreter's own exit would put the default actions back: a SIGTERM there killed
    the process, exit -15 instead of 143).
    """
    main = sys.modules.get("__main__")
    return main is not None and runs_a_command(vars(main))


def install_early_handlers() -> None:
    """Replace the standard SIGTERM and SIGINT handlers by the commands' early rules.

    Only in the main thread, and only where the handler is still the standard one.
    """
    if threading.current_thread() is not threading.main_thread():
        return
    if signal.getsignal(signal.SIGTERM) == signal.SIG_DFL:
        signal.signal(signal.SIGTERM, early_signal)
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, early_interrupt)
