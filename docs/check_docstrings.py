"""Check that every public function and method has a numpydoc docstring whose parameters match.

Public: a function or method whose name does not start with an underscore, in a module of
the packages ``stability``, ``simulate`` and ``reports``; functions defined inside other
functions (closures) are exempt.  Each needs a docstring.  The docstring is parsed by
numpydoc (``numpydoc.docscrape.NumpyDocString``), and:

* one taking parameters (beyond ``self``, ``cls``) needs a ``Parameters`` section, unless
  its one-line summary says it all and it takes only the arguments of the function it
  documents by reference ("See :func:`...`");
* every name in a ``Parameters`` (or ``Other Parameters``) section must be an argument of
  the signature, and every argument must be documented there (``*args`` and ``**kwargs``
  may be written with or without their stars);
* a class's ``Parameters`` section must name the arguments of its ``__init__`` (for a
  dataclass: its fields), likewise.

Public classes need a docstring.  Exit status 1 lists the offenders (file:line: name:
what), 2 if numpydoc is not installed.  Run by ``.ci/run``.

Run:  python docs/check_docstrings.py
"""
from __future__ import annotations

import ast
import pathlib
import sys
import warnings

ROOT = pathlib.Path(__file__).resolve().parents[1]
PACKAGES = ("stability", "simulate", "reports")
EXEMPT_ARGS = {"self", "cls", "argv"}
BY_REFERENCE = ("See :func:", "see :func:", "(see :")


def signature_names(node: ast.FunctionDef | ast.AsyncFunctionDef, exempt: bool = True) -> list[str]:
    """Argument names of a function, ``*args``/``**kwargs`` with their stars.

    ``exempt``: leave out ``self``, ``cls`` and ``argv`` (arguments that need no entry).
    """
    a = node.args
    names = [x.arg for x in a.posonlyargs + a.args + a.kwonlyargs]
    if a.vararg:
        names.append("*" + a.vararg.arg)
    if a.kwarg:
        names.append("**" + a.kwarg.arg)
    return [n for n in names if not (exempt and n in EXEMPT_ARGS)]


def dataclass_fields(node: ast.ClassDef) -> list[str] | None:
    """The init fields of a ``@dataclass`` class, or None for another class."""
    def is_dataclass(d):
        target = d.func if isinstance(d, ast.Call) else d
        return (isinstance(target, ast.Name) and target.id == "dataclass") or \
            (isinstance(target, ast.Attribute) and target.attr == "dataclass")
    if not any(is_dataclass(d) for d in node.decorator_list):
        return None
    fields = []
    for stmt in node.body:
        if isinstance(stmt, ast.AnnAssign) and isinstance(stmt.target, ast.Name):
            ann = ast.unparse(stmt.annotation)
            if "ClassVar" in ann:
                continue
            value = stmt.value
            if isinstance(value, ast.Call) and ast.unparse(value.func).endswith("field") and any(
                    k.arg == "init" and isinstance(k.value, ast.Constant) and k.value.value is False
                    for k in value.keywords):
                continue
            fields.append(stmt.target.id)
    return fields


def documented_names(doc: str, where: str, out: list[str]) -> list[str] | None:
    """Names of the Parameters and Other Parameters sections (None: no Parameters section)."""
    from numpydoc.docscrape import NumpyDocString

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            parsed = NumpyDocString(doc)
        except Exception as exc:          # numpydoc raises ValueError or warns on bad sections
            out.append(f"{where}: numpydoc cannot parse the docstring: {exc}".splitlines()[0])
            return None
    params = list(parsed["Parameters"]) + list(parsed["Other Parameters"])
    if not params:
        return None
    names = []
    for p in params:
        for name in p.name.split(","):
            name = name.strip()
            if name:
                names.append(name)
    return names


def compare(documented: list[str], actual: list[str], where: str, out: list[str],
            allowed: list[str] = ()) -> None:
    """Report documented names not in the signature, and arguments not documented.

    ``actual``: the arguments that must be documented; ``allowed``: others that may be.
    """
    bare = {n.lstrip("*"): n for n in list(actual) + list(allowed)}
    seen = set()
    for name in documented:
        key = name.lstrip("*")
        if key not in bare:
            out.append(f"{where}: documents '{name}', which is not an argument "
                       f"(arguments: {', '.join(actual) or 'none'})")
        seen.add(key)
    missing = [n for n in actual if n.lstrip("*") not in seen]
    if missing:
        out.append(f"{where}: arguments {', '.join(missing)} not in the Parameters section")


def check_function(node, where: str, out: list[str]) -> None:
    doc = ast.get_docstring(node)
    if not doc:
        out.append(f"{where}: no docstring")
        return
    args = signature_names(node)
    documented = documented_names(doc, where, out)
    if documented is None:
        if args and not any(ref in doc for ref in BY_REFERENCE):
            out.append(f"{where}: parameters {', '.join(args)} not documented")
        return
    compare(documented, args, where, out, allowed=signature_names(node, exempt=False))


def check_class(node: ast.ClassDef, where: str, out: list[str]) -> None:
    doc = ast.get_docstring(node)
    if not doc:
        out.append(f"{where}: no docstring")
        return
    documented = documented_names(doc, where, out)
    if documented is None:
        return
    init = next((s for s in node.body if isinstance(s, ast.FunctionDef) and s.name == "__init__"), None)
    if init is not None:
        actual = signature_names(init)
    else:
        actual = dataclass_fields(node)
        if actual is None:           # no __init__ of its own: inherited, not checked here
            return
    compare(documented, actual, where, out)


def visit(body, path: pathlib.Path, out: list[str]) -> None:
    """Check the definitions of a module or class body (not inside functions: closures)."""
    rel = path.relative_to(ROOT)
    for node in body:
        if isinstance(node, ast.ClassDef):
            if not node.name.startswith("_"):
                check_class(node, f"{rel}:{node.lineno}: class {node.name}", out)
            visit(node.body, path, out)
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            if not node.name.startswith("_") and node.name != "main":
                check_function(node, f"{rel}:{node.lineno}: {node.name}", out)
        elif isinstance(node, (ast.If, ast.Try, ast.With)):
            visit(getattr(node, "body", []) + getattr(node, "orelse", []), path, out)


def problems() -> list[str]:
    out: list[str] = []
    for pkg in PACKAGES:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            visit(ast.parse(path.read_text()).body, path, out)
    return out


if __name__ == "__main__":
    try:
        import numpydoc.docscrape  # noqa: F401
    except ImportError:
        print("docs/check_docstrings.py needs numpydoc: pip install numpydoc (in the test and docs extras)",
              file=sys.stderr)
        sys.exit(2)
    found = problems()
    for line in found:
        print(line)
    print(f"{len(found)} docstring problem(s)")
    sys.exit(1 if found else 0)
