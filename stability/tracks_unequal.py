"""Several wear tracks with unequal radii: m incommensurate delays (:theory:`tracks`).

Time is normalised by track 1's rotation (Omega = V/r_1), rho_i = r_i/r_1, and

    det(I - M(s) E(s)) = 0,   E(s) = diag(e^(-2*pi*rho_i*s)),   M = I - N,

a neutral system with m incommensurate delays.  Without wear (N = 0) the zeros are those
of prod_i (1 - e^(-2*pi*rho_i*s)): track i's chain j*n/rho_i, n integer.  The wear-loop
specific parts are here; every proof is the general engine's (:mod:`stability.delay`):

* **Roots** (fast, not a proof).  From each group of nearby chain zeros the linearisation
  det(Lambda*(s - c) + Z(c)) = 0 of Z(s) = diag(expm1(2*pi*rho_i*s)) + N(s) (det Z = 0 is the
  equation times E^-1, cancellation-free at small kappa), Lambda = diag(2*pi*rho_i*e^(2*pi*rho_i*c)),
  gives the starts c + eig(-Lambda^-1 Z(c)); then s <- s + phi(s), phi the eigenvalue of
  -Lambda(s)^-1 Z(s) nearest 0 (Newton's method on the nearest eigen-branch), all speeds at once.
* **The problem.**  Per speed the equation as a :class:`~stability.delay.DelayProblem`
  (:func:`loop_problem`): row i of I - M E times d(s) = prod_n (s - p_n/Omega) (K's poles),

      d*delta_ij - (d*delta_ij - kappa_i*n_ij(s)) e^(-2*pi*rho_j*s),   n_ij = d*K_ij(Omega*s)

  (m x m, polynomial entries of degree npoles; its determinant is d^m det(I - M E), whose
  extra zeros are K's poles p_n/Omega).  The coefficients come from K's partial fractions
  (the model's own modal form) in mpmath at :data:`LOOP_DPS` digits, rounded once to double.
  A contact patch (window a_i = phi_i*rho_i in track 1's time) enters as row and column
  factors P_i(s)*e^(-a_i*s) that clear its filter, with their zeros at s = 0 counted.
  Where that form's a-priori rounding bound is too coarse for a small disc (the monomial
  basis loses digits between K's poles) the disc is counted on the state-space form
  :func:`stability.tracks_roots.delay_problem` instead (size npoles + m, same zeros).
* **The direct form.**  First, every disc and strip is counted on det Z itself
  (:class:`stability.unequal_eval.TrackDeterminant`: K by its partial fractions, F by the
  patch filter, with their rounding bounds, on the certificate layer's evaluator protocol and
  counter), which has the roots as zeros and K's poles p/Omega as its only poles, and no patch
  factors: a disc is counted there when no pole lies in it, a strip always (sigma_L keeps the
  poles out), and the counts it does not prove are counted on the forms above.
* **Certificates.**  Each root's disc (radius below :data:`DISC_AXIS` of its distance to the
  axis and :data:`DISC_SEP` of its distance to the others) is counted by the argument principle
  (the layer's :func:`~stability.certificate.argument.count_contours`, all discs of a speed in
  one batch): one zero inside proves the root and the sign of Re s.
* **Counts.**  Per strip between cut lines y_n near n + 1/2 where every track's phase is far
  from 2*pi*Z (:func:`cut_lines`), the rectangle [sigma_L, sigma_R] x [y_(n-1), y_n] is counted
  (all strips of a speed in one batch) and must hold exactly the roots found (and, with
  patches, the loop form's zeros at s = 0 in strip 0).  sigma_R lies right of every zero (a zero has
  ||M E|| >= 1, so Re s <= log1p(B)/(2*pi*rho_min), B bounding ||N|| by K's partial
  fractions, :func:`no_roots_right_of`); sigma_L keeps K's poles in the strip outside (roots
  near a pole of K left of sigma_L are stable; a pole on the axis fails the strip).

Each root is labelled by track 1's spot number round(Im s) and by each track's own
Im(s)*rho_i (and its rounding); band edges come from bisection of the roots in speed between
grid speeds whose roots are certified.
"""
from __future__ import annotations

import math

import mpmath
import numpy as np
from numpy.typing import ArrayLike

from .bands import PEAK_SAMPLES, XTOL, Band, BandSearch, bisect_edges, peak_search
from .errors import ParameterError
from .parameters import check_kmax
from .models import KMH
from .modes import mode_of
from .rootset import RootSet
from .status import Failure, Reason
from .certificate.argument import count_contours, disc_params, rectangle_params
from .certificate.determinant import DeterminantFunction
from .certificate.evaluator import Resolver
from .certificate.rounding import ROUND, U
from .tracks_roots import DISC_MAX, TWO_PI, TrackSystem, eig_stack, delay_problem
from .unequal_eval import TrackDeterminant

__all__ = ["unequal_roots", "column_bands", "detuning_growth", "chain_starts", "loop_problem",
           "no_roots_right_of", "cut_lines", "patched_system"]

NEWTON_STEPS = 40
EIG_ULPS = 64         # units of U in the eigenvalues' absolute rounding (Newton's settling floor)
GROUP = 0.05            # zeros of g0 closer than this [1/rad] start as one group (coupled tracks)
LOOP_DPS = 40           # digits of the loop form's coefficients before their one rounding
COEF_ULPS = 4           # units of U in each rounded coefficient of the loop form (its mpmath bound)
DISC_SEP = 0.4          # disc radius at most this fraction of the distance to the nearest other root
DISC_AXIS = 0.9         # ... and this fraction of |Re s| (the disc stays clear of the axis)
NEIGHBOURS = 8          # roots compared for the disc radii, on either side in the order of Im
DISC_SHRINK = 0.1       # a disc that is not proven is tried once more this much smaller
DISC_SAMPLES = 12       # first samples per disc (the engine refines where its phase test asks)
RECT_SAMPLES = 4        # ... and per strip rectangle's edge (the engine's own minimum)
LOOP_RELERR = 1.5e-2    # discs where the loop form's rounding bound exceeds this: the state-space form
                        # (if its own bound is below this; else the loop form, with mpmath where needed)
SIGMA_LEFT_MAX = 0.2    # strip rectangles reach at most this far left of the axis [1/rad] ...
POLE_CLEAR = 0.5        # ... and this fraction of the way to the nearest pole of K in the strip
SIGMA_RIGHT_MIN = 0.3   # and at least this far right [1/rad] (2x the bound on Re s where larger)
BATCH_POINTS = 400_000  # expected evaluations per counter call on det Z (speeds batched as rows; the
DISC_GROWTH = 2         # layer's MAX_POINTS is 4e6): the first samples times these (refinement)
STRIP_GROWTH = 4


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


