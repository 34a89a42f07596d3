"""Exact unstable speed bands of the wear chain, solved for (omega, V) directly.

A band edge is a speed V at which the k-spot root crosses the imaginary axis:
s_k = j*omega with e^(2*pi*j*omega) = mu(j*omega).  The multiplier in physical
frequency, mu(lambda) = 1 - Cwear + Cwear*H(lambda) (lambda = Omega*s [rad/s],
:theory:`wear-loop`), does not depend on speed, so the edge conditions separate:

* modulus: |mu(j*W)| = 1 at the physical frequency W = Omega*omega [rad/s]: a
  speed-independent scalar equation, solved once for all its roots W* (the unit
  crossings) by Brent's method on ln|mu(j*W)|;
* phase: 2*pi*omega = arg mu(j*W*) + 2*pi*k, so for every k the edge lies at
  Omega = 2*pi*W*/(2*pi*k + arg mu(j*W*)), i.e. V = 3.6*r*Omega [km/h].

Every crossing of Re s_k(V) = 0 is one of these (W*, k) pairs, so the edges of
all spot numbers come from a handful of scalar solves, exact to rounding, and no
band is missed however coarse the speed grid is.  Which intervals between edges
are unstable is decided by the exact root at each interval's midpoint.  The peak
growth in a band is found by golden-section search on the exact root Re s_k(V),
bracketed by a sampling of the band (and the first-order peaks of |mu(j*W)|).

Growth per revolution is e^(2*pi*Re s) - 1; per 1000 km it is
(1 + growth)^(1e6/(2*pi*r)).
"""
from __future__ import annotations

from dataclasses import dataclass, field
import math

import numpy as np

from .certificate.rational import disc_bounds
from .certificate.realzeros import real_zeros
from .certificate.rounding import STEP_RTOL, horner_rounding, rounding_bound, upper
from .characteristic import KMH, TWO_PI, WearLoopBatch, log1p_complex, log_abs_mu
from .errors import ConvergenceError
from .polynomials import polyder, polyval
from .roots import chain_root

__all__ = ["Band", "true_runs", "unit_crossings", "crossing_grid", "chain_bands", "BandSearch",
           "roots_beside_chain_bands"]

CROSSING_GRID = 40000     # log-spaced samples of |mu(j*W)| between the lowest and highest frequency
PROOF_STRIDE = 40         # every this many grid points start a segment of the crossings' proof
LADDER_STEPS = 10         # samples each side of a resonance, spacing x2 from |Re pole|/16
PEAK_SAMPLES = 33         # exact roots sampled in each band to bracket its maxima
PEAK_XTOL = 1e-7          # km/h: golden-section tolerance of the peak speed
INV_PHI = (math.sqrt(5.0) - 1.0) / 2.0   # golden-section ratio 1/phi
BRACKET_ITERATIONS = 200  # regula-falsi/bisection steps: bisection alone halves 2^-200, far past rounding


def true_runs(mask, labels=None) -> list[tuple[int, int]]:
    """The runs of consecutive True entries of ``mask`` (of equal ``labels``, if given).

    The one rule by which neighbouring unstable grid speeds form one band.

    Parameters
    ----------
    mask : array_like of bool
        One entry per grid speed.
    labels : array_like, optional
        A run also ends where the label changes (e.g. the spot number of a root).

    Returns
    -------
    list of (int, int)
        (first, last) index of each run, inclusive, in order.
    """
    mask = np.asarray(mask, bool)
    same = np.ones(max(mask.size - 1, 0), bool) if labels is None else \
        np.asarray(labels)[1:] == np.asarray(labels)[:-1]
    cont = mask[1:] & mask[:-1] & same                 # j and j + 1 in one run
    starts = np.flatnonzero(mask & np.concatenate([[True], ~cont]))
    ends = np.flatnonzero(mask & np.concatenate([~cont, [True]]))
    return [(int(a), int(b)) for a, b in zip(starts, ends)]


