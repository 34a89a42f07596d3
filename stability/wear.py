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

__all__ = ["CWEAR_LIMIT", "CwearWarning", "warn_cwear", "check_pin_and_law", "wear_coefficient",
           "check_cwear", "WEAR_LAWS", "SUEOKA_LAWS", "UNIFORM_WEAR_MAX", "sueoka_kappa", "check_wear_law",
           "law_kappas", "combined_kappa", "law_shares"]

#: A computed Cwear must satisfy |Cwear| < 1 like a pinned one (the static wear
#: feedback 1 - Cwear of mu = 1 - Cwear + Cwear*H stays in (0, 2)).
CWEAR_LIMIT = 1.0


class CwearWarning(UserWarning):
    """Cwear <= 0: capacity falls with load, so low force no longer causes wear."""


def warn_cwear(pinned: bool = False, zero: bool = False, name: str = "Cwear", where: str = "") -> None:
    """Issue the one-line :class:`CwearWarning` (the README's promise for Cwear <= 0).

    Parameters
    ----------
    pinned : bool
        The user pinned Cwear (the message then does not blame the Magic Formula).
    zero : bool
        Cwear = 0 exactly: no wear feedback at all (every root neutral).
    name : str
        The pinned coefficient: ``"Cwear"`` or ``"kappa"`` (Cwear = kappa*K(inf)).
    where : str
        The tracks it holds on (several tracks), e.g. ``" on track 2"``; empty: everywhere.

    Warns
    -----
    CwearWarning
        Always.
    """
    if zero and where:
        text = (f"{name} = 0{where}: no wear there; that track's harmonics are exactly neutral "
                "(its roots sit on the imaginary axis at s = j*n*r_1/r_i)")
    elif zero:
        text = (f"{name} = 0: there is no wear feedback; every harmonic is exactly neutral "
                "(the roots sit on the imaginary axis at s = j*k)")
    elif pinned:
        text = (f"{name} <= 0 (pinned){where}: in the linear model low normal force no longer causes "
                "wear (the wear feedback has the opposite sign)")
    else:
        text = ("Cwear <= 0: the lateral force capacity falls with load at this operating point, "
                "so in the linear model low normal force no longer causes wear")
    warnings.warn(text, CwearWarning, stacklevel=3)


def check_pin_and_law(wear_law, pinned: bool) -> None:
    """Refuse a pinned kappa (or Cwear) with the combined law, one-track and several-track alike.

    Parameters
    ----------
    wear_law : str or sequence of str
        The wear law (one per track for several tracks).
    pinned : bool
        Whether kappa or Cwear is pinned.

    Raises
    ------
    ParameterError
        ``"combined"`` with a pin: the law computes kappa = kappa_veen + kappa_s itself.
    """
    laws = (wear_law,) if isinstance(wear_law, str) else tuple(wear_law)
    if pinned and "combined" in laws:
        raise ParameterError("wear_law = 'combined' computes kappa = kappa_veen + kappa_s from "
                             "both laws' parameters; pin Cwear or kappa with one law only")


