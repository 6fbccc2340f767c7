"""Every name of the public API (``coop.__all__``) has a numpydoc docstring with an Examples
section that runs (the doctests run in ``make test``); every public function also documents
its Parameters and Returns (issue 24).

Evidence: a property of the committed sources.
"""

import inspect

import pytest

import coop


@pytest.mark.parametrize("name", sorted(coop.__all__))
def test_public_name_has_numpydoc_with_an_example(name):
    obj = getattr(coop, name)
    doc = inspect.getdoc(obj) or ""
    assert "Examples\n--------" in doc and ">>> " in doc, f"coop.{name}: no runnable Examples"
    if inspect.isfunction(obj):
        for section in ("Parameters", "Returns"):
            assert f"{section}\n{'-' * len(section)}" in doc, f"coop.{name}: no {section}"


def _chapter_package_names():
    """Every function and class that a module of ``coop`` lists in ``__all__`` and defines."""
    import importlib
    import pkgutil

    out = []
    for info in pkgutil.walk_packages(coop.__path__, "coop."):
        if info.name.startswith("coop.cli") or info.name == "coop.__main__":
            continue
        module = importlib.import_module(info.name)
        for name in getattr(module, "__all__", []):
            obj = getattr(module, name, None)
            if (inspect.isfunction(obj) or inspect.isclass(obj)) and obj.__module__ == info.name:
                out.append(f"{info.name}.{name}")
    return sorted(out)


@pytest.mark.parametrize("qualname", _chapter_package_names())
def test_every_module_name_has_an_example(qualname):
    """Issue 24: each chapter package's public functions too. A function's example runs (it is
    a doctest); a result class may instead point to the function whose example builds it."""
    import importlib

    module, _, name = qualname.rpartition(".")
    obj = getattr(importlib.import_module(module), name)
    doc = inspect.getdoc(obj) or ""
    assert "Examples\n--------" in doc, f"{qualname}: no Examples section"
    examples = doc.split("Examples\n--------", 1)[1]
    if inspect.isfunction(obj):
        assert ">>> " in examples, f"{qualname}: the example does not run"
    else:
        assert ">>> " in examples or "See :func:" in examples, f"{qualname}: no example"


def test_every_module_is_on_the_reference_page():
    """A module missing from ``book/reference.md`` leaves the book's links to it unresolved,
    which fails ``make book`` (found only by CI once, for ``coop.sdp.memory``): every module of
    ``coop`` (not the packages' ``__init__``, not private ones) has an ``automodule`` there."""
    import re
    from pathlib import Path

    root = Path(coop.__file__).resolve().parent
    page = (root.parent / "book" / "reference.md").read_text()
    documented = set(re.findall(r"automodule:: (\S+)", page))
    modules = {
        ".".join(("coop",) + p.relative_to(root).with_suffix("").parts)
        for p in root.rglob("*.py")
        if not any(part.startswith("_") for part in p.relative_to(root).parts)
    }
    assert sorted(modules - documented) == []