def cut_lines(rho: np.ndarray, kmax: int) -> np.ndarray:
    """Cut lines y_n near n + 1/2 where every track's phase 2*pi*rho_i*y is far from 2*pi*Z.

    Parameters
    ----------
    rho : np.ndarray (m,)
        Radius ratios r_i/r_1 [-].
    kmax : int
        The last line is near kmax + 1/2.

    Returns
    -------
    np.ndarray (kmax + 1,)
        The lines' Im s [1/rad], each within 0.3 of n + 1/2.
    """
    t = np.linspace(-0.3, 0.3, 61)
    ys = []
    for n in range(0, kmax + 1):
        y = n + 0.5 + t
        th = TWO_PI * rho[:, None] * y[None, :]
        lb = np.where(np.cos(th) <= 0, 1.0, np.abs(np.sin(th))).min(axis=0)
        ys.append(y[np.argmax(lb)])
    return np.array(ys)


def _Z(sysm, b, d, Om, rho, keep=None):
    """Z(s) = diag(expm1(2*pi*rho_l*s)) + N(s) at s = j*b + d, phases reduced mod 1 (and Lambda).

    ``keep`` (m,) bool: only those tracks' rows and columns (the idle tracks left out: their
    row or column of Z is expm1(...) e_i, a factor of det Z of its own).
    """
    theta = rho * b[..., None]
    theta = theta - np.round(theta)
    e = np.expm1(TWO_PI * (rho * d[..., None] + 1j * theta))
    s = 1j * b + d
    N = sysm.N(s, Om)
    m = rho.size
    Z = N.copy()
    Z[..., np.arange(m), np.arange(m)] += e
    lam = TWO_PI * rho * (1.0 + e)
    if keep is not None:
        Z, lam = Z[..., keep, :][..., :, keep], lam[..., keep]
    return Z, lam


# ---------------------------------------------------------------- the general engine's problem
class _LoopForm:
    """The loop form's coefficients in lambda/w0 (speed-independent), for :func:`loop_problem`.

    d(lambda) = prod_n (lambda - p_n) and n_ij(lambda) = D_ij d + sum_n R_n,ij d/(lambda - p_n)
    from K's partial fractions, and the entries d*delta_ij (delay 0) and
    kappa_i*n_ij - d*delta_ij (delay 2*pi*rho_j), computed in mpmath at LOOP_DPS digits in the
    variable lambda/w0 (w0 the largest |p_n|) and rounded once to double.  At a speed the
    coefficient of s^k is scaled by (Omega/w0)^(k - npoles) in double: each coefficient then
    carries at most about two units of rounding, a perturbation far inside the engine's own
    allowance (SAFETY * (number of terms) * eps per term), so its zero counts in double
    precision are those of the exact coefficients; the engine's mpmath values of this form keep
    that perturbation in their bound (:class:`_RoundedCoefficients`: next to the patch factors'
    zeros at s = 0 it is what decides).  ``coefs`` is None when K has no modal form (a defective A) or
    the scaled coefficients leave the double range: the state-space form is used then.
    """

    def __init__(self, model):
        self.model = model
        self.a = _windows(model)                                   # patch windows phi_i*rho_i [rad]
        self.patched = bool(np.any(self.a > 0))
        deg_p = 3 if model.patch_pressure == "parabolic" else 1
        self.origin = int(2 * deg_p * np.sum(self.a > 0))          # zeros of the row/column factors at 0
        self._cache: dict = {}
        self._made = False

    def _make(self):
        """The coefficients in mpmath, rounded once (on first use: the direct form
        :class:`~stability.unequal_eval.TrackDeterminant` proves most counts without them)."""
        self._made = True
        self.coefs = None
        model = self.model
        modal = model._modal
        if modal is None:
            return
        p, CV, WB = modal
        D = model.state_space()[3]
        m, deg = D.shape[0], p.size
        kap = np.asarray(model.kappa, dtype=float)
        self.w0 = float(np.max(np.abs(p))) if deg and np.max(np.abs(p)) > 0 else 1.0
        with mpmath.workdps(LOOP_DPS):
            w0 = mpmath.mpf(self.w0)
            P = [mpmath.mpc(complex(x)) / w0 for x in p]
            d = [mpmath.mpc(1)]                          # descending powers of lambda/w0
            for q in P:
                d = [a - q * b for a, b in zip(d + [0], [0] + d)]
            num = [[[mpmath.mpf(float(D[i, j])) * c for c in d] for j in range(m)] for i in range(m)]
            for n, q in enumerate(P):
                b = [d[0]]                               # d/(x - q): synthetic division
                for c in d[1:-1]:
                    b.append(c + q * b[-1])
                b = [mpmath.mpc(0)] + b
                for i in range(m):
                    for j in range(m):
                        r = mpmath.mpc(complex(CV[i, n])) * mpmath.mpc(complex(WB[n, j])) / w0
                        num[i][j] = [a + r * c for a, c in zip(num[i][j], b)]
            real = all(np.isrealobj(x) for x in model.state_space())
            conv = (lambda x: float(mpmath.re(x))) if real else complex
            coefs = np.zeros((1 + m, m, m, deg + 1), complex)
            for i in range(m):
                coefs[0, i, i] = [conv(x) for x in d[::-1]]
                for j in range(m):
                    coefs[1 + j, i, j] = [conv(mpmath.mpf(float(kap[i])) * a - (c if i == j else 0))
                                          for a, c in zip(num[i][j][::-1], d[::-1])]
            self._mp = (d[::-1], [[[mpmath.mpf(float(kap[i])) * a for a in num[i][j][::-1]]
                                   for j in range(m)] for i in range(m)], conv)
        if np.all(np.isfinite(coefs)):
            self.coefs = coefs
        self.delays = np.concatenate([[0.0], TWO_PI * model.rho])

    def problem(self, speed: float):
        """The m x m loop form at one speed (see :func:`loop_problem`), None without one."""
        from .delay import DelayProblem
        if not self._made:
            self._make()
        if self.coefs is None:
            return None
        got = self._cache.get(float(speed))
        if got is None:
            if self.patched:
                c, delays = self._patched(speed)
            else:
                deg = self.coefs.shape[-1] - 1
                x = float(self.model.Omega(speed)) / self.w0
                c, delays = self.coefs * x ** (np.arange(deg + 1) - float(deg)), self.delays
            got = DelayProblem(c, delays, "matrices") if np.all(np.isfinite(c)) else None
            self._cache = {float(speed): got}               # the last speed only
        return got

    def _patched(self, speed):
        """Coefficients and delays of the form with patches (row i times d*P_i*e^(-a_i*s), column j times
        P_j*e^(-a_j*s); F_i*P_i*e^(-a_i*s) = Q_i + R_i*e^(-2*a_i*s)), in mpmath, rounded once."""
        model = self.model
        m = model.m
        d, kn, conv = self._mp
        deg = len(d) - 1
        rho = model.rho
        parabolic = model.patch_pressure == "parabolic"
        terms: dict = {}

        def add(tau, i, j, poly):
            """Add the ascending mp polynomial ``poly`` to entry (i, j) of the delay-tau matrix."""
            row = terms.setdefault(float(tau), {}).setdefault((i, j), [])
            row.extend([mpmath.mpf(0)] * (len(poly) - len(row)))
            for k, x in enumerate(poly):
                row[k] += x

        def mul(p, q):
            """Product of two ascending mp polynomials."""
            out = [mpmath.mpf(0)] * (len(p) + len(q) - 1)
            for i, x in enumerate(p):
                for j, y in enumerate(q):
                    out[i + j] += x * y
            return out
        with mpmath.workdps(LOOP_DPS):
            sc = [(mpmath.mpf(float(model.Omega(speed))) / mpmath.mpf(self.w0)) ** (k - deg)
                  for k in range(deg + 1)]
            ds = [x * y for x, y in zip(d, sc)]
            PQR = []
            for ai in self.a:
                a = mpmath.mpf(float(ai))
                if ai == 0:
                    PQR.append(([mpmath.mpf(1)], [mpmath.mpf(1)], None))
                elif parabolic:                        # 3 (z cosh z - sinh z)/z^3, z = a s
                    PQR.append(([0, 0, 0, 2 * a ** 3 / 3], [mpmath.mpf(-1), a], [mpmath.mpf(1), a]))
                else:                                  # sinh(z)/z
                    PQR.append(([0, 2 * a], [mpmath.mpf(1)], [mpmath.mpf(-1)]))
            for i in range(m):
                P, _, _ = PQR[i]
                dp = mul(ds, mul(P, P))
                add(2 * self.a[i], i, i, dp)
                add(2 * self.a[i] + TWO_PI * rho[i], i, i, [-x for x in dp])
                for j in range(m):
                    base = [x * y for x, y in zip(kn[i][j], sc)]
                    for fi, ti in ((PQR[i][1], 0.0), (PQR[i][2], 2 * self.a[i])):
                        for fj, tj in ((PQR[j][1], 0.0), (PQR[j][2], 2 * self.a[j])):
                            if fi is not None and fj is not None:
                                add(ti + tj + TWO_PI * rho[j], i, j, mul(base, mul(fi, fj)))
            taus = sorted(terms)
            L = max(len(x) for e in terms.values() for x in e.values())
            c = np.zeros((len(taus), m, m, L), complex)
            for q, tau in enumerate(taus):
                for (i, j), poly in terms[tau].items():
                    c[q, i, j, :len(poly)] = [conv(x) for x in poly]
        return c, np.array(taus)


