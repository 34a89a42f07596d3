"""The speed-independent edge equations of the wear loop, and its roots along each branch.

A band edge is a speed V at which a root crosses the imaginary axis, s = j*omega.  With a
point contact and equal radii the loop's matrix N(s) = diag(kappa)*K(Omega*s) depends on s only
through the physical frequency W = Omega*omega [rad/s], so the edge conditions separate, branch
by branch (every root has e^(2*pi*s) = lambda_j(M(s)), an eigenvalue of M = I - N;
:theory:`band-edges, tracks`):

* modulus: |lambda_j(M(j*W))| = 1: a speed-independent equation, solved once for all its roots
  W* (the unit crossings) on a frequency grid refined around every pole of K, each sign change
  solved to rounding;
* phase: 2*pi*omega = arg lambda_j(M(j*W*)) + 2*pi*k, so for every strip k the edge lies at
  Omega = 2*pi*W*/(2*pi*k + arg lambda_j), V = 3.6*r*Omega [km/h].

One track (m = 1) is the fast specialisation: lambda = mu = 1 - kappa*K, one branch,
:func:`unit_crossings` on ln|mu(j*W)| without cancellation, and the root of strip k by the wear
chain's Newton (:func:`stability.wearloop.chain.chain_root`).  Several tracks follow the
eigenvalues of M along the grid by continuity (:func:`branch_crossings`) and each branch's
root by Newton on its eigenvalue (:func:`stability.tracks_roots.branch_roots`).  With a contact
patch N depends on omega itself and the conditions no longer separate: the point-contact
construction with the filter frozen at F(j*k) gives the seeds, refined by Newton's method in
(omega, V) (:theory:`patch`).

:func:`branch_set` gives the one interface the band search uses for either structure
(:class:`ScalarBranches`, :class:`MatrixBranches`): the edges of every (k, branch), the root of
a branch at any speeds, and which branches are exactly neutral.
"""
from __future__ import annotations

import numpy as np

from ..certificate.rational import disc_bounds
from ..certificate.realzeros import real_zeros
from ..certificate.rounding import STEP_RTOL, horner_rounding, rounding_bound, upper
from ..characteristic import KMH, TWO_PI, TrackSystem, WearLoopBatch, log1p_complex, log_abs_mu
from ..errors import ConvergenceError
from ..patch import PATCH_NOTCH, patch_filter
from ..polynomials import polyder, polyval
from ..tracks_roots import eigvals_stack, branch_roots, eig_stack, unit_segments
from .chain import chain_root

__all__ = ["unit_crossings", "crossing_grid", "bracketed_roots", "branch_crossings", "branch_set",
           "ScalarBranches", "MatrixBranches", "CROSSING_GRID", "LADDER_STEPS", "BRACKET_ITERATIONS"]

CROSSING_GRID = 40000     # log-spaced samples of |mu(j*W)| between the lowest and highest frequency
LADDER_STEPS = 10         # samples each side of a resonance, spacing x2 from |Re pole|/16
BRACKET_ITERATIONS = 200  # regula-falsi/bisection steps: bisection alone halves 2^-200, far past rounding
PROOF_STRIDE = 40         # every this many grid points start a segment of the crossings' proof
UNDAMPED_RTOL = 1e-9      # |Re p| below this times |p|: an undamped mode (the grid steps around p)


