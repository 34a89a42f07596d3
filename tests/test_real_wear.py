"""Real wear rates (issue 18 item 2, issue 23): kappa from 1e-18 m/N to the thesis' value.

At a tread life of 0.05-0.3 mm per 1000 km (Sueoka's law, docs/theory/wear-laws.rst) kappa is
~1000 times smaller than the thesis', the wear term w = mu - 1 is ~1e-13 and the roots sit
within ~1e-13 of the axis.  Every number here is checked against an mpmath computation
written in this file: the band edge as the solution (omega, V) of the two real equations
|mu(j*omega)| = 1 and arg mu(j*omega) = 2*pi*(omega - k), and the chain root as the
solution t of e^(2*pi*t) = mu(j*k + t), both at 50 digits, from K (tests/independent.py), kappa and the patch
filter stated here (not the package's evaluators).
"""
import math

import mpmath
import numpy as np
import pytest

from stability import load_preset
from stability.cli.map import main
from stability.roots import find_roots
from stability.sweep import stability_map
from stability.vehicle import VehicleModel

import independent as ind

DPS = 50
TYRE = load_preset("thesis-tyre")
QCAR = load_preset("thesis-quarter-car")
# a three-mode vehicle (belt, unsprung, body) with broad bands: K = num/den [N/m], lambda [rad/s]
VEH_NUM = np.polymul(np.polymul([3e5, 4e3, 9e5], [1.0, 3.0, 2.5e3]), [1.0, 0.8, 60.0])
VEH_DEN = np.polymul(np.polymul([1.0, 40.0, 2.6e5], [1.0, 9.0, 3.2e3]), [1.0, 1.0, 70.0])
VEH = VehicleModel.from_coefficients(VEH_NUM, VEH_DEN, Fn0=4000.0, r=0.3)


# ------------------------------------------------------------------ independent (mpmath)
def _mpf(x):
    """An mpf, exact from a double (an mpf argument is kept at its own precision)."""
    return x if isinstance(x, mpmath.mpf) else mpmath.mpf(float(x))


contact_stiffness = ind.contact_stiffness   # K(lambda) [N/m] of the tests' oracle (section 10)


def wear_term(m, kappa, V, s):
    """w = mu - 1 = -kappa*F(s)^2*K(Omega*s), uniform patch F = sinh(phi*s)/(phi*s) (section 11)."""
    K = contact_stiffness(m)
    Om = _mpf(V) / _mpf(3.6) / _mpf(m.r)
    phi = _mpf(m.patch_length) / 2 / _mpf(m.r)
    F = mpmath.sinh(phi * s) / (phi * s) if phi > 0 else 1
    return -_mpf(kappa) * F ** 2 * K(Om * s)


def mp_edge(m, kappa, k, V0, om0=None):
    """Band edge [km/h] of spot number k near V0: |mu(j*om)| = 1, arg mu(j*om) = 2*pi*(om - k)."""
    with mpmath.workdps(DPS):
        def eqs(om, V):
            w = wear_term(m, kappa, V, mpmath.mpc(0, om))
            scale = abs(wear_term(m, kappa, V0, mpmath.mpc(0, k)))
            return [(2 * w.real + abs(w) ** 2) / scale,
                    mpmath.arg(1 + w) - 2 * mpmath.pi * (om - k)]
        om, V = mpmath.findroot(eqs, (mpmath.mpf(k if om0 is None else om0), _mpf(V0)))
        return float(V)


def mp_chain_root(m, kappa, V, k):
    """t = s_k - j*k with e^(2*pi*t) = mu(j*k + t), principal branch (section 7)."""
    with mpmath.workdps(DPS):
        jk = mpmath.mpc(0, k)
        G = lambda t: 2 * mpmath.pi * t - mpmath.log(1 + wear_term(m, kappa, V, jk + t))
        t0 = mpmath.log(1 + wear_term(m, kappa, V, jk)) / (2 * mpmath.pi)
        return mpmath.findroot(G, t0, tol=mpmath.mpf(10) ** (-2 * DPS + 10))