@dataclass
class Band:
    """Speed interval where the k-spot root is unstable (Re s_k > 0).

    Attributes
    ----------
    k : int
        Spot number.
    v_from, v_to : float
        Edges [km/h] (exact crossings of Re s_k = 0, or the range ends if open).
    open_from, open_to : bool
        The band continues below vmin / above vmax.
    max_growth_per_rev : float
        Peak growth per revolution e^(2*pi*Re s_k) - 1 [-] in the band.
    v_max_growth : float
        Speed of the peak [km/h].
    max_re : float
        Re s_k at the peak [1/rad].
    branch : str
        Which root: "chain" (the wear-chain root s_k), "off-chain" (a root of
        ``RootSet.mechanical``; k is its nearest spot number round(Im s) >= 1) or
        "real" (a real root, k = 0).  Bands with k >= 1 at a speed number
        ``rhp_upper`` there, real bands ``rhp_real``.
    """

    k: int
    v_from: float
    v_to: float
    open_from: bool
    open_to: bool
    max_growth_per_rev: float
    v_max_growth: float
    max_re: float
    branch: str = "chain"

    def growth_per_1000km(self, r: float) -> float:
        """Amplitude factor gained over 1000 km at the peak, minus 1 [-] (:theory:`delay-equation`).

        (1 + growth per revolution)^(1e6/(2*pi*r)) - 1.

        Parameters
        ----------
        r : float
            Wheel radius [m].

        Returns
        -------
        float
            Growth over 1000 km [-].
        """
        revs = 1e6 / (2 * math.pi * r)
        exponent = revs * math.log1p(self.max_growth_per_rev)
        return math.expm1(exponent) if exponent < 709.0 else math.inf      # inf past 1e308

    def as_dict(self) -> dict:
        """The band as JSON-ready numbers (speeds in km/h, growth per revolution [-])."""
        return {"k": self.k, "branch": self.branch, "v_from": self.v_from, "v_to": self.v_to,
                "open_from": self.open_from, "open_to": self.open_to,
                "max_growth_per_rev": self.max_growth_per_rev, "v_max_growth": self.v_max_growth}


def _log_mu_modulus(sysm: WearLoopBatch, W, P=1.0):
    """ln|mu(j*W)| in physical frequency W [rad/s] (row 0 of the system), without cancellation.

    log1p(2*Re w + |w|^2)/2 with w = P*Q/D the wear term: its sign is that of
    2*Re G - kappa*|G|^2 (mu = 1 - kappa*G) to the rounding of w, however small kappa is.
    """
    s = 1j * np.asarray(W, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):     # W on an undamped pole: |mu| = inf
        return log_abs_mu(P * polyval(sysm.Qphys[0], s) / polyval(sysm.Dphys[0], s))


def crossing_grid(sysm: WearLoopBatch, w_lo: float, w_hi: float) -> tuple[np.ndarray, np.ndarray]:
    """The frequency grid of :func:`unit_crossings` and the wear term Q/D(j*W) on it.

    Log-spaced, refined around every resonance (the imaginary parts of the mechanical
    poles, with spacing down to their damping |Re p|/16).

    Parameters
    ----------
    sysm : WearLoopBatch
        The system (row 0).
    w_lo, w_hi : float
        Physical frequency range [rad/s].

    Returns
    -------
    W : np.ndarray
        Frequencies [rad/s].
    wt : np.ndarray complex
        Q/D at j*W [-].
    """
    grid = [np.geomspace(w_lo, w_hi, CROSSING_GRID)]
    poles = np.ravel(sysm.physical_poles())
    for p in poles[poles.imag > 0]:
        offs = abs(p.real) / 16.0 * 2.0 ** np.arange(LADDER_STEPS)
        grid.append(np.concatenate([p.imag - offs, [p.imag], p.imag + offs]))
    W = np.unique(np.concatenate(grid))
    W = W[(W > w_lo) & (W < w_hi)]
    with np.errstate(divide="ignore", invalid="ignore"):
        wt = polyval(sysm.Qphys[0], 1j * W) / polyval(sysm.Dphys[0], 1j * W)
    return W, wt


