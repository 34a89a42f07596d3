"""Certified roots of any delay system (stability.delay, issue 14).

Every reference here is independent of the code under test: closed forms (Lambert W,
products of known factors, difference equations solved by hand), mpmath determinants
and mpmath.findroot written in this file, published examples, and the wear loop's own
root finder (stability.find_roots).
"""
from __future__ import annotations

import json
import math

import mpmath
import numpy as np
import pytest
from numpy.polynomial import polynomial as P
from scipy.special import lambertw

import stability
from stability.cli.delay import main as delay_main
from stability.delay import DelayProblem, delay_roots, estimate_work, stability_region
from stability.errors import ParameterError, WorkBudgetError


def match(found, ref, rel=1e-8):
    """Every reference root has a found root within rel*(1+|z|), and vice versa."""
    found, ref = np.asarray(found), np.asarray(ref)
    assert found.size == ref.size, (found.size, ref.size)
    d1 = np.array([np.min(np.abs(found - z)) / (1 + abs(z)) for z in ref])
    d2 = np.array([np.min(np.abs(ref - z)) / (1 + abs(z)) for z in found])
    assert d1.max() < rel and d2.max() < rel, (d1.max(), d2.max())


def mp_polyroots(Q, dps=60):
    """Roots of the double-precision polynomial Q (ascending), computed at ``dps`` digits."""
    with mpmath.workdps(dps):
        return np.array([complex(z) for z in mpmath.polyroots([mpmath.mpf(float(x)) for x in Q[::-1]],
                                                              maxsteps=500, extraprec=4 * dps)])


def in_region(z, region):
    return z[(z.real > region[0]) & (z.real < region[1]) & (z.imag > region[2]) & (z.imag < region[3])]


def lambert_roots(a, b, tau, kmax):
    """Roots of s - a - b e^(-tau s): s = a + W_k(b tau e^(-a tau)) / tau, all branches."""
    return np.array([a + lambertw(b * tau * np.exp(-a * tau), k) / tau for k in range(-kmax, kmax + 1)])


# ----- closed forms ---------------------------------------------------------------------
def test_lambert_w_all_branches_large_rectangle():
    a, b, tau = -0.5, -1.7, 0.8
    region = (-12.0, 3.0, -400.0, 400.0)
    ref = in_region(lambert_roots(a, b, tau, 200), region)
    p = DelayProblem.from_state_space([[a]], [[[b]]], [tau])
    r = delay_roots(p, region)
    assert r.kind == "retarded"
    assert r.count == ref.size == r.found and r.complete
    assert r.certified.all() and np.all(r.multiplicities == 1)
    match(r.roots, ref, 1e-10)
    # the rightmost pair is the principal branch, with a certified sign
    assert r.rightmost["certified"] and r.rightmost["sign"] == np.sign(ref.real.max())


def test_quasipolynomial_form_equals_state_space_form():
    a, b, tau = 0.3, -2.0, 1.0
    region = (-6.0, 2.0, -60.0, 60.0)
    q = delay_roots(DelayProblem.from_quasipolynomial([[-a, 1], [-b, 0]], [0, tau]), region)
    ref = in_region(lambert_roots(a, b, tau, 40), region)
    match(q.roots, ref, 1e-10)
    # x' = 0.3 x - 2 x(t-1): the principal root is in the right half-plane -> unstable, certified
    assert q.is_stable is False


def test_products_of_known_factors_exact_multiplicities():
    # f = (s+1)^3 (s^2 - s + 4.25)^2 (s + e^(-s)): triple root -1, double roots 0.5 +- 2j
    Q = P.polymul(P.polyfromroots([-1, -1, -1]), P.polypow([4.25, -1, 1], 2)).real
    rows = np.zeros((2, Q.size + 1))
    rows[0, 1:] = Q                # s * Q
    rows[1, :Q.size] = Q           # e^(-s) * Q
    region = (-5.0, 2.0, -40.0, 40.0)
    r = delay_roots(DelayProblem.from_quasipolynomial(rows, [0, 1]), region)
    w = in_region(lambert_roots(0.0, -1.0, 1.0, 30), region)
    assert r.count == w.size + 7 and r.complete and r.certified.all()
    mult = {complex(z): int(m) for z, m in zip(r.roots, r.multiplicities)}
    for z0, m0 in ((-1.0, 3), (0.5 + 2j, 2), (0.5 - 2j, 2)):
        z = min(mult, key=lambda x: abs(x - z0))
        assert abs(z - z0) < 1e-10 and mult[z] == m0
    simple = r.roots[r.multiplicities == 1]
    match(simple, w, 1e-10)
    assert r.is_stable is False          # 0.5 +- 2j is a certified right half-plane root


