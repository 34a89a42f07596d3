"""Simulator with several wear tracks (issue 21, docs/theory/tracks.rst).

The references are independent of the simulator: a 2x2 contact stiffness K written here
(two tyre belts coupled by a spring), its chain roots and mode shapes solved here with
mpmath from det(e^(2*pi*s)*I - M(s)) = 0, M(s) = I - diag(kappa)*F(s)*K(Omega*s)*F(s),
started at j*k + Log(eig(M(j*k)))/(2*pi); and the one-track simulation path, which two
uncoupled belts must reproduce track by track.
"""
import math

import mpmath
import numpy as np
import pytest

from simulate import Initiation, simulate
from stability import load_preset
from stability.errors import ParameterError
from stability.tracks import railway_wheelset, two_rib_tyre
from stability.roots import find_roots

TYRE = load_preset("thesis-tyre")
N = 4096
R = 0.3


class BeltPair:
    """Two tyre belts (mass mb_i on cb_i to the axle, kb_i damping, cr to the road at
    contact i) coupled by a spring cc between them: the test's own several-track model,
    with the names of docs/theory/tracks.rst's interface (m, radii, kappa, patch_length,
    patch_pressure, wear_laws, uniform_wear_per_rev, Fn0, state_space(), K(); the simulator's
    modes(), output_names, shape and the default initiation)."""

    m = 2
    name = "two coupled belts"

    def __init__(self, mb=(4.6, 4.1), cb=(941e3, 1.25 * 941e3), kb=(147.0, 147.0), cr=299e3,
                 cc=2e5, kappa=(6e-9, 4e-9), patch=(0.0, 0.0), pressure="uniform",
                 laws=("veen", "veen"), U0=(0.0, 0.0), Fn0=(2000.0, 2000.0)):
        self.mb, self.cb, self.kb, self.cr, self.cc = mb, cb, kb, cr, cc
        self.kappa = np.array(kappa, dtype=float)
        self.patch_length = np.array(patch, dtype=float)
        self.patch_pressure = pressure
        self.wear_laws = tuple(laws)
        self.uniform_wear_per_rev = np.array(U0, dtype=float)
        self.radii = np.array([R, R])
        self.Fn0 = np.array(Fn0, dtype=float)

    def matrices(self):
        M = np.diag(self.mb)
        Kk = np.array([[self.cb[0] + self.cr + self.cc, -self.cc],
                       [-self.cc, self.cb[1] + self.cr + self.cc]])
        return M, Kk, np.diag(self.kb)

    # the rest of the model protocol the simulator reads (docs/theory/tracks.rst)
    shape = ()
    initiation_length = 0.01
    initiation_height = 0.001

    @property
    def output_names(self):
        return ("f1", "f2")

    def modes(self):
        from stability.mechanics import modal_form
        return modal_form(*self.state_space())

    def state_space(self):
        """x = (z1, z2, z1', z2'); f_i = cr*(w_i - z_i)."""
        M, Kk, Cd = self.matrices()
        Mi = np.linalg.inv(M)
        A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Mi @ Kk, -Mi @ Cd]])
        B = np.vstack([np.zeros((2, 2)), Mi * self.cr])
        C = np.hstack([-self.cr * np.eye(2), np.zeros((2, 2))])
        return A, B, C, self.cr * np.eye(2)


def mp_K(p, lam):
    """K(lambda) = cr*I - cr^2*(M*lambda^2 + C*lambda + Kk)^-1 [N/m], in mpmath."""
    M, Kk, Cd = (mpmath.matrix(a.tolist()) for a in p.matrices())
    return p.cr * mpmath.eye(2) - p.cr ** 2 * mpmath.inverse(M * lam ** 2 + Cd * lam + Kk)


def mp_F(phi, s):
    """Uniform patch filter F(s) = sinh(phi*s)/(phi*s) (docs/theory/patch.rst)."""
    return mpmath.mpf(1) if phi == 0 else mpmath.sinh(phi * s) / (phi * s)


