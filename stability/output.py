"""Output files written whole or not at all (temporary name, then rename)."""
from __future__ import annotations

import json
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path

FIGURE_FORMATS = (".png", ".svg", ".pdf")


def check_output_path(path, allowed=None, what: str = "output file") -> Path:
    """Raise ValueError if the folder does not exist or the extension is not allowed."""
    p = Path(path)
    if allowed is not None and p.suffix.lower() not in allowed:
        raise ValueError(f"{what} '{path}' has an unknown extension; use one of "
                         + ", ".join(allowed))
    folder = p.parent if str(p.parent) else Path(".")
    if not folder.is_dir():
        raise ValueError(f"{what} '{path}': folder '{folder}' does not exist")
    return p


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def atomic_path(path):
    """Yield a temporary path beside ``path``; rename it to ``path`` only on success."""
    p = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=p.suffix, dir=p.parent or ".")
    os.close(fd)
    try:
        yield tmp
        os.chmod(tmp, 0o666 & ~_umask())       # mkstemp makes 0600; give the usual mode
        os.replace(tmp, p)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def save_figure(fig, path) -> None:
    """Save a matplotlib figure atomically (format from the extension)."""
    p = Path(path)
    with atomic_path(p) as tmp:
        fig.savefig(tmp, format=p.suffix.lstrip(".").lower(), dpi=150)


def write_json(data, path) -> None:
    """Write JSON atomically; ``-`` writes to stdout.

    Compact (no indentation): the C encoder is used, an order of magnitude faster on
    the maps' root arrays; any JSON viewer indents it.
    """
    text = json.dumps(data, allow_nan=False, separators=(",", ":"))
    if str(path) == "-":
        import sys
        sys.stdout.write(text + "\n")
        return
    with atomic_path(path) as tmp:
        Path(tmp).write_text(text + "\n")


def write_plot(result, path, **plot_options) -> None:
    """Draw ``result.plot()`` off-screen (Agg), save it atomically, close it (the commands' step)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    drawn = result.plot(**plot_options)
    fig = getattr(drawn, "figure", drawn)       # plot() returns Axes or a Figure
    try:
        save_figure(fig, path)
    finally:
        plt.close(fig)


def check_outputs(figure=None, json_path=None) -> None:
    """Check a figure path (.png/.svg/.pdf) and a JSON path (or '-') before any work."""
    if figure is not None:
        check_output_path(figure, FIGURE_FORMATS, "--out")
    if json_path and json_path != "-":
        check_output_path(json_path, (".json",), "--json")
