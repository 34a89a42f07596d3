"""PDF report: page count, extracted tables equal the library's numbers, labelled axes, atomic write."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pypdf
import pytest

from reports import build_report, compute_report
from reports import pdf as rpdf
from reports.cli import main
from stability import load_preset

TYRE = load_preset("thesis-tyre")


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    path = tmp_path_factory.mktemp("rep") / "r.pdf"
    data = build_report(TYRE, path, 60, 130, speeds=[100.0, 112.0], study=True, dv=0.5,
                        study_duration=2.0, progress=False)
    return path, data[0]


def _norm(text):
    return [" ".join(line.split()) for line in text.splitlines() if line.strip()]


def test_page_count_and_metadata(report):
    path, data = report
    r = pypdf.PdfReader(path)
    assert len(r.pages) == 2 + 2 + 1 + 1        # title, map, two speeds, cross-check, study
    assert r.metadata["/Title"] == "Polygonal tyre wear: stability report"
    assert "thesis-tyre" in r.metadata["/Subject"] and "/CreationDate" in r.metadata


def test_band_table_text_matches_library(report):
    path, data = report
    text = _norm(pypdf.PdfReader(path).pages[1].extract_text())
    expected = _norm("\n".join(rpdf._bands_lines(data.map)))
    for line in expected:
        assert line in text
    # and the library's numbers are in those lines
    for b in data.map.bands:
        assert any(f"{b.v_from:.6f}" in t and f"{b.max_growth_per_rev:.4e}" in t for t in text)


def test_cross_check_table_text_matches_library(report):
    path, data = report
    pages = pypdf.PdfReader(path).pages
    text = _norm(pages[4].extract_text())
    for line in _norm("\n".join(rpdf._cross_lines(data))):
        assert line in text
    by_speed = {c.speed: c for c in data.cross}
    assert by_speed[100.0].from_roots == [5] and by_speed[100.0].agree
    assert by_speed[112.0].from_roots == [] and by_speed[112.0].winding == 0
    assert all(c.verdict == "agree" for c in data.cross)


def test_study_table_text(report):
    path, data = report
    text = _norm(pypdf.PdfReader(path).pages[5].extract_text())
    for line in _norm("\n".join(rpdf._study_lines(data))):
        assert line in text


def test_every_figure_axis_has_units(report):
    _, data = report
    pages = [rpdf._map_page] + [lambda f, d, v=v: rpdf._speed_page(f, d, v) for v in data.speeds]
    for draw in pages:
        fig = plt.figure(figsize=rpdf.A4)
        draw(fig, data)
        for ax in fig.axes:
            if ax.name == "polar":
                assert "µm" in ax.get_title()
                continue
            if hasattr(ax, "_colorbar"):
                assert "[" in ax.get_ylabel()
                continue
            assert "[" in ax.get_xlabel() and "]" in ax.get_xlabel(), ax.get_title()
            assert "[" in ax.get_ylabel() and "]" in ax.get_ylabel(), ax.get_title()
        plt.close(fig)


def test_written_whole_or_not_at_all(tmp_path, monkeypatch):
    path = tmp_path / "x.pdf"

    def boom(fig, data):
        raise RuntimeError("drawing failed")

    monkeypatch.setattr(rpdf, "_cross_page", boom)
    with pytest.raises(RuntimeError):
        build_report(TYRE, path, 100, 120, speeds=[110.0], dv=2.0, progress=False)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("argv", [["--vmin", "0"], ["--speeds", "-3"], ["--out", "r.txt"],
                                  ["--model", "both", "--preset", "thesis-tyre"],
                                  ["--out", "/nonexistent/r.pdf"], ["--set", "q=1"]])
def test_cli_bad_input(argv, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv + ["--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []
