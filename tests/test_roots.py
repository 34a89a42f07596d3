"""Characteristic roots: analytic cases, independent mpmath solves, counts, certification.

The references are written in the tests (tests/independent.py, from the theory pages (docs/theory)): the
tyre's 2x2 determinant expanded by hand, the quarter car's 4x4 by mpmath.det, Cwear
from an mpmath Magic Formula, and the right-half-plane counts by the oracle's own
argument principle (``ind.rhp_counts``), never from the package's list of roots.
"""
import cmath
import math

import mpmath
import numpy as np
import pytest
from scipy.optimize import brentq

from stability import load_preset
from stability.characteristic import (characteristic_matrix, det_A, det_A_and_derivative,
                                      wear_multiplier)
from stability.roots import find_roots

import independent as ind
from failures import force_completeness_miscount, force_krawczyk_failure

TYRE = load_preset("thesis-tyre")
QCAR = load_preset("thesis-quarter-car")


# package roots against the 40-digit solves below: |Re s| differs by at most 4.8e-17
# (measured over the 160 roots of test_roots_agree_with_independent_mpmath_solve; Re s is
# ~1e-6, so ~5e-11 relative); tolerance ~4x that.  Im s (up to 20) to a few ulps.
RE_AGREEMENT = 2e-16
IM_AGREEMENT = 1e-14
CWEAR_AGREEMENT = 1e-12  # relative; package (analytic App. F chain rule) vs mpmath.diff: 2e-15


mp_root = ind.det_root              # Newton on the oracle's det A, mpmath's own derivative


def test_the_oracles_expanded_determinant_is_its_matrix_determinant():
    """The counts' fast det A (expanded along the wear column, in mpmath and in double
    precision) is mpmath.det of the matrix, and its rounding scale bounds its error."""
    for m in (TYRE, QCAR):
        f = ind.det_A_function(m, 95.0)
        fast = ind.det_A_function(m, 95.0, ctx=mpmath.fp, with_scale=True)
        for s in (0.01 + 3.2j, -0.02 + 7.7j, 1e-7 + 5.0000001j, 2.5 + 0.3j):
            with mpmath.workdps(40):
                ref = ind.det_A(m, 95.0, mpmath.mpc(s))
                assert abs(f(mpmath.mpc(s)) - ref) < mpmath.mpf(10) ** -25 * abs(ref)
            value, scale = fast(s)
            assert abs(value - complex(ref)) < 1e-14 * scale


@pytest.mark.parametrize("a, inside", [(1.5, True), (0.5, False), (1 + 1e-12, True), (1 - 1e-12, False)])
def test_the_oracles_count_on_a_closed_form(a, inside):
    """f(s) = e^(2*pi*s) - a has its zeros at ln(a)/(2*pi) + j*k: for a > 1 the oracle counts
    2*5 + 1 in |Im s| < 5.5 (one real), none for a < 1, also at Re s = +-1.6e-13 (where the
    contour is bisected in mpmath positions); times s, the structural zero is not counted."""
    import mpmath
    a_mp = mpmath.mpf(a)
    f = lambda s: mpmath.exp(2 * mpmath.pi * s) - a_mp
    fast = lambda s: (cmath.exp(2 * math.pi * s) - a, abs(cmath.exp(2 * math.pi * s)) + a)
    want = (11, 1) if inside else (0, 0)
    assert ind.count_zeros(f, 5.5, fast=fast)[:2] == want
    assert ind.count_zeros(f, 5.5)[:2] == want                       # mpmath only
    g = lambda s: s * f(s)
    gfast = lambda s: tuple(s * x if i == 0 else abs(s) * x for i, x in enumerate(fast(s)))
    assert ind.count_zeros(g, 5.5, structural=True, fast=gfast)[:2] == want


def test_cwear_zero_gives_exact_integers():
    r = find_roots(TYRE, 112.0, kmax=10, cwear=0.0)
    np.testing.assert_array_equal(r.chain, 1j * np.arange(11))
    # Cwear = 0 is answered directly: every root exactly on the axis, neutral, never unstable
    assert r.chain_neutral.all() and not r.unstable.any()
    assert r.rhp_total == 0 and not r.failed
    assert any("neutral" in n for n in r.notes[()])


def test_mechanics_removed_closed_form():
    # cr -> 0 with a pinned Cwear makes H = cr*adj11/det M vanish: mu = 1 - Cwear
    C = 1e-3
    m = TYRE.replace(cr=1e-30, Cwear=C)
    r = find_roots(m, 80.0, kmax=12)
    expected = 1j * np.arange(13) + math.log(1 - C) / (2 * math.pi)
    np.testing.assert_allclose(r.chain, expected, rtol=0, atol=1e-15)
    assert r.rhp_total == 0 and not r.failed


