"""Zero counts by the argument principle on rectangles in the s-plane.

The count of zeros of det A in the rectangle sigma_left <= Re s <= sigma_right,
|Im s| < K uses the factorisation det A = -det M * g with the return difference

    g(s) = 1 - e^(-2*pi*s) * mu(s)

so that  zeros(det A) = winding(g) + zeros(det M)  inside the rectangle (the
zeros of det M are the poles of g and are known exactly as polynomial roots).
g is well scaled (|g| <= ~2) where det A is of order 1e10..1e22.

Because the system is real, g(conj s) = conj g(s): the winding over the whole
rectangle is twice the change of arg g along the upper half of the boundary,
from (sigma_right, 0) up, left along Im s = K, and down to (sigma_left, 0).
K is a half-integer, where e^(-2*pi*s) is real and negative and g stays near 2.

The boundary is sampled adaptively, for every batch row at once, by the certificate
layer's counter (:func:`stability.certificate.argument.count_paths`: phase steps below
pi/4, derivative predictions of log g that agree with the measured increments, and
rounding bounds of g, :class:`stability.certify.ReturnDifference`, with the mpmath
fallback where double precision cannot decide).  On the imaginary axis g passes
within about Cwear of the origin near every integer Im s; seed points (a geometric
ladder around each computed root, spacing growing by 4 from |Re s_k|) make this
cheap, and the bisection makes the result independent of the seeds.  A root on the
contour (g = 0 to rounding) or an interval that cannot be resolved marks the row as
failed; it is never counted silently.

For the quarter car, s = 0 is a structural root (H(0) = 1).  On a contour
along the imaginary axis it is excluded by a straight indentation from j*eps to
eps (eps far below the proven root bound), and reported separately.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ..certificate import Resolver
from ..certificate.argument import count_paths
from ..certificate.realzeros import real_zeros
from ..certify import ReturnDifference, rouche_data
from ..polynomials import compact_rows

if TYPE_CHECKING:
    from ..characteristic import WearLoopBatch
    from .axis import AxisSetup

__all__ = ["RIGHT_DENSITY", "LEFT_DENSITY", "LEFT_DENSITY_AXIS", "LADDER", "ON_AXIS_TOL", "REAL_GRID_FLOOR",
           "CountResult", "count_zeros", "count_positive_real_roots", "contour_features", "SEED_RANGE",
           "rhp_count", "region_count"]


RIGHT_DENSITY = 4        # samples per unit of Im s on the right edge (|e^(-2 pi s) mu| < 0.3 there)
LEFT_DENSITY = 12        # on a left edge off the axis (|e^(-2 pi s) mu| ~ e^(-2 pi sigma_min))
LEFT_DENSITY_AXIS = 6    # on the imaginary axis, between the seed ladders
LADDER = 8               # seed points each side of a near-axis root, spacing x4
ON_AXIS_TOL = 1e-6       # a left edge with |Re s| below this is treated as the imaginary axis
REAL_GRID_FLOOR = 1e-12  # the geometric real-axis grid starts no lower than this times sigma_right


@dataclass
class CountResult:
    """Argument-principle count for each batch row.

    Attributes
    ----------
    count : np.ndarray of int
        Zeros of det A inside the rectangle [-].
    winding : np.ndarray of int
        Winding number of g about the origin [turns].
    winding_raw : np.ndarray
        The winding before rounding [turns].
    poles_inside : np.ndarray of int
        Zeros of det M inside (poles of g) [-].
    min_abs_g : np.ndarray
        Smallest |g| met on the contour [-].
    points : np.ndarray of int
        Evaluations of g used per row.
    ok : np.ndarray of bool
        The count is proven (contour resolved, winding an integer).
    message : list of str
        Per row: "" or the reason for failure.
    path : list or None
        Per row (``keep_points=True``): (s [1/rad], g [-]) along the upper half, in order.
    """

    count: np.ndarray          # zeros of det A inside (int)
    winding: np.ndarray        # winding number of g (int)
    winding_raw: np.ndarray    # winding before rounding (float)
    poles_inside: np.ndarray   # zeros of det M inside (int)
    min_abs_g: np.ndarray      # smallest |g| met on the contour
    points: np.ndarray         # evaluations used per row
    ok: np.ndarray             # bool
    message: list              # per row: "" or the reason for failure
    path: list = None          # per row (keep_points=True): (s, g) along the upper half, in order


def _ladder(centre, scale):
    """Seed points centre +- scale*4^j (j = -1..LADDER-2) and centre, flattened per row."""
    offs = scale[..., None] * 4.0 ** np.arange(-1, LADDER - 1)
    pts = np.concatenate([centre[..., None] - offs, centre[..., None], centre[..., None] + offs], -1)
    return pts.reshape(centre.shape[0], -1)


def _linspace(a, b, n):
    """n points from a to b for each row (a, b of shape (rows,))."""
    t = np.linspace(0.0, 1.0, n)
    return a[:, None] + (b - a)[:, None] * t


def count_zeros(sysm: WearLoopBatch, sigma_left: ArrayLike, sigma_right: ArrayLike, K: float,
                seeds_imag: np.ndarray | None = None, seed_scale: np.ndarray | None = None,
                indent: ArrayLike | None = None, rows: np.ndarray | None = None,
                keep_points: bool = False, top_seeds: tuple | None = None) -> CountResult:
    """Count zeros of det A inside the rectangle for each batch row (argument principle).

    zeros(det A) = winding(g) + zeros(det M) (:theory:`wear-loop`; module docstring).

    Parameters
    ----------
    sysm : WearLoopBatch
        The batch of characteristic functions.
    sigma_left, sigma_right : array (nrows,)
        Left and right edges [1/rad] (normalised s).
    K : float
        Half-height of the rectangle [1/rad] (a half-integer).
    seeds_imag, seed_scale : arrays (nrows, m), optional
        Im s of known near-axis roots and their |Re s|: seed ladders on the left edge.
    indent : array (nrows,) of float, optional
        Where > 0, indent around s = 0 with this radius (left edge must be 0).
    rows : int array (nrows,), optional
        Batch rows (default: all).
    keep_points : bool
        Also return the sampled upper-half path (s and g, in path order) per row.
    top_seeds : (re, scale) arrays (nrows, m), optional
        Re s of poles or roots near the top edge and their distance to it.

    Returns
    -------
    CountResult
        Counts per row; rows whose contour could not be resolved have ``ok`` False.

    Notes
    -----
    Seeds should include the mechanical poles (known exactly) and roots near an
    edge: a zero and a pole straddling an edge change arg g by 2*pi within a
    window as narrow as their distance, which samples far apart cannot see; a
    seed ladder there makes the bisection resolve it.
    """
    if rows is None:
        rows = np.arange(sysm.size)
    n = rows.size
    sL = np.broadcast_to(np.asarray(sigma_left, float), (n,)).astype(float)
    sR = np.broadcast_to(np.asarray(sigma_right, float), (n,)).astype(float)
    eps = np.zeros(n) if indent is None else np.broadcast_to(np.asarray(indent, float), (n,))
    Kv = np.full(n, float(K))

    right = sR[:, None] + 1j * _linspace(np.zeros(n), Kv, int(np.ceil(RIGHT_DENSITY * K)) + 2)
    top_re = _linspace(sR, sL, 9)[:, 1:]
    if top_seeds is not None:
        tr_ = _ladder(np.asarray(top_seeds[0], float), np.asarray(top_seeds[1], float))
        ok = np.isfinite(tr_) & (tr_ > sL[:, None]) & (tr_ < sR[:, None])
        tr_ = np.where(ok, tr_, sL[:, None])
        top_re = np.sort(np.concatenate([top_re, tr_], 1), axis=1)[:, ::-1]
    top = top_re + 1j * Kv[:, None]
    on_axis = np.all(np.abs(sL) < ON_AXIS_TOL)     # the imaginary axis (or a line very near it)
    density = LEFT_DENSITY_AXIS if (seeds_imag is not None and on_axis) else LEFT_DENSITY
    nb = int(np.ceil(density * K)) + 2
    left_im = _linspace(Kv, eps, nb)[:, 1:]
    if seeds_imag is not None:
        pts = _ladder(np.asarray(seeds_imag, float), np.asarray(seed_scale, float))
        good = np.isfinite(pts) & (pts > eps[:, None]) & (pts < Kv[:, None])
        pts = np.where(good, pts, Kv[:, None])
        left_im = np.sort(np.concatenate([left_im, pts], 1), axis=1)[:, ::-1]
    left = sL[:, None] + 1j * left_im
    chord = sL[:, None] + eps[:, None] * (np.linspace(0, 1, 5)[1:] + 1j * np.linspace(1, 0, 5)[1:])
    Z = np.concatenate([right, top, left, chord], axis=1)

    res = count_paths(Resolver(ReturnDifference(sysm)), Z, rows=rows,
                      weight=2.0, keep_path=keep_points)
    winding = np.rint(np.nan_to_num(res.winding_raw)).astype(int)
    poles = sysm.mechanical_poles()[rows]
    inside = ((poles.real > sL[:, None]) & (poles.real < sR[:, None])
              & (np.abs(poles.imag) < K))
    poles_inside = inside.sum(axis=1)
    return CountResult(count=winding + poles_inside, winding=winding, winding_raw=res.winding_raw,
                       poles_inside=poles_inside, min_abs_g=np.exp(res.min_logabs),
                       points=res.points, ok=res.ok, message=res.message, path=res.path)


def count_positive_real_roots(sysm: WearLoopBatch, start: ArrayLike, sigma_right: ArrayLike,
                              rows: np.ndarray | None = None, n: int = 200) -> np.ndarray:
    """Real roots of det A in [start, sigma_right], proven (the certificate layer's isolation).

    ``start`` is 0 (or the indentation radius for the quarter car, or the contour's left
    edge).  The zeros counted are those of the entire function
    H(s) = D(s)*(e^(2*pi*s) - 1) - P(s)*Q(s) (the zeros of det A, :func:`stability.certify.rouche_data`),
    real on the real axis: :func:`stability.certificate.realzeros.real_zeros` covers the
    interval by discs, each proven free of zeros (Taylor bound with rounding) or holding
    exactly one, real, zero (Rouche), halving the others.  A double real root, or one on
    ``start``, cannot be isolated: the row's count is then -1 (not proven), never a guess.

    Parameters
    ----------
    sysm : WearLoopBatch
        The batch.
    start : array_like (nrows,)
        Lower end of the interval [1/rad] (0, the indentation radius, or the contour's edge).
    sigma_right : array_like (nrows,)
        Upper end [1/rad], beyond the proven root bound.
    rows : int array (nrows,), optional
        Batch rows (default: all).
    n : int
        Starting points per row, geometric from start to sigma_right (the segments'
        ends; the discs halve them where a proof needs it).

    Returns
    -------
    np.ndarray of int, shape (nrows,)
        The real roots (``rhp_real``, :theory:`conventions, certification`); -1 where not proven.
    """
    if rows is None:
        rows = np.arange(sysm.size)
    m = rows.size
    start = np.broadcast_to(np.asarray(start, float), (m,))
    sR = np.broadcast_to(np.asarray(sigma_right, float), (m,))
    lo = np.maximum(start, sR * REAL_GRID_FLOOR)
    t = np.linspace(0.0, 1.0, n)
    sig = np.exp(np.log(lo)[:, None] + (np.log(sR) - np.log(lo))[:, None] * t)
    sig[:, 0] = start
    sig[:, -1] = sR
    sig = np.maximum.accumulate(sig, axis=1)
    zero = lambda c: np.zeros(c.size, int)
    data = lambda c, h, r: rouche_data(sysm, r, c.astype(complex), zero(c), h)
    keep = sig[:, 1:] > sig[:, :-1]
    seg = np.broadcast_to(np.arange(m)[:, None], keep.shape)[keep]
    found = real_zeros(data, sig[:, :-1][keep], sig[:, 1:][keep], rows=rows[seg])
    count = np.zeros(m, int)
    np.add.at(count, seg, found.count)
    bad = np.zeros(m, bool)
    bad[seg[found.count < 0]] = True
    return np.where(bad, -1, count)


# ------------------------------------------------------------------ contours of the region
def contour_features(sysm: WearLoopBatch, mech: np.ndarray) -> np.ndarray:
    """Seeds for the contour: the mechanical poles (exact) and roots, mirrored to Im >= 0.

    A zero and a pole close to an edge change arg g by 2*pi within a window as narrow
    as their distance to it; seeds there let the bisection resolve it.

    Parameters
    ----------
    sysm : WearLoopBatch
        The batch.
    mech : np.ndarray complex, shape (size, m)
        Mechanical roots of det A [1/rad] (NaN where absent).

    Returns
    -------
    np.ndarray complex, shape (size, deg + m)
        Poles of g and mechanical roots [1/rad], with Im >= 0 (NaN where absent).
    """
    feats = np.concatenate([sysm.mechanical_poles(), np.where(np.isfinite(mech), mech, np.nan)], axis=1)
    return np.where(feats.imag >= 0, feats, np.conj(feats))


SEED_RANGE = 0.1     # features farther than this from an edge need no seeds (the base grid resolves them)


def _near(centre, scale):
    """Keep the seeds with scale < SEED_RANGE, compacted to the widest row (NaN padded)."""
    keep = np.isfinite(centre) & np.isfinite(scale) & (scale < SEED_RANGE)
    return compact_rows(keep, centre, scale, fills=(np.nan, np.nan))


def rhp_count(sysm: WearLoopBatch, ax: AxisSetup, chain: np.ndarray, feats: np.ndarray,
              sR: np.ndarray, K: float, keep_points: bool = False) -> CountResult:
    """Argument-principle count on the right-half contour of :func:`axis_setup`.

    Parameters
    ----------
    sysm : WearLoopBatch
        The batch.
    ax : AxisSetup
        Left edge and indentation per row.
    chain : np.ndarray complex, shape (size, kmax + 1)
        Wear-chain roots [1/rad] (seed ladders on the left edge).
    feats : np.ndarray complex
        Output of :func:`contour_features`.
    sR : np.ndarray (size,)
        Right edge [1/rad], beyond the proven bound on Re s.
    K : float
        Half-height [1/rad], a half-integer.
    keep_points : bool
        Also return the sampled path.

    Returns
    -------
    CountResult
        Zeros in the right-half rectangle (``rhp_total`` of the contour).
    """
    fi, fs = _near(feats.imag, np.abs(feats.real - ax.sigma_left[:, None]))
    return count_zeros(sysm, ax.sigma_left, sR, K,
                       seeds_imag=np.concatenate([chain.imag, fi], axis=1),
                       seed_scale=np.concatenate([ax.seed_scale, fs], axis=1),
                       indent=ax.eps if sysm.structural_zero else None,
                       top_seeds=_top_seeds(feats, K), keep_points=keep_points)


def _top_seeds(feats, K):
    """Seeds on the top edge Im s = K from the features near it (None if none)."""
    tr, ts = _near(feats.real, np.abs(feats.imag - K))
    return (tr, ts) if tr.shape[1] else None


def region_count(sysm: WearLoopBatch, feats: np.ndarray, sigma_min: float, sR: np.ndarray,
                 K: float) -> CountResult:
    """Argument-principle count on the whole region (completeness check).

    Parameters
    ----------
    sysm : WearLoopBatch
        The batch.
    feats : np.ndarray complex
        Output of :func:`contour_features`.
    sigma_min : float
        Left edge of the region [1/rad].
    sR : np.ndarray (size,)
        Right edge [1/rad], beyond the proven bound on Re s.
    K : float
        Half-height [1/rad], a half-integer.

    Returns
    -------
    CountResult
        All zeros of det A in sigma_min <= Re s <= sR, |Im s| < K.
    """
    fi, fs = _near(feats.imag, np.abs(feats.real - sigma_min))
    return count_zeros(sysm, np.full(sysm.size, sigma_min), sR, K,
                       seeds_imag=fi if fi.shape[1] else None, seed_scale=fs if fi.shape[1] else None,
                       top_seeds=_top_seeds(feats, K))
