"""What the user reads is true (issue 20): growth in real units, the simulator against the
roots, sanity warnings, provenance, commands, time estimates, figures.

The references are the test's own: the implied wear rate in closed form from the thesis'
numbers (docs/theory/wear-laws.rst), growth rates from the independent mpmath roots
(tests/independent.py), chart tips checked on the independent roots on both sides.
"""
import json
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pytest

import independent as ind
from reports import pdf as rpdf
from reports.cli import main as report_main
from simulate import simulate
from simulate.cli import sim_main
from simulate.simulator import Initiation, spot_words
from stability import VehicleModel, load_preset
from stability.calibration import GROWTH_DEFINITION, implied_uniform_wear, wear_rate_warning
from stability.cli.chart import main as chart_main
from stability.cli.locus import main as locus_main
from stability.cli.map import main as map_main
from stability.progress import Progress
from stability.sanity import sanity_warnings
from stability.tir import write_tir

TYRE = load_preset("thesis-tyre")
QCAR = load_preset("thesis-quarter-car")
FAST = ["--vmin", "100", "--vmax", "101", "--kmax", "5"]


def _cli(main, argv, capsys):
    code = main(argv)
    cap = capsys.readouterr()
    return code, cap.out, cap.err


# ------------------------------------------------------------------ 1 growth in real units
def test_implied_wear_rate_in_closed_form():
    """h = kappa*Fn0/n * 1e6/(2 pi r) * 1e3 mm per 1000 km: Veen's thesis kappa means ~128 mm
    (issue 20); Sueoka's law given 0.16 mm per 1000 km returns exactly that."""
    kappa = float(ind.cwear(TYRE)) / 0.299e6                  # Cwear = kappa*cr
    Fn0 = 3955.0 + 4.6 * 9.81
    h = kappa * Fn0 / 1.0 * 1e6 / (2 * math.pi * 0.300) * 1e3
    assert implied_uniform_wear(TYRE) == pytest.approx(h, rel=1e-9)
    assert 120 < h < 135
    assert "128 mm" in wear_rate_warning(TYRE) and "uniform_wear" in wear_rate_warning(TYRE)
    s = TYRE.replace(wear_law="sueoka", uniform_wear=0.16)
    assert implied_uniform_wear(s) == pytest.approx(0.16, rel=1e-12)
    assert wear_rate_warning(s) is None


def test_map_defines_growth_and_states_the_wear_rate(tmp_path, capsys, monkeypatch):
    """The table is printed with --json FILE too, defines growth/1000 km and states the wear
    rate; the JSON carries the same; the warning is one line on stderr."""
    monkeypatch.chdir(tmp_path)
    code, out, err = _cli(map_main, FAST + ["--json", "m.json", "--csv", "m.csv"], capsys)
    assert code == 0
    assert GROWTH_DEFINITION in out and "128.5 mm per 1000 km" in out
    assert out.splitlines()[0] == "parameters: default preset 'thesis-tyre'"
    assert err.count("\n") == 1 and "128 mm of tread per 1000 km" in err
    data = json.loads((tmp_path / "m.json").read_text())
    assert data["calibration"]["growth_definition"] == GROWTH_DEFINITION
    assert data["calibration"]["implied_uniform_wear_mm_per_1000km"] == pytest.approx(128.47, rel=1e-3)
    # the amplitude factor per 1000 km of the band, (1 + g)^(1e6/(2 pi r)), and the distance over
    # which it doubles, 1000 km ln 2 / ln(factor), from the band's own g
    b = data["bands"][0]
    revs = 1e6 / (2 * math.pi * 0.3)
    assert b["amplitude_per_1000km"] == pytest.approx((1 + b["max_growth_per_rev"]) ** revs, rel=1e-9)
    assert b["doubling_km"] == pytest.approx(1000 * math.log(2) / (revs * math.log1p(b["max_growth_per_rev"])),
                                             rel=1e-12)
    rows = (tmp_path / "m.csv").read_text().splitlines()
    assert rows[0].startswith("k,branch,branch_index,v_from_kmh,v_to_kmh")
    assert len(rows) == 1 + len(data["bands"])
    assert [float(x) for x in rows[1].split(",")[3:5]] == [b["v_from"], b["v_to"]]
    # --json - and --quiet silence the table; calibrated, the warning goes
    code, out, err = _cli(map_main, FAST + ["--out", "m.png", "--json", "-", "--set",
                                            "wear_law=sueoka", "--set", "uniform_wear=0.16"], capsys)
    assert code == 0 and json.loads(out)["calibration"]["warning"] is None and err == ""
    assert _cli(map_main, FAST + ["--quiet"], capsys)[1] == ""


