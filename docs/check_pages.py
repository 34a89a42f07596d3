"""Check the prose of the documentation's pages: what a markup lint cannot see.

sphinx-lint (``.ci/run``) finds markup slips that still build; Sphinx with ``-W -n`` finds
broken references.  A page can pass both and still read wrong.  This finds, in every
``docs/**/*.rst`` page written by hand (not the generated ones) and the gallery's README:

* a passage said twice: the same run of :data:`SHINGLE` words in two paragraphs or list
  items of one page (a paragraph pasted twice, a list repeated in prose);
* a paragraph or list item whose brackets do not balance, outside literals and maths roles
  (a line wrapped inside a formula: ``(Z = diag(expm1(2 pi s))`` then ``- N(s))`` on the next
  line, which reStructuredText turns into a list);
* a page whose last paragraph ends mid-sentence.

The prose is each paragraph and list item with its lines joined; literal blocks, code and
maths directives, comments and headings are left out; a line inside a paragraph that starts
with ``-`` or ``+`` is text, as reStructuredText reads it.  Exit status 1 lists the problems
(file: what: the start of the passage).

Run:  python docs/check_pages.py
"""
from __future__ import annotations

import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
#: Words in a row that, found twice in one page, make a repeated passage.
SHINGLE = 12
#: How a paragraph may end (a sentence, a colon before a list or block, a closing bracket, a
#: literal, a reference).
ENDINGS = (".", ":", "!", "?", ")", "``", "`", "_")

_MARKER = re.compile(r"^(\* -|[-*+]|\d+\.)(\s|$)")
_LITERAL_DIRECTIVE = re.compile(r"^\.\. (code-block|code|math|toctree|image|literalinclude)\b")
_FIELD = re.compile(r"^:[A-Za-z][\w -]*:(\s|$)")
_HEADING_RULE = re.compile(r"^[=\-~^*#]{3,}$")


def prose(text: str) -> list[str]:
    """The paragraphs and list items of a page, each as one line of text.

    Parameters
    ----------
    text : str
        The page (reStructuredText).

    Returns
    -------
    list of str
        Each paragraph or list item, its lines joined by spaces.
    """
    out: list[str] = []
    block: list[str] = []
    literal = None              # the indentation of the directive whose body is skipped
    in_list = False

    def flush():
        if block:
            out.append(" ".join(block))
            block.clear()
    for line in text.splitlines():
        indent = len(line) - len(line.lstrip())
        s = line.strip()
        if literal is not None:
            if s and indent <= literal:
                literal = None
            else:
                continue
        if not s:
            flush()
            continue
        if _LITERAL_DIRECTIVE.match(s) or (s.endswith("::") and not s.startswith("..")):
            if not s.startswith(".."):
                block.append(s[:-1])          # "text::" ends a paragraph, then a literal block
            flush()
            literal = indent
            continue
        if _HEADING_RULE.match(s) or s.startswith(".. ") or _FIELD.match(s):
            flush()
            continue
        if _MARKER.match(s) and (not block or in_list):
            flush()
            in_list = True
            s = _MARKER.sub("", s).strip()
        elif not block:
            in_list = False
        block.append(s)
    flush()
    return out


def repeated(text: str) -> list[str]:
    """The passages of :data:`SHINGLE` words found in two paragraphs of ``text``.

    Parameters
    ----------
    text : str
        The page.

    Returns
    -------
    list of str
        The first repeated run of words of each paragraph that repeats one.
    """
    seen: dict[str, int] = {}
    dups = []
    for i, p in enumerate(prose(text)):
        words = re.findall(r"[a-z0-9]+", p.lower())
        for j in range(len(words) - SHINGLE + 1):
            key = " ".join(words[j:j + SHINGLE])
            if seen.get(key, i) != i:
                dups.append(key)
                break
            seen.setdefault(key, i)
    return dups


def unbalanced(text: str) -> list[str]:
    """The paragraphs of ``text`` whose brackets do not balance (literals and roles left out).

    Parameters
    ----------
    text : str
        The page.

    Returns
    -------
    list of str
        The start of each such paragraph.
    """
    bad = []
    for p in prose(text):
        q = re.sub(r"``.*?``|`[^`]*`", "", p)
        if q.count("(") + q.count("[") != q.count(")") + q.count("]"):   # "(0, 5]" is an interval
            bad.append(p[:70])
    return bad


def ends_mid_sentence(text: str) -> bool:
    """True when the last paragraph of ``text`` does not end as a sentence does.

    Parameters
    ----------
    text : str
        The page.

    Returns
    -------
    bool
    """
    ps = prose(text)
    return bool(ps) and not ps[-1].rstrip().endswith(ENDINGS)


def pages() -> list[pathlib.Path]:
    """The hand-written pages: docs/**/*.rst (not the generated ones nor the autosummary
    templates) and the gallery's README.

    Returns
    -------
    list of Path
    """
    skip = ("_build", "_templates", "api/generated", "gallery", "sg_execution_times")
    found = [p for p in sorted((ROOT / "docs").rglob("*.rst"))
             if not any(part in p.relative_to(ROOT / "docs").as_posix() for part in skip)]
    return found + [ROOT / "examples" / "gallery" / "README.rst"]


def problems(path: pathlib.Path) -> list[str]:
    """Every problem of one page, one line each.

    Parameters
    ----------
    path : Path
        The page.

    Returns
    -------
    list of str
        ``file: what: passage`` lines.
    """
    text = path.read_text(encoding="utf-8")
    name = path.relative_to(ROOT).as_posix()
    out = [f"{name}: said twice: '{d}'" for d in repeated(text)]
    out += [f"{name}: brackets do not balance: '{u}...'" for u in unbalanced(text)]
    if ends_mid_sentence(text):
        out.append(f"{name}: ends mid-sentence: '...{prose(text)[-1][-60:]}'")
    return out


def main() -> int:
    """Check every page; print the problems.

    Returns
    -------
    int
        0 when every page reads right, 1 otherwise.
    """
    found = [line for page in pages() for line in problems(page)]
    print("\n".join(found) if found else f"pages: {len(pages())} checked, no problem")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
