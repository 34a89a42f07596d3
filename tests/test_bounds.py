"""Every bound a bound: the proven sup |Q/D|, real-root count and band crossings (issue 27 item 4).

Each bound against a reference computed here, independently of the code it checks:

* sup |W| on a line (:func:`stability.certificate.rational.line_sup`) against closed-form
  H-infinity norms (a second-order resonance, 1/(2*zeta*sqrt(1 - zeta^2)); a sum of real
  poles; a W whose sup is its limit at infinity), the wear loop's bound on Re s
  (``sup_H``) against a dense mpmath evaluation of mu(j*omega) (tests/independent.py),
  and the undamped tyre's line Re s = UNDAMPED_SIGMA likewise;
* Routh's exact test and the pole inclusions against mpmath's roots;
* the real-root count ``rhp_real`` on a vehicle built to have a pair of close positive
  real roots, against an mpmath count, where a 200-point grid sees no sign change;
* the unit crossings |mu(j*W)| = 1 on a vehicle built to have two crossings 0.004 rad/s
  apart inside one cell of the 40,000-point grid, against mpmath roots; and the same pair
  on one branch of a two-track K;
* the refusal of an unstable K names its pole, and a K with a double undamped pole is
  answered (its counts may fail honestly), not told about kb and ks.
"""
from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest

import independent as ind
from stability import load_preset
from stability.certificate.hurwitz import zeros_left_of
from stability.certificate.rational import SUP_RTOL, disc_bounds, line_sup, zero_inclusions
from stability.certificate.realzeros import real_zeros
from stability.certificate.rounding import certainly_below, horner_majorant, horner_rounding
from stability.characteristic import WearLoopBatch
from stability.errors import ParameterError
from stability.polynomials import polyroots_rows
from stability.roots import find_roots
from stability.tracks import MultiTrackModel
from stability.wearloop.edges import branch_crossings, crossing_grid, unit_crossings
from stability.tracks_roots import TrackSystem
from stability.vehicle import VehicleModel
from stability.wearloop.bound import UNDAMPED_SIGMA, sup_H
from stability.wearloop.contour import count_positive_real_roots

TWO_PI = 2 * math.pi


# ------------------------------------------------------------------ sup |W| on a line
@pytest.mark.parametrize("zeta", [0.9, 0.3, 0.03, 1e-3, 1e-5])
def test_line_sup_of_a_resonance_is_its_closed_form_hinf_norm(zeta):
    """1/(s^2 + 2 zeta s + 1): sup = 1/(2 zeta sqrt(1 - zeta^2)) (zeta < 1/sqrt 2), else 1 at 0."""
    exact = 1 / (2 * zeta * math.sqrt(1 - zeta ** 2)) if zeta < 1 / math.sqrt(2) else 1.0
    Q, D = np.array([[1.0, 0.0, 0.0]]), np.array([[1.0, 2 * zeta, 1.0]])
    coarse = np.array([[0.0, 0.5, 0.9, 2.0]])          # no start near the resonance
    bound, sampled = line_sup(Q, D, [0.0], coarse)
    assert exact <= bound[0] <= exact * (1 + 2 * SUP_RTOL)
    assert sampled[0] <= exact * (1 + 1e-12)


def test_line_sup_covers_the_tail_and_real_poles():
    """(2s + 1)/(s + 1): |W(j w)| rises to 2 as w -> inf; 1/(s + 1) + 1/(s + 3): sup 4/3 at 0."""
    b, _ = line_sup(np.array([[1.0, 2.0]]), np.array([[1.0, 1.0]]), [0.0], np.array([[0.0, 1.0, 10.0]]))
    assert 2.0 <= b[0] <= 2.0 * (1 + 2 * SUP_RTOL)
    Q = np.array([[4.0, 2.0, 0.0]])                   # (s + 3) + (s + 1)
    D = np.array([[3.0, 4.0, 1.0]])
    b, _ = line_sup(Q, D, [0.0], np.array([[0.0, 1.0, 5.0]]))
    assert 4 / 3 <= b[0] <= 4 / 3 * (1 + 2 * SUP_RTOL)
    # off the axis: on Re s = 1 the sup of 1/(s + 1) is 1/2 (at Im s = 0)
    b, _ = line_sup(np.array([[1.0, 0.0]]), np.array([[1.0, 1.0]]), [1.0], np.array([[0.0, 3.0]]))
    assert 0.5 <= b[0] <= 0.5 * (1 + 2 * SUP_RTOL)