@pytest.mark.slow
def test_six_root_cluster_is_six_roots():
    # six simple roots within 0.025 of -2 (a hexagon of radius 0.0125) times (s + e^(-s))
    c = -2 + 0.0125 * np.exp(1j * (np.pi / 6 + np.pi / 3 * np.arange(6)))
    Q = P.polyfromroots(c).real
    rows = np.zeros((2, Q.size + 1))
    rows[0, 1:] = Q
    rows[1, :Q.size] = Q
    r = delay_roots(DelayProblem.from_quasipolynomial(rows, [0, 1]), (-4, 1, -10, 10))
    near = np.abs(r.roots + 2) < 0.05
    assert near.sum() == 6 and np.all(r.multiplicities[near] == 1) and r.certified[near].all()
    # the zeros of Q as stored (its coefficients rounded to double move them by ~3e-5)
    exact = mp_polyroots(Q)
    assert np.max(np.abs(np.sort_complex(exact) - np.sort_complex(c))) < 1e-4
    match(r.roots[near], exact, 1e-8)
    assert np.all(r.radii[near] < 0.0125)        # each disc holds one root of the six
    assert r.complete


def test_near_double_roots_reported_as_two():
    a, b = -0.5, -0.5 + 2e-8
    Q = P.polyfromroots([a, b])
    rows = np.zeros((2, 4))
    rows[0, 1:] = Q
    rows[1, :3] = Q
    r = delay_roots(DelayProblem.from_quasipolynomial(rows, [0, 1]), (-3, 1, -10, 10))
    near = np.abs(r.roots + 0.5) < 1e-6
    assert near.sum() == 2 and np.all(r.multiplicities[near] == 1) and r.certified[near].all()
    match(r.roots[near], mp_polyroots(Q), 1e-9)       # to 1e-9: the pair is resolved
    assert abs(abs(np.diff(r.roots[near])[0]) - 2e-8) < 1e-9
    assert np.all(r.radii[near] < 1e-8)


def test_neutral_difference_equation_chain_closed_form():
    # 1 + 0.5 e^(-s) = 0: s = -ln 2 + j(2k+1)pi, a pure difference equation (neutral)
    r = delay_roots(DelayProblem.from_matrices([0, 1], [[[[1]]], [[[0.5]]]]), (-2, 1, -50, 50))
    ref = np.array([-math.log(2) + 1j * (2 * k + 1) * math.pi for k in range(-8, 8)])
    assert r.kind == "neutral"
    assert np.allclose(r.asymptotes, [-math.log(2)], atol=1e-14)
    match(r.roots, ref, 1e-12)
    assert r.is_stable is True


def test_neutral_chain_asymptote_retarded_part():
    # s (1 + 0.5 e^(-s)) + 2: chain asymptote Re s = -ln 2 (from the difference operator)
    p = DelayProblem.from_quasipolynomial([[2, 1], [0, 0.5]], [0, 1])
    r = delay_roots(p, (-3, 2, 0.5, 400))
    assert r.kind == "neutral" and np.allclose(r.asymptotes, [-math.log(2)], atol=1e-14)
    assert r.complete and r.certified.all()
    high = r.roots[r.roots.imag > 300]
    # s = -ln2 + j(2k+1)pi + O(1/k): the far roots approach the asymptote
    assert high.size > 10 and np.all(np.abs(high.real + math.log(2)) < 2 / 300)
    for z in r.roots[:5]:         # independent residual in mpmath
        with mpmath.workdps(40):
            s = mpmath.mpc(z)
            assert abs(s * (1 + 0.5 * mpmath.exp(-s)) + 2) < 1e-12 * abs(s)


def test_neutral_chain_on_the_imaginary_axis():
    # 1 + e^(-s): roots j(2k+1)pi exactly on the axis; essential spectrum at Re s = 0
    r = delay_roots(DelayProblem.from_quasipolynomial([[1], [1]], [0, 1]), (-1, 1, -30, 30))
    ref = np.array([1j * (2 * k + 1) * math.pi for k in range(-5, 5)])
    match(r.roots, ref, 1e-12)
    assert np.all(r.sign == 0)                  # on the axis: no sign claimed
    assert r.asymptotes[0] == 0.0 and r.is_stable is False


