"""Issue 30 ("Reliability, round four"): the hostile sweep's cases, one test each.

The sweep's inputs are the small TOML files in ``tests/fixtures/issue30/`` (or written
inline); each test states the input, the answer or the one-line refusal it must get
(exit 2 naming the parameter, never an internal error, exit 4), and checks a number
where there is one, against an evaluation written here, separately from the package.
"""
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

from reports.cli import main as report_main
from simulate.cli import sim_main, study_main
from stability.cli.chart import main as chart_main
from stability.cli.delay import main as delay_main
from stability.cli.locus import main as locus_main
from stability.cli.map import main as map_main

import independent as ind

FIXTURES = Path(__file__).parent / "fixtures" / "issue30"
PRESETS = Path(__file__).parent.parent / "stability" / "presets"


def _one_line(capsys):
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


# ------------------------------------------------------------------ outputs over inputs
def _same_file_ways(tmp_path, name):
    """The input file ``name`` in tmp_path, and four names of it: itself, ./, a symlink, a hard link."""
    real = tmp_path / name
    (tmp_path / "sym").mkdir()
    link = tmp_path / "sym" / name
    link.symlink_to(real)
    hard = tmp_path / ("hard-" + name)
    return real, [str(real), os.path.join(".", name), str(link), str(hard)], hard


# command, its entry point, the input's flag (None: positional), the input's file, the outputs
_TYRE = (PRESETS / "thesis-tyre.toml").read_text()
_PROFILE = "0,0\n90,0.001\n180,0\n270,-0.001\n"
_PROBLEM = '{"delays": [0, 1], "matrices": [[[[0, 1]]], [[[1]]]], "region": [-1, 1, -10, 10]}'
CASES = [
    ("stability-map", map_main, "--params", _TYRE, ["--json", "--out", "--csv"], []),
    ("stability-locus", locus_main, "--params", _TYRE, ["--json", "--out"], ["--speed", "100"]),
    ("stability-chart", chart_main, "--params", _TYRE, ["--json", "--out", "--csv"],
     ["--vary", "kb", "--range", "100", "200"]),
    ("wear-sim", sim_main, "--params", _TYRE, ["--json", "--out"], []),
    ("wear-sim", sim_main, "--init-profile", _PROFILE, ["--json", "--out"], []),
    ("wear-study", study_main, "--params", _TYRE, ["--json"], ["--vary", "kb"]),
    ("stability-report", report_main, "--params", _TYRE, ["--out"], []),
    ("delay-roots", delay_main, None, _PROBLEM, ["--json", "--out"], []),
]


@pytest.mark.parametrize("command, main, flag, text, outputs, extra", CASES,
                         ids=[f"{c[0]}{c[2] or ''}" for c in CASES])
def test_an_output_naming_an_input_is_refused_and_the_input_is_kept(
        tmp_path, monkeypatch, capsys, command, main, flag, text, outputs, extra):
    # issue 30, silent wrong answers 3: every command, every output flag, four names of the file
    monkeypatch.chdir(tmp_path)
    for out in outputs:
        ext = {"--json": ".json", "--out": ".pdf" if command == "stability-report" else ".png",
               "--csv": ".csv"}[out]
        for sub in tmp_path.iterdir():
            shutil.rmtree(sub) if sub.is_dir() else sub.unlink()
        real, names, hard = _same_file_ways(tmp_path, "input" + ext)
        real.write_text(text)
        os.link(real, hard)
        before = real.stat().st_mtime_ns
        for target in names:
            inp = ["--params", str(real)] if flag == "--params" else \
                ["--init-profile", str(real)] if flag == "--init-profile" else [str(real)]
            status = main(inp + extra + [out, target])
            line = _one_line(capsys)
            assert status == 2, line
            assert f"{out} '{target}' is" in line and "an output is never the input" in line, line
            assert real.read_text() == text and real.stat().st_mtime_ns == before
        assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["input" + ext, "hard-input" + ext,
                                                                    "sym"])