def test_disc_bounds_hold_against_mpmath():
    """sup |W|, |W'|, |W''| on discs: no mpmath sample on the disc exceeds the bounds."""
    rng = np.random.default_rng(3)
    Q = np.array([2.0, -1.0, 0.5, 0.1])
    D = np.array([5.0, 1.0, 2.0, 1.0])
    Wm = lambda s: mpmath.polyval(Q[::-1].tolist(), s) / mpmath.polyval(D[::-1].tolist(), s)
    for _ in range(20):
        s0 = complex(rng.normal(), 3 * rng.normal())
        rho = 0.2 * rng.random()
        b0, b1, b2 = (float(x) for x in disc_bounds(Q, D, s0, rho, 3))
        for t in np.linspace(0, 2 * math.pi, 41)[:-1]:
            for f in (0.3, 1.0):
                z = mpmath.mpc(s0 + f * rho * np.exp(1j * t))
                assert abs(Wm(z)) <= b0
                assert abs(mpmath.diff(Wm, z)) <= b1
                assert abs(mpmath.diff(Wm, z, 2)) <= b2


@pytest.mark.parametrize("preset", ["thesis-tyre", "thesis-quarter-car"])
def test_sup_H_bounds_a_dense_mpmath_evaluation(preset):
    """Re s <= ln(1 + sup|mu - 1|)/(2 pi): the bound is not below mpmath's mu on a dense axis grid."""
    m = load_preset(preset)
    V = 80.0
    bound, unstable = sup_H(WearLoopBatch(m, np.array([V])))
    assert not unstable[0]
    # dense in log frequency, and very dense around the resonances (the poles of K, normalised s)
    poles = WearLoopBatch(m, np.array([V])).mechanical_poles()[0]
    pts = list(np.geomspace(1e-3, 1e3, 1000))
    for p in poles[poles.imag > 0]:
        pts += list(p.imag + abs(p.real) * np.linspace(-4, 4, 801))
    with mpmath.workdps(30):
        sup = max(abs(ind.wear_multiplier(m, V, mpmath.mpc(0, w)) - 1) for w in pts)
        ref = float(mpmath.log1p(sup) / (2 * mpmath.pi))
    assert ref <= bound[0] <= ref * (1 + 2 * SUP_RTOL)


def test_undamped_tyre_bound_on_its_line_is_proven():
    """kb = 0: the poles lie on the axis (Routh: not left of 0, left of the line), and the bound
    of the line Re s = UNDAMPED_SIGMA holds against mpmath there."""
    m = load_preset("thesis-tyre").replace(kb=0.0)
    V = 60.0
    sysm = WearLoopBatch(m, np.array([V]))
    D = sysm.physical_coefficients()[0]
    x = float(sysm.Omega[0]) * UNDAMPED_SIGMA
    assert not zeros_left_of(D, 0.0) and zeros_left_of(D, x)
    bound, unstable = sup_H(sysm)
    assert not unstable[0] and bound[0] >= UNDAMPED_SIGMA
    p = sysm.mechanical_poles()[0]
    w0 = float(np.max(p.imag))
    with mpmath.workdps(30):
        pts = [w0 + d for d in np.concatenate([np.linspace(-0.05, 0.05, 1001), np.linspace(-5, 5, 801)])]
        sup = max(abs(ind.wear_multiplier(m, V, mpmath.mpc(UNDAMPED_SIGMA, w)) - 1) for w in pts)
        ref = float(mpmath.log1p(sup) / (2 * mpmath.pi))
    assert ref <= bound[0]


# ------------------------------------------------------------------ exact and inclusion tests
def test_routh_and_inclusions_agree_with_mpmath_roots():
    """Random real polynomials: Routh's exact verdict and the inclusion discs against mpmath.polyroots."""
    rng = np.random.default_rng(11)
    for _ in range(150):
        d = int(rng.integers(1, 7))
        z = rng.normal(size=d) + 1j * rng.normal(size=d) * (rng.random(d) < 0.6)
        z = np.concatenate([z[z.imag != 0], np.conj(z[z.imag != 0]), z[z.imag == 0].real])
        c = np.real(np.poly(z))[::-1]                    # ascending, real
        with mpmath.workdps(40):
            exact = [complex(r) for r in mpmath.polyroots(c[::-1].tolist(), maxsteps=200, extraprec=200)]
        x = float(rng.normal() * 0.5)
        assert zeros_left_of(c, x) == all(r.real < x for r in exact)
        approx = polyroots_rows(c[None, :])
        rad = zero_inclusions(c[None, :], approx)[0]
        for a, r in zip(approx[0], rad):
            if np.isfinite(r):                           # a proven disc holds a true zero
                assert min(abs(a - e) for e in exact) <= r


