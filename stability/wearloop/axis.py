"""Where the wear loop's right-half-plane contour runs: the imaginary axis, or a line just
right of it clear of near-axis roots (counted from the certified list), indented around the
quarter car's structural root s = 0."""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np


if TYPE_CHECKING:
    from ..characteristic import WearLoopBatch

__all__ = ["INDENT_FRACTION", "INDENT_MIN", "AXIS_CLEARANCE", "AXIS_OFFSETS", "AxisSetup", "axis_setup"]


INDENT_FRACTION = 1e-3   # indentation radius around s = 0: this fraction of the root bound ...
INDENT_MIN = 1e-12       # ... but at least this [1/rad]
AXIS_CLEARANCE = 1e-11     # |Re s| below which the double-precision contour cannot pass a root
AXIS_OFFSETS = (1e-9, 3e-9, 1e-10, 3e-10, 1e-8)   # candidate rho [1/rad], tried in order: first clear one


@dataclass
class AxisSetup:
    """Where the right-half-plane contour runs, per row.

    Attributes
    ----------
    sigma_left : np.ndarray
        Left edge [1/rad]: 0, or rho > 0 to pass clear of near-axis roots.
    eps : np.ndarray
        Indentation radius around the structural root s = 0 [1/rad] (0: none).
    seed_scale : np.ndarray
        Distance of each chain root from the contour line [1/rad].
    near_total : np.ndarray of int
        Listed roots with 0 < Re s <= rho (conjugates counted).
    near_real : np.ndarray of int
        Of which real.
    unresolvable : np.ndarray of bool
        A near-axis root whose sign is not proven.
    notes : dict
        Row -> str, what was done near the axis.
    """

    sigma_left: np.ndarray     # 0, or rho > 0 to pass clear of near-axis roots
    eps: np.ndarray            # indentation radius around the structural root s = 0
    seed_scale: np.ndarray     # distance of each chain root from the contour line
    near_total: np.ndarray     # listed roots with 0 < Re s <= rho (conjugates counted)
    near_real: np.ndarray      # of which real
    unresolvable: np.ndarray   # bool: a near-axis root whose sign is not proven
    notes: dict


def axis_setup(sysm: WearLoopBatch, chain: np.ndarray, cert: np.ndarray, mech: np.ndarray,
               mcert: np.ndarray, sigma_bound: np.ndarray, dps: int) -> AxisSetup:
    """Choose the left edge of the right-half-plane contour for every row.

    Normally the imaginary axis (indented around the quarter car's structural root
    s = 0).  Where a root lies within AXIS_CLEARANCE of the axis (a speed on a band
    edge), no double-precision contour can pass between it and the axis.  Since the
    completeness check proves the root list complete in the region, every root with
    0 < Re s <= rho is a listed, certified root: the contour then runs along
    Re s = rho (clear of every listed root) and those roots are counted from the list,
    with a note.  An uncertified near-axis root leaves the row unresolvable.

    Parameters
    ----------
    sysm : WearLoopBatch
        The batch.
    chain, cert : np.ndarray, shape (size, kmax + 1)
        Wear-chain roots [1/rad] and whether their sign is certified.
    mech, mcert : np.ndarray, shape (size, m)
        Mechanical roots [1/rad] (NaN where absent) and their certificates.
    sigma_bound : np.ndarray (size,)
        Proven bound on Re s [1/rad] (:theory:`wear-loop`).
    dps : int
        Decimal digits of the certificates (named in the notes).

    Returns
    -------
    AxisSetup
        The left edge, indentation and near-axis counts per row.
    """
    B = sysm.size
    sl = np.zeros(B)
    eps = np.zeros(B)
    if sysm.structural_zero:
        eps = np.maximum(sigma_bound * INDENT_FRACTION, INDENT_MIN)
    re = chain.real.copy()
    if sysm.structural_zero:
        re[:, 0] = np.nan
    mre = np.where(np.isfinite(mech), mech.real, np.nan)
    allre = np.concatenate([re, mre], axis=1)
    allim = np.concatenate([chain.imag, np.where(np.isfinite(mech), mech.imag, np.nan)], axis=1)
    allcert = np.concatenate([cert, mcert], axis=1)
    near_total = np.zeros(B, int)
    near_real = np.zeros(B, int)
    unresolvable = np.zeros(B, bool)
    notes = {}
    with np.errstate(invalid="ignore"):
        close = np.abs(allre) < AXIS_CLEARANCE
    # undamped mechanics: a pole of mu on the axis, where g is infinite: the contour moves
    # right of it the same way (the poles are no roots; only listed roots are counted)
    P = sysm.mechanical_poles()
    axis_pole = (np.abs(P.real) <= AXIS_CLEARANCE).any(axis=1) if P.shape[1] else np.zeros(B, bool)
    for b in np.flatnonzero(close.any(axis=1) | axis_pole):
        idx = np.flatnonzero(close[b])
        if not allcert[b, idx].all():
            unresolvable[b] = True
            notes[b] = (f"a root at Re s = {allre[b, idx[0]]:.3e} lies on the imaginary axis to within "
                        f"what {dps} digits can certify; its sign is not proven")
            continue
        for rho in AXIS_OFFSETS:
            with np.errstate(invalid="ignore"):
                if not np.any(np.abs(allre[b] - rho) < 0.5 * rho):
                    break
        sl[b] = rho
        eps[b] = 0.0
        with np.errstate(invalid="ignore"):
            pos = (allre[b] > 0) & (allre[b] <= rho)
        real = pos & (np.abs(allim[b]) == 0)
        near_total[b] = int(2 * np.sum(pos & ~real) + np.sum(real))
        near_real[b] = int(np.sum(real))
        desc = ", ".join(f"s = {allre[b, j]:+.3e} {allim[b, j]:+.6f}j "
                         f"(certified {'unstable' if allre[b, j] > 0 else 'stable'})" for j in idx)
        what = f"root(s) within {AXIS_CLEARANCE:g} of the imaginary axis: {desc}" if idx.size \
            else "undamped mechanics: a pole of mu on the imaginary axis"
        notes[b] = (f"{what}; the right-half-plane contour runs along Re s = {rho:g} and the "
                    "roots between it and the axis are counted from the certified list")
    scale = np.abs(chain.real - sl[:, None])
    if sysm.structural_zero:
        scale[:, 0] = np.where(sl > 0, scale[:, 0], np.nan)
    return AxisSetup(sigma_left=sl, eps=eps, seed_scale=scale, near_total=near_total,
                     near_real=near_real, unresolvable=unresolvable, notes=notes)
