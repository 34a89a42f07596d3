"""Zeros of det A in every unit strip of the wear loop, proven by Rouche's theorem
against g0 = 1 - mu(j*k)*e^(-2*pi*s) (rigorous bounds, no sampling; the certificate layer's
rounding model and pole inclusions, no fixed margins)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ..certificate.rational import small_disc_bound, zero_inclusions
from ..certificate.rounding import lower, rounding_bound, rounding_factor, upper
from ..characteristic import TWO_PI
from ..polynomials import polyval

if TYPE_CHECKING:
    from ..characteristic import WearLoopBatch

__all__ = ["StripCount", "strip_counts"]


# ------------------------------------------------------------------ strip-by-strip Rouche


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
        (> 1, beyond the rounding of both sides, where the proof holds).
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


def strip_counts(sysm: WearLoopBatch, mu_centre: np.ndarray, sigma_left: ArrayLike,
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
      poles p_i), or the partial fractions sum |res_i|/dist(p_i, edge).  The poles are
      where :func:`stability.certificate.rational.zero_inclusions` proves them (a disc about
      each computed pole), each residue R(p_i)/D'(p_i) is bounded by the sup of |R/D'| on
      that disc (:func:`stability.certificate.rational.small_disc_bound`), and R = Q - q_inf*D
      carries the rounding of its coefficients;
    * |e^(-2*pi*s)| <= e^(-2*pi*min Re s) on the edge.

    Every side is rounded the safe way and each edge's inequality |g - g0| < |g0| is decided
    by :func:`stability.certificate.rounding.certainly_below`.

    Parameters
    ----------
    sysm : WearLoopBatch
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
    # the exact R = Q - q_inf*D (q_inf as computed) differs from Rc by its coefficients' rounding,
    # its top coefficient included (R/D = R_n/D_n + sum_i res_i/(s - p_i))
    dR = rounding_bound(np.abs(sysm.Q) + np.abs(q_inf) * np.abs(sysm.D), 2)
    top = upper(dR[:, -1] / np.abs(sysm.D[:, -1]), 2)[:, None, None]
    # with a contact patch mu - 1 = F^2*(q_inf + R/D) (docs/theory/patch.rst): P = F^2 varies
    # too; |P| <= cosh(phi*|Re s|)^2 and |P'| <= 2*phi*cosh(phi*|Re s|)^2 (stability.patch)
    phi = sysm.phi[:, None]
    if sysm.has_patch:
        rows = np.repeat(np.arange(B), kmax + 1)
        P0 = sysm.filter2((1j * np.broadcast_to(k, (B, kmax + 1))).ravel(), rows)[0].reshape(B, kmax + 1)
    else:
        P0 = np.ones((B, kmax + 1))
    # |c - 1 - P0*q_inf| = |P0*R/D| at the strip's centre j*k (c = mu(j*k) as computed: g0 is
    # built on it), rounded up
    H0 = (np.abs(c - 1.0 - P0 * q_inf) * rounding_factor()
          + rounding_bound(np.abs(c) + 1.0 + np.abs(P0 * q_inf), 3))
    P = sysm.mechanical_poles()[:, None, :]
    lead = np.abs(sysm.D[:, -1])[:, None]
    absA = upper(np.abs(Rc) + dR, 2)
    # every pole of g within prad of the computed one (inf: not isolated, no bound)
    poles = sysm.mechanical_poles()
    prad = zero_inclusions(sysm.D, poles)[:, None, :]
    # every distance pole -> edge is rounded (the corners, the differences, hypot): rounded down by
    # the rounding of |p| + the largest |s| of the region, and by the pole's inclusion radius
    s_big = np.maximum(np.abs(sL), np.abs(sR)) + kmax + 1.0
    dist_tol = rounding_bound(np.abs(P) + s_big[..., None], 6) + prad
    n_pol, n_c = P.shape[-1], absA.shape[-1]
    # every quantity of the edge tests is >= 0: the layer's rounding of each product, sum and
    # quotient below as one scalar factor, folded into the small arrays it multiplies
    absA_u = absA * (rounding_factor(3 * n_c + 4) * rounding_factor(2))    # R's majorant, and A/D
    lead_d = lead * rounding_factor(n_pol + 2, -1.0)                        # prod of the distances
    up_e, down_g = rounding_factor(16), rounding_factor(8, -1.0)
    # partial fractions R/D = R_n/D_n + sum_i res_i/(s - p_i): |res_i| <= sup |R/D'| on pole i's
    # disc, tight next to a single pole where the coefficient majorant of R is not
    with np.errstate(over="ignore", invalid="ignore"):
        abs_res = small_disc_bound(Rc[:, None, :], sysm.dD[:, None, :], poles, prad[:, 0, :],
                                   extra=dR[:, None, :])
    xL, xR = upper(np.exp(-TWO_PI * sL), 4), lower(np.exp(-TWO_PI * sR), 4)
    # |g0| from below on each edge
    ac = np.abs(c)
    re_c = c.real
    with np.errstate(divide="ignore", invalid="ignore"):
        xopt = -re_c / np.maximum(ac ** 2, 1e-300)
        inner = (xopt > xR) & (xopt < xL)
        xstar = np.clip(xopt, xR, xL)
        quad = 1.0 + 2.0 * re_c * xstar + ac ** 2 * xstar ** 2
        quad = quad - rounding_bound(1.0 + 2.0 * np.abs(re_c) * xstar + ac ** 2 * xstar ** 2, 8)
        # at the minimum inside: min |1 + c*x| = |Im c|/|c| exactly (no cancellation)
        g_horiz = (np.where(inner, np.abs(c.imag) / ac, np.sqrt(np.maximum(quad, 0.0)))
                   * rounding_factor(4, -1.0))
    # the edges' x = e^(-2*pi*sigma), within 4 roundings of x: |ac*x - 1| moves by ac*x*4*ROUND
    g_left = np.maximum(np.abs(ac * xL - 1.0) - rounding_bound(ac * xL + 1.0, 12), 0.0)
    g_right = np.maximum(np.abs(ac * xR - 1.0) - rounding_bound(ac * xR + 1.0, 12), 0.0)
    gd = {id(g): g * down_g for g in (g_horiz, g_left, g_right)}          # |g0| rounded down
    up_pf = rounding_factor(n_pol + 4)
    top_u, res_u = top * up_pf, abs_res * up_pf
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
        Abound = polyval(absA_u[:, None, :], R)             # sum_i |c_i| R^i (R's rounding included)
        dist = _segment_distances(P, x0[..., None], x1[..., None], ya[..., None], yb[..., None])
        dist = np.maximum(dist - dist_tol, 0.0)
        Dlow = lead_d * np.prod(dist, axis=-1)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            pf = top_u[:, :, 0] + np.sum(res_u[:, None, :] / dist, axis=-1)
            return np.fmin(Abound / Dlow, pf)               # NaN (0/0) is no bound: fmin drops it

    # the horizontal lines Im s = l - 1/2, l = 0..kmax + 1, once each: strip k has line k
    # below and line k + 1 above (the edge between two strips is bounded once)
    yl = (np.arange(kmax + 2) - 0.5)[None, :]
    Hl = rd_bound(sL, sR, yl, yl)
    # edges: (x0, x1, y0, y1, min Re s, lower bound of |g0|, |R/D| bound if known)
    edges = ((sL, sR, y0, y0, sL, g_horiz, Hl[:, :-1]), (sL, sR, y1, y1, sL, g_horiz, Hl[:, 1:]),
             (sL, sL, y0, y1, sL, g_left, None), (sR, sR, y0, y1, sR, g_right, None))
    margin = np.full((B, kmax + 1), np.inf)
    ok = None
    for x0, x1, ya, yb, smin, g0, Hknown in edges:
        Hb = rd_bound(x0, x1, ya, yb) if Hknown is None else Hknown
        with np.errstate(divide="ignore", invalid="ignore"):
            if sysm.has_patch:
                cmax = upper(np.cosh(phi * np.maximum(np.abs(x0), np.abs(x1))) ** 2)
                dist_c = upper(np.maximum.reduce([np.hypot(x0, ya - k), np.hypot(x0, yb - k),
                                                  np.hypot(x1, ya - k), np.hypot(x1, yb - k)]))
                dP = np.minimum(cmax + np.abs(P0), 2 * phi * cmax * dist_c)
                E = (np.exp(-TWO_PI * smin) * up_e) * (np.abs(q_inf) * dP + cmax * Hb + H0)
            else:
                E = (np.exp(-TWO_PI * smin) * up_e) * (Hb + H0)
            ratio = np.where(E > 0, g0 / E, np.where(g0 > 0, np.inf, 0.0))
            holds = E < gd[id(g0)]          # certainly_below(E, g0): both sides rounded, as factors
        margin = np.minimum(margin, np.nan_to_num(ratio, nan=0.0))
        ok = holds if ok is None else ok & holds
    with np.errstate(divide="ignore"):
        sig0 = np.log(ac) / TWO_PI
    zeros_g0 = ((sig0 > sL) & (sig0 < sR)).astype(int)
    Pr, Pi = sysm.mechanical_poles().real[:, None, :], sysm.mechanical_poles().imag[:, None, :]
    inside = (Pr > sL[..., None]) & (Pr < sR[..., None]) & (Pi > y0[..., None]) & (Pi < y1[..., None])
    return StripCount(count=zeros_g0 + inside.sum(-1), ok=ok, margin=margin)

