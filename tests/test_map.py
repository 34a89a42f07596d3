"""stability-map: exact bands, counts, JSON contract, chart data, bad input."""
import json
import subprocess
import sys

import numpy as np
import pytest

from stability import load_preset
from stability.cli.map import main
from stability.roots import find_roots
from stability.sweep import stability_map

import independent as ind
from failures import force_completeness_miscount, force_krawczyk_failure

TYRE = load_preset("thesis-tyre")
QCAR = load_preset("thesis-quarter-car")


@pytest.fixture(scope="module")
def maps():
    return {m.kind: stability_map(m, 10, 130, dv=0.1, kmax=15, progress=False) for m in (TYRE, QCAR)}


@pytest.mark.parametrize("kind", ["tyre", "quarter-car"])
def test_band_edges_agree_with_independent_root_solves(maps, kind):
    mp = maps[kind]
    assert mp.bands
    h = 1e-5       # km/h, well above the 1e-7 km/h edge tolerance
    C = float(ind.cwear(mp.model))         # the test's own Magic Formula Cwear (eq. 3.22)
    for b in mp.bands:
        probes = []
        if not b.open_from:
            probes += [(b.v_from + h, True), (b.v_from - h, False)]
        if not b.open_to:
            probes += [(b.v_to - h, True), (b.v_to + h, False)]
        # the sign of Re s_k from the test's own 30-digit solve of e^(2 pi s) = mu(s)
        for V, unstable in probes:
            assert (ind.re_chain(mp.model, V, b.k, C=C) > 0) == unstable, (b, V)


def test_tyre_bands_are_below_the_eq28_speeds(maps):
    # each k is unstable just below the speed at which k equals the belt cycles per revolution
    for b in maps["tyre"].bands:
        if b.open_to:
            continue
        v_eq = 7.2 * np.pi * TYRE.r * TYRE.fn / b.k
        assert b.v_from < b.v_to < v_eq * 1.001
    ks = [b.k for b in maps["tyre"].bands]
    assert ks == list(range(4, 16))
    b5 = [b for b in maps["tyre"].bands if b.k == 5][0]
    assert b5.v_from == pytest.approx(98.515, abs=1e-3) and b5.v_to == pytest.approx(111.213, abs=1e-3)
    # the edges against the test's own Brent solve on its mpmath root (98.515104, 111.212591)
    assert b5.v_from == pytest.approx(ind.band_edge(TYRE, 5, 98.4, 98.6), abs=1e-7)
    assert b5.v_to == pytest.approx(ind.band_edge(TYRE, 5, 111.1, 111.3), abs=1e-7)


def test_quarter_car_wide_unsprung_band(maps):
    b1 = [b for b in maps["quarter-car"].bands if b.k == 1]
    assert len(b1) == 1 and b1[0].v_from < 35 and b1[0].v_to > 105


@pytest.mark.parametrize("kind", ["tyre", "quarter-car"])
def test_rhp_count_equals_unstable_roots_listed(maps, kind):
    mp = maps[kind]
    assert not mp.failed_velocities and mp.uncertified == 0
    # each grid speed inside a band has that k unstable
    for b in mp.bands:
        inside = (mp.velocities > b.v_from) & (mp.velocities < b.v_to)
        assert np.all(mp.roots[inside, b.k - 1].real > 0)
    # the count itself at every 5 km/h, against the oracle's argument principle on its own
    # det A (the strip proof takes its signs from the package's certified list, so the
    # list is no check of the count)
    C = float(ind.cwear(mp.model))
    for i in range(0, mp.velocities.size, 50):
        V = float(mp.velocities[i])
        assert (mp.rhp_upper[i], mp.rhp_real[i]) == ind.rhp_counts(mp.model, V, 15, C=C), V
    assert mp.rhp_upper.max() >= 1


def test_coarse_grid_misses_no_band(maps):
    for m in (TYRE, QCAR):
        fine = maps[m.kind]
        coarse = stability_map(m, 10, 130, dv=40.0, kmax=15, progress=False)
        key = lambda b: (b.k, round(b.v_from, 5))
        assert sorted(map(key, coarse.bands)) == sorted(map(key, fine.bands))
        for bc, bf in zip(sorted(coarse.bands, key=key), sorted(fine.bands, key=key)):
            assert abs(bc.v_to - bf.v_to) < 1e-6 and abs(bc.v_from - bf.v_from) < 1e-6
            assert bc.max_growth_per_rev >= bf.max_growth_per_rev * (1 - 1e-9)


