"""The library's import graph runs one way: a module imports only from layers below its own
(issue: "the import graph has no upward arrows"). The layers are the README's "Layout" order:
building blocks at the bottom, the chapter packages above them (``cooperative`` builds on
``switched``), then the examples and spec reader, the reproductions, and the command line.

Every import counts, also one inside a function (a lazy import is still a dependency). Inside one
package (``coop/cooperative/`` ...) modules may import each other.
"""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: Bottom to top. A unit is a top-level module or package of ``coop``.
LAYERS = [
    {"errors", "interrupts"},
    {"validation"},
    {"sdp", "lyapunov", "sampling", "sequences", "plants", "objective"},
    {"h2"},
    {"switched", "identification"},
    {"cooperative", "lab"},
    {"spec", "examples"},
    {"export"},
    {"reproduce"},
    {"exercises", "cli"},
    {"__init__", "__main__"},
]
RANK = {unit: r for r, units in enumerate(LAYERS) for unit in units}


def _unit(path: Path) -> str:
    parts = path.relative_to(ROOT / "coop").with_suffix("").parts
    return parts[0]


def _imported_units(path: Path):
    """``(line, unit)`` of every ``coop`` unit that ``path`` imports."""
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            # "from coop import spec" names the unit in the imported names
            names = (
                [f"coop.{a.name}" for a in node.names] if node.module == "coop" else [node.module]
            )
        else:
            continue
        for name in names:
            parts = name.split(".")
            if parts[0] == "coop":  # a bare "import coop" is the package's top: __init__
                yield node.lineno, parts[1] if len(parts) > 1 else "__init__"


def test_every_unit_of_the_library_has_a_layer():
    units = {_unit(p) for p in (ROOT / "coop").rglob("*.py")}
    assert units == set(RANK), (units - set(RANK), set(RANK) - units)


def test_no_module_imports_from_its_own_layer_or_above():
    upward = []
    for path in sorted((ROOT / "coop").rglob("*.py")):
        unit = _unit(path)
        for line, target in _imported_units(path):
            if target == "__version__" or target == unit:
                continue
            if target not in RANK:  # a public name re-exported by coop/__init__.py
                target = "__init__"
            if RANK[target] >= RANK[unit]:
                upward.append(f"{path.relative_to(ROOT)}:{line} imports coop.{target}")
    assert not upward, upward


def test_every_test_path_cited_in_the_library_and_the_book_exists():
    """A docstring or page that cites a test names one that exists (issue 24 found three that did
    not)."""
    import re

    cited = set()
    for path in (
        list((ROOT / "coop").rglob("*.py"))
        + list((ROOT / "book").glob("*.md"))
        + list((ROOT / "notebooks").glob("*.ipynb"))
        + list((ROOT / "benchmarks").glob("*.py"))
    ):
        cited.update(re.findall(r"tests/[A-Za-z0-9_/]+\.py", path.read_text()))
    missing = sorted(c for c in cited if not (ROOT / c).is_file())
    assert not missing, missing
