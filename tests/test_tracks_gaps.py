"""Gaps of the several-track layer (issue 21): unstable pole roots counted, kappa's bound,
the map's CSV and calibration line, sweep rows, patch notches, the report's detail pages."""
import math

import numpy as np
import pytest

from stability import ParameterError
from stability.tracks import railway_wheelset, two_rib_tyre


def _undamped_roll_det_mp(s, V):
    from independent import cwear, two_rib_roll_det
    from stability import load_preset
    return two_rib_roll_det(s, V, cwear(load_preset("thesis-tyre")))


def test_an_undamped_mode_driven_unstable_is_counted_and_proven():
    """kth = 0: the roll mode's root has Re s > 0 (mpmath, written out here); it is in rhp_upper,
    the strip holding it is counted (general engine), and the engine's roots agree."""
    import mpmath
    from stability.delay import delay_roots
    from stability.roots import find_roots
    from stability.tracks_roots import delay_problem
    mpmath.mp.dps = 30
    model, V = two_rib_tyre(kth=0.0), 130.0
    r = find_roots(model, [V], 4)
    assert r.complete.all() and not r.failures
    Om = V / 3.6 / 0.3
    p = 1j * math.sqrt((2.4e4 + 0.299e6 * 0.07 ** 2) / 0.21)           # the undamped roll pole
    ref = complex(mpmath.findroot(lambda z: _undamped_roll_det_mp(z, V), mpmath.mpc(0, p.imag / Om)))
    assert ref.real > 0 and 2.5 < ref.imag < 3.5
    j = np.argmin(np.abs(r.mechanical[0] - ref))
    assert abs(r.mechanical[0, j] - ref) < 1e-12 * abs(ref) and r.mechanical_certified[0, j]
    assert r.mechanical_radius[0, j] < ref.real                         # its sign is proven
    chain_unstable = int(np.sum(r.chain[0, 1:].real > 0))
    rhp_pole = int(np.sum(r.mechanical_unstable[0] & (r.mechanical[0].imag > 0)))
    assert rhp_pole == 1 and r.rhp_upper[0] == chain_unstable + 1
    assert r.strip_counts[0, 3] == 3                                    # two chain roots + the pole root
    eng = delay_roots(delay_problem(model, V), (-2e-3, 2e-2, 2.6, 3.4))     # strip 3 and the pole root
    assert eng.complete and eng.certified.all()
    mine = np.concatenate([r.chain[0, 3:].ravel(), r.mechanical[0]])
    mine = mine[(mine.imag > 2.6) & (mine.imag < 3.4) & (mine.real > -2e-3)]
    assert mine.size == 3
    assert eng.count == mine.size
    assert int(np.sum(eng.roots.real > 0)) == int(np.sum(mine.real > 0))


def test_the_map_makes_a_band_of_an_unstable_pole_root():
    from stability.sweep import stability_map
    tm = stability_map(two_rib_tyre(kth=0.0), 120.0, 134.0, dv=1.0, kmax=4)
    assert tm.converged and not tm.failed_velocities
    off = [b for b in tm.bands if b.branch == "off-chain"]
    assert off and all(b.branch_index == 0 and b.as_dict()["branch"] == "off-chain" for b in off)
    for i, v in enumerate(tm.velocities):
        assert tm.bands_at(v) == tm.rhp_upper[i]
    b = off[0]
    s = b.s_peak
    assert s.real > 0 and abs(b.max_growth_per_rev - math.expm1(2 * math.pi * s.real)) < 1e-15
    # the mode: M(s) v = e^(2 pi s) v at the peak
    from stability.tracks_roots import TrackSystem
    sysm = TrackSystem(tm.model)
    v = np.array(b.mode["ratio"]) * np.exp(1j * np.radians(b.mode["phase_deg"]))
    M = np.eye(2) - sysm.N(np.array([s]), np.array([b.v_max_growth / 3.6 / 0.3]))[0]
    assert np.linalg.norm(M @ v - np.exp(2 * math.pi * s) * v) < 1e-8