# ------------------------------------------------------------------ 2 simulator vs roots
def test_default_simulation_grows_like_the_roots():
    """The issue's case: harmonic_growth(5) was +8.2e-4 (the response to the bump); the
    increments give the root's e^(2 pi Re s5) - 1 = -1.51e-5."""
    root = math.expm1(2 * math.pi * ind.re_chain(TYRE, 112.0, 5))
    assert root == pytest.approx(-1.51e-5, rel=5e-3)
    clipped = simulate(TYRE, 112.0, 100.0)
    # clipping couples the harmonics: measured -1.4945e-5 against -1.5083e-5 (0.9 %)
    assert clipped.harmonic_growth(5) == pytest.approx(root, rel=2e-2)
    assert "clip" in clipped.growth_estimate().method
    linear = simulate(TYRE, 112.0, 100.0, clip=False)
    # measured relative difference 1e-5 (k = 5) .. 1e-3 (k = 4)
    for k in (1, 4, 5, 10):
        g = math.expm1(2 * math.pi * ind.re_chain(TYRE, 112.0, k))
        assert linear.harmonic_growth(k) == pytest.approx(g, rel=3e-3), k
    assert "homogeneous recursion" in linear.growth_estimate().method


@pytest.mark.slow
def test_quarter_car_at_112_says_five_spots_grow_beside_the_largest_amplitude():
    """Quarter car, 112 km/h: the roots say k = 5 grows; the default run's largest amplitude
    is k = 1.  Every page names k = 5 as the fastest-growing one, beside k = 1."""
    unstable = [k for k in range(1, 16) if ind.re_chain(QCAR, 112.0, k) > 0]
    assert unstable == [5]
    res = simulate(QCAR, 112.0, 100.0)
    assert res.spots == 1 and res.fastest()[:1] == (5,) and res.fastest()[2] == "roots"
    text = res.spots_text()
    assert text.startswith("fastest-growing 5 spots") and "largest amplitude 1 spot" in text
    lin = simulate(QCAR, 112.0, 100.0, clip=False)
    k, g, source = lin.fastest()
    assert (k, source) == (5, "measured")
    assert g == pytest.approx(math.expm1(2 * math.pi * ind.re_chain(QCAR, 112.0, 5)), rel=1e-2)
    # the report's speed page takes its growth from the cross-check: they cannot disagree
    cc = rpdf.cross_check(QCAR, 112.0)
    assert cc.from_roots == cc.from_simulation == [5]
    data = rpdf.ReportData(model=QCAR, map=None, speeds=[112.0], roots={}, loci={112.0: _Winding()},
                           sims={112.0: res}, cross=[cc], study=None)
    title = rpdf._speed_title(data, 112.0)
    assert "fastest-growing 5 spots" in title and "largest amplitude 1 spot" in title


class _Winding:
    winding = 2


# ------------------------------------------------------------------ 3 sanity warnings
def test_sanity_warnings():
    import control
    K = control.tf([2.99e5 * 4.6, 2.99e5 * 147, 2.99e5 * 9.41e5], [4.6, 147, 9.41e5 + 2.99e5])
    assert sanity_warnings(VehicleModel.from_control(K, Fn0=4000.1, r=0.3)) == []
    bad = sanity_warnings(VehicleModel.from_control(-K, Fn0=4000.1, r=0.3))
    assert any("K(0) = -2.269e+05 N/m < 0" in w for w in bad)
    assert any("K(inf) = -2.99e+05 N/m < 0" in w for w in bad)
    # a pure delay-like phase: Re K(jW) < 0 everywhere (K = -1e5 N/m, a constant)
    neg = VehicleModel.from_coefficients([-1e5], [1.0], Fn0=4000.0, r=0.3)
    assert any("every spot number is unstable" in w for w in sanity_warnings(neg))
    t = TYRE.replace(patch_pressure="parabolic")
    assert any("patch_pressure has no effect" in w for w in sanity_warnings(t, ["patch_pressure"]))
    s = TYRE.replace(wear_law="sueoka", uniform_wear=0.16, nu=1e-12)
    lines = sanity_warnings(s, ["wear_law", "uniform_wear", "nu"])
    assert lines == ["--set nu is ignored: Sueoka's law with uniform_wear takes kappa = "
                     "n*U0/Fn0 from the tread life"]