# ---------------------------------------------------------------- one track: mu itself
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
    poles, with spacing down to their damping |Re p|/16; about an undamped pole, where mu is
    infinite, from UNDAMPED_RTOL*|p| on either side, the pole itself left out).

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
        if abs(p.real) <= UNDAMPED_RTOL * abs(p):       # an undamped mode: mu is infinite at p
            offs = UNDAMPED_RTOL * abs(p) * 4.0 ** np.arange(LADDER_STEPS)
            grid.append(np.concatenate([p.imag - offs, p.imag + offs]))
            continue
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
        tangentially, or one on a grid point) away from the poles: the crossings there are not
        known.  Next to an undamped pole (|mu| infinite at it) and a lightly damped one, such
        segments are left to the grid's samples (refined about the poles) and said to be so
        (:theory:`band-edges`).
    """
    W, wt = crossing_grid(sysm, w_lo, w_hi) if grid is None else grid
    with np.errstate(divide="ignore", invalid="ignore"):
        f = log_abs_mu(P * wt)
    i = np.arange(1, W.size - 1)
    peaks = W[i[(f[i] >= f[i - 1]) & (f[i] >= f[i + 1]) & (f[i] > f[i - 1] + f[i + 1] - f[i])]]
    Qp, Dp = sysm.Qphys[0], sysm.Dphys[0]
    poles = np.ravel(sysm.physical_poles())
    holes = _scalar_holes(poles, W)                  # about the undamped poles: sampled
    ends = np.unique(np.concatenate([W[::PROOF_STRIDE], W[-1:], np.ravel(holes)]))
    a0, b0 = ends[:-1], ends[1:]
    mid = 0.5 * (a0 + b0)
    inside = np.zeros(a0.size, bool)
    for lo, hi in holes:
        inside |= (mid > lo) & (mid < hi)
    a0, b0 = a0[~inside], b0[~inside]
    iso = real_zeros(_unit_data(Qp, Dp, P), a0, b0)
    bad = np.flatnonzero(np.asarray(iso.count) < 0)
    near = _near_light_poles(poles, a0[bad], b0[bad])      # left to the samples next to a light pole
    if not near.all():
        j = int(bad[np.flatnonzero(~near)[0]])
        raise ConvergenceError(f"the unit crossings |mu(j*W)| = 1 between W = {a0[j]:.9g} and "
                               f"{b0[j]:.9g} rad/s could not be isolated (a crossing of "
                               f"multiplicity 2, |mu| = 1 tangentially?)")
    holes = holes + [(float(a0[j]), float(b0[j])) for j in bad]
    g = lambda w: _log_mu_modulus(sysm, w, P)
    a, b, fa, fb = _grid_brackets(W, f, iso.lo, iso.hi, g)
    good = np.sign(fa) * np.sign(fb) < 0
    roots = bracketed_roots(g, a[good], b[good], fa[good], fb[good])
    # a proven crossing whose computed end values round to one sign: the segment's midpoint
    # (the segment is within rounding of the crossing)
    roots = [roots, 0.5 * (a[~good] + b[~good])]
    for lo, hi in holes:                             # the samples' sign changes in the holes
        sel = np.flatnonzero((W >= lo) & (W <= hi))
        if sel.size > 1:
            ws, fs = W[sel], f[sel]
            ch = np.flatnonzero(np.sign(fs[1:]) * np.sign(fs[:-1]) < 0)
            if ch.size:
                roots.append(bracketed_roots(g, ws[ch], ws[ch + 1], fs[ch], fs[ch + 1]))
    return np.sort(np.concatenate(roots)), peaks


HOLE_NEAR = 1e-2          # an undecided segment within this times |p| of a pole with damping below it


def _scalar_holes(poles, W):
    """Intervals Im p -+ UNDAMPED_RTOL*|p| about the undamped poles p inside the grid [rad/s]."""
    und = poles[(poles.imag > 0) & (np.abs(poles.real) <= UNDAMPED_RTOL * np.abs(poles))]
    d = UNDAMPED_RTOL * np.abs(und)
    return [(float(x - e), float(x + e)) for x, e in zip(und.imag, d) if W[0] < x < W[-1]]


def _near_light_poles(poles, a, b):
    """Segments within HOLE_NEAR*|p| of a pole p with |Re p| < HOLE_NEAR*|p| (lightly damped)."""
    p = poles[(poles.imag > 0) & (np.abs(poles.real) < HOLE_NEAR * np.abs(poles))]
    if p.size == 0 or a.size == 0:
        return np.zeros(a.size, bool)
    gap = np.maximum(0.0, np.maximum(a[:, None] - p.imag, p.imag - b[:, None]))
    return np.any(gap < HOLE_NEAR * np.abs(p), axis=1)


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



def bracketed_roots(f, a, b, fa, fb, iterations: int = BRACKET_ITERATIONS):
    """Roots of f in the brackets [a, b] (f(a)*f(b) < 0), all at once, to rounding.

    Regula falsi with the Illinois modification (superlinear), with a bisection
    step whenever the bracket does not shrink by half: always converges.

    Parameters
    ----------
    f : callable
        f(x) vectorised over the brackets [real].
    a, b : array_like
        The brackets' ends.
    fa, fb : array_like
        f at the ends (opposite signs).
    iterations : int
        Steps at most.

    Returns
    -------
    np.ndarray
        The roots, one per bracket.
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