def test_band_peak_growth_is_the_maximum(maps):
    mp = maps["tyre"]
    for b in mp.bands:
        inside = (mp.velocities >= b.v_from) & (mp.velocities <= b.v_to)
        grid_max = np.expm1(2 * np.pi * mp.roots[inside, b.k - 1].real).max()
        assert b.max_growth_per_rev >= grid_max * (1 - 1e-12)
        assert b.v_from <= b.v_max_growth <= b.v_to


def test_json_contract(tmp_path):
    out = tmp_path / "m.json"
    png = tmp_path / "m.png"
    assert main(["--vmin", "60", "--vmax", "120", "--dv", "1", "--kmax", "8", "--json", str(out),
                 "--out", str(png), "--quiet"]) == 0
    d = json.loads(out.read_text())
    assert set(d) >= {"model", "parameters", "cwear", "velocities_kmh", "k", "roots", "real_root",
                      "rhp_upper", "rhp_real", "failed_velocities", "uncertified", "bands"}
    nV, nk = len(d["velocities_kmh"]), len(d["k"])
    assert d["model"] == "tyre" and d["k"] == list(range(1, 9)) and nV == 61
    for key in ("real", "imag", "certified"):
        assert len(d["roots"][key]) == nV and all(len(r) == nk for r in d["roots"][key])
    assert len(d["real_root"]) == len(d["rhp_upper"]) == len(d["rhp_real"]) == nV
    assert d["parameters"]["kb"] == 147.0 and d["cwear"] == pytest.approx(TYRE.cwear)
    assert d["failed_velocities"] == [] and d["uncertified"] == 0
    assert d["tracks"] == 1 and d["radii_m"] == 0.3          # one track: per-track values are numbers
    for b in d["bands"]:                                      # the one band format of every model
        assert set(b) == {"k", "branch", "branch_index", "v_from", "v_to", "open_from", "open_to",
                          "max_growth_per_rev", "v_max_growth", "amplitude_per_1000km",
                          "log10_amplitude_per_1000km", "doubling_km", "mode", "s_peak",
                          "spots_per_track"}
        assert b["mode"]["label"] == "one track" and b["branch_index"] == 1
        # the peak root is the band's: its growth per revolution is e^(2 pi Re s) - 1
        assert b["max_growth_per_rev"] == pytest.approx(np.expm1(2 * np.pi * b["s_peak"][0]), rel=1e-12)
        assert abs(b["s_peak"][1] - b["k"]) < 0.5 and b["spots_per_track"] == [b["s_peak"][1]]
    # the counts written are the oracle's argument-principle counts (every 10 km/h)
    re = np.array(d["roots"]["real"])
    for i in range(0, nV, 10):
        V = d["velocities_kmh"][i]
        assert (d["rhp_upper"][i], d["rhp_real"][i]) == ind.rhp_counts(TYRE, V, 8), V
    assert max(d["rhp_upper"]) >= 1
    # roots["real"][i][j] belongs to velocities_kmh[i], k[j]
    r = find_roots(TYRE, d["velocities_kmh"][7], kmax=8)
    assert re[7, 4] == r.chain[5].real
    assert png.stat().st_size > 0


def test_chart_shows_the_bands(maps):
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.collections import LineCollection
    mp = maps["quarter-car"]
    ax = mp.plot()
    assert "km/h" in ax.get_xlabel() and "spots" in ax.get_ylabel()
    lcs = [c for c in ax.collections if isinstance(c, LineCollection)]
    assert len(lcs) == len(mp.bands)
    spans = sorted((round(float(c.get_segments()[0][0, 0]), 6), round(float(c.get_segments()[-1][1, 0]), 6))
                   for c in lcs)
    assert spans == sorted((round(b.v_from, 6), round(b.v_to, 6)) for b in mp.bands)
    cbar_label = ax.figure.axes[-1].get_ylabel()
    assert "growth per revolution" in cbar_label
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("eq. 2.8" in t for t in labels) and any("unstable" in t for t in labels)
    # eq. 2.8 curve values
    line = [ln for ln in ax.get_lines() if "eq. 2.8" in ln.get_label()][0]
    x, y = line.get_data()
    np.testing.assert_allclose(y, 7.2 * np.pi * QCAR.r * QCAR.fn / x)