def test_matrix_determinant_and_conjugate_symmetry():
    s = np.array([0.01 + 3.2j, -0.02 + 7.7j])
    for m in (TYRE, QCAR):
        A = characteristic_matrix(m, s, 95.0)
        np.testing.assert_allclose(np.linalg.det(A), det_A(m, s, 95.0), rtol=1e-12)
        np.testing.assert_allclose(det_A(m, np.conj(s), 95.0), np.conj(det_A(m, s, 95.0)), rtol=1e-14)
        f, df = det_A_and_derivative(m, s, 95.0)
        h = 1e-6
        fd = (det_A(m, s + h, 95.0) - det_A(m, s - h, 95.0)) / (2 * h)
        np.testing.assert_allclose(df, fd, rtol=1e-7)


def test_printed_sign_variant_is_different():
    s = np.array([0.3 + 2.1j])
    a = det_A(TYRE, s, 112.0)
    b = det_A(TYRE, s, 112.0, sign="printed")
    C, cr = TYRE.cwear, TYRE.cr
    E = np.exp(-2 * np.pi * s)
    np.testing.assert_allclose(a - b, 2 * C * cr * E, rtol=1e-9)


@pytest.mark.parametrize("model", [TYRE, QCAR], ids=["tyre", "quarter-car"])
@pytest.mark.parametrize("V", [23.0, 64.5, 112.0, 129.9])
def test_roots_agree_with_independent_mpmath_solve(model, V):
    r = find_roots(model, V, kmax=20)
    assert not r.failed, r.messages
    assert r.region_count == r.roots_found
    assert np.all(r.chain_residual < 1e-13)
    assert r.chain_certified.all()
    assert float(ind.cwear(model)) == pytest.approx(float(model.cwear), rel=CWEAR_AGREEMENT)
    for k in range(1, 21):
        s0 = complex(r.chain[k])
        ref, rel = mp_root(model, V, s0, dps=40)
        assert rel < 1e-30                      # a converged 40-digit root
        assert abs(float(ref.real) - s0.real) < RE_AGREEMENT
        assert abs(float(ref.imag) - s0.imag) < IM_AGREEMENT
        assert abs(float(ref.imag) - k) < 0.5   # the k-spot root, not a neighbour


def test_mechanical_roots_when_region_moved_left():
    r = find_roots(TYRE, 112.0, kmax=15, sigma_min=-0.5)
    mech = r.mechanical[np.isfinite(r.mechanical)]
    assert mech.size == 1           # the belt mode, Re s = -kb/(2*mb*Omega) approximately
    Om = 112 / 3.6 / 0.3
    assert mech[0].real == pytest.approx(-TYRE.kb / (2 * TYRE.mb * Om), rel=1e-3)
    assert abs(det_A(TYRE, mech[0], 112.0)) < 1e-9 * abs(det_A(TYRE, mech[0] + 0.01, 112.0))
    assert r.region_count == r.roots_found == 33 and not r.failed


def test_sign_matches_first_order_multiplier_test():
    V = np.arange(10, 130.01, 0.5)
    for m in (TYRE, QCAR):
        r = find_roots(m, V, kmax=15)
        k = np.arange(16)
        mu = wear_multiplier(m, 1j * k[None, :], V[:, None])
        first = np.log(np.abs(mu)) / (2 * np.pi)
        valid = np.abs(first) > 1e-8          # far enough from a band edge for first order
        valid[:, 0] &= not r.structural_zero
        assert np.all(np.sign(r.chain.real[valid]) == np.sign(first[valid]))
        # the counts: the package's argument principle on the right half plane (separate
        # from the strip proof, which takes its signs from the list) at every speed, and
        # the oracle's own argument principle every 20 km/h
        cont = find_roots(m, V, kmax=15, count="contour")
        assert not cont.failed.any() and (cont.row_count_method == "contour").all()
        np.testing.assert_array_equal(r.rhp_upper, cont.rhp_upper)
        np.testing.assert_array_equal(r.rhp_real, cont.rhp_real)
        for i in range(0, V.size, 40):
            assert (r.rhp_upper[i], r.rhp_real[i]) == ind.rhp_counts(m, float(V[i]), 15), V[i]
        assert r.rhp_upper.max() >= 1          # the sweep crosses unstable bands


def test_velocity_sweep_counts_and_completeness():
    V = np.arange(10, 130.01, 0.1)
    for m in (TYRE, QCAR):
        r = find_roots(m, V, kmax=30)
        assert not r.failed.any()
        assert np.all(r.region_count == r.roots_found)
        assert np.all(r.rhp_real == 0)
        assert r.uncertified == 0
        # the counts against the oracle's argument principle every 20 km/h
        for i in range(0, V.size, 200):
            assert (r.rhp_upper[i], 0) == ind.rhp_counts(m, float(V[i]), 30), V[i]