def test_root_1e9_from_the_axis_sign_certified():
    for eps in (1e-9, -1e-9):
        s0 = eps + 1j
        e = np.exp(-s0)
        b = -1 / e.imag
        a = -eps - b * e.real                     # s + a + b e^(-s) vanishes at s0
        p = DelayProblem.from_quasipolynomial([[a, 1], [b, 0]], [0, 1])
        r = delay_roots(p, (-8, 1, 0.2, 30))
        # independent: mpmath.findroot at 50 digits on the same (double) coefficients
        with mpmath.workdps(50):
            am, bm = mpmath.mpf(a), mpmath.mpf(b)
            z = mpmath.findroot(lambda s, am=am, bm=bm: s + am + bm * mpmath.exp(-s), mpmath.mpc(s0))
        i = np.argmin(np.abs(r.roots - s0))
        assert abs(r.roots[i] - complex(z)) < 1e-15
        assert r.certified[i] and r.sign[i] == np.sign(float(z.real)) and r.radii[i] < 1e-9


def test_rouche_proof_accepts_only_discs_with_one_zero():
    from stability.delay.certify import rouche_scalar
    p = DelayProblem.from_quasipolynomial([[0, 1], [1, 0]], [0, 1])
    w = lambert_roots(0.0, -1.0, 1.0, 5)                 # zeros of s + e^(-s)
    assert rouche_scalar(p, w, 1e-3).all()
    assert not rouche_scalar(p, w + 1e-5, 1e-6).any()    # disc misses the zero
    assert not rouche_scalar(p, w, 50.0).any()           # disc holds several zeros
    Q = P.polyfromroots([-0.5, -0.5 + 1e-4])              # two zeros 1e-4 apart
    q = DelayProblem.from_quasipolynomial([np.r_[0, Q], np.r_[Q, 0]], [0, 1])
    assert not rouche_scalar(q, [-0.5 + 5e-5], [1e-4]).any()


# ----- published examples ---------------------------------------------------------------
@pytest.mark.slow
def test_mazanti_multiplicity_six_cluster_published():
    """Mazanti, Boussaada, Niculescu (2021) Prop. 6.1, as shipped in qpmr.examples.

    The parameters (kappa 1.964, k -0.67036, tau 0.66) give a real root of multiplicity
    six at s0 = r0/tau - 1/kappa = -6.021 (eq. 6.10a); rounded parameters split it into
    six simple roots within 0.025 of s0.
    """
    kappa, k, tau0, tau1 = 1.964, -0.67036, 0.33, 0.33
    tau = tau0 + tau1
    r0 = -3. - 9 ** (1 / 3) + 3 ** (1 / 3)
    s0 = r0 / tau - 1 / kappa
    omega = (-kappa * (s0 ** 3 + 9 / tau * s0 ** 2 + 36 / tau ** 2 * s0 + 60 / tau ** 3)) ** 0.5
    xi = -3 * s0 / 2 / omega - 9 / 2 / omega / tau - 1 / 2 / omega / kappa
    e = np.exp(s0 * tau)
    b0 = -(3 * kappa * (s0 ** 2 * tau ** 2 - 8 * s0 * tau + 20) * e) / (k * omega ** 2 * tau ** 3)
    b1 = (6 * kappa * (s0 * tau - 4) * e) / (k * omega ** 2 * tau ** 2)
    b2 = (-3 * kappa * e) / (k * omega ** 2 * tau)
    coefs = [[omega ** 2 / kappa, omega ** 2 + 2 * omega * xi / kappa, 2 * omega * xi + 1 / kappa, 1.],
             [-b0 * k * omega ** 2 / kappa, -b1 * k * omega ** 2 / kappa, -b2 * k * omega ** 2 / kappa, 0.]]
    r = delay_roots(DelayProblem.from_quasipolynomial(coefs, [0, tau]), (-10, 5, -1, 50))
    assert abs(s0 + 6.021) < 1e-3
    near = np.abs(r.roots - s0) < 0.025
    assert near.sum() == 6 and np.all(r.multiplicities[near] == 1) and r.certified[near].all()
    assert r.complete and r.count == r.found
    # independent residuals at 60 digits
    with mpmath.workdps(60):
        def h(s):
            return sum(mpmath.polyval([mpmath.mpf(x) for x in row[::-1]], s) * mpmath.exp(-d * s)
                       for row, d in zip(coefs, [0, tau]))
        for z in r.roots[near]:
            zz = mpmath.findroot(h, mpmath.mpc(z))
            assert abs(complex(zz) - z) < 1e-8 * abs(z)
    # the rightmost root is the cluster's (the design makes s0 dominant): stable
    assert abs(r.rightmost["root"] - s0) < 0.025


