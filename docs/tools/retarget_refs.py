"""Point every reference to the team's physics spec at a page of the documentation site.

The code and the README cited sections of a specification file that is not part of the
repository ("MODEL.md section 11", "MODEL.md sections 4-6, 10-12", "MODEL.md 7", or the
bare file name).  The theory pages under ``docs/theory/`` now carry that content; this
script rewrites each citation as a pointer to the page that holds the section:

* in the docstrings of the documented packages (``stability``, ``simulate``,
  ``reports``): the role ``:theory:`patch``` or ``:theory:`wear-loop, outputs``` (defined
  in ``docs/conf.py``: links to the pages ``/theory/...``), so the rendered API pages link
  to the theory;
* in Markdown files: a link ``[A finite contact patch](docs/theory/patch.rst)``;
* everywhere else (comments, tests, examples, benchmarks): the plain path
  ``docs/theory/patch.rst``; in a string of code whose line would grow too long, the
  short form ``theory/patch`` (the page's address on the site).

Lines of Python files that grow past the line limit are re-wrapped (comments and
docstrings; a line of code is only reported).  The script is idempotent: run it again
after merging branches that still cite the spec.

Run from the repository root:

    python docs/tools/retarget_refs.py            # rewrite the files, list each change
    python docs/tools/retarget_refs.py --check    # exit 1 if any citation is left
"""
from __future__ import annotations

import argparse
import ast
import io
import pathlib
import re
import subprocess
import sys
import tokenize

ROOT = pathlib.Path(__file__).resolve().parents[2]
SPEC = "MODEL" + ".md"
LINE_LIMIT = 110
#: Packages whose docstrings Sphinx renders (there the ``:theory:`` role works).
RENDERED = ("stability/", "simulate/", "reports/")

#: Section of the spec -> theory page (docs/theory/<page>.rst) that states it.
SECTIONS = {
    0: "conventions",      # names, units, root counts
    1: "index",            # the phenomenon
    2: "delay-equation",   # time normalised by the rotation
    3: "magic-formula",
    4: "wear-laws",        # Veen's local law and its linearisation
    5: "tyre-models",      # the rigid-ring tyre
    6: "tyre-models",      # the quarter car
    7: "wear-loop",        # the multiplier mu, the root chain, the bounds
    8: "outputs",          # chart, encirclement plots, contours, parameter study
    9: "tyre-models",      # the test tyre of chapter 4
    10: "general-loop",    # any vehicle by its K
    11: "patch",           # the contact patch
    12: "wear-laws",       # Sueoka's global law, both laws at once
    13: "tir",             # MF-Tyre property files
    14: "tracks",          # several wear tracks and their modes
}

#: Whole phrases around a bare citation that read better rewritten as a whole.
PHRASES = {
    f"as {SPEC} asks": "as the theory pages ask",
    f"{SPEC}-derived": "derived from the theory",
    f"`{SPEC}` of the project": "the theory pages of the documentation",
}

NUMS = r"\d+(?:\s*(?:-|,|and|&)\s*\d+)*"
REF = re.compile(
    r"`?" + re.escape(SPEC) + r"`?"
    r"(?P<tail>(?P<ws>[ \t]*(?:\n[ \t]*(?:#:?)?[ \t]*)?)"
    r"(?:(?:sections?|§)\s+)?(?P<nums>" + NUMS + r"))?")


def pages_of(nums: str | None) -> list[str]:
    """The theory pages of a list of section numbers such as ``"4-6, 10-12"``."""
    if not nums:
        return ["index"]
    sections: list[int] = []
    for part in re.split(r"\s*(?:,|and|&)\s*", nums.strip()):
        if "-" in part:
            a, b = (int(x) for x in part.split("-"))
            sections += range(a, b + 1)
        else:
            sections.append(int(part))
    pages: list[str] = []
    for sec in sections:
        page = SECTIONS.get(sec)
        if page is None:
            print(f"warning: no theory page for section {sec}; pointing at the theory index",
                  file=sys.stderr)
            page = "index"
        if page not in pages:
            pages.append(page)
    return pages


def title_of(page: str) -> str:
    """The title of ``docs/theory/<page>.rst`` (its first line)."""
    path = ROOT / "docs" / "theory" / f"{page}.rst"
    return path.read_text().splitlines()[0].strip() if path.exists() else page


def render(pages: list[str], kind: str, bare: bool) -> str:
    """The pointer to ``pages`` in a context of ``kind`` (docstring, markdown, plain)."""
    if kind == "docstring":
        if bare:
            return ":doc:`the theory pages </theory/index>`"
        return f":theory:`{', '.join(pages)}`"
    if kind == "markdown":
        if bare:
            return "[the theory pages](docs/theory/index.rst)"
        return ", ".join(f"[{title_of(p)}](docs/theory/{p}.rst)" for p in pages)
    if bare:
        return "the theory pages (docs/theory)"
    return ", ".join(f"docs/theory/{p}.rst" for p in pages)


def python_kinds(text: str):
    """The kind of the text at (line, col) of a Python file, and its comments' columns."""
    docstrings: list[tuple[int, int]] = []
    try:
        tree = ast.parse(text)
    except SyntaxError:
        tree = None
    if tree is not None:
        for node in ast.walk(tree):
            if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
                body = node.body
                if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) \
                        and isinstance(body[0].value.value, str):
                    docstrings.append((body[0].lineno, body[0].end_lineno))
    comments: dict[int, int] = {}
    try:
        for tok in tokenize.generate_tokens(io.StringIO(text).readline):
            if tok.type == tokenize.COMMENT:
                comments[tok.start[0]] = tok.start[1]
    except (tokenize.TokenError, IndentationError, SyntaxError):
        pass

    def kind(line: int, col: int) -> str:
        if any(a <= line <= b for a, b in docstrings):
            return "docstring"
        if line in comments and col >= comments[line]:
            return "comment"
        return "plain"

    return kind, comments


