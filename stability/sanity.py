"""One-line warnings for inputs that are legal but almost certainly not what the user meant.

* a vehicle whose contact stiffness K has K(0) < 0 or K(inf) < 0 (a contact that pulls the
  road instead of pushing it: :theory:`general-loop`'s K is the force per unit height, N/m),
  or whose phase makes every spot number unstable (Re K(j*W) < 0 at every frequency: to
  first order Re s_k ~ -kappa*Re K(j*Omega*k)/(2*pi) > 0 for every k at every speed);
* ``patch_pressure`` without ``patch_length`` (a point contact has no pressure shape);
* a parameter the user set that the chosen model ignores (e.g. ``nu`` and the Magic
  Formula under Sueoka's law with ``uniform_wear``; everything of the wear law when
  ``Cwear`` or ``kappa`` is pinned).

:func:`sanity_warnings` returns the lines; :func:`warn_sanity` issues them as
:class:`SanityWarning` (the commands print each once, on stderr).
"""
from __future__ import annotations

import warnings

import numpy as np

__all__ = ["SanityWarning", "sanity_warnings", "warn_sanity", "warn_model", "ignored_parameters"]

#: Frequencies [rad/s] at which a vehicle's Re K(j*W) is sampled for the phase check:
#: 0.1 rad/s to 1e6 rad/s (far beyond any tyre or wheelset mode).
PHASE_GRID = np.geomspace(1e-1, 1e6, 2001)


class SanityWarning(UserWarning):
    """A legal input that is almost certainly a mistake."""


def ignored_parameters(model, names) -> list:
    """The names among ``names`` that the model's computation does not use.

    Parameters
    ----------
    model : TyreModel, QuarterCarModel or VehicleModel
    names : iterable of str
        Parameters the user set.

    Returns
    -------
    list of (str, str)
        (name, why) for each ignored one.
    """
    from .parameters import MF_KEYS
    mf = set(MF_KEYS) | set(getattr(getattr(model, "mf", None), "coefficients", dict)()) | {"mf_variant"}
    law = getattr(model, "wear_law", "veen")
    pinned = getattr(model, "Cwear", None) is not None or getattr(model, "kappa_pin", None) is not None
    out = []
    for name in names:
        why = None
        if pinned and (name in mf or name in ("nu", "n", "alpha", "gamma", "uniform_wear", "a_s",
                                               "a_c", "wear_law")):
            why = "the wear coefficient is pinned (Cwear or kappa)"
        elif law == "sueoka" and getattr(model, "uniform_wear", None) is not None \
                and (name in mf or name in ("nu", "alpha", "gamma")):
            why = "Sueoka's law with uniform_wear takes kappa = n*U0/Fn0 from the tread life"
        elif law == "sueoka" and name in mf:
            why = "Sueoka's law does not use the Magic Formula"
        elif name in getattr(model, "unused_parameters", {}):
            why = model.unused_parameters[name]
        if why:
            out.append((name, why))
    return out


def sanity_warnings(model, user_set=()) -> list:
    """The one-line warnings for ``model`` and the parameters the user set.

    Parameters
    ----------
    model : TyreModel, QuarterCarModel or VehicleModel
        Scalar parameters.
    user_set : iterable of str
        Names the user set explicitly (``--set``), checked for being ignored.

    Returns
    -------
    list of str
    """
    out = []
    user_set = list(user_set)
    if model.entered_as_K:                          # a user's K: check its sign and phase
        m = model.m
        diag = lambda K: np.real(np.diagonal(np.asarray(K, complex).reshape(-1, m, m), axis1=-2, axis2=-1))
        for what, value in (("K(0)", diag(model.K(0.0))[0]), ("K(inf)", diag(model.K_inf)[0])):
            for i in np.flatnonzero(value < 0):
                which = what if m == 1 else f"{what}_{i + 1}{i + 1}"
                out.append(f"the contact stiffness has {which} = {value[i]:.4g} N/m < 0: the contact "
                           "would pull on the road; K is the force per unit height (N/m, a spring "
                           "is positive) - check its sign")
        re = diag(model.K(1j * PHASE_GRID))
        if np.all(re < 0):
            out.append("Re K(j*W) < 0 at every frequency 0.1..1e6 rad/s"
                       + (" on every track" if m > 1 else "")
                       + ": every spot number is unstable at every speed; check the sign and phase of K")
    if "patch_pressure" in user_set and not float(np.max(getattr(model, "patch_length", 0.0))) > 0:
        out.append("patch_pressure has no effect without patch_length (a point contact); "
                   "set patch_length [m] too")
    for name, why in ignored_parameters(model, user_set):
        out.append(f"--set {name} is ignored: {why}")
    return out


def warn_model(model) -> None:
    """The library's own warnings about a model, issued once by every computation that shows
    bands (map, chart, locus, report): a user's K of the wrong sign or phase
    (:func:`sanity_warnings`) and a wear coefficient far from a real tread's
    (:func:`stability.calibration.warn_wear_rate`).

    Parameters
    ----------
    model : model
        Any model with scalar parameters.
    """
    from .calibration import warn_wear_rate
    warn_sanity(model)
    warn_wear_rate(model)


def warn_sanity(model, user_set=()) -> None:
    """Issue every line of :func:`sanity_warnings` as a :class:`SanityWarning`.

    Parameters
    ----------
    model : TyreModel, QuarterCarModel or VehicleModel
    user_set : iterable of str
        Names the user set explicitly.
    """
    for line in sanity_warnings(model, user_set):
        warnings.warn(line, SanityWarning, stacklevel=2)
