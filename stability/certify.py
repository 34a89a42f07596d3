"""Proofs that a disc around a computed root holds exactly one root.

A root s0 is **certified** when a disc |s - s0| <= rho with rho < |Re s0| is
shown to contain exactly one zero of the characteristic function; then the sign
of Re s is settled.  The function used is the entire quasi-polynomial

    F(s) = D(s) - e^(-2*pi*(s - j*k)) * N(s)      (= -e^(2*pi*j*k)... * det A)

with k the root's spot number (the shift by j*k is exact for integer k and
keeps the exponential accurate at large Im s).

Two tests:

* :func:`rouche_double` (vectorised, double precision).  Rouche's theorem with
  the linear Taylor polynomial: if |F(s0)| + e0 + rho^2*M2/2 < rho*(|F'(s0)| - e1),
  where M2 bounds |F''| on the disc (a Taylor series bound from the exact
  derivatives at s0) and e0, e1 bound the rounding errors of the evaluation
  (a priori bounds with a safety factor of 64), then F has exactly one zero in
  the disc.
* :func:`krawczyk_mp` (mpmath interval arithmetic ``mpmath.iv``).  The root is
  polished with ``mpmath.findroot`` at ``dps`` digits, and the Krawczyk operator
  K(X) = z - y*F(z) + (1 - y*F'(X))*(X - z), y = 1/F'(z), is evaluated over a
  complex box X; K(X) strictly inside X proves a unique zero in X.  Used where
  double precision cannot decide (|Re s| too small) or on request.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .errors import ConvergenceError
from .characteristic import TWO_PI
from .polynomials import polyder, polyval

if TYPE_CHECKING:
    import mpmath

    from .characteristic import DelaySystem

U = np.finfo(float).eps / 2   # unit roundoff of double precision
SAFETY = 64.0                 # factor on the a-priori rounding-error bounds of the Rouche test
MP_MAXSTEPS = 50              # Newton steps of mpmath.findroot (quadratic: a handful suffice)
KRAWCZYK_SHRINKS = (2, 10, 100, 10 ** 4, 10 ** 6)   # box half-width |Re z|/shrink, tried in order
KRAWCZYK_GUARD = 6            # |Re z| below 10^(-dps + this) is too close to 0 to prove a sign


def _taylor_bound(coefs, s0, rho, start):
    """Bound of |p^(start)(s)| on |s - s0| <= rho from the exact Taylor series at s0."""
    c = coefs
    for _ in range(start):
        c = polyder(c)
    total = np.zeros(np.shape(s0))
    j = 0
    while True:
        total = total + np.abs(polyval(c, s0)) * rho ** j / math.factorial(j)
        if c.shape[-1] == 1:
            return total
        c = polyder(c)
        j += 1


def _abs_eval(coefs, s0):
    """sum |c_i| |s0|^i: the scale that bounds rounding in Horner's rule."""
    return polyval(np.abs(coefs), np.abs(s0))


