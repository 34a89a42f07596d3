"""Characteristic roots of the delay models: fast, complete and certified.

Roots of det A(s) = 0 (:theory:`wear-loop`) in the region
sigma_min <= Re s <= sigma_max, |Im s| < kmax + 0.5, for one speed or an array
of speeds (and parameter arrays) at once.  :func:`find_roots` runs four stages,
each vectorised over the whole batch:

1. **wear chain** (:func:`chain_stage`): one root near every integer k,
   s_k = j*k + t_k, started at the first-order estimate t_k = Log(mu(j*k))/(2*pi)
   and refined by Newton's method on G(t) = 2*pi*t - Log(1 + w(j*k + t)), w = mu - 1
   the wear term (the shift by j*k is exact and keeps e^(-2*pi*s) accurate at large
   k; every term of G is of the size of w, so t keeps its relative digits however
   small kappa is: a real wear rate has |w| ~ 1e-13).  k = 0 is the real
   root; for the quarter car it is the structural root s = 0 (H(0) = 1 exactly),
   exactly neutral and never counted as unstable;
2. **mechanical roots** (:func:`mechanical_stage`): near the zeros of det M (damped
   modes), refined by Newton's method on D(s) - e^(-2*pi*s)*N(s);
3. **certification** (:func:`certify_stage`, :mod:`stability.certify`): every root
   is proven to be the only zero in a disc of radius rho < |Re s| (Rouche in double
   precision, with rounding bounds relative to the wear term, so Re s ~ 1e-13 at
   |w| ~ 1e-13 is proven); where double precision cannot decide, the root is polished with
   ``mpmath.findroot`` at ``dps`` digits and proven with an interval Krawczyk test.
   A polish that does not converge marks the row failed (never a traceback);
4. **completeness** (:func:`completeness_stage`): the number of zeros in the region
   is proven and must equal the number of roots found.  By default strip by strip:
   Rouche's theorem on every unit strip |Im s - k| < 1/2 against
   g0 = 1 - mu(j*k)*e^(-2*pi*s) (:func:`stability.counting.strip_counts`, rigorous
   bounds, no sampling).  Rows where those bounds do not hold (a lightly damped
   mode next to a strip edge, a large Cwear) fall back to the argument principle on
   the region's boundary (:func:`stability.counting.region_count`).  With the list
   proven complete and every sign proven, the counts rhp_upper, rhp_real, rhp_total
   (:theory:`conventions`) follow from the certified roots; ``count="contour"`` takes
   them from the argument principle on the right half of the region instead.
   A row that none of this proves (a root lost next to a resonance at a large
   Cwear) is solved again by the general solver :func:`stability.delay.delay_roots`
   (point contact), and its complete, certified list replaces the row's.

The right edge sigma_max lies beyond the proven bound
Re s <= ln(1 + |Cwear|*(1 + sup|H(j*w)|))/(2*pi) (from |e^(2*pi*s)| = |mu(s)|
and the maximum modulus principle for the stable mechanics).

Cwear = 0 exactly is answered directly: mu = 1, every chain root is exactly
s = j*k (neutral: the wear neither grows nor decays) and the mechanical roots are
the poles themselves.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .certify import krawczyk_mp, polish_mp, rouche_double
from .characteristic import TWO_PI, DelaySystem, compact_rows, log1p_complex
from .polynomials import polyval
from .counting import (axis_setup, contour_features, count_positive_real_roots, region_count,
                       rhp_count, strip_counts)
from .errors import ConvergenceError, ParameterError
from .rootset import RootSet, concat_rootsets

if TYPE_CHECKING:
    from .models import QuarterCarModel, TyreModel

__all__ = ["find_roots", "chain_root", "RootSet", "KMAX_LIMIT", "BLOCK"]

NEWTON_STEPS = 24         # chain Newton from the first-order start: quadratic, 2-5 steps at small
#                          Cwear; up to ~12 from a far start (large Cwear next to a resonance)
NEWTON_TOL = 1e-10        # relative step |dt|/|t| after which a chain Newton root is exact to rounding
#                          (quadratic convergence: the next error is ~1e-20 relative)
MECH_TOL = 4e-16          # relative step for the mechanical Newton (steeper function)
MECH_STEPS = 24           # Newton steps of a mechanical root from its pole (and deflated)
KMAX_LIMIT = 200          # highest spot number any root computation accepts
DUPLICATE_DISTANCE = 1e-9  # two listed roots closer than this are one root found twice
BLOCK = 1024              # batch rows per block: keeps the work arrays in memory and cache
CERT_RADIUS_MAX = 1e-3    # Rouche discs: radius min(|Re s|/2, this)
SIGMA_RIGHT_MIN = 0.2     # right edge of the region at least this far right [1/rad]
DPS_MIN = 30              # mpmath digits below which a certificate near Re s ~ 1e-6 is not trusted
DEFAULT_DPS = 40          # mpmath digits of the contour set-up when the roots were found in double
REAL_LIKE_TOL = 1e-14     # a mechanical root with |Im s| below this (relative) is real
START_MARGIN = 0.5        # mechanical starts taken up to this far [1/rad] outside the region
SUP_H_GRID = 4000         # log-spaced w/|pole|min samples in 1e-3..10^1.5 for sup|H(jw)|
SUP_H_TAIL = 200          # further samples above the largest pole, up to 10^1.5 times it



# --------------------------------------------------------------------- bounds
UNDAMPED_TOL = 1e-12       # |Re p| <= this * |p|: an undamped mode, its pole on the imaginary axis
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


# --------------------------------------------------------------------- stage 1: the chain
PATCH_NOTCH = 1e-8           # |F(j*k)| below this: phi*k = m*pi, s = j*k is an exact root


def _patch_notch(sysm, rows, kk):
    """Where the contact patch's F(j*k) vanishes (phi*k = m*pi): s = j*k is an exact root
    at every speed, neutral (:theory:`patch`)."""
    if not sysm.has_patch:
        return np.zeros(np.shape(kk), bool)
    from .patch import patch_filter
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


def chain_stage(sysm: DelaySystem, kmax: int) -> ChainStage:
    """Wear-chain roots for every row, k = 0..kmax (Newton from the first-order estimate).

    s_k ~ j*k + Log(mu(j*k))/(2*pi) (:theory:`wear-loop`), refined by Newton on
    G(t) = 2*pi*t - Log(1 + w(j*k + t)) (w = mu - 1: digits kept as kappa -> 0).

    Parameters
    ----------
    sysm : DelaySystem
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


