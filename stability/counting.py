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

The boundary is sampled adaptively, for every batch row at once: an interval
is bisected until the phase step of g between its ends is below pi/4 and
|g_r - g_l| <= 4*min(|g_l|, |g_r|).  On the imaginary axis g passes within about
Cwear of the origin near every integer Im s; seed points (a geometric ladder
around each computed root, spacing growing by 4 from |Re s_k|) make this cheap,
and the bisection makes the result independent of the seeds.  A root on the
contour (g = 0 to rounding) or an interval that cannot be resolved marks the
row as failed; it is never counted silently.

For the quarter car, s = 0 is a structural root (H(0) = 1).  On a contour
along the imaginary axis it is excluded by a straight indentation from j*eps to
eps (eps far below the proven root bound), and reported separately.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .characteristic import TWO_PI, compact_rows
from .polynomials import polyval

if TYPE_CHECKING:
    from .characteristic import DelaySystem

MAX_PHASE_STEP = np.pi / 4
MAX_LEVELS = 64
RIGHT_DENSITY = 4        # samples per unit of Im s on the right edge (|e^(-2 pi s) mu| < 0.3 there)
LEFT_DENSITY = 12        # on a left edge off the axis (|e^(-2 pi s) mu| ~ e^(-2 pi sigma_min))
LEFT_DENSITY_AXIS = 6    # on the imaginary axis, between the seed ladders
LADDER = 8               # seed points each side of a near-axis root, spacing x4
ON_AXIS_TOL = 1e-6       # a left edge with |Re s| below this is treated as the imaginary axis
MAX_JUMP = 4             # an interval is resolved only if |g_r - g_l| <= MAX_JUMP*min(|g_l|, |g_r|)
TINY_INTERVAL = 1e-15    # relative interval length below which bisection gives up (double precision)
WINDING_TOL = 1e-6       # accumulated winding must be this close to an integer
REAL_GRID_FLOOR = 1e-12  # the geometric real-axis grid starts no lower than this times sigma_right
INDENT_FRACTION = 1e-3   # indentation radius around s = 0: this fraction of the root bound ...
INDENT_MIN = 1e-12       # ... but at least this [1/rad]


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


