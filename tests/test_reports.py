"""PDF report: the numbers extracted from the PDF (pypdf) against independent computations.

The references are the test's own: band edges and peaks by Brent / bounded search on an
mpmath root of e^(2 pi s) = mu(s), Cwear from an mpmath Magic Formula (eq. 3.22), the
unstable spot numbers from the same independent roots, spots by eq. 5.1 in closed form
(tests/independent.py, written from the theory pages (docs/theory)).  Long tables continue on further pages.
"""
import math
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pypdf
import pytest

from reports import build_report
from reports import pdf as rpdf
from reports.cli import main
from stability import load_preset

import independent as ind

TYRE = load_preset("thesis-tyre")
QCAR = load_preset("thesis-quarter-car")

NUM = r"[-+]?\d+(?:\.\d*)?(?:e[-+]?\d+)?"
# a band row of the table: k, [<] from, [>] to, peak growth/rev, at, x/1000 km, doubles in
BAND_ROW = re.compile(r"^(\d+) (<)? ?(\d+\.\d{6}) (>)? ?(\d+\.\d{6}) (\d\.\d{4}e[-+]\d+) "
                      rf"(\d+\.\d{{3}}) ({NUM}|10\^{NUM}) ({NUM} km|-)(?: chain| off-chain| real)?$")


def _band_rows(lines):
    """The band rows among extracted text lines, as dicts, in order."""
    rows = []
    for line in lines:
        m = BAND_ROW.match(line)
        if m:
            rows.append(dict(k=int(m.group(1)), open_from=bool(m.group(2)), v_from=float(m.group(3)),
                             open_to=bool(m.group(4)), v_to=float(m.group(5)),
                             growth=float(m.group(6)), at=float(m.group(7)), line=line))
    return rows


def _printed_half_unit(text):
    """Half a unit in the last printed digit of a number written as ``text``."""
    mant, _, exp = text.lower().partition("e")
    decimals = len(mant.partition(".")[2])
    return 0.5 * 10.0 ** (-decimals + (int(exp) if exp else 0))


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    path = tmp_path_factory.mktemp("rep") / "r.pdf"
    data = build_report(TYRE, path, 60, 130, speeds=[100.0, 112.0], study=True, dv=0.5,
                        study_duration=2.0, progress=False)
    return path, data[0]


def _norm(text):
    return [" ".join(line.split()) for line in text.splitlines() if line.strip()]


def test_page_count_and_metadata(report):
    path, _ = report
    r = pypdf.PdfReader(path)
    assert len(r.pages) == 2 + 2 + 1 + 1        # title, map, two speeds, cross-check, study
    assert r.metadata["/Title"] == "Polygonal tyre wear: stability report"
    assert "thesis-tyre" in r.metadata["/Subject"] and "/CreationDate" in r.metadata


def test_band_table_numbers_match_independent_solves(report):
    """Every band row of the PDF: edges to the printed 1e-6 km/h and peak growth to its
    4 printed digits, against the test's own mpmath roots."""
    path, data = report
    rows = {r["k"]: r for r in _band_rows(_norm(pypdf.PdfReader(path).pages[1].extract_text()))}
    assert sorted(rows) == list(range(4, 10))
    C = float(ind.cwear(TYRE))
    for k, row in rows.items():
        for which, v, is_open, end in (("from", row["v_from"], row["open_from"], 60.0),
                                       ("to", row["v_to"], row["open_to"], 130.0)):
            if is_open:            # the band runs past the range: unstable at the range end
                assert v == end and ind.re_chain(TYRE, end, k, C=C) > 0, (k, which)
                continue
            ref = ind.band_edge(TYRE, k, v - 0.01, v + 0.01, C=C)
            assert abs(v - ref) <= 5e-7 + 1e-9, (k, which, v, ref)
        re_max, v_max = ind.max_re(TYRE, k, row["v_from"], row["v_to"], C=C)
        assert row["growth"] == pytest.approx(math.expm1(2 * math.pi * re_max), rel=1e-4)
        assert abs(row["at"] - v_max) < 2e-3
    # the thesis tyre's 5-spot band, derived from the theory: 98.515104 .. 111.212591 km/h
    assert (rows[5]["v_from"], rows[5]["v_to"]) == (98.515104, 111.212591)