class _RoundedCoefficients(DeterminantFunction):
    """The determinant of the loop or state-space form for the layer's resolver, its mpmath
    bound kept above the perturbation of the form's rounded coefficients.

    The coefficients are the equation's rounded to double (the loop form's once from
    mpmath, the state-space form's products kappa_i*C and 1 - kappa_i*D_ij once: at most
    :data:`COEF_ULPS` units of U each): a perturbation of f of at most COEF_ULPS*U/ROUND times
    the double-precision bound (whose majorant holds every term), which that bound covers and
    the mpmath bound (scaled by 10^-dps) would not.  Next to the patch factors' zero of order
    2*deg(P)*m at s = 0 the perturbation moves zeros by about its (2*deg(P)*m)-th root: mpmath
    must not count those.
    """

    def values_mp(self, s, rows, dps):
        """mpmath values (:meth:`DeterminantFunction.values_mp`) with the raised bound.

        Parameters
        ----------
        s : ndarray complex
            Points [1/rad].
        rows : ndarray int or None
            Row of each point.
        dps : int
            Decimal digits [-].

        Returns
        -------
        Values
        """
        v = super().values_mp(s, rows, dps)
        vd = self.values(s, rows)
        with np.errstate(over="ignore", invalid="ignore"):
            floor = vd.relerr * np.exp(vd.logabs - v.logabs) * (COEF_ULPS * U / ROUND)
        v.relerr = np.maximum(v.relerr, np.where(np.isfinite(floor), floor, np.inf))
        return v


def loop_problem(model, speed: float):
    """det(I - M(s) E(s)) = 0 as a :class:`~stability.delay.DelayProblem` of size m.

    Row i of I - M E is multiplied by d(s) = prod_n (s - p_n/Omega) over K's poles, so the
    entries are polynomials (degree npoles) times e^(-2*pi*rho_j*s); the determinant is
    d^m * det(I - M E).  With contact patches (filter F_i of window a_i = phi_i*rho_i,
    :mod:`stability.patch`) row i is also multiplied by P_i(s)*e^(-a_i*s) and column i by the
    same, with P_i = 2*a_i*s (uniform pressure, F_i*P_i*e^(-a_i*s) = 1 - e^(-2*a_i*s)) or
    (2/3)*(a_i*s)^3 (parabolic, (a_i*s - 1) + (a_i*s + 1)*e^(-2*a_i*s)): the determinant gains a
    zero of order 2 (uniform) or 6 (parabolic) per patched track at s = 0.  Without a modal
    form of K (a defective A) the state-space form :func:`stability.tracks_roots.delay_problem`
    is returned (size npoles + m; point contacts only).

    Parameters
    ----------
    model : TracksModel
        A several-track model (any radii).
    speed : float
        Forward speed [km/h].

    Returns
    -------
    DelayProblem
        Delays 0, 2*pi*rho_i and their sums with 2*a_i [rad] (time normalised by track 1's rotation).

    Raises
    ------
    ParameterError
        A contact patch on a K without a modal form.
    """
    _check_patches(model)
    p = _LoopForm(model).problem(speed)
    return p if p is not None else delay_problem(model, speed)


def _check_patches(model):
    if np.any(np.asarray(model.patch_length) > 0) and model._modal is None:
        raise ParameterError(
            "patch_length: with unequal radii a contact patch needs K's partial fractions (its A "
            "is defective here); the state-space form of the general engine takes point contacts only")


def patched_system(model) -> TrackSystem:
    """The model's TrackSystem with track i's patch window phi_i*rho_i (time of track 1's rotation).

    Parameters
    ----------
    model : MultiTrackModel
        The several-track model (radii r_i [m], patch_length [m]).

    Returns
    -------
    TrackSystem
    """
    sysm = TrackSystem(model)
    sysm.phi = _windows(model)
    return sysm


def _windows(model) -> np.ndarray:
    """Patch windows phi_i*rho_i = a_i/r_1 [rad] in the time of track 1's rotation (m,)."""
    from .patch import patch_angle
    return np.broadcast_to(patch_angle(model.patch_length, model.radii[0]), (model.m,)).astype(float)


# ---------------------------------------------------------------- roots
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

    def starts(self, sysm, rho, Om, zi, keep=None):
        """delta0 of the roots from zeros zi: c + eig(-Lambda^-1 Z(c)), the group's nearest-0 ones by Im.

        Parameters
        ----------
        sysm : TrackSystem
            The model's system.
        rho : np.ndarray
            Radius ratios [-].
        Om : np.ndarray
            Rotation speeds [rad/s], one per root.
        zi : np.ndarray int
            The zero of g0 each root starts from.
        keep : np.ndarray bool (m,), optional
            The tracks solved for (see :func:`_Z`).

        Returns
        -------
        np.ndarray complex
            delta0 relative to j*b0[zi] [1/rad].
        """
        g = self.group[zi]
        c = self.centre[g]
        Z, lam = _Z(sysm, c, np.zeros(c.size, complex), Om, rho, keep)
        phi = eig_stack(-Z / lam[..., :, None])[0]
        sel = np.take_along_axis(phi, np.argsort(np.abs(phi), axis=1), axis=1)
        key = np.where(np.arange(phi.shape[1])[None, :] < self.size[g][:, None], sel.imag, np.inf)
        ranked = np.take_along_axis(sel, np.argsort(key, axis=1), axis=1)
        pick = ranked[np.arange(zi.size), np.minimum(self.rank[zi], phi.shape[1] - 1)]
        return pick + 1j * (c - self.b0[zi])


