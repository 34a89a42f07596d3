"""What a user of SciPy or python-control expects to find (issue 29, items 6-8).

Finding the names (``--list-parameters``: every kind and preset, each range the one the
validation enforces), the messages that missed (a file's bad value names the file, a folder
is a folder, 15.5 is not an integer, a misspelt flag gets the nearest one, one speed rule,
unknown keywords of the builders), and the habits of the ecosystem: ``--version`` on every
command, ``python -m stability``, ``to_dict()`` beside ``to_json()`` (the string), the
notebook view, ``to_dataframe()``, CSV from ``wear-sim`` and ``delay-roots``, shell completion,
the licence and the citation.
"""
from __future__ import annotations

import csv
import io
import json
import math
import pathlib
import re
import subprocess
import sys
import tomllib

import matplotlib

matplotlib.use("Agg")
import numpy as np
import pytest

import stability
from simulate import simulate
from simulate.cli import sim_main, study_main
from stability import ParameterError, load_params, load_preset, stability_map
from stability.cli import COMMANDS
from stability.cli.chart import main as chart_main
from stability.cli.delay import main as delay_main
from stability.cli.locus import main as locus_main
from stability.cli.map import main as map_main
from stability.parameters import DETAIL_SPEED, MODEL_KEYS, SPECS, TRACK_SPECS
from stability.presets import list_presets, preset_kind
from stability.results import ResultMixin

ROOT = pathlib.Path(__file__).resolve().parents[1]
TYRE = load_preset("thesis-tyre")
FAST = ["--vmin", "100", "--vmax", "101", "--kmax", "5"]
MODEL_PRESETS = [n for n in list_presets() if preset_kind(n) != "magic-formula"]
#: s + e^(-s) (retarded): roots in the rectangle, quick
DELAY_PROBLEM = {"delays": [0, 1], "matrices": [[[[0, 1]]], [[[1]]]], "region": [-3, 1, -20, 20]}


def _cli(main, argv, capsys):
    code = main(argv)
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def _entry(name):
    import importlib
    module, function = COMMANDS[name][0].split(":")
    return getattr(importlib.import_module(module), function)


# ------------------------------------------------------------------ 8 --version, python -m
@pytest.mark.parametrize("name", list(COMMANDS))
def test_every_command_has_version(name, capsys):
    code, out, err = _cli(_entry(name), ["--version"], capsys)
    assert code == 0 and err == ""
    assert out == f"{name} (polywear) {stability.__version__}\n"


def test_the_command_table_is_the_console_scripts():
    """stability.cli.COMMANDS (python -m stability's list) names exactly pyproject's scripts."""
    scripts = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
    assert {n: e for n, (e, _) in COMMANDS.items()} == scripts


def test_python_m_stability_lists_and_runs_the_commands(capsys):
    from stability.__main__ import main
    code, out, _ = _cli(main, [], capsys)
    assert code == 0 and all(name in out for name in COMMANDS) and "--list-parameters" in out
    code, out, _ = _cli(main, ["map", "--version"], capsys)
    assert (code, out) == (0, f"stability-map (polywear) {stability.__version__}\n")
    code, out, _ = _cli(main, ["wear-sim", "--version"], capsys)
    assert code == 0 and out.startswith("wear-sim (polywear)")
    code, _, err = _cli(main, ["mpa"], capsys)
    assert code == 2 and "unknown command 'mpa'; did you mean 'map'?" in err


def test_python_m_stability_in_a_new_interpreter():
    out = subprocess.run([sys.executable, "-m", "stability", "--version"], capture_output=True,
                         text=True, cwd=ROOT, timeout=120)
    assert out.returncode == 0 and out.stdout.strip() == f"python -m stability (polywear) {stability.__version__}"


# ------------------------------------------------------------------ 8 to_dict / to_json, once
def _result_classes():
    import importlib
    import pkgutil
    for top in ("stability", "simulate", "reports"):
        pkg = importlib.import_module(top)
        for info in pkgutil.walk_packages(pkg.__path__, top + "."):
            if ".cli" in info.name or info.name.endswith("__main__"):
                continue
            importlib.import_module(info.name)
    seen, todo = set(), list(ResultMixin.__subclasses__())
    while todo:
        c = todo.pop()
        if c not in seen:
            seen.add(c)
            todo += c.__subclasses__()
    return seen


