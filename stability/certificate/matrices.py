"""det of a stack of evaluated matrices with bounded entries: the layer's values (:mod:`.evaluator`).

A characteristic function f(s) = det Z(s) whose matrix is evaluated entry by entry by its
own structured formula (not from polynomial coefficients, :mod:`.determinant`) gives, at
each point, Z, Z' = dZ/ds and an a-priori bound E of the entries' absolute rounding errors
(the model of :mod:`.rounding`).  This module turns them into the layer's :class:`Values`:

* log|det Z| and arg det Z: closed form for n = 2 (ad - bc), batched LU
  (``numpy.linalg.slogdet``) otherwise;
* f'/f = trace(Z^-1 Z') (Jacobi's formula);
* the relative rounding bound, to first order as in :mod:`.determinant`:
  |d det / det| = |trace(Z^-1 dZ)| <= sum_ij |Z^-1_ji| (E_ij + n*ROUND*|Z_ij|), the second
  term the determinant's own rounding (LU with partial pivoting; for n = 2 it covers the
  two products and the difference of ad - bc).  Being first order (and formed with the
  computed inverse) it is a bound where it is small; the layer trusts a value only below
  RESOLVE and redoes the others in mpmath.

:func:`cofactor_bound` gives the absolute bound of the same propagation without an inverse
(Hadamard's inequality on the cofactors), for points where double precision finds det Z
numerically zero and the value is redone in mpmath (:class:`~.evaluator.Resolver`).
"""
from __future__ import annotations

import numpy as np

from .evaluator import Values
from .rounding import ROUND

__all__ = ["determinant_values", "cofactor_bound"]


def determinant_values(Z: np.ndarray, dZ: np.ndarray, E: np.ndarray) -> Values:
    """log|det Z|, arg det Z, trace(Z^-1 Z') and the relative rounding bound, per matrix.

    Parameters
    ----------
    Z : np.ndarray complex (N, n, n)
        The evaluated matrices [units of the entries].
    dZ : np.ndarray complex (N, n, n)
        Their derivatives dZ/ds [units of the entries per unit of s].
    E : np.ndarray float (N, n, n)
        Bounds of the entries' absolute rounding errors [units of the entries].

    Returns
    -------
    Values
        One per matrix; where det Z is numerically 0 (or not finite): log|f| = -inf,
        f'/f = inf and relerr = inf (double precision cannot decide there).
    """
    N, n, _ = Z.shape
    logabs = np.full(N, -np.inf)
    phase = np.zeros(N)
    dlog = np.full(N, np.inf + 0j)
    relerr = np.full(N, np.inf)
    if n == 2:                        # Z^-1 = [[d, -b], [-c, a]]/f written out
        a, b, c, d = Z[:, 0, 0], Z[:, 0, 1], Z[:, 1, 0], Z[:, 1, 1]
        f = a * d - b * c
        ok = np.isfinite(f) & (f != 0)
        Ep = E + 2 * ROUND * np.abs(Z)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            af = np.abs(f)
            dl = (d * dZ[:, 0, 0] - b * dZ[:, 1, 0] - c * dZ[:, 0, 1] + a * dZ[:, 1, 1]) / f
            re = (np.abs(d) * Ep[:, 0, 0] + np.abs(c) * Ep[:, 0, 1] + np.abs(b) * Ep[:, 1, 0]
                  + np.abs(a) * Ep[:, 1, 1]) / af
            logabs[ok] = np.log(af[ok])
        phase[ok] = np.angle(f[ok])
        dlog[ok], relerr[ok] = dl[ok], re[ok]
    else:
        sign, ld = np.linalg.slogdet(Z)
        ok = (sign != 0) & np.isfinite(ld)
        if np.any(ok):
            inv = np.linalg.inv(Z[ok])
            logabs[ok] = ld[ok]
            phase[ok] = np.angle(sign[ok])
            dlog[ok] = np.einsum("Nij,Nji->N", inv, dZ[ok])
            ainvT = np.abs(inv).transpose(0, 2, 1)
            relerr[ok] = np.einsum("Nij,Nij->N", ainvT, E[ok] + n * ROUND * np.abs(Z[ok]))
    relerr = np.where(np.isfinite(relerr), relerr, np.inf)
    return Values(logabs, phase, dlog, relerr)


def cofactor_bound(Z: np.ndarray, E: np.ndarray) -> np.ndarray:
    """Absolute bound of det's rounding: sum_ij (E_ij + n*ROUND*|Z_ij|) * (bound of |cofactor_ij|).

    The cofactor of (i, j) is a determinant of Z without row i: by Hadamard's inequality at
    most the product of the other rows' 2-norms (entries enlarged by E).  This is the
    propagation of :func:`determinant_values` (Z^-1 = cofactors^T / det) without the
    inverse, for matrices that are singular to double precision.

    Parameters
    ----------
    Z : np.ndarray complex (N, n, n)
        The evaluated matrices.
    E : np.ndarray float (N, n, n)
        Bounds of the entries' absolute rounding errors.

    Returns
    -------
    np.ndarray float (N,)
        Bound of |computed det - det| [units of the determinant].
    """
    n = Z.shape[-1]
    rows = np.sqrt(np.sum((np.abs(Z) + E) ** 2, axis=-1))              # (N, n)
    others = np.stack([np.prod(np.delete(rows, i, axis=-1), axis=-1) for i in range(n)], -1)
    return np.sum((E + n * ROUND * np.abs(Z)).sum(axis=-1) * others, axis=-1)
