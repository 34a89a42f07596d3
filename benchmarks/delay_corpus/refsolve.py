"""Independent reference machinery for the delay-system corpus (not the engine under test).

f(s) = det(sum_i A_i(s) e^(-tau_i s)) is built here from the problem's JSON data only:

* ``f_np``: vectorised double-precision evaluation (numpy), used for the argument-principle
  count on a rectangle boundary (adaptive sampling until every phase step is < ``MAX_DPHI``).
* ``f_mp``: mpmath evaluation at ``DPS`` digits (``mpmath.det`` of the matrix built here),
  used to polish every reference root with ``mpmath.findroot`` and to count zeros in small
  discs where double precision cannot (clusters, near-double roots).
* ``solve``: seeds (QPmR roots, a grid, caller-given points) -> mpmath polish -> dedupe ->
  recursive bisection of the region, comparing the argument-principle count of each
  sub-rectangle with the roots found in it, seeding again where one is short.

The corpus generator (make_corpus.py) uses closed forms wherever they exist and this solver
for the published problems without one.
"""
from __future__ import annotations

import math
import warnings

import mpmath
import numpy as np

DPS = 40                 # working digits for reference roots
MAX_DPHI = 0.4           # largest accepted phase step [rad] between boundary samples
MAX_REFINE = 40          # boundary refinement passes
ACCEPT = 1e-15           # relative residual for an accepted root (see polish)
DEDUPE = 1e-12           # two polished roots closer than this (relative) are one root


class Problem:
    """f(s) from the JSON fields ``delays`` and ``matrices`` (ascending coefficients)."""

    def __init__(self, delays, matrices, deflate=()):
        self.delays = [float(t) for t in delays]
        self.mats = matrices
        self.n = len(matrices[0])
        self.deflate = [complex(z) for z in deflate]   # known roots divided out of f

    # ---------------------------------------------------------------- numpy
    def matrix_np(self, s):
        s = np.asarray(s, complex)
        M = np.zeros(s.shape + (self.n, self.n), complex)
        for tau, A in zip(self.delays, self.mats):
            e = np.exp(-tau * s)
            for r in range(self.n):
                for c in range(self.n):
                    co = A[r][c]
                    if not any(co):
                        continue
                    p = np.zeros_like(s)
                    for a in reversed(co):
                        p = p * s + a
                    M[..., r, c] += p * e
        return M

    def f_np(self, s):
        M = self.matrix_np(s)
        v = M[..., 0, 0] if self.n == 1 else np.linalg.det(M)
        for z in self.deflate:
            v = v / (np.asarray(s) - z)
        return v

    # --------------------------------------------------------------- mpmath
    def matrix_mp(self, s):
        s = mpmath.mpc(s)
        M = mpmath.matrix(self.n, self.n)
        for tau, A in zip(self.delays, self.mats):
            e = mpmath.exp(-mpmath.mpf(tau) * s)
            for r in range(self.n):
                for c in range(self.n):
                    co = A[r][c]
                    if not any(co):
                        continue
                    p = mpmath.mpc(0)
                    for a in reversed(co):
                        p = p * s + mpmath.mpf(a)
                    M[r, c] += p * e
        return M

    def f_mp(self, s):
        M = self.matrix_mp(s)
        v = M[0, 0] if self.n == 1 else mpmath.det(M)
        for z in self.deflate:
            v = v / (mpmath.mpc(s) - mpmath.mpc(z))
        return v


# -------------------------------------------------------------------- counting
def _winding(f, pts):
    """Winding number of f along the closed polyline pts (adaptive refinement)."""
    pts = np.asarray(pts, complex)
    vals = f(pts)
    for _ in range(MAX_REFINE):
        nxt = np.roll(vals, -1)
        dphi = np.angle(nxt / vals)
        bad = np.abs(dphi) > MAX_DPHI
        if not bad.any():
            break
        idx = np.nonzero(bad)[0]
        mids = 0.5 * (pts[idx] + np.roll(pts, -1)[idx])
        pts = np.insert(pts, idx + 1, mids)
        vals = np.insert(vals, idx + 1, f(mids))
    else:
        raise RuntimeError("boundary refinement did not converge (zero on the boundary?)")
    if not np.all(np.isfinite(vals)) or np.any(vals == 0):
        raise RuntimeError("f vanishes or overflows on the boundary")
    w = np.sum(np.angle(np.roll(vals, -1) / vals)) / (2 * math.pi)
    k = int(round(w))
    if abs(w - k) > 1e-6:
        raise RuntimeError(f"non-integral winding {w}")
    return k