def _scalar_patch_edges(sysm, r, kmax, vmin, vmax, w_lo, w_hi):
    """k -> edge speeds [km/h] with a contact patch, and the first-order peaks [rad/s].

    With the patch, mu(j*omega) = 1 + F(j*omega)^2*Q(j*W)/D(j*W) depends on omega itself,
    not only on W = Omega*omega, so the edge conditions no longer separate.  Seeds come
    from the point-contact construction with F frozen at F(j*k) (the patch moves band
    edges only at second order, :theory:`patch`); each is refined by Newton's method
    in (omega, V) on log mu(j*omega; V) = 2*pi*j*(omega - k) to rounding.
    """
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




# ---------------------------------------------------------------- several tracks: the eigen-branches of M
def _frequency_grid(sysm: TrackSystem, w_lo: float, w_hi: float) -> np.ndarray:
    """Log-spaced grid refined around every pole (as :func:`stability.bands.crossing_grid`)."""
    grid = [np.geomspace(w_lo, w_hi, CROSSING_GRID)]
    for p in sysm.poles[sysm.poles.imag > 0]:
        if abs(p.real) <= UNDAMPED_RTOL * abs(p):       # an undamped mode: K is infinite at p
            offs = UNDAMPED_RTOL * abs(p) * 4.0 ** np.arange(LADDER_STEPS)
            grid.append(np.concatenate([p.imag - offs, p.imag + offs]))
            continue
        offs = abs(p.real) / 16.0 * 2.0 ** np.arange(LADDER_STEPS)
        grid.append(np.concatenate([p.imag - offs, [p.imag], p.imag + offs]))
    W = np.unique(np.concatenate(grid))
    return W[(W > w_lo) & (W < w_hi)]


def _nu_phys(sysm: TrackSystem, W: np.ndarray, P: np.ndarray | None = None) -> np.ndarray:
    """Eigenvalues of N = diag(kappa) P K(j*W) P, (nW, m); P = diag(F(j*k)) frozen (1: point contact)."""
    N = sysm.kappa[:, None] * sysm.model.K(1j * W)
    if P is not None:
        N = P[:, None] * N * P[None, :]
    return eigvals_stack(N)


MODE_DECISIVE = 0.1        # two tracks: eigenvector overlaps this far apart decide a swap


def _eig_phys(sysm: TrackSystem, W: np.ndarray, P: np.ndarray | None = None) -> tuple:
    """Eigenvalues (nW, m) and, for two tracks, eigenvectors (nW, 2, 2) of N(j*W) (see _nu_phys)."""
    if sysm.m != 2:
        return _nu_phys(sysm, W, P), None
    N = sysm.kappa[:, None] * sysm.model.K(1j * W)
    if P is not None:
        N = P[:, None] * N * P[None, :]
    w, V, _ = eig_stack(N)
    return w, V


def _track_branches(nu: np.ndarray, vec: np.ndarray | None = None) -> np.ndarray:
    """Order the eigenvalues of consecutive grid points by continuity.

    Two tracks with their eigenvectors ``vec`` (nW, 2 tracks, 2 branches): a branch is its
    mode, so a swap is where the crossed pairing of the normalised eigenvectors overlaps
    better by more than MODE_DECISIVE (the in-phase and anti-phase branches of symmetric
    tracks keep their numbers across every frequency); otherwise, and for more tracks, the
    nearest eigenvalues pair up.
    """
    out = nu.copy()
    m = nu.shape[1]
    if m == 2:                     # swap where the crossed pairing is nearer; parity accumulates
        keep = np.abs(nu[1:] - nu[:-1]).sum(axis=1)
        swap = np.abs(nu[1:] - nu[:-1, ::-1]).sum(axis=1)
        crossed = swap < keep
        if vec is not None:
            v = vec / np.maximum(np.linalg.norm(vec, axis=1, keepdims=True), 1e-300)
            ov = np.abs(np.einsum("nik,nil->nkl", v[:-1].conj(), v[1:]))     # (nW - 1, 2, 2)
            o_keep, o_swap = ov[:, 0, 0] + ov[:, 1, 1], ov[:, 0, 1] + ov[:, 1, 0]
            decisive = np.abs(o_keep - o_swap) > MODE_DECISIVE
            crossed = np.where(decisive, o_swap > o_keep, crossed)
        parity = np.concatenate([[0], np.cumsum(crossed) % 2])
        out[parity == 1] = nu[parity == 1, ::-1]
        return out
    import itertools
    perms = np.array(list(itertools.permutations(range(m))))
    for i in range(1, nu.shape[0]):
        prev = out[i - 1]
        cost = np.abs(nu[i][perms] - prev[None, :]).sum(axis=1)
        out[i] = nu[i][perms[np.argmin(cost)]]
    return out