def test_two_outputs_naming_one_file_are_refused(tmp_path, monkeypatch, capsys):
    # --json and a link to it under --csv's name: one file, two outputs
    monkeypatch.chdir(tmp_path)
    (tmp_path / "a.csv").symlink_to(tmp_path / "a.json")
    assert map_main(["--json", "a.json", "--csv", "a.csv"]) == 2
    assert "--json and --csv name the same file 'a.csv'" in _one_line(capsys)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.csv"]


# ------------------------------------------------------------------ several-track K: refusals
MAP_FAST = ["--vmin", "100", "--vmax", "102", "--dv", "1", "--kmax", "3", "--quiet"]

REFUSED = [
    ("b-wrong-size.toml", "K's matrix B must be 2 x 2 (2 states x 2 tracks), got 1 x 3"),
    ("c-wrong-size.toml", "K's matrix C must be 2 x 2 (2 tracks x 2 states), got 1 x 3"),
    ("ragged-a.toml", "K's matrix A is ragged"),
    ("pole-at-0.toml", "K has a pole at lambda = 0 (an integrator"),
    ("tf-pole-at-0.toml", "K has a pole at lambda = 0 (an integrator"),
    ("c-1e300.toml", "K's matrix C has an entry 1e+300 outside the allowed range |x| <= 1e+100"),
    ("bool-in-d.toml", "K's matrix D[0][0] = True is not a number"),
    ("bool-in-num.toml", "K's num[0][0][0] = True is not a number"),
    ("string-in-num.toml", "K's num[0][0][0] = '1e5' is not a number"),
]


@pytest.mark.parametrize("fixture, message", REFUSED, ids=[r[0] for r in REFUSED])
def test_a_bad_several_track_k_is_refused_by_name(tmp_path, capsys, fixture, message):
    # issue 30, internal errors: each was a reshape error, "Array must not contain infs or NaNs",
    # "setting an array element with a sequence" or accepted (True as 1, "1e5" as a number)
    status = map_main(["--params", str(FIXTURES / fixture), "--out", str(tmp_path / "m.png")] + MAP_FAST)
    line = _one_line(capsys)
    assert status == 2 and message in line, line
    assert list(tmp_path.iterdir()) == []


def test_the_one_track_vehicle_refuses_booleans_and_strings_too():
    from stability.errors import ParameterError
    from stability.vehicle import VehicleModel
    for num in ((True, 1.0), ("1e5",)):
        with pytest.raises(ParameterError, match="is not a number"):
            VehicleModel(num=num, den=(1.0, 10.0, 100.0), Fn0=4000.0)
    with pytest.raises(ParameterError, match="vehicle matrix D.* is not a number"):
        VehicleModel.from_state_space([[-1.0]], [[1.0]], [[1.0]], [[False]], Fn0=4000.0)


# ------------------------------------------------------------------ several-track K: answers
def _load(name):
    from stability.presets import load_params
    return load_params(FIXTURES / name)


def _det_two_tracks(num, den, kappa, r, V, s):
    """det(e^(2 pi s) I - M(s)), M = I - diag(kappa) K(Omega s), from the file's coefficients."""
    import mpmath
    lam = mpmath.mpc(s) * (V / 3.6 / r)
    K = [[mpmath.polyval([mpmath.mpf(c) for c in num[i][j]], lam)
          / mpmath.polyval([mpmath.mpf(c) for c in den[i][j]], lam) for j in range(2)] for i in range(2)]
    e = mpmath.exp(2 * mpmath.pi * mpmath.mpc(s))
    a = [[(e - 1 if i == j else 0) + kappa[i] * K[i][j] for j in range(2)] for i in range(2)]
    return a[0][0] * a[1][1] - a[0][1] * a[1][0]


@pytest.mark.parametrize("fixture", ["static-k.toml", "scalar-entries.toml", "empty-numerators.toml"])
def test_a_static_several_track_k_answers_with_the_exact_roots(fixture):
    # issue 30: "cannot reshape array of size 0" (A, B, C empty; num entries as numbers; empty
    # numerators); a constant K: e^(2 pi s) = mu_i, the eigenvalues of M = I - diag(kappa) K
    import numpy as np
    from stability.roots import find_roots
    model = _load(fixture).replace(kappa=[2e-6, 3e-6])
    mu = np.linalg.eigvals(np.eye(2) - np.diag([2e-6, 3e-6]) @ model.K_inf)
    roots = find_roots(model, [100.0], kmax=3).branch_roots[0]       # (k, branch)
    want = np.sort(np.log(np.abs(mu)) / (2 * np.pi))
    for k in range(4):
        assert np.sort(roots[k].real) == pytest.approx(want, rel=1e-9)
        assert roots[k].imag == pytest.approx([k, k], abs=1e-9)