def rect_boundary(rect, h=0.02):
    a, b, c, d = rect
    nx = max(8, int((b - a) / h))
    ny = max(8, int((d - c) / h))
    bottom = a + (b - a) * np.arange(nx) / nx + 1j * c
    right = b + 1j * (c + (d - c) * np.arange(ny) / ny)
    top = b - (b - a) * np.arange(nx) / nx + 1j * d
    left = a + 1j * (d - (d - c) * np.arange(ny) / ny)
    return np.concatenate([bottom, right, top, left])


def count_rect(prob, rect, h=0.02):
    """Zeros of f in rect (argument principle, double precision, adaptive)."""
    with np.errstate(all="ignore"):
        return _winding(prob.f_np, rect_boundary(rect, h))


def count_disc_mp(prob, center, radius, n0=256):
    """Zeros of f in a small disc, argument principle with mpmath evaluation."""
    with mpmath.workdps(DPS):
        c = mpmath.mpc(center)
        th = [2 * mpmath.pi * k / n0 for k in range(n0)]
        vals = [prob.f_mp(c + radius * mpmath.expjpi(2 * k / mpmath.mpf(n0))) for k in range(n0)]
        del th
        tot = mpmath.mpf(0)
        for k in range(n0):
            d = mpmath.arg(vals[(k + 1) % n0] / vals[k])
            if abs(d) > 1.0:
                return count_disc_mp(prob, center, radius, 2 * n0)
            tot += d
        w = float(tot / (2 * mpmath.pi))
    k = int(round(w))
    if abs(w - k) > 1e-6:
        raise RuntimeError(f"non-integral disc winding {w}")
    return k


# -------------------------------------------------------------------- polishing
def polish(prob, z0):
    """mpmath secant from z0; the root (complex) or None if it does not converge.

    Accepted when |f(r)| < ACCEPT * |f(r + 1e-6 (1 + |r|))| (a relative residual test that
    does not depend on the size of det M).
    """
    with mpmath.workdps(DPS):
        z0 = mpmath.mpc(z0)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                r = mpmath.findroot(prob.f_mp, (z0, z0 + 1e-7 * (1 + abs(z0))),
                                    solver="secant", maxsteps=80, verify=False)
            near = abs(prob.f_mp(r + mpmath.mpf(1e-6) * (1 + abs(r))))
            if not abs(prob.f_mp(r)) < ACCEPT * near:
                return None
        except (ValueError, ZeroDivisionError):
            return None
        return complex(r)


def inside(z, rect):
    a, b, c, d = rect
    return a < z.real < b and c < z.imag < d


def dedupe(roots, rel=DEDUPE):
    out = []
    for z in roots:
        if all(abs(z - w) > rel * (1 + abs(w)) for w in out):
            out.append(z)
    return out