def branch_crossings(sysm: TrackSystem, w_lo: float, w_hi: float, P: np.ndarray | None = None):
    """Unit crossings |lambda_j(M(j*W))| = 1 of every branch, with the branch data.

    Found on the grid (sign changes along the branches followed by continuity) and proven
    between its points by :func:`_proven_segments`: a crossing the grid missed (two close
    ones in a cell) is added, one the proof rules out is dropped.  Next to undamped and
    lightly damped poles of K, in clusters of branches and for a K without partial
    fractions the crossings are sampled only (:theory:`band-edges`).

    Parameters
    ----------
    sysm : TrackSystem
        The system (point contact).
    w_lo, w_hi : float
        Physical frequency range [rad/s].
    P : np.ndarray (m,), optional
        The patch filters F_i(j*k) frozen at one spot number (None: point contact).

    Returns
    -------
    W : np.ndarray
        The frequency grid [rad/s].
    nu : np.ndarray complex (nW, m)
        Eigenvalues of N(j*W) along the grid, ordered by branch.
    crossings : list of (W*, j, nu*)
        Each crossing frequency [rad/s], its branch (0-based) and the eigenvalue there.
    """
    W = _frequency_grid(sysm, w_lo, w_hi)
    nu = _track_branches(*_eig_phys(sysm, W, P))
    f = log_abs_mu(-nu)
    proven, holes = _proven_segments(sysm, W, P)
    out = []
    for j in range(sysm.m):
        sgn = np.sign(f[:, j])
        cross = np.flatnonzero(sgn[1:] * sgn[:-1] < 0)
        if cross.size == 0:
            continue
        ref = nu[cross, j].copy()

        def g(x, ref=ref):
            """ln|lambda| of the eigenvalue nearest the bracket's reference branch value.

            Parameters
            ----------
            x : np.ndarray
                Frequencies [rad/s], one per bracket.
            ref : np.ndarray complex
                The branch's eigenvalue at each bracket's left end.
            """
            w = _nu_phys(sysm, np.asarray(x, float), P)
            pick = w[np.arange(w.shape[0]), np.argmin(np.abs(w - ref[:, None]), axis=1)]
            return log_abs_mu(-pick)

        roots = bracketed_roots(g, W[cross], W[cross + 1], f[cross, j], f[cross + 1, j],
                                 BRACKET_ITERATIONS)
        w = _nu_phys(sysm, roots, P)
        pick = w[np.arange(w.shape[0]), np.argmin(np.abs(w - ref[:, None]), axis=1)]
        out += [(float(x), j, complex(p)) for x, p in zip(roots, pick)]
    return W, nu, _reconcile(sysm, W, nu, out, proven, holes, P)


PROOF_LEVELS = 60          # halvings of a segment at most
PROOF_MAX_SEGMENTS = 100_000   # undecided segments at once at most
HOLE_WIDTH = 1e-9          # an undecided segment narrower than this times W, either in a cluster ...
HOLE_NEAR = 1e-2           # ... or within this times |p| of a pole p of K with |Re p| below this times |p|,
                           # is left to the samples (a cluster, or K's partial fraction dominating)


def _undamped_holes(sysm, W):
    """Intervals [Im p -+ d] about the undamped poles p of K (d the grid's innermost step there)."""
    p = sysm.poles
    und = (p.imag > 0) & (np.abs(p.real) <= UNDAMPED_RTOL * np.abs(p))
    d = UNDAMPED_RTOL * np.abs(p[und])
    return [(float(x - e), float(x + e)) for x, e in zip(p[und].imag, d) if W[0] < x < W[-1]]



