"""Characteristic roots of the delay models: fast, complete and certified.

Roots of det A(s) = 0 (:theory:`wear-loop`) in the region
sigma_min <= Re s <= sigma_max, |Im s| < kmax + 0.5, for one speed or an array
of speeds (and parameter arrays) at once.  :func:`find_roots` runs four stages,
each vectorised over the whole batch:

1. **wear chain** (:func:`chain_stage`): one root near every integer k,
   s_k = j*k + t_k, started at the first-order estimate t_k = Log(mu(j*k))/(2*pi)
   and refined by Newton's method on G(t) = 2*pi*t - Log(1 + w(j*k + t)), w = mu - 1
   the wear term (the shift by j*k is exact and keeps e^(-2*pi*s) accurate at large
   k; every term of G is of the size of w, so t keeps its relative digits however
   small kappa is: a real wear rate has |w| ~ 1e-13).  k = 0 is the real
   root; for the quarter car it is the structural root s = 0 (H(0) = 1 exactly),
   exactly neutral and never counted as unstable;
2. **mechanical roots** (:func:`mechanical_stage`): near the zeros of det M (damped
   modes), refined by Newton's method on D(s) - e^(-2*pi*s)*N(s);
3. **certification** (:func:`certify_stage`, :mod:`stability.certify`): every root
   is proven to be the only zero in a disc of radius rho < |Re s| (Rouche in double
   precision, with rounding bounds relative to the wear term, so Re s ~ 1e-13 at
   |w| ~ 1e-13 is proven); where double precision cannot decide, the root is polished with
   Newton in mpmath at ``dps`` digits and proven with an interval Krawczyk test.
   A polish that does not converge marks the row failed (never a traceback);
4. **completeness** (:func:`completeness_stage`): the number of zeros in the region
   is proven and must equal the number of roots found.  By default strip by strip:
   Rouche's theorem on every unit strip |Im s - k| < 1/2 against
   g0 = 1 - mu(j*k)*e^(-2*pi*s) (:func:`stability.wearloop.strips.strip_counts`, rigorous
   bounds, no sampling).  Rows where those bounds do not hold (a lightly damped
   mode next to a strip edge, a large Cwear) fall back to the argument principle on
   the region's boundary (:func:`stability.wearloop.contour.region_count`).  With the list
   proven complete and every sign proven, the counts rhp_upper, rhp_real, rhp_total
   (:theory:`conventions`) follow from the certified roots; ``count="contour"`` takes
   them from the argument principle on the right half of the region instead.
   A row that none of this proves (a root lost next to a resonance at a large
   Cwear) is solved again by the general solver :func:`stability.delay.delay_roots`
   (point contact), and its complete, certified list replaces the row's.

The right edge sigma_max lies beyond the proven bound
Re s <= ln(1 + |Cwear|*(1 + sup|H(j*w)|))/(2*pi) (from |e^(2*pi*s)| = |mu(s)|
and the maximum modulus principle for the stable mechanics).

Cwear = 0 exactly is answered directly: mu = 1, every chain root is exactly
s = j*k (neutral: the wear neither grows nor decays) and the mechanical roots are
the poles themselves.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .characteristic import TWO_PI, WearLoopBatch
from .errors import ParameterError
from .parameters import KMAX_LIMIT, check_kmax  # noqa: F401 (KMAX_LIMIT re-exported)
from .rootset import RootSet, concat_rootsets
from .wearloop.bound import UNDAMPED_SIGMA, UNDAMPED_TOL, sup_H  # noqa: F401 (re-exported)
from .wearloop.chain import ChainStage, chain_root, chain_stage  # noqa: F401 (re-exported)
from .wearloop.completeness import CompletenessStage, completeness_stage, count_roots_found
from .status import Failure, Reason
from .wearloop.fallback import fallback_applies, general_fallback
from .wearloop.mechanical import (DUPLICATE_DISTANCE, MechanicalStage,  # noqa: F401 (re-exported)
                                  duplicate_mechanical, mechanical_stage)
from .wearloop.proofs import CertifyStage, certify_stage  # noqa: F401 (re-exported)

if TYPE_CHECKING:
    from .models import QuarterCarModel, TyreModel

__all__ = ["find_roots", "chain_root", "RootSet", "KMAX_LIMIT", "BLOCK"]

BLOCK = 1024              # batch rows per block: keeps the work arrays in memory and cache
SIGMA_RIGHT_MIN = 0.2     # right edge of the region at least this far right [1/rad]
DPS_MIN = 30              # mpmath digits below which a certificate near Re s ~ 1e-6 is not trusted
#: The default decimal digits of every mpmath computation of a root search (``dps``).
DPS_DEFAULT = 40


# --------------------------------------------------------------------- the entry point
def _residual(sysm, s, rows):
    """|det A(s)| relative to the size of its two terms."""
    N, _, D, _ = sysm.numerator(s, rows)
    E = np.exp(-TWO_PI * s)
    with np.errstate(invalid="ignore"):
        return np.abs(E * N - D) / (np.abs(E * N) + np.abs(D))


def _check_arguments(speed, kmax, sigma_min, method, dps, count):
    if method not in ("numpy", "mpmath"):
        raise ParameterError(f"method must be 'numpy' or 'mpmath', got {method!r}")
    if count not in ("strips", "contour"):
        raise ParameterError(f"count must be 'strips' or 'contour', got {count!r}")
    check_kmax(kmax)
    if not dps >= DPS_MIN:
        raise ParameterError(f"dps = {dps} is outside the allowed range >= {DPS_MIN}")
    if not (np.isfinite(sigma_min) and sigma_min < 0):
        raise ParameterError(f"sigma_min = {sigma_min} must be a finite negative number")
    speed_arr = np.asarray(speed, dtype=float)
    if np.any(~np.isfinite(speed_arr)) or np.any(speed_arr <= 0):
        raise ParameterError("speed must be finite and > 0 km/h")
    return speed_arr


def find_roots(model: TyreModel | QuarterCarModel | WearLoopBatch, speed: ArrayLike, kmax: int = 15,
               sigma_min: float = -0.05, sigma_max: float | None = None,
               method: str = "numpy", dps: int = DPS_DEFAULT, cwear: ArrayLike | None = None,
               check: bool = True, count: str = "strips") -> RootSet:
    """Characteristic roots in the region, certified, with proven counts.

    The four stages of the module docstring (:theory:`conventions, wear-loop`).

    Parameters
    ----------
    model : TyreModel, QuarterCarModel or WearLoopBatch
        The model; a :class:`~stability.characteristic.WearLoopBatch` built before is
        reused at these speeds (its physical coefficients rescaled, nothing rebuilt).
    speed : array_like
        Forward speed(s) [km/h]; broadcasts against array parameters of the model.
    kmax : int
        Highest spot number, an integer 1 .. 200; the region is |Im s| < kmax + 0.5.
    sigma_min : float
        Left edge of the region [1/rad].  The default -0.05 holds the whole wear
        chain; move it left to include damped mechanical modes.
    sigma_max : float, optional
        Right edge [1/rad]; default max(2*bound, 0.2) beyond the proven bound on Re s.
    method : {"numpy", "mpmath"}
        "numpy": double precision, mpmath only where precision decides.
        "mpmath": every root polished by Newton in mpmath at ``dps`` digits and
        proven by the interval Krawczyk test.
    dps : int
        Decimal digits for the mpmath work (30 or more).
    cwear : array_like, optional
        Pin the wear coefficient [-] (models only).
    check : bool
        Prove completeness and the counts.  Without it the count fields are -1 and
        nothing checks that the list is complete.
    count : {"strips", "contour"}
        How completeness is proven: Rouche's theorem per unit strip (default, rows
        where its bounds fail fall back to the contour) or the argument principle on
        the region's boundary for every row (then the RHP counts come from the
        argument principle on the right half, independently of the list).

    Returns
    -------
    RootSet
        Roots [1/rad], certificates and counts; rows with numerical trouble are
        marked ``failed`` with ``messages`` (no exception).

    Raises
    ------
    ParameterError
        For arguments outside their ranges, ``cwear`` given with a WearLoopBatch, or
        mechanics with a pole right of the imaginary axis (an unstable vehicle; poles on
        the axis, undamped modes, are legal: Routh's exact test proves them left of the
        line Re s = UNDAMPED_SIGMA that then bounds Re s).
    """
    speed_arr = _check_arguments(speed, kmax, sigma_min, method, dps, count)
    kmax = int(kmax)
    if isinstance(model, WearLoopBatch):
        if cwear is not None:
            raise ParameterError("cwear cannot be pinned on a WearLoopBatch; pin it on the model")
        whole = model.at_speeds(speed_arr)
    else:
        whole = WearLoopBatch(model, speed_arr, cwear)
    if sigma_max is not None and not (np.isfinite(sigma_max) and sigma_max > 0):
        raise ParameterError(f"sigma_max = {sigma_max} must be a finite positive number")
    if whole.m > 1:                       # the matrix structure (several tracks)
        return _several_tracks(whole, speed_arr, kmax, method, check)
    bound, unstable_mech = sup_H(whole)
    if np.any(unstable_mech):
        raise ParameterError(_unstable_message(whole, unstable_mech))
    if sigma_max is not None and np.any(sigma_max <= bound):
        raise ParameterError(f"sigma_max = {sigma_max} must exceed the proven bound "
                             f"{bound.max():.3g} on Re s")
    parts = []
    for i in range(0, whole.size, BLOCK):
        rows = np.arange(i, min(i + BLOCK, whole.size))
        sysm = whole if whole.size <= BLOCK else whole.subset(rows)
        sR = (np.maximum(2.0 * bound[rows], SIGMA_RIGHT_MIN) if sigma_max is None
              else np.full(rows.size, float(sigma_max)))
        parts.append(_solve(sysm, kmax, sigma_min, sR, bound[rows], method, dps, check, count))
    rs = concat_rootsets(parts) if len(parts) > 1 else parts[0]
    return rs.reshaped(whole.shape)


def _several_tracks(batch, speed, kmax, method, check) -> RootSet:
    """Several tracks: equal radii by the matrix stages, unequal radii by the general engine."""
    if method != "numpy":
        raise ParameterError("method = 'mpmath' polishes the roots of one track; several tracks are "
                             "certified in double precision with rounding bounds (method = 'numpy')",
                             name="method")
    if speed.ndim > 1:
        raise ParameterError("several-track speeds must be a 1-D array [km/h]", name="speed")
    if batch.equal_radii:
        from .tracks_roots import matrix_roots
        return matrix_roots(batch, np.ravel(speed), kmax, count=check)
    from .tracks_unequal import unequal_roots
    return unequal_roots(batch.model, np.ravel(speed), kmax)


def _unstable_message(sysm, unstable):
    """Name the pole of K (a zero of det M) that makes the mechanics unstable, in rad/s."""
    poles = np.broadcast_to(sysm.physical_poles(), sysm.shape + sysm.physical_poles().shape[-1:])
    p = poles.reshape(sysm.size, -1)[np.flatnonzero(unstable)[0]]
    worst = p[np.argmax(p.real)]
    return (f"K (the mechanics, det M) has a pole right of the imaginary axis at "
            f"lambda = {worst.real:.6g}{worst.imag:+.6g}j rad/s (Routh's test): the vehicle is "
            f"unstable (a mode grows without any wear) and its roots are not counted; poles on "
            f"the axis (undamped modes) are legal")


def _solve(sysm, kmax, sigma_min, sR, bound, method, dps, check, count) -> RootSet:
    """The four stages on one flat block of rows."""
    B = sysm.size
    K = kmax + 0.5
    chain = chain_stage(sysm, kmax)
    mech = mechanical_stage(sysm, sigma_min, K, chain.roots)
    proofs = certify_stage(sysm, chain, mech, method, dps)
    messages = {b: list(v) for b, v in proofs.messages.items()}
    notes: dict = {}
    failed = np.zeros(B, bool)
    for b in messages:
        failed[b] = True
    for b in np.flatnonzero(~chain.converged.all(axis=1)):
        failed[b] = True
        ks = np.flatnonzero(~chain.converged[b])
        messages.setdefault(b, []).append(Failure(
            Reason.NEWTON, "Newton did not converge for the wear-chain root(s) k = "
            + ", ".join(str(int(x)) for x in ks[:5]), int(ks[0])))
    fin = np.isfinite(proofs.mechanical)
    # A mechanical start whose Newton did not converge found no root: it is dropped, and the
    # completeness proof decides whether a root is missing (then the row fails there).
    lost = fin & ~mech.converged & ~proofs.mechanical_certified
    if lost.any():
        proofs.mechanical[lost] = np.nan
        fin = np.isfinite(proofs.mechanical)
        for b in np.flatnonzero(lost.any(axis=1)):
            notes.setdefault(b, []).append("a mechanical Newton start did not converge; the "
                                           "completeness proof accounts for every root")
    # Two starts may converge to one root: a lightly damped mode and the wear chain merge
    # near j*k when Cwear is large.  A mechanical start that found a chain root (or a root
    # another mechanical start found, or a point inside a chain root's certified disc, which
    # holds exactly one zero) is dropped; the completeness proof then decides whether a
    # root is missing.  Two chain roots on one root leave a branch without its root: a failure.
    dup_mech = duplicate_mechanical(proofs.chain, np.where(fin, proofs.mechanical, np.nan),
                                     np.where(proofs.chain_certified, proofs.chain_radius, 0.0))
    if dup_mech.any():
        proofs.mechanical[dup_mech] = np.nan
        proofs.mechanical_certified[dup_mech] = False
        fin = np.isfinite(proofs.mechanical)
        for b in np.flatnonzero(dup_mech.any(axis=1)):
            notes.setdefault(b, []).append("a mechanical start converged to a root found already "
                                           "(a mode merged with the wear chain); counted once")
    ch = proofs.chain
    dist = np.abs(ch[:, :, None] - ch[:, None, :])
    idx = np.arange(ch.shape[1])
    dist[:, idx, idx] = np.inf
    dup = np.nanmin(np.where(np.isnan(dist), np.inf, dist), axis=(1, 2)) < DUPLICATE_DISTANCE
    for b in np.flatnonzero(dup):
        failed[b] = True
        messages.setdefault(b, []).append(Failure(Reason.DUPLICATE,
                                                  "two wear-chain starts converged to the same root"))
    if check:
        comp = completeness_stage(sysm, chain, mech, proofs, sigma_min, sR, bound, kmax, count,
                                  dps if method == "mpmath" else DPS_DEFAULT)
        for b, v in comp.messages.items():
            failed[b] = True
            messages.setdefault(b, []).extend(v)
        for b, v in comp.notes.items():
            notes.setdefault(b, []).extend(v)
    else:
        m1 = np.full(B, -1)
        comp = CompletenessStage(strip_count=np.full((B, kmax + 1), -1),
                                 strip_found=np.full((B, kmax + 1), -1),
                                 region_count=m1, roots_found=count_roots_found(proofs, sigma_min, sR),
                                 rhp_upper=m1.copy(),
                                 rhp_real=m1.copy(), rhp_total=m1.copy(), contour_points=np.zeros(B, int),
                                 row_method=np.full(B, "none", dtype=object), messages={}, notes={})
    if check and not sysm.has_patch:
        redo = [b for b in np.flatnonzero(failed) if fallback_applies(messages.get(b, []))]
        if redo:
            proofs = general_fallback(sysm, redo, proofs, comp, chain, failed, messages, notes,
                                       sigma_min, sR, K)
            fin = np.isfinite(proofs.mechanical)
    neutral_rows = np.flatnonzero(sysm.wear_free)
    for b in neutral_rows:
        notes.setdefault(b, []).append("Cwear = 0: every wear-chain root is exactly s = j*k "
                                       "(neutral: no harmonic grows or decays)")
    rows2 = np.repeat(np.arange(B), kmax + 1)
    chain_res = _residual(sysm, proofs.chain.ravel(), rows2).reshape(B, kmax + 1)
    chain_res[chain.neutral] = 0.0
    mres = np.full(proofs.mechanical.shape, np.nan)
    if fin.any():
        mres[fin] = _residual(sysm, proofs.mechanical[fin],
                              np.broadcast_to(np.arange(B)[:, None], fin.shape)[fin])
    B1 = (B, kmax + 1, 1)
    nmech = proofs.mechanical.shape[1]
    return RootSet(
        speeds=sysm.speed.copy(), k=np.arange(kmax + 1), tracks=1,
        branch_roots=proofs.chain.reshape(B1), branch_certified=proofs.chain_certified.reshape(B1),
        branch_radius=proofs.chain_radius.reshape(B1), branch_residual=chain_res.reshape(B1),
        branch_dps=proofs.chain_dps.reshape(B1), branch_neutral=chain.neutral.reshape(B1),
        branch_cluster=np.zeros(B1, bool), branch_modes=np.ones((B, kmax + 1, 1, 1), complex),
        mechanical=proofs.mechanical, mechanical_certified=proofs.mechanical_certified,
        mechanical_radius=np.full(proofs.mechanical.shape, np.nan), mechanical_residual=mres,
        mechanical_modes=np.where(np.isfinite(proofs.mechanical), 1.0 + 0j, np.nan + 0j).reshape(B, nmech, 1),
        structural_zero=sysm.structural_zero,
        rhp_upper=comp.rhp_upper, rhp_real=comp.rhp_real, rhp_total=comp.rhp_total,
        region_count=comp.region_count, roots_found=comp.roots_found,
        strip_counts=np.where(comp.row_method[:, None] == "strips", comp.strip_count, -1),
        strip_found=np.where(comp.row_method[:, None] == "strips", comp.strip_found, -1), failed=failed,
        failures={(int(b),): v for b, v in messages.items()},
        notes={(int(b),): v for b, v in notes.items()},
        sigma_min=float(sigma_min), sigma_max=np.asarray(sR, float), sigma_bound=np.asarray(bound, float),
        kmax=kmax, method=method, dps=dps if method == "mpmath" else 16,
        cwear_tracks=sysm.C.reshape(B, 1).copy(),
        model_kind=sysm.kind, contour_points=comp.contour_points, row_count_method=comp.row_method,
        count_method=count)
