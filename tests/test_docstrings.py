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