def wrap_line(line: str, kind: str, comment_col: int | None) -> list[str]:
    """Split a comment or docstring line longer than LINE_LIMIT at spaces."""
    out = []
    indent = re.match(r"[ \t]*", line).group(0)
    if kind == "comment":
        marker = "#: " if line[comment_col:].startswith("#:") else "# "
        prefix = indent + marker
        start = comment_col + len(marker)
    else:
        stripped = line.lstrip()
        quote = re.match(r"[rRuUbB]*(\"\"\"|''')", stripped)
        bullet = re.match(r"([*-]|\d+\.) ", stripped[quote.end():] if quote else stripped)
        prefix = indent + (" " * len(bullet.group(0)) if bullet else "")
        start = len(indent) + (quote.end() if quote else 0)
    while len(line) > LINE_LIMIT:
        cut = -1
        for i in range(LINE_LIMIT, start, -1):
            if line[i] == " " and line[:i].count("`") % 2 == 0:
                cut = i
                break
        if cut <= start:
            break
        out.append(line[:cut].rstrip())
        line = prefix + line[cut + 1:].lstrip()
        start = len(prefix)
    out.append(line)
    return out


def retarget(path: pathlib.Path, text: str) -> tuple[str, list[str]]:
    """The file's text with every citation replaced, and a log of the changes."""
    rel = path.relative_to(ROOT).as_posix()
    suffix = path.suffix
    log: list[str] = []
    is_py = suffix == ".py"
    rendered = is_py and rel.startswith(RENDERED)
    for phrase, better in PHRASES.items():
        if phrase in text:
            log += [f"{rel}: {phrase!r} -> {better!r}"] * text.count(phrase)
            text = text.replace(phrase, better)
    if is_py:
        kind_at, _ = python_kinds(text)
    pieces, last = [], 0
    for m in REF.finditer(text):
        line, col = position(text, m.start())
        if suffix in (".md", ".markdown"):
            kind = "markdown"
        elif suffix == ".rst":
            kind = "docstring"
        elif is_py:
            kind = kind_at(line, col)
            if kind == "docstring" and not rendered:
                kind = "plain"
        else:
            kind = "plain"
        nums = m.group("nums")
        a, b = m.start(), m.end()
        new = render(pages_of(nums), kind, nums is None)
        # a citation broken over two lines becomes one pointer on the first line; the
        # re-wrap below breaks the line again where it is too long
        pieces.append(text[last:a])
        pieces.append(new)
        last = b
        log.append(f"{rel}:{line}: {text[m.start():b]!r} -> {new!r}")
    pieces.append(text[last:])
    new_text = "".join(pieces)
    if is_py and log:
        new_text = rewrap(new_text, rel, log)
    return new_text, log


def position(text: str, offset: int) -> tuple[int, int]:
    """(line, column) of an offset, 1-based line."""
    line = text.count("\n", 0, offset) + 1
    return line, offset - (text.rfind("\n", 0, offset) + 1)


def rewrap(text: str, rel: str, log: list[str]) -> str:
    """Re-wrap the comment and docstring lines the replacement made too long."""
    kind_at, comments = python_kinds(text)
    lines = text.split("\n")
    out = []
    for n, line in enumerate(lines, start=1):
        if len(line) <= LINE_LIMIT or ("docs/theory" not in line and ":theory:" not in line
                                       and "/theory/" not in line):
            out.append(line)
            continue
        if n in comments:
            out += wrap_line(line, "comment", comments[n])
        elif kind_at(n, len(line) - 1) == "docstring":
            out += wrap_line(line, "docstring", None)
        else:               # a string in code: the short form theory/<page>
            line = re.sub(r"docs/theory/([\w-]+)\.rst", r"theory/\1", line)
            if len(line) > LINE_LIMIT:
                log.append(f"{rel}:{n}: line of code longer than {LINE_LIMIT}: shorten it by hand")
            out.append(line)
    return "\n".join(out)


def files() -> list[pathlib.Path]:
    """Tracked and untracked (not ignored) files of the repository, except this script."""
    listed = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard"],
                            cwd=ROOT, capture_output=True, text=True, check=True).stdout.split("\n")
    me = pathlib.Path(__file__).resolve()
    out = []
    for name in listed:
        path = ROOT / name
        if name and path.is_file() and path.resolve() != me:
            out.append(path)
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true",
                        help="change nothing; exit 1 if any file still cites the spec")
    args = parser.parse_args(argv)
    left = 0
    for path in files():
        try:
            text = path.read_text(encoding="utf-8")
        except (UnicodeDecodeError, OSError):
            continue
        if SPEC not in text:
            continue
        new_text, log = retarget(path, text)
        left += len(log)
        for entry in log:
            print(entry)
        if not args.check and new_text != text:
            path.write_text(new_text, encoding="utf-8")
    if args.check:
        print(f"{left} citation(s) of the spec left")
        return 1 if left else 0
    print(f"{left} citation(s) rewritten")
    return 0


if __name__ == "__main__":
    sys.exit(main())
