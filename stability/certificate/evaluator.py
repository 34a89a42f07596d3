"""The evaluator protocol of the certificate layer, and its double/mpmath resolver.

A characteristic function of the layer (scalar, or det of an n x n matrix; one per
*row*: a speed, a parameter set) is anything that gives, at many points at once,

* ``values(s, rows) -> Values``: log|f|, arg f, f'/f and a-priori bound of the relative
  rounding error of f (the absolute bound over |f|; the rounding model of
  :mod:`.rounding`), in double precision, vectorised over points and rows;
* ``values_mp(s, rows, dps) -> Values``: the same in mpmath at ``dps`` digits (a Python
  loop, for the few points double precision cannot decide).

Values are in logarithmic form because a determinant of a polynomial matrix at
|s| ~ 1e3 is far outside the double range, while the argument principle needs only
arg f and Newton's method only f'/f.  Functions that also take part in the Rouche
disc test (:mod:`.rouche`) give ``rouche_data``; those that take part in the mpmath
polish and Krawczyk proof (:mod:`.mpproof`) give an mpmath function of one row with
``F(s)``, ``dF(s)`` and ``scale(s)`` in a point or interval context.

:class:`Resolver` wraps any such function: double precision first, mpmath at the
precisions :data:`~.rounding.MP_DPS` where the rounding bound exceeds
:data:`~.rounding.RESOLVE`.  The argument-principle counter (:mod:`.argument`) calls it.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from .rounding import MP_DPS, RESOLVE

__all__ = ["CharacteristicFunction", "Values", "Resolver"]


@dataclass
class Values:
    """log|f|, arg f, f'/f and the relative rounding bound at each point.

    All arrays have the flattened shape of the evaluation points.

    Attributes
    ----------
    logabs : ndarray of float
        log|f(s)| [-] (natural log; -inf at an exact zero).
    phase : ndarray of float
        arg f(s) [rad], in [-pi, pi].
    dlog : ndarray of complex
        f'(s)/f(s) [units of 1/s] (inf at an exact zero).
    relerr : ndarray of float
        A-priori bound of the relative rounding error of f(s) [-] (inf where unknown).
    """

    logabs: np.ndarray
    phase: np.ndarray
    dlog: np.ndarray
    relerr: np.ndarray

    def take(self, idx: np.ndarray) -> Values:
        """The values at the points ``idx``.

        Parameters
        ----------
        idx : ndarray of int or bool
            Points to keep.

        Returns
        -------
        Values
        """
        return Values(self.logabs[idx], self.phase[idx], self.dlog[idx], self.relerr[idx])

    def put(self, idx: np.ndarray, other: Values) -> None:
        """Overwrite the values at the points ``idx`` with ``other`` (in place).

        Parameters
        ----------
        idx : ndarray of int
            Points to overwrite.
        other : Values
            New values, one per index.
        """
        self.logabs[idx], self.phase[idx] = other.logabs, other.phase
        self.dlog[idx], self.relerr[idx] = other.dlog, other.relerr

    @staticmethod
    def concatenate(parts: list) -> Values:
        """Values of several blocks of points, in order.

        Parameters
        ----------
        parts : list of Values
            The blocks.

        Returns
        -------
        Values
        """
        return Values(*(np.concatenate([getattr(p, k) for p in parts])
                        for k in ("logabs", "phase", "dlog", "relerr")))


class CharacteristicFunction(Protocol):
    """What the layer needs of a characteristic function (see the module docstring)."""

    def values(self, s: np.ndarray, rows: np.ndarray | None) -> Values:
        """Double-precision values at the points ``s`` of the rows ``rows``.

        Parameters
        ----------
        s : ndarray complex (N,)
            Points of the s-plane [1/time unit].
        rows : ndarray int (N,) or None
            Row of each point (None: the only row).

        Returns
        -------
        Values
        """

    def values_mp(self, s: np.ndarray, rows: np.ndarray | None, dps: int) -> Values:
        """mpmath values at ``dps`` digits.

        Parameters
        ----------
        s : ndarray complex (N,)
            Points [1/time unit].
        rows : ndarray int (N,) or None
            Row of each point.
        dps : int
            Decimal digits [-].

        Returns
        -------
        Values
        """


class Resolver:
    """f at many points: double precision first, mpmath where the rounding bound says it cannot decide.

    A point whose relative rounding bound exceeds :data:`~.rounding.RESOLVE` is evaluated
    again in mpmath at each precision of :data:`~.rounding.MP_DPS` in turn until its
    bound is below RESOLVE.  One resolver is shared by every contour of a solve.

    Parameters
    ----------
    function : CharacteristicFunction
        The characteristic function(s).

    Attributes
    ----------
    mp_count : int
        Points evaluated in mpmath so far [-].
    """

    def __init__(self, function: CharacteristicFunction):
        self.fn = function
        self.mp_count = 0

    def __call__(self, s: np.ndarray, rows: np.ndarray | None = None) -> tuple[Values, np.ndarray]:
        """Values at the points ``s`` and where even mpmath could not decide.

        Parameters
        ----------
        s : ndarray complex (N,)
            Points [1/time unit].
        rows : ndarray int (N,), optional
            Row of each point (None: the only row).

        Returns
        -------
        values : Values
            With mpmath values where double precision could not decide.
        unresolved : ndarray bool (N,)
            True where the rounding bound stays above RESOLVE at every precision.
        """
        s = np.asarray(s, complex).ravel()
        v = self.fn.values(s, rows)
        bad = ~(v.relerr <= RESOLVE)
        for dps in MP_DPS:
            if not np.any(bad):
                break
            idx = np.flatnonzero(bad)
            w = self.fn.values_mp(s[idx], None if rows is None else np.asarray(rows)[idx], dps)
            self.mp_count += idx.size
            v.put(idx, w)
            bad[idx] = ~(w.relerr <= RESOLVE)
        return v, bad
