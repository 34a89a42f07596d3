"""Several wear tracks with unequal radii: m incommensurate delays (:theory:`tracks`).

Time is normalised by track 1's rotation (Omega = V/r_1), rho_i = r_i/r_1, and

    det(I - M(s) E(s)) = 0,   E(s) = diag(e^(-2*pi*rho_i*s)),   M = I - N,

which is det Z(s) = 0 with Z(s) = diag(expm1(2*pi*rho_i*s)) + N(s) (multiplied by E^-1;
cancellation-free at small kappa).  Without wear (N = 0) the zeros are those of
g0(s) = prod_i expm1(2*pi*rho_i*s): track i's chain j*n/rho_i, n integer.

* **Counts.**  Rouche against g0 on rectangles [sigma_L, sigma_R] x [y_(n-1), y_n]: on the
  boundary ||diag(expm1(2*pi*rho_i*s))^-1|| * ||N(s)|| < 2^(1/m) - 1 proves that f has as
  many zeros inside as g0 (counted exactly).  The cuts y_n lie where every track's
  e^(2*pi*j*rho_i*y) is far from 1; |e^(x + j*theta) - 1| >= |sin(theta)| (>= 1 where cos(theta) <= 0)
  on the horizontal edges and >= |e^(2*pi*rho_i*sigma) - 1| on the vertical ones; sigma_R =
  c*B/(2*pi) lies right of every root (B bounds ||N|| by K's partial fractions).
* **Roots.**  From each group of nearby zeros of g0 the linearisation
  det(Lambda*(s - c) + Z(c)) = 0, Lambda = diag(2*pi*rho_i*e^(2*pi*rho_i*c)), gives the starts
  c + eig(-Lambda^-1 Z(c)); then s <- s + phi(s), phi the eigenvalue of -Lambda(s)^-1 Z(s)
  nearest 0 (Newton's method on the nearest eigen-branch).
* **Discs.**  Rouche against g2(s) = det(Lambda(s0)*(s - s0) + Z(s0)) (zeros s0 + phi_j, known):
  f/g2 = det(I + (Lambda*(s - s0) + Z0)^-1 R(s)), ||R|| <= Taylor remainder of the exponentials
  + sup||N'||*radius, the inverse bounded by the eigenvectors of Lambda^-1 Z0.

Each root is labelled by track 1's spot number round(Im s) and by each track's own
Im(s)*rho_i; band edges come from bisection of the certified roots in speed.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import math

import numpy as np
from numpy.typing import ArrayLike

from .bands import INV_PHI, PEAK_SAMPLES, PEAK_XTOL
from .errors import ParameterError
from .models import KMH
from .tracks_bands import TrackBand, TrackMap
from .tracks_roots import (DISC_MAX, ROUCHE_MARGIN, TWO_PI, TrackSystem, _cond, _eig, mode_of)

__all__ = ["UnequalRoots", "unequal_roots", "unequal_map", "detuning_growth", "chain_starts"]

NEWTON_STEPS = 40
GROUP = 0.05            # zeros of g0 closer than this [1/rad] start as one group (coupled tracks)
C_STRIP = 8.0           # sigma_R = C_STRIP*B/(2*pi)
EDGE_XTOL = 1e-7        # km/h: bisection tolerance of the band edges
AXIS_ABS = 1e-14        # discs below this times (1 + |s|) are within the rounding of the phases


def chain_starts(rho: np.ndarray, kmax: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The zeros j*n/rho_i of g0 with 0 <= n/rho_i < kmax + 1/2, by track.

    Parameters
    ----------
    rho : np.ndarray (m,)
        Radius ratios r_i/r_1.
    kmax : int
        Highest spot number of track 1.

    Returns
    -------
    b : np.ndarray
        Im of each zero [1/rad] (n/rho_i).
    track : np.ndarray int
        Track of each zero (0-based).
    n : np.ndarray int
        Its own spot number n.
    """
    b, t, nn = [], [], []
    for i, r in enumerate(rho):
        n = np.arange(0, int(math.floor((kmax + 0.5) * r)) + 1)
        y = n / r
        keep = y < kmax + 0.5
        b += list(y[keep])
        t += [i] * int(keep.sum())
        nn += list(n[keep])
    o = np.lexsort((np.array(t), np.array(b)))
    return np.array(b)[o], np.array(t, int)[o], np.array(nn, int)[o]


