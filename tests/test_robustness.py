"""Issue 15: every accepted input ends in an answer or a clear refusal.

One regression test per item of the issue; the issue's command lines are the
test cases.  Numbers are checked against independent evaluations (mpmath roots
of det A written out from the matrices, numpy's FFT, closed forms of eq. 3.22).
Items the lead takes in the root engine (Cwear = 0, kb = 0, --vmin 0.001, the
mpmath-fallback failure) are not here.
"""
import json
import math
import os
import signal
import subprocess
import sys
import textwrap
import time
import warnings
from pathlib import Path

import mpmath
import numpy as np
import pytest

from reports.cli import main as report_main
from simulate.cli import sim_main, study_main
from simulate.simulator import Initiation, read_profile_csv, simulate
from stability import load_preset
from stability import output
from stability.cli.chart import main as chart_main
from stability.cli.common import OneLineParser, run
from stability.cli.locus import main as locus_main
from stability.cli.map import main as map_main
from stability.errors import ParameterError, WorkBudgetError

import independent as ind

TYRE = load_preset("thesis-tyre")
QCAR = load_preset("thesis-quarter-car")
FAST = ["--vmin", "100", "--vmax", "101", "--kmax", "5"]


def _cli(main, argv, capsys):
    code = main(argv)
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def _one_line_messages(err, prog):
    """Every stderr line is one message of the command, and there is no traceback."""
    assert "Traceback" not in err
    for line in err.splitlines():
        assert line.startswith(prog + ": "), line


def _snapshot(folder):
    return {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()}


# ------------------------------------------------------------------ item 1
@pytest.mark.slow
def test_off_chain_unstable_root_is_a_band_and_counts_agree(tmp_path, capsys, monkeypatch):
    """stability-map --set kb=30 --set Cwear=0.02 --vmin 94.4 --vmax 94.6 --dv 0.1 --json out.json"""
    monkeypatch.chdir(tmp_path)
    code, out, err = _cli(map_main, ["--set", "kb=30", "--set", "Cwear=0.02", "--vmin", "94.4",
                                     "--vmax", "94.6", "--dv", "0.1", "--json", "out.json"], capsys)
    assert code == 0, err
    d = json.loads((tmp_path / "out.json").read_text())
    assert d["rhp_upper"] == [1, 1, 0]
    # at every velocity: bands with k >= 1 covering it = rhp_upper, real bands = rhp_real
    for v, up, re_ in zip(d["velocities_kmh"], d["rhp_upper"], d["rhp_real"]):
        cover = [b for b in d["bands"] if b["v_from"] <= v <= b["v_to"]]
        assert sum(b["k"] >= 1 for b in cover) == up
        assert sum(b["k"] == 0 for b in cover) == re_
    (band,) = d["bands"]
    assert band["k"] == 6 and band["branch"] == "off-chain" and band["open_from"]
    # the edge, checked by independent mpmath roots of det A (written out from the matrices)
    m = TYRE.replace(kb=30.0, Cwear=0.02)
    s0 = 1.3186e-4 + 5.93887j                   # the root of the issue, at 94.5 km/h
    z, rel = ind.det_root(m, 94.5, s0)
    assert rel < 1e-20 and float(z.real) == pytest.approx(1.3186e-4, rel=1e-3)
    h = 1e-5
    inside, _ = ind.det_root(m, band["v_to"] - h, complex(z))
    outside, _ = ind.det_root(m, band["v_to"] + h, complex(inside))
    assert float(inside.real) > 0 > float(outside.real)
    assert abs(float(inside.imag) - 5.939) < 0.01        # the same branch, nearest spot number 6
    # the peak growth is that of the root at the peak speed
    zp, _ = ind.det_root(m, band["v_max_growth"], complex(z))
    assert band["max_growth_per_rev"] == pytest.approx(math.expm1(2 * math.pi * float(zp.real)),
                                                       rel=1e-8)
    # the chart draws it, marked as a root off the chain, at the root's Im s
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from stability.sweep import stability_map
    mp = stability_map(m, 94.4, 94.6, dv=0.1)
    ax = mp.plot()
    assert any("off the wear chain" in t.get_text() for t in ax.get_legend().get_texts())
    (Vb, gb, yb), = mp.off_chain_curves[6]
    assert Vb[0] == 94.4 and Vb[-1] <= band["v_to"] and np.all(np.abs(yb - 5.94) < 0.01)
    plt.close(ax.figure)
    # no "no unstable band" in the table of the same run
    code, out, _ = _cli(map_main, ["--set", "kb=30", "--set", "Cwear=0.02", "--vmin", "94.4",
                                   "--vmax", "94.6", "--dv", "0.1"], capsys)
    assert "no unstable band" not in out and "off-chain" in out


def test_off_chain_peak_is_refined_to_a_maximum_of_the_independent_root():
    # a quarter car at 2.4 % of the thesis damping with a large pinned Cwear: the unsprung
    # mode (Im s ~ 0.91) is unstable with an interior peak near 115.94 km/h.  It is the root
    # of the strip 0.5 < Im s < 1.5, which the k = 1 chain Newton now reaches (24 steps from
    # the first-order start; it failed with 8): a chain band, every row proven.
    d = 3.5709896148523033 / 147.0
    m = QCAR.replace(kb=147.0 * d, ks=490.0 * d, Cwear=0.28909447348503475)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        from stability.sweep import stability_map
        mp = stability_map(m, 113.59143910632139, 117.59143910632139, dv=0.5, kmax=10)
    assert mp.failed_velocities == [] and mp.uncertified == 0
    (b,) = [b for b in mp.bands if b.k == 1]
    assert b.branch == "chain" and b.v_from < b.v_max_growth < b.v_to
    assert np.min(np.abs(mp.velocities - b.v_max_growth)) > 0.1      # refined, not a grid speed
    z, rel = ind.det_root(m, b.v_max_growth, 0.0805 + 0.9128j)
    assert rel < 1e-20 and float(z.real) == pytest.approx(b.max_re, rel=1e-10)
    for h in (-1e-3, 1e-3):                 # a maximum: Re s is lower on both sides
        zz, _ = ind.det_root(m, b.v_max_growth + h, complex(z))
        assert float(zz.real) < float(z.real)


