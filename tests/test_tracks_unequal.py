"""Unequal radii through the general engine (issue 21 item 4): roots, certificates, counts, detuning.

The references here are written out independently: the wheelset's determinant from its
receptances (docs/theory/tracks.rst) and a state-space K's determinant from A, B, C, D,
both in mpmath; the first-order detuning is the implicit-function derivative
ds/d(r_2) = -(dF/dr_2)/(dF/ds) of that determinant.
"""
import mpmath
import numpy as np
import pytest

from stability import ParameterError
from stability.errors import CertificationError
from stability.status import Status
from stability.tracks import MultiTrackModel, railway_wheelset, two_rib_tyre

import independent as ind

mp = mpmath.mpf
H = "0.01e-3"          # the wheelset's tread wear rate, m per 1000 km


def _wheelset_K(lam):
    """The wheelset's K(lambda) [N/m] from its receptances (mpmath), as docs/theory/tracks.rst."""
    Rw = mpmath.matrix(2, 2)
    for (a, b), mass, f, z in (((1, 1), 1800, 6, "0.2"), ((1, -1), 1780, 8, "0.2"),
                               ((1, 1), 520, 82, "0.01"), ((1, -1), 610, 155, "0.01")):
        om = 2 * mpmath.pi * f
        g = 1 / (mass * (lam ** 2 + 2 * mp(z) * om * lam + om ** 2))
        Rw += mpmath.matrix([[a * a * g, a * b * g], [b * a * g, b * b * g]])
    kp, kb = mp("1.5e8") + mp("5e4") * lam, mp("1e8") + mp("8e4") * lam
    rr = 1 / (150 * lam ** 2 + kp * (160 * lam ** 2 + kb) / (160 * lam ** 2 + kp + kb))
    return (mpmath.eye(2) / mp("1.4e9") + Rw + rr * mpmath.eye(2)) ** -1


def _wheelset_kappa(r):
    """Archard's kappa = U0/Fn0 of a wheel of radius r [m/N] (h mm per 1000 km, Fn0 = 70 kN)."""
    return mp(H) * 2 * mpmath.pi * r / mp("1e6") / mp("70e3")


def _wheelset_det(s, V, r2, r1="0.46"):
    """det(I - M(s) E(s)) of the wheelset from its receptances (mpmath), time by wheel 1's rotation."""
    r1, r2 = mp(r1), mp(r2)
    rho = [mp(1), r2 / r1]
    K = _wheelset_K(s * mp(V) / mp("3.6") / r1)
    kap = [_wheelset_kappa(r) for r in (r1, r2)]
    M = mpmath.eye(2) - mpmath.matrix([[kap[i] * K[i, j] for j in range(2)] for i in range(2)])
    E = mpmath.diag([mpmath.exp(-2 * mpmath.pi * x * s) for x in rho])
    return mpmath.det(mpmath.eye(2) - M * E)


def _ss_det(s, model, V, radii):
    """det(I - M(s) E(s)) with K = C (lambda I - A)^-1 B + D from A, B, C, D (mpmath)."""
    return ind.tracks_det(*model.state_space(), model.kappa, radii, V, s)


def _ribs(radii):
    """The two-rib tyre's K (rib_split 0.3) on tracks of the given radii, kappa fixed."""
    t = two_rib_tyre(rib_split=0.3)
    return MultiTrackModel.from_state_space(*t.state_space(), radius=list(radii), kappa=list(t.kappa))


def _columns(r, model, kmax, field="branch_roots"):
    """Each chain's root (ordered by Im s, as chain_starts): cell (own spot number, track) of the RootSet."""
    from stability.tracks_unequal import chain_starts
    _, track, n_own = chain_starts(model.rho, kmax)
    return getattr(r, field)[:, n_own, track], track, n_own