def test_sanity_warnings_reach_the_command_line(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, err = _cli(locus_main, ["--speed", "100", "--quiet", "--set",
                                     "patch_pressure=parabolic"], capsys)
    assert code == 0 and "warning: patch_pressure has no effect without patch_length" in err


# ------------------------------------------------------------------ 4 provenance
def test_provenance_of_a_tir_file(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.warns(UserWarning, match="camber terms differ"):   # zero camber here: the same
        write_tir(TYRE.replace(Fzn=4500.0), tmp_path / "t.tir")
    text = (tmp_path / "t.tir").read_text()
    (tmp_path / "nb.tir").write_text("\n".join(line for line in text.splitlines()
                                               if not line.strip().upper().startswith("BELT_MASS")))
    code, out, err = _cli(map_main, FAST + ["--tir", "nb.tir", "--set", "kb=150"], capsys)
    assert code == 0
    lines = out.splitlines()
    assert lines[0] == "parameters: default preset 'thesis-tyre'; tyre data from nb.tir; --set kb"
    assert lines[1].startswith("  from nb.tir (FITTYP") and "Magic Formula" in lines[1]
    assert lines[2].startswith("  derived: cb, cr not derived (no --tir-fn")
    inherited = lines[3]
    assert inherited.startswith("  inherited from the base set:")
    assert "mb" in inherited and "cb" in inherited and "kb" not in inherited.split(":")[1].split(", ")
    assert "differs by -11 % from the file's FNOMIN = 4500.0 N" in err
    assert "nb.tir has no BELT_MASS: mb = 4.6 kg" in err


# ------------------------------------------------------------------ 5 commands
def test_chart_prints_where_each_region_closes(tmp_path, capsys, monkeypatch):
    """The 5-spot region of the thesis tyre closes at kb ~ 307.8 Ns/m: Re s_5 > 0 just below
    that kb at the tip's speed, < 0 everywhere above it; the JSON says closed."""
    monkeypatch.chdir(tmp_path)
    code, out, _ = _cli(chart_main, ["--vary", "kb", "--range", "50", "400", "--vmin", "95",
                                     "--vmax", "115", "--kmax", "5", "--slices", "4", "--json",
                                     "c.json", "--csv", "c.csv"], capsys)
    assert code == 0
    data = json.loads((tmp_path / "c.json").read_text())
    c5 = [c for c in data["curves"] if c["k"] == 5][0]
    assert c5["closed"] and c5["closes_at_high"] is not None and c5["closes_at_low"] is None
    tip, v = c5["closes_at_high"]["value"], c5["closes_at_high"]["speed_kmh"]
    assert f"k = 5: closes at kb = {tip:.4g} Ns/m" in out and "all bands close at kb" in out
    assert ind.re_chain(TYRE.replace(kb=tip - 1.0), v, 5) > 0
    for V in np.linspace(v - 3, v + 3, 7):
        assert ind.re_chain(TYRE.replace(kb=tip + 1.0), V, 5) < 0
    rows = (tmp_path / "c.csv").read_text().splitlines()
    assert rows[0].startswith("parameter,value,k") and all(r.startswith("kb,") for r in rows[1:])


def test_reprs_are_short_and_useful():
    from stability.sweep import stability_map
    m = stability_map(TYRE, 90, 120, dv=0.5, kmax=8)
    r = repr(m)
    assert len(r) < 300 and "k=5 98.515-111.213" in r
    s = repr(simulate(TYRE, 112.0, 2.0))
    assert len(s) < 300 and "Veen's law" in s
    assert repr(m.rootset).startswith("RootSet(tyre, 61 speeds 90..120 km/h") and len(repr(m.rootset)) < 200
    from stability.locus import encirclement_locus
    r = repr(encirclement_locus(TYRE, 100.0))
    assert len(r) < 200 and "winding 2, rhp_total 2" in r


def test_help_shows_defaults_units_and_names(capsys):
    for main, name in ((map_main, "stability-map.png"), (chart_main, "stability-chart.png"),
                       (locus_main, "stability-locus.png"), (sim_main, "wear-sim.png"),
                       (report_main, "report.pdf")):
        assert main(["--help"]) == 0
        out = "".join(capsys.readouterr().out.split())      # argparse wraps at hyphens too
        assert f"default{name}" in out, name
        assert "uniform_wear[mmper1000km]" in out and "gamma[deg]" in out
    assert chart_main(["--help"]) == 0
    out = "".join(capsys.readouterr().out.split())
    assert "kb,ks" in out and "uniform_wear" in out


def test_set_suggestions_ignore_case(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, err = _cli(map_main, FAST + ["--set", "PKY4=2"], capsys)
    assert code == 2 and "did you mean 'pKy4'?" in err
    code, _, err = _cli(map_main, FAST + ["--set", "PCY1=2"], capsys)
    assert code == 2 and "did you mean 'pCy1'?" in err


# ------------------------------------------------------------------ 6 time
def test_progress_estimates_the_time_left(monkeypatch):
    import io
    import stability.progress as progress
    clock = [100.0]
    monkeypatch.setattr(progress.time, "monotonic", lambda: clock[0])
    out = io.StringIO()
    bar = Progress(10, "design sweep", enabled=True, stream=out)
    clock[0] = 130.0
    bar.update(1)                          # 30 s per unit, 9 to go
    assert bar.time_left() == pytest.approx(270.0)
    assert "about 4.5 min left" in out.getvalue()


def test_report_of_both_models_with_the_study_fits_the_budget():
    """It was refused (76 s): the study's reference run is now shared."""
    from reports.pdf import report_work
    from stability.budget import WORK_BUDGET_S
    assert report_work([TYRE, QCAR], 10.0, 130.0, 0.1, 15, [112.0], True).seconds < WORK_BUDGET_S


# ------------------------------------------------------------------ 7 figures
@pytest.mark.slow
def test_figures_name_law_and_model_without_offsets():
    assert spot_words(1) == "1 spot" and spot_words(5) == "5 spots"
    res = simulate(TYRE, 112.0, 2.0, initiation=Initiation())
    fig = res.plot()
    fig.canvas.draw()
    for ax in fig.axes:
        if ax.name != "polar" and ax.get_ylabel().startswith("normal force"):
            assert ax.yaxis.get_offset_text().get_text() == ""
    polar = [a for a in fig.axes if a.name == "polar"][0]
    assert "Veen's law" in polar.get_title() and "tyre model" in polar.get_title()
    assert "1 spots" not in fig._suptitle.get_text()
    plt.close(fig)
    from stability.locus import encirclement_locus
    loc = encirclement_locus(TYRE, 100.0)
    fig = loc.plot()
    fig.canvas.draw()
    for ax in fig.axes:
        assert ax.xaxis.get_offset_text().get_text() == ""
        assert ax.yaxis.get_offset_text().get_text() == ""
    plt.close(fig)


def test_vehicle_det_A_axis_in_real_units():
    """A vehicle's det A is -den K(Omega s)*g: drawn with den K monic, in (rad/s)^n."""
    import control
    from stability.locus import encirclement_locus
    from stability.plotting import plot_locus_thesis
    K = control.tf([2.99e5 * 4.6, 2.99e5 * 147, 2.99e5 * 9.41e5], [4.6, 147, 9.41e5 + 2.99e5])
    car = VehicleModel.from_control(K, Fn0=4000.1, r=0.3)
    loc = encirclement_locus(car, 100.0)
    fig, ax = plt.subplots()
    plot_locus_thesis(loc, ax)
    fig.canvas.draw()
    label = ax.get_xlabel() + " " + ax.xaxis.get_offset_text().get_text()
    assert "(rad/s)$^2$" in label and "monic" in label
    x = ax.get_lines()[0].get_xdata()
    sel = np.abs(loc.axis_omega) <= 15           # the thesis view's range for a vehicle
    scale = 10.0 ** (3 * math.floor(math.log10(np.max(np.abs(loc.axis_det_A[sel] / 4.6))) / 3))
    assert np.max(np.abs(x)) * scale == pytest.approx(np.max(np.abs(loc.axis_det_A[sel].real / 4.6)),
                                                      rel=1e-12)
    plt.close(fig)


def test_map_and_chart_titles_name_model_and_law():
    from stability.sweep import stability_map
    m = stability_map(TYRE.replace(wear_law="sueoka", uniform_wear=0.16), 100, 101, dv=0.5, kmax=5)
    ax = m.plot()
    assert "tyre model" in ax.get_title() and "Sueoka's law" in ax.get_title()
    plt.close(ax.figure)