def test_qpmr_neutral_benchmark_against_independent_mpmath():
    """Vyhlidal & Zitek (2009) neutral example (qpmr.examples.vyhlidal2014qpmr_03)."""
    delays = [0.0, 1.5, 2.2, 4.3, 6.3]
    coefs = [[2.1, 5, 0, 0.2, 1], [0, -2.1, 0, 0, 0.5], [0, 0, 3.2, 0, 0.3], [0, 0, 1.2, 0, 0],
             [3, 0, 0, 0, 0]]
    r = delay_roots(DelayProblem.from_quasipolynomial(coefs, delays), (-6, 2, 0.01, 60))
    assert r.kind == "neutral" and r.complete and r.certified.all()
    # difference operator: s^4 (1 + 0.3 e^(-2.2 s)) ... its leading row (coefficient of s^4)
    lead = {0.0: 1.0, 1.5: 0.5, 2.2: 0.3}
    assert {round(a, 12): round(b.real, 12) for a, b in r.spectrum.difference} == lead
    with mpmath.workdps(40):
        def h(s):
            return sum(mpmath.polyval([mpmath.mpf(x) for x in row[::-1]], s) * mpmath.exp(-d * s)
                       for row, d in zip(coefs, delays))
        for z in r.roots[::7]:
            zz = mpmath.findroot(h, mpmath.mpc(z))
            assert abs(complex(zz) - z) < 1e-10 * (1 + abs(z))


def test_nlevp_time_delay_double_root_on_the_axis():
    """NLEVP 'time_delay' (Jarlebring & Michiels 2010): a double non-semisimple root 3*pi*j.

    With the coefficients rounded to double the double root splits into two simple roots
    about 3e-8 apart (sqrt of the rounding), one either side of the axis: both are within
    1e-8 relative of 3*pi*j, and a disc of radius 1e-6 around 3*pi*j holds exactly two zeros.
    """
    from stability.delay import count_discs
    pi = math.pi
    a = [2 * (65 * pi + 32) / (5 * (8 + 5 * pi)), 9 * pi ** 2 * (13 + 5 * pi) / (8 + 5 * pi),
         324 * pi ** 2 * (5 * pi + 4) / (5 * (8 + 5 * pi))]
    b = [(260 * pi + 128 + 225 * pi ** 2) / (10 * (8 + 5 * pi)), 45 * pi ** 2 / (8 + 5 * pi),
         81 * pi ** 2 * (40 * pi + 32 + 25 * pi ** 2) / (10 * (8 + 5 * pi))]
    A0 = np.array([[0, 1, 0], [0, 0, 1], [-a[2], -a[1], -a[0]]])
    A1 = np.array([[0, 0, 0], [0, 0, 0], [-b[2], -b[1], -b[0]]])
    p = DelayProblem.from_state_space(A0, [A1], [1.0])
    r = delay_roots(p, (-8, 2, 0.5, 30))
    assert r.complete and r.certified.all()
    near = np.abs(r.roots - 3j * pi) < 1e-8 * 3 * pi
    assert near.sum() == 2 and r.multiplicities[near].sum() == 2
    assert count_discs(p, [3j * pi], [1e-6]).count[0] == 2


def test_noncommensurate_difference_equation_roots_in_essential_intervals():
    """qpmr.examples.ndiff_01: 6 rationally independent delays, a pure difference equation.

    Every zero's real part must satisfy the polygon inequality (no term outweighs the sum
    of the others), i.e. lie in the reported intervals; residuals checked in mpmath.
    """
    delays = [0.0, 1, math.sqrt(5), math.pi * 3, math.e * 6, 10]
    coefs = [[-0.2], [0.998], [0.5], [1.0], [-0.3], [0.1]]
    r = delay_roots(DelayProblem.from_quasipolynomial(coefs, delays), (-3, 3, 0.01, 100))
    assert r.kind == "neutral" and not r.spectrum.commensurate and r.complete
    iv = r.spectrum.essential_intervals
    assert all(any(lo - 1e-9 <= x <= hi + 1e-9 for lo, hi in iv) for x in r.roots.real)
    with mpmath.workdps(30):
        for z in r.roots[::10]:
            val = sum(c[0] * mpmath.exp(-d * mpmath.mpc(z)) for c, d in zip(coefs, delays))
            assert abs(val) < 1e-12 * sum(abs(c[0]) * math.exp(-d * z.real) for c, d in zip(coefs, delays))


