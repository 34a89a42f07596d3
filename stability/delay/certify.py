"""Zero counts by the argument principle on rectangles and discs, for many contours at once.

The number of zeros of f inside a closed contour is its winding number: the change of
arg f along the contour over 2*pi.  The contour is sampled adaptively, all contours of
a batch together (numpy): a segment between two samples is accepted only when

* the phase step |arg f_r - arg f_l| (wrapped) is at most pi/4,
* the increments of log f predicted from each end, f'/f(s_l) * (s_r - s_l) and
  f'/f(s_r) * (s_r - s_l), are each at most PREDICT_MAX in modulus, and
* their mean agrees with the measured increment log|f_r/f_l| + j*(arg step)
  to within AGREE (so no 2*pi can hide between the samples);

otherwise the segment is bisected.  A zero at distance d from the contour makes
|f'/f| ~ 1/d nearby, so the test forces samples closer than ~d there: zeros near
the contour are resolved, not skipped.  Each end's prediction is bounded on its own:
a close pair of zeros near the middle of a segment turns the phase by ~2*pi (a wrapped
step of ~0) and gives f'/f ~ +-2j/(half the segment) at the two ends, which cancel in
their mean but not one by one.  The phase at every sample comes with an
a-priori rounding bound; where double precision cannot decide, the point is evaluated
in mpmath (:class:`stability.delay.evaluate.Evaluator`, its RESOLVE and MP_DPS).  A contour
through a zero, or one whose refinement cannot finish, is **failed** with the place where
it failed: it is never counted silently.

The same samples give the first moments (1/(2*pi*j)) * contour integral of
((s - c)/h)^p f'/f ds (the power sums of the zeros inside, about c, scaled by h), which
seed Newton's method in the root finder.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..polynomials import polyder, polyval
from .evaluate import Evaluator
from .problem import DelayProblem

__all__ = ["ContourCount", "count_contours", "count_discs", "count_rectangles", "rouche_scalar"]

MAX_PHASE_STEP = np.pi / 4      # largest accepted phase step between neighbouring samples
PREDICT_MAX = 0.75              # largest accepted |predicted increment of log f| per segment
AGREE = 0.25                    # largest accepted |measured - predicted| increment of log f
MIN_SEGMENT = 1e-15             # segments shorter than this (relative to 1 + |s|) cannot be resolved
MIN_FRACTION = 1e-8             # ... or than this fraction of the contour's size (a zero that close
                                # to the contour: move the contour rather than resolve it)
INTEGER_TOL = 1e-6              # |winding - nearest integer| allowed (rounding of the phase sum)
MAX_LEVELS = 120                # bisection levels
MAX_POINTS = 4_000_000         # evaluations per batch of contours (memory: ~100 bytes per point)
N_MOMENTS = 8                   # power sums p = 0..N_MOMENTS-1 accumulated per contour
TAYLOR_BOUND_MARGIN = 1e-12     # relative margin on Rouche's Taylor majorant, for its own rounding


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
        cid, t = [], []
        for i in range(self.kind.size):
            n = int(samples[i])
            if self.kind[i] == 0:
                tt = (np.arange(4 * n) / (4.0 * n))
            else:
                tt = np.arange(n) / float(n)
            cid.append(np.full(tt.size, i))
            t.append(tt)
        return np.concatenate(cid), np.concatenate(t)


def count_contours(problem: DelayProblem, kind: ArrayLike, params: ArrayLike,
                   samples: ArrayLike | None = None, max_points: int = MAX_POINTS,
                   evaluator=None) -> ContourCount:
    """Winding numbers of f for a batch of contours (rectangles and circles).

    The argument principle with adaptive sampling (see the module docstring): every
    accepted segment has a phase step <= MAX_PHASE_STEP and a derivative prediction of
    log f that agrees with the measured increment to AGREE.

    Parameters
    ----------
    problem : DelayProblem
        The characteristic function f.
    kind : array_like int (nc,)
        0 = rectangle (params x0, x1, y0, y1), 1 = circle (params re c, im c, radius, 0).
    params : array_like (nc, 4)
        Contour parameters [1/time unit of the delays].
    samples : array_like int (nc,), optional
        Initial samples per rectangle edge or per circle (default :func:`default_samples`).
    max_points : int
        Evaluation budget of the whole batch; contours still refining when it is spent fail.
    evaluator : Evaluator, optional
        A shared double/mpmath evaluator (reuses its mpmath set-up across batches).

    Returns
    -------
    ContourCount
        Counts; a contour through a zero, or one whose refinement cannot finish, is
        marked failed (``ok`` False, ``count`` -1) with the place: never counted silently.
    """
    geo = _Geometry(kind, params)
    nc = geo.kind.size
    ev = evaluator if evaluator is not None else Evaluator(problem)
    if samples is None:
        samples = default_samples(problem, geo.kind, geo.p)
    centre, scale = geo.centre_scale()
    cid, t = geo.initial(samples)
    s = geo.point(cid, t)
    v, unres = ev(s)
    points = np.bincount(cid, minlength=nc).astype(int)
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

    # segments: consecutive samples of each contour (closing the loop)
    first = np.r_[True, cid[1:] != cid[:-1]]
    start_idx = np.flatnonzero(first)
    nxt = np.arange(1, cid.size + 1)
    nxt[np.r_[start_idx[1:] - 1, cid.size - 1]] = start_idx
    L = np.arange(cid.size)
    R = nxt
    seg = {"cid": cid[L], "tl": t[L], "tr": np.where(R == start_idx[cid[L]], t[R] + 1.0, t[R]),
           "sl": s[L], "sr": s[R], "ll": v.logabs[L], "lr": v.logabs[R], "pl": v.phase[L],
           "pr": v.phase[R], "dl": v.dlog[L], "dr": v.dlog[R], "ul": unres[L], "ur": unres[R]}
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
        u = (0.5 * (seg["sl"] + seg["sr"])[acc] - centre[c[acc]]) / scale[c[acc]]
        up = np.ones_like(u)
        for p in range(N_MOMENTS):
            moments[:, p] += (np.bincount(c[acc], weights=(up * inc[acc]).real, minlength=nc)
                              + 1j * np.bincount(c[acc], weights=(up * inc[acc]).imag, minlength=nc))
            up = up * u
        rej = ~good & alive
        if not np.any(rej):
            break
        seg = {k: a[rej] for k, a in seg.items()}
        c = seg["cid"]
        seglen = np.abs(seg["sr"] - seg["sl"])
        tiny = (seglen <= MIN_SEGMENT * (1 + np.abs(seg["sl"]))) | (seglen <= MIN_FRACTION * scale[c])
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
        sm = geo.point(c, tm % 1.0)
        vm, um = ev(sm)
        total += c.size
        points += np.bincount(c, minlength=nc)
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
    raw = wind / (2 * np.pi)
    cnt = np.rint(raw).astype(int)
    off = np.abs(raw - cnt) > INTEGER_TOL
    for i in np.flatnonzero(off & ~failed):
        failed[i] = True
        message[i] = f"winding {raw[i]:.6f} is not an integer"
    cnt = np.where(failed, -1, cnt)
    return ContourCount(count=cnt, winding_raw=raw, ok=~failed, message=message, points=points,
                        moments=moments / (2j * np.pi), centre=centre,
                        scale=scale, where=where)


def _fmt(s):
    return f"{s.real:.12g}{s.imag:+.12g}j"


def _where_msg(s):
    return "a zero lies on or within rounding of the contour near s = " + _fmt(s)


def default_samples(problem: DelayProblem, kind: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Initial samples per rectangle edge / per circle: enough for the delays' phase rotation.

    Parameters
    ----------
    problem : DelayProblem
        The characteristic function (its delay spread sets the phase rotation rate).
    kind : ndarray int
        0 = rectangle, 1 = circle.
    p : ndarray (nc, 4)
        Contour parameters [1/time unit of the delays].

    Returns
    -------
    ndarray int
        Samples per rectangle edge (at least 4) or per circle (at least 16) [-].
    """
    span = problem.n * float(problem.delays.max() - problem.delays.min())
    rect = kind == 0
    L = np.where(rect, np.maximum(p[:, 1] - p[:, 0], p[:, 3] - p[:, 2]), 2 * np.pi * p[:, 2])
    n = 4 + np.ceil(1.2 * span * L / np.pi)
    return np.where(rect, n, np.maximum(4 * n, 16)).astype(int)


