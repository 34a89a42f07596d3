"""Stage 2 of the wear-loop solver: the mechanical roots near the zeros of det M.

Newton on det A from the exact poles; starts that converge onto a chain root or onto a
root found before are rerun deflated (:func:`_deflate_duplicates`).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..characteristic import WearLoopBatch
from ..polynomials import compact_rows

if TYPE_CHECKING:
    pass

__all__ = ["MECH_TOL", "MECH_STEPS", "DUPLICATE_DISTANCE", "REAL_LIKE_TOL", "START_MARGIN",
           "MechanicalStage", "mechanical_stage", "duplicate_mechanical"]


MECH_TOL = 4e-16          # relative step for the mechanical Newton (steeper function)
MECH_STEPS = 24           # Newton steps of a mechanical root from its pole (and deflated)
DUPLICATE_DISTANCE = 1e-9  # two listed roots closer than this are one root found twice
REAL_LIKE_TOL = 1e-14     # a mechanical root with |Im s| below this (relative) is real
START_MARGIN = 0.5        # mechanical starts taken up to this far [1/rad] outside the region

# --------------------------------------------------------------------- stage 2: mechanics
@dataclass
class MechanicalStage:
    """Stage 2: mechanical roots (Im >= 0) in the region, NaN padded, (B, m).

    Attributes
    ----------
    roots : np.ndarray complex, shape (B, m)
        Roots near the zeros of det M [1/rad] (NaN where absent).
    converged : np.ndarray of bool
        Newton converged (True where absent).
    """

    roots: np.ndarray
    converged: np.ndarray


def mechanical_stage(sysm: WearLoopBatch, sigma_min: float, K: float,
                     chain: np.ndarray | None = None) -> MechanicalStage:
    """Mechanical roots near the zeros of det M, Newton on det A from the exact poles.

    A start that converges onto a wear-chain root (a lightly damped mode merged with
    the chain when Cwear is large) or onto a root another start found is run again
    from its pole with those roots deflated, Newton on det A(s)/prod(s - r_i), which
    finds the distinct root next to the pole (the completeness proof decides whether
    any is still missing).

    Parameters
    ----------
    sysm : WearLoopBatch
        The batch.
    sigma_min : float
        Left edge of the region [1/rad].
    K : float
        Half-height of the region [1/rad] (kmax + 0.5).
    chain : np.ndarray complex (B, kmax + 1), optional
        The wear-chain roots already found, to deflate.

    Returns
    -------
    MechanicalStage
        Roots with Im s >= 0 inside the region [1/rad].
    """
    poles = sysm.mechanical_poles()
    B, m = poles.shape
    rows = np.repeat(np.arange(B), m)
    s = poles.ravel().copy()
    s.imag = np.where(np.abs(s.imag) < 1e-300, 0.0, s.imag)
    cand = (s.imag >= 0) & (s.real > sigma_min - START_MARGIN) & (s.imag < K + START_MARGIN)
    s, rows_c = s[cand], rows[cand]
    conv = np.zeros(s.shape, bool)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for _ in range(MECH_STEPS):
            if conv.all():
                break
            f, df = sysm.det_A(s, rows_c)
            step = np.where(f == 0, 0.0, f / df)
            step[conv] = 0.0
            s = s - step
            conv |= np.abs(step) <= MECH_TOL * (1 + np.abs(s))
    conv &= np.isfinite(s)
    if chain is not None and s.size:
        s, conv = _deflate_duplicates(sysm, poles.ravel()[cand], s, conv, rows_c, chain)
    real_like = np.abs(s.imag) < REAL_LIKE_TOL * (1 + np.abs(s))
    s = np.where(real_like, s.real + 0j, s)
    inregion = (s.real >= sigma_min) & (s.imag >= 0) & (s.imag < K)
    roots = np.full(B * m, np.nan + 0j)
    ok = np.ones(B * m, bool)
    keep = np.zeros(B * m, bool)
    idx = np.flatnonzero(cand)
    roots[idx], ok[idx], keep[idx] = s, conv, inregion
    keep = keep.reshape(B, m)
    out, conv_out = compact_rows(keep, roots.reshape(B, m), ok.reshape(B, m),
                                 fills=(np.nan + 0j, True), min_width=1)
    return MechanicalStage(roots=out, converged=conv_out)



def _deflate_duplicates(sysm, starts, s, conv, rows, chain):
    """Rerun the mechanical starts that found a chain root or a root found before, deflated.

    The starts are compared within their own row only (sorted by row, a few per row).
    """
    dup = np.zeros(s.size, bool)
    with np.errstate(invalid="ignore"):
        dup |= (np.abs(s[:, None] - chain[rows]) < DUPLICATE_DISTANCE).any(axis=1)
    order = np.argsort(rows, kind="stable")          # starts of one row are contiguous
    rs, ss = rows[order], s[order]
    width = int(np.bincount(rs).max()) if rs.size else 0
    same = np.zeros((s.size, max(width, 1)), bool)   # equal to an earlier start of its row
    for off in range(1, width):
        a, b = np.arange(s.size - off), np.arange(off, s.size)
        m = rs[a] == rs[b]
        same[order[b[m]], off] = np.abs(ss[b[m]] - ss[a[m]]) < DUPLICATE_DISTANCE
    dup |= same.any(axis=1)
    if not dup.any():
        return s, conv
    j = np.flatnonzero(dup)
    others = np.array([s[(rows == rows[i]) & (np.arange(s.size) != i)] for i in j], dtype=object)
    wmax = max((len(o) for o in others), default=0)
    other = np.full((j.size, wmax), np.nan + 0j)
    for q, o in enumerate(others):
        other[q, :len(o)] = o
    R = np.concatenate([chain[rows[j]], other, np.conj(chain[rows[j]])], axis=1)   # deflated roots
    z = starts[j].copy()
    ok = np.zeros(j.size, bool)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for _ in range(MECH_STEPS):
            if ok.all():
                break
            f, df = sysm.det_A(z, rows[j])
            corr = np.nansum(1.0 / (z[:, None] - R), axis=1)
            step = 1.0 / (df / f - corr)
            step = np.where(ok | (f == 0), 0.0, step)
            z = z - step
            ok |= np.abs(step) <= MECH_TOL * (1 + np.abs(z))
    ok &= np.isfinite(z) & (np.nanmin(np.abs(z[:, None] - R), axis=1) > DUPLICATE_DISTANCE)
    s = s.copy()
    conv = conv.copy()
    s[j] = np.where(ok, z, s[j])
    conv[j] = conv[j] | ok
    return s, conv


def duplicate_mechanical(chain: np.ndarray, mech: np.ndarray,
                          chain_radius: np.ndarray | None = None) -> np.ndarray:
    """Mask (B, m) of mechanical roots equal (to DUPLICATE_DISTANCE) to a chain root or an
    earlier mechanical root of the same row, or inside a chain root's certified disc
    (``chain_radius``, 0 where not certified: such a disc holds exactly one zero).

    Parameters
    ----------
    chain : np.ndarray complex (B, n)
        The chain roots of each row [1/rad].
    mech : np.ndarray complex (B, m)
        The mechanical roots of each row [1/rad] (NaN: none).
    chain_radius : np.ndarray (B, n), optional
        The chain roots' certified disc radii [1/rad].

    Returns
    -------
    np.ndarray bool (B, m)
    """
    dup = np.zeros(mech.shape, bool)
    if mech.shape[1] == 0:
        return dup
    near = DUPLICATE_DISTANCE if chain_radius is None else np.maximum(DUPLICATE_DISTANCE,
                                                                      chain_radius)[:, None, :]
    with np.errstate(invalid="ignore"):
        near_chain = np.abs(mech[:, :, None] - chain[:, None, :]) < near
        dup |= near_chain.any(axis=2)
        d = np.abs(mech[:, :, None] - mech[:, None, :]) < DUPLICATE_DISTANCE
    earlier = np.tril(np.ones((mech.shape[1], mech.shape[1]), bool), k=-1)
    dup |= (d & earlier[None]).any(axis=2)
    return dup & np.isfinite(mech)
