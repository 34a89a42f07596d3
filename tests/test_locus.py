"""Encirclement loci: winding = the oracle's argument-principle count, known answers, thesis case, CLI."""
import json

import numpy as np
import pytest

from stability import load_preset
from stability.characteristic import wear_multiplier
from stability.cli.locus import main
from stability.locus import encirclement_locus
from stability.roots import find_roots

import independent as ind
from failures import force_krawczyk_failure

TYRE = load_preset("thesis-tyre")
QCAR = load_preset("thesis-quarter-car")


@pytest.mark.parametrize("model", [TYRE, QCAR], ids=["tyre", "quarter-car"])
def test_winding_equals_root_counts_over_a_sweep(model):
    W = 10.5 if model.kind == "tyre" else 15.5
    kmax = int(W - 0.5)
    V = np.arange(10, 130.01, 5.0)
    roots = find_roots(model, V, kmax=kmax)
    C = float(ind.cwear(model))
    counts, loci = [], []
    for i, v in enumerate(V):
        loc = encirclement_locus(model, v, omega_max=W)
        loci.append(loc)
        assert loc.converged, loc.message
        assert loc.winding == loc.rhp_total == roots.rhp_total[i]
        assert loc.min_distance_to_origin > 0
        # the winding against the oracle's own argument principle on its own det A (the
        # quarter car's s = 0 divided out: structural, not counted), not against the
        # locus' samples or the package's list of roots
        upper, real = ind.rhp_counts(model, float(v), kmax, C=C)
        assert (loc.rhp_upper, loc.rhp_real) == (upper, real), v
        assert loc.winding == 2 * upper + real
        counts.append(loc.winding)
    assert max(counts) >= 2       # the sweep does cross unstable bands
    # python-control's reading of the same contour data (every fourth speed, for time)
    for loc in loci[::4]:
        assert loc.control_count == loc.winding


def test_known_answer_single_unstable_k():
    # with Cwear pinned, the first-order criterion |mu(jk)| > 1 picks the unstable k;
    # choose a speed where only k = 7 has Re H(j7) > 1 for the tyre
    V = 77.0
    C = 1e-4
    mu = np.abs(wear_multiplier(TYRE, 1j * np.arange(1, 11), V, cwear=C))
    assert list(np.flatnonzero(mu > 1) + 1) == [7]
    loc = encirclement_locus(TYRE, V, cwear=C)
    assert loc.winding == 2 and loc.rhp_upper == 1 and loc.rhp_real == 0


def test_purely_stable_case_counts_zero():
    loc = encirclement_locus(TYRE, 20.0, omega_max=10.5)    # all tyre bands lie above 32 km/h for k <= 15
    assert loc.winding == 0 and loc.rhp_total == 0 and loc.control_count == 0


def test_thesis_reference_case():
    """112 km/h: the thesis reads an encirclement (unstable) in Figs 3.16-3.17 and 3.22-3.23."""
    t = encirclement_locus(TYRE, 112.0)
    assert t.winding == 0            # tyre model: no encirclement, stable
    q = encirclement_locus(QCAR, 112.0)
    assert q.winding == 2 and q.rhp_upper == 1 and q.indented   # quarter car: the 5-spot pair
    assert q.unstable_k[4] and q.unstable_k.sum() == 1
    # the raw det A passes within ~Cwear*|det M| of the origin at the integers
    ratio = np.abs(q.integer_det_A) / np.max(np.abs(q.axis_det_A))
    assert ratio.max() < 1e-3


def test_figure_axes_have_units():
    import matplotlib
    matplotlib.use("Agg")
    fig = encirclement_locus(TYRE, 100.0).plot()
    for ax in fig.axes:
        assert "[" in ax.get_xlabel() and "[" in ax.get_ylabel()


