"""mpmath polish of a root and its interval (Krawczyk) proof: the layer's one copy.

* :func:`newton`: Newton's method in mpmath at ``dps`` digits from a double-precision
  start, on any correction s -> delta(s) (f/f' for a simple root, m/(f'/f) for a root of
  multiplicity m);
* :func:`polish`: Newton on F with its derivative dF, accepted when the relative residual
  |F(z)| / scale(z) (the size of F's terms) is below 10^(-dps/2);
* :func:`krawczyk`: the Krawczyk operator K(X) = z - y*F(z) + (1 - y*F'(X))*(X - z),
  y = 1/F'(z), over a complex box X (``mpmath.iv``); K(X) strictly inside X proves a
  unique zero in X.  The box half-width starts at |Re z|/2 and shrinks (down to
  |Re z|/1e6): the zero's disc then lies in Re s of one sign, so its sign is proven.

The function is given as ``make(ctx)``: an object with ``F(s)``, ``dF(s)`` (and for
:func:`polish` ``scale(s)``) in the arithmetic of the mpmath context ``ctx`` (``mpmath.mp``
or ``mpmath.iv``), so one definition serves the point and the interval evaluation.
"""
from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ..errors import ConvergenceError
from .rounding import KRAWCZYK_GUARD, KRAWCZYK_SHRINKS, MP_MAXSTEPS

__all__ = ["newton", "polish", "krawczyk"]


def newton(correction: Callable[[Any], Any], s0: complex, dps: int, steps: int = 60,
           tol_digits: int = 5) -> tuple:
    """Newton's method s <- s - correction(s) at ``dps`` digits.

    Stops when the step falls below ``10**(tol_digits - dps)`` relative to ``1 + |s|``,
    when ``correction`` returns None (f'/f not finite or zero), or after ``steps`` steps.

    Parameters
    ----------
    correction : callable
        ``correction(s) -> mpc or None``, evaluated inside ``mpmath.workdps(dps)``.
    s0 : complex
        Start [units of s].
    dps : int
        mpmath decimal digits [-].
    steps : int
        Most Newton steps [-].
    tol_digits : int
        Digits short of ``dps`` at which the step counts as converged [-].

    Returns
    -------
    root : mpmath.mpc
        The last iterate [units of s].
    step : float
        |last step| [units of s] (the caller judges convergence from it).
    """
    import mpmath            # imported where precision decides, not with the package
    with mpmath.workdps(dps):
        s = mpmath.mpc(s0)
        step = mpmath.mpf(1)
        tol = mpmath.mpf(10) ** (-dps + tol_digits)
        for _ in range(steps):
            delta = correction(s)
            if delta is None:
                break
            step = delta
            s = s - step
            if abs(step) <= tol * (1 + abs(s)):
                break
        return s, float(abs(step))


def polish(make: Callable[[Any], Any], s0: complex, dps: int) -> tuple:
    """Polish one simple root with Newton's method at ``dps`` digits.

    Parameters
    ----------
    make : callable
        ``make(ctx)``: the function with ``F``, ``dF`` and ``scale`` in the context ``ctx``.
    s0 : complex
        Start [units of s].
    dps : int
        mpmath decimal digits [-].

    Returns
    -------
    root : mpmath.mpc
        The polished root [units of s].
    residual : float
        |F(root)| / scale(root) [-].

    Raises
    ------
    ConvergenceError
        If the relative residual is not below 10^(-dps/2).
    """
    import mpmath
    with mpmath.workdps(dps):
        f = make(mpmath.mp)

        def correction(s):
            d = f.dF(s)
            return None if d == 0 else f.F(s) / d
        z, _ = newton(correction, s0, dps, steps=MP_MAXSTEPS)
        rel = abs(f.F(z)) / f.scale(z)
        if not rel <= mpmath.mpf(10) ** (-dps // 2):
            raise ConvergenceError(f"mpmath Newton did not converge near {s0} "
                                   f"(relative residual {mpmath.nstr(rel, 3)})")
        return z, float(rel)


def krawczyk(make: Callable[[Any], Any], z: Any, dps: int) -> tuple[bool, float]:
    """Prove a unique zero in a box around ``z`` of half-width below |Re z| (Krawczyk).

    Parameters
    ----------
    make : callable
        ``make(ctx)``: the function with ``F`` and ``dF`` in the context ``ctx``.
    z : mpmath.mpc
        The polished root [units of s] (from :func:`polish`).
    dps : int
        mpmath decimal digits of the interval arithmetic [-].

    Returns
    -------
    certified : bool
        A unique zero lies in a disc of radius < |Re z| around ``z``: its sign is proven.
    radius : float
        Radius of that disc [units of s] (0 when not certified).
    """
    import mpmath
    iv = mpmath.iv
    with mpmath.workdps(dps):
        re = abs(mpmath.mpf(z.real))
        if re == 0 or re < mpmath.mpf(10) ** (-dps + KRAWCZYK_GUARD):
            return False, 0.0
        fp = make(mpmath.mp)
        y = 1 / fp.dF(z)
        old = iv.dps
        iv.dps = dps
        try:
            fi = make(iv)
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
