"""Polynomials with ascending coefficients along the last axis: value, derivative, product.

The one Horner evaluation every layer uses: the delay-system root engine
(:mod:`stability.delay`), the characteristic matrix (:mod:`stability.characteristic`)
and the bounds of the certified counts (:mod:`stability.certify`,
:mod:`stability.counting`).  Coefficient ``c[..., i]`` multiplies ``s**i``; leading
axes broadcast, so a batch of rows is evaluated at once (``c[:, None, :]`` against
points of shape ``(rows, m)``).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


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