def count_zeros(sysm: DelaySystem, sigma_left: ArrayLike, sigma_right: ArrayLike, K: float,
                seeds_imag: np.ndarray | None = None, seed_scale: np.ndarray | None = None,
                indent: ArrayLike | None = None, rows: np.ndarray | None = None,
                keep_points: bool = False, top_seeds: tuple | None = None) -> CountResult:
    """Count zeros of det A inside the rectangle for each batch row (argument principle).

    zeros(det A) = winding(g) + zeros(det M) (:theory:`wear-loop`; module docstring).

    Parameters
    ----------
    sysm : DelaySystem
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

    g = sysm.return_difference_grid(Z, rows)
    row_id = np.repeat(np.arange(n), Z.shape[1] - 1)
    zl, zr = Z[:, :-1].ravel(), Z[:, 1:].ravel()
    gl, gr = g[:, :-1].ravel(), g[:, 1:].ravel()
    ag = np.abs(g)
    al, ar = ag[:, :-1].ravel(), ag[:, 1:].ravel()
    tau = np.broadcast_to(np.arange(Z.shape[1], dtype=float), Z.shape)
    tl, tr = tau[:, :-1].ravel(), tau[:, 1:].ravel()
    kept = []                  # accepted intervals: (row, tau_left, s_left, g_left)
    acc = np.zeros(n)
    min_abs = np.min(ag, axis=1)
    points = np.full(n, Z.shape[1])
    bad_row = ~np.all(np.isfinite(g), axis=1) | np.any(g == 0, axis=1)
    message = [""] * n
    for i in np.flatnonzero(bad_row):
        message[i] = ("a root lies on the contour (g = 0)" if np.any(g[i] == 0) else
                      "det M vanishes on the contour (a mechanical pole on the boundary)")

    for _level in range(MAX_LEVELS):
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = gr / gl
        d = np.angle(ratio)
        bad = (np.abs(d) > MAX_PHASE_STEP) | (np.abs(gr - gl) > MAX_JUMP * np.minimum(al, ar))
        bad &= np.isfinite(ratio)
        acc += np.bincount(row_id, weights=np.where(bad, 0.0, d), minlength=n)
        if keep_points:
            kept.append((row_id[~bad], tl[~bad], zl[~bad], gl[~bad]))
        if not bad.any():
            break
        zl, zr, gl, gr, rid = zl[bad], zr[bad], gl[bad], gr[bad], row_id[bad]
        tl, tr, al, ar = tl[bad], tr[bad], al[bad], ar[bad]
        tiny = np.abs(zr - zl) <= TINY_INTERVAL * (1 + np.abs(zl))
        if tiny.any():
            for i in np.unique(rid[tiny]):
                bad_row[i] = True
                message[i] = "a root lies on the contour (|g| ~ 0 cannot be resolved)"
            keep = ~tiny
            zl, zr, gl, gr, rid, tl, tr, al, ar = (a[keep] for a in (zl, zr, gl, gr, rid, tl, tr, al, ar))
        zm = 0.5 * (zl + zr)
        tm = 0.5 * (tl + tr)
        gm = sysm.return_difference(zm, rows[rid])
        am = np.abs(gm)
        for i in np.unique(rid[gm == 0]):
            bad_row[i] = True
            message[i] = "a root lies on the contour (g = 0)"
        order = np.lexsort((am, rid))
        first = np.ones(order.size, bool)
        first[1:] = rid[order][1:] != rid[order][:-1]
        idx = order[first]
        min_abs[rid[idx]] = np.minimum(min_abs[rid[idx]], am[idx])
        points += np.bincount(rid, minlength=n)
        zl, zr = np.concatenate([zl, zm]), np.concatenate([zm, zr])
        gl, gr = np.concatenate([gl, gm]), np.concatenate([gm, gr])
        al, ar = np.concatenate([al, am]), np.concatenate([am, ar])
        tl, tr = np.concatenate([tl, tm]), np.concatenate([tm, tr])
        row_id = np.concatenate([rid, rid])
    else:
        for i in np.unique(row_id):
            bad_row[i] = True
            message[i] = "contour refinement did not converge"

    winding_raw = 2.0 * acc / (2.0 * np.pi)
    winding = np.rint(np.nan_to_num(winding_raw)).astype(int)
    off = np.abs(winding_raw - winding) > WINDING_TOL
    for i in np.flatnonzero(off & ~bad_row):
        bad_row[i] = True
        message[i] = f"winding {winding_raw[i]:.6f} is not an integer"

    poles = sysm.mechanical_poles()[rows]
    inside = ((poles.real > sL[:, None]) & (poles.real < sR[:, None])
              & (np.abs(poles.imag) < K))
    poles_inside = inside.sum(axis=1)
    path = None
    if keep_points:
        r_all = np.concatenate([k[0] for k in kept])
        t_all = np.concatenate([k[1] for k in kept])
        z_all = np.concatenate([k[2] for k in kept])
        g_all = np.concatenate([k[3] for k in kept])
        order = np.lexsort((t_all, r_all))
        r_all, z_all, g_all = r_all[order], z_all[order], g_all[order]
        path = []
        for i in range(n):
            sel = r_all == i
            path.append((np.append(z_all[sel], Z[i, -1]), np.append(g_all[sel], g[i, -1])))
    return CountResult(count=winding + poles_inside, winding=winding, winding_raw=winding_raw,
                       poles_inside=poles_inside, min_abs_g=min_abs, points=points,
                       ok=~bad_row, message=message, path=path)


def count_positive_real_roots(sysm: DelaySystem, start: ArrayLike, sigma_right: ArrayLike,
                              rows: np.ndarray | None = None, n: int = 200) -> np.ndarray:
    """Real roots of det A in (start, sigma_right]: sign changes of the real g(sigma).

    ``start`` is 0 (or the indentation radius for the quarter car).  The grid is
    geometric from start to sigma_right; a simple real root always changes the
    sign of g.

    Parameters
    ----------
    sysm : DelaySystem
        The batch.
    start : array_like (nrows,)
        Lower end of the interval [1/rad] (0, or the indentation radius).
    sigma_right : array_like (nrows,)
        Upper end [1/rad], beyond the proven root bound.
    rows : int array (nrows,), optional
        Batch rows (default: all).
    n : int
        Grid points per row.

    Returns
    -------
    np.ndarray of int, shape (nrows,)
        Sign changes of g on the grid (the real roots ``rhp_real``, :theory:`conventions`).
    """
    if rows is None:
        rows = np.arange(sysm.size)
    m = rows.size
    start = np.broadcast_to(np.asarray(start, float), (m,))
    sR = np.broadcast_to(np.asarray(sigma_right, float), (m,))
    lo = np.maximum(start, sR * REAL_GRID_FLOOR)
    t = np.linspace(0.0, 1.0, n)
    sig = np.exp(np.log(lo)[:, None] + (np.log(sR) - np.log(lo))[:, None] * t)
    sig[:, 0] = np.where(start > 0, start, 0.0)
    g = sysm.return_difference(sig.ravel().astype(complex), np.repeat(rows, n)).real.reshape(m, n)
    sgn = np.sign(g)
    return np.sum(sgn[:, 1:] * sgn[:, :-1] < 0, axis=1)


# ------------------------------------------------------------------ contours of the region
def contour_features(sysm: DelaySystem, mech: np.ndarray) -> np.ndarray:
    """Seeds for the contour: the mechanical poles (exact) and roots, mirrored to Im >= 0.

    A zero and a pole close to an edge change arg g by 2*pi within a window as narrow
    as their distance to it; seeds there let the bisection resolve it.

    Parameters
    ----------
    sysm : DelaySystem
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


