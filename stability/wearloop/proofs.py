"""Stage 3 of the wear-loop solver: every root's sign proven.

Rouche's disc test in double precision (the certificate layer's
:func:`stability.certificate.rouche.rouche_disc` on :func:`stability.certify.rouche_data`),
the layer's mpmath polish and Krawczyk proof where double precision cannot decide.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..certify import krawczyk_mp, polish_mp, rouche_double
from ..characteristic import WearLoopBatch
from ..errors import ConvergenceError
from ..status import Failure, Reason
from .chain import ChainStage
from .mechanical import DUPLICATE_DISTANCE, MechanicalStage, duplicate_mechanical

if TYPE_CHECKING:
    pass

__all__ = ["CERT_RADIUS_MAX", "CertifyStage", "certify_stage"]


CERT_RADIUS_MAX = 1e-3    # Rouche discs: radius min(|Re s|/2, this)

# --------------------------------------------------------------------- stage 3: proofs
@dataclass
class CertifyStage:
    """Stage 3: per-root proofs (chain and mechanical) and the digits used.

    Attributes
    ----------
    chain : np.ndarray complex, shape (B, kmax + 1)
        Chain roots [1/rad], polished by mpmath where that was needed.
    chain_certified : np.ndarray of bool
        Sign of Re s proven.
    chain_radius : np.ndarray
        Radius of the proven disc [1/rad].
    chain_dps : np.ndarray of int
        Digits used (16: double precision).
    mechanical : np.ndarray complex, shape (B, m)
        Mechanical roots [1/rad] (NaN where absent).
    mechanical_certified : np.ndarray of bool
        Sign of Re s proven.
    messages : dict
        Row -> list of :class:`~stability.status.Failure`, certificates that failed.
    """

    chain: np.ndarray              # roots, polished by mpmath where that was needed
    chain_certified: np.ndarray
    chain_radius: np.ndarray
    chain_dps: np.ndarray
    mechanical: np.ndarray
    mechanical_certified: np.ndarray
    messages: dict


def _rouche(sysm, roots, k, shift=None):
    """Rouche certificates in double precision for a (B, n) array of roots (NaN skipped).

    ``shift``: t = s - j*k per root, exact (the chain's), else formed from s."""
    ok = np.zeros(roots.shape, bool)
    radius = np.zeros(roots.shape)
    fin = np.isfinite(roots)
    if fin.any():
        rows = np.broadcast_to(np.arange(roots.shape[0])[:, None], roots.shape)[fin]
        s = roots[fin]
        rho = np.minimum(np.abs(s.real) / 2, CERT_RADIUS_MAX)
        t = None if shift is None else shift[fin]
        cert, _ = rouche_double(sysm, rows, s, np.broadcast_to(k, roots.shape)[fin], rho, t=t)
        ok[fin], radius[fin] = cert, np.where(cert, rho, 0.0)
    return ok, radius


def _mp_certify(sysm, b, s0, k, dps, what=""):
    """mpmath polish and Krawczyk proof of one root; (root, certified, radius, Failure or None)."""
    try:
        z, _ = polish_mp(sysm, b, complex(s0), int(k), dps)
    except ConvergenceError as exc:
        return complex(s0), False, 0.0, Failure(Reason.POLISH, f"{what}k={k}: {exc}", int(k))
    ok, r = krawczyk_mp(sysm, b, z, int(k), dps)
    fail = None if ok else Failure(Reason.UNCERTIFIED, f"{what}k={k}: Re s = {float(z.real):.5g} could "
                                   f"not be certified at {dps} digits", int(k))
    return complex(z), ok, r, fail


def certify_stage(sysm: WearLoopBatch, chain: ChainStage, mech: MechanicalStage, method: str,
                  dps: int) -> CertifyStage:
    """Prove each root's sign: Rouche in double precision, mpmath where it cannot decide.

    :theory:`wear-loop`: Re s_k ~ 1e-6 against Im s_k ~ 1..30, so the sign of every
    root is proven, not just computed.

    Parameters
    ----------
    sysm : WearLoopBatch
        The batch.
    chain : ChainStage
        Stage 1.
    mech : MechanicalStage
        Stage 2.
    method : {"numpy", "mpmath"}
        "mpmath": every root polished and proven at ``dps`` digits.
    dps : int
        mpmath decimal digits.

    Returns
    -------
    CertifyStage
        Polished roots and their proofs; a failed polish is a message, not an exception.
    """
    roots = chain.roots.copy()
    B, n = roots.shape
    kgrid = np.broadcast_to(np.arange(n), roots.shape)
    cdps = np.full(roots.shape, 16)
    mroots = mech.roots.copy()
    messages: dict = {}
    if method == "mpmath":
        cert = np.zeros(roots.shape, bool)
        radius = np.zeros(roots.shape)
        mcert = np.zeros(mroots.shape, bool)
        todo_chain = [(b, j) for b in range(B) for j in range(n) if not chain.neutral[b, j]]
        todo_mech = list(zip(*np.nonzero(np.isfinite(mroots))))
    else:
        cert, radius = _rouche(sysm, roots, kgrid, chain.shift)
        mcert, _ = _rouche(sysm, mroots, 0)
        todo_chain = [(b, j) for b, j in zip(*np.nonzero(~cert)) if not chain.neutral[b, j]]
        todo_mech = [(b, j) for b, j in zip(*np.nonzero(~mcert & np.isfinite(mroots)))]
    for b, j in todo_chain:
        if not chain.converged[b, j]:
            continue
        roots[b, j], cert[b, j], radius[b, j], msg = _mp_certify(sysm, b, roots[b, j], j, dps)
        cdps[b, j] = dps
        if msg:
            messages.setdefault(b, []).append(msg)
    # a mechanical start on a chain root (e.g. the structural s = 0) is dropped as a
    # duplicate later: no certificate of its own is needed
    dup = duplicate_mechanical(roots, np.where(np.isfinite(mroots), mroots, np.nan))
    for b, j in todo_mech:
        if dup[b, j]:
            continue
        mroots[b, j], mcert[b, j], _, msg = _mp_certify(sysm, b, mroots[b, j], 0, dps, "mechanical root ")
        if msg and np.nanmin(np.abs(roots[b] - mroots[b, j])) < DUPLICATE_DISTANCE:
            continue                     # polished onto a chain root: a duplicate, dropped later
        if msg:
            messages.setdefault(b, []).append(msg)
    # exact roots on the axis: by structure (s = 0 of the quarter car) or Cwear = 0 (s = j*k)
    cert[chain.neutral] = True
    radius[chain.neutral] = 0.0
    return CertifyStage(chain=roots, chain_certified=cert, chain_radius=radius, chain_dps=cdps,
                        mechanical=mroots, mechanical_certified=mcert, messages=messages)