def _cuts(rho: np.ndarray, kmax: int) -> np.ndarray:
    """Cut lines y_n near n + 1/2 where every track's phase 2*pi*rho_i*y is far from 2*pi*Z."""
    t = np.linspace(-0.3, 0.3, 61)
    ys = []
    for n in range(0, kmax + 1):
        y = n + 0.5 + t
        th = TWO_PI * rho[:, None] * y[None, :]
        lb = np.where(np.cos(th) <= 0, 1.0, np.abs(np.sin(th))).min(axis=0)
        ys.append(y[np.argmax(lb)])
    return np.array(ys)


def _Z(sysm, b, d, Om, rho):
    """Z(s) = diag(expm1(2*pi*rho_l*s)) + N(s) at s = j*b + d, phases reduced mod 1 (and Lambda)."""
    theta = rho * b[..., None]
    theta = theta - np.round(theta)
    e = np.expm1(TWO_PI * (rho * d[..., None] + 1j * theta))
    s = 1j * b + d
    N, dN = sysm.N(s, Om, derivative=True)
    m = rho.size
    Z = N.copy()
    Z[..., np.arange(m), np.arange(m)] += e
    lam = TWO_PI * rho * (1.0 + e)
    return Z, lam, dN


@dataclass
class UnequalRoots:
    """Certified roots of a several-track model with unequal radii at a set of speeds.

    Attributes
    ----------
    speeds : np.ndarray (nV,)
        Speeds [km/h].
    roots : np.ndarray complex (nV, nroots)
        Roots s [1/rad] (time normalised by track 1's rotation).
    track : np.ndarray int (nroots,)
        The track whose chain each root continues (0-based).
    n_own : np.ndarray int (nroots,)
        That track's own spot number.
    spots : np.ndarray float (nV, nroots, m)
        Each track's own spot number Im(s)*rho_i.
    k1 : np.ndarray int (nV, nroots)
        Track 1's spot number round(Im s).
    modes : np.ndarray complex (nV, nroots, m)
        The wear amplitudes per track (U_1 = 1) of each root's mode.
    certified : np.ndarray bool (nV, nroots)
        Sign of Re s proven (disc clear of the axis with exactly one zero).
    counts_ok : np.ndarray bool (nV,)
        Every rectangle's Rouche count proven and equal to the roots found in it.
    rhp_upper, rhp_real : np.ndarray int (nV,)
    failures : dict
        speed -> reasons.
    """

    speeds: np.ndarray
    roots: np.ndarray
    track: np.ndarray
    n_own: np.ndarray
    spots: np.ndarray
    k1: np.ndarray
    modes: np.ndarray
    certified: np.ndarray
    counts_ok: np.ndarray
    rhp_upper: np.ndarray
    rhp_real: np.ndarray
    failures: dict = field(default_factory=dict)

    @property
    def growth_per_rev(self) -> np.ndarray:
        """Growth per revolution of track 1, e^(2*pi*Re s) - 1 [-]."""
        return np.expm1(TWO_PI * self.roots.real)