def test_horner_rounding_bounds_the_actual_error():
    """|fl(p(s)) - p(s)| against mpmath, for polynomials of mixed signs and large points."""
    rng = np.random.default_rng(5)
    for _ in range(200):
        c = rng.normal(size=int(rng.integers(2, 9))) * 10.0 ** rng.integers(-3, 4)
        s = complex(rng.normal() * 10 ** rng.uniform(-2, 3), rng.normal() * 10 ** rng.uniform(-2, 3))
        val = np.polynomial.polynomial.polyval(s, c)
        with mpmath.workdps(60):
            ref = mpmath.polyval(c[::-1].tolist(), mpmath.mpc(s))
            err = float(abs(mpmath.mpc(val) - ref))
        assert err <= horner_rounding(horner_majorant(c, s), c.size - 1)


def test_certainly_below_accounts_for_both_sides():
    """Equal or rounding-close sides are not 'below'; NaN never is; a clear gap is."""
    assert not certainly_below(1.0, 1.0)
    assert not certainly_below(1.0, 1.0 + 1e-15)
    assert certainly_below(1.0, 1.0 + 1e-10)
    assert not certainly_below(np.nan, 1.0) and not certainly_below(0.0, np.nan)
    assert certainly_below(-np.inf, 0.0) and not certainly_below(0.0, -np.inf)


def test_real_zeros_isolates_a_close_pair_and_refuses_a_double_root():
    """(x - 1.05)(x - 1.0501)(x - 3.1) on [0, 4]: three zeros, each alone in its segment; a double
    zero, a pair closer than its rounding bound allows, a zero on a segment end (x = 3, the
    midpoint of [2, 4]): not proven (-1)."""
    def data_of(roots):
        def data(c, h, rows):
            c = np.asarray(c, float)
            f0 = np.prod([c - r for r in roots], axis=0)
            f1 = sum(np.prod([c - r for j, r in enumerate(roots) if j != i], axis=0) for i in range(len(roots)))
            M2 = 6 * (np.abs(c) + h + 4) ** (len(roots) - 2)           # |f''| <= n(n-1)(|x| + 4)^(n-2)
            return f0, f1, 1e-14 * (1 + np.abs(c)) ** 3, 1e-14 * (1 + np.abs(c)) ** 2, M2
        return data
    roots = [1.05, 1.05 + 1e-4, 3.1]              # not on a segment end (there: not proven)
    res = real_zeros(data_of(roots), np.array([0.0]), np.array([4.0]))
    assert res.count.tolist() == [3]
    for r in roots:
        assert sum(lo < r < hi for lo, hi in zip(res.lo, res.hi)) == 1
    for bad in ([2.1, 2.1], [1.05, 1.05 + 1e-9], [1.05, 3.0]):
        assert real_zeros(data_of(bad), np.array([0.0]), np.array([4.0])).count.tolist() == [-1]


# ------------------------------------------------------------------ rhp_real: a close pair
def _real_pair_vehicle():
    """K = kinf (l - 1)(l - 3)/((l + 1)(l + 1.5)), Cwear 0.5: mu(s) rises above e^(2 pi s) on a
    short interval at the speed just above the tangency (two close positive real roots)."""
    a, b, p, q, C = 1.0, 3.0, 1.0, 1.5, 0.5
    num = 1e5 * np.polymul([1, -a], [1, -b])
    den = np.polymul([1, p], [1, q])
    v = VehicleModel(num=tuple(num), den=tuple(den), Fn0=4000.0)
    G = lambda lam: (lam - a) * (lam - b) / ((lam + p) * (lam + q))
    s = np.linspace(1e-6, 0.05, 100001)
    lo, hi = 50.0, 2000.0                    # tangency rotation speed: min_s F = 0
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if (np.expm1(TWO_PI * s) + C * G(mid * s)).min() < 0 else (mid, hi)
    Om = hi * 1.0001
    return v, C, G, Om, Om * v.r * 3.6