@pytest.mark.parametrize("argv, words", [
    (["--vmin", "0"], "vmin"),
    (["--vmin", "-5"], "vmin"),
    (["--vmin", "50", "--vmax", "40"], "vmax"),
    (["--dv", "0"], "dv"),
    (["--dv", "500"], "dv"),
    (["--kmax", "0"], "kmax"),
    (["--kmax", "100000"], "kmax"),
    (["--params", "/nonexistent/p.toml"], "cannot read"),
    (["--preset", "thesis-tyres"], "unknown preset"),
    (["--set", "kbb=3"], "did you mean 'kb'"),
    (["--set", "kb=-3"], "kb"),
    (["--set", "kb"], "NAME=VALUE"),
    (["--model", "tyre", "--preset", "thesis-quarter-car"], "disagrees"),
    (["--out", "/nonexistent/dir/m.png"], "does not exist"),
    (["--out", "map.jpeg"], "unknown extension"),
    (["--vmin", "abc"], "vmin"),
])
def test_bad_input(argv, words, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code = main(argv + ["--quiet"])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and words in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_bad_params_file_leaves_no_output(tmp_path):
    p = tmp_path / "p.toml"
    p.write_text('base = "thesis-tyre"\n[parameters]\nmb = -1\n')
    out = tmp_path / "x.png"
    r = subprocess.run([sys.executable, "-m", "stability.cli.map", "--params", str(p),
                        "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "mb" in r.stderr
    assert not out.exists()


def test_output_files_get_the_usual_permissions(tmp_path):
    import os
    from stability.output import write_json
    p = tmp_path / "x.json"
    write_json({"a": 1}, p)
    mask = os.umask(0)
    os.umask(mask)
    assert (p.stat().st_mode & 0o777) == (0o666 & ~mask)
    assert [q.name for q in tmp_path.iterdir()] == ["x.json"]     # no temporary left behind


def test_cli_warning_is_one_line_and_progress_on_request(tmp_path, capsys):
    # Cwear <= 0 far past the peak of the load curve: a one-line warning, the map still runs
    code = main(["--set", "Fl0=10000", "--vmin", "100", "--vmax", "110", "--dv", "5", "--kmax", "3",
                 "--out", str(tmp_path / "m.png"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 0
    err = "".join(line + "\n" for line in err.splitlines() if "tread per 1000 km" not in line)
    assert err.count("\n") == 1 and err.startswith("stability-map: warning: Cwear <= 0")
    # --progress shows the bar even though stderr is not a terminal here
    main(["--vmin", "100", "--vmax", "110", "--dv", "5", "--kmax", "3",
          "--out", str(tmp_path / "m.png"), "--progress"])
    assert "stability map [" in capsys.readouterr().err


# ------------------------------------------------------------ exit status 3
def _run_map(tmp_path, capsys, argv):
    out, js = tmp_path / "m.png", tmp_path / "m.json"
    code = main(argv + ["--out", str(out), "--json", str(js), "--quiet"])
    err = capsys.readouterr().err
    return code, err, out, js


def test_exit_3_when_a_root_cannot_be_certified(tmp_path, capsys, monkeypatch):
    # 1e-12 km/h above the quarter car's 5-spot band edge (the test's own solve) Re s_5 is
    # ~1.8e-19: within the rounding of the wear term (|w| ~ 2e-5 times 1e-14), too close to
    # the axis for double precision, so mpmath/Krawczyk must decide
    Vc = ind.band_edge(QCAR, 5, 105.0, 112.0, xtol=1e-14) + 1e-12
    assert 0 < ind.re_chain(QCAR, Vc, 5) < 1e-18
    force_krawczyk_failure(monkeypatch)
    code, err, out, js = _run_map(tmp_path, capsys, [
        "--model", "quarter-car", "--vmin", repr(Vc - 1.0), "--vmax", repr(Vc), "--dv", "0.5",
        "--kmax", "5"])
    assert code == 3
    assert err.count("\n") == 1 and "Traceback" not in err and "uncertified" in err
    d = json.loads(js.read_text())        # results written; the JSON says what failed
    assert out.stat().st_size > 0
    assert d["velocities_kmh"][-1] == Vc
    assert d["uncertified"] >= 1 and d["roots"]["certified"][-1][4] is False
    assert d["failed_velocities"] == [Vc]
    reasons = " ".join(d["failures"][0]["reasons"])
    assert d["failures"][0]["speed_kmh"] == Vc and "k=5" in reasons and "certified" in reasons


def test_exit_3_when_the_completeness_check_fails(tmp_path, capsys, monkeypatch):
    force_completeness_miscount(monkeypatch)
    code, err, out, js = _run_map(tmp_path, capsys, ["--vmin", "100", "--vmax", "110", "--dv", "5",
                                                      "--kmax", "6"])
    assert code == 3
    assert err.count("\n") == 1 and "completeness" in err
    d = json.loads(js.read_text())
    assert d["failed_velocities"] == [100.0, 105.0, 110.0]
    for f in d["failures"]:       # the strip proof (Rouche) or its contour fallback says so
        assert any("were found" in r and ("Rouche" in r or "argument principle" in r)
                   for r in f["reasons"]), f


def test_numerical_error_inside_a_command_exits_3(tmp_path, capsys, monkeypatch):
    import stability.sweep as sweep
    from stability.errors import ConvergenceError

    def diverging(*args, **kw):      # FORCES THE FAILURE: the sweep raises numerical trouble
        raise ConvergenceError("Newton did not converge for the k=3 root at 101 km/h")

    monkeypatch.setattr(sweep, "stability_map", diverging)     # the command imports it on use
    monkeypatch.chdir(tmp_path)
    code = main(["--vmin", "100", "--vmax", "110", "--quiet"])
    err = capsys.readouterr().err
    assert code == 3
    assert err == "stability-map: numerical failure: Newton did not converge for the k=3 root at 101 km/h\n"
    assert list(tmp_path.iterdir()) == []          # nothing computed, nothing written


# ------------------------------------------------------------ root swaps and large Cwear
def test_one_band_per_unstable_root_at_a_root_swap():
    # kb = 20: the belt mode is lightly damped and, near 94 km/h, the 6-spot chain root and
    # the belt root swap (the chain Newton lands on the stable one of the pair, the
    # mechanical start on the unstable one).  The strip count finds one unstable root in
    # 5.5 < Im s < 6.5: one k = 6 band, not a chain band and an overlapping off-chain band
    m = TYRE.replace(kb=20.0, Cwear=0.01)
    rs = find_roots(m, 94.0, kmax=8)
    assert not rs.failed and rs.rhp_upper == 1
    unstable = [z for z in [rs.chain[6], *np.atleast_1d(rs.mechanical)] if np.isfinite(z) and z.real > 0]
    assert len(unstable) == 1 and abs(unstable[0].imag - 6) < 0.5
    mp = stability_map(m, 90.0, 96.0, dv=0.1, kmax=8, progress=False)
    assert mp.failed_velocities == [] and mp.band_mismatches() == []
    k6 = [b for b in mp.bands if b.k == 6]
    assert len(k6) == 1 and mp.bands_at(94.0) == 1
    # its edge is where that root crosses the axis: the independent 50-digit edge solve
    from test_real_wear import mp_edge
    assert abs(k6[0].v_to - mp_edge(m, float(m.kappa), 6, k6[0].v_to, om0=5.95)) < 1e-7
    assert abs(k6[0].v_to - 94.2191) < 1e-3


LARGE_CWEAR = {            # the command lines of issue 23 and the speeds that failed before
    "Cwear=0.2": (dict(Cwear=0.2), [58.7, 60.5, 60.8, 65.2, 65.3, 97.3, 115.9, 116.1, 116.7,
                                    117.2, 117.3]),
    "kb=20 Cwear=0.01": (dict(kb=20.0, Cwear=0.01), [70.5, 80.5, 80.6, 93.9, 94.0, 94.1, 94.2,
                                                     112.6, 112.7, 112.9, 113.2]),
    "Cwear=-0.5": (dict(Cwear=-0.5), [35.5, 47.2, 71.0, 71.9, 82.4, 82.5, 82.6, 82.9, 83.0, 83.1,
                                      87.1, 96.3]),
    "Cwear=-0.99": (dict(Cwear=-0.99), [37.7, 38.0, 38.1, 47.5, 56.9, 57.5, 85.3, 96.3, 96.6, 97.2,
                                        101.8, 102.0, 102.5, 115.6, 126.1, 126.5, 127.0, 127.8]),
}


@pytest.mark.filterwarnings("ignore::UserWarning")
@pytest.mark.parametrize("case", list(LARGE_CWEAR))
def test_large_cwear_speeds_that_failed_are_proven(case):
    changes, speeds = LARGE_CWEAR[case]
    m = TYRE.replace(**changes)
    rs = find_roots(m, np.array(speeds), kmax=15)
    assert not rs.failed.any(), {float(v): rs.messages.get((i,)) for i, v in enumerate(speeds)}
    assert (rs.region_count == rs.roots_found).all() and rs.uncertified == 0
    # the counts from the roots agree with the argument principle on the right half plane
    cont = find_roots(m, np.array(speeds), kmax=15, count="contour")
    np.testing.assert_array_equal(rs.rhp_total, cont.rhp_total)


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore::UserWarning")
@pytest.mark.parametrize("case", list(LARGE_CWEAR))
def test_large_cwear_maps_have_no_failed_speed(case, tmp_path):
    changes, _ = LARGE_CWEAR[case]
    argv = ["--vmin", "10", "--vmax", "130", "--quiet", "--out", str(tmp_path / "m.png"),
            "--json", str(tmp_path / "m.json")]
    for k, v in changes.items():
        argv += ["--set", f"{k}={v}"]
    assert main(argv) == 0
    d = json.loads((tmp_path / "m.json").read_text())
    assert d["failed_velocities"] == [] and d["uncertified"] == 0