def _newton(sysm, b, d, Om, rho, keep=None):
    """s = j*b + d <- s + phi(s), phi the eigenvalue of -Lambda^-1 Z nearest 0 (vectorised)."""
    d = d.astype(complex).copy()
    conv = np.zeros(d.shape, bool)
    act = np.flatnonzero(np.isfinite(d))
    settle = np.zeros(d.shape, int)
    for _ in range(NEWTON_STEPS):
        if act.size == 0:
            break
        Z, lam = _Z(sysm, b[act], d[act], Om[act], rho, keep)
        phi = eig_stack(-Z / lam[..., :, None])[0]
        step = phi[np.arange(act.size), np.argmin(np.abs(phi), axis=1)]
        d[act] += step
        # settled: the step is below d's own digits or below the eigenvalues' rounding
        # (LAPACK's backward error, about U*||Lambda^-1 Z|| absolute)
        floor = EIG_ULPS * U * np.max(np.abs(phi), axis=1)
        small = np.abs(step) <= 1e-14 * np.abs(d[act]) + floor + 1e-300
        settle[act] = np.where(small, settle[act] + 1, 0)
        bad = ~np.isfinite(d[act])
        done = (settle[act] >= 2) | bad
        conv[act[done & ~bad]] = True
        act = act[~done]
    d[~conv] = np.nan
    return d, conv


def _chain_roots(sysm, rho, kmax, Om, zi):
    """Newton's chain roots from the zeros ``zi`` of g0 (one per entry, rotation speeds Om).

    An idle track's zeros (:func:`stability.characteristic.idle_tracks`) are exact roots,
    d = 0; the others are solved on Z without the idle tracks, so that Newton's nearest
    eigen-branch is never an idle track's factor.

    Returns
    -------
    d : np.ndarray complex
        s - j*b0[zi] [1/rad] (NaN where Newton failed).
    conv : np.ndarray bool
    """
    b0, track, _ = chain_starts(rho, int(kmax))
    idle = sysm.idle[track]
    d = np.zeros(zi.size, complex)
    conv = np.ones(zi.size, bool)
    act = np.flatnonzero(~idle[zi])
    if act.size:
        keep = ~sysm.idle if sysm.idle.any() else None
        live = np.flatnonzero(~idle)                     # the active zeros, in b0's order
        pos = np.cumsum(~idle) - 1                       # each zero's place among them
        z = pos[zi[act]]
        d0 = _Groups(b0[live]).starts(sysm, rho, Om[act], z, keep)
        d[act], conv[act] = _newton(sysm, b0[live][z], d0, Om[act], rho, keep)
    return d, conv


def _column_roots(model, sysm, V, cols, kmax):
    """Newton's roots of chain columns ``cols`` only, at speeds V (one column each) [1/rad]."""
    rho = model.rho
    b0, _, _ = chain_starts(rho, int(kmax))
    Om = np.asarray(V, float) * KMH / sysm.r
    d, _ = _chain_roots(sysm, rho, kmax, Om, np.asarray(cols))
    return 1j * b0[cols] + d


def _mode(sysm, b, d, Om, rho):
    """Null vector x of Z at the root, as wear amplitudes U = E^-1 x normalised U_1 = 1.

    Roots Newton lost (d NaN) get a NaN mode.
    """
    out = np.full((d.size, rho.size), np.nan + 0j)
    ok = np.flatnonzero(np.isfinite(d))
    if ok.size == 0:
        return out
    Z, _ = _Z(sysm, b[ok], d[ok], Om[ok], rho)
    w, V, _ = eig_stack(Z)
    x = V[np.arange(ok.size), :, np.argmin(np.abs(w), axis=1)]
    s = 1j * b[ok] + d[ok]
    U = x * np.exp(TWO_PI * rho * s[:, None])
    with np.errstate(invalid="ignore", divide="ignore"):
        out[ok] = U / U[:, :1]
    return out