def test_wheelset_roots_solve_the_receptance_determinant():
    from stability.tracks_unequal import unequal_roots
    w = railway_wheelset(dr=1e-3)
    r = unequal_roots(w, [200.0], 40).check()
    assert r.status[0] is Status.OK and r.chain_certified.all() and r.complete.all()
    cols, track, n_own = _columns(r, w, 40)
    radius = _columns(r, w, 40, "branch_radius")[0]
    with mpmath.workdps(40):
        for c in (0, 1, 2, 3, 34, 35, 80, 81):       # the real roots, orders 1, 17 and 40 of both wheels
            s = cols[0, c]
            z = mpmath.findroot(lambda x: _wheelset_det(x, 200, "0.461"), mpmath.mpc(s.real, s.imag))
            err = abs(complex(z) - s)
            assert err < 1e-13 * (1 + abs(s)) and err < radius[0, c], (c, s, err)
            assert np.sign(float(z.real)) == np.sign(s.real)
    # labels: each root's own wheel counts its own spot number round(Im s * rho_i); track 1's is round(Im s)
    spots = cols[0].imag[:, None] * r.rho[None, :]
    own = np.rint(spots[np.arange(track.size), track]).astype(int)
    assert (own == n_own).all()
    np.testing.assert_allclose(r.rho, [1.0, 0.461 / 0.46], rtol=1e-15)


def test_state_space_model_roots_solve_the_A_B_C_D_determinant():
    from stability.tracks_unequal import unequal_roots
    radii = (0.3, 0.303)
    model = _ribs(radii)
    r = unequal_roots(model, [100.0], 6).check()
    cols = _columns(r, model, 6)[0][0]
    radius = _columns(r, model, 6, "branch_radius")[0][0]
    with mpmath.workdps(40):
        for c, s in enumerate(cols):
            z = mpmath.findroot(lambda x: _ss_det(x, model, 100, radii), mpmath.mpc(s.real, s.imag))
            err = abs(complex(z) - s)
            assert err < 1e-13 * (1 + abs(s)) and err < radius[c], (c, s, err)


def test_loop_form_has_the_state_space_form_zeros():
    from stability.delay import count_rectangles, delay_roots
    from stability.tracks_roots import delay_problem
    from stability.tracks_unequal import loop_problem, unequal_roots
    model = _ribs((0.3, 0.303))
    lp, sp = loop_problem(model, 100.0), delay_problem(model, 100.0)
    assert lp.n == 2 and sp.n > 2                          # m x m against (npoles + m) x (npoles + m)
    rects = [(-0.05, 0.05, 0.5, 1.5), (-0.05, 0.05, 4.5, 5.5), (-0.05, 0.05, 5.5, 6.5)]
    a, b = count_rectangles(lp, rects), count_rectangles(sp, rects)
    assert a.ok.all() and b.ok.all() and (a.count == b.count).all() and (a.count == 2).all()
    ref = delay_roots(lp, (-1e-2, 1e-2, 4.5, 5.5))
    r = unequal_roots(model, [100.0], 6)
    cols = _columns(r, model, 6)[0][0]
    sel = (cols.imag > 4.5) & (cols.imag < 5.5)
    assert ref.complete and ref.count == 2 == sel.sum()
    np.testing.assert_allclose(np.sort_complex(ref.roots), np.sort_complex(cols[sel]), atol=1e-13)


