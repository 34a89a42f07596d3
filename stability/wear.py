"""Linearised local abrasive wear coefficient Cwear (eqs. 3.7-3.10, 3.15-3.22, 3.51).

Local sliding, hence wear, occurs where the lateral force the contact can carry
at the actual normal force falls below what the wheel demands at the static
force.  Sliding depends on magnitudes, so the law uses ``|Fy|`` (the thesis
writes Fy; for its toe of -1 deg Fy > 0 and the two agree)::

    W(t) = nu * max(0, |FyMF(Fn0)| - |FyMF(Fn(t))|) * Fn0**n
    Cwear = nu * cr * d|FyMF|/dFz (alpha0, gamma0, Fn0) * Fn0**n          (3.22)
"""
from __future__ import annotations

import math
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


def warn_cwear(pinned: bool = False, zero: bool = False) -> None:
    """Issue the one-line :class:`CwearWarning` (the README's promise for Cwear <= 0).

    Parameters
    ----------
    pinned : bool
        The user pinned Cwear (the message then does not blame the Magic Formula).
    zero : bool
        Cwear = 0 exactly: no wear feedback at all (every root neutral).

    Warns
    -----
    CwearWarning
        Always.
    """
    if zero:
        text = ("Cwear = 0: there is no wear feedback; every harmonic is exactly neutral "
                "(the roots sit on the imaginary axis at s = j*k)")
    elif pinned:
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


WEAR_LAWS = ("veen", "sueoka")
UNIFORM_WEAR_MAX = 1e3        # mm per 1000 km: a tread gone in a few km is outside any law's reach


def sueoka_kappa(n, nu, Fn0, r, alpha_deg, gamma_deg, uniform_wear=None, a_s=None, a_c=None):
    """Linearised coefficient kappa_s [m/N] of Sueoka's global wear law (MODEL.md section 12).

    U(t) = U(t - T) + nu*beta^n*Fn(t)^n with beta = |a_s*alpha + a_c*gamma| (C.1-C.2):
    every revolution removes U0 = nu*beta^n*Fn0^n and its variation about U0 is linear,
    kappa_s = n*nu*beta^n*Fn0^(n-1) = n*U0/Fn0.  Either the tread life gives U0 (a
    uniform wear rate of h mm per 1000 km: U0 = h*1e-3*(2*pi*r)/1e6 m per revolution)
    or a_s and a_c do (toe and camber in radians, so a_s, a_c are per radian).

    Parameters
    ----------
    n : array_like
        Normal-force exponent [-].
    nu : array_like
        Wear coefficient [m/N] (the local law's; App. C uses Table 3.1's).
    Fn0 : array_like
        Static normal force [N].
    r : array_like
        Wheel radius [m].
    alpha_deg, gamma_deg : array_like
        Toe and camber [deg].
    uniform_wear : float, optional
        Uniform wear rate h [mm per 1000 km].
    a_s, a_c : float, optional
        Slip and camber factors of beta [per rad].

    Returns
    -------
    kappa_s : float or np.ndarray
        [m/N].
    """
    n = np.asarray(n, dtype=float)
    Fn0 = np.asarray(Fn0, dtype=float)
    if uniform_wear is not None:
        U0 = uniform_wear * 1e-3 * (2.0 * math.pi * np.asarray(r, dtype=float)) / 1e6
        k = n * U0 / Fn0
    else:
        beta = np.abs((a_s or 0.0) * np.deg2rad(alpha_deg) + (a_c or 0.0) * np.deg2rad(gamma_deg))
        k = n * np.asarray(nu, dtype=float) * beta ** n * Fn0 ** (n - 1.0)
    return float(k) if np.ndim(k) == 0 else k


def check_wear_law(wear_law, uniform_wear, a_s, a_c) -> None:
    """Raise ParameterError unless the wear-law parameters are consistent (MODEL.md section 12).

    Parameters
    ----------
    wear_law : str
        "veen" (the local law, section 4) or "sueoka" (the global law, section 12).
    uniform_wear, a_s, a_c : float or None
        Sueoka's parameters: the tread life h [mm per 1000 km], or a_s and a_c [per rad].

    Raises
    ------
    ParameterError
        For an unknown law, Sueoka's parameters with Veen's law, both ways of giving
        U0 at once, or neither.
    """
    from .errors import ParameterError
    if wear_law not in WEAR_LAWS:
        raise ParameterError(f"wear_law = {wear_law!r} is not allowed; use 'veen' (local law, "
                             "eq. 3.7) or 'sueoka' (global law, App. C)")
    given = {k: v for k, v in (("uniform_wear", uniform_wear), ("a_s", a_s), ("a_c", a_c))
             if v is not None}
    for k, v in given.items():
        if isinstance(v, (bool, str)) or not np.all(np.isfinite(np.asarray(v, dtype=float))):
            raise ParameterError(f"parameter '{k}' = {v!r} must be a finite number")
    if wear_law == "veen":
        if given:
            raise ParameterError(f"{', '.join(given)} belong to wear_law = 'sueoka'; set it too, "
                                 "or drop them for Veen's law")
        return
    if "uniform_wear" in given and ("a_s" in given or "a_c" in given):
        raise ParameterError("Sueoka's law takes uniform_wear (the tread life) or a_s and a_c, "
                             "not both: they set the same uniform wear U0")
    if not given:
        raise ParameterError("wear_law = 'sueoka' needs uniform_wear [mm per 1000 km] or a_s, a_c "
                             "[per rad] (App. C publishes neither)")
    if "uniform_wear" in given and not 0 < float(uniform_wear) <= UNIFORM_WEAR_MAX:
        raise ParameterError(f"parameter 'uniform_wear' = {uniform_wear:g} mm/1000 km is outside "
                             f"the allowed range > 0 and <= {UNIFORM_WEAR_MAX:g}")