def test_to_json_is_written_once_and_every_result_has_to_dict():
    classes = _result_classes()
    names = {c.__name__ for c in classes}
    assert {"StabilityMap", "StabilityChart", "Locus",      # one result each for any number of tracks
            "SimulationResult", "ParameterStudy", "DelayRoots", "DelayProblem", "Spectrum"} <= names
    for c in classes:
        assert "to_dict" in c.__dict__, c
        assert "to_json" not in c.__dict__, f"{c.__name__} writes its own to_json"
    # nothing in the package defines to_json but the mixin
    hits = [str(p.relative_to(ROOT)) for top in ("stability", "simulate", "reports")
            for p in (ROOT / top).rglob("*.py") if "def to_json" in p.read_text()]
    assert hits == ["stability/results.py"]


def test_to_json_is_the_string_of_to_dict_with_null_for_nan():
    smap = stability_map(TYRE, 100.0, 101.0, kmax=5)
    text = smap.to_json()
    assert isinstance(text, str) and "\n" not in text
    assert json.loads(text) == json.loads(json.dumps(smap.to_dict()))
    assert json.loads(smap.to_json(indent=2)) == json.loads(text) and "\n  " in smap.to_json(indent=2)

    class Half(ResultMixin):
        def to_dict(self):
            return {"x": float("nan"), "y": [1.0, float("inf")]}
    assert Half().to_json() == '{"x":null,"y":[1.0,null]}'
    from stability.delay import DelayProblem
    p = DelayProblem.from_dict(DELAY_PROBLEM)
    assert DelayProblem.from_json(p.to_json()).to_dict() == p.to_dict()
    with pytest.raises(ParameterError, match="not valid JSON"):
        DelayProblem.from_json("{delays")


def test_a_map_shows_its_band_table_in_a_notebook_and_as_a_dataframe():
    pd = pytest.importorskip("pandas")
    smap = stability_map(TYRE, 95.0, 115.0, dv=0.5, kmax=6)
    (band,) = smap.bands
    html = smap._repr_html_()
    assert html.startswith("<div><p><code>StabilityMap(tyre &#x27;thesis-tyre&#x27;") and "<table>" in html
    assert "<th>v_from_kmh</th>" in html and f"<td>{band.v_from:.7g}</td>" in html
    assert f"<td>{band.v_to:.7g}</td>" in html
    df = smap.to_dataframe()
    assert isinstance(df, pd.DataFrame) and len(df) == 1
    assert df.loc[0, "k"] == 5 and df.loc[0, "v_from_kmh"] == band.v_from
    assert df.loc[0, "peak_growth_per_rev"] == band.max_growth_per_rev
    # a result without a table: its summary only, and to_dataframe says why not
    from stability import encirclement_locus
    loc = encirclement_locus(TYRE, 100.0)
    assert "<table>" not in loc._repr_html_()
    with pytest.raises(TypeError, match="no table"):
        loc.to_dataframe()


def test_to_dataframe_without_pandas_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)
    smap = stability_map(TYRE, 100.0, 101.0, kmax=5)
    with pytest.raises(ImportError, match=r"polywear\[pandas\]"):
        smap.to_dataframe()


def test_a_long_table_is_cut_in_the_notebook():
    from stability.results import HTML_ROWS
    sim = simulate(TYRE, 112.0, 0.5, samples_per_rev=64)
    html = sim._repr_html_()
    assert html.count("<tr>") == HTML_ROWS + 1
    assert f"{64 - HTML_ROWS} more rows" in html