def test_a_pole_zero_pair_at_0_cancels(tmp_path, capsys):
    # issue 30: a factor lambda common to num and den ("Array must not contain infs or NaNs"), and an
    # integrator no height moves (its row of B is zero): neither is a pole of K, as for one track
    import numpy as np
    tf = _load("tf-pole-zero-at-0.toml")
    assert tf.A.shape == (0, 0) and tf.K_inf == pytest.approx(np.diag([1e5, 1e5]))
    ss = _load("ss-uncontrollable-pole-at-0.toml")
    assert ss.A.shape == (1, 1) and ss.poles() == pytest.approx([-20.0])
    lam = np.array([3j, -2 + 50j])
    want = np.array([[[1e5, 1e4 / (z + 20)], [0.0, 1e5 + 1e5 / (z + 20)]] for z in lam])
    assert ss.K(lam) == pytest.approx(want, rel=1e-12)
    for name in ("tf-pole-zero-at-0.toml", "ss-uncontrollable-pole-at-0.toml"):
        assert map_main(["--params", str(FIXTURES / name), "--out", str(tmp_path / "m.png")]
                        + MAP_FAST) == 0


def test_an_undamped_mode_off_0_in_a_transfer_function_entry_answers(tmp_path):
    # issue 30: a pole on the imaginary axis (lambda = +-10j) of one entry is a legal undamped mode
    assert _load("tf-undamped-mode.toml").poles() == pytest.approx([10j, -10j])
    assert map_main(["--params", str(FIXTURES / "tf-undamped-mode.toml"),
                     "--out", str(tmp_path / "m.png")] + MAP_FAST) == 0


def test_a_k_with_one_common_denominator_is_realised_minimally_and_every_speed_answers():
    # issue 30, failed speeds: per-entry realisations repeat the poles of d (8 states, 4 copies of
    # each pole); K = 149500 I + b/d [[1, 1], [1, 1]] (a = 149500 d + b): its strictly proper part
    # has rank one, so the McMillan degree is deg d = 2 (one belt mode moving both tracks)
    import tomllib
    import numpy as np
    from stability.roots import find_roots
    from stability.sweep import stability_map
    doc = tomllib.loads((FIXTURES / "common-denominator.toml").read_text())
    num, den = doc["vehicle"]["num"], doc["vehicle"]["den"]
    kappa, r = doc["tracks"]["kappa"], doc["tracks"]["radius"][0]
    model = _load("common-denominator.toml")
    assert model.A.shape == (2, 2)
    assert np.sort_complex(model.poles()) == pytest.approx(np.sort_complex(np.roots(den[0][0])))
    lam = np.array([1j, 500j, 519j, -3 + 700j, 2000.0])
    want = np.array([[[np.polyval(num[i][j], z) / np.polyval(den[i][j], z) for j in range(2)]
                      for i in range(2)] for z in lam])
    assert model.K(lam) == pytest.approx(want, rel=1e-10)            # K before and after the reduction
    res = stability_map(model, 100, 110, dv=1, kmax=15)
    assert res.converged and len(res.failed_velocities) == 0         # was 11 of 11 speeds failed
    rt = find_roots(model, [105.0], kmax=15)
    for s in rt.branch_roots[0].ravel():                                    # each root zeros det, mpmath
        assert abs(_det_two_tracks(num, den, kappa, r, 105.0, s)) < 1e-9


# ------------------------------------------------------------------ signals from the first moment
_EARLY = """
import os, signal, sys
sys.argv[0] = {argv0!r}
class Interrupt:                    # a Ctrl-C while stability.signals is being found
    def find_spec(self, name, path=None, target=None):
        if name == "stability.signals" and {interrupt}:
            os.kill(os.getpid(), signal.SIGINT)
        return None
sys.meta_path.insert(0, Interrupt())
import stability
print(signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL, "stability.signals" in sys.modules)
"""