class _Groups:
    """Groups of close zeros of g0 (coupled tracks) and the linearised start of each root."""

    def __init__(self, b0):
        self.b0 = b0
        nz = b0.size
        g = np.zeros(nz, int)
        for i in range(1, nz):
            g[i] = g[i - 1] + (b0[i] - b0[i - 1] > GROUP)
        self.group = g
        ng = g[-1] + 1 if nz else 0
        self.size = np.bincount(g, minlength=ng)
        self.centre = np.bincount(g, weights=b0, minlength=ng) / np.maximum(self.size, 1)
        first = np.concatenate([[0], np.cumsum(self.size)[:-1]])
        self.rank = np.arange(nz) - first[g]                # place in its group, by Im

    def starts(self, sysm, rho, Om, zi):
        """delta0 of the roots from zeros zi: c + eig(-Lambda^-1 Z(c)), the group's nearest-0 ones by Im.

        Parameters
        ----------
        sysm : TrackSystem
        rho : np.ndarray
            Radius ratios.
        Om : np.ndarray
            Rotation speeds [rad/s], one per root.
        zi : np.ndarray int
            The zero of g0 each root starts from.

        Returns
        -------
        np.ndarray complex
            delta0 relative to j*b0[zi].
        """
        g = self.group[zi]
        c = self.centre[g]
        Z, lam, _ = _Z(sysm, c, np.zeros(c.size, complex), Om, rho)
        phi = _eig(-Z / lam[..., :, None])[0]
        sel = np.take_along_axis(phi, np.argsort(np.abs(phi), axis=1), axis=1)
        key = np.where(np.arange(phi.shape[1])[None, :] < self.size[g][:, None], sel.imag, np.inf)
        ranked = np.take_along_axis(sel, np.argsort(key, axis=1), axis=1)
        pick = ranked[np.arange(zi.size), np.minimum(self.rank[zi], phi.shape[1] - 1)]
        return pick + 1j * (c - self.b0[zi])


def _column_roots(model, sysm, V, cols, kmax):
    """The roots of chain columns ``cols`` only, at speeds V (one column each), and their certificates."""
    rho = model.rho
    b0, _, _ = chain_starts(rho, int(kmax))
    Om = np.asarray(V, float) * KMH / sysm.r
    d0 = _Groups(b0).starts(sysm, rho, Om, cols)
    b = b0[cols]
    d, conv = _newton(sysm, b, d0, Om, rho)
    cert = np.zeros(d.size, bool)
    for frac in (1.0, 0.1, 0.01):
        need = conv & ~cert
        if not need.any():
            break
        rad = np.minimum(0.5 * np.abs(d.real), DISC_MAX) * frac
        need &= rad > AXIS_ABS * (1 + np.abs(b + d.imag))
        p = np.flatnonzero(need)
        if p.size:
            cert[p[_disc_test(sysm, b[p], d[p], Om[p], rho, rad[p]) == 1]] = True
    return 1j * b + d, cert


def _newton(sysm, b, d, Om, rho):
    """s = j*b + d <- s + phi(s), phi the eigenvalue of -Lambda^-1 Z nearest 0 (vectorised)."""
    d = d.astype(complex).copy()
    conv = np.zeros(d.shape, bool)
    act = np.flatnonzero(np.isfinite(d))
    settle = np.zeros(d.shape, int)
    for _ in range(NEWTON_STEPS):
        if act.size == 0:
            break
        Z, lam, _ = _Z(sysm, b[act], d[act], Om[act], rho)
        phi = _eig(-Z / lam[..., :, None])[0]
        step = phi[np.arange(act.size), np.argmin(np.abs(phi), axis=1)]
        d[act] += step
        small = np.abs(step) <= 1e-14 * np.abs(d[act]) + 1e-300
        settle[act] = np.where(small, settle[act] + 1, 0)
        bad = ~np.isfinite(d[act])
        done = (settle[act] >= 2) | bad
        conv[act[done & ~bad]] = True
        act = act[~done]
    d[~conv] = np.nan
    return d, conv


def _disc_test(sysm, b, d, Om, rho, radius):
    """Rouche against the linearisation g2 at s0 = j*b + d: zeros of f in the disc, -1 if not proven."""
    m = rho.size
    Z, lam, _ = _Z(sysm, b, d, Om, rho)
    Phi = -Z / lam[..., :, None]
    phi, V, U = _eig(Phi)
    dist = np.abs(phi)
    inside = dist < radius[:, None]
    gap = np.min(np.abs(dist - radius[:, None]), axis=1)
    cond = _cond(V, U)
    inv = cond / np.where(gap > 0, gap, np.nan) / np.min(np.abs(lam), axis=1)
    re_max = np.abs(d.real) + radius
    taylor = np.max((TWO_PI * rho) ** 2 * np.exp(TWO_PI * rho * re_max[:, None]), axis=1) * radius ** 2 / 2
    s0 = 1j * b + d
    _, B1 = sysm.bounds(Om, s0.real - radius, s0.real + radius, s0.imag - radius, s0.imag + radius)
    q = inv * (taylor + B1 * radius)
    ok = np.nan_to_num(q, nan=np.inf) < ROUCHE_MARGIN * (2.0 ** (1.0 / m) - 1.0)
    return np.where(ok, inside.sum(axis=1), -1)


