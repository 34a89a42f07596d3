"""A proven bound on Re s of every root of the wear loop (:theory:`wear-loop`).

|e^(2*pi*s)| = |mu(s)| and the maximum modulus principle for the stable mechanics give
Re s <= ln(1 + sup |Q/D|)/(2*pi) (with a contact patch: :func:`_patch_bound`).
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..characteristic import TWO_PI, UNDAMPED_TOL
from ..polynomials import polyval

if TYPE_CHECKING:
    pass


SUP_H_GRID = 4000         # log-spaced w/|pole|min samples in 1e-3..10^1.5 for sup|H(jw)|
SUP_H_TAIL = 200          # further samples above the largest pole, up to 10^1.5 times it
# --------------------------------------------------------------------- bounds
UNDAMPED_SIGMA = 1e-3      # [1/rad] line Re s = sigma0 right of the axis used to bound |H| then


def _sup_H(sysm):
    """A proven bound on Re s of every root, and whether the mechanics is unstable.

    |e^(2*pi*s)| = |mu(s)| = |1 + Q(s)/D(s)| and, with every pole (zero of D) in
    Re s <= 0, the maximum modulus principle bounds |Q/D| on a half plane by its sup
    on the boundary line.  Damped mechanics: the imaginary axis, speed-independent,
    evaluated once per distinct parameter row in physical frequency on a grid set by
    the poles (their moduli and imaginary parts: the resonances).  Undamped modes
    (poles on the axis, damping 0): the line Re s = UNDAMPED_SIGMA, per row (it
    depends on the speed), and the bound is at least UNDAMPED_SIGMA.

    Returns
    -------
    bound : np.ndarray (size,)
        Re s <= bound for every root [1/rad].
    unstable : np.ndarray bool (size,)
        The mechanics has a pole with Re > 0.
    """
    Dp_all, Qp_all = sysm.physical_coefficients()
    Dp = Dp_all.reshape(-1, Dp_all.shape[-1])
    Qp = Qp_all.reshape(-1, Qp_all.shape[-1])
    key = np.concatenate([Dp, Qp], axis=1)
    uniq, first, inv = np.unique(key, axis=0, return_index=True, return_inverse=True)
    lam = sysm.physical_poles().reshape(Dp.shape[0], Dp.shape[-1] - 1)[first]
    Dq, Qq = Dp[first], Qp[first]
    # no poles (a constant K: Q/D is a constant): any frequency grid gives the exact sup
    wmax = np.abs(lam).max(axis=1, initial=1.0) if lam.shape[1] else np.ones(len(first))
    wmin = np.abs(lam).min(axis=1) if lam.shape[1] else np.ones(len(first))
    t = np.logspace(-3, 1.5, SUP_H_GRID)
    w = np.concatenate([wmin[:, None] * t, np.abs(lam.imag), np.abs(lam)], axis=1)
    w = np.concatenate([w, wmax[:, None] * np.logspace(0, 1.5, SUP_H_TAIL)], axis=1)
    undamped = (np.abs(lam.real) <= UNDAMPED_TOL * np.abs(lam)).any(axis=1)
    unstable = (lam.real > UNDAMPED_TOL * np.abs(lam)).any(axis=1)
    s = 1j * w
    with np.errstate(divide="ignore", invalid="ignore"):
        W = polyval(Qq[:, None, :], s) / polyval(Dq[:, None, :], s)
    sup = np.abs(W).max(axis=1)
    inv = np.ravel(inv)
    flat = lambda a: np.broadcast_to(a[inv].reshape(sysm.param_shape), sysm.shape).ravel()
    sup_rows, und_rows = flat(sup), flat(undamped)
    bound = np.log1p(sup_rows) / TWO_PI
    if sysm.has_patch:
        bound = _patch_bound(sup_rows, sysm.phi)
    if und_rows.any():
        idx = np.flatnonzero(und_rows)
        q = flat(np.arange(len(first)))[idx]
        lam_line = (sysm.Omega[idx] * UNDAMPED_SIGMA)[:, None] + 1j * w[q]
        with np.errstate(divide="ignore", invalid="ignore"):
            Wl = polyval(Qq[q][:, None, :], lam_line) / polyval(Dq[q][:, None, :], lam_line)
        line = np.log1p(np.abs(Wl).max(axis=1)) / TWO_PI
        if sysm.has_patch:
            line = _patch_bound(np.abs(Wl).max(axis=1), sysm.phi[idx])
        bound[idx] = np.maximum(UNDAMPED_SIGMA, line)
    return bound, flat(unstable)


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
