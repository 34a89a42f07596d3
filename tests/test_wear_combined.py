"""The combined wear law (docs/theory/wear-laws.rst's last paragraph, issue 21 item 6):
kappa = kappa_veen + kappa_s, each band's share of each law, the simulator laying down both.

References: Veen's and Sueoka's laws alone (each the combined law with the other part 0),
an mpmath root of e^(2*pi*s) = 1 - kappa*K(Omega*s) with kappa from tests/independent.py's
Cwear (eq. 3.22 by mpmath.diff) plus the tread life's U0/Fn0 written here, and the share
as an mpmath central difference of that root in kappa_veen.
"""
import json
import math

import mpmath
import numpy as np
import pytest

import independent as ind
from simulate import Initiation, simulate
from stability import ParameterError, find_roots, load_preset
from stability.cli.map import main as map_main
from stability.sweep import stability_map
from stability.vehicle import VehicleModel

TYRE = load_preset("thesis-tyre")
QCAR = load_preset("thesis-quarter-car")
H = 50.0                 # mm per 1000 km: Sueoka's term ~ 40 % of Veen's (a test value, not a tyre's)


def combined(m=TYRE, **extra):
    return m.replace(wear_law="combined", **({"uniform_wear": H} | extra))


def test_sueoka_part_zero_is_veens_law():
    """a_s = a_c = 0: beta = 0, kappa_s = 0, so the combined law is Veen's."""
    for m in (TYRE, QCAR):
        c = m.replace(wear_law="combined", a_s=0.0, a_c=0.0)
        assert c.kappa == pytest.approx(m.kappa, rel=1e-14)
        assert c.cwear == pytest.approx(m.cwear, rel=1e-14)
        a, b = find_roots(m, 105.0, kmax=12), find_roots(c, 105.0, kmax=12)
        assert np.max(np.abs(a.chain - b.chain)) < 1e-13
    ve = simulate(TYRE, 112.0, 2.0)
    co = simulate(TYRE.replace(wear_law="combined", a_s=0.0, a_c=0.0), 112.0, 2.0)
    assert co.combined and co.uniform_wear_m == 0.0
    assert np.max(np.abs(co.wear_m - ve.wear_m)) <= 1e-12 * np.max(np.abs(ve.wear_m))
    assert np.all(co.sueoka_wear_m == 0)


def test_veen_part_zero_is_sueokas_law():
    """nu -> 0 (1e-40 m/N: nu must be > 0) leaves Sueoka's tread-life term alone."""
    su = TYRE.replace(wear_law="sueoka", uniform_wear=0.16)
    co = TYRE.replace(wear_law="combined", uniform_wear=0.16, nu=1e-40)
    assert co.kappa == pytest.approx(su.kappa, rel=1e-14)
    a, b = find_roots(su, 105.0, kmax=12), find_roots(co, 105.0, kmax=12)
    assert np.max(np.abs(a.chain - b.chain)) < 1e-15
    for nonlinear in (False, True):
        s1 = simulate(su, 112.0, 2.0, nonlinear=nonlinear)
        s2 = simulate(co, 112.0, 2.0, nonlinear=nonlinear)
        scale = np.max(np.abs(s1.wear_m))
        assert s2.uniform_wear_m == pytest.approx(s1.uniform_wear_m, rel=1e-14)
        # Sueoka's part is material removed (as Sueoka's law stores it); the combined
        # wear_m is the height the contact sees, u - (U - uniform) = -(U - uniform) here
        assert np.max(np.abs(s2.sueoka_wear_m - s1.wear_m)) <= 1e-12 * scale
        assert np.max(np.abs(s2.wear_m + s1.wear_m)) <= 1e-12 * scale
        assert np.max(np.abs(s2.veen_wear_m)) <= 1e-20


def kappas_independent(m, h):
    """(kappa_veen, kappa_s) [m/N] from the theory pages (docs/theory): eq. 3.22 / cr and n*U0/Fn0, U0 =
    h*1e-3*2*pi*r/1e6."""
    kv = ind.cwear(m) / mpmath.mpf(m.cr)
    U0 = mpmath.mpf(h) * 1e-3 * 2 * mpmath.pi * mpmath.mpf(m.r) / 1e6
    ks = mpmath.mpf(m.n) * U0 / ind.static_load(m)
    return kv, ks


def mp_root(m, V, k, kappa):
    """The k-spot root of e^(2*pi*s) = 1 - kappa*K(Omega*s), the tyre's K (docs/theory/general-loop.rst)."""
    mpmath.mp.dps = 30
    Om = mpmath.mpf(V) / 3.6 / mpmath.mpf(m.r)
    mb, kb, cb, cr = (mpmath.mpf(getattr(m, x)) for x in ("mb", "kb", "cb", "cr"))

    def K(lam):
        P = mb * lam ** 2 + kb * lam + cb
        return cr * P / (P + cr)
    f = lambda s: mpmath.exp(2 * mpmath.pi * s) - 1 + kappa * K(Om * s)
    return mpmath.findroot(f, mpmath.mpc(0, k))