def test_cwear_printed_in_the_report_is_eq_3_22(report):
    path, _ = report
    pages = pypdf.PdfReader(path).pages
    text = pages[0].extract_text() + "\n" + pages[1].extract_text()
    printed = re.findall(rf"Cwear = ({NUM})", text)
    assert printed
    ref = float(ind.cwear(TYRE))                 # 1.81009e-5 (thesis tyre)
    for p in printed:
        assert abs(float(p) - ref) <= _printed_half_unit(p) * (1 + 1e-9), (p, ref)


def test_cross_check_rows_match_independent_roots(report):
    path, _ = report
    text = _norm(pypdf.PdfReader(path).pages[4].extract_text())
    C = float(ind.cwear(TYRE))
    for V in (100.0, 112.0):
        row = [t for t in text if t.startswith(f"{V:.3f} ")]
        assert len(row) == 1, text
        m = re.match(rf"^{V:.3f} \[([\d, ]*)\] (\d+) \[([\d, ]*)\] (.*)$", row[0])
        assert m, row[0]
        from_roots = [int(x) for x in m.group(1).split(",") if x.strip()]
        winding = int(m.group(2))
        from_sim = [int(x) for x in m.group(3).split(",") if x.strip()]
        unstable = [k for k in range(1, 16) if ind.re_chain(TYRE, V, k, C=C) > 0]
        assert from_roots == unstable == from_sim
        assert winding == 2 * len(unstable)
        assert m.group(4) == "agree"
    # 100 km/h lies inside the 5-spot band, 112 km/h above it: the tyre is stable there
    assert [t for t in text if t.startswith("100.000 [5] 2 [5]")]
    assert [t for t in text if t.startswith("112.000 [] 0 []")]


def test_study_table_spots_follow_eq_5_1(report):
    """The spots column is eq. 5.1 (= 2.8), 7.2*pi*r*fn/V with fn = sqrt((cb + cr)/mb)/(2*pi),
    evaluated here for every printed row; the reference rows print a relative wear of 1."""
    path, data = report
    text = _norm(pypdf.PdfReader(path).pages[5].extract_text())
    base = {"mb": 4.6, "cb": 0.941e6, "cr": 0.299e6, "kb": 147.0, "alpha": -1.0, "gamma": 0.0}
    row = re.compile(rf"^(?:(\w+) )?({NUM}) ({NUM}) ({NUM}) (\d+) (\d+)(?: reference \[.*\])?$")
    # the fastest-growing spot number of the reference: the independent roots' largest Re s_k
    C = float(ind.cwear(TYRE))
    fastest = max(range(1, 16), key=lambda k: ind.re_chain(TYRE, 112.0, k, C=C))
    current, seen = None, {}
    for line in text:
        m = row.match(line)
        if not m:
            continue
        if m.group(1):
            current = m.group(1)
            assert float(m.group(3)) == 1.0            # the reference row
            assert int(m.group(5)) == fastest, line
        value = float(m.group(2))
        p = dict(base)
        if current in ("mb", "cb", "cr"):
            p[current] = value
        fn = math.sqrt((p["cb"] + p["cr"]) / p["mb"]) / (2 * math.pi)
        spots = 7.2 * math.pi * 0.300 * fn / 112.0
        assert float(m.group(4)) == pytest.approx(spots, abs=5e-4 + 1e-9), line
        seen.setdefault(current, []).append(value)
    assert seen["mb"] == pytest.approx([4.6, 0.8 * 4.6, 1.2 * 4.6], rel=1e-4)
    assert seen["kb"] == pytest.approx([147.0, 0.8 * 147.0, 1.2 * 147.0], rel=1e-4)
    assert seen["alpha"] == [-1.0, 0.0, -2.5] and seen["gamma"] == [0.0, -1.0, -2.5]