def sueoka_kappa_independent(m, h):
    """kappa_s = n*U0/Fn0, U0 = h*1e-3*(2*pi*r)/1e6 per revolution, Fn0 = Fl0 + mb*g (section 12)."""
    U0 = h * 1e-3 * 2 * math.pi * float(m.r) / 1e6
    return float(m.n) * U0 / (float(m.Fl0) + float(m.mb) * float(m.g))


REAL = TYRE.replace(patch_length=0.12, wear_law="sueoka", uniform_wear=0.16)


# ------------------------------------------------------------------ the realistic case
def test_realistic_tread_life_map_has_its_15_spot_band():
    kappa = sueoka_kappa_independent(TYRE, 0.16)
    assert float(REAL.kappa) == pytest.approx(kappa, rel=1e-12)
    assert 7.5e-14 < kappa < 7.6e-14                       # docs/theory/wear-laws.rst: 7.54e-14 m/N
    mp = stability_map(REAL, 10, 130, dv=0.5, kmax=15, progress=False)
    assert mp.failed_velocities == [] and mp.uncertified == 0 and mp.band_mismatches() == []
    b15 = [b for b in mp.bands if b.k == 15]
    assert len(b15) == 1
    b = b15[0]
    assert abs(b.v_from - 32.84) < 0.01 and abs(b.v_to - 37.07) < 0.01   # issue 18
    for v in (b.v_from, b.v_to):
        assert abs(v - mp_edge(REAL, kappa, 15, v)) < 1e-7
    # peak growth ~5e-11 per revolution, against the independent root at the peak speed
    t = mp_chain_root(REAL, kappa, b.v_max_growth, 15)
    growth = float(mpmath.expm1(2 * mpmath.pi * t.real))
    assert 4e-11 < growth < 6e-11
    assert b.max_growth_per_rev == pytest.approx(growth, rel=1e-9)
    # every edge of every band against the independent solve
    for band in mp.bands:
        for v, is_open in ((band.v_from, band.open_from), (band.v_to, band.open_to)):
            if not is_open:
                assert abs(v - mp_edge(REAL, kappa, band.k, v)) < 1e-7, (band.k, v)


def test_realistic_tread_life_command_exits_0(tmp_path, capsys):
    code = main(["--vmin", "10", "--vmax", "130", "--set", "patch_length=0.12", "--set",
                 "wear_law=sueoka", "--set", "uniform_wear=0.16", "--kmax", "15",
                 "--out", str(tmp_path / "m.png")])
    out = capsys.readouterr().out
    assert code == 0
    row = [ln for ln in out.splitlines() if ln.split()[:1] == ["15"]]
    assert len(row) == 1 and "32.8383" in row[0] and "37.0707" in row[0]


# ------------------------------------------------------------------ kappa -> 0
MODELS = {"tyre": TYRE, "quarter car": QCAR, "vehicle": VEH}