def test_equal_radii_limit_and_first_order_detuning():
    from stability.roots import find_roots
    from stability.tracks_unequal import unequal_roots
    V, kmax, r1 = 100.0, 6, 0.3
    eq = _ribs((r1, r1))
    a = find_roots(eq, [V], kmax)
    b = unequal_roots(eq, [V], kmax)
    assert b.complete.all()
    z0 = _columns(b, eq, kmax)[0][0]
    np.testing.assert_allclose(np.sort_complex(z0[z0.imag > 0.5]),
                               np.sort_complex(a.chain[0, 1:].ravel()), atol=1e-14)
    # r_2 -> r_1: the roots move at the rate ds/dr_2 = -(dF/dr_2)/(dF/ds) of the mpmath determinant
    # (central difference over r_2 = r_1 -+ dr: the second order cancels)
    dr = 1e-9
    moved = []
    for r2 in (r1 + dr, r1 - dr):
        m2 = _ribs((r1, r2))
        c = unequal_roots(m2, [V], kmax)
        assert c.complete.all()
        zc = _columns(c, m2, kmax)[0][0]
        near = np.argmin(np.abs(zc[None, :] - z0[:, None]), axis=1)   # columns swap at r_2 = r_1
        assert np.unique(near).size == near.size
        moved.append(zc[near])
    rate_fd = (moved[0] - moved[1]) / (2 * dr)
    with mpmath.workdps(40):
        for j in np.flatnonzero(z0.imag > 0.5):
            s0 = mpmath.findroot(lambda x: _ss_det(x, eq, V, (r1, r1)), mpmath.mpc(z0[j].real, z0[j].imag))
            F_r = mpmath.diff(lambda x: _ss_det(s0, eq, V, (r1, r1 + x)), 0)
            F_s = mpmath.diff(lambda x: _ss_det(x, eq, V, (r1, r1)), s0)
            rate = complex(-F_r / F_s)
            assert abs(rate_fd[j] - rate) < 2e-4 * abs(rate), (j, rate_fd[j], rate)


def test_detuning_growth_from_equal_radii_to_millimetres():
    from stability.tracks_unequal import detuning_growth
    dr = np.concatenate([[0.0], np.geomspace(1e-13, 3e-3, 9)])
    d = detuning_growth(railway_wheelset(), 200.0, 20, dr)
    assert d["certified"].all()
    g = d["growth_per_rev"]                               # (dr, track): the roots near order 20
    # equal radii: the coupled pair of the receptance determinant
    with mpmath.workdps(40):
        z = {complex(mpmath.findroot(lambda x: _wheelset_det(x, 200, "0.46"), mpmath.mpc(0, y)))
             for y in (20 - 1e-7, 20 + 1e-7)}
    pair = np.sort(np.expm1(2 * np.pi * np.array([x.real for x in z])))
    assert pair.size == 2 and pair[1] - pair[0] > 1e-9
    np.testing.assert_allclose(np.sort(g[0]), pair, rtol=1e-7)
    np.testing.assert_allclose(np.sort(g[1]), pair, rtol=1e-5)    # continuous at r_2 -> r_1
    # detuning decouples the wheels: wheel 1's root rises, wheel 2's falls, each monotonically
    assert np.all(np.diff(g[1:, 0]) >= -1e-16) and np.all(np.diff(g[1:, 1]) <= 1e-16)
    assert g[-1, 0] > pair[0] and g[-1, 1] < pair[0]
    # a few millimetres apart: each wheel's own one-track loop e^(2 pi rho_i s) = 1 - kappa_i K_ii
    with mpmath.workdps(30):
        r1, r2 = mp("0.46"), mp("0.46") + mp("3e-3")
        for t, r in enumerate((r1, r2)):
            rho = r / r1

            def one(x, t=t, r=r, rho=rho):
                """Wheel t's one-track loop (mpmath), the other wheel held still."""
                return mpmath.exp(2 * mpmath.pi * rho * x) - 1 + _wheelset_kappa(r) * _wheelset_K(
                    x * 200 / mp("3.6") / r1)[t, t]
            s1 = mpmath.findroot(one, mpmath.mpc(0, 20 / rho))
            assert g[-1, t] == pytest.approx(float(mpmath.expm1(2 * mpmath.pi * s1.real)), rel=1e-4)
    np.testing.assert_allclose(d["spots"][1:, 1, 1], 20.0, rtol=1e-6)    # wheel 2's own order stays 20