# ----- matrices ---------------------------------------------------------------------------
def test_matrix_against_independent_mpmath_determinant():
    A0 = np.array([[-1.0, 0.5, 0.0], [0.2, -2.0, 1.0], [0.0, -1.0, -0.5]])
    A1 = np.array([[0.3, 0.0, 0.1], [0.0, -0.4, 0.0], [0.5, 0.0, 0.2]])
    A2 = np.array([[0.0, -0.2, 0.0], [0.1, 0.0, 0.0], [0.0, 0.3, -0.6]])
    taus = [1.0, math.sqrt(2)]
    region = (-4.0, 1.0, -25.0, 25.0)
    r = delay_roots(DelayProblem.from_state_space(A0, [A1, A2], taus), region)
    assert r.complete and r.certified.all() and r.count > 20

    def det_mp(s):
        M = mpmath.matrix(3, 3)
        for i in range(3):
            for j in range(3):
                M[i, j] = ((s if i == j else 0) - A0[i, j] - A1[i, j] * mpmath.exp(-taus[0] * s)
                           - A2[i, j] * mpmath.exp(-taus[1] * s))
        return mpmath.det(M)
    with mpmath.workdps(30):
        for z in r.roots[::3]:
            zz = mpmath.findroot(det_mp, mpmath.mpc(z))
            assert abs(complex(zz) - z) < 1e-10 * (1 + abs(z))


def test_matrix_form_equals_hand_expanded_quasipolynomial():
    # A(s) = [[s + e^(-s), 1], [0.5 e^(-2s), s + 2]]: det = (s + e^(-s))(s + 2) - 0.5 e^(-2s)
    mats = [[[[0, 1], [1]], [[0], [2, 1]]], [[[1], [0]], [[0], [0]]], [[[0], [0]], [[0.5], [0]]]]
    pm = DelayProblem.from_matrices([0, 1, 2], mats)
    pq = DelayProblem.from_quasipolynomial([[0, 2, 1], [2, 1, 0], [-0.5, 0, 0]], [0, 1, 2])
    region = (-5, 1.5, -40, 40)
    rm, rq = delay_roots(pm, region), delay_roots(pq, region)
    assert rm.complete and rq.complete and rm.count == rq.count
    match(rm.roots, rq.roots, 1e-10)


def test_ten_by_ten_state_space():
    rng = np.random.default_rng(7)
    A0 = -np.eye(10) * 2 + rng.normal(scale=0.3, size=(10, 10))
    A1 = rng.normal(scale=0.3, size=(10, 10))
    r = delay_roots(DelayProblem.from_state_space(A0, [A1], [1.0]), (-3, 1, -15, 15))
    assert r.complete and r.certified.all() and r.count >= 30
    def det_mp(s):
        M = mpmath.matrix(10, 10)
        e = mpmath.exp(-s)
        for i in range(10):
            for j in range(10):
                M[i, j] = (s if i == j else 0) - A0[i, j] - A1[i, j] * e
        return mpmath.det(M)
    with mpmath.workdps(30):
        for z in r.roots[::8]:
            zz = mpmath.findroot(det_mp, mpmath.mpc(z))
            assert abs(complex(zz) - z) < 1e-9 * (1 + abs(z))


def test_neutral_matrix_asymptotes_from_the_difference_operator():
    # (I - B e^(-s)) s - A0 - A1 e^(-2s): chains approach Re s = ln|eig(B)| (det(I - B z) = 0)
    B = np.array([[0.3, 0.1, 0], [0, 0.2, 0.1], [0.1, 0, -0.4]])
    A0 = np.array([[-1, 0.5, 0], [0, -2, 1], [0.3, 0, -1]])
    M0 = [[[-A0[i, j], 1.0 if i == j else 0.0] for j in range(3)] for i in range(3)]
    M1 = [[[0, -B[i, j]] for j in range(3)] for i in range(3)]
    M2 = [[[-0.2] for j in range(3)] for i in range(3)]
    r = delay_roots(DelayProblem.from_matrices([0, 1, 2], [M0, M1, M2]), (-5, 1, -100, 100))
    assert r.kind == "neutral" and r.complete and r.certified.all()
    expected = np.sort(np.log(np.abs(np.linalg.eigvals(B))))[::-1]
    assert np.allclose(r.asymptotes, expected, atol=1e-9)