def test_quarter_car_structural_root():
    r = find_roots(QCAR, 112.0, kmax=10)
    assert r.structural_zero and r.chain[0] == 0 and r.chain_certified[0]
    assert not r.unstable[0]
    assert r.rhp_real == 0
    assert wear_multiplier(QCAR, 0.0, 112.0) == 1.0


def test_mpmath_fallback_certifies_a_root_at_the_band_edge():
    # the 5-spot quarter-car root crosses Re s = 0 just below 112 km/h
    re5 = lambda V: find_roots(QCAR, V, kmax=5, check=False).chain[5].real
    Vc = brentq(re5, 105.0, 112.0, xtol=1e-13)
    r = find_roots(QCAR, Vc, kmax=5)
    s5 = r.chain[5]
    assert abs(s5.real) < 1e-12
    assert r.chain_dps[5] == 40        # double precision could not decide: mpmath did
    assert r.chain_certified[5]
    assert 0 < r.chain_radius[5] < abs(s5.real)
    # the strip proof (default) counts it from the certified list
    assert not r.failed, r.messages
    assert r.row_count_method == "strips"
    # no double-precision contour can pass between this root and the axis: with
    # count="contour" the right-half-plane contour runs along Re s = rho instead and the
    # certified root is counted from the list, with a note saying so
    rc = find_roots(QCAR, Vc, kmax=5, count="contour")
    assert not rc.failed, rc.messages
    assert any("certified list" in n for n in rc.notes[()])
    assert rc.rhp_total == r.rhp_total
    from stability.locus import encirclement_locus
    loc = encirclement_locus(QCAR, Vc, omega_max=5.5)
    assert loc.converged and loc.rhp_total == r.rhp_total and "certified list" in loc.message
    # whichever path, the sign agrees with a 50-digit independent solve, with the same
    # Cwear as the package: at |Re s| ~ 1e-21 the sign is a property of this function
    ref, rel = mp_root(QCAR, Vc, complex(s5), dps=50, C=float(QCAR.cwear))
    assert rel < 1e-40
    assert np.sign(float(ref.real)) == np.sign(s5.real)
    # and the count is that sign (k = 5 the only root that can be unstable here: the 5-spot
    # root sits at the edge of its band, the others away from theirs)
    others = [k for k in range(1, 6) if k != 5 and ind.re_chain(QCAR, Vc, k, C=float(QCAR.cwear)) > 0]
    assert r.rhp_upper == len(others) + int(float(ref.real) > 0)


