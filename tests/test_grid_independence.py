"""The bands do not depend on the speed grid (issue 30 items 1 and 2).

An undamped mode (the thesis tyre with kb = 0, the quarter car with ks = kb = 0) and a lightly
damped one (kb = 2 N s/m) once lost whole bands on a coarse grid, and bands were listed with a
negative peak growth.  The map of a coarse grid (7.3 km/h) must list the bands of a fine one
(0.5 km/h): the same spot numbers and branches, the same edges (to 1e-6 km/h) and peaks, and
every band's peak growth positive.
"""
from __future__ import annotations

import warnings

import pytest

from stability import load_preset, stability_map
from stability.tracks import railway_wheelset

CASES = {
    "tyre kb=0 (undamped belt)": (lambda: load_preset("thesis-tyre").replace(kb=0.0), 10, 130, 15),
    "quarter car ks=kb=0": (lambda: load_preset("thesis-quarter-car").replace(ks=0.0, kb=0.0), 10, 130, 15),
    "tyre kb=2 (lightly damped)": (lambda: load_preset("thesis-tyre").replace(kb=2.0), 10, 130, 15),
    "wheelset (two tracks)": (lambda: railway_wheelset(), 100, 400, 40),
}


def _bands(model, vmin, vmax, kmax, dv):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mp = stability_map(model, vmin, vmax, dv=dv, kmax=kmax)
    assert mp.converged and not mp.failed_velocities
    return sorted(mp.bands, key=lambda b: (b.k, b.branch_index, b.v_from))


@pytest.mark.parametrize("case", sorted(CASES))
def test_a_coarse_grid_finds_the_fine_grids_bands(case):
    make, vmin, vmax, kmax = CASES[case]
    model = make()
    coarse = _bands(model, vmin, vmax, kmax, 7.3)
    fine = _bands(model, vmin, vmax, kmax, 0.5)
    assert [(b.k, b.branch) for b in coarse] == [(b.k, b.branch) for b in fine]
    for c, f in zip(coarse, fine):
        assert c.v_from == pytest.approx(f.v_from, abs=1e-6) and c.v_to == pytest.approx(f.v_to, abs=1e-6)
        assert c.max_growth_per_rev == pytest.approx(f.max_growth_per_rev, rel=1e-6)
    assert all(b.max_growth_per_rev > 0 for b in coarse + fine)       # no "unstable" band that decays


def _roll_root(s0, v):
    """The root of the written-out two-rib det (kth = 0) near s0 at speed v [km/h] (mpmath)."""
    import mpmath
    from independent import cwear, two_rib_roll_det
    cw = cwear(load_preset("thesis-tyre"))
    with mpmath.workdps(30):
        return complex(mpmath.findroot(lambda z: two_rib_roll_det(z, v, cw), mpmath.mpc(s0)))


@pytest.mark.slow
def test_the_undamped_roll_modes_bands_and_peaks_do_not_depend_on_the_grid():
    # issue 30 item 1: the two-rib tyre with kth = 0 lost off-chain bands k = 10, 12-15 on a
    # 2.3 km/h grid; then the bands were found but their peaks were those of the grid (a
    # followed root jumped to the other chain root of its strip, 1e-6 away, where the roll
    # mode's root passes the chain: the peak is 0.01 km/h wide)
    model = load_preset("two-rib-tyre").replace(kth=0.0)
    coarse = _bands(model, 24, 33, 15, 7.3)
    fine = _bands(model, 24, 33, 15, 0.5)
    assert [(b.k, b.branch) for b in coarse] == [(b.k, b.branch) for b in fine]
    assert [b.k for b in fine if b.branch == "off-chain"] == [12, 13, 14, 15]
    for c, f in zip(coarse, fine):
        assert c.v_from == pytest.approx(f.v_from, abs=1e-6) and c.v_to == pytest.approx(f.v_to, abs=1e-6)
        assert c.max_growth_per_rev == pytest.approx(f.max_growth_per_rev, rel=1e-6)
    # each off-chain peak, independently: a zero of the written-out determinant, and a
    # maximum of its root's growth (3 m/h either side the same root grows less)
    for b in (b for b in coarse if b.branch == "off-chain"):
        z = _roll_root(b.s_peak, b.v_max_growth)
        assert abs(z - b.s_peak) <= 1e-9 * abs(b.s_peak.real)
        for dv in (-3e-3, 3e-3):
            assert _roll_root(z, b.v_max_growth + dv).real < z.real


def test_roots_beyond_kmax_make_no_band():
    # issue 30: the two-rib kth = 0 map listed off-chain bands up to k = 38 for kmax = 15 and
    # failed 90 speeds (10-24 km/h) on them: the roll mode's root lies at Im s = 37.6 at
    # 10 km/h, outside the map's region Im s < kmax + 1/2, unstable (written-out det)
    model = load_preset("two-rib-tyre").replace(kth=0.0)
    z = _roll_root(3.5e-6 + 37.6086j, 10.0)
    assert z.real > 0 and abs(z.imag - 37.6086) < 1e-3
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        low = stability_map(model, 10, 10.5, dv=0.1, kmax=15)
        high = stability_map(model, 10, 10.5, dv=0.1, kmax=40)
    for mp in (low, high):
        assert mp.converged and not mp.failed_velocities
        assert all(b.k <= mp.k[-1] for b in mp.bands)
        assert [mp.bands_at(v) for v in mp.velocities] == list(mp.rhp_upper)
    assert not [b for b in low.bands if b.branch == "off-chain"]
    off = [b for b in high.bands if b.branch == "off-chain"]
    assert [b.k for b in off] == [38] and abs(off[0].s_peak - z) <= 1e-9 * abs(z)
