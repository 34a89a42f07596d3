"""The documentation: no pointer outside the repository, every README picture committed.

The physics is documented in the theory pages of the site (docs/theory/); the code once
cited a specification file that is not in the repository.  docs/tools/retarget_refs.py
rewrites such citations; these tests keep them out and check the pointers that replaced
them.
"""
from __future__ import annotations

import importlib.util
import pathlib
import re
import shutil
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
SPEC = "MODEL" + ".md"          # spelled in two parts so this file does not cite it
SCRIPT = "docs/tools/retarget_refs.py"


def tracked_files() -> list[str]:
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True)
    return [f for f in out.stdout.splitlines() if f]


def retarget_module():
    spec = importlib.util.spec_from_file_location("retarget_refs", ROOT / SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_no_file_cites_the_spec():
    offenders = []
    for name in tracked_files():
        if name == SCRIPT:
            continue
        try:
            text = (ROOT / name).read_text(encoding="utf-8")
        except (UnicodeDecodeError, OSError):
            continue
        for n, line in enumerate(text.splitlines(), start=1):
            if SPEC in line:
                offenders.append(f"{name}:{n}: {line.strip()}")
    assert not offenders, f"run python {SCRIPT}:\n" + "\n".join(offenders)


def test_readme_pictures_exist_and_are_committed():
    readme = (ROOT / "README.md").read_text()
    pictures = re.findall(r"!\[[^\]]*\]\(([^)\s]+)", readme)
    pictures += re.findall(r"<img[^>]+src=\"([^\"]+)\"", readme)
    assert pictures, "the README shows the map picture"
    assert "docs/stability-map.png" in pictures
    tracked = set(tracked_files())
    for pic in pictures:
        assert (ROOT / pic).is_file(), f"README shows {pic}, which does not exist"
        assert pic in tracked, f"README shows {pic}, which is not committed (git ls-files)"


def test_readme_links_into_the_repository_exist():
    readme = (ROOT / "README.md").read_text()
    links = [t for t in re.findall(r"\]\(([^)\s#]+)", readme) if "://" not in t]
    missing = [t for t in links if not (ROOT / t).exists()]
    assert not missing, f"README links to missing files: {missing}"


def test_every_theory_pointer_names_a_page():
    pages = {p.stem for p in (ROOT / "docs" / "theory").glob("*.rst")}
    assert set(retarget_module().SECTIONS.values()) <= pages
    bad = []
    for name in tracked_files():
        if not name.endswith((".py", ".md", ".rst")) or name in (SCRIPT, "tests/test_docs.py"):
            continue
        text = (ROOT / name).read_text(encoding="utf-8")
        for m in re.finditer(r":theory:`([^`]+)`", text):
            bad += [f"{name}: {p}" for p in (q.strip() for q in m.group(1).split(","))
                    if p not in pages and "<" not in p]
        for m in re.finditer(r"docs/theory/([\w-]+)\.rst", text):
            if m.group(1) not in pages:
                bad.append(f"{name}: docs/theory/{m.group(1)}.rst")
    assert not bad, "pointers to theory pages that do not exist:\n" + "\n".join(bad)


def test_retarget_section_lists():
    rt = retarget_module()
    assert rt.pages_of("4-6, 10-12") == ["wear-laws", "tyre-models", "general-loop", "patch"]
    assert rt.pages_of("0 and 7") == ["conventions", "wear-loop"]
    assert rt.pages_of("11") == ["patch"]
    assert rt.pages_of(None) == ["index"]


def test_retarget_rewrites_and_wraps(tmp_path, monkeypatch):
    rt = retarget_module()
    monkeypatch.setattr(rt, "ROOT", tmp_path)
    (tmp_path / "stability").mkdir()
    src = tmp_path / "stability" / "mod.py"
    long_comment = "# " + "x" * 80 + f" ({SPEC} sections 4-6, 10-12)\n"
    text = (f'"""Summary ({SPEC} section 11)."""\n'
            f'B = 1  # a comment ({SPEC}\n'
            f'# section 3)\n' + long_comment)
    new, log = rt.retarget(src, text)
    lines = new.splitlines()
    assert lines[0] == '"""Summary (:theory:`patch`)."""'
    assert lines[1] == "B = 1  # a comment (docs/theory/magic-formula.rst)"
    assert all(len(line) <= rt.LINE_LIMIT for line in lines)
    assert all(line.startswith("# ") for line in lines[2:])
    assert "docs/theory/wear-laws.rst" in new and "docs/theory/patch.rst" in new
    assert SPEC not in new and len(log) == 3


def test_docstring_check_finds_wrong_parameter_names():
    pytest.importorskip("numpydoc")
    import ast

    spec = importlib.util.spec_from_file_location("check_docstrings", ROOT / "docs" / "check_docstrings.py")
    check = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(check)
    source = '''
def good(a, b, *rest, **options):
    """Good.

    Parameters
    ----------
    a, b : float
        Two numbers [m].
    *rest : float
        More [m].
    **options
        Settings.
    """
    def closure(x):
        return x
    return closure


def renamed(speed, kmax=15):
    """A parameter renamed in the signature but not in the docstring.

    Parameters
    ----------
    velocity : float
        Speed [km/h].
    kmax : int
        Highest spot number [-].
    """
'''
    out = []
    for node in ast.parse(source).body:
        check.check_function(node, node.name, out)
    assert out == ["renamed: documents 'velocity', which is not an argument (arguments: speed, kmax)",
                   "renamed: arguments speed not in the Parameters section"]


def test_the_installed_package_holds_every_module_of_the_checkout():
    """A pip-installed (not editable) polywear must carry every module of the checkout: a
    subpackage missing from the wheel broke the installed commands (stability.wearloop)."""
    import importlib.metadata as md
    from pathlib import Path
    root = Path(__file__).resolve().parents[1]
    try:
        files = md.files("polywear") or []
    except md.PackageNotFoundError:
        pytest.skip("polywear is not installed")
    installed = {str(f).replace("\\", "/") for f in files if str(f).endswith(".py")}
    if not any(f.startswith("stability/") for f in installed):
        pytest.skip("an editable install: the checkout itself is imported")
    wanted = {p.relative_to(root).as_posix() for top in ("stability", "simulate", "reports")
              for p in (root / top).rglob("*.py")}
    assert wanted <= installed, sorted(wanted - installed)


# ------------------------------------------------------------------ pages that are right (issue 29)
def _check_pages():
    spec = importlib.util.spec_from_file_location("check_pages", ROOT / "docs" / "check_pages.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_page_check_finds_what_a_markup_lint_cannot():
    """The three defects of issue 29 item 3, as they were: a paragraph pasted twice, a formula
    wrapped so that its second line became a list, a page that ended mid-sentence."""
    cp = _check_pages()
    para = ("An ``--init-profile`` is a CSV of angle [deg], height [m]: exactly two numbers per row "
            "(a header line and # comments allowed), every value finite.")
    assert cp.repeated(f"Title\n=====\n\n{para}\n\nOther words here.\n\n{para}\n")
    assert not cp.repeated(f"Title\n=====\n\n{para}\n\n.. code-block:: text\n\n   {para}\n")
    wrapped = ("``stability-locus`` follows the phase of det Z(s) (Z = diag(expm1(2 pi rho_i s))\n\n"
               "- N(s)) around the unstable region with proven steps.\n")
    assert cp.unbalanced(wrapped)
    assert not cp.unbalanced("n in (0, 5], angles within +-15 deg; :math:`f(s) = (1 + s`.\n")
    assert not cp.unbalanced("a formula wrapped (x\n+ y) inside a paragraph is text.\n")
    assert cp.ends_mid_sentence("Title\n=====\n\nthe folder exists, a file\n")
    assert not cp.ends_mid_sentence("Title\n=====\n\nA sentence.\n\n.. code-block:: bash\n\n   ls\n")


def test_every_page_reads_right():
    cp = _check_pages()
    assert len(cp.pages()) >= 25
    found = [line for page in cp.pages() for line in cp.problems(page)]
    assert not found, "\n".join(found)


def test_the_rst_lint_passes_and_ci_runs_it_with_nitpicky_sphinx():
    pytest.importorskip("sphinxlint")
    out = subprocess.run([sys.executable, "-m", "sphinxlint", "-i", "docs/api/generated", "-i", "docs/_build",
                          "-i", "docs/gallery", "docs", "examples/gallery"], cwd=ROOT, capture_output=True,
                         text=True, timeout=300)
    assert out.returncode == 0, out.stdout + out.stderr
    ci = (ROOT / ".ci" / "run").read_text()
    assert "sphinx-lint -i docs/api/generated" in ci and "python docs/check_pages.py" in ci
    assert re.search(r"python -m sphinx -W --keep-going -n -b html docs", ci)
    assert re.search(r"^nitpicky = True$", (ROOT / "docs" / "conf.py").read_text(), re.M)


def _message_strings():
    """Every string constant of the package's code that is not a docstring, with where it is."""
    import ast
    for top in ("stability", "simulate", "reports"):
        for path in sorted((ROOT / top).rglob("*.py")):
            nodes = list(ast.walk(ast.parse(path.read_text(encoding="utf-8"))))
            docs = {id(n.body[0].value) for n in nodes
                    if isinstance(n, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef))
                    and n.body and isinstance(n.body[0], ast.Expr) and isinstance(n.body[0].value, ast.Constant)}
            for node in nodes:
                if isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in docs:
                    yield f"{path.relative_to(ROOT)}:{node.lineno}", node.value


def test_messages_cite_the_docs_by_title_not_by_path():
    """An installed user has no docs/ folder: warnings, errors, JSON and reports cite a page by
    its title (stability.docpages.theory_page), never docs/theory/x.rst or theory/x."""
    bad = [f"{where}: {text[:80]!r}" for where, text in _message_strings()
           if re.search(r"(docs/)?theory/[\w-]+|docs/guide/|\.rst\b", text)]
    assert not bad, "\n".join(bad)


def test_the_cited_titles_are_the_pages_titles():
    from stability.docpages import THEORY_TITLES, theory_page
    pages = {p.stem: p.read_text(encoding="utf-8").splitlines()[0] for p in (ROOT / "docs" / "theory").glob("*.rst")}
    assert THEORY_TITLES == pages
    assert theory_page("wear-laws") == 'the theory page "The wear laws and their linearisation"'


def _code_block(page: str, language: str) -> str:
    text = (ROOT / "docs" / "guide" / page).read_text(encoding="utf-8")
    body = text.split(f".. code:: {language}\n\n", 1)[1] if f".. code:: {language}" in text else \
        text.split(f".. code-block:: {language}\n\n", 1)[1]
    lines = []
    for line in body.splitlines():
        if line and not line.startswith("   "):
            break
        lines.append(line[3:])
    return "\n".join(lines).strip() + "\n"


def test_the_guides_multi_track_example_has_unstable_bands_and_no_warning(tmp_path, capsys, monkeypatch):
    """docs/guide/tracks.rst's TOML is the shipped examples/data/two-belts.toml; its map has bands
    of both branches where the page says, and nothing on stderr (no warning)."""
    from stability.cli.map import main as map_main
    shipped = ROOT / "examples" / "data" / "two-belts.toml"
    assert _code_block("tracks.rst", "toml") == shipped.read_text(encoding="utf-8")
    page = (ROOT / "docs" / "guide" / "tracks.rst").read_text(encoding="utf-8")
    assert "stability-map --params examples/data/two-belts.toml" in page
    monkeypatch.chdir(tmp_path)
    code = map_main(["--params", str(shipped), "--vmin", "96", "--vmax", "119", "--kmax", "5",
                     "--out", "tb.png", "--json", "tb.json"])
    cap = capsys.readouterr()
    assert code == 0 and cap.err == ""
    import json
    bands = [b for b in json.loads((tmp_path / "tb.json").read_text())["bands"] if b["k"] == 5]
    modes = sorted((b["mode"]["label"].split(":")[0], round(b["v_from"], 2), round(b["v_to"], 2)) for b in bands)
    assert modes == [("aligned", 97.37, 109.26), ("staggered", 106.68, 117.36)]
    assert "aligned``, the 81 Hz mode; k = 5 at 97.37-109.26 km/h" in " ".join(page.split())
    assert "k = 5 at 106.68-117.36 km/h" in " ".join(page.split())


def test_the_tir_guides_file_is_shipped_and_its_command_runs(tmp_path, capsys, monkeypatch):
    """examples/data/tyre.tir is exactly what write_tir makes of the test tyre, and the command of
    docs/guide/tir.rst runs from the repository's root."""
    import shlex
    import warnings
    from stability import load_preset
    from stability.cli.map import main as map_main
    from stability.tir import TirWarning, write_tir
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TirWarning)
        write_tir(load_preset("test-tyre"), tmp_path / "tyre.tir")
    assert (ROOT / "examples" / "data" / "tyre.tir").read_text() == (tmp_path / "tyre.tir").read_text()
    command = _code_block("tir.rst", "bash").strip()
    argv = shlex.split(command)
    assert argv[0] == "stability-map" and "examples/data/tyre.tir" in argv
    monkeypatch.chdir(ROOT)
    code = map_main(argv[1:] + ["--out", str(tmp_path / "t.png"), "--quiet"])
    assert code == 0, capsys.readouterr().err