def unit_crossings(sysm: WearLoopBatch, w_lo: float, w_hi: float,
                   P: float = 1.0, grid=None) -> tuple[np.ndarray, np.ndarray]:
    """All W in (w_lo, w_hi) [rad/s] with |mu(j*W)| = 1, proven, and the local maxima of |mu(j*W)|.

    The sign of ln|mu(j*W)| is that of phi(W) = |mu(j*W)|^2 - 1 = 2*Re w + |w|^2 (w = P*Q/D
    the wear term), real analytic in W.  Every segment of the grid (log-spaced, refined
    around every resonance, :func:`crossing_grid`) is covered by a disc on which
    :func:`_unit_data` bounds phi, phi' and phi'' (Taylor majorants of Q and D, with the
    layer's rounding), and :func:`stability.certificate.realzeros.real_zeros` proves each
    segment free of crossings or holding exactly one, halving the others: no crossing is
    missed between grid points, two close ones included.  Each isolated crossing is then
    solved by regula falsi to rounding.

    Parameters
    ----------
    sysm : WearLoopBatch
        The system (row 0 is used: scalar parameters).
    w_lo, w_hi : float
        Physical frequency range [rad/s].
    P : float
        Factor of the wear term, mu = 1 + P*Q/D: 1 for a point contact, F(j*k)^2 of the
        contact patch for the k-spot branch (:theory:`patch`).
    grid : (W, Q/D(j*W)), optional
        The frequency grid and the wear term on it, from :func:`crossing_grid` (reused
        for every k with a patch).

    Returns
    -------
    crossings : ndarray
        W with |mu(j*W)| = 1 [rad/s], sorted (:theory:`wear-loop, certification`).
    peaks : ndarray
        Grid local maxima of |mu(j*W)| [rad/s].

    Raises
    ------
    ConvergenceError
        Where a segment can be neither proven free nor isolated (a double crossing, |mu| = 1
        tangentially, or one on a grid point): the crossings there are not known.
    """
    W, wt = crossing_grid(sysm, w_lo, w_hi) if grid is None else grid
    with np.errstate(divide="ignore", invalid="ignore"):
        f = log_abs_mu(P * wt)
    i = np.arange(1, W.size - 1)
    peaks = W[i[(f[i] >= f[i - 1]) & (f[i] >= f[i + 1]) & (f[i] > f[i - 1] + f[i + 1] - f[i])]]
    Qp, Dp = sysm.Qphys[0], sysm.Dphys[0]
    ends = np.unique(np.concatenate([W[::PROOF_STRIDE], W[-1:]]))    # the proof's starting segments
    iso = real_zeros(_unit_data(Qp, Dp, P), ends[:-1], ends[1:])
    if np.any(iso.count < 0):
        j = int(np.flatnonzero(iso.count < 0)[0])
        raise ConvergenceError(f"the unit crossings |mu(j*W)| = 1 between W = {ends[j]:.9g} and "
                               f"{ends[j + 1]:.9g} rad/s could not be isolated (a crossing of "
                               f"multiplicity 2, |mu| = 1 tangentially?)")
    g = lambda w: _log_mu_modulus(sysm, w, P)
    a, b, fa, fb = _grid_brackets(W, f, iso.lo, iso.hi, g)
    good = np.sign(fa) * np.sign(fb) < 0
    roots = _bracketed_roots(g, a[good], b[good], fa[good], fb[good])
    # a proven crossing whose computed end values round to one sign: the segment's midpoint
    # (the segment is within rounding of the crossing)
    roots = np.concatenate([roots, 0.5 * (a[~good] + b[~good])])
    return np.sort(roots), peaks