def _mode(sysm, b, d, Om, rho):
    """Null vector x of Z at the root, as wear amplitudes U = E^-1 x normalised U_1 = 1."""
    Z, _, _ = _Z(sysm, b, d, Om, rho)
    w, V, _ = _eig(Z)
    x = V[np.arange(d.size), :, np.argmin(np.abs(w), axis=1)]
    s = 1j * b + d
    U = x * np.exp(TWO_PI * rho * s[:, None])
    with np.errstate(invalid="ignore", divide="ignore"):
        return U / U[:, :1]


def unequal_roots(model, speed: ArrayLike, kmax: int = 15, sysm: TrackSystem | None = None) -> UnequalRoots:
    """All roots near the wear chains of every track, certified, with proven counts.

    Parameters
    ----------
    model : TracksModel
        A several-track model (any radii; point contacts).
    speed : array_like
        Speeds [km/h].
    kmax : int
        Highest spot number of track 1 (Im s < kmax + 1/2).
    sysm : TrackSystem, optional
        The model's system.

    Returns
    -------
    UnequalRoots

    Raises
    ------
    ParameterError
        A contact patch (this path takes point contacts) or a bad kmax.
    """
    if np.any(model.patch_length > 0):
        raise ParameterError("patch_length: the unequal-radii roots take point contacts (patch_length = 0)")
    if isinstance(kmax, bool) or int(kmax) != kmax or not 1 <= kmax <= 200:
        raise ParameterError(f"kmax = {kmax} is outside the allowed range 1..200")
    sysm = TrackSystem(model) if sysm is None else sysm
    rho = model.rho
    m = rho.size
    V = np.atleast_1d(np.asarray(speed, dtype=float))
    Omv = V * KMH / sysm.r
    b0, track, n_own = chain_starts(rho, int(kmax))
    nz = b0.size
    groups = _Groups(b0)
    Om = np.repeat(Omv, nz)
    bb = np.tile(b0, V.size)
    d0 = groups.starts(sysm, rho, Om, np.tile(np.arange(nz), V.size))
    d, conv = _newton(sysm, bb, d0, Om, rho)
    d = d.reshape(V.size, nz)
    conv = conv.reshape(V.size, nz)
    s = 1j * b0[None, :] + d
    # duplicates: two starts on one root
    srt = np.sort_complex(np.where(conv, s, np.inf))
    dup = np.any(np.abs(np.diff(srt, axis=1)) <= 1e-12 * (1 + np.abs(srt[:, 1:])), axis=1)
    # certify: discs clear of the axis and of the other roots
    sep = np.full((V.size, nz), np.inf)
    for off in range(1, min(nz, 2 * m + 1)):
        dd = np.abs(s[:, off:] - s[:, :-off])
        sep[:, off:] = np.minimum(sep[:, off:], np.nan_to_num(dd, nan=np.inf))
        sep[:, :-off] = np.minimum(sep[:, :-off], np.nan_to_num(dd, nan=np.inf))
    cert = np.zeros((V.size, nz), bool)
    flat_b = np.tile(b0, V.size)
    for frac in (0.4, 0.04):
        need = (conv & ~cert).ravel()
        if not need.any():
            break
        rad = np.minimum.reduce([frac * sep.ravel(), 0.5 * np.abs(d.real).ravel(),
                                 np.full(need.size, DISC_MAX)])
        need &= rad > AXIS_ABS * (1 + np.abs(s.ravel()))       # the phases' rounding
        p = np.flatnonzero(need)
        if p.size == 0:
            break
        c = _disc_test(sysm, flat_b[p], d.ravel()[p], Om[p], rho, rad[p])
        cert.ravel()[p[c == 1]] = True
    # counts on rectangles between the cuts
    cuts = _cuts(rho, int(kmax))
    lo = np.concatenate([[-cuts[0]], cuts[:-1]])
    hi = cuts
    Ov = Omv[:, None]
    B0, _ = sysm.bounds(Ov, -1e-3, np.inf, lo[None, :], hi[None, :])
    sR = C_STRIP * B0 / TWO_PI
    sL = -np.minimum(sR, 1e-3)
    th_lo = TWO_PI * rho[:, None] * lo[None, :]
    th_hi = TWO_PI * rho[:, None] * hi[None, :]
    hb = lambda th: np.where(np.cos(th) <= 0, 1.0, np.abs(np.sin(th))).min(axis=0)
    lb_h = np.minimum(hb(th_lo), hb(th_hi))[None, :]
    lb_v = np.minimum(np.abs(np.expm1(TWO_PI * rho.min() * sR)), np.abs(np.expm1(TWO_PI * rho.max() * sL)))
    lb_v = np.minimum(lb_v, np.abs(np.expm1(TWO_PI * rho.min() * sL)))
    q = B0 / np.minimum(lb_h, lb_v)
    proven = (q < ROUCHE_MARGIN * (2.0 ** (1.0 / m) - 1.0)) & (sR < 0.05)
    # the zeros at s = 0: every track has one (b0 lists each track's n = 0 once)
    g0_count = np.array([np.sum((b0 >= a) & (b0 < c)) if a < 0 else np.sum((b0 > a) & (b0 < c))
                         for a, c in zip(lo, hi)])
    im = s.imag
    found = np.stack([np.sum(conv & (im > a) & (im < c) & (s.real > sL[:, i:i + 1]), axis=1)
                      if a >= 0 else np.sum(conv & (np.abs(im) < c) & (s.real > sL[:, i:i + 1]), axis=1)
                      for i, (a, c) in enumerate(zip(lo, hi))], axis=1)
    counts_ok = np.all(proven & (found == g0_count[None, :]), axis=1)
    modes = _mode(sysm, flat_b, d.ravel(), Om, rho).reshape(V.size, nz, m)
    upper = conv & (s.real > 0) & (s.imag > 0)
    realpos = conv & (s.real > 0) & (b0[None, :] == 0) & (np.abs(s.imag) < 1e-12)
    failures: dict = {}
    for i, v in enumerate(V):
        why = []
        if not conv[i].all():
            why.append(f"{int((~conv[i]).sum())} chain root(s) lost by Newton")
        if dup[i]:
            why.append("two starts converged to one root")
        if not cert[i].all():
            why.append(f"{int((~cert[i]).sum())} root(s) not certified")
        if not counts_ok[i]:
            bad = np.flatnonzero(~(proven[i] & (found[i] == g0_count)))
            why.append("rectangle count not proven or not matched for Im s in "
                       f"{lo[bad[0]]:.3f}..{hi[bad[0]]:.3f}")
        if why:
            failures[float(v)] = why
    return UnequalRoots(speeds=V, roots=s, track=track, n_own=n_own, spots=s.imag[..., None] * rho,
                        k1=np.rint(s.imag).astype(int), modes=modes, certified=cert, counts_ok=counts_ok,
                        rhp_upper=upper.sum(axis=1), rhp_real=realpos.sum(axis=1), failures=failures)