def _proven_segments(sysm, W, P):
    """Segments of the grid's range, each holding exactly one proven crossing, with its eigenvalue.

    :func:`stability.tracks_roots.unit_segments` on segments of every PROOF_STRIDE-th grid
    point, halving the undecided ones: the rest of the range is proven free of crossings,
    except holes next to the undamped and lightly damped poles p of K: about an undamped
    pole (|Re p| <= UNDAMPED_RTOL*|p|) K is unbounded, and within HOLE_NEAR*|p| of a pole
    with |Re p| < HOLE_NEAR*|p| the pole's own partial fraction makes the Bauer-Fike bound of
    the other branches too wide once segments are narrower than HOLE_WIDTH*W; and where two
    branches stay within the bound of each other down to that width (a cluster: identical
    tracks, or two branches meeting on the unit circle).  There the grid's samples, refined
    around the poles (:func:`_frequency_grid`), decide alone.  A K without partial fractions
    (a defective A, or its modes too ill-conditioned) has no bound: its whole range is sampled.

    Returns
    -------
    proven : list of (a, b, nu)
        Segment [a, b] [rad/s] with exactly one crossing, of the eigenvalue nearest nu there.
    holes : list of (a, b)
        The intervals left to the samples [rad/s].

    Notes
    -----
    A segment still undecided after PROOF_LEVELS halvings (a crossing of multiplicity two,
    |lambda_j| = 1 tangentially, or branches the eigenvalue test cannot part) becomes a hole:
    its crossings come from the grid's samples, as around the poles.
    """
    if not sysm.modal_ok or not np.all(np.isfinite(sysm.rnorm)):
        return [], [(float(W[0]), float(W[-1]))]        # no partial fractions: no bound, all sampled
    holes = _undamped_holes(sysm, W)
    ends = np.unique(np.concatenate([W[::PROOF_STRIDE], W[-1:], np.ravel(holes)]))
    a, b = ends[:-1], ends[1:]
    mid = 0.5 * (a + b)
    keep = np.ones(a.size, bool)
    for lo, hi in holes:
        keep &= ~((mid > lo) & (mid < hi))
    a, b = a[keep], b[keep]
    found = []
    for level in range(PROOF_LEVELS + 1):
        cnt, _, ref, cluster = unit_segments(sysm, a, b, P)
        one = cnt == 1
        found += list(zip(a[one], b[one], ref[one]))
        und = cnt < 0
        last = level == PROOF_LEVELS or und.sum() > PROOF_MAX_SEGMENTS
        small = und & (((b - a) < HOLE_WIDTH * b) | last) & (cluster | _near_light_pole(sysm, a, b))
        holes += list(zip(a[small], b[small]))
        und &= ~small
        if not und.any():
            return found, _merged(holes)
        if last:        # still undecided (a tangential crossing, or branches the test cannot part):
            holes += list(zip(a[und], b[und]))          # left to the grid's samples, and said so
            return found, _merged(holes)
        mid = 0.5 * (a[und] + b[und])
        a, b = np.concatenate([a[und], mid]), np.concatenate([mid, b[und]])
    return found, holes



def _merged(intervals):
    """Touching or overlapping intervals (a, b) merged, sorted."""
    out = []
    for a, b in sorted(intervals):
        if out and a <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], b))
        else:
            out.append((float(a), float(b)))
    return out



def _near_light_pole(sysm, a, b):
    """Segments within HOLE_NEAR*|p| of a pole p of K with |Re p| < HOLE_NEAR*|p|."""
    p = sysm.poles[(sysm.poles.imag > 0) & (np.abs(sysm.poles.real) < HOLE_NEAR * np.abs(sysm.poles))]
    if p.size == 0:
        return np.zeros(a.size, bool)
    gap = np.maximum(0.0, np.maximum(a[:, None] - p.imag, p.imag - b[:, None]))
    return np.any(gap < HOLE_NEAR * np.abs(p), axis=1)



def _reconcile(sysm, W, nu, sampled, proven, holes, P):
    """The crossings: the sampled ones the proof confirms (one per proven segment), and the missed.

    A proven segment holding a sampled crossing keeps it (the numbers of the grid search); one
    holding none (two close crossings between grid points) gets its crossing solved on the
    segment itself, labelled with the branch whose grid eigenvalue is nearest.  A sampled
    crossing in a hole about an undamped pole stays (sampled); one anywhere else outside the
    proven segments would contradict the proof: it is dropped.
    """
    xs = np.array([x for x, _, _ in sampled])
    out = [c for c in sampled if any(lo <= c[0] <= hi for lo, hi in holes)]
    for a, b, ref in proven:
        inside = [i for i in range(len(sampled)) if a <= xs[i] <= b]
        if inside:
            out.append(sampled[min(inside, key=lambda i: abs(sampled[i][2] - ref))])
            continue
        g = lambda x, ref=ref: _nearest_log(sysm, x, P, ref)
        root = float(bracketed_roots(g, np.array([a]), np.array([b]), g(np.array([a])),
                                      g(np.array([b])), BRACKET_ITERATIONS)[0])
        i = int(np.clip(np.searchsorted(W, root), 0, W.size - 1))
        w = _nu_phys(sysm, np.array([root]), P)[0]
        out.append((root, int(np.argmin(np.abs(nu[i] - ref))), complex(w[np.argmin(np.abs(w - ref))])))
    return sorted(out, key=lambda c: (c[1], c[0]))