def mp_M(p, s, Om, K=mp_K):
    r = float(p.radii[0])
    F = mpmath.diag([mp_F(float(a) / 2 / r, s) for a in p.patch_length])
    kap = mpmath.diag([mpmath.mpf(float(x)) for x in p.kappa])
    return mpmath.eye(2) - kap * F * K(p, Om * s) * F


def mp_roots(p, V, k, K=mp_K):
    """The two chain roots of strip k and their modes v (v_1 = 1), by mpmath, fastest first.

    det(e^(2*pi*s)*I - M(s)) = 0 by findroot from j*k + Log(eig(M(j*k)))/(2*pi).
    """
    mpmath.mp.dps = 30
    Om = mpmath.mpf(V) / 3.6 / float(p.radii[0])
    ev = mpmath.eig(mp_M(p, 1j * mpmath.mpf(k), Om, K))[0]
    out = []
    for lam in ev:
        char = lambda s: mpmath.det(mpmath.exp(2 * mpmath.pi * s) * mpmath.eye(2) - mp_M(p, s, Om, K))
        s = mpmath.findroot(char, 1j * k + mpmath.log(lam) / (2 * mpmath.pi))
        A = mpmath.exp(2 * mpmath.pi * s) * mpmath.eye(2) - mp_M(p, s, Om, K)
        v2 = -A[0, 0] / A[0, 1]
        out.append((complex(s), complex(v2)))
    return sorted(out, key=lambda t: -t[0].real)


def seeded(p, V, duration=30.0, kmax=10, N=N, amp=1e-6):
    """The exactly linear model from a seed in harmonics 1..kmax on both tracks (both
    branches), the mechanics settled on it (no start-up transient to excite the others)."""
    th = 2 * np.pi * np.arange(N) / N
    seed = amp * np.array([sum(np.cos(k * th + 0.3 * k) for k in range(1, kmax + 1)),
                           0.7 * sum(np.sin(k * th + 0.1 * k) for k in range(1, kmax + 1))])
    return simulate(p, V, duration, clip=False, initiation=Initiation(height=0.0),
                    seed_wear=seed, kmax=kmax, samples_per_rev=N, settled=True)


def phase_deg(z):
    return math.degrees(math.atan2(z.imag, z.real))


def dphase(a, b):
    return abs((a - b + 180.0) % 360.0 - 180.0)


# measured at 112 km/h, 30 s (495 revolutions), 4096 samples per revolution, k = 5, 6,
# both branches: growth within 5.0e-4 relative of the mpmath roots (point contacts
# 4.5e-4, 2.7e-4, 1.7e-4, 7.8e-5; patches 5.0e-4, 2.7e-4, 1.0e-4, 4.4e-5), phases within
# 0.12 deg, frequencies Im s within 5e-7 (the same with the mechanics started at rest);
# the brief's 1 % and 1 deg
GROWTH_REL = 1e-2
PHASE_DEG = 1.0


@pytest.mark.parametrize("patch", [(0.0, 0.0), (0.06, 0.10)], ids=["point", "patches"])
def test_two_coupled_belts_grow_and_phase_as_their_mpmath_roots(patch):
    p = BeltPair(patch=patch)
    V = 112.0
    res = seeded(p, V)
    for k in (5, 6):
        growth, s_fit, shapes = res.harmonic_modes(k)
        ref = mp_roots(p, V, k)
        for j, (s, v2) in enumerate(ref):
            g = math.expm1(2 * math.pi * s.real)
            assert abs(g) > 3e-4                          # far above the fit's resolution
            assert growth[j] == pytest.approx(g, rel=GROWTH_REL)
            assert abs(s_fit[j].imag - s.imag) < 1e-3     # the branch's frequency too
            assert dphase(phase_deg(shapes[1, j]), phase_deg(v2)) < PHASE_DEG
            assert abs(abs(shapes[1, j]) - abs(v2)) < 1e-2 * max(1.0, abs(v2))
        # the branches differ: one grows, one decays, in (near) opposite phase
        assert growth[0] > 0 > growth[1]
        assert dphase(phase_deg(shapes[1, 0]), phase_deg(shapes[1, 1])) > 150