@pytest.mark.slow
def test_the_library_page_says_where_the_chart_closes():
    """docs/guide/library.rst: the regions of k = 5..15 close at 307.8 N s/m; the 4-spot region
    leaves the chart at 130 km/h, at 306.4 N s/m (the chart of that page's call)."""
    from stability import load_preset
    from stability.design import stability_chart
    ch = stability_chart(load_preset("thesis-tyre"), "kb", (50, 400), 10, 130)
    closes = {c.k: c.closes_at(50, 400)["high"] for c in ch.curves}
    assert closes[4] is None and all(f"{closes[k][0]:.1f}" == "307.8" for k in range(5, 16))
    (k4,) = [c for c in ch.curves if c.k == 4]
    top = max(k4.points, key=lambda p: p[1])
    assert top[1] == pytest.approx(130.0) and f"{top[0]:.1f}" == "306.4"
    page = " ".join((ROOT / "docs" / "guide" / "library.rst").read_text(encoding="utf-8").split())
    assert "the regions of k = 5 to 15 close at a sidewall damping of 307.8 N s/m" in page
    assert "130 km/h (at 306.4 N s/m)" in page


def test_every_flag_of_every_command_is_in_the_guide(monkeypatch):
    from stability.cli import COMMANDS, common
    parsers = {}

    def grab(self, args=None, namespace=None):
        parsers[self.prog] = self
        raise SystemExit(0)
    monkeypatch.setattr(common.OneLineParser, "parse_args", grab)
    for name, (entry, _) in COMMANDS.items():
        module, function = entry.split(":")
        getattr(importlib.import_module(module), function)([])
    assert set(parsers) == set(COMMANDS)
    guide = " ".join(p.read_text(encoding="utf-8") for p in (ROOT / "docs" / "guide").glob("*.rst"))
    missing = [f"{name} {flag}" for name, p in parsers.items() for a in p._actions
               for flag in a.option_strings if flag.startswith("--") and flag not in guide]
    assert not missing, missing