def test_mpmath_method_gives_same_roots():
    a = find_roots(TYRE, np.array([50.0, 112.0]), kmax=8)
    b = find_roots(TYRE, np.array([50.0, 112.0]), kmax=8, method="mpmath", dps=50)
    assert b.method == "mpmath" and b.dps == 50 and b.chain_certified.all()
    np.testing.assert_allclose(a.chain, b.chain, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(a.rhp_total, b.rhp_total)


def test_parameter_arrays_broadcast_against_speed():
    kb = np.array([100.0, 147.0, 300.0])
    m = TYRE.replace(kb=kb)
    V = np.array([[90.0], [112.0]])
    r = find_roots(m, V, kmax=8)
    assert r.chain.shape == (2, 3, 9)
    single = find_roots(TYRE.replace(kb=300.0), 90.0, kmax=8)
    np.testing.assert_allclose(r.chain[0, 2], single.chain, atol=1e-15)


def test_thesis_reference_case_112kmh():
    """What the roots say at 112 km/h (the thesis reads 'unstable' from Figs 3.16/3.17, 3.22/3.23)."""
    t = find_roots(TYRE, 112.0, kmax=15)
    assert t.rhp_total == 0                     # tyre model: every root stable
    assert t.chain[5].real == pytest.approx(-2.4005e-6, rel=1e-3)
    q = find_roots(QCAR, 112.0, kmax=15)
    assert q.rhp_total == 2 and q.rhp_upper == 1  # quarter car: the 5-spot root grows
    assert q.unstable[5] and q.chain[5].real == pytest.approx(2.475e-7, rel=1e-3)
    # both against the test's own 30-digit roots of e^(2 pi s) = mu(s)
    assert abs(t.chain[5].real - float(ind.chain_root(TYRE, 112.0, 5).real)) < RE_AGREEMENT
    assert abs(q.chain[5].real - float(ind.chain_root(QCAR, 112.0, 5).real)) < RE_AGREEMENT


def test_bad_arguments():
    with pytest.raises(ValueError, match="kmax"):
        find_roots(TYRE, 100.0, kmax=0)
    with pytest.raises(ValueError, match="speed"):
        find_roots(TYRE, -5.0)
    with pytest.raises(ValueError, match="sigma_max"):
        find_roots(TYRE, 100.0, sigma_max=1e-9)
    with pytest.raises(ValueError, match="method"):
        find_roots(TYRE, 100.0, method="fast")


def test_pole_and_root_straddling_the_region_edge_are_counted():
    """A lightly damped belt: pole at Re s = -0.05006, its root at -0.04988, on either side
    of the region's left edge -0.05.  Their 2*pi of phase lies within ~1e-4 of the edge; the
    contour is seeded at the (exactly known) pole so the count sees it."""
    m = TYRE.replace(kb=16.74775800761634, mb=2.7373340367571113, cb=1393843.5769396836,
                     nu=9.527852662747431e-13, alpha=1.1538511148125385)
    r = find_roots(m, 66.0, kmax=20)
    mech = r.mechanical[np.isfinite(r.mechanical)]
    assert mech.size == 1 and -0.05 < mech[0].real < -0.0498
    assert not r.failed, r.messages
    assert r.region_count == r.roots_found == 43


def test_large_batches_are_blocked_with_identical_results(monkeypatch):
    import stability.roots as R
    kb = np.array([100.0, 147.0, 250.0])
    m = TYRE.replace(kb=kb[:, None])
    V = np.linspace(60, 120, 7)[None, :]
    whole = find_roots(m, V, kmax=8)
    monkeypatch.setattr(R, "BLOCK", 4)          # 21 rows in 6 blocks
    blocked = find_roots(m, V, kmax=8)
    assert blocked.chain.shape == whole.chain.shape == (3, 7, 9)
    np.testing.assert_array_equal(blocked.chain, whole.chain)
    np.testing.assert_array_equal(blocked.rhp_total, whole.rhp_total)
    np.testing.assert_array_equal(blocked.chain_certified, whole.chain_certified)


def _near_axis_speed():
    """A speed where the quarter car's 5-spot root is within ~1e-20 of the axis (independent solve)."""
    return ind.band_edge(QCAR, 5, 105.0, 112.0, xtol=1e-13)


def test_failed_krawczyk_marks_the_root_uncertified_and_the_row_failed(monkeypatch):
    Vc = _near_axis_speed()
    honest = find_roots(QCAR, Vc, kmax=5)
    assert honest.chain_dps[5] == 40 and honest.chain_certified[5] and not honest.failed
    force_krawczyk_failure(monkeypatch)
    r = find_roots(QCAR, Vc, kmax=5)
    assert not r.chain_certified[5] and r.chain_radius[5] == 0.0
    assert r.uncertified >= 1
    # never silently stable: the row is failed and says which root and why
    assert r.failed and not r.converged
    msgs = " ".join(r.messages[()])
    assert "k=5" in msgs and "could not be certified" in msgs
    # the roots that double precision certified on its own are untouched
    assert r.chain_certified[1:5].all()


def test_real_unstable_root_with_negative_cwear():
    """Cwear pinned at -0.5 (capacity falling with load): e^(2 pi s) = mu(s) has a real root
    s > 0.  For real s, mu(s) = 1 - C + C*cr/P(s) is real (eqs. 3.29/3.31, docs/theory/wear-loop.rst)."""
    C, V = -0.5, 50.0
    m = TYRE
    Om = V / 3.6 / m.r

    def f(s):           # the real characteristic equation, written from the theory pages (docs/theory)
        P = m.mb * Om ** 2 * s ** 2 + m.kb * Om * s + m.cb + m.cr
        return math.exp(2 * math.pi * s) - (1 - C + C * m.cr / P)

    assert f(0.0) < 0 < f(1.0)
    s_real = brentq(f, 0.0, 1.0, xtol=1e-16)
    r = find_roots(m, V, kmax=10, cwear=C)
    assert not r.failed, r.messages
    assert r.rhp_real == 1
    assert r.chain[0].imag == 0 and r.chain_certified[0]
    assert r.chain[0].real == pytest.approx(s_real, rel=1e-15)   # measured 2e-16
    # the complex chain: rhp_upper equals the independently solved unstable k
    unstable_k = [k for k in range(1, 11) if ind.re_chain(m, V, k, C=C) > 0]
    assert r.rhp_upper == len(unstable_k)
    assert r.rhp_total == 2 * r.rhp_upper + 1
    # and the oracle's argument principle, which sees every root (chain or not)
    assert ind.rhp_counts(m, V, 10, C=C) == (r.rhp_upper, 1)


@pytest.mark.parametrize("count, words", [("strips", "(Rouche)"), ("contour", "argument principle")])
def test_a_completeness_proof_that_disagrees_fails_the_row(monkeypatch, count, words):
    force_completeness_miscount(monkeypatch)
    r = find_roots(TYRE, np.array([100.0, 105.0]), kmax=6, count=count)
    assert r.failed.all() and not r.converged
    for b in range(2):
        msgs = " ".join(r.messages[(b,)])
        assert words in msgs and "were found" in msgs