def test_a_console_script_has_its_signal_rules_from_the_packages_first_line():
    # issue 30: Ctrl-C in a command's first moments gave a KeyboardInterrupt traceback: the
    # handlers came with stability.cli.common, loaded after the package and its imports; now
    # stability.signals (standard library only) installs them from the package's first lines
    import subprocess
    import sys

    def child(argv0, interrupt):
        return subprocess.run([sys.executable, "-c", _EARLY.format(argv0=argv0, interrupt=interrupt)],
                              capture_output=True, text=True, timeout=60)
    p = child("/usr/bin/stability-map", False)
    assert p.stdout.split() == ["True", "True"]           # a command: the rules are in place
    p = child("/home/me/my_script.py", False)
    assert p.stdout.split() == ["False", "False"]         # a library user's program: untouched
    p = child("/usr/bin/wear-sim", True)
    assert p.returncode == 130 and "Traceback" not in p.stderr
    assert p.stderr == "wear-sim: interrupted; no file was changed\n"


def test_the_packages_list_of_commands_is_pyprojects():
    import tomllib

    import stability
    doc = tomllib.loads((Path(__file__).parent.parent / "pyproject.toml").read_text())
    assert sorted(stability.COMMANDS) == sorted(doc["project"]["scripts"])


# ------------------------------------------------------------------ two-rib tyre and wheelset edges
EDGES = [
    ("two-rib-tyre", "Ix=1e-300", "--set Ix: parameter 'Ix' = 1e-300 is outside the allowed range >= 5e-08"),
    ("railway-wheelset", "m_r=1e-300", "parameter 'm_r' = 1e-300 is outside the allowed range >= 0.001"),
    ("railway-wheelset", "m_s=1e-300", "parameter 'm_s' = 1e-300 is outside the allowed range >= 0.001"),
    ("railway-wheelset", "mode_mass_1=1e-300",
     "parameter 'mode_mass_1' = 1e-300 is outside the allowed range >= 0.001"),
    ("railway-wheelset", "kappa=1e300", "is outside the allowed range |Cwear| < 1"),
    ("two-rib-tyre", "kappa=1e300", "is outside the allowed range |Cwear| < 1"),
]


@pytest.mark.parametrize("preset, setting, message", EDGES, ids=[e[1] for e in EDGES])
def test_two_rib_and_wheelset_parameters_at_their_edges_are_refused_by_range(tmp_path, capsys, preset,
                                                                           setting, message):
    # issue 30: "Array must not contain infs or NaNs" (exit 4); the ranges are the one-track
    # models' (masses 1e-3 .. 1e5 kg; a ring's inertia mb*r^2/2 over those masses and radii)
    status = map_main(["--preset", preset, "--set", setting, "--out", str(tmp_path / "m.png")] + MAP_FAST)
    line = _one_line(capsys)
    assert status == 2 and message in line, line


def test_a_wheelset_without_modes_is_refused_by_name(tmp_path, capsys):
    # issue 30: mode_shape = [] (and the other mode lists empty) gave an IndexError
    status = map_main(["--params", str(FIXTURES / "wheelset-no-modes.toml"),
                       "--out", str(tmp_path / "m.png")] + MAP_FAST)
    line = _one_line(capsys)
    assert status == 2 and "the wheelset needs at least one mode" in line, line


# ------------------------------------------------------------------ small ones
def test_a_several_track_combined_law_with_a_pinned_kappa_is_refused_as_for_one_track(tmp_path, capsys):
    # issue 30: kappa won silently; the one-track tyre refuses --set wear_law=combined with kappa
    want = "wear_law = 'combined' computes kappa = kappa_veen + kappa_s"
    status = map_main(["--params", str(FIXTURES / "combined-law-with-pinned-kappa.toml"),
                       "--out", str(tmp_path / "m.png")] + MAP_FAST)
    assert status == 2 and want in _one_line(capsys)
    status = map_main(["--set", "wear_law=combined", "--set", "uniform_wear=0.1", "--set", "kappa=1e-12",
                       "--out", str(tmp_path / "m.png")] + MAP_FAST)
    assert status == 2 and want in _one_line(capsys)


