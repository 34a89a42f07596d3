"""A finite contact patch (docs/theory/patch.rst): F(j*k) against its closed form, band
edges that barely move while each band's peak growth scales by F(j*k)^2, certified roots
against an independent mpmath solve with the filter, the neutral notch phi*k = pi, and
the chain's asymptote moving onto the imaginary axis."""
import math

import mpmath
import numpy as np
import pytest

from stability import ParameterError, find_roots, load_preset
from stability.patch import patch_filter
from stability.sweep import stability_map

TYRE = load_preset("thesis-tyre")
QCAR = load_preset("thesis-quarter-car")


def F_closed(k, phi, pressure):
    """F(j*k) written from docs/theory/patch.rst: real on the imaginary axis (mpmath, 30 digits,
    so the cancellation of the parabolic form at small phi*k does not enter the reference)."""
    out = []
    with mpmath.workdps(30):
        for kk in np.atleast_1d(np.asarray(k, float)):
            x = mpmath.mpf(phi) * mpmath.mpf(kk)
            if pressure == "uniform":
                out.append(float(mpmath.sin(x) / x))                             # sinh(jx)/(jx)
            else:
                out.append(float(3 * (mpmath.sin(x) - x * mpmath.cos(x)) / x ** 3))   # z = jx
    return np.array(out) if np.ndim(k) else out[0]


@pytest.mark.parametrize("pressure", ["uniform", "parabolic"])
def test_filter_on_the_axis_is_its_closed_form(pressure):
    k = np.arange(1, 60)
    phi = 0.2
    F, dF = patch_filter(1j * k, phi, pressure)
    np.testing.assert_allclose(F.real, F_closed(k, phi, pressure), rtol=0, atol=1e-15)   # ~4 ulps
    assert np.max(np.abs(F.imag)) < 1e-16
    # the derivative against a central difference of the closed form along the axis
    h = 1e-5
    fd = (F_closed(k + h, phi, pressure) - F_closed(k - h, phi, pressure)) / (2 * h)
    np.testing.assert_allclose((dF * 1j).real, fd, rtol=0, atol=1e-9)      # d/dk F(jk) = j*dF/ds
    F0, _ = patch_filter(np.array([0.0, 1e-9]), phi, pressure)
    np.testing.assert_allclose(F0, 1.0, rtol=0, atol=1e-15)               # F(0) = 1


@pytest.mark.parametrize("model, pressure", [(TYRE, "uniform"), (TYRE, "parabolic"),
                                             (QCAR, "uniform")])
def test_bands_barely_move_and_growth_scales_by_F_squared(model, pressure):
    point = stability_map(model, 10, 130, dv=1.0, kmax=15, progress=False)
    m = model.replace(patch_length=0.12, patch_pressure=pressure)
    patch = stability_map(m, 10, 130, dv=1.0, kmax=15, progress=False)
    assert not patch.failed_velocities and patch.uncertified == 0
    phi = 0.06 / float(model.r)
    pairs = {(b.k, round(b.v_from)): b for b in point.bands}
    matched = 0
    for b in patch.bands:
        a = pairs.get((b.k, round(b.v_from)))
        if a is None:
            continue
        matched += 1
        if not a.open_from:
            assert abs(a.v_from - b.v_from) < 1e-3          # km/h: second order in the patch
        if not a.open_to:
            assert abs(a.v_to - b.v_to) < 1e-3
        # first order: Re s_k ~ -kappa*F(j*k)^2*Re K/(2*pi), so the peak scales by F^2
        assert b.max_growth_per_rev / a.max_growth_per_rev == pytest.approx(
            F_closed(b.k, phi, pressure) ** 2, rel=2e-3)
    assert matched >= len(point.bands) - 1


