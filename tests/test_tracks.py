"""Several wear tracks (docs/theory/tracks.rst): models, builders, refusals, parameter files."""
import math

import numpy as np
import pytest

from stability import ParameterError, load_preset
from stability.presets import load_params
from stability.tracks import MultiTrackModel, TwoRibTyreModel, WheelsetModel, railway_wheelset, two_rib_tyre

LAM = 1j * np.geomspace(1.0, 2e4, 60) + np.linspace(-30, 5, 60)    # physical Laplace values [rad/s]


def _thesis_tyre_K(lam, mb=4.6, cb=0.941e6, cr=0.299e6, kb=147.0):
    """The thesis tyre's K (docs/theory/general-loop.rst), written out here."""
    P = mb * lam ** 2 + kb * lam + cb
    return cr * P / (P + cr)


def test_two_rib_in_phase_is_the_thesis_tyre():
    t = two_rib_tyre()
    K = t.K(LAM)
    # in phase (w1 = w2): each rib carries half of the thesis tyre's force
    np.testing.assert_allclose(2 * (K[:, 0, 0] + K[:, 0, 1]), _thesis_tyre_K(LAM), rtol=1e-12)
    # kappa_i = 2*kappa: the in-phase loop kappa_i*(K11 + K12) is the tyre's kappa*K
    tyre = load_preset("thesis-tyre")
    np.testing.assert_allclose(t.kappa, 2 * tyre.kappa, rtol=1e-14)
    # anti-phase: (cr/2)*(1 - cr*b^2/(Ix l^2 + kth l + cth + cr b^2)), written out
    Q = 0.21 * LAM ** 2 + 1.0 * LAM + 2.4e4 + 0.299e6 * 0.07 ** 2
    np.testing.assert_allclose(K[:, 0, 0] - K[:, 0, 1], 0.299e6 / 2 * (1 - 0.299e6 * 0.07 ** 2 / Q),
                               rtol=1e-12)
    assert abs(t.roll_frequency - 55.4) < 0.1
    s = t.replace(rib_split=0.3)
    np.testing.assert_allclose(s.kappa, 2 * tyre.kappa * np.array([1.3, 0.7]), rtol=1e-14)
    np.testing.assert_allclose(t.K_inf, 0.299e6 / 2 * np.eye(2))


def test_wheelset_K_against_receptances():
    w = railway_wheelset()
    # the receptance form, written out here from docs/theory/tracks.rst
    lam = LAM[:, None, None]
    Rw = 0
    for shape, mass, f, z in (((1, 1), 1800, 6, .2), ((1, -1), 1780, 8, .2), ((1, 1), 520, 82, .01),
                              ((1, -1), 610, 155, .01)):
        om = 2 * math.pi * f
        Rw = Rw + np.outer(shape, shape) / (mass * (lam ** 2 + 2 * z * om * lam + om ** 2))
    kp, kb = 1.5e8 + 5e4 * lam, 1e8 + 8e4 * lam
    Rr = np.eye(2) / (150 * lam ** 2 + kp * (160 * lam ** 2 + kb) / (160 * lam ** 2 + kp + kb))
    K_ref = np.linalg.inv(np.eye(2) / 1.4e9 + Rw + Rr)
    K = w.K(LAM)
    assert np.max(np.abs(K - K_ref) / np.abs(K_ref).max(axis=(1, 2))[:, None, None]) < 1e-11
    np.testing.assert_allclose(w.K_inf, 1.4e9 * np.eye(2))
    # Archard = Sueoka, n = 1: kappa = U0/Fn0, U0 = h*1e-3*2*pi*r/1e6
    U0 = 0.01e-3 * 2 * math.pi * 0.46 / 1e6
    np.testing.assert_allclose(w.kappa, U0 / 70e3, rtol=1e-14)
    np.testing.assert_allclose(w.uniform_wear_per_rev, U0, rtol=1e-14)
    # the state space reproduces K
    A, B, C, D = w.state_space()
    Ks = D + C @ np.linalg.solve(LAM[:, None, None] * np.eye(A.shape[0]) - A, B)
    np.testing.assert_allclose(Ks, K_ref, rtol=1e-9, atol=1e-9 * np.abs(K_ref).max())