def _nearest_log(sysm, x, P, ref):
    """ln|lambda| = Re log1p(-nu) of the eigenvalue of N(j*x) nearest ``ref``."""
    w = _nu_phys(sysm, np.asarray(x, float), P)
    pick = w[np.arange(w.shape[0]), np.argmin(np.abs(w - ref), axis=1)]
    return log_abs_mu(-pick)




class _Branches:
    """The crossing grid's branch data: the start of branch j's root at any (V, k)."""

    def __init__(self, sysm, W, nu):
        self.sysm, self.W, self.nu = sysm, W, nu

    def start(self, V, k, j):
        """Eigenvalue of branch j at W = Omega*k (nearest grid point, then the nearest eigenvalue).

        Parameters
        ----------
        V : array_like
            Speeds [km/h].
        k : array_like
            Spot numbers.
        j : array_like of int
            Branches (0-based).

        Returns
        -------
        Omega : np.ndarray
            Rotation speeds [rad/s].
        nu : np.ndarray complex
            The branch's eigenvalue of N(j*k).
        """
        V, k, j = np.broadcast_arrays(np.asarray(V, float), np.asarray(k, float), np.asarray(j, int))
        Om = V * KMH / self.sysm.r
        Wk = Om * k
        i = np.clip(np.searchsorted(self.W, Wk), 0, self.W.size - 1)
        ref = self.nu[i, j]
        if self.sysm.has_patch:           # the grid is the point contact's: scale it by F(j*k)^2
            F, _ = patch_filter(1j * k[..., None], self.sysm.phi, self.sysm.pressure)
            ref = ref * np.mean(F.real ** 2, axis=-1)
            w = eigvals_stack(self.sysm.N(1j * k, Om))
        else:
            w = _nu_phys(self.sysm, Wk.ravel()).reshape(Wk.shape + (self.sysm.m,))
        pick = np.take_along_axis(w, np.argmin(np.abs(w - ref[..., None]), axis=-1)[..., None], -1)[..., 0]
        return Om, pick

    def root(self, V, k, j, warm: dict | None = None):
        """Branch j's root s in strip k at speeds V (NaN where lost), its mode and convergence.

        Parameters
        ----------
        V : array_like
            Speeds [km/h].
        k : array_like
            Spot numbers.
        j : array_like of int
            Branches (0-based).
        warm : dict, optional
            Newton starts from the previous call's roots and eigenvalues (``delta``, ``nu``),
            where finite (a search whose speeds move little between calls); updated in place.

        Returns
        -------
        s : np.ndarray complex
            Roots [1/rad].
        v : np.ndarray complex
            Modes (v_1 = 1).
        converged : np.ndarray bool
        """
        if warm and "delta" in warm:
            V, k, j = np.broadcast_arrays(np.asarray(V, float), np.asarray(k, float), np.asarray(j, int))
            Om = V * KMH / self.sysm.r
            d0, n0 = warm["delta"], warm["nu"]
            ok = np.isfinite(d0) & np.isfinite(n0)
            if not ok.all():                         # lost ones start afresh from first order
                _, nf = self.start(V, k, j)
                n0 = np.where(ok, n0, nf)
                d0 = np.where(ok, d0, log1p_complex(-nf) / TWO_PI)
            d, nu, v, conv = branch_roots(self.sysm, Om, k, n0, delta0=d0)
        else:
            Om, nu0 = self.start(V, k, j)
            d, nu, v, conv = branch_roots(self.sysm, Om, k, nu0)
        if warm is not None:
            warm["delta"], warm["nu"] = d, np.where(conv, nu, np.nan)
        return 1j * np.asarray(k, float) + d, v, conv






