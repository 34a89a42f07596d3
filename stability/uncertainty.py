"""What the data's error does to the bands of a model from receptances (:theory:`receptance`).

The bands are exact for the fitted K.  The true receptance lies within the fit residual plus
the data's stated uncertainty, ||dR(jW)|| <= eps(W)*||R(jW)|| (summed over the bodies,
:meth:`stability.coupling.Body.error_bound`).  To first order dK = -K dR K, and exactly (a
Neumann series) ||dK|| <= ||K||^2*||dR||/(1 - ||K||*||dR||) while ||K||*||dR|| < 1; an
eigenvalue of M = I - diag(kappa) F K F (|F| <= 1 on the imaginary axis) then moves by at most

    delta(W) = cond(V)*||diag(kappa)||*||dK||        (Bauer-Fike; V M's eigenvector matrix).

A band edge W_e, where |lambda_j(M(jW_e))| = 1, is then only known to lie where
||lambda_j(M(jW))| - 1| <= delta(W): the connected piece of that set around W_e, mapped to
speed by Omega = 2*pi*W/(2*pi*k + arg lambda_j) (widened by the phase's own +-asin(delta)),
is the edge's speed interval.  The peak growth per revolution |lambda_j| - 1 carries
+-delta; a band whose growth never exceeds its delta is undecided by the data.  A band whose
spot frequencies k*V/(2*pi*r) leave a body's data range is extrapolated.

What is sampled, and said so: eps(W) between data frequencies is the fit residual's local
RMS, interpolated (:meth:`stability.fit.RationalFit.relative_error`); the interval's ends are
found on a geometric scan of W refined by bisection.  For the continuous rail eps(W) is the
exact distance between the fit and the beam's receptance.
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from .patch import patch_angle, patch_filter

__all__ = ["eigenvalue_bound", "edge_intervals", "band_error_fields", "has_data_error", "SCAN_RATIO",
           "SCAN_SPAN", "EDGE_BISECTIONS"]

SCAN_RATIO = 1.02      # the scan away from an edge steps W by this factor (branches followed by continuity)
SCAN_SPAN = 1.5        # ... up to W_e*1.5 and W_e/1.5; an interval reaching that is reported open
EDGE_BISECTIONS = 40   # bisection steps of an interval's end (2^-40 of a scan step)


def _kappa(model) -> np.ndarray:
    return np.atleast_1d(np.asarray(model.kappa, dtype=float))


def _radius(model) -> float:
    return float(getattr(model, "r"))


def _K(model, lam) -> np.ndarray:
    K = np.asarray(model.K(lam))
    return K if K.ndim == np.ndim(lam) + 2 else K[..., None, None]


def _phi(model) -> np.ndarray:
    if getattr(model, "m", 1) > 1:
        return np.atleast_1d(model.phi)
    return np.atleast_1d(patch_angle(getattr(model, "patch_length", 0.0), model.r))


def _M(model, W: np.ndarray, k) -> np.ndarray:
    """M(jW) = I - diag(kappa) F K(jW) F at spot numbers k (F at s = j*k; 1 for point contacts)."""
    kap = _kappa(model)
    W = np.asarray(W, dtype=float)
    K = _K(model, 1j * W)
    phi = _phi(model)
    if np.any(phi > 0):
        kk = np.broadcast_to(np.asarray(k, dtype=float), W.shape)
        F = patch_filter(1j * kk[..., None], phi, getattr(model, "patch_pressure", "uniform"))[0]
        K = F[..., :, None] * K * F[..., None, :]
    return np.eye(kap.size) - kap[:, None] * K


def eigenvalue_bound(model, omega: ArrayLike, k: ArrayLike = 1) -> np.ndarray:
    """delta(W): how far the data's error can move an eigenvalue of M(jW) (section 15).

    delta = cond(V)*max|kappa_i|*||dK||, ||dK|| <= ||K||^2*||dR||/(1 - ||K||*||dR||)
    (inf where ||K||*||dR|| >= 1), ||dR|| the sum of the bodies' error bounds.  0 for a model
    without bodies (exact rational K).

    Parameters
    ----------
    model : ReceptanceModel, ReceptanceVehicle or WheelsetModel
        A model from receptances (``bodies``).
    omega : array_like
        Physical frequencies W [rad/s].
    k : array_like of int
        Spot number(s), broadcast against ``omega`` (only the patch filters depend on it).

    Returns
    -------
    np.ndarray
        delta [-], shape of ``omega``.
    """
    W = np.asarray(omega, dtype=float)
    bodies = tuple(getattr(model, "bodies", ()))
    if not bodies:
        return np.zeros(W.shape)
    dR = sum(b.error_bound(W) for b in bodies)
    K = _K(model, 1j * W)
    nK = np.linalg.norm(K, ord=2, axis=(-2, -1))
    x = nK * dR
    with np.errstate(divide="ignore", invalid="ignore"):
        dK = np.where(x < 1.0, nK ** 2 * dR / (1.0 - x), np.inf)
    M = _M(model, W, k)
    cond = np.ones(W.shape) if M.shape[-1] == 1 else np.linalg.cond(np.linalg.eig(M)[1])
    return cond * np.max(np.abs(_kappa(model))) * dK


def _nearest(lams: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """The eigenvalue of each row nearest its reference (the branch followed by continuity)."""
    return lams[np.arange(lams.shape[0]), np.argmin(np.abs(lams - ref[:, None]), axis=1)]


def _outside(model, W, k, ref):
    """(eigenvalue on ref's branch, whether ||lambda| - 1| > delta) at W (flat arrays)."""
    lam = _nearest(np.linalg.eigvals(_M(model, W, k)), ref)
    return lam, np.abs(np.abs(lam) - 1.0) > eigenvalue_bound(model, W, k)


def edge_intervals(model, k: ArrayLike, v_edge: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The speed intervals [km/h] in which the true edges near ``v_edge`` of k-spot bands lie.

    Vectorised over edges: the branch with |lambda_j| nearest 1 at the edge is followed by
    continuity on a geometric scan of W (ratio :data:`SCAN_RATIO`, out to :data:`SCAN_SPAN`)
    until ||lambda_j| - 1| > delta(W), then the crossing is bisected.

    Parameters
    ----------
    model : object
        A model from receptances (equal radii).
    k : array_like of int
        Spot numbers.
    v_edge : array_like
        The fitted model's edge speeds [km/h].

    Returns
    -------
    low, high : np.ndarray
        The intervals' ends [km/h].
    open_end : np.ndarray of bool
        The scan reached SCAN_SPAN on a side: the interval may be wider than reported.
    """
    k = np.atleast_1d(np.asarray(k, dtype=float))
    v = np.atleast_1d(np.asarray(v_edge, dtype=float))
    if not tuple(getattr(model, "bodies", ())):           # exact K: the edges are the answer
        return v.copy(), v.copy(), np.zeros(v.size, bool)
    r = _radius(model)
    Om = v / (3.6 * r)
    lams = np.linalg.eigvals(_M(model, Om * k, k))
    lam_e = lams[np.arange(v.size), np.argmin(np.abs(np.abs(lams) - 1.0), axis=1)]
    W_e = Om * (k + np.angle(lam_e) / (2 * math.pi))
    nS = int(math.ceil(math.log(SCAN_SPAN) / math.log(SCAN_RATIO)))
    ends = []
    opened = np.zeros(v.size, bool)
    for direction in (-1.0, 1.0):
        ref = lam_e.copy()
        inside_W, inside_lam = W_e.copy(), lam_e.copy()
        out_W = np.full(v.size, np.nan)
        active = np.ones(v.size, bool)
        for step in range(1, nS + 1):
            if not active.any():
                break
            Wt = W_e[active] * SCAN_RATIO ** (direction * step)
            lam, out = _outside(model, Wt, k[active], ref[active])
            idx = np.flatnonzero(active)
            hit = idx[out]
            out_W[hit] = Wt[out]
            keep = idx[~out]
            inside_W[keep], inside_lam[keep], ref[keep] = Wt[~out], lam[~out], lam[~out]
            active[hit] = False
        opened |= active
        a, b, ra = inside_W.copy(), out_W.copy(), inside_lam.copy()
        todo = np.flatnonzero(np.isfinite(b))
        for _ in range(EDGE_BISECTIONS):
            if not todo.size:
                break
            c = np.sqrt(a[todo] * b[todo])
            lam, out = _outside(model, c, k[todo], ra[todo])
            b[todo[out]] = c[out]
            a[todo[~out]], ra[todo[~out]] = c[~out], lam[~out]
        W_end = np.where(np.isfinite(b), b, a)
        ends.append((W_end, ra))
    (W_lo, lam_lo), (W_hi, lam_hi) = ends
    d_lo = eigenvalue_bound(model, W_lo, k)
    d_hi = eigenvalue_bound(model, W_hi, k)
    speed = lambda W, lam, shift: 3.6 * r * 2 * math.pi * W / (2 * math.pi * k + np.angle(lam) + shift)
    lo = speed(W_lo, lam_lo, np.arcsin(np.minimum(d_lo / np.abs(lam_lo), 1.0)))
    hi = speed(W_hi, lam_hi, -np.arcsin(np.minimum(d_hi / np.abs(lam_hi), 1.0)))
    return np.minimum(lo, v), np.maximum(hi, v), opened


def _data_range(model):
    rngs = [b.frequency_range for b in getattr(model, "bodies", ()) if b.frequency_range is not None]
    if not rngs:
        return None
    return max(r[0] for r in rngs), min(r[1] for r in rngs)


def band_error_fields(model, bands) -> tuple[list[dict], str]:
    """Per band, the fields the data's error adds (section 15), and the one-line fit statement.

    Parameters
    ----------
    model : object
        A model from receptances: :class:`~stability.receptance.ReceptanceModel`,
        :class:`~stability.receptance.ReceptanceVehicle` or a beam-track
        :class:`~stability.tracks.WheelsetModel` (others get zero intervals: exact K).
    bands : list of Band or TrackBand
        The map's bands (:class:`stability.bands.Band`, :class:`stability.tracks_bands.TrackBand`):
        ``k``, ``v_from``, ``v_to``, ``open_from``, ``open_to``, ``max_growth_per_rev``,
        ``v_max_growth``, ``branch`` (and ``s_peak``).

    Returns
    -------
    fields : list of dict
        One per band: ``v_from_range``, ``v_to_range`` ([low, high] km/h, None for an open end
        or a root that is not a chain root), ``growth_pm`` (+- on the peak growth per
        revolution [-]), ``undecided`` (the growth never exceeds the bound), ``extrapolated``
        (the band's spot frequencies leave a body's data range), ``range_open`` (an interval
        reached the scan's span).
    statement : str
        The fits in one line ("" when no body is fitted).
    """
    from .receptance import fit_statement

    r = _radius(model)
    data = _data_range(model)
    out, edges = [], []
    for n, b in enumerate(bands):
        k = int(b.k)
        chain = k >= 1 and getattr(b, "branch", "chain") not in ("off-chain", "real")
        f_lo = k * b.v_from / 3.6 / (2 * math.pi * r)
        f_hi = k * b.v_to / 3.6 / (2 * math.pi * r)
        extrapolated = bool(data is not None and (f_lo < data[0] or f_hi > data[1]))
        row = {"v_from_range": None, "v_to_range": None, "growth_pm": None, "undecided": False,
               "extrapolated": extrapolated, "range_open": False}
        if chain:
            for side, v, is_open in (("v_from_range", b.v_from, b.open_from),
                                     ("v_to_range", b.v_to, b.open_to)):
                if not is_open:
                    edges.append((n, side, k, float(v)))
            s_pk = getattr(b, "s_peak", None)
            w = float(np.imag(s_pk)) if s_pk is not None and np.isfinite(s_pk) else float(k)
            W_pk = b.v_max_growth / (3.6 * r) * w
            pm = float(eigenvalue_bound(model, np.array([W_pk]), k)[0])
            row["growth_pm"] = pm
            row["undecided"] = bool(b.max_growth_per_rev <= pm)
        out.append(row)
    if edges:
        lo, hi, op = edge_intervals(model, [e[2] for e in edges], [e[3] for e in edges])
        for (n, side, _, _), a, b_, o in zip(edges, lo, hi, op):
            out[n][side] = [float(a), float(b_)]
            out[n]["range_open"] = out[n]["range_open"] or bool(o)
    return out, fit_statement(model)


def has_data_error(model) -> bool:
    """Whether a model's K comes from data with an error (a fit, or a stated uncertainty).

    Such a model's bands carry their edge intervals (:func:`band_error_fields`); a hand-built
    K is exact and its bands are not widened.

    Parameters
    ----------
    model : model
        Any model (the protocol's ``fit_reports`` and, for data, ``bodies``).

    Returns
    -------
    bool
    """
    return bool(model.fit_reports) or any(getattr(b, "uncertainty", 0.0) > 0
                                          for b in getattr(model, "bodies", ()))