MARGIN = 0.03     # bottom margin of a printed page, as a fraction of its height (~25 pt)


def _text_baselines(page):
    """y [pt] of every non-blank text drawn on a PDF page (pypdf's text visitor)."""
    ys = []
    page.extract_text(visitor_text=lambda text, cm, tm, font, size:
                      ys.append(cm[5] + tm[5] * cm[3]) if text.strip() else None)
    return ys


@pytest.mark.slow                    # a whole quarter-car report at kmax 30
def test_long_band_table_continues_on_further_pages(tmp_path):
    """The quarter car at kmax 40: 46 band rows do not fit under the chart; every row must
    be printed (on the map page or its continuation) and nothing drawn below the margin."""
    path = tmp_path / "q.pdf"
    # one speed page at 30 km/h: the simulations cover fewer revolutions than at 112 km/h
    (data,) = build_report(QCAR, path, 10, 130, speeds=[30.0], dv=5.0, kmax=40, progress=False)
    bands = data.map.bands
    assert len(bands) == 46
    pages = pypdf.PdfReader(path).pages
    assert len(pages) == 1 + 2 + 1 + 1          # title, map + continuation, speed, cross-check
    first = _band_rows(_norm(pages[1].extract_text()))
    cont = _band_rows(_norm(pages[2].extract_text()))
    assert first and cont
    printed = [(r["k"], r["v_from"], r["v_to"]) for r in first + cont]
    assert printed == [(b.k, round(b.v_from, 6), round(b.v_to, 6)) for b in bands]
    assert "continued" in pages[2].extract_text()
    assert "k from [km/h] to [km/h]" in " ".join(_norm(pages[2].extract_text()))   # header repeated
    # the rows on the continuation page against the test's own mpmath band edges
    C = float(ind.cwear(QCAR))
    for r in cont:
        for v in (r["v_from"], r["v_to"]):
            assert abs(v - ind.band_edge(QCAR, r["k"], v - 0.01, v + 0.01, C=C)) <= 5e-7 + 1e-9
    # nothing below the margin, in the PDF ...
    for i in (1, 2, 4):
        height = float(pages[i].mediabox.height)
        assert min(_text_baselines(pages[i])) >= MARGIN * height, i
    # ... and in every figure the page functions draw, before saving (whole text extents)
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    for draw in (rpdf._map_page, rpdf._cross_page):
        fig = Figure(figsize=rpdf.A4)
        figs = [fig, *draw(fig, data)]
        for f in figs:
            renderer = FigureCanvasAgg(f).get_renderer()
            for t in f.texts:
                bb = t.get_window_extent(renderer)
                assert bb.y0 >= MARGIN * f.bbox.height and bb.x1 <= f.bbox.width, t.get_text()
        assert len(figs) == (2 if draw is rpdf._map_page else 1)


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


@pytest.mark.slow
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