@pytest.mark.parametrize("name", list(MODELS))
@pytest.mark.parametrize("patch", [0.0, 0.12])
@pytest.mark.parametrize("kappa", [1e-18, 1e-14])
def test_small_kappa_maps_exact(name, patch, kappa):
    m = MODELS[name].replace(kappa=kappa, patch_length=patch)
    mp = stability_map(m, 10, 130, dv=2.0, kmax=15, progress=False)
    assert mp.failed_velocities == [] and mp.uncertified == 0 and mp.band_mismatches() == []
    assert len(mp.bands) >= 10
    edges = [(b.k, v) for b in mp.bands for v, o in ((b.v_from, b.open_from), (b.v_to, b.open_to))
             if not o]
    step = max(1, len(edges) // 6)                      # a spread of them: the test stays fast
    for k, v in edges[::step]:
        assert abs(v - mp_edge(m, kappa, k, v)) < 1e-7, (k, v)


@pytest.mark.parametrize("name", list(MODELS))
def test_roots_at_a_wear_term_of_1e13_are_certified_in_double(name):
    # kappa = 1e-18 m/N: |w| ~ kappa*|K| ~ 1e-13; in the middle of a band Re s ~ 1e-14..1e-13.
    # The certificate is relative to |w|, so double precision proves every sign
    m = MODELS[name].replace(kappa=1e-18)
    mp = stability_map(m, 10, 130, dv=5.0, kmax=15, progress=False)
    band = max((b for b in mp.bands if not (b.open_from or b.open_to)), key=lambda b: b.max_re,
               default=max(mp.bands, key=lambda b: b.max_re))
    v = 0.5 * (band.v_from + band.v_to)
    rs = find_roots(m, v, kmax=15)
    assert not rs.failed and rs.chain_certified.all()
    assert (rs.chain_dps == 16).all()                   # no mpmath needed
    t = mp_chain_root(m, 1e-18, v, band.k)
    assert 0 < float(t.real) < 1e-12
    assert float(rs.chain[band.k].real) == pytest.approx(float(t.real), rel=1e-9)


# ------------------------------------------------------------------ issue 23: a vehicle's edge
def test_vehicle_edge_at_small_kappa_against_a_50_digit_solve():
    # kappa*|K| ~ 1e-9: growth ~1e-11..1e-9 per revolution near the k = 1 band's edges; the
    # edge equation 2*Re G = kappa*|G|^2 keeps its digits (before: 8e-5 km/h off at
    # kappa = 3e-15, 0.25 km/h at 1e-18)
    for kappa in (3e-15, 1e-18):
        m = VEH.replace(kappa=kappa)
        mp = stability_map(m, 10, 130, dv=2.0, kmax=3, progress=False)
        assert mp.failed_velocities == [] and mp.uncertified == 0
        k1 = [b for b in mp.bands if b.k == 1]
        assert [(b.open_from, b.open_to) for b in k1] == [(True, False), (False, True)]
        for v in (k1[0].v_to, k1[1].v_from):
            ref = mp_edge(m, kappa, 1, v)
            assert abs(v - ref) < 1e-7, (kappa, v, ref)
        assert abs(k1[0].v_to - 55.3237017) < 1e-6 and abs(k1[1].v_from - 59.6136107) < 1e-6


def test_several_track_edges_at_a_real_wear_rate_hold_to_xtol():
    # the several-track edge equations took ln|1 - nu| from numpy's complex log1p, whose real
    # part keeps only eps/|nu| of its digits (|nu| ~ 1e-10 here): the wheelset's edges at
    # uniform_wear = 1e-4 mm per 1000 km were off by up to 2.2e-5 km/h, 200 times xtol.
    # Independently: the root of the written-out determinant (mpmath) changes sign across
    # the listed edge, within xtol
    from stability.bands import XTOL
    from stability.tracks import railway_wheelset
    model = railway_wheelset(uniform_wear=1e-4)
    mp_ = stability_map(model, 100.0, 101.5, dv=0.5, kmax=16)
    band = [b for b in mp_.bands if b.k == 16 and not b.open_from]     # the other branch: all along
    assert len(band) == 1 and 100.7 < band[0].v_from < 100.8
    det = lambda s, V: ind.tracks_det(*model.state_space(), model.kappa, model.radii, V, s)

    with mpmath.workdps(40):
        signs = []
        for V in (band[0].v_from - 2 * XTOL, band[0].v_from + 2 * XTOL):
            z0 = min(find_roots(model, [V], kmax=16).branch_roots[0][16], key=lambda z: abs(z.real))
            signs.append(mpmath.sign(mpmath.findroot(lambda x: det(x, V), mpmath.mpc(z0)).real))
    assert signs == [-1, 1]                 # stable below the edge, unstable above
