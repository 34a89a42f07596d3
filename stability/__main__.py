"""``python -m stability``: run any command of the package, or list them.

``python -m stability COMMAND [ARGUMENTS]`` runs COMMAND (``stability-map`` or its
short form ``map``; see :data:`stability.cli.COMMANDS`) exactly as its console script
does; without a command it lists them.  ``--version`` prints the version.
"""
# PYTHON_ARGCOMPLETE_OK
from __future__ import annotations

import sys

from .cli import common  # noqa: F401  (the commands' signal rules from the first moment)

__all__ = ["main"]


def _usage() -> str:
    from . import __version__
    from .cli import COMMANDS
    width = max(len(n) for n in COMMANDS)
    lines = [f"usage: python -m stability COMMAND [ARGUMENTS]   (polywear {__version__})", "",
             "commands (each also installed as a console script; COMMAND --help for its flags):"]
    lines += [f"  {name:<{width}}  {what}" for name, (_, what) in COMMANDS.items()]
    lines += ["", "a short form works too: python -m stability map --vmin 10 --vmax 130",
              "every model command lists the model's parameters with --list-parameters"]
    return "\n".join(lines)


def _command(name: str):
    """The entry point of COMMAND ``name`` (``stability-map`` or ``map``), or None."""
    from importlib import import_module

    from .cli import COMMANDS
    full = name if name in COMMANDS else next(
        (n for n in COMMANDS if n.split("-", 1)[1] == name or n == f"stability-{name}"), None)
    if full is None:
        return None
    module, function = COMMANDS[full][0].split(":")
    return getattr(import_module(module), function)


def main(argv: list[str] | None = None) -> int:
    """Run ``python -m stability``.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``): a command and its arguments.

    Returns
    -------
    int
        The command's exit status; 0 for the list or ``--version``; 2 for an unknown
        command.
    """
    argv = sys.argv[1:] if argv is None else list(argv)
    if not argv or argv[0] in ("-h", "--help"):
        print(_usage())
        return 0
    if argv[0] == "--version":
        from .cli.common import version_line
        print(version_line("python -m stability"))
        return 0
    entry = _command(argv[0])
    if entry is None:
        import difflib

        from .cli import COMMANDS
        names = list(COMMANDS) + [n.split("-", 1)[1] for n in COMMANDS]
        near = difflib.get_close_matches(argv[0], names, n=1, cutoff=0.5)
        hint = f"; did you mean '{near[0]}'?" if near else ""
        sys.stderr.write(f"python -m stability: error: unknown command '{argv[0]}'{hint} "
                         f"(commands: {', '.join(COMMANDS)})\n")
        return 2
    return entry(argv[1:])


if __name__ == "__main__":
    sys.exit(main())