# ------------------------------------------------------------------ 8 CSV of wear-sim, delay-roots
def test_wear_sim_csv_is_the_wear_and_reads_back_as_a_profile(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, _ = _cli(sim_main, ["--duration", "0.3", "--samples-per-rev", "256", "--json", "w.json",
                                   "--csv", "w.csv"], capsys)
    assert code == 0 and "w.csv" in out.splitlines()[-1]      # 4 revolutions: too few for a rate, not an error
    data = json.loads((tmp_path / "w.json").read_text())
    rows = list(csv.reader(io.StringIO((tmp_path / "w.csv").read_text())))
    assert rows[0] == ["angle_deg", "wear_m"] and len(rows) == 257
    assert [float(r[0]) for r in rows[1:]] == data["angle_deg"]
    assert [float(r[1]) for r in rows[1:]] == data["wear_m"]
    from simulate.simulator import read_profile_csv
    profile = read_profile_csv(tmp_path / "w.csv")
    angles, heights = profile                     # (angles [deg], heights [m])
    assert list(angles) == data["angle_deg"] and list(heights) == data["wear_m"]
    assert _cli(sim_main, ["--duration", "0.3", "--samples-per-rev", "256", "--init-profile", "w.csv",
                           "--out", "again.png", "--quiet"], capsys)[0] == 0


def test_wear_sim_csv_of_two_tracks(tmp_path):
    res = simulate(load_preset("two-rib-tyre"), 93.4, 0.5, samples_per_rev=64)
    rows = list(csv.reader(io.StringIO(res.table_csv())))
    assert rows[0] == ["angle_deg", "wear_m_1", "wear_m_2"] and len(rows) == 65
    assert [float(r[2]) for r in rows[1:]] == pytest.approx(np.asarray(res.wear_m)[1].tolist(), abs=0)


def test_delay_roots_csv_lists_the_roots_of_the_json(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "p.json").write_text(json.dumps(DELAY_PROBLEM))
    code, _, _ = _cli(delay_main, ["p.json", "--json", "r.json", "--csv", "r.csv"], capsys)
    assert code == 0
    data = json.loads((tmp_path / "r.json").read_text())
    rows = list(csv.DictReader(io.StringIO((tmp_path / "r.csv").read_text())))
    assert len(rows) == len(data["roots"]) >= 3
    for row, z, m, c in zip(rows, data["roots"], data["multiplicities"], data["certified"]):
        assert [float(row["re"]), float(row["im"])] == z
        assert int(row["multiplicity"]) == m and row["certified"] == str(int(c))
    # the roots of s + e^(-s) = 0 satisfy it: an independent check of the table's numbers
    for row in rows:
        s = complex(float(row["re"]), float(row["im"]))
        assert abs(s + np.exp(-s)) < 1e-9 * max(1.0, abs(s))
    # the CSV is checked before any work
    assert _cli(delay_main, ["p.json", "--csv", "r.txt"], capsys)[0] == 2
    # in a notebook: the summary's first line above the roots
    from stability.delay import DelayProblem, delay_roots
    res = delay_roots(DelayProblem.from_dict(DELAY_PROBLEM), DELAY_PROBLEM["region"])
    html = res._repr_html_()
    assert html.startswith("<div><p><code>" + res.summary().splitlines()[0][:20])
    assert html.count("<tr>") == len(rows) + 1 and "<th>multiplicity</th>" in html


# ------------------------------------------------------------------ 8 completion, licence, citation
def test_shell_completion_completes_the_flags(monkeypatch):
    pytest.importorskip("argcomplete")
    from stability.cli.common import enable_completion
    from stability.cli.map import build_parser
    line = "stability-map --vm"
    monkeypatch.setenv("_ARGCOMPLETE", "1")
    monkeypatch.setenv("_ARGCOMPLETE_IFS", "\013")
    monkeypatch.setenv("COMP_LINE", line)
    monkeypatch.setenv("COMP_POINT", str(len(line)))
    out = io.StringIO()
    exits = []
    enable_completion(build_parser(), output_stream=out, exit_method=exits.append)
    assert sorted(out.getvalue().split("\013")) == ["--vmax", "--vmin"] and exits == [0]
    monkeypatch.delenv("_ARGCOMPLETE")
    enable_completion(build_parser(), output_stream=out, exit_method=exits.append)   # an ordinary run
    assert exits == [0]


def test_licence_and_citation():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert project["project"]["license"] == "MIT"                 # an SPDX expression (PEP 639)
    assert project["project"]["license-files"] == ["LICENSE"]
    assert any(r.startswith("setuptools>=77") for r in project["build-system"]["requires"])
    assert (ROOT / "LICENSE").read_text().startswith("MIT License\n")
    cff = (ROOT / "CITATION.cff").read_text()
    for key in ("cff-version: 1.2.0", "message:", "title:", "authors:", "license: MIT"):
        assert key in cff
    assert re.search(r'^version: "([^"]+)"$', cff, re.M).group(1) == stability.__version__
    readme = (ROOT / "README.md").read_text()
    assert "## How to cite" in readme and "CITATION.cff" in readme and "\nimport stability\n" in readme
    assert "How to cite" in (ROOT / "docs" / "index.rst").read_text()


# ------------------------------------------------------------------ 6 finding the names
def _listing(argv, capsys, main=map_main):
    code, out, err = _cli(main, argv + ["--list-parameters"], capsys)
    assert code == 0, err
    rows = {}
    for line in out.splitlines():
        parts = re.split(r"\s{2,}", line.strip())
        if line.startswith("  ") and len(parts) >= 4 and parts[0] != "name":
            rows[parts[0]] = parts
    return out, rows


def _listed_keys(model):
    if model.kind in MODEL_KEYS:
        return list(MODEL_KEYS[model.kind]) + list(model.mf.coefficients()) + ["mf_variant", "wear_law"]
    keys = [k for k in model.valid_keys() if not (k.rsplit("_", 1)[-1].isdigit() and k.rsplit("_", 1)[0]
                                                  in model.valid_keys())]
    return [k for k in keys if k not in ("name", "A", "B", "C", "D")]      # K: the file's [vehicle] table


@pytest.mark.parametrize("source", MODEL_PRESETS + ["examples/cab_vehicle.toml", "examples/data/two-belts.toml"])
def test_list_parameters_of_every_kind_and_preset(source, capsys, monkeypatch):
    """Every name the model takes is listed with its value; every range printed is the one the
    validation enforces: a value past its top is refused with the same words."""
    monkeypatch.chdir(ROOT)
    flag = "--params" if source.endswith(".toml") else "--preset"
    model = load_params(source) if flag == "--params" else load_preset(source)
    out, rows = _listing([flag, source], capsys)
    assert f"the {model.kind} model" in out.splitlines()[1]
    for key in _listed_keys(model):
        assert key in rows, (source, key)
    values = model.parameters()
    checked = 0
    for key, parts in rows.items():
        v = values.get(key)
        if isinstance(v, float):
            assert parts[1] == f"{v:.6g}", (key, parts)
        wheelset_rate = key == "uniform_wear" and model.kind == "railway-wheelset"
        spec = TRACK_SPECS.get(key) if key != "uniform_wear" or wheelset_rate else None
        spec = spec or (SPECS.get(key) if key != "uniform_wear" else None)
        if spec is None or spec.rule != "range" or not math.isfinite(spec.hi):
            continue
        if key not in ("r", "radius"):           # the radius rows say which radius they are
            assert spec.allowed in " ".join(parts), (key, parts)
        name = f"{key}_1" if isinstance(v, list) else key      # one track's or one mode's value
        try:
            model.replace(**{name: spec.hi * 1.5})
        except ParameterError as exc:
            assert "outside the allowed range" in str(exc), (name, str(exc))
            assert spec.allowed.split(" and ")[-1] in str(exc), (name, str(exc))
        else:
            pytest.fail(f"{source}: {name} = 1.5 x its listed top {spec.hi:g} was accepted")
        checked += 1
    assert checked >= 4


def test_list_parameters_shows_the_wheelset_and_ignores_the_commands_own_flags(capsys):
    out, rows = _listing(["--preset", "railway-wheelset"], capsys, main=chart_main)   # no --vary needed
    assert rows["kH"][1:3] == ["1.4e+09", "N/m"] and rows["m_r"][1:3] == ["150", "kg"]
    assert rows["mode_f"][1] == "[6, 8, 82, 155]" and rows["mode_f"][2] == "Hz"
    assert "Fn0_2" in out and "mode_f_1" not in rows
    _, rows = _listing(["--preset", "two-rib-tyre", "--set", "rib_split=0.3"], capsys)
    assert rows["rib_split"][1] == "0.3" and rows["wear_law"][2] == "veen | sueoka | combined"
    # a bad set is bad input, as for any command
    assert _cli(map_main, ["--set", "kb=-1", "--list-parameters"], capsys)[0] == 2


@pytest.mark.parametrize("name", ["stability-map", "stability-locus", "stability-chart", "wear-sim",
                                  "wear-study", "stability-report"])
def test_help_points_to_the_names_and_lists_every_law(name, capsys):
    code, out, _ = _cli(_entry(name), ["--help"], capsys)
    text = " ".join(out.split())
    assert code == 0 and "--list-parameters shows the chosen model's names" in text
    assert "wear_law=veen|sueoka|combined" in text and "patch_pressure=uniform|parabolic" in text


# ------------------------------------------------------------------ 7 messages that missed
def test_a_bad_value_in_a_params_file_names_the_file(tmp_path, capsys):
    f = tmp_path / "mine.toml"
    f.write_text('base = "thesis-tyre"\n[parameters]\nkb = "200"\n')
    code, out, err = _cli(map_main, FAST + ["--params", str(f)], capsys)
    assert code == 2 and out == "" and err.count("\n") == 1
    assert f"parameter file '{f}'" in err and "'kb' must be a number" in err and "--set" not in err


def test_a_folder_as_json_is_a_folder(tmp_path, capsys):
    code, _, err = _cli(map_main, FAST + ["--json", str(tmp_path)], capsys)
    assert code == 2 and "is a folder, not a file" in err and "extension" not in err


def test_a_fraction_is_not_an_integer(capsys):
    code, _, err = _cli(map_main, ["--kmax", "15.5"], capsys)
    assert code == 2 and err.strip() == "stability-map: error: argument --kmax: '15.5' is not an integer"
    code, _, err = _cli(map_main, ["--vmin", "ten"], capsys)
    assert code == 2 and "argument --vmin: 'ten' is not a number" in err
    for call in (lambda: stability_map(TYRE, 100.0, 101.0, kmax=15.5),
                 lambda: stability.find_roots(TYRE, 100.0, kmax=15.5)):
        with pytest.raises(ParameterError, match="kmax = 15.5 is not an integer") as info:
            call()
        assert info.value.name == "kmax"
    with pytest.raises(ParameterError, match=r"kmax = 201 is outside the allowed range 1..200"):
        stability_map(TYRE, 100.0, 101.0, kmax=201)


def test_a_misspelt_flag_or_choice_gets_the_nearest(capsys):
    code, _, err = _cli(map_main, ["--vamx", "130"], capsys)
    assert code == 2 and err.strip() == "stability-map: error: unrecognized argument --vamx; did you mean --vmax?"
    code, _, err = _cli(map_main, ["--model", "tyer"], capsys)
    assert code == 2 and "did you mean 'tyre'?" in err
    code, _, err = _cli(map_main, ["--zzz"], capsys)
    assert code == 2 and "unrecognized argument --zzz; see --help" in err


def test_every_one_speed_command_runs_with_the_same_default_speed(tmp_path, capsys, monkeypatch):
    """One rule: stability-locus, wear-sim and wear-study take DETAIL_SPEED when no --speed is given."""
    monkeypatch.chdir(tmp_path)
    code, out, _ = _cli(locus_main, ["--omega-max", "5.5", "--json", "-"], capsys)
    assert code == 0 and json.loads(out)["speed_kmh"] == DETAIL_SPEED
    code, out, _ = _cli(sim_main, ["--duration", "0.5", "--samples-per-rev", "64", "--json", "-"], capsys)
    assert code == 0 and json.loads(out)["speed_kmh"] == DETAIL_SPEED
    from simulate.study import parameter_study
    import inspect
    assert inspect.signature(parameter_study).parameters["speed"].default == DETAIL_SPEED
    for name in ("stability-locus", "wear-sim", "wear-study"):
        _, out, _ = _cli(_entry(name), ["--help"], capsys)
        assert f"(default {DETAIL_SPEED:g})" in out, name
    assert study_main is not None


def test_builders_refuse_an_unknown_keyword_with_a_hint():
    import control
    K = control.ss(np.diag([-10.0, -20.0]), np.eye(2), 1e5 * np.eye(2), 1e5 * np.eye(2))
    from stability.tracks import MultiTrackModel
    with pytest.raises(ParameterError, match=r"unknown parameter 'r' for the multi-track model "
                                             r"\(MultiTrackModel\); did you mean 'radius'\?"):
        MultiTrackModel.from_control(K, Fn0=4000, r=0.3, radius=0.3)
    with pytest.raises(ParameterError, match="did you mean 'patch_length'"):
        MultiTrackModel.from_control(K, radius=0.3, patch_lenght=0.01)
    assert MultiTrackModel.from_control(K, radius=0.3, kappa=1e-16).m == 2
    from stability import VehicleModel
    with pytest.raises(ParameterError, match="did you mean 'r'"):
        VehicleModel.from_control(control.tf([1e5], [1, 10]), Fn0=4000, radius=0.3)