def count_rectangles(problem: DelayProblem, rects: ArrayLike, **kw) -> ContourCount:
    """Zeros of f in each rectangle (x0, x1, y0, y1).

    Parameters
    ----------
    problem : DelayProblem
        The characteristic function.
    rects : array_like (nr, 4)
        Rectangles ``(re_min, re_max, im_min, im_max)`` [1/time unit of the delays].
    **kw
        Passed to :func:`count_contours` (``samples``, ``max_points``, ``evaluator``).

    Returns
    -------
    ContourCount
    """
    rects = np.atleast_2d(np.asarray(rects, float))
    return count_contours(problem, np.zeros(rects.shape[0], int), rects, **kw)


def count_discs(problem: DelayProblem, centres: ArrayLike, radii: ArrayLike,
                **kw) -> ContourCount:
    """Zeros of f in each disc |s - centre| < radius.

    Parameters
    ----------
    problem : DelayProblem
        The characteristic function.
    centres : array_like complex (nd,)
        Disc centres [1/time unit of the delays].
    radii : array_like float
        Radii [1/time unit], broadcast to ``centres``.
    **kw
        Passed to :func:`count_contours`.

    Returns
    -------
    ContourCount
    """
    c = np.atleast_1d(np.asarray(centres, complex))
    r = np.broadcast_to(np.asarray(radii, float), c.shape)
    p = np.stack([c.real, c.imag, r, np.zeros_like(r)], axis=1)
    return count_contours(problem, np.ones(c.size, int), p, **kw)