def test_cli_json_and_bad_input(tmp_path, capsys):
    out = tmp_path / "l.json"
    assert main(["--speed", "100", "--json", str(out), "--out", str(tmp_path / "l.png")]) == 0
    d = json.loads(out.read_text())
    assert set(d) >= {"model", "speed_kmh", "omega_max", "winding", "rhp_total", "rhp_upper",
                      "rhp_real", "min_distance_to_origin", "points"}
    assert d["winding"] == d["rhp_total"] == 2 and d["omega_max"] == 10.5
    assert 0 <= d["winding_offset"] < 1e-9     # how far the phase sum was from an integer
    capsys.readouterr()
    for argv in (["--speed", "0"], ["--speed", "100", "--omega-max", "10"],
                 ["--speed", "100", "--out", str(tmp_path / "no" / "x.png")],
                 ["--speed", "100", "--set", "cbx=1"], ["--speed", "fast"]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["l.json", "l.png"]


@pytest.mark.slow
def test_cli_exit_3_when_a_near_axis_root_cannot_be_certified(tmp_path, capsys, monkeypatch):
    # 1e-12 km/h above the quarter car's 5-spot band edge (the test's own mpmath solve):
    # Re s_5 ~ 1.8e-19, within the rounding of the wear term (so the sign needs mpmath), no
    # double-precision contour passes between the root and the axis and the count rests
    # on the root's certificate
    V = ind.band_edge(QCAR, 5, 105.0, 112.0, xtol=1e-14) + 1e-12
    assert 0 < ind.re_chain(QCAR, V, 5) < 1e-18
    argv = ["--model", "quarter-car", "--speed", repr(V), "--omega-max", "5.5"]
    out, js = tmp_path / "l.png", tmp_path / "l.json"
    assert main(argv + ["--json", str(js), "--out", str(out)]) == 0     # honest: certified
    assert json.loads(js.read_text())["rhp_total"] == 2
    capsys.readouterr()
    force_krawczyk_failure(monkeypatch)
    assert main(argv + ["--json", str(js), "--out", str(out)]) == 3
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err and "not proven" in err
    d = json.loads(js.read_text())                    # results written, saying what failed
    assert d["converged"] is False and "sign is not proven" in d["message"]
    assert out.stat().st_size > 0


def test_locus_winding_counts_the_certified_roots_of_several_tracks(tmp_path):
    # moved from test_tracks.py: one locus for every model, its count against the certified roots
    from stability.tracks import railway_wheelset, two_rib_tyre
    for model, V, W in ((two_rib_tyre(rib_split=0.3), 60.0, 15.5), (two_rib_tyre(), 100.0, 15.5),
                        (railway_wheelset(dr=1e-3), 200.0, 12.5)):
        loc = encirclement_locus(model, V, W)
        r = find_roots(model, [V], int(loc.omega_max))
        assert loc.winding == 2 * r.rhp_upper[0] + r.rhp_real[0] and loc.winding > 0
        assert loc.converged
    out = tmp_path / "l.json"
    assert main(["--preset", "two-rib-tyre", "--speed", "100", "--json", str(out), "--out",
                 str(tmp_path / "l.png")]) == 0
    d = json.loads(out.read_text())
    assert d["winding"] == d["rhp_total"] == 2 and d["converged"] and d["tracks"] == 2


def test_one_json_format_for_any_number_of_tracks():
    """The locus' JSON has the same keys for one track and two; per-track values are lists."""
    from stability.tracks import two_rib_tyre
    one = encirclement_locus(TYRE, 100.0, omega_max=5.5).to_dict()
    two = encirclement_locus(two_rib_tyre(), 100.0, omega_max=5.5).to_dict()
    assert set(one) == set(two)
    assert (one["tracks"], two["tracks"], len(two["cwear"])) == (1, 2, 2)    # a number for one track
    assert one["cwear"] == pytest.approx(float(ind.cwear(TYRE)), rel=1e-12)


def test_the_several_track_locus_passes_an_undamped_mode_right_of_its_pole():
    # issue 30: stability-locus --preset two-rib-tyre --set kth=0 refused "a K without poles on
    # the imaginary axis" (the map answers).  The contour now passes each pole of K on the axis
    # on a half circle right of it, inside every root's distance: at 125 km/h the roll mode's
    # root (3.7e-7 right of the axis, beside the pole) and a chain root grow.  Independently:
    # the argument principle in mpmath on the written-out determinant times the roll
    # polynomial (analytic: the pole cleared)
    from stability.tracks import two_rib_tyre
    loc = encirclement_locus(two_rib_tyre(kth=0.0), 125.0, omega_max=15.5)
    assert loc.converged and loc.indented
    assert loc.indentation == "right of the poles of K on the axis"
    cw = ind.cwear(load_preset("thesis-tyre"))
    total, real, _ = ind.count_zeros(lambda s: ind.two_rib_roll_det(s, 125.0, cw), loc.omega_max)
    assert loc.rhp_total == total == loc.control_count == 4 and loc.rhp_real == real == 0