# ---------------------------------------------------------------- certificates (the engine's)
class _Engine:
    """The general engine's problems of one model, speed by speed, and its batched proofs."""

    def __init__(self, model, sysm):
        self.model, self.sysm = model, sysm
        self.form = _LoopForm(model)
        self.poles = model.poles()
        self.direct = (TrackDeterminant(model, self.form.a, 0.0) if model._modal is not None
                       else None)
        self.fallbacks = {"discs": 0, "strips": 0}          # counts the direct form left to the loop form
        self._discs_done: dict = {}                          # (speed, centre, radius) -> count (prepare)
        self._strips_done: dict = {}                         # speed -> (lo, hi, sL, sR, count)

    def _omega(self, speed):
        return np.asarray(speed, float) * KMH / self.sysm.r

    def _direct(self, speeds, rows, kind, params, samples):
        """Counts of det Z (:class:`~stability.unequal_eval.TrackDeterminant`) on contours by the
        layer's counter, contour i at speed ``speeds[rows[i]]`` (rows sorted), in batches of whole
        speeds of about :data:`BATCH_POINTS` expected evaluations; -1 where not proven."""
        res = Resolver(self.direct.at(self._omega(speeds)))
        out = np.full(rows.size, -1)
        if rows.size == 0:
            return out
        est = samples * np.where(kind == 0, 4 * STRIP_GROWTH, DISC_GROWTH)
        first = np.flatnonzero(np.r_[True, rows[1:] != rows[:-1]])       # rows come sorted
        per_speed = np.add.reduceat(est, first)
        batch = (np.cumsum(per_speed) - per_speed) // BATCH_POINTS        # whole speeds per batch
        ends = np.r_[first[1:], rows.size]
        for b in np.unique(batch):
            sel = np.flatnonzero(batch == b)
            sl = slice(int(first[sel[0]]), int(ends[sel[-1]]))
            c = count_contours(res, kind[sl], params[sl], samples[sl], rows=rows[sl])
            out[sl] = np.where(c.ok, c.count, -1)
        return out

    def _clear_of_poles(self, speed, s, radius):
        """True where the disc |z - s| <= radius holds no pole p/Omega of det Z."""
        q = self.direct.poles / float(self._omega(speed))
        return np.all(np.abs(s[:, None] - q[None, :]) > radius[:, None], axis=1)

    def prepare(self, V, s=None, radius=None, lo=None, hi=None):
        """Count on det Z the discs and strips of every speed at once (the layer's rows: a batch
        of speeds per counter call instead of one); :meth:`discs` and :meth:`strips` at these
        speeds then take these counts.

        Parameters
        ----------
        V : np.ndarray
            Speeds [km/h].
        s, radius : np.ndarray (V.size, n), optional
            Disc centres and radii [1/rad] per speed (NaN or radius <= 0: none).
        lo, hi : np.ndarray, optional
            Im range of each strip [1/rad] (the same at every speed).
        """
        if self.direct is None:
            return
        V = np.asarray(V, float)
        if s is not None:
            ok = np.isfinite(s) & (radius > 0)
            for i in range(V.size):
                sel = np.flatnonzero(ok[i])
                ok[i, sel] = self._clear_of_poles(V[i], s[i, sel], radius[i, sel])
            ii, jj = np.nonzero(ok)
            if ii.size:
                c = self._direct(V, ii, *disc_params(s[ii, jj], radius[ii, jj]),
                                 np.full(ii.size, DISC_SAMPLES))
                for a, b, n in zip(ii, jj, c):
                    self._discs_done[(float(V[a]), complex(s[a, b]), float(radius[a, b]))] = int(n)
        if lo is not None:
            geo = [self._rectangles(v, lo, hi) for v in V]
            rows = np.concatenate([np.full(int(g[2].sum()), i) for i, g in enumerate(geo)]).astype(int)
            rects = np.concatenate([np.stack([g[0], g[1], lo, hi], axis=1)[g[2]] for g in geo])
            c = (self._direct(V, rows, *rectangle_params(rects), np.full(rows.size, RECT_SAMPLES))
                 if rows.size else np.zeros(0, int))
            for i, (sL, sR, good) in enumerate(geo):
                count = np.full(lo.size, -1)
                count[good] = c[rows == i]
                self._strips_done[float(V[i])] = (lo.copy(), hi.copy(), sL, sR, count)

    def problems(self, speed):
        """(loop form, state-space form) at one speed; the second made on demand.

        Parameters
        ----------
        speed : float
            Forward speed [km/h].

        Returns
        -------
        problem : DelayProblem
            The loop form (the state-space form where K has no modal form).
        state_space : callable
            Returns the state-space form (made on the first call).
        """
        ss = {}

        def state_space():
            """The state-space form (made once)."""
            if "p" not in ss:
                ss["p"] = delay_problem(self.model, speed)
            return ss["p"]
        p = self.form.problem(speed)
        return (p if p is not None else state_space()), state_space

    @staticmethod
    def _evaluator(problem):
        """The layer's resolver of the loop or state-space form, its mpmath bound keeping the
        rounding of the form's coefficients (:class:`_RoundedCoefficients`)."""
        return Resolver(_RoundedCoefficients(problem))

    def discs(self, speed, s, radius):
        """Zeros in each disc |z - s| < radius at one speed, one batch per form.

        First on det Z directly (every disc clear of K's poles p/Omega, whose poles det Z has);
        the discs it cannot prove on the loop form (:meth:`_discs_loop`).

        Parameters
        ----------
        speed : float
            Forward speed [km/h].
        s : np.ndarray complex
            Disc centres [1/rad].
        radius : np.ndarray
            Disc radii [1/rad].

        Returns
        -------
        np.ndarray int
            The engine's proven count per disc (-1: not proven).
        """
        out = np.full(s.size, -1)
        if s.size == 0:
            return out
        if self.direct is not None:
            done = [self._discs_done.get((float(speed), complex(a), float(b))) for a, b in zip(s, radius)]
            new = np.array([x is None for x in done])
            out[~new] = [x for x in done if x is not None]
            idx = np.flatnonzero(new)
            idx = idx[self._clear_of_poles(speed, s[idx], radius[idx])]
            if idx.size:
                out[idx] = self._direct(np.array([speed]), np.zeros(idx.size, int),
                                        *disc_params(s[idx], radius[idx]), np.full(idx.size, DISC_SAMPLES))
        rest = np.flatnonzero(out < 0)
        if rest.size:
            self.fallbacks["discs"] += rest.size
            out[rest] = self._discs_loop(speed, s[rest], radius[rest])
        return out

    def _discs_loop(self, speed, s, radius):
        """The discs' counts on the loop form (the state-space form where its bound is finer)."""
        from .delay import count_discs, evaluate
        out = np.full(s.size, -1)
        prob, state_space = self.problems(speed)
        ring = s[:, None] + radius[:, None] * np.array([1, -1])[None, :]
        coarse = np.max(evaluate(prob, ring).relerr.reshape(ring.shape), axis=1) > LOOP_RELERR
        if np.any(coarse) and not self.form.patched and prob is not state_space():
            # the state-space form where its bound is fine (its mpmath fallback is the costly one)
            rq = evaluate(state_space(), ring[coarse]).relerr.reshape(-1, 2)
            coarse[np.flatnonzero(coarse)[np.max(rq, axis=1) > LOOP_RELERR]] = False
        else:
            coarse[:] = False
        for sel, p in ((~coarse, prob), (coarse, None)):
            idx = np.flatnonzero(sel)
            if idx.size == 0:
                continue
            p = p if p is not None else state_space()
            c = count_discs(p, s[idx], radius[idx], evaluator=self._evaluator(p),
                            samples=np.full(idx.size, DISC_SAMPLES))
            out[idx] = np.where(c.ok, c.count, -1)
        return out

    def strips(self, speed, lo, hi):
        """Rectangles of the strips at one speed and the engine's proven counts (-1: not proven).

        Parameters
        ----------
        speed : float
            Forward speed [km/h].
        lo, hi : np.ndarray
            Im range of each strip [1/rad].

        Returns
        -------
        sL, sR : np.ndarray
            Real edges of each strip's rectangle [1/rad] (NaN: no rectangle, a pole on the axis).
        count : np.ndarray int
            Zeros of the loop form in each rectangle (-1: not proven): the roots, and in the
            rectangle around s = 0 the row and column factors' zeros there (``form.origin``).

        Notes
        -----
        Each rectangle is counted on det Z first (K's poles lie left of sigma_L, so its
        count is the number of roots; the factors' zeros at 0 are added, known exactly);
        the rectangles it cannot prove are counted on the loop form itself.
        """
        from .delay import count_rectangles
        done = self._strips_done.get(float(speed))
        if done is not None and np.array_equal(done[0], lo) and np.array_equal(done[1], hi):
            sL, sR, c = done[2], done[3], done[4]
            good = (sL < 0) & np.isfinite(sR)
            c = c[good]
        else:
            sL, sR, good = self._rectangles(speed, lo, hi)
            c = None
        count = np.full(lo.size, -1)
        idx = np.flatnonzero(good)
        if idx.size and self.direct is not None:
            if c is None:
                rects = np.stack([sL[idx], sR[idx], lo[idx], hi[idx]], axis=1)
                c = self._direct(np.array([speed]), np.zeros(idx.size, int), *rectangle_params(rects),
                                 np.full(idx.size, RECT_SAMPLES))
            origin = np.where((lo[idx] < 0) & (hi[idx] > 0), self.form.origin, 0)
            count[idx] = np.where(c >= 0, c + origin, -1)
            idx = idx[c < 0]
            self.fallbacks["strips"] += idx.size
        if idx.size:
            prob, _ = self.problems(speed)
            rects = np.stack([sL[idx], sR[idx], lo[idx], hi[idx]], axis=1)
            c = count_rectangles(prob, rects, evaluator=self._evaluator(prob),
                                 samples=np.full(idx.size, RECT_SAMPLES))
            count[idx] = np.where(c.ok, c.count, -1)
        return np.where(sL < 0, sL, np.nan), sR, count

    def _rectangles(self, speed, lo, hi):
        """sigma_L, sigma_R of each strip's rectangle at one speed and where it has one.

        sigma_L keeps K's poles p/Omega in the strip :data:`POLE_CLEAR` of the way out
        (at most :data:`SIGMA_LEFT_MAX`; 0, no rectangle, for a pole on the axis), sigma_R
        lies right of every zero (:meth:`_right_edges`; NaN where none is found).
        """
        Om = float(self._omega(speed))
        q = self.poles / Om
        inside = (q.imag[None, :] >= lo[:, None]) & (q.imag[None, :] <= hi[:, None])
        dist = np.min(np.where(inside, -q.real[None, :], np.inf), axis=1)
        sL = -np.minimum(SIGMA_LEFT_MAX, POLE_CLEAR * dist)
        sR = self._right_edges(Om, sL, lo, hi)
        return sL, sR, (sL < 0) & np.isfinite(sR)

    def _right_edges(self, Om, sL, lo, hi):
        """sigma_R of each strip: right of every zero of det(I - M E) (NaN where none is found)."""
        sR = np.full(lo.size, np.nan)
        for x in SIGMA_RIGHT_MIN * 2.0 ** np.arange(6):
            sR = np.where(np.isnan(sR) & no_roots_right_of(self.model, self.sysm, Om, sL, x, lo, hi), x, sR)
            if not np.isnan(sR).any():
                break
        return sR


