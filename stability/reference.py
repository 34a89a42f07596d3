"""Independent mpmath statements of det A, written out from the matrices.

These do not use the factorisation of :mod:`stability.characteristic`: the tyre
determinant is the 2x2 of eqs. 3.29/3.31 expanded by hand, the quarter car's is
``mpmath.det`` of the 4x4 matrix of eq. 3.58 (:theory:`tyre-models`).  Tests and
benchmarks use them as the reference the fast path is compared with.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import mpmath

if TYPE_CHECKING:
    from .models import QuarterCarModel, TyreModel

GUARD_DIGITS = 30   # extra digits: mpmath.det cancels about 21 digits near a quarter-car root


def det_A_mp(model: TyreModel | QuarterCarModel, speed: float, s: mpmath.mpc) -> mpmath.mpc:
    """det A(s) at a forward speed in the current mpmath precision.

    Tyre: the 2x2 of eqs. 3.29/3.31 (sign of :theory:`tyre-models`); quarter car:
    ``mpmath.det`` of eq. 3.58 with the corrections of :theory:`tyre-models`.

    Parameters
    ----------
    model : TyreModel or QuarterCarModel
        Scalar parameters.
    speed : float
        Forward speed [km/h].
    s : mpmath.mpc or complex
        Normalised Laplace variable [1/rad].

    Returns
    -------
    mpmath.mpc
        det A(s) [N/m tyre, (N/m)^3 quarter car].
    """
    Om = mpmath.mpf(speed) / mpmath.mpf("3.6") / mpmath.mpf(model.r)
    C = mpmath.mpf(model.cwear)
    E = mpmath.exp(-2 * mpmath.pi * s)
    m = model
    if m.kind == "tyre":
        P = m.mb * Om ** 2 * s ** 2 + m.kb * Om * s + m.cb + m.cr
        return P * (-1 + E * (1 - C)) + C * m.cr * E
    x = s * Om
    a11 = m.mb * x ** 2 + m.kb * x + m.cb + m.cr
    a12 = -(m.kb * x + m.cb)
    a22 = m.ma * x ** 2 + (m.ks + m.kb) * x + m.cs + m.cb
    a23 = -(m.ks * x + m.cs)
    a33 = m.ms * x ** 2 + m.ks * x + m.cs
    A = mpmath.matrix([[a11, a12, 0, -m.cr * E], [a12, a22, a23, 0], [0, a23, a33, 0],
                       [C, 0, 0, -1 + E * (1 - C)]])
    return mpmath.det(A)


def reference_root(model: TyreModel | QuarterCarModel, speed: float, s0: complex,
                   dps: int = 40) -> tuple:
    """Root of :func:`det_A_mp` near ``s0`` at ``dps`` digits (mpmath.findroot, Newton).

    The determinant is evaluated with 30 guard digits: the quarter car's det A is
    of order 1e22 with entries up to 1e12, so mpmath.det cancels about 21 digits
    near a root.  Newton's derivative is mpmath's own numerical one (``mpmath.diff``),
    independent of the package's analytic derivative; a secant started a hair away
    from s0 can jump to a neighbouring root on such a steep function.

    Parameters
    ----------
    model : TyreModel or QuarterCarModel
        Scalar parameters.
    speed : float
        Forward speed [km/h].
    s0 : complex
        Start [1/rad].
    dps : int
        Decimal digits of the result.

    Returns
    -------
    root : mpmath.mpc
        The root [1/rad].
    ratio : mpmath.mpf
        |det A(root)| / |det A(root + 1e-3)| [-], a scale-free residual.
    """
    with mpmath.workdps(dps + GUARD_DIGITS):
        f = lambda s: det_A_mp(model, speed, s)
        z0 = mpmath.mpc(s0)
        z = mpmath.findroot(f, z0, solver="newton", df=lambda s: mpmath.diff(f, s), verify=False)
        return z, abs(f(z)) / abs(f(z + mpmath.mpf("1e-3")))