def test_patches_are_seen_per_track():
    """Each track's own patch: without them the k = 6 growth differs by far more than 1 %."""
    V, k = 112.0, 6
    g_point = [math.expm1(2 * math.pi * s.real) for s, _ in mp_roots(BeltPair(), V, k)]
    g_patch = [math.expm1(2 * math.pi * s.real) for s, _ in mp_roots(BeltPair(patch=(0.06, 0.10)), V, k)]
    assert min(abs(a / b - 1) for a, b in zip(sorted(g_point), sorted(g_patch))) > 5 * GROWTH_REL


def test_uncoupled_belts_are_two_one_track_tyres():
    """cc = 0: track i is the thesis tyre with kappa_i, simulated by the one-track path."""
    t = TYRE
    kap = (2e-9, 3.5e-9)
    p = BeltPair(mb=(t.mb, t.mb), cb=(t.cb, t.cb), kb=(t.kb, t.kb), cr=t.cr, cc=0.0, kappa=kap,
                 Fn0=(float(t.Fn0), float(t.Fn0)))
    both = simulate(p, 112.0, 2.0)                        # clipped, the default step initiation
    assert both.wear_m.shape == (2, 4096) and both.harmonics.shape[1:] == (2, 31)
    for i in range(2):
        one = simulate(t.replace(Cwear=kap[i] * float(t.cr)), 112.0, 2.0)
        scale = np.max(np.abs(one.wear_m))
        assert scale > 0
        assert np.max(np.abs(both.wear_m[i] - one.wear_m)) <= 1e-12 * scale
        assert np.max(np.abs(both.force_N[i] - one.force_N)) <= 1e-12 * float(t.Fn0)
    # an initiation on track 1 only leaves the uncoupled track 2 untouched
    solo = simulate(p, 112.0, 1.0, initiation=Initiation(track=1))
    assert np.max(np.abs(solo.wear_m[0])) > 0 and np.all(solo.wear_m[1] == 0)
    # ... and the coupling carries it across
    coupled = simulate(BeltPair(), 112.0, 1.0, initiation=Initiation(track=1))
    assert np.max(np.abs(coupled.wear_m[1])) > 1e-3 * np.max(np.abs(coupled.wear_m[0]))


def test_sueoka_tracks_store_material_removed_and_share_one_loop():
    """Sueoka's law on both tracks with kappa_s: the loop is Veen's with the same kappa, so
    the material removed beyond the uniform wear is minus Veen's u (unclipped, exactly)."""
    kap = (6e-9, 4e-9)
    U0 = tuple(k * 2000.0 for k in kap)                   # n = 1: U0 = kappa_s*Fn0
    ve = simulate(BeltPair(kappa=kap), 112.0, 1.0, clip=False)
    su = simulate(BeltPair(kappa=kap, laws=("sueoka", "sueoka"), U0=U0), 112.0, 1.0, clip=False)
    assert su.sueoka and np.allclose(su.uniform_wear_m, np.array(U0) * su.revolutions, rtol=1e-14)
    assert np.max(np.abs(su.wear_m + ve.wear_m)) <= 1e-12 * np.max(np.abs(ve.wear_m))


def test_several_track_refusals():
    p = BeltPair()
    with pytest.raises(ParameterError, match="init_track = 3"):
        simulate(p, 100.0, 0.5, initiation=Initiation(track=3))
    with pytest.raises(ParameterError, match="init_track"):
        Initiation(track=0)
    with pytest.raises(ParameterError, match="nonlinear"):
        simulate(p, 100.0, 0.5, nonlinear=True)
    with pytest.raises(ParameterError, match="patch_length of track 2"):
        simulate(BeltPair(patch=(0.0, 0.001)), 100.0, 0.5, samples_per_rev=1024)


