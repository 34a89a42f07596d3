"""Magic Formula, pure lateral force (thesis App. B, SWIFT data App. E).

The thesis form (default) and the Pacejka 2002 (MF 5.2) form differ in two
places (:theory:`magic-formula`):

* ``Ky``: thesis ``(1 - pKy3*gamma**2)``, 2002 ``(1 - pKy3*|gamma|)``;
* ``SVy``: thesis ``Fz*(pVy1 + pVy2*dfz) + (pVy3 + pVy4*dfz)*gamma``, 2002
  ``Fz*((pVy1 + pVy2*dfz) + (pVy3 + pVy4*dfz)*gamma)``.

Slip angle ``alpha`` and camber ``gamma`` enter in **radians** here; parameter
files and the command line give degrees (the models convert).

The derivative dFy0/dFz is analytic (the chain rule of thesis App. F); every
intermediate quantity carries its derivative with respect to Fz.
"""
from __future__ import annotations

from dataclasses import dataclass, fields, replace as _dc_replace
from typing import Callable, Literal

import numpy as np
from numpy.typing import ArrayLike

from .errors import ParameterError

__all__ = ["Variant", "MF_KEYS", "MagicFormula", "TIR_SPECS", "TIR_KEYS", "MagicFormula52", "MagicFormula6",
           "MF_CLASSES"]

Variant = Literal["thesis", "pacejka2002"]

#: Coefficient names of the pure lateral force, in the order of App. E.
MF_KEYS = (
    "Fzn", "pCy1", "pDy1", "pDy2", "pDy3", "pEy1", "pEy2", "pEy3", "pEy4",
    "pKy1", "pKy2", "pKy3", "pHy1", "pHy2", "pHy3", "pVy1", "pVy2", "pVy3", "pVy4",
)