def _matrix_patch_edges(sysm, br, edges, w_lo, w_hi, vmin, vmax, kmax):
    """Band edges with contact patches: seeds with F frozen at F(j*k), Newton in (omega, V).

    With a patch N depends on omega itself, not only on W = Omega*omega (:theory:`patch`), so
    the edge conditions do not separate; the point-contact construction with P = F(j*k) gives
    the seeds (the patch moves edges only at second order), each refined on
    log1p(-nu_j(N(j*omega; V))) = 2*pi*j*(omega - k) to rounding.
    """
    r = sysm.r
    for k in range(1, kmax + 1):
        F, _ = patch_filter(np.full(sysm.m, 1j * k), sysm.phi, sysm.pressure)
        P = F.real
        if np.all(np.abs(P) < 1e-8):           # every track at a notch: the branch is neutral
            continue
        _, _, cross = branch_crossings(sysm, w_lo, w_hi, P)
        for Wc, j, nuc in cross:
            arg = log1p_complex(-nuc).imag
            Om = TWO_PI * Wc / (TWO_PI * k + arg)
            V, om = Om * r / KMH, Wc / Om
            if not vmin * (1 - 1e-3) < V < vmax * (1 + 1e-3):
                continue
            ref = nuc

            def resid(o, v, ref=ref):
                """log1p(-nu) - 2*pi*j*(omega - k) of the eigenvalue nearest ref.

                Parameters
                ----------
                o : float
                    Im s of the root on the axis [1/rad].
                v : float
                    Speed [km/h].
                ref : complex
                    The branch's eigenvalue of N last seen.
                """
                w = eigvals_stack(sysm.N(np.array([1j * o]), np.array([v * KMH / r])))[0]
                nj = w[np.argmin(np.abs(w - ref))]
                return log1p_complex(-nj) - TWO_PI * 1j * (o - k), nj

            for _ in range(PATCH_NEWTON_STEPS):
                r0, ref = resid(om, V)
                hw, hv = 1e-7, 1e-7 * V
                jw = (resid(om + hw, V, ref)[0] - r0) / hw
                jv = (resid(om, V + hv, ref)[0] - r0) / hv
                det = jw.real * jv.imag - jv.real * jw.imag
                d_om = (r0.real * jv.imag - jv.real * r0.imag) / det
                d_v = (jw.real * r0.imag - r0.real * jw.imag) / det
                om, V = om - d_om, V - d_v
                if abs(d_v) <= 1e-12 * abs(V):
                    break
            if vmin < V < vmax and np.isfinite(V):
                # the branch index at the edge: the point-contact grid's branch nearest ref/F^2
                i = np.clip(np.searchsorted(br.W, om * V * KMH / r), 0, br.W.size - 1)
                jj = int(np.argmin(np.abs(br.nu[i] * np.mean(P ** 2) - ref)))
                edges[(k, jj)].append(float(V))


def _notch_branch(sysm, br, V, k, j) -> np.ndarray:
    """Branches j of strip k whose root is the exact neutral s = j*k of a patch notch.

    As :func:`stability.tracks_roots.track_roots`: with n tracks at a notch (|F_i(j*k)| below
    PATCH_NOTCH) the n branches of smallest |nu(j*k)| are s = j*k at every speed, never a band.
    """
    out = np.zeros(np.shape(k), bool)
    if not sysm.has_patch or np.size(k) == 0:
        return out
    F, _ = patch_filter(1j * np.asarray(k, float)[:, None], sysm.phi[None, :], sysm.pressure)
    nn = np.sum(np.abs(F) < PATCH_NOTCH, axis=1)
    rows = np.flatnonzero(nn > 0)
    if rows.size:
        Om, nu0 = br.start(V[rows], k[rows], j[rows])
        w = eigvals_stack(sysm.N(1j * np.asarray(k[rows], float), Om))
        below = np.sum(np.abs(w) < np.abs(nu0)[:, None], axis=1)
        out[rows] = below < nn[rows]
    return out




