"""Design studies: boundary curves, sensitivities, parallel and resumable sweeps, chart CLI."""
import json
import math
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from stability import load_preset
from stability.cli.chart import main as chart_main
from stability import (band_sensitivities, design_sweep, root_sensitivity,
                              stability_chart)
from stability.sweep import stability_map

import independent as ind
from tables import assert_same_table

TYRE = load_preset("thesis-tyre")

# Tolerances, from measurements against the test's own mpmath solves (tests/independent.py):
# curve points lie within 7.7e-10 km/h of the independently located band edge (18 points)
CURVE_ON_EDGE = 3e-9
# root_sensitivity d s/dp: worst 5.5e-6 relative (kb; the package differentiates with a
# relative step of 1e-6, the test's differences are exact to ~1e-9); d s/dV: 4.5e-8
ROOT_SENS_AGREEMENT = 2e-5
SPEED_SENS_AGREEMENT = 2e-7
# band_sensitivities: worst 1.2e-5 relative (dv_from of the 5-spot band)
BAND_SENS_AGREEMENT = 4e-5


@pytest.fixture(scope="module")
def chart():
    return stability_chart(TYRE, "kb", (50, 400), 40, 130, kmax=6, slices=5, progress=False)


def test_boundary_curves_agree_with_root_solves_on_both_sides(chart):
    """Each sampled curve point (kb, V) is a band edge of the test's own mpmath root:
    Re s_k changes sign across it in speed, and Brent on that root finds the edge there."""
    assert {c.k for c in chart.curves} == {4, 5, 6}
    C = float(ind.cwear(TYRE))          # kb does not enter Cwear (eq. 3.22)
    checked = 0
    for c in chart.curves:
        pts = c.points
        for i in range(2, len(pts) - 2, max(1, len(pts) // 6)):
            p, v = pts[i]
            if not (50 < p < 400 and 40 < v < 130):
                continue
            m = TYRE.replace(kb=p)
            lo, hi = (ind.re_chain(m, v + dv, c.k, C=C) for dv in (-0.05, +0.05))
            assert lo * hi < 0, (c.k, p, v)
            edge = ind.band_edge(m, c.k, v - 0.05, v + 0.05, C=C, xtol=1e-12)
            assert abs(edge - v) < CURVE_ON_EDGE, (c.k, p, v, edge)
            checked += 1
    assert checked >= 15


def test_band_5_closes_at_high_damping(chart):
    c5 = [c for c in chart.curves if c.k == 5]
    assert len(c5) == 1 and not c5[0].closed
    p_tip = c5[0].points[:, 0].max()
    assert 290 < p_tip < 320         # no 5-spot band above ~306 Ns/m
    assert not [b for b in stability_map(TYRE.replace(kb=p_tip + 5), 90, 120, dv=0.5,
                                         progress=False).bands if b.k == 5]
    # the test's own mpmath root: the 5-spot peak Re s is positive 5 Ns/m below the tip
    # and negative 5 Ns/m above it
    C = float(ind.cwear(TYRE))
    assert ind.max_re(TYRE.replace(kb=p_tip - 5), 5, 95, 115, C=C)[0] > 0
    assert ind.max_re(TYRE.replace(kb=p_tip + 5), 5, 95, 115, C=C)[0] < 0


def test_root_sensitivity_matches_finite_difference():
    """d s_5/dp against central differences of the test's own mpmath root (alpha: Cwear
    recomputed by the test's own Magic Formula)."""
    for name, p, h in (("kb", 147.0, 1e-2), ("cb", 0.941e6, 10.0), ("alpha", -1.0, 1e-4),
                       ("nu", 1.09e-13, 1e-17), ("mb", 4.6, 1e-4)):
        s, dsv, dsp = root_sensitivity(TYRE, 105.0, 5, name)
        fd = complex(ind.chain_root(TYRE.replace(**{name: p + h}), 105.0, 5)
                     - ind.chain_root(TYRE.replace(**{name: p - h}), 105.0, 5)) / (2 * h)
        assert abs(dsp - fd) < ROOT_SENS_AGREEMENT * abs(fd), name
    assert abs(s - complex(ind.chain_root(TYRE, 105.0, 5))) < 1e-16
    h = 1e-3        # km/h; the central difference's own error is ~5e-8 relative here
    fdv = complex(ind.chain_root(TYRE, 105.0 + h, 5) - ind.chain_root(TYRE, 105.0 - h, 5)) / (2 * h)
    assert abs(dsv - fdv) < SPEED_SENS_AGREEMENT * abs(fdv)


def test_band_sensitivities_match_finite_differences():
    """dV_edge/dkb and d(peak growth)/dkb against central differences of band edges and
    peaks located by Brent / bounded search on the test's own mpmath root."""
    h = 0.05        # Ns/m; the differences change by < 3e-6 relative from h = 0.5 to 0.05
    C = float(ind.cwear(TYRE))
    base = stability_map(TYRE, 90, 120, dv=0.5, kmax=6, progress=False)
    sens = {s.k: s for s in band_sensitivities(base, "kb")}
    up, dn = TYRE.replace(kb=147 + h), TYRE.replace(kb=147 - h)
    assert sorted(sens) == [b.k for b in base.bands] == [5, 6]
    edge = lambda m, k, v: ind.band_edge(m, k, v - 0.3, v + 0.3, C=C, xtol=1e-12)
    peak = lambda m, b: math.expm1(2 * math.pi * ind.max_re(m, b.k, b.v_from, b.v_to, C=C)[0])
    checked = 0
    for b in base.bands:
        s = sens[b.k]
        assert (s.dv_from is None) == b.open_from and (s.dv_to is None) == b.open_to
        if s.dv_from is not None:
            fd = (edge(up, b.k, b.v_from) - edge(dn, b.k, b.v_from)) / (2 * h)
            assert s.dv_from == pytest.approx(fd, rel=BAND_SENS_AGREEMENT)
            checked += 1
        if s.dv_to is not None:
            fd = (edge(up, b.k, b.v_to) - edge(dn, b.k, b.v_to)) / (2 * h)
            assert s.dv_to == pytest.approx(fd, rel=BAND_SENS_AGREEMENT)
            checked += 1
        fd = (peak(up, b) - peak(dn, b)) / (2 * h)
        assert s.dgrowth == pytest.approx(fd, rel=BAND_SENS_AGREEMENT)
    assert checked == 3


SAMPLES = {"kb": np.linspace(100, 300, 12), "cb": np.linspace(0.85e6, 1.05e6, 12)}
GRID = dict(vmin=40, vmax=130, dv=3.0, kmax=8, chunk_size=3)


@pytest.fixture(scope="module")
def serial():
    return design_sweep(TYRE, SAMPLES, executor="serial", **GRID)


def test_sweep_matches_single_maps(serial):
    i = 5
    m = TYRE.replace(kb=SAMPLES["kb"][i], cb=SAMPLES["cb"][i])
    mp = stability_map(m, 40, 130, dv=3.0, kmax=8, progress=False)
    got = serial.bands_of(i)
    assert [(b.k, round(b.v_from, 6), round(b.v_to, 6)) for b in mp.bands] == \
        [(int(r["k"]), round(float(r["v_from"]), 6), round(float(r["v_to"]), 6)) for r in got]
    assert not serial.failed.any()


def test_process_pool_gives_identical_results(serial):
    pool = design_sweep(TYRE, SAMPLES, max_workers=2, **GRID)
    np.testing.assert_array_equal(pool.max_re, serial.max_re)
    assert_same_table(pool.bands, serial.bands)


@pytest.mark.slow                    # a dask cluster of two processes takes seconds to start
def test_dask_gives_identical_results(serial):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address="127.0.0.1:0") as cluster, \
            distributed.Client(cluster) as client:
        dk = design_sweep(TYRE, SAMPLES, executor=client.get_executor(), **GRID)
    np.testing.assert_array_equal(dk.max_re, serial.max_re)
    assert_same_table(dk.bands, serial.bands)


def test_killed_sweep_resumes_without_recomputing(serial, tmp_path):
    store = tmp_path / "sweep"
    script = textwrap.dedent(f"""
        import os, signal
        import numpy as np
        from stability import load_preset
        from stability import design_sweep
        def hook(ci):
            if len(os.listdir({str(store)!r})) >= 3:     # manifest + 2 chunks written
                os.kill(os.getpid(), signal.SIGKILL)
        design_sweep(load_preset("thesis-tyre"),
                     {{"kb": np.linspace(100, 300, 12), "cb": np.linspace(0.85e6, 1.05e6, 12)}},
                     vmin=40, vmax=130, dv=3.0, kmax=8, chunk_size=3, executor="serial",
                     store={str(store)!r}, on_chunk=hook)
    """)
    r = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert r.returncode == -9                        # killed midway
    kept = sorted(p.name for p in store.iterdir())
    assert kept == ["chunk_000000.npz", "chunk_000001.npz", "manifest.json"]
    resumed = design_sweep(TYRE, SAMPLES, executor="serial", store=store, **GRID)
    assert resumed.loaded_chunks == 2 and resumed.computed_chunks == 2
    np.testing.assert_array_equal(resumed.max_re, serial.max_re)
    assert_same_table(resumed.bands, serial.bands)
    again = design_sweep(TYRE, SAMPLES, executor="serial", store=store, **GRID)
    assert again.computed_chunks == 0
    with pytest.raises(ValueError, match="different sweep"):
        design_sweep(TYRE, {"kb": SAMPLES["kb"] + 1, "cb": SAMPLES["cb"]}, executor="serial",
                     store=store, **GRID)


def test_sweep_bad_input():
    with pytest.raises(ValueError, match="kbb"):
        design_sweep(TYRE, {"kbb": [1.0]}, 10, 130)
    with pytest.raises(ValueError, match="kb"):
        design_sweep(TYRE, {"kb": [100.0, -1.0]}, 10, 130)
    with pytest.raises(ValueError, match="same"):
        design_sweep(TYRE, {"kb": [100.0], "cb": [1e6, 2e6]}, 10, 130)


def test_chart_json_contract(tmp_path):
    out = tmp_path / "c.json"
    assert chart_main(["--vary", "kb", "--range", "100", "350", "--vmin", "90", "--vmax", "120",
                       "--kmax", "5", "--slices", "3", "--json", str(out),
                       "--out", str(tmp_path / "c.png"), "--quiet"]) == 0
    d = json.loads(out.read_text())
    assert d["model"] == "tyre" and d["parameter"] == "kb"
    assert d["range"] == [100.0, 350.0] and d["velocities_kmh"] == [90.0, 120.0]
    assert [c["k"] for c in d["curves"]] == [5]
    pts = np.array(d["curves"][0]["points"])
    assert pts.shape[1] == 2 and isinstance(d["curves"][0]["closed"], bool)
    assert np.all((pts[:, 0] >= 100) & (pts[:, 0] <= 350) & (pts[:, 1] >= 90) & (pts[:, 1] <= 120))


@pytest.mark.parametrize("argv", [["--vary", "kbb", "--range", "1", "2"],
                                  ["--vary", "kb", "--range", "300", "100"],
                                  ["--vary", "kb", "--range", "-5", "100"],
                                  ["--vary", "kb", "--range", "100", "300", "--vmin", "0"],
                                  ["--vary", "kb"]])
def test_chart_bad_input(argv, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert chart_main(argv + ["--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_regions_between_the_slices_are_found():
    """With only two slices (mb = 3 and 12 kg) no slice crosses the k = 5, 6, 7 strips in
    75-85 km/h; the grid seeding must still trace both edges of each."""
    ch = stability_chart(TYRE, "mb", (3, 12), 75, 85, kmax=8, slices=2, progress=False)
    for k in (5, 6, 7):
        cs = [c for c in ch.curves if c.k == k]
        assert len(cs) == 2
        for c in cs:
            p, v = c.points[len(c.points) // 2]
            # a band edge of the test's own mpmath root (mb enters Cwear only via Fn0:
            # ind.cwear recomputes it)
            m = TYRE.replace(mb=p)
            edge = ind.band_edge(m, k, v - 0.05, v + 0.05, xtol=1e-12)
            assert abs(edge - v) < CURVE_ON_EDGE


# ------------------------------------------------------------------ one band rule (issue 19 item 2)
def _random_set(rng):
    """A parameter set over the full ranges of tests/test_fuzz.py's ``models()``: either model,
    masses and stiffnesses x0.5..2, damping x0.01..3 (log-uniform), r x0.8..1.3, pinned Cwear
    1e-10..0.5 (log-uniform): large Cwear with light damping drives mechanical roots unstable."""
    qcar = load_preset("thesis-quarter-car")
    base = TYRE if rng.random() < 0.5 else qcar
    f = lambda: rng.uniform(0.5, 2.0)
    log_u = lambda lo, hi: 10.0 ** rng.uniform(math.log10(lo), math.log10(hi))
    ch = {"mb": base.mb * f(), "cb": base.cb * f(), "cr": base.cr * f(),
          "kb": base.kb * log_u(0.01, 3.0), "r": base.r * rng.uniform(0.8, 1.3),
          "Cwear": log_u(1e-10, 0.5)}
    if base.kind == "quarter-car":
        ch.update(ma=base.ma * f(), ms=base.ms * f(), cs=base.cs * f(), ks=base.ks * log_u(0.01, 3.0))
    return base, ch


def _same_bands(map_bands, sweep_rows):
    a = sorted((b.k, b.branch, b.open_from, b.open_to) for b in map_bands)
    b = sorted((int(r["k"]), str(r["branch"]), bool(r["open_from"]), bool(r["open_to"]))
               for r in sweep_rows)
    assert a == b
    for mb, r in zip(sorted(map_bands, key=lambda b: (b.k, b.branch, b.v_from)),
                     sorted(sweep_rows, key=lambda r: (r["k"], r["branch"], r["v_from"]))):
        assert r["v_from"] == pytest.approx(mb.v_from, abs=1e-7)
        assert r["v_to"] == pytest.approx(mb.v_to, abs=1e-7)


def test_design_sweep_keeps_the_off_chain_band_of_the_map():
    """Issue 19: the map reports a k = 6 off-chain band at kb = 30, Cwear = 0.02; the design
    sweep used to drop it ([]): both now take their bands from one rule (sweep.set_bands)."""
    mp = stability_map(TYRE.replace(kb=30.0, Cwear=0.02), 94.4, 94.6, dv=0.1, progress=False)
    ds = design_sweep(TYRE, {"kb": np.array([30.0]), "Cwear": np.array([0.02])}, 94.4, 94.6,
                      dv=0.1, executor="serial")
    assert [(b.k, b.branch) for b in mp.bands] == [(6, "off-chain")]
    _same_bands(mp.bands, ds.bands_of(0))
    assert ds.unstable[0]


def _two_hundred_sets():
    """200 random sets (tyre and quarter car, the fuzz ranges), in 20 narrow speed windows:
    40 groups (v0, base model, 5 sets) in a fixed order."""
    rng = np.random.default_rng(20261217)
    groups = []
    for _ in range(20):
        v0 = float(rng.uniform(20.0, 150.0))
        for base in (TYRE, load_preset("thesis-quarter-car")):
            sets = []
            while len(sets) < 5:
                b, ch = _random_set(rng)
                if b.kind == base.kind:
                    sets.append(ch)
            groups.append((v0, base, sets))
    return groups


@pytest.mark.parametrize("part", [range(6, 10), pytest.param([*range(0, 6), *range(10, 40)],
                                                              marks=pytest.mark.slow)],
                         ids=["sets-31-50", "the-other-180"])
def test_map_and_design_sweep_find_the_same_bands_on_200_random_sets(part):
    """200 random sets (tyre and quarter car, the fuzz ranges, off-chain cases included), in 20
    narrow speed windows of 10 sets (one design sweep each, one map per set): the map and the
    design sweep list the same bands.  Sets 31-50 (both models, an off-chain case) run by
    default, the other 180 in the slow set (``-m slow``, run by CI)."""
    kinds = {"chain": 0, "off-chain": 0, "real": 0}
    groups = _two_hundred_sets()
    for v0, base, sets in [groups[i] for i in part]:
        ds = design_sweep(base, {k: np.array([c[k] for c in sets]) for k in sets[0]}, v0,
                          v0 + 0.25, dv=0.25, kmax=5, executor="serial", chunk_size=5)
        for i, ch in enumerate(sets):
            mp = stability_map(base.replace(**ch), v0, v0 + 0.25, dv=0.25, kmax=5,
                               progress=False)
            _same_bands(mp.bands, ds.bands_of(i))
            # a failed speed would hide its bands from both: none may fail
            assert not ds.failed[i] and not mp.failed_velocities, (v0, ch)
            for b in mp.bands:
                kinds[b.branch] += 1
    assert kinds["chain"] > 0 and kinds["off-chain"] > 0       # both kinds were exercised


def test_true_runs_against_a_plain_scan():
    """The one run rule of the bands (stability.bands.true_runs) against a scan written here:
    a run ends where the mask is False or the label changes."""
    from stability.bands import true_runs
    rng = np.random.default_rng(7)
    for _ in range(300):
        n = int(rng.integers(0, 12))
        mask = rng.random(n) < 0.6
        labels = rng.integers(0, 2, n)
        for lab in (None, labels):
            want, start = [], None
            for i in range(n):
                go_on = start is not None and mask[i] and (lab is None or lab[i] == lab[i - 1])
                if start is not None and not go_on:
                    want.append((start, i - 1))
                    start = None
                if mask[i] and start is None:
                    start = i
            if start is not None:
                want.append((start, n - 1))
            assert true_runs(mask, lab) == want, (mask, lab)


def test_chart_of_a_track_parameter(tmp_path):
    # moved from test_tracks.py: one chart for every model; a slice's bands are the map's
    from stability.tracks import two_rib_tyre
    from stability.chart import stability_chart
    ch = stability_chart(two_rib_tyre(), "rib_split", (0.0, 0.3), 60, 130, kmax=8, slices=2, dv=5.0)
    assert ch.complete and ch.slices.tolist() == [0.0, 0.3] and not ch.curves
    ref = stability_map(two_rib_tyre(rib_split=0.3), 60, 130, dv=1.0, kmax=8)   # the slice is the map
    assert [(b.k, round(b.v_from, 9)) for b in ch.slice_bands[1]] == [(b.k, round(b.v_from, 9)) for b in ref.bands]
    out = tmp_path / "c.json"
    assert chart_main(["--preset", "railway-wheelset", "--vary", "mode_f_3", "--range", "80", "90", "--slices",
                       "2", "--vmin", "150", "--vmax", "200", "--kmax", "20", "--json", str(out),
                       "--out", str(tmp_path / "c.png")]) == 0
    d = json.loads(out.read_text())
    assert d["parameter"] == "mode_f_3" and len(d["slices"]) == 2 and d["slices"][0]["bands"]
    assert chart_main(["--preset", "two-rib-tyre", "--vary", "rib_split", "--range", "0", "1",
                       "--out", str(tmp_path / "x.png")]) == 2