# ------------------------------------------------------------------ item 2
@pytest.mark.parametrize("argv", [
    ["--set", "Cwear=0.2"], ["--set", "Cwear=-0.99"], ["--set", "kb=1"],
    ["--set", "kb=20", "--set", "Cwear=0.01"], ["--preset", "thesis-quarter-car", "--set", "Cwear=0.1"],
])
def test_no_traceback_on_accepted_input(argv, tmp_path, capsys):
    code, out, err = _cli(map_main, argv + FAST + ["--out", str(tmp_path / "m.png")], capsys)
    assert code in (0, 3)
    _one_line_messages(err, "stability-map")
    assert (tmp_path / "m.png").exists()
    if "Cwear=0.2" in argv:
        # the amplitude factor over 1000 km overflows a float: the table gives 10^x (the JSON
        # log10_amplitude_per_1000km), it does not crash
        assert code == 0 and " 10^" in out


def test_computed_cwear_is_checked_like_a_pinned_one(capsys):
    """stability-map --set n=3: the computed Cwear is about 290."""
    code, _, err = _cli(map_main, ["--set", "n=3"] + FAST, capsys)
    assert code == 2 and err.count("\n") == 1
    # eq. 3.22: Cwear is proportional to Fn0^n, so Cwear(n=3) = Cwear(n=1)*Fn0^2
    expected = TYRE.cwear * float(TYRE.Fn0) ** 2
    assert expected == pytest.approx(289.6, abs=0.1)
    assert f"{expected:.4g}" in err and "|Cwear| < 1" in err and "n = 3" in err
    code, _, err = _cli(chart_main, ["--vary", "n", "--range", "0.5", "3"], capsys)
    assert code == 2 and err.count("\n") == 1 and "n = 3" in err


@pytest.mark.parametrize("main, argv, words", [
    (map_main, ["--set", "mb=1e-300"], ["'mb' = 1e-300", ">= 0.001"]),
    (map_main, ["--set", "pKy2=0"], ["'pKy2' = 0", "non-zero"]),
    (map_main, ["--dv", "1e-9"], ["--dv 1e-09", "1.2e+11 speeds", "--force"]),
    (map_main, ["--dv", "1e-20"], ["--dv 1e-20", "--force"]),            # was "Maximum allowed size"
    (locus_main, ["--speed", "100", "--omega-max", "1e308"], ["--omega-max", "half-integer"]),
    (locus_main, ["--speed", "100", "--omega-max", "1000.5"], ["--omega-max", "200.5"]),
    (sim_main, ["--speed", "1e308"], ["--speed 1e+308", "1000 km/h"]),
    (sim_main, ["--speed", "1e-300"], ["--speed 1e-300", "0.001"]),
    (sim_main, ["--duration", "1e9"], ["--duration 1e+09", "1.65e+10 revolutions"]),
    (sim_main, ["--duration", "1e6"], ["--duration 1e+06", "1.65e+07 revolutions"]),
    (report_main, ["--vmax", "1e308"], ["--vmax 1e+308"]),
    (map_main, ["--set", "cb=1e300"], ["'cb' = 1e+300", "<= 1e+10"]),
    (map_main, ["--vmin", "100", "--vmax", "1e6", "--dv", "1e5"], ["--vmax 1e+06", "1000 km/h"]),
    (chart_main, ["--vary", "cb", "--range", "1e5", "1e300"], ["cb = 1e+300"]),
    (chart_main, ["--vary", "kb", "--range", "50", "400", "--slices", "100000"],
     ["--slices 100000", "100000 slices", "--force"]),
    (sim_main, ["--set", "cb=1e300"], ["'cb' = 1e+300"]),
    (map_main, ["--json", ""], ["--json", "empty"]),
    (chart_main, ["--vary", "wear_law", "--range", "0", "1"], ["wear_law", "takes a name"]),
])
def test_refused_in_one_line_before_any_work(main, argv, words, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "old.txt").write_text("old")
    t0 = time.perf_counter()
    code, _, err = _cli(main, argv, capsys)
    assert code == 2 and err.count("\n") == 1, err
    assert time.perf_counter() - t0 < 30          # refused, not started (a hang would be minutes)
    for w in words:
        assert w in err, (w, err)
    assert [p.name for p in tmp_path.iterdir()] == ["old.txt"]


def test_duration_estimate_is_the_revolution_count():
    # revolutions = duration / (2*pi*r/v): 1e9 s at 112 km/h on r = 0.3 m
    from simulate.simulator import revolutions_for
    assert revolutions_for(TYRE, 112.0, 1e9) == math.floor(1e9 * (112 / 3.6) / (2 * math.pi * 0.3))
    from stability.budget import Work, check_work
    with pytest.raises(WorkBudgetError):
        check_work(Work(seconds=1e6, what="duration = 1e9 s"))
    check_work(Work(seconds=1e6, what="duration = 1e9 s"), force=True)          # force goes on