def test_stability_verdict_needs_the_whole_right_half_plane():
    # x' = -x - 0.5 x(t - 1): |b| < a, stable for every delay (Hayes); x' = -x - 3 x(t - 1): not
    for b, stable in ((-0.5, True), (-3.0, False)):
        p = DelayProblem.from_state_space([[-1.0]], [[[b]]], [1.0])
        region = stability_region(p)
        r = delay_roots(p, region)
        ref = lambert_roots(-1.0, b, 1.0, 3)
        assert r.is_stable is stable and (ref.real.max() < 0) == stable
        assert delay_roots(p, (-1, 0.5, -1, 1)).is_stable in (None, False)   # too small to say "stable"


# ----- the wear loop (item 5) ---------------------------------------------------------------
@pytest.mark.parametrize("V", [100.0, 112.0])
def test_wear_loop_same_roots_as_find_roots(V):
    """docs/theory/tyre-models.rst: det A = P(s)(-1 + e^(-2 pi s)(1 - Cwear)) + Cwear cr e^(-2 pi s)."""
    m = stability.load_preset("thesis-tyre")
    Cw = m.cwear
    Om = V / 3.6 / m.r
    Pc = np.array([m.cb + m.cr, m.kb * Om, m.mb * Om ** 2])
    rows = np.zeros((2, 3))
    rows[0] = -Pc
    rows[1] = (1 - Cw) * Pc
    rows[1, 0] += Cw * m.cr
    r = delay_roots(DelayProblem.from_quasipolynomial(rows, [0, 2 * np.pi]), (-0.05, 0.01, 0.5, 10.5))
    ref = stability.find_roots(m, V, kmax=10)
    chain = np.asarray(ref.chain).ravel()[1:]
    mech = np.asarray(ref.mechanical).ravel()
    mech = mech[np.isfinite(mech)]
    expected = in_region(np.concatenate([chain, mech]), (-0.05, 0.01, 0.5, 10.5))
    match(r.roots, expected, 1e-10)
    assert r.complete and r.certified.all() and r.kind == "neutral"
    assert np.allclose(r.asymptotes, [math.log(1 - Cw) / (2 * np.pi)], rtol=1e-9)
    for z in expected:
        i = np.argmin(np.abs(r.roots - z))
        assert r.sign[i] == np.sign(z.real)      # Re s ~ 1e-6: signs agree, certified


# ----- budget and bad input ---------------------------------------------------------------
def test_work_budget_refuses_and_admits():
    big = DelayProblem.from_quasipolynomial([[0, 1], [1, 0]], [0, 50.0])
    with pytest.raises(WorkBudgetError, match="force"):
        delay_roots(big, (-10, 1, -1e5, 1e5))
    ten = DelayProblem.from_state_space(np.eye(10), [np.eye(10)], [1.0])
    assert estimate_work(ten, (-5, 1, -20, 20))["seconds"] < 60
    qp = DelayProblem.from_quasipolynomial([[0, 1], [1, 0]], [0, 25.0])
    est = estimate_work(qp, (-10, 2, 0, 200))
    assert est["roots"] > 500 and est["seconds"] < 60


