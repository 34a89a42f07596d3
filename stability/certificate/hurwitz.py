"""Whether a real polynomial has every zero in an open half plane: Routh's test, exact.

The coefficients of a double-precision polynomial are rational numbers; Routh's array
(Routh 1877; Gantmacher, The Theory of Matrices II, ch. XV) in exact rational arithmetic
(:class:`fractions.Fraction`) decides without rounding whether every zero of p(s + x)
lies in Re s < 0, i.e. every zero of p in Re s < x.  The shift p(s + x) is formed
exactly too (repeated synthetic division).  A zero on the boundary line, or a first
column that vanishes, answers False: only a strict proof answers True.

The wear loop's bound on Re s (:mod:`stability.wearloop.bound`) needs it: the maximum
modulus principle bounds |Q/D| on a half plane by its sup on the boundary line only if
D has no zero right of the line.
"""
from __future__ import annotations

from fractions import Fraction
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["zeros_left_of"]


def zeros_left_of(coefs: ArrayLike, x: float = 0.0) -> bool:
    """True where every zero of the real polynomial lies in Re s < x (exact, Routh's array).

    Parameters
    ----------
    coefs : array_like of float
        Ascending real coefficients [units of p per unit of s^i]; trailing zeros are
        dropped (the degree is that of the last nonzero coefficient).
    x : float
        The line Re s = x [units of s].

    Returns
    -------
    bool
        Proven: every zero of p has Re < x (a nonzero constant has none: True).  False
        for the zero polynomial, a zero on or right of the line.
    """
    c = np.asarray(coefs, dtype=float)
    if not np.all(np.isfinite(c)):
        return False
    return _routh(tuple(float(v) for v in c), float(x))


@lru_cache(maxsize=4096)
def _routh(c: tuple, x: float) -> bool:
    p = [Fraction(v) for v in c]
    while p and p[-1] == 0:
        p.pop()
    if not p:
        return False
    n = len(p) - 1
    if x != 0.0:                                   # p(s + x): Taylor shift, exact
        fx = Fraction(x)
        for m in range(n):
            for k in range(n - 1, m - 1, -1):
                p[k] += fx * p[k + 1]
    desc = p[::-1]
    if desc[0] < 0:
        desc = [-v for v in desc]
    row0, row1 = desc[0::2], desc[1::2]
    for _ in range(n):
        if not row1 or row1[0] <= 0:
            return False
        nxt = [row0[i + 1] - row0[0] / row1[0] * (row1[i + 1] if i + 1 < len(row1) else 0)
               for i in range(len(row0) - 1)]
        row0, row1 = row1, nxt
    return True