def test_strip_counts_are_the_roots_found_and_a_lost_root_is_caught(monkeypatch):
    import stability.tracks_unequal as tu
    w = railway_wheelset(dr=1e-3)
    r = tu.unequal_roots(w, [150.0, 320.0], 30)
    assert r.complete.all() and (r.strip_counts == r.strip_found).all() and (r.strip_counts >= 0).all()
    nroots = np.isfinite(r.branch_roots).sum(axis=(1, 2))
    assert (r.strip_counts.sum(axis=1) == nroots).all()           # every root in one strip, no other zero
    assert r.sigma_min < 0 and (r.sigma_max > 0).all()
    starts = tu.chain_starts

    def lose_one(rho, kmax):
        """The chain starts without track 2's order-7 zero."""
        b, t, n = starts(rho, kmax)
        keep = ~((t == 1) & (n == 7))
        return b[keep], t[keep], n[keep]
    monkeypatch.setattr(tu, "chain_starts", lose_one)
    bad = tu.unequal_roots(w, [150.0], 30)
    assert bad.status[0] is Status.INCOMPLETE and not bad.complete[0]
    j = int(np.flatnonzero(bad.strip_counts[0] != bad.strip_found[0])[0])
    assert j == 7 and bad.strip_counts[0, j] == 2 and bad.strip_found[0, j] == 1   # strip j: j - 1/2 < Im s < j + 1/2
    assert [f.reason for f in bad.failures[(0,)]] == [tu.Reason.COUNT_MISMATCH]
    with pytest.raises(CertificationError, match="150 km/h"):
        bad.check()


def test_map_band_edges_change_the_sign_of_the_receptance_roots():
    from stability.sweep import stability_map
    tm = stability_map(railway_wheelset(dr=1e-3), 160, 180, dv=2.0, kmax=4)
    assert not tm.failed_velocities and tm.bands
    closed = [b for b in tm.bands if not b.open_from][:2]
    assert closed
    with mpmath.workdps(30):
        for b in closed:
            signs = []
            for v in (b.v_from - 1e-3, b.v_from + 1e-3):
                z = mpmath.findroot(lambda x: _wheelset_det(x, v, "0.461"),
                                    mpmath.mpc(0, b.s_peak.imag))
                signs.append(np.sign(float(z.real)))
            assert signs == [-1.0, 1.0], (b, signs)
    for b in tm.bands:
        assert b.k == round(b.s_peak.imag) and len(b.spots) == 2


def _wheelset_det_patch(s, V, r2, a, r1="0.46", pressure="uniform"):
    """As :func:`_wheelset_det` with each wheel's patch filter, z = (a/r_1)*s: F = sinh(z)/z
    (uniform pressure) or 3 (z cosh z - sinh z)/z^3 (parabolic; call at enough digits for z)."""
    r1, r2 = mp(r1), mp(r2)
    rho = [mp(1), r2 / r1]
    K = _wheelset_K(s * mp(V) / mp("3.6") / r1)
    z = mp(a) / r1 * s
    F = (mpmath.sinh(z) / z if pressure == "uniform"
         else 3 * (z * mpmath.cosh(z) - mpmath.sinh(z)) / z ** 3)
    kap = [_wheelset_kappa(r) for r in (r1, r2)]
    M = mpmath.eye(2) - mpmath.matrix([[kap[i] * F * K[i, j] * F for j in range(2)] for i in range(2)])
    E = mpmath.diag([mpmath.exp(-2 * mpmath.pi * x * s) for x in rho])
    return mpmath.det(mpmath.eye(2) - M * E)