def test_multi_track_from_control_and_coefficients():
    control = pytest.importorskip("control")
    num = [[[1e5, 1e6], [1e4]], [[2e4], [1e5, 3e6]]]
    den = [[[1, 10, 1e4], [1, 10]], [[1, 20], [1, 5, 2e4]]]
    tf = control.tf(num, den)
    a = MultiTrackModel.from_control(tf, radius=0.3, kappa=[1e-10, 2e-10])
    b = MultiTrackModel.from_coefficients(num, den, radius=[0.3, 0.3], kappa=[1e-10, 2e-10])
    lam = LAM[:5]
    ref = np.array([[[np.polyval(num[i][j], x) / np.polyval(den[i][j], x) for j in range(2)]
                     for i in range(2)] for x in lam])
    np.testing.assert_allclose(a.K(lam), ref, rtol=1e-12)
    np.testing.assert_allclose(b.K(lam), ref, rtol=1e-12)
    ss = control.ss(*railway_wheelset().state_space())
    c = MultiTrackModel.from_control(ss, radii=[0.46, 0.46], kappa=4e-16)
    np.testing.assert_allclose(c.K(lam), railway_wheelset().K(lam), rtol=1e-12)
    assert c.m == 2 and c.wear_laws == ("veen", "veen")
    np.testing.assert_array_equal(c.uniform_wear_per_rev, [0.0, 0.0])
    # kappa from each track's wear law (Veen's: eq. 3.22 without cr)
    tyre = load_preset("thesis-tyre")
    d = MultiTrackModel.from_coefficients(num, den, radius=0.3, Fn0=float(tyre.Fn0))
    np.testing.assert_allclose(d.kappa, tyre.kappa, rtol=1e-12)
    e = d.replace(wear_law=("veen", "sueoka"), uniform_wear=(0.16, 0.16))
    assert e.kappa[0] == d.kappa[0] and e.kappa[1] == pytest.approx(
        0.16e-3 * 2 * math.pi * 0.3 / 1e6 / float(tyre.Fn0), rel=1e-12)
    assert e.replace(radius_2=0.31).radii.tolist() == [0.3, 0.31]


@pytest.mark.parametrize("make, words", [
    (lambda: MultiTrackModel.from_state_space(np.zeros((1, 1)), [[1]], [[1]], [[1.0]], radius=0.3, kappa=1e-9),
     "vehicle model"),
    (lambda: MultiTrackModel.from_state_space(-np.eye(2), np.eye(2), np.ones((1, 2)), [[1.0, 1.0]],
                                              radius=0.3, kappa=1e-9), "square"),
    (lambda: MultiTrackModel.from_state_space([[1.0]], [[1, 0]], [[1], [0]], np.eye(2), radius=0.3,
                                              kappa=1e-9), "unstable"),
    (lambda: MultiTrackModel.from_coefficients([[[1, 2, 3], [1]], [[1], [1]]], [[[1, 2], [1]], [[1], [1]]],
                                               radius=0.3, kappa=1e-9), "improper"),
    (lambda: MultiTrackModel.from_state_space(-np.eye(2), np.eye(2), np.eye(2), np.eye(2),
                                              radius=[0.3, 0.3, 0.3], kappa=1e-9), "'radius'"),
    (lambda: MultiTrackModel.from_state_space(-np.eye(2), np.eye(2), np.eye(2), np.eye(2),
                                              radius=0.3, kappa=[1e-9] * 3), "'kappa'"),
    (lambda: MultiTrackModel.from_state_space(-np.eye(2), np.eye(2), np.eye(2), np.eye(2),
                                              radius=[0.3, 0.0], kappa=1e-9), "radius of track 2"),
    (lambda: two_rib_tyre(rib_split=-1.0), "rib_split"),
    (lambda: railway_wheelset(mode_mass=(1, 2, 3, 4, 5), mode_f=(1, 2, 3, 4, 5), mode_zeta=(.1,) * 5),
     "mode 5 has no shape"),
    (lambda: two_rib_tyre(rib_splt=0.1), "did you mean 'rib_split'"),
])
def test_refusals_name_the_key(make, words):
    with pytest.raises(ParameterError, match=words):
        make()


