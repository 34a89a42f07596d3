"""The rounding model and the named tolerances of the certificate layer (one place).

Rounding model.  Every double-precision value f computed by the layer's evaluators
comes with an a-priori bound of its absolute rounding error

    |fl(f) - f| <= SAFETY * U * sum_terms (growth of the term) * |term|

with U = eps/2 the unit roundoff and ``growth`` the number of roundings a term sees
(Horner's rule: the degree plus a few; e^(-tau*s): tau*|s| from the rounding of the
argument; a sum of m terms: m).  The first-order bound of Higham (Accuracy and
Stability of Numerical Algorithms, 2nd ed., section 3.1: gamma_n = n*U/(1 - n*U)) is
multiplied by SAFETY = 64, which covers the second-order terms, the library
implementations of exp and of complex products (a few ulp each, not 1/2), and the
bounds' own rounding.  Both solvers use this model (it is the more careful of the two
the package had: 64*U = 32*eps per rounding against 16*eps).

Tolerances.  The constants the layer's tests share (the Rouche disc test, the
mpmath polish and Krawczyk proof, the argument-principle counter and its mpmath
fallback) are named here once; the solvers import them.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..polynomials import polyval

__all__ = ["EPS", "U", "SAFETY", "ROUND", "rounding_bound", "horner_majorant", "horner_bound",
           "horner_rounding", "upper", "lower", "rounding_factor", "certainly_below",
           "RESOLVE", "MP_DPS",
           "TAYLOR_BOUND_MARGIN", "BOUND_GROWTH", "NORM_GROWTH", "EIG_GROWTH", "STEP_RTOL",
           "MP_MAXSTEPS", "KRAWCZYK_SHRINKS", "KRAWCZYK_GUARD",
           "MAX_PHASE_STEP", "PREDICT_MAX", "AGREE", "MIN_SEGMENT", "MIN_FRACTION",
           "INTEGER_TOL", "MAX_LEVELS", "MAX_POINTS", "N_MOMENTS"]

EPS = float(np.finfo(float).eps)   # machine epsilon of double precision (2^-52)
U = EPS / 2                        # unit roundoff (2^-53)
SAFETY = 64.0                      # factor on the first-order a-priori rounding bounds
ROUND = SAFETY * U                 # rounding bound per rounding of a term, relative to its modulus

# mpmath fallback of the evaluators (double precision first)
RESOLVE = 2e-2          # a value whose relative rounding bound exceeds this is redone in mpmath
                        # (a phase error of 0.02 rad is far inside the counter's pi/4)
MP_DPS = (30, 60, 120)  # mpmath precisions tried, in turn, where double precision cannot decide

# Rouche disc test
TAYLOR_BOUND_MARGIN = 1e-12     # relative margin on a Taylor majorant, for its own rounding

# mpmath polish and Krawczyk proof
MP_MAXSTEPS = 50              # Newton steps of the mpmath polish (quadratic: a handful suffice)
KRAWCZYK_SHRINKS = (2, 10, 100, 10 ** 4, 10 ** 6)   # box half-width |Re z|/shrink, tried in order
KRAWCZYK_GUARD = 6            # |Re z| below 10^(-dps + this) is too close to 0 to prove a sign

# argument-principle counter
MAX_PHASE_STEP = np.pi / 4      # largest accepted phase step between neighbouring samples
PREDICT_MAX = 0.75              # largest accepted |predicted increment of log f| per segment
AGREE = 0.25                    # largest accepted |measured - predicted| increment of log f
MIN_SEGMENT = 1e-15             # segments shorter than this (relative to 1 + |s|) cannot be resolved
MIN_FRACTION = 1e-8             # ... or than this fraction of the contour's size (a zero that close
                                # to the contour: move the contour rather than resolve it)
INTEGER_TOL = 1e-6              # |winding - nearest integer| allowed (rounding of the phase sum)
MAX_LEVELS = 120                # bisection levels
MAX_POINTS = 4_000_000          # evaluations per batch of contours (memory: ~100 bytes per point)
N_MOMENTS = 8                   # power sums p = 0..N_MOMENTS-1 accumulated per contour

# stopping rules (not bounds): an iteration stops when its step is within rounding of the point
STEP_RTOL = 4 * EPS             # Newton step or bracket width below this times the point's size

# growth (roundings per term) of the layer's standard operations, for rounding_bound
BOUND_GROWTH = 8                # a bound formed from a few sums, products and quotients of bounds
NORM_GROWTH = 4                 # a 2- or Frobenius norm of m x m entries: add m*m + this
EIG_GROWTH = 32                 # an eigen-decomposition of an n x n matrix, per unit of cond(V): add n*n


def rounding_bound(majorant: ArrayLike, growth: ArrayLike = 1.0) -> np.ndarray:
    """A-priori absolute rounding bound SAFETY * U * growth * majorant (the layer's model).

    Parameters
    ----------
    majorant : array_like
        Sum of the moduli of the terms of the computed value [units of the value].
    growth : array_like
        Roundings each term sees (degree of Horner's rule, tau*|s| of an exponential,
        number of summands) [-].

    Returns
    -------
    np.ndarray
        Bound of |computed - exact| [units of the value].
    """
    if isinstance(growth, (int, float)):                 # the common case: one product
        return (ROUND * growth) * np.asarray(majorant, float)
    return ROUND * np.asarray(growth, float) * np.asarray(majorant, float)


def horner_majorant(coefs: np.ndarray, s: ArrayLike) -> np.ndarray:
    """sum_i |c_i| |s|^i: the scale that bounds the rounding of Horner's rule at s.

    Parameters
    ----------
    coefs : np.ndarray (..., d + 1)
        Ascending coefficients [units of p per unit of s^i].
    s : array_like complex
        Points [units of s], broadcast against ``coefs.shape[:-1]``.

    Returns
    -------
    np.ndarray
        The majorant [units of p].
    """
    return polyval(np.abs(coefs), np.abs(s))


def horner_bound(coefs: np.ndarray, s: np.ndarray) -> tuple:
    """p(s), p'(s) and the Horner majorant sum_i |c_i| |s|^i in one pass (rows of coefficients).

    Parameters
    ----------
    coefs : np.ndarray (N, d + 1)
        Ascending coefficients, one row per point [units of p per unit of s^i].
    s : np.ndarray complex (N,)
        The points [units of s].

    Returns
    -------
    p, dp : np.ndarray complex (N,)
        The polynomial and its derivative [units of p, per unit of s].
    majorant : np.ndarray (N,)
        sum_i |c_i| |s|^i, the scale of the rounding of p (:func:`horner_majorant`) [units of p].
    """
    a = np.abs(s)
    c = np.ascontiguousarray(coefs.T)             # one coefficient of every row per line
    ac = np.abs(c)
    p = c[-1].astype(complex)
    dp = np.zeros_like(p)
    m = ac[-1].copy()
    for i in range(c.shape[0] - 2, -1, -1):
        dp *= s
        dp += p
        p *= s
        p += c[i]
        m *= a
        m += ac[i]
    return p, dp, m


def horner_rounding(majorant: ArrayLike, degree: ArrayLike) -> np.ndarray:
    """Rounding bound of a polynomial of ``degree`` evaluated by Horner's rule.

    Higham's gamma_(2d) bound, |fl(p(s)) - p(s)| <= gamma_(2d) sum_i |c_i| |s|^i, in the
    layer's model: :func:`rounding_bound` with growth degree + 2 (complex arithmetic and
    the rounding of the point itself included in SAFETY).

    Parameters
    ----------
    majorant : array_like
        sum_i |c_i| |s|^i (:func:`horner_majorant`) [units of p].
    degree : array_like
        Degree of the polynomial [-].

    Returns
    -------
    np.ndarray
        Bound of |computed - exact| [units of p].
    """
    return rounding_bound(majorant, np.asarray(degree, float) + 2.0)


def upper(x: ArrayLike, growth: ArrayLike = BOUND_GROWTH) -> np.ndarray:
    """An upper bound of the exact value of a computed quantity x: x + rounding_bound(|x|, growth).

    Parameters
    ----------
    x : array_like
        The computed value (a bound formed in floating point) [any unit].
    growth : array_like
        Roundings it saw [-].

    Returns
    -------
    np.ndarray
        x rounded up by the layer's model [unit of x].
    """
    return _scaled(x, growth, 1.0)


def _scaled(x, growth, sign):
    """x*(1 + sign*ROUND*growth*sign(x)): x moved by its rounding bound, inf and NaN kept."""
    x = np.asarray(x, float)
    f = ROUND * growth if isinstance(growth, (int, float)) else ROUND * np.asarray(growth, float)
    return x * (1.0 + sign * f * np.sign(x))


def lower(x: ArrayLike, growth: ArrayLike = BOUND_GROWTH) -> np.ndarray:
    """A lower bound of the exact value of a computed quantity x: x - rounding_bound(|x|, growth).

    Parameters
    ----------
    x : array_like
        The computed value [any unit].
    growth : array_like
        Roundings it saw [-].

    Returns
    -------
    np.ndarray
        x rounded down by the layer's model [unit of x].
    """
    return _scaled(x, growth, -1.0)


def rounding_factor(growth: float = BOUND_GROWTH, sign: float = 1.0) -> float:
    """The scalar 1 + sign*ROUND*growth: for x >= 0, x times it is :func:`upper` (sign +1) or
    :func:`lower` (sign -1) of x, in one product (for arrays in hot loops).

    Parameters
    ----------
    growth : float
        Roundings [-].
    sign : float
        +1 to round up, -1 to round down.

    Returns
    -------
    float
    """
    return 1.0 + sign * ROUND * float(growth)


def certainly_below(lhs: ArrayLike, rhs: ArrayLike, growth_lhs: ArrayLike = BOUND_GROWTH,
                    growth_rhs: ArrayLike = BOUND_GROWTH) -> np.ndarray:
    """The inequality lhs < rhs of two computed quantities, proven against both sides' rounding.

    Every inequality that decides a certificate (a Rouche test, an exclusion test, a
    strip count) is written with this: ``upper(lhs) < lower(rhs)``.

    Parameters
    ----------
    lhs, rhs : array_like
        The computed sides [one unit].
    growth_lhs, growth_rhs : array_like
        Roundings each side saw [-] (default: a few operations, :data:`BOUND_GROWTH`).

    Returns
    -------
    np.ndarray of bool
        True where lhs < rhs holds for the exact values (False for NaN).
    """
    with np.errstate(invalid="ignore"):          # NaN compares False: not proven
        return upper(lhs, growth_lhs) < lower(rhs, growth_rhs)
