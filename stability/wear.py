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

from .magic_formula import MagicFormula


class CwearWarning(UserWarning):
    """Cwear <= 0: capacity falls with load, so low force no longer causes wear."""


def wear_coefficient(nu, cr, Fn0, n, mf: MagicFormula, alpha_deg, gamma_deg, warn: bool = True):
    """Linearised wear coefficient Cwear [-] (eq. 3.22; eq. 3.51 for the quarter car).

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
        Lateral force characteristic.
    alpha_deg, gamma_deg : array_like
        Toe and camber [deg].
    warn : bool
        Issue a :class:`CwearWarning` where Cwear <= 0.
    """
    alpha = np.deg2rad(alpha_deg)
    gamma = np.deg2rad(gamma_deg)
    Fy, dFy = mf.lateral_force_and_derivative(Fn0, alpha, gamma)
    dabs = np.sign(Fy) * dFy          # d|Fy|/dFz
    c = nu * cr * dabs * np.asarray(Fn0, dtype=float) ** n
    if warn and np.any(c <= 0):
        warnings.warn(
            "Cwear <= 0: the lateral force capacity falls with load at this operating point, "
            "so in the linear model low normal force no longer causes wear", CwearWarning,
            stacklevel=2)
    return float(c) if np.ndim(c) == 0 else c
