"""Rouche's theorem on a disc with the linear Taylor polynomial (the layer's one disc test).

If f is analytic on the disc |s - s0| <= rho and

    |f(s0)| + e0 + rho^2 * M2 / 2  <  rho * (|f'(s0)| - e1),

where M2 bounds |f''| on the disc and e0, e1 bound the rounding errors of the
computed f(s0), f'(s0), then |f(s) - L(s)| <= rho^2*M2/2 < |L(s)| on the circle for the
linear polynomial L(s) = f(s0) + f'(s0)*(s - s0), whose only zero lies inside: f has
exactly one zero in the disc.  The characteristic functions supply f(s0), f'(s0), e0, e1
and M2 (their ``rouche_data``); :func:`rouche_disc` decides, the inequality itself
compared against the rounding of its two sides (:func:`.rounding.certainly_below`).

The bound M2 comes from the exact Taylor coefficients of the polynomials at s0
(:func:`taylor_coefficients`, repeated synthetic division) and
|p^(j)(s)| <= sum_i |p^(j + i)(s0)| rho^i / i! on the disc (:func:`derivative_majorants`).
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .rounding import TAYLOR_BOUND_MARGIN, certainly_below, rounding_bound

__all__ = ["rouche_disc", "taylor_coefficients", "derivative_majorants"]


def rouche_disc(f0: ArrayLike, f1: ArrayLike, e0: ArrayLike, e1: ArrayLike, M2: ArrayLike,
                rho: ArrayLike) -> np.ndarray:
    """Rouche's test: True where the disc |s - s0| <= rho provably holds exactly one zero.

    Parameters
    ----------
    f0, f1 : array_like complex
        f(s0) and f'(s0) as computed [units of f, units of f per unit of s].
    e0, e1 : array_like float
        Bounds of their rounding errors [same units].
    M2 : array_like float
        Bound of |f''| on the disc [units of f per unit of s squared].
    rho : array_like float
        Disc radii [units of s].

    Returns
    -------
    ndarray bool
        The test holds (and rho > 0).
    """
    rho = np.asarray(rho, float)
    with np.errstate(invalid="ignore", over="ignore"):
        return certainly_below(np.abs(f0) + e0 + 0.5 * rho ** 2 * M2, rho * (np.abs(f1) - e1)) & (rho > 0)


def taylor_coefficients(c: ArrayLike, s0: ArrayLike, rounding: bool = False):
    """Taylor coefficients t[..., m] = p^(m)(s0)/m! of polynomials at points (Horner shift).

    Parameters
    ----------
    c : array_like (..., d + 1)
        Ascending coefficients [units of p per unit of s^i].
    s0 : array_like complex
        Expansion points [units of s], broadcast against ``c.shape[:-1]``.
    rounding : bool
        Also return bounds of the coefficients' rounding errors: synthetic division of
        degree d is Horner's rule for p^(m)/m!, whose majorant is the Taylor coefficient of
        sum |c_i| x^i at |s0| (the layer's model, growth 2d + 2).

    Returns
    -------
    ndarray complex (broadcast shape, d + 1)
        The Taylor coefficients at s0.
    ndarray (broadcast shape, d + 1)
        With ``rounding``: bounds of |computed t_m - exact t_m|.
    """
    c = np.asarray(c)
    s0 = np.asarray(s0, complex)
    shape = np.broadcast_shapes(c.shape[:-1], s0.shape)
    d = c.shape[-1] - 1
    # coefficient axis first: each step works on contiguous rows (the same arithmetic)
    t = np.array(np.moveaxis(np.broadcast_to(c, shape + (d + 1,)), -1, 0), dtype=complex)
    z = np.broadcast_to(s0, shape)
    for m in range(d):                         # repeated synthetic division
        for k in range(d - 1, m - 1, -1):
            t[k] += z * t[k + 1]
    t = np.moveaxis(t, 0, -1)
    if not rounding:
        return t
    maj = taylor_coefficients(np.abs(c), np.abs(s0)).real
    return t, rounding_bound(maj, 2.0 * d + 2.0)


def derivative_majorants(t: np.ndarray, rho: ArrayLike, count: int) -> list:
    """Bounds of |p^(j)(s)| on |s - s0| <= rho, j < count, from the Taylor coefficients at s0.

    sum_i |t_(j + i)| (j + i)!/i! rho^i (no factorials formed: 200! overflows a double),
    with a relative margin :data:`~.rounding.TAYLOR_BOUND_MARGIN` for its own rounding.

    Parameters
    ----------
    t : ndarray complex (..., d + 1)
        Taylor coefficients at s0 (:func:`taylor_coefficients`).
    rho : array_like float
        Radii [units of s], broadcast against ``t.shape[:-1]``.
    count : int
        Number of derivative orders [-].

    Returns
    -------
    list of ndarray
        ``count`` bounds, orders 0..count-1 [units of p per unit of s^j].
    """
    at = np.abs(t)
    d = t.shape[-1] - 1
    r = np.asarray(rho, float)[..., None]
    out = []
    for order in range(count):
        if order > d:
            out.append(np.zeros(np.broadcast_shapes(at.shape[:-1], r.shape[:-1])))
            continue
        j = np.arange(d + 1 - order)
        ratio = np.ones(j.size)
        for i in range(1, order + 1):
            ratio = ratio * (j + i)
        out.append(np.sum(at[..., order:] * (ratio * r ** j), axis=-1) * (1 + TAYLOR_BOUND_MARGIN))
    return out
