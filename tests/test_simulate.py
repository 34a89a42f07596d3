"""Simulator: growth against the roots, linear vs nonlinear, 5 spots at 112 km/h, convergence, CLI."""
import json
import math

import numpy as np
import pytest

from simulate import ContactLossError, Initiation, simulate
from simulate.cli import sim_main, study_main
from simulate.study import parameter_study
from stability import load_preset
from stability.characteristic import belt_response
from stability.roots import find_roots

TYRE = load_preset("thesis-tyre")
QCAR = load_preset("thesis-quarter-car")

# simulated growth per revolution against the roots' e^(2 pi Re s) - 1: measured relative
# differences 8.2e-4 (tyre k=5), 2.7e-4 (tyre k=3), 8.8e-4 (quarter car k=1), 3.3e-4
# (quarter car k=3) at 4096 samples per revolution; tolerance ~3x the worst case
GROWTH_AGREEMENT = 3e-3


@pytest.mark.parametrize("model, V, ks", [(TYRE, 105.0, (5, 3)), (QCAR, 80.0, (1, 3))],
                         ids=["tyre", "quarter-car"])
def test_harmonic_growth_matches_roots(model, V, ks):
    m = model.replace(nu=1.09e-11)            # 100x wear: growth ~1e-3 per revolution
    r = find_roots(m, V, kmax=10)
    H = belt_response(m, 1j * np.array(ks, float), V)
    assert np.all(np.abs(H.real - 1) > 0.2)   # away from band edges
    N = 4096
    th = 2 * np.pi * np.arange(N) / N
    seed = 1e-6 * sum(np.cos(k * th + 0.3 * k) for k in range(1, 11))
    s = simulate(m, V, 30.0, clip=False, initiation=Initiation(height=0.0), seed_wear=seed)
    g = s.harmonic_growth()
    unstable, stable = ks
    assert r.growth_per_rev[unstable] > 0 > r.growth_per_rev[stable]
    for k in ks:
        assert g[k] == pytest.approx(r.growth_per_rev[k], rel=GROWTH_AGREEMENT)


@pytest.mark.parametrize("model", [TYRE, QCAR], ids=["tyre", "quarter-car"])
def test_linear_and_nonlinear_agree_for_small_initiation(model):
    lin = simulate(model, 112.0, 20.0)
    non = simulate(model, 112.0, 20.0, nonlinear=True)
    # measured: nonlinear / linear mean wear - 1 = 1.65e-3 (tyre), 1.79e-3 (quarter car)
    assert non.mean_wear_m == pytest.approx(lin.mean_wear_m, rel=5e-3)
    dF = lin.force_N[lin.initiation.cell_averages(4096, 0.3) == 0] - model.Fn0
    assert 5 < np.max(np.abs(dF)) < 60          # force variations of about 20 N (thesis 3.1.6)


def test_reference_case_gives_five_spots():
    res = simulate(TYRE, 112.0, 100.0)
    assert res.spots == 5
    # the polar contour draws R - u on R = 1.5 max|u|
    import matplotlib
    matplotlib.use("Agg")
    fig = res.plot()
    polar = [a for a in fig.axes if a.name == "polar"][0]
    r = polar.get_lines()[0].get_ydata()
    assert np.max(r) == pytest.approx(1.5 * res.max_wear_m * 1e6, rel=1e-9)
    for ax in fig.axes:
        if ax.name != "polar":
            assert "[" in ax.get_xlabel() and "[" in ax.get_ylabel()


def test_halving_the_samples_changes_mean_wear_below_one_percent():
    # required: below 1 %; measured 7.9e-5 (tyre) and 7.3e-5 (quarter car); asserted ~3x that
    tol = 2.5e-4
    a = simulate(TYRE, 112.0, 20.0, samples_per_rev=4096)
    b = simulate(TYRE, 112.0, 20.0, samples_per_rev=2048)
    assert abs(b.mean_wear_m / a.mean_wear_m - 1) < tol
    q1 = simulate(QCAR, 112.0, 20.0, samples_per_rev=4096)
    q2 = simulate(QCAR, 112.0, 20.0, samples_per_rev=2048)
    assert abs(q2.mean_wear_m / q1.mean_wear_m - 1) < tol


def test_without_clipping_the_linear_model_is_linear():
    a = simulate(TYRE, 90.0, 5.0, clip=False, initiation=Initiation(height=1e-3))
    b = simulate(TYRE, 90.0, 5.0, clip=False, initiation=Initiation(height=3e-3))
    np.testing.assert_allclose(b.wear_m, 3 * a.wear_m, rtol=1e-9, atol=1e-20)


def test_initiation_cell_averages_conserve_area():
    ini = Initiation(length=0.01, height=1e-3)
    for N in (512, 4096, 1000):
        cells = ini.cell_averages(N, 0.3)
        assert cells.sum() * 2 * math.pi / N == pytest.approx(1e-3 * 0.01 / 0.3, rel=1e-12)
    # a profile describing the same step gives nearly the same cells
    L = math.degrees(0.01 / 0.3)
    ang = np.array([0.0, L, L + 1e-9, 360.0 - 1e-9])
    hgt = np.array([1e-3, 1e-3, 0.0, 0.0])
    p = Initiation(profile=(ang, hgt)).cell_averages(4096, 0.3)
    np.testing.assert_allclose(p.sum(), ini.cell_averages(4096, 0.3).sum(), rtol=1e-6)