def _grid_brackets(W, f, lo, hi, g):
    """The grid cell of each isolating segment (lo, hi) where the sampled sign changes.

    The segment holds exactly one crossing, so the sampled ln|mu| changes sign an odd number
    of times along the grid points inside it; the first such cell is the bracket (the grid's
    own cell: the crossing is then solved from the same bracket as a plain grid search).
    """
    a, b = lo.copy(), hi.copy()
    fa, fb = g(lo), g(hi)
    for i in range(lo.size):
        j0, j1 = np.searchsorted(W, [lo[i], hi[i]], side="right")
        x = np.concatenate([[lo[i]], W[j0:j1][W[j0:j1] < hi[i]], [hi[i]]])
        y = np.concatenate([[fa[i]], f[j0:j0 + x.size - 2], [fb[i]]])
        ch = np.flatnonzero(np.sign(y[1:]) * np.sign(y[:-1]) < 0)
        if ch.size:
            j = int(ch[0])
            a[i], b[i], fa[i], fb[i] = x[j], x[j + 1], y[j], y[j + 1]
    return a, b, fa, fb


def _unit_data(Qp, Dp, P):
    """``data(c, h, rows)`` of :func:`~stability.certificate.realzeros.real_zeros` for phi(W).

    phi(z) = a(z) + b(z) + a(z)*b(z), a(z) = w(j*z), b(z) = w(-j*z), w = P*Q/D with real
    coefficients: analytic, real for real z (b = conj a there), |mu(j*W)|^2 - 1 on the
    real axis.  On the disc |z - c| <= h, |a^(i)|, |b^(i)| <= S_i = sup |w^(i)| on
    |lambda - j*c| <= h (:func:`stability.certificate.rational.disc_bounds`; the disc about
    -j*c is its mirror image), so |phi''| <= 2*S2*(1 + S0) + 2*S1^2.  phi(c), phi'(c) =
    2*Re(j*w'*(1 + conj w)) come from Horner's rule, with the layer's rounding bounds.
    """
    absP = abs(float(P))
    dQ, dD = polyder(Qp), polyder(Dp)
    deg = Dp.size - 1

    aQp, aDp, adQ, adD = np.abs(Qp), np.abs(Dp), np.abs(dQ), np.abs(dD)

    def data(c, h, rows):
        lam = 1j * np.asarray(c, float)
        x = np.abs(lam)
        q, qd, d, dd = (polyval(p, lam) for p in (Qp, dQ, Dp, dD))
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            eq, ed = horner_rounding(polyval(aQp, x), deg), horner_rounding(polyval(aDp, x), deg)
            eqd, edd = horner_rounding(polyval(adQ, x), deg), horner_rounding(polyval(adD, x), deg)
            ad_ = np.abs(d)
            r = q / d
            w = P * r
            w1 = P * (qd - r * dd) / d
            ar, aw, aw1 = np.abs(r), np.abs(w), np.abs(w1)
            er = (eq + ar * ed) / ad_ + rounding_bound(ar, 2)
            ew = absP * er + rounding_bound(aw, 2)
            ew1 = (absP * (eqd + ar * edd + np.abs(dd) * er) / ad_ + aw1 * ed / ad_
                   + rounding_bound(aw1, 6))
            f0 = 2.0 * w.real + aw * aw
            f1 = 2.0 * np.real(1j * w1 * (1.0 + np.conj(w)))
            e0 = 2.0 * ew * (1.0 + aw) + ew * ew + rounding_bound(2.0 * np.abs(w.real) + aw * aw, 4)
            e1 = 2.0 * (ew1 * (1.0 + aw + ew) + aw1 * ew) + rounding_bound(2.0 * aw1 * (1.0 + aw), 6)
            S0, S1, S2 = disc_bounds(Qp, Dp, lam, h, 3)
            S0, S1, S2 = absP * S0, absP * S1, absP * S2
            M2 = upper(2.0 * S2 * (1.0 + S0) + 2.0 * S1 * S1)
        bad = ~(np.isfinite(f0) & np.isfinite(f1) & np.isfinite(e0) & np.isfinite(e1))
        return (np.where(bad, 0.0, f0), np.where(bad, 0.0, f1), np.where(bad, np.inf, e0),
                np.where(bad, np.inf, e1), np.where(bad, np.inf, M2))

    return data


def _bracketed_roots(f, a, b, fa, fb, iterations: int = BRACKET_ITERATIONS):
    """Roots of f in the brackets [a, b] (f(a)*f(b) < 0), all at once, to rounding.

    Regula falsi with the Illinois modification (superlinear), with a bisection
    step whenever the bracket does not shrink by half: always converges.
    """
    a, b, fa, fb = (np.array(x, dtype=float) for x in (a, b, fa, fb))
    side = np.zeros(a.size, int)
    for _ in range(iterations):
        width = b - a
        active = width > STEP_RTOL * np.maximum(np.abs(a), np.abs(b))
        if not active.any():
            break
        with np.errstate(divide="ignore", invalid="ignore"):
            x = b - fb * (b - a) / (fb - fa)
        bad = ~np.isfinite(x) | (x <= a) | (x >= b)
        x = np.where(bad, 0.5 * (a + b), x)
        fx = f(x)
        left = np.sign(fx) == np.sign(fa)         # the root lies in [x, b]
        zero = fx == 0
        a_new = np.where(left, x, a)
        b_new = np.where(left, b, x)
        fa_new = np.where(left, fx, np.where(side == -1, 0.5 * fa, fa))
        fb_new = np.where(left, np.where(side == 1, 0.5 * fb, fb), fx)
        side = np.where(left, 1, -1)
        slow = (b_new - a_new) > 0.5 * width      # force a bisection next time
        mid = 0.5 * (a_new + b_new)
        if slow.any():
            fm = f(mid)
            lm = np.sign(fm) == np.sign(fa_new)
            a_new = np.where(slow & lm, mid, a_new)
            fa_new = np.where(slow & lm, fm, fa_new)
            b_new = np.where(slow & ~lm, mid, b_new)
            fb_new = np.where(slow & ~lm, fm, fb_new)
        a, b, fa, fb = (np.where(active & ~zero, n, o) for n, o in
                        ((a_new, a), (b_new, b), (fa_new, fa), (fb_new, fb)))
        a = np.where(zero, x, a)
        b = np.where(zero, x, b)
    return np.where(np.abs(fa) < np.abs(fb), a, b)


@dataclass
class BandSearch:
    """All bands of one parameter set, with the curves drawn in the chart.

    Attributes
    ----------
    bands : list of Band
        The unstable bands, speeds in km/h.
    curves : dict
        k -> list of (V [km/h], growth per revolution [-], Im s [1/rad]) arrays along each band.
    edges : dict
        k -> exact edge speeds [km/h] in the range.
    unresolved : list of (k, from, to)
        Intervals [km/h] between edges where Newton's method lost the k-spot root
        (e.g. an undamped mode exactly at resonance with it): their stability is not
        decided here, and the map reports them as failures.
    """

    bands: list
    curves: dict         # k -> list of (V, growth per revolution, Im s) arrays along each band
    edges: dict          # k -> exact edge speeds [km/h] in the range
    unresolved: list = field(default_factory=list)   # (k, from, to [km/h]) where the root was lost


def _patch_edges(sysm, r, kmax, vmin, vmax, w_lo, w_hi):
    """k -> edge speeds [km/h] with a contact patch, and the first-order peaks [rad/s].

    With the patch, mu(j*omega) = 1 + F(j*omega)^2*Q(j*W)/D(j*W) depends on omega itself,
    not only on W = Omega*omega, so the edge conditions no longer separate.  Seeds come
    from the point-contact construction with F frozen at F(j*k) (the patch moves band
    edges only at second order, :theory:`patch`); each is refined by Newton's method
    in (omega, V) on log mu(j*omega; V) = 2*pi*j*(omega - k) to rounding.
    """
    from .patch import patch_filter
    phi = float(sysm.phi[0])
    out, peaks = {}, []
    Qp, Dp = sysm.Qphys[0], sysm.Dphys[0]

    def resid(om, V, k):
        """log mu(j*omega; V) - 2*pi*j*(omega - k): zero at a band edge.

        Parameters
        ----------
        om : np.ndarray
            Im s of the root on the axis [1/rad].
        V : np.ndarray
            Speed [km/h].
        k : int
            Spot number.
        """
        lam = 1j * om * V * KMH / r
        F, _ = patch_filter(1j * om, phi, sysm.pressure)
        with np.errstate(divide="ignore", invalid="ignore"):
            w = F * F * polyval(Qp, lam) / polyval(Dp, lam)
        return log1p_complex(w) - TWO_PI * 1j * (om - k)

    grid = crossing_grid(sysm, w_lo, w_hi)             # speed- and k-independent
    for k in range(1, kmax + 1):
        Fk, _ = patch_filter(np.array([1j * k]), phi, sysm.pressure)
        Pk = float(np.real(Fk[0]) ** 2)
        if Pk <= PATCH_NEUTRAL ** 2:                   # phi*k = m*pi: the branch is neutral
            out[k] = np.array([])
            continue
        Wc, Wp = unit_crossings(sysm, w_lo, w_hi, Pk, grid=grid)
        peaks.append(Wp)
        with np.errstate(divide="ignore", invalid="ignore"):
            arg = np.angle(1.0 + Pk * polyval(Qp, 1j * Wc) / polyval(Dp, 1j * Wc))
        Om = TWO_PI * Wc / (TWO_PI * k + arg)
        V = Om * r / KMH
        om = Wc / Om
        keep = (V > vmin * (1 - 1e-3)) & (V < vmax * (1 + 1e-3))
        V, om = V[keep], om[keep]
        for _ in range(PATCH_NEWTON_STEPS):            # Newton in (omega, V), both real
            if V.size == 0:
                break
            r0 = resid(om, V, k)
            hw, hv = 1e-7, 1e-7 * V
            jw = (resid(om + hw, V, k) - r0) / hw
            jv = (resid(om, V + hv, k) - r0) / hv
            det = jw.real * jv.imag - jv.real * jw.imag
            d_om = (r0.real * jv.imag - jv.real * r0.imag) / det
            d_v = (jw.real * r0.imag - r0.real * jw.imag) / det
            om, V = om - d_om, V - d_v
            if np.all(np.abs(d_v) <= 1e-12 * V):
                break
        out[k] = np.sort(V[(V > vmin) & (V < vmax) & np.isfinite(V)])
    return out, (np.concatenate(peaks) if peaks else np.array([]))


PATCH_NEUTRAL = 1e-8        # |F(j*k)| below this: phi*k = m*pi, the k-spot root is neutral
PATCH_NEWTON_STEPS = 12     # Newton steps of a patch band edge in (omega, V) from its seed


def _edge_speeds(sysm, Wc, r, kmax, vmin, vmax):
    """k -> sorted edge speeds [km/h] in (vmin, vmax) from the unit crossings Wc."""
    s = 1j * Wc
    with np.errstate(divide="ignore", invalid="ignore"):
        arg = np.angle(1.0 + polyval(sysm.Qphys[0], s) / polyval(sysm.Dphys[0], s))
    out = {}
    for k in range(1, kmax + 1):
        Om = TWO_PI * Wc / (TWO_PI * k + arg)
        V = Om * r / KMH
        out[k] = np.sort(V[(V > vmin) & (V < vmax)])
    return out


def _golden_max(sysm, ks, a, b):
    """Maximise Re s_k(V) on [a, b] for many (k, a, b) at once (golden-section search)."""
    a, b = a.astype(float).copy(), b.astype(float).copy()
    f = lambda V: np.nan_to_num(chain_root(sysm, V, ks, strict=False).real, nan=-np.inf)
    c = b - INV_PHI * (b - a)
    d = a + INV_PHI * (b - a)
    fc, fd = f(c), f(d)
    while np.any(b - a > PEAK_XTOL):
        left = fc > fd                   # the maximum lies in [a, d]
        b = np.where(left, d, b)
        a = np.where(left, a, c)
        c_new = np.where(left, b - INV_PHI * (b - a), d)
        d_new = np.where(left, c, a + INV_PHI * (b - a))
        need = np.where(left, c_new, d_new)
        fn = f(need)
        fc, fd = np.where(left, fn, fd), np.where(left, fc, fn)
        c, d = c_new, d_new
    x = np.where(fc > fd, c, d)
    return x, np.maximum(fc, fd)


def chain_bands(sysm: WearLoopBatch, vmin: float, vmax: float, kmax: int, curve_points: int = 60,
                grid: np.ndarray | None = None, re_grid: np.ndarray | None = None) -> BandSearch:
    """Exact unstable bands of every spot number k = 1..kmax in (vmin, vmax) [km/h].

    The edge conditions |mu(j*W)| = 1 and 2*pi*omega = arg mu(j*W) + 2*pi*k of the
    module docstring (:theory:`wear-loop`).

    Parameters
    ----------
    sysm : WearLoopBatch
        The model's system (scalar parameters; its speeds do not matter).
    vmin, vmax : float
        Speed range [km/h].
    kmax : int
        Highest spot number.
    curve_points : int
        Points per band of the growth curve drawn in the chart.
    grid, re_grid : arrays, optional
        Speeds [km/h] and Re s_k on them (nV, kmax) already computed: they seed the
        peak search (the exact peaks are found either way).

    Returns
    -------
    BandSearch
        Bands, their growth curves and the exact edges.

    Raises
    ------
    ConvergenceError
        If the wear-chain Newton does not converge at a speed the search needs.
    """
    r = float(np.ravel(sysm.radius)[0])
    if sysm.wear_free[0]:              # mu = 1: every root neutral, no band
        return BandSearch(bands=[], curves={}, edges={k: np.array([]) for k in range(1, kmax + 1)})
    w_lo = 0.5 * vmin * KMH / r
    w_hi = (kmax + 0.5) * vmax * KMH / r
    if sysm.has_patch:
        edges, Wp = _patch_edges(sysm, r, kmax, vmin, vmax, w_lo, w_hi)
    else:
        Wc, Wp = unit_crossings(sysm, w_lo, w_hi)
        edges = _edge_speeds(sysm, Wc, r, kmax, vmin, vmax)
    # intervals between consecutive edges, one exact root at each midpoint decides its sign
    ks, lo, hi = [], [], []
    for k in range(1, kmax + 1):
        pts = np.concatenate([[vmin], edges[k], [vmax]])
        ks += [k] * (pts.size - 1)
        lo += list(pts[:-1])
        hi += list(pts[1:])
    ks, lo, hi = np.array(ks), np.array(lo), np.array(hi)
    mid_re = chain_root(sysm, 0.5 * (lo + hi), ks, strict=False).real
    unresolved = [(int(k), float(a), float(b)) for k, a, b, r in zip(ks, lo, hi, mid_re) if np.isnan(r)]
    unstable = mid_re > 0
    # merge unstable runs into bands
    runs = []
    for k in range(1, kmax + 1):
        sel = np.flatnonzero(ks == k)
        for j0, j1 in true_runs(unstable[sel]):
            runs.append((k, lo[sel[j0]], hi[sel[j1]], j0 == 0, j1 == sel.size - 1))
    if not runs:
        return BandSearch(bands=[], curves={}, edges=edges, unresolved=unresolved)
    bk = np.array([b[0] for b in runs])
    ba = np.array([b[1] for b in runs])
    bb = np.array([b[2] for b in runs])
    # bracket the maxima: samples of each band plus the first-order peaks of |mu|
    t = np.linspace(0.0, 1.0, PEAK_SAMPLES)
    samp = ba[:, None] + (bb - ba)[:, None] * t[None, :]
    fo = 3.6 * r * Wp[None, :] / bk[:, None]          # V = 3.6*r*W/k (km/h), Im s ~ k
    fo = np.where((fo > ba[:, None]) & (fo < bb[:, None]), fo, np.nan)
    samp = np.sort(np.concatenate([samp, fo], axis=1), axis=1)
    samp = np.where(np.isnan(samp), bb[:, None], samp)
    Rs = np.nan_to_num(chain_root(sysm, samp, bk[:, None], strict=False).real, nan=-np.inf)
    j = np.argmax(Rs, axis=1)
    jl = np.maximum(j - 1, 0)
    jr = np.minimum(j + 1, samp.shape[1] - 1)
    rows = np.arange(len(runs))
    vpk, repk = _golden_max(sysm, bk, samp[rows, jl], samp[rows, jr])
    better = Rs[rows, j] > repk
    vpk = np.where(better, samp[rows, j], vpk)
    repk = np.where(better, Rs[rows, j], repk)
    if grid is not None and re_grid is not None:     # a grid speed can only confirm the maximum
        for i, (k, a, b, _, _) in enumerate(runs):
            inside = (grid >= a) & (grid <= b)
            if inside.any():
                jj = np.argmax(np.where(inside, re_grid[:, k - 1], -np.inf))
                if re_grid[jj, k - 1] > repk[i]:
                    vpk[i], repk[i] = grid[jj], re_grid[jj, k - 1]
    bands = [Band(k=int(k), v_from=float(a), v_to=float(b), open_from=bool(of), open_to=bool(ot),
                  max_growth_per_rev=float(np.expm1(TWO_PI * rp)), v_max_growth=float(vp),
                  max_re=float(rp))
             for (k, a, b, of, ot), vp, rp in zip(runs, vpk, repk)]
    tc = np.linspace(0.0, 1.0, curve_points)
    Vc = ba[:, None] + (bb - ba)[:, None] * tc[None, :]
    sc = chain_root(sysm, Vc, bk[:, None], strict=False)
    curves: dict = {}
    for i, b in enumerate(bands):
        curves.setdefault(b.k, []).append((Vc[i], np.expm1(TWO_PI * np.maximum(sc[i].real, 0.0)),
                                           sc[i].imag))
    return BandSearch(bands=bands, curves=curves, edges=edges, unresolved=unresolved)


