"""Rows the wear loop's fast path cannot prove, solved again by the general solver.

:func:`stability.delay.delay_roots` on the row's quasi-polynomial; its complete,
certified list replaces the row's.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..characteristic import TWO_PI
from ..errors import ParameterError
from ..status import Failure, Reason

if TYPE_CHECKING:
    pass

__all__ = ["fallback_applies", "general_fallback", "FALLBACK_MATCH", "FALLBACK_REASONS"]

# --------------------------------------------------------------------- fallback: the general solver
FALLBACK_MATCH = 1e-8      # a general-solver root this close (relative) to a chain root is that root
#: The failures the general solver can mend: a root may be missing or lost (not a certificate
#: at rounding, which it could not decide either).
FALLBACK_REASONS = frozenset({Reason.COUNT_MISMATCH, Reason.NEWTON, Reason.DUPLICATE})


def fallback_applies(failures) -> bool:
    """The row failed only where a root may be missing or lost (see :data:`FALLBACK_REASONS`).

    Parameters
    ----------
    failures : list of Failure
        The row's failures.

    Returns
    -------
    bool
    """
    return bool(failures) and all(f.reason in FALLBACK_REASONS for f in failures)


def general_fallback(sysm, redo, proofs, comp, chain, failed, messages, notes, sigma_min, sR, K):
    """Rows the fast path could not prove: every root of the region from the general solver.

    Parameters
    ----------
    sysm : WearLoopBatch
        The block's batch.
    redo : list of int
        The rows to solve again.
    proofs : CertifyStage
        Stage 3's roots and proofs (updated in place).
    comp : CompletenessStage
        Stage 4's counts (updated in place).
    chain : ChainStage
        Stage 1 (its ``converged`` updated in place).
    failed : np.ndarray bool
        Per row failed (cleared where the general solver proves the row).
    messages : dict
        Row -> list of Failure (a proven row's are removed; a failed one gets the solver's).
    notes : dict
        Row -> list of str (a proven row says how).
    sigma_min : float
        Left edge of the region [1/rad].
    sR : np.ndarray
        Right edges per row [1/rad].
    K : float
        Top of the region, Im s < K [1/rad].

    Returns
    -------
    CertifyStage
        ``proofs`` with the solver's mechanical roots.

    :func:`stability.delay.delay_roots` (argument-principle subdivision, certified discs,
    its own count) on sigma_min <= Re s <= sigma_right, -1/2 < Im s < K for the
    quasi-polynomial det A = e^(-2*pi*s)*N(s) - D(s) (point contact: the patch filter is not
    a polynomial).  Converged chain roots are kept (they are roots); the solver's roots that
    are not chain roots become the row's mechanical list, and the counts follow from its
    complete, certified list.  A row the solver cannot prove either stays failed, with both
    reasons.
    """
    from ..delay import DelayProblem, delay_roots
    from ..errors import NumericalError
    extra = {}
    for b in redo:
        N = sysm.D[b] + sysm.Q[b]
        try:
            prob = DelayProblem.from_quasipolynomial([-sysm.D[b], N], [0.0, TWO_PI])
            res = delay_roots(prob, (float(sigma_min), float(sR[b]), -0.5, float(K)), force=True)
        except (NumericalError, ParameterError) as exc:
            messages[b].append(Failure(Reason.FALLBACK, f"general solver fallback: {exc}"))
            continue
        up = res.roots.imag >= -1e-14 * (1 + np.abs(res.roots))
        z, sign = res.roots[up], res.sign[up]
        z = np.where(np.abs(z.imag) <= 1e-14 * (1 + np.abs(z)), z.real + 0j, z)
        ch = proofs.chain[b]
        conv = chain.converged[b].copy()
        for kk in np.flatnonzero(~conv):      # a lost chain root: the solver's root of its strip
            cand = np.flatnonzero((np.abs(z.imag - kk) < 0.5) & (np.min(np.abs(
                z[:, None] - ch[None, conv]), axis=1, initial=np.inf) > FALLBACK_MATCH))
            if cand.size:
                ch[kk] = z[cand[np.argmin(np.abs(z[cand] - 1j * kk))]]
                conv[kk] = True
        dist = np.abs(z[:, None] - ch[None, :])
        is_chain = (dist < FALLBACK_MATCH * (1 + np.abs(z))[:, None]) & conv[None, :]
        neutral = (is_chain & chain.neutral[b][None, :]).any(axis=1)     # s = 0 of K(0) = 0
        ok = res.certified[up] & ((sign != 0) | neutral) & (res.multiplicities[up] == 1)
        inreg = (ch.real >= sigma_min) & (ch.real <= sR[b])
        why = (("; ".join(f.get("message", "") for f in res.failures[:2])
                or f"it counts {res.count} zeros and found {len(res.roots)}") if not res.complete
               else "roots not certified" if not ok.all()
               else "its roots do not contain the wear chain's"
               if not ((conv | ~inreg).all() and (is_chain.any(axis=0) | ~inreg).all()) else "")
        if why:                       # every converged chain root in the region is a solver root
            # its count and its roots disagree: incomplete, as the wear loop's own proofs say
            reason = Reason.COUNT_MISMATCH if not res.complete and not res.failures else Reason.FALLBACK
            messages[b].append(Failure(reason, "general solver fallback: " + why))
            continue
        j = is_chain.argmax(axis=1)
        for i in np.flatnonzero(is_chain.any(axis=1) & ~neutral):      # signs proven by the solver
            proofs.chain_certified[b, j[i]] = True
        proofs.chain[b] = ch
        chain.converged[b] = conv
        mech = z[~is_chain.any(axis=1)]
        extra[b] = mech
        upper = int(np.sum((sign > 0) & (z.imag > 0)))
        real = int(np.sum((sign > 0) & (z.imag == 0)))
        comp.region_count[b] = 2 * int(np.sum(z.imag > 0)) + int(np.sum(z.imag == 0))
        comp.roots_found[b] = comp.region_count[b]
        comp.rhp_upper[b], comp.rhp_real[b], comp.rhp_total[b] = upper, real, 2 * upper + real
        comp.row_method[b] = "general solver"
        comp.contour_points[b] += int(res.evaluations)
        notes.setdefault(b, []).append(
            "the fast path could not prove this speed (" + "; ".join(map(str, messages[b])) + "); every root "
            f"of the region from the general solver ({len(z)} with Im s >= 0, certified, complete)")
        del messages[b]
        failed[b] = False
    if not extra:
        return proofs
    width = max(proofs.mechanical.shape[1], max(len(v) for v in extra.values()))
    M = np.full((sysm.size, width), np.nan + 0j)
    C = np.zeros((sysm.size, width), bool)
    M[:, :proofs.mechanical.shape[1]] = proofs.mechanical
    C[:, :proofs.mechanical.shape[1]] = proofs.mechanical_certified
    for b, v in extra.items():
        M[b] = np.nan
        C[b] = False
        M[b, :len(v)] = v
        C[b, :len(v)] = True
    proofs.mechanical, proofs.mechanical_certified = M, C
    return proofs