# ------------------------------------------------------------------ the shipped builders
def mp_K_two_rib(p, lam):
    """Two-rib tyre (docs/theory/tracks.rst), written out: q = (z, theta), contact i at
    z + sigma_i*b*theta, f = kc*(w - G q), Z q = G^T f, so K = kc*I - kc^2*G (Z + kc*G^T G)^-1 G^T."""
    kc = mpmath.mpf(p.cr) / 2
    G = mpmath.matrix([[1, p.b], [1, -p.b]])
    Z = mpmath.diag([p.mb * lam ** 2 + p.kb * lam + p.cb, p.Ix * lam ** 2 + p.kth * lam + p.cth])
    return kc * mpmath.eye(2) - kc ** 2 * G * mpmath.inverse(Z + kc * G.T * G) * G.T


def mp_K_wheelset(p, lam):
    """Wheelset (docs/theory/tracks.rst's second form): K = (I/kH + R_wheelset + R_rail)^-1, with
    R_wheelset = sum_n phi_n phi_n^T/(m_n*(lam^2 + 2 zeta_n w_n lam + w_n^2)) and the rail's
    receptance 1/(m_r lam^2 + P*(m_s lam^2 + c_b lam + k_b)/(m_s lam^2 + P + c_b lam + k_b)),
    P = k_p + c_p lam (rail mass on the pad on the sleeper on the ballast)."""
    Rw = mpmath.zeros(2, 2)
    for phi, mn, f, z in zip(p.mode_shape, p.mode_mass, p.mode_f, p.mode_zeta):
        wn = 2 * mpmath.pi * f
        v = mpmath.matrix(list(phi))
        Rw += v * v.T / (mn * (lam ** 2 + 2 * z * wn * lam + wn ** 2))
    P = p.k_p + p.c_p * lam
    S = p.m_s * lam ** 2 + p.c_b * lam + p.k_b
    rail = 1 / (p.m_r * lam ** 2 + P * S / (S + P))
    return mpmath.inverse(mpmath.eye(2) / p.kH + Rw + rail * mpmath.eye(2))


def check_branches(res, p, V, ks, K):
    """Both branches of each strip k: growth within 1 %, phase within 1 deg of mpmath."""
    worst = [0.0, 0.0]
    for k in ks:
        growth, _, shapes = res.harmonic_modes(k)
        for j, (s, v2) in enumerate(mp_roots(p, V, k, K)):
            g = math.expm1(2 * math.pi * s.real)
            assert abs(g) > 4e-5
            assert growth[j] == pytest.approx(g, rel=GROWTH_REL)
            assert dphase(phase_deg(shapes[1, j]), phase_deg(v2)) < PHASE_DEG
            worst = [max(worst[0], abs(growth[j] / g - 1)),
                     max(worst[1], dphase(phase_deg(shapes[1, j]), phase_deg(v2)))]
    return worst


def test_two_rib_tyre_branches_match_their_mpmath_roots():
    """rib_split = 0.3 mixes the ribs: the modes are neither 0 nor 180 deg."""
    p = two_rib_tyre(rib_split=0.3, nu=100 * TYRE.nu)
    res = seeded(p, 105.0)
    # measured: growth within 4.7e-4 relative of mpmath, phases within 0.04 deg
    check_branches(res, p, 105.0, (5, 9), mp_K_two_rib)
    # and the package's certified roots (stability.roots.find_roots) say the same
    roots = find_roots(p, [105.0], kmax=9)
    for k in (5, 9):
        growth, _, shapes = res.harmonic_modes(k)
        order = np.argsort(-roots.branch_roots[0, k].real)
        for j, i in enumerate(order):
            assert growth[j] == pytest.approx(float(roots.growth_per_rev[0, k, i]), rel=GROWTH_REL)
            assert dphase(phase_deg(shapes[1, j]), phase_deg(roots.branch_modes[0, k, i, 1])) < PHASE_DEG
    _, _, shapes = res.harmonic_modes(5)
    assert all(5 < dphase(phase_deg(shapes[1, j]), 0.0) < 175 for j in range(2))


