"""A finite contact patch: the filter F(s) of the weighted mean over the patch (:theory:`patch`).

The point contact reads the height at one material point.  A patch of length 2a covers
the material points within +-phi of the contact centre, phi = a/r [rad].  If the
pressure keeps its shape q(x) and scales with Fn, the force responds to the
q-weighted mean of the height over the patch, and a material point's wear in one
passage is the q-weighted mean of -kappa*dFn over its time in the patch.  In
normalised time (s per radian of rotation) each mean is the same symmetric filter,

    uniform pressure:   F(s) = sinh(phi*s)/(phi*s)                  F(j*k) = sin(phi*k)/(phi*k)
    parabolic pressure: F(s) = 3*(phi*s*cosh(phi*s) - sinh(phi*s))/(phi*s)^3

so that mu(s) = 1 - kappa*F(s)^2*K(Omega*s).  F(0) = 1 and a = 0 is the point
contact.  Assumption (stated, as the theory pages ask): the wear window is the same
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

__all__ = ["PATCH_PRESSURES", "PATCH_NOTCH", "patch_angle", "patch_filter", "patch_filter_bound"]

#: |F(j*k)| below this: phi*k = m*pi, a notch of the patch filter, and s = j*k is an exact
#: neutral root of the wear loop at every speed (never a band).
PATCH_NOTCH = 1e-8

PATCH_PRESSURES = ("uniform", "parabolic")
SERIES_RADIUS = {"uniform": 0.1, "parabolic": 2.0}   # |z| below which the series is used: the
# parabolic closed form cancels up to |z| ~ 2, sinh(z)/z only as z -> 0
SERIES_TERMS = 20          # terms of the series in z^2: error < 2^40/41! ~ 3e-38 at |z| = 2


def patch_angle(patch_length, r):
    """Half-angle phi = a/r of the contact patch (:theory:`patch`).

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


def _coefficients(pressure: str) -> np.ndarray:
    """Taylor coefficients c_n of F = sum c_n z^(2n) (the weighted mean of e^(z t))."""
    n = np.arange(SERIES_TERMS)
    fact = np.array([math.factorial(int(2 * m + 1)) for m in n], dtype=float)
    if pressure == "uniform":                 # sinh(z)/z = sum z^(2n)/(2n+1)!
        return 1.0 / fact
    return 3.0 * (2 * n + 2) / (fact * (2 * n + 2) * (2 * n + 3))   # 3(2n+2)/(2n+3)!


_COEF = {p: _coefficients(p) for p in PATCH_PRESSURES}


def _series(z, pressure: str, derivative: bool):
    """F(z) (or dF/dz) from its Taylor series in z^2, by Horner's rule."""
    c = _COEF[pressure]
    z2 = z * z
    if derivative:                             # dF/dz = sum 2n c_n z^(2n-1)
        d = c[1:] * 2 * np.arange(1, c.size)
        out = np.full_like(z, d[-1])
        for cn in d[-2::-1]:
            out = out * z2 + cn
        return out * z
    out = np.full_like(z, c[-1])
    for cn in c[-2::-1]:
        out = out * z2 + cn
    return out


def patch_filter(s: ArrayLike, phi: ArrayLike, pressure: str = "uniform"):
    """F(s) and dF/ds of the contact patch (:theory:`patch`), vectorised.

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
    small = np.abs(z) < SERIES_RADIUS[pressure]
    zs = np.where(small, 1.0, z)                  # the closed forms away from 0
    with np.errstate(over="ignore", invalid="ignore"):
        sh, ch = np.sinh(zs), np.cosh(zs)
        if pressure == "uniform":
            F = sh / zs
            dFz = (zs * ch - sh) / zs ** 2
        else:
            F = 3.0 * (zs * ch - sh) / zs ** 3
            dFz = 3.0 * (sh / zs ** 2 - 3.0 * (zs * ch - sh) / zs ** 4)
    if small.any():
        zz = z[small]
        F = np.array(F)
        dFz = np.array(dFz)
        F[small] = _series(zz, pressure, False)
        dFz[small] = _series(zz, pressure, True)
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