def test_presets_and_files(tmp_path):
    assert isinstance(load_preset("two-rib-tyre"), TwoRibTyreModel)
    w = load_preset("railway-wheelset")
    assert isinstance(w, WheelsetModel) and w.mode_f == (6.0, 8.0, 82.0, 155.0)
    np.testing.assert_allclose(w.K(LAM[:3]), railway_wheelset().K(LAM[:3]), rtol=1e-14)
    f = tmp_path / "two.toml"
    f.write_text('model = "multi-track"\n[vehicle]\nA = [[-10.0, 0.0], [0.0, -20.0]]\n'
                 'B = [[1.0, 0.0], [0.0, 1.0]]\nC = [[1e5, 1e4], [1e4, 1e5]]\nD = [[1e5, 0.0], [0.0, 1e5]]\n'
                 '[tracks]\nradius = [0.46, 0.46]\nkappa = [4.1e-16, 4.1e-16]\n')
    m = load_params(f)
    assert m.kind == "multi-track" and m.kappa.tolist() == [4.1e-16, 4.1e-16]
    np.testing.assert_allclose(m.K(10j)[0, 1], 1e4 / (10j + 20), rtol=1e-14)
    g = tmp_path / "bad.toml"
    g.write_text('model = "multi-track"\n[vehicle]\nA = [[-1.0]]\nB = [[1.0, 0.0]]\nC = [[1.0], [0.0]]\n'
                 'D = [[1.0, 0.0], [0.0, 1.0]]\n[tracks]\nradius = [0.46, 0.46]\nkapa = [1e-16, 1e-16]\n')
    with pytest.raises(ParameterError, match="did you mean 'kappa'"):
        load_params(g)
    h = tmp_path / "rib.toml"
    h.write_text('model = "two-rib-tyre"\n[parameters]\nrib_split = 0.3\nkb = 200.0\n')
    t = load_params(h)
    assert t.rib_split == 0.3 and t.kb == 200.0 and t.mf.pCy1 == load_preset("thesis-tyre").mf.pCy1


# ---------------------------------------------------------------- equal radii: roots
def _two_rib_det_mp(s, V, eps=0.0):
    """det(e^(2 pi s) I - M(s)) of the two-rib tyre, written out in mpmath from docs/theory/tracks.rst.

    Parameters from Table 3.1 and section 14's roll assumptions; kappa from the thesis
    tyre's Cwear/cr (computed independently in tests/independent.py).
    """
    import mpmath
    from independent import cwear
    mp = mpmath.mpf
    tyre = load_preset("thesis-tyre")
    kap = cwear(tyre) / mp("0.299e6")
    mb, cb, cr, kb = mp("4.6"), mp("0.941e6"), mp("0.299e6"), mp(147)
    Ix, b, cth, kth = mp("0.21"), mp("0.07"), mp("2.4e4"), mp(1)
    lam = s * mp(V) / mp("3.6") / mp("0.3")
    P = mb * lam ** 2 + kb * lam + cb + cr                  # bounce with both ribs on cr/2
    Q = Ix * lam ** 2 + kth * lam + cth + cr * b ** 2       # roll
    # K = (cr/2) I - (cr/2)^2 G diag(1/P, 1/Q) G^T,  G = [[1, b], [1, -b]]
    h = cr / 2
    K11 = h - h * h * (1 / P + b * b / Q)
    K12 = -h * h * (1 / P - b * b / Q)
    k1, k2 = 2 * kap * (1 + eps), 2 * kap * (1 - eps)
    e = mpmath.exp(2 * mpmath.pi * s)
    M = mpmath.matrix([[1 - k1 * K11, -k1 * K12], [-k2 * K12, 1 - k2 * K11]])
    return mpmath.det(e * mpmath.eye(2) - M)


def test_two_rib_roots_against_mpmath_and_the_tyre():
    import mpmath
    from stability.roots import find_roots
    mpmath.mp.dps = 30
    V = [60.0, 108.64]
    for eps in (0.0, 0.3):
        r = find_roots(two_rib_tyre(rib_split=eps), V, 12)
        assert r.complete.all() and r.certified[np.isfinite(r.roots)].all() and (r.strip_counts == 2).all()
        for i, v in enumerate(V):
            for k in (3, 5, 9):
                for j in range(2):
                    s = r.chain[i, k, j]
                    ref = mpmath.findroot(lambda z: _two_rib_det_mp(z, v, eps), mpmath.mpc(s.real, s.imag))
                    assert abs(complex(ref) - s) < 1e-12 * abs(s.real) + 1e-15, (eps, v, k, j)
    # symmetric: the in-phase branch (mode (1, 1)) is the thesis tyre's chain
    r = find_roots(two_rib_tyre(), V, 15)
    tyre = find_roots(load_preset("thesis-tyre"), V, kmax=15)
    modes = r.branch_modes                                            # (nV, k, branch, track)
    inph = np.abs(np.angle(modes[..., 1])) < 1e-6                     # (nV, k, branch)
    assert (inph.sum(axis=-1) == 1).all()
    s_in = np.where(inph[..., 0], r.chain[..., 0], r.chain[..., 1])
    assert np.max(np.abs(s_in[:, 1:] - tyre.chain[:, 1:])) < 1e-15
    anti = np.where(inph[..., 0], modes[..., 1, 1], modes[..., 0, 1])
    np.testing.assert_allclose(anti, -1.0, atol=1e-9)