def _taylor(c, s0):
    """Taylor coefficients t[..., m] = p^(m)(s0)/m! of p (ascending c, (m_delays, d+1)) at s0 (N,)."""
    d = c.shape[-1] - 1
    t = np.broadcast_to(c[None, :, :], (s0.size,) + c.shape).astype(complex).copy()
    z = s0[:, None]
    for m in range(d):                         # repeated synthetic division (Horner shift)
        for k in range(d - 1, m - 1, -1):
            t[:, :, k] = t[:, :, k] + z * t[:, :, k + 1]
    return t                                    # (N, m_delays, d+1)


def rouche_scalar(problem: DelayProblem, s0: ArrayLike, rho: ArrayLike) -> np.ndarray:
    """Rouche's theorem with the linear Taylor polynomial: True where exactly one zero is proven.

    For f = sum_i p_i(s) e^(-tau_i s) (n = 1) and the disc |s - s0| <= rho: if
    |f(s0)| + e0 + rho^2 M2 / 2 < rho (|f'(s0)| - e1), with M2 a bound of |f''| on the disc
    (from the exact Taylor coefficients of p_i at s0 and |e^(-tau s)| <= e^(-tau (Re s0 - rho)))
    and e0, e1 a-priori rounding bounds (SAFETY * eps * the sum of the terms' moduli), f and
    its linear part have the same number of zeros in the disc: one.

    Parameters
    ----------
    problem : DelayProblem
        A scalar (n = 1) problem.
    s0 : array_like complex
        Disc centres (the approximate roots) [1/time unit of the delays].
    rho : array_like float
        Disc radii [1/time unit], broadcast to ``s0``.

    Returns
    -------
    ndarray bool
        True where the disc is proven to hold exactly one zero.
    """
    from .evaluate import EPS, SAFETY
    s0 = np.atleast_1d(np.asarray(s0, complex))
    rho = np.broadcast_to(np.asarray(rho, float), s0.shape)
    c = problem.coefs[:, 0, 0, :]
    tau = problem.delays[None, :]
    d = c.shape[-1] - 1
    t = _taylor(c, s0)                                        # (N, m, d+1)
    p0, p1 = t[:, :, 0], (t[:, :, 1] if d >= 1 else np.zeros_like(t[:, :, 0]))
    ex = -tau * s0[:, None]
    shift = ex.real.max(axis=1, keepdims=True)
    E = np.exp(ex - shift)
    F0 = np.sum(p0 * E, axis=1)
    F1 = np.sum((p1 - tau * p0) * E, axis=1)
    aE = np.abs(E)
    x = np.abs(s0)[:, None]
    absval = polyval(np.abs(c), x)                            # (N, m): sum |c_k| |s0|^k
    dabs = polyval(np.abs(polyder(c)), x)
    g = d + 4 + tau * np.abs(s0)[:, None]
    e0 = SAFETY * EPS * np.sum(g * absval * aE, axis=1)
    e1 = SAFETY * EPS * np.sum(g * (dabs + tau * absval) * aE, axis=1)
    at = np.abs(t)
    r = rho[:, None]

    def bound(order):                                             # max over the disc of |p^(order)|
        """Bound of |p_i^(order)| over the disc, per point and delay.

        Parameters
        ----------
        order : int
            Derivative order [-].

        Returns
        -------
        ndarray (N, m)
            ``sum_j |t_(order+j)| (order+j)!/j! rho^j`` with a relative margin
            :data:`TAYLOR_BOUND_MARGIN` for its own rounding.
        """
        if order > d:
            return np.zeros(at.shape[:2])
        j = np.arange(d + 1 - order)
        ratio = np.ones(j.size)                                   # (order + j)! / j!, no factorial:
        for i in range(1, order + 1):                             # 200! overflows a double
            ratio = ratio * (j + i)
        w = ratio * r[..., None] ** j                             # (N, 1, d+1-order)
        return np.sum(at[:, :, order:] * w, axis=2) * (1 + TAYLOR_BOUND_MARGIN)
    Emax = np.exp(-tau * (s0.real[:, None] - r) - shift)
    M2 = np.sum(Emax * (bound(2) + 2 * tau * bound(1) + tau ** 2 * bound(0)), axis=1)
    return (np.abs(F0) + e0 + 0.5 * rho ** 2 * M2 < rho * (np.abs(F1) - e1)) & (rho > 0)

