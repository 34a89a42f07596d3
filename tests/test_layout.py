"""The package's layout: imports run one way, down (docs/guide/architecture.rst).

Read from the source with :mod:`ast`, lazy imports (inside functions) included, so a
cycle hidden behind a function-level import is caught too:

* every module of ``stability``, ``simulate`` and ``reports`` imports only modules of its own
  tier or a lower one (:data:`TIERS`, the one table of the layers);
* no import cycle among the modules;
* no module imports another module's private (``_name``) names;
* every module (not package ``__init__``) declares ``__all__``.
"""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("stability", "simulate", "reports")

#: The layers, bottom up: a module may import from its own tier and the tiers before it.
#: A name matches a module and everything below it; the longest matching name decides.
TIERS = (
    # foundations: no physics, no model (the package's __init__ imports lazily)
    ("stability", "stability.errors", "stability.status", "stability.progress", "stability.units",
     "stability.signals", "stability.polynomials", "stability.docpages", "stability.results",
     "stability.modes", "stability.patch", "stability.output", "stability.certificate"),
    # models and their inputs; the band rule (stability.bands knows no model)
    ("stability.parameters", "stability.magic_formula", "stability.wear", "stability.mechanics",
     "stability.models", "stability.vehicle", "stability.tracks", "stability.frf", "stability.fit",
     "stability.coupling", "stability.rail", "stability.receptance", "stability.tir",
     "stability.presets", "stability.calibration", "stability.inputs", "stability.sanity",
     "stability.plotting", "stability.fitplot", "stability.bands"),
    # the wear loop's characteristic function, bottom up to the one root finder
    ("stability.characteristic",),
    ("stability.rootset",),
    ("stability.certify",),
    ("stability.wearloop",),
    ("stability.budget",),
    ("stability.delay",),                       # the engine for any delay system
    ("stability.tracks_roots",),
    ("stability.unequal_eval", "stability.wearloop.fallback"),
    ("stability.tracks_unequal",),
    ("stability.wearloop.edges",),
    ("stability.roots",),
    # what the wear loop answers: maps, charts, loci, design studies
    ("stability.sweep", "stability.chart", "stability.locus", "stability.winding",
     "stability.sensitivity", "stability.population", "stability.uncertainty",
     "stability.parameter_list", "stability.lawshares"),
    # the commands and the time simulator
    ("stability.cli", "simulate"),
    ("stability.__main__", "reports"),
)


def _modules() -> dict[str, Path]:
    mods = {}
    for pkg in PACKAGES:
        for p in (ROOT / pkg).rglob("*.py"):
            name = ".".join(p.relative_to(ROOT).with_suffix("").parts)
            mods[name.removesuffix(".__init__")] = p
    return mods


MODULES = _modules()


def _tier(module: str) -> int | None:
    best = None
    for i, names in enumerate(TIERS):
        for name in names:
            if (module == name or module.startswith(name + ".")) and (best is None or len(name) > len(best[0])):
                best = (name, i)
    return None if best is None else best[1]


def _target(module: str, node: ast.ImportFrom | ast.Import) -> list[tuple[str, list[str]]]:
    """The package modules an import statement reads, with the names it takes from each."""
    if isinstance(node, ast.Import):
        return [(a.name, []) for a in node.names]
    base = node.module or ""
    if node.level:
        parts = module.split(".")
        if MODULES[module].name != "__init__.py":
            parts = parts[:-1]
        parts = parts[:len(parts) - (node.level - 1)]
        base = ".".join(parts + ([base] if base else []))
    out = []
    for a in node.names:
        sub = f"{base}.{a.name}"
        out.append((sub, []) if sub in MODULES else (base, [a.name]))
    return out


def _type_checking_nodes(tree: ast.AST) -> set[int]:
    ids = set()
    for b in ast.walk(tree):
        if isinstance(b, ast.If) and "TYPE_CHECKING" in ast.unparse(b.test):
            ids.update(id(n) for n in ast.walk(b))
    return ids


def _imports() -> tuple[dict[str, set[str]], list[tuple[str, str, str]]]:
    """Every module's imported package modules (all imports, lazy ones too) and private names."""
    edges: dict[str, set[str]] = {m: set() for m in MODULES}
    private = []
    for m, p in MODULES.items():
        tree = ast.parse(p.read_text(encoding="utf-8"))
        skip = _type_checking_nodes(tree)
        for n in ast.walk(tree):
            if id(n) in skip or not isinstance(n, (ast.Import, ast.ImportFrom)):
                continue
            for target, names in _target(m, n):
                while target not in MODULES and "." in target:
                    target = target.rsplit(".", 1)[0]
                if target not in MODULES or target == m:
                    continue
                edges[m].add(target)
                private += [(m, target, x) for x in names if x.startswith("_") and not x.startswith("__")]
    return edges, private


EDGES, PRIVATE = _imports()


def test_the_layout_reads_the_whole_package():
    # the scan found the modules and the imports (a broken scan would pass everything below)
    assert len(MODULES) > 80
    assert "stability.roots" in EDGES["stability.sweep"]
    assert "stability.characteristic" in EDGES["stability.roots"]


def test_every_module_has_a_tier():
    assert [m for m in MODULES if _tier(m) is None] == []


def test_imports_run_one_way_down():
    up = sorted((a, b) for a in EDGES for b in EDGES[a] if _tier(b) > _tier(a))
    assert up == [], "modules importing from a higher layer: " + ", ".join(f"{a} -> {b}" for a, b in up)


def test_no_import_cycle():
    # depth-first search with colours: a grey module met again closes a cycle
    colour = dict.fromkeys(EDGES, 0)
    cycles = []

    def visit(m, path):
        colour[m] = 1
        for t in sorted(EDGES[m]):
            if colour[t] == 1:
                cycles.append(path[path.index(t):] + [t])
            elif colour[t] == 0:
                visit(t, path + [t])
        colour[m] = 2

    for m in sorted(EDGES):
        if colour[m] == 0:
            visit(m, [m])
    assert cycles == []


def test_no_module_imports_another_modules_private_names():
    assert PRIVATE == []


@pytest.mark.parametrize("module", sorted(m for m, p in MODULES.items() if p.name != "__init__.py"))
def test_every_module_declares_all(module):
    tree = ast.parse(MODULES[module].read_text(encoding="utf-8"))
    declared = [n for n in tree.body if isinstance(n, ast.Assign)
                and any(getattr(t, "id", None) == "__all__" for t in n.targets)]
    assert declared, f"{module} has no __all__"
    names = ast.literal_eval(declared[0].value)
    defined = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    defined |= {t.id for n in tree.body if isinstance(n, (ast.Assign, ast.AnnAssign))
                for t in (n.targets if isinstance(n, ast.Assign) else [n.target]) if isinstance(t, ast.Name)}
    defined |= {(a.asname or a.name).split(".")[0] for n in ast.walk(tree)
                if isinstance(n, (ast.Import, ast.ImportFrom)) for a in n.names}
    assert sorted(set(names) - defined) == [], f"{module}.__all__ names what it does not define"