def test_equal_radii_roots_against_the_general_engine():
    from stability.delay import delay_roots
    from stability.roots import find_roots
    from stability.tracks_roots import delay_problem
    model, V = two_rib_tyre(rib_split=0.3), 100.0
    r = find_roots(model, [V], 5)
    ours = np.sort_complex(r.chain[0, 5])
    ref = delay_roots(delay_problem(model, V), (-1e-2, 1e-2, 4.5, 5.5))
    assert ref.complete and ref.count == 2 and ref.certified.all()
    theirs = np.sort_complex(ref.roots)
    np.testing.assert_allclose(theirs, ours, rtol=0, atol=1e-13)
    np.testing.assert_allclose(theirs.real, ours.real, rtol=1e-6)


def _wheelset_det_mp(s, V):
    """det(e^(2 pi s) I - I + kappa K(Omega s)) with K = (I/kH + R_wheelset + R_rail)^-1 (mpmath)."""
    import mpmath
    mp = mpmath.mpf
    lam = s * mp(V) / mp("3.6") / mp("0.46")
    Rw = mpmath.matrix(2, 2)
    for (a, b), mass, f, z in (((1, 1), 1800, 6, "0.2"), ((1, -1), 1780, 8, "0.2"),
                               ((1, 1), 520, 82, "0.01"), ((1, -1), 610, 155, "0.01")):
        om = 2 * mpmath.pi * f
        g = 1 / (mass * (lam ** 2 + 2 * mp(z) * om * lam + om ** 2))
        Rw += mpmath.matrix([[a * a * g, a * b * g], [b * a * g, b * b * g]])
    kp, kb = mp("1.5e8") + mp("5e4") * lam, mp("1e8") + mp("8e4") * lam
    rr = 1 / (150 * lam ** 2 + kp * (160 * lam ** 2 + kb) / (160 * lam ** 2 + kp + kb))
    K = (mpmath.eye(2) / mp("1.4e9") + Rw + rr * mpmath.eye(2)) ** -1
    kap = mp("0.01e-3") * 2 * mpmath.pi * mp("0.46") / mp("1e6") / mp("70e3")
    e = mpmath.exp(2 * mpmath.pi * s)
    return mpmath.det((e - 1) * mpmath.eye(2) + kap * K)


def test_wheelset_roots_against_mpmath():
    import mpmath
    from stability.roots import find_roots
    mpmath.mp.dps = 40
    r = find_roots(railway_wheelset(), [150.0, 330.0], 40)
    assert r.complete.all() and r.chain_certified.all() and (r.strip_counts == 2).all()
    for i, V in enumerate((150.0, 330.0)):
        for k in (1, 7, 23, 40):
            for j in range(2):
                s = r.chain[i, k, j]
                z = mpmath.mpc(s.real, s.imag)
                f = lambda x: _wheelset_det_mp(x, V)
                step = f(z) / mpmath.diff(f, z)           # Newton's correction in mpmath
                assert abs(step) < 2e-6 * abs(s.real), (V, k, j, s, complex(step))


