"""Spec files (YAML or JSON) for the command line.

A switched-system spec (``python -m coop switched SPEC``)::

    h: 0.1                 # optional; when present the A matrices are continuous-time
    H: [[-1], [1], [1]]    # shared input matrix, or give H inside each subsystem
    subsystems:
      - {A: [[...]], C: [[...]]}
      - {A: [[...]], C: [[...]], H: [[...]]}

A network spec (``python -m coop design SPEC``), continuous-time matrices::

    h: 0.2
    plants:
      - {name: pendulum 1, A: [[...]], B: [[...]], C: [[...]], D: [[...]], H: [[...]]}
      - ...

A plant may also say ``discrete: true`` (its ``A, B`` are already sampled at ``h`` and ``C, D``
weigh ``z[n]`` directly), and carry ``vertices: [{A: ..., B: ...}, ...]``, the corners of a
polytope of ``(A, B)`` sharing ``C, D, H`` (used by ``--robust``; beyond the thesis).

Every error names the field, e.g. ``subsystems[1].C: missing``.
"""
from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Any

from coop.cooperative.model import Network, network, plant
from coop.errors import InputError
from coop.switched.system import SwitchedSystem, switched_system

__all__ = ["load", "switched", "network_spec", "gains"]


def load(path: str | Path, field: str = "SPEC") -> dict:
    """Read a YAML or JSON spec file into a dict; errors name ``field`` (the file's role)."""
    path = Path(path)
    if not path.is_file():
        raise InputError(field, "an existing YAML or JSON file", str(path))
    try:
        text = path.read_bytes().decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(field, "a UTF-8 text file (YAML or JSON)",
                         f"undecodable bytes at offset {exc.start}") from None
    except OSError as exc:
        raise InputError(field, "a readable file", exc.strerror or type(exc).__name__) from None
    if "\x00" in text:
        raise InputError(field, "a text file (YAML or JSON)", "a binary file (NUL bytes)")
    try:
        if path.suffix.lower() == ".json":
            data = json.loads(text)
        else:
            import yaml
            data = yaml.safe_load(text)
    except Exception as exc:  # yaml.YAMLError, json.JSONDecodeError
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise InputError(field, "valid YAML or JSON", f"a parse error: {first}") from None
    if not isinstance(data, dict):
        raise InputError(field, "a mapping with the spec's keys", type(data).__name__)
    return data


def _require(mapping: dict, key: str, where: str) -> Any:
    if not isinstance(mapping, dict):
        raise InputError(where, "a mapping", type(mapping).__name__)
    if key not in mapping:
        raise InputError(f"{where}.{key}" if where else key, "a value", "missing")
    return mapping[key]


def switched(data: dict) -> SwitchedSystem:
    """Build the :class:`SwitchedSystem` described by a switched-system spec."""
    subs = _require(data, "subsystems", "")
    if not isinstance(subs, list) or not subs:
        raise InputError("subsystems", "a non-empty list of {A, C} entries")
    A = [_require(s, "A", f"subsystems[{i}]") for i, s in enumerate(subs)]
    C = [_require(s, "C", f"subsystems[{i}]") for i, s in enumerate(subs)]
    per = [isinstance(s, dict) and "H" in s for s in subs]
    if any(per):
        if not all(per):
            missing = per.index(False)
            raise InputError(f"subsystems[{missing}].H", "a value when any subsystem has its own H",
                             "missing")
        return switched_system(A, C, [s["H"] for s in subs], h=data.get("h"), per_subsystem_H=True)
    if "H" not in data:
        raise InputError("H", "a shared H or one H per subsystem", "missing")
    return switched_system(A, C, data["H"], h=data.get("h"), per_subsystem_H=False)


def network_spec(data: dict) -> Network:
    """Build the :class:`Network` described by a network spec; each plant must be stabilisable
    (:func:`coop.network` checks it)."""
    h = _require(data, "h", "")
    items = _require(data, "plants", "")
    if not isinstance(items, list) or not items:
        raise InputError("plants", "a non-empty list of {name, A, B, C, D, H} entries")
    plants = []
    for i, item in enumerate(items):
        where = f"plants[{i}]"
        mats = {k: _require(item, k, where) for k in ("A", "B", "C", "D", "H")}
        discrete = item.get("discrete", False)
        if not isinstance(discrete, bool):
            raise InputError(f"{where}.discrete", "true or false", repr(discrete))
        p = plant(mats["A"], mats["B"], mats["C"], mats["D"], mats["H"], name=where,
                  discrete=discrete, vertices=item.get("vertices", []))
        name = str(item.get("name", f"plant {i + 1}"))
        plants.append(dataclasses.replace(p, name=name))
    return network(plants, h)   # checks that each plant is stabilisable, naming it


def gains(data: dict, net: Network) -> list:
    """``[(L_i, K_i), ...]`` from a gains file with the design output's ``plants`` layout."""
    items = _require(data, "plants", "")
    if not isinstance(items, list) or len(items) != net.N:
        raise InputError("plants", f"one entry with L (and optionally K) per plant ({net.N})")
    out = []
    for i, item in enumerate(items):
        L = _require(item, "L", f"plants[{i}]")
        K = item.get("K") if isinstance(item, dict) else None
        out.append((L, K))
    return out