def test_rhp_real_counts_a_close_pair_of_positive_real_roots():
    v, C, G, Om, V = _real_pair_vehicle()
    sysm = WearLoopBatch(v, np.array([V]), cwear=C)
    count = count_positive_real_roots(sysm, np.array([0.0]), np.array([0.2]))
    # the independent count: F(s) = e^(2 pi s) - 1 + C*G(Omega*s) in mpmath, its sign changes
    # on a grid fine enough for the pair, each root then polished by findroot
    with mpmath.workdps(30):
        Om_m = mpmath.mpf(float(sysm.Omega[0]))
        F = lambda x: mpmath.expm1(2 * mpmath.pi * x) + C * G(Om_m * x)
        s = np.linspace(1e-9, 0.2, 2001)
        dip = float(s[np.argmin(np.expm1(TWO_PI * s) + C * G(float(sysm.Omega[0]) * s))])
        xs = [mpmath.mpf(x) for x in np.unique(np.concatenate([s, np.linspace(dip - 2e-4, dip + 2e-4, 20001)]))]
        fs = [F(x) for x in xs]
        brackets = [(xs[i], xs[i + 1]) for i in range(len(xs) - 1) if fs[i] * fs[i + 1] < 0]
        roots = [mpmath.findroot(F, br, solver="anderson") for br in brackets]
    assert len(roots) == 2 and float(roots[1] - roots[0]) < 1e-3
    assert count.tolist() == [len(roots)]
    # a 200-point geometric grid (the count of the past) sees no sign change across the pair
    grid = np.geomspace(0.2 * 1e-12, 0.2, 200)
    with mpmath.workdps(30):
        signs = [mpmath.sign(F(mpmath.mpf(x))) for x in grid]
    assert all(sg == signs[0] for sg in signs)


# ------------------------------------------------------------------ unit crossings: a close pair
def _close_pair_K(w_lo=100.0, w_hi=1000.0):
    """An even numerator with zeros W1 < W2 0.004 rad/s apart inside one grid cell near 500 rad/s,
    over five real poles (no resonance ladder): Re K(j W) = 0 at W1, W2."""
    W = np.geomspace(w_lo, w_hi, 40000)
    i = np.searchsorted(W, 500.0)
    mid = 0.5 * (W[i] + W[i + 1])
    W1, W2 = mid - 0.002, mid + 0.002
    p = np.array([1e4, 1.1e4, 1.2e4, 1.3e4, 1.4e4])
    den = np.poly(-p)
    num = 1e5 * np.prod(p) / (W1 ** 2 * W2 ** 2) * np.polymul([1, 0, W1 ** 2], [1, 0, W2 ** 2])
    return num, den, W1, W2


def test_unit_crossings_find_two_crossings_between_grid_points():
    num, den, W1, W2 = _close_pair_K()
    v = VehicleModel(num=tuple(num), den=tuple(den), Fn0=4000.0)
    sysm = WearLoopBatch(v, np.array([50.0]))
    W, wt = crossing_grid(sysm, 100.0, 1000.0)
    j = np.searchsorted(W, W1)
    assert W[j - 1] < W1 and W2 < W[j]                 # both inside one cell of the grid
    phi_grid = 2 * wt.real + np.abs(wt) ** 2            # |mu|^2 - 1 from the grid's own wear term
    assert np.sign(phi_grid[j - 1]) == np.sign(phi_grid[j])   # so the grid sees no sign change
    Wc, _ = unit_crossings(sysm, 100.0, 1000.0)
    found = Wc[(Wc > W[j - 1]) & (Wc < W[j])]
    # mpmath: |1 - kappa*K(jW)|^2 - 1 = 0 from the coefficients, near W1 and W2
    kap = float(v.kappa)
    with mpmath.workdps(40):
        K = lambda w: mpmath.polyval(num.tolist(), 1j * w) / mpmath.polyval(den.tolist(), 1j * w)
        phi = lambda w: abs(1 - kap * K(w)) ** 2 - 1
        ref = [float(mpmath.findroot(phi, (mpmath.mpf(x) - 1e-3, mpmath.mpf(x) + 1e-3), solver="anderson"))
               for x in (W1, W2)]
    assert found.size == 2
    np.testing.assert_allclose(found, ref, rtol=1e-10)     # Re K of the expanded num: 1e-6 relative