# ---------------------------------------------------------------- equal radii: bands and the map
def test_symmetric_two_rib_bands_are_the_tyre_and_the_anti_phase_loop():
    from stability.sweep import stability_map
    from stability.vehicle import VehicleModel
    tm = stability_map(two_rib_tyre(), 10, 130, dv=1.0, kmax=15)
    assert tm.converged
    tyre = stability_map(load_preset("thesis-tyre"), 10, 130, dv=1.0, kmax=15)
    aligned = [b for b in tm.bands if b.mode["label"] == "aligned"]
    staggered = [b for b in tm.bands if b.mode["label"] == "staggered"]
    assert len(aligned) + len(staggered) == len(tm.bands)
    assert [b.k for b in aligned] == [b.k for b in tyre.bands]
    for a, b in zip(aligned, tyre.bands):
        assert abs(a.v_from - b.v_from) < 1e-7 and abs(a.v_to - b.v_to) < 1e-7
        assert a.max_growth_per_rev == pytest.approx(b.max_growth_per_rev, rel=1e-6)
        np.testing.assert_allclose(a.mode["ratio"], [1, 1], atol=1e-9)
    # anti-phase: the one-track loop of K11 - K12 = (cr/2)(1 - cr b^2/Q) with kappa_i = 2 kappa
    cr, b, Ix, kth, cth = 0.299e6, 0.07, 0.21, 1.0, 2.4e4
    Q = [Ix, kth, cth + cr * b * b]
    num = [cr / 2 * Ix, cr / 2 * kth, cr / 2 * cth]
    anti = VehicleModel.from_coefficients(num, Q, Fn0=2000.0, r=0.3, kappa_pin=float(two_rib_tyre().kappa[0]))
    ref = stability_map(anti, 10, 130, dv=1.0, kmax=15)
    assert [x.k for x in staggered] == [x.k for x in ref.bands] and len(ref.bands) == 13
    for a, b in zip(staggered, ref.bands):
        assert abs(a.v_from - b.v_from) < 1e-7 and abs(a.v_to - b.v_to) < 1e-7
        np.testing.assert_allclose(np.abs(a.mode["phase_deg"][1]), 180.0, atol=1e-6)


def test_asymmetric_ribs_give_diagonal_modes_and_the_cli(tmp_path):
    import json
    from stability.cli.map import main
    from stability.sweep import stability_map
    tm = stability_map(two_rib_tyre(rib_split=0.3), 10, 130, dv=1.0, kmax=15)
    assert tm.converged and tm.bands
    model = two_rib_tyre(rib_split=0.3)
    for b in tm.bands:                                 # the mode solves M(s) v = e^(2 pi s) v
        assert 0 < abs(b.mode["phase_deg"][1]) < 180 and b.mode["ratio"][1] != pytest.approx(1.0)
        v = np.array(b.mode["ratio"]) * np.exp(1j * np.radians(b.mode["phase_deg"]))
        Om = b.v_max_growth / 3.6 / 0.3
        M = np.eye(2) - model.kappa[:, None] * model.K(Om * b.s_peak)
        res = M @ v - np.exp(2 * np.pi * b.s_peak) * v
        assert np.max(np.abs(res)) < 1e-9 * np.max(np.abs(np.eye(2) - M))
    out = tmp_path / "map.json"
    assert main(["--preset", "two-rib-tyre", "--set", "rib_split=0.3", "--dv", "2", "--json", str(out),
                 "--out", str(tmp_path / "m.png"), "--quiet"]) == 0
    d = json.loads(out.read_text())
    assert d["tracks"] == 2 and d["bands"] and all(len(b["mode"]["phase_deg"]) == 2 for b in d["bands"])
    assert all(b["spots_per_track"][0] == b["spots_per_track"][1] == b["s_peak"][1] for b in d["bands"])
    assert {b["branch_index"] for b in d["bands"]} == {1, 2} and {b["branch"] for b in d["bands"]} == {"chain"}
    assert main(["--preset", "two-rib-tyre", "--set", "rib_split=1", "--out", str(tmp_path / "x.png")]) == 2
    assert not (tmp_path / "x.png").exists()


# ---------------------------------------------------------------- unequal radii
def test_unequal_path_at_equal_radii_is_the_structured_one():
    from stability.roots import find_roots
    from stability.tracks_unequal import unequal_roots
    w = railway_wheelset()
    V = [150.0, 330.0]
    a = find_roots(w, V, 40)
    b = unequal_roots(w, V, 40)
    assert not b.failures and b.chain_certified.all() and b.complete.all()
    ours = np.sort_complex(a.chain[:, 1:].reshape(2, -1))
    z = b.chain.reshape(2, -1)
    theirs = np.sort_complex(z[:, np.isfinite(z[0]) & (z[0].imag > 0.5)])
    assert np.max(np.abs(ours - theirs)) < 1e-15
    assert (a.rhp_upper == b.rhp_upper).all()