@pytest.mark.slow
def test_patched_roots_solve_the_determinant_with_the_patch_filter_and_the_locus_counts_them():
    from stability.locus import encirclement_locus
    from stability.tracks_unequal import loop_problem, unequal_roots
    w = railway_wheelset(dr=1e-3, patch_length=0.012)           # a = 6 mm on both wheels
    r = unequal_roots(w, [200.0], 8).check()
    loc = encirclement_locus(w, 200.0, 8.5)                     # its own proven phase steps on det Z
    assert loc.omega_max < 8.5 + 0.5 and loc.winding == 2 * r.rhp_upper[0] + r.rhp_real[0] > 0
    point = unequal_roots(railway_wheelset(dr=1e-3), [200.0], 8)
    moved = np.abs(r.roots[0, 2:] - point.roots[0, 2:]) / np.abs(point.roots[0, 2:].real)
    assert np.all(moved > 1e-5)                                           # the patch moves every root
    # strip 0 holds the two real roots and the row/column factors' zero of order 4 at s = 0
    assert r.strip_counts[0, 0] == r.strip_found[0, 0] == 6 and loop_problem(w, 200.0).n == 2
    with mpmath.workdps(40):
        for c in (0, 1, 2, 3, 16, 17):
            s = r.roots[0, c]
            z = mpmath.findroot(lambda x: _wheelset_det_patch(x, 200, "0.461", "0.006"),
                                mpmath.mpc(s.real, s.imag))
            err = abs(complex(z) - s)
            assert err < 1e-13 * (1 + abs(s)) and err < r.radius[0, c], (c, s, err)


def test_refusals_by_name():
    from stability.tracks_unequal import loop_problem, unequal_roots
    # a defective A (a Jordan block) has no partial fractions: a patch cannot be written then
    A = np.array([[-100.0, 1, 0, 0], [0, -100, 0, 0], [0, 0, -50, 0], [0, 0, 0, -70]])
    B = np.array([[0, 0], [1e5, 0], [1e5, 1e5], [0, 1e5]])
    C = np.array([[1.0, 0, 1, 0], [0, 1, 0, 1]])
    m = MultiTrackModel.from_state_space(A, B, C, 1e5 * np.eye(2), radius=[0.3, 0.301], kappa=[1e-12, 1e-12],
                                         patch_length=0.02)
    for f in (lambda: unequal_roots(m, [100.0], 5), lambda: loop_problem(m, 100.0)):
        with pytest.raises(ParameterError, match="patch_length"):
            f()
    with pytest.raises(ParameterError, match="kmax"):
        unequal_roots(railway_wheelset(dr=1e-3), [200.0], 0)


# ---------------------------------------------------------------- the direct form det Z (issue 27)
A_PATCH = 0.5 * 0.012 / 0.46        # the window a/r_1 [rad] of a 12 mm patch on wheel 1's radius


def _modal_det_Z(model, s, Om, a, pressure):
    """det Z(s) in mpmath from the model's own partial fractions (its modal data taken exactly):
    Z = diag(expm1(2 pi rho_i s)) + diag(kappa) F K(Om s) F, F the patch filter of window a."""
    p, CV, WB = model._modal
    D = model.state_space()[3]
    m = D.shape[0]
    lam = mp(float(Om)) * s
    K = mpmath.matrix([[mpmath.mpf(float(D[i, j])) for j in range(m)] for i in range(m)])
    for n in range(p.size):
        g = 1 / (lam - mpmath.mpc(complex(p[n])))
        for i in range(m):
            for j in range(m):
                K[i, j] += mpmath.mpc(complex(CV[i, n])) * mpmath.mpc(complex(WB[n, j])) * g
    z = mp(a) * s
    F = (mpmath.sinh(z) / z if pressure == "uniform"
         else 3 * (z * mpmath.cosh(z) - mpmath.sinh(z)) / z ** 3)
    rho = [mp(float(x)) for x in model.rho]
    kap = [mp(float(x)) for x in model.kappa]
    Z = mpmath.matrix([[kap[i] * F * K[i, j] * F for j in range(m)] for i in range(m)])
    for i in range(m):
        Z[i, i] += mpmath.expm1(2 * mpmath.pi * rho[i] * s)
    return mpmath.det(Z)


