"""The certificate layer (stability.certificate) on closed forms and independent references.

* Rouche's disc test on a polynomial with known roots and on s - a*e^(-s), whose roots
  are the branches of Lambert's W (scipy.special.lambertw): discs around the roots are
  proven, discs holding two zeros or none never are;
* the argument-principle counter on known counts, with a row axis (one function per
  row) and with the mpmath fallback where double precision cannot decide;
* the batched-LU determinant against numpy.linalg.det of matrices built here, its
  derivative against a finite difference and its rounding bound against mpmath;
* the mpmath polish and Krawczyk proof against mpmath.lambertw.
"""
from __future__ import annotations

import mpmath
import numpy as np
import pytest
from scipy.special import lambertw

from stability.certificate import Resolver, Values, count_contours, krawczyk, polish, rouche_disc
from stability.certificate.argument import disc_params, rectangle_params
from stability.certificate.determinant import DeterminantFunction, Evaluator, evaluate, rouche_data
from stability.certificate.rounding import RESOLVE
from stability.delay import DelayProblem


def _rouche(problem, s0, rho):
    s0 = np.atleast_1d(np.asarray(s0, complex))
    rho = np.broadcast_to(np.asarray(rho, float), s0.shape)
    return rouche_disc(*rouche_data(problem, s0, rho), rho)


def test_rouche_linear_closed_form():
    """f = a*(s - r) is its own linear Taylor polynomial: one zero iff |s0 - r| < rho."""
    a, r = 2.0 - 1.0j, 0.3 + 0.7j
    s0 = r + np.array([0.0, 0.05, 0.099, 0.101, 0.3])
    ok = rouche_disc(a * (s0 - r), np.full(s0.shape, a), 0.0, 0.0, 0.0, 0.1)
    assert ok.tolist() == [True, True, True, False, False]
    # a positive f'' bound makes the test stricter, never looser
    assert not rouche_disc(a * 0.09, a, 0.0, 0.0, 2 * abs(a) * 0.02 / 0.1 ** 2, 0.1)


def test_rouche_polynomial_known_roots():
    roots = np.array([-1.0, -0.5 + 2j, -0.5 - 2j, 0.25, 3.0 + 0.1j])
    c = np.polynomial.polynomial.polyfromroots(roots)
    p = DelayProblem.from_quasipolynomial([c], [0.0])
    # each root alone in a disc of 0.1: proven, also from a start 1e-3 off
    assert _rouche(p, roots, 0.1).all()
    assert _rouche(p, roots + 1e-3 * (1 + 1j), 0.1).all()
    # no zero inside (the centre 0.3 away from every root, radius 0.1): never proven
    assert not _rouche(p, roots + 0.3, 0.1).any()
    # two zeros inside (-1 and 0.25, centre between them, radius 0.7): never proven
    assert not _rouche(p, [-0.375], 0.7).any()


@pytest.mark.parametrize("a", [0.5, -2.0, 3.0 + 1.0j])
def test_rouche_lambert(a):
    """s - a*e^(-s) = 0  <=>  s*e^s = a  <=>  s = W_k(a)."""
    p = DelayProblem.from_quasipolynomial([[0.0, 1.0], [-a, 0.0]], [0.0, 1.0])
    ks = np.arange(-4, 5)
    w = np.array([complex(lambertw(a, k)) for k in ks])
    assert np.all(np.abs(w * np.exp(w) - a) < 1e-12 * (1 + np.abs(w * np.exp(w))))
    assert _rouche(p, w, 1e-3).all()
    assert _rouche(p, w * (1 + 1e-6), 1e-3).all()
    # empty discs (half-way to the next branch in Im) are never proven
    assert not _rouche(p, w + 1.5j, 0.1).any()


def test_counter_lambert_known_counts():
    """Zeros of s - a*e^(-s) in rectangles, against the Lambert W branches inside."""
    a = 0.5
    p = DelayProblem.from_quasipolynomial([[0.0, 1.0], [-a, 0.0]], [0.0, 1.0])
    w = np.array([complex(lambertw(a, k)) for k in range(-30, 31)])
    rects = np.array([(-5.0, 2.0, -20.0, 20.0), (-3.0, 1.0, 0.1, 30.0), (-10.0, -4.0, -40.0, 40.0),
                      (0.0, 2.0, -1.0, 1.0)])
    kind, params = rectangle_params(rects)
    ev = Evaluator(p)
    res = count_contours(ev, kind, params, samples=np.full(len(rects), 64))
    expect = [int(np.sum((w.real > x0) & (w.real < x1) & (w.imag > y0) & (w.imag < y1)))
              for x0, x1, y0, y1 in rects]
    assert res.ok.all()
    assert res.count.tolist() == expect
    assert expect[0] > 3 and expect[3] == 1           # the real root W_0(0.5) = 0.3517


