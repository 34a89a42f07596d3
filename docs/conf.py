"""Sphinx configuration of the polywear documentation.

Build (warnings are errors, every reference resolved):  python -m sphinx -W -n -b html docs docs/_build/html

The API reference is generated from the ``__all__`` of each documented package
(:data:`API_MODULES`): the module pages under ``api/generated/`` are written here, at
every build, and autosummary writes one page per public name.  The gallery is every
``examples/gallery/*.py`` script, executed at build time by sphinx-gallery.
"""
from __future__ import annotations

import importlib
import inspect
import os
import pathlib
import re
import shutil
import sys

from docutils import nodes
from sphinx import addnodes

DOCS = pathlib.Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(ROOT))
os.environ.setdefault("MPLBACKEND", "Agg")

import stability  # noqa: E402

project = "polywear"
author = "the polywear authors"
copyright = "2026, the polywear authors"
version = release = stability.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    "sphinx_gallery.gen_gallery",
]

templates_path = ["_templates"]
exclude_patterns = ["_build", "tools", "gallery/*.ipynb", "gallery/*.py", "gallery/*.zip",
                    "gallery/*.md5", "gallery/*.json"]
root_doc = "index"
default_role = "math"          # `x` in docstrings and pages is inline maths
# every cross-reference must resolve (a warning otherwise, an error with -W): a renamed function,
# a class missing from the API pages, a misspelt page
nitpicky = True

# --- API reference -------------------------------------------------------------------------
#: The packages whose ``__all__`` is the public API, with their page titles.
API_MODULES = {
    "stability": "stability: models, roots, maps, loci",
    "stability.results": "stability.results: every result as a dict, JSON, a table, in a notebook",
    "stability.tir": "stability.tir: MF-Tyre property files",
    "stability.delay": "stability.delay: roots of any delay system",
    "simulate": "simulate: the time-domain simulator",
    "reports": "reports: PDF reports",
}
#: Public names of modules without ``__all__``.
API_NAMES = {"stability.tir": ["TirResult", "TirWarning", "load_tir", "read_tir", "write_tir"]}


def _attribute_doc(package: str, attr: str) -> list[str]:
    """The ``#:`` comment documenting ``package.attr`` in the module that defines it."""
    from sphinx.pycode import ModuleAnalyzer

    obj = getattr(importlib.import_module(package), attr)
    for modname, module in sorted(sys.modules.items()):
        if modname.startswith(package.split(".")[0]) and getattr(module, attr, None) is obj:
            docs = ModuleAnalyzer.for_module(modname).find_attr_docs()
            if ("", attr) in docs:
                return list(docs["", attr]) + [""]
    raise RuntimeError(f"{package}.{attr}: a public constant needs a #: comment where it is defined")


def write_api_pages() -> None:
    """Write one page per module of :data:`API_MODULES`, listing its ``__all__``."""
    out = DOCS / "api" / "generated"
    if out.exists():
        shutil.rmtree(out)           # stubs of names that left __all__ must not linger
    out.mkdir(parents=True)
    top = importlib.import_module("stability")
    for name, title in API_MODULES.items():
        module = importlib.import_module(name)
        lines = [title, "=" * len(title), "", f".. automodule:: {name}", "   :no-members:", "",
                 f".. currentmodule:: {name}", "", ".. autosummary::", "   :toctree: .", ""]
        names = sorted(getattr(module, "__all__", None) or API_NAMES[name])
        # a name the top-level package documents already is referred to, not described twice
        shared = [n for n in names if name != "stability" and n in getattr(top, "__all__", ())
                  and getattr(top, n, None) is getattr(module, n)]
        names = [n for n in names if n not in shared]
        data = [n for n in names
                if not (callable(getattr(module, n)) or inspect.ismodule(getattr(module, n)))]
        lines += [f"   {public}" for public in names if public not in data]
        if shared:
            role = lambda n: "class" if inspect.isclass(getattr(module, n)) else "func"
            lines += ["", "Also from this module (described with the package): "
                      + ", ".join(f":{role(n)}:`stability.{n}`" for n in shared) + "."]
        if data:
            lines += ["", "Constants", "---------", ""]
            for public in data:
                lines += [f".. py:data:: {public}", ""] + [f"   {d}" for d in _attribute_doc(name, public)]
        text = "\n".join(lines) + "\n"
        page = out / f"{name}.rst"
        if not page.exists() or page.read_text() != text:
            page.write_text(text)