@dataclass(frozen=True, eq=False)
class MagicFormula:
    """Pure lateral force coefficients (dimensionless except ``Fzn`` [N]).

    Defaults are the SWIFT set of the 205/60R15 91V tyre at 2.2 bar
    (thesis App. E).  ``variant`` selects the thesis form (default) or the
    Pacejka 2002 form, see the module docstring.

    Attributes
    ----------
    Fzn : float
        Nominal load [N].
    pCy1, pDy1, pDy2, ..., pVy4 : float
        Pure lateral force coefficients [-] (:theory:`magic-formula`; the camber terms
        pDy3, pEy4, pHy3, pKy3, pVy3, pVy4 multiply gamma in rad or rad^2).
    variant : {"thesis", "pacejka2002"}
        Which of the two forms of :theory:`magic-formula`.

    Raises
    ------
    ValueError
        On construction, for an unknown ``variant``.
    """

    Fzn: float = 4000.0
    pCy1: float = 1.193
    pDy1: float = -0.990
    pDy2: float = 0.145
    pDy3: float = -11.23
    pEy1: float = -1.003
    pEy2: float = -0.537
    pEy3: float = -0.083
    pEy4: float = -4.787
    pKy1: float = -14.95
    pKy2: float = 2.130
    pKy3: float = -0.028
    pHy1: float = 0.003
    pHy2: float = -0.001
    pHy3: float = 0.075
    pVy1: float = 0.045
    pVy2: float = -0.024
    pVy3: float = -0.532
    pVy4: float = 0.039
    variant: Variant = "thesis"

    def __post_init__(self):
        if self.variant not in ("thesis", "pacejka2002"):
            raise ParameterError(
                f"mf_variant = {self.variant!r} is not allowed; use 'thesis' or 'pacejka2002'")

    def replace(self, **changes) -> MagicFormula:
        """Return a copy with the given coefficients changed.

        Parameters
        ----------
        **changes
            New coefficient values keyed by name ([-], ``Fzn`` [N]) or ``variant``.

        Returns
        -------
        MagicFormula
            The changed copy.

        Raises
        ------
        ValueError
            For an unknown ``variant``; TypeError for an unknown coefficient name.
        """
        return _dc_replace(self, **changes)

    def coefficients(self) -> dict:
        """The coefficients as a plain dict (variant excluded)."""
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name != "variant"}

    # ------------------------------------------------------------------
    def lateral_force(self, Fz: ArrayLike, alpha: ArrayLike, gamma: ArrayLike = 0.0) -> np.ndarray:
        """Pure lateral force Fy0 [N] (App. B, :theory:`magic-formula`).

        Parameters
        ----------
        Fz : array_like
            Normal load [N].
        alpha : array_like
            Slip (toe) angle [rad].
        gamma : array_like
            Camber angle [rad].

        Returns
        -------
        float or np.ndarray
            Fy0 [N], shape ``broadcast(Fz, alpha, gamma)``.
        """
        return self.load_curve(alpha, gamma)(Fz)

    def load_curve(self, alpha: ArrayLike, gamma: ArrayLike = 0.0) -> Callable[[ArrayLike], np.ndarray]:
        """Fy0 as a function of Fz [N] alone, for fixed alpha, gamma [rad].

        The terms that do not depend on Fz are folded into constants once (the
        simulator calls the returned function on every revolution); each term is
        the App. B formula written as a polynomial in Fz, e.g.
        Dy = Fz*(pDy1 + pDy2*dfz)*(1 - pDy3*gamma^2) = Fz*(d0 + d1*Fz), and
        sin(2*atan(q)) = 2q/(1 + q^2).

        Parameters
        ----------
        alpha : array_like
            Slip (toe) angle [rad].
        gamma : array_like
            Camber angle [rad].

        Returns
        -------
        callable
            ``Fy0(Fz)``: the lateral force [N] at normal load ``Fz`` [N].
        """
        p = self
        alpha = np.asarray(alpha, dtype=float)
        gamma = np.asarray(gamma, dtype=float)
        Fzn, Cy = p.Fzn, p.pCy1
        thesis = p.variant == "thesis"
        cD = 1.0 - p.pDy3 * gamma ** 2
        cK = (1.0 - p.pKy3 * gamma ** 2) if thesis else (1.0 - p.pKy3 * np.abs(gamma))
        aH = alpha + p.pHy1 + p.pHy3 * gamma - p.pHy2          # alpha_y = aH + hH*Fz
        hH = p.pHy2 / Fzn
        d0, d1 = (p.pDy1 - p.pDy2) * cD, p.pDy2 * cD / Fzn
        e0, e1 = p.pEy1 - p.pEy2, p.pEy2 / Fzn
        eS = p.pEy3 + p.pEy4 * gamma
        kq, kK = 1.0 / (p.pKy2 * Fzn), 2.0 * p.pKy1 * Fzn * cK / Cy
        if thesis:      # SVy = Fz*(v0 + v1*Fz) + (g0 + g1*Fz)
            v0, v1 = p.pVy1 - p.pVy2, p.pVy2 / Fzn
            g0, g1 = (p.pVy3 - p.pVy4) * gamma, p.pVy4 * gamma / Fzn
        else:           # SVy = Fz*(v0 + v1*Fz), camber term inside the bracket
            v0 = p.pVy1 - p.pVy2 + (p.pVy3 - p.pVy4) * gamma
            v1 = (p.pVy2 + p.pVy4 * gamma) / Fzn
            g0 = g1 = 0.0
        shape = np.broadcast_shapes(alpha.shape, gamma.shape)

        def Fy0(Fz):
            """Pure lateral force [N] at normal load ``Fz`` [N] (see :func:`load_curve`)."""
            full = np.broadcast_shapes(np.shape(Fz), shape)
            Fz = np.array(np.broadcast_to(Fz, full), dtype=float, ndmin=1)
            ay = hH * Fz
            ay += aH
            Dy = d1 * Fz
            Dy += d0
            Dy *= Fz
            Ey = e1 * Fz
            Ey += e0
            Ey *= 1.0 - eS * np.sign(ay)
            q = kq * Fz
            Bx = kK * q                      # Ky/Cy
            Bx /= 1.0 + q * q
            Bx /= Dy                         # By = Ky/(Cy*Dy)
            Bx *= ay                         # By*alpha_y
            inner = np.arctan(Bx)
            inner -= Bx
            inner *= Ey
            inner += Bx                      # (1 - Ey)*Bx + Ey*atan(Bx)
            out = np.arctan(inner)
            out *= Cy
            np.sin(out, out=out)
            out *= Dy
            out += Fz * (v0 + v1 * Fz) + (g0 + g1 * Fz)
            return out.reshape(full) if full else out[0]

        return Fy0

    def lateral_force_and_derivative(self, Fz: ArrayLike, alpha: ArrayLike,
                                     gamma: ArrayLike = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """Fy0 [N] and its analytic derivative dFy0/dFz [-] (App. F).

        Parameters
        ----------
        Fz : array_like
            Normal load [N].
        alpha : array_like
            Slip (toe) angle [rad].
        gamma : array_like
            Camber angle [rad].

        Returns
        -------
        Fy0 : np.ndarray
            Lateral force [N].
        dFy0_dFz : np.ndarray
            Its derivative with respect to the load [N/N = -].
        """
        Fz = np.asarray(Fz, dtype=float)
        alpha = np.asarray(alpha, dtype=float)
        gamma = np.asarray(gamma, dtype=float)
        Fzn = self.Fzn
        thesis = self.variant == "thesis"

        dfz = (Fz - Fzn) / Fzn
        ddfz = 1.0 / Fzn

        SHy = self.pHy1 + self.pHy2 * dfz + self.pHy3 * gamma
        dSHy = self.pHy2 * ddfz
        ay = alpha + SHy
        day = dSHy

        Cy = self.pCy1
        camber_D = 1.0 - self.pDy3 * gamma ** 2
        mu_y = self.pDy1 + self.pDy2 * dfz
        Dy = Fz * mu_y * camber_D
        dDy = (mu_y + Fz * self.pDy2 * ddfz) * camber_D

        sgn = np.sign(ay)           # derivative of sign() is zero a.e.
        camber_E = 1.0 - (self.pEy3 + self.pEy4 * gamma) * sgn
        Ey = (self.pEy1 + self.pEy2 * dfz) * camber_E
        dEy = self.pEy2 * ddfz * camber_E

        camber_K = (1.0 - self.pKy3 * gamma ** 2) if thesis else (1.0 - self.pKy3 * np.abs(gamma))
        q = Fz / (self.pKy2 * Fzn)
        dq = 1.0 / (self.pKy2 * Fzn)
        # sin(2 atan q) = 2q/(1 + q^2), cos(2 atan q) = (1 - q^2)/(1 + q^2)
        Ky = self.pKy1 * Fzn * (2.0 * q / (1.0 + q ** 2)) * camber_K
        dKy = self.pKy1 * Fzn * ((1.0 - q ** 2) / (1.0 + q ** 2)) * 2.0 * dq / (1.0 + q ** 2) * camber_K

        By = Ky / (Cy * Dy)
        dBy = (dKy * Dy - Ky * dDy) / (Cy * Dy ** 2)

        if thesis:
            SVy = Fz * (self.pVy1 + self.pVy2 * dfz) + (self.pVy3 + self.pVy4 * dfz) * gamma
            dSVy = (self.pVy1 + self.pVy2 * dfz) + Fz * self.pVy2 * ddfz + self.pVy4 * ddfz * gamma
        else:
            bracket = (self.pVy1 + self.pVy2 * dfz) + (self.pVy3 + self.pVy4 * dfz) * gamma
            SVy = Fz * bracket
            dSVy = bracket + Fz * (self.pVy2 + self.pVy4 * gamma) * ddfz

        Bx = By * ay
        dBx = dBy * ay + By * day
        atBx = np.arctan(Bx)
        datBx = dBx / (1.0 + Bx ** 2)
        inner = (1.0 - Ey) * Bx + Ey * atBx
        dinner = -dEy * Bx + (1.0 - Ey) * dBx + dEy * atBx + Ey * datBx
        phi = Cy * np.arctan(inner)
        dphi = Cy * dinner / (1.0 + inner ** 2)

        Fy0 = Dy * np.sin(phi) + SVy
        dFy0 = dDy * np.sin(phi) + Dy * np.cos(phi) * dphi + dSVy
        return Fy0, dFy0


# ======================================================================
# MF-Tyre property-file forms (docs/theory/tir.rst): MF 5.2 / PAC2002 with
# scaling factors, and MF 6.1 / 6.2 with the inflation-pressure terms.
# ======================================================================

class _Dual:
    """A value ``v`` and its derivative ``d`` with respect to Fz [N].

    Forward-mode differentiation: each arithmetic step applies the chain rule,
    so the Magic Formula below is written once, as the documentation prints it,
    and yields the exact (analytic) dFy0/dFz alongside Fy0.  Constants enter as
    plain floats or arrays; ``__array_ufunc__ = None`` makes numpy defer to the
    reflected operators, so ``array * dual`` stays a dual.
    """

    __slots__ = ("d", "v")
    __array_ufunc__ = None

    def __init__(self, v, d):
        self.v, self.d = v, d

    def __add__(self, o):
        return _Dual(self.v + o.v, self.d + o.d) if isinstance(o, _Dual) else _Dual(self.v + o, self.d)

    __radd__ = __add__

    def __sub__(self, o):
        return _Dual(self.v - o.v, self.d - o.d) if isinstance(o, _Dual) else _Dual(self.v - o, self.d)

    def __rsub__(self, o):
        return _Dual(o - self.v, -self.d)

    def __mul__(self, o):
        if isinstance(o, _Dual):
            return _Dual(self.v * o.v, self.d * o.v + self.v * o.d)
        return _Dual(self.v * o, self.d * o)

    __rmul__ = __mul__

    def __truediv__(self, o):
        if isinstance(o, _Dual):
            return _Dual(self.v / o.v, (self.d * o.v - self.v * o.d) / o.v ** 2)
        return _Dual(self.v / o, self.d / o)

    def __rtruediv__(self, o):
        return _Dual(o / self.v, -o * self.d / self.v ** 2)


def _sin(x):
    return _Dual(np.sin(x.v), np.cos(x.v) * x.d) if isinstance(x, _Dual) else np.sin(x)


def _atan(x):
    return _Dual(np.arctan(x.v), x.d / (1.0 + x.v ** 2)) if isinstance(x, _Dual) else np.arctan(x)


def _at_most_one(x):
    """min(x, 1), with derivative 0 where the limit acts."""
    if isinstance(x, _Dual):
        over = x.v > 1.0
        return _Dual(np.where(over, 1.0, x.v), np.where(over, 0.0, x.d))
    return np.minimum(x, 1.0)


def _value(x):
    return x.v if isinstance(x, _Dual) else x


def _plain_float(x):
    return float(x) if np.ndim(x) == 0 else x


#: Names, units, meanings and validation rules of the coefficients that only
#: the property-file forms have (``stability.parameters`` turns them into specs).
TIR_SPECS = (
    ("pEy5", "-", "MF 6.x: curvature variation with camber squared", "finite"),
    ("pKy4", "-", "MF 6.x: curvature of the cornering-stiffness load curve (2 in MF 5.2)", "finite"),
    ("pKy5", "-", "MF 6.x: peak stiffness variation with camber squared", "finite"),
    ("pKy6", "-", "MF 6.x: camber stiffness factor", "finite"),
    ("pKy7", "-", "MF 6.x: load dependency of the camber stiffness factor", "finite"),
    ("pPy1", "-", "MF 6.x: pressure effect on the cornering stiffness magnitude", "finite"),
    ("pPy2", "-", "MF 6.x: pressure effect on the location of the cornering stiffness peak", "finite"),
    ("pPy3", "-", "MF 6.x: linear pressure effect on lateral friction", "finite"),
    ("pPy4", "-", "MF 6.x: quadratic pressure effect on lateral friction", "finite"),
    ("pPy5", "-", "MF 6.x: pressure effect on the camber stiffness", "finite"),
    ("pi", "Pa", "MF 6.x: inflation pressure (INFLPRES unless set)", "positive"),
    ("pi0", "Pa", "MF 6.x: nominal pressure NOMPRES", "positive"),
    ("LFZO", "-", "scaling factor of the nominal load (Fz0' = Fzn*LFZO)", "positive"),
    ("LCY", "-", "scaling factor of the shape factor Cy", "finite"),
    ("LMUY", "-", "scaling factor of the lateral friction", "finite"),
    ("LEY", "-", "scaling factor of the curvature factor Ey", "finite"),
    ("LKY", "-", "scaling factor of the cornering stiffness", "finite"),
    ("LKYC", "-", "MF 6.x: scaling factor of the camber stiffness", "finite"),
    ("LHY", "-", "scaling factor of the horizontal shift", "finite"),
    ("LVY", "-", "scaling factor of the vertical shift", "finite"),
    ("LGAY", "-", "MF 5.2: scaling factor of the camber for Fy", "finite"),
)
TIR_KEYS = tuple(s[0] for s in TIR_SPECS)

_META = ("variant", "source", "fittyp")


class _PropertyFileMF:
    """Interface shared by the property-file forms (same as :class:`MagicFormula`)."""

    _variants: tuple = ()

    def __post_init__(self):
        if self.variant not in self._variants:
            raise ParameterError(
                f"mf_variant = {self.variant!r} is not allowed for {type(self).__name__}; "
                f"allowed: {', '.join(self._variants)} (the form is fixed by the file's FITTYP)")
        for name in ("Fzn", "LFZO") + (("pi", "pi0") if hasattr(self, "pi0") else ()):
            v = np.asarray(getattr(self, name), dtype=float)
            if not np.all(np.isfinite(v) & (v > 0)):
                raise ParameterError(f"Magic Formula coefficient '{name}' = {getattr(self, name)!r} "
                                     "must be finite and > 0")

    def replace(self, **changes):
        """Return a copy with the given coefficients changed.

        Parameters
        ----------
        **changes
            New coefficient values keyed by name (units as in ``TIR_SPECS``).

        Returns
        -------
        MagicFormula52 or MagicFormula6
            The changed, validated copy.

        Raises
        ------
        ParameterError
            For a name that is not a coefficient of this form, or a value out of range.
        """
        unknown = [k for k in changes if k not in self.coefficients() and k not in _META]
        if unknown:
            raise ParameterError(
                f"'{unknown[0]}' is not a coefficient of the {self.variant} Magic Formula; "
                f"its coefficients are: {', '.join(self.coefficients())}")
        return _dc_replace(self, **changes)

    def coefficients(self) -> dict:
        """The coefficients as a plain dict (variant, source and FITTYP excluded)."""
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name not in _META}

    def lateral_force(self, Fz: ArrayLike, alpha: ArrayLike, gamma: ArrayLike = 0.0) -> np.ndarray:
        """Pure lateral force Fy0 [N] at load Fz [N], slip alpha [rad], camber gamma [rad].

        Parameters
        ----------
        Fz : array_like
            Normal load [N].
        alpha : array_like
            Slip (toe) angle [rad].
        gamma : array_like
            Camber angle [rad].

        Returns
        -------
        float or np.ndarray
            Fy0 [N].
        """
        Fz = np.asarray(Fz, dtype=float)
        return _plain_float(self._fy0(Fz, alpha, gamma))

    def lateral_force_and_derivative(self, Fz: ArrayLike, alpha: ArrayLike,
                                     gamma: ArrayLike = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """Fy0 [N] and its analytic derivative dFy0/dFz [-] (forward-mode chain rule).

        Parameters
        ----------
        Fz : array_like
            Normal load [N].
        alpha : array_like
            Slip (toe) angle [rad].
        gamma : array_like
            Camber angle [rad].

        Returns
        -------
        Fy0 : float or np.ndarray
            Lateral force [N].
        dFy0_dFz : float or np.ndarray
            Its derivative with respect to the load [-].
        """
        Fz = np.asarray(Fz, dtype=float)
        out = self._fy0(_Dual(Fz, np.ones_like(Fz)), alpha, gamma)
        shape = np.broadcast_shapes(Fz.shape, np.shape(alpha), np.shape(gamma), np.shape(out.v),
                                    np.shape(out.d))         # array coefficients broadcast too
        Fy = np.array(np.broadcast_to(out.v, shape), dtype=float)
        dFy = np.array(np.broadcast_to(out.d, shape), dtype=float)
        return _plain_float(Fy), _plain_float(dFy)

    def load_curve(self, alpha: ArrayLike, gamma: ArrayLike = 0.0) -> Callable[[ArrayLike], np.ndarray]:
        """Fy0 as a function of Fz [N] alone, for fixed alpha, gamma [rad].

        Parameters
        ----------
        alpha : array_like
            Slip (toe) angle [rad].
        gamma : array_like
            Camber angle [rad].

        Returns
        -------
        callable
            ``Fy0(Fz)``: the lateral force [N] at normal load ``Fz`` [N].
        """
        alpha = np.asarray(alpha, dtype=float)
        gamma = np.asarray(gamma, dtype=float)

        def Fy0(Fz):
            """Pure lateral force [N] at normal load ``Fz`` [N] (see :func:`load_curve`)."""
            return self._fy0(np.asarray(Fz, dtype=float), alpha, gamma)

        return Fy0


@dataclass(frozen=True, eq=False)
class MagicFormula52(_PropertyFileMF):
    """MF 5.2 / PAC2002 pure lateral force with the TNO scaling factors.

    The form of :class:`MagicFormula` with ``variant="pacejka2002"`` (Pacejka
    2002, section 4.3.2; MF-Tyre 5.2), TNO convention: slip ``alpha`` and camber
    ``gamma`` [rad] enter directly, not as tan(alpha), sin(gamma) (:theory:`tir`).  Scaling factors (default
    1): ``LFZO`` (Fz0' = Fzn*LFZO),
    ``LCY``, ``LMUY``, ``LEY``, ``LKY``, ``LHY``, ``LVY``, ``LGAY``.  With all
    of them 1 the numbers are those of the ``pacejka2002`` variant.

    Coefficient names are the package's (``pCy1`` for the file's PCY1, ``Fzn``
    for FNOMIN [N]); defaults are App. E's.  ``source`` and ``fittyp`` record
    the property file the set came from (6, 21 or 52).
    """

    Fzn: float = 4000.0
    pCy1: float = 1.193
    pDy1: float = -0.990
    pDy2: float = 0.145
    pDy3: float = -11.23
    pEy1: float = -1.003
    pEy2: float = -0.537
    pEy3: float = -0.083
    pEy4: float = -4.787
    pKy1: float = -14.95
    pKy2: float = 2.130
    pKy3: float = -0.028
    pHy1: float = 0.003
    pHy2: float = -0.001
    pHy3: float = 0.075
    pVy1: float = 0.045
    pVy2: float = -0.024
    pVy3: float = -0.532
    pVy4: float = 0.039
    LFZO: float = 1.0
    LCY: float = 1.0
    LMUY: float = 1.0
    LEY: float = 1.0
    LKY: float = 1.0
    LHY: float = 1.0
    LVY: float = 1.0
    LGAY: float = 1.0
    variant: str = "mf52"
    source: str = ""
    fittyp: int = 52
    _variants = ("mf52",)

    def _fy0(self, Fz, alpha, gamma):
        """Equations of Pacejka (2002) / MF-Tyre 5.2, pure side slip.

        Equation numbers: Pacejka (2012)'s 4.E*, in the 5.2 form.
        """
        p = self
        alpha = np.asarray(alpha, dtype=float)
        gamma_y = np.asarray(gamma, dtype=float) * p.LGAY             # gamma_y = gamma*LGAY
        Fz0p = p.Fzn * p.LFZO                                         # (4.E1)  Fz0' = Fz0*LFZO
        dfz = (Fz - Fz0p) / Fz0p                                      # (4.E2a) dfz
        SHy = (p.pHy1 + p.pHy2 * dfz) * p.LHY + p.pHy3 * gamma_y      # SHy, 5.2 form of (4.E27)
        alpha_y = alpha + SHy                                         # (4.E20)
        Cy = p.pCy1 * p.LCY                                           # (4.E21)
        mu_y = (p.pDy1 + p.pDy2 * dfz) * (1.0 - p.pDy3 * gamma_y ** 2) * p.LMUY   # (4.E23), 5.2
        Dy = mu_y * Fz                                                # (4.E22)
        Ey = ((p.pEy1 + p.pEy2 * dfz)                                 # (4.E24), 5.2 form
              * (1.0 - (p.pEy3 + p.pEy4 * gamma_y) * np.sign(_value(alpha_y))) * p.LEY)
        Ky = (p.pKy1 * Fz0p * _sin(2.0 * _atan(Fz / (p.pKy2 * Fz0p)))     # (4.E25), 5.2 form
              * (1.0 - p.pKy3 * np.abs(gamma_y)) * p.LKY)
        By = Ky / (Cy * Dy)                                           # (4.E26)
        SVy = Fz * ((p.pVy1 + p.pVy2 * dfz) * p.LVY                   # SVy, 5.2 form of (4.E29)
                    + (p.pVy3 + p.pVy4 * dfz) * gamma_y) * p.LMUY
        x = By * alpha_y
        return Dy * _sin(Cy * _atan(x - Ey * (x - _atan(x)))) + SVy   # (4.E19)


@dataclass(frozen=True, eq=False)
class MagicFormula6(_PropertyFileMF):
    """MF 6.1 / MF 6.2 pure lateral force (Pacejka 2012, eqs. 4.E19-4.E30).

    Besselink, Schmeitz and Pacejka (2010) and Pacejka, *Tire and Vehicle
    Dynamics*, 3rd ed. (2012), App. 4.  Relative to MF 5.2: ``pKy4`` replaces the
    fixed 2 of the cornering-stiffness curve, ``pKy5`` adds its camber
    dependence; PHY3 is gone and the camber stiffness Kyg0 (``pKy6``, ``pKy7``,
    scaling ``LKYC``) enters the horizontal shift; ``pEy5`` adds camber to the
    curvature; ``pPy1``-``pPy5`` act through dpi = (pi - pi0)/pi0 with the
    inflation pressure ``pi`` [Pa] (the file's INFLPRES unless set) and the
    nominal pressure ``pi0`` [Pa] (NOMPRES).

    Choices (the documentation's options, as MF-Tyre evaluates steady state):
    alpha* = tan(alpha) and gamma* = sin(gamma) (4.E3, 4.E4); no turn slip
    (zeta_i = 1); LMUY* = LMUY (LMUV, the slip-speed decay of 4.E7, is not in
    this steady model) and LMUY' = LMUY* (4.E8 with A_mu = 1, as TNO evaluates
    it); Ey is limited to 1 as 4.E24 states (MF 5.2 and the thesis form are
    not: App. E never reaches it); the small epsilons that guard 4.E26 and
    4.E27 against Fz = 0 are left out (Fz > 0 here; they change Fy by ~1e-7
    relative in implementations that keep them).  MF 6.2's pure lateral
    force differs from 6.1's only in the sign of that epsilon, so the two
    variants ``"mf61"`` and ``"mf62"`` give the same numbers.
    """

    Fzn: float
    pCy1: float
    pDy1: float
    pDy2: float
    pDy3: float
    pEy1: float
    pEy2: float
    pEy3: float
    pEy4: float
    pEy5: float
    pKy1: float
    pKy2: float
    pKy3: float
    pKy4: float
    pKy5: float
    pKy6: float
    pKy7: float
    pHy1: float
    pHy2: float
    pVy1: float
    pVy2: float
    pVy3: float
    pVy4: float
    pPy1: float
    pPy2: float
    pPy3: float
    pPy4: float
    pPy5: float
    pi: float
    pi0: float
    LFZO: float = 1.0
    LCY: float = 1.0
    LMUY: float = 1.0
    LEY: float = 1.0
    LKY: float = 1.0
    LKYC: float = 1.0
    LHY: float = 1.0
    LVY: float = 1.0
    variant: str = "mf61"
    source: str = ""
    fittyp: int = 61
    _variants = ("mf61", "mf62")

    def _fy0(self, Fz, alpha, gamma):
        """Pacejka (2012) eqs. 4.E1-4.E30, pure side slip, no turn slip."""
        p = self
        a = np.tan(np.asarray(alpha, dtype=float))                    # (4.E3)  alpha* = tan(alpha)
        g = np.sin(np.asarray(gamma, dtype=float))                    # (4.E4)  gamma* = sin(gamma)
        lmuy = p.LMUY                                                 # (4.E7), (4.E8): LMUY* = LMUY' = LMUY
        Fz0p = p.Fzn * p.LFZO                                         # (4.E1)
        dfz = (Fz - Fz0p) / Fz0p                                      # (4.E2a)
        dpi = (p.pi - p.pi0) / p.pi0                                  # (4.E2b)
        Kya = (p.pKy1 * Fz0p * (1.0 + p.pPy1 * dpi) * (1.0 - p.pKy3 * np.abs(g))      # (4.E25)
               * _sin(p.pKy4 * _atan((Fz / Fz0p) / ((p.pKy2 + p.pKy5 * g ** 2) * (1.0 + p.pPy2 * dpi))))
               * p.LKY)
        SVyg = Fz * (p.pVy3 + p.pVy4 * dfz) * g * p.LKYC * lmuy       # (4.E28)
        Kyg0 = Fz * (p.pKy6 + p.pKy7 * dfz) * (1.0 + p.pPy5 * dpi) * p.LKYC       # (4.E30)
        SHy = (p.pHy1 + p.pHy2 * dfz) * p.LHY + (Kyg0 * g - SVyg) / Kya          # (4.E27)
        SVy = Fz * (p.pVy1 + p.pVy2 * dfz) * p.LVY * lmuy + SVyg      # (4.E29)
        alpha_y = a + SHy                                             # (4.E20)
        Cy = p.pCy1 * p.LCY                                           # (4.E21)
        mu_y = ((p.pDy1 + p.pDy2 * dfz) * (1.0 + p.pPy3 * dpi + p.pPy4 * dpi ** 2)  # (4.E23)
                * (1.0 - p.pDy3 * g ** 2) * lmuy)
        Dy = mu_y * Fz                                                # (4.E22)
        Ey = ((p.pEy1 + p.pEy2 * dfz)                                 # (4.E24)
              * (1.0 + p.pEy5 * g ** 2 - (p.pEy3 + p.pEy4 * g) * np.sign(_value(alpha_y))) * p.LEY)
        Ey = _at_most_one(Ey)                                         # (4.E24): Ey <= 1
        By = Kya / (Cy * Dy)                                          # (4.E26)
        x = By * alpha_y
        return Dy * _sin(Cy * _atan(x - Ey * (x - _atan(x)))) + SVy   # (4.E19)


#: The Magic Formula classes a model may carry.
MF_CLASSES = (MagicFormula, MagicFormula52, MagicFormula6)