def test_a_negative_several_track_kappa_is_warned_as_for_one_track(tmp_path, capsys):
    # issue 30: no warning (the one-track --set kappa=-1e-11 warns "kappa <= 0 (pinned)")
    status = map_main(["--params", str(FIXTURES / "negative-kappa.toml"), "--out", str(tmp_path / "m.png")]
                      + MAP_FAST)
    err = capsys.readouterr().err
    assert status == 0 and "warning: kappa <= 0 (pinned) on track 1: in the linear model" in err
    assert map_main(["--set", "kappa=-1e-11", "--out", str(tmp_path / "m.png")] + MAP_FAST) == 0
    assert "warning: kappa <= 0 (pinned): in the linear model" in capsys.readouterr().err


def test_a_delay_problem_with_a_key_given_twice_is_refused(tmp_path, capsys):
    # issue 30: JSON keeps the last of two 'delays' silently
    f = tmp_path / "p.json"
    f.write_text('{"delays": [0, 1], "matrices": [[[[0, 1]]], [[[1]]]], "delays": [0, 2], '
                 '"region": [-1, 1, -10, 10]}')
    assert delay_main([str(f), "--json", str(tmp_path / "r.json")]) == 2
    assert "the problem file gives the key 'delays' twice" in _one_line(capsys)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.json"]
    from stability.delay import DelayProblem
    from stability.errors import ParameterError
    with pytest.raises(ParameterError, match="gives the key 'delays' twice"):
        DelayProblem.from_json(f.read_text())                # the library's reader too


def test_the_cluster_solver_finds_a_double_root_without_mpmaths_deprecation_warning():
    # issue 30: mpmath >= 1.4 warns "Descending ... deprecated" for polyroots' old order
    import warnings

    from stability.delay import DelayProblem, delay_roots
    p = DelayProblem.from_dict({"delays": [0, 1], "matrices": [[[[1, 2, 1]]], [[[0.5, 1, 0.5]]]]})
    with warnings.catch_warnings():                  # (s + 1)^2 (1 + e^(-s)/2): s = -1 twice
        warnings.simplefilter("error", DeprecationWarning)
        r = delay_roots(p, [-1.5, -0.5, -0.5, 0.5])
    assert r.multiplicities.tolist() == [2] and r.roots[0] == pytest.approx(-1.0, abs=1e-9)


def test_a_several_track_simulation_without_wear_draws_no_log_axis_warning(tmp_path, capsys):
    # issue 30: matplotlib's "Data has no positive values" reached the user (log axis of zeros)
    assert sim_main(["--preset", "two-rib-tyre", "--init-height", "0", "--duration", "0.5",
                     "--samples-per-rev", "256", "--quiet", "--out", str(tmp_path / "w.png")]) == 0
    assert "positive values" not in capsys.readouterr().err


def test_rib_split_nan_states_the_real_range(tmp_path, capsys):
    # issue 30: "outside the allowed range > -inf"
    assert map_main(["--preset", "two-rib-tyre", "--set", "rib_split=nan",
                     "--out", str(tmp_path / "m.png")] + MAP_FAST) == 2
    line = _one_line(capsys)
    assert "'rib_split' = nan is outside the allowed range |rib_split| < 1" in line and "-inf" not in line


def test_a_duration_shorter_than_a_revolution_says_one_revolution_was_simulated(tmp_path, capsys):
    # issue 30: --duration 1e-300 simulated one revolution silently; T = 2 pi r / V
    import math
    assert sim_main(["--duration", "1e-300", "--json", "-", "--out", str(tmp_path / "w.png")]) == 0
    out, err = capsys.readouterr()
    T = 2 * math.pi * 0.3 / (112 / 3.6)
    assert f"shorter than one revolution (T = {T:.4g} s at 112 km/h): one revolution was simulated" in err
    assert '"revolutions":1' in out.replace(" ", "")


