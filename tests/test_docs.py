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