write_api_pages()
autosummary_generate = True
autosummary_imported_members = True
autodoc_typehints = "none"          # the numpydoc sections state the types and units
autodoc_member_order = "bysource"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

# --- theme -----------------------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"polywear {release}"
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
}
html_static_path: list[str] = []
html_show_sourcelink = False

# --- gallery ---------------------------------------------------------------------------------
sphinx_gallery_conf = {
    "examples_dirs": str(ROOT / "examples" / "gallery"),
    "gallery_dirs": "gallery",
    "filename_pattern": r".*\.py$",          # every script is executed
    "ignore_pattern": r"(^|/)_",              # helpers named _*.py are not examples
    "within_subsection_order": "FileNameSortKey",
    "download_all_examples": True,
    "remove_config_comments": True,
    "matplotlib_animations": False,
    "image_scrapers": ("matplotlib",),
    "capture_repr": (),
    "show_memory": False,
    "abort_on_example_error": True,
}


# --- the theory role -------------------------------------------------------------------------
def escape_bars(app, what, name, obj, options, lines):
    """Escape ``|`` in docstrings, where ``|x|`` means a modulus, not a substitution.

    Backtick spans (literals, maths), literal blocks after ``::`` and doctest lines are
    left alone.
    """
    literal_indent = None
    for i, line in enumerate(lines):
        stripped = line.lstrip()
        indent = len(line) - len(stripped)
        if literal_indent is not None:
            if stripped and indent <= literal_indent:
                literal_indent = None
            else:
                continue
        if stripped.startswith((">>>", "...")):
            continue
        parts = re.split(r"(``.*?``|`[^`]*`)", line)
        lines[i] = "".join(p if j % 2 else re.sub(r"(?<!\\)\|", r"\\|", p) for j, p in enumerate(parts))
        if line.rstrip().endswith("::"):
            literal_indent = indent


def theory_role(name, rawtext, text, lineno, inliner, options=None, content=()):
    """``:theory:`patch``` or ``:theory:`wear-loop, outputs```: links to theory pages.

    Rendered "theory: patch" or "theory: wear loop, outputs", each name a link to
    ``/theory/<name>``; a missing page is a warning (an error with ``-W``).
    """
    env = inliner.document.settings.env
    out: list[nodes.Node] = [nodes.Text("theory: ")]
    for i, page in enumerate(p.strip() for p in text.split(",")):
        if i:
            out.append(nodes.Text(", "))
        label = page.replace("-", " ") if page != "index" else "overview"
        ref = addnodes.pending_xref(rawtext, nodes.inline(label, label, classes=["xref", "std", "std-doc"]),
                                    refdomain="std", reftype="doc", reftarget=f"/theory/{page}",
                                    refexplicit=True, refwarn=True)
        ref["refdoc"] = env.docname
        out.append(ref)
    return out, []


#: The packages whose internal names a docstring may cite without an API page of their own.
OWN_PACKAGES = ("stability", "simulate", "reports")


def _exists(name: str) -> bool:
    """True when ``name`` (dotted, absolute) is a module or an attribute in :data:`OWN_PACKAGES`."""
    if name.split(".")[0] not in OWN_PACKAGES:
        return False
    parts = name.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:cut]))
        except ImportError:
            continue
        try:
            for attr in parts[cut:]:
                obj = getattr(obj, attr)
        except AttributeError:
            return False
        return True
    return False


def internal_reference(app, env, node, contnode):
    """A reference to an existing internal name (a module or function of the package that has no
    API page): shown as code, without a link and without a warning.

    Nitpicky mode (``nitpicky = True``) warns about every other reference that does not resolve:
    a renamed, removed or misspelt name is an error with ``-W``.
    """
    if node.get("refdomain") != "py":
        return None
    target = node["reftarget"].lstrip("~.")
    module, klass = node.get("py:module") or "", node.get("py:class") or ""
    candidates = [target]
    if module:
        candidates += [f"{module}.{target}", f"{module.rsplit('.', 1)[0]}.{target}"]
        if klass:
            candidates.append(f"{module}.{klass}.{target}")
    if any(_exists(c) for c in candidates):
        return contnode
    # a name relative to the module that defines the documented object (its page may be another's)
    for modname in [m for m in list(sys.modules) if m.split(".")[0] in OWN_PACKAGES]:
        if _exists(f"{modname}.{target}"):
            return contnode
    return None


def setup(app):
    app.add_role("theory", theory_role)
    app.connect("autodoc-process-docstring", escape_bars)
    app.connect("missing-reference", internal_reference)