@pytest.mark.parametrize("problem, region, needle", [
    ({"delays": [0, 1], "matrices": [[[[0, 1]]], [[[1], [2]]]]}, None, "square"),
    ({"delays": [0, 1], "matrices": [[[[0, 1]]], [[[1], [0]], [[0], [1]]]]}, None, "same size"),
    ({"delays": [0, -1], "matrices": [[[[0, 1]]], [[[1]]]]}, None, "tau >= 0"),
    ({"delays": [0, 1], "matrices": [[[[0, 1]]], [[[1]]]]}, [1, -1, 0, 1], "re_min"),
    ({"delays": [0, 1], "matrices": [[[[0, 1]]], [[[1]]]]}, [-1, 1, 2, 2], "im_min"),
    ({"delays": [0, 1], "matrices": [[[[0, "x"]]], [[[1]]]]}, None, "not a number"),
    ({"delays": [0, 1], "matrices": [[[[0, float("nan")]]], [[[1]]]]}, None, "non-finite"),
    ({"delays": [0, 1], "matrices": [[[[0, 1]]], [[[float("inf")]]]]}, None, "non-finite"),
])
def test_cli_bad_input_one_line_exit_2(tmp_path, capsys, problem, region, needle):
    problem = dict(problem, region=region or [-3, 1, -10, 10])
    f = tmp_path / "p.json"
    f.write_text(json.dumps(problem))
    out = tmp_path / "r.json"
    code = delay_main([str(f), "--json", str(out), "--out", str(tmp_path / "r.png")])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and needle in err
    assert not out.exists() and not (tmp_path / "r.png").exists()


def test_cli_refuses_large_work_naming_force(tmp_path, capsys):
    f = tmp_path / "p.json"
    f.write_text(json.dumps({"delays": [0, 50], "matrices": [[[[0, 1]]], [[[1]]]],
                             "region": [-10, 1, -1e5, 1e5]}))
    out = tmp_path / "r.json"
    assert delay_main([str(f), "--json", str(out)]) == 2
    err = capsys.readouterr().err
    assert "--force" in err and len(err.strip().splitlines()) == 1 and not out.exists()


def test_cli_json_output(tmp_path):
    f = tmp_path / "p.json"
    f.write_text(json.dumps({"delays": [0, 1], "matrices": [[[[0, 1]]], [[[1]]]],
                             "region": [-5, 1, -20, 20], "comment": "ignored"}))
    out = tmp_path / "r.json"
    assert delay_main([str(f), "--json", str(out)]) == 0
    d = json.loads(out.read_text())
    ref = in_region(lambert_roots(0.0, -1.0, 1.0, 10), (-5, 1, -20, 20))
    match(np.array([complex(*z) for z in d["roots"]]), ref, 1e-12)
    assert d["count"] == ref.size and d["complete"] is True and all(d["certified"])
    assert d["kind"] == "retarded" and d["multiplicities"] == [1] * ref.size
    assert d["in_requested_region"] == [True] * ref.size and d["requested_region"] == [-5, 1, -20, 20]


def test_cli_count_mismatch_exit_3(tmp_path, capsys, monkeypatch):
    """A result whose count does not match is written, with exit 3."""
    import stability.delay as cli          # the command imports delay_roots from here when it runs
    real = cli.delay_roots

    def broken(problem, region, force=False):
        r = real(problem, region, force=force)
        import dataclasses
        return dataclasses.replace(r, count=r.count + 1, complete=False,
                                   failures=[{"rectangle": list(region), "count": r.count + 1,
                                              "found": r.found, "message": "mismatch"}])
    monkeypatch.setattr(cli, "delay_roots", broken)
    from stability.errors import CertificationError
    p = DelayProblem.from_quasipolynomial([[0, 1], [1, 0]], [0, 1])
    with pytest.raises(CertificationError, match="mismatch"):
        broken(p, (-5, 1, -20, 20)).check()
    assert delay_roots(p, (-5, 1, -20, 20)).check().complete
    f = tmp_path / "p.json"
    f.write_text(json.dumps({"delays": [0, 1], "matrices": [[[[0, 1]]], [[[1]]]]}))
    out = tmp_path / "r.json"
    assert delay_main([str(f), "--region", "-5", "1", "-20", "20", "--json", str(out)]) == 3
    d = json.loads(out.read_text())
    assert d["complete"] is False and d["count"] == d["found"] + 1
    assert "numerical failure" in capsys.readouterr().err


def test_library_bad_input_raises_parameter_error():
    with pytest.raises(ParameterError, match="delays"):
        DelayProblem.from_matrices([0], [[[[1]]], [[[1]]]])
    with pytest.raises(ParameterError, match="region"):
        delay_roots(DelayProblem.from_quasipolynomial([[0, 1], [1, 0]], [0, 1]), (0, 1, 0))
    singular = [[[[0, 1], [1]], [[0, 1], [1]]], [[[1], [0]], [[1], [0]]]]     # two equal rows
    with pytest.raises(ParameterError, match="identically zero"):
        delay_roots(DelayProblem.from_matrices([0, 1], singular), (-3, 1, -10, 10))
