"""A proven bound on Re s of every root of the wear loop (:theory:`wear-loop, certification`).

|e^(2*pi*s)| = |mu(s)| and the maximum modulus principle for the stable mechanics give
Re s <= ln(1 + sup |Q/D|)/(2*pi) (with a contact patch: :func:`_patch_bound`), with the
sup proven by the certificate layer (:func:`stability.certificate.rational.line_sup`)
and the poles' side of the line by Routh's exact test.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..certificate.hurwitz import zeros_left_of
from ..certificate.rational import line_sup
from ..certificate.rounding import upper
from ..characteristic import TWO_PI, UNDAMPED_TOL

if TYPE_CHECKING:
    pass

__all__ = ["SUP_H_GRID", "SUP_H_TAIL", "SUP_H_LADDER", "UNDAMPED_SIGMA", "sup_H", "AXIS_SUP_CACHE_SIZE"]


SUP_H_GRID = 64           # log-spaced w/|pole|min starting points in 1e-3..10^1.5 for sup|H(jw)|
SUP_H_TAIL = 8            # further starting points above the largest pole, up to 10^1.5 times it
SUP_H_LADDER = 8          # starting points each side of a resonance, spacing x4 from its width
# --------------------------------------------------------------------- bounds
UNDAMPED_SIGMA = 1e-3      # [1/rad] line Re s = sigma0 right of the axis used to bound |H| then


def sup_H(sysm):
    """A proven bound on Re s of every root, and whether the mechanics is unstable.

    |e^(2*pi*s)| = |mu(s)| = |1 + Q(s)/D(s)| and, with every pole (zero of D) left of a
    line Re lambda = x0, the maximum modulus principle bounds |Q/D| on the half plane
    right of it by its sup on the line.  Damped mechanics: the imaginary axis (x0 = 0),
    speed-independent, once per distinct parameter row in physical frequency.  Undamped
    modes (poles on the axis, damping 0): the line Re s = UNDAMPED_SIGMA, per row (it
    depends on the speed), and the bound is at least UNDAMPED_SIGMA.

    Both facts are proven, not sampled: that D has no zero right of the line by Routh's
    test in exact rational arithmetic (:func:`stability.certificate.hurwitz.zeros_left_of`),
    and the sup by :func:`stability.certificate.rational.line_sup` (Taylor-majorant discs
    over the segments of a grid set by the poles, halved until each disc's bound is
    within 0.1 % of the largest value sampled, plus a bound of the tail beyond the grid).

    Parameters
    ----------
    sysm : WearLoopBatch
        The one-track system (its rows' parameters and speeds).

    Returns
    -------
    bound : np.ndarray (size,)
        Re s <= bound for every root [1/rad].
    unstable : np.ndarray bool (size,)
        The mechanics has a pole right of every line this can use (Re lambda >=
        Omega*UNDAMPED_SIGMA at the row's lowest speed): an unstable vehicle.
    """
    Dp_all, Qp_all = sysm.physical_coefficients()
    Dp = Dp_all.reshape(-1, Dp_all.shape[-1])
    Qp = Qp_all.reshape(-1, Qp_all.shape[-1])
    key = np.concatenate([Dp, Qp], axis=1)
    uniq, first, inv = np.unique(key, axis=0, return_index=True, return_inverse=True)
    lam = sysm.physical_poles().reshape(Dp.shape[0], Dp.shape[-1] - 1)[first]
    Dq, Qq = Dp[first], Qp[first]
    inv = np.ravel(inv)
    flat = lambda a: np.broadcast_to(a[inv].reshape(sysm.param_shape), sysm.shape).ravel()
    q_rows = flat(np.arange(len(first)))
    # which line: the computed poles choose it (as a tolerance), Routh's exact test proves it
    undamped = (np.abs(lam.real) <= UNDAMPED_TOL * np.abs(lam)).any(axis=1)
    unstable = (lam.real > UNDAMPED_TOL * np.abs(lam)).any(axis=1)
    axis_ok = ~undamped & ~unstable & np.array([zeros_left_of(d) for d in Dq], bool)
    x_min = np.full(len(first), np.inf)                  # the leftmost line of each parameter row
    np.minimum.at(x_min, q_rows, sysm.Omega * UNDAMPED_SIGMA)
    line_ok = np.array([not a and np.isfinite(x) and zeros_left_of(d, x)
                        for a, d, x in zip(axis_ok, Dq, x_min)], bool)
    sup = np.full(len(first), np.inf)
    if axis_ok.any():
        sup[axis_ok] = _axis_sup(Qq[axis_ok], Dq[axis_ok], lam[axis_ok])
    sup_rows, on_line = flat(sup), flat(line_ok)
    bound = upper(np.log1p(sup_rows) / TWO_PI, 4)
    if sysm.has_patch:
        bound = _patch_bound(sup_rows, sysm.phi)
    if on_line.any():
        idx = np.flatnonzero(on_line)
        q = q_rows[idx]
        w = _sup_grid(lam, np.where(line_ok, x_min, 0.0))
        S = line_sup(Qq[q], Dq[q], sysm.Omega[idx] * UNDAMPED_SIGMA, w[q])[0]
        line = upper(np.log1p(S) / TWO_PI, 4)
        if sysm.has_patch:
            line = _patch_bound(S, sysm.phi[idx])
        bound[idx] = np.maximum(upper(UNDAMPED_SIGMA, 4), line)   # x0/Omega rounds sigma0
    return bound, flat(~axis_ok & ~line_ok)


_AXIS_SUP_CACHE: dict = {}     # (D, Q) of a parameter row -> its proven sup |Q/D| on the axis
AXIS_SUP_CACHE_SIZE = 4096     # rows kept (a map calls find_roots once per chunk of speeds)


def _axis_sup(Q, D, lam):
    """:func:`~stability.certificate.rational.line_sup` on the imaginary axis, per row, cached.

    The axis' sup is speed-independent: a map's chunks of speeds, a sweep's repeated calls
    reuse it.  The key is the rows' exact coefficients.
    """
    keys = [d.tobytes() + q.tobytes() for d, q in zip(D, Q)]
    todo = [i for i, key in enumerate(keys) if key not in _AXIS_SUP_CACHE]
    if todo:
        w = _sup_grid(lam[todo], np.zeros(len(todo)))
        vals = line_sup(Q[todo], D[todo], np.zeros(len(todo)), w)[0]
        if len(_AXIS_SUP_CACHE) + len(todo) > AXIS_SUP_CACHE_SIZE:
            _AXIS_SUP_CACHE.clear()
        _AXIS_SUP_CACHE.update({keys[i]: float(v) for i, v in zip(todo, vals)})
    return np.array([_AXIS_SUP_CACHE[key] for key in keys])


def _sup_grid(lam, x_line):
    """Starting points Im lambda >= 0 [rad/s] of :func:`line_sup`, one row per parameter row.

    0; SUP_H_GRID log-spaced w/|pole|min in 1e-3..10^1.5; SUP_H_TAIL more above the largest
    pole up to 10^1.5 times it; and at every pole its imaginary part, its modulus and a
    ladder Im p +- d*4^j (j = -1..SUP_H_LADDER-2), d = |Re p| + the line's distance
    ``x_line`` [rad/s] (the width of the resonance seen from the line).  A start only: the
    discs of :func:`line_sup` halve the segments wherever the bound needs it.
    """
    n = len(lam)
    wmax = np.abs(lam).max(axis=1, initial=1.0) if lam.shape[1] else np.ones(n)
    wmin = np.abs(lam).min(axis=1) if lam.shape[1] else np.ones(n)
    wmin = np.where(wmin > 0, wmin, wmax)
    t = np.logspace(-3, 1.5, SUP_H_GRID)
    d = np.abs(lam.real) + np.asarray(x_line, float)[:, None]
    offs = (d[:, :, None] * 4.0 ** np.arange(-1, SUP_H_LADDER - 1)).reshape(n, -1)
    im = np.repeat(np.abs(lam.imag), SUP_H_LADDER, axis=1)
    w = np.concatenate([np.zeros((n, 1)), wmin[:, None] * t, np.abs(lam.imag), np.abs(lam),
                        wmax[:, None] * np.logspace(0, 1.5, SUP_H_TAIL), im + offs,
                        np.abs(im - offs)], axis=1)
    return np.sort(w, axis=1)


def _patch_bound(S, phi):
    """Largest sigma with e^(2*pi*sigma) <= 1 + S*cosh(phi*sigma)^2 (bisection, vectorised).

    With a contact patch |mu| <= 1 + |F|^2*|Q/D| and |F(s)| <= cosh(phi*Re s); since
    phi < pi/4 < pi, 2*pi*sigma - ln(1 + S*cosh^2) increases: the root is unique.
    """
    lo = np.zeros(np.shape(S))
    hi = np.full(np.shape(S), 10.0)
    h = lambda sig: TWO_PI * sig - np.log1p(S * np.cosh(phi * sig) ** 2)
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        neg = h(mid) < 0
        lo = np.where(neg, mid, lo)
        hi = np.where(neg, hi, mid)
    return hi