def qpmr_seeds(prob, rect):
    """QPmR roots on a slightly enlarged rectangle, as seeds only (scalar problems)."""
    import logging

    import qpmr
    logging.getLogger("qpmr").setLevel(logging.ERROR)
    co, de = expand_scalar(prob)
    if co is None:
        return []
    a, b, c, d = rect
    m = 0.05 * max(b - a, 1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            z, _ = qpmr.qpmr(co, de, region=[a - m, b + m, c - m, d + m])
        except Exception:        # noqa: BLE001 -- seeds only
            return []
    return [] if z is None else list(np.asarray(z, complex))


def expand_scalar(prob, max_n=4, max_terms=4000):
    """det as a quasi-polynomial (coef rows, delays) by permutation expansion, or (None, None)."""
    import itertools
    n = prob.n
    if n > max_n:
        return None, None
    # entry (r, c) as dict delay -> ascending coefficient array
    ent = [[{} for _ in range(n)] for _ in range(n)]
    for tau, A in zip(prob.delays, prob.mats):
        for r in range(n):
            for c in range(n):
                co = np.asarray(A[r][c], float)
                if co.size and np.any(co):
                    key = round(tau, 12)
                    ent[r][c][key] = ent[r][c].get(key, np.zeros(1))
                    ent[r][c][key] = np.polynomial.polynomial.polyadd(ent[r][c][key], co)
    total = {}
    for perm in itertools.permutations(range(n)):
        sign = _perm_sign(perm)
        term = {0.0: np.array([float(sign)])}
        for r in range(n):
            e = ent[r][perm[r]]
            if not e:
                term = {}
                break
            new = {}
            for t1, p1 in term.items():
                for t2, p2 in e.items():
                    key = round(t1 + t2, 12)
                    new[key] = np.polynomial.polynomial.polyadd(new.get(key, np.zeros(1)),
                                                                np.polynomial.polynomial.polymul(p1, p2))
            term = new
            if len(term) > max_terms:
                return None, None
        for t, p in term.items():
            total[t] = np.polynomial.polynomial.polyadd(total.get(t, np.zeros(1)), p)
    delays = sorted(total)
    deg = max(len(total[t]) for t in delays)
    rows = np.zeros((len(delays), deg))
    for i, t in enumerate(delays):
        rows[i, :len(total[t])] = total[t]
    return rows, np.array(delays)


def _perm_sign(p):
    p = list(p)
    s = 1
    for i in range(len(p)):
        while p[i] != i:
            j = p[i]
            p[i], p[j] = p[j], p[i]
            s = -s
    return s


def mesh_seeds(prob, rect, h=0.02, chunk=20000):
    """Local minima of |f| on a mesh of spacing ~h over rect (numpy), as seeds."""
    a, b, c, d = rect
    nx = max(8, int((b - a) / h))
    ny = max(8, int((d - c) / h))
    x = np.linspace(a, b, nx)
    y = np.linspace(c, d, ny)
    Z = (x[:, None] + 1j * y[None, :]).ravel()
    V = np.empty(Z.size)
    step = max(1, chunk // max(1, prob.n ** 2 // 4))
    with np.errstate(all="ignore"):
        for i in range(0, Z.size, step):
            V[i:i + step] = np.abs(prob.f_np(Z[i:i + step]))
    V = V.reshape(nx, ny)
    core = V[1:-1, 1:-1]
    m = np.ones_like(core, bool)
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            if di or dj:
                m &= core <= V[1 + di:nx - 1 + di, 1 + dj:ny - 1 + dj]
    i, j = np.nonzero(m)
    return list(x[i + 1] + 1j * y[j + 1])


def solve(prob, rect, seeds=(), use_qpmr=True, grid=(4, 4), min_size=1e-5, h=0.02, mesh=None):
    """All zeros of f in rect, simple ones assumed (the count must equal the roots found).

    Returns (roots, count). Raises RuntimeError where the search falls short.
    """
    cand = list(seeds)
    if use_qpmr:
        cand += qpmr_seeds(prob, rect)
    if mesh:
        cand += mesh_seeds(prob, rect, mesh)
    found = []
    for z in cand:
        r = polish(prob, z)
        if r is not None and np.isfinite(r):
            found.append(r)
    found = dedupe([z for z in found if inside(z, rect)])
    total = count_rect(prob, rect, h)
    if total == len(found):
        return found, total

    def rec(rt, depth):
        k = count_rect(prob, rt, h=min(h, (rt[1] - rt[0]) / 16, (rt[3] - rt[2]) / 16))
        have = [z for z in found if inside(z, rt)]
        if k == len(have):
            return
        if k < len(have):
            raise RuntimeError(f"count {k} < found {len(have)} in {rt}")
        a, b, c, d = rt
        gx, gy = grid
        new = []
        for i in range(gx):
            for j in range(gy):
                z0 = complex(a + (b - a) * (i + 0.5) / gx, c + (d - c) * (j + 0.5) / gy)
                r = polish(prob, z0)
                if r is not None and inside(r, rt):
                    new.append(r)
        for r in dedupe(new):
            if all(abs(r - w) > DEDUPE * (1 + abs(w)) for w in found):
                found.append(r)
        have = [z for z in found if inside(z, rt)]
        if k == len(have):
            return
        if max(b - a, d - c) < min_size or depth > 40:
            raise RuntimeError(f"cannot resolve {k} zeros in {rt} (found {len(have)})")
        if b - a >= d - c:
            m = _split(0.5 * (a + b), [z.real for z in have], b - a)
            rec((a, m, c, d), depth + 1)
            rec((m, b, c, d), depth + 1)
        else:
            m = _split(0.5 * (c + d), [z.imag for z in have], d - c)
            rec((a, b, c, m), depth + 1)
            rec((a, b, m, d), depth + 1)

    rec(tuple(rect), 0)
    found = dedupe([z for z in found if inside(z, rect)])
    if len(found) != total:
        raise RuntimeError(f"found {len(found)} != count {total}")
    return found, total


def _split(m, coords, width):
    """Move a split line away from known roots."""
    for _ in range(20):
        if all(abs(m - x) > 1e-3 * width for x in coords):
            return m
        m += 0.0137 * width
    return m