def rouche_double(sysm: DelaySystem, rows: np.ndarray, s0: np.ndarray, k: np.ndarray,
                  rho: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vectorised Rouche test: does the disc |s - s0| <= rho hold exactly one zero of F?

    Parameters
    ----------
    sysm : DelaySystem
        The batch.
    rows : np.ndarray of int
        The batch row of each root.
    s0 : np.ndarray complex
        The roots, normalised s [1/rad].
    k : np.ndarray of int
        Spot number used for the exact shift of the exponential [-].
    rho : np.ndarray
        Disc radii [1/rad] (must be < |Re s0| for a sign certificate).

    Returns
    -------
    certified : np.ndarray of bool
        The disc provably holds exactly one zero.
    abs_F : np.ndarray
        |F(s0)| [units of det M: N/m tyre, (N/m)^3 quarter car].
    """
    if sysm.has_patch:
        return _rouche_patch(sysm, rows, s0, k, rho)
    Dc = sysm.D[rows]
    Nc = Dc + sysm.Q[rows]                       # N = D + Q (the wear loop, MODEL.md section 10)
    t = s0 - 1j * k
    E = np.exp(-TWO_PI * t)
    D0, N0 = polyval(Dc, s0), polyval(Nc, s0)
    dD0, dN0 = polyval(polyder(Dc), s0), polyval(polyder(Nc), s0)
    F0 = D0 - E * N0
    F1 = dD0 - E * (dN0 - TWO_PI * N0)
    aE = np.abs(E)
    scale0 = _abs_eval(Dc, s0) + aE * _abs_eval(Nc, s0)
    deg = Dc.shape[-1]
    e0 = SAFETY * U * (deg + 4 + TWO_PI * np.abs(t)) * scale0
    scale1 = _abs_eval(polyder(Dc), s0) + aE * (_abs_eval(polyder(Nc), s0) + TWO_PI * _abs_eval(Nc, s0))
    e1 = SAFETY * U * (deg + 4 + TWO_PI * np.abs(t)) * scale1
    Emax = np.exp(-TWO_PI * (t.real - rho))
    M2 = (_taylor_bound(Dc, s0, rho, 2)
          + Emax * (_taylor_bound(Nc, s0, rho, 2) + 2 * TWO_PI * _taylor_bound(Nc, s0, rho, 1)
                    + TWO_PI ** 2 * _taylor_bound(Nc, s0, rho, 0)))
    ok = (np.abs(F0) + e0 + 0.5 * rho ** 2 * M2 < rho * (np.abs(F1) - e1)) & (rho > 0)
    return ok, np.abs(F0)


PATCH_ROUNDING = 64.0       # relative rounding of F(s)^2 in units of U (closed forms, series)


def _rouche_patch(sysm, rows, s0, k, rho):
    """:func:`rouche_double` with a contact patch: N = D + P*Q, P = F^2 (MODEL.md section 11).

    The polynomials get their Taylor bounds as without a patch; the filter gets
    |d^j F/ds^j| <= phi^j*cosh(phi*|Re s|) on the disc (:mod:`stability.patch`), so
    |P| <= c^2, |P'| <= 2*phi*c^2, |P''| <= 4*phi^2*c^2 with c = cosh(phi*(|Re s0| + rho)).
    """
    Dc, Qc = sysm.D[rows], sysm.Q[rows]
    t = s0 - 1j * k
    E = np.exp(-TWO_PI * t)
    N0, dN0, D0, dD0 = sysm.numerator(s0, rows)
    F0 = D0 - E * N0
    F1 = dD0 - E * (dN0 - TWO_PI * N0)
    aE = np.abs(E)
    phi = sysm.phi[rows]
    c2 = np.cosh(phi * (np.abs(s0.real) + rho)) ** 2
    P0, _ = sysm.filter2(s0, rows)
    deg = Dc.shape[-1]
    grow = SAFETY * U * (deg + 4 + TWO_PI * np.abs(t) + PATCH_ROUNDING)
    scale0 = _abs_eval(Dc, s0) + aE * (_abs_eval(Dc, s0) + np.abs(P0) * _abs_eval(Qc, s0))
    scale1 = (_abs_eval(polyder(Dc), s0)
              + aE * ((1 + TWO_PI) * (_abs_eval(Dc, s0) + _abs_eval(polyder(Dc), s0))
                      + c2 * (1 + 2 * phi + TWO_PI) * (_abs_eval(Qc, s0) + _abs_eval(polyder(Qc), s0))))
    e0, e1 = grow * scale0, grow * scale1
    TD = [_taylor_bound(Dc, s0, rho, j) for j in range(3)]
    TQ = [_taylor_bound(Qc, s0, rho, j) for j in range(3)]
    Pb = [c2, 2 * phi * c2, 4 * phi ** 2 * c2]
    Nb0 = TD[0] + Pb[0] * TQ[0]
    Nb1 = TD[1] + Pb[1] * TQ[0] + Pb[0] * TQ[1]
    Nb2 = TD[2] + Pb[2] * TQ[0] + 2 * Pb[1] * TQ[1] + Pb[0] * TQ[2]
    Emax = np.exp(-TWO_PI * (t.real - rho))
    M2 = TD[2] + Emax * (Nb2 + 2 * TWO_PI * Nb1 + TWO_PI ** 2 * Nb0)
    ok = (np.abs(F0) + e0 + 0.5 * rho ** 2 * M2 < rho * (np.abs(F1) - e1)) & (rho > 0)
    return ok, np.abs(F0)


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
        # with a contact patch N = D + F^2*Q (MODEL.md section 11), F through exp only (the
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