def no_roots_right_of(model, sysm: TrackSystem, Om: float, sL: ArrayLike, x: float, lo: ArrayLike,
                      hi: ArrayLike) -> np.ndarray:
    """True where no zero of det(I - M E) has Re s >= x in the half strip lo < Im s < hi.

    A zero has ||M E|| >= 1, so (1 + ||N||) e^(-2*pi*rho_min*sigma) >= 1.  With the patches'
    ||N|| <= Bk*cosh(a*sigma)^2 <= Bk*e^(2*a*sigma) (Bk: K's partial-fraction bound, the same
    on the whole half strip right of sigma_L as long as K's poles lie left of it) the left
    side decreases in sigma (a < pi*rho_min), so it is enough that it is below 1 at x.

    Parameters
    ----------
    model : TracksModel
        The model (its radius ratios).
    sysm : TrackSystem
        Its system, ``phi`` the patch windows phi_i*rho_i in track 1's time [rad].
    Om : float
        Track 1's rotation speed [rad/s].
    sL : array_like
        Left edges [1/rad]; K's poles p/Omega lie left of them.
    x : float
        The edge tested [1/rad] (>= 0).
    lo, hi : array_like
        Im range of each half strip [1/rad].

    Returns
    -------
    np.ndarray bool
    """
    from .patch import patch_filter_bound
    rho_min = float(np.min(model.rho))
    a = float(np.max(sysm.phi)) if sysm.has_patch else 0.0
    with np.errstate(invalid="ignore"):
        B0, _ = sysm.bounds(Om, sL, x, lo, hi)
    F0 = float(np.max(patch_filter_bound(x, sysm.phi, 0))) if sysm.has_patch else 1.0
    with np.errstate(over="ignore", invalid="ignore"):
        h = (1.0 + B0 / F0 ** 2 * np.exp(2 * a * x)) * np.exp(-TWO_PI * rho_min * x)
    return (a < np.pi * rho_min) & (h < 1.0)


def _disc_radii(s, conv, origin=False):
    """Disc radii per root: DISC_SEP of the distance to the nearest other root, DISC_AXIS of |Re s|.

    The roots lie next to their chain zeros, sorted by Im: the nearest others are among the
    NEIGHBOURS on either side in that order (a nearer one missed makes the disc hold two
    zeros, which the count then refuses: never a false certificate).
    """
    z = np.where(conv, s, np.nan)
    sep = np.full(s.shape, np.inf)
    for off in range(1, min(s.shape[1], NEIGHBOURS + 1)):
        dd = np.abs(z[:, off:] - z[:, :-off])
        dd = np.where(np.isnan(dd), np.inf, dd)
        sep[:, off:] = np.minimum(sep[:, off:], dd)
        sep[:, :-off] = np.minimum(sep[:, :-off], dd)
    if origin:                          # the patch factors' zeros at s = 0
        sep = np.minimum(sep, np.abs(s))
    return np.minimum.reduce([DISC_SEP * sep, DISC_AXIS * np.abs(s.real), np.full(s.shape, DISC_MAX)])