def test_combined_roots_match_an_mpmath_root():
    c = combined()
    kv, ks = kappas_independent(TYRE, H)
    assert float(c.kappa) == pytest.approx(float(kv + ks), rel=1e-12)
    assert 0.3 < float(ks / kv) < 0.5                       # both laws matter here
    r = find_roots(c, 105.0, kmax=8)
    for k in (3, 5, 7):
        ref = mp_root(TYRE, 105.0, k, kv + ks)
        assert abs(complex(ref) - r.chain[k]) < 1e-12
        # and Veen's alone is a different root: the Sueoka term is seen
        assert abs(complex(mp_root(TYRE, 105.0, k, kv)) - r.chain[k]) > 1e-7


def test_band_shares_are_the_roots_derivatives_in_each_law():
    c = combined()
    smap = stability_map(c, 95, 115, dv=1.0, kmax=8, progress=False)
    shares = smap.law_shares()
    assert shares and len(shares) == len(smap.bands)
    kv, ks = kappas_independent(TYRE, H)
    for b, sh in zip(smap.bands, shares):
        s0 = mp_root(TYRE, b.v_max_growth, b.k, kv + ks)
        d = mpmath.mpf("1e-8")
        ds = (mp_root(TYRE, b.v_max_growth, b.k, kv * (1 + d) + ks)
              - mp_root(TYRE, b.v_max_growth, b.k, kv * (1 - d) + ks)).real / (2 * d)
        share_v = float(ds / s0.real)                       # d Re s/d kv * kv / Re s
        dss = (mp_root(TYRE, b.v_max_growth, b.k, kv + ks * (1 + d))
               - mp_root(TYRE, b.v_max_growth, b.k, kv + ks * (1 - d))).real / (2 * d)
        share_s = float(dss / s0.real)
        assert sh["veen"] == pytest.approx(share_v, rel=1e-6)
        assert sh["sueoka"] == pytest.approx(share_s, rel=1e-6)
        # to first order the shares are kappa_law/kappa: rounding by Cwear ~ 2.5e-5
        assert sh["veen"] + sh["sueoka"] == pytest.approx(1.0, abs=1e-3)
        assert sh["veen"] == pytest.approx(float(kv / (kv + ks)), abs=1e-3)
    table = smap.bands_table()
    assert "Veen share" in table and "Sueoka share" in table
    assert "law_share" in smap.to_dict()["bands"][0]
    # one law: no share column, no key
    plain = stability_map(TYRE, 95, 115, dv=1.0, kmax=8, progress=False)
    assert plain.law_shares() is None and "share" not in plain.bands_table()
    assert "law_share" not in plain.to_dict()["bands"][0]


def test_command_reports_the_shares(tmp_path):
    js = tmp_path / "m.json"
    assert map_main(["--vmin", "95", "--vmax", "115", "--dv", "1", "--kmax", "8",
                     "--set", "wear_law=combined", "--set", f"uniform_wear={H}",
                     "--json", str(js), "--out", str(tmp_path / "m.png")]) == 0
    bands = json.loads(js.read_text())["bands"]
    assert bands and all(0.5 < b["law_share"]["veen"] < 0.9 for b in bands)