# ------------------------------------------------------------------ no answer: priced first
def _static_tracks(m, tmp_path):
    import numpy as np
    D = 1e5 * np.eye(m) + 1e3 * (np.ones((m, m)) - np.eye(m))
    rows = ", ".join("[" + ", ".join(f"{x:.1f}" for x in row) + "]" for row in D)
    f = tmp_path / f"tracks{m}.toml"
    f.write_text(f'model = "multi-track"\n[vehicle]\nA = []\nB = []\nC = []\nD = [{rows}]\n'
                 f'[tracks]\nradius = {[0.46] * m}\nkappa = {[4.1e-16] * m}\n')
    return f


@pytest.mark.parametrize("m, main, argv", [
    (10, map_main, MAP_FAST), (40, map_main, ["--quiet"]), (10, locus_main, ["--speed", "100"])],
    ids=["10-track small map", "40-track map", "10-track locus"])
def test_many_tracks_are_priced_and_refused_with_the_estimate(tmp_path, capsys, m, main, argv):
    # issue 30: a 40-track map and a 10-track locus ran for minutes (priced as two tracks' work);
    # 10 tracks: (10/2)**6 = 15625 times a two-track root
    from stability.budget import COST_PER_TRACK_ROOT_S, TRACK_COST_EXPONENT, track_root_cost
    path = _static_tracks(m, tmp_path)
    from stability.presets import load_params
    assert track_root_cost(load_params(path)) == pytest.approx(
        COST_PER_TRACK_ROOT_S["equal"] * (m / 2) ** TRACK_COST_EXPONENT)
    status = main(["--params", str(path), "--out", str(tmp_path / "o.png")] + argv)
    line = _one_line(capsys)
    assert status == 2 and f"x {m} tracks would take " in line and "more than the 60 s budget" in line, line


def test_a_200_by_200_delay_problem_is_refused_in_a_second(tmp_path, capsys):
    # issue 30: a 200 x 200 matrix problem gave no answer past 150 s; it is refused by range
    import json
    n = 200
    f = tmp_path / "p.json"
    f.write_text(json.dumps({"delays": [0, 1], "region": [-2, 1, -10, 10],
                             "matrices": [[[[float(i == j), float(i == j)] for j in range(n)] for i in range(n)],
                                          [[[0.5 if i == j else 0.01] for j in range(n)] for i in range(n)]]}))
    assert delay_main([str(f), "--json", str(tmp_path / "r.json")]) == 2
    assert "matrix size 200 is outside the allowed range 1..60" in _one_line(capsys)


def test_a_delay_region_from_re_minus_1e300_is_refused_before_it_allocates(tmp_path, capsys):
    # issue 30: "Maximum allowed size exceeded" (exit 4): the first contour's samples are priced
    f = tmp_path / "p.json"
    f.write_text('{"delays": [0, 1], "matrices": [[[[0, 1]]], [[[1]]]], "region": [-1e300, 1, -10, 10]}')
    for extra in ([], ["--force"]):
        assert delay_main([str(f), "--json", str(tmp_path / "r.json")] + extra) == 2
        assert "more than this machine has" in _one_line(capsys)


def test_a_several_track_k_of_zero_answers_as_one_track_does(tmp_path):
    from stability.vehicle import VehicleModel
    from stability.roots import find_roots
    from stability.sweep import stability_map
    one = stability_map(VehicleModel(num=(0.0,), den=(1.0,), Fn0=4000.0, kappa_pin=1e-10), 100, 102,
                        dv=1, kmax=3, progress=False)
    assert one.converged                              # the one-track answer
    res = stability_map(_load("zero-k.toml"), 100, 102, dv=1, kmax=3)
    assert res.converged and len(res.failed_velocities) == 0 and res.bands == []
    roots = find_roots(_load("zero-k.toml"), [101.0], kmax=3)
    assert not roots.failed[0] and roots.branch_neutral[0].all()
    assert np.array_equal(roots.branch_roots[0], 1j * np.repeat(np.arange(4.0), 2).reshape(4, 2))