def test_kappa_is_held_to_the_loops_bound(tmp_path):
    """|eigenvalue of diag(kappa) K(inf)| < 1, the one-track |Cwear| < 1 for several tracks."""
    from stability.cli.map import main
    from stability.tracks import MultiTrackModel
    kH = 1.4e9                                      # the wheelset's K(inf) = kH*I
    assert railway_wheelset(kappa=0.9 / kH).kappa[0] == pytest.approx(0.9 / kH, rel=1e-15)
    with pytest.raises(ParameterError, match=r"pinned kappa.*allowed range \|Cwear\| < 1"):
        _ = railway_wheelset(kappa=1.1 / kH).kappa
    with pytest.raises(ParameterError, match="kappa"):
        _ = railway_wheelset(kappa=1.0).kappa
    # a coupled K(inf): the diagonal alone (0.6) passes, the eigenvalue 0.6*(1 + 0.9) = 1.14 does not
    D = 1e6 * np.array([[1.0, 0.9], [0.9, 1.0]])
    make = lambda kap: MultiTrackModel.from_state_space([[-100.0]], [[1.0, 1.0]], [[1.0], [1.0]], D,
                                                        radius=0.3, kappa=[kap, kap])
    assert make(0.5e-6).kappa.tolist() == [0.5e-6, 0.5e-6]             # 0.95 < 1
    with pytest.raises(ParameterError, match="1.14"):
        _ = make(0.6e-6).kappa
    out = tmp_path / "m.png"
    assert main(["--preset", "railway-wheelset", "--set", "kappa=1", "--out", str(out)]) == 2
    assert not out.exists()


def test_titles_name_the_set_once():
    from stability.tracks import MultiTrackModel, model_title
    assert model_title(two_rib_tyre()) == "two-rib-tyre"
    m = MultiTrackModel.from_state_space([[-100.0]], [[1.0, 1.0]], [[1.0], [1.0]], np.eye(2), radius=0.3,
                                         kappa=[1e-3, 1e-3], name="cab")
    assert model_title(m) == "multi-track 'cab'"
    import matplotlib
    matplotlib.use("Agg")
    from stability.sweep import stability_map
    ax = stability_map(two_rib_tyre(), 100.0, 101.0, dv=1.0, kmax=3).plot()
    title = ax.get_title()
    assert title.count("two-rib-tyre") == 1, title
    import matplotlib.pyplot as plt
    plt.close("all")


def _patched_two_rib_det_mp(s, V, L):
    """det(e^(2 pi s) I - M(s)), M = I - diag(kappa) F K F, the two-rib tyre with uniform patches
    of lengths L = (L1, L2) [m] (F = sinh(phi s)/(phi s), phi = L/(2 r)), in mpmath."""
    import mpmath
    from independent import cwear
    from stability import load_preset
    mp = mpmath.mpf
    kap = cwear(load_preset("thesis-tyre")) / mp("0.299e6")
    mb, cb, cr, kb = mp("4.6"), mp("0.941e6"), mp("0.299e6"), mp(147)
    Ix, b, cth, kth = mp("0.21"), mp("0.07"), mp("2.4e4"), mp(1)
    lam = s * mp(V) / mp("3.6") / mp("0.3")
    P = mb * lam ** 2 + kb * lam + cb + cr
    Q = Ix * lam ** 2 + kth * lam + cth + cr * b ** 2
    h = cr / 2
    K11 = h - h * h * (1 / P + b * b / Q)
    K12 = -h * h * (1 / P - b * b / Q)
    F = [mpmath.sinh(mp(x) / (2 * mp("0.3")) * s) / (mp(x) / (2 * mp("0.3")) * s) for x in L]
    N = mpmath.matrix([[2 * kap * F[0] * K11 * F[0], 2 * kap * F[0] * K12 * F[1]],
                       [2 * kap * F[1] * K12 * F[0], 2 * kap * F[1] * K11 * F[1]]])
    return mpmath.det((mpmath.exp(2 * mpmath.pi * s) - 1) * mpmath.eye(2) + N)


def test_an_exact_neutral_root_at_a_patch_notch_is_not_a_failure():
    """phi*k = pi (k = 5): s = 5j exactly, once per notched track, neither stable nor unstable."""
    import mpmath
    from stability.roots import find_roots
    from stability.sweep import stability_map
    mpmath.mp.dps = 30
    L5 = 2 * 0.3 * math.pi / 5                         # phi = L/(2r) = pi/5
    both = find_roots(two_rib_tyre(patch_length=L5), [60.0, 100.0], 6)
    assert both.complete.all() and not both.failures
    neutral = both.chain_neutral
    assert neutral[:, 5].all() and not neutral[:, :5].any() and not neutral[:, 6].any()
    assert (both.chain[:, 5] == 5j).all() and both.chain_certified.all() and (both.strip_counts == 2).all()
    one = find_roots(two_rib_tyre(patch_length=[L5, 0.1]), [60.0], 6)
    assert one.complete.all() and one.chain_neutral[0, 5].sum() == 1
    j = int(np.flatnonzero(one.chain_neutral[0, 5])[0])
    assert one.chain[0, 5, j] == 5j and np.allclose(one.branch_modes[0, 5, j], [1.0, 0.0])   # track 1 alone
    other = one.chain[0, 5, 1 - j]
    ref = complex(mpmath.findroot(lambda z: _patched_two_rib_det_mp(z, 60.0, (L5, 0.1)),
                                  mpmath.mpc(other.real, other.imag)))
    assert abs(ref - other) < 1e-9 * abs(ref.real) and ref.real < 0
    assert abs(_patched_two_rib_det_mp(mpmath.mpc(0, 5), 60.0, (L5, 0.1))) < 1e-25
    tm = stability_map(two_rib_tyre(patch_length=L5), 60.0, 70.0, dv=2.0, kmax=6)
    assert not tm.failed_velocities