def test_symmetric_two_rib_tyre_in_phase_is_the_thesis_tyre():
    """rib_split = 0, the same initiation on both ribs: each rib wears as the one-track tyre."""
    ribs = simulate(two_rib_tyre(), 112.0, 2.0)
    one = simulate(TYRE, 112.0, 2.0)
    scale = np.max(np.abs(one.wear_m))
    for i in range(2):
        assert np.max(np.abs(ribs.wear_m[i] - one.wear_m)) <= 1e-9 * scale
    assert np.max(np.abs(ribs.force_N.sum(axis=0) - one.force_N)) <= 1e-9 * float(TYRE.Fn0)


def test_wheelset_branches_match_their_mpmath_roots():
    """The symmetric wheelset: modes exactly in phase (1, 1) and anti-phase (1, -1); Archard
    wear (Sueoka's law, material removed) with kappa scaled 3000-fold (growth ~1e-4 per
    revolution at k = 1, 5; ~1e-2 at k = 19, whose seam leakage would swamp the slow
    harmonics if the run started with a transient or ran much longer)."""
    w = railway_wheelset()
    p = w.replace(kappa=float(w.kappa[0]) * 3e3)
    res = seeded(p, 350.0, duration=6.0, N=2048, amp=1e-9)     # kH*1 nm = 1.4 N
    assert res.sueoka
    # measured: growth within 1.8e-3 relative of mpmath, phases within 0.09 deg
    check_branches(res, p, 350.0, (1, 5), mp_K_wheelset)
    roots = find_roots(p, [350.0], kmax=5)               # and the package's certified roots
    for k in (1, 5):
        growth, _, _ = res.harmonic_modes(k)
        ref = np.sort(roots.growth_per_rev[0, k])[::-1]
        assert growth == pytest.approx(ref, rel=GROWTH_REL)
    _, _, shapes = res.harmonic_modes(5)
    assert sorted(dphase(phase_deg(shapes[1, j]), 0.0) for j in range(2)) == \
        pytest.approx([0.0, 180.0], abs=PHASE_DEG)


# ------------------------------------------------------------------ picture, command, JSON
def test_diagonal_spots_on_the_unrolled_tread(tmp_path):
    """rib_split = 0.3 at 93.5 km/h: the growing 4-spot branch is staggered (phase about
    -174 deg, rib 2 at 0.57 of rib 1: mpmath); after 1650 revolutions from a road initiation
    on rib 1 the crests on the tread sit where that mode puts them."""
    import matplotlib
    matplotlib.use("Agg")
    p = two_rib_tyre(rib_split=0.3, nu=100 * TYRE.nu)
    res = simulate(p, 93.5, 120.0, initiation=Initiation(source="road", track=1), clip=False,
                   kmax=15)
    (s, v2), _ = mp_roots(p, 93.5, 4, mp_K_two_rib)
    assert s.real > 0 and 160 < dphase(phase_deg(v2), 0.0) < 179
    k, crests, shift = res.crests()
    assert k == 4 and len(crests) == 2 and crests[0].size == 4
    # measured 0.14 deg and 0.5693 against 0.5706: the slower branch (growth -1e-3) is e^-5
    # below after 1650 revolutions
    assert dphase(shift[1], phase_deg(v2)) < 2.0
    a = res.harmonics[-1][:, 4]
    assert abs(abs(a[1] / a[0]) - abs(v2)) < 0.02
    fig = res.plot()
    tread = next(a for a in fig.axes if "tread unrolled" in a.get_title())   # one figure for any m
    assert "tread unrolled" in tread.get_title() and "phase -17" in tread.get_title()
    assert tread.get_xlabel() == "position on the circumference [deg]"
    assert [t.get_text() for t in tread.get_yticklabels()] == ["rib 1 (+b)", "rib 2 (-b)"]
    fig.savefig(tmp_path / "tread.png")


