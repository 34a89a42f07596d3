"""Polynomials with ascending coefficients along the last axis: value, derivative, product.

The one Horner evaluation every layer uses: the delay-system root engine
(:mod:`stability.delay`), the characteristic matrix (:mod:`stability.characteristic`)
and the bounds of the certified counts (:mod:`stability.certify`,
:mod:`stability.wearloop.contour`).  Coefficient ``c[..., i]`` multiplies ``s**i``; leading
axes broadcast, so a batch of rows is evaluated at once (``c[:, None, :]`` against
points of shape ``(rows, m)``).

The row helpers of the batches (:class:`stability.characteristic.WearLoopBatch`) live
here too: padding, per-row compaction, per-row roots (companion eigenvalues), the
rescaling to normalised frequency and per-row Horner on points of the row's own.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["polyval", "polyder", "polymul", "pad", "compact_rows", "polyroots_rows", "scale_to_rotation",
           "polyval_rows"]


def polyval(c: np.ndarray, s: ArrayLike) -> np.ndarray:
    """Evaluate polynomials with ascending coefficients ``c[..., i]`` at ``s`` (Horner).

    Parameters
    ----------
    c : np.ndarray
        Ascending coefficients along the last axis (units of the polynomial per unit
        of ``s`` to the power i); leading axes broadcast against ``s``.
    s : array_like
        Evaluation points, real or complex (any unit consistent with ``c``).

    Returns
    -------
    np.ndarray
        sum_i c[..., i] * s**i, shape ``broadcast(c.shape[:-1], s.shape)``.
    """
    n = c.shape[-1]
    if n == 1:
        return c[..., 0] * np.ones_like(s)
    out = c[..., -1] * s + c[..., -2]
    for i in range(n - 3, -1, -1):
        out = out * s + c[..., i]
    return out


def polyder(c: np.ndarray) -> np.ndarray:
    """Derivative of ascending-coefficient polynomials along the last axis.

    Parameters
    ----------
    c : np.ndarray
        Ascending coefficients along the last axis, length n.

    Returns
    -------
    np.ndarray
        Ascending coefficients of the derivative, length n - 1 (zeros of length 1 for a
        constant).
    """
    n = c.shape[-1]
    if n == 1:
        return np.zeros_like(c)
    return c[..., 1:] * np.arange(1, n)


def polymul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Product of ascending-coefficient polynomials (broadcast over leading axes).

    Parameters
    ----------
    a, b : np.ndarray
        Ascending real coefficients along the last axis, lengths na and nb.

    Returns
    -------
    np.ndarray
        Ascending coefficients of a*b, length na + nb - 1.
    """
    na, nb = a.shape[-1], b.shape[-1]
    shape = np.broadcast_shapes(a.shape[:-1], b.shape[:-1]) + (na + nb - 1,)
    out = np.zeros(shape)
    for i in range(na):
        out[..., i:i + nb] += a[..., i:i + 1] * b
    return out


def pad(c: np.ndarray, n: int) -> np.ndarray:
    """Ascending coefficients padded with zeros to length n along the last axis.

    Parameters
    ----------
    c : np.ndarray
        Ascending coefficients along the last axis, length <= n.
    n : int
        Target length.

    Returns
    -------
    np.ndarray
        ``c`` followed by zeros, length n along the last axis.
    """
    out = np.zeros(c.shape[:-1] + (n,))
    out[..., :c.shape[-1]] = c
    return out


def compact_rows(keep: np.ndarray, *arrays: np.ndarray, fills, min_width: int = 0) -> tuple:
    """Per row, move the kept entries to the front (in order) and cut to the widest row.

    Parameters
    ----------
    keep : np.ndarray of bool, shape (n, m)
        Which entries of each row to keep.
    *arrays : np.ndarray, shape (n, m)
        Arrays compacted alike (e.g. roots and their residuals).
    fills : sequence
        One fill value per array for the slots of rows shorter than the widest.
    min_width : int, optional
        Keep at least this many columns.

    Returns
    -------
    tuple of np.ndarray
        One array per input, shape (n, width), width = max(min_width, most kept in a row).
    """
    width = max(min_width, int(keep.sum(axis=1).max(initial=0)))
    order = np.argsort(~keep, axis=1, kind="stable")[:, :width]
    kept = np.take_along_axis(keep, order, axis=1)
    return tuple(np.where(kept, np.take_along_axis(a, order, axis=1), f) for a, f in zip(arrays, fills))


def polyroots_rows(c: np.ndarray) -> np.ndarray:
    """Roots of each row polynomial, from the eigenvalues of its companion matrix.

    Parameters
    ----------
    c : np.ndarray, shape (n, deg + 1)
        Ascending coefficients, one polynomial per row; the leading one must be nonzero.

    Returns
    -------
    np.ndarray, complex, shape (n, deg)
        The roots of each row (units of the polynomial's variable).
    """
    lead = c[:, -1:]
    deg = c.shape[-1] - 1
    if deg == 0:                           # a constant: no roots (a vehicle whose K is a constant)
        return np.zeros((c.shape[0], 0), dtype=complex)
    comp = np.zeros((c.shape[0], deg, deg))
    comp[:, 0, :] = -(c[:, :-1] / lead)[:, ::-1]
    comp[:, np.arange(1, deg), np.arange(deg - 1)] = 1.0
    return np.linalg.eigvals(comp)


def scale_to_rotation(c: np.ndarray, Omega: ArrayLike) -> np.ndarray:
    """Coefficients in normalised s from physical ones: c_i * Omega**i (eqs. 3.23-3.27).

    Parameters
    ----------
    c : np.ndarray
        Ascending coefficients in lambda [rad/s] along the last axis.
    Omega : array_like
        Rotation speed [rad/s]; broadcasts against ``c.shape[:-1]``.

    Returns
    -------
    np.ndarray
        Ascending coefficients in s [1/rad] (lambda = Omega*s).
    """
    Omega = np.asarray(Omega, dtype=float)[..., None]
    return c * Omega ** np.arange(c.shape[-1])


def polyval_rows(c: np.ndarray, S: np.ndarray) -> np.ndarray:
    """Evaluate row polynomials at points of their own row (Horner, in place).

    Parameters
    ----------
    c : np.ndarray, shape (n, deg + 1)
        Ascending coefficients, one polynomial per row (units of the polynomial per
        unit of ``S`` to the power i).
    S : np.ndarray, shape (n, m)
        Evaluation points of each row, real or complex.

    Returns
    -------
    np.ndarray, shape (n, m)
        sum_i c[r, i] * S[r, :]**i for each row r, dtype of ``S``.
    """
    out = np.empty_like(S)
    out[...] = c[:, None, -1]
    for i in range(c.shape[-1] - 2, -1, -1):
        out *= S
        out += c[:, None, i]
    return out
