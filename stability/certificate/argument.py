"""Zero counts by the argument principle on rectangles and circles, for many contours at once.

The number of zeros of f inside a closed contour is its winding number: the change of
arg f along the contour over 2*pi.  The contour is sampled adaptively, all contours of
a batch together (numpy; each contour may belong to its own *row*, a characteristic
function of a batch): a segment between two samples is accepted only when

* the phase step |arg f_r - arg f_l| (wrapped) is at most MAX_PHASE_STEP = pi/4,
* the increments of log f predicted from each end, f'/f(s_l) * (s_r - s_l) and
  f'/f(s_r) * (s_r - s_l), are each at most PREDICT_MAX in modulus, and
* their mean agrees with the measured increment log|f_r/f_l| + j*(arg step)
  to within AGREE (so no 2*pi can hide between the samples), and
* both ends are resolved: their rounding bound is below RESOLVE (double precision, else
  mpmath: the :class:`~.evaluator.Resolver`);

otherwise the segment is bisected.  A zero at distance d from the contour makes
|f'/f| ~ 1/d nearby, so the test forces samples closer than ~d there: zeros near
the contour are resolved, not skipped.  Each end's prediction is bounded on its own:
a close pair of zeros near the middle of a segment turns the phase by ~2*pi (a wrapped
step of ~0) and gives f'/f ~ +-2j/(half the segment) at the two ends, which cancel in
their mean but not one by one.  A contour through a zero, or one whose refinement
cannot finish, is **failed** with the place where it failed: it is never counted silently.

The same samples give the first moments (1/(2*pi*j)) * contour integral of
((s - c)/h)^p f'/f ds (the power sums of the zeros inside, about c, scaled by h), which
seed Newton's method in a root finder.  The tolerances are those of :mod:`.rounding`.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .rounding import (AGREE, INTEGER_TOL, MAX_LEVELS, MAX_PHASE_STEP, MAX_POINTS, MIN_FRACTION,
                       MIN_SEGMENT, N_MOMENTS, PREDICT_MAX)

__all__ = ["ContourCount", "count_contours", "count_paths", "default_samples", "rectangle_params",
           "disc_params"]


@dataclass
class ContourCount:
    """Argument-principle counts of a batch of contours.

    Attributes
    ----------
    count : ndarray int
        Zeros inside (with multiplicity) [-], -1 where failed.
    winding_raw : ndarray float
        Winding number before rounding [-].
    ok : ndarray bool
        True where the count is proven (every segment resolved, winding an integer to
        within INTEGER_TOL).
    message : list of str
        "" or where and why the contour failed.
    points : ndarray int
        Evaluations spent per contour (mpmath ones included) [-].
    moments : ndarray complex (ncontours, N_MOMENTS)
        Power sums of the zeros inside, in the scaled variable (s - centre)/scale [-].
    centre : ndarray complex
        Centre of each contour [1/time unit of the delays].
    scale : ndarray float
        Half-diagonal of a rectangle or radius of a circle [1/time unit].
    where : ndarray complex
        Where a failed contour failed (NaN elsewhere) [1/time unit].
    min_logabs : ndarray float
        Smallest log|f| met on each contour [-].
    path : list or None
        Per contour (``keep_path``): (s, f) at the accepted samples, in path order.
    """

    count: np.ndarray
    winding_raw: np.ndarray
    ok: np.ndarray
    message: list
    points: np.ndarray
    moments: np.ndarray
    centre: np.ndarray
    scale: np.ndarray
    where: np.ndarray = None
    min_logabs: np.ndarray = None
    path: list = None


class _Geometry:
    """Contours parametrised by t in [0, 1): rectangles (kind 0) and circles (kind 1)."""

    def __init__(self, kind, p):
        self.kind = np.asarray(kind, int)
        self.p = np.asarray(p, float)             # (nc, 4)

    def point(self, cid, t):
        """Points of the contours ``cid`` at parameters ``t``.

        Parameters
        ----------
        cid : ndarray int
            Contour index of each point.
        t : ndarray float
            Curve parameter in [0, 1) [-] (rectangles: edges in the order bottom, right,
            top, left, counter-clockwise).

        Returns
        -------
        ndarray complex
            The points s [1/time unit of the delays].
        """
        k = self.kind[cid]
        p = self.p[cid]
        out = np.empty(cid.size, complex)
        rect = k == 0
        if np.any(rect):
            x0, x1, y0, y1 = (p[rect, i] for i in range(4))
            tt = t[rect] * 4.0
            e = np.minimum(np.floor(tt), 3).astype(int)
            u = tt - e
            re = np.choose(e, [x0 + (x1 - x0) * u, x1, x1 + (x0 - x1) * u, x0])
            im = np.choose(e, [y0, y0 + (y1 - y0) * u, y1, y1 + (y0 - y1) * u])
            out[rect] = re + 1j * im
        circ = ~rect
        if np.any(circ):
            c = p[circ, 0] + 1j * p[circ, 1]
            out[circ] = c + p[circ, 2] * np.exp(2j * np.pi * t[circ])
        return out

    def centre_scale(self):
        """Centre and scale of every contour (the moments' variable is (s - centre)/scale).

        Returns
        -------
        centre : ndarray complex
            Rectangle centre or circle centre [1/time unit].
        scale : ndarray float
            Half-diagonal or radius [1/time unit].
        """
        rect = self.kind == 0
        c = np.where(rect, 0.5 * (self.p[:, 0] + self.p[:, 1]) + 0.5j * (self.p[:, 2] + self.p[:, 3]),
                     self.p[:, 0] + 1j * self.p[:, 1])
        h = np.where(rect, 0.5 * np.hypot(self.p[:, 1] - self.p[:, 0], self.p[:, 3] - self.p[:, 2]),
                     self.p[:, 2])
        return c, h

    def initial(self, samples):
        """Initial parameter grid of every contour (corners of rectangles included).

        Parameters
        ----------
        samples : array_like int
            Samples per rectangle edge or per circle [-].

        Returns
        -------
        cid : ndarray int
            Contour index of each sample.
        t : ndarray float
            Curve parameter in [0, 1) [-].
        """
        n = np.asarray(samples, int).ravel()
        cnt = np.where(self.kind == 0, 4 * n, n)               # rectangles: n per edge
        cid = np.repeat(np.arange(self.kind.size), cnt)
        j = np.arange(cid.size) - (np.cumsum(cnt) - cnt)[cid]
        return cid, j / cnt[cid].astype(float)


def count_contours(resolve: Callable, kind: ArrayLike, params: ArrayLike, samples: ArrayLike,
                   max_points: int = MAX_POINTS, rows: ArrayLike | None = None) -> ContourCount:
    """Winding numbers of f for a batch of contours (rectangles and circles).

    The argument principle with adaptive sampling (see the module docstring): every
    accepted segment has a phase step <= MAX_PHASE_STEP and a derivative prediction of
    log f that agrees with the measured increment to AGREE.

    Parameters
    ----------
    resolve : callable
        ``resolve(s, rows) -> (Values, unresolved)``: the characteristic function(s) with
        their rounding bounds and mpmath fallback (a :class:`~.evaluator.Resolver`).
    kind : array_like int (nc,)
        0 = rectangle (params x0, x1, y0, y1), 1 = circle (params re c, im c, radius, 0).
    params : array_like (nc, 4)
        Contour parameters [1/time unit of the delays].
    samples : array_like int (nc,)
        Initial samples per rectangle edge or per circle (:func:`default_samples`).
    max_points : int
        Evaluation budget of the whole batch; contours still refining when it is spent fail.
    rows : array_like int (nc,), optional
        The row (characteristic function) of each contour; None: the resolver's only row.

    Returns
    -------
    ContourCount
        Counts; a contour through a zero, or one whose refinement cannot finish, is
        marked failed (``ok`` False, ``count`` -1) with the place: never counted silently.
    """
    geo = _Geometry(kind, params)
    centre, scale = geo.centre_scale()
    cid, t = geo.initial(samples)
    return _wind(resolve, geo.kind.size, cid, t, geo.point(cid, t), True,
                 lambda c, tm, sl, sr: geo.point(c, tm % 1.0), centre, scale,
                 max_points, rows, MIN_FRACTION, 1.0, False, True)


def count_paths(resolve: Callable, Z: np.ndarray, rows: ArrayLike | None = None,
                weight: float = 1.0, closed: bool = False, max_points: int = MAX_POINTS,
                keep_path: bool = False) -> ContourCount:
    """Change of arg f along polygonal paths, one per row of ``Z`` (the same tests).

    Each path runs through the points ``Z[i]`` in order (straight segments, bisected at
    their midpoints); ``weight`` multiplies the phase change: 2 for the upper half of a
    contour symmetric about the real axis of a real function (f(conj s) = conj f(s)).

    Parameters
    ----------
    resolve : callable
        ``resolve(s, rows) -> (Values, unresolved)`` (a :class:`~.evaluator.Resolver`).
    Z : ndarray complex (nc, P)
        Vertices and initial samples of each path, in path order [units of s].
    rows : array_like int (nc,), optional
        The row (characteristic function) of each path.
    weight : float
        Factor on each path's phase change [-].
    closed : bool
        Join the last point of each path to its first.
    max_points : int
        Evaluation budget of the whole batch.
    keep_path : bool
        Also return each path's accepted samples and values (``path``).

    Returns
    -------
    ContourCount
        ``count`` the rounded weighted winding (``moments`` are not formed: zeros).
    """
    Z = np.atleast_2d(np.asarray(Z, complex))
    nc, P = Z.shape
    cid = np.repeat(np.arange(nc), P)
    t = np.tile(np.arange(P, dtype=float), nc)
    return _wind(resolve, nc, cid, t, Z.ravel(), closed,
                 lambda c, tm, sl, sr: 0.5 * (sl + sr), Z[:, 0], np.ones(nc),
                 max_points, rows, 0.0, weight, keep_path, False)


def _wind(resolve, nc, cid, t, s, closed, midpoint, centre, scale, max_points, rows,
          min_fraction, weight, keep_path, with_moments) -> ContourCount:
    """The counter's core: adaptive bisection of the segments of ``nc`` contours at once."""
    crow = None if rows is None else np.broadcast_to(np.asarray(rows, int), (nc,))

    def ev(points, cids):
        return resolve(points, None if crow is None else crow[cids])
    v, unres = ev(s, cid)
    points = np.bincount(cid, minlength=nc).astype(int)
    min_log = np.full(nc, np.inf)
    np.minimum.at(min_log, cid, v.logabs)
    message = [""] * nc
    failed = np.zeros(nc, bool)

    where = np.full(nc, np.nan + 0j)

    def fail(idx, text_for, loc=None):
        """Mark the contours ``idx`` failed (first reason only).

        Parameters
        ----------
        idx : array_like int
            Contour indices.
        text_for : callable
            ``text_for(i) -> str``: the message of contour i.
        loc : callable, optional
            ``loc(i) -> complex``: where contour i failed.
        """
        for i in np.unique(idx):
            if not failed[i]:
                failed[i] = True
                message[i] = text_for(i)
                if loc is not None:
                    where[i] = loc(i)

    # segments: consecutive samples of each contour (closing the loop if closed)
    first = np.r_[True, cid[1:] != cid[:-1]]
    start_idx = np.flatnonzero(first)
    last_idx = np.r_[start_idx[1:] - 1, cid.size - 1]
    if closed:
        nxt = np.arange(1, cid.size + 1)
        nxt[last_idx] = start_idx
        L = np.arange(cid.size)
        R = nxt
        tr = np.where(R == start_idx[cid[L]], t[R] + 1.0, t[R])
    else:
        keep = np.ones(cid.size, bool)
        keep[last_idx] = False
        L = np.flatnonzero(keep)
        R = L + 1
        tr = t[R]
    seg = {"cid": cid[L], "tl": t[L], "tr": tr,
           "sl": s[L], "sr": s[R], "ll": v.logabs[L], "lr": v.logabs[R], "pl": v.phase[L],
           "pr": v.phase[R], "dl": v.dlog[L], "dr": v.dlog[R], "ul": unres[L], "ur": unres[R]}
    kept = []
    if np.any(unres):
        bad_pts = np.flatnonzero(unres)
        fail(cid[bad_pts], lambda i: _where_msg(s[bad_pts[cid[bad_pts] == i][0]]),
             lambda i: s[bad_pts[cid[bad_pts] == i][0]])
    wind = np.zeros(nc)
    moments = np.zeros((nc, N_MOMENTS), complex)
    total = int(points.sum())
    for _level in range(MAX_LEVELS):
        c = seg["cid"]
        alive = ~failed[c]
        dphi = np.angle(np.exp(1j * (seg["pr"] - seg["pl"])))
        inc = (seg["lr"] - seg["ll"]) + 1j * dphi
        ds = seg["sr"] - seg["sl"]
        with np.errstate(invalid="ignore", over="ignore"):
            # one-sided (Taylor) predictions from each end: both must be small.  Their
            # mean alone is not enough: two zeros near the middle of a long segment
            # (a close pair, on one side of the contour) turn the phase by ~2*pi, which
            # the wrapped phase step cannot see, and their f'/f at the two ends are
            # ~ +-2j/(half the segment), which cancel in the mean
            pl, pr = seg["dl"] * ds, seg["dr"] * ds
            pred = 0.5 * (pl + pr)
            good = ((np.abs(dphi) <= MAX_PHASE_STEP) & (np.abs(pl) <= PREDICT_MAX)
                    & (np.abs(pr) <= PREDICT_MAX)
                    & (np.abs(inc - pred) <= AGREE) & ~seg["ul"] & ~seg["ur"])
        acc = good & alive
        wind += np.bincount(c[acc], weights=dphi[acc], minlength=nc)
        if keep_path:
            kept.append((c[acc], seg["tl"][acc], seg["sl"][acc], seg["ll"][acc], seg["pl"][acc]))
        if with_moments:
            u = (0.5 * (seg["sl"] + seg["sr"])[acc] - centre[c[acc]]) / scale[c[acc]]
            up = np.ones_like(u)
            for p in range(N_MOMENTS):
                moments[:, p] += (np.bincount(c[acc], weights=(up * inc[acc]).real, minlength=nc)
                                  + 1j * np.bincount(c[acc], weights=(up * inc[acc]).imag,
                                                     minlength=nc))
                up = up * u
        rej = ~good & alive
        if not np.any(rej):
            break
        seg = {k: a[rej] for k, a in seg.items()}
        c = seg["cid"]
        seglen = np.abs(seg["sr"] - seg["sl"])
        tiny = (seglen <= MIN_SEGMENT * (1 + np.abs(seg["sl"]))) | (seglen <= min_fraction * scale[c])
        if np.any(tiny):
            ti = np.flatnonzero(tiny)
            bad_s, bad_c = seg["sl"][ti], c[ti]
            fail(bad_c, lambda i, bs=bad_s, bc=bad_c: _where_msg(bs[bc == i][0]),
                 lambda i, bs=bad_s, bc=bad_c: bs[bc == i][0])
            keep = ~tiny
            seg = {k: a[keep] for k, a in seg.items()}
            c = seg["cid"]
        if total + c.size > max_points:
            fail(c, lambda i: f"evaluation budget ({max_points} points) spent before the phase "
                              "was resolved")
            break
        tm = 0.5 * (seg["tl"] + seg["tr"])
        sm = midpoint(c, tm, seg["sl"], seg["sr"])
        vm, um = ev(sm, c)
        total += c.size
        points += np.bincount(c, minlength=nc)
        np.minimum.at(min_log, c, vm.logabs)
        if np.any(um):
            bi = np.flatnonzero(um)
            bad_s, bad_c = sm[bi], c[bi]
            fail(bad_c, lambda i, bs=bad_s, bc=bad_c: _where_msg(bs[bc == i][0]),
                 lambda i, bs=bad_s, bc=bad_c: bs[bc == i][0])
        left = dict(seg, tr=tm, sr=sm, lr=vm.logabs, pr=vm.phase, dr=vm.dlog, ur=um)
        right = dict(seg, tl=tm, sl=sm, ll=vm.logabs, pl=vm.phase, dl=vm.dlog, ul=um)
        seg = {k: np.concatenate([left[k], right[k]]) for k in seg}
    else:
        bad_s, bad_c = seg["sl"], seg["cid"]
        fail(bad_c, lambda i, bs=bad_s, bc=bad_c: "phase refinement did not finish near s = "
             + _fmt(bs[bc == i][0]), lambda i, bs=bad_s, bc=bad_c: bs[bc == i][0])
    raw = weight * wind / (2 * np.pi)
    cnt = np.rint(raw).astype(int)
    off = np.abs(raw - cnt) > INTEGER_TOL
    for i in np.flatnonzero(off & ~failed):
        failed[i] = True
        message[i] = f"winding {raw[i]:.6f} is not an integer"
    cnt = np.where(failed, -1, cnt)
    path = None
    if keep_path:
        path = _paths(kept, nc, s, cid, v, closed)
    return ContourCount(count=cnt, winding_raw=raw, ok=~failed, message=message, points=points,
                        moments=weight * moments / (2j * np.pi), centre=centre,
                        scale=scale, where=where, min_logabs=min_log, path=path)


def _paths(kept, nc, s, cid, v, closed):
    """Each contour's accepted samples in path order, with f there: [(s, f), ...]."""
    r_all, t_all, z_all, l_all, p_all = (np.concatenate([k[i] for k in kept]) for i in range(5))
    order = np.lexsort((t_all, r_all))
    r_all, z_all = r_all[order], z_all[order]
    f_all = np.exp(l_all[order] + 1j * p_all[order])
    last = np.r_[np.flatnonzero(cid[1:] != cid[:-1]), cid.size - 1]
    out = []
    for i in range(nc):
        sel = r_all == i
        zi, fi = z_all[sel], f_all[sel]
        if not closed:
            j = last[i]
            zi = np.append(zi, s[j])
            fi = np.append(fi, np.exp(v.logabs[j] + 1j * v.phase[j]))
        out.append((zi, fi))
    return out


def _fmt(s):
    return f"{s.real:.12g}{s.imag:+.12g}j"


def _where_msg(s):
    return "a zero lies on or within rounding of the contour near s = " + _fmt(s)


#: Samples per contour edge are capped here (a count, not a size any memory holds: the work
#: budget, stability.delay.estimate_work, refuses such a contour before it is sampled).
SAMPLES_MAX = 2 ** 50


def default_samples(span: float, kind: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Initial samples per rectangle edge / per circle: enough for the delays' phase rotation.

    Parameters
    ----------
    span : float
        Phase rotation rate of f along Im s, n * (largest - smallest delay) [time unit].
    kind : ndarray int
        0 = rectangle, 1 = circle.
    p : ndarray (nc, 4)
        Contour parameters [1/time unit of the delays].

    Returns
    -------
    ndarray int
        Samples per rectangle edge (at least 4) or per circle (at least 16) [-].
    """
    rect = kind == 0
    with np.errstate(over="ignore", invalid="ignore"):
        L = np.where(rect, np.maximum(p[:, 1] - p[:, 0], p[:, 3] - p[:, 2]), 2 * np.pi * p[:, 2])
        n = 4 + np.ceil(1.2 * span * L / np.pi)
    n = np.where(np.isfinite(n), np.minimum(n, SAMPLES_MAX), SAMPLES_MAX)   # no wrapped int
    return np.where(rect, n, np.maximum(4 * n, 16)).astype(np.int64)




def rectangle_params(rects: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """``kind`` and ``params`` of :func:`count_contours` for rectangles (x0, x1, y0, y1).

    Parameters
    ----------
    rects : array_like (nr, 4)
        Rectangles ``(re_min, re_max, im_min, im_max)`` [units of s].

    Returns
    -------
    kind : ndarray int (nr,)
        Zeros (rectangles).
    params : ndarray (nr, 4)
        The rectangles.
    """
    rects = np.atleast_2d(np.asarray(rects, float))
    return np.zeros(rects.shape[0], int), rects


def disc_params(centres: ArrayLike, radii: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """``kind`` and ``params`` of :func:`count_contours` for circles |s - centre| = radius.

    Parameters
    ----------
    centres : array_like complex (nd,)
        Disc centres [units of s].
    radii : array_like float
        Radii [units of s], broadcast to ``centres``.

    Returns
    -------
    kind : ndarray int (nd,)
        Ones (circles).
    params : ndarray (nd, 4)
        (re c, im c, radius, 0).
    """
    c = np.atleast_1d(np.asarray(centres, complex))
    r = np.broadcast_to(np.asarray(radii, float), c.shape)
    return np.ones(c.size, int), np.stack([c.real, c.imag, r, np.zeros_like(r)], axis=1)