def _wheelset_det_unequal_mp(s, V, dr):
    """det(I - M(s) E(s)) of the wheelset (receptance form, mpmath), time by track 1's rotation."""
    import mpmath
    mp = mpmath.mpf
    r1, r2 = mp("0.46"), mp("0.46") + mp(dr)
    rho = [mp(1), r2 / r1]
    lam = s * mp(V) / mp("3.6") / r1
    Rw = mpmath.matrix(2, 2)
    for (a, b), mass, f, z in (((1, 1), 1800, 6, "0.2"), ((1, -1), 1780, 8, "0.2"),
                               ((1, 1), 520, 82, "0.01"), ((1, -1), 610, 155, "0.01")):
        om = 2 * mpmath.pi * f
        g = 1 / (mass * (lam ** 2 + 2 * mp(z) * om * lam + om ** 2))
        Rw += mpmath.matrix([[a * a * g, a * b * g], [b * a * g, b * b * g]])
    kp, kb = mp("1.5e8") + mp("5e4") * lam, mp("1e8") + mp("8e4") * lam
    rr = 1 / (150 * lam ** 2 + kp * (160 * lam ** 2 + kb) / (160 * lam ** 2 + kp + kb))
    K = (mpmath.eye(2) / mp("1.4e9") + Rw + rr * mpmath.eye(2)) ** -1
    kap = [mp("0.01e-3") * 2 * mpmath.pi * r / mp("1e6") / mp("70e3") for r in (r1, r2)]
    M = mpmath.eye(2) - mpmath.matrix([[kap[i] * K[i, j] for j in range(2)] for i in range(2)])
    E = mpmath.diag([mpmath.exp(-2 * mpmath.pi * x * s) for x in rho])
    return mpmath.det(mpmath.eye(2) - M * E)


def test_unequal_radii_against_mpmath_and_the_engine():
    import mpmath
    from stability.delay import delay_roots
    from stability.tracks_roots import delay_problem
    from stability.tracks_unequal import chain_starts, unequal_roots
    mpmath.mp.dps = 40
    w = railway_wheelset(dr=1e-3)
    r = unequal_roots(w, [200.0], 40)
    assert not r.failures and r.chain_certified.all()
    _, track, n_own = chain_starts(w.rho, 40)
    cols = r.chain[0, n_own, track]                         # the chains' roots in order of Im s
    for c in (3, 30, 61):                                   # a few chains of both wheels
        s = cols[c]
        f = lambda x: _wheelset_det_unequal_mp(x, 200.0, "1e-3")
        z = mpmath.mpc(s.real, s.imag)
        step = f(z) / mpmath.diff(f, z)
        assert abs(step) < 1e-5 * abs(s.real), (c, s, complex(step))
    np.testing.assert_allclose(r.rho, [1.0, 0.461 / 0.46], rtol=1e-15)    # each track's spots: Im s * rho_i
    # the general engine on a detuned two-rib loop (K of the two-rib tyre, radii 0.300 and 0.303 m)
    t = two_rib_tyre()
    m = MultiTrackModel.from_state_space(*t.state_space(), radius=[0.3, 0.303], kappa=t.kappa)
    ru = unequal_roots(m, [100.0], 6)
    z = ru.chain[0].ravel()
    sel = np.isfinite(z) & (z.imag > 4.5) & (z.imag < 5.5)
    ref = delay_roots(delay_problem(m, 100.0), (-1e-2, 1e-2, 4.5, 5.5))
    assert ref.complete and ref.count == 2 == sel.sum()
    np.testing.assert_allclose(np.sort_complex(ref.roots), np.sort_complex(z[sel]), atol=1e-13)


def test_detuning_decouples_the_wheels():
    from stability.tracks_unequal import detuning_growth
    d = detuning_growth(railway_wheelset(), 200.0, 20, [0.0, 1e-4, 1e-3, 3e-3])
    assert d["certified"].all()
    g = d["growth_per_rev"]
    assert g[0, 0] != pytest.approx(g[0, 1], rel=1e-3)         # equal radii: the coupled pair
    # 3 mm apart, wheel 1's root is the one-track loop e^(2 pi s) = 1 - kappa_1 K_11(Omega s)
    w = railway_wheelset(dr=3e-3)
    Om, k1 = 200.0 / 3.6 / 0.46, w.kappa[0]
    s = 20j
    for _ in range(30):
        h = lambda z: 2 * np.pi * (z - 20j) - np.log1p(-k1 * w.K(Om * z)[0, 0])
        s = s - h(s) / ((h(s + 1e-7) - h(s - 1e-7)) / 2e-7)
    assert g[-1, 0] == pytest.approx(np.expm1(2 * np.pi * s.real), rel=1e-4)
    np.testing.assert_allclose(d["spots"][1:, 1, 1], 20.0, rtol=1e-6)    # wheel 2's own order stays 20
    assert np.all(np.abs(d["modes"][-1, 0, 1]) < 1e-2)                     # wheel 1's root: wheel 2 still


