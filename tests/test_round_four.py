"""Issue 30 ("Reliability, round four"): the hostile sweep's cases, one test each.

The sweep's inputs are the small TOML files in ``tests/fixtures/issue30/`` (or written
inline); each test states the input, the answer or the one-line refusal it must get
(exit 2 naming the parameter, never an internal error, exit 4), and checks a number
where there is one, against an evaluation written here, separately from the package.
"""
import os
import shutil
from pathlib import Path

import pytest

from reports.cli import main as report_main
from simulate.cli import sim_main, study_main
from stability.cli.chart import main as chart_main
from stability.cli.delay import main as delay_main
from stability.cli.locus import main as locus_main
from stability.cli.map import main as map_main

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