@pytest.mark.parametrize("radii", [[0.46, 0.46, 0.46], [0.46, 0.461, 0.462]])
def test_a_track_without_wear_is_neutral_and_leaves_the_others_roots_alone(radii):
    # kappa_2 = 0: row 2 of N vanishes, det(I - M E) = (1 - e^(-2 pi rho_2 s)) det(minor): track
    # 2's chain j*n/rho_2 exactly (neutral), the others' roots those of the two-track model
    # made of K's rows and columns 1 and 3 (a different model, solved on its own)
    import tomllib
    from stability.roots import find_roots
    from stability.tracks import MultiTrackModel
    spec = tomllib.loads((FIXTURES / "three-unequal-radii.toml").read_text())["vehicle"]
    A, B, C, D = (np.array(spec[x], float) for x in "ABCD")
    from stability.wear import CwearWarning
    with pytest.warns(CwearWarning, match="kappa = 0 on track 2: no wear there") as seen:
        full = _load("three-unequal-radii.toml").replace(radius=radii, kappa=[1e-8, 0.0, 1.5e-8])
    assert not any("opposite sign" in str(w.message) for w in seen)
    res = find_roots(full, [101.0], kmax=3)
    assert not res.failed[0], res.failures
    rho2 = radii[1] / radii[0]
    idle = res.branch_neutral[0]
    assert idle.sum() == 4                         # n = 0..3 of track 2
    got = np.sort_complex(res.branch_roots[0][idle])
    assert np.array_equal(got.real, np.zeros(4))
    assert got.imag == pytest.approx(np.arange(4) / rho2, rel=1e-15, abs=0)
    keep = [0, 2]
    two = MultiTrackModel.from_state_space(A, B[:, keep], C[keep], D[np.ix_(keep, keep)],
                                           radius=[radii[0], radii[2]], kappa=[1e-8, 1.5e-8])
    ref = find_roots(two, [101.0], kmax=3)
    assert not ref.failed[0]
    want = np.sort_complex(ref.branch_roots[0][np.isfinite(ref.branch_roots[0])])
    live = np.sort_complex(res.branch_roots[0][~idle & np.isfinite(res.branch_roots[0])])
    assert live == pytest.approx(want, rel=1e-10, abs=1e-13)


def test_tir_with_a_vehicle_parameter_file_is_refused_by_name(tmp_path, capsys):
    # issue 30: AttributeError 'VehicleModel' object has no attribute 'mb' (exit 4)
    tir = tmp_path / "t.tir"
    tir.write_text("[MDI_HEADER]\nFILE_TYPE = 'tir'\n")
    status = map_main(["--params", str(FIXTURES / "vehicle.toml"), "--tir", str(tir),
                       "--out", str(tmp_path / "m.png")] + MAP_FAST)
    line = _one_line(capsys)
    assert status == 2 and "--tir sets a tyre's Magic Formula" in line and "is a vehicle model" in line, line


def test_three_tracks_with_unequal_radii_answer_with_the_determinants_zeros(tmp_path, capsys):
    # issue 30: "Array must not contain infs or NaNs" (Newton never settled below the
    # eigenvalues' rounding, a NaN mode reached LAPACK) and then "two starts converged to one
    # root" (the three real roots near 0 lie 3e-14 apart)
    import mpmath
    import numpy as np
    import tomllib
    from stability.roots import find_roots
    status = map_main(["--params", str(FIXTURES / "three-unequal-radii.toml"),
                       "--out", str(tmp_path / "m.png")] + MAP_FAST)
    assert status == 0, capsys.readouterr().err
    spec = tomllib.loads((FIXTURES / "three-unequal-radii.toml").read_text())
    veh, tr = spec["vehicle"], spec["tracks"]
    kappa = [1e-8, 2e-8, 1.5e-8]                      # roots well off the axis
    res = find_roots(_load("three-unequal-radii.toml").replace(kappa=kappa), [101.0], kmax=3)
    assert not res.failed[0]
    roots = res.branch_roots[0][np.isfinite(res.branch_roots[0])]
    assert roots.size == 12                            # n = 0..3 of each of the three tracks
    mpmath.mp.dps = 30
    f = lambda z: ind.tracks_det(veh["A"], veh["B"], veh["C"], veh["D"], kappa, tr["radius"], 101.0, z)
    for z in roots:
        exact = complex(mpmath.findroot(f, mpmath.mpc(z), tol=1e-40))
        assert abs(exact - z) <= 1e-9 * abs(z.real) + 1e-13, (z, exact)
    mpmath.mp.dps = 15


