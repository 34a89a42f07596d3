"""A finite contact patch: the filter F(s) of the weighted mean over the patch (MODEL.md 11).

The point contact reads the height at one material point.  A patch of length 2a covers
the material points within +-phi of the contact centre, phi = a/r [rad].  If the
pressure keeps its shape q(x) and scales with Fn, the force responds to the
q-weighted mean of the height over the patch, and a material point's wear in one
passage is the q-weighted mean of -kappa*dFn over its time in the patch.  In
normalised time (s per radian of rotation) each mean is the same symmetric filter,

    uniform pressure:   F(s) = sinh(phi*s)/(phi*s)                  F(j*k) = sin(phi*k)/(phi*k)
    parabolic pressure: F(s) = 3*(phi*s*cosh(phi*s) - sinh(phi*s))/(phi*s)^3

so that mu(s) = 1 - kappa*F(s)^2*K(Omega*s).  F(0) = 1 and a = 0 is the point
contact.  Assumption (stated, as MODEL.md asks): the wear window is the same
symmetric window as the force's; a brush model would put the sliding at the
trailing end of the patch, making F_w(j*k) complex and moving band edges at first
order.

Bounds used by the proofs: both filters are means of e^(z*t) over t in [-1, 1]
with a non-negative weight of total mass 1 (z = phi*s), so for every derivative

    |d^j F/ds^j (s)| <= phi^j * cosh(phi * Re s)

(uniform even phi^j*cosh(phi*Re s)/(j + 1)): the filter never exceeds its value on
the real axis, and on the imaginary axis |F| <= 1.
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["PATCH_PRESSURES", "patch_angle", "patch_filter", "patch_filter_bound"]

PATCH_PRESSURES = ("uniform", "parabolic")
SERIES_RADIUS = 2.0        # |z| below which the Taylor series is used (no cancellation)
SERIES_TERMS = 20          # terms of the series in z^2: error < 2^40/41! ~ 3e-38 at |z| = 2


def patch_angle(patch_length, r):
    """Half-angle phi = a/r of the contact patch (MODEL.md section 11).

    Parameters
    ----------
    patch_length : array_like
        Patch length 2a [m].
    r : array_like
        Wheel radius [m].

    Returns
    -------
    np.ndarray or float
        phi [rad].
    """
    return 0.5 * np.asarray(patch_length, dtype=float) / np.asarray(r, dtype=float)


def _series(z, pressure: str, derivative: bool):
    """F(z) (or dF/dz) from its Taylor series in z^2 (coefficients of the weighted mean)."""
    z2 = z * z
    out = np.zeros_like(z)
    even = np.ones_like(z)              # z^(2n)
    odd = z.copy()                      # z^(2n - 1) for n >= 1
    for n in range(SERIES_TERMS):
        if pressure == "uniform":         # sinh(z)/z = sum z^(2n)/(2n+1)!
            c = 1.0 / math.factorial(2 * n + 1)
        else:                             # 3*(z cosh z - sinh z)/z^3 = sum 3*(2n+2)/(2n+3)! z^(2n)
            c = 3.0 * (2 * n + 2) / math.factorial(2 * n + 3)
        if derivative:
            if n > 0:
                out = out + c * 2 * n * odd
                odd = odd * z2
        else:
            out = out + c * even
            even = even * z2
    return out


def patch_filter(s: ArrayLike, phi: ArrayLike, pressure: str = "uniform"):
    """F(s) and dF/ds of the contact patch (MODEL.md section 11), vectorised.

    Parameters
    ----------
    s : array_like, complex
        Normalised Laplace variable [1/rad].
    phi : array_like
        Patch half-angle a/r [rad] (0: point contact, F = 1); broadcasts against ``s``.
    pressure : {"uniform", "parabolic"}
        Pressure distribution over the patch.

    Returns
    -------
    F, dF : np.ndarray, complex
        The filter [-] and its derivative d F/ds [rad].
    """
    s = np.asarray(s, dtype=complex)
    phi = np.asarray(phi, dtype=float)
    z = phi * s
    small = np.abs(z) < SERIES_RADIUS
    zs = np.where(small, 1.0, z)                  # the closed forms away from 0
    with np.errstate(over="ignore", invalid="ignore"):
        sh, ch = np.sinh(zs), np.cosh(zs)
        if pressure == "uniform":
            F = sh / zs
            dFz = (zs * ch - sh) / zs ** 2
        else:
            F = 3.0 * (zs * ch - sh) / zs ** 3
            dFz = 3.0 * (sh / zs ** 2 - 3.0 * (zs * ch - sh) / zs ** 4)
    zz = np.where(small, z, 0.0)
    F = np.where(small, _series(zz, pressure, False), F)
    dFz = np.where(small, _series(zz, pressure, True), dFz)
    return F, phi * dFz


def patch_filter_bound(sigma_max: ArrayLike, phi: ArrayLike, order: int = 0) -> np.ndarray:
    """Bound of |d^j F/ds^j| for Re s <= sigma_max: phi^j*cosh(phi*sigma_max) [rad^j].

    Parameters
    ----------
    sigma_max : array_like
        Largest |Re s| of the set [1/rad].
    phi : array_like
        Patch half-angle [rad].
    order : int
        Derivative order j.

    Returns
    -------
    np.ndarray
    """
    phi = np.asarray(phi, dtype=float)
    return phi ** order * np.cosh(phi * np.abs(np.asarray(sigma_max, dtype=float)))
