"""Every ledger row in the notebooks has a literal kind and a literal expectation.

An expectation computed from the result (``expect="matches" if rel <= tol else "differs"``)
could never fail, so it is refused here: ``expect`` must be a string literal, or a subscript of a
name that the notebook binds to a literal dict (written before the run, like ``SEQUENCE_EXPECT``).
"""

import ast
import json
from pathlib import Path

import pytest

NOTEBOOKS = sorted((Path(__file__).resolve().parents[2] / "notebooks").glob("*.ipynb"))


def _code(path):
    nb = json.loads(path.read_text())
    return "\n".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code")


def _literal_names(tree):
    names = set()
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.Assign)
            and len(node.targets) == 1
            and isinstance(node.targets[0], ast.Name)
        ):
            try:
                ast.literal_eval(node.value)
            except ValueError:
                continue
            names.add(node.targets[0].id)
    return names


def _check_calls(tree):
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Attribute)
            and node.func.attr == "check"
        ):
            yield node


def _is_literal_expectation(value, literal_names):
    if isinstance(value, ast.Constant) and value.value in ("matches", "differs", "undetermined"):
        return True
    return (
        isinstance(value, ast.Subscript)
        and isinstance(value.value, ast.Name)
        and value.value.id in literal_names
    )


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_expectations_and_kinds_are_literals(path):
    tree = ast.parse(_code(path))
    literal_names = _literal_names(tree)
    for call in _check_calls(tree):
        kw = {k.arg: k.value for k in call.keywords}
        line = f"{path.name}, line {call.lineno} of its code"
        assert "kind" in kw and isinstance(kw["kind"], ast.Constant), (
            f"{line}: kind= must be a literal"
        )
        if "expect" in kw:
            assert _is_literal_expectation(kw["expect"], literal_names), (
                f"{line}: expect= is computed ({ast.unparse(kw['expect'])}); write it as a literal"
            )


def test_rule_rejects_a_computed_expectation():
    # The rule itself must be able to fail.
    bad = ast.parse(
        'ledger.check("a", "b", 1, 1, kind="identity", expect="matches" if ok else "differs")'
    )
    good = ast.parse(
        'E = {2: "matches"}\nledger.check("a", "b", 1, 1, kind="identity", expect=E[2])'
    )
    (call,) = _check_calls(bad)
    assert not _is_literal_expectation(call.keywords[-1].value, _literal_names(bad))
    (call,) = _check_calls(good)
    assert _is_literal_expectation(call.keywords[-1].value, _literal_names(good))
