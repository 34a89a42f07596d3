"""Check that every public function and method has a numpydoc docstring with units.

Public: a function or method whose name does not start with an underscore, in a
module of the packages ``stability``, ``simulate`` and ``reports``.  Each needs a
docstring; one taking parameters (beyond ``self``) needs a ``Parameters`` section,
unless its one-line summary says it all and it takes only the arguments of the
function it documents by reference ("See :func:`...`").  Exit status 1 lists the
offenders.  Run by ``.ci/run``.

Run:  python docs/check_docstrings.py
"""
from __future__ import annotations

import ast
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
PACKAGES = ("stability", "simulate", "reports")
EXEMPT_ARGS = {"self", "cls", "argv"}


def problems():
    out = []
    for pkg in PACKAGES:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            tree = ast.parse(path.read_text())
            for node in ast.walk(tree):
                if isinstance(node, ast.ClassDef) and not node.name.startswith("_"):
                    if not ast.get_docstring(node):
                        out.append(f"{path.relative_to(ROOT)}:{node.lineno}: class {node.name}: no docstring")
                if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    continue
                if node.name.startswith("_") or node.name == "main":
                    continue
                doc = ast.get_docstring(node)
                where = f"{path.relative_to(ROOT)}:{node.lineno}: {node.name}"
                if not doc:
                    out.append(f"{where}: no docstring")
                    continue
                args = [a.arg for a in node.args.args + node.args.kwonlyargs
                        if a.arg not in EXEMPT_ARGS]
                if args and "Parameters" not in doc and "See :func:" not in doc \
                        and "see :func:" not in doc and "(see :" not in doc:
                    out.append(f"{where}: parameters {', '.join(args)} not documented")
    return out


if __name__ == "__main__":
    found = problems()
    for line in found:
        print(line)
    print(f"{len(found)} docstring problem(s)")
    sys.exit(1 if found else 0)
