"""Characteristic roots of the delay models: fast, complete and certified.

Roots of det A(s) = 0 (MODEL.md section 7) in the region
sigma_min <= Re s <= sigma_max, |Im s| < kmax + 0.5, for one speed or an array
of speeds (and parameter arrays) at once:

* the **wear chain**: one root near every integer k, s_k = j*k + t_k, started at
  the first-order estimate t_k = Log(mu(j*k))/(2*pi) and refined by Newton's
  method on g(t) = 1 - e^(-2*pi*t)*mu(j*k + t) (the shift by j*k is exact and
  keeps e^(-2*pi*s) accurate at large k).  k = 0 is the real root; for the
  quarter car it is the structural root s = 0 (H(0) = 1 exactly), reported as
  neutral and never counted as unstable;
* the **mechanical roots**: near the zeros of det M (damped modes), refined by
  Newton's method on D(s) - e^(-2*pi*s)*N(s);
* a **completeness check**: the argument-principle count in the region
  (:mod:`stability.counting`) must equal the number of roots found, and the
  counts rhp_upper, rhp_real, rhp_total (MODEL.md section 0) come from the
  argument principle on the right half of the region, independently of the list;
* **certification** (:mod:`stability.certify`): every root is proven to be the
  only zero in a disc of radius rho < |Re s| (Rouche in double precision); where
  double precision cannot decide, the root is polished with ``mpmath.findroot``
  at ``dps`` digits and proven with an interval Krawczyk test.

The right edge sigma_max lies beyond the proven bound
Re s <= ln(1 + |Cwear|*(1 + sup|H(j*w)|))/(2*pi) (from |e^(2*pi*s)| = |mu(s)|
and the maximum modulus principle for the stable mechanics).
"""
from __future__ import annotations

from dataclasses import dataclass, field
import math

import mpmath
import numpy as np

from .errors import ConvergenceError
from .certify import krawczyk_mp, polish_mp, rouche_double
from .characteristic import TWO_PI, DelaySystem, polyroots_rows, polyval
from .counting import count_positive_real_roots, count_zeros

NEWTON_STEPS = 8


RootCountError = ConvergenceError      # former name of the wear-chain Newton failure


