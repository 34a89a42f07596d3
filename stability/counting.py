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

import numpy as np

MAX_PHASE_STEP = np.pi / 4
MAX_LEVELS = 64
RIGHT_DENSITY = 4        # samples per unit of Im s on the right edge (|e^(-2 pi s) mu| < 0.3 there)
LEFT_DENSITY = 12        # on a left edge off the axis (|e^(-2 pi s) mu| ~ e^(-2 pi sigma_min))
LEFT_DENSITY_AXIS = 6    # on the imaginary axis, between the seed ladders
LADDER = 8               # seed points each side of a near-axis root, spacing x4


@dataclass
class CountResult:
    """Argument-principle count for each batch row."""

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
    t = np.linspace(0.0, 1.0, n)
    return a[:, None] + (b - a)[:, None] * t


def count_zeros(sysm, sigma_left, sigma_right, K, seeds_imag=None, seed_scale=None,
                indent=None, rows=None, keep_points: bool = False, top_seeds=None) -> CountResult:
    """Count zeros of det A inside the rectangle for each batch row.

    Parameters
    ----------
    sysm : DelaySystem
    sigma_left, sigma_right : array (nrows,)
        Left and right edges (normalised s).
    K : float
        Half-height of the rectangle (a half-integer).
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
    on_axis = np.all(np.abs(sL) < 1e-6)     # the imaginary axis (or a line within 1e-6 of it)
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
        bad = (np.abs(d) > MAX_PHASE_STEP) | (np.abs(gr - gl) > 4 * np.minimum(al, ar))
        bad &= np.isfinite(ratio)
        acc += np.bincount(row_id, weights=np.where(bad, 0.0, d), minlength=n)
        if keep_points:
            kept.append((row_id[~bad], tl[~bad], zl[~bad], gl[~bad]))
        if not bad.any():
            break
        zl, zr, gl, gr, rid = zl[bad], zr[bad], gl[bad], gr[bad], row_id[bad]
        tl, tr, al, ar = tl[bad], tr[bad], al[bad], ar[bad]
        tiny = np.abs(zr - zl) <= 1e-15 * (1 + np.abs(zl))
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
    off = np.abs(winding_raw - winding) > 1e-6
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


def count_positive_real_roots(sysm, start, sigma_right, rows=None, n=200):
    """Real roots of det A in (start, sigma_right]: sign changes of the real g(sigma).

    ``start`` is 0 (or the indentation radius for the quarter car).  The grid is
    geometric from start to sigma_right; a simple real root always changes the
    sign of g.
    """
    if rows is None:
        rows = np.arange(sysm.size)
    m = rows.size
    start = np.broadcast_to(np.asarray(start, float), (m,))
    sR = np.broadcast_to(np.asarray(sigma_right, float), (m,))
    lo = np.maximum(start, sR * 1e-12)
    t = np.linspace(0.0, 1.0, n)
    sig = np.exp(np.log(lo)[:, None] + (np.log(sR) - np.log(lo))[:, None] * t)
    sig[:, 0] = np.where(start > 0, start, 0.0)
    g = sysm.return_difference(sig.ravel().astype(complex), np.repeat(rows, n)).real.reshape(m, n)
    sgn = np.sign(g)
    return np.sum(sgn[:, 1:] * sgn[:, :-1] < 0, axis=1)
