"""Drawing a rational fit against its data: magnitude and phase per entry (:theory:`receptance`).

Compute first, draw second: :meth:`stability.fit.RationalFit.plot` and
:meth:`stability.rail.RailFit.plot` hand over here; matplotlib is imported inside.
"""
from __future__ import annotations

import math
import textwrap

import numpy as np

__all__ = ["plot_fit", "ENTRIES_MAX"]

ENTRIES_MAX = 6          # at most this many entries (columns) are drawn: the upper triangle first


def _entries(data: np.ndarray) -> list[tuple[int, int]]:
    """The entries worth drawing: upper triangle, not identically zero, distinct from those drawn."""
    p = data.shape[-1]
    q = data.shape[-2]
    out = []
    for i in range(q):
        for j in range(p):
            if q == p and j < i:
                continue
            col = data[:, i, j]
            if not np.any(col):
                continue
            if any(np.array_equal(col, data[:, a, b]) for a, b in out):
                continue
            out.append((i, j))
    return out[:ENTRIES_MAX]


def _broken(deg: np.ndarray) -> np.ndarray:
    """A phase curve with NaN where it wraps from +180 to -180 deg (no vertical lines)."""
    out = deg.astype(float).copy()
    jump = np.flatnonzero(np.abs(np.diff(out)) > 180.0)
    out[jump] = np.nan
    return out


def plot_fit(fit, ax=None):
    """Data (dots) and fit (line) per receptance entry: |R| [m/N] and phase [deg] against f [Hz].

    Parameters
    ----------
    fit : RationalFit or RailFit
        Anything with ``frequency_hz``, ``data`` (nf, p, p), ``receptance(lam)`` and ``report``.
    ax : array of matplotlib Axes, optional
        2 x n axes (magnitude row, phase row), n the entries drawn; new ones by default.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    f = np.asarray(fit.frequency_hz, dtype=float)
    data = np.asarray(fit.data)
    entries = _entries(data)
    n = max(len(entries), 1)
    if ax is None:
        fig, ax = plt.subplots(2, n, figsize=(3.6 * n + 1.0, 5.6), sharex=True, squeeze=False,
                               constrained_layout=True)
    else:
        ax = np.asarray(ax).reshape(2, -1)
        fig = ax[0, 0].figure
    fd = np.geomspace(max(f[0], f[-1] * 1e-4) if f[0] <= 0 else f[0], f[-1], 1200)
    Rf = fit.receptance(2j * math.pi * fd)
    rep = fit.report
    for c, (i, j) in enumerate(entries):
        a_mag, a_ph = ax[0, c], ax[1, c]
        a_mag.loglog(fd, np.abs(Rf[:, i, j]), "-", lw=2.2, color="C1", alpha=0.8,
                     label=f"fit (order {rep.order})")
        a_mag.loglog(f, np.abs(data[:, i, j]), ".", ms=2.5, color="k", label="data")
        a_ph.semilogx(fd, _broken(np.degrees(np.angle(Rf[:, i, j]))), "-", lw=2.2, color="C1", alpha=0.8)
        a_ph.semilogx(f, np.degrees(np.angle(data[:, i, j])), ".", ms=2.5, color="k")
        a_mag.set_title(f"R$_{{{i + 1}{j + 1}}}$")
        a_ph.set_xlabel("frequency [Hz]")
        a_ph.set_ylim(-185, 185)
        a_ph.set_yticks([-180, -90, 0, 90, 180])
        for a in (a_mag, a_ph):
            a.grid(True, which="both", alpha=0.3)
    ax[0, 0].set_ylabel("|receptance| [m/N]")
    ax[1, 0].set_ylabel("phase [deg]")
    ax[0, 0].legend(loc="lower left", fontsize=8)
    fig.suptitle("\n".join(textwrap.wrap(rep.statement(), 40 * n + 30)), fontsize=9)
    return fig
