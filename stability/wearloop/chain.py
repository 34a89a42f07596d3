"""Stage 1 of the wear-loop solver: the wear chain, one root near every integer k.

s_k = j*k + t_k, started at the first-order estimate t_k = Log(mu(j*k))/(2*pi) and
refined by Newton's method on G(t) = 2*pi*t - Log(1 + w(j*k + t)) (every term of the
size of the wear term w, so t keeps its relative digits as kappa -> 0); a damped
Newton where plain Newton fails.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ..characteristic import TWO_PI, WearLoopBatch, log1p_complex
from ..errors import ConvergenceError
from ..patch import PATCH_NOTCH

if TYPE_CHECKING:
    from ..models import QuarterCarModel, TyreModel

__all__ = ["NEWTON_STEPS", "NEWTON_TOL", "DAMPED_STEPS", "DAMPED_HALVINGS", "DAMPED_TOL",
           "ChainStage", "chain_stage", "chain_root"]


NEWTON_STEPS = 24         # chain Newton from the first-order start: quadratic, 2-5 steps at small
#                          Cwear; up to ~12 from a far start (large Cwear next to a resonance)
NEWTON_TOL = 1e-10        # relative step |dt|/|t| after which a chain Newton root is exact to rounding
#                          (quadratic convergence: the next error is ~1e-20 relative)

# --------------------------------------------------------------------- stage 1: the chain


def _patch_notch(sysm, rows, kk):
    """Where the contact patch's F(j*k) vanishes (phi*k = m*pi): s = j*k is an exact root
    at every speed, neutral (:theory:`patch`)."""
    if not sysm.has_patch:
        return np.zeros(np.shape(kk), bool)
    from ..patch import patch_filter
    F, _ = patch_filter(1j * np.asarray(kk, dtype=float), sysm.phi[rows], sysm.pressure)
    return (np.abs(F) < PATCH_NOTCH) & (np.asarray(kk) > 0)


def _newton_chain_pairs(sysm, rows, k):
    """Wear-chain roots t (s = j*k + t) for arbitrary (row, k) pairs.

    Newton's method on G(t) = 2*pi*t - Log(1 + w(j*k + t)), w = mu - 1 the wear term,
    from t = Log(1 + w(j*k))/(2*pi): e^(2*pi*s) = mu(s) with |Im t| < 1/2 is exactly
    G = 0 on the principal branch, and every term of G is of the size of w, so t keeps
    its relative digits however small kappa is (no 1 - (1 - x) cancellation).

    Returns (t, converged, mu(j*k)).
    """
    kk = np.asarray(k, dtype=float)
    jk = 1j * kk
    w0 = sysm.wear_term(jk, rows)
    mu0 = 1.0 + w0
    with np.errstate(divide="ignore", invalid="ignore"):
        t = log1p_complex(w0) / TWO_PI
    fixed = ((kk == 0) & sysm.structural_zero) | sysm.wear_free[rows]   # exact: s = j*k
    fixed |= _patch_notch(sysm, rows, kk)
    t[fixed] = 0.0
    done = fixed.copy()
    act = np.flatnonzero(~done)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for _ in range(NEWTON_STEPS):
            if act.size == 0:
                break
            ta = t[act]
            w, dw = sysm.wear_term_and_derivative(jk[act] + ta, rows[act])
            step = (TWO_PI * ta - log1p_complex(w)) / (TWO_PI - dw / (1.0 + w))
            ta = ta - step
            t[act] = ta
            conv = (np.abs(step) <= NEWTON_TOL * np.abs(ta)) | ~np.isfinite(ta)
            done[act[conv]] = True
            act = act[~conv]
    done &= np.isfinite(t)
    if not done.all():                   # far from first order (large Cwear near a resonance)
        bad = np.flatnonzero(~done)
        t0 = np.where(np.isfinite(t[bad]), t[bad], 0.0)
        start = np.where(np.isfinite(np.log(mu0[bad]) / TWO_PI), np.log(mu0[bad]) / TWO_PI, 0.0)
        tb, ok = _damped_newton_chain(sysm, rows[bad], jk[bad], start)
        tb2, ok2 = _damped_newton_chain(sysm, rows[bad], jk[bad], t0)
        tb = np.where(ok, tb, tb2)
        t[bad] = tb
        done[bad] = ok | ok2
    t[kk == 0] = t[kk == 0].real         # k = 0: real by symmetry
    return t, done, mu0


DAMPED_STEPS = 60          # iterations of the damped chain Newton (only where plain Newton failed)
DAMPED_HALVINGS = 12       # step halvings per iteration until |g| decreases
DAMPED_TOL = 1e-15         # step (relative to 1 + |t|) at which the damped Newton has converged


def _damped_newton_chain(sysm, rows, jk, t):
    """Newton with backtracking on |g(t)|, g = 1 - e^(-2*pi*t)*mu(j*k + t), for hard starts.

    Returns (t, converged); the root keeps its strip: |Im t| < 1/2 is required.
    """
    t = t.astype(complex).copy()

    def g_and_step(t):
        """g(t) and the Newton step g/g' at t.

        Parameters
        ----------
        t : np.ndarray complex
            s - j*k [1/rad].
        """
        mu, dmu = sysm.mu_and_derivative(jk + t, rows)
        E = np.exp(-TWO_PI * t)
        g = 1.0 - E * mu
        return g, g / (E * (TWO_PI * mu - dmu))

    done = np.zeros(t.size, bool)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        g, step = g_and_step(t)
        for _ in range(DAMPED_STEPS):
            if done.all():
                break
            lam = np.ones(t.size)
            trial = t - step
            gt, st = g_and_step(trial)
            for _ in range(DAMPED_HALVINGS):
                worse = ~(np.abs(gt) < np.abs(g)) & ~done
                if not worse.any():
                    break
                lam = np.where(worse, lam / 2, lam)
                trial = np.where(worse, t - lam * step, trial)
                gt2, st2 = g_and_step(trial)
                gt, st = np.where(worse, gt2, gt), np.where(worse, st2, st)
            moved = np.abs(trial - t)
            t = np.where(done, t, trial)
            g = np.where(done, g, gt)
            step = np.where(done, step, st)
            done |= (moved <= DAMPED_TOL * (1 + np.abs(t))) & (lam == 1)
    ok = done & np.isfinite(t) & (np.abs(t.imag) < 0.5)
    return t, ok


@dataclass
class ChainStage:
    """Stage 1: wear-chain roots s_k = j*k + t_k, (B, kmax + 1).

    Attributes
    ----------
    roots : np.ndarray complex, shape (B, kmax + 1)
        s_k in normalised s [1/rad].
    converged : np.ndarray of bool
        Newton converged.
    mu_centre : np.ndarray complex
        mu(j*k) [-], the Rouche comparison constant of each strip.
    neutral : np.ndarray of bool
        Exact roots on the imaginary axis (structural s = 0, or Cwear = 0).
    shift : np.ndarray complex, shape (B, kmax + 1)
        t_k = s_k - j*k [1/rad], with the digits of Im t_k that s_k cannot hold at a real
        wear rate (|t_k| ~ 1e-13 next to Im s_k ~ 15); the certificates work with it.
    """

    roots: np.ndarray
    converged: np.ndarray
    mu_centre: np.ndarray      # mu(j*k), the Rouche comparison constant of each strip
    neutral: np.ndarray        # exact roots on the imaginary axis
    shift: np.ndarray | None = None   # t_k = s_k - j*k, exact where s_k rounds Im t_k away


def chain_stage(sysm: WearLoopBatch, kmax: int) -> ChainStage:
    """Wear-chain roots for every row, k = 0..kmax (Newton from the first-order estimate).

    s_k ~ j*k + Log(mu(j*k))/(2*pi) (:theory:`wear-loop`), refined by Newton on
    G(t) = 2*pi*t - Log(1 + w(j*k + t)) (w = mu - 1: digits kept as kappa -> 0).

    Parameters
    ----------
    sysm : WearLoopBatch
        The batch.
    kmax : int
        Highest spot number [-].

    Returns
    -------
    ChainStage
        Roots [1/rad], convergence, mu(j*k) and the exactly neutral roots.
    """
    B = sysm.size
    rows = np.repeat(np.arange(B), kmax + 1)
    k = np.tile(np.arange(kmax + 1), B)
    t, conv, mu0 = _newton_chain_pairs(sysm, rows, k)
    t, conv, mu0 = (a.reshape(B, kmax + 1) for a in (t, conv, mu0))
    chain = 1j * np.arange(kmax + 1)[None, :] + t
    chain.real = t.real            # exact: j*k has no real part
    neutral = np.broadcast_to(sysm.wear_free[:, None], chain.shape).copy()
    neutral |= _patch_notch(sysm, np.repeat(np.arange(B), kmax + 1),
                            np.tile(np.arange(kmax + 1), B)).reshape(B, kmax + 1)
    if sysm.structural_zero:
        neutral[:, 0] = True
    return ChainStage(roots=chain, converged=conv, mu_centre=mu0, neutral=neutral, shift=t)


def chain_root(model: TyreModel | QuarterCarModel | WearLoopBatch, speed: ArrayLike, k: ArrayLike,
               cwear: ArrayLike | None = None, strict: bool = True) -> np.ndarray:
    """The k-spot wear-chain root s_k at ``speed`` [km/h] (arrays broadcast).

    Newton's method from the first-order estimate (:theory:`wear-loop`), double
    precision, no counts or certification (use :func:`find_roots` for those).

    Parameters
    ----------
    model : TyreModel, QuarterCarModel or WearLoopBatch
        A :class:`~stability.characteristic.WearLoopBatch` is reused (rescaled to the
        speeds), not rebuilt.
    speed : array_like
        Forward speed [km/h].
    k : array_like of int
        Spot numbers (0 = the real root).
    cwear : array_like, optional
        Pin the wear coefficient [-] (models only).
    strict : bool
        Raise where Newton's method did not converge (default); with False those
        roots are NaN (the band search marks them as not followed).

    Returns
    -------
    ndarray complex
        s_k (normalised s [1/rad]), shape broadcast(speed, parameters, k).

    Raises
    ------
    ConvergenceError
        Where Newton's method did not converge (``strict``).
    """
    sysm = model.at_speeds(speed) if isinstance(model, WearLoopBatch) else WearLoopBatch(model, speed, cwear)
    k = np.asarray(k)
    shape = np.broadcast_shapes(sysm.shape, k.shape)
    rows = np.broadcast_to(np.arange(sysm.size).reshape(sysm.shape), shape).ravel()
    kf = np.broadcast_to(k, shape).ravel()
    t, conv, _ = _newton_chain_pairs(sysm, rows, kf)
    if not strict:
        t = np.where(conv, t, np.nan + 0j)
    elif not conv.all():
        bad = np.flatnonzero(~conv)[0]
        raise ConvergenceError(f"Newton did not converge for the k = {int(kf[bad])} wear-chain root "
                               f"at {float(sysm.speed[rows[bad]]):g} km/h")
    s = 1j * kf + t
    s.real = t.real
    return s.reshape(shape)
