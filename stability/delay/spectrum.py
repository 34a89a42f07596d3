"""Retarded or neutral: the quasi-polynomial's principal terms, chain asymptotes, root bounds.

Expanded, f(s) = sum_a p_a(s) e^(-lambda_a s) (a quasi-polynomial; for a matrix the
exponents lambda_a are sums of n delays).  With d the highest power of s in f, the
**difference operator** is the part of degree d,

    D(s) = sum_{deg p_a = d} lc(p_a) e^(-lambda_a s),

and (Bellman & Cooke 1963, ch. 12; Hale & Verduyn Lunel 1993, ch. 9):

* **retarded**: D is the single term with the smallest exponent: every chain of roots
  goes to Re s -> -infinity, so any right half-plane holds finitely many roots;
* **neutral**: D has that term and others: chains of roots approach the vertical lines
  Re s = c where D has zeros (the essential spectrum).  Commensurate exponents
  lambda_a = m_a h make D a polynomial in z = e^(-h s); each of its roots z_j gives the
  asymptote Re s = -ln|z_j| / h.  For rationally independent exponents the real parts of
  the zeros of D fill the set where no term of D outweighs the sum of the others
  (Avellar & Hale 1980), reported as intervals;
* **advanced**: the smallest exponent is missing from D: chains go to Re s -> +infinity
  (never stable).

A neutral system is exponentially stable only if c_D = sup Re(zeros of D) < 0 and no
root has Re s >= 0 (Hale & Verduyn Lunel 1993, Thm 9.3.6 ff.).  For the verdict the root
finder needs the region to hold every root with Re s >= 0: :attr:`Spectrum.root_bound`
is an R with no root in Re s >= 0, |s| > R (from |D| bounded below on Re s >= 0 and
the lower-degree terms bounded above).

For n = 1 the expansion is the input itself (exact).  For a matrix it is obtained by
discrete Fourier interpolation of det(sum_i A_i(s) z_i) in s and in the z_i
(:func:`expand`), which is exact up to rounding when the grid is small enough
(MAX_FFT_POINTS); a state-space system is retarded by construction.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np

from .problem import DelayProblem
from ..results import ResultMixin

__all__ = ["Spectrum", "analyse", "expand"]

MAX_FFT_POINTS = 300_000    # grid points of the matrix expansion (beyond: not expanded)
MAX_FFT_WORK = 3e8          # ... and grid points x n^3 (the determinants' cost; n = 10 keeps 300 000)
REL_ZERO = 1e-10            # a coefficient below this (relative to the largest term) is zero
COMMENSURATE_DEN = 64       # exponent ratios are tried as fractions with this denominator
COMMENSURATE_TOL = 1e-12    # ... and accepted within this
MAX_POLY_DEGREE = 2000      # commensurate D as a polynomial of at most this degree
AXIS_TOL = 1e-12            # an asymptote within this of Re s = 0 is on the axis


@dataclass(frozen=True)
class Spectrum(ResultMixin):
    """What the principal terms say about the root distribution.

    Attributes
    ----------
    kind : str
        "retarded", "neutral" or "advanced" ("unknown" if a large matrix could not be expanded).
    degree : int
        Highest power of s in f.
    exponent_span : float
        lambda_max - lambda_min of the expansion [time unit] (the roots' vertical density
        is about exponent_span / (2*pi) per unit of Im s).
    difference : list of (float, complex)
        D(s) as (exponent, coefficient) pairs.
    asymptotes : ndarray
        Re s of the essential spectrum's vertical lines, descending (neutral,
        commensurate); empty otherwise.
    essential_intervals : list of (float, float)
        Real parts of the zeros of D (intervals; degenerate ones for commensurate D).
    essential_sup : float or None
        c_D = sup Re(zeros of D) (None for retarded: -infinity).
    commensurate : bool
    root_bound : float or None
        No root with Re s >= 0 has |s| > root_bound (None: no bound proven).
    exact : bool
        The expansion is exact (scalar input) rather than interpolated.
    """

    kind: str
    degree: int
    exponent_span: float
    difference: list = field(default_factory=list)
    asymptotes: np.ndarray = field(default_factory=lambda: np.zeros(0))
    essential_intervals: list = field(default_factory=list)
    essential_sup: float | None = None
    commensurate: bool = True
    root_bound: float | None = None
    exact: bool = True

    def to_dict(self) -> dict:
        """The spectrum as a JSON-ready dict (exponents [time unit], Re s [1/time unit]).

        Returns
        -------
        dict
            kind, degree, exponent_span, asymptotes, essential_intervals, essential_sup,
            commensurate, root_bound and ``expansion_exact``.
        """
        return {"kind": self.kind, "degree": self.degree, "exponent_span": self.exponent_span,
                "asymptotes": [float(a) for a in self.asymptotes],
                "essential_intervals": [[float(a), float(b)] for a, b in self.essential_intervals],
                "essential_sup": self.essential_sup, "commensurate": self.commensurate,
                "root_bound": self.root_bound, "expansion_exact": self.exact}


def expand(problem: DelayProblem) -> tuple[np.ndarray, np.ndarray, bool] | None:
    """f as a quasi-polynomial: sum_a p_a(s) e^(-lambda_a s).

    Parameters
    ----------
    problem : DelayProblem
        The characteristic function (a matrix problem is expanded by discrete Fourier
        interpolation of its determinant).

    Returns
    -------
    tuple or None
        ``(exponents (q,) [time unit], coefficients (q, d + 1) ascending, exact)``,
        with ``exact`` False for an interpolated matrix expansion; None when the
        interpolation grid would exceed :data:`MAX_FFT_POINTS`.
    """
    if problem.n == 1:
        c = problem.coefs[:, 0, 0, :]
        return problem.delays.copy(), c.copy(), True
    n = problem.n
    tau = problem.delays
    zero = np.flatnonzero(tau == 0)
    pos = np.flatnonzero(tau > 0)
    k = pos.size
    Ds = problem.degree_bound()
    npts = (Ds + 1) * (n + 1) ** k
    if npts > MAX_FFT_POINTS or npts * n ** 3 > MAX_FFT_WORK:
        return None
    R = _radius(problem)
    ws = R * np.exp(2j * np.pi * np.arange(Ds + 1) / (Ds + 1))
    wz = np.exp(2j * np.pi * np.arange(n + 1) / (n + 1))
    grids = np.meshgrid(*([wz] * k), indexing="ij") if k else []
    Z = np.stack([g.ravel() for g in grids], 0) if k else np.zeros((0, 1))
    c = problem.coefs
    powers = ws[:, None] ** np.arange(c.shape[-1])                       # (S, d+1)
    A = np.einsum("iabk,Sk->iSab", c, powers)                            # (m, S, n, n)
    M = np.zeros((Ds + 1, Z.shape[1], n, n), complex)
    if zero.size:
        M += A[zero[0]][:, None]
    for j, i in enumerate(pos):
        M += A[i][:, None] * Z[j][None, :, None, None]
    F = np.linalg.det(M).reshape((Ds + 1,) + (n + 1,) * k)
    # F(s, z) = sum c[j, l] s^j z^l sampled at s = R w^j, z = w^l: the DFT gives c[j, l] R^j
    C = np.fft.fftn(F) / F.size
    scale = np.abs(C).max()
    C[np.abs(C) < REL_ZERO * scale] = 0
    C = C / R ** np.arange(Ds + 1).reshape((-1,) + (1,) * k)
    # collect monomials z^l by exponent sum(l_i tau_i); total degree in z <= n
    idx = np.argwhere(np.any(C != 0, axis=0)) if k else np.zeros((1, 0), int)
    exps, rows = [], []
    for li in idx:
        if li.sum() > n:
            continue
        lam = float(np.dot(li, tau[pos])) if k else 0.0
        row = C[(slice(None),) + tuple(li)] if k else C
        exps.append(lam)
        rows.append(row)
    exps = np.array(exps)
    rows = np.array(rows)
    order = np.argsort(exps)
    exps, rows = exps[order], rows[order]
    # merge equal exponents (commensurate delays)
    ue, inv = np.unique(np.round(exps, 12), return_inverse=True)
    merged = np.zeros((ue.size, rows.shape[1]), complex)
    np.add.at(merged, inv, rows)
    return ue, merged, False


def _radius(problem) -> float:
    """A radius where the leading powers of the entries dominate (for the interpolation)."""
    c = np.abs(problem.coefs)
    best = 1.0
    for entry in c.reshape(-1, c.shape[-1]):
        nz = np.flatnonzero(entry)
        if nz.size < 2:
            continue
        top = nz[-1]
        for kk in nz[:-1]:
            best = max(best, (entry[kk] / entry[top]) ** (1.0 / (top - kk)))
    return float(min(best, 1e6))


def analyse(problem: DelayProblem) -> Spectrum:
    """Kind, chain asymptotes, essential spectrum and the right half-plane root bound.

    Parameters
    ----------
    problem : DelayProblem
        The characteristic function.

    Returns
    -------
    Spectrum
        ``kind`` "retarded", "neutral", "advanced" or "unknown" (a matrix too large to
        expand that is not state-space); asymptotes and bounds in [1/time unit].
    """
    if problem.source == "state-space" and problem.n > 1:
        return _state_space(problem)
    ex = expand(problem)
    if ex is None:
        span = problem.n * float(problem.delays.max() - problem.delays.min())
        if problem.source == "state-space":
            return Spectrum("retarded", problem.n, span, exact=False)
        return Spectrum("unknown", problem.degree_bound(), span, exact=False)
    lam, C, exact = ex
    keep = np.any(C != 0, axis=1)
    lam, C = lam[keep], C[keep]
    if lam.size == 0:
        return Spectrum("unknown", 0, 0.0, exact=exact)
    lam = lam - lam.min()
    nzdeg = np.array([np.flatnonzero(r)[-1] for r in C])
    d = int(nzdeg.max())
    span = float(lam.max())
    top = nzdeg == d
    diff = [(float(lam[i]), complex(C[i, d])) for i in np.flatnonzero(top)]
    dexps = np.array([e for e, _ in diff])
    if lam.size == 1:
        kind = "retarded"
    elif dexps.min() > 0:
        kind = "advanced"
    elif dexps.size == 1:
        kind = "retarded"
    else:
        kind = "neutral"
    asym = np.zeros(0)
    intervals = []
    sup = None
    commensurate = True
    mD = None
    if kind == "neutral":
        asym, intervals, sup, commensurate, mD = _essential(diff)
    elif kind == "retarded":
        mD = abs(diff[0][1])
    bound = None
    if kind == "retarded" or (kind == "neutral" and sup is not None and sup < -AXIS_TOL
                              and mD is not None and mD > 0):
        bound = _root_bound(C, nzdeg, d, mD, exact)
    return Spectrum(kind, d, span, diff, asym, intervals, sup, commensurate, bound, exact)


def _state_space(problem) -> Spectrum:
    """det(s I - A0 - sum_i A_i e^(-tau_i s)): retarded by construction, no expansion needed.

    Every root s is an eigenvalue of A0 + sum_i A_i e^(-tau_i s), and |e^(-tau_i s)| <= 1
    for Re s >= 0, so a root with Re s >= 0 has |s| <= ||A0||_2 + sum_i ||A_i||_2 (any
    induced norm bounds the spectral radius): the root bound, with a relative margin of
    1e-9 for the norms' rounding.
    """
    n = problem.n
    c = problem.coefs
    span = n * float(problem.delays.max() - problem.delays.min())
    bound = sum(float(np.linalg.norm(c[i, :, :, 0], 2)) for i in range(c.shape[0]))
    return Spectrum("retarded", n, span, [(0.0, 1.0 + 0j)], root_bound=bound * (1 + 1e-9),
                    exact=False)


def _commensurate_base(e):
    pos = e[e > 0]
    if pos.size == 0:
        return None
    emax = pos.max()
    den = 1
    for x in pos:
        fr = Fraction(x / emax).limit_denominator(COMMENSURATE_DEN)
        if abs(float(fr) - x / emax) > COMMENSURATE_TOL:
            return None
        den = den * fr.denominator // math.gcd(den, fr.denominator)
    # h = emax / L with L the least common multiple of the numerators' scale
    h = emax / den
    m = np.rint(e / h).astype(int)
    g = 0
    for v in m:
        g = math.gcd(g, int(v))
    return h * g, m // g


def _essential(diff):
    """Asymptotes (commensurate) or intervals of Re(zeros of D); sup; min |D| on Re s >= 0."""
    e = np.array([x for x, _ in diff])
    a = np.array([y for _, y in diff])
    base = _commensurate_base(e)
    if base is not None and base[1].max() <= MAX_POLY_DEGREE:
        h, m = base
        poly = np.zeros(m.max() + 1, complex)
        for mi, ai in zip(m, a):
            poly[mi] += ai
        z = np.polynomial.polynomial.polyroots(poly) if poly.size > 1 else np.zeros(0)
        z = z[np.abs(z) > 0]
        re = np.sort(-np.log(np.abs(z)) / h)[::-1] + 0.0      # + 0.0: no "-0" asymptote
        distinct = []
        for r in re:
            if not distinct or abs(r - distinct[-1]) > 1e-9 * (1 + abs(r)):
                distinct.append(float(r))
        asym = np.array(distinct)
        sup = float(asym.max()) if asym.size else None
        if sup is not None and abs(sup) < AXIS_TOL:
            sup = 0.0
        th = np.exp(2j * np.pi * np.arange(8192) / 8192)
        mD = float(np.min(np.abs(np.polynomial.polynomial.polyval(th, poly)))) * 0.9
        # the minimum over the closed unit disc is on the circle when D has no zero inside
        return asym, [(r, r) for r in asym], sup, True, mD
    # rationally independent exponents: sigma with max term <= sum of the others
    t = np.abs(a)
    pos = e[e > 0]
    X = 10.0 * (1 + np.max(np.abs(np.log(t / t.max()))) + math.log(t.size)) / pos.min()
    sig = np.linspace(-X, X, 20001)
    logT = np.log(t)[:, None] - e[:, None] * sig[None, :]
    T = np.exp(logT - logT.max(axis=0))          # scaled per sigma: no overflow
    inside = 2 * T.max(axis=0) <= T.sum(axis=0)

    def is_in(x):
        """True where sigma = ``x`` lies in the essential set: no term of D outweighs the others.

        Parameters
        ----------
        x : float
            Re s [1/time unit].

        Returns
        -------
        bool
        """
        lt = np.log(t) - e * x
        tt = np.exp(lt - lt.max())
        return 2 * tt.max() <= tt.sum()

    def edge(lo, hi):               # bisection between a point outside and one inside
        """Bisect (60 halvings) for the edge of the essential set between ``lo`` and ``hi``.

        Parameters
        ----------
        lo, hi : float
            A bracket of Re s [1/time unit] with one end inside the set and one outside.

        Returns
        -------
        float
            The inside end of the final bracket [1/time unit].
        """
        inside_lo = is_in(lo)
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            if is_in(mid) == inside_lo:
                lo = mid
            else:
                hi = mid
        return hi if not inside_lo else lo     # the inside end of the final bracket
    intervals = []
    if inside.any():
        edges = np.flatnonzero(np.diff(inside.astype(int)))
        starts = [sig[0]] if inside[0] else []
        ends = []
        for j in edges:
            (ends if inside[j] else starts).append(edge(sig[j], sig[j + 1]))
        if inside[-1]:
            ends.append(sig[-1])
        intervals = [(float(lo), float(hi)) for lo, hi in zip(starts, ends)]
    sup = max(hi for _, hi in intervals) if intervals else None
    mD = float(t[e == 0].sum() - t[e > 0].sum())
    return np.zeros(0), intervals, sup, False, (mD if mD > 0 else None)


def _root_bound(C, nzdeg, d, mD, exact) -> float:
    """R with |f(s)| > 0 for Re s >= 0, |s| > R: mD r^d > sum_(k<d) (sum_a |c_ak|) r^k."""
    if d == 0:
        return 0.0
    low = np.abs(C[:, :d]).sum(axis=0)
    if not exact:
        low = low + 1e-9 * np.abs(C).max()        # interpolation noise allowance
    Q = np.concatenate([-low, [mD]])
    r = np.polynomial.polynomial.polyroots(Q)
    rr = r[np.abs(r.imag) <= 1e-9 * (1 + np.abs(r))].real
    rr = rr[rr > 0]
    return float(rr.max() * (1 + 1e-9)) if rr.size else 0.0
