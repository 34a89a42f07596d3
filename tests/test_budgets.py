"""The library owns validation and work budgets (issue 19 item 3).

* every compute function refuses work above the budget itself (WorkBudgetError, not
  called from a command) and goes on with ``force=True``: the budget is made tiny
  (stability.budget.WORK_BUDGET_S) so that a small request is "huge", refused, and
  then really runs with force;
* ParameterError carries the parameter's name; the commands map names to flags;
* exit codes: an injected defect is one "internal error" line with its own code;
* delay-roots writes nothing on a failure;
* one limit: the commands' kmax, speed and omega_max limits are the library's.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from reports.pdf import build_report, report_work
from simulate.cli import sim_main, study_main
from simulate.simulator import simulate
from simulate.study import parameter_study
from stability import budget, load_preset
from stability.chart import stability_chart
from stability.cli.common import EXIT_INTERNAL, FLAG_OF, flag_of, user_message
from stability.cli.delay import main as delay_main
from stability.cli.locus import main as locus_main
from stability.cli.map import main as map_main
from stability.delay import DelayProblem, delay_roots
from stability.errors import ParameterError, WorkBudgetError
from stability.locus import OMEGA_MAX_LIMIT, encirclement_locus
from stability.parameters import SPEED_MAX
from stability.population import design_sweep
from stability.roots import KMAX_LIMIT
from stability.sweep import speed_grid, stability_map

TYRE = load_preset("thesis-tyre")
QCAR = load_preset("thesis-quarter-car")


@pytest.fixture
def tiny_budget(monkeypatch):
    """A budget of 1 microsecond: every request is above it."""
    monkeypatch.setattr(budget, "WORK_BUDGET_S", 1e-6)


# ------------------------------------------------------------------ each compute function
def test_map_refuses_itself_and_goes_on_with_force(tiny_budget):
    with pytest.raises(WorkBudgetError) as exc:
        stability_map(TYRE, 100.0, 101.0, dv=1.0, kmax=2)
    assert exc.value.names == ("dv", "kmax") and exc.value.name == "dv"
    assert "force=True" in str(exc.value) and exc.value.seconds > 1e-6
    mp = stability_map(TYRE, 100.0, 101.0, dv=1.0, kmax=2, force=True)
    assert mp.velocities.tolist() == [100.0, 101.0]


def test_chart_refuses_itself_and_goes_on_with_force(tiny_budget):
    args = (TYRE, "kb", (100.0, 120.0), 100.0, 101.0)
    with pytest.raises(WorkBudgetError) as exc:
        stability_chart(*args, kmax=1, slices=2, dv=1.0)
    assert exc.value.name == "slices"
    ch = stability_chart(*args, kmax=1, slices=2, dv=1.0, shade=False, force=True)
    assert len(ch.slice_bands) == 2           # both slices mapped (their maps forced too)


def test_locus_refuses_itself_and_goes_on_with_force(tiny_budget):
    with pytest.raises(WorkBudgetError) as exc:
        encirclement_locus(TYRE, 100.0, omega_max=2.5)
    assert exc.value.name == "omega_max"
    loc = encirclement_locus(TYRE, 100.0, omega_max=2.5, force=True)
    assert loc.omega_max == 2.5


def test_simulation_and_study_refuse_themselves_and_go_on_with_force(tiny_budget):
    with pytest.raises(WorkBudgetError) as exc:
        simulate(TYRE, 100.0, 0.3, samples_per_rev=64)
    assert exc.value.name == "duration"
    res = simulate(TYRE, 100.0, 0.3, samples_per_rev=64, force=True)
    # 0.3 s at 100 km/h on r = 0.3 m: floor(0.3 / (2*pi*0.3 / (100/3.6))) = 4 revolutions
    assert res.revolutions == math.floor(0.3 * (100 / 3.6) / (2 * math.pi * 0.3))
    with pytest.raises(WorkBudgetError):
        parameter_study(TYRE, "kb", factors=[1.1], duration=0.3, samples_per_rev=64)
    st = parameter_study(TYRE, "kb", factors=[1.1], duration=0.3, samples_per_rev=64, force=True)
    assert len(st.rows) == 1


def test_report_refuses_itself_before_writing(tmp_path, monkeypatch):
    path = tmp_path / "r.pdf"
    with pytest.raises(WorkBudgetError) as exc:     # 1.2e6 speeds: minutes, not seconds
        build_report(TYRE, path, 10.0, 130.0, dv=1e-4, kmax=15)
    assert set(exc.value.names) == {"dv", "kmax", "speeds"} and not path.exists()
    # with force the budget lets it through: the first piece of work is reached
    import reports.pdf as pdf

    class Reached(Exception):
        pass

    def reached(*a, **k):
        raise Reached

    monkeypatch.setattr(pdf, "compute_report", reached)
    with pytest.raises(Reached):
        build_report(TYRE, path, 10.0, 130.0, dv=1e-4, kmax=15, force=True)
    assert not path.exists()


def test_one_model_report_and_several_track_report_refuse_themselves(tmp_path, tiny_budget):
    from reports.pdf import build_report, compute_report
    with pytest.raises(WorkBudgetError):
        compute_report(TYRE, 100.0, 101.0, speeds=[100.0], dv=1.0, kmax=1)
    with pytest.raises(WorkBudgetError):
        build_report(load_preset("two-rib-tyre"), tmp_path / "t.pdf", 100.0, 101.0, dv=1.0, kmax=1)
    assert list(tmp_path.iterdir()) == []


def test_report_estimate_adds_its_parts():
    # the report is its map, pages, and per speed a locus and two simulations: two speeds
    # cost more than one by exactly the second speed's parts
    one = report_work([TYRE], 10.0, 130.0, 0.1, 15, [112.0], False).seconds
    two = report_work([TYRE], 10.0, 130.0, 0.1, 15, [112.0, 60.0], False).seconds
    from simulate.simulator import simulation_work
    from reports.pdf import CROSS_CHECK_DURATION
    extra = (budget.locus_work(15.5).seconds + simulation_work(TYRE, 60.0, 100.0).seconds
             + simulation_work(TYRE, 60.0, CROSS_CHECK_DURATION, 4096, 15).seconds)
    assert two - one == pytest.approx(extra, rel=1e-12)
    # 60 km/h turns the wheel 60/112 as often as 112 km/h: fewer revolutions, less time
    assert simulation_work(TYRE, 60.0, 100.0).seconds < simulation_work(TYRE, 112.0, 100.0).seconds


def test_delay_roots_refuses_itself_and_goes_on_with_force(tiny_budget):
    p = DelayProblem.from_quasipolynomial([[1.0, 1.0], [1.0, 0.0]], [0.0, 1.0])   # s + 1 + e^-s
    with pytest.raises(WorkBudgetError) as exc:
        delay_roots(p, (-2.0, 1.0, -3.0, 3.0))
    assert exc.value.name == "region" and "force=True" in str(exc.value)
    res = delay_roots(p, (-2.0, 1.0, -3.0, 3.0), force=True)
    # independent: s + 1 = u with u e^u = -e, so s = W_k(-e) - 1; in the rectangle only
    # the branches k = 0, -1 (-0.605 +- 1.788j)
    from scipy.special import lambertw
    want = sorted((complex(lambertw(-np.e, k)) - 1 for k in (0, -1)), key=lambda z: z.imag)
    got = sorted(res.roots, key=lambda z: z.imag)
    assert len(got) == 2 and res.complete
    assert np.allclose(got, want, rtol=0, atol=1e-12)


def test_design_sweep_refuses_itself_and_goes_on_with_force(tiny_budget, tmp_path):
    kw = dict(vmin=100.0, vmax=101.0, dv=1.0, kmax=2, executor="serial", store=tmp_path / "s")
    with pytest.raises(WorkBudgetError):
        design_sweep(TYRE, {"kb": np.array([100.0, 150.0])}, **kw)
    assert not (tmp_path / "s").exists()            # refused before the store is made
    res = design_sweep(TYRE, {"kb": np.array([100.0, 150.0])}, force=True, **kw)
    assert res.values.shape == (2, 1) and res.computed_chunks == 1
    # resumed: nothing left to compute, so nothing to refuse even without force
    again = design_sweep(TYRE, {"kb": np.array([100.0, 150.0])}, **kw)
    assert again.loaded_chunks == 1 and again.computed_chunks == 0


def test_design_sweep_shares_the_work_among_its_workers():
    one = budget.design_work(TYRE, 100, 10.0, 130.0, 1.0, 15, workers=1).seconds
    four = budget.design_work(TYRE, 100, 10.0, 130.0, 1.0, 15, workers=4).seconds
    assert four == pytest.approx(one / 4, rel=1e-12)
    # the guide's example, 1000 tyres at dv = 1 km/h on the 2-core machine's pool, is not refused
    assert budget.design_work(TYRE, 1000, 10.0, 130.0, 1.0, 15, workers=2).seconds < budget.WORK_BUDGET_S
    # and the time grows with the sets: 100,000 tyres are refused without force
    assert budget.design_work(TYRE, 100_000, 10.0, 130.0, 1.0, 15, workers=2).seconds > budget.WORK_BUDGET_S


def test_several_track_map_chart_and_locus_refuse_themselves(tiny_budget):
    from stability.chart import stability_chart
    m = load_preset("two-rib-tyre")
    with pytest.raises(WorkBudgetError):
        stability_map(m, 100.0, 101.0, dv=1.0, kmax=2)
    with pytest.raises(WorkBudgetError):
        stability_chart(m, "rib_split", (0.4, 0.6), 100.0, 101.0, kmax=2, slices=2)
    with pytest.raises(WorkBudgetError):
        encirclement_locus(m, 100.0, omega_max=2.5)
    mp = stability_map(m, 100.0, 101.0, dv=1.0, kmax=2, force=True)
    assert mp.velocities.size == 2


def test_impossible_memory_is_refused_even_with_force():
    with pytest.raises(WorkBudgetError, match="more than this machine has"):
        stability_map(TYRE, 10.0, 130.0, dv=1e-9, kmax=15, force=True)


def test_sweep_speeds_counts_the_grid_without_building_it():
    for vmin, vmax, dv in [(10.0, 130.0, 0.1), (10.0, 130.0, 0.7), (94.4, 94.6, 0.1), (1.0, 2.0, 0.3)]:
        n = speed_grid(vmin, vmax, dv).size
        assert n <= budget.sweep_speeds(vmin, vmax, dv) <= n + 1


def test_defaults_of_the_shipped_examples_fit_the_budget():
    # what the README runs without --force must not be refused
    assert budget.map_work(TYRE, 10.0, 130.0, 0.1, 15).seconds < budget.WORK_BUDGET_S
    assert budget.map_work(QCAR, 10.0, 130.0, 0.1, 15).seconds < budget.WORK_BUDGET_S
    kb0 = TYRE.replace(kb=0.0)                        # undamped: bands by bisection, dearer
    assert (budget.map_work(kb0, 10.0, 130.0, 0.1, 15).seconds
            > budget.map_work(TYRE, 10.0, 130.0, 0.1, 15).seconds + 15)


# ------------------------------------------------------------------ names
@pytest.mark.parametrize("call, name", [
    (lambda: stability_map(TYRE, -1.0, 10.0), "vmin"),
    (lambda: stability_map(TYRE, 10.0, SPEED_MAX * 2), "vmax"),
    (lambda: stability_map(TYRE, 10.0, 20.0, dv=0.0), "dv"),
    (lambda: stability_map(TYRE, 10.0, 20.0, kmax=KMAX_LIMIT + 1), "kmax"),
    (lambda: stability_map(TYRE, "10", 20.0), "vmin"),
    (lambda: TYRE.replace(kb=-1.0), "kb"),
    (lambda: TYRE.replace(Cwear=2.0).cwear, "Cwear"),
    (lambda: encirclement_locus(TYRE, 100.0, omega_max=2.0), "omega_max"),
    (lambda: encirclement_locus(TYRE, 0.0), "speed"),
    (lambda: simulate(TYRE, 100.0, 1.0, samples_per_rev=3), "samples_per_rev"),
    (lambda: simulate(TYRE, 100.0, -1.0), "duration"),
    (lambda: stability_chart(TYRE, "foo", (0, 1), 10, 20), "parameter"),
    (lambda: stability_chart(TYRE, "kb", (1, 0), 10, 20), "prange"),
    (lambda: stability_chart(TYRE, "kb", (0, 1, 2), 10, 20), "prange"),
    (lambda: stability_chart(TYRE, "kb", (0, 1), 10, 20, slices=1), "slices"),
    (lambda: parameter_study(TYRE, "speed", values=[100.0, 1e308]), "values"),
    (lambda: parameter_study(TYRE, "wear_law", values=[1.0]), "vary"),
    (lambda: design_sweep(TYRE, {}, 10, 20), "samples"),
    (lambda: design_sweep(TYRE, {"kb": ["a"]}, 10, 20), "samples"),
    (lambda: build_report(TYRE, "r.pdf", speeds=[5000.0]), "speeds"),
])
def test_parameter_error_names_the_parameter(call, name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ParameterError) as exc:
        call()
    assert exc.value.name == name, str(exc.value)
    assert not isinstance(exc.value, WorkBudgetError)


def test_user_message_maps_names_to_flags():
    e = ParameterError("kmax = 300 is outside the allowed range 1..200", name="kmax")
    assert user_message(e) == "--kmax 300 is outside the allowed range 1..200"
    e = ParameterError("parameter 'kb' = -1 Ns/m is outside the allowed range", name="kb")
    assert user_message(e) == "--set kb: parameter 'kb' = -1 Ns/m is outside the allowed range"
    e = ParameterError("kb = -1 is bad", name="kb")
    assert user_message(e) == "--set kb=-1 is bad"
    e = WorkBudgetError("dv = 1e-06 km/h with kmax = 15: too long; reduce it or pass force=True",
                        names=("dv", "kmax"))
    assert user_message(e) == "--dv 1e-06 km/h with --kmax 15: too long; reduce it or pass --force"
    e = ParameterError("samples_per_rev = 3 is outside", name="samples_per_rev")
    assert user_message(e) == "--samples-per-rev 3 is outside"
    assert user_message(ParameterError("no name here")) == "no name here"
    assert flag_of("omega_max") == "--omega-max" and flag_of("cb") == "--set cb"
    # every flag of the table is one the commands have
    assert set(FLAG_OF.values()) <= {"--vmin", "--vmax", "--dv", "--kmax", "--speed", "--speeds",
                                     "--duration", "--samples-per-rev", "--init-source",
                                     "--init-length", "--init-height", "--init-track", "--omega-max",
                                     "--vary", "--range", "--slices", "--values", "--factors",
                                     "--region"}


@pytest.mark.parametrize("main, argv, words", [
    (map_main, ["--kmax", "300"], ["--kmax 300", f"1..{KMAX_LIMIT}"]),
    (map_main, ["--vmax", "2000"], ["--vmax 2000", f"{SPEED_MAX:g}"]),
    (map_main, ["--set", "kb=-1"], ["--set kb:", "'kb' = -1"]),
    (map_main, ["--dv", "1e-4"], ["--dv 0.0001", "--kmax 15", "--force"]),
    (locus_main, ["--speed", "100", "--omega-max", "300.5"], ["--omega-max 300.5", f"{OMEGA_MAX_LIMIT:g}"]),
    (sim_main, ["--samples-per-rev", "3"], ["--samples-per-rev 3"]),
    (sim_main, ["--duration", "1e6"], ["--duration 1e+06", "--speed 112", "--force"]),
    (study_main, ["--vary", "speed", "--values", "100", "5000"], ["--values:", "speed = 5000"]),
])
def test_commands_name_flags(main, argv, words, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code = main(argv + ["--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1, err
    for w in words:
        assert w in err, (w, err)
    assert list(tmp_path.iterdir()) == []


def test_a_bad_value_in_a_file_is_not_blamed_on_a_flag(tmp_path, capsys, monkeypatch):
    import re
    from pathlib import Path

    import stability.presets as presets
    monkeypatch.chdir(tmp_path)
    body = (Path(presets.__file__).parent / "presets" / "thesis-tyre.toml").read_text()
    body, n = re.subn(r"(?m)^kb\s*=.*$", "kb = -5.0", body)
    assert n == 1
    (tmp_path / "p.toml").write_text(body)
    code = map_main(["--params", "p.toml", "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and "--set" not in err and "'kb'" in err, err


def test_the_kmax_limit_is_the_library_one(tiny_budget, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    # KMAX_LIMIT passes the flag check (then the tiny budget refuses the work) ...
    assert map_main(["--kmax", str(KMAX_LIMIT), "--quiet"]) == 2
    assert "budget" in capsys.readouterr().err
    # ... and one more is refused as the library refuses it
    assert map_main(["--kmax", str(KMAX_LIMIT + 1), "--quiet"]) == 2
    assert f"1..{KMAX_LIMIT}" in capsys.readouterr().err
    assert OMEGA_MAX_LIMIT == KMAX_LIMIT + 0.5


# ------------------------------------------------------------------ exit codes
@pytest.mark.parametrize("exc", [ValueError("boom"), ArithmeticError("boom"), KeyError("boom")])
def test_an_injected_defect_is_one_internal_error_line(exc, monkeypatch, capsys, tmp_path):
    monkeypatch.chdir(tmp_path)
    import stability.sweep as sweep

    def broken(*a, **k):
        raise exc

    monkeypatch.setattr(sweep, "stability_map", broken)
    code = map_main(["--quiet", "--json", "m.json"])
    err = capsys.readouterr().err
    assert code == EXIT_INTERNAL == 4
    assert err.count("\n") == 1 and err.startswith("stability-map: internal error"), err
    assert "bad input" not in err and list(tmp_path.iterdir()) == []


# ------------------------------------------------------------------ delay-roots transaction
def _problem_file(tmp_path, region=(-2.0, 1.0, -3.0, 3.0)):
    f = tmp_path / "p.json"
    f.write_text(json.dumps({"delays": [0, 1], "matrices": [[[[1, 1]]], [[[1]]]], "region": region}))
    return f


def test_delay_roots_refused_writes_nothing(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    _problem_file(tmp_path, region=(-2.0, 1.0, -1e7, 1e7))      # millions of roots
    (tmp_path / "old.json").write_text("old")
    code = delay_main(["p.json", "--json", "old.json", "--out", "f.png"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "--force" in err, err
    assert "the file's region -2 1 -1e+07 1e+07" in err and "--region" not in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["old.json", "p.json"]
    assert (tmp_path / "old.json").read_text() == "old"
    # the same rectangle given with --region is the flag's
    code = delay_main(["p.json", "--region", "-2", "1", "-1e7", "1e7", "--json", "old.json"])
    err = capsys.readouterr().err
    assert code == 2 and "--region -2 1 -1e+07 1e+07: about" in err, err
    assert (tmp_path / "old.json").read_text() == "old"


def test_delay_roots_failing_while_writing_changes_nothing(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    _problem_file(tmp_path)
    (tmp_path / "old.json").write_text("old")
    from stability import output

    def broken_draw(*a, **k):          # the figure fails after the JSON was staged
        raise OSError("disk full")

    monkeypatch.setattr(output, "_draw", broken_draw)
    code = delay_main(["p.json", "--json", "old.json", "--out", "f.png"])
    err = capsys.readouterr().err
    assert code == 2 and "disk full" in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["old.json", "p.json"]
    assert (tmp_path / "old.json").read_text() == "old"


def test_delay_roots_defect_writes_nothing(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    _problem_file(tmp_path)
    import stability.delay as delay

    def broken(*a, **k):
        raise ZeroDivisionError("division by zero")

    monkeypatch.setattr(delay, "delay_roots", broken)
    code = delay_main(["p.json", "--json", "r.json", "--out", "f.png"])
    err = capsys.readouterr().err
    assert code == EXIT_INTERNAL and "internal error" in err and err.count("\n") == 1, err
    assert [p.name for p in tmp_path.iterdir()] == ["p.json"]


def test_patched_unequal_radii_are_priced_as_measured(monkeypatch):
    """Unequal radii are counted on det Z directly (issue 27): the realistic wheelset (1 mm apart,
    12 mm patches) costs at most twice its point-contact map (benchmarks/bench_unequal.py) and
    its 301-speed map is within the budget (it runs without force); a tiny budget refuses it."""
    from stability.budget import check_work, track_map_work
    m = load_preset("railway-wheelset").replace(dr=0.001)
    point = track_map_work(m, 100.0, 400.0, 1.0, 40)
    patched = track_map_work(m.replace(patch_length=0.012), 100.0, 400.0, 1.0, 40)
    plain = track_map_work(load_preset("railway-wheelset"), 100.0, 400.0, 1.0, 40)
    assert point.seconds < patched.seconds < 2.0 * point.seconds and patched.seconds < 10.0 * plain.seconds
    assert check_work(patched) is patched and patched.seconds < budget.WORK_BUDGET_S / 4
    monkeypatch.setattr(budget, "WORK_BUDGET_S", patched.seconds / 2)
    with pytest.raises(WorkBudgetError, match="kmax"):
        check_work(patched)