def rhp_count(sysm: DelaySystem, ax: AxisSetup, chain: np.ndarray, feats: np.ndarray,
              sR: np.ndarray, K: float, keep_points: bool = False) -> CountResult:
    """Argument-principle count on the right-half contour of :func:`axis_setup`.

    Parameters
    ----------
    sysm : DelaySystem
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


def region_count(sysm: DelaySystem, feats: np.ndarray, sigma_min: float, sR: np.ndarray,
                 K: float) -> CountResult:
    """Argument-principle count on the whole region (completeness check).

    Parameters
    ----------
    sysm : DelaySystem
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


def axis_setup(sysm: DelaySystem, chain: np.ndarray, cert: np.ndarray, mech: np.ndarray,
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
    sysm : DelaySystem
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


# ------------------------------------------------------------------ strip-by-strip Rouche
ROUCHE_MARGIN = 0.5     # the perturbation bound must stay below half of min|g0|: room for rounding
POLE_DISTANCE_SAFETY = 0.99   # computed poles are exact to ~1e-13 relative; shrink their distances


@dataclass
class StripCount:
    """Zeros of det A in each unit strip, proven by Rouche's theorem.

    Attributes
    ----------
    count : np.ndarray of int, shape (B, kmax + 1)
        ``count[b, k]``: zeros in the rectangle sigma_left <= Re s <= sigma_right,
        k - 1/2 < Im s < k + 1/2 (for k = 0 the whole strip |Im s| < 1/2, both halves).
    ok : np.ndarray of bool, shape (B, kmax + 1)
        Where the count is proven.
    margin : np.ndarray, shape (B, kmax + 1)
        Smallest ratio min|g0| / (bound of |g - g0|) met on the strip's boundary [-]
        (> 1/ROUCHE_MARGIN where the proof holds).
    """

    count: np.ndarray
    ok: np.ndarray
    margin: np.ndarray


def _segment_distances(P, x0, x1, y0, y1):
    """Distance from each pole P (B, 1, m) to the axis-parallel segment [x0, x1] x [y0, y1]."""
    px, py = P.real, P.imag
    dx = np.maximum(np.maximum(x0 - px, 0.0), px - x1)
    dy = np.maximum(np.maximum(y0 - py, 0.0), py - y1)
    return np.hypot(dx, dy)


def strip_counts(sysm: DelaySystem, mu_centre: np.ndarray, sigma_left: ArrayLike,
                 sigma_right: ArrayLike, kmax: int) -> StripCount:
    """Count the zeros of det A in every unit strip by Rouche's theorem (vectorised).

    In the strip around Im s = k, compare g(s) = 1 - e^(-2*pi*s)*mu(s) with
    g0(s) = 1 - c*e^(-2*pi*s), c = mu(j*k): g0 has exactly one zero per unit strip,
    s = (Log c + 2*pi*j*k)/(2*pi), and g - g0 = -e^(-2*pi*s)*(R(s)/D(s) - R(j*k)/D(j*k))
    with mu - 1 = q_inf + R/D (deg R < deg D; the shipped models: R/D = Cwear*H).
    If |g - g0| < |g0| on the strip's boundary, Rouche's theorem for meromorphic
    functions gives zeros(g) - poles(g) = zeros(g0) inside; the poles of g are the
    zeros of det M (known exactly as polynomial roots) and the zeros of det A are
    those of g (det A = -det M * g).  So the strip holds zeros(g0) + poles inside.

    Bounds on each of the four edges (all rigorous, no sampling):

    * |g0| from below in closed form: on Im s = k +- 1/2, e^(-2*pi*s) = -e^(-2*pi*Re s)
      and |1 + c*x| is minimised over x = e^(-2*pi*sigma) exactly; on Re s = sigma,
      |g0| >= | |c|*e^(-2*pi*sigma) - 1 |;
    * |R(s)/D(s)| from above: |R(s)| <= sum |r_i|*rho^i with rho the largest |s| on the
      edge, and |D(s)| >= |d_n|*prod_i dist(p_i, edge) (the factorised polynomial,
      poles p_i);
    * |e^(-2*pi*s)| <= e^(-2*pi*min Re s) on the edge.

    Parameters
    ----------
    sysm : DelaySystem
        The batch.
    mu_centre : complex array (B, kmax + 1)
        mu(j*k) [-] for k = 0..kmax (:theory:`wear-loop`).
    sigma_left, sigma_right : array (B,)
        Region edges [1/rad].
    kmax : int
        Highest strip index (spot number) [-].

    Returns
    -------
    StripCount
        Zeros per strip, where proven.
    """
    B = sysm.size
    k = np.arange(kmax + 1, dtype=float)
    sL = np.broadcast_to(np.asarray(sigma_left, float), (B,))[:, None]
    sR = np.broadcast_to(np.asarray(sigma_right, float), (B,))[:, None]
    y0 = np.where(k == 0, -0.5, k - 0.5)[None, :]
    y1 = (k + 0.5)[None, :]
    c = mu_centre
    # mu - 1 = Q/D = q_inf + R/D with q_inf = Q/D at infinity and deg R < deg D (for the
    # shipped models q_inf = -Cwear and R = Cwear*cr*adj11): only R/D varies, bound it
    q_inf = (sysm.Q[:, -1] / sysm.D[:, -1])[:, None]
    Rc = sysm.Q - q_inf * sysm.D
    Rc[:, -1] = 0.0
    # with a contact patch mu - 1 = F^2*(q_inf + R/D) (docs/theory/patch.rst): P = F^2 varies
    # too; |P| <= cosh(phi*|Re s|)^2 and |P'| <= 2*phi*cosh(phi*|Re s|)^2 (stability.patch)
    phi = sysm.phi[:, None]
    if sysm.has_patch:
        rows = np.repeat(np.arange(B), kmax + 1)
        P0 = sysm.filter2((1j * np.broadcast_to(k, (B, kmax + 1))).ravel(), rows)[0].reshape(B, kmax + 1)
    else:
        P0 = np.ones((B, kmax + 1))
    H0 = np.abs(c - 1.0 - P0 * q_inf)                  # |P0*R/D| at the strip's centre j*k
    P = sysm.mechanical_poles()[:, None, :]
    lead = np.abs(sysm.D[:, -1])[:, None]
    absA = np.abs(Rc)
    # partial fractions R/D = sum_i res_i/(s - p_i) (simple poles): |R/D| <= sum |res_i|/dist_i,
    # tight next to a single pole where the coefficient majorant of R is not
    poles = sysm.mechanical_poles()
    with np.errstate(divide="ignore", invalid="ignore"):
        res = polyval(Rc[:, None, :], poles) / polyval(sysm.dD[:, None, :], poles)
        sep = np.abs(poles[:, :, None] - poles[:, None, :]) + np.where(
            np.eye(poles.shape[1], dtype=bool), np.inf, 0.0)
        simple = (sep.min(axis=(1, 2), initial=np.inf)        # initial: no poles (a constant K)
                  > POLE_SEPARATION * np.abs(poles).max(axis=1, initial=0.0))
    abs_res = np.where(simple[:, None] & np.isfinite(res), np.abs(res) * (1 + RESIDUE_SAFETY), np.inf)
    xL, xR = np.exp(-TWO_PI * sL), np.exp(-TWO_PI * sR)
    # |g0| from below on each edge
    ac = np.abs(c)
    re_c = c.real
    xstar = np.clip(-re_c / np.maximum(ac ** 2, 1e-300), xR, xL)
    g_horiz = np.sqrt(np.maximum(1.0 + 2.0 * re_c * xstar + ac ** 2 * xstar ** 2, 0.0))
    g_left = np.abs(ac * xL - 1.0)
    g_right = np.abs(ac * xR - 1.0)
    def rd_bound(x0, x1, ya, yb):
        """|R/D| on the segment [x0, x1] x [ya, yb] from above: the better of two bounds.

        Parameters
        ----------
        x0, x1 : np.ndarray
            Real-part ends of the segment [1/rad].
        ya, yb : np.ndarray
            Imaginary-part ends of the segment [1/rad].
        """
        R = np.maximum.reduce([np.hypot(x0, ya), np.hypot(x0, yb), np.hypot(x1, ya), np.hypot(x1, yb)])
        Abound = polyval(absA[:, None, :], R)     # sum_i |c_i| R^i
        dist = _segment_distances(P, x0[..., None], x1[..., None], ya[..., None], yb[..., None])
        Dlow = lead * np.prod(POLE_DISTANCE_SAFETY * dist, axis=-1)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.minimum(Abound / Dlow,
                              np.sum(abs_res[:, None, :] / (POLE_DISTANCE_SAFETY * dist), axis=-1))

    # the horizontal lines Im s = l - 1/2, l = 0..kmax + 1, once each: strip k has line k
    # below and line k + 1 above (the edge between two strips is bounded once)
    yl = (np.arange(kmax + 2) - 0.5)[None, :]
    Hl = rd_bound(sL, sR, yl, yl)
    # edges: (x0, x1, y0, y1, min Re s, lower bound of |g0|, |R/D| bound if known)
    edges = ((sL, sR, y0, y0, sL, g_horiz, Hl[:, :-1]), (sL, sR, y1, y1, sL, g_horiz, Hl[:, 1:]),
             (sL, sL, y0, y1, sL, g_left, None), (sR, sR, y0, y1, sR, g_right, None))
    margin = np.full((B, kmax + 1), np.inf)
    for x0, x1, ya, yb, smin, g0, Hknown in edges:
        Hb = rd_bound(x0, x1, ya, yb) if Hknown is None else Hknown
        with np.errstate(divide="ignore", invalid="ignore"):
            if sysm.has_patch:
                cmax = np.cosh(phi * np.maximum(np.abs(x0), np.abs(x1))) ** 2
                dist_c = np.maximum.reduce([np.hypot(x0, ya - k), np.hypot(x0, yb - k),
                                            np.hypot(x1, ya - k), np.hypot(x1, yb - k)])
                dP = np.minimum(cmax + np.abs(P0), 2 * phi * cmax * dist_c)
                E = np.exp(-TWO_PI * smin) * (np.abs(q_inf) * dP + cmax * Hb + H0)
            else:
                E = np.exp(-TWO_PI * smin) * (Hb + H0)
            ratio = np.where(E > 0, g0 / E, np.where(g0 > 0, np.inf, 0.0))
        margin = np.minimum(margin, np.nan_to_num(ratio, nan=0.0))
    ok = margin > 1.0 / ROUCHE_MARGIN
    with np.errstate(divide="ignore"):
        sig0 = np.log(ac) / TWO_PI
    zeros_g0 = ((sig0 > sL) & (sig0 < sR)).astype(int)
    Pr, Pi = sysm.mechanical_poles().real[:, None, :], sysm.mechanical_poles().imag[:, None, :]
    inside = (Pr > sL[..., None]) & (Pr < sR[..., None]) & (Pi > y0[..., None]) & (Pi < y1[..., None])
    return StripCount(count=zeros_g0 + inside.sum(-1), ok=ok, margin=margin)


POLE_SEPARATION = 1e-6      # poles closer than this (relative): no partial-fraction bound
RESIDUE_SAFETY = 1e-6       # relative margin on residues computed in double precision