@pytest.mark.parametrize("pressure", ["uniform", "parabolic"])
def test_direct_form_and_its_rounding_bound_against_mpmath_determinants(pressure):
    """det Z in double precision is within its own rounding bound of an mpmath det Z of the same
    partial fractions, decides on every disc circle without mpmath, and its mpmath values are
    within theirs; it equals the receptance determinant times e^(2 pi (rho_1 + rho_2) s)."""
    from stability.certificate.rounding import RESOLVE
    from stability.tracks_unequal import unequal_roots
    from stability.unequal_eval import TrackDeterminant
    V = 260.0
    w = railway_wheelset(dr=1e-3, patch_length=0.012, patch_pressure=pressure)
    Om = float(w.Omega(V))
    f = TrackDeterminant(w, [A_PATCH, A_PATCH], Om)
    r = unequal_roots(w, [V], 40)
    assert r.complete[0] and r.chain_certified.all()
    k = [0, 1, 13, 27, 40]
    s0 = r.branch_roots[0, k].ravel()
    rad = r.branch_radius[0, k].ravel()
    ring = (s0[:, None] + rad[:, None] * np.exp(0.5j * np.pi * np.arange(4))[None, :]).ravel()
    near = s0 + 1e-3 * rad                             # far inside the disc: |f| small, the bound large
    generic = np.array([0.1 + 3.3j, -0.15 + 20.5j, 0.3 + 40.2j, 2.5 + 7.0j])
    pts = np.concatenate([ring, near, generic])
    v = f.values(pts)
    with mpmath.workdps(50):
        ref = np.array([complex(_modal_det_Z(w, mpmath.mpc(x), Om, A_PATCH, pressure)) for x in pts])
    got = np.exp(v.logabs + 1j * v.phase)
    err = np.abs(got - ref) / np.abs(ref)
    assert np.all(err <= v.relerr), np.max(err / v.relerr)
    assert np.all(v.relerr[:ring.size] < RESOLVE)                    # double precision decides on the discs
    assert np.all(v.relerr[ring.size:ring.size + near.size] > 10 * err[ring.size:ring.size + near.size])
    # f'/f against the mpmath derivative of the same determinant
    with mpmath.workdps(50):
        for x, dl in zip(generic, v.dlog[-generic.size:]):
            d = mpmath.diff(lambda t: _modal_det_Z(w, t, Om, A_PATCH, pressure), mpmath.mpc(x))
            want = complex(d / _modal_det_Z(w, mpmath.mpc(x), Om, A_PATCH, pressure))
            assert abs(dl - want) < 1e-10 * abs(want)
    # mpmath values (the resolver's fallback) within their bound; a point double precision cannot decide
    hard = np.concatenate([s0[-2:] + 1e-14, generic[:1]])               # next to the order-40 roots
    vm = f.values_mp(hard, None, 30)
    assert f.values(hard[:1]).relerr[0] > RESOLVE and np.all(vm.relerr < 1e-10)
    with mpmath.workdps(50):
        ref_h = np.array([complex(_modal_det_Z(w, mpmath.mpc(x), Om, A_PATCH, pressure)) for x in hard])
    err_h = np.abs(np.exp(vm.logabs + 1j * vm.phase) - ref_h) / np.abs(ref_h)
    assert np.all(err_h <= np.maximum(vm.relerr, 1e-15))
    # the same function as the receptance determinant det(I - M E) (an independent K) times det E^-1
    with mpmath.workdps(40):
        for x, g in zip(generic, got[-generic.size:]):
            z = mpmath.mpc(x)
            want = _wheelset_det_patch(z, V, "0.461", "0.006", pressure=pressure) * mpmath.exp(
                2 * mpmath.pi * (1 + mp("0.461") / mp("0.46")) * z)
            assert abs(g - complex(want)) < 1e-10 * abs(complex(want))


