"""Sensitivities of the roots and the bands by the implicit-function theorem.

The k-spot root solves G(s; p, V) = 1 - e^(-2*pi*s)*mu(s; p, V) = 0 (MODEL.md
section 7), so for any parameter theta

    ds/dtheta = -G_theta/G_s = mu_theta / (2*pi*mu - mu_s).

* mu_s is analytic (:meth:`~stability.characteristic.DelaySystem.mu_and_derivative`);
* the speed enters only through lambda = Omega*s with Omega proportional to V, so
  mu_V = mu_s*s/V exactly;
* a model parameter's partial mu_p at fixed s is a central difference of mu in the
  parameter (mu is smooth in every parameter: accurate to ~1e-10 relative).  The
  root and both difference points come from one
  :class:`~stability.characteristic.DelaySystem` over the three parameter values.

:func:`band_sensitivities` gives, for every band of a map,
d v_edge/dp = -(dRe s/dp)/(dRe s/dV) at each exact edge and
d(peak growth)/dp = 2*pi*e^(2*pi*Re s)*dRe s/dp at the peak (envelope theorem:
dRe s/dV = 0 there).
"""
from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from .characteristic import TWO_PI, DelaySystem
from .magic_formula import MF_KEYS
from .parameters import check_key
from .roots import chain_root

__all__ = ["root_sensitivity", "root_sensitivities", "BandSensitivity", "band_sensitivities",
           "REL_STEP"]

REL_STEP = 1e-6        # relative step of the central difference in a parameter
ANGLE_STEP_MIN = 1e-3  # deg: smallest absolute step for toe and camber (their reference may be 0)


def _step(name: str, p: np.ndarray) -> np.ndarray:
    return REL_STEP * np.maximum(np.abs(p), ANGLE_STEP_MIN if name in ("alpha", "gamma") else 1e-12)


def root_sensitivities(model, speed, k, parameter: str | None = None):
    """Roots s_k and their derivatives for arrays of (speed, k) [and parameter values].

    Parameters
    ----------
    model : TyreModel or QuarterCarModel
        Scalar parameters, or (with ``parameter``) ``parameter`` given as an array that
        broadcasts against ``speed`` and ``k``.
    speed : array_like
        Forward speed [km/h].
    k : array_like of int
        Spot numbers.
    parameter : str, optional
        Thesis symbol of the parameter to differentiate by.

    Returns
    -------
    s, ds_dV, ds_dp : complex ndarrays
        The roots [1/rad], ds/dV [1/rad per km/h] and ds/dp [1/rad per unit of the
        parameter] (None without ``parameter``), shape broadcast(parameter, speed, k).
    """
    speed = np.asarray(speed, dtype=float)
    k = np.asarray(k)
    if parameter is None:
        sysm = DelaySystem(model, speed)
        s = chain_root(sysm, speed, k)
        shape = s.shape
        rows = np.broadcast_to(np.arange(sysm.size).reshape(sysm.shape), shape).ravel()
        mu, dmu = sysm.mu_and_derivative(s.ravel(), rows)
        V = np.broadcast_to(speed, shape).ravel()
        ds_dV = (s.ravel() / V) * dmu / (TWO_PI * mu - dmu)
        return s, ds_dV.reshape(shape), None
    check_key(parameter, model.kind)
    owner = model.mf if parameter in MF_KEYS else model
    p = np.asarray(model.cwear if parameter == "Cwear" else getattr(owner, parameter), dtype=float)
    h = _step(parameter, p)
    stacked = np.stack(np.broadcast_arrays(p, p - h, p + h))        # (3,) + pshape
    trio = model._variant(**{parameter: stacked.reshape(stacked.shape + (1,) * speed.ndim)})
    sysm = DelaySystem(trio, speed)               # one system: the value and both difference points
    s0 = chain_root(sysm, speed, k)[0]
    shape = s0.shape
    s = s0.ravel()
    base = sysm.size // 3
    rows0 = np.broadcast_to(np.arange(base).reshape(sysm.shape[1:]), shape).ravel()
    mu, dmu = sysm.mu_and_derivative(s, rows0)
    mu_m = sysm.mu(s, rows0 + base)
    mu_p = sysm.mu(s, rows0 + 2 * base)
    hh = np.broadcast_to(h.reshape(h.shape + (1,) * speed.ndim), shape).ravel()
    Gs = TWO_PI * mu - dmu
    ds_dp = (mu_p - mu_m) / (2.0 * hh) / Gs
    V = np.broadcast_to(speed, shape).ravel()
    ds_dV = (s / V) * dmu / Gs
    return s0, ds_dV.reshape(shape), ds_dp.reshape(shape)


def root_sensitivity(model, speed: float, k: int, parameter: str | None = None):
    """The k-spot root and its derivatives by the implicit-function theorem.

    Parameters
    ----------
    model : TyreModel or QuarterCarModel (scalar parameters)
    speed : float
        Forward speed [km/h].
    k : int
        Spot number.
    parameter : str, optional
        Thesis symbol of a model parameter.

    Returns
    -------
    (s, ds_dV, ds_dp) : complex
        s [1/rad], ds/dV [1/rad per km/h] and ds/dp [1/rad per unit of the parameter;
        None if no parameter is given].
    """
    s, dv, dp = root_sensitivities(model, float(speed), int(k), parameter)
    return complex(s), complex(dv), (None if dp is None else complex(dp))


@dataclass
class BandSensitivity:
    """How one band moves with a parameter.

    Attributes
    ----------
    k : int
        Spot number.
    v_from, v_to : float
        Band edges [km/h].
    dv_from, dv_to : float or None
        d(edge speed)/dp [km/h per unit of the parameter]; None for an open edge.
    max_growth_per_rev : float
        Peak growth per revolution [-].
    dgrowth : float
        d(peak growth per revolution)/dp [per unit of the parameter].
    """

    k: int
    v_from: float
    v_to: float
    dv_from: float | None
    dv_to: float | None
    max_growth_per_rev: float
    dgrowth: float


def band_sensitivities(stab_map, parameter: str) -> list:
    """d(edge speed)/dp and d(peak growth)/dp for every band of a stability map.

    Parameters
    ----------
    stab_map : StabilityMap
    parameter : str
        Thesis symbol of a model parameter.

    Returns
    -------
    list of BandSensitivity, one per band (all evaluated in one batch).
    """
    model = stab_map.model
    check_key(parameter, model.kind)
    bands = stab_map.bands
    if not bands:
        return []
    V = np.array([[b.v_from, b.v_to, b.v_max_growth] for b in bands])
    K = np.array([[b.k] * 3 for b in bands])
    _, sv, sp = root_sensitivities(model, V, K, parameter)
    out = []
    for i, b in enumerate(bands):
        edge = lambda j, is_open: None if is_open else float(-sp[i, j].real / sv[i, j].real)
        dg = TWO_PI * math.exp(TWO_PI * b.max_re) * float(sp[i, 2].real)
        out.append(BandSensitivity(k=b.k, v_from=b.v_from, v_to=b.v_to,
                                   dv_from=edge(0, b.open_from), dv_to=edge(1, b.open_to),
                                   max_growth_per_rev=b.max_growth_per_rev, dgrowth=dg))
    return out