@dataclass
class RootSet:
    """Roots of det A for a batch of speeds (and parameter values).

    Array attributes have the batch shape ``shape`` (broadcast of speeds and
    array parameters) in front.  Only roots with Im s >= 0 are listed; the others
    are their conjugates.

    Attributes
    ----------
    speeds : ndarray, shape
        Forward speed [km/h].
    k : ndarray (kmax + 1,)
        Spot numbers 0..kmax of the wear chain (k = 0: the real root).
    chain : ndarray complex, shape + (kmax + 1,)
        Wear-chain roots s_k (normalised s: Im = spots, Re = growth per radian).
    chain_certified, chain_radius, chain_residual, chain_dps
        Proof flag, radius of the proven disc, |det A| relative to its scale at the
        root, and digits used (16 = double precision).
    mechanical : ndarray complex, shape + (m,)
        Mechanical roots in the region with Im >= 0 (NaN where absent), with the
        same ``mechanical_*`` companions.
    structural_zero : bool
        True for the quarter car: s = 0 is an exact neutral root (chain[..., 0]).
    rhp_upper, rhp_real, rhp_total : ndarray int, shape
        Argument-principle counts of roots with Re s > 0 (MODEL.md section 0).
    region_count, roots_found : ndarray int, shape
        Argument-principle count in the whole region and the number of listed roots
        in it (conjugates included).
    failed : ndarray bool, shape
        Rows where the check failed; ``messages`` says why.  ``notes`` holds remarks
        that are not failures (a root within 1e-11 of the imaginary axis, counted from
        the certified list while the contour passes clear of it).
    sigma_min, sigma_max, sigma_bound : float / ndarray
        Region edges and the proven bound on Re s.
    method : str
        "numpy" (double precision, mpmath where needed) or "mpmath".
    """

    speeds: np.ndarray
    k: np.ndarray
    chain: np.ndarray
    chain_certified: np.ndarray
    chain_radius: np.ndarray
    chain_residual: np.ndarray
    chain_dps: np.ndarray
    mechanical: np.ndarray
    mechanical_certified: np.ndarray
    mechanical_residual: np.ndarray
    structural_zero: bool
    rhp_upper: np.ndarray
    rhp_real: np.ndarray
    rhp_total: np.ndarray
    region_count: np.ndarray
    roots_found: np.ndarray
    failed: np.ndarray
    messages: dict
    sigma_min: float
    sigma_max: np.ndarray
    sigma_bound: np.ndarray
    kmax: int
    method: str
    dps: int
    cwear: np.ndarray
    model_kind: str
    contour_points: np.ndarray = field(default=None)
    notes: dict = field(default_factory=dict)   # per row: remarks that are not failures

    # ------------------------------------------------------------ derived
    @property
    def shape(self) -> tuple:
        return self.speeds.shape

    @property
    def converged(self) -> bool:
        """True when every row passed the completeness check."""
        return not bool(np.any(self.failed))

    @property
    def growth_per_rev(self):
        """Amplitude growth per revolution, e^(2*pi*Re s_k) - 1 [-]."""
        return np.expm1(TWO_PI * self.chain.real)

    @property
    def spots(self):
        """Im s_k: number of waves (spots) per revolution [-]."""
        return self.chain.imag

    @property
    def unstable(self):
        """Bool mask of chain roots with Re s > 0 (the structural root excluded)."""
        u = self.chain.real > 0
        if self.structural_zero:
            u[..., 0] = False
        return u

    @property
    def uncertified(self) -> int:
        """Number of listed roots whose sign of Re s is not proven."""
        m = np.isfinite(self.mechanical)
        return int(np.sum(~self.chain_certified) + np.sum(~self.mechanical_certified & m))

    def unstable_found(self):
        """Count of listed roots with Re s > 0 and 0 < Im s (per row), i.e. rhp_upper from the list."""
        mech = np.isfinite(self.mechanical) & (self.mechanical.real > 0) & (self.mechanical.imag > 0)
        chain = self.unstable.copy()
        chain[..., 0] = False
        return chain.sum(-1) + mech.sum(-1)

    def all_roots(self, index=()):
        """All roots of one row, conjugates included, as a 1-D complex array."""
        c = np.atleast_1d(self.chain[index])
        m = np.atleast_1d(self.mechanical[index])
        m = m[np.isfinite(m)]
        up = np.concatenate([c, m])
        low = np.conj(up[up.imag > 0])
        return np.concatenate([up, low])

    def summary(self, index=()) -> str:
        lines = [f"speed {float(self.speeds[index]):.3f} km/h, Cwear {float(self.cwear[index]):.6g}, "
                 f"rhp_total {int(self.rhp_total[index])}, method {self.method}"]
        for kk, s, cert, g in zip(self.k, self.chain[index], self.chain_certified[index],
                                  self.growth_per_rev[index]):
            lines.append(f"  k={kk:2d}  s = {s.real:+.6e} {s.imag:+.9f}j  growth/rev {g:+.3e}"
                         f"  {'certified' if cert else 'NOT certified'}")
        return "\n".join(lines)

    def plot(self, ax=None, index=()):
        """Roots of one row in the s-plane with the region (Re s in 1e-6 units)."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(7, 5), constrained_layout=True)
        c = np.atleast_1d(self.chain[index])
        scale = 1e6
        unst = np.atleast_1d(self.unstable[index])
        cert = np.atleast_1d(self.chain_certified[index])
        for sign in (1, -1):
            lab = sign == 1
            ax.scatter(c.real[~unst] * scale, sign * c.imag[~unst], s=22, c="tab:blue",
                       label="stable wear-chain root" if lab else None)
            ax.scatter(c.real[unst] * scale, sign * c.imag[unst], s=40, c="tab:red", marker="D",
                       label="unstable wear-chain root" if lab else None)
            bad = ~cert
            if bad.any():
                ax.scatter(c.real[bad] * scale, sign * c.imag[bad], s=90, facecolors="none",
                           edgecolors="k", label="not certified" if lab else None)
        if self.structural_zero:
            ax.scatter([0], [0], marker="s", s=50, c="tab:green", label="structural root s = 0")
        m = np.atleast_1d(self.mechanical[index])
        m = m[np.isfinite(m)]
        if m.size:
            ax.annotate(f"{m.size} mechanical root(s) at Re s < {m.real.max():.3g} (off scale)",
                        xy=(0.02, 0.02), xycoords="axes fraction", fontsize=8)
        ax.axvline(0, color="k", lw=0.8)
        ax.set_xlabel(r"Re $s$ [$10^{-6}$ per radian of rotation]")
        ax.set_ylabel(r"Im $s$ = number of spots [-]")
        ax.set_title(f"Characteristic roots at {float(self.speeds[index]):.1f} km/h "
                     f"(rhp_total = {int(self.rhp_total[index])})")
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8)
        return ax


# --------------------------------------------------------------------- solver
def _sup_H(sysm):
    """sup over real w of |H(j*w)| per row (speed-independent; computed per unique row)."""
    key = np.concatenate([sysm.Dphys, sysm.Aphys, sysm.cr[:, None]], axis=1)
    uniq, inv = np.unique(key, axis=0, return_inverse=True)
    nd = sysm.Dphys.shape[1]
    na = sysm.Aphys.shape[1]
    Dp, Ap, cr = uniq[:, :nd], uniq[:, nd:nd + na], uniq[:, -1]
    lam = polyroots_rows(Dp)          # poles in physical frequency set the grid
    wmax = np.abs(lam).max(axis=1)
    wmin = np.abs(lam).min(axis=1)
    t = np.logspace(-3, 1.5, 4000)
    w = np.concatenate([wmin[:, None] * t, np.abs(lam.imag), np.abs(lam)], axis=1)
    w = np.concatenate([w, wmax[:, None] * np.logspace(0, 1.5, 200)], axis=1)
    s = 1j * w
    H = cr[:, None] * polyval(Ap[:, None, :], s) / polyval(Dp[:, None, :], s)
    sup = np.abs(H).max(axis=1)
    return sup[inv], (lam.real >= 0).any(axis=1)[inv]


def _newton_chain_pairs(sysm, rows, k):
    """Wear-chain roots t (s = j*k + t) for arbitrary (row, k) pairs; returns (t, converged)."""
    kk = np.asarray(k, dtype=float)
    jk = 1j * kk
    mu0 = sysm.mu(jk, rows)
    t = np.log(mu0) / TWO_PI
    fixed = (kk == 0) & sysm.structural_zero      # s = 0 exactly (H(0) = 1)
    t[fixed] = 0.0
    done = fixed.copy()
    for _ in range(NEWTON_STEPS):
        s = jk + t
        mu, dmu = sysm.mu_and_derivative(s, rows)
        E = np.exp(-TWO_PI * t)
        step = (1.0 - E * mu) / (E * (TWO_PI * mu - dmu))
        step[done] = 0.0
        t = t - step
        done |= np.abs(step) <= 1e-15 * (1 + np.abs(t))
    t[kk == 0] = t[kk == 0].real         # k = 0: real by symmetry
    return t, done


def _newton_chain(sysm, kmax):
    """Wear-chain roots t_k (s = j*k + t_k) for every row, k = 0..kmax."""
    B = sysm.size
    rows = np.repeat(np.arange(B), kmax + 1)
    k = np.tile(np.arange(kmax + 1), B)
    t, conv = _newton_chain_pairs(sysm, rows, k)
    return t.reshape(B, kmax + 1), conv.reshape(B, kmax + 1)


def chain_root(model, speed, k, cwear=None):
    """The k-spot wear-chain root s_k at ``speed`` [km/h] (arrays broadcast).

    Newton's method from the first-order estimate, double precision, no counts
    or certification (use :func:`find_roots` for those).  Returns s_k (normalised).
    """
    sysm = DelaySystem(model, speed, cwear)
    k = np.asarray(k)
    shape = np.broadcast_shapes(sysm.shape, k.shape)
    rows = np.broadcast_to(np.arange(sysm.size).reshape(sysm.shape), shape).ravel()
    kf = np.broadcast_to(k, shape).ravel()
    t, conv = _newton_chain_pairs(sysm, rows, kf)
    if not conv.all():
        raise RootCountError("Newton did not converge for a wear-chain root")
    s = 1j * kf + t
    s.real = t.real
    return s.reshape(shape)


def _newton_mechanical(sysm, sigma_min, K):
    """Mechanical roots (Im >= 0) in the region, NaN padded: (B, m) complex and converged flags."""
    poles = sysm.mechanical_poles()
    B, m = poles.shape
    rows = np.repeat(np.arange(B), m)
    s = poles.ravel().copy()
    s.imag = np.where(np.abs(s.imag) < 1e-300, 0.0, s.imag)
    cand = (s.imag >= 0) & (s.real > sigma_min - 0.5) & (s.imag < K + 0.5)
    s, rows_c = s[cand], rows[cand]
    conv = np.zeros(s.shape, bool)
    for _ in range(3 * NEWTON_STEPS):
        f, df = sysm.det_A(s, rows_c)
        step = f / df
        step[conv] = 0.0
        s = s - step
        conv |= np.abs(step) <= 4e-16 * (1 + np.abs(s))
    real_like = np.abs(s.imag) < 1e-14 * (1 + np.abs(s))
    s = np.where(real_like, s.real + 0j, s)
    inregion = (s.real >= sigma_min) & (s.imag >= 0) & (s.imag < K)
    roots = np.full(B * m, np.nan + 0j)
    ok = np.ones(B * m, bool)
    keep = np.zeros(B * m, bool)
    idx = np.flatnonzero(cand)
    roots[idx], ok[idx], keep[idx] = s, conv, inregion
    keep = keep.reshape(B, m)
    out, conv_out = _compact(keep, roots.reshape(B, m), ok.reshape(B, m), fills=(np.nan + 0j, True),
                             min_width=1)
    return out, conv_out


def _features(sysm, mech):
    """Mechanical poles (exact) and mechanical roots, mirrored to Im >= 0: contour seeds."""
    feats = np.concatenate([sysm.mechanical_poles(), np.where(np.isfinite(mech), mech, np.nan)], axis=1)
    return np.where(feats.imag >= 0, feats, np.conj(feats))


SEED_RANGE = 0.1     # features farther than this from an edge need no seeds (the base grid resolves them)


def _compact(keep, *arrays, fills, min_width=0):
    """Per row, move the kept entries to the front (in order) and cut to the widest row."""
    width = max(min_width, int(keep.sum(axis=1).max(initial=0)))
    order = np.argsort(~keep, axis=1, kind="stable")[:, :width]
    kept = np.take_along_axis(keep, order, axis=1)
    return tuple(np.where(kept, np.take_along_axis(a, order, axis=1), f) for a, f in zip(arrays, fills))


def _near(centre, scale):
    """Keep the seeds with scale < SEED_RANGE, compacted to the widest row (NaN padded)."""
    keep = np.isfinite(centre) & np.isfinite(scale) & (scale < SEED_RANGE)
    return _compact(keep, centre, scale, fills=(np.nan, np.nan))


def rhp_count(sysm, ax, chain, feats, sR, K, keep_points=False):
    """Argument-principle count on the right-half contour of :func:`axis_setup`."""
    fi, fs = _near(feats.imag, np.abs(feats.real - ax.sigma_left[:, None]))
    return count_zeros(sysm, ax.sigma_left, sR, K,
                       seeds_imag=np.concatenate([chain.imag, fi], axis=1),
                       seed_scale=np.concatenate([ax.seed_scale, fs], axis=1),
                       indent=ax.eps if sysm.structural_zero else None,
                       top_seeds=_top_seeds(feats, K), keep_points=keep_points)


def _top_seeds(feats, K):
    tr, ts = _near(feats.real, np.abs(feats.imag - K))
    return (tr, ts) if tr.shape[1] else None


def region_count(sysm, feats, sigma_min, sR, K):
    """Argument-principle count on the whole region (completeness check)."""
    fi, fs = _near(feats.imag, np.abs(feats.real - sigma_min))
    return count_zeros(sysm, np.full(sysm.size, sigma_min), sR, K,
                       seeds_imag=fi if fi.shape[1] else None, seed_scale=fs if fi.shape[1] else None,
                       top_seeds=_top_seeds(feats, K))


AXIS_CLEARANCE = 1e-11     # |Re s| below which the double-precision contour cannot pass a root


@dataclass
class AxisSetup:
    """Where the right-half-plane contour runs, per row."""

    sigma_left: np.ndarray     # 0, or rho > 0 to pass clear of near-axis roots
    eps: np.ndarray            # indentation radius around the structural root s = 0
    seed_scale: np.ndarray     # distance of each chain root from the contour line
    near_total: np.ndarray     # listed roots with 0 < Re s <= rho (conjugates counted)
    near_real: np.ndarray      # of which real
    unresolvable: np.ndarray   # bool: a near-axis root whose sign is not proven
    notes: dict


def axis_setup(sysm, chain, cert, mech, mcert, sigma_bound, dps) -> AxisSetup:
    """Choose the left edge of the right-half-plane contour for every row.

    Normally the imaginary axis (indented around the quarter car's structural root
    s = 0).  Where a root lies within AXIS_CLEARANCE of the axis (a speed on a band
    edge), no double-precision contour can pass between it and the axis.  Since the
    completeness check proves the root list complete in the region, every root with
    0 < Re s <= rho is a listed, certified root: the contour then runs along
    Re s = rho (clear of every listed root) and those roots are counted from the list,
    with a note.  An uncertified near-axis root leaves the row unresolvable.
    """
    B = sysm.size
    sl = np.zeros(B)
    eps = np.zeros(B)
    if sysm.structural_zero:
        eps = np.maximum(sigma_bound * 1e-3, 1e-12)
    re = chain.real.copy()
    if sysm.structural_zero:
        re[:, 0] = np.nan
    mre = np.where(np.isfinite(mech), mech.real, np.nan)
    allre = np.concatenate([re, mre], axis=1)
    allim = np.concatenate([chain.imag, np.where(np.isfinite(mech), mech.imag, np.nan)], axis=1)
    allcert = np.concatenate([cert, mcert], axis=1)
    near_total = np.zeros(B, int)
    near_real = np.zeros(B, int)
    unresolvable = np.zeros(B, bool)
    notes = {}
    with np.errstate(invalid="ignore"):
        close = np.abs(allre) < AXIS_CLEARANCE
    for b in np.flatnonzero(close.any(axis=1)):
        idx = np.flatnonzero(close[b])
        if not allcert[b, idx].all():
            unresolvable[b] = True
            notes[b] = (f"a root at Re s = {allre[b, idx[0]]:.3e} lies on the imaginary axis to within "
                        f"what {dps} digits can certify; its sign is not proven")
            continue
        for rho in (1e-9, 3e-9, 1e-10, 3e-10, 1e-8):
            with np.errstate(invalid="ignore"):
                if not np.any(np.abs(allre[b] - rho) < 0.5 * rho):
                    break
        sl[b] = rho
        eps[b] = 0.0
        with np.errstate(invalid="ignore"):
            pos = (allre[b] > 0) & (allre[b] <= rho)
        real = pos & (np.abs(allim[b]) == 0)
        near_total[b] = int(2 * np.sum(pos & ~real) + np.sum(real))
        near_real[b] = int(np.sum(real))
        desc = ", ".join(f"s = {allre[b, j]:+.3e} {allim[b, j]:+.6f}j "
                         f"(certified {'unstable' if allre[b, j] > 0 else 'stable'})" for j in idx)
        notes[b] = (f"root(s) within {AXIS_CLEARANCE:g} of the imaginary axis: {desc}; the "
                    f"right-half-plane contour runs along Re s = {rho:g} and they are counted "
                    "from the certified list")
    scale = np.abs(chain.real - sl[:, None])
    if sysm.structural_zero:
        scale[:, 0] = np.where(sl > 0, scale[:, 0], np.nan)
    return AxisSetup(sigma_left=sl, eps=eps, seed_scale=scale, near_total=near_total,
                     near_real=near_real, unresolvable=unresolvable, notes=notes)


def _residual(sysm, s, rows):
    """|det A(s)| relative to the size of its two terms."""
    N, _, D, _ = sysm.numerator(s, rows)
    E = np.exp(-TWO_PI * s)
    return np.abs(E * N - D) / (np.abs(E * N) + np.abs(D))


def find_roots(model, speed, kmax: int = 15, sigma_min: float = -0.05, sigma_max=None,
               method: str = "numpy", dps: int = 40, cwear=None, check: bool = True) -> RootSet:
    """Characteristic roots in the region, certified, with argument-principle counts.

    Parameters
    ----------
    model : TyreModel or QuarterCarModel
    speed : array_like
        Forward speed(s) [km/h]; broadcasts against array parameters of the model.
    kmax : int
        Highest spot number; the region is |Im s| < kmax + 0.5.
    sigma_min : float
        Left edge of the region (normalised s).  The default -0.05 holds the whole
        wear chain; move it left to include damped mechanical modes.
    sigma_max : float, optional
        Right edge; default max(2*bound, 0.2) beyond the proven bound on Re s.
    method : {"numpy", "mpmath"}
        "numpy": double precision, mpmath only where precision decides.
        "mpmath": every root polished by ``mpmath.findroot`` at ``dps`` digits and
        proven by the interval Krawczyk test.
    dps : int
        Decimal digits for the mpmath work (30 or more).
    cwear : array_like, optional
        Pin the wear coefficient [-].
    check : bool
        Run the argument-principle counts (completeness and RHP counts).  Without
        them the count fields are -1 and nothing checks that the list is complete.

    Returns
    -------
    RootSet
    """
    if method not in ("numpy", "mpmath"):
        raise ValueError(f"method must be 'numpy' or 'mpmath', got {method!r}")
    kmax = int(kmax)
    if not 1 <= kmax <= 200:
        raise ValueError(f"kmax = {kmax} is outside the allowed range 1..200")
    if not dps >= 30:
        raise ValueError(f"dps = {dps} is outside the allowed range >= 30")
    if not (np.isfinite(sigma_min) and sigma_min < 0):
        raise ValueError(f"sigma_min = {sigma_min} must be a finite negative number")
    speed_arr = np.asarray(speed, dtype=float)
    if np.any(~np.isfinite(speed_arr)) or np.any(speed_arr <= 0):
        raise ValueError("speed must be finite and > 0 km/h")
    C_all = model.cwear if cwear is None else np.asarray(cwear, dtype=float)
    shape = np.broadcast_shapes(speed_arr.shape, model.shape, np.shape(C_all))
    if int(np.prod(shape)) > BLOCK:
        return _blocked(model, speed_arr, C_all, shape, kmax=kmax, sigma_min=sigma_min,
                        sigma_max=sigma_max, method=method, dps=dps, check=check)
    sysm = DelaySystem(model, speed_arr, cwear)
    B = sysm.size
    K = kmax + 0.5
    supH, unstable_mech = _sup_H(sysm)
    if np.any(unstable_mech):
        raise ValueError("the mechanical block has poles with Re s >= 0 (zero damping?); "
                         "kb and ks must be > 0 for root counting")
    sigma_bound = np.log1p(np.abs(sysm.C) * (1.0 + supH)) / TWO_PI
    if sigma_max is None:
        sR = np.maximum(2.0 * sigma_bound, 0.2)
    else:
        if np.any(sigma_max <= sigma_bound):
            raise ValueError(f"sigma_max = {sigma_max} must exceed the proven bound "
                             f"{sigma_bound.max():.3g} on Re s")
        sR = np.broadcast_to(float(sigma_max), (B,)).copy()

    # --- wear chain
    t, conv = _newton_chain(sysm, kmax)
    kgrid = np.broadcast_to(np.arange(kmax + 1), (B, kmax + 1))
    chain = 1j * kgrid + t
    chain.real = t.real           # exact: j*k has no real part
    rows2 = np.repeat(np.arange(B), kmax + 1)
    # --- mechanical roots
    mech, mconv = _newton_mechanical(sysm, sigma_min, K)

    messages: dict = {}
    notes: dict = {}
    chain_dps = np.full((B, kmax + 1), 16)
    if method == "mpmath":
        chain, mech, cert, radius, mcert, chain_dps = _mpmath_all(sysm, chain, mech, kmax, dps)
    else:
        rho = np.minimum(np.abs(t.real) / 2, 1e-3).ravel()
        cert, _ = rouche_double(sysm, rows2, chain.ravel(), kgrid.ravel(), rho)
        cert = cert.reshape(B, kmax + 1)
        radius = np.where(cert, rho.reshape(B, kmax + 1), 0.0)
        mm = np.isfinite(mech)
        mrows = np.repeat(np.arange(B), mech.shape[1])[mm.ravel()]
        ms = mech[mm]
        mcert = np.zeros(mech.shape, bool)
        if ms.size:
            mrho = np.minimum(np.abs(ms.real) / 2, 1e-3)
            ok, _ = rouche_double(sysm, mrows, ms, np.zeros(ms.size), mrho)
            mcert[mm] = ok
        # where double precision cannot decide: mpmath polish + interval proof
        for b, j in zip(*np.nonzero(~cert)):
            if sysm.structural_zero and j == 0:
                continue
            z, _ = polish_mp(sysm, b, complex(chain[b, j]), int(j), dps)
            ok, r = krawczyk_mp(sysm, b, z, int(j), dps)
            chain[b, j] = complex(z)
            chain_dps[b, j] = dps
            cert[b, j], radius[b, j] = ok, r
            if not ok:
                messages.setdefault(b, []).append(
                    f"k={j}: Re s = {mpmath.nstr(z.real, 5)} could not be certified at {dps} digits")
    if sysm.structural_zero:
        cert[:, 0] = True           # exact by structure: H(0) = 1
        radius[:, 0] = 0.0
    chain_res = _residual(sysm, chain.ravel(), rows2).reshape(B, kmax + 1)
    if sysm.structural_zero:
        chain_res[:, 0] = 0.0
    mres = np.full(mech.shape, np.nan)
    mm = np.isfinite(mech)
    if mm.any():
        mres[mm] = _residual(sysm, mech[mm], np.repeat(np.arange(B), mech.shape[1])[mm.ravel()])

    failed = np.zeros(B, bool)
    for b in np.flatnonzero(~conv.all(axis=1)):
        failed[b] = True
        messages.setdefault(b, []).append("Newton did not converge for a wear-chain root")
    for b in np.flatnonzero(~(mconv | ~mm).all(axis=1)):
        failed[b] = True
        messages.setdefault(b, []).append("Newton did not converge for a mechanical root")

    # roots found in the region, conjugates included
    in_chain = (chain.real >= sigma_min) & (chain.real <= sR[:, None])
    found = 2 * in_chain[:, 1:].sum(1) + in_chain[:, 0]
    found += np.where(mm, np.where(np.abs(mech.imag) > 0, 2, 1), 0).sum(1)
    # duplicates (two starts converging to one root) would fake completeness
    allr = np.concatenate([chain, np.where(mm, mech, np.nan)], axis=1)
    dist = np.abs(allr[:, :, None] - allr[:, None, :])
    dist[:, np.arange(allr.shape[1]), np.arange(allr.shape[1])] = np.inf
    dup = np.nanmin(np.where(np.isnan(dist), np.inf, dist), axis=(1, 2)) < 1e-9
    for b in np.flatnonzero(dup):
        failed[b] = True
        messages.setdefault(b, []).append("two root starts converged to the same root")

    region = np.full(B, -1)
    rhp_total = np.full(B, -1)
    rhp_real = np.full(B, -1)
    rhp_upper = np.full(B, -1)
    points = np.zeros(B, int)
    if check:
        feats = _features(sysm, mech)
        reg = region_count(sysm, feats, sigma_min, sR, K)
        ax = axis_setup(sysm, chain, cert, mech, mcert, sigma_bound, dps if method == "mpmath" else 40)
        rhp = rhp_count(sysm, ax, chain, feats, sR, K)
        rr = count_positive_real_roots(sysm, np.maximum(ax.eps, ax.sigma_left), sR) + ax.near_real
        region, rhp_total, rhp_real = reg.count, rhp.count + ax.near_total, rr
        rhp_upper = (rhp_total - rhp_real) // 2
        for b, note in ax.notes.items():
            notes.setdefault(b, []).append(note)
        points = reg.points + rhp.points
        for b in range(B):
            why = []
            if ax.unresolvable[b]:
                why.append(ax.notes.get(b, "a root on the imaginary axis could not be certified"))
            if not reg.ok[b]:
                why.append("region contour: " + reg.message[b])
            if not rhp.ok[b]:
                why.append("right-half-plane contour: " + rhp.message[b])
            if (rhp_total[b] - rhp_real[b]) % 2:
                why.append(f"rhp_total {rhp_total[b]} and rhp_real {rhp_real[b]} differ by an odd number")
            if reg.ok[b] and region[b] != found[b]:
                why.append(f"argument principle counts {region[b]} roots in the region, "
                           f"{found[b]} were found")
            if why:
                failed[b] = True
                messages.setdefault(b, []).extend(why)

    shape = sysm.shape
    rs = lambda a: a.reshape(shape + a.shape[1:])
    return RootSet(
        speeds=rs(sysm.speed), k=np.arange(kmax + 1), chain=rs(chain),
        chain_certified=rs(cert), chain_radius=rs(radius), chain_residual=rs(chain_res),
        chain_dps=rs(chain_dps), mechanical=rs(mech), mechanical_certified=rs(mcert),
        mechanical_residual=rs(mres), structural_zero=sysm.structural_zero,
        rhp_upper=rs(rhp_upper), rhp_real=rs(rhp_real), rhp_total=rs(rhp_total),
        region_count=rs(region), roots_found=rs(found), failed=rs(failed),
        messages={np.unravel_index(b, shape) if shape else (): v for b, v in messages.items()},
        notes={np.unravel_index(b, shape) if shape else (): v for b, v in notes.items()},
        sigma_min=float(sigma_min), sigma_max=rs(sR), sigma_bound=rs(sigma_bound), kmax=kmax,
        method=method, dps=dps if method == "mpmath" else 16, cwear=rs(sysm.C),
        model_kind=model.kind, contour_points=rs(points))


BLOCK = 1024        # batch rows per block: keeps the contour arrays in memory and cache


def _blocked(model, speed, C, shape, **kw) -> RootSet:
    """find_roots on blocks of at most BLOCK rows of the flattened batch, joined and reshaped."""
    from .parameters import MODEL_KEYS
    B = int(np.prod(shape))
    flat = lambda a: np.broadcast_to(np.asarray(a, dtype=float), shape).ravel()
    arrays = {k: flat(getattr(model, k)) for k in MODEL_KEYS[model.kind] if np.ndim(getattr(model, k))}
    v, c = flat(speed), flat(C)
    parts = []
    for i in range(0, B, BLOCK):
        sl = slice(i, min(i + BLOCK, B))
        m = model.replace(**{k: a[sl] for k, a in arrays.items()}) if arrays else model
        parts.append(find_roots(m, v[sl], cwear=c[sl], **kw))
    rs = concat_rootsets(parts)
    for name in ("speeds", "chain", "chain_certified", "chain_radius", "chain_residual", "chain_dps",
                 "rhp_upper", "rhp_real", "rhp_total", "region_count", "roots_found", "failed",
                 "sigma_max", "sigma_bound", "cwear", "contour_points", "mechanical",
                 "mechanical_certified", "mechanical_residual"):
        a = getattr(rs, name)
        setattr(rs, name, a.reshape(shape + a.shape[1:]))
    unravel = lambda key: tuple(int(x) for x in np.unravel_index(key[0], shape))
    rs.messages = {unravel(k): v for k, v in rs.messages.items()}
    rs.notes = {unravel(k): v for k, v in rs.notes.items()}
    return rs


def _mpmath_all(sysm, chain, mech, kmax, dps):
    """Every root polished by mpmath.findroot at dps digits and proven by Krawczyk."""
    B = sysm.size
    cert = np.zeros(chain.shape, bool)
    radius = np.zeros(chain.shape)
    cdps = np.full(chain.shape, dps)
    out = chain.copy()
    for b in range(B):
        for j in range(kmax + 1):
            if sysm.structural_zero and j == 0:
                continue
            # started from the double-precision Newton root, polished at dps digits
            z, _ = polish_mp(sysm, b, complex(chain[b, j]), j, dps)
            ok, r = krawczyk_mp(sysm, b, z, j, dps)
            out[b, j] = complex(z)
            cert[b, j], radius[b, j] = ok, r
    mout = mech.copy()
    mcert = np.zeros(mech.shape, bool)
    for b, j in zip(*np.nonzero(np.isfinite(mech))):
        z, _ = polish_mp(sysm, b, complex(mech[b, j]), 0, dps)
        ok, _ = krawczyk_mp(sysm, b, z, 0, dps)
        mout[b, j] = complex(z)
        mcert[b, j] = ok
    return out, mout, cert, radius, mcert, cdps


def concat_rootsets(parts) -> RootSet:
    """Join RootSets of consecutive 1-D batches (speed chunks or blocks) along axis 0."""
    if len(parts) == 1:
        return parts[0]
    first = parts[0]
    kw = {}
    offset = 0
    messages = {}
    for p in parts:
        for key, v in p.messages.items():
            messages[(key[0] + offset,)] = v
        offset += p.speeds.shape[0]
    width = max(p.mechanical.shape[-1] for p in parts)

    def padded(p, name, fill):
        a = getattr(p, name)
        if a.shape[-1] == width:
            return a
        out = np.full(a.shape[:-1] + (width,), fill, dtype=a.dtype)
        out[..., :a.shape[-1]] = a
        return out

    notes = {}
    offset = 0
    for p in parts:
        for key, v in p.notes.items():
            notes[(key[0] + offset,)] = v
        offset += p.speeds.shape[0]
    for name in ("speeds", "chain", "chain_certified", "chain_radius", "chain_residual",
                 "chain_dps", "rhp_upper", "rhp_real", "rhp_total", "region_count",
                 "roots_found", "failed", "sigma_max", "sigma_bound", "cwear", "contour_points"):
        kw[name] = np.concatenate([getattr(p, name) for p in parts])
    kw["mechanical"] = np.concatenate([padded(p, "mechanical", np.nan + 0j) for p in parts])
    kw["mechanical_certified"] = np.concatenate([padded(p, "mechanical_certified", False)
                                                 for p in parts])
    kw["mechanical_residual"] = np.concatenate([padded(p, "mechanical_residual", np.nan)
                                                for p in parts])
    return RootSet(k=first.k, structural_zero=first.structural_zero, messages=messages, notes=notes,
                   sigma_min=first.sigma_min, kmax=first.kmax, method=first.method,
                   dps=first.dps, model_kind=first.model_kind, **kw)
