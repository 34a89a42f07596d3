"""Proofs that a disc around a computed root holds exactly one root.

A root s0 is **certified** when a disc |s - s0| <= rho with rho < |Re s0| is
shown to contain exactly one zero of the characteristic function; then the sign
of Re s is settled.  With k the root's spot number and t = s - j*k (the shift by
j*k is exact for integer k and keeps the exponential accurate at large Im s),
the functions used are the entire quasi-polynomials

    H(s) = D(s)*(e^(2*pi*t) - 1) - P(s)*Q(s)        (double precision)
    F(s) = D(s) - e^(-2*pi*t)*N(s),  N = D + P*Q     (mpmath)

with the zeros of det A (det A = e^(-2*pi*j*k)... F = -e^(-2*pi*t)*H); P = F_patch^2
is the contact patch's filter (1 without one).  H's two terms are both of the size of
the wear term |D*w|, w = mu - 1, and so are their rounding errors: the sign of Re s
is certified relative to |w|, not to 1, which is what a real wear rate needs
(|w| ~ 1e-13, Re s ~ 1e-13).

The tests are the certificate layer's (:mod:`stability.certificate`); this module is
the wear loop's implementation of its evaluator protocol, structured for speed:

* :func:`rouche_data` / :func:`rouche_double` (vectorised, double precision): H(s0),
  H'(s0), their rounding bounds (the layer's model, :mod:`stability.certificate.rounding`)
  and a bound M2 of |H''| on the disc (Taylor majorants of D and Q,
  :func:`stability.certificate.rouche.derivative_majorants`) for the layer's Rouche test
  :func:`stability.certificate.rouche.rouche_disc`;
* :class:`WearLoopMp` (F and F' of one row in mpmath, point or interval context) for the
  layer's polish and Krawczyk proof (:func:`polish_mp`, :func:`krawczyk_mp`:
  :mod:`stability.certificate.mpproof`).  Used where double precision cannot decide
  (|Re s| too small against |w|) or on request.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .certificate import mpproof
from .certificate.evaluator import Values
from .certificate.rouche import derivative_majorants, rouche_disc, taylor_coefficients
from .certificate.rounding import U, horner_bound, horner_majorant, rounding_bound
from .characteristic import TWO_PI, expm1_complex
from .polynomials import polyder, polyval

if TYPE_CHECKING:
    import mpmath

    from .characteristic import WearLoopBatch

__all__ = ["PATCH_GROWTH", "rouche_double", "rouche_data", "WearLoopMp", "polish_mp", "krawczyk_mp",
           "ReturnDifference"]


PATCH_GROWTH = 1.0          # roundings of F(s)^2 (closed forms, series) in the layer's model


def _taylor_bounds(coefs, s0, rho, count):
    """Bounds of |p^(j)(s)| on |s - s0| <= rho, j < count (the layer's Taylor majorants)."""
    return derivative_majorants(taylor_coefficients(coefs, s0), rho, count)


def rouche_double(sysm: WearLoopBatch, rows: np.ndarray, s0: np.ndarray, k: np.ndarray,
                  rho: np.ndarray, t: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Vectorised Rouche test: does the disc |s - s0| <= rho hold exactly one zero?

    The layer's test :func:`stability.certificate.rouche.rouche_disc` on
    :func:`rouche_data`.

    Parameters
    ----------
    sysm : WearLoopBatch
        The batch.
    rows : np.ndarray of int
        The batch row of each root.
    s0 : np.ndarray complex
        The roots, normalised s [1/rad].
    k : np.ndarray of int
        Spot number of the exact shift t = s - j*k [-].
    rho : np.ndarray
        Disc radii [1/rad] (must be < |Re s0| for a sign certificate).
    t : np.ndarray complex, optional
        s0 - j*k [1/rad] to full relative precision (default: formed from s0).

    Returns
    -------
    certified : np.ndarray of bool
        The disc provably holds exactly one zero.
    abs_H : np.ndarray
        |H(s0)| [units of det M: N/m tyre, (N/m)^3 quarter car].
    """
    H0, H1, e0, e1, M2 = rouche_data(sysm, rows, s0, k, rho, t)
    return rouche_disc(H0, H1, e0, e1, M2, rho), np.abs(H0)


def rouche_data(sysm: WearLoopBatch, rows: np.ndarray, s0: np.ndarray, k: np.ndarray,
                rho: np.ndarray, t: np.ndarray | None = None) -> tuple:
    """The data of the layer's Rouche disc test for H on the discs |s - s0| <= rho.

    The function is H(s) = D(s)*expm1(2*pi*(s - j*k)) - P(s)*Q(s) (P = F^2 of the
    contact patch, 1 without one), entire, with the zeros of det A:
    det A = -e^(-2*pi*(s - j*k))*H(s) for integer k.  At a wear-chain root both terms
    are of the size |D|*|w| of the wear term w = P*Q/D and so are their rounding
    errors, so a root whose Re s is small against 1 but not against |w| (a real wear
    rate: |w| ~ 1e-13, Re s ~ 1e-13) is certified in double precision.  The disc is
    taken in t = s - j*k (``t``, exact, where s itself rounds Im t away); the rounding
    of s = j*k + t in the polynomial and filter evaluations is bounded as a term of
    its own.

    Parameters
    ----------
    sysm : WearLoopBatch
        The batch.
    rows : np.ndarray of int
        The batch row of each root.
    s0 : np.ndarray complex
        The roots, normalised s [1/rad].
    k : np.ndarray of int
        Spot number of the exact shift t = s - j*k [-].
    rho : np.ndarray
        Disc radii [1/rad] (must be < |Re s0| for a sign certificate).
    t : np.ndarray complex, optional
        s0 - j*k [1/rad] to full relative precision (default: formed from s0).

    Returns
    -------
    H0, H1 : np.ndarray complex
        H(s0) and H'(s0) [units of det M: N/m tyre, (N/m)^3 quarter car; per 1/rad].
    e0, e1 : np.ndarray
        Bounds of their rounding errors (the layer's model) [same units].
    M2 : np.ndarray
        Bound of |H''| on the disc [units of det M per (1/rad)^2].
    """
    s0 = np.asarray(s0, dtype=complex)
    t = s0 - 1j * np.asarray(k, dtype=float) if t is None else np.asarray(t, dtype=complex)
    Dc, Qc = sysm.D[rows], sysm.Q[rows]
    dDc, dQc = polyder(Dc), polyder(Qc)
    D0, dD0 = polyval(Dc, s0), polyval(dDc, s0)
    Q0, dQ0 = polyval(Qc, s0), polyval(dQc, s0)
    ds = U * np.abs(s0)                          # rounding of s0 = j*k + t
    TD = _taylor_bounds(Dc, s0, rho + ds, 3)
    TQ = _taylor_bounds(Qc, s0, rho + ds, 3)
    deg = Dc.shape[-1]
    X = expm1_complex(TWO_PI * t)                # e^(2*pi*t) - 1, to its own relative rounding
    aX, aE = np.abs(X), np.abs(1.0 + X)
    at = TWO_PI * np.abs(t)
    aD, adD, aQ, adQ = (horner_majorant(c, s0) for c in (Dc, dDc, Qc, dQc))
    if sysm.has_patch:
        phi = sysm.phi[rows]
        P0, dP0 = sysm.filter2(s0, rows)
        c2 = np.cosh(phi * (np.abs(t.real) + rho + ds)) ** 2
        Pb = [c2, 2 * phi * c2, 4 * phi ** 2 * c2]
        # |F| is a mean of exponentials of modulus <= cosh(phi*Re s): F's rounding is absolute,
        # of that size (relative to F only away from its notches)
        eP = rounding_bound((1 + phi * np.abs(s0)) * (np.abs(P0) + np.sqrt(np.abs(P0) * c2)), PATCH_GROWTH)
        edP = rounding_bound((1 + phi * np.abs(s0)) * (np.abs(dP0) + 2 * phi * c2), PATCH_GROWTH)
    else:
        P0, dP0 = 1.0, 0.0
        Pb = [1.0, 0.0, 0.0]
        eP = edP = 0.0
    aP, adP = np.abs(P0), np.abs(dP0)
    H0 = D0 * X - P0 * Q0
    H1 = dD0 * X + TWO_PI * D0 * (1.0 + X) - (dP0 * Q0 + P0 * dQ0)
    grow = deg + 4
    # rounding of the evaluation at s0, plus the change of D, P, Q over |ds| (X is formed from t;
    # ds = U*|s0| is one rounding of s0, so its term is rounding_bound(|s0| * derivative))
    e0 = (rounding_bound(aD * (aX + at * aE) + aP * aQ, grow) + eP * aQ
          + rounding_bound(np.abs(s0) * (adD * aX + (adP + ds * Pb[2]) * aQ + (aP + ds * Pb[1]) * adQ)))
    e_rho = np.expm1(TWO_PI * (rho + ds))
    Xmax = aX + aE * e_rho                       # |e^(2 pi t) - 1| on the disc
    Emax = aE * (1.0 + e_rho)                    # |e^(2 pi t)| on the disc
    PQ2 = Pb[2] * TQ[0] + 2 * Pb[1] * TQ[1] + Pb[0] * TQ[2]
    M2 = TD[2] * Xmax + 2 * TWO_PI * TD[1] * Emax + TWO_PI ** 2 * TD[0] * Emax + PQ2
    e1 = (rounding_bound(adD * (aX + at * aE) + TWO_PI * aD * aE * (1 + at) + adP * aQ + aP * adQ, grow)
          + (edP * aQ + eP * adQ) + rounding_bound(np.abs(s0) * M2))
    return H0, H1, e0, e1, M2


class WearLoopMp:
    """F, F' for one batch row in mpmath (point or interval context): the layer's mp function."""

    def __init__(self, sysm, row, k, ctx):
        Dc = sysm.D[row]
        Qc = sysm.Q[row]
        self.ctx = ctx
        m = ctx.mpf
        # coefficients from the double-precision model, exactly; N = D + Q
        self.D = [m(float(x)) for x in Dc]
        self.N = [m(float(d)) + m(float(q)) for d, q in zip(Dc, Qc)]
        self.dD = [i * self.D[i] for i in range(1, len(self.D))]
        self.dN = [i * self.N[i] for i in range(1, len(self.N))]
        self.jk = ctx.mpc(0, k)
        # with a contact patch N = D + F^2*Q (docs/theory/patch.rst), F through exp only (the
        # interval context has exp, not sinh/cosh)
        self.phi = m(float(sysm.phi[row])) if sysm.has_patch else None
        self.pressure = sysm.pressure
        if self.phi is not None:
            self.Q = [m(float(q)) for q in Qc]
            self.dQ = [i * self.Q[i] for i in range(1, len(self.Q))]

    def _filter(self, s):
        """F(s) and F'(s) of the patch, from exp (valid in point and interval arithmetic)."""
        z = self.phi * s
        ez, emz = self.ctx.exp(z), self.ctx.exp(-z)
        sh, ch = (ez - emz) / 2, (ez + emz) / 2
        if self.pressure == "uniform":
            return sh / z, self.phi * (z * ch - sh) / z ** 2
        F = 3 * (z * ch - sh) / z ** 3
        return F, self.phi * 3 * (sh / z ** 2 - 3 * (z * ch - sh) / z ** 4)

    def _N(self, s):
        """N(s) and N'(s)."""
        if self.phi is None:
            return self._horner(self.N, s), self._horner(self.dN, s)
        F, dF = self._filter(s)
        Q, dQ = self._horner(self.Q, s), self._horner(self.dQ, s)
        D, dD = self._horner(self.D, s), self._horner(self.dD, s)
        return D + F * F * Q, dD + F * F * dQ + 2 * F * dF * Q

    @staticmethod
    def _horner(c, s):
        if not c:                      # the derivative of a constant (a constant K): zero
            return s * 0
        out = c[-1] * 1
        for x in reversed(c[:-1]):
            out = out * s + x
        return out

    def F(self, s):
        """F(s) = D(s) - e^(-2*pi*(s - j*k))*N(s) in the context's arithmetic.

        Parameters
        ----------
        s : mpc or interval mpc
            Normalised Laplace variable [1/rad].

        Returns
        -------
        mpc or interval mpc
            F(s) [units of det M].
        """
        E = self.ctx.exp(-2 * self.ctx.pi * (s - self.jk))
        return self._horner(self.D, s) - E * self._N(s)[0]

    def scale(self, s):
        """|D(s)| + |e^(-2*pi*(s - j*k))*N(s)|, the size of F's two terms.

        Parameters
        ----------
        s : mpc
            Normalised Laplace variable [1/rad].

        Returns
        -------
        mpf
            The scale [units of det M].
        """
        E = self.ctx.exp(-2 * self.ctx.pi * (s - self.jk))
        return abs(self._horner(self.D, s)) + abs(E * self._N(s)[0])

    def dF(self, s):
        """dF/ds in the context's arithmetic.

        Parameters
        ----------
        s : mpc or interval mpc
            Normalised Laplace variable [1/rad].

        Returns
        -------
        mpc or interval mpc
            F'(s) [units of det M per 1/rad].
        """
        E = self.ctx.exp(-2 * self.ctx.pi * (s - self.jk))
        N, dN = self._N(s)
        return self._horner(self.dD, s) - E * (dN - 2 * self.ctx.pi * N)


def _maker(sysm, row, k):
    """``make(ctx)`` of the layer's mpmath proofs for one batch row."""
    return lambda ctx: WearLoopMp(sysm, row, k, ctx)


def polish_mp(sysm: WearLoopBatch, row: int, s0: complex, k: int, dps: int) -> tuple:
    """Polish one root with Newton's method at ``dps`` digits (:func:`stability.certificate.polish`).

    Parameters
    ----------
    sysm : WearLoopBatch
        The batch.
    row : int
        Batch row of the root.
    s0 : complex
        Start, normalised s [1/rad].
    k : int
        Spot number for the exact shift of the exponential [-].
    dps : int
        mpmath decimal digits.

    Returns
    -------
    root : mpmath.mpc
        The polished root [1/rad].
    residual : float
        |F(root)| relative to the size of F's two terms [-].

    Raises
    ------
    ConvergenceError
        If the relative residual is not below 10^(-dps/2).
    """
    return mpproof.polish(_maker(sysm, row, k), s0, dps)


def krawczyk_mp(sysm: WearLoopBatch, row: int, z: mpmath.mpc, k: int, dps: int) -> tuple[bool, float]:
    """Prove a unique root in a box around ``z`` (:func:`stability.certificate.krawczyk`).

    The box half-width starts at |Re z|/2 and shrinks (down to |Re z|/1e6)
    until the Krawczyk test succeeds.

    Parameters
    ----------
    sysm : WearLoopBatch
        The batch.
    row : int
        Batch row of the root.
    z : mpmath.mpc
        The polished root [1/rad] (from :func:`polish_mp`).
    k : int
        Spot number for the exact shift of the exponential [-].
    dps : int
        mpmath decimal digits of the interval arithmetic.

    Returns
    -------
    certified : bool
        A unique zero lies in a disc of radius < |Re z| around ``z``: its sign is proven.
    radius : float
        Radius of that disc [1/rad] (0 when not certified).
    """
    return mpproof.krawczyk(_maker(sysm, row, k), z, dps)


class ReturnDifference:
    """g(s) = 1 - e^(-2*pi*s)*mu(s) of every batch row, in the layer's evaluator protocol.

    The argument-principle counts of the wear loop count the zeros of g
    (det A = -det M * g, :theory:`wear-loop`); :class:`stability.certificate.Resolver` on
    this gives them their rounding bounds and mpmath fallback.  The rounding model is
    the layer's (:mod:`stability.certificate.rounding`): with w = P*Q/D the wear term,

        |fl(g) - g| <= ROUND * (1 + |e^(-2*pi*s)| * |1 + w| * (4 + 2*pi*|s|))
                       + |e^(-2*pi*s)| * (ROUND * (deg + 2) * |P| * (|Q|~ + |Q/D| |D|~) / |D|
                                          + ROUND * PATCH_GROWTH * |w|)

    (|p|~ the Horner majorant sum |c_i| |s|^i; 2*pi*|s| from the rounding of the
    exponential's argument).

    Parameters
    ----------
    sysm : WearLoopBatch
        The batch.
    """

    def __init__(self, sysm: WearLoopBatch):
        self.sysm = sysm

    def _double(self, s, rows):
        sysm = self.sysm
        Dc, Qc = sysm.D[rows], sysm.Q[rows]
        D, dD, aD = horner_bound(Dc, s)
        Q, dQ, aQ = horner_bound(Qc, s)
        P, dP = sysm.filter2(s, rows)
        E = np.exp(-TWO_PI * s)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            q = Q / D
            w = P * q
            dw = P * (dQ - q * dD) / D + dP * q
            mu = 1.0 + w
            g = 1.0 - E * mu
            dg = E * (TWO_PI * mu - dw)
            aE = np.abs(E)
            err_w = rounding_bound(np.abs(P) * (aQ + np.abs(q) * aD) / np.abs(D), Dc.shape[-1] + 2)
            if sysm.has_patch:
                err_w = err_w + rounding_bound(np.abs(w), PATCH_GROWTH)
            err = rounding_bound(1.0 + aE * np.abs(mu) * (4.0 + TWO_PI * np.abs(s))) + aE * err_w
        return g, dg, err

    def values(self, s: np.ndarray, rows: np.ndarray) -> Values:
        """log|g|, arg g, g'/g and the relative rounding bound (double precision).

        Parameters
        ----------
        s : np.ndarray complex (N,)
            Normalised Laplace variable [1/rad].
        rows : np.ndarray int (N,)
            Batch row of each point.

        Returns
        -------
        Values
            With relerr = inf where g is not finite (a zero of det M on the contour).
        """
        s = np.asarray(s, complex)
        g, dg, err = self._double(s, np.asarray(rows))
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            ag = np.abs(g)
            relerr = np.where(np.isfinite(g) & np.isfinite(err), err / ag, np.inf)
            return Values(np.log(ag), np.angle(g), dg / g, np.nan_to_num(relerr, nan=np.inf))

    def values_mp(self, s: np.ndarray, rows: np.ndarray, dps: int) -> Values:
        """The same from :class:`WearLoopMp` at ``dps`` digits (g = F/D).

        The rounding bound is the double-precision one scaled by 10^-dps / U.

        Parameters
        ----------
        s : np.ndarray complex (N,)
            Normalised Laplace variable [1/rad].
        rows : np.ndarray int (N,)
            Batch row of each point.
        dps : int
            mpmath decimal digits [-].

        Returns
        -------
        Values
        """
        import mpmath
        s = np.asarray(s, complex)
        rows = np.asarray(rows)
        _, _, err = self._double(s, rows)
        out = Values(np.full(s.size, np.inf), np.zeros(s.size), np.full(s.size, np.inf + 0j),
                     np.full(s.size, np.inf))
        scale = 10.0 ** (-dps) / U
        with mpmath.workdps(dps):
            funs = {}
            for j, (z, b) in enumerate(zip(s, rows)):
                f = funs.get(b)
                if f is None:
                    f = funs[b] = WearLoopMp(self.sysm, int(b), 0, mpmath.mp)
                zm = mpmath.mpc(z)
                D = f._horner(f.D, zm)
                if D == 0:
                    continue
                F = f.F(zm)
                if F == 0:
                    out.logabs[j], out.dlog[j] = -np.inf, np.inf
                    continue
                g = F / D
                ag = abs(g)
                out.logabs[j] = float(mpmath.log(ag))
                out.phase[j] = float(mpmath.arg(g))
                out.dlog[j] = complex(f.dF(zm) / F - f._horner(f.dD, zm) / D)
                out.relerr[j] = float(err[j] * scale / ag) if np.isfinite(err[j]) else np.inf
        return out