def test_branch_crossings_find_a_close_pair_on_one_branch():
    """diag(K11, K22): the branch of K11 has two unit crossings inside one grid cell (a shallow
    dip of Re K11 next to a damped resonance), found and equal to mpmath's; K22 has none."""
    sig, w0, u = 5.0, 500.0, 0.75
    r = 1e7 * np.exp(1j * (np.arctan(2 * u / (1 - u * u)) + np.pi))   # dip minimum at w0 + u*sig
    p = -sig + 1j * w0
    kap = 6e-11
    Kres = lambda W: r / (1j * W - p) + np.conj(r) / (1j * W - np.conj(p))
    phi = lambda W, k0: -2 * kap * (k0 + Kres(W)).real + kap ** 2 * np.abs(k0 + Kres(W)) ** 2
    Wf = w0 + np.linspace(0.3, 1.2, 200001) * sig
    lo, hi = 0.0, 1e7
    for _ in range(200):                    # k0 where max phi is just above 0: a close pair
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if phi(Wf, mid).max() > 1e-9 * kap * 1e7 / sig else (lo, mid)
    k0 = lo
    den = [1.0, 2 * sig, sig ** 2 + w0 ** 2]
    num = [k0, k0 * 2 * sig + 2 * r.real, k0 * (sig ** 2 + w0 ** 2) - 2 * (r * np.conj(p)).real]
    m = MultiTrackModel.from_coefficients([[num, [0.0]], [[0.0], [1e5]]], [[den, [1.0]], [[1.0], [1.0]]],
                                          radius=[0.3, 0.3], kappa=[kap, kap])
    sysm = TrackSystem(m)
    W, nu, cross = branch_crossings(sysm, 100.0, 1000.0)
    pos = Wf[phi(Wf, k0) > 0]
    j = np.searchsorted(W, pos.min())
    assert W[j - 1] < pos.min() and pos.max() < W[j]  # the pair lies inside one grid cell
    with mpmath.workdps(40):
        Km = lambda w: (mpmath.polyval(num, 1j * w) / mpmath.polyval(den, 1j * w))
        ph = lambda w: abs(1 - kap * Km(w)) ** 2 - 1
        ref = [float(mpmath.findroot(ph, (mpmath.mpf(x) - 2e-4, mpmath.mpf(x) + 2e-4), solver="anderson"))
               for x in (pos.min(), pos.max())]
    found = sorted(c[0] for c in cross if W[j - 1] < c[0] < W[j])
    assert len(found) == 2
    np.testing.assert_allclose(found, ref, rtol=1e-10)


# ------------------------------------------------------------------ issue 30: the message
def test_an_unstable_K_is_refused_by_its_pole_not_by_kb():
    """A vehicle pole at 0.5 + 1e9 j rad/s (within the vehicle's own tolerance, right of the line):
    the refusal names the pole; kb and ks, which a vehicle does not have, are not named."""
    v = VehicleModel(num=(1e5, -1e5, 1e5 * (0.25 + 1e18)), den=(1.0, -1.0, 0.25 + 1e18), Fn0=4000.0)
    with pytest.raises(ParameterError) as err:
        find_roots(v, [50.0], kmax=5)
    msg = str(err.value)
    assert "pole" in msg and "rad/s" in msg and "1e+09" in msg and "kb" not in msg


def test_a_double_undamped_pole_is_answered_not_refused():
    """(l^2 + 300^2)^2: the computed poles stray right of the axis by rounding (1e-11 |p|); Routh's
    exact test proves them left of the line Re s = UNDAMPED_SIGMA, so the roots are computed;
    where a count cannot be proven the row fails with its reason (never "kb must be > 0")."""
    w = 300.0
    den = np.polymul([1, 0, w * w], [1, 0, w * w])
    num = np.polyadd(1e5 * den, [0, 0, 0, 1e9, 0])
    v = VehicleModel(num=tuple(num), den=tuple(den), Fn0=4000.0)
    r = find_roots(v, [50.0, 80.0], kmax=10)
    assert r.sigma_bound.min() >= UNDAMPED_SIGMA
    for b in np.flatnonzero(r.failed):
        assert r.messages[(int(b),)] and not any("kb" in m for m in r.messages[(int(b),)])
