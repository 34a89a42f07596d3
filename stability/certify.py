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

Two tests:

* :func:`rouche_double` (vectorised, double precision).  Rouche's theorem with
  the linear Taylor polynomial: if |H(s0)| + e0 + rho^2*M2/2 < rho*(|H'(s0)| - e1),
  where M2 bounds |H''| on the disc (a Taylor series bound from the exact
  derivatives at s0) and e0, e1 bound the rounding errors of the evaluation
  (a priori bounds with a safety factor of 64), then H has exactly one zero in
  the disc.
* :func:`krawczyk_mp` (mpmath interval arithmetic ``mpmath.iv``).  The root is
  polished with ``mpmath.findroot`` at ``dps`` digits, and the Krawczyk operator
  K(X) = z - y*F(z) + (1 - y*F'(X))*(X - z), y = 1/F'(z), is evaluated over a
  complex box X; K(X) strictly inside X proves a unique zero in X.  Used where
  double precision cannot decide (|Re s| too small against |w|) or on request.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .errors import ConvergenceError
from .characteristic import TWO_PI, expm1_complex
from .polynomials import polyder, polyval

if TYPE_CHECKING:
    import mpmath

    from .characteristic import DelaySystem

U = np.finfo(float).eps / 2   # unit roundoff of double precision
SAFETY = 64.0                 # factor on the a-priori rounding-error bounds of the Rouche test
MP_MAXSTEPS = 50              # Newton steps of mpmath.findroot (quadratic: a handful suffice)
KRAWCZYK_SHRINKS = (2, 10, 100, 10 ** 4, 10 ** 6)   # box half-width |Re z|/shrink, tried in order
KRAWCZYK_GUARD = 6            # |Re z| below 10^(-dps + this) is too close to 0 to prove a sign


def _taylor_bounds(coefs, s0, rho, count):
    """Bounds of |p^(j)(s)| on |s - s0| <= rho, j < count, from the exact Taylor series at s0.

    sum_i |p^(j + i)(s0)|*rho^i/i!, the derivatives at s0 formed once."""
    vals = []
    c = coefs
    while True:
        vals.append(np.abs(polyval(c, s0)))
        if c.shape[-1] == 1:
            break
        c = polyder(c)
    n = len(vals)
    out = []
    for j in range(count):
        total = np.zeros(np.shape(s0))
        for i in range(n - j):
            total = total + vals[j + i] * rho ** i / math.factorial(i)
        out.append(total)
    return out


def _abs_eval(coefs, s0):
    """sum |c_i| |s0|^i: the scale that bounds rounding in Horner's rule."""
    return polyval(np.abs(coefs), np.abs(s0))


def rouche_double(sysm: DelaySystem, rows: np.ndarray, s0: np.ndarray, k: np.ndarray,
                  rho: np.ndarray, t: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Vectorised Rouche test: does the disc |s - s0| <= rho hold exactly one zero?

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
    sysm : DelaySystem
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
    aD, adD, aQ, adQ = (_abs_eval(c, s0) for c in (Dc, dDc, Qc, dQc))
    if sysm.has_patch:
        phi = sysm.phi[rows]
        P0, dP0 = sysm.filter2(s0, rows)
        c2 = np.cosh(phi * (np.abs(t.real) + rho + ds)) ** 2
        Pb = [c2, 2 * phi * c2, 4 * phi ** 2 * c2]
        # |F| is a mean of exponentials of modulus <= cosh(phi*Re s): F's rounding is absolute,
        # of that size (relative to F only away from its notches)
        eP = PATCH_ROUNDING * (1 + phi * np.abs(s0)) * (np.abs(P0) + np.sqrt(np.abs(P0) * c2))
        edP = PATCH_ROUNDING * (1 + phi * np.abs(s0)) * (np.abs(dP0) + 2 * phi * c2)
    else:
        P0, dP0 = 1.0, 0.0
        Pb = [1.0, 0.0, 0.0]
        eP = edP = 0.0
    aP, adP = np.abs(P0), np.abs(dP0)
    H0 = D0 * X - P0 * Q0
    H1 = dD0 * X + TWO_PI * D0 * (1.0 + X) - (dP0 * Q0 + P0 * dQ0)
    grow = SAFETY * U * (deg + 4)
    # rounding of the evaluation at s0, plus the change of D, P, Q over |ds| (X is formed from t)
    e0 = (grow * (aD * (aX + at * aE) + aP * aQ) + U * eP * aQ
          + SAFETY * ds * (adD * aX + (adP + ds * Pb[2]) * aQ + (aP + ds * Pb[1]) * adQ))
    e_rho = np.expm1(TWO_PI * (rho + ds))
    Xmax = aX + aE * e_rho                       # |e^(2 pi t) - 1| on the disc
    Emax = aE * (1.0 + e_rho)                    # |e^(2 pi t)| on the disc
    PQ2 = Pb[2] * TQ[0] + 2 * Pb[1] * TQ[1] + Pb[0] * TQ[2]
    M2 = TD[2] * Xmax + 2 * TWO_PI * TD[1] * Emax + TWO_PI ** 2 * TD[0] * Emax + PQ2
    e1 = (grow * (adD * (aX + at * aE) + TWO_PI * aD * aE * (1 + at) + adP * aQ + aP * adQ)
          + U * (edP * aQ + eP * adQ) + SAFETY * ds * M2)
    ok = (np.abs(H0) + e0 + 0.5 * rho ** 2 * M2 < rho * (np.abs(H1) - e1)) & (rho > 0)
    return ok, np.abs(H0)


PATCH_ROUNDING = 64.0       # rounding of F(s)^2 in units of U (closed forms, series)


class _MpFunction:
    """F, F' for one batch row in mpmath (point or interval context)."""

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


def polish_mp(sysm: DelaySystem, row: int, s0: complex, k: int, dps: int) -> tuple:
    """Polish one root with ``mpmath.findroot`` (Newton) at ``dps`` digits.

    Parameters
    ----------
    sysm : DelaySystem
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
    import mpmath            # imported where precision decides, not with the package
    with mpmath.workdps(dps):
        f = _MpFunction(sysm, row, k, mpmath.mp)
        z = mpmath.findroot(f.F, mpmath.mpc(s0), df=f.dF, solver="newton",
                            tol=mpmath.mpf(10) ** (-2 * dps), maxsteps=MP_MAXSTEPS, verify=False)
        E = mpmath.exp(-2 * mpmath.pi * (z - f.jk))
        scale = abs(f._horner(f.D, z)) + abs(E * f._N(z)[0])
        rel = abs(f.F(z)) / scale
        if rel > mpmath.mpf(10) ** (-dps // 2):
            raise ConvergenceError(f"mpmath.findroot did not converge near {s0} "
                                  f"(relative residual {mpmath.nstr(rel, 3)})")
        return z, float(rel)


def krawczyk_mp(sysm: DelaySystem, row: int, z: mpmath.mpc, k: int, dps: int) -> tuple[bool, float]:
    """Prove a unique root in a box around ``z`` (interval Krawczyk test).

    The box half-width starts at |Re z|/2 and shrinks (down to |Re z|/1e6)
    until the Krawczyk test succeeds.

    Parameters
    ----------
    sysm : DelaySystem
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
    import mpmath
    iv = mpmath.iv
    with mpmath.workdps(dps):
        re = abs(mpmath.mpf(z.real))
        if re == 0 or re < mpmath.mpf(10) ** (-dps + KRAWCZYK_GUARD):
            return False, 0.0
        fp = _MpFunction(sysm, row, k, mpmath.mp)
        y = 1 / fp.dF(z)
        old = iv.dps
        iv.dps = dps
        try:
            fi = _MpFunction(sysm, row, k, iv)
            zc = iv.mpc(iv.mpf(z.real), iv.mpf(z.imag))
            yi = iv.mpc(iv.mpf(y.real), iv.mpf(y.imag))
            Fz = fi.F(zc)
            for shrink in KRAWCZYK_SHRINKS:
                r = re / shrink
                X = iv.mpc(iv.mpf([z.real - r, z.real + r]), iv.mpf([z.imag - r, z.imag + r]))
                K = zc - yi * Fz + (1 - yi * fi.dF(X)) * (X - zc)
                if (K.real.a > X.real.a and K.real.b < X.real.b
                        and K.imag.a > X.imag.a and K.imag.b < X.imag.b):
                    # the box lies inside the disc of radius r*sqrt(2) < |Re z|
                    return True, float(r * mpmath.sqrt(2))
            return False, 0.0
        finally:
            iv.dps = old