@pytest.mark.parametrize("fixture", ["undamped-ss.toml", "two-close-radii.toml"])
def test_an_undamped_k_and_close_radii_answer_with_the_determinants_zeros(fixture, tmp_path, capsys):
    # issue 30: an undamped multi-track K (poles +-2000j, +-3000j rad/s) failed every speed
    # ("the root near the pole 0+2000j rad/s of K could not be certified"); radii 0.46 and
    # 0.461 m failed every speed ("two starts converged to one root")
    import mpmath
    import tomllib
    from stability.roots import find_roots
    status = map_main(["--params", str(FIXTURES / fixture), "--out", str(tmp_path / "m.png")] + MAP_FAST)
    assert status == 0, capsys.readouterr().err
    spec = tomllib.loads((FIXTURES / fixture).read_text())
    veh, tr = spec["vehicle"], spec["tracks"]
    res = find_roots(_load(fixture), [101.0], kmax=3)
    assert not res.failed[0], res.failures
    roots = np.concatenate([res.branch_roots[0].ravel(), np.ravel(res.mechanical[0])])
    roots = roots[np.isfinite(roots)]
    assert roots.size >= 8                             # 2 tracks x strips 0..3 (+ the pole roots)
    mpmath.mp.dps = 40
    f = lambda z: ind.tracks_det(veh["A"], veh["B"], veh["C"], veh["D"], tr["kappa"], tr["radius"],
                                 101.0, z)
    try:
        for z in roots:
            exact = complex(mpmath.findroot(f, mpmath.mpc(z)))
            assert abs(exact - z) <= 1e-8 * max(abs(z.real), 1e-12), (z, exact)
    finally:
        mpmath.mp.dps = 15


@pytest.mark.parametrize("setting", ["kH=1e-5", "uniform_wear=1e-6"])
def test_a_wheelset_with_a_tiny_wear_feedback_answers(setting, tmp_path, capsys):
    # issue 30: kH = 1e-300 failed 5 speeds, later ran past 150 s (kH = 1e-5 too); uniform_wear
    # = 1e-6 failed a speed after 95 s.  Roots 1e-22 from the chain points: numpy's complex
    # log1p dropped their real part and 2r + 1 - e^r rounded to 0, so no disc was provable and
    # each speed went to the general engine in mpmath
    status = map_main(["--preset", "railway-wheelset", "--set", setting, "--out", str(tmp_path / "m.png")]
                      + MAP_FAST)
    assert status == 0, capsys.readouterr().err


def test_the_roots_of_a_tiny_wear_feedback_are_the_determinants_zeros():
    import mpmath
    from stability.roots import find_roots
    from stability.tracks import railway_wheelset
    model = railway_wheelset(kH=1e-5)
    res = find_roots(model, [200.0], kmax=3)
    assert not res.failed[0] and res.branch_certified[0].all()
    mpmath.mp.dps = 60
    f = lambda z: ind.tracks_det(*model.state_space(), model.kappa, model.radii, 200.0, z)
    try:
        for z in res.branch_roots[0].ravel():
            assert -1e-21 < z.real < -1e-22                     # decaying, 1e-22 from the axis
            exact = complex(mpmath.findroot(f, mpmath.mpc(z)))
            assert abs(exact - z) <= 1e-9 * abs(z.real), (z, exact)
    finally:
        mpmath.mp.dps = 15



def test_a_two_rib_tyre_with_a_vanishing_sidewall_answers(tmp_path, capsys):
    # issue 30: --set cb=1e-300 failed 7 speeds of the default map (the belt then hangs on the
    # contact alone: its mode sits at s ~ 0)
    status = map_main(["--preset", "two-rib-tyre", "--set", "cb=1e-300", "--out", str(tmp_path / "m.png")]
                      + MAP_FAST)
    assert status == 0, capsys.readouterr().err