@pytest.mark.parametrize("pressure", ["uniform", "parabolic"])
def test_patched_roots_at_high_orders_solve_the_receptance_determinant(pressure):
    """The realistic wheelset (1 mm apart, 12 mm patches): every root certified and counted at two
    speeds, orders up to 40, and its roots the zeros of the mpmath determinant of the test."""
    from stability.tracks_unequal import unequal_roots
    w = railway_wheelset(dr=1e-3, patch_length=0.012, patch_pressure=pressure)
    V = [120.0, 330.0]
    r = unequal_roots(w, V, 40).check()
    assert r.complete.all() and r.chain_certified.all()
    assert (r.strip_counts == r.strip_found).all() and (r.strip_counts[:, 0] == 2 + 4 * (3 if pressure ==
                                                                                         "parabolic" else 1)).all()
    for i, v in enumerate(V):
        for k in (0, 1, 20, 39, 40):
            for t in range(2):
                s = r.branch_roots[i, k, t]
                if not np.isfinite(s):
                    continue
                with mpmath.workdps(80 if k == 0 else 40):      # the closed forms cancel at z ~ 1e-12
                    z = mpmath.findroot(lambda x: _wheelset_det_patch(x, v, "0.461", "0.006",
                                                                      pressure=pressure),
                                        mpmath.mpc(s.real, s.imag))
                err = abs(complex(z) - s)
                assert err < 1e-13 * (1 + abs(s)) and err < r.branch_radius[i, k, t], (v, k, t, s, err)
                assert np.sign(float(z.real)) == np.sign(s.real)


@pytest.mark.parametrize("kw, speeds, unproven", [({"patch_length": 0.012}, [120.0, 330.0], 2),
                                                  ({"patch_length": 0.012, "patch_pressure": "parabolic"},
                                                   [250.0], 20),
                                                  ({}, [120.0, 330.0], 0)])
def test_direct_form_counts_equal_the_loop_form_counts(kw, speeds, unproven):
    """Wherever today's loop form (row and column factors; the state-space form for coarse discs)
    proves a disc or strip count, det Z's count is the same; det Z proves every one, with no fallback.

    The loop form's coefficients are rounded once, and next to its zero of order 4 (12 with
    parabolic pressure) at s = 0 that rounding is not inside its mpmath bound: it leaves the discs
    of the two real roots (|s| ~ 1e-10) unproven, and with parabolic pressure the low orders too
    (at most ``unproven`` discs per speed)."""
    import stability.tracks_unequal as tu
    w = railway_wheelset(dr=1e-3, **kw)
    kmax = 12
    r = tu.unequal_roots(w, speeds, kmax)
    sysm = tu.patched_system(w)
    new, old = tu._Engine(w, sysm), tu._Engine(w, sysm)
    old.direct = None
    cuts = tu.cut_lines(w.rho, kmax)
    lo, hi = np.concatenate([[-cuts[0]], cuts[:-1]]), cuts
    for i, v in enumerate(speeds):
        s, rad = r.branch_roots[i].ravel(), r.branch_radius[i].ravel()
        keep = np.isfinite(s) & (rad > 0)
        a, b = new.discs(v, s[keep], rad[keep]), old.discs(v, s[keep], rad[keep])
        proven = b >= 0
        assert (a == 1).all() and (a[proven] == b[proven]).all() and (~proven).sum() <= unproven
        sa, sb = new.strips(v, lo, hi), old.strips(v, lo, hi)
        np.testing.assert_array_equal(sa[0], sb[0])
        np.testing.assert_array_equal(sa[1], sb[1])
        assert (sa[2] >= 0).all() and (sa[2] == sb[2]).all()
        # a disc round a pole of K (a pole of det Z) is left to the loop form
        q = complex(new.direct.poles[np.argmax(new.direct.poles.imag)] / (v * tu.KMH / sysm.r))
        before = new.fallbacks["discs"]
        c = new.discs(v, np.array([q]), np.array([1e-3]))
        assert new.fallbacks["discs"] == before + 1 and c[0] == old.discs(v, np.array([q]), np.array([1e-3]))[0]
    assert new.fallbacks["strips"] == 0 and new.fallbacks["discs"] == len(speeds)