class _RowPolynomials:
    """Row r: f_r(s) = prod_i (s - roots[r, i]), in the layer's protocol (double and mpmath)."""

    def __init__(self, roots):
        self.roots = np.asarray(roots, complex)

    def values(self, s, rows):
        d = s[:, None] - self.roots[rows]
        f = np.prod(d, axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            dlog = np.sum(1.0 / d, axis=1)
            relerr = 64 * 2 ** -53 * self.roots.shape[1] * np.ones(s.size)
            return Values(np.log(np.abs(f)), np.angle(f), dlog, relerr)

    def values_mp(self, s, rows, dps):
        raise AssertionError("double precision decides here")


def test_counter_row_axis():
    roots = np.array([[0.0, 1.0 + 1j, -2.0], [5.0, 5.1, 9.0], [3j, -3j, 0.5]])
    fn = _RowPolynomials(roots)
    kind, params = disc_params([0.0, 0.0, 5.05, 5.05, 0.0], [1.6, 1.6, 0.2, 0.2, 3.5])
    rows = np.array([0, 1, 1, 0, 2])
    res = count_contours(Resolver(fn), kind, params, samples=np.full(5, 16), rows=rows)
    assert res.ok.all()
    assert res.count.tolist() == [2, 0, 2, 0, 3]
    # the moments: power sums of the zeros inside, about the centre, scaled by the radius
    # (a quadrature on the accepted segments: seeds for Newton, accurate to about 1e-3)
    assert abs(res.moments[2, 0] - 2) < 1e-9
    u = (np.array([5.0, 5.1]) - 5.05) / 0.2
    assert abs(res.moments[2, 2] - np.sum(u ** 2)) < 5e-3


def test_counter_mpmath_fallback():
    """(s - 1)^8 expanded: near s = 1 double precision loses every digit; mpmath counts 8."""
    c = np.polynomial.polynomial.polyfromroots(np.ones(8))
    p = DelayProblem.from_quasipolynomial([c], [0.0])
    v = evaluate(p, np.array([1.0 + 1e-3]))
    assert v.relerr[0] > RESOLVE                          # the double value cannot decide
    ev = Evaluator(p)
    kind, params = disc_params([1.0, 1.0 + 0.5j], [1e-3, 0.1])
    res = count_contours(ev, kind, params, samples=np.full(2, 32))
    assert res.ok.all() and res.count.tolist() == [8, 0]
    assert ev.mp_count > 0


def _random_problem(rng, n, m, d):
    coefs = rng.normal(size=(m, n, n, d + 1)) + 1j * rng.normal(size=(m, n, n, d + 1))
    delays = np.concatenate([[0.0], np.sort(rng.uniform(0.2, 2.0, m - 1))])
    return DelayProblem.from_matrices(delays.tolist(), coefs.tolist()), coefs, delays


def _matrix_here(coefs, delays, s):
    """M(s) = sum_i A_i(s) e^(-tau_i s), entry by entry (numpy.polynomial), at one point."""
    m, n = coefs.shape[:2]
    M = np.zeros((n, n), complex)
    for i in range(m):
        for r in range(n):
            for q in range(n):
                M[r, q] += np.polynomial.polynomial.polyval(s, coefs[i, r, q]) * np.exp(-delays[i] * s)
    return M


def test_determinant_against_numpy_and_mpmath():
    rng = np.random.default_rng(7)
    for n, m, d in ((1, 3, 4), (3, 2, 2), (5, 3, 1)):
        p, coefs, delays = _random_problem(rng, n, m, d)
        s = rng.normal(size=6) * 3 + 1j * rng.normal(size=6) * 10
        v = evaluate(p, s)
        h = 1e-6
        for j, z in enumerate(s):
            f = np.linalg.det(_matrix_here(coefs, delays, z))
            assert abs(np.exp(v.logabs[j] + 1j * v.phase[j]) - f) <= 1e-10 * abs(f)
            df = (np.linalg.det(_matrix_here(coefs, delays, z + h))
                  - np.linalg.det(_matrix_here(coefs, delays, z - h))) / (2 * h)
            assert abs(v.dlog[j] - df / f) <= 1e-6 * (1 + abs(df / f))
            # the rounding bound holds against a 40-digit evaluation
            with mpmath.workdps(40):
                M = mpmath.matrix(n, n)
                for i in range(m):
                    e = mpmath.exp(-mpmath.mpf(delays[i]) * mpmath.mpc(z))
                    for r in range(n):
                        for q in range(n):
                            M[r, q] += mpmath.polyval([mpmath.mpc(x) for x in coefs[i, r, q][::-1]],
                                                      mpmath.mpc(z)) * e
                fmp = complex(mpmath.det(M))
            err = abs(np.exp(v.logabs[j] + 1j * v.phase[j]) - fmp) / abs(fmp)
            assert err <= v.relerr[j]
            assert v.relerr[j] < 1e-11


def test_determinant_function_is_a_resolver():
    p, _, _ = _random_problem(np.random.default_rng(3), 2, 2, 2)
    s = np.array([0.1 + 2j, -1.0 + 0.5j])
    v, bad = Resolver(DeterminantFunction(p))(s)
    w = evaluate(p, s)
    assert not bad.any()
    assert np.array_equal(v.logabs, w.logabs) and np.array_equal(v.phase, w.phase)


class _LambertMp:
    """F(s) = s - a*e^(-s) in an mpmath context (point or interval)."""

    def __init__(self, a, ctx):
        self.ctx = ctx
        self.a = ctx.mpc(a.real, a.imag)

    def F(self, s):
        return s - self.a * self.ctx.exp(-s)

    def dF(self, s):
        return 1 + self.a * self.ctx.exp(-s)

    def scale(self, s):
        return abs(s) + abs(self.a * self.ctx.exp(-s))


@pytest.mark.parametrize("k", [-2, 1, 3])
def test_polish_and_krawczyk_lambert(k):
    a = 0.5 + 0.0j
    make = lambda ctx: _LambertMp(a, ctx)
    start = complex(lambertw(a, k)) * (1 + 1e-7)
    z, rel = polish(make, start, 40)
    with mpmath.workdps(40):
        ref = mpmath.lambertw(mpmath.mpf(0.5), k)
        assert abs(z - ref) < mpmath.mpf(10) ** -35 * abs(ref)
    assert rel < 1e-30
    ok, r = krawczyk(make, z, 40)
    assert ok and 0 < r < abs(float(z.real))


def _wear_system(patch):
    from stability import load_preset
    from stability.characteristic import WearLoopBatch
    m = load_preset("thesis-tyre")
    if patch:
        m = m.replace(patch_length=0.12)
    return WearLoopBatch(m, np.array([40.0, 95.0]))


@pytest.mark.parametrize("patch", [False, True])
def test_wear_loop_return_difference_bound(patch):
    """The wear loop's g = 1 - e^(-2 pi s) mu(s): values, g'/g and rounding bound against mpmath."""
    from stability.certify import ReturnDifference, WearLoopMp
    sysm = _wear_system(patch)
    rng = np.random.default_rng(11)
    s = rng.uniform(-0.05, 0.05, 40) + 1j * rng.uniform(0.3, 30.0, 40)
    rows = np.repeat([0, 1], 20)
    v = ReturnDifference(sysm).values(s, rows)
    with mpmath.workdps(40):
        for z, b, la, ph, dl, re in zip(s, rows, v.logabs, v.phase, v.dlog, v.relerr):
            f = WearLoopMp(sysm, int(b), 0, mpmath.mp)
            zm = mpmath.mpc(z)
            D = f._horner(f.D, zm)
            g = f.F(zm) / D                                  # F = D*g (k = 0)
            dg = (f.dF(zm) * D - f.F(zm) * f._horner(f.dD, zm)) / D ** 2
            err = abs(complex(g) - np.exp(la + 1j * ph)) / abs(complex(g))
            assert err <= re < 1e-10
            assert abs(dl - complex(dg / g)) <= 1e-8 * abs(complex(dg / g))


def test_wear_loop_rouche_matches_layer():
    """The wear loop's certificate is the layer's test on its data, and it certifies the chain."""
    from stability.certify import rouche_data, rouche_double
    from stability.roots import find_roots
    sysm = _wear_system(False)
    rs = find_roots(sysm, sysm.speed, kmax=10)
    chain = np.asarray(rs.chain)[:, 1:]
    rows = np.repeat(np.arange(2), 10)
    k = np.tile(np.arange(1, 11), 2)
    s0 = chain.ravel()
    rho = np.minimum(np.abs(s0.real) / 2, 1e-3)
    ok, _ = rouche_double(sysm, rows, s0, k, rho)
    assert ok.all()
    assert np.array_equal(ok, rouche_disc(*rouche_data(sysm, rows, s0, k, rho), rho))
    # a disc of the same radius moved off the root by 3 radii holds no zero: never proven
    ok2, _ = rouche_double(sysm, rows, s0 + 3 * rho, k, rho)
    assert not ok2.any()


def test_determinant_rows_count_each_problem():
    """A batch of determinant problems (one per row): each contour counts its own row's zeros."""
    a = np.array([0.5, -2.0, 0.1])
    probs = [DelayProblem.from_quasipolynomial([[0.0, 1.0], [-x, 0.0]], [0.0, 1.0]) for x in a]
    # 2 x 2 block form of the third: det diag(s - a e^(-s), 1) = the same zeros
    c = np.zeros((2, 2, 2, 2))
    c[0, 0, 0] = [0.0, 1.0]
    c[0, 1, 1] = [1.0, 0.0]
    c[1, 0, 0] = [-a[2], 0.0]
    probs.append(DelayProblem.from_matrices([0.0, 1.0], c.tolist()))
    rect = (-6.0, 2.0, -25.0, 25.0)
    kind, params = rectangle_params([rect] * 4)
    res = count_contours(Resolver(DeterminantFunction(probs)), kind, params,
                         samples=np.full(4, 64), rows=np.arange(4))
    expect = []
    for x in np.r_[a, a[2]]:
        w = np.array([complex(lambertw(x, k)) for k in range(-30, 31)])
        expect.append(int(np.sum((w.real > rect[0]) & (w.real < rect[1])
                                 & (w.imag > rect[2]) & (w.imag < rect[3]))))
    assert res.ok.all()
    assert res.count.tolist() == expect
    assert expect[0] != expect[1]
