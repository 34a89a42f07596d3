"""Output files written whole or not at all, and all of a command's files as one transaction.

* :func:`check_output_path` checks a target **before any work**: a name is given,
  the extension is allowed, the folder exists and a file can be created in it,
  the target is not a folder, not a device or other special file, and not on a
  pseudo file system (``/proc``, ``/sys``, ``/dev``).
* :func:`atomic_path` writes one file under a temporary name beside the target
  and renames it over the target only on success.
* :class:`OutputSet` is the commands' transaction: every file is first written to
  its temporary name, then all are renamed together with SIGINT and SIGTERM
  held back, so an interruption at any moment leaves either all the old files
  or all the new ones, and never a temporary file (the commands' ``run`` turns
  SIGTERM into an exception, so the clean-up below runs for it too).
"""
from __future__ import annotations

import json
import math
import os
import signal
import tempfile
import threading
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Callable, Iterator, Sequence

from .errors import ParameterError

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["FIGURE_FORMATS", "same_file", "check_output_path", "check_outputs", "atomic_path",
           "save_figure", "json_text", "write_json", "write_plot", "OutputSet", "remove_temporaries"]

FIGURE_FORMATS = (".png", ".svg", ".pdf")
#: Resolution of raster figures [dots per inch]: sharp on screen and in print, files small.
FIGURE_DPI = 150
#: Pseudo file systems: writing a result file there makes no sense (and /proc/x.json
#: fails only after the work, with the temporary name in the message).
SPECIAL_ROOTS = (Path("/proc"), Path("/sys"), Path("/dev"))
#: The signals held back while the targets are renamed (the commit point).
_HELD = {signal.SIGINT, signal.SIGTERM}

_pending: set[str] = set()        # temporary files not yet renamed or removed
written: list[str] = []           # targets this process has replaced (for the commands' messages)