def test_road_initiation_acts_once():
    tyre = simulate(TYRE, 100.0, 0.5, initiation=Initiation(source="tyre"))
    road = simulate(TYRE, 100.0, 0.5, initiation=Initiation(source="road"))
    assert tyre.revolutions == road.revolutions >= 3
    np.testing.assert_allclose(tyre.history_mean_wear_m[0], road.history_mean_wear_m[0])
    assert road.history_mean_wear_m[-1] < tyre.history_mean_wear_m[-1]


def test_contact_loss_is_reported():
    with pytest.raises(ContactLossError, match="contact lost"):
        simulate(TYRE, 112.0, 1.0, nonlinear=True, initiation=Initiation(height=-0.02))
    res = simulate(TYRE, 112.0, 1.0, nonlinear=True, initiation=Initiation(height=-0.02),
                   stop_on_contact_loss=False)
    assert res.contact_loss is not None and res.contact_loss["force_N"] <= 0


def test_wear_sim_exit_3_on_contact_loss(tmp_path, capsys, monkeypatch):
    # a 2 cm dip lifts the belt off the road (Fn <= 0): numerical trouble, not bad input
    monkeypatch.chdir(tmp_path)
    code = sim_main(["--nonlinear", "--init-height", "-0.02", "--duration", "1",
                     "--samples-per-rev", "1024", "--json", "s.json", "--out", "s.png"])
    err = capsys.readouterr().err
    assert code == 3
    assert err.count("\n") == 1 and err.startswith("wear-sim: ") and "contact lost" in err
    assert "Traceback" not in err


def test_wear_study_exit_3_on_contact_loss(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code = study_main(["--vary", "kb", "--factors", "1.0", "--nonlinear", "--init-height", "-0.02",
                       "--duration", "1", "--samples-per-rev", "1024"])
    err = capsys.readouterr().err
    assert code == 3
    assert err.count("\n") == 1 and err.startswith("wear-study: ") and "contact lost" in err


def test_parameter_study():
    st = parameter_study(TYRE, "kb", speed=112.0, duration=10.0)
    assert [r.factor for r in st.rows] == [0.8, 1.0, 1.2]
    ref = [r for r in st.rows if r.factor == 1.0][0]
    assert ref.relative_mean_wear == 1.0 and ref.value == 147.0
    direct = simulate(TYRE.replace(kb=0.8 * 147.0), 112.0, 10.0)
    assert st.rows[0].relative_mean_wear == pytest.approx(direct.mean_wear_m / st.reference["mean_wear_m"])
    assert all(r.spots_eq51 == pytest.approx(5.0065, abs=1e-3) for r in st.rows)
    toe = parameter_study(TYRE, "alpha", values=[0.0, -1.0, -2.5], duration=5.0)
    assert [r.factor for r in toe.rows] == [None, None, None]
    sp = parameter_study(TYRE, "speed", factors=[1.0, 1.1], duration=5.0)
    assert sp.rows[1].spots_eq51 == pytest.approx(5.0065 / 1.1, rel=1e-4)
    q = parameter_study(load_preset("tuned-quarter-car"), "cs", factors=[1.0, 1.2], duration=5.0)
    assert q.rows[0].periods_per_rev["ma"] == pytest.approx(1.009, rel=0.01)
    assert q.rows[1].periods_per_rev["ma"] > q.rows[0].periods_per_rev["ma"]


def test_sim_json_contract(tmp_path):
    out = tmp_path / "s.json"
    assert sim_main(["--duration", "2", "--samples-per-rev", "1024", "--json", str(out),
                     "--out", str(tmp_path / "s.png")]) == 0
    d = json.loads(out.read_text())
    assert set(d) >= {"model", "speed_kmh", "duration_s", "revolutions", "angle_deg", "wear_m",
                      "mean_wear_m", "max_wear_m", "spots", "history"}
    assert len(d["angle_deg"]) == len(d["wear_m"]) == 1024
    assert d["mean_wear_m"] == pytest.approx(np.mean(d["wear_m"]))
    assert set(d["history"]) == {"time_s", "mean_wear_m", "max_wear_m"}
    assert len(d["history"]["time_s"]) == d["revolutions"]


def test_study_json_contract(tmp_path):
    out = tmp_path / "st.json"
    assert study_main(["--vary", "kb", "--duration", "2", "--samples-per-rev", "1024",
                       "--json", str(out)]) == 0
    d = json.loads(out.read_text())
    assert set(d) >= {"model", "parameter", "reference", "rows"}
    assert set(d["rows"][0]) >= {"value", "factor", "relative_mean_wear", "spots_eq51",
                                 "dominant_harmonic", "periods_per_rev"}


@pytest.mark.parametrize("main, argv", [
    (sim_main, ["--speed", "0"]),
    (sim_main, ["--duration", "-1"]),
    (sim_main, ["--samples-per-rev", "3"]),
    (sim_main, ["--init-length", "-0.01"]),
    (sim_main, ["--init-profile", "/nonexistent.csv"]),
    (sim_main, ["--out", "x.gif"]),
    (sim_main, ["--set", "mbb=3"]),
    (study_main, ["--vary", "kbb"]),
    (study_main, ["--vary", "kb", "--speed", "-4"]),
    (study_main, []),
])
def test_bad_input(main, argv, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []
