"""Stage 4 of the wear-loop solver: the root list proven complete, the RHP counts.

Strip by strip (Rouche, :mod:`.strips`) with the argument principle on the region
(:mod:`.contour`, on the certificate layer's counter) where the strips do not hold.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..characteristic import WearLoopBatch
from ..status import Failure, Reason
from .axis import axis_setup
from .chain import ChainStage
from .contour import (contour_features, count_positive_real_roots, region_count,
                      rhp_count)
from .mechanical import MechanicalStage
from .proofs import CertifyStage
from .strips import strip_counts

if TYPE_CHECKING:
    pass

__all__ = ["CompletenessStage", "count_roots_found", "completeness_stage"]


# --------------------------------------------------------------------- stage 4: completeness
@dataclass
class CompletenessStage:
    """Stage 4: proven zero counts and the RHP counts, per row.

    Attributes
    ----------
    region_count : np.ndarray of int
        Zeros of det A proven in the region (-1: not proven).
    roots_found : np.ndarray of int
        Listed roots in the region, conjugates included.
    rhp_upper, rhp_real, rhp_total : np.ndarray of int
        Counts of :theory:`conventions` (-1: not proven).
    contour_points : np.ndarray of int
        Contour evaluations used (0 for rows proven by strips).
    strip_count : np.ndarray of int, shape (B, kmax + 1), optional
        Zeros proven per strip (-1 where the strip was not counted on its own).
    strip_found : np.ndarray of int, shape (B, kmax + 1), optional
        Roots found per strip (-1 where not counted).
    row_method : np.ndarray of str
        "strips" or "contour" per row.
    messages : dict
        Row -> list of str, why the proof failed.
    notes : dict
        Row -> list of str, remarks.
    """

    region_count: np.ndarray
    roots_found: np.ndarray
    rhp_upper: np.ndarray
    rhp_real: np.ndarray
    rhp_total: np.ndarray
    contour_points: np.ndarray
    row_method: np.ndarray         # "strips" or "contour" per row
    messages: dict
    notes: dict
    strip_count: np.ndarray | None = None
    strip_found: np.ndarray | None = None



def count_roots_found(proofs: CertifyStage, sigma_min: float, sR) -> np.ndarray:
    """Listed roots in the region per row, conjugates included.

    Parameters
    ----------
    proofs : CertifyStage
        The chain and mechanical roots of every row.
    sigma_min : float
        Left edge of the region [1/rad].
    sR : np.ndarray (B,)
        Right edge of each row's region [1/rad].

    Returns
    -------
    np.ndarray of int (B,)
    """
    roots, mech = proofs.chain, proofs.mechanical
    in_chain = (roots.real >= sigma_min) & (roots.real <= sR[:, None])
    found = 2 * in_chain[:, 1:].sum(1) + in_chain[:, 0]
    return found + np.where(np.isfinite(mech), np.where(np.abs(mech.imag) > 0, 2, 1), 0).sum(1)


def _found_per_strip(chain, chain_in, mech, kmax):
    """Listed roots (conjugates included for strip 0) in each unit strip, (B, kmax + 1)."""
    B = chain.shape[0]
    found = chain_in.astype(int)
    fin = np.isfinite(mech)
    im = np.where(fin, mech.imag, -1.0)
    strip = np.floor(im + 0.5).astype(int)
    weight = np.where(strip == 0, np.where(im > 0, 2, 1), 1)
    ok = fin & (strip >= 0) & (strip <= kmax)
    np.add.at(found, (np.broadcast_to(np.arange(B)[:, None], mech.shape)[ok], strip[ok]), weight[ok])
    return found


def completeness_stage(sysm: WearLoopBatch, chain: ChainStage, mech_in: MechanicalStage,
                       proofs: CertifyStage, sigma_min: float, sR: np.ndarray,
                       sigma_bound: np.ndarray, kmax: int, count: str,
                       dps: int) -> CompletenessStage:
    """Prove the region holds exactly the roots found; derive the RHP counts.

    Parameters
    ----------
    sysm : WearLoopBatch
        The batch.
    chain : ChainStage
        Stage 1 (mu(j*k) and the neutral roots).
    mech_in : MechanicalStage
        Stage 2 (not used: the polished mechanical roots come from ``proofs``).
    proofs : CertifyStage
        Stage 3.
    sigma_min : float
        Left edge of the region [1/rad].
    sR : np.ndarray (B,)
        Right edge per row [1/rad].
    sigma_bound : np.ndarray (B,)
        Proven bound on Re s per row [1/rad] (:theory:`wear-loop`).
    kmax : int
        Highest spot number; the region is |Im s| < kmax + 0.5.
    count : {"strips", "contour"}
        Rouche per unit strip (contour fallback), or the argument principle throughout.
    dps : int
        Digits named in the notes of near-axis roots.

    Returns
    -------
    CompletenessStage
        Proven counts per row; disagreements are messages (the row fails).
    """
    B = sysm.size
    K = kmax + 0.5
    roots, mech = proofs.chain, proofs.mechanical
    in_chain = (roots.real >= sigma_min) & (roots.real <= sR[:, None])
    fin = np.isfinite(mech)
    found = count_roots_found(proofs, sigma_min, sR)
    messages: dict = {}
    notes: dict = {}
    region = np.full(B, -1)
    rhp_total = np.full(B, -1)
    rhp_real = np.full(B, -1)
    points = np.zeros(B, int)
    method = np.full(B, "strips", dtype=object)
    strips = np.full((B, kmax + 1), -1)
    strips_found = np.full((B, kmax + 1), -1)
    contour_rows = np.arange(B)
    if count == "strips":
        st = strip_counts(sysm, chain.mu_centre, np.full(B, sigma_min), sR, kmax)
        per = _found_per_strip(roots, in_chain, mech, kmax)
        # only the strip |Im s| < 1/2 unproven (low-frequency modes of a vehicle near its
        # edge): the argument principle on that strip alone (K = 1/2, a short contour)
        only0 = ~st.ok[:, 0] & st.ok[:, 1:].all(axis=1)
        if only0.any():
            rows0 = np.flatnonzero(only0)
            sub0 = sysm.subset(rows0)
            reg0 = region_count(sub0, contour_features(sub0, mech[rows0]), sigma_min, sR[rows0], 0.5)
            st.count[rows0, 0] = np.where(reg0.ok, reg0.count, st.count[rows0, 0])
            st.ok[rows0, 0] = reg0.ok
            points[rows0] = reg0.points
        good = st.ok.all(axis=1)
        region[good] = st.count[good, 0] + 2 * st.count[good, 1:].sum(1)
        strips[good] = st.count[good]
        strips_found[good] = per[good]
        mism = (st.count != per) & good[:, None]
        for b in np.flatnonzero(mism.any(axis=1)):       # only the rows that disagree
            bad_k = np.flatnonzero(mism[b])
            if bad_k.size:
                j = int(bad_k[0])
                where = "|Im s| < 1/2" if j == 0 else f"{j - 0.5:g} < Im s < {j + 0.5:g}"
                messages.setdefault(b, []).append(Failure(
                    Reason.COUNT_MISMATCH, f"strip {where} holds {st.count[b, j]} zero(s) of det A "
                    f"(Rouche), {per[b, j]} root(s) were found there", j))
        # signs from the certified list (complete by the strip proof)
        pos = proofs.chain_certified & ~chain.neutral & (roots.real > 0) & in_chain
        mpos = fin & proofs.mechanical_certified & (mech.real > 0)
        upper = pos[:, 1:].sum(1) + (mpos & (mech.imag > 0)).sum(1)
        real = pos[:, 0].astype(int) + (mpos & (mech.imag == 0)).sum(1)
        all_cert = proofs.chain_certified.all(1) & (proofs.mechanical_certified | ~fin).all(1)
        sel = good & all_cert
        rhp_real[sel] = real[sel]
        rhp_total[sel] = 2 * upper[sel] + real[sel]
        contour_rows = np.flatnonzero(~good)
    if contour_rows.size:
        sub = sysm.subset(contour_rows)
        cr_, mr_ = roots[contour_rows], mech[contour_rows]
        feats = contour_features(sub, mr_)
        sR_c = sR[contour_rows]
        reg = region_count(sub, feats, sigma_min, sR_c, K)
        ax = axis_setup(sub, cr_, proofs.chain_certified[contour_rows], mr_,
                        proofs.mechanical_certified[contour_rows], sigma_bound[contour_rows], dps)
        rhp = rhp_count(sub, ax, cr_, feats, sR_c, K)
        rr = count_positive_real_roots(sub, np.maximum(ax.eps, ax.sigma_left), sR_c)
        rr = np.where(rr >= 0, rr + ax.near_real, -1)
        for i, b in enumerate(contour_rows):
            method[b] = "contour"
            region[b] = reg.count[i]
            rhp_total[b] = rhp.count[i] + ax.near_total[i]
            rhp_real[b] = rr[i]
            points[b] = reg.points[i] + rhp.points[i]
            why = []
            if i in ax.notes:
                notes.setdefault(b, []).append(ax.notes[i])
            if ax.unresolvable[i]:
                why.append(Failure(Reason.UNCERTIFIED, ax.notes.get(
                    i, "a root on the imaginary axis could not be certified")))
            if not reg.ok[i]:
                why.append(Failure(Reason.COUNT_UNPROVEN, "region contour: " + reg.message[i]))
            if not rhp.ok[i]:
                why.append(Failure(Reason.COUNT_UNPROVEN, "right-half-plane contour: " + rhp.message[i]))
            if rr[i] < 0:
                why.append(Failure(Reason.COUNT_UNPROVEN, "the real axis (0, sigma_right] could not be "
                                   "covered by proven discs (a double real root, or one on the "
                                   "interval's end)"))
            elif (rhp_total[b] - rhp_real[b]) % 2:
                why.append(Failure(Reason.COUNT_UNPROVEN, f"rhp_total {rhp_total[b]} and rhp_real "
                                   f"{rhp_real[b]} differ by an odd number"))
            if reg.ok[i] and region[b] != found[b]:
                why.append(Failure(Reason.COUNT_MISMATCH, f"argument principle counts {region[b]} "
                                   f"roots in the region, {found[b]} were found"))
            if why:
                messages.setdefault(b, []).extend(why)
    rhp_upper = np.where((rhp_total >= 0) & (rhp_real >= 0), (rhp_total - rhp_real) // 2, -1)
    return CompletenessStage(strip_count=strips, strip_found=strips_found, region_count=region,
                             roots_found=found, rhp_upper=rhp_upper,
                             rhp_real=rhp_real, rhp_total=rhp_total, contour_points=points,
                             row_method=method, messages=messages, notes=notes)
