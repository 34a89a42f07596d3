"""Run a script of ``examples/`` inside the gallery (not an example itself: ``_`` names are skipped).

The scripts in ``examples/`` write their figures into ``docs/`` for the README and close
them.  In the gallery they should show their figures instead and leave the repository
alone, so :func:`run_example` runs the script as ``__main__`` with figure writing into the
repository and closing figures turned off; sphinx-gallery then collects the open figures.
A gallery page for ``examples/NAME.py`` is then three lines (see ``plot_general_wear_loop.py``).
"""
from __future__ import annotations

import contextlib
import pathlib
import runpy

import matplotlib.pyplot as plt
from matplotlib.figure import Figure

EXAMPLES = pathlib.Path(__file__).resolve().parents[1]
REPOSITORY = EXAMPLES.parent


@contextlib.contextmanager
def _figures_kept():
    """Within the block: no figure file is written into the repository, none is closed."""
    import stability.output as output

    saved = (output.save_figure, Figure.savefig, plt.close)

    def savefig(fig, fname, *args, **kwargs):
        try:
            inside = pathlib.Path(fname).resolve().is_relative_to(REPOSITORY)
        except TypeError:           # a file object: not a path in the repository
            inside = False
        if not inside:
            saved[1](fig, fname, *args, **kwargs)

    output.save_figure = lambda fig, path, *args, **kwargs: savefig(fig, path)
    Figure.savefig = savefig
    plt.close = lambda *args, **kwargs: None
    try:
        yield
    finally:
        output.save_figure, Figure.savefig, plt.close = saved


def run_example(name: str) -> dict:
    """Run ``examples/<name>`` as ``__main__`` with its figures kept open for the gallery.

    Parameters
    ----------
    name : str
        File name of the script in ``examples/`` (e.g. ``"general_wear_loop.py"``).

    Returns
    -------
    dict
        The script's globals after the run.
    """
    with _figures_kept():
        return runpy.run_path(str(EXAMPLES / name), run_name="__main__")