@pytest.mark.parametrize("body, tail", [
    ('[derive]\nFn0 = 3500.0\nfn = "abc"\n', "'fn' must be a finite number"),
    ('[derive]\nFn0 = 3500.0\nfn = 0\n', "'fn' = 0 Hz is outside the allowed range > 0"),
    ('derive = 5\n', "[derive] must be a table"),
])
def test_toml_derive_values_checked(body, tail, tmp_path, capsys):
    rest = "speed = 125.0\nqFz1 = 2.0e5\nqFz2 = 5.5e5\nqV1 = 1.1e-7\nqV2 = 8.0e-4\n"
    p = tmp_path / "p.toml"
    p.write_text('base = "test-tyre"\n' + body + (rest if body.startswith("[") else ""))
    code, _, err = _cli(map_main, ["--params", str(p), "--out", str(tmp_path / "m.png")], capsys)
    assert code == 2 and err.count("\n") == 1 and tail in err
    assert not (tmp_path / "m.png").exists()


def test_report_contact_loss_is_exit_3_and_nothing_written(tmp_path, capsys):
    """stability-report --set Cwear=0.2 (a ContactLossError used to escape)."""
    out = tmp_path / "r.pdf"
    code, _, err = _cli(report_main, ["--set", "Cwear=0.2", "--vmin", "100", "--vmax", "101",
                                      "--kmax", "5", "--out", str(out)], capsys)
    assert code == 3 and err.count("\n") == 1 and "contact lost" in err
    assert list(tmp_path.iterdir()) == []


#: The command as its console script runs it, saying "started" on stdout as main() is
#: called: the delays count from the first moment of the command's life.
_CHILD = ("import os, sys; from stability.cli.map import main; os.write(1, b'+'); "
          "sys.exit(main())")