def unequal_roots(model, speed: ArrayLike, kmax: int = 15, sysm: TrackSystem | None = None) -> RootSet:
    """All roots near the wear chains of every track, certified, with proven strip counts.

    Parameters
    ----------
    model : TracksModel
        A several-track model (any radii; point contacts or patches).
    speed : array_like
        Speeds [km/h].
    kmax : int
        Highest spot number of track 1 (Im s < kmax + 1/2).
    sysm : TrackSystem, optional
        The model's system with ``phi`` the patch windows phi_i*rho_i in track 1's time
        (made here when not given).

    Returns
    -------
    RootSet
        The one result type: branch i is track i's own chain, the strip index its own spot
        number n (root s ~ j*n/rho_i); ``rho`` holds the radius ratios.

    Raises
    ------
    ParameterError
        A bad kmax, or a contact patch on a K without partial fractions (a defective A).
    """
    _check_patches(model)
    check_kmax(kmax)
    sysm = patched_system(model) if sysm is None else sysm
    rho = model.rho
    m = rho.size
    V = np.atleast_1d(np.asarray(speed, dtype=float))
    Omv = V * KMH / sysm.r
    b0, track, n_own = chain_starts(rho, int(kmax))
    nz = b0.size
    Om = np.repeat(Omv, nz)
    d, conv = _chain_roots(sysm, rho, kmax, Om, np.tile(np.arange(nz), V.size))
    d = d.reshape(V.size, nz)
    conv = conv.reshape(V.size, nz)
    neutral = np.broadcast_to(sysm.idle[track][None, :], d.shape)   # exact: s = j*n/rho_i
    s = 1j * b0[None, :] + d
    dup = _duplicates(s, d, conv & ~neutral)          # the idle tracks' exact roots may coincide
    eng = _Engine(model, sysm)
    rad = _disc_radii(s, conv & ~dup[:, None], eng.form.origin > 0)
    cuts = cut_lines(rho, int(kmax))
    lo = np.concatenate([[-cuts[0]], cuts[:-1]])
    hi = cuts
    extra = np.where((lo < 0) & (hi > 0), eng.form.origin, 0)     # the patch factors' zeros at 0
    cert = neutral.copy()                # an idle track's roots: on the axis, sign 0 known
    radius = np.where(neutral, 0.0, np.nan)
    eng.prepare(V, np.where(conv & ~dup[:, None], s, np.nan), rad, lo, hi)   # every speed at once
    counts = np.full((V.size, lo.size), -1)
    found = np.zeros((V.size, lo.size), int)
    sL = np.full((V.size, lo.size), np.nan)
    sR = np.full((V.size, lo.size), np.nan)
    for i, v in enumerate(V):
        r = rad[i].copy()
        for _ in range(2):
            need = np.flatnonzero(conv[i] & ~dup[i] & ~cert[i] & (r > 0))
            if need.size == 0:
                break
            one = eng.discs(float(v), s[i, need], r[need]) == 1
            cert[i, need[one]] = True
            radius[i, need[one]] = r[need[one]]
            r = r * DISC_SHRINK
        sL[i], sR[i], counts[i] = eng.strips(float(v), lo, hi)
        z = s[i, conv[i]]
        inside = ((z.real[None, :] > sL[i][:, None]) & (z.real[None, :] < sR[i][:, None])
                  & (z.imag[None, :] > lo[:, None]) & (z.imag[None, :] < hi[:, None]))
        found[i] = inside.sum(axis=1) + extra
    modes = _mode(sysm, np.tile(b0, V.size), d.ravel(), Om, rho).reshape(V.size, nz, m)
    failures: dict = {}
    for i, v in enumerate(V):
        why = []
        if not conv[i].all():
            why.append(Failure(Reason.NEWTON, f"{int((~conv[i]).sum())} chain root(s) lost by Newton"))
        if dup[i]:
            why.append(Failure(Reason.DUPLICATE, "two starts converged to one root"))
        if not cert[i].all():
            bad = np.flatnonzero(~cert[i])
            why.append(Failure(Reason.UNCERTIFIED, f"{bad.size} root(s) not certified (first near "
                               f"s = {s[i, bad[0]]:.6g})"))
        bad = np.flatnonzero(counts[i] != found[i])
        if bad.size:
            j = bad[0]
            where = f"Im s in {lo[j]:.3f}..{hi[j]:.3f}"
            if np.isnan(sL[i, j]):
                why.append(Failure(Reason.POLE_ON_AXIS, f"a pole of K lies on the axis in the strip {where}"))
            elif np.isnan(sR[i, j]):
                why.append(Failure(Reason.NO_BOUND, f"no bound on Re s of the roots with {where} (K "
                                   "without partial fractions, or ||N|| too large)"))
            elif counts[i, j] < 0:
                why.append(Failure(Reason.COUNT_UNPROVEN, f"strip count not proven for {where}"))
            else:
                why.append(Failure(Reason.COUNT_MISMATCH, f"strip {where}: {counts[i, j]} zeros proven, "
                                   f"{found[i, j]} roots found"))
        if why:
            failures[(i,)] = why
    return _root_set(model, V, kmax, s, conv, cert, radius, modes, counts, found, sL, sR, failures,
                     track, n_own, neutral)


def _duplicates(s, d, conv):
    """Per speed: did two starts converge to one root?

    Two roots are one when they agree to Newton's accuracy: 1e-9 of their offsets d from
    the chain zeros (the digits Newton settles) plus a few units of s's own rounding (two
    starts from different chain zeros hold s in different splits j*b + d).  Distinct roots
    closer than that fail the speed; a duplicate missed here is caught by the strip count.
    """
    dup = np.zeros(s.shape[0], bool)
    z = np.where(conv, s, np.nan)
    a = np.where(conv, np.abs(d), np.nan)
    for off in range(1, min(s.shape[1], NEIGHBOURS + 1)):
        tol = 1e-9 * np.fmax(a[:, off:], a[:, :-off]) + 8 * U * (1 + np.abs(z[:, off:]))
        with np.errstate(invalid="ignore"):
            dup |= np.any(np.abs(z[:, off:] - z[:, :-off]) <= tol, axis=1)
    return dup


def _root_set(model, V, kmax, s, conv, cert, radius, modes, counts, found, sL, sR, failures,
              track, n_own, neutral) -> RootSet:
    """The unequal-radii roots as the one result type: cell (n, i) = track i's n-th chain root."""
    m = model.m
    nV = V.size
    nk = int(n_own.max()) + 1 if n_own.size else 1
    cell = lambda fill, dtype: np.full((nV, nk, m), fill, dtype=dtype)
    roots, cer, rad, res = cell(np.nan + 0j, complex), cell(True, bool), cell(0.0, float), cell(np.nan, float)
    mod = np.full((nV, nk, m, m), np.nan + 0j)
    roots[:, n_own, track] = np.where(conv, s, np.nan)
    cer[:, n_own, track] = cert
    rad[:, n_own, track] = np.where(cert, radius, 0.0)
    res[:, n_own, track] = np.where(conv, 0.0, np.nan)
    mod[:, n_own, track] = modes
    neu = cell(False, bool)
    neu[:, n_own, track] = neutral
    upper = conv & (s.real > 0) & (s.imag > 0)
    realpos = conv & (s.real > 0) & (n_own[None, :] == 0) & (np.abs(s.imag) < 1e-12)
    ok = np.all(counts >= 0, axis=1)
    region = np.where(ok, counts[:, 0] + 2 * counts[:, 1:].sum(axis=1), -1)   # conjugates included
    failed = np.zeros(nV, bool)
    for (i,) in failures:
        failed[i] = True
    zero = np.zeros((nV, 0))
    with np.errstate(invalid="ignore"):
        smax = np.nanmax(np.where(np.isfinite(sR), sR, np.nan), axis=1) if sR.size else np.full(nV, np.nan)
    return RootSet(
        speeds=V, k=np.arange(nk), tracks=m, branch_roots=roots, branch_certified=cer,
        branch_radius=rad, branch_residual=res, branch_dps=np.full(roots.shape, 16, int),
        branch_neutral=neu, branch_cluster=np.zeros(roots.shape, bool),
        branch_modes=mod, mechanical=zero.astype(complex), mechanical_certified=zero.astype(bool),
        mechanical_radius=zero, mechanical_residual=zero, mechanical_modes=np.zeros((nV, 0, m), complex),
        structural_zero=False, rhp_upper=upper.sum(axis=1), rhp_real=realpos.sum(axis=1),
        rhp_total=2 * upper.sum(axis=1) + realpos.sum(axis=1), region_count=region,
        roots_found=found[:, 0] + 2 * found[:, 1:].sum(axis=1), strip_counts=counts, strip_found=found,
        failed=failed,
        failures=failures,
        sigma_min=float(np.nanmax(sL)) if np.isfinite(sL).any() else -math.inf,
        sigma_max=smax, sigma_bound=smax, kmax=int(kmax), method="numpy", dps=16,
        cwear_tracks=np.broadcast_to(np.asarray(model.cwear, float), (nV, m)).copy(),
        model_kind=model.kind, contour_points=np.zeros(nV, int),
        row_count_method=np.full(nV, "general solver", dtype=object), count_method="strips",
        rho=np.asarray(model.rho, float))