# ------------------------------------------------------------------ several tracks (moved from test_tracks*.py)
@pytest.mark.slow
def test_report_of_the_symmetric_two_rib_tyre(tmp_path):
    """stability-report takes several tracks: tracks on the title page, modes from symmetry."""
    import re
    import pypdf
    from independent import cwear
    out = tmp_path / "ribs.pdf"
    assert main(["--preset", "two-rib-tyre", "--vmin", "60", "--vmax", "130", "--dv", "2", "--kmax", "6",
                 "--out", str(out)]) == 0
    pages = pypdf.PdfReader(out).pages
    title = pages[0].extract_text()
    kap = 2 * float(cwear(load_preset("thesis-tyre"))) / 0.299e6       # each rib: 2*kappa
    # (docs/theory/tracks.rst)
    rows = re.findall(r"^\s*([12])\s+0\.3\s+([0-9.e+-]+)\s", title, re.M)
    assert [r[0] for r in rows] == ["1", "2"]
    for _, k in rows:
        assert abs(float(k) / kap - 1) < 1e-5
    text = "\n".join(p.extract_text() for p in pages)
    modes = re.findall(r"k\s+(\d+) br (\d) at\s+([0-9.]+) km/h: (\w+)\s+track 2: ([0-9.]+) at ([+-][0-9.]+) deg "
                       r"\(([+-][0-9.]+) mm\)", text)
    assert len(modes) >= 6
    for k, _, _, label, ratio, ph, off in modes:
        # symmetric ribs: v = (1, 1) or (1, -1) exactly; the spots of the staggered mode sit
        # half a wavelength, pi*r/k, further on
        assert float(ratio) == 1.0
        if label == "aligned":
            assert abs(float(ph)) < 0.05 and abs(float(off)) < 0.05
        else:
            assert label == "staggered" and abs(abs(float(ph)) - 180) < 0.05
            assert abs(abs(float(off)) - 300 * math.pi / int(k)) < 0.05
    npha = sum("Mode shapes at the band peaks" in p.extract_text() for p in pages)
    assert npha == math.ceil(len(modes) / 20)
    # --study works for the builders (tests/test_tracks_gaps.py); a user-given K has nothing to vary
    f = tmp_path / "two.toml"
    f.write_text('model = "multi-track"\n[vehicle]\nA = [[-10.0, 0.0], [0.0, -20.0]]\n'
                 'B = [[1.0, 0.0], [0.0, 1.0]]\nC = [[1e5, 1e4], [1e4, 1e5]]\nD = [[1e5, 0.0], [0.0, 1e5]]\n'
                 '[tracks]\nradius = [0.46, 0.46]\nkappa = [4.1e-16, 4.1e-16]\n')
    assert main(["--params", str(f), "--study", "--out", str(tmp_path / "x.pdf")]) == 2
    assert not (tmp_path / "x.pdf").exists()


@pytest.mark.slow
def test_report_detail_and_cross_check_pages(tmp_path):
    """--speeds: the roots page, the simulated tread and the cross-check (simulated growth and the
    phase between the ribs against the certified roots: within 1 % and 1 deg)."""
    import pypdf
    from reports.pdf import cross_check
    from stability.roots import find_roots
    from stability.tracks import two_rib_tyre
    model = two_rib_tyre(rib_split=0.3)
    c = cross_check(model, 93.5, kmax=6)
    assert c.agree and c.verdict == "agree" and c.close
    r = find_roots(model, [93.5], 6)
    for k in range(1, 7):       # the roots' side is the certified roots, fastest first
        np.testing.assert_allclose(c.growth_roots[k - 1], np.sort(r.growth_per_rev[0, k])[::-1], rtol=1e-14)
    assert np.max(c.growth_error) < 1e-2 and np.max(c.phase_error) < 1.0
    assert np.all(np.abs(c.growth_roots) > 1e-6)            # what is compared is not rounding
    out = tmp_path / "r.pdf"
    assert main(["--preset", "two-rib-tyre", "--set", "rib_split=0.3", "--vmin", "90", "--vmax", "95",
                 "--dv", "1", "--kmax", "6", "--speeds", "93.5", "--study", "--out", str(out), "--quiet"]) == 0
    pages = [p.extract_text() for p in pypdf.PdfReader(str(out)).pages]
    assert any("Parameter study (two-rib-tyre*)" in t and "rib_split" in t for t in pages)
    assert any("roots at 93.5 km/h" in t for t in pages)                 # the speed page: roots,
    assert any("simulated wear (linear, clipped" in t for t in pages)    # locus and simulation
    cross = [t for t in pages if "Cross-check: unstable spot numbers by three independent methods" in t]
    assert cross and "93.5 km/h (30 s): agree" in cross[0]
    assert not any("two-rib-tyre 'two-rib-tyre" in t for t in pages)
    # unequal radii: the detail pages are refused by name when asked for
    bad = tmp_path / "u.pdf"
    assert main(["--preset", "railway-wheelset", "--set", "dr=0.001", "--vmin", "100", "--vmax",
                 "110", "--dv", "5", "--kmax", "3", "--speeds", "105", "--out", str(bad), "--quiet"]) == 2
    assert not bad.exists()


