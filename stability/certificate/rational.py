"""Proven bounds of a rational function W = Q/D on discs, and its sup on a vertical line.

On a disc |s - s0| <= rho the Taylor coefficients t_i = p^(i)(s0)/i! of a polynomial p
(:func:`.rouche.taylor_coefficients`, repeated synthetic division) are computed with the
rounding bounds e_i of the layer's model (synthetic division of degree d is Horner's rule
for p^(i)/i!, whose majorant is the Taylor coefficient of sum |c_i| x^i at |s0|), and

    |p^(j)(s)| <= sum_(i >= j) (|t_i| + e_i) i!/(i - j)! rho^(i - j),
    |p(s)|     >= |t_0| - e_0 - sum_(i >= 1) (|t_i| + e_i) rho^i

on the whole disc.  The quotient rule turns these into bounds of |W|, |W'|, |W''| on the
disc (:func:`disc_bounds`; infinite where D may vanish on it).

:func:`line_sup` bounds sup |W| on a vertical line Re s = x0 (a proper W without poles
on the line): the line is cut into the segments between the points of a grid, each
segment covered by the disc about its midpoint, and every disc whose bound is not
within :data:`SUP_RTOL` of the largest value sampled so far is halved, until all are
(or :data:`SUP_LEVELS` halvings); beyond the grid's last point the tail
|s| >= w_top is bounded from the coefficients (|Q(s)| <= sum |q_i| |s|^i,
|D(s)| >= |d_n| |s|^n - sum_(i < n) |d_i| |s|^i).  The result is an upper bound of the
sup (the largest bound of any disc, and the tail's), not a sample of it.

:func:`zero_inclusions` proves where the zeros of a polynomial are, given approximations
z_i (e.g. companion eigenvalues): p(z) = a_n det(z I - (diag(z_i) - W 1^T)) with the
Weierstrass corrections W_i = p(z_i)/(a_n prod_(j != i) (z_i - z_j)), so by Gerschgorin's
theorem every zero lies in a disc |z - z_i| <= n |W_i|, and a disc disjoint from the others
holds exactly one (Carstensen, Inclusion of the roots of a polynomial based on
Gerschgorin's theorem, Numer. Math. 59, 1991).
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..polynomials import polyder, polyval
from .rounding import horner_majorant, horner_rounding
from .rouche import derivative_majorants, taylor_coefficients
from .rounding import BOUND_GROWTH, lower, upper

__all__ = ["disc_bounds", "small_disc_bound", "line_sup", "tail_bound", "zero_inclusions",
           "SUP_RTOL",
           "SUP_LEVELS", "SUP_CHUNK"]

SUP_RTOL = 1e-3          # a segment is done when its bound is within this of the largest sample
SUP_LEVELS = 60          # halvings of a segment at most (then its own, looser, bound is kept)
SUP_CHUNK = 400_000      # grid points per batch of rows (memory of the Taylor coefficients)
TAIL_STEPS = 40          # extensions of the grid by factors 4 for the tail bound at most


def _majorants(c, s0, rho, count):
    """sup |p^(j)| (j < count) and inf |p| on the discs (rounding of the Taylor coefficients included)."""
    t, err = taylor_coefficients(c, s0, rounding=True)
    a = np.abs(t) + err
    sup = derivative_majorants(a, rho, count)
    rest = a.copy()
    rest[..., 0] = 0.0
    var = derivative_majorants(rest, rho, 1)[0]           # sum_(i >= 1) (|t_i| + e_i) rho^i
    inf = lower(np.abs(t[..., 0]) - err[..., 0] - var)
    return sup, inf


def disc_bounds(Q: ArrayLike, D: ArrayLike, s0: ArrayLike, rho: ArrayLike,
                count: int = 1) -> list:
    """Bounds of |W^(j)|, j < count (at most 3), of W = Q/D on the discs |s - s0| <= rho.

    Parameters
    ----------
    Q, D : array_like (..., d + 1)
        Ascending coefficients of numerator and denominator [units of W times D; of D].
    s0 : array_like complex
        Disc centres [units of s], broadcast against the coefficients' leading axes.
    rho : array_like
        Disc radii [units of s].
    count : int
        Number of derivative orders (1, 2 or 3).

    Returns
    -------
    list of np.ndarray
        sup |W|, sup |W'|, sup |W''| on each disc (the first ``count``) [units of W per
        unit of s^j]; inf where D may vanish on the disc.
    """
    rho = np.asarray(rho, float)
    qs, _ = _majorants(np.asarray(Q), s0, rho, count)
    ds, dmin = _majorants(np.asarray(D), s0, rho, max(count, 1))
    q0, q1, q2 = (qs + [None, None])[:3]
    d1, d2 = (ds[1:] + [None, None])[:2]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        inv = np.where(dmin > 0, 1.0 / np.where(dmin > 0, dmin, 1.0), np.inf)
        out = [q0 * inv]
        if count > 1:
            out.append(q1 * inv + q0 * d1 * inv * inv)
        if count > 2:
            out.append(q2 * inv + (2 * q1 * d1 + q0 * d2) * inv * inv + 2 * q0 * d1 * d1 * inv ** 3)
        return [_nan_inf(upper(b, BOUND_GROWTH)) for b in out]


def small_disc_bound(Q: np.ndarray, D: np.ndarray, s0: ArrayLike, rho: ArrayLike,
                     extra: np.ndarray | None = None) -> np.ndarray:
    """Bound of |Q/D| on small discs |s - s0| <= rho by Horner's rule alone (no Taylor shift).

    |Q(s)| <= |Q(s0)| + e_Q + rho*sum_i i*|q_i|*(|s0| + rho)^(i - 1) and |D(s)| from below
    the same way: cheap where rho is far below the distance to the zeros of D (an inclusion
    disc of a pole, :func:`zero_inclusions`), loose elsewhere.

    Parameters
    ----------
    Q, D : np.ndarray (..., d + 1)
        Ascending coefficients, broadcast against ``s0``.
    s0 : array_like complex
        Disc centres [units of s].
    rho : array_like
        Radii [units of s].
    extra : np.ndarray (..., d + 1), optional
        Bounds of the moduli of further numerator coefficients (e.g. the rounding of Q's own):
        the numerator is bounded by |Q| + sum_i extra_i |s|^i.

    Returns
    -------
    np.ndarray
        The bound [units of Q/D]; inf where D may vanish on the disc.
    """
    s0 = np.asarray(s0, complex)
    rho = np.asarray(rho, float)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        big = np.abs(s0) + rho
        q = np.abs(polyval(Q, s0)) + horner_rounding(horner_majorant(Q, s0), Q.shape[-1])
        if extra is not None:
            q = q + polyval(np.abs(extra), big)
        q = upper(q + rho * polyval(np.abs(polyder(Q)), big), Q.shape[-1] + 2)
        d = lower(np.abs(polyval(D, s0)) - horner_rounding(horner_majorant(D, s0), D.shape[-1])
                  - upper(rho * polyval(np.abs(polyder(D)), big), D.shape[-1] + 2))
        out = np.where(d > 0, upper(q / np.where(d > 0, d, 1.0), 2), np.inf)
    return _nan_inf(out)


def tail_bound(Q: np.ndarray, D: np.ndarray, radius: ArrayLike) -> np.ndarray:
    """Bound of |Q/D| for |s| >= radius, per row (inf where it does not hold or W is improper).

    With n the degree of D: |Q(s)|/|s|^n <= sum_i |q_i| R^(i - n) and
    |D(s)|/|s|^n >= |d_n| - sum_(i < n) |d_i| R^(i - n), both monotone in |s| >= R.

    Parameters
    ----------
    Q, D : np.ndarray (R, d + 1)
        Ascending coefficients, one row each.
    radius : array_like (R,)
        The radius R [units of s].

    Returns
    -------
    np.ndarray (R,)
        The bound [units of W].
    """
    Q, D = np.atleast_2d(Q), np.atleast_2d(D)
    R = np.asarray(radius, float)
    width = max(Q.shape[-1], D.shape[-1])
    Qa = np.zeros((Q.shape[0], width))
    Da = np.zeros((D.shape[0], width))
    Qa[:, :Q.shape[-1]] = np.abs(Q)
    Da[:, :D.shape[-1]] = np.abs(D)
    i = np.arange(width)
    n = width - 1 - np.argmax(Da[:, ::-1] > 0, axis=1)        # degree of D per row
    improper = np.any(Qa * (i[None, :] > n[:, None]), axis=1)
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        powr = np.where(i[None, :] <= n[:, None], R[:, None] ** (i[None, :] - n[:, None]), 0.0)
        num = upper(np.sum(Qa * powr, axis=1), width + 2)
        lead = Da[np.arange(Da.shape[0]), n]
        den = lower(lead - np.sum(Da * powr * (i[None, :] < n[:, None]), axis=1), width + 2)
        out = np.where((den > 0) & ~improper, upper(num / np.where(den > 0, den, 1.0), 2), np.inf)
    return _nan_inf(out)


def _nan_inf(x):
    """NaN (an undefined bound) as inf; inf kept (np.nan_to_num would make it the largest float)."""
    return np.where(np.isnan(x), np.inf, x)


def _abs_value(Q, D, s):
    """|Q(s)/D(s)| per point (inf on a zero of D)."""
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        return _nan_inf(np.abs(polyval(Q, s) / polyval(D, s)))


def line_sup(Q: np.ndarray, D: np.ndarray, x0: ArrayLike, grid: np.ndarray) -> tuple:
    """A proven upper bound of sup |Q/D| on the line Re s = x0, per row (module docstring).

    Parameters
    ----------
    Q, D : np.ndarray (R, d + 1)
        Ascending coefficients, one row each (real coefficients: the line's lower half
        mirrors the upper half; complex ones: the grid is mirrored).
    x0 : array_like (R,)
        Re s of each row's line [units of s].
    grid : np.ndarray (R, G)
        Ascending Im s >= 0 of the starting points of each row, the first 0 [units of s].

    Returns
    -------
    bound : np.ndarray (R,)
        sup |Q/D| on the line <= bound [units of W] (inf if a pole may lie on it).
    sampled : np.ndarray (R,)
        The largest value met on the line (a lower bound of the sup, to rounding).
    """
    Q, D = np.atleast_2d(Q), np.atleast_2d(D)
    R, G = grid.shape
    x0 = np.broadcast_to(np.asarray(x0, float), (R,))
    if np.iscomplexobj(Q) or np.iscomplexobj(D):         # no mirror symmetry: both halves
        grid = np.concatenate([-grid[:, :0:-1], grid], axis=1)
        G = grid.shape[1]
    bound = np.zeros(R)
    sampled = np.zeros(R)
    step = max(1, SUP_CHUNK // max(G, 1))
    for lo in range(0, R, step):
        rows = np.arange(lo, min(R, lo + step))
        b, v = _line_sup_rows(Q[rows], D[rows], x0[rows], grid[rows])
        bound[rows], sampled[rows] = b, v
    return bound, sampled


def _line_sup_rows(Q, D, x0, grid):
    """:func:`line_sup` on one batch of rows."""
    R, G = grid.shape
    vals = _abs_value(Q[:, None, :], D[:, None, :], x0[:, None] + 1j * grid)
    sampled = vals.max(axis=1)
    top = np.max(np.abs(grid), axis=1)
    row = np.repeat(np.arange(R), G - 1)
    a, b = grid[:, :-1].ravel(), grid[:, 1:].ravel()
    # the tail |s| >= top: extend the grid by factors 4 until its bound is within SUP_RTOL of the
    # samples (it tends to |q_n/d_n|, which the samples approach from below)
    tail = tail_bound(Q, D, top)
    extra = [], [], []
    for _ in range(TAIL_STEPS):
        need = ~(tail <= sampled * (1.0 + SUP_RTOL)) & (top > 0)
        if not need.any():
            break
        idx = np.flatnonzero(need)
        for lst, v in zip(extra, (idx, top[idx], 4.0 * top[idx])):
            lst.append(v)
        far = _abs_value(Q[idx], D[idx], x0[idx] + 4j * top[idx])
        sampled[idx] = np.maximum(sampled[idx], far)
        top[idx] *= 4.0
        tail[idx] = tail_bound(Q[idx], D[idx], top[idx])
    if extra[0]:
        row = np.concatenate([row] + extra[0])
        a = np.concatenate([a] + extra[1])
        b = np.concatenate([b] + extra[2])
    bound = tail.copy()
    for level in range(SUP_LEVELS + 1):
        if row.size == 0:
            break
        c = 0.5 * (a + b)
        h = upper(np.maximum(c - a, b - c), 2)            # the disc covers [a, b]
        S = disc_bounds(Q[row], D[row], x0[row] + 1j * c, h, 1)[0]
        with np.errstate(invalid="ignore", over="ignore"):
            done = (S <= sampled[row] * (1.0 + SUP_RTOL)) | (level == SUP_LEVELS)
        np.maximum.at(bound, row[done], S[done])
        keep = ~done
        row, a, b, c = row[keep], a[keep], b[keep], c[keep]
        if row.size:
            np.maximum.at(sampled, row, _abs_value(Q[row], D[row], x0[row] + 1j * c))
            row, a, b = np.concatenate([row, row]), np.concatenate([a, c]), np.concatenate([c, b])
    return np.maximum(bound, sampled), sampled



def zero_inclusions(c: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Radii r_i with exactly one zero of p in each disc |s - z_i| <= r_i (inf where not proven).

    Parameters
    ----------
    c : np.ndarray (R, n + 1)
        Ascending coefficients, one polynomial per row, the leading one nonzero [units of p].
    z : np.ndarray complex (R, n)
        Approximations of its n zeros per row (companion eigenvalues) [units of s].

    Returns
    -------
    np.ndarray (R, n)
        The radii n*|W_i| rounded up (module docstring); inf where a disc meets another, so
        that it may not hold exactly one zero.
    """
    c, z = np.atleast_2d(c), np.atleast_2d(z)
    R, n = z.shape
    if n == 0:
        return np.zeros((R, 0))
    lead = np.abs(c[:, -1])[:, None]
    diff = z[:, :, None] - z[:, None, :]
    diff[:, np.arange(n), np.arange(n)] = 1.0
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        val = np.abs(polyval(c[:, None, :], z)) + horner_rounding(horner_majorant(c[:, None, :], z), n)
        den = lower(lead * np.prod(np.abs(diff), axis=2), 2 * n + 2)
        rad = np.where(den > 0, upper(n * val / np.where(den > 0, den, 1.0), 4), np.inf)
        gap = lower(np.abs(z[:, :, None] - z[:, None, :]))
        gap[:, np.arange(n), np.arange(n)] = np.inf
        apart = np.all(gap > upper(rad[:, :, None] + rad[:, None, :]), axis=2)
    return np.where(apart & np.isfinite(rad), rad, np.inf)