def test_several_track_map_writes_csv_and_states_the_wear_rate(tmp_path, capsys):
    import csv
    import json
    from stability.calibration import implied_uniform_wear
    from stability.cli.map import main
    w = railway_wheelset()
    # the preset's tread wear h = 0.01 mm per 1000 km gives kappa = U0/Fn0 back (section 14)
    np.testing.assert_allclose(implied_uniform_wear(w), [0.01, 0.01], rtol=1e-12)
    out, js, cs = tmp_path / "m.png", tmp_path / "m.json", tmp_path / "m.csv"
    assert main(["--preset", "two-rib-tyre", "--set", "rib_split=0.3", "--vmin", "60", "--vmax", "80",
                 "--dv", "1", "--kmax", "8", "--out", str(out), "--json", str(js), "--csv", str(cs)]) == 0
    text = capsys.readouterr().out
    assert "x/1000 km = (1 + growth/rev)^(1e6/(2 pi r))" in text and "wear rate: track 1:" in text
    d = json.loads(js.read_text())
    rows = list(csv.DictReader(cs.read_text().splitlines()))
    assert len(rows) == len(d["bands"]) > 0
    for row, b in zip(rows, d["bands"]):
        assert int(row["k"]) == b["k"] and int(row["branch_index"]) == b["branch_index"] and row["branch"] == "chain"
        g = float(row["peak_growth_per_rev"])
        assert float(row["amplitude_per_1000km"]) == pytest.approx((1 + g) ** (1e6 / (2 * math.pi * 0.3)),
                                                               rel=1e-9)
        assert float(row["phase_deg_2"]) == pytest.approx(b["mode"]["phase_deg"][1], abs=1e-12)
    # the thesis kappa per rib: 2*kappa*(1 +- 0.3) -> h_i = kappa_i*Fn0_i*1e6/(2 pi r)*1e3 (n = 1)
    t = two_rib_tyre(rib_split=0.3)
    h = [k * f * 1e6 / (2 * math.pi * 0.3) * 1e3 for k, f in zip(t.kappa, t.Fn0)]
    assert d["calibration"]["implied_uniform_wear_mm_per_1000km"] == pytest.approx(h, rel=1e-12)
    assert d["calibration"]["warning"] is not None          # 167 mm per 1000 km is no real tread


def test_real_bands_and_sweep_rows_carry_branch_and_mode():
    """A negative kappa: strip 0 holds two unstable real roots, e^(2 pi s) = 1 - nu_j(N(s)), the
    in-phase one nu = kappa_rib*(K11 + K12)(0) and the anti-phase nu = kappa_rib*(K11 - K12)(0),
    written out here (first order: K(Omega*s) ~ K(0) at s ~ 1e-6)."""
    from stability import design_sweep
    from stability.sweep import stability_map
    kap = -6e-11
    model = two_rib_tyre(kappa=kap)
    cr, cb, cth, b = 0.299e6, 0.941e6, 2.4e4, 0.07
    nu_in = 2 * kap * cr / 2 * cb / (cb + cr)                  # K11 + K12 at 0
    nu_anti = 2 * kap * cr / 2 * cth / (cth + cr * b * b)      # K11 - K12 at 0
    tm = stability_map(model, 60.0, 70.0, dv=2.0, kmax=2)
    assert not tm.failed_velocities
    real = sorted((bd for bd in tm.bands if bd.k == 0), key=lambda bd: bd.mode["label"])
    assert len(real) == 2 and all(bd.open_from and bd.open_to for bd in real)
    assert real[0].mode["label"] == "aligned" and real[1].mode["label"] == "staggered"
    for bd, nu in zip(real, (nu_in, nu_anti)):
        assert bd.max_re == pytest.approx(math.log1p(-nu) / (2 * math.pi), rel=1e-3)
    for i in range(tm.velocities.size):
        assert tm.bands_at(tm.velocities[i], real=True) == tm.rhp_real[i] == 2
    ds = design_sweep(model, {"rib_split": [0.0]}, 60.0, 70.0, dv=2.0, kmax=2, executor="serial")
    rows = ds.bands_of(0)
    assert sorted(rows["k"].tolist()) == sorted(bd.k for bd in tm.bands)
    r0 = rows[rows["k"] == 0]
    assert set(r0["branch"]) == {"real"} and sorted(r0["mode"]) == ["aligned", "staggered"]
    for row in rows:                # symmetric ribs: exactly (1, 1) or (1, -1) (docs/theory/tracks.rst)
        assert row["ratio"].tolist() == pytest.approx([1.0, 1.0], abs=1e-9)
        assert min(abs(row["phase_deg"][1]), abs(abs(row["phase_deg"][1]) - 180)) < 1e-6
        assert row["branch_index"] in (1, 2) and math.isnan(row["veen_share"])


