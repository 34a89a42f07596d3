"""Every number the README and the guide quote is what the package computes for that command.

Issue 29 item 1: the pages quoted growth in words that disagreed with the tables ("0.0123-fold",
"e-foldings").  Each test computes the quoted case here and looks for the package's own
formatting of the result (the table's strings) in the page, so a changed number or a changed
measure fails the test.
"""
from __future__ import annotations

import importlib.util
import warnings
from pathlib import Path

import pytest

from stability import load_preset, stability_map
from stability.calibration import amplitude_text

ROOT = Path(__file__).resolve().parents[1]


def _flat(path: str) -> str:
    """A page with its line breaks and runs of spaces made single spaces."""
    return " ".join((ROOT / path).read_text(encoding="utf-8").split())


def _rows(smap) -> dict[int, str]:
    """Band rows of the map's table, keyed by spot number (one band per k here)."""
    lines = smap.bands_table().splitlines()
    return {int(x.split()[0]): x for x in lines if x.strip() and x.split()[0].isdigit()}


def _quiet_map(model, vmin, vmax):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")            # the wear-rate warning of the thesis' kappa
        return stability_map(model, vmin, vmax)


def test_the_map_output_on_the_readme_is_the_commands_output(tmp_path, capsys, monkeypatch):
    from stability.cli.map import main
    monkeypatch.chdir(tmp_path)
    assert main(["--vmin", "10", "--vmax", "130"]) == 0
    out = capsys.readouterr().out.splitlines()
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    start = readme.index("```\nparameters: default preset 'thesis-tyre'") + 4
    block = readme[start:readme.index("```", start)].splitlines()
    quoted = [x for x in block if x.strip() and x.strip() != "..."]
    assert len(quoted) >= 7 and [x for x in quoted if x not in out] == []
    # the user guide's first page shows the same rows
    guide = (ROOT / "docs" / "guide" / "index.rst").read_text(encoding="utf-8")
    rows = [x.strip() for x in guide.split("x/1000 km    doubles in  root", 1)[1].split("...", 1)[0].splitlines()
            if x.strip()]
    stripped = [x.strip() for x in out]
    assert len(rows) == 2 and all(r in stripped for r in rows)


def test_the_calibrated_tread_sentence():
    """README: the 5-spot band at 0.16 mm per 1000 km, and the 15-spot band with a 0.12 m patch."""
    tyre = load_preset("thesis-tyre").replace(wear_law="sueoka", uniform_wear=0.16)
    five = _rows(_quiet_map(tyre, 10, 130))[5].split()
    fifteen = _rows(_quiet_map(tyre.replace(patch_length=0.12), 10, 130))[15].split()
    readme = _flat("README.md")
    assert f"grow by a factor x{five[5]} per 1000 km" in readme                 # x1.0123
    assert f"double in {five[6]} km" in readme                                  # 5.676e+04 km
    assert f"band, {fifteen[1]}-{fifteen[2]} km/h at {fifteen[3]} per revolution (x{fifteen[5]} per 1000 km)" \
        in readme
    guide = _flat("docs/guide/commands.rst")
    assert f"gives x{five[5]} per 1000 km for the same band" in guide
    assert f"doubling in {five[6]} km" in guide


def test_the_thesis_tyre_sentence_of_the_commands_page():
    rows = _rows(_quiet_map(load_preset("thesis-tyre"), 10, 130))[5].split()
    assert f"spots grow x{rows[5]} and double in {rows[6]} km" in _flat("docs/guide/commands.rst")


def _example(name: str):
    spec = importlib.util.spec_from_file_location(name, ROOT / "examples" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_wheelset_paragraph_quotes_the_examples_numbers():
    """README and guide/tracks.rst: the growth peaks of examples/railway_wheelset.py."""
    ex = _example("railway_wheelset")
    data = ex.wheelset_map()
    r = float(data["model"].radii[0])
    peaks = {name: {round(f): g for f, g in pk} for name, pk in ex.driving_peaks(data).items()}
    from stability.calibration import doubling_km
    p1 = peaks["in phase"][635]
    texts = {f"at 635 Hz, where a polygon grows by a factor x{amplitude_text(p1, r)} per 1000 km",
             f"(it doubles in {doubling_km(p1, r):.4g} km)",
             f"at 624 Hz (x{amplitude_text(peaks['anti phase'][624], r)} per 1000 km)",
             f"peaks at 27 Hz in phase (x{amplitude_text(peaks['in phase'][27], r)} per 1000 km",
             f"32 Hz anti phase (x{amplitude_text(peaks['anti phase'][32], r)} per 1000 km)"}
    for page in ("README.md", "docs/guide/tracks.rst"):
        text = _flat(page)
        assert [t for t in texts if t not in text] == [], page
        assert "e-folding" not in text


@pytest.mark.slow
def test_the_readme_diagonal_simulation_prints_what_the_readme_says(tmp_path, capsys, monkeypatch):
    """README: the two-rib simulation's command and the pattern across the tread it prints."""
    import shlex
    from simulate.cli import sim_main
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    start = readme.index("wear-sim --preset two-rib-tyre")
    line = readme[start:readme.index("```", start)].replace("\\\n", " ").splitlines()[0]
    argv = shlex.split(line)[1:]
    monkeypatch.chdir(tmp_path)
    assert sim_main(argv + ["--out", "d.png"]) == 0
    out = capsys.readouterr().out
    said = _flat("README.md").split("prints the pattern across the tread: `", 1)[1].split("`", 1)[0]
    assert said in " ".join(out.split())
