"""Magic Formula, pure lateral force (thesis App. B, SWIFT data App. E).

The thesis form (default) and the Pacejka 2002 (MF 5.2) form differ in two
places (MODEL.md section 3):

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
from typing import Literal

import numpy as np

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
            raise ValueError(
                f"mf_variant = {self.variant!r} is not allowed; use 'thesis' or 'pacejka2002'")

    def replace(self, **changes) -> "MagicFormula":
        """Return a copy with the given coefficients changed."""
        return _dc_replace(self, **changes)

    def coefficients(self) -> dict:
        """The coefficients as a plain dict (variant excluded)."""
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name != "variant"}

    # ------------------------------------------------------------------
    def lateral_force(self, Fz, alpha, gamma=0.0):
        """Pure lateral force Fy0 [N] (App. B).

        Parameters
        ----------
        Fz : array_like
            Normal load [N].
        alpha : array_like
            Slip (toe) angle [rad].
        gamma : array_like
            Camber angle [rad].
        """
        return self.load_curve(alpha, gamma)(Fz)

    def load_curve(self, alpha, gamma=0.0):
        """Fy0 as a function of Fz [N] alone, for fixed alpha, gamma [rad].

        The terms that do not depend on Fz are folded into constants once (the
        simulator calls the returned function on every revolution); each term is
        the App. B formula written as a polynomial in Fz, e.g.
        Dy = Fz*(pDy1 + pDy2*dfz)*(1 - pDy3*gamma^2) = Fz*(d0 + d1*Fz), and
        sin(2*atan(q)) = 2q/(1 + q^2).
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

    def lateral_force_and_derivative(self, Fz, alpha, gamma=0.0):
        """Fy0 [N] and its analytic derivative dFy0/dFz [-] (App. F).

        Parameters as in :meth:`lateral_force`.  Returns a tuple ``(Fy0, dFy0_dFz)``.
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