def wear_coefficient(nu: ArrayLike, cr: ArrayLike, Fn0: ArrayLike, n: ArrayLike,
                     mf: MagicFormula, alpha_deg: ArrayLike, gamma_deg: ArrayLike,
                     warn: bool = True) -> float | np.ndarray:
    """Linearised wear coefficient Cwear [-] (eq. 3.22; eq. 3.51 for the quarter car).

    ``Cwear = nu * cr * d|FyMF|/dFz(alpha0, gamma0, Fn0) * Fn0**n`` (:theory:`wear-laws`).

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
        Lateral force characteristic (:theory:`magic-formula`).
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


def check_cwear(c: ArrayLike, how: str) -> float | np.ndarray:
    """Enforce ``|Cwear| < CWEAR_LIMIT`` on a Cwear [-] however it arises (:theory:`wear-loop`).

    The pinned Cwear is checked by :func:`stability.parameters.validate_cwear` and the
    Magic Formula's by :func:`wear_coefficient`; this is the same rule for the other
    ways: a pinned kappa, Sueoka's kappa_s, a vehicle's kappa*K(inf).

    Parameters
    ----------
    c : array_like
        Cwear [-].
    how : str
        How it arose, named in the message (e.g. ``"kappa = 1 m/N times cr = 2.99e5 N/m"``).

    Returns
    -------
    float or np.ndarray
        ``c`` as float (or float array).

    Raises
    ------
    ParameterError
        ``c`` not finite or ``|c| >= CWEAR_LIMIT``.
    """
    with np.errstate(all="ignore"):
        arr = np.asarray(c, dtype=float)
        bad = ~np.isfinite(arr) | (np.abs(arr) >= CWEAR_LIMIT)
    if np.any(bad):
        v = float(arr[bad].flat[0]) if arr.ndim else float(arr)
        raise ParameterError(f"Cwear = {v:.4g} ({how}) is outside the allowed range |Cwear| < 1 "
                             "(the static wear feedback 1 - Cwear must stay in (0, 2))")
    return float(arr) if arr.ndim == 0 else arr


def _first(a) -> float:
    return float(np.ravel(a)[0])


#: "combined": both linear wear terms at once, kappa = kappa_veen + kappa_s (docs/theory/wear-laws.rst).
WEAR_LAWS = ("veen", "sueoka", "combined")
#: The laws with Sueoka's global term (its parameters are required, its uniform wear drawn apart).
SUEOKA_LAWS = ("sueoka", "combined")
UNIFORM_WEAR_MAX = 1e3        # mm per 1000 km: a tread gone in a few km is outside any law's reach


def sueoka_kappa(n, nu, Fn0, r, alpha_deg, gamma_deg, uniform_wear=None, a_s=None, a_c=None):
    """Linearised coefficient kappa_s [m/N] of Sueoka's global wear law (:theory:`wear-laws`).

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
        a_s = 0.0 if a_s is None else np.asarray(a_s, dtype=float)
        a_c = 0.0 if a_c is None else np.asarray(a_c, dtype=float)
        beta = np.abs(a_s * np.deg2rad(alpha_deg) + a_c * np.deg2rad(gamma_deg))
        k = n * np.asarray(nu, dtype=float) * beta ** n * Fn0 ** (n - 1.0)
    return float(k) if np.ndim(k) == 0 else k


