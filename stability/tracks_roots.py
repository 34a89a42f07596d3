"""Certified roots of several wear tracks with equal radii (:theory:`tracks`).

In time normalised by the rotation the characteristic equation is

    det(e^(2*pi*s)*I - M(s)) = 0,    M(s) = I - N(s),   N(s) = diag(kappa)*F(s)*K(Omega*s)*F(s)

so every root has e^(2*pi*s) = 1 - nu_j(N(s)) for an eigenvalue nu_j of N.  Strip k
(|Im s - k| < 1/2) holds m chain roots s_kj ~ j*k + log1p(-nu_j(N(j*k)))/(2*pi) (the
logarithm of the eigenvalue lambda_j = 1 - nu_j of M through log1p: no cancellation at
small kappa), plus roots near the poles of K.

* **Roots.**  Newton's method per branch on h_j(delta) = 2*pi*delta - log1p(-nu_j(N(j*k + delta)))
  in delta = s - j*k (so the root's small real part keeps its relative precision), the
  eigenvalue followed by continuity (the one nearest the previous iterate's), with
  dnu_j/ds = u_j N'(s) v_j / (u_j v_j) from the left and right eigenvectors.
* **Discs.**  Each root s0 is certified by Rouche's theorem against the frozen function
  g1(s) = det(I - e^(-2*pi*s)*M(s0)), whose zeros j*k + log1p(-nu_j(N(s0)))/(2*pi) are known:
  f/g1 = det(I + z*(I - z*M(s0))^-1*(N(s) - N(s0))), z = e^(-2*pi*s), so |f - g1| < |g1| on
  the circle when q = |z|*||(I - z*M(s0))^-1||*||N(s) - N(s0)|| < 2^(1/m) - 1 (every
  eigenvalue of the perturbation below q: |det(I + X) - 1| <= (1 + q)^m - 1).  The
  inverse is bounded both by the eigenvector condition number (cond(W)/min|1 - z*lambda_j|)
  and by the adjugate (||A||^(m-1)/|det A|), ||N(s) - N(s0)|| by sup||N'||*radius, and sup||N'||
  by K's partial fractions (K = D + sum R_n/(lambda - p_n), R_n of rank one) and the patch
  filter's bounds.  Two close branches are two roots wherever this separates them
  (disjoint discs, each with one zero), a cluster (one disc, two zeros) where it cannot.
* **Counts.**  Per strip, Rouche against g0(s) = det(I - e^(-2*pi*s)*M(j*k)) (m known zeros)
  on the rectangle [sigma_L, sigma_R] x [k - 1/2, k + 1/2], the boundary cut into pieces
  with Lipschitz bounds; sigma_R = c*B/(2*pi) lies right of every root
  (e^(2*pi*Re s) = |lambda(M(s))| <= 1 + ||N(s)|| <= 1 + B); a quick test takes each whole
  edge at once, the pieces are cut only where it is not conclusive.  Where neither proves
  the count (a pole of K at or next to the strip, a defective A without partial
  fractions) the speed is reported failed.  :func:`delay_problem` writes the same
  determinant as a :class:`~stability.delay.DelayProblem` for the general engine (the
  tests' independent reference).

All arrays are vectorised over speeds and spot numbers.
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from .certificate.rounding import (NORM_GROWTH, certainly_below, lower, rounding_bound,
                                   upper)
from .characteristic import TrackSystem, log1p_complex
from .errors import ParameterError
from .models import KMH
from .patch import PATCH_NOTCH, patch_filter, patch_filter_bound
from .rootset import RootSet
from .status import Failure, Reason
from .units import TWO_PI  # noqa: F401 (re-exported)

__all__ = ["TrackSystem", "matrix_roots", "branch_roots", "delay_problem", "pole_roots", "pole_groups",
           "pole_modes", "pole_mode", "unit_segments", "eig_stack", "eigvals_stack"]

NEWTON_STEPS = 40
NEWTON_RTOL = 1e-14           # |step| below this times |delta| (+ 1e-300): converged
DEGENERATE_RTOL = 1e-10       # 2 x 2: |nu_1 - nu_2| below this times |tr N|: a double eigenvalue
STRIP_C = 4.0                 # sigma_R = STRIP_C*B/(2*pi): margin of the strip rectangle (pieces)
STRIP_C_QUICK = 20.0          # ... of the quick test (whole edges at once)
STRIP_SIGMA_CAP = 1e-3        # the strip rectangle's left edge is at most this far left
DISC_MAX = 1e-3               # largest disc radius [1/rad]
REAL_RTOL = 1e-10             # strip 0: |Im s| below this times |s| is rounding, the root is real
AXIS_RTOL = 1e-13             # disc radii below this times |delta| = |s - jk| are within delta's rounding
PIECES_TB = 2                 # pieces of the top and bottom edges of a strip rectangle
PIECE_RATIO = 8.0             # geometric ratio of the vertical edges' pieces away from Im s = k


def _lb_abs_expm1(x, ex):
    """Lower bound of |e^y - 1| for every y with |y - x| <= ex (x computed, ex its error bound).

    |e^y - e^x| <= e^(Re x + ex) * ex; the computed |expm1(x)| is rounded down by the layer.
    """
    with np.errstate(over="ignore", invalid="ignore"):
        return lower(np.abs(np.expm1(x))) - upper(np.exp(np.real(x) + ex) * ex)


def _lb_expm1(r):
    """Lower bound of |e^w - 1| for |w| >= r (r < 1.25): 2r + 1 - e^r = 2r - expm1(r) (0 beyond).

    Written with expm1 and rounded down: 2r + 1 - e^r rounds to 0 for r below the unit
    roundoff (roots 1e-22 from the chain point: a tiny wear feedback).
    """
    r = np.asarray(r, dtype=float)
    rc = np.minimum(np.maximum(r, 0.0), 1.2)
    return np.where(r < 1.2, lower(2 * rc - upper(np.expm1(rc), 2), 2), 0.0)


# ---------------------------------------------------------------- Newton per branch
def _eigvals2(N):
    """The two eigenvalues of a stack of 2 x 2 matrices, larger first, and the entries.

    The discriminant (a - d)^2 + 4*b*c from the entries, the larger root of the quadratic
    by its sign choice, the smaller as det/larger (no cancellation).
    """
    a, b, c, d = N[..., 0, 0], N[..., 0, 1], N[..., 1, 0], N[..., 1, 1]
    sq = np.sqrt((a - d) ** 2 + 4 * b * c)
    half = 0.5 * (a + d)
    hi, lo = half + 0.5 * sq, half - 0.5 * sq
    l1 = np.where(np.abs(hi) >= np.abs(lo), hi, lo)
    det = a * d - b * c
    with np.errstate(divide="ignore", invalid="ignore"):
        l2 = np.where(l1 != 0, det / l1, 0.0)
    return l1, l2, (a, b, c, d)


def eigvals_stack(N):
    """Eigenvalues of a stack of matrices (..., m) (2 x 2: closed form, :func:`_eigvals2`).

    Parameters
    ----------
    N : np.ndarray complex (..., m, m)
        The matrices.

    Returns
    -------
    np.ndarray complex (..., m)
    """
    if N.shape[-1] != 2:
        return np.linalg.eigvals(N)
    l1, l2, _ = _eigvals2(N)
    w = np.empty(N.shape[:-1], complex)
    w[..., 0], w[..., 1] = l1, l2
    return w


def eig_stack(N):
    """Eigenvalues, right eigenvectors (columns) and their inverse of a stack of matrices.

    2 x 2 in closed form (:func:`_eigvals2`; each eigenvector from the better of its two
    formulas, rows 1 and 2 of (N - lambda) v = 0); larger matrices by LAPACK.

    Parameters
    ----------
    N : np.ndarray complex (..., m, m)
        The matrices.

    Returns
    -------
    w : np.ndarray complex (..., m)
        Eigenvalues.
    V, Vinv : np.ndarray complex (..., m, m)
        Right eigenvectors (columns) and the inverse of V.
    """
    if N.shape[-1] != 2:
        w, V = np.linalg.eig(N)
        return w, V, np.linalg.inv(V)
    l1, l2, (a, b, c, d) = _eigvals2(N)
    w = np.empty(N.shape[:-1], complex)
    w[..., 0], w[..., 1] = l1, l2
    V = np.empty(N.shape, complex)
    for col, lam in ((0, l1), (1, l2)):
        y1, x2 = lam - a, lam - d                     # v = (b, lam - a) or (lam - d, c)
        n1 = np.abs(b) ** 2 + np.abs(y1) ** 2
        n2 = np.abs(x2) ** 2 + np.abs(c) ** 2
        pick = n1 >= n2
        n = np.sqrt(np.maximum(n1, n2))
        pos = n > 0
        nn = np.where(pos, n, 1.0)
        V[..., 0, col] = np.where(pos, np.where(pick, b, x2) / nn, 1.0)    # a diagonal matrix:
        V[..., 1, col] = np.where(pos, np.where(pick, y1, c) / nn, 0.0)    # unit vectors
    dv = V[..., 0, 0] * V[..., 1, 1] - V[..., 0, 1] * V[..., 1, 0]
    same = np.abs(dv) < 1e-12
    if same.any():                                    # diagonal with equal entries, or defective
        w2, V2 = np.linalg.eig(N[same])
        w[same], V[same] = w2, V2
        dv = V[..., 0, 0] * V[..., 1, 1] - V[..., 0, 1] * V[..., 1, 0]
    U = np.empty(N.shape, complex)
    U[..., 0, 0], U[..., 0, 1] = V[..., 1, 1] / dv, -V[..., 0, 1] / dv
    U[..., 1, 0], U[..., 1, 1] = -V[..., 1, 0] / dv, V[..., 0, 0] / dv
    return w, V, U


def _cond(V, U):
    """An upper bound of the 2-norm condition number of V (exact V, its exact inverse).

    2 x 2: the closed form (||V||_F^2 + sqrt(||V||_F^4 - 4 |det V|^2))/(2 |det V|) with every
    quantity rounded the safe way (the layer's model; the square root's argument rounded up
    by the rounding of ||V||_F^4, so near cond = 1 the bound is 1 + O(sqrt(eps))); larger:
    ||V||_F times the bound of ||V^-1|| of :func:`_inv_norm`.
    """
    f2 = upper(np.sum(np.abs(V) ** 2, axis=(-2, -1)), V.shape[-1] ** 2 + NORM_GROWTH)
    if V.shape[-1] == 2:
        p1, p2 = V[..., 0, 0] * V[..., 1, 1], V[..., 0, 1] * V[..., 1, 0]
        det = lower(np.abs(p1 - p2) - rounding_bound(np.abs(p1) + np.abs(p2), 4))
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            arg = upper(np.maximum(f2 * f2 - 4 * det * det, 0.0)) + rounding_bound(f2 * f2, 4)
            c = upper((f2 + upper(np.sqrt(arg), 2)) / (2 * det))
        return np.where(det > 0, np.maximum(c, 1.0), np.inf)
    return upper(np.sqrt(f2) * _inv_norm(V, U))


def _inv_norm(V, U):
    """An upper bound of ||V^-1|| (exact inverse) from an approximate inverse U of V.

    With E = I - U V (its rounding bounded), ||E|| < 1 gives ||V^-1|| <= ||U||/(1 - ||E||)
    (Neumann series); inf otherwise.  2 x 2: V^-1 = adj(V)/det V exactly, and adj V has V's
    entries, so ||V^-1||_F = ||V||_F/|det V| (det rounded down).
    """
    m = V.shape[-1]
    if m == 2:
        p1, p2 = V[..., 0, 0] * V[..., 1, 1], V[..., 0, 1] * V[..., 1, 0]
        det = np.abs(p1 - p2) - rounding_bound(np.abs(p1) + np.abs(p2), 4)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(det > 0, upper(_norm2_bound(V) / np.where(det > 0, det, 1.0), 12), np.inf)
    aU, aV = _norm2_bound(U), _norm2_bound(V)
    E = np.eye(m) - _matmul(U, V)
    e = upper(_norm2_bound(E), m * m + NORM_GROWTH) + rounding_bound(aU * aV, m + 2)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(e < 1, upper(aU / lower(1.0 - e), 4), np.inf)


def _frozen_mismatch(N, w, V, U):
    """Bound of ||N - V diag(w) V^-1||: N against the matrix whose eigen-decomposition is exact.

    The frozen functions of the Rouche tests (g0, g1) are built on the computed eigenvalues w
    and eigenvectors V: they are exactly those of N~ = V diag(w) V^-1, and N - N~ = R V^-1
    with the residual R = N V - V diag(w) (computed, its rounding bounded).

    Parameters
    ----------
    N : np.ndarray complex (..., m, m)
    w : np.ndarray complex (..., m)
    V, U : np.ndarray complex (..., m, m)
        Eigenvectors (columns) and their approximate inverse.

    Returns
    -------
    np.ndarray (...)
        The bound [units of N].
    """
    m = N.shape[-1]
    if m == 2:                                         # the residual's columns N v_k - w_k v_k
        r2 = 0.0
        for k in (0, 1):
            v = V[..., :, k]
            res = N[..., :, 0] * v[..., 0:1] + N[..., :, 1] * v[..., 1:2] - w[..., k:k + 1] * v
            r2 = r2 + np.sum(res.real ** 2 + res.imag ** 2, axis=-1)
        rn = np.sqrt(r2)
    else:
        R = _matmul(N, V) - V * w[..., None, :]
        rn = _norm2_bound(R)
    aV = _norm2_bound(V)
    r = (upper(rn, m * m + NORM_GROWTH)
         + rounding_bound((_norm2_bound(N) + np.max(np.abs(w), axis=-1)) * aV, m + 2))
    return upper(r * _inv_norm(V, U), 2)


def _norm2_bound(X):
    """Upper bound of the 2-norm of a stack of matrices (the Frobenius norm)."""
    return np.sqrt(np.sum(X.real ** 2 + X.imag ** 2, axis=(-2, -1)))


def _matmul(A, B):
    """A @ B for stacks of matrices (2 x 2: elementwise, far faster than a stacked GEMM)."""
    if A.shape[-1] != 2:
        return A @ B
    return A[..., :, 0:1] * B[..., 0:1, :] + A[..., :, 1:2] * B[..., 1:2, :]


def branch_roots(sysm: TrackSystem, Omega: ArrayLike, k: ArrayLike, nu0: ArrayLike,
                 delta0: ArrayLike | None = None, cache: dict | None = None) -> tuple:
    """Chain roots s = j*k + delta of chosen branches by Newton's method (vectorised).

    Parameters
    ----------
    sysm : TrackSystem
        The system.
    Omega : array_like
        Rotation speed [rad/s].
    k : array_like of int
        Strip (spot number) of each root.
    nu0 : array_like complex
        Eigenvalue of N the branch starts from (it is followed by continuity).
    delta0 : array_like complex, optional
        Start of delta = s - j*k (default log1p(-nu0)/(2*pi)).
    cache : dict, optional
        Filled with the evaluation at the converged roots for reuse by the certificates:
        ``index`` (flat indices), ``s`` (the roots exactly as evaluated), ``N``, ``w``, ``V``, ``U``.

    Returns
    -------
    delta : np.ndarray complex
        s - j*k [1/rad] (NaN where Newton failed).
    nu : np.ndarray complex
        The eigenvalue of N at the root.
    v : np.ndarray complex (..., m)
        Right eigenvector at the root, normalised v_1 = 1 (the mode).
    converged : np.ndarray bool
    """
    Om, k, nu = (np.array(x) for x in np.broadcast_arrays(
        np.asarray(Omega, float), np.asarray(k, float), np.asarray(nu0, complex)))
    shape = Om.shape
    Om, k, nu = Om.ravel(), k.ravel(), nu.ravel().astype(complex)
    delta = (log1p_complex(-nu) / TWO_PI if delta0 is None
             else np.broadcast_to(np.asarray(delta0, complex), shape).ravel().copy())
    m = sysm.m
    conv = np.zeros(delta.size, bool)
    vec = np.full((delta.size, m), np.nan + 0j)
    act = np.arange(delta.size)
    settle = np.zeros(delta.size, int)
    prev = np.full(delta.size, np.inf)            # the previous step's size
    for _ in range(NEWTON_STEPS):
        if act.size == 0:
            break
        s = 1j * k[act] + delta[act]
        N, dN = sysm.N(s, Om[act], derivative=True)
        if m == 2:          # the eigenvalue from its quadratic, dnu = (nu*dtr - ddet)/(2*nu - tr)
            a, b, c, d = N[:, 0, 0], N[:, 0, 1], N[:, 1, 0], N[:, 1, 1]
            tr, det = a + d, a * d - b * c
            sq = np.sqrt((a - d) ** 2 + 4 * b * c)
            big = np.where(np.abs(tr + sq) >= np.abs(tr - sq), 0.5 * (tr + sq), 0.5 * (tr - sq))
            with np.errstate(divide="ignore", invalid="ignore"):
                small = np.where(big != 0, det / big, 0.0)
            nj = np.where(np.abs(big - nu[act]) <= np.abs(small - nu[act]), big, small)
            dtr = dN[:, 0, 0] + dN[:, 1, 1]
            ddet = dN[:, 0, 0] * d + a * dN[:, 1, 1] - dN[:, 0, 1] * c - b * dN[:, 1, 0]
            with np.errstate(divide="ignore", invalid="ignore"):
                dnu = (nj * dtr - ddet) / (2 * nj - tr)
            degen = np.abs(sq) <= DEGENERATE_RTOL * np.abs(tr)
        else:
            w, V, U = eig_stack(N)
            j = np.argmin(np.abs(w - nu[act, None]), axis=1)
            rows = np.arange(act.size)
            nj = w[rows, j]
            dnu = np.einsum("pi,pij,pj->p", U[rows, j, :], dN, V[rows, :, j])
        h = TWO_PI * delta[act] - log1p_complex(-nj)
        dh = TWO_PI + dnu / (1.0 - nj)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = h / dh
        if m == 2 and degen.any():     # a double eigenvalue: Newton on det Z with multiplicity 2
            e = np.expm1(TWO_PI * delta[act][degen])
            Z = N[degen] + e[:, None, None] * np.eye(2)
            dZ = dN[degen] + (TWO_PI * (1 + e))[:, None, None] * np.eye(2)
            f = Z[:, 0, 0] * Z[:, 1, 1] - Z[:, 0, 1] * Z[:, 1, 0]
            df = (dZ[:, 0, 0] * Z[:, 1, 1] + Z[:, 0, 0] * dZ[:, 1, 1] - dZ[:, 0, 1] * Z[:, 1, 0]
                  - Z[:, 0, 1] * dZ[:, 1, 0])
            with np.errstate(divide="ignore", invalid="ignore"):
                q = 2.0 * f / df
            step[degen] = np.where(np.isfinite(q), q, 0.0)      # 0/0 on the double root itself
        delta[act] -= step
        nu[act] = nj
        h = np.abs(step)
        small = h <= NEWTON_RTOL * np.abs(delta[act]) + 1e-300
        # quadratic convergence seen (the step fell 1000-fold): the next step, about
        # h^3/h_prev^2, is below the tolerance, so this iterate is converged already
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            quad = (np.isfinite(prev[act]) & (h <= 1e-3 * prev[act])
                    & (h ** 3 <= NEWTON_RTOL * np.abs(delta[act]) * prev[act] ** 2))
        small |= quad
        prev[act] = h
        settle[act] = np.where(small, settle[act] + 1, 0)
        bad = ~np.isfinite(delta[act])
        done = (settle[act] >= 1) | bad
        conv[act[done & ~bad]] = True
        act = act[~done]
    delta[~conv] = np.nan
    if conv.any():                       # the modes at the roots (right eigenvectors)
        c = np.flatnonzero(conv)
        sc = 1j * k[c] + delta[c]
        Nc = sysm.N(sc, Om[c])
        w, V, U = eig_stack(Nc)
        if cache is not None:
            cache.update(index=c, s=sc, N=Nc, w=w, V=V, U=U)
        j = np.argmin(np.abs(w - nu[c, None]), axis=1)
        nu[c] = w[np.arange(c.size), j]
        vec[c] = V[np.arange(c.size), :, j]
    with np.errstate(invalid="ignore", divide="ignore"):
        vec = vec / vec[:, :1]
    return (delta.reshape(shape), nu.reshape(shape), vec.reshape(shape + (m,)), conv.reshape(shape))


# ---------------------------------------------------------------- certification
def _inv_bound(cond, lb_prod, lb_min, Anorm, m):
    """Bound of ||(I - z M)^-1|| from the eigenvectors and from the adjugate (rounded up).

    ``cond`` bounds cond(V) (:func:`_cond`), ``lb_min`` and ``lb_prod`` bound the smallest and
    the product of |1 - z lambda_j| from below, ``Anorm`` bounds ||I - z M||.
    """
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        eig_bound = np.where(lb_min > 0, upper(cond / lb_min, 2), np.inf)
        adj_bound = np.where(lb_prod > 0, upper(Anorm ** (m - 1) / lb_prod, m + 2), np.inf)
    return np.minimum(eig_bound, np.nan_to_num(adj_bound, nan=np.inf))


def _rouche_threshold(m):
    """2^(1/m) - 1: |det(I + X) - 1| <= (1 + ||X||)^m - 1 < 1 for ||X|| below it."""
    return 2.0 ** (1.0 / m) - 1.0


def certify_discs(sysm: TrackSystem, Omega, k, delta, radius, pre: tuple | None = None):
    """Rouche's test of discs |s - (j*k + delta)| < radius against the frozen g1.

    Parameters
    ----------
    sysm : TrackSystem
    Omega : np.ndarray
        Rotation speed [rad/s] per disc.
    k : np.ndarray
        Strip per disc.
    delta : np.ndarray complex
        Disc centre minus j*k [1/rad].
    radius : np.ndarray
        Disc radius [1/rad].
    pre : tuple, optional
        (N, w, V, U): N(s0) at exactly the centres s0 = j*k + delta and its eigen-decomposition,
        if already computed (:func:`branch_roots`' cache).

    Returns
    -------
    count : np.ndarray int
        Zeros of f in the disc where proven, -1 where the test is not conclusive.
    """
    m = sysm.m
    s0 = 1j * k + delta
    if pre is None:
        N1 = sysm.N(s0, Omega)
        w, V, U = eig_stack(N1)
    else:
        N1, w, V, U = pre
    dj = log1p_complex(-w) / TWO_PI                                   # zeros of g1 (delta units)
    dist = np.abs(dj - delta[:, None])
    inside = dist < radius[:, None]
    edj = rounding_bound(np.abs(dj) + np.abs(delta)[:, None], 4)    # rounding of dj and of dist
    r_circle = TWO_PI * lower(np.abs(dist - radius[:, None]) - edj)   # |w| on the circle >= this
    lb = lower(_lb_expm1(r_circle))
    lb_prod = lower(np.prod(lb, axis=1), m + 2)
    lb_min = np.min(lb, axis=1)
    # the disc about s0 as evaluated (j*k + delta rounded) holds the disc about j*k + delta
    rad_b = upper(radius + rounding_bound(np.abs(s0), 1), 2)
    re_max = np.abs(delta.real) + rad_b
    zmax = upper(np.exp(TWO_PI * re_max))
    # N1 is N(s0) rounded, and the frozen g1 is built on the eigen-decomposition of N1: both
    # differences enter the perturbation (||N(s) - N~1|| <= B1*rad + mismatch)
    B0, B1 = sysm.bounds(Omega, s0.real - rad_b, s0.real + rad_b, s0.imag - rad_b, s0.imag + rad_b)
    mism = sysm.rounding_of(B0) + _frozen_mismatch(N1, w, V, U)
    n1 = upper(_norm2_bound(N1), m * m + NORM_GROWTH) + mism
    Anorm = upper(np.expm1(TWO_PI * (np.abs(delta) + rad_b)) + zmax * n1)
    inv = _inv_bound(_cond(V, U), lb_prod, lb_min, Anorm, m)
    q = zmax * (B1 * rad_b + mism) * inv
    ok = certainly_below(q, _rouche_threshold(m)) & np.all(r_circle > 0, axis=1)
    return np.where(ok, inside.sum(axis=1), -1)


def _certify_roots(sysm, Om, k, delta, conv, cache: dict | None = None):
    """Discs for the m roots of every (speed, strip): radius, count, cluster id.

    delta, conv: (P, m); ``cache`` from :func:`branch_roots` (reused where its roots are exactly
    the discs' centres).  Returns radius (P, m), certified (P, m) bool, cluster (P, m) bool.
    """
    P, m = delta.shape
    radius = np.full((P, m), np.nan)
    cert = np.zeros((P, m), bool)
    cluster = np.zeros((P, m), bool)
    d = np.where(conv, delta, np.nan)
    # separation from the other roots of the strip
    sep = np.full((P, m), np.inf)
    for i in range(m):
        for j in range(m):
            if i != j:
                sep[:, i] = np.minimum(sep[:, i], np.nan_to_num(np.abs(d[:, i] - d[:, j]), nan=np.inf))
    scale = np.abs(d.real)
    for frac in (0.4, 0.04, 0.004):
        need = conv & ~cert
        if not need.any():
            break
        pi, ji = np.nonzero(need)
        rad = np.minimum.reduce([frac * sep[pi, ji], 0.5 * scale[pi, ji], np.full(pi.size, DISC_MAX)])
        good = rad > AXIS_RTOL * np.abs(d[pi, ji])         # delta's own rounding
        pi, ji, rad = pi[good], ji[good], rad[good]
        if pi.size == 0:
            break
        pre = None
        if cache and frac == 0.4:
            flat = pi * m + ji
            pos = np.searchsorted(cache["index"], flat)
            pos = np.minimum(pos, cache["index"].size - 1)
            if (cache["index"].size and np.array_equal(cache["index"][pos], flat)
                    and np.array_equal(cache["s"][pos], 1j * k[pi] + d[pi, ji])):
                pre = (cache["N"][pos], cache["w"][pos], cache["V"][pos], cache["U"][pos])
        c = certify_discs(sysm, Om[pi], k[pi], d[pi, ji], rad, pre=pre)
        ok = c == 1
        cert[pi[ok], ji[ok]] = True
        radius[pi[ok], ji[ok]] = rad[ok]
    # clusters: pairs of uncertified, close roots in one disc holding both
    for i in range(m):
        for j in range(i + 1, m):
            pair = conv[:, i] & conv[:, j] & ~cert[:, i] & ~cert[:, j]
            if not pair.any():
                continue
            pi = np.flatnonzero(pair)
            mid = 0.5 * (d[pi, i] + d[pi, j])
            half = 0.5 * np.abs(d[pi, i] - d[pi, j])
            for fac in (3.0, 30.0):
                rad = np.maximum(fac * half, 1e-14)
                rad = np.minimum(rad, 0.5 * np.abs(mid.real))
                c = certify_discs(sysm, Om[pi], k[pi], mid, rad)
                ok = (c == 2) & (rad > fac * half * 0.999)
                for col in (i, j):
                    cert[pi[ok], col] = True
                    cluster[pi[ok], col] = True
                    radius[pi[ok], col] = rad[ok]
                if ok.all():
                    break
    return radius, cert, cluster


GENERAL_SIGMAS = np.geomspace(1e-12, 1e-2, 61)   # candidate right edges of a fallback rectangle [1/rad]
GENERAL_EDGE_GAP = 0.05       # a fallback edge keeps this fraction of STRIP_SIGMA_CAP from every known root


def _general_discs(sysm, V, nk, kk, delta, conv, cert, radius, known) -> None:
    """Certify the chain roots the frozen-M disc test could not, by the general engine.

    Next to a pole of K (an undamped mode at resonance with a chain root) the bound of
    ||N'|| in :func:`certify_discs` explodes; the argument principle on
    :func:`delay_problem`'s determinant (:func:`stability.delay.count_discs`) still proves one
    zero in a disc about the root, of radius min(|Re s|/2, 0.4 x the distance to every other
    known root), clear of the imaginary axis.  ``cert`` and ``radius`` (P, m) are updated in
    place (point contacts only).

    Parameters
    ----------
    sysm : TrackSystem
    V : np.ndarray (nV,)
        Speeds [km/h].
    nk : int
        Strips per speed.
    kk : np.ndarray (P,)
        Strip of each row.
    delta : np.ndarray complex (P, m)
        s - j*k of the roots [1/rad].
    conv, cert : np.ndarray bool (P, m)
        Newton converged; certified (updated).
    radius : np.ndarray (P, m)
        Disc radii [1/rad] (updated).
    known : np.ndarray complex (P, n)
        Every root found at the row's speed and strip, pole roots included [1/rad].
    """
    from .delay import count_discs
    pi, ji = np.nonzero(conv & ~cert)
    s0 = 1j * kk[pi] + delta[pi, ji]
    other = np.abs(known[pi] - s0[:, None])
    other = np.where(other > 0, other, np.inf)
    rad = np.minimum(0.5 * np.abs(s0.real), 0.4 * np.nan_to_num(np.min(other, axis=1), nan=np.inf))
    for iv in np.unique(pi // nk):
        sel = np.flatnonzero((pi // nk == iv) & (rad > 0) & np.isfinite(rad))
        if sel.size == 0:
            continue
        c = count_discs(delay_problem(sysm.model, float(V[iv])), s0[sel], rad[sel])
        ok = np.asarray(c.ok, bool) & (np.asarray(c.count) == 1)
        cert[pi[sel[ok]], ji[sel[ok]]] = True
        radius[pi[sel[ok]], ji[sel[ok]]] = rad[sel[ok]]


def _general_counts(sysm, V, Om, kk, nk, known, counts, sL, sR):
    """Strip counts the structured test cannot prove, by the general engine (point contact).

    Where a pole of K lies in or next to the strip (an undamped or lightly damped mode) the
    matrix-norm bound of :func:`strip_counts` is infinite.  The rectangle's right edge sigma_R
    is then the smallest candidate with 2*pi*sigma_R > ln(1 + sup||N||) over the half strip
    Re s >= sigma_R (so no zero lies right of it: e^(2*pi*Re s) = |lambda(M)| <= 1 + ||N||),
    its left edge -STRIP_SIGMA_CAP (moved clear of the known roots), and the zeros in it are
    counted by the argument principle on :func:`delay_problem`'s determinant
    (:func:`stability.delay.count_rectangles`), whose zeros are the wear loop's, the roots
    near the poles of K included.  ``counts``, ``sL``, ``sR`` (P,) are updated in place.

    Parameters
    ----------
    sysm : TrackSystem
    V : np.ndarray (nV,)
        Speeds [km/h].
    Om, kk : np.ndarray (P,)
        Rotation speeds [rad/s] and strips of the rows (nk rows per speed).
    nk : int
        Strips per speed.
    known : np.ndarray complex (P, n)
        The roots found [1/rad] (NaN: none), kept clear of the rectangle's edges.
    counts, sL, sR : np.ndarray (P,)
        The structured test's results, replaced where the general engine proves a count.
    """
    from .delay import count_rectangles
    rows = np.flatnonzero(counts < 0)
    if rows.size == 0:
        return
    lo = np.where(kk[rows] == 0, -0.5, kk[rows] - 0.5)
    hi = kk[rows] + 0.5
    sig = GENERAL_SIGMAS[None, :]
    B0, _ = sysm.bounds(Om[rows][:, None], sig, np.inf, lo[:, None], hi[:, None])
    with np.errstate(invalid="ignore"):
        right_ok = certainly_below(np.log1p(B0), TWO_PI * sig, 4)
    kn = known[rows]
    in_strip = (kn.imag >= lo[:, None]) & (kn.imag <= hi[:, None])
    re_known = np.where(in_strip, kn.real, np.nan)
    gap = GENERAL_EDGE_GAP * STRIP_SIGMA_CAP
    with np.errstate(invalid="ignore"):
        near = np.abs(re_known[:, :, None] - sig[:, None, :]) < np.maximum(gap, 0.25 * sig[:, None, :])
        clear = ~np.any(near, axis=1)
    good = right_ok & clear
    has = good.any(axis=1)
    sigR = np.where(has, GENERAL_SIGMAS[np.argmax(good, axis=1)], np.nan)
    cands = -STRIP_SIGMA_CAP * np.array([1.0, 1.5, 0.7, 2.2])
    with np.errstate(invalid="ignore"):
        far = ~np.any(np.abs(re_known[:, :, None] - cands[None, None, :]) < gap, axis=1)   # (R, 4)
    sigL = np.where(far.any(axis=1), cands[np.argmax(far, axis=1)], cands[0])
    for iv in np.unique(rows[has] // nk):
        sel = np.flatnonzero(has & (rows // nk == iv))
        problem = delay_problem(sysm.model, float(V[iv]))
        rects = np.column_stack([sigL[sel], sigR[sel], lo[sel], hi[sel]])
        c = count_rectangles(problem, rects)
        ok = np.asarray(c.ok, bool) & (np.asarray(c.count) >= 0)
        p = rows[sel[ok]]
        counts[p] = np.asarray(c.count)[ok]
        sL[p] = sigL[sel[ok]]
        sR[p] = sigR[sel[ok]]


def _found_in_strips(kk, nk, delta, conv, prs, sL, sR):
    """Roots found in each strip rectangle (P,): the converged chain roots right of its left
    edge and the roots near the poles of K inside it."""
    found = np.sum(conv & (delta.real > sL[:, None]), axis=1)
    if prs is not None:
        pr = np.repeat(prs, nk, axis=0)                                   # (P, npoles)
        lo = np.where(kk == 0, -0.5, kk - 0.5)[:, None]
        in_rect = ((pr.real > sL[:, None]) & (pr.real < sR[:, None]) & (pr.imag >= lo)
                   & (pr.imag < kk[:, None] + 0.5))
        found = found + np.sum(in_rect, axis=1)
    return found


FALLBACK_MATCH = 1e-8        # an engine root this close (relative) to a listed root is that root


def _general_strips(sysm, V, nk, kk, delta, nu, vec, conv, cert, radius, cluster, prs, pcert, prad,
                    counts, found, sL, sR) -> None:
    """Strips the structured path cannot prove, solved by the general engine (point contact).

    A strip whose count is unproven or differs from the roots found, that holds a chain root
    not converged or not certified (two branches' Newton on one root), or a root near a pole of
    K which could not be certified (an undamped or lightly damped mode at resonance with the
    chain: the simplified Newton from the pole lands beside the root), is solved by
    :func:`stability.delay.delay_roots` on the strip's rectangle (the right edge as
    :func:`_general_counts` places it, beyond every zero): its complete, certified list replaces
    the strip's.  Listed chain roots it confirms (one engine root each) are kept; then each pole
    of K whose root belongs to the strip takes the engine root nearest its own p/Omega (and its
    conjugate pole the conjugate); the engine roots left fill the chain branches it did not
    confirm (their modes the null vectors of e^(2*pi*s) I - M(s)).  Every array is updated in
    place; a strip the engine cannot prove, or whose roots do not fill its slots, stays as it
    was (the row fails).
    """
    from .delay import delay_roots
    lo_all = np.where(kk == 0, -0.5, kk - 0.5)
    hi_all = kk + 0.5
    poles = sysm.poles
    Om_all = np.repeat(V * KMH / sysm.r, nk)
    pr = np.repeat(prs, nk, axis=0)
    here = lambda y, p: (y >= lo_all[p]) & (y < hi_all[p])
    in_strip = (pr.imag >= lo_all[:, None]) & (pr.imag < hi_all[:, None])
    pole_bad = (in_strip & np.isfinite(pr) & ~np.repeat(pcert, nk, axis=0)).any(axis=1)
    chain_bad = (~conv | ~cert).any(axis=1)
    bad = np.flatnonzero((counts < 0) | (counts != found) | pole_bad | chain_bad)
    if bad.size == 0:
        return
    known = np.concatenate([1j * kk[:, None] + np.where(conv, delta, np.nan), pr], axis=1)
    sigR = _general_right_edges(sysm, Om_all[bad], lo_all[bad], hi_all[bad], known[bad])
    for n, p in enumerate(bad):
        if not np.isfinite(sigR[n]):
            continue
        iv, lo, hi, Om = int(p // nk), float(lo_all[p]), float(hi_all[p]), float(Om_all[p])
        rect = (-STRIP_SIGMA_CAP, float(sigR[n]), lo, hi)
        try:
            res = delay_roots(delay_problem(sysm.model, float(V[iv])), rect, force=True)
        except (ParameterError, ArithmeticError):
            continue
        if not (res.complete and np.all(res.certified) and np.all(res.multiplicities == 1)):
            continue
        z, zr = np.asarray(res.roots), np.asarray(res.radius)
        cols = [c for c in range(poles.size) if poles[c].imag >= 0
                and (here(poles[c].imag / Om, p) or (np.isfinite(prs[iv, c]) and here(prs[iv, c].imag, p)))]
        if z.size != sysm.m + len(cols):              # the engine's roots do not fill the slots
            continue
        used = np.zeros(z.size, bool)
        keep = np.zeros(sysm.m, bool)
        for j in np.flatnonzero(conv[p]):             # the chain roots it confirms
            s0 = 1j * kk[p] + delta[p, j]
            d = np.where(used, np.inf, np.abs(z - s0))
            i = int(np.argmin(d))
            if d[i] <= FALLBACK_MATCH * max(abs(s0), 1.0):
                used[i], keep[j] = True, True
                cert[p, j], radius[p, j], cluster[p, j] = True, zr[i], False
        for c in sorted(cols, key=lambda c: abs(poles[c].real)):      # the poles of K: nearest first
            d = np.where(used, np.inf, np.abs(z - poles[c] / Om))
            i = int(np.argmin(d))
            used[i] = True
            prs[iv, c], pcert[iv, c], prad[iv, c] = z[i], True, zr[i]
            for t in np.flatnonzero(np.abs(poles - np.conj(poles[c])) <= 1e-12 * abs(poles[c])):
                if t != c:
                    prs[iv, t], pcert[iv, t], prad[iv, t] = np.conj(z[i]), True, zr[i]
        for j, i in zip(np.flatnonzero(~keep), np.flatnonzero(~used)):   # branches it did not confirm
            delta[p, j], conv[p, j], cert[p, j] = z[i] - 1j * kk[p], True, True
            radius[p, j], cluster[p, j] = zr[i], False
            Z = np.expm1(TWO_PI * z[i]) * np.eye(sysm.m) + sysm.N(np.array([z[i]]), np.array([Om]))[0]
            v = np.linalg.svd(Z)[2][-1].conj()
            vec[p, j] = v / v[0] if abs(v[0]) > 0 else v
            nu[p, j] = -np.expm1(TWO_PI * z[i])
        counts[p] = int(res.count)
        sL[p], sR[p] = rect[0], rect[1]
    found[:] = _found_in_strips(kk, nk, delta, conv, prs, sL, sR)


def _general_right_edges(sysm, Om, lo, hi, known) -> np.ndarray:
    """Right edges sigma_R of fallback rectangles (NaN where none is proven): the smallest
    candidate with 2*pi*sigma_R > ln(1 + sup||N||) on Re s >= sigma_R, clear of the known roots
    (the rule of :func:`_general_counts`)."""
    sig = GENERAL_SIGMAS[None, :]
    B0, _ = sysm.bounds(Om[:, None], sig, np.inf, lo[:, None], hi[:, None])
    with np.errstate(invalid="ignore"):
        right_ok = TWO_PI * sig > np.log1p(B0) * (1 + 1e-9) + 1e-15
    in_strip = (known.imag >= lo[:, None]) & (known.imag <= hi[:, None])
    re_known = np.where(in_strip, known.real, np.nan)
    gap = GENERAL_EDGE_GAP * STRIP_SIGMA_CAP
    with np.errstate(invalid="ignore"):
        near = np.abs(re_known[:, :, None] - sig[:, None, :]) < np.maximum(gap, 0.25 * sig[:, None, :])
        clear = ~np.any(near, axis=1)
    good = right_ok & clear
    return np.where(good.any(axis=1), GENERAL_SIGMAS[np.argmax(good, axis=1)], np.nan)


def strip_counts(sysm: TrackSystem, Om: np.ndarray, k: np.ndarray, pre: tuple | None = None) -> tuple:
    """Zeros of det(I - e^(-2*pi*s) M(s)) in each strip rectangle, by Rouche against g0.

    Parameters
    ----------
    sysm : TrackSystem
    Om : np.ndarray (P,)
        Rotation speeds [rad/s].
    k : np.ndarray (P,)
        Strips.
    pre : tuple, optional
        (N(j*k), w, V, U) if already computed (N at exactly s = j*k and its eigen-decomposition).

    Returns
    -------
    count : np.ndarray int (P,)
        Proven number of zeros in [sigma_L, sigma_R] x [k - 1/2, k + 1/2]; -1 where not proven.
    sigma_L, sigma_R : np.ndarray (P,)
        The rectangle's real edges [1/rad]; no zero of the strip lies right of sigma_R.
    """
    m = sysm.m
    k = k.astype(float)
    # sup ||N|| over the box [-cap, cap] x strip bounds K's part over the whole half strip right of
    # -cap too (the poles lie left of it); a patch's cosh^2(phi*sigma) grows slower than
    # e^(2*pi*sigma) (phi < pi/4), so no root lies right of sigma_R = c*B/(2*pi) < cap either
    B0, _ = sysm.bounds(Om, -STRIP_SIGMA_CAP, STRIP_SIGMA_CAP, k - 0.5, k + 0.5)
    e_N0 = sysm.rounding_of(B0)                   # the box holds j*k: B0 majorises N's terms there
    touch = sysm._dist(-STRIP_SIGMA_CAP * Om, np.full(k.shape, np.inf), Om * (k - 0.5), Om * (k + 0.5))
    B0 = np.where(np.all(touch > 0, axis=-1), B0, np.inf)      # a pole in the half strip: no bound
    if pre is None:
        N0 = sysm.N(1j * k, Om)
        w, V, U = eig_stack(N0)
    else:
        N0, w, V, U = pre
    dj = log1p_complex(-w) / TWO_PI
    # ||N(s) - N~0|| <= ||N(s)|| + ||N(j*k)|| + the rounding of N0 and the frozen mismatch
    mism = e_N0 + _frozen_mismatch(N0, w, V, U)
    n0 = upper(_norm2_bound(N0), m * m + NORM_GROWTH) + 2.0 * mism
    cond = _cond(V, U)
    edj = rounding_bound(np.abs(dj), 4)                         # rounding of the zeros of g0
    # the quick test: each whole edge at once (a wide rectangle, sigma_R = STRIP_C_QUICK*B/(2*pi))
    sR = STRIP_C_QUICK * B0 / TWO_PI
    sL = -np.minimum(sR, STRIP_SIGMA_CAP)
    with np.errstate(over="ignore", invalid="ignore"):
        ex = TWO_PI * (edj + rounding_bound(np.abs(sR[:, None]) + np.abs(dj.real), 2))
        aR = _lb_abs_expm1(-TWO_PI * (sR[:, None] - dj.real), ex)         # ||lambda_j| e^(-2 pi sR) - 1|
        aL = _lb_abs_expm1(-TWO_PI * (sL[:, None] - dj.real), ex)
        aTB = lower(1.0 + np.exp(TWO_PI * (dj.real - sR[:, None])) * np.cos(TWO_PI * dj.imag)) - upper(ex)
        q = np.zeros(k.shape)
        for a_, zm in ((aR, np.exp(-TWO_PI * sR)), (aL, np.exp(-TWO_PI * sL)), (aTB, np.exp(-TWO_PI * sL))):
            q = np.maximum(q, np.where(np.min(a_, 1) > 0, zm * (B0 + n0) * cond / np.min(a_, 1), np.inf))
    inside = (dj.real > sL[:, None]) & (dj.real < sR[:, None])
    quick = np.isfinite(sR) & (sR < STRIP_SIGMA_CAP) & certainly_below(q, _rouche_threshold(m))
    count = np.where(quick, inside.sum(axis=1), -1)
    rest = np.flatnonzero(~quick & np.isfinite(B0))
    if rest.size:
        c2, l2, r2 = _strip_pieces(sysm, Om[rest], k[rest], B0[rest], N0[rest], w[rest], V[rest], U[rest],
                                   mism[rest])
        count[rest], sL[rest], sR[rest] = c2, l2, r2
    return count, sL, sR


def _strip_pieces(sysm, Om, k, B0, N0, w, V, U, mism):
    """The strip test with the boundary cut into pieces (Lipschitz bounds per piece); ``mism``
    bounds ||N(j*k) - V diag(w) V^-1|| (:func:`strip_counts`)."""
    m = sysm.m
    sR = STRIP_C * B0 / TWO_PI
    sL = -np.minimum(sR, STRIP_SIGMA_CAP)
    dj = log1p_complex(-w) / TWO_PI
    n0 = upper(_norm2_bound(N0), m * m + NORM_GROWTH)
    edj = rounding_bound(np.abs(dj), 4)[:, None, :]
    okall = np.isfinite(sR) & (sR < STRIP_SIGMA_CAP)
    # pieces of the vertical edges at sL and sR: t = Im s - k at tau*(0, 1, 2, 4, 8, 64, ...) up to 1/2
    tau = np.maximum(sR, 1e-15) / 4.0
    tmin = float(np.min(tau[okall])) if okall.any() else 0.1
    nsteps = min(int(np.ceil(math.log(0.5 / tmin, PIECE_RATIO))) + 1, 40) if tmin < 0.5 else 1
    mult = np.concatenate([[0.0, 1.0, 2.0, 4.0], 4.0 * PIECE_RATIO ** np.arange(1, nsteps + 1)])
    T = np.minimum(tau[:, None] * mult[None, :], 0.5)
    T = np.concatenate([T, np.full((T.shape[0], 1), 0.5)], axis=1)
    ta, tb = T[:, :-1], T[:, 1:]
    segs = []                     # (re_lo, re_hi, im_lo, im_hi) relative to j*k
    for sigma in (sL, sR):
        sg = np.repeat(sigma[:, None], ta.shape[1], 1)
        segs.append((sg, sg, ta, tb))
        segs.append((sg, sg, -tb, -ta))
    x = np.linspace(0, 1, PIECES_TB + 1)
    xa = sL[:, None] + (sR - sL)[:, None] * x[None, :-1]
    xb = sL[:, None] + (sR - sL)[:, None] * x[None, 1:]
    for t in (0.5, -0.5):
        segs.append((xa, xb, np.full(xa.shape, t), np.full(xa.shape, t)))
    re_lo, re_hi, im_lo, im_hi = (np.concatenate([sg[i] for sg in segs], 1) for i in range(4))
    c = 0.5 * (re_lo + re_hi) + 0.5j * (im_lo + im_hi)             # piece centre (delta units)
    h = 0.5 * np.hypot(re_hi - re_lo, im_hi - im_lo)               # half-length
    # |g0| lower bound: prod_j |expm1(-2*pi*(delta - dj))| on the piece, the best of three bounds
    dR, dI = dj.real[:, None, :], dj.imag[:, None, :]
    wre_lo = -TWO_PI * (re_hi[..., None] - dR)                    # Re w over the piece
    wre_hi = -TWO_PI * (re_lo[..., None] - dR)
    # rounding of the arguments: of dj, and of the piece's corners and centre
    ex = TWO_PI * (edj + rounding_bound(np.abs(c)[..., None] + h[..., None] + np.abs(dj)[:, None, :], 4))
    vert = (re_lo == re_hi)[..., None]
    lb_mod = np.where(vert, _lb_abs_expm1(wre_lo, ex), 0.0)       # ||e^w| - 1| (vertical pieces)
    ddx = np.maximum(0, np.maximum(re_lo[..., None] - dR, dR - re_hi[..., None]))
    ddy = np.maximum(0, np.maximum(im_lo[..., None] - dI, dI - im_hi[..., None]))
    lb_near = lower(_lb_expm1(lower(TWO_PI * np.hypot(ddx, ddy)) - ex))   # |e^w - 1| >= 2|w| + 1 - e^|w|
    lip = upper(TWO_PI * np.exp(wre_hi + ex) * h[..., None])
    lb_lip = _lb_abs_expm1(-TWO_PI * (c[..., None] - dj[:, None, :]), ex) - lip
    lb = np.maximum(np.maximum(np.maximum(lb_mod, lb_near), lb_lip), 0.0)
    lb_prod = lower(np.prod(lb, axis=-1), m + 2)
    lb_min = np.min(lb, axis=-1)
    zmax = upper(np.exp(-TWO_PI * re_lo))
    one_minus_z = upper(np.abs(np.expm1(-TWO_PI * c)) + TWO_PI * zmax * h)
    Anorm = upper(one_minus_z + zmax * (n0 + mism)[:, None])
    inv = _inv_bound(_cond(V, U)[:, None], lb_prod, lb_min, Anorm, m)
    # ||N(s) - N0||: min(sup||N|| + ||N0||, sup||N'|| * |s - jk|) on the piece
    Omb = np.broadcast_to(Om[:, None], re_lo.shape)
    kk = k[:, None]
    Bseg, _ = sysm.bounds(Omb, re_lo, re_hi, kk + im_lo, kk + im_hi)
    _, Lbox = sysm.bounds(Omb, np.minimum(re_lo, 0), np.maximum(re_hi, 0), kk + np.minimum(im_lo, 0),
                          kk + np.maximum(im_hi, 0))
    far = upper(np.hypot(np.maximum(np.abs(re_lo), np.abs(re_hi)), np.maximum(np.abs(im_lo), np.abs(im_hi))))
    nb = np.minimum(Bseg + (n0 + mism)[:, None], Lbox * far) + mism[:, None]
    q = zmax * nb * inv
    ok = np.all(certainly_below(q, _rouche_threshold(m)), axis=1) & okall
    inside = (dj.real > sL[:, None]) & (dj.real < sR[:, None])
    count = np.where(ok, inside.sum(axis=1), -1)
    return count, sL, sR


# ---------------------------------------------------------------- unit crossings of the branches
def _phys_N(sysm, lam, P=None, derivative=False):
    """N = diag(kappa) P K(lambda) P at physical lambda (P frozen, None: 1), and dN/dlambda."""
    N = sysm.kappa[:, None] * sysm.model.K(lam)
    dN = sysm.kappa[:, None] * sysm.model.dK(lam) if derivative else None
    if P is not None:
        N = P[:, None] * N * P[None, :]
        dN = P[:, None] * dN * P[None, :] if derivative else None
    return (N, dN) if derivative else N


def _circle_gap(w):
    """|1 - w| - 1 without cancellation: (|w|^2 - 2*Re w)/(|1 - w| + 1) (w ~ kappa*K is tiny)."""
    return (np.abs(w) ** 2 - 2.0 * w.real) / (np.abs(1.0 - w) + 1.0)


def _circle_distance(w):
    """A lower bound of the distance of w to the circle |1 - nu| = 1 (the layer's rounding of
    :func:`_circle_gap`: relative to |w|^2 + 2*|Re w|, not to 1)."""
    return lower(np.abs(_circle_gap(w))) - rounding_bound((np.abs(w) ** 2 + 2.0 * np.abs(w.real))
                                                          / (np.abs(1.0 - w) + 1.0), 6)


def unit_segments(sysm: TrackSystem, a: np.ndarray, b: np.ndarray, P: np.ndarray | None = None) -> tuple:
    """How often an eigenvalue of N(j*W) crosses |1 - nu| = 1 on each segment a <= W <= b, proven.

    N(lambda) = diag(kappa) P K(lambda) P (P frozen: the patch filters at one spot number).
    About the centre c, N~ = V diag(w) V^-1 is the computed eigen-decomposition of N(j*c)
    made exact (:func:`_frozen_mismatch`); on the disc |lambda - j*c| <= R,
    ||N(lambda) - N~|| <= eps(R) = sup||N'||*R + mismatch (K's partial fractions).

    * **no crossing**: by Bauer-Fike every eigenvalue lies within rho = cond(V)*eps(h) of a w_j;
      where no such disc meets the circle |1 - nu| = 1, no eigenvalue crosses on the segment;
    * **one crossing**: where exactly one disc meets the circle, and w_j is isolated, a
      diagonally scaled Gerschgorin argument on V^-1 N V gives nu_j(lambda) = w_j + a1*(lambda - j*c)
      + r(lambda) with a1 = (V^-1 N'(j*c) V)_jj and |r| <= rho2(R) (second order in eps, plus
      sup||N''||); Cauchy's estimate on the disc R = 2h bounds r' on the segment, so
      d|1 - nu_j|^2/dW keeps the sign of -2*Re(conj(1 - w_j)*j*a1) where that dominates: at most
      one crossing, exactly one where the proven signs of |1 - nu_j|^2 - 1 at the ends differ,
      none where they agree;
    * otherwise undecided (the caller halves the segment).

    Every inequality is decided by :func:`stability.certificate.rounding.certainly_below`.

    Parameters
    ----------
    sysm : TrackSystem
    a, b : np.ndarray (S,)
        Segment ends, physical frequency [rad/s].
    P : np.ndarray (m,), optional
        Frozen patch filters F_i(j*k) (None: point contact).

    Returns
    -------
    count : np.ndarray int (S,)
        0 or 1 crossings (proven), -1 undecided.
    branch : np.ndarray int (S,)
        Index j (into the centre's eigenvalues) of the crossing eigenvalue (-1: none).
    nu_ref : np.ndarray complex (S,)
        w_j, the crossing eigenvalue at the centre.
    cluster : np.ndarray bool (S,)
        Undecided because the eigenvalue whose disc meets the circle is not isolated from the
        others (a cluster: two branches within the bound of each other, e.g. identical tracks).
    """
    m = sysm.m
    a, b = np.asarray(a, float), np.asarray(b, float)
    c = 0.5 * (a + b)
    h = upper(np.maximum(c - a, b - c), 2)
    R = 2.0 * h
    lam = 1j * c
    N0, dN0 = _phys_N(sysm, lam, P, derivative=True)
    w, V, U = eig_stack(N0)
    pmax = 1.0 if P is None else float(np.max(np.abs(P))) ** 2
    # sup ||N'||, ||N''|| over the square of half-side R about j*c (K's partial fractions)
    d = sysm._dist(-R, R, c - R, c + R)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        n1 = upper(sysm.kmax_abs * pmax * np.sum(sysm.rnorm / d ** 2, axis=-1), sysm.poles.size + 8)
        n2 = upper(sysm.kmax_abs * pmax * np.sum(2.0 * sysm.rnorm / d ** 3, axis=-1), sysm.poles.size + 8)
        mism = (rounding_bound(sysm.kmax_abs * pmax * (sysm.dnorm + np.sum(sysm.rnorm / d, axis=-1)),
                               sysm.poles.size + 8) + _frozen_mismatch(N0, w, V, U))
        kv = _cond(V, U)
        vinv = _inv_norm(V, U)
        eps_h = upper(n1 * h + mism)
        eps_R = upper(n1 * R + mism)
        rho = upper(kv * eps_h)                                  # Bauer-Fike radius on the segment
        dist_c = _circle_distance(w)
        touch = ~certainly_below(rho[:, None], dist_c)           # disc j may meet the circle
        n_touch = touch.sum(axis=1)
        j = np.argmax(touch, axis=1)
        rows = np.arange(c.size)
        wj = w[rows, j]
        gap = np.min(np.where(np.eye(m, dtype=bool)[j], np.inf, np.abs(w - wj[:, None])), axis=1)
        x = upper(kv * eps_R)                                    # ||V^-1 (N - N~) V|| on the R-disc
        G = lower(gap - m * x)
        iso = certainly_below(2.0 * np.sqrt(m - 1.0) * x, G) & (G > 0)
        r2 = upper(2.0 * (m - 1.0) * x * x / np.where(G > 0, G, 1.0))
        # a1 = (V^-1 N'(j*c) V)_jj from U (its error: ||V^-1 - U|| <= ||V^-1|| ||I - U V||)
        X1 = _matmul(_matmul(U, dN0), V)
        a1 = X1[rows, j, j]
        aU, aV = _norm2_bound(U), _norm2_bound(V)
        e_uv = _norm2_bound(np.eye(m) - _matmul(U, V)) + rounding_bound(aU * aV, m + 2)
        e_dN = rounding_bound(n1, sysm.poles.size + 8)          # dN0's rounding (n1 bounds its terms)
        adN = _norm2_bound(dN0)
        e_a1 = upper(vinv * e_uv * adN * aV + kv * e_dN + rounding_bound(aU * adN * aV, 2 * m + 4))
        # |nu_j - w_j - a1*(lambda - j*c)| on the R-disc: Gerschgorin, the constant X_jj(j*c),
        # the second-order Taylor term of N, a1's error
        rho2 = upper(r2 + kv * mism + 0.5 * kv * n2 * R * R + e_a1 * R)
        d1 = upper(rho2 / (R - h))                               # |nu_j' - j*a1| on the segment
        om = 1.0 - wj
        lead = -2.0 * np.real(np.conj(om) * 1j * a1)             # d|1 - nu_j|^2/dW at the centre
        dev = upper(np.abs(a1) * h + rho2)                       # |nu_j - w_j| on the segment
        err = upper(2.0 * (np.abs(om) * d1 + dev * (np.abs(a1) + d1)))
        mono = certainly_below(err, np.abs(lead))
        # |1 - nu_j|^2 - 1 at the ends from the linear model, its sign proven where it exceeds rho2
        ends = []
        for t in (-h, h):
            q = wj + 1j * a1 * t                                 # the linear model's eigenvalue
            ends.append(np.where(certainly_below(rho2, _circle_distance(q)), np.sign(_circle_gap(q)), 0.0))
    single = (n_touch == 1) & iso & mono & (ends[0] != 0) & (ends[1] != 0)
    count = np.where(n_touch == 0, 0, np.where(single, (ends[0] != ends[1]).astype(int), -1))
    branch = np.where(count == 1, j, -1)
    cluster = (count < 0) & ((n_touch > 1) | ~iso)
    return count, branch, np.where(count == 1, wj, np.nan), cluster


# ---------------------------------------------------------------- the roots near the poles of K
POLE_GROUP_RTOL = 1e-6        # poles of K closer than this times |p| are one group (a double rail pole)
POLE_STEPS = 12               # fixed-point (simplified Newton) steps of a pole root


def pole_groups(sysm: TrackSystem) -> list:
    """The poles of K gathered into groups of (numerically) coincident poles.

    Parameters
    ----------
    sysm : TrackSystem

    Returns
    -------
    list of np.ndarray of int
        Indices into ``sysm.poles``, one array per group.
    """
    p = sysm.poles
    left = list(range(p.size))
    groups = []
    while left:
        i = left.pop(0)
        near = [j for j in left if abs(p[j] - p[i]) <= POLE_GROUP_RTOL * max(abs(p[i]), 1.0)]
        for j in near:
            left.remove(j)
        groups.append(np.array([i] + near))
    return groups


def _pole_psi(sysm, Om, s, idx, mask, pbar):
    """Psi(s) = diag(pbar - p_a) + B^T G^-1 A of one pole group (P, r, r), with G and F.

    f(s) = det(e^(2*pi*s) I - M(s)) = det(G) det(diag(lam - p_a) + B^T G^-1 A) / prod(lam - p_a),
    G = (e^(2*pi*s) - 1) I + N_r(s) (N without the group's partial fractions),
    A = diag(kappa) F c_a, B = F w_a (K's residues R_a = c_a w_a^T).
    """
    model = sysm.model
    p, CV, WB = model._modal
    lam = Om * s
    g = 1.0 / (lam[:, None] - np.where(mask, 0.0, p)[None, :])
    g[:, mask] = 0.0
    Kr = sysm.D + model._partial_sum(g, lam.shape)
    if sysm.has_patch:
        F, _ = patch_filter(s[:, None], sysm.phi, sysm.pressure)
    else:
        F = np.ones((s.size, sysm.m), complex)
    Nr = sysm.kappa[:, None] * F[:, :, None] * Kr * F[:, None, :]
    G = np.expm1(TWO_PI * s)[:, None, None] * np.eye(sysm.m) + Nr
    Am = sysm.kappa[None, :, None] * F[:, :, None] * CV[None, :, idx]          # (P, m, r)
    Bm = F[:, :, None] * WB[idx, :].T[None, :, :]                             # (P, m, r)
    Psi = np.einsum("pir,pis->prs", Bm, _solve_rows(G, Am)) + np.diag(pbar - p[idx])
    return Psi


def _eigvals_rows(X):
    """Eigenvalues of a stack of matrices; NaN for the rows that are not finite (no exception)."""
    ok = np.isfinite(X).all(axis=(-2, -1))
    out = np.full(X.shape[:-1], np.nan + 0j)
    if ok.any():
        out[ok] = np.linalg.eigvals(X[ok])
    return out


def _solve_rows(G, A):
    """G^-1 A for a stack of matrices; NaN for the rows whose G is singular (no exception)."""
    try:
        return np.linalg.solve(G, A)
    except np.linalg.LinAlgError:
        out = np.full(np.broadcast_shapes(G.shape[:-2], A.shape[:-2]) + A.shape[-2:], np.nan + 0j)
        for i in range(out.shape[0]):
            try:
                out[i] = np.linalg.solve(G[i], A[i])
            except np.linalg.LinAlgError:
                pass
        return out


def _pole_disc(sysm, Om, base, c, rad, idx, mask, pbar):
    """Zeros of the pole group's cleared function in |s - (base + c)| < rad; -1: not proven."""
    _, CV, WB = sysm.model._modal
    r = idx.size
    s0 = base + c
    Psi0 = _pole_psi(sysm, Om, s0, idx, mask, pbar)
    finite = np.isfinite(Psi0).all(axis=(1, 2))     # a singular G: this disc is not proven
    Psi0 = np.where(finite[:, None, None], Psi0, np.eye(r))
    if r == 2:
        mu0, V0, U0 = eig_stack(Psi0)
    else:
        mu0, V0 = np.linalg.eig(Psi0)
        U0 = np.linalg.inv(V0)
    zj = -mu0 / Om[:, None]                                 # zeros of the frozen function (c units)
    rnd = rounding_bound(np.abs(base) + np.max(np.abs(zj), axis=1), 2)   # of s0 and of the zeros
    re_max = s0.real + rad
    z1 = (_lb_abs_expm1(TWO_PI * s0, rounding_bound(TWO_PI * np.abs(s0), 2))
          - upper(TWO_PI * np.exp(TWO_PI * re_max) * rad))                 # min |e^(2 pi s) - 1|
    Br0, Br1 = sysm.bounds(Om, s0.real - rad, s0.real + rad, s0.imag - rad, s0.imag + rad, exclude=mask)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        ginv = np.where(lower(z1 - Br0) > 0, upper(1.0 / lower(z1 - Br0)), np.inf)   # sup ||G^-1||
    gder = upper(TWO_PI * np.exp(TWO_PI * re_max) + Br1)                    # sup ||G'||
    if sysm.has_patch:
        smax = np.abs(s0.real) + rad
        F0 = np.max(patch_filter_bound(smax[:, None], sysm.phi, 0), axis=-1)
        F1 = np.max(patch_filter_bound(smax[:, None], sysm.phi, 1), axis=-1)
    else:
        F0, F1 = 1.0, 0.0
    m = sysm.m
    an = upper(np.linalg.norm(sysm.kappa[:, None] * CV[:, idx]), m * r + NORM_GROWTH)
    bn = upper(np.linalg.norm(WB[idx, :]), m * r + NORM_GROWTH)
    with np.errstate(invalid="ignore", over="ignore"):
        dpsi = upper(an * bn * (F0 * F0 * ginv * ginv * gder + 2 * F0 * F1 * ginv))   # sup ||Psi'||
        # Psi0 as computed against Psi(s0): G's entries and the solve's backward error (the
        # layer's model), and the frozen matrix of the computed eigen-decomposition of Psi0
        eG = rounding_bound(np.abs(np.expm1(TWO_PI * s0)) + Br0, sysm.poles.size + m * m + 8)
        e_psi = (upper(an * bn * F0 * F0 * (ginv * ginv * eG + rounding_bound(ginv, m + 4)))
                 + rounding_bound(np.max(np.abs(pbar - sysm.poles[idx])), 2)
                 + (_frozen_mismatch(Psi0, mu0, V0, U0) if r > 1 else 0.0))
    # on the circle: ||(Omega*(s - pbar/Omega) I + Psi0)^-1|| <= cond/(Omega*min_i |dist_i - rad|)
    dist = np.abs(zj - c[:, None])
    gap = lower(np.min(np.abs(dist - rad[:, None]), axis=1) - rnd)
    cond = _cond(V0, U0) if r > 1 else 1.0
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        q = np.where(gap > 0, upper(cond / (Om * gap)), np.inf) * (dpsi * rad + e_psi)
    inside = np.sum(dist < rad[:, None], axis=1)
    good = (np.isfinite(q) & certainly_below(q, _rouche_threshold(r)) & (rad > 0)
            & certainly_below(rad + rnd, np.abs(s0.real)) & np.isfinite(s0) & finite)
    return np.where(good, inside, -1)


def pole_roots(sysm: TrackSystem, Om: np.ndarray) -> tuple:
    """The roots near the poles of K, found and certified (vectorised over speeds).

    Near a group of poles p_a of K (the mechanical roots) the characteristic function is
    written with the group's common denominator removed,
    (prod_a (lam - p_a)) f(s) = det(G(s)) det(Omega*(s - pbar/Omega) I + Psi(s)), lam = Omega*s,
    so the r roots of the group are s = pbar/Omega - mu_j(Psi(s))/Omega for the eigenvalues
    mu_j of Psi: a simplified Newton iteration (derivative Omega; Psi varies by a factor
    kappa*||K||/|e^(2*pi*s) - 1| less) from the poles, s = p/Omega.  Each root is certified by
    the disc test of :func:`certify_discs` applied to the r x r function: Rouche against the
    frozen det(Omega*(s - pbar/Omega) I + Psi(s0)), whose zeros are known, with
    ||Psi(s) - Psi(s0)|| <= sup||Psi'||*radius from bounds of ||G^-1||, ||G'|| and of the
    other poles' partial fractions (:meth:`TrackSystem.bounds` with the group excluded), and
    det G != 0 on the disc; the disc lies clear of the imaginary axis, so the sign is proven.

    Parameters
    ----------
    sysm : TrackSystem
        The system (its K in partial fractions).
    Om : np.ndarray (P,)
        Rotation speeds [rad/s].

    Returns
    -------
    roots : np.ndarray complex (P, npoles)
        One root per pole of K [1/rad], ordered as ``sysm.poles`` (NaN without partial fractions).
    certified : np.ndarray bool (P, npoles)
        Root proven alone in a disc clear of the imaginary axis.
    radius : np.ndarray (P, npoles)
        Disc radii [1/rad].
    cluster : np.ndarray bool (P, npoles)
        Roots certified only together with the others of their group of coincident poles
        (one disc holding all of them), never merged into one.
    """
    Om = np.asarray(Om, dtype=float)
    P, npol = Om.size, sysm.poles.size
    roots = np.full((P, npol), np.nan + 0j)
    cert = np.zeros((P, npol), bool)
    radius = np.full((P, npol), np.nan)
    clus = np.zeros((P, npol), bool)
    if not sysm.modal_ok or npol == 0 or P == 0:
        return roots, cert, radius, clus
    p = sysm.poles
    groups = pole_groups(sysm)
    # a real K (real A, B, C, D; real kappa and patch filters): f(conj s) = conj f(s), so the
    # roots near a group of poles in the lower half plane are the conjugates of those near
    # the conjugate group, certificates and all; those groups are filled in at the end
    upper = [g for g in groups if np.mean(p[g].imag) >= 0]
    mirror = []
    for g in groups:
        if np.mean(p[g].imag) >= 0:
            continue
        twin = next((u for u in upper if u.size == g.size and np.allclose(
            np.sort_complex(np.conj(p[u])), np.sort_complex(p[g]), rtol=1e-12, atol=0)), None)
        if twin is None:
            upper.append(g)
        else:
            mirror.append((g, twin))
    for idx in upper:
        r = idx.size
        mask = np.zeros(npol, bool)
        mask[idx] = True
        pbar = complex(np.mean(p[idx]))
        base = pbar / Om                                    # (P,)
        mu = _eigvals_rows(_pole_psi(sysm, Om, base, idx, mask, pbar))
        dlt = -mu / Om[:, None]                             # s - pbar/Omega per root of the group
        ok = np.isfinite(dlt).all(axis=1)
        for _ in range(POLE_STEPS):
            new = np.empty_like(dlt)
            for j in range(r):
                w = _eigvals_rows(_pole_psi(sysm, Om, base + dlt[:, j], idx, mask, pbar))
                jj = np.argmin(np.abs(-w / Om[:, None] - dlt[:, j:j + 1]), axis=1)
                new[:, j] = -w[np.arange(P), jj] / Om
            step = np.abs(new - dlt)
            dlt = new
            if np.all(step <= 1e-15 * (np.abs(dlt) + np.abs(base)[:, None]) + 1e-300):
                break
        # certificates: disc about each root, Rouche on the r x r function; a cluster disc
        # (all r zeros in one) where the roots of the group cannot be told apart
        opol = (np.min(np.abs(p[~mask][None, :] / Om[:, None] - (base[:, None] + dlt.mean(axis=1)[:, None])),
                       axis=1) if (~mask).any() else np.full(P, np.inf))
        sep = np.full((P, r), np.inf)
        for j in range(r):
            for i in range(r):
                if i != j:
                    sep[:, j] = np.minimum(sep[:, j], np.abs(dlt[:, i] - dlt[:, j]))
        for j in range(r):
            s0 = base + dlt[:, j]
            rad = np.minimum.reduce([0.5 * np.abs(s0.real), 0.4 * sep[:, j], 0.25 * opol,
                                     np.full(P, DISC_MAX)])
            good = ok & (_pole_disc(sysm, Om, base, dlt[:, j], rad, idx, mask, pbar) == 1)
            roots[:, idx[j]] = s0
            cert[:, idx[j]] = good
            radius[:, idx[j]] = rad
        if r > 1:
            rows = np.flatnonzero(ok & ~cert[:, idx].all(axis=1))
            if rows.size:
                c = dlt[rows].mean(axis=1)
                spread = np.max(np.abs(dlt[rows] - c[:, None]), axis=1)
                for fac in (3.0, 30.0):
                    rad = np.minimum.reduce([np.maximum(fac * spread, 1e-12 * np.abs(base[rows] + c)),
                                             0.5 * np.abs((base[rows] + c).real), 0.25 * opol[rows],
                                             np.full(rows.size, DISC_MAX)])
                    good = ((_pole_disc(sysm, Om[rows], base[rows], c, rad, idx, mask, pbar) == r)
                            & (rad > spread))
                    for j in range(r):
                        cert[rows[good], idx[j]] = True
                        clus[rows[good], idx[j]] = True
                        radius[rows[good], idx[j]] = rad[good]
                    rows = rows[~good]
                    if rows.size == 0:
                        break
    for g, twin in mirror:
        for i in g:
            j = twin[np.argmin(np.abs(p[twin] - np.conj(p[i])))]
            roots[:, i] = np.conj(roots[:, j])
            cert[:, i], radius[:, i], clus[:, i] = cert[:, j], radius[:, j], clus[:, j]
    return roots, cert, radius, clus


# ---------------------------------------------------------------- the general engine's form
def delay_problem(model, speed: float, rho: ArrayLike | None = None):
    """The characteristic function as a :class:`~stability.delay.DelayProblem` (point contact).

    X = [x, u]: (Omega*s*I - A) x - B*E(s) u = 0, (I - (I - diag(kappa) D) E(s)) u + diag(kappa) C x
    = 0 with E = diag(e^(-2*pi*rho_i*s)); its determinant is det(Omega*s*I - A) *
    det(I - M(s) E(s)), so its zeros are the wear loop's plus the poles p/Omega of K's
    realisation (all in the left half plane for a stable K).

    Parameters
    ----------
    model : TracksModel
        The model (its patches must be point contacts).
    speed : float
        Forward speed [km/h].
    rho : array_like, optional
        Radius ratios r_i/r_1 (default the model's).

    Returns
    -------
    DelayProblem
        Delays 0 and 2*pi*rho_i [rad].

    Raises
    ------
    ParameterError
        A model with a contact patch (the general engine takes polynomial matrices only).
    """
    from .delay import DelayProblem
    if np.any(np.asarray(model.patch_length) > 0):
        raise ParameterError("patch_length: the general engine takes point contacts only "
                             "(unequal radii or a fallback count with a contact patch)")
    A, B, C, D = model.state_space()
    m, n = model.m, A.shape[0]
    rho = np.asarray(model.rho if rho is None else rho, dtype=float)
    Om = float(model.Omega(speed))
    kap = np.asarray(model.kappa, dtype=float)
    size = n + m
    mats = {}
    c0 = np.zeros((size, size, 2))
    c0[:n, :n, 0] = -A
    c0[:n, :n, 1] = Om * np.eye(n)
    c0[n:, :n, 0] = kap[:, None] * C
    c0[n:, n:, 0] = np.eye(m)
    mats[0.0] = c0
    for j in range(m):
        tau = TWO_PI * float(rho[j])
        cj = mats.setdefault(tau, np.zeros((size, size, 2)))
        cj[:n, n + j, 0] += -B[:, j]
        cj[n:, n + j, 0] += -(np.eye(m)[:, j] - kap * D[:, j])
    delays = list(mats)
    coefs = np.array([mats[t] for t in delays])
    return DelayProblem(coefs.astype(complex), np.array(delays))


def _notch_roots(sysm, kk, N0, nu0, delta, nu, vec, conv) -> np.ndarray:
    """The exact neutral roots s = j*k at a patch notch (as :data:`stability.patch.PATCH_NOTCH`)
    and on an idle track (:func:`stability.characteristic.idle_tracks`, at every k).

    Where track i's patch filter vanishes at j*k (phi_i*k = n*pi, |F_i(j*k)| below
    PATCH_NOTCH), row and column i of N(j*k) vanish, so M(j*k) e_i = e_i and s = j*k is a root
    at every speed, on the imaginary axis (:theory:`patch`): one per notched track.  They are
    the branches whose first-order eigenvalue nu(j*k) is smallest; their root is set to j*k
    exactly, their mode to e_i (``delta``, ``nu``, ``vec``, ``conv`` (P, m) changed in place).

    Returns
    -------
    np.ndarray bool (P, m)
        The neutral roots.
    """
    P, m = delta.shape
    neutral = np.zeros((P, m), bool)
    idle = np.broadcast_to(sysm.idle[None, :], (P, m))
    if not sysm.has_patch and not idle.any():
        return neutral
    F, _ = patch_filter(1j * kk[:, None], sysm.phi[None, :], sysm.pressure)      # (P, m)
    notch = ((np.abs(F) < PATCH_NOTCH) & (kk[:, None] > 0)) | idle
    nn = notch.sum(axis=1)
    if not nn.any():
        return neutral
    rank = np.argsort(np.argsort(np.abs(nu0), axis=1, kind="stable"), axis=1)
    neutral = rank < nn[:, None]
    delta[neutral] = 0.0
    nu[neutral] = 0.0
    conv[neutral] = True
    for p in np.flatnonzero(nn):
        for j, i in zip(np.flatnonzero(neutral[p]), np.flatnonzero(notch[p])):
            # e_i is N's null vector where column i vanishes (a notch, K's column 0); else
            # (kappa_i = 0: row i only) Newton's
            if not idle[p, i] or not np.any(N0[p][:, i]) or not np.all(np.isfinite(vec[p, j])):
                vec[p, j] = np.eye(m)[i]
    return neutral


def first_order_nu(sysm: TrackSystem, Om: np.ndarray, k: np.ndarray) -> np.ndarray:
    """Eigenvalues of N(j*k), (P, m): the branches' first-order starts.

    Parameters
    ----------
    sysm : TrackSystem
    Om : np.ndarray
        Rotation speeds [rad/s].
    k : np.ndarray
        Strips.

    Returns
    -------
    np.ndarray complex (P, m)
    """
    return eigvals_stack(sysm.N(1j * k.astype(float), Om))


def matrix_roots(sysm: TrackSystem, speed: ArrayLike, kmax: int = 15, count: bool = True,
                 poles: bool = True) -> RootSet:
    """Every root of the wear loop of several tracks with equal radii, certified and counted.

    The matrix structure of :func:`stability.roots.find_roots` (m >= 2 tracks, equal radii):
    the m chain roots of every strip by Newton per eigen-branch, the roots near the poles of
    K (:func:`pole_roots`), each certified by Rouche's theorem, the strip counts proven
    against g0 (the module docstring).

    Parameters
    ----------
    sysm : TrackSystem
        The model's system (equal radii).
    speed : array_like
        Speeds [km/h] (1-D).
    kmax : int
        Highest strip (spot number), 1..KMAX_LIMIT (checked by the caller).
    count : bool
        Prove the strip counts (Rouche against g0).
    poles : bool
        Also find and certify the roots near the poles of K; they enter the strip counts'
        comparison (found == counted) where they lie in a rectangle.

    Returns
    -------
    RootSet
        The one result type (:mod:`stability.rootset`), branch axis m.
    """
    V = np.atleast_1d(np.asarray(speed, dtype=float))
    m = sysm.m
    nk = int(kmax) + 1
    Om = np.repeat(V * KMH / sysm.r, nk)
    kk = np.tile(np.arange(nk, dtype=float), V.size)
    N0 = sysm.N(1j * kk, Om)                                          # (P, m, m), once
    eig0 = eig_stack(N0)
    nu0 = eig0[0]                                                     # first-order starts (P, m)
    cache: dict = {}
    delta, nu, vec, conv = branch_roots(sysm, Om[:, None], kk[:, None], nu0, cache=cache)
    neutral = _notch_roots(sysm, kk, N0, nu0, delta, nu, vec, conv)
    # strip 0 of a real system: a root whose imaginary part is rounding is real (N(sigma) real)
    z0 = (kk == 0)[:, None] & conv & (np.abs(delta.imag) <= REAL_RTOL * np.abs(delta))
    delta[z0] = delta[z0].real
    # two branches on one point (a double root, or one root found twice): only the cluster
    # disc below can certify them, and only if it proves two zeros inside
    radius, cert, cluster = _certify_roots(sysm, Om, kk, delta, conv & ~neutral, cache)
    cert |= neutral                   # exact roots on the axis: their sign (0) is known
    radius[neutral] = 0.0
    P = Om.size
    prs = pcert = prad = pclus = None
    if poles:
        Ov = V * KMH / sysm.r
        prs, pcert, prad, pclus = pole_roots(sysm, Ov)                           # (nV, npoles)
    if not sysm.has_patch and (conv & ~cert).any():
        known = [1j * kk[:, None] + np.where(conv, delta, np.nan)]
        if poles:
            known.append(np.repeat(prs, nk, axis=0))
        _general_discs(sysm, V, nk, kk, delta, conv, cert, radius, np.concatenate(known, axis=1))
    if count:
        counts, sL, sR = strip_counts(sysm, Om, kk, pre=(N0, *eig0))
        if not sysm.has_patch and (counts < 0).any():
            known = [1j * kk[:, None] + np.where(conv, delta, np.nan)]
            if poles:
                known.append(np.repeat(prs, nk, axis=0))
            _general_counts(sysm, V, Om, kk, nk, np.concatenate(known, axis=1), counts, sL, sR)
    else:
        counts, sL, sR = np.full(P, -1), np.full(P, -np.inf), np.full(P, np.inf)
    found = _found_in_strips(kk, nk, delta, conv, prs, sL, sR)
    if count and poles and not sysm.has_patch:
        _general_strips(sysm, V, nk, kk, delta, nu, vec, conv, cert, radius, cluster, prs, pcert, prad,
                        counts, found, sL, sR)
    roots = 1j * kk[:, None] + delta
    re = roots.real
    upper = (roots.imag > 0) & (re > 0)
    rhp_upper = np.sum(upper, axis=1)
    real_pos = (np.abs(roots.imag) == 0) & (re > 0)
    rhp_pole = np.zeros(V.size, int)
    if poles:                 # unstable roots near the poles of K (undamped or light modes)
        pu = np.nan_to_num(prs.real, nan=-np.inf) > 0
        rhp_pole = np.sum(pu & (prs.imag > 0) & (prs.imag < nk - 0.5), axis=1)
        pole_real = np.sum(pu & (prs.imag == 0), axis=1)
    # a real system: a root of strip 0 with Im s != 0 has its conjugate in the same strip
    failures: dict = {}
    bad_row = ~conv.all(axis=1) | ~cert.all(axis=1)
    if count:
        bad_row |= (counts < 0) | (counts != found)
    if poles:
        # the region is |Im s| < kmax + 1/2: a root near a pole beyond it is not this map's
        # (it helped place the discs above; it is neither listed nor needs a certificate)
        outside = np.isfinite(prs) & (np.abs(prs.imag) >= nk - 0.5)
        prs = np.where(outside, np.nan + 0j, prs)
        for i in np.flatnonzero(~(pcert | ~np.isfinite(prs)).all(axis=1)):
            n = np.flatnonzero(~pcert[i] & np.isfinite(prs[i]))
            failures.setdefault(int(i), []).append(Failure(
                Reason.UNCERTIFIED, f"the root near the pole {sysm.poles[n[0]]:.6g} rad/s of K could "
                "not be certified"))
        if not sysm.modal_ok:
            for i in range(V.size):
                failures.setdefault(int(i), []).append(Failure(
                    Reason.NO_BOUND, "the roots near the poles of K: K has no partial fractions"))
    for p in np.flatnonzero(bad_row):
        kp = int(kk[p])
        reasons = []
        if not conv[p].all():
            reasons.append(Failure(Reason.NEWTON, f"k = {kp}: Newton lost a branch", kp))
        if not cert[p].all():
            reasons.append(Failure(Reason.UNCERTIFIED, f"k = {kp}: a root's sign could not be certified", kp))
        if count and counts[p] < 0:
            reasons.append(Failure(Reason.COUNT_UNPROVEN, f"k = {kp}: the strip count is not proven "
                                   "(Rouche against g0)", kp))
        elif count and counts[p] != found[p]:
            reasons.append(Failure(Reason.COUNT_MISMATCH, f"k = {kp}: strip count {counts[p]} != "
                                   f"{found[p]} roots found", kp))
        failures.setdefault(int(p // nk), []).extend(reasons)
    sh = (V.size, nk)
    with np.errstate(invalid="ignore", divide="ignore"):
        e1 = np.expm1(TWO_PI * delta)                    # e^(2 pi s) - 1 (e^(2 pi j k) = 1)
        resid = np.abs(e1 + nu) / (np.abs(e1) + np.abs(nu))
    resid[neutral] = 0.0
    if poles:
        keep = sysm.poles.imag >= 0                      # the others are their conjugates' mirrors
        mech, mcert, mrad = prs[:, keep], pcert[:, keep], np.where(pcert, prad, np.nan)[:, keep]
        mmodes = pole_modes(sysm, mech, V * KMH / sysm.r)
        upper_pole = rhp_pole
        real_pole = pole_real
    else:
        mech = np.full((V.size, 0), np.nan + 0j)
        mcert = np.zeros((V.size, 0), bool)
        mrad = np.full((V.size, 0), np.nan)
        mmodes = np.full((V.size, 0, m), np.nan + 0j)
        upper_pole = real_pole = 0
    ok_counts = (counts.reshape(sh) >= 0).all(axis=1) if count else np.zeros(V.size, bool)
    cnt = counts.reshape(sh)
    fnd = found.reshape(sh)
    region = np.where(ok_counts, cnt[:, 0] + 2 * cnt[:, 1:].sum(axis=1), -1)
    upper_all = rhp_upper.reshape(sh).sum(axis=1) + upper_pole
    real_all = real_pos.reshape(sh + (m,)).sum(axis=(1, 2)) + real_pole
    failed = np.zeros(V.size, bool)
    failed[list(failures)] = True
    sl = sL.reshape(sh)
    sr = sR.reshape(sh)
    return RootSet(
        speeds=V, k=np.arange(nk), tracks=m, branch_roots=roots.reshape(sh + (m,)),
        branch_certified=cert.reshape(sh + (m,)),
        branch_radius=np.where(cert, radius, 0.0).reshape(sh + (m,)),
        branch_residual=resid.reshape(sh + (m,)), branch_dps=np.full(sh + (m,), 16),
        branch_neutral=neutral.reshape(sh + (m,)), branch_cluster=cluster.reshape(sh + (m,)),
        branch_modes=vec.reshape(sh + (m, m)), mechanical=mech, mechanical_certified=mcert,
        mechanical_radius=mrad, mechanical_residual=np.where(np.isfinite(mech), 0.0, np.nan),
        mechanical_modes=mmodes, structural_zero=False, rhp_upper=upper_all, rhp_real=real_all,
        rhp_total=2 * upper_all + real_all, region_count=region,
        roots_found=fnd[:, 0] + 2 * fnd[:, 1:].sum(axis=1), strip_counts=cnt if count else np.full(sh, -1),
        strip_found=fnd if count else np.full(sh, -1),
        failed=failed,
        failures={(int(i),): v for i, v in failures.items()},
        sigma_min=float(np.nanmax(sl)) if np.isfinite(sl).any() else -np.inf,
        sigma_max=np.nanmax(np.where(np.isfinite(sr), sr, np.nan), axis=1) if np.isfinite(sr).any()
        else np.full(V.size, np.inf),
        sigma_bound=np.nanmax(np.where(np.isfinite(sr), sr, np.nan), axis=1) if np.isfinite(sr).any()
        else np.full(V.size, np.inf),
        kmax=int(kmax), method="numpy", dps=16,
        cwear_tracks=np.broadcast_to(np.asarray(sysm.model.cwear, float), (V.size, m)).copy(),
        model_kind=sysm.model.kind, contour_points=np.zeros(V.size, int),
        row_count_method=np.full(V.size, "strips" if count else "none", dtype=object),
        count_method="strips", rho=np.ones(m))


def pole_modes(sysm: TrackSystem, s: np.ndarray, Omega: np.ndarray) -> np.ndarray:
    """The modes of roots near the poles of K, (nV, n, m) (:meth:`TrackSystem.null_modes`).

    Parameters
    ----------
    sysm : TrackSystem
    s : np.ndarray complex (nV, n)
        The roots [1/rad].
    Omega : np.ndarray (nV,)
        Rotation speeds [rad/s].

    Returns
    -------
    np.ndarray complex (nV, n, m)
    """
    return sysm.null_modes(s, Omega)


def pole_mode(sysm: TrackSystem, s: complex, Omega: float) -> np.ndarray:
    """The mode v of one root near a pole of K (see :func:`pole_modes`).

    Parameters
    ----------
    sysm : TrackSystem
    s : complex
        The root [1/rad].
    Omega : float
        Rotation speed [rad/s].

    Returns
    -------
    np.ndarray complex (m,)
    """
    return pole_modes(sysm, np.array([[complex(s)]]), np.array([float(Omega)]))[0, 0]