def _interrupt_after(delay, signum, folder):
    p = subprocess.Popen([sys.executable, "-c", _CHILD, "--quiet", "--out", "m.png"], cwd=folder,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert p.stdout.read(1) == b"+"
    time.sleep(delay)
    p.send_signal(signum)
    return p


def _signal_outcome_is_defined(delay, signum, folder, code, err):
    """The outcome of a signal at any moment of a command's life, as defined by run():

    * before the files were committed: 130 (SIGINT) or 143 (SIGTERM), one line "...; no file
      was changed", no file;
    * after the commit, before the command's outcome was printed: the same status, one line
      "...; written before: m.png", the whole file;
    * after the outcome (the command had ended, or the process had left): the command's own
      status 0, the whole file.

    Never a traceback, never -15 or -2 (the default action), never a partial or temporary file.
    """
    want, word = (130, "interrupted") if signum == signal.SIGINT else (143, "terminated")
    files = sorted(p.name for p in folder.iterdir())
    assert "Traceback" not in err and code in (want, 0), (delay, code, err)
    if code == want and files == []:
        assert err.count("\n") <= 1 and (err == "" or err.strip().endswith(f"{word}; no file was changed")), err
    else:
        assert files == ["m.png"] and (folder / "m.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", (delay, files)
        assert code == 0 or err.strip().endswith(f"{word}; written before: m.png"), (delay, code, err)


def _signals_at(delays, tmp_path):
    for batch in range(0, len(delays), 4):       # four children at a time
        runs = []
        for i in range(batch, min(batch + 4, len(delays))):
            folder = tmp_path / f"run{i}"
            folder.mkdir()
            signum = signal.SIGINT if i % 2 == 0 else signal.SIGTERM
            runs.append((i, signum, folder, _interrupt_after(delays[i], signum, folder)))
        results = []
        try:
            for i, signum, folder, p in runs:
                _, err = p.communicate(timeout=60)
                results.append((i, signum, folder, p.returncode, err.decode()))
        finally:                               # no child outlives the test, whatever it found
            for *_, p in runs:
                if p.poll() is None:
                    p.kill()
                p.communicate()
        for i, signum, folder, code, err in results:
            _signal_outcome_is_defined(delays[i], signum, folder, code, err)


@pytest.mark.parametrize("n_runs", [4, pytest.param(20, marks=pytest.mark.slow)])
def test_a_signal_at_any_moment_exits_130_or_143_without_traceback(n_runs, tmp_path):
    """4 (slow set: 20) runs in a row, a signal 0 .. 1 s after main() starts (loading the
    modules, parsing, building the model, the sweep, the commit, the exit): the outcome is the
    one :func:`_signal_outcome_is_defined` states.  (A Ctrl-C during ``from .. import output``
    in run() used to give a traceback; a SIGTERM as the map ended, in the interpreter's exit,
    killed the process: -15.)"""
    _signals_at(np.linspace(0.0, 1.0, n_runs), tmp_path)


@pytest.mark.slow
@pytest.mark.parametrize("repeat", range(20))
def test_the_signal_test_passes_twenty_times_in_a_row(repeat, tmp_path):
    """Issue 30: the 4-run signal test failed about one run in four (-15 at 1.0 s); the slow set
    runs it 20 times."""
    _signals_at(np.linspace(0.0, 1.0, 4), tmp_path)


_AFTER_COMMIT = ("import os, signal, sys; from stability import output; commit = output.OutputSet.commit\n"
                 "def late(self):\n    commit(self); os.kill(os.getpid(), signal.SIGTERM)\n"
                 "output.OutputSet.commit = late\n"
                 "from stability.cli.map import main; sys.exit(main())")


class _SignalOnWarning:
    """stderr that sends SIGTERM to its own process as the first warning line (printed after
    the command's outcome) is written."""
    def __init__(self, stream):
        self.stream = stream

    def write(self, text):
        n = self.stream.write(text)
        if "warning:" in text:
            self.stream.flush()
            os.kill(os.getpid(), signal.SIGTERM)
        return n

    def __getattr__(self, name):
        return getattr(self.stream, name)


def test_a_signal_after_the_commit_exits_143_and_names_the_files_written(tmp_path):
    """The last moments' outcomes, made to happen (issue 30): SIGTERM just after the commit
    is 143 with "written before: m.png" (the file whole)."""
    p = subprocess.run([sys.executable, "-c", _AFTER_COMMIT, "--vmin", "100", "--vmax", "101",
                        "--kmax", "3", "--quiet", "--out", "m.png"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=120)
    _signal_outcome_is_defined("after commit", signal.SIGTERM, tmp_path, p.returncode, p.stderr)
    assert p.returncode == 143


def test_a_signal_after_the_outcome_is_ignored_and_the_status_stands(tmp_path):
    """SIGTERM while the command prints its closing warnings (after its outcome): exit 0, the
    file whole, no -15: the handlers stay until the process has left."""
    child = ("import os, signal, sys; sys.path.insert(0, %r); import test_robustness as t; "
             "sys.stderr = t._SignalOnWarning(sys.stderr); "
             "from stability.cli.map import main; sys.exit(main())") % str(Path(__file__).parent)
    p = subprocess.run([sys.executable, "-c", child, "--vmin", "100", "--vmax", "101", "--kmax", "3",
                        "--quiet", "--out", "m.png"], cwd=tmp_path, capture_output=True, text=True,
                       timeout=120)
    assert "warning:" in p.stderr and "Traceback" not in p.stderr
    _signal_outcome_is_defined("after outcome", signal.SIGTERM, tmp_path, p.returncode, p.stderr)
    assert p.returncode == 0


@pytest.mark.parametrize("entry", ["from stability.cli.map import main",
                                   "from simulate.cli import sim_main; main = None"])
def test_ctrl_c_on_the_scripts_own_line_exits_130(tmp_path, entry):
    """A Ctrl-C that lands on a console script's ``sys.exit(main())`` line itself (before
    main() starts) gave a traceback: it is the command's code too (wear-sim's and
    wear-study's scripts call ``sim_main``, ``study_main``)."""
    child = (f"import os, signal, sys; {entry}; "
             "os.kill(os.getpid(), signal.SIGINT); sys.exit((main or sim_main)())")
    p = subprocess.run([sys.executable, "-c", child, "--quiet", "--out", "m.png"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 130 and "Traceback" not in p.stderr, p.stderr
    assert p.stderr.count("\n") == 1 and p.stderr.strip().endswith("interrupted; no file was changed")
    assert list(tmp_path.iterdir()) == []


# ------------------------------------------------------------------ item 4
@pytest.mark.parametrize("main, argv, figure", [
    (map_main, FAST, "out.png"),
    (sim_main, ["--duration", "1"], "out.png"),
    (locus_main, ["--speed", "100"], "out.png"),
])
@pytest.mark.parametrize("json_target", ["/proc/x.json", "folder.json", "missing/x.json"])
def test_bad_json_target_changes_no_file(main, argv, figure, json_target, tmp_path, capsys,
                                         monkeypatch):
    """stability-map --out out.png --json /proc/x.json used to overwrite out.png, then exit 2."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / figure).write_bytes(b"old figure")
    (tmp_path / "folder.json").mkdir()
    before = _snapshot(tmp_path)
    code, _, err = _cli(main, argv + ["--out", figure, "--json", json_target], capsys)
    assert code == 2 and err.count("\n") == 1
    assert json_target in err and ".x.json." not in err        # the target, not a temporary
    assert _snapshot(tmp_path) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["folder.json", figure])


def test_signals_are_held_during_the_commit():
    reached = []
    with pytest.raises(KeyboardInterrupt):
        with output._signals_held():
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)
            reached.append(True)           # the interrupt waits for the renames to finish
    assert reached == [True]


def test_failed_rename_restores_the_files_already_renamed(tmp_path, monkeypatch):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    a.write_text("old a")
    b.write_text("old b")
    real = os.replace
    calls = []

    def flaky(src, dst):
        calls.append(dst)
        if len(calls) == 2:                   # the second target's rename fails
            raise OSError(28, "No space left on device")
        return real(src, dst)

    out = output.OutputSet()
    out.json({"new": 1}, a)
    out.json({"new": 2}, b)
    monkeypatch.setattr(output.os, "replace", flaky)
    with pytest.raises(OSError):
        out.commit()
    monkeypatch.setattr(output.os, "replace", real)
    assert a.read_text() == "old a" and b.read_text() == "old b"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json", "b.json"]


SLOW_SECOND_WRITE = textwrap.dedent("""
    import sys, time
    import stability.output as o
    real = o._json_text
    def slow(data):
        sys.stderr.write("WRITING\\n"); sys.stderr.flush()
        time.sleep(60)
        return real(data)
    o._json_text = slow
    from stability.cli.map import main
    sys.exit(main(["--vmin", "100", "--vmax", "101", "--kmax", "3", "--out", "m.png",
                   "--json", "m.json"]))
""")


@pytest.mark.parametrize("sig, code, word", [(signal.SIGINT, 130, "interrupted"),
                                             (signal.SIGTERM, 143, "terminated")])
@pytest.mark.slow
def test_interrupted_between_the_two_writes_keeps_the_old_files(sig, code, word, tmp_path):
    (tmp_path / "m.png").write_bytes(b"old png")
    (tmp_path / "m.json").write_text("old json")
    p = subprocess.Popen([sys.executable, "-c", SLOW_SECOND_WRITE], cwd=tmp_path,
                         stderr=subprocess.PIPE, text=True)
    line = p.stderr.readline()        # the PNG temporary is written, the JSON is being written
    assert line == "WRITING\n"
    p.send_signal(sig)
    err = p.stderr.read()
    p.wait(timeout=60)
    assert p.returncode == code and "Traceback" not in err
    assert err.strip() == f"stability-map: {word}; no file was changed"
    assert (tmp_path / "m.png").read_bytes() == b"old png"
    assert (tmp_path / "m.json").read_text() == "old json"
    assert sorted(q.name for q in tmp_path.iterdir()) == ["m.json", "m.png"]   # no temporary


# ------------------------------------------------------------------ item 5
def test_warnings_deduplicated_and_never_before_an_error(capsys):
    def body(argv):
        for _ in range(12):
            warnings.warn("overflow encountered in multiply", RuntimeWarning)
        raise ParameterError("speed out of range")
    assert run(body, "prog") == 2
    assert capsys.readouterr().err == "prog: error: speed out of range\n"

    def body2(argv):
        for _ in range(12):
            warnings.warn("overflow encountered in multiply", RuntimeWarning)
            warnings.warn("Cwear <= 0 (pinned)", UserWarning)
        return 0
    assert run(body2, "prog") == 0
    err = capsys.readouterr().err
    assert err.count("\n") == 2 and err.count("Cwear") == 1 and err.count("overflow") == 1


def test_negative_numbers_in_exponent_notation_are_values():
    """--range -1e-5 1e-4 could not be parsed."""
    p = OneLineParser(prog="x")
    p.add_argument("--range", type=float, nargs=2)
    assert p.parse_args(["--range", "-1e-5", "1e-4"]).range == [-1e-5, 1e-4]
    assert p.parse_args(["--range", "-.5", "-2E+3"]).range == [-0.5, -2000.0]


@pytest.mark.parametrize("N", [16, pytest.param(37, marks=pytest.mark.slow), pytest.param(59, marks=pytest.mark.slow)])
def test_samples_per_rev_16_to_59(N, tmp_path, capsys):
    """wear-sim --samples-per-rev 16 .. 59 failed with a numpy broadcast message."""
    code, _, err = _cli(sim_main, ["--samples-per-rev", str(N), "--duration", "2",
                                   "--json", str(tmp_path / "s.json"), "--out", str(tmp_path / "s.png")],
                        capsys)
    assert code == 0 and err == ""
    res = simulate(TYRE, 112.0, 2.0, samples_per_rev=N)
    # the recorded harmonics are numpy's FFT of the stored wear, as many as N samples hold
    assert res.harmonics.shape[1] == N // 2 + 1
    np.testing.assert_allclose(res.harmonics[-1], np.fft.rfft(res.wear_m) / N, rtol=1e-12, atol=0)


@pytest.mark.parametrize("text, words", [
    ("0,0.001\n90,inf\n180,0\n", ["line 2", "not finite"]),
    ("0,0.001\n0,0.002\n360,0\n", ["all angles are equal"]),
    ("0,0.001,5\n90,0,5\n", ["line 1", "3 columns"]),
    ("\x00\x01garbage;;\nmore garbage\n", ["line 2", "not two numbers"]),
    ("0,0.001\n", ["at least two points"]),
])
def test_init_profile_checked(text, words, tmp_path, capsys):
    p = tmp_path / "scan.csv"
    p.write_text(text)
    code, _, err = _cli(sim_main, ["--init-profile", str(p), "--out", str(tmp_path / "s.png")], capsys)
    assert code == 2 and err.count("\n") == 1, err
    for w in words:
        assert w in err
    assert "Some errors were detected" not in err
    assert not (tmp_path / "s.png").exists()


def test_init_profile_header_and_comments_accepted(tmp_path):
    p = tmp_path / "scan.csv"
    p.write_text("angle_deg,height_m\n# a scan\n0,0.001\n180,0.0\n")
    ang, hgt = read_profile_csv(p)
    assert list(ang) == [0.0, 180.0] and list(hgt) == [0.001, 0.0]
    with pytest.raises(ParameterError, match="not finite"):
        Initiation(profile=([0.0, 90.0], [0.0, math.nan]))


# ------------------------------------------------------------------ item 6
@pytest.mark.slow
def test_zero_wear_has_no_dominant_harmonic(tmp_path, capsys):
    """wear-sim --set Cwear=0 called zero wear "dominant harmonic 1 spots"."""
    js = tmp_path / "s.json"
    code, out, err = _cli(sim_main, ["--set", "Cwear=0", "--duration", "2", "--json", str(js),
                                     "--out", str(tmp_path / "s.png")], capsys)
    assert code == 0
    d = json.loads(js.read_text())
    assert d["max_wear_m"] == 0.0 and d["spots"] == 0
    code, out, _ = _cli(sim_main, ["--set", "Cwear=0", "--duration", "2",
                                   "--out", str(tmp_path / "s.png")], capsys)
    assert "no wear" in out and "dominant harmonic" not in out


def test_pinned_nonpositive_cwear_warns_once(tmp_path, capsys):
    code, _, err = _cli(map_main, ["--set", "Cwear=-0.001", "--out", str(tmp_path / "m.png")] + FAST,
                        capsys)
    assert code in (0, 3)
    assert err.count("Cwear <= 0 (pinned)") == 1 and err.startswith("stability-map: warning: ")


def test_study_values_checked_before_any_run(capsys):
    code, _, err = _cli(study_main, ["--vary", "speed", "--values", "100", "1e308"], capsys)
    assert code == 2 and err.count("\n") == 1 and "1e+308" in err


def test_growth_over_distance_overflow_is_said_as_a_power_of_ten():
    """The amplitude factor past 1e308 is inf (JSON null) but its log10 and the doubling distance
    stay finite and exact (mpmath here), and the table shows 10^x."""
    from stability.calibration import amplitude_text, growth_json
    from stability.sweep import Band
    b = Band(k=5, v_from=1, v_to=2, open_from=False, open_to=False, max_growth_per_rev=0.1,
             v_max_growth=1.5, max_re=math.log1p(0.1) / (2 * math.pi))
    revs = 1e6 / (2 * math.pi * 0.3)
    assert b.amplitude_per_1000km(0.3) == math.inf
    with mpmath.workdps(40):
        log10 = float(revs * mpmath.log10(1 + mpmath.mpf("0.1")))
        d2 = float(1000 * mpmath.log(2) / (revs * mpmath.log(1 + mpmath.mpf("0.1"))))
    j = growth_json(0.1, 0.3)
    assert j["amplitude_per_1000km"] is None and j["log10_amplitude_per_1000km"] == pytest.approx(log10, rel=1e-13)
    assert b.doubling_km(0.3) == pytest.approx(d2, rel=1e-13) and j["doubling_km"] == pytest.approx(d2, rel=1e-13)
    assert amplitude_text(0.1, 0.3) == f"10^{log10:.1f}"
    small = Band(k=5, v_from=1, v_to=2, open_from=False, open_to=False, max_growth_per_rev=1e-6,
                 v_max_growth=1.5, max_re=0.0)
    with mpmath.workdps(40):
        exact = float(mpmath.power(1 + mpmath.mpf("1e-6"), revs))
    assert small.amplitude_per_1000km(0.3) == pytest.approx(exact, rel=1e-13)
    assert amplitude_text(5e-11, 0.3) == "1.000027"          # a real tread: 27 ppm per 1000 km


# ------------------------------------------------------------------ issue 23 (and 19: exit codes)
CAB = os.path.join(os.path.dirname(__file__), os.pardir, "examples", "cab_vehicle.toml")


def _edge_agrees(m, k, v, C, tol=3e-9):
    """v [km/h] is an edge of the k band of m: Brent on the independent mpmath root finds it."""
    edge = ind.band_edge(m, k, v - 0.05, v + 0.05, C=C, xtol=1e-12)
    return abs(edge - v) < tol


@pytest.mark.parametrize("argv, name", [
    (["--vary", "kappa", "--range", "3e-11", "9e-11"], "kappa"),
    (["--vary", "uniform_wear", "--range", "0.1", "1", "--set", "wear_law=sueoka",
      "--set", "uniform_wear=0.16"], "uniform_wear"),
])
def test_chart_varies_every_set_name(argv, name, tmp_path, capsys):
    """stability-chart --vary kappa / uniform_wear (internal errors before): the traced k = 5
    boundary is the band edge of the test's own mpmath root at the charted value."""
    code, _, err = _cli(chart_main, argv + ["--vmin", "97", "--vmax", "100", "--kmax", "5",
                                            "--slices", "2", "--quiet", "--out",
                                            str(tmp_path / "c.png"), "--json",
                                            str(tmp_path / "c.json")], capsys)
    assert code == 0, err
    d = json.loads((tmp_path / "c.json").read_text())
    curves = [c for c in d["curves"] if c["k"] == 5]
    assert curves and d["complete"]
    base = TYRE.replace(wear_law="sueoka", uniform_wear=0.16) if name == "uniform_wear" else TYRE
    p, v = curves[0]["points"][len(curves[0]["points"]) // 2]
    m = base.replace(**{name: p})
    assert _edge_agrees(m, 5, v, C=float(m.cwear), tol=3e-9 if name == "kappa" else 3e-6)


@pytest.mark.slow
def test_chart_and_study_vary_kappa_on_a_vehicle_and_mf_coefficients_of_a_tir(tmp_path, capsys):
    code, _, err = _cli(chart_main, ["--params", CAB, "--vary", "kappa", "--range", "1e-11", "1e-10",
                                     "--vmin", "97", "--vmax", "100", "--kmax", "5", "--slices", "2",
                                     "--out", str(tmp_path / "c.png"), "--quiet"], capsys)
    assert code == 0, err
    code, out, err = _cli(study_main, ["--vary", "kappa", "--factors", "0.5", "1", "--duration", "1"],
                          capsys)
    assert code == 0, err
    assert f"{TYRE.kappa:.6g}" in out                # the reference is the computed kappa
    import test_tir as tt
    tir = tt.write(tmp_path, tt.tir_lines(61, tt.MF61, tt.MF61_SCALING), name="t.tir")
    for vary, lo, hi in (("pKy1", "-16", "-14"), ("pKy4", "1.8", "2")):
        code, _, err = _cli(chart_main, ["--tir", str(tir), "--vary", vary, "--range", lo, hi,
                                         "--vmin", "97", "--vmax", "100", "--kmax", "5",
                                         "--slices", "2", "--out", str(tmp_path / "c.png")], capsys)
        assert code == 0, err
    code, _, err = _cli(study_main, ["--tir", str(tir), "--vary", "pKy4", "--factors", "0.9", "1",
                                     "--duration", "1"], capsys)
    assert code == 0, err


def _run_cli(args, timeout=60, limit=None, cwd=None):
    """A command in a fresh interpreter (a hang fails by the timeout, not by hanging the suite)."""
    pre = None
    if limit is not None:
        import resource
        pre = lambda: resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-c", "import sys; from {} import {} as m; sys.exit(m(sys.argv[1:]))"
                        .format(*args[0].rsplit(":", 1)), *args[1:]], capture_output=True, text=True,
                       timeout=timeout, preexec_fn=pre, cwd=cwd)
    return p.returncode, p.stderr, time.perf_counter() - t0


@pytest.mark.parametrize("flag", ["--tir", "--params", "--init-profile"])
def test_a_fifo_or_a_device_as_input_is_refused_at_once(flag, tmp_path):
    """A FIFO given as the .tir file blocked until killed (issue 23)."""
    fifo = tmp_path / "in"
    os.mkfifo(fifo)
    entry = "simulate.cli:sim_main" if flag == "--init-profile" else "stability.cli.map:main"
    for target, words in ((fifo, "FIFO"), ("/dev/zero", "device")):
        code, err, _ = _run_cli([entry, flag, str(target), "--out", str(tmp_path / "o.png")], timeout=60)
        assert code == 2 and len(err.splitlines()) == 1 and words in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in"]


@pytest.mark.parametrize("entry, argv", [
    ("stability.cli.map:main", ["--vmin", "10", "--vmax", "130", "--dv", "1e-5", "--force"]),
    ("simulate.cli:sim_main", ["--duration", "1e6", "--force"]),
    ("reports.cli:main", ["--vmin", "10", "--vmax", "130", "--dv", "1e-5", "--force"]),
])
def test_memory_beyond_a_ulimit_is_one_line_and_exit_3_within_seconds(entry, argv, tmp_path):
    """ulimit -v 3000000 with --force on a huge request ran past 150 s (issue 23).  (A chart
    holds one slice's map and its seeding grid at a time: its memory is bounded; a huge chart
    is a long one, refused by the time budget.)"""
    code, err, _ = _run_cli([entry, *argv, "--out", str(tmp_path / ("o.pdf" if "reports" in entry
                                                                     else "o.png"))],
                            timeout=90, limit=3_000_000 * 1024)
    assert code == 3 and len(err.splitlines()) == 1 and "memory" in err and "ulimit" in err, err
    assert list(tmp_path.iterdir()) == []


def test_budget_covers_undamped_mechanics(capsys):
    """An undamped vehicle's bands come by bisection (about 1 s each): the default map of
    kmax 40 is refused with the estimate instead of running for minutes."""
    (code, _, err) = _cli(map_main, ["--set", "kb=0", "--kmax", "40"], capsys)
    assert code == 2 and "undamped mechanics" in err and "--force" in err


@pytest.mark.parametrize("argv, words", [
    (["--set", "kappa=1"], ["Cwear = 2.99e+05", "pinned kappa = 1", "|Cwear| < 1"]),
    (["--set", "wear_law=sueoka", "--set", "a_s=1e300"], ["Sueoka's kappa_s", "|Cwear| < 1"]),
    (["--set", "kappa=abc"], ["'kappa' = 'abc'", "finite number [m/N]"]),
])
def test_cwear_rule_however_cwear_arises(argv, words, capsys):
    code, _, err = _cli(map_main, argv + FAST, capsys)
    assert code == 2 and err.count("\n") == 1, err
    for w in words:
        assert w in err, (w, err)
    # the kappa = 1 number, independently: kappa*K(inf) with K(inf) = cr
    if argv == ["--set", "kappa=1"]:
        assert f"{1.0 * TYRE.cr:.4g}" == "2.99e+05"


def test_pinned_nonpositive_kappa_warns(tmp_path, capsys):
    code, _, err = _cli(map_main, ["--set", "kappa=-1e-11", "--out", str(tmp_path / "m.png")] + FAST,
                        capsys)
    assert code in (0, 3) and err.count("kappa <= 0 (pinned)") == 1


@pytest.mark.slow                    # kb = 0 stays in the default set: the locus test below
def test_chart_through_kb_0_writes_its_results(tmp_path, capsys):
    """stability-chart --vary kb --range 0 200 exited 3 with nothing written: the chain root
    at the undamped resonance (kb = 0, k = 14, 40.05 km/h) cannot be followed; the chart now
    traces everything else, names that point and writes its files (exit 3 as promised)."""
    code, _, err = _cli(chart_main, ["--vary", "kb", "--range", "0", "20", "--vmin", "39.5",
                                     "--vmax", "40.5", "--kmax", "15", "--slices", "2", "--quiet",
                                     "--out", str(tmp_path / "c.png"), "--json",
                                     str(tmp_path / "c.json")], capsys)
    assert code in (0, 3) and (tmp_path / "c.png").exists(), err
    d = json.loads((tmp_path / "c.json").read_text())
    assert d["complete"] == (code == 0)
    if code == 3:
        assert len(err.splitlines()) == 1 and "could not be followed" in err
        assert all(u["parameter"] == pytest.approx(0.0, abs=1.0) for u in d["unresolved"])
    assert {c["k"] for c in d["curves"]} >= {14}


def test_locus_with_kb_0_answers_and_agrees_with_the_roots(tmp_path, capsys):
    """stability-locus --speed 112 --set kb=0 exited 2 ("cannot convert float NaN to integer")."""
    from stability.locus import encirclement_locus
    from stability.roots import find_roots
    m = TYRE.replace(kb=0.0)
    old = tmp_path / "stability-locus.png"
    old.write_bytes(b"old")
    code, _, err = _cli(locus_main, ["--speed", "112", "--set", "kb=0", "--out", str(old),
                                     "--json", str(tmp_path / "l.json")], capsys)
    assert code == 0, err
    d = json.loads((tmp_path / "l.json").read_text())
    rs = find_roots(m, 112.0, kmax=10)               # strip counts (Rouche), not the contour
    assert d["converged"] and d["rhp_total"] == rs.rhp_total
    assert encirclement_locus(m, 112.0).winding == rs.rhp_total
    # refused: the old figure stays as it was
    old.write_bytes(b"old")
    code, _, err = _cli(locus_main, ["--speed", "112", "--set", "kb=-1", "--out", str(old)], capsys)
    assert code == 2 and old.read_bytes() == b"old"


@pytest.mark.parametrize("main, argv, words", [
    (sim_main, ["--duration", "1e308"], ["--duration 1e+308", "3.2e+09"]),
    (study_main, ["--vary", "kb", "--duration", "1e308"], ["--duration 1e+308"]),
    (study_main, ["--vary", "duration", "--values", "1e308"], ["--values: duration = 1e+308"]),
])
def test_bad_run_settings_are_bad_input(main, argv, words, capsys):
    code, _, err = _cli(main, argv, capsys)
    assert code == 2 and err.count("\n") == 1, err
    for w in words:
        assert w in err


@pytest.mark.parametrize("exc, code, words", [
    (ParameterError("p = 1 is outside"), 2, "error: p = 1"),
    (OSError(2, "No such file"), 2, "error:"),
    (__import__("stability").errors.ConvergenceError("Newton lost it"), 3, "numerical failure"),
    (MemoryError(), 3, "not enough memory"),
    (ValueError("a defect"), 4, "internal error (ValueError)"),
    (ZeroDivisionError("float division by zero"), 4, "internal error (ZeroDivisionError)"),
    (IndexError("index 0"), 4, "internal error (IndexError)"),
])
def test_exit_codes_say_what_happened(exc, code, words, capsys):
    """Issue 19 item 3: ParameterError and unusable files 2, NumericalError (and memory) 3,
    anything else a one-line internal error with its own code 4, never "bad input"."""
    def body(argv):
        warnings.warn("Cwear <= 0 (pinned)", UserWarning)
        raise exc
    assert run(body, "prog") == code
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and words in err, err


def test_exit_codes_are_documented():
    from stability.cli.common import EXIT_INTERNAL
    p = OneLineParser(prog="x")
    assert f"{EXIT_INTERNAL} internal error" in p.format_help().replace("\n", " ")
    readme = open(os.path.join(os.path.dirname(__file__), os.pardir, "README.md")).read()
    assert "4 an internal error" in readme


def test_one_kmax_limit_for_library_and_commands(tmp_path, capsys):
    from stability.roots import KMAX_LIMIT
    assert KMAX_LIMIT == 200
    code, _, err = _cli(map_main, ["--kmax", "201"], capsys)
    assert code == 2 and "1..200" in err
    code, _, err = _cli(map_main, ["--vmin", "100", "--vmax", "100.5", "--dv", "0.5", "--kmax", "150",
                                   "--quiet", "--out", str(tmp_path / "m.png")], capsys)
    assert code in (0, 3) and "--kmax" not in err


def test_readme_picture_is_tracked():
    root = os.path.join(os.path.dirname(__file__), os.pardir)
    if not os.path.isdir(os.path.join(root, ".git")) and not os.path.isfile(os.path.join(root, ".git")):
        pytest.skip("not a git checkout")
    ignored = subprocess.run(["git", "check-ignore", "-q", "docs/stability-map.png"], cwd=root)
    assert ignored.returncode == 1                   # not ignored
    tracked = subprocess.run(["git", "ls-files", "--error-unmatch", "docs/stability-map.png"],
                             cwd=root, capture_output=True)
    assert tracked.returncode == 0


def test_chart_of_a_parameter_mu_does_not_depend_on(capsys):
    """--vary n with Cwear pinned (found by the vehicle fuzz: a broadcast error): the boundary
    is flat, at the map's band edge, checked against the test's own mpmath root."""
    from stability import stability_chart
    m = TYRE.replace(Cwear=0.001)
    ch = stability_chart(m, "n", (0.5, 2.0), 97, 100, kmax=5, slices=2, progress=False)
    (c,) = [c for c in ch.curves if c.k == 5]
    assert np.ptp(c.points[:, 1]) < 1e-9 and np.ptp(c.points[:, 0]) == pytest.approx(1.5)
    assert _edge_agrees(m, 5, float(c.points[0, 1]), C=0.001)


def test_a_signal_inside_a_garbage_collectors_callback_prints_no_traceback():
    # issue 30's signal test failed once in 20 runs: a SIGTERM landing in matplotlib's weakref
    # callback made the interpreter print "Exception ignored in ... Traceback" (the outcome,
    # 143, was right: the signal is recorded).  Here the signal lands in such a callback on
    # purpose.
    import subprocess
    import sys
    import textwrap
    code = textwrap.dedent("""
        import os, signal, weakref
        from stability.cli.common import run

        class Thing:
            pass

        def body(argv):
            t = Thing()
            ref = weakref.ref(t, lambda r: os.kill(os.getpid(), signal.SIGTERM))
            del t                      # the callback runs, the handler raises inside it
            return 0

        run(body, "demo", [])
    """)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.returncode == 143, (done.returncode, done.stderr)
    assert done.stderr == "demo: terminated; no file was changed\n", done.stderr