def check_wear_law(wear_law, uniform_wear, a_s, a_c) -> None:
    """Raise ParameterError unless the wear-law parameters are consistent (:theory:`wear-laws`).

    Parameters
    ----------
    wear_law : str
        "veen" (the local law, section 4), "sueoka" (the global law, section 12) or
        "combined" (both: kappa = kappa_veen + kappa_s; Veen's nu and n and one of
        Sueoka's ways of giving U0).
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
                             "eq. 3.7), 'sueoka' (global law, App. C) or 'combined' (both)")
    given = {k: v for k, v in (("uniform_wear", uniform_wear), ("a_s", a_s), ("a_c", a_c))
             if v is not None}
    for k, v in given.items():
        if isinstance(v, (bool, str)) or not np.all(np.isfinite(np.asarray(v, dtype=float))):
            raise ParameterError(f"parameter '{k}' = {v!r} must be a finite number")
    if wear_law == "veen":
        if given:
            raise ParameterError(f"{', '.join(given)} belong to wear_law = 'sueoka' or "
                                 "'combined'; set it too, or drop them for Veen's law")
        return
    if "uniform_wear" in given and ("a_s" in given or "a_c" in given):
        raise ParameterError(f"Sueoka's law (wear_law = {wear_law!r}) takes uniform_wear (the "
                             "tread life) or a_s and a_c, not both: they set the same uniform "
                             "wear U0")
    if not given:
        raise ParameterError(f"wear_law = {wear_law!r} needs uniform_wear [mm per 1000 km] or "
                             "a_s, a_c [per rad] for Sueoka's term (App. C publishes neither)")
    if "uniform_wear" in given:
        h = np.asarray(uniform_wear, dtype=float)
        bad = ~((h > 0) & (h <= UNIFORM_WEAR_MAX))
        if np.any(bad):
            v = float(h[bad].flat[0]) if h.ndim else float(h)
            raise ParameterError(f"parameter 'uniform_wear' = {v:g} mm/1000 km is outside "
                                 f"the allowed range > 0 and <= {UNIFORM_WEAR_MAX:g}")


def law_kappas(model) -> tuple:
    """Each wear law's linear coefficient, (kappa_veen, kappa_s) [m/N] (:theory:`wear-laws, general-loop`).

    Veen's kappa_veen = nu*d|FyMF|/dFz(alpha0, gamma0, Fn0)*Fn0^n (eq. 3.22 without cr)
    and Sueoka's kappa_s = n*U0/Fn0 (:func:`sueoka_kappa`), from the model's own
    parameters: ``wear_law = "veen"`` gives (kappa_veen, 0), ``"sueoka"`` (0, kappa_s) and
    ``"combined"`` both, whose sum is the loop's kappa.  A pinned kappa or Cwear is the
    single law's coefficient (refused with "combined" by the model).

    Parameters
    ----------
    model : TyreModel, QuarterCarModel or VehicleModel
        The model (``wear_law``, ``nu``, ``n``, ``Fn0``, ``r``, ``alpha``, ``gamma``, ``mf``
        and Sueoka's ``uniform_wear`` or ``a_s``, ``a_c``).

    Returns
    -------
    kappa_veen, kappa_s : float or ndarray
        [m/N].
    """
    law = model.wear_law
    if law != "combined":
        k = model.kappa
        zero = 0.0 * np.asarray(k, dtype=float)
        zero = float(zero) if np.ndim(zero) == 0 else zero
        return (k, zero) if law == "veen" else (zero, k)
    kv = wear_coefficient(model.nu, 1.0, model.Fn0, model.n, model.mf, model.alpha, model.gamma,
                          warn=False)
    ks = sueoka_kappa(model.n, model.nu, model.Fn0, model.r, model.alpha, model.gamma,
                      model.uniform_wear, model.a_s, model.a_c)
    return kv, ks


def combined_kappa(model, k_inf=1.0):
    """The combined law's kappa = kappa_veen + kappa_s [m/N] (:theory:`wear-laws`), checked.

    Parameters
    ----------
    model : TyreModel, QuarterCarModel or VehicleModel
        A model with ``wear_law = "combined"``.
    k_inf : float
        K(inf) [N/m] (cr for the shipped models): Cwear = kappa*K(inf) must satisfy
        ``|Cwear| < CWEAR_LIMIT`` as Veen's computed Cwear does.

    Returns
    -------
    float or ndarray
        kappa [m/N].

    Raises
    ------
    ParameterError
        If Cwear = kappa*K(inf) is not finite or ``|Cwear| >= CWEAR_LIMIT``.

    Warns
    -----
    CwearWarning
        Where the sum is <= 0 (Veen's term may be negative, :theory:`wear-laws`).
    """
    kv, ks = law_kappas(model)
    total = kv + ks
    c = total * k_inf
    if np.any(~np.isfinite(c) | (np.abs(c) >= CWEAR_LIMIT)):
        raise ParameterError(
            f"the combined law's Cwear = (kappa_veen + kappa_s)*K(inf) = {_first(c):.4g} is "
            f"outside the allowed range |Cwear| < 1 (kappa_veen = {_first(kv):.4g} m/N, "
            f"kappa_s = {_first(ks):.4g} m/N); reduce nu or Sueoka's uniform wear")
    if np.any(total <= 0):
        warn_cwear(zero=bool(np.all(total == 0)))
    return total


def law_shares(kappa_veen, kappa_s, s, mu_minus_1, dmu, mu) -> dict:
    """Share of each wear law in the growth Re s of a root (:theory:`wear-laws`), first order.

    mu(s) = 1 - kappa*G(s) with kappa = kappa_veen + kappa_s enters the root's equation
    G(s) = e^(2*pi*s) - mu(s) = 0 linearly, so by the implicit-function theorem
    ds/dkappa = (mu - 1)/kappa/(2*pi*mu - mu'), the same for either law's part.  The share
    of a law is d(Re s)/d(kappa_law)*kappa_law/Re s: the fraction of the growth that
    law's term carries (the two add to 1 to first order in kappa; a share may be
    negative or above 1 where Veen's term has the opposite sign).

    Parameters
    ----------
    kappa_veen, kappa_s : float
        The two laws' coefficients [m/N].
    s : complex
        The root [1/rad].
    mu_minus_1 : complex
        mu(s) - 1 at the root [-] (without cancellation).
    dmu : complex
        d mu/ds at the root [rad].
    mu : complex
        mu(s) [-].

    Returns
    -------
    dict
        ``{"veen": share, "sueoka": share}`` [-]; NaN where kappa = 0 or Re s = 0.
    """
    kappa = kappa_veen + kappa_s
    if kappa == 0 or s.real == 0:
        return {"veen": math.nan, "sueoka": math.nan}
    dre = (mu_minus_1 / kappa / (2 * math.pi * mu - dmu)).real
    return {"veen": float(kappa_veen * dre / s.real), "sueoka": float(kappa_s * dre / s.real)}