def test_combined_law_shares_of_the_two_rib_tyre_are_the_tyres():
    """The in-phase branch of the symmetric two-rib tyre is the thesis tyre: the same law shares
    as the one-track code (stability.wear.band_law_shares, a scalar implementation)."""
    from stability import load_preset
    from stability.sweep import stability_map
    tm = stability_map(two_rib_tyre(wear_law="combined", uniform_wear=0.16), 60.0, 80.0, dv=1.0, kmax=8)
    ref = stability_map(load_preset("thesis-tyre").replace(wear_law="combined", uniform_wear=0.16),
                        60.0, 80.0, dv=1.0, kmax=8)
    sh, rsh = tm.law_shares(), ref.law_shares()
    aligned = [(b, s) for b, s in zip(tm.bands, sh) if b.mode["label"] == "aligned"]
    assert len(aligned) == len(ref.bands) > 0
    for (b, s), rb, rs in zip(aligned, ref.bands, rsh):
        assert b.k == rb.k
        assert s["veen"] == pytest.approx(rs["veen"], rel=1e-5) and s["sueoka"] == pytest.approx(rs["sueoka"], rel=1e-5)
        assert s["veen"] + s["sueoka"] == pytest.approx(1.0, abs=1e-3)
    assert all(s is not None for s in sh)
    assert "Veen share" in tm.bands_table() and "law_share" in tm.to_dict()["bands"][0]


def test_off_chain_band_law_shares_are_the_roots_sensitivities():
    """One track, combined law, the k = 6 off-chain band of kb = 30 (issue 19's case): its law
    shares, d(Re s)/d(kappa_law)*kappa_law/Re s, against finite differences of the certified
    root (find_roots) with Veen's kappa (prop. nu) and Sueoka's (prop. uniform_wear) scaled."""
    from stability import load_preset
    from stability.roots import find_roots
    from stability.sweep import stability_map
    t0 = load_preset("thesis-tyre")
    model = t0.replace(kb=30.0, wear_law="combined", uniform_wear=0.16, nu=t0.nu * 1100)
    mp = stability_map(model, 94.0, 95.0, dv=0.1, kmax=8, progress=False)
    (b,) = mp.bands
    assert b.branch == "off-chain"
    (sh,) = mp.law_shares()

    def re_root(m):
        rs = find_roots(m, b.v_max_growth, kmax=8)
        z = np.concatenate([np.ravel(rs.mechanical), np.ravel(rs.chain)])
        z = z[np.isfinite(z) & (np.abs(z.imag - 6) < 0.5) & (z.real > 0)]
        return float(z.real.max())

    base = re_root(model)
    assert base == pytest.approx(b.max_re, rel=1e-12)
    eps = 1e-5
    fd_veen = (re_root(model.replace(nu=model.nu * (1 + eps))) - base) / (eps * base)
    fd_sueoka = (re_root(model.replace(uniform_wear=0.16 * (1 + eps))) - base) / (eps * base)
    assert sh["veen"] == pytest.approx(fd_veen, rel=1e-3)
    assert sh["sueoka"] == pytest.approx(fd_sueoka, rel=1e-2, abs=1e-8)


def test_a_chain_root_at_resonance_with_an_undamped_mode_is_certified():
    """kth = 0 at 94 km/h: 4 spots per revolution meet the roll frequency; the chain roots next to
    the pole root are certified (general engine's disc count) and agree with mpmath."""
    import mpmath
    from stability.roots import find_roots
    from stability.sweep import stability_map
    mpmath.mp.dps = 30
    model = two_rib_tyre(kth=0.0)
    r = find_roots(model, [94.0], 6)
    assert r.complete.all() and r.chain_certified.all() and r.mechanical_certified.all()
    for s in r.chain[0, 4]:
        ref = complex(mpmath.findroot(lambda z: _undamped_roll_det_mp(z, 94.0), mpmath.mpc(s.real, s.imag)))
        assert abs(ref - s) < 1e-9 * abs(ref.real)
        j = int(np.argmin(np.abs(r.chain[0, 4] - s)))
        assert r.chain_radius[0, 4, j] < abs(s.real)                  # the sign is proven
    tm = stability_map(model, 93.0, 95.0, dv=0.5, kmax=6)
    assert not tm.failed_velocities