# ---------------------------------------------------------------- the one interface
class ScalarBranches:
    """The one branch of one track (m = 1): lambda = mu, the wear chain's root per strip.

    Parameters
    ----------
    batch : WearLoopBatch
        The system of one parameter set (scalar parameters).
    w_lo, w_hi : float
        Physical frequency range of the edges [rad/s].
    """

    def __init__(self, batch: WearLoopBatch, w_lo: float, w_hi: float):
        self.batch, self.w_lo, self.w_hi = batch, w_lo, w_hi
        self.r = float(np.ravel(batch.radius)[0])

    def edges(self, vmin: float, vmax: float, kmax: int) -> tuple[dict, np.ndarray]:
        """(k, branch) -> sorted edge speeds [km/h] in (vmin, vmax), and first-order peaks [rad/s].

        Parameters
        ----------
        vmin, vmax : float
            Speed range [km/h].
        kmax : int
            Highest spot number.

        Returns
        -------
        edges : dict
            (k, 0) -> np.ndarray of speeds [km/h].
        peaks : np.ndarray
            Frequencies of the local maxima of |mu(j*W)| [rad/s] (seeds of the peak search).
        """
        if self.batch.has_patch:
            by_k, Wp = _scalar_patch_edges(self.batch, self.r, kmax, vmin, vmax, self.w_lo, self.w_hi)
        else:
            Wc, Wp = unit_crossings(self.batch, self.w_lo, self.w_hi)
            by_k = _edge_speeds(self.batch, Wc, self.r, kmax, vmin, vmax)
        return {(k, 0): v for k, v in by_k.items()}, Wp

    def root(self, V, k, j, warm: dict | None = None):
        """The k-spot root at speeds V (NaN where Newton lost it), its mode and convergence.

        Parameters
        ----------
        V : array_like
            Speeds [km/h].
        k : array_like
            Spot numbers.
        j : array_like of int
            Branches (0 only).
        warm : dict, optional
            Unused (the chain's Newton starts from first order, which is exact enough).

        Returns
        -------
        s : np.ndarray complex
            Roots [1/rad].
        v : np.ndarray complex, shape + (1,)
            Modes (one track: 1).
        converged : np.ndarray bool
        """
        s = chain_root(self.batch, V, k, strict=False)
        return s, np.ones(np.shape(s) + (1,), complex), np.isfinite(s)

    def neutral(self, V, k, j) -> np.ndarray:
        """Which (V, k, j) are exact neutral roots (none here: the chain's Newton lands on them).

        Parameters
        ----------
        V, k, j : array_like
            Speeds [km/h], strips and branches.

        Returns
        -------
        np.ndarray bool
        """
        return np.zeros(np.shape(k), bool)


class MatrixBranches(_Branches):
    """The m eigen-branches of several tracks: crossings followed by continuity, Newton per branch.

    Parameters
    ----------
    batch : TrackSystem
        The system (equal radii).
    w_lo, w_hi : float
        Physical frequency range of the edges [rad/s].
    """

    def __init__(self, batch: TrackSystem, w_lo: float, w_hi: float):
        W, nu, cross = branch_crossings(batch, w_lo, w_hi)
        super().__init__(batch, W, nu)
        self.cross, self.w_lo, self.w_hi = cross, w_lo, w_hi
        self.r = batch.r

    def edges(self, vmin: float, vmax: float, kmax: int) -> tuple[dict, np.ndarray]:
        """(k, branch) -> sorted edge speeds [km/h] in (vmin, vmax), and seeds of the peaks [rad/s].

        Parameters
        ----------
        vmin, vmax : float
            Speed range [km/h].
        kmax : int
            Highest spot number.

        Returns
        -------
        edges : dict
            (k, j) -> np.ndarray of speeds [km/h].
        peaks : np.ndarray
            Empty (the peak search brackets by sampling).
        """
        sysm = self.sysm
        edges = {(k, j): [] for k in range(1, kmax + 1) for j in range(sysm.m)}
        if sysm.has_patch:
            _matrix_patch_edges(sysm, self, edges, self.w_lo, self.w_hi, vmin, vmax, kmax)
        for Wc, j, nuc in ([] if sysm.has_patch else self.cross):
            arg = log1p_complex(-nuc).imag
            for k in range(1, kmax + 1):
                V = TWO_PI * Wc / (TWO_PI * k + arg) * self.r / KMH
                if vmin < V < vmax:
                    edges[(k, j)].append(V)
        return {key: np.sort(np.array(v, float)) for key, v in edges.items()}, np.zeros(0)

    def neutral(self, V, k, j) -> np.ndarray:
        """Branches j of strip k whose root is the exact neutral s = j*k of a patch notch.

        Parameters
        ----------
        V, k, j : array_like
            Speeds [km/h], strips and branches (0-based).

        Returns
        -------
        np.ndarray bool
        """
        return _notch_branch(self.sysm, self, np.asarray(V, float), np.asarray(k), np.asarray(j))


def branch_set(batch, w_lo: float, w_hi: float):
    """The branches of a batch for the band search: one track's mu, or the eigenvalues of M.

    Parameters
    ----------
    batch : WearLoopBatch
        One parameter set's system (a :class:`~stability.tracks_roots.TrackSystem` for several
        tracks with equal radii).
    w_lo, w_hi : float
        Physical frequency range of the edges [rad/s].

    Returns
    -------
    ScalarBranches or MatrixBranches
    """
    return ScalarBranches(batch, w_lo, w_hi) if batch.m == 1 else MatrixBranches(batch, w_lo, w_hi)