# ---------------------------------------------------------------- along speed
def _roots_at(model, sysm, V, cols, kmax):
    """The roots of chain columns ``cols`` at speeds V (one column per speed), and the root sets."""
    r = unequal_roots(model, V, kmax, sysm=sysm)
    return r.roots[np.arange(V.size), cols], r


def unequal_map(model, vmin: float, vmax: float, dv: float = 0.1, kmax: int = 15,
                progress: bool | None = None) -> TrackMap:
    """The stability map with unequal radii: bands by bisection of certified roots in speed.

    Parameters
    ----------
    model : TracksModel
        Any radii, point contacts.
    vmin, vmax, dv : float
        Speed range and grid step [km/h].
    kmax : int
        Highest spot number of track 1.
    progress : bool, optional
        Progress bar on stderr.

    Returns
    -------
    TrackMap
        ``k`` of each band is track 1's spot number round(Im s); ``branch_index`` the track
        whose chain the root continues; the mode holds the wear amplitudes per track.
    """
    from .progress import Progress
    from .sweep import speed_grid
    sysm = TrackSystem(model)
    V = speed_grid(float(vmin), float(vmax), float(dv))
    parts = []
    bar = Progress(V.size, "roots", enabled=progress)
    try:
        for a in range(0, V.size, 100):
            parts.append(unequal_roots(model, V[a:a + 100], kmax, sysm=sysm))
            bar.update(min(100, V.size - a))
    finally:
        bar.close()
    roots = np.concatenate([p.roots for p in parts])
    cert = np.concatenate([p.certified for p in parts])
    failures: dict = {}
    for p in parts:
        failures.update(p.failures)
    ref = parts[0]
    cols = np.flatnonzero(ref.roots[0].imag > 0.5)
    u = roots.real > 0
    # every sign change of every chain root between grid speeds, bisected all at once
    ci, vi = [], []
    for col in cols:
        ch = np.flatnonzero(u[1:, col] != u[:-1, col])
        ci += [col] * ch.size
        vi += list(ch)
    ci, vi = np.array(ci, int), np.array(vi, int)
    a, b_ = V[vi].astype(float), V[vi + 1].astype(float)
    ua = u[vi, ci]
    live = b_ - a > EDGE_XTOL
    while np.any(live):
        mid = 0.5 * (a + b_)
        sm, _ = _column_roots(model, sysm, mid, ci, kmax)
        same = (sm.real > 0) == ua          # Newton's sign (certified away from the edge)
        a = np.where(live & same, mid, a)
        b_ = np.where(live & ~same, mid, b_)
        live &= np.isfinite(sm) & (b_ - a > EDGE_XTOL)
    edge = 0.5 * (a + b_)
    runs = []
    for col in cols:
        if not u[:, col].any():
            continue
        sel = ci == col
        pts = np.concatenate([[V[0]], np.sort(edge[sel]), [V[-1]]])
        state = bool(u[0, col])
        for j in range(pts.size - 1):
            if state:
                runs.append((col, pts[j], pts[j + 1], j == 0, j == pts.size - 2))
            state = not state
    bands = []
    curves: dict = {}
    if runs:
        rc = np.array([x[0] for x in runs])
        ra = np.array([x[1] for x in runs], float)
        rb = np.array([x[2] for x in runs], float)
        t = np.linspace(0.0, 1.0, PEAK_SAMPLES)
        samp = ra[:, None] + (rb - ra)[:, None] * t[None, :]
        sv, _ = _column_roots(model, sysm, samp.ravel(), np.repeat(rc, t.size), kmax)
        sv = sv.reshape(samp.shape)
        i = np.nanargmax(np.nan_to_num(sv.real, nan=-np.inf), axis=1)
        rows = np.arange(len(runs))
        lo_ = samp[rows, np.maximum(i - 1, 0)]
        hi_ = samp[rows, np.minimum(i + 1, t.size - 1)]
        f = lambda x: np.nan_to_num(_column_roots(model, sysm, x, rc, kmax)[0].real, nan=-np.inf)
        c = hi_ - INV_PHI * (hi_ - lo_)
        d = lo_ + INV_PHI * (hi_ - lo_)
        fc, fd = f(c), f(d)
        while np.any(hi_ - lo_ > PEAK_XTOL * 100):
            left = fc > fd
            hi_ = np.where(left, d, hi_)
            lo_ = np.where(left, lo_, c)
            c_new = np.where(left, hi_ - INV_PHI * (hi_ - lo_), d)
            d_new = np.where(left, c, lo_ + INV_PHI * (hi_ - lo_))
            fn = f(np.where(left, c_new, d_new))
            fc, fd = np.where(left, fn, fd), np.where(left, fc, fn)
            c, d = c_new, d_new
        vp = np.where(fc > fd, c, d)
        vp = np.where(sv[rows, i].real > np.maximum(fc, fd), samp[rows, i], vp)
        sp, rp = _roots_at(model, sysm, vp, rc, kmax)
        for n, (col, a_, b2, of, ot) in enumerate(runs):
            k1 = int(np.rint(sp[n].imag))
            tr = int(ref.track[col])
            bands.append(TrackBand(
                k=k1, v_from=float(a_), v_to=float(b2), open_from=bool(of), open_to=bool(ot),
                max_growth_per_rev=float(np.expm1(TWO_PI * sp[n].real)), v_max_growth=float(vp[n]),
                max_re=float(sp[n].real), branch=f"track {tr + 1}", branch_index=tr + 1,
                mode=mode_of(rp.modes[n, col]), s_peak=complex(sp[n]),
                spots=tuple(float(x) for x in sp[n].imag * model.rho)))
            curves.setdefault((k1, tr), []).append(
                (samp[n], np.expm1(TWO_PI * np.maximum(np.nan_to_num(sv[n].real), 0)), sv[n].imag))
    bands.sort(key=lambda b: (b.k, b.v_from, b.branch_index))
    m = model.m
    nk = int(kmax) + 1
    # grid roots arranged (nV, kmax + 1, m) by track 1's spot number and chain track, for the chart
    grid = np.full((V.size, nk, m), np.nan + 0j)
    gcert = np.ones((V.size, nk, m), bool)
    for col in range(roots.shape[1]):
        k1 = int(np.rint(ref.roots[0, col].imag))
        if 0 <= k1 < nk:
            grid[:, k1, ref.track[col]] = roots[:, col]
            gcert[:, k1, ref.track[col]] = cert[:, col]
    rhp_u = np.concatenate([p.rhp_upper for p in parts])
    tm = TrackMap(model=model, velocities=V, k=np.arange(nk), roots=grid, certified=gcert,
                  cluster=np.zeros(grid.shape, bool), rhp_upper=rhp_u,
                  rhp_real=np.concatenate([p.rhp_real for p in parts]), failed_velocities=[],
                  failures=failures, bands=bands, band_curves=curves)
    for i, v in enumerate(V):
        if float(v) not in failures and tm.bands_at(v) != rhp_u[i]:
            failures[float(v)] = [f"{tm.bands_at(v)} bands but {int(rhp_u[i])} certified unstable roots"]
    tm.failed_velocities = sorted(failures)
    return tm


