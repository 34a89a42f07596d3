"""The continuous rail (docs/theory/receptance.rst): fitted maps against the unfitted receptance.

For any K with equal radii and no patch an edge is a frequency W where an eigenvalue of
M(jW) = I - diag(kappa)*K(jW) has modulus 1, at the speed V = 3.6*r*2*pi*W/(2*pi*k + arg lambda)
(section 7).  The reference here is written from section 15's equations alone: the beam's
alpha(x, lambda), the wheelset's modal receptance and K = (I/kH + R_w + R_rail)^-1, its
eigenvalues, and Brent's method on |lambda(W)| - 1 near each fitted edge.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from stability.errors import ParameterError
from stability.tracks import railway_wheelset
from stability.sweep import stability_map
from stability.uncertainty import band_error_fields


def alpha(x, lam, EI=6.42e6, m=60.2, kp=2.5e8, cp=8.3e4, ms=267.0, kb=1.67e8, cb=1.33e5):
    """Section 15: exp(-b|x|)(cos b|x| + sin b|x|)/(8 EI b^3), b^4 = (m lam^2 + k_f)/(4 EI), Re b > 0."""
    zp = kp + cp * lam
    kf = zp - zp ** 2 / (ms * lam ** 2 + zp + kb + cb * lam)
    b4 = (m * lam ** 2 + kf) / (4 * EI)
    roots = [abs(b4) ** 0.25 * np.exp(1j * (np.angle(b4) + 2 * np.pi * q) / 4) for q in range(4)]
    b = next(r for r in roots if r.real > 0 and abs(np.angle(r)) <= np.pi / 4 + 1e-12)
    return np.exp(-b * abs(x)) * (np.cos(b * abs(x)) + np.sin(b * abs(x))) / (8 * EI * b ** 3)


def exact_K(ws, W):
    """K(jW) of the unfitted model: the wheelset's modes per axle, the beam between the contacts."""
    lam = 1j * W
    N = ws.axles
    Rw1 = sum(np.outer(s, s) / (mm * (lam ** 2 + 2 * z * (2 * np.pi * f) * lam + (2 * np.pi * f) ** 2))
              for s, mm, f, z in zip(ws.mode_shape, ws.mode_mass, ws.mode_f, ws.mode_zeta))
    R = np.zeros((2 * N, 2 * N), complex)
    for a in range(N):
        R[2 * a:2 * a + 2, 2 * a:2 * a + 2] = Rw1
    for i in range(2 * N):
        for j in range(2 * N):
            if i % 2 == j % 2:                               # same rail
                R[i, j] += alpha(ws.wheelbase * (i // 2 - j // 2), lam)
    return np.linalg.inv(np.eye(2 * N) / ws.kH + R)


def exact_edge(ws, k, v_fit):
    """The unfitted model's edge nearest the fitted one (k spots), by Brent on |lambda(W)| - 1.

    The eigenvalues' moduli sorted by size are continuous in W, so each crossing of 1 is
    bracketed on a grid without following branches."""
    kappa = np.asarray(ws.kappa)
    W0 = v_fit / (3.6 * ws.r) * k

    def lams(W):
        """ln|lambda_j| = ln|1 - nu_j| (nu the eigenvalues of diag(kappa) K: no cancellation), sorted,
        and the lambdas."""
        nu = np.linalg.eigvals(kappa[:, None] * exact_K(ws, W))
        g = 0.5 * np.log1p(np.abs(nu) ** 2 - 2 * nu.real)
        i = np.argsort(g)
        return g[i], 1 - nu[i]

    grid = W0 * np.linspace(0.98, 1.02, 160)
    f = np.array([lams(W)[0] for W in grid])                   # (n, m), sorted ln-moduli
    best = None
    for i in range(f.shape[1]):
        for c in np.flatnonzero(np.sign(f[1:, i]) * np.sign(f[:-1, i]) < 0):
            Wx = brentq(lambda W: lams(W)[0][i], grid[c], grid[c + 1], xtol=1e-12 * W0)
            if best is None or abs(Wx - W0) < abs(best[0] - W0):
                best = (Wx, lams(Wx)[1][i])
    assert best is not None, (k, v_fit)
    Wx, lam = best
    return 3.6 * ws.r * 2 * math.pi * Wx / (2 * math.pi * k + np.angle(lam))


def _check(ws, vmin, vmax, dv, kmax, n_min):
    tm = stability_map(ws, vmin, vmax, dv, kmax)
    rows, statement = band_error_fields(ws, tm.bands)
    assert "fit of rail" in statement
    checked = 0
    for b, r in zip(tm.bands, rows):
        if b.branch != "chain":                    # the chain bands (Band.branch_index: which branch)
            continue
        for side in ("from", "to"):
            if getattr(b, f"open_{side}"):
                continue
            v = getattr(b, f"v_{side}")
            ve = exact_edge(ws, b.k, v)
            lo, hi = r[f"v_{side}_range"]
            assert abs(ve - v) < 0.5, (b.k, b.branch_index, side, v, ve)
            assert lo <= ve <= hi, (b.k, b.branch_index, side, ve, lo, hi)
            checked += 1
    assert checked >= n_min
    return tm


def test_beam_receptance_formula():
    """The package's alpha is the one written above; static: 1/(8 EI b^3) with b^4 = k/(4EI)."""
    ws = railway_wheelset(track="beam")
    lam = 2j * np.pi * np.array([0.0, 50.0, 600.0, 1800.0])
    got = ws.rail.alpha(1.3, lam)
    ref = np.array([alpha(1.3, x) for x in lam])
    assert np.allclose(got, ref, rtol=1e-13, atol=0)
    ks = 2.5e8 * 1.67e8 / (2.5e8 + 1.67e8)                 # pad and ballast in series
    b = (ks / (4 * 6.42e6)) ** 0.25
    assert ws.rail.alpha(0.0, 0.0) == pytest.approx(1 / (8 * 6.42e6 * b ** 3), rel=1e-13)


def test_one_axle_on_the_beam_edges_within_half_a_kmh_and_inside_intervals():
    ws = railway_wheelset(track="beam")
    assert ws.fit_reports[0].converged and ws.fit_reports[0].f_max == 2000.0
    _check(ws, 100, 400, 2.0, 30, n_min=30)


def test_two_axles_on_one_rail():
    ws = railway_wheelset(track="beam", axles=2, wheelbase=2.5)
    assert ws.m == 4 and ws.track_names[3] == "axle 2 right (4)"
    Rr = ws.bodies[1].receptance(2j * np.pi * np.array([120.0]))[0]     # the fitted rail
    assert np.all(Rr[0, 1::2] == 0) and np.all(Rr[1, 0::2] == 0)          # the rails are not coupled
    assert abs(Rr[0, 2]) > 0.05 * abs(Rr[0, 0])                           # the axles are, through the rail
    _check(ws, 150, 350, 5.0, 8, n_min=10)


@pytest.mark.minutes   # the off-chain edges of this 4-track map are bisected on mpmath roots
def test_two_axles_on_one_rail_full_range():
    _check(railway_wheelset(track="beam", axles=2), 100, 400, 5.0, 20, n_min=60)


def test_beam_options_by_name():
    ws = railway_wheelset().replace(track="beam", EI=7.0e6, axles=2.0, wheelbase=3.0, k_pad=3e8)
    assert (ws.track, ws.axles, ws.EI, ws.wheelbase, ws.rail.k_pad) == ("beam", 2, 7.0e6, 3.0, 3e8)
    assert ws.radii.size == 4 and ws.Fn0.size == 4
    assert "EI" in ws.valid_keys() and "m_rail" in ws.parameters()
    for bad, word in (({"track": "slab"}, "track"), ({"axles": 1.5}, "axles"), ({"EI": -1.0}, "EI"),
                      ({"fit_fmin": 3000.0}, "fit_fmin")):
        with pytest.raises(ParameterError, match=word):
            railway_wheelset(**bad)