def test_wear_sim_runs_the_two_rib_preset(tmp_path):
    import json
    from simulate.cli import sim_main
    js, png = tmp_path / "s.json", tmp_path / "s.png"
    assert sim_main(["--preset", "two-rib-tyre", "--set", "rib_split=0.3", "--duration", "1",
                     "--samples-per-rev", "1024", "--out", str(png), "--json", str(js)]) == 0
    d = json.loads(js.read_text())
    ref = simulate(two_rib_tyre(rib_split=0.3), 112.0, 1.0, samples_per_rev=1024)
    assert d["tracks"]["m"] == 2 and d["tracks"]["wear_laws"] == ["veen", "veen"]
    assert np.array(d["wear_m"]).shape == (2, 1024)
    assert np.allclose(d["wear_m"], ref.wear_m, rtol=0, atol=1e-15 * ref.max_wear_m)
    k_ratio = d["tracks"]["kappa_veen"][1] / d["tracks"]["kappa_veen"][0]
    assert k_ratio == pytest.approx(0.7 / 1.3, rel=1e-12)     # kappa_i = 2 kappa (1 +- 0.3)
    assert png.stat().st_size > 0


def test_wear_sim_init_track(tmp_path, capsys):
    from simulate.cli import sim_main
    out = tmp_path / "s.png"
    code = sim_main(["--preset", "two-rib-tyre", "--init-track", "3", "--duration", "0.5",
                     "--samples-per-rev", "1024", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "--init-track 3" in err and "1..2" in err
    assert not out.exists()
    assert sim_main(["--preset", "two-rib-tyre", "--init-track", "2", "--duration", "0.5",
                     "--samples-per-rev", "1024", "--out", str(out)]) == 0
    ref = simulate(two_rib_tyre(), 112.0, 0.5, samples_per_rev=1024, initiation=Initiation(track=2))
    assert np.max(np.abs(ref.wear_m[1])) > np.max(np.abs(ref.wear_m[0])) > 0


def test_wear_sim_runs_the_wheelset_preset(tmp_path, capsys):
    from simulate.cli import sim_main
    assert sim_main(["--preset", "railway-wheelset", "--init-height", "1e-6", "--speed", "300",
                     "--duration", "0.3", "--samples-per-rev", "1024",
                     "--out", str(tmp_path / "w.png")]) == 0
    out = capsys.readouterr().out
    U0 = 0.01e-3 * 2 * math.pi * 0.46 / 1e6              # h mm per 1000 km -> m per revolution
    revs = int(out.split("(")[1].split(" revolutions")[0])
    assert "uniform wear" in out and f"{U0 * revs:.4e}, {U0 * revs:.4e} m" in out


def test_combined_tracks_lay_down_both_laws():
    """A combined track: kappa_s = U0/Fn0 (n = 1) of its kappa is Sueoka's, the rest Veen's."""
    kap, ks = (6e-9, 4e-9), (1e-9, 3e-9)
    p = BeltPair(kappa=kap, laws=("combined", "combined"), U0=tuple(k * 2000.0 for k in ks))
    one = 2 * math.pi * R / (112.0 / 3.6)
    res = simulate(p, 112.0, one * (1 + 1e-9), clip=False)
    f = res.force_N - 2000.0
    for i in range(2):
        scale = kap[i] * np.max(np.abs(f[i]))
        assert np.max(np.abs(res.veen_wear_m[i] + (kap[i] - ks[i]) * f[i])) <= 1e-9 * scale
        assert np.max(np.abs(res.sueoka_wear_m[i] - ks[i] * f[i])) <= 1e-9 * scale
    # the loop is Veen's with the whole kappa
    ve = simulate(BeltPair(kappa=kap), 112.0, 1.0, clip=False)
    co = simulate(p, 112.0, 1.0, clip=False)
    assert np.max(np.abs(co.wear_m - ve.wear_m)) <= 1e-12 * np.max(np.abs(ve.wear_m))
    with pytest.raises(ParameterError, match="track 1 = 'combined'"):
        simulate(BeltPair(laws=("combined", "veen")), 112.0, 0.5)


def test_harmonic_modes_of_one_track_is_the_chain_root():
    """m = 1: the fitted per-revolution ratio gives the k-spot root itself, Re and Im
    (measured: Re s within 1.1e-3 relative, Im s within 2e-7, of the certified roots)."""
    from stability import find_roots
    t = TYRE.replace(nu=100 * TYRE.nu)
    th = 2 * np.pi * np.arange(N) / N
    seed = 1e-6 * sum(np.cos(k * th + 0.3 * k) for k in range(1, 11))
    res = simulate(t, 105.0, 20.0, clip=False, initiation=Initiation(height=0.0), seed_wear=seed,
                   kmax=10)
    roots = find_roots(t, 105.0, kmax=10)
    for k in (3, 5, 7):
        growth, s, shapes = res.harmonic_modes(k)
        assert growth.shape == (1,) and shapes.shape == (1, 1) and abs(shapes[0, 0] - 1) < 1e-15
        assert s[0].real == pytest.approx(roots.chain[k].real, rel=3e-3)
        assert abs(s[0].imag - roots.chain[k].imag) < 1e-6
        # harmonic_growth fits the increments, harmonic_modes the ratio: both are the root's
        root_growth = math.expm1(2 * math.pi * roots.chain[k].real)
        assert growth[0] == pytest.approx(root_growth, rel=3e-3)
        assert res.harmonic_growth(k) == pytest.approx(root_growth, rel=3e-3)


def test_wear_study_refuses_several_tracks(capsys):
    from simulate.cli import study_main
    assert study_main(["--preset", "two-rib-tyre", "--vary", "rib_split", "--values", "0", "0.3",
                       "--duration", "0.5", "--samples-per-rev", "1024"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "one-track models" in err and "2 tracks" in err


# ------------------------------------------------------------------ unequal radii
def mp_roots_unequal(p, V, k, rho, K=mp_K):
    """Both roots near strip k of det(I - M(s)*E(s)) = 0, E = diag(e^(-2*pi*rho_i*s))
    (docs/theory/tracks.rst, time normalised by track 1), by mpmath from each track's own
    chain, j*k/rho_i + Log(M_ii(j*k/rho_i))/(2*pi*rho_i); modes v with v_1 = 1, fastest first."""
    mpmath.mp.dps = 30
    Om = mpmath.mpf(V) / 3.6 / float(p.radii[0])
    rhos = [mpmath.mpf(1), mpmath.mpf(rho)]

    def A(s):
        E = mpmath.diag([mpmath.exp(-2 * mpmath.pi * q * s) for q in rhos])
        return mpmath.eye(2) - mp_M(p, s, Om, K) * E
    out = []
    for i in range(2):
        kk = mpmath.mpf(k) / rhos[i]
        s0 = 1j * kk + mpmath.log(mp_M(p, 1j * kk, Om, K)[i, i]) / (2 * mpmath.pi * rhos[i])
        s = mpmath.findroot(lambda z: mpmath.det(A(z)), s0)
        a = A(s)
        out.append((complex(s), complex(-a[0, 0] / a[0, 1])))
    assert abs(out[0][0] - out[1][0]) > 1e-4                     # two distinct roots
    return sorted(out, key=lambda t: -t[0].real)


def test_unequal_radii_grow_and_phase_as_their_mpmath_roots():
    """Track 2 on 4097 samples against track 1's 4096 (r_2 - r_1 = 73 µm): its delay is its
    own revolution.  Measured at 112 km/h, 30 s: growth within 2.9e-3 relative of mpmath
    (both branches of k = 5 and 6), phases within 0.35 deg, Im s within 5e-7; the detuning
    is seen: the faster k = 5 branch grows 0.91e-3 per revolution against 1.35e-3 with
    equal radii."""
    N2 = 4097
    p = BeltPair()
    p.radii = np.array([R, R * N2 / N])
    th1, th2 = 2 * np.pi * np.arange(N) / N, 2 * np.pi * np.arange(N2) / N2
    seed = [1e-6 * sum(np.cos(k * th1 + 0.3 * k) for k in range(1, 11)),
            0.7e-6 * sum(np.sin(k * th2 + 0.1 * k) for k in range(1, 11))]
    res = simulate(p, 112.0, 30.0, clip=False, initiation=Initiation(height=0.0), seed_wear=seed,
                   kmax=10, samples_per_rev=N, settled=True)
    assert list(res.track_samples) == [N, N2] and res.tracks.radii[1] == pytest.approx(R * N2 / N)
    assert res.wear_m.shape == (2, N) and res.track_wear_m[1].shape == (N2,)
    for k in (5, 6):
        growth, s_fit, shapes = res.harmonic_modes(k)
        ref = mp_roots_unequal(p, 112.0, k, N2 / N)
        equal = mp_roots(p, 112.0, k)
        for j, (s, v2) in enumerate(ref):
            g = math.expm1(2 * math.pi * s.real)
            assert abs(g) > 1e-4
            assert growth[j] == pytest.approx(g, rel=GROWTH_REL)
            assert abs(s_fit[j].imag - s.imag) < 1e-5
            assert dphase(phase_deg(shapes[1, j]), phase_deg(v2)) < PHASE_DEG
            assert abs(shapes[1, j]) == pytest.approx(abs(v2), rel=1e-2)
        g_equal = math.expm1(2 * math.pi * equal[0][0].real)
        assert abs(growth[0] / g_equal - 1) > 5 * GROWTH_REL      # the detuning is seen


def test_unequal_radii_are_rounded_to_whole_samples_and_run_the_command(tmp_path):
    w = railway_wheelset(dr=0.001)
    res = simulate(w, 300.0, 0.3, samples_per_rev=1024, initiation=Initiation(height=1e-6))
    n2 = round(1024 * 0.461 / 0.46)
    assert list(res.track_samples) == [1024, n2]
    assert res.tracks.radii[1] == pytest.approx(0.46 * n2 / 1024, rel=1e-15)
    assert abs(res.tracks.radii[1] - 0.461) <= 0.46 / 1024 / 2
    from simulate.cli import sim_main
    import json
    js = tmp_path / "w.json"
    assert sim_main(["--preset", "railway-wheelset", "--set", "dr=0.001", "--init-height", "1e-6",
                     "--speed", "300", "--duration", "0.3", "--samples-per-rev", "1024",
                     "--out", str(tmp_path / "w.png"), "--json", str(js)]) == 0
    d = json.loads(js.read_text())
    assert d["tracks"]["radii_m"][1] == pytest.approx(0.46 * n2 / 1024, rel=1e-15)


def test_default_initiation_is_the_models_scale(tmp_path, capsys):
    """The default bump is the model's: the thesis' 1 cm x 1 mm on a tyre (and on each rib of the
    two-rib tyre), 7.5 % of the contact's static deflection Fn0/kH on a steel wheel (docs/theory/
    tracks.rst's wheelset: 0.075*70 kN/1.4e9 N/m = 3.75 um).  With it the wheelset keeps contact;
    the tyre's 1 mm on a wheel (kH*1 mm = 20 Fn0) loses it (issue 27: wear-sim exited 3)."""
    from simulate.cli import sim_main
    w = railway_wheelset()
    assert Initiation().for_model(TYRE) == Initiation(length=0.01, height=0.001)
    assert Initiation().for_model(two_rib_tyre()).height == 0.001
    assert Initiation().for_model(w).height == pytest.approx(0.075 * 70e3 / 1.4e9, rel=1e-15)
    assert Initiation(height=2e-6).for_model(w) == Initiation(length=0.01, height=2e-6)
    res = simulate(w, 200.0, 0.3, samples_per_rev=1024)
    assert res.initiation.height == pytest.approx(3.75e-6) and res.contact_loss is None
    assert 0 < np.max(np.abs(res.force_N - 70e3)) < 70e3
    argv = ["--preset", "railway-wheelset", "--speed", "200", "--duration", "0.3", "--samples-per-rev",
            "1024", "--out", str(tmp_path / "w.png")]
    assert sim_main(argv) == 0
    capsys.readouterr()
    assert sim_main(argv[:-1] + [str(tmp_path / "x.png"), "--init-height", "0.001"]) == 3
    assert "contact lost" in capsys.readouterr().err and not (tmp_path / "x.png").exists()