def test_patches_on_both_ribs_give_the_tyre_with_its_patch():
    from stability.sweep import stability_map
    tm = stability_map(two_rib_tyre(patch_length=0.12), 30, 130, dv=2.0, kmax=12)
    ref = stability_map(load_preset("thesis-tyre").replace(patch_length=0.12), 30, 130, dv=2.0, kmax=12)
    assert tm.converged and ref.bands
    aligned = [b for b in tm.bands if b.mode["label"] == "aligned"]
    assert [b.k for b in aligned] == [b.k for b in ref.bands]
    for a, b in zip(aligned, ref.bands):
        assert abs(a.v_from - b.v_from) < 1e-7 and abs(a.v_to - b.v_to) < 1e-7
        assert a.max_growth_per_rev == pytest.approx(b.max_growth_per_rev, rel=1e-6)


def test_two_identical_uncoupled_tracks_are_clusters_never_one_root():
    from stability.roots import find_roots
    from stability.sweep import stability_map
    mb, cb, cr, kb = 4.6, 0.941e6, 0.299e6, 147.0
    num, den = [cr * mb, cr * kb, cr * cb], [mb, kb, cb + cr]
    tyre = load_preset("thesis-tyre")
    m = MultiTrackModel.from_coefficients([[num, [0.0]], [[0.0], num]], [[den, [1.0]], [[1.0], den]],
                                          radius=0.3, kappa=float(tyre.kappa))
    r = find_roots(m, [100.0, 108.64], 15)         # K = K_tyre*I: every root is double
    assert r.complete.all() and r.chain_certified.all() and r.branch_cluster.all() and (r.strip_counts == 2).all()
    ref = find_roots(tyre, [100.0, 108.64], kmax=15)
    for j in range(2):
        assert np.max(np.abs(r.chain[:, 1:, j] - ref.chain[:, 1:])) < 1e-15
    assert (r.rhp_upper == 2 * ref.rhp_upper).all()
    tm = stability_map(m, 40, 130, dv=2.0, kmax=10)
    assert tm.converged and len(tm.bands) == 2 * len(stability_map(tyre, 40, 130, dv=2.0, kmax=10).bands)


# ---------------------------------------------------------------- equal radii: the roots near the poles of K
def test_pole_roots_two_rib_against_mpmath_and_the_engine():
    """The mechanical roots: from the poles of K (P = 0, Q = 0 solved here in mpmath) by
    mpmath's root finder on det(...)*P*Q (the common denominator cleared), and by the
    general engine on the state-space form; every one certified and in the root set."""
    import mpmath
    from stability.delay import delay_roots
    from stability.roots import find_roots
    from stability.tracks_roots import delay_problem
    mpmath.mp.dps = 30
    mp = mpmath.mpf
    eps, V = 0.3, 60.0
    model = two_rib_tyre(rib_split=eps)
    r = find_roots(model, [V], 12)
    assert r.complete.all() and r.mechanical_certified.all() and r.mechanical.shape == (1, 2)   # Im s >= 0
    ours = np.concatenate([r.mechanical[0], np.conj(r.mechanical[0])])     # and their conjugates
    Om = mp(V) / mp("3.6") / mp("0.3")
    mb, cb, cr, kb = mp("4.6"), mp("0.941e6"), mp("0.299e6"), mp(147)
    Ix, b, cth, kth = mp("0.21"), mp("0.07"), mp("2.4e4"), mp(1)
    PQ = lambda s: ((mb * (Om * s) ** 2 + kb * Om * s + cb + cr)
                    * (Ix * (Om * s) ** 2 + kth * Om * s + cth + cr * b ** 2))
    poles = (mpmath.polyroots([mb, kb, cb + cr], maxsteps=80, extraprec=60)
             + mpmath.polyroots([Ix, kth, cth + cr * b ** 2], maxsteps=80, extraprec=60))
    for p in poles:
        s0 = p / Om
        ref = complex(mpmath.findroot(lambda z: _two_rib_det_mp(z, V, eps) * PQ(z), s0))
        assert abs(ref - complex(s0)) > 1e-7                 # a root near the pole, not the pole
        j = np.argmin(np.abs(ours - ref))
        assert abs(ours[j] - ref) < 1e-13 * abs(ref), (complex(s0), ref, ours[j])
    for s in ours[ours.imag > 0]:
        eng = delay_roots(delay_problem(model, V), (s.real - 0.01, s.real + 0.01, s.imag - 0.01, s.imag + 0.01))
        assert eng.complete and eng.count == 1 and eng.certified.all()
        assert abs(eng.roots[0] - s) < 1e-13
    # the discs clear the axis: every pole root's sign is proven (all stable here)
    assert (r.mechanical_radius[0] < np.abs(r.mechanical[0].real)).all() and (ours.real < 0).all()