def chain_root(model: TyreModel | QuarterCarModel | DelaySystem, speed: ArrayLike, k: ArrayLike,
               cwear: ArrayLike | None = None, strict: bool = True) -> np.ndarray:
    """The k-spot wear-chain root s_k at ``speed`` [km/h] (arrays broadcast).

    Newton's method from the first-order estimate (:theory:`wear-loop`), double
    precision, no counts or certification (use :func:`find_roots` for those).

    Parameters
    ----------
    model : TyreModel, QuarterCarModel or DelaySystem
        A :class:`~stability.characteristic.DelaySystem` is reused (rescaled to the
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
    sysm = model.at_speeds(speed) if isinstance(model, DelaySystem) else DelaySystem(model, speed, cwear)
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


# --------------------------------------------------------------------- stage 2: mechanics
@dataclass
class MechanicalStage:
    """Stage 2: mechanical roots (Im >= 0) in the region, NaN padded, (B, m).

    Attributes
    ----------
    roots : np.ndarray complex, shape (B, m)
        Roots near the zeros of det M [1/rad] (NaN where absent).
    converged : np.ndarray of bool
        Newton converged (True where absent).
    """

    roots: np.ndarray
    converged: np.ndarray


def mechanical_stage(sysm: DelaySystem, sigma_min: float, K: float,
                     chain: np.ndarray | None = None) -> MechanicalStage:
    """Mechanical roots near the zeros of det M, Newton on det A from the exact poles.

    A start that converges onto a wear-chain root (a lightly damped mode merged with
    the chain when Cwear is large) or onto a root another start found is run again
    from its pole with those roots deflated, Newton on det A(s)/prod(s - r_i), which
    finds the distinct root next to the pole (the completeness proof decides whether
    any is still missing).

    Parameters
    ----------
    sysm : DelaySystem
        The batch.
    sigma_min : float
        Left edge of the region [1/rad].
    K : float
        Half-height of the region [1/rad] (kmax + 0.5).
    chain : np.ndarray complex (B, kmax + 1), optional
        The wear-chain roots already found, to deflate.

    Returns
    -------
    MechanicalStage
        Roots with Im s >= 0 inside the region [1/rad].
    """
    poles = sysm.mechanical_poles()
    B, m = poles.shape
    rows = np.repeat(np.arange(B), m)
    s = poles.ravel().copy()
    s.imag = np.where(np.abs(s.imag) < 1e-300, 0.0, s.imag)
    cand = (s.imag >= 0) & (s.real > sigma_min - START_MARGIN) & (s.imag < K + START_MARGIN)
    s, rows_c = s[cand], rows[cand]
    conv = np.zeros(s.shape, bool)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for _ in range(MECH_STEPS):
            if conv.all():
                break
            f, df = sysm.det_A(s, rows_c)
            step = np.where(f == 0, 0.0, f / df)
            step[conv] = 0.0
            s = s - step
            conv |= np.abs(step) <= MECH_TOL * (1 + np.abs(s))
    conv &= np.isfinite(s)
    if chain is not None and s.size:
        s, conv = _deflate_duplicates(sysm, poles.ravel()[cand], s, conv, rows_c, chain)
    real_like = np.abs(s.imag) < REAL_LIKE_TOL * (1 + np.abs(s))
    s = np.where(real_like, s.real + 0j, s)
    inregion = (s.real >= sigma_min) & (s.imag >= 0) & (s.imag < K)
    roots = np.full(B * m, np.nan + 0j)
    ok = np.ones(B * m, bool)
    keep = np.zeros(B * m, bool)
    idx = np.flatnonzero(cand)
    roots[idx], ok[idx], keep[idx] = s, conv, inregion
    keep = keep.reshape(B, m)
    out, conv_out = compact_rows(keep, roots.reshape(B, m), ok.reshape(B, m),
                                 fills=(np.nan + 0j, True), min_width=1)
    return MechanicalStage(roots=out, converged=conv_out)


# --------------------------------------------------------------------- stage 3: proofs
@dataclass
class CertifyStage:
    """Stage 3: per-root proofs (chain and mechanical) and the digits used.

    Attributes
    ----------
    chain : np.ndarray complex, shape (B, kmax + 1)
        Chain roots [1/rad], polished by mpmath where that was needed.
    chain_certified : np.ndarray of bool
        Sign of Re s proven.
    chain_radius : np.ndarray
        Radius of the proven disc [1/rad].
    chain_dps : np.ndarray of int
        Digits used (16: double precision).
    mechanical : np.ndarray complex, shape (B, m)
        Mechanical roots [1/rad] (NaN where absent).
    mechanical_certified : np.ndarray of bool
        Sign of Re s proven.
    messages : dict
        Row -> list of str, certificates that failed.
    """

    chain: np.ndarray              # roots, polished by mpmath where that was needed
    chain_certified: np.ndarray
    chain_radius: np.ndarray
    chain_dps: np.ndarray
    mechanical: np.ndarray
    mechanical_certified: np.ndarray
    messages: dict


def _rouche(sysm, roots, k, shift=None):
    """Rouche certificates in double precision for a (B, n) array of roots (NaN skipped).

    ``shift``: t = s - j*k per root, exact (the chain's), else formed from s."""
    ok = np.zeros(roots.shape, bool)
    radius = np.zeros(roots.shape)
    fin = np.isfinite(roots)
    if fin.any():
        rows = np.broadcast_to(np.arange(roots.shape[0])[:, None], roots.shape)[fin]
        s = roots[fin]
        rho = np.minimum(np.abs(s.real) / 2, CERT_RADIUS_MAX)
        t = None if shift is None else shift[fin]
        cert, _ = rouche_double(sysm, rows, s, np.broadcast_to(k, roots.shape)[fin], rho, t=t)
        ok[fin], radius[fin] = cert, np.where(cert, rho, 0.0)
    return ok, radius


def _mp_certify(sysm, b, s0, k, dps):
    """mpmath polish and Krawczyk proof of one root; (root, certified, radius, message)."""
    try:
        z, _ = polish_mp(sysm, b, complex(s0), int(k), dps)
    except ConvergenceError as exc:
        return complex(s0), False, 0.0, f"k={k}: {exc}"
    ok, r = krawczyk_mp(sysm, b, z, int(k), dps)
    msg = "" if ok else f"k={k}: Re s = {float(z.real):.5g} could not be certified at {dps} digits"
    return complex(z), ok, r, msg


def certify_stage(sysm: DelaySystem, chain: ChainStage, mech: MechanicalStage, method: str,
                  dps: int) -> CertifyStage:
    """Prove each root's sign: Rouche in double precision, mpmath where it cannot decide.

    :theory:`wear-loop`: Re s_k ~ 1e-6 against Im s_k ~ 1..30, so the sign of every
    root is proven, not just computed.

    Parameters
    ----------
    sysm : DelaySystem
        The batch.
    chain : ChainStage
        Stage 1.
    mech : MechanicalStage
        Stage 2.
    method : {"numpy", "mpmath"}
        "mpmath": every root polished and proven at ``dps`` digits.
    dps : int
        mpmath decimal digits.

    Returns
    -------
    CertifyStage
        Polished roots and their proofs; a failed polish is a message, not an exception.
    """
    roots = chain.roots.copy()
    B, n = roots.shape
    kgrid = np.broadcast_to(np.arange(n), roots.shape)
    cdps = np.full(roots.shape, 16)
    mroots = mech.roots.copy()
    messages: dict = {}
    if method == "mpmath":
        cert = np.zeros(roots.shape, bool)
        radius = np.zeros(roots.shape)
        mcert = np.zeros(mroots.shape, bool)
        todo_chain = [(b, j) for b in range(B) for j in range(n) if not chain.neutral[b, j]]
        todo_mech = list(zip(*np.nonzero(np.isfinite(mroots))))
    else:
        cert, radius = _rouche(sysm, roots, kgrid, chain.shift)
        mcert, _ = _rouche(sysm, mroots, 0)
        todo_chain = [(b, j) for b, j in zip(*np.nonzero(~cert)) if not chain.neutral[b, j]]
        todo_mech = [(b, j) for b, j in zip(*np.nonzero(~mcert & np.isfinite(mroots)))]
    for b, j in todo_chain:
        if not chain.converged[b, j]:
            continue
        roots[b, j], cert[b, j], radius[b, j], msg = _mp_certify(sysm, b, roots[b, j], j, dps)
        cdps[b, j] = dps
        if msg:
            messages.setdefault(b, []).append(msg)
    # a mechanical start on a chain root (e.g. the structural s = 0) is dropped as a
    # duplicate later: no certificate of its own is needed
    dup = _duplicate_mechanical(roots, np.where(np.isfinite(mroots), mroots, np.nan))
    for b, j in todo_mech:
        if dup[b, j]:
            continue
        mroots[b, j], mcert[b, j], _, msg = _mp_certify(sysm, b, mroots[b, j], 0, dps)
        if msg and np.nanmin(np.abs(roots[b] - mroots[b, j])) < DUPLICATE_DISTANCE:
            continue                     # polished onto a chain root: a duplicate, dropped later
        if msg:
            messages.setdefault(b, []).append("mechanical root " + msg[msg.index(":") + 2:])
    # exact roots on the axis: by structure (s = 0 of the quarter car) or Cwear = 0 (s = j*k)
    cert[chain.neutral] = True
    radius[chain.neutral] = 0.0
    return CertifyStage(chain=roots, chain_certified=cert, chain_radius=radius, chain_dps=cdps,
                        mechanical=mroots, mechanical_certified=mcert, messages=messages)


# --------------------------------------------------------------------- stage 4: completeness
@dataclass
class CompletenessStage:
    """Stage 4: proven zero counts and the RHP counts, per row.

    Attributes
    ----------
    region_count : np.ndarray of int
        Zeros of det A proven in the region (-1: not proven).
    roots_found : np.ndarray of int
        Listed roots in the region, conjugates included.
    rhp_upper, rhp_real, rhp_total : np.ndarray of int
        Counts of :theory:`conventions` (-1: not proven).
    contour_points : np.ndarray of int
        Contour evaluations used (0 for rows proven by strips).
    row_method : np.ndarray of str
        "strips" or "contour" per row.
    messages : dict
        Row -> list of str, why the proof failed.
    notes : dict
        Row -> list of str, remarks.
    """

    region_count: np.ndarray
    roots_found: np.ndarray
    rhp_upper: np.ndarray
    rhp_real: np.ndarray
    rhp_total: np.ndarray
    contour_points: np.ndarray
    row_method: np.ndarray         # "strips" or "contour" per row
    messages: dict
    notes: dict


def _roots_found(proofs: CertifyStage, sigma_min: float, sR) -> np.ndarray:
    """Listed roots in the region per row, conjugates included."""
    roots, mech = proofs.chain, proofs.mechanical
    in_chain = (roots.real >= sigma_min) & (roots.real <= sR[:, None])
    found = 2 * in_chain[:, 1:].sum(1) + in_chain[:, 0]
    return found + np.where(np.isfinite(mech), np.where(np.abs(mech.imag) > 0, 2, 1), 0).sum(1)


def _found_per_strip(chain, chain_in, mech, kmax):
    """Listed roots (conjugates included for strip 0) in each unit strip, (B, kmax + 1)."""
    B = chain.shape[0]
    found = chain_in.astype(int)
    fin = np.isfinite(mech)
    im = np.where(fin, mech.imag, -1.0)
    strip = np.floor(im + 0.5).astype(int)
    weight = np.where(strip == 0, np.where(im > 0, 2, 1), 1)
    ok = fin & (strip >= 0) & (strip <= kmax)
    np.add.at(found, (np.broadcast_to(np.arange(B)[:, None], mech.shape)[ok], strip[ok]), weight[ok])
    return found


def completeness_stage(sysm: DelaySystem, chain: ChainStage, mech_in: MechanicalStage,
                       proofs: CertifyStage, sigma_min: float, sR: np.ndarray,
                       sigma_bound: np.ndarray, kmax: int, count: str,
                       dps: int) -> CompletenessStage:
    """Prove the region holds exactly the roots found; derive the RHP counts.

    Parameters
    ----------
    sysm : DelaySystem
        The batch.
    chain : ChainStage
        Stage 1 (mu(j*k) and the neutral roots).
    mech_in : MechanicalStage
        Stage 2 (not used: the polished mechanical roots come from ``proofs``).
    proofs : CertifyStage
        Stage 3.
    sigma_min : float
        Left edge of the region [1/rad].
    sR : np.ndarray (B,)
        Right edge per row [1/rad].
    sigma_bound : np.ndarray (B,)
        Proven bound on Re s per row [1/rad] (:theory:`wear-loop`).
    kmax : int
        Highest spot number; the region is |Im s| < kmax + 0.5.
    count : {"strips", "contour"}
        Rouche per unit strip (contour fallback), or the argument principle throughout.
    dps : int
        Digits named in the notes of near-axis roots.

    Returns
    -------
    CompletenessStage
        Proven counts per row; disagreements are messages (the row fails).
    """
    B = sysm.size
    K = kmax + 0.5
    roots, mech = proofs.chain, proofs.mechanical
    in_chain = (roots.real >= sigma_min) & (roots.real <= sR[:, None])
    fin = np.isfinite(mech)
    found = _roots_found(proofs, sigma_min, sR)
    messages: dict = {}
    notes: dict = {}
    region = np.full(B, -1)
    rhp_total = np.full(B, -1)
    rhp_real = np.full(B, -1)
    points = np.zeros(B, int)
    method = np.full(B, "strips", dtype=object)
    contour_rows = np.arange(B)
    if count == "strips":
        st = strip_counts(sysm, chain.mu_centre, np.full(B, sigma_min), sR, kmax)
        per = _found_per_strip(roots, in_chain, mech, kmax)
        # only the strip |Im s| < 1/2 unproven (low-frequency modes of a vehicle near its
        # edge): the argument principle on that strip alone (K = 1/2, a short contour)
        only0 = ~st.ok[:, 0] & st.ok[:, 1:].all(axis=1)
        if only0.any():
            rows0 = np.flatnonzero(only0)
            sub0 = sysm.subset(rows0)
            reg0 = region_count(sub0, contour_features(sub0, mech[rows0]), sigma_min, sR[rows0], 0.5)
            st.count[rows0, 0] = np.where(reg0.ok, reg0.count, st.count[rows0, 0])
            st.ok[rows0, 0] = reg0.ok
            points[rows0] = reg0.points
        good = st.ok.all(axis=1)
        region[good] = st.count[good, 0] + 2 * st.count[good, 1:].sum(1)
        mism = (st.count != per) & good[:, None]
        for b in np.flatnonzero(mism.any(axis=1)):       # only the rows that disagree
            bad_k = np.flatnonzero(mism[b])
            if bad_k.size:
                j = int(bad_k[0])
                where = "|Im s| < 1/2" if j == 0 else f"{j - 0.5:g} < Im s < {j + 0.5:g}"
                messages.setdefault(b, []).append(
                    f"strip {where} holds {st.count[b, j]} zero(s) of det A (Rouche), "
                    f"{per[b, j]} root(s) were found there")
        # signs from the certified list (complete by the strip proof)
        pos = proofs.chain_certified & ~chain.neutral & (roots.real > 0) & in_chain
        mpos = fin & proofs.mechanical_certified & (mech.real > 0)
        upper = pos[:, 1:].sum(1) + (mpos & (mech.imag > 0)).sum(1)
        real = pos[:, 0].astype(int) + (mpos & (mech.imag == 0)).sum(1)
        all_cert = proofs.chain_certified.all(1) & (proofs.mechanical_certified | ~fin).all(1)
        sel = good & all_cert
        rhp_real[sel] = real[sel]
        rhp_total[sel] = 2 * upper[sel] + real[sel]
        contour_rows = np.flatnonzero(~good)
    if contour_rows.size:
        sub = sysm.subset(contour_rows)
        cr_, mr_ = roots[contour_rows], mech[contour_rows]
        feats = contour_features(sub, mr_)
        sR_c = sR[contour_rows]
        reg = region_count(sub, feats, sigma_min, sR_c, K)
        ax = axis_setup(sub, cr_, proofs.chain_certified[contour_rows], mr_,
                        proofs.mechanical_certified[contour_rows], sigma_bound[contour_rows], dps)
        rhp = rhp_count(sub, ax, cr_, feats, sR_c, K)
        rr = count_positive_real_roots(sub, np.maximum(ax.eps, ax.sigma_left), sR_c) + ax.near_real
        for i, b in enumerate(contour_rows):
            method[b] = "contour"
            region[b] = reg.count[i]
            rhp_total[b] = rhp.count[i] + ax.near_total[i]
            rhp_real[b] = rr[i]
            points[b] = reg.points[i] + rhp.points[i]
            why = []
            if i in ax.notes:
                notes.setdefault(b, []).append(ax.notes[i])
            if ax.unresolvable[i]:
                why.append(ax.notes.get(i, "a root on the imaginary axis could not be certified"))
            if not reg.ok[i]:
                why.append("region contour: " + reg.message[i])
            if not rhp.ok[i]:
                why.append("right-half-plane contour: " + rhp.message[i])
            if (rhp_total[b] - rhp_real[b]) % 2:
                why.append(f"rhp_total {rhp_total[b]} and rhp_real {rhp_real[b]} differ by an odd number")
            if reg.ok[i] and region[b] != found[b]:
                why.append(f"argument principle counts {region[b]} roots in the region, "
                           f"{found[b]} were found")
            if why:
                messages.setdefault(b, []).extend(why)
    rhp_upper = np.where(rhp_total >= 0, (rhp_total - rhp_real) // 2, -1)
    return CompletenessStage(region_count=region, roots_found=found, rhp_upper=rhp_upper,
                             rhp_real=rhp_real, rhp_total=rhp_total, contour_points=points,
                             row_method=method, messages=messages, notes=notes)


def _deflate_duplicates(sysm, starts, s, conv, rows, chain):
    """Rerun the mechanical starts that found a chain root or a root found before, deflated.

    The starts are compared within their own row only (sorted by row, a few per row).
    """
    dup = np.zeros(s.size, bool)
    with np.errstate(invalid="ignore"):
        dup |= (np.abs(s[:, None] - chain[rows]) < DUPLICATE_DISTANCE).any(axis=1)
    order = np.argsort(rows, kind="stable")          # starts of one row are contiguous
    rs, ss = rows[order], s[order]
    width = int(np.bincount(rs).max()) if rs.size else 0
    same = np.zeros((s.size, max(width, 1)), bool)   # equal to an earlier start of its row
    for off in range(1, width):
        a, b = np.arange(s.size - off), np.arange(off, s.size)
        m = rs[a] == rs[b]
        same[order[b[m]], off] = np.abs(ss[b[m]] - ss[a[m]]) < DUPLICATE_DISTANCE
    dup |= same.any(axis=1)
    if not dup.any():
        return s, conv
    j = np.flatnonzero(dup)
    others = np.array([s[(rows == rows[i]) & (np.arange(s.size) != i)] for i in j], dtype=object)
    wmax = max((len(o) for o in others), default=0)
    other = np.full((j.size, wmax), np.nan + 0j)
    for q, o in enumerate(others):
        other[q, :len(o)] = o
    R = np.concatenate([chain[rows[j]], other, np.conj(chain[rows[j]])], axis=1)   # deflated roots
    z = starts[j].copy()
    ok = np.zeros(j.size, bool)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for _ in range(MECH_STEPS):
            if ok.all():
                break
            f, df = sysm.det_A(z, rows[j])
            corr = np.nansum(1.0 / (z[:, None] - R), axis=1)
            step = 1.0 / (df / f - corr)
            step = np.where(ok | (f == 0), 0.0, step)
            z = z - step
            ok |= np.abs(step) <= MECH_TOL * (1 + np.abs(z))
    ok &= np.isfinite(z) & (np.nanmin(np.abs(z[:, None] - R), axis=1) > DUPLICATE_DISTANCE)
    s = s.copy()
    conv = conv.copy()
    s[j] = np.where(ok, z, s[j])
    conv[j] = conv[j] | ok
    return s, conv


def _duplicate_mechanical(chain: np.ndarray, mech: np.ndarray,
                          chain_radius: np.ndarray | None = None) -> np.ndarray:
    """Mask (B, m) of mechanical roots equal (to DUPLICATE_DISTANCE) to a chain root or an
    earlier mechanical root of the same row, or inside a chain root's certified disc
    (``chain_radius``, 0 where not certified: such a disc holds exactly one zero)."""
    dup = np.zeros(mech.shape, bool)
    if mech.shape[1] == 0:
        return dup
    near = DUPLICATE_DISTANCE if chain_radius is None else np.maximum(DUPLICATE_DISTANCE,
                                                                      chain_radius)[:, None, :]
    with np.errstate(invalid="ignore"):
        near_chain = np.abs(mech[:, :, None] - chain[:, None, :]) < near
        dup |= near_chain.any(axis=2)
        d = np.abs(mech[:, :, None] - mech[:, None, :]) < DUPLICATE_DISTANCE
    earlier = np.tril(np.ones((mech.shape[1], mech.shape[1]), bool), k=-1)
    dup |= (d & earlier[None]).any(axis=2)
    return dup & np.isfinite(mech)


# --------------------------------------------------------------------- the entry point
def _residual(sysm, s, rows):
    """|det A(s)| relative to the size of its two terms."""
    N, _, D, _ = sysm.numerator(s, rows)
    E = np.exp(-TWO_PI * s)
    with np.errstate(invalid="ignore"):
        return np.abs(E * N - D) / (np.abs(E * N) + np.abs(D))


def _check_arguments(speed, kmax, sigma_min, method, dps, count):
    if method not in ("numpy", "mpmath"):
        raise ParameterError(f"method must be 'numpy' or 'mpmath', got {method!r}")
    if count not in ("strips", "contour"):
        raise ParameterError(f"count must be 'strips' or 'contour', got {count!r}")
    if isinstance(kmax, bool) or int(kmax) != kmax or not 1 <= kmax <= KMAX_LIMIT:
        raise ParameterError(f"kmax = {kmax} is outside the allowed range 1..{KMAX_LIMIT}")
    if not dps >= DPS_MIN:
        raise ParameterError(f"dps = {dps} is outside the allowed range >= {DPS_MIN}")
    if not (np.isfinite(sigma_min) and sigma_min < 0):
        raise ParameterError(f"sigma_min = {sigma_min} must be a finite negative number")
    speed_arr = np.asarray(speed, dtype=float)
    if np.any(~np.isfinite(speed_arr)) or np.any(speed_arr <= 0):
        raise ParameterError("speed must be finite and > 0 km/h")
    return speed_arr


def find_roots(model: TyreModel | QuarterCarModel | DelaySystem, speed: ArrayLike, kmax: int = 15,
               sigma_min: float = -0.05, sigma_max: float | None = None,
               method: str = "numpy", dps: int = 40, cwear: ArrayLike | None = None,
               check: bool = True, count: str = "strips") -> RootSet:
    """Characteristic roots in the region, certified, with proven counts.

    The four stages of the module docstring (:theory:`conventions, wear-loop`).

    Parameters
    ----------
    model : TyreModel, QuarterCarModel or DelaySystem
        The model; a :class:`~stability.characteristic.DelaySystem` built before is
        reused at these speeds (its physical coefficients rescaled, nothing rebuilt).
    speed : array_like
        Forward speed(s) [km/h]; broadcasts against array parameters of the model.
    kmax : int
        Highest spot number (1..KMAX_LIMIT); the region is |Im s| < kmax + 0.5.
    sigma_min : float
        Left edge of the region [1/rad].  The default -0.05 holds the whole wear
        chain; move it left to include damped mechanical modes.
    sigma_max : float, optional
        Right edge [1/rad]; default max(2*bound, 0.2) beyond the proven bound on Re s.
    method : {"numpy", "mpmath"}
        "numpy": double precision, mpmath only where precision decides.
        "mpmath": every root polished by ``mpmath.findroot`` at ``dps`` digits and
        proven by the interval Krawczyk test.
    dps : int
        Decimal digits for the mpmath work (30 or more).
    cwear : array_like, optional
        Pin the wear coefficient [-] (models only).
    check : bool
        Prove completeness and the counts.  Without it the count fields are -1 and
        nothing checks that the list is complete.
    count : {"strips", "contour"}
        How completeness is proven: Rouche's theorem per unit strip (default, rows
        where its bounds fail fall back to the contour) or the argument principle on
        the region's boundary for every row (then the RHP counts come from the
        argument principle on the right half, independently of the list).

    Returns
    -------
    RootSet
        Roots [1/rad], certificates and counts; rows with numerical trouble are
        marked ``failed`` with ``messages`` (no exception).

    Raises
    ------
    ParameterError
        For arguments outside their ranges, ``cwear`` given with a DelaySystem, or
        mechanics with poles in the closed right half plane (zero damping) where the
        counts cannot be proven.
    """
    speed_arr = _check_arguments(speed, kmax, sigma_min, method, dps, count)
    kmax = int(kmax)
    if isinstance(model, DelaySystem):
        if cwear is not None:
            raise ParameterError("cwear cannot be pinned on a DelaySystem; pin it on the model")
        whole = model.at_speeds(speed_arr)
    else:
        whole = DelaySystem(model, speed_arr, cwear)
    if sigma_max is not None and not (np.isfinite(sigma_max) and sigma_max > 0):
        raise ParameterError(f"sigma_max = {sigma_max} must be a finite positive number")
    bound, unstable_mech = _sup_H(whole)
    if np.any(unstable_mech):
        raise ParameterError("the mechanical block has poles with Re s >= 0 (zero damping?); "
                             "kb (and ks) must be > 0 for root counting")
    if sigma_max is not None and np.any(sigma_max <= bound):
        raise ParameterError(f"sigma_max = {sigma_max} must exceed the proven bound "
                             f"{bound.max():.3g} on Re s")
    parts = []
    for i in range(0, whole.size, BLOCK):
        rows = np.arange(i, min(i + BLOCK, whole.size))
        sysm = whole if whole.size <= BLOCK else whole.subset(rows)
        sR = (np.maximum(2.0 * bound[rows], SIGMA_RIGHT_MIN) if sigma_max is None
              else np.full(rows.size, float(sigma_max)))
        parts.append(_solve(sysm, kmax, sigma_min, sR, bound[rows], method, dps, check, count))
    rs = concat_rootsets(parts) if len(parts) > 1 else parts[0]
    return rs.reshaped(whole.shape)


def _solve(sysm, kmax, sigma_min, sR, bound, method, dps, check, count) -> RootSet:
    """The four stages on one flat block of rows."""
    B = sysm.size
    K = kmax + 0.5
    chain = chain_stage(sysm, kmax)
    mech = mechanical_stage(sysm, sigma_min, K, chain.roots)
    proofs = certify_stage(sysm, chain, mech, method, dps)
    messages = {b: list(v) for b, v in proofs.messages.items()}
    notes: dict = {}
    failed = np.zeros(B, bool)
    for b in messages:
        failed[b] = True
    for b in np.flatnonzero(~chain.converged.all(axis=1)):
        failed[b] = True
        ks = np.flatnonzero(~chain.converged[b])
        messages.setdefault(b, []).append("Newton did not converge for the wear-chain root(s) k = "
                                          + ", ".join(str(int(x)) for x in ks[:5]))
    fin = np.isfinite(proofs.mechanical)
    # A mechanical start whose Newton did not converge found no root: it is dropped, and the
    # completeness proof decides whether a root is missing (then the row fails there).
    lost = fin & ~mech.converged & ~proofs.mechanical_certified
    if lost.any():
        proofs.mechanical[lost] = np.nan
        fin = np.isfinite(proofs.mechanical)
        for b in np.flatnonzero(lost.any(axis=1)):
            notes.setdefault(b, []).append("a mechanical Newton start did not converge; the "
                                           "completeness proof accounts for every root")
    # Two starts may converge to one root: a lightly damped mode and the wear chain merge
    # near j*k when Cwear is large.  A mechanical start that found a chain root (or a root
    # another mechanical start found, or a point inside a chain root's certified disc, which
    # holds exactly one zero) is dropped; the completeness proof then decides whether a
    # root is missing.  Two chain roots on one root leave a branch without its root: a failure.
    dup_mech = _duplicate_mechanical(proofs.chain, np.where(fin, proofs.mechanical, np.nan),
                                     np.where(proofs.chain_certified, proofs.chain_radius, 0.0))
    if dup_mech.any():
        proofs.mechanical[dup_mech] = np.nan
        proofs.mechanical_certified[dup_mech] = False
        fin = np.isfinite(proofs.mechanical)
        for b in np.flatnonzero(dup_mech.any(axis=1)):
            notes.setdefault(b, []).append("a mechanical start converged to a root found already "
                                           "(a mode merged with the wear chain); counted once")
    ch = proofs.chain
    dist = np.abs(ch[:, :, None] - ch[:, None, :])
    idx = np.arange(ch.shape[1])
    dist[:, idx, idx] = np.inf
    dup = np.nanmin(np.where(np.isnan(dist), np.inf, dist), axis=(1, 2)) < DUPLICATE_DISTANCE
    for b in np.flatnonzero(dup):
        failed[b] = True
        messages.setdefault(b, []).append("two wear-chain starts converged to the same root")
    if check:
        comp = completeness_stage(sysm, chain, mech, proofs, sigma_min, sR, bound, kmax, count,
                                  dps if method == "mpmath" else DEFAULT_DPS)
        for b, v in comp.messages.items():
            failed[b] = True
            messages.setdefault(b, []).extend(v)
        for b, v in comp.notes.items():
            notes.setdefault(b, []).extend(v)
    else:
        m1 = np.full(B, -1)
        comp = CompletenessStage(region_count=m1, roots_found=_roots_found(proofs, sigma_min, sR),
                                 rhp_upper=m1.copy(),
                                 rhp_real=m1.copy(), rhp_total=m1.copy(), contour_points=np.zeros(B, int),
                                 row_method=np.full(B, "none", dtype=object), messages={}, notes={})
    if check and not sysm.has_patch:
        redo = [b for b in np.flatnonzero(failed) if _fallback_applies(messages.get(b, []))]
        if redo:
            proofs = _general_fallback(sysm, redo, proofs, comp, chain, failed, messages, notes,
                                       sigma_min, sR, K)
            fin = np.isfinite(proofs.mechanical)
    neutral_rows = np.flatnonzero(sysm.wear_free)
    for b in neutral_rows:
        notes.setdefault(b, []).append("Cwear = 0: every wear-chain root is exactly s = j*k "
                                       "(neutral: no harmonic grows or decays)")
    rows2 = np.repeat(np.arange(B), kmax + 1)
    chain_res = _residual(sysm, proofs.chain.ravel(), rows2).reshape(B, kmax + 1)
    chain_res[chain.neutral] = 0.0
    mres = np.full(proofs.mechanical.shape, np.nan)
    if fin.any():
        mres[fin] = _residual(sysm, proofs.mechanical[fin],
                              np.broadcast_to(np.arange(B)[:, None], fin.shape)[fin])
    return RootSet(
        speeds=sysm.speed.copy(), k=np.arange(kmax + 1), chain=proofs.chain,
        chain_certified=proofs.chain_certified, chain_radius=proofs.chain_radius,
        chain_residual=chain_res, chain_dps=proofs.chain_dps, chain_neutral=chain.neutral,
        mechanical=proofs.mechanical, mechanical_certified=proofs.mechanical_certified,
        mechanical_residual=mres, structural_zero=sysm.structural_zero,
        rhp_upper=comp.rhp_upper, rhp_real=comp.rhp_real, rhp_total=comp.rhp_total,
        region_count=comp.region_count, roots_found=comp.roots_found, failed=failed,
        messages={(int(b),): v for b, v in messages.items()},
        notes={(int(b),): v for b, v in notes.items()},
        sigma_min=float(sigma_min), sigma_max=np.asarray(sR, float), sigma_bound=np.asarray(bound, float),
        kmax=kmax, method=method, dps=dps if method == "mpmath" else 16, cwear=sysm.C.copy(),
        model_kind=sysm.kind, contour_points=comp.contour_points, row_count_method=comp.row_method,
        count_method=count)


# --------------------------------------------------------------------- fallback: the general solver
FALLBACK_MATCH = 1e-8      # a general-solver root this close (relative) to a chain root is that root
_FALLBACK_REASONS = ("argument principle counts", "holds", "Newton did not converge",
                     "two wear-chain starts")


def _fallback_applies(reasons) -> bool:
    """The row failed only where a root may be missing or lost (not a certificate at rounding)."""
    return bool(reasons) and all(any(r.startswith(x) or x in r for x in _FALLBACK_REASONS)
                                 for r in reasons)


def _general_fallback(sysm, redo, proofs, comp, chain, failed, messages, notes, sigma_min, sR, K):
    """Rows the fast path could not prove: every root of the region from the general solver.

    :func:`stability.delay.delay_roots` (argument-principle subdivision, certified discs,
    its own count) on sigma_min <= Re s <= sigma_right, -1/2 < Im s < K for the
    quasi-polynomial det A = e^(-2*pi*s)*N(s) - D(s) (point contact: the patch filter is not
    a polynomial).  Converged chain roots are kept (they are roots); the solver's roots that
    are not chain roots become the row's mechanical list, and the counts follow from its
    complete, certified list.  A row the solver cannot prove either stays failed, with both
    reasons.
    """
    from .delay import DelayProblem, delay_roots
    from .errors import NumericalError
    extra = {}
    for b in redo:
        N = sysm.D[b] + sysm.Q[b]
        try:
            prob = DelayProblem.from_quasipolynomial([-sysm.D[b], N], [0.0, TWO_PI])
            res = delay_roots(prob, (float(sigma_min), float(sR[b]), -0.5, float(K)), force=True)
        except (NumericalError, ParameterError) as exc:
            messages[b].append(f"general solver fallback: {exc}")
            continue
        up = res.roots.imag >= -1e-14 * (1 + np.abs(res.roots))
        z, sign = res.roots[up], res.sign[up]
        z = np.where(np.abs(z.imag) <= 1e-14 * (1 + np.abs(z)), z.real + 0j, z)
        ch = proofs.chain[b]
        conv = chain.converged[b].copy()
        for kk in np.flatnonzero(~conv):      # a lost chain root: the solver's root of its strip
            cand = np.flatnonzero((np.abs(z.imag - kk) < 0.5) & (np.min(np.abs(
                z[:, None] - ch[None, conv]), axis=1, initial=np.inf) > FALLBACK_MATCH))
            if cand.size:
                ch[kk] = z[cand[np.argmin(np.abs(z[cand] - 1j * kk))]]
                conv[kk] = True
        dist = np.abs(z[:, None] - ch[None, :])
        is_chain = (dist < FALLBACK_MATCH * (1 + np.abs(z))[:, None]) & conv[None, :]
        neutral = (is_chain & chain.neutral[b][None, :]).any(axis=1)     # s = 0 of K(0) = 0
        ok = res.certified[up] & ((sign != 0) | neutral) & (res.multiplicities[up] == 1)
        inreg = (ch.real >= sigma_min) & (ch.real <= sR[b])
        why = (("; ".join(f.get("message", "") for f in res.failures[:2])
                or f"it counts {res.count} zeros and found {len(res.roots)}") if not res.complete
               else "roots not certified" if not ok.all()
               else "its roots do not contain the wear chain's"
               if not ((conv | ~inreg).all() and (is_chain.any(axis=0) | ~inreg).all()) else "")
        if why:                       # every converged chain root in the region is a solver root
            messages[b].append("general solver fallback: " + why)
            continue
        j = is_chain.argmax(axis=1)
        for i in np.flatnonzero(is_chain.any(axis=1) & ~neutral):      # signs proven by the solver
            proofs.chain_certified[b, j[i]] = True
        proofs.chain[b] = ch
        chain.converged[b] = conv
        mech = z[~is_chain.any(axis=1)]
        extra[b] = mech
        upper = int(np.sum((sign > 0) & (z.imag > 0)))
        real = int(np.sum((sign > 0) & (z.imag == 0)))
        comp.region_count[b] = 2 * int(np.sum(z.imag > 0)) + int(np.sum(z.imag == 0))
        comp.roots_found[b] = comp.region_count[b]
        comp.rhp_upper[b], comp.rhp_real[b], comp.rhp_total[b] = upper, real, 2 * upper + real
        comp.row_method[b] = "general solver"
        comp.contour_points[b] += int(res.evaluations)
        notes.setdefault(b, []).append(
            "the fast path could not prove this speed (" + "; ".join(messages[b]) + "); every root "
            f"of the region from the general solver ({len(z)} with Im s >= 0, certified, complete)")
        del messages[b]
        failed[b] = False
    if not extra:
        return proofs
    width = max(proofs.mechanical.shape[1], max(len(v) for v in extra.values()))
    M = np.full((sysm.size, width), np.nan + 0j)
    C = np.zeros((sysm.size, width), bool)
    M[:, :proofs.mechanical.shape[1]] = proofs.mechanical
    C[:, :proofs.mechanical.shape[1]] = proofs.mechanical_certified
    for b, v in extra.items():
        M[b] = np.nan
        C[b] = False
        M[b, :len(v)] = v
        C[b, :len(v)] = True
    proofs.mechanical, proofs.mechanical_certified = M, C
    return proofs
