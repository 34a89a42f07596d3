"""Linearised local abrasive wear coefficient Cwear (eqs. 3.7-3.10, 3.15-3.22, 3.51).

Local sliding, hence wear, occurs where the lateral force the contact can carry
at the actual normal force falls below what the wheel demands at the static
force.  Sliding depends on magnitudes, so the law uses ``|Fy|`` (the thesis
writes Fy; for its toe of -1 deg Fy > 0 and the two agree)::

    W(t) = nu * max(0, |FyMF(Fn0)| - |FyMF(Fn(t))|) * Fn0**n
    Cwear = nu * cr * d|FyMF|/dFz (alpha0, gamma0, Fn0) * Fn0**n          (3.22)
"""
from __future__ import annotations

import warnings

import numpy as np
from numpy.typing import ArrayLike

from .errors import ParameterError
from .magic_formula import MagicFormula

#: A computed Cwear must satisfy |Cwear| < 1 like a pinned one (the static wear
#: feedback 1 - Cwear of mu = 1 - Cwear + Cwear*H stays in (0, 2)).
CWEAR_LIMIT = 1.0


class CwearWarning(UserWarning):
    """Cwear <= 0: capacity falls with load, so low force no longer causes wear."""


def warn_cwear(pinned: bool = False) -> None:
    """Issue the one-line :class:`CwearWarning` for Cwear <= 0 (MODEL.md section 4).

    Parameters
    ----------
    pinned : bool
        The user pinned Cwear (the message then does not blame the Magic Formula).

    Warns
    -----
    CwearWarning
        Always.
    """
    if pinned:
        text = ("Cwear <= 0 (pinned): in the linear model low normal force no longer causes "
                "wear (the wear feedback has the opposite sign)")
    else:
        text = ("Cwear <= 0: the lateral force capacity falls with load at this operating point, "
                "so in the linear model low normal force no longer causes wear")
    warnings.warn(text, CwearWarning, stacklevel=3)


def wear_coefficient(nu: ArrayLike, cr: ArrayLike, Fn0: ArrayLike, n: ArrayLike,
                     mf: MagicFormula, alpha_deg: ArrayLike, gamma_deg: ArrayLike,
                     warn: bool = True) -> float | np.ndarray:
    """Linearised wear coefficient Cwear [-] (eq. 3.22; eq. 3.51 for the quarter car).

    ``Cwear = nu * cr * d|FyMF|/dFz(alpha0, gamma0, Fn0) * Fn0**n`` (MODEL.md section 4).

    Parameters
    ----------
    nu : array_like
        Wear coefficient [m/N].
    cr : array_like
        Residual stiffness [N/m].
    Fn0 : array_like
        Static normal force [N] (eq. 3.4 tyre, eq. 3.43 quarter car).
    n : array_like
        Normal-force exponent [-].
    mf : MagicFormula
        Lateral force characteristic (MODEL.md section 3).
    alpha_deg, gamma_deg : array_like
        Toe and camber [deg].
    warn : bool
        Issue a :class:`CwearWarning` where Cwear <= 0.

    Returns
    -------
    float or ndarray
        Cwear [-], of the broadcast shape of the inputs.

    Raises
    ------
    ParameterError
        The Magic Formula cannot be evaluated at Fn0 (a division by zero), or the
        computed Cwear is not finite or has ``|Cwear| >= CWEAR_LIMIT`` (1); the message
        names the parameters that produce it.
    """
    alpha = np.deg2rad(alpha_deg)
    gamma = np.deg2rad(gamma_deg)
    Fn0 = np.asarray(Fn0, dtype=float)
    try:
        with np.errstate(all="raise"):
            Fy, dFy = mf.lateral_force_and_derivative(Fn0, alpha, gamma)
            dabs = np.sign(Fy) * dFy          # d|Fy|/dFz
            c = nu * cr * dabs * Fn0 ** n
    except (ArithmeticError, FloatingPointError) as exc:
        raise ParameterError(
            f"Cwear (eq. 3.22) cannot be computed at Fn0 = {_first(Fn0):.6g} N: the Magic Formula "
            f"fails there ({exc}); check pCy1, pKy2, Fzn and pDy1, pDy2 (Dy = 0 at Fn0?)") from None
    bad = ~np.isfinite(c) | (np.abs(c) >= CWEAR_LIMIT)
    if np.any(bad):
        j = np.argmax(np.ravel(bad)) if np.ndim(bad) else 0
        pick = lambda a: float(np.ravel(np.broadcast_to(a, np.shape(bad)))[j])
        raise ParameterError(
            f"computed Cwear = {pick(c):.4g} is outside the allowed range |Cwear| < 1: "
            f"Cwear = nu*cr*d|Fy|/dFz*Fn0^n (eq. 3.22) with nu = {pick(nu):.4g} m/N, "
            f"cr = {pick(cr):.4g} N/m, d|Fy|/dFz = {pick(dabs):.4g}, Fn0 = {pick(Fn0):.6g} N, "
            f"n = {pick(n):g}; reduce nu, cr or n (or pin Cwear)")
    if warn and np.any(c <= 0):
        warn_cwear()
    return float(c) if np.ndim(c) == 0 else c


def _first(a) -> float:
    return float(np.ravel(a)[0])
