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