@contextmanager
def _signals_held():
    """Hold back SIGINT/SIGTERM until the enclosed steps are done, then deliver them.

    The Python-level handlers are swapped for one that only records the signal
    (Python runs signal handlers in the main thread whichever thread the kernel
    picked, so a signal mask would not do: numpy's BLAS threads would take it).
    Outside the main thread nothing can be held and nothing is done.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught = []
    old = {sig: signal.signal(sig, lambda signum, frame: caught.append(signum)) for sig in _HELD}
    try:
        yield
    finally:
        for sig, handler in old.items():
            signal.signal(sig, handler if handler is not None else signal.SIG_DFL)
        if caught:
            signal.raise_signal(caught[0])      # now: the usual handler (KeyboardInterrupt, ...)


def remove_temporaries() -> None:
    """Remove every temporary file this process created and has not renamed yet."""
    with _signals_held():
        for tmp in list(_pending):
            try:
                os.unlink(tmp)
            except FileNotFoundError:
                pass
            _pending.discard(tmp)


def _new_temporary(target: Path) -> str:
    """Create an empty temporary file beside ``target``, registered for clean-up."""
    with _signals_held():        # created and registered together
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=target.suffix,
                                   dir=str(target.parent))
        _pending.add(tmp)
    os.close(fd)
    return tmp


def _discard(tmp: str) -> None:
    with _signals_held():
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        _pending.discard(tmp)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _under_special(p: Path) -> bool:
    try:
        resolved = p.resolve()
    except (OSError, RuntimeError):
        return False
    return any(resolved == root or root in resolved.parents for root in SPECIAL_ROOTS)


def same_file(a: str | os.PathLike, b: str | os.PathLike) -> bool:
    """True when the paths ``a`` and ``b`` name one file.

    Existing files are compared by device and inode (``./``, ``..``, symbolic and hard
    links all resolved); a path that does not exist yet is compared by its resolved name
    (a dangling symbolic link resolves to the file it would create).

    Parameters
    ----------
    a, b : str or Path
        The two paths.

    Returns
    -------
    bool
    """
    try:
        return os.path.samefile(a, b)
    except (OSError, ValueError):
        return os.path.realpath(a) == os.path.realpath(b)


def check_output_path(path: str | os.PathLike, allowed: Sequence[str] | None = None,
                      what: str = "output file") -> Path:
    """Check an output target before any work; raise :class:`ParameterError` if unusable.

    Parameters
    ----------
    path : str or Path
        The target file.
    allowed : sequence of str, optional
        Allowed extensions (lower case, with the dot).
    what : str
        The flag or role named in the message (e.g. ``"--json"``).

    Returns
    -------
    Path

    Raises
    ------
    ParameterError
        Empty name, unknown extension, missing folder, a folder or special file as
        the target, a pseudo file system, or a folder where no file can be created.
    """
    if path is None or str(path).strip() == "":
        raise ParameterError(f"{what} needs a file name, got an empty one")
    p = Path(path)
    if p.is_dir():                 # before the extension: '--json .' is a folder, not a bad name
        raise ParameterError(f"{what} '{path}' is a folder, not a file")
    if allowed is not None and p.suffix.lower() not in allowed:
        raise ParameterError(f"{what} '{path}' has an unknown extension; use one of "
                             + ", ".join(allowed))
    folder = p.parent
    if _under_special(p):
        raise ParameterError(f"{what} '{path}' is on a system pseudo file system "
                             f"({', '.join(str(r) for r in SPECIAL_ROOTS)}); choose a normal folder")
    if not folder.is_dir():
        raise ParameterError(f"{what} '{path}': folder '{folder}' does not exist")
    if p.exists() and not p.is_file():
        raise ParameterError(f"{what} '{path}' exists and is not a regular file")
    try:                          # the real test of "writable": create a file there
        tmp = _new_temporary(p)
    except OSError as exc:
        raise ParameterError(f"{what} '{path}': cannot create a file in folder '{folder}' "
                             f"({exc.strerror})") from None
    _discard(tmp)
    return p


def check_outputs(figure: str | os.PathLike | None = None,
                  json_path: str | os.PathLike | None = None,
                  figure_formats: Sequence[str] = FIGURE_FORMATS,
                  figure_flag: str = "--out") -> None:
    """Check a figure path and a JSON path (or ``-``) before any work.

    Parameters
    ----------
    figure : str or Path, optional
        Figure target; None means no figure.
    json_path : str or Path, optional
        JSON target, ``"-"`` for stdout; None means no JSON was asked for (an empty
        string is refused).
    figure_formats : sequence of str
        Allowed figure extensions (default :data:`FIGURE_FORMATS`).
    figure_flag : str
        The figure's flag, named in messages.

    Raises
    ------
    ParameterError
        Either target is unusable (see :func:`check_output_path`), or both name the same file.
    """
    targets = []
    if figure is not None:
        targets.append(check_output_path(figure, figure_formats, figure_flag))
    if json_path is not None and json_path != "-":
        targets.append(check_output_path(json_path, (".json",), "--json"))
    if len(targets) == 2 and same_file(targets[0], targets[1]):
        raise ParameterError(f"{figure_flag} and --json name the same file '{figure}'")


@contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[str]:
    """Context manager: a temporary path beside ``path``, renamed to ``path`` only on success.

    Parameters
    ----------
    path : str or Path
        The target file.

    Yields
    ------
    str
        The temporary file's path; write the content there.  On an exception the
        temporary file is removed and the target is untouched.
    """
    p = Path(path)
    tmp = _new_temporary(p)
    try:
        yield tmp
        os.chmod(tmp, 0o666 & ~_umask())       # mkstemp makes 0600; give the usual mode
        with _signals_held():
            os.replace(tmp, p)
            _pending.discard(tmp)
            written.append(str(p))
    finally:
        if tmp in _pending:
            _discard(tmp)


def save_figure(fig: Figure, path: str | os.PathLike) -> None:
    """Save a matplotlib figure atomically (format from the extension, 150 dpi).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    path : str or Path
        Target file: ``.png``, ``.svg`` or ``.pdf``.
    """
    p = Path(path)
    with atomic_path(p) as tmp:
        fig.savefig(tmp, format=p.suffix.lstrip(".").lower(), dpi=FIGURE_DPI)


def _finite_or_null(obj):
    """The same data with every non-finite float as None (JSON null: not computed)."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _finite_or_null(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite_or_null(v) for v in obj]
    return obj


def json_text(data, indent: int | None = None) -> str:
    """The JSON text of a result, as the commands write it (``--json``) and ``to_json()`` returns it.

    Compact by default (the C encoder: an order of magnitude faster on the maps' root
    arrays).  A non-finite number (a root Newton's method did not find, an overflowing
    growth over 1000 km) is written as null; JSON has no NaN or infinity.

    Parameters
    ----------
    data : dict or list
        JSON-ready data (a result's ``to_dict()``).
    indent : int, optional
        Indentation [spaces]; None writes one compact line.

    Returns
    -------
    str
        The JSON text, without a final newline.
    """
    seps = (",", ":") if indent is None else (",", ": ")
    try:
        return json.dumps(data, allow_nan=False, separators=seps, indent=indent)
    except ValueError:              # a NaN or inf somewhere: the slower, careful path
        return json.dumps(_finite_or_null(data), allow_nan=False, separators=seps, indent=indent)


def _json_text(data) -> str:
    """:func:`json_text` with the final newline of a file."""
    return json_text(data) + "\n"


def write_json(data: dict | list, path: str | os.PathLike) -> None:
    """Write JSON atomically, compact, non-finite numbers as null (see :func:`_json_text`).

    Parameters
    ----------
    data : dict or list
        JSON-serialisable data.
    path : str or Path
        Target file, or ``"-"`` for stdout.
    """
    text = _json_text(data)
    if str(path) == "-":
        import sys
        sys.stdout.write(text)
        return
    with atomic_path(path) as tmp:
        Path(tmp).write_text(text)