def test_report_study_of_the_two_rib_tyre(tmp_path):
    """--study: every parameter at 0.8x and 1.2x by the exact bands; where the fastest band of a
    set is in phase (aligned), it is the thesis tyre's with the same change (the one-track map)."""
    from reports.pdf import band_study
    from stability.sweep import stability_map
    from stability.tracks import two_rib_tyre
    model = two_rib_tyre()
    rows = band_study(model, 60.0, 80.0, 2.0, 8)
    assert rows[0]["name"] is None and len(rows) == 1 + 2 * 7 + 2
    tyre = load_preset("thesis-tyre")
    checked = 0
    for r in rows[1:]:
        assert r["converged"] and r["bands"] > 0
        if r["name"] in ("mb", "cb", "kb") and r["mode"] == "aligned":
            ref = stability_map(tyre.replace(**{r["name"]: r["value"]}), 60.0, 80.0, dv=2.0, kmax=8)
            best = max(ref.bands, key=lambda b: b.max_growth_per_rev)
            assert (best.k, best.v_max_growth) == (r["k"], pytest.approx(r["v_peak_kmh"], abs=1e-5))
            assert best.max_growth_per_rev == pytest.approx(r["peak_growth_per_rev"], rel=1e-6)
            checked += 1
    assert checked >= 1


def test_wheelset_report_starts_from_the_models_scale(tmp_path, capsys):
    """Issue 27: the wheelset's report exited 3 (the tyre's 1 mm bump on a wheel loses contact);
    its simulations now start from the wheel's 3.75 um (the initiation flags change it)."""
    out = tmp_path / "w.pdf"
    argv = ["--preset", "railway-wheelset", "--vmin", "100", "--vmax", "120", "--dv", "5", "--kmax", "4",
            "--speeds", "110", "--quiet"]
    assert main(argv + ["--out", str(out)]) == 0
    text = "\n".join(p.extract_text() for p in pypdf.PdfReader(out).pages)
    assert "tyre initiation 1 cm x 3.75 um" in text
    bad = tmp_path / "b.pdf"
    assert main(argv + ["--out", str(bad), "--init-height", "0.001"]) == 3
    assert "lost contact" in capsys.readouterr().err and not bad.exists()


def test_the_default_detail_speed_is_where_the_spots_grow_fastest():
    """Issue 29 item 2: the default report showed 112 km/h, just outside the thesis tyre's
    5-spot band ("no spot number grows"); it now takes the peak of the band growing fastest
    in time (growth per revolution x revolutions per second)."""
    import warnings
    from reports.pdf import PEAK, peak_speed
    from stability import load_preset, stability_map
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        mp = stability_map(load_preset("thesis-tyre"), 10, 130)
    v = peak_speed(mp)
    five = [b for b in mp.bands if b.k == 5][0]
    assert v == round(five.v_max_growth, 3) and five.v_from < v < five.v_to
    # per revolution every band k = 5..15 peaks alike; per second the fastest is the fastest one
    per_s = {b.k: b.max_growth_per_rev * b.v_max_growth for b in mp.bands}
    assert max(per_s, key=per_s.get) == 5
    # no band: the thesis' detail speed
    quiet = stability_map(load_preset("thesis-tyre"), 112.0, 118.0, kmax=5)
    assert not [b for b in quiet.bands if b.max_growth_per_rev > 0] and peak_speed(quiet) == 112.0
    assert PEAK == "peak"