# ---------------------------------------------------------------- along speed
def _roots_at(model, sysm, eng, V, cols, kmax):
    """Roots of chain columns ``cols`` at speeds V (one each), their certificates and modes.

    Every chain root at each speed is found (Newton, all at once) for the disc radii; only
    the asked-for root's disc is counted by the engine (one disc per speed).
    """
    rho = model.rho
    b0, _, _ = chain_starts(rho, int(kmax))
    nz = b0.size
    Om = np.repeat(np.asarray(V, float) * KMH / sysm.r, nz)
    d, conv = _chain_roots(sysm, rho, kmax, Om, np.tile(np.arange(nz), V.size))
    d, conv = d.reshape(V.size, nz), conv.reshape(V.size, nz)
    s = 1j * b0[None, :] + d
    rows = np.arange(V.size)
    rad = _disc_radii(s, conv, eng.form.origin > 0)[rows, cols]
    cert = np.zeros(V.size, bool)
    eng.prepare(V, np.where(conv[rows, cols], s[rows, cols], np.nan)[:, None], rad[:, None])
    for i, v in enumerate(V):
        if conv[i, cols[i]] and rad[i] > 0:
            cert[i] = eng.discs(float(v), s[i, cols[i]:cols[i] + 1], rad[i:i + 1])[0] == 1
    modes = _mode(sysm, b0[cols], d[rows, cols], Om.reshape(V.size, nz)[:, 0], rho)
    return s[rows, cols], cert, modes


def column_bands(batch: TrackSystem, rs: RootSet, V: np.ndarray, kmax: int, xtol: float = XTOL) -> BandSearch:
    """The bands with unequal radii: every sign change of every chain root bisected in speed.

    With unequal radii the edge conditions do not separate, so each edge is found by
    :func:`~stability.bands.bisect_edges` on the chain root of its column (track i's n-th
    chain root, Newton at the trial speeds) between grid speeds whose roots are certified,
    and each peak by :func:`~stability.bands.peak_search` on the same root.

    Parameters
    ----------
    batch : TrackSystem
        The model's system (unequal radii).
    rs : RootSet
        The certified roots at the grid speeds (:func:`unequal_roots`).
    V : np.ndarray
        The grid speeds [km/h], ascending.
    kmax : int
        Highest spot number of track 1.
    xtol : float
        Tolerance of the edges and the peak speeds [km/h].

    Returns
    -------
    BandSearch
        ``k`` of each band is track 1's spot number round(Im s); ``branch_index`` the track
        whose chain the root continues; the mode holds the wear amplitudes per track.
    """
    model = batch.model
    sysm = patched_system(model)
    eng = _Engine(model, sysm)
    b0, track, n_own = chain_starts(model.rho, int(kmax))
    roots = rs.branch_roots[:, n_own, track]                 # (nV, ncols), the columns
    cols = np.flatnonzero(b0 > 0.5)
    u = np.nan_to_num(roots.real, nan=-1.0) > 0
    ci, vi = [], []
    for col in cols:
        ch = np.flatnonzero(u[1:, col] != u[:-1, col])
        ci += [col] * ch.size
        vi += list(ch)
    ci, vi = np.array(ci, int), np.array(vi, int)
    ua = u[vi, ci]
    v_out = np.where(ua, V[vi + 1], V[vi]).astype(float)     # the unstable end is "inside"
    v_in = np.where(ua, V[vi], V[vi + 1]).astype(float)

    def inside(v, idx):
        """The bracket's column root is unstable at the trial speeds (Newton's sign; the
        bracket's ends are certified).

        Parameters
        ----------
        v : np.ndarray
            Trial speeds [km/h].
        idx : np.ndarray of int
            The brackets they belong to.
        """
        sm = _column_roots(model, sysm, v, ci[idx], kmax)
        return np.nan_to_num(sm.real, nan=-1.0) > 0

    edge = bisect_edges(inside, v_out, v_in, xtol=xtol)[0] if ci.size else np.zeros(0)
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
    bands, curves, failures = [], {}, {}
    if runs:
        rc = np.array([x[0] for x in runs])
        ra = np.array([x[1] for x in runs], float)
        rb = np.array([x[2] for x in runs], float)
        t = np.linspace(0.0, 1.0, PEAK_SAMPLES)
        samp = ra[:, None] + (rb - ra)[:, None] * t[None, :]
        sv = _column_roots(model, sysm, samp.ravel(), np.repeat(rc, t.size), kmax).reshape(samp.shape)
        i = np.nanargmax(np.nan_to_num(sv.real, nan=-np.inf), axis=1)
        rows = np.arange(len(runs))
        lo_ = samp[rows, np.maximum(i - 1, 0)]
        hi_ = samp[rows, np.minimum(i + 1, t.size - 1)]
        f = lambda x: np.nan_to_num(_column_roots(model, sysm, x.ravel(), np.repeat(rc, x.shape[1]),
                                                  kmax).real, nan=-np.inf).reshape(x.shape)
        vp, fp = peak_search(f, lo_, hi_, xtol=xtol)
        vp = np.where(sv[rows, i].real > fp, samp[rows, i], vp)
        sp, pcert, pmode = _roots_at(model, sysm, eng, vp, rc, kmax)
        for n, (col, a_, b2, of, ot) in enumerate(runs):
            k1 = int(np.rint(sp[n].imag))
            tr = int(track[col])
            bands.append(Band(
                k=k1, v_from=float(a_), v_to=float(b2), open_from=bool(of), open_to=bool(ot),
                max_growth_per_rev=float(np.expm1(TWO_PI * sp[n].real)), v_max_growth=float(vp[n]),
                max_re=float(sp[n].real), branch="chain", branch_index=tr + 1,
                mode=mode_of(pmode[n]), s_peak=complex(sp[n]),
                spots=tuple(float(x) for x in sp[n].imag * model.rho)))
            if not pcert[n]:
                failures[float(vp[n])] = (k1, f"the peak root s = {sp[n]:.6g} of the band "
                                          f"{a_:.6g}..{b2:.6g} km/h is not certified")
            curves.setdefault((k1, tr), []).append(
                (samp[n], np.expm1(TWO_PI * np.maximum(np.nan_to_num(sv[n].real), 0)), sv[n].imag))
    bands.sort(key=lambda b: (b.k, b.v_from, b.branch_index))
    return BandSearch(bands=bands, curves=curves, edges={},
                      unresolved=[(k, v, v) for v, (k, _) in failures.items()])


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
        # the root of each track's chain whose own spot number is k: cell (k, t)
        for t in range(m):
            if k < r.branch_roots.shape[1] and np.isfinite(r.branch_roots[0, k, t]):
                s = r.branch_roots[0, k, t]
                out["growth_per_rev"][i, t] = np.expm1(TWO_PI * s.real)
                out["spots"][i, t] = s.imag * r.rho
                out["modes"][i, t] = r.branch_modes[0, k, t]
                out["certified"][i, t] = r.branch_certified[0, k, t]
    return out