def detuning_growth(model, speed: float, k: int, dr: ArrayLike) -> dict:
    """How the growth of the k-spot roots changes as r_2 - r_1 grows (:theory:`tracks`).

    Parameters
    ----------
    model : TracksModel
        A model with a ``dr`` field (the wheelset) or per-track ``radius`` (r_2 = r_1 + dr).
    speed : float
        Forward speed [km/h].
    k : int
        Track 1's spot number.
    dr : array_like
        Radius differences r_2 - r_1 [m] (e.g. 0 .. 3e-3).

    Returns
    -------
    dict
        ``dr`` [m], ``growth_per_rev`` (n_dr, m) [-] of the m roots near j*k (one per chain,
        ordered by track), ``spots`` (n_dr, m, m) each track's own spot number of each root,
        ``modes`` (n_dr, m, m), ``certified`` (n_dr, m).
    """
    dr = np.atleast_1d(np.asarray(dr, dtype=float))
    m = model.m
    out = {"dr": dr, "growth_per_rev": np.full((dr.size, m), np.nan),
           "spots": np.full((dr.size, m, m), np.nan),
           "modes": np.full((dr.size, m, m), np.nan + 0j), "certified": np.zeros((dr.size, m), bool)}
    for i, x in enumerate(dr):
        mod = model.replace(dr=float(x)) if hasattr(model, "dr") else model.replace(
            radius=tuple([model.radii[0], model.radii[0] + float(x)] + list(model.radii[2:])))
        r = unequal_roots(mod, [speed], int(k) + 1)
        # the root of each track's chain whose own spot number is k
        for t in range(m):
            sel = np.flatnonzero((r.track == t) & (r.n_own == k))
            if sel.size:
                c = sel[0]
                out["growth_per_rev"][i, t] = r.growth_per_rev[0, c]
                out["spots"][i, t] = r.spots[0, c]
                out["modes"][i, t] = r.modes[0, c]
                out["certified"][i, t] = r.certified[0, c]
    return out