def roots_beside_chain_bands(chain: np.ndarray, chain_unstable: np.ndarray, covered: set,
                             off_chain: list) -> list:
    """The unstable roots of one speed that the chain bands do not hold: one band per root.

    The chain bands (:func:`chain_bands`) hold one unstable root for every spot number k
    whose band covers the speed.  Next to a lightly damped mode the wear-chain root and a
    mechanical root can swap (the chain Newton then lands on the stable one of the pair,
    the mechanical start on the unstable one): that unstable root is the chain band's,
    not a second band.  Conversely an unstable chain root where no chain band of its k
    covers the speed needs a band of its own.  So per k >= 1: a covered k whose chain root
    is stable claims its unstable off-chain root nearest to j*k; an uncovered k whose chain
    root is unstable adds that root; every other unstable off-chain root stays.

    Parameters
    ----------
    chain : np.ndarray complex, shape (kmax + 1,)
        Wear-chain roots s_k at this speed [1/rad] (index k).
    chain_unstable : np.ndarray of bool, shape (kmax + 1,)
        Re s_k > 0, certified.
    covered : set of int
        Spot numbers k >= 1 whose chain band covers this speed.
    off_chain : list of (int, complex)
        Unstable roots off the chain with Im s > 0, labelled by spot number k >= 1.

    Returns
    -------
    list of (int, complex)
        (k, root) of every unstable root that needs a band besides the chain bands.
    """
    out = list(off_chain)
    ks = np.arange(len(chain))
    cov = np.zeros(len(chain), bool)
    cov[[k for k in covered if 0 < k < len(chain)]] = True
    todo = np.flatnonzero((cov != np.asarray(chain_unstable, bool)) & (ks > 0))
    for k in todo:
        k = int(k)
        if cov[k]:                                         # covered, its chain root stable
            mine = [i for i, (kk, _) in enumerate(out) if kk == k]
            if mine:
                out.pop(min(mine, key=lambda i: abs(out[i][1] - 1j * k)))
        else:                                              # unstable chain root, not covered
            out.append((k, complex(chain[k])))
    return out