def test_simulator_lays_down_both_laws():
    """Linear, unclipped, one revolution: the height increment is -(kappa_veen + kappa_s)*dFn,
    Veen's part -kappa_veen*dFn as u, Sueoka's kappa_s*dFn as material removed."""
    c = combined()
    one = 2 * math.pi * float(TYRE.r) / (112.0 / 3.6)
    res = simulate(c, 112.0, one * (1 + 1e-9), clip=False)
    assert res.revolutions == 1
    kv, ks = (float(x) for x in kappas_independent(TYRE, H))
    dF = res.force_N - float(TYRE.Fn0)
    assert np.max(np.abs(res.veen_wear_m + kv * dF)) <= 1e-9 * kv * np.max(np.abs(dF))
    assert np.max(np.abs(res.sueoka_wear_m - ks * dF)) <= 1e-9 * ks * np.max(np.abs(dF))
    assert np.allclose(res.wear_m, res.veen_wear_m - res.sueoka_wear_m, rtol=0, atol=1e-22)
    assert res.uniform_wear_m == pytest.approx(ks * float(TYRE.Fn0) / float(TYRE.n), rel=1e-10)
    # the growth of the linear loop is the combined kappa's (the root's), not Veen's
    th = 2 * np.pi * np.arange(4096) / 4096
    seed = 1e-6 * sum(np.cos(k * th + 0.3 * k) for k in range(1, 9))
    fast = combined(nu=100 * TYRE.nu, uniform_wear=1000.0)      # Sueoka ~ 8 % of Veen
    g = simulate(fast, 105.0, 20.0, clip=False, initiation=Initiation(height=0.0), seed_wear=seed,
                 kmax=8).harmonic_growth(5)
    r = find_roots(fast, 105.0, kmax=8)
    assert g == pytest.approx(float(r.growth_per_rev[5]), rel=3e-3)
    import matplotlib
    matplotlib.use("Agg")
    labels = [line.get_label() for line in res.plot().axes[0].get_lines()]
    assert any("Veen" in t for t in labels) and any("material removed" in t for t in labels)
    d = res.to_dict()
    assert d["wear_law"] == "combined" and len(d["sueoka_wear_m"]) == 4096
    assert d["kappa_veen"] == pytest.approx(kv, rel=1e-12) and d["kappa_s"] == pytest.approx(ks, rel=1e-12)


def test_combined_vehicle_matches_the_combined_tyre():
    import control
    mb, kb, cb, cr = (float(getattr(TYRE, k)) for k in ("mb", "kb", "cb", "cr"))
    K = control.tf([cr * mb, cr * kb, cr * cb], [mb, kb, cb + cr])
    v = VehicleModel.from_control(K, Fn0=float(TYRE.Fn0), r=TYRE.r, nu=TYRE.nu, n=TYRE.n,
                                  alpha=TYRE.alpha, gamma=TYRE.gamma, wear_law="combined",
                                  uniform_wear=H)
    assert v.kappa == pytest.approx(combined().kappa, rel=1e-13)


@pytest.mark.parametrize("changes, words", [
    (dict(wear_law="combined"), "needs uniform_wear"),
    (dict(wear_law="combined", uniform_wear=0.16, a_s=0.5), "not both"),
    (dict(wear_law="combined", uniform_wear=-1.0), "uniform_wear"),
    (dict(wear_law="combined", uniform_wear=0.16, kappa=1e-11), "pin"),
    (dict(wear_law="combined", uniform_wear=0.16, Cwear=1e-3), "pin"),
    (dict(wear_law="combined", uniform_wear=0.16, nu=1e-6), "Cwear"),
])
def test_combined_refusals_name_the_parameter(changes, words):
    with pytest.raises(ParameterError, match=words):
        TYRE.replace(**changes).kappa


def test_several_tracks_combined_law_sums_both_terms():
    """A several-track model's combined law: kappa_i = Veen's kappa_i + n*U0_i/Fn0_i
    (docs/theory/wear-laws.rst, docs/theory/tracks.rst), U0 from the tread life h [mm/1000 km] as
    h*1e-3*2*pi*r/1e6 per revolution; the
    simulator splits it back into the same two parts."""
    import math
    from simulate.simulator import Tracks
    from stability.tracks import MultiTrackModel, two_rib_tyre
    t = two_rib_tyre()
    A, B, C, D = t.state_space()
    common = dict(radius=[0.3, 0.31], Fn0=[2000.0, 2500.0], nu=1.09e-13)
    veen = MultiTrackModel.from_state_space(A, B, C, D, wear_law="veen", **common)
    comb = MultiTrackModel.from_state_space(A, B, C, D, wear_law="combined", uniform_wear=0.16, **common)
    U0 = 0.16e-3 * 2 * math.pi * np.array([0.3, 0.31]) / 1e6
    ks = U0 / np.array([2000.0, 2500.0])                       # n = 1
    assert np.allclose(comb.kappa, veen.kappa + ks, rtol=1e-12, atol=0)
    assert np.allclose(comb.uniform_wear_per_rev, U0, rtol=1e-12, atol=0)
    tr = Tracks.of(comb)
    assert np.allclose(tr.kappa_s, ks, rtol=1e-12) and np.allclose(tr.kappa_veen, veen.kappa, rtol=1e-9)
    rib = two_rib_tyre(wear_law="combined", uniform_wear=0.16, rib_split=0.3)
    tyre_U0 = 0.16e-3 * 2 * math.pi * 0.3 / 1e6
    ks_tyre = tyre_U0 / float(rib.tyre.Fn0)
    split = np.array([1.3, 0.7])
    assert np.allclose(rib.uniform_wear_per_rev, 2 * ks_tyre * split * rib.Fn0, rtol=1e-12)
    assert np.allclose(Tracks.of(rib).kappa_s, 2 * ks_tyre * split, rtol=1e-12)