def _draw(result, tmp, fmt, plot_options):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    drawn = result.plot(**plot_options)
    fig = getattr(drawn, "figure", drawn)       # plot() returns Axes or a Figure
    try:
        fig.savefig(tmp, format=fmt, dpi=FIGURE_DPI)
    finally:
        plt.close(fig)


def write_plot(result, path: str | os.PathLike, **plot_options) -> None:
    """Draw ``result.plot()`` off-screen (Agg), save it atomically, close it.

    Parameters
    ----------
    result : object
        Any result with a ``plot(**plot_options)`` method returning Axes or a Figure.
    path : str or Path
        Target file: ``.png``, ``.svg`` or ``.pdf``.
    **plot_options
        Passed to ``result.plot``.
    """
    p = Path(path)
    with atomic_path(p) as tmp:
        _draw(result, tmp, p.suffix.lstrip(".").lower(), plot_options)


class OutputSet:
    """All files of one command, written as one transaction.

    Add the files with :meth:`plot`, :meth:`json` (``-`` goes to stdout after the
    files) or :meth:`file`; :meth:`commit` writes each to a temporary name beside
    its target, then renames them all with SIGINT/SIGTERM held back.  If anything
    fails or is interrupted before that point, every temporary file is removed and
    the old files are untouched; if a rename itself fails, the targets already
    renamed are restored from hard-linked copies of the old files.
    """

    def __init__(self):
        self._items = []          # (target Path, writer(tmp path))
        self._stdout = []

    def plot(self, result, path: str | os.PathLike, **plot_options) -> None:
        """Add a figure of ``result.plot(**plot_options)``, drawn at :meth:`commit`.

        Parameters
        ----------
        result : object
            Any result with a ``plot`` method returning Axes or a Figure.
        path : str or Path
            Target file: ``.png``, ``.svg`` or ``.pdf``.
        **plot_options
            Passed to ``result.plot``.
        """
        p = Path(path)
        fmt = p.suffix.lstrip(".").lower()
        self._items.append((p, lambda tmp: _draw(result, tmp, fmt, plot_options)))

    def json(self, data: dict | list, path: str | os.PathLike) -> None:
        """Add a JSON file (``"-"``: printed to stdout after the files are renamed).

        Parameters
        ----------
        data : dict or list
            JSON-serialisable data; non-finite numbers are written as null.
        path : str or Path
            Target file or ``"-"``.
        """
        if str(path) == "-":
            self._stdout.append(_json_text(data))
        else:
            self._items.append((Path(path), lambda tmp, d=data: Path(tmp).write_text(_json_text(d))))

    def text(self, text: str, path: str | os.PathLike) -> None:
        """Add a text file (e.g. CSV) with the given content.

        Parameters
        ----------
        text : str
            The whole content.
        path : str or Path
            Target file.
        """
        self._items.append((Path(path), lambda tmp, t=text: Path(tmp).write_text(t)))

    def file(self, path: str | os.PathLike, writer: Callable[[str], None]) -> None:
        """Add a file written by ``writer(temporary_path)`` at :meth:`commit`.

        Parameters
        ----------
        path : str or Path
            Target file.
        writer : callable
            ``writer(tmp: str) -> None`` writes the whole content to ``tmp``.
        """
        self._items.append((Path(path), writer))

    def commit(self) -> None:
        """Write every file to its temporary name, then rename them all together.

        JSON for stdout is printed after the renames.

        Raises
        ------
        OSError
            A file could not be written or renamed: every temporary file is removed and
            the targets already renamed are restored (where hard links allow).
        KeyboardInterrupt, Terminated
            Held back during the renames and raised after them.
        """
        temps = []
        backups = []
        try:
            for target, writer in self._items:
                tmp = _new_temporary(target)
                temps.append((tmp, target))
                writer(tmp)
                os.chmod(tmp, 0o666 & ~_umask())
            with _signals_held():                # the commit point
                for _, target in temps:          # keep the old files until all are renamed
                    if target.is_file():
                        bak = _new_temporary(target)
                        os.unlink(bak)
                        try:
                            os.link(target, bak)
                        except OSError:          # no hard links here: no rollback copy
                            _pending.discard(bak)
                            continue
                        backups.append((bak, target))
                done = []
                try:
                    for tmp, target in temps:
                        os.replace(tmp, target)
                        _pending.discard(tmp)
                        done.append(target)
                    written.extend(str(t) for t in done)
                except BaseException:
                    restored = {t: b for b, t in backups}
                    for target in done:
                        if target in restored:
                            os.replace(restored[target], target)
                            _pending.discard(restored[target])
                        else:
                            os.unlink(target)
                    raise
        finally:
            for tmp, _ in temps + backups:
                if tmp in _pending:
                    _discard(tmp)
        import sys
        for text in self._stdout:
            sys.stdout.write(text)
