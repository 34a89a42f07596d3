"""Every real zero of a real analytic function on an interval, isolated and proven.

f is analytic near the real interval [a, b] and real on it, f(conj z) = conj f(z).  The
interval is cut into segments; the segment [c - h, c + h] is covered by the disc
|z - c| <= h, on which the caller's ``data(c, h, rows)`` gives f(c), f'(c), bounds e0, e1
of their rounding errors and a bound M2 of |f''| (the data of the layer's Rouche test,
:func:`.rouche.rouche_disc`).  Each segment is then

* **free of zeros** where |f(c)| - e0 > h*(|f'(c)| + e1) + h^2*M2/2 (Taylor's theorem:
  |f(z) - f(c)| is below the right side on the disc);
* **one zero** where Rouche's test holds: exactly one zero in the disc, and, the disc
  being symmetric about the real axis and f real, that zero is real (a complex one
  would bring its conjugate); it lies in the open segment, since the test proves f != 0
  on the circle;
* otherwise halved, up to :data:`REAL_LEVELS` times (then the row is not proven).

Neighbouring discs touch only at their common end point, where neither test lets a
zero lie, so no zero is counted twice and none between segments is missed: the count
is proven, not sampled.  The tests compare with :func:`.rounding.certainly_below`.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .rouche import rouche_disc
from .rounding import certainly_below, upper

__all__ = ["RealZeros", "real_zeros", "REAL_LEVELS", "REAL_MAX_SEGMENTS"]

REAL_LEVELS = 60            # halvings of a segment at most
REAL_MAX_SEGMENTS = 2_000_000   # open segments at once (memory), beyond them the rows are not proven


@dataclass
class RealZeros:
    """The real zeros of f on each row's interval.

    Attributes
    ----------
    count : np.ndarray of int (R,)
        Zeros in the interval, proven (-1: not proven).
    row : np.ndarray of int
        Row of each isolated zero.
    lo, hi : np.ndarray
        Its isolating segment: exactly one zero in the open interval (lo, hi), and f(lo),
        f(hi) of opposite signs [units of x].
    """

    count: np.ndarray
    row: np.ndarray
    lo: np.ndarray
    hi: np.ndarray


def real_zeros(data: Callable, a: np.ndarray, b: np.ndarray, rows: np.ndarray | None = None,
               n_start: int = 1) -> RealZeros:
    """Isolate and count the real zeros of f on [a_r, b_r] for every row (module docstring).

    Parameters
    ----------
    data : callable
        ``data(c, h, rows) -> (f0, f1, e0, e1, M2)`` at the centres c (real), radii h,
        for the given rows (each entry its own row); f0, f1 may be complex with zero
        imaginary part.
    a, b : np.ndarray (R,)
        Ends of each row's interval, a < b [units of x].
    rows : np.ndarray of int (R,), optional
        The row labels passed to ``data`` (default 0..R-1).
    n_start : int
        Segments per row to start from (equal lengths).

    Returns
    -------
    RealZeros
    """
    a, b = np.asarray(a, float), np.asarray(b, float)
    R = a.size
    labels = np.arange(R) if rows is None else np.asarray(rows)
    t = np.linspace(0.0, 1.0, n_start + 1)
    edges = a[:, None] + (b - a)[:, None] * t[None, :]
    edges[:, -1] = b
    seg = np.repeat(np.arange(R), n_start)
    lo, hi = edges[:, :-1].ravel(), edges[:, 1:].ravel()
    count = np.zeros(R, int)
    failed = np.zeros(R, bool)
    out_r, out_lo, out_hi = [], [], []
    for level in range(REAL_LEVELS + 1):
        if seg.size == 0:
            break
        c = 0.5 * (lo + hi)
        h = upper(np.maximum(c - lo, hi - c), 2)         # the disc covers [lo, hi]
        f0, f1, e0, e1, M2 = data(c, h, labels[seg])
        af0, af1 = np.abs(f0), np.abs(f1)
        with np.errstate(invalid="ignore", over="ignore"):
            free = certainly_below(h * (af1 + e1) + 0.5 * h * h * M2, af0 - e0)
        one = ~free & rouche_disc(f0, f1, e0, e1, M2, h) & np.isfinite(af0)
        np.add.at(count, seg[one], 1)
        out_r.append(seg[one])
        out_lo.append(lo[one])
        out_hi.append(hi[one])
        rest = ~free & ~one
        if level == REAL_LEVELS or rest.sum() > REAL_MAX_SEGMENTS:
            failed[seg[rest]] = True
            break
        seg, lo, hi, c = seg[rest], lo[rest], hi[rest], c[rest]
        seg, lo, hi = np.concatenate([seg, seg]), np.concatenate([lo, c]), np.concatenate([c, hi])
    count[failed] = -1
    cat = lambda x, dt: np.concatenate(x).astype(dt) if x else np.zeros(0, dt)
    return RealZeros(count=count, row=cat(out_r, int), lo=cat(out_lo, float), hi=cat(out_hi, float))
