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

from ..characteristic import KMH, TWO_PI, WearLoopBatch, log1p_complex, log_abs_mu
from ..patch import patch_filter
from ..polynomials import polyval
from ..tracks_roots import PATCH_NOTCH, TrackSystem, _eigvals, branch_roots
from .chain import chain_root

__all__ = ["unit_crossings", "crossing_grid", "bracketed_roots", "branch_crossings", "branch_set",
           "ScalarBranches", "MatrixBranches", "CROSSING_GRID", "LADDER_STEPS", "BRACKET_ITERATIONS"]

CROSSING_GRID = 40000     # log-spaced samples of |mu(j*W)| between the lowest and highest frequency
LADDER_STEPS = 10         # samples each side of a resonance, spacing x2 from |Re pole|/16
BRACKET_ITERATIONS = 200  # regula-falsi/bisection steps: bisection alone halves 2^-200, far past rounding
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
    """All W in (w_lo, w_hi) [rad/s] with |mu(j*W)| = 1, and the local maxima of |mu(j*W)|.

    The grid is log-spaced, refined around every resonance (the imaginary parts of
    the mechanical poles, with spacing down to their damping |Re p|/16), so narrow
    peaks of lightly damped modes are not stepped over; each sign change of
    ln|mu(j*W)| is then solved by Brent's method to rounding.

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
        W with |mu(j*W)| = 1 [rad/s], sorted (:theory:`wear-loop`).
    peaks : ndarray
        Grid local maxima of |mu(j*W)| [rad/s].
    """
    W, wt = crossing_grid(sysm, w_lo, w_hi) if grid is None else grid
    with np.errstate(divide="ignore", invalid="ignore"):
        f = log_abs_mu(P * wt)
    i = np.arange(1, W.size - 1)
    peaks = W[i[(f[i] >= f[i - 1]) & (f[i] >= f[i + 1]) & (f[i] > f[i - 1] + f[i + 1] - f[i])]]
    sgn = np.sign(f)
    cross = np.flatnonzero(sgn[1:] * sgn[:-1] < 0)
    roots = bracketed_roots(lambda w: _log_mu_modulus(sysm, w, P), W[cross], W[cross + 1],
                             f[cross], f[cross + 1])
    return np.sort(np.concatenate([roots, W[sgn == 0]])), peaks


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
        active = width > 4 * np.finfo(float).eps * np.maximum(np.abs(a), np.abs(b))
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
    return _eigvals(N)


def _track_branches(nu: np.ndarray) -> np.ndarray:
    """Order the eigenvalues of consecutive grid points by continuity (nearest match)."""
    out = nu.copy()
    m = nu.shape[1]
    if m == 2:                     # swap where the crossed pairing is nearer; parity accumulates
        keep = np.abs(nu[1:] - nu[:-1]).sum(axis=1)
        swap = np.abs(nu[1:] - nu[:-1, ::-1]).sum(axis=1)
        parity = np.concatenate([[0], np.cumsum(swap < keep) % 2])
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
    nu = _track_branches(_nu_phys(sysm, W, P))
    f = np.log1p(-nu).real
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
            return np.log1p(-pick).real

        roots = bracketed_roots(g, W[cross], W[cross + 1], f[cross, j], f[cross + 1, j],
                                 BRACKET_ITERATIONS)
        w = _nu_phys(sysm, roots, P)
        pick = w[np.arange(w.shape[0]), np.argmin(np.abs(w - ref[:, None]), axis=1)]
        out += [(float(x), j, complex(p)) for x, p in zip(roots, pick)]
    return W, nu, out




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
            w = _eigvals(self.sysm.N(1j * k, Om))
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
                d0 = np.where(ok, d0, np.log1p(-nf) / TWO_PI)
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
            arg = np.log1p(-nuc).imag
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
                w = _eigvals(sysm.N(np.array([1j * o]), np.array([v * KMH / r])))[0]
                nj = w[np.argmin(np.abs(w - ref))]
                return np.log1p(-nj) - TWO_PI * 1j * (o - k), nj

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
        w = _eigvals(sysm.N(1j * np.asarray(k[rows], float), Om))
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
            arg = np.log1p(-nuc).imag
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
