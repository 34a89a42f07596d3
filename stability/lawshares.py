"""Each band's share of each wear law in its peak growth (the combined law, :theory:`wear-laws`).

With ``wear_law = "combined"`` the two linear wear terms add, kappa = kappa_veen + kappa_s, and
each band reports how much of its peak growth each law makes.  At the peak root s, with
A(s) = e^(2*pi*s) I - M(s) = expm1(2*pi*s) I + N(s) and its left and right null vectors u, v,
scaling one law's coefficients by (1 + t) moves the root by

    ds/dt = -u^H diag(kappa_law/kappa) N(s) v / u^H A'(s) v      (implicit functions, first order),

and the law's share is Re(ds/dt)/Re s (the shares add to 1 to first order in kappa; a share may
be negative or above 1 where Veen's term has the opposite sign).  One track is the same formula
with u = v = 1 and N = 1 - mu (:meth:`stability.characteristic.WearLoopBatch.loop_matrix`).
"""
from __future__ import annotations

import math

import numpy as np

from .characteristic import WearLoopBatch

__all__ = ["law_shares_of_bands"]


def law_shares_of_bands(model, bands) -> list | None:
    """Each band's share of each wear law in its peak growth, for any number of tracks.

    Parameters
    ----------
    model : model
        Any model with scalar parameters (its ``combined_law_kappas()``).
    bands : list of Band
        The map's bands: ``s_peak`` [1/rad] and ``v_max_growth`` [km/h].

    Returns
    -------
    list of dict or None
        Per band ``{"veen": .., "sueoka": ..}`` [-] (None where the peak root is unknown);
        None unless the combined law applies (and kappa is not pinned).
    """
    laws = model.combined_law_kappas()
    if laws is None:
        return None
    batch = WearLoopBatch(model, 100.0)
    kap = np.asarray(laws[0] + laws[1], dtype=float)
    out = []
    for b in bands:
        s = complex(b.s_peak)
        if not np.isfinite(s) or s.real == 0:
            out.append(None)
            continue
        N, dN = batch.loop_matrix(s, b.v_max_growth)
        e = np.exp(2.0 * math.pi * s)
        A = np.expm1(2.0 * math.pi * s) * np.eye(N.shape[0]) + N
        U, _, Vh = np.linalg.svd(A)
        u, v = U[:, -1], Vh[-1].conj()
        den = u.conj() @ (2.0 * math.pi * e * v + dN @ v)
        shares = {}
        for name, kl in zip(("veen", "sueoka"), laws):
            with np.errstate(divide="ignore", invalid="ignore"):
                ratio = np.where(kap != 0, kl / kap, 0.0)
            ds = -(u.conj() @ (ratio[:, None] * N) @ v) / den
            shares[name] = float(ds.real / s.real)
        out.append(shares)
    return out
