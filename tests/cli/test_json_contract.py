"""Every CLI ``--json`` key that users' scripts read is still there (add keys freely; never drop
one).

The contract, ``tests/cli/json_contract.json``, lists each command's argv and the key paths of its
output (``a.b`` for nesting, ``a[].b`` for the first element of a list of objects). It was
recorded from the CLI before the library was reshaped, so it is a source outside the code.
"""

import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
CONTRACT = json.loads((Path(__file__).resolve().parent / "json_contract.json").read_text())


def key_paths(obj, prefix=""):
    out = set()
    if isinstance(obj, dict):
        for k, v in obj.items():
            path = f"{prefix}.{k}" if prefix else k
            out.add(path)
            out |= key_paths(v, path)
    elif isinstance(obj, list) and obj and isinstance(obj[0], dict):
        out |= key_paths(obj[0], prefix + "[]")
    return out


def test_key_paths_can_fail():
    assert key_paths({"a": [{"b": 1}], "c": {"d": 2}}) == {"a", "a[].b", "c", "c.d"}
    assert "a.x" not in key_paths({"a": {"y": 1}})


@pytest.mark.parametrize(
    "name",
    [
        pytest.param(n, marks=pytest.mark.slow) if n.startswith("identify-suspension") else n
        for n in sorted(CONTRACT)
    ],
)
def test_json_keys_survive(name, coop_command):
    c = CONTRACT[name]
    res = coop_command(c["argv"])
    assert res.returncode == 0, res.stderr
    missing = sorted(set(c["keys"]) - key_paths(json.loads(res.stdout)))
    assert not missing, f"{name}: --json keys gone: {missing}"