def test_roots_against_an_independent_mpmath_solve_with_the_filter():
    m = TYRE.replace(patch_length=0.12)
    V = 105.0
    r = find_roots(m, V, kmax=20)
    assert not r.failed and r.region_count == r.roots_found
    C, phi = mpmath.mpf(TYRE.cwear), mpmath.mpf(0.06) / mpmath.mpf(0.3)
    Om = mpmath.mpf(V) / mpmath.mpf("3.6") / mpmath.mpf("0.3")
    p = {k: mpmath.mpf(float(getattr(TYRE, k))) for k in ("mb", "kb", "cb", "cr")}

    def g(s):           # 1 - e^(-2 pi s)*mu(s), mu = 1 - Cwear*F^2*(1 - H), H = cr/P (tyre)
        P = p["mb"] * (Om * s) ** 2 + p["kb"] * Om * s + p["cb"] + p["cr"]
        F = mpmath.sinh(phi * s) / (phi * s)
        mu = 1 - C * F ** 2 * (1 - p["cr"] / P)
        return 1 - mpmath.exp(-2 * mpmath.pi * s) * mu

    with mpmath.workdps(40):
        for k in (1, 5, 9, 15, 20):
            ref = mpmath.findroot(g, mpmath.mpc(complex(r.chain[k])))
            assert abs(complex(ref) - complex(r.chain[k])) < 1e-13
            assert np.sign(float(ref.real)) == np.sign(r.chain[k].real) and r.chain_certified[k]


def test_notch_root_is_neutral_and_asymptote_on_the_axis():
    # 2a = 2*pi*r/15 puts phi*15 = pi: s = 15j is an exact root at every speed, neutral
    m = TYRE.replace(patch_length=2 * math.pi * 0.3 / 15)
    r = find_roots(m, 60.0, kmax=20)
    assert r.chain[15] == 15j and r.chain_neutral[15] and not r.unstable[15] and not r.failed
    assert not [b for b in stability_map(m, 30, 130, dv=1.0, kmax=16, progress=False).bands if b.k == 15]
    # with the patch F(j*k) -> 0, so Re s_k -> 0- (the theory pages (docs/theory): about -1e-10 at k = 79 for
    # 2a = 0.12 m)
    r = find_roots(TYRE.replace(patch_length=0.12), 112.0, kmax=80)
    assert not r.failed
    assert -2e-10 < r.chain[79].real < -5e-11 and r.chain_certified[79]


@pytest.mark.parametrize("changes, words", [(dict(patch_length=-0.01), "patch_length"),
                                            (dict(patch_length=0.8), "quarter"),
                                            (dict(patch_pressure="triangular"), "patch_pressure")])
def test_bad_patches_are_refused(changes, words):
    with pytest.raises(ParameterError, match=words):
        TYRE.replace(**changes)


@pytest.mark.slow
def test_report_title_page_states_the_patch_and_the_wear_law(tmp_path):
    from pypdf import PdfReader
    from reports import build_report
    m = TYRE.replace(patch_length=0.12, patch_pressure="parabolic", wear_law="sueoka", uniform_wear=0.16)
    path = tmp_path / "r.pdf"
    build_report([m], path, 100, 120, speeds=[112.0], dv=5.0, kmax=6, progress=False)
    text = PdfReader(str(path)).pages[0].extract_text()
    assert "2a = 0.12 m, parabolic pressure" in text
    assert "Sueoka's global law" in text and "0.16 mm/1000 km" in text
    assert f"kappa = {m.kappa:.6g} m/N" in text
    assert abs(m.kappa - 0.16e-3 * 2 * math.pi * 0.3 / 1e6 / (3955 + 4.6 * 9.81)) < 1e-20


def test_simulated_growth_with_the_patch_matches_the_roots():
    """The simulator's weighted mean on the sampled circumference against the certified roots
    (nu x 100 so that every harmonic's growth is well above the fit's resolution)."""
    from simulate import Initiation, simulate
    m = TYRE.replace(patch_length=0.12, nu=1.09e-11)
    V, N, kmax = 105.0, 4096, 12
    r = find_roots(m, V, kmax=kmax)
    th = 2 * math.pi * np.arange(N) / N
    seed = 1e-6 * sum(np.cos(k * th + 0.7 * k) for k in range(1, kmax + 1))
    sim = simulate(m, V, 20.0, clip=False, initiation=Initiation(height=0.0), seed_wear=seed,
                   kmax=kmax, samples_per_rev=N)
    g = sim.harmonic_growth()
    for k in range(1, kmax + 1):
        expected = np.expm1(2 * np.pi * r.chain[k].real)
        assert abs(g[k] - expected) < 3e-3 * abs(expected)     # measured worst 9.4e-4 (k = 5)