def test_pole_roots_wheelset_against_mpmath_and_the_engine():
    import mpmath
    from stability.delay import delay_roots
    from stability.roots import find_roots
    from stability.tracks_roots import delay_problem
    mpmath.mp.dps = 40
    model, V = railway_wheelset(), 200.0
    r = find_roots(model, [V], 40)
    assert r.complete.all() and r.mechanical_certified.all() and r.mechanical.shape == (1, 8)   # Im s >= 0
    Om = V / 3.6 / 0.46
    f = lambda x: _wheelset_det_mp(x, V)
    poles = model.poles()
    for s in r.mechanical[0]:
        gap = np.min(np.abs(s - poles / Om))                 # distance from its pole
        assert 0 < gap < 1e-3
        z = mpmath.mpc(s.real, s.imag)
        step = f(z) / mpmath.diff(f, z)                     # Newton's correction in mpmath
        assert abs(step) < 1e-9 * gap + 1e-14 * abs(s), (s, complex(step))   # rounding of s, p
    for s in r.mechanical[0][r.mechanical[0].imag > 5]:
        eng = delay_roots(delay_problem(model, V), (s.real - 0.01, s.real + 0.01, s.imag - 0.01, s.imag + 0.01))
        assert eng.complete and eng.count == 1
        assert abs(eng.roots[0] - s) < 1e-12


def test_design_sweep_of_two_rib_sets_is_the_map():
    """5 random two-rib sets: design_sweep's bands and peaks are those of stability-map's."""
    from stability.population import design_sweep
    from stability.sweep import stability_map
    rng = np.random.default_rng(21)
    base = two_rib_tyre()
    samples = {"rib_split": rng.uniform(-0.5, 0.5, 5), "cth": rng.uniform(1.5e4, 3.5e4, 5)}
    ds = design_sweep(base, samples, 40, 130, dv=2.0, kmax=10, executor="serial", progress=False)
    assert not ds.failed.any()
    for i in range(5):
        tm = stability_map(base.replace(rib_split=float(samples["rib_split"][i]), cth=float(samples["cth"][i])),
                           40, 130, dv=2.0, kmax=10)
        ref = sorted((b.k, b.v_from, b.v_to, b.max_growth_per_rev) for b in tm.bands if b.k >= 1)
        got = sorted((int(r["k"]), r["v_from"], r["v_to"], r["max_growth_per_rev"]) for r in ds.bands_of(i))
        assert len(ref) == len(got) > 0
        np.testing.assert_allclose(np.array(got, float), np.array(ref, float), rtol=1e-12)
        for b in tm.bands:
            if b.k >= 1:
                assert ds.max_re[i, b.k - 1] >= b.max_re
                assert ds.peak_growth[i, b.k - 1] >= b.max_growth_per_rev * (1 - 1e-12)
    with pytest.raises(ParameterError, match="rib_split"):
        design_sweep(base, {"rib_split": [0.1, 1.5]}, 40, 130, executor="serial")




def test_phases_round_into_one_half_open_interval():
    # the tables' one rounding rule (stability.modes.round_phase): (-180, 180], no -0.0
    from stability.modes import mode_text, round_phase
    assert [round_phase(p, 2) for p in (-180.0, -179.999, 180.0, -0.001, 359.0, -540.0, 181.0)] == \
        [180.0, 180.0, 180.0, 0.0, -1.0, 180.0, -179.0]
    assert str(round_phase(-0.004, 2)) == "0.0"
    assert mode_text({"ratio": [1.0, 0.5, 0.25], "phase_deg": [0.0, -179.96, -0.04], "label": "x"}) == \
        "x: 0.5 at 180.0, 0.25 at 0.0"