@pytest.mark.parametrize("patch", [0.0, 0.012])
def test_map_on_the_direct_form_is_the_loop_form_map(monkeypatch, patch):
    """The same bands (edges to 1e-7 km/h, growth to 1e-9), certificates and counts on a short range
    whether the engine counts on det Z or as before it (the loop form alone, its mpmath values at
    the rounded coefficients taken as exact: the old path's numbers)."""
    import stability.tracks_unequal as tu
    from stability.delay import Evaluator
    from stability.sweep import stability_map
    w = railway_wheelset(dr=1e-3, patch_length=patch)
    new = stability_map(w, 170, 190, dv=10.0, kmax=6)
    orig = tu._Engine.__init__

    def loop_only(self, *a):
        """The engine without the direct form."""
        orig(self, *a)
        self.direct = None
    monkeypatch.setattr(tu._Engine, "__init__", loop_only)
    monkeypatch.setattr(tu._Engine, "_evaluator", staticmethod(Evaluator))
    old = stability_map(w, 170, 190, dv=10.0, kmax=6)
    assert new.bands and len(new.bands) == len(old.bands) and not new.failed_velocities
    assert new.failed_velocities == old.failed_velocities
    for a, b in zip(new.bands, old.bands):
        assert (a.k, a.branch_index) == (b.k, b.branch_index)
        assert abs(a.v_from - b.v_from) <= 1e-7 and abs(a.v_to - b.v_to) <= 1e-7
        assert a.max_growth_per_rev == pytest.approx(b.max_growth_per_rev, rel=1e-9)
    for name in ("branch_certified", "strip_counts", "strip_found"):
        np.testing.assert_array_equal(getattr(new.rootset, name), getattr(old.rootset, name))


@pytest.mark.parametrize("n", [2, 3])
def test_determinant_values_of_evaluated_matrices_against_mpmath(n):
    """stability.certificate.matrices: log|det|, arg det and trace(Z^-1 Z') against mpmath; the
    relative bound covers the determinant's own rounding (entries exact) and, where it is small
    enough to decide (below RESOLVE: a first-order bound), any perturbation of the entries within
    their bounds E; near a singular matrix it is far above RESOLVE (mpmath decides there)."""
    from stability.certificate.rounding import RESOLVE
    from stability.certificate.matrices import cofactor_bound, determinant_values
    rng = np.random.default_rng(7)
    N = 40
    Z = rng.normal(size=(N, n, n)) + 1j * rng.normal(size=(N, n, n))
    Z[:5, :, 0] = Z[:5, :, 1] * (1 + 1e-9)                    # five nearly singular matrices
    dZ = rng.normal(size=(N, n, n)) + 1j * rng.normal(size=(N, n, n))
    E = 1e-12 * np.abs(Z) * rng.uniform(0, 1, size=Z.shape)
    v = determinant_values(Z, dZ, E)
    v0 = determinant_values(Z, dZ, np.zeros(Z.shape))
    delta = E * np.exp(2j * np.pi * rng.uniform(size=Z.shape)) * rng.uniform(0.5, 1, size=Z.shape)
    with mpmath.workdps(40):
        for i in range(N):
            Zm = mpmath.matrix(Z[i].tolist())
            f = mpmath.det(Zm)
            fp = mpmath.det(mpmath.matrix((Z[i] + delta[i]).tolist()))
            d = mpmath.diff(lambda t: mpmath.det(Zm + t * mpmath.matrix(dZ[i].tolist())), 0)
            got = np.exp(v.logabs[i] + 1j * v.phase[i])
            assert abs(got - complex(f)) <= v0.relerr[i] * abs(complex(f))          # its own rounding
            if v.relerr[i] < RESOLVE:
                assert abs(complex(fp - f)) <= v.relerr[i] * abs(complex(f))       # the entries' bounds
                assert abs(v.dlog[i] - complex(d / f)) < 1e-6 * abs(complex(d / f))
            if np.isfinite(v.relerr[i]):                          # the bound without the inverse
                assert cofactor_bound(Z[i:i + 1], E[i:i + 1])[0] >= v.relerr[i] * abs(got) * (1 - 1e-12)
    assert np.all(v.relerr[:5] > RESOLVE) and np.all(v.relerr[5:] < RESOLVE)
    singular = Z[:1].copy()
    singular[0, :, 0] = 0
    assert determinant_values(singular, dZ[:1], E[:1]).relerr[0] == np.inf
