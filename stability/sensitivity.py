"""Sensitivities of the roots and the bands by the implicit-function theorem.

The k-spot root solves G(s; p, V) = 1 - e^(-2*pi*s)*mu(s; p, V) = 0 (:theory:`wear-loop`), so for any
parameter theta

    ds/dtheta = -G_theta/G_s = mu_theta / (2*pi*mu - mu_s).

* mu_s is analytic (:meth:`~stability.characteristic.WearLoopBatch.mu_and_derivative`);
* the speed enters only through lambda = Omega*s with Omega proportional to V, so
  mu_V = mu_s*s/V exactly;
* a model parameter's partial mu_p at fixed s is a central difference of mu in the
  parameter (mu is smooth in every parameter: accurate to ~1e-10 relative).  The
  root and both difference points come from one
  :class:`~stability.characteristic.WearLoopBatch` over the three parameter values.

:func:`band_sensitivities` gives, for every band of a map,
d v_edge/dp = -(dRe s/dp)/(dRe s/dV) at each exact edge and
d(peak growth)/dp = 2*pi*e^(2*pi*Re s)*dRe s/dp at the peak (envelope theorem:
dRe s/dV = 0 there).
"""
from __future__ import annotations

from dataclasses import dataclass
import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .characteristic import TWO_PI, WearLoopBatch
from .roots import chain_root

if TYPE_CHECKING:
    from .models import QuarterCarModel, TyreModel
    from .sweep import StabilityMap

__all__ = ["root_sensitivity", "root_sensitivities", "BandSensitivity", "band_sensitivities",
           "REL_STEP"]

REL_STEP = 1e-6        # relative step of the central difference in a parameter
ANGLE_STEP_MIN = 1e-3  # deg: smallest absolute step for toe and camber (their reference may be 0)
STEP_FLOOR = 1e-12     # smallest |p| the relative step is taken of, for other parameters at 0


def _step(name: str, p: np.ndarray) -> np.ndarray:
    """Central-difference step for parameter ``name`` at value(s) ``p`` (its own unit)."""
    return REL_STEP * np.maximum(np.abs(p), ANGLE_STEP_MIN if name in ("alpha", "gamma") else STEP_FLOOR)


def root_sensitivities(model: TyreModel | QuarterCarModel, speed: ArrayLike, k: ArrayLike,
                       parameter: str | None = None) -> tuple:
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
        parameter; per deg for alpha, gamma] (None without ``parameter``), shape
        broadcast(parameter, speed, k).

    Raises
    ------
    ParameterError
        If ``parameter`` is not a parameter of the model.
    ConvergenceError
        If the wear-chain Newton does not converge.
    """
    speed = np.asarray(speed, dtype=float)
    k = np.asarray(k)
    if parameter is None:
        sysm = WearLoopBatch(model, speed)
        s = chain_root(sysm, speed, k)
        shape = s.shape
        rows = np.broadcast_to(np.arange(sysm.size).reshape(sysm.shape), shape).ravel()
        mu, dmu = sysm.mu_and_derivative(s.ravel(), rows)
        V = np.broadcast_to(speed, shape).ravel()
        ds_dV = (s.ravel() / V) * dmu / (TWO_PI * mu - dmu)
        return s, ds_dV.reshape(shape), None
    model.check_parameter(parameter)
    owner = model.mf if parameter in model.mf.coefficients() else model
    p = np.asarray(model.cwear if parameter == "Cwear" else getattr(owner, parameter), dtype=float)
    h = _step(parameter, p)
    stacked = np.stack(np.broadcast_arrays(p, p - h, p + h))        # (3,) + pshape
    trio = model.replace_unchecked(**{parameter: stacked.reshape(stacked.shape + (1,) * speed.ndim)})
    sysm = WearLoopBatch(trio, speed)               # one system: the value and both difference points
    s0 = chain_root(sysm, speed, k)[0]
    shape = s0.shape
    s = s0.ravel()
    base = sysm.size // 3
    rows0 = np.broadcast_to(np.arange(base).reshape(sysm.shape[1:]), shape).ravel()
    mu, dmu = sysm.mu_and_derivative(s, rows0)
    mu_m = sysm.wear_term(s, rows0 + base)          # mu - 1: no cancellation against the 1
    mu_p = sysm.wear_term(s, rows0 + 2 * base)
    hh = np.broadcast_to(h.reshape(h.shape + (1,) * speed.ndim), shape).ravel()
    Gs = TWO_PI * mu - dmu
    ds_dp = (mu_p - mu_m) / (2.0 * hh) / Gs
    V = np.broadcast_to(speed, shape).ravel()
    ds_dV = (s / V) * dmu / Gs
    return s0, ds_dV.reshape(shape), ds_dp.reshape(shape)


def root_sensitivity(model: TyreModel | QuarterCarModel, speed: float, k: int,
                     parameter: str | None = None) -> tuple:
    """The k-spot root and its derivatives by the implicit-function theorem.

    ds/dtheta = mu_theta / (2*pi*mu - mu_s) (module docstring; :theory:`wear-loop`).

    Parameters
    ----------
    model : TyreModel or QuarterCarModel
        Scalar parameters.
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

    Raises
    ------
    ParameterError
        If ``parameter`` is not a parameter of the model.
    ConvergenceError
        If the wear-chain Newton does not converge.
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


def band_sensitivities(stab_map: StabilityMap, parameter: str) -> list[BandSensitivity]:
    """d(edge speed)/dp and d(peak growth)/dp for every band of a stability map.

    Parameters
    ----------
    stab_map : StabilityMap
        The map whose bands are differentiated (speeds in km/h).
    parameter : str
        Thesis symbol of a model parameter.

    Returns
    -------
    list of BandSensitivity
        One per band (all evaluated in one batch); edge derivatives in km/h per unit
        of the parameter, growth derivatives in [-] per unit.

    Raises
    ------
    ParameterError
        If ``parameter`` is not a parameter of the model.
    ConvergenceError
        If the wear-chain Newton does not converge.
    """
    model = stab_map.model
    model.check_parameter(parameter)
    bands = [b for b in stab_map.bands if b.branch == "chain"]     # the implicit-function theorem
    # here differentiates the wear-chain root; off-chain bands have no s_k to differentiate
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
