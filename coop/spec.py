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

For a controller on a rig (``python -m coop export``) a plant may also say what limits its
actuator and what its rig measures (:func:`rig`; beyond the thesis)::

      u_max: 10.0            # |u| <= 10 for every input (or one value per input; null: none)
      measure:               # x_hat = position @ y + velocity @ (filtered derivative of y)
        signals: [x_c, theta]
        position: [[1, 0], [0, 1], [0, 0], [0, 0]]
        velocity: [[0, 0], [0, 0], [1, 0], [0, 1]]

Without ``measure`` the rig measures the whole state; without ``u_max`` the input is unlimited.

Every error names the field, e.g. ``subsystems[1].C: missing``. The reader is strict, because
a typo must not pass silently: an unknown key (``vertice:``), a key given twice, a duplicate plant
name or a ``name`` that is not a string is refused, naming the key and listing the allowed ones.
Numbers in exponent form are numbers in YAML too (``h: 2e-1``; YAML 1.1 would read a string).
Sizes are bounded before anything is built: a file of at most :data:`MAX_SPEC_BYTES`, and at most
:data:`MAX_SPEC_VALUES` values once YAML's aliases are expanded.
"""

from __future__ import annotations

import dataclasses
import contextlib
import json
import math
import os
import re
from pathlib import Path
from typing import Any

from coop.cooperative.model import Network, network, plant
from coop.errors import InputError
from coop.lab.estimator import Measurement
from coop.lab.rig_controller import RigPlant
from coop.sequences import require_serves_all
from coop.switched.system import SwitchedSystem, switched_system

__all__ = [
    "load_network",
    "load_switched",
    "load",
    "load_design",
    "switched",
    "network_spec",
    "rig",
    "gains",
    "design_law",
    "MAX_SPEC_BYTES",
    "MAX_SPEC_VALUES",
    "MAX_DESIGN_BYTES",
    "MAX_DESIGN_VALUES",
]

#: Largest spec file read [bytes].
MAX_SPEC_BYTES = 1 << 20
#: Most values (numbers, strings, list and mapping entries) a spec may hold, aliases expanded.
MAX_SPEC_VALUES = 200_000
#: Largest design file (``design --json``, read by ``export``, ``analyze`` and ``lab``) [bytes]:
#: its coordinator tables grow as N kappa (n + m)^2, so it may be larger than a spec.
MAX_DESIGN_BYTES = 32 << 20
#: Most values a design file may hold.
MAX_DESIGN_VALUES = 4_000_000
#: The keys each part of a spec may have.
_KEYS = {
    "switched": ("h", "H", "subsystems"),
    "subsystem": ("A", "C", "H"),
    "network": ("h", "plants"),
    "plant": ("name", "A", "B", "C", "D", "H", "discrete", "vertices", "u_max", "measure"),
    "vertex": ("A", "B"),
    "measure": ("signals", "position", "velocity"),
}
#: YAML 1.2's floats, which YAML 1.1 (PyYAML) reads as strings when they lack a dot (``2e-1``).
_FLOAT = re.compile(r"^[-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?$")


def _yaml_loader():
    """PyYAML's safe loader, with exponent floats as numbers and duplicate keys refused."""
    import yaml

    class Loader(yaml.SafeLoader):
        pass

    Loader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT, list("-+0123456789."))

    def mapping(loader, node, deep=False):
        seen = {}
        for key_node, _ in node.value:
            key = loader.construct_object(key_node, deep=deep)
            if key in seen:
                raise InputError(
                    f"{key}",
                    "a key given once",
                    f"a second '{key}' at line {key_node.start_mark.line + 1}",
                )
            seen[key] = True
        return yaml.SafeLoader.construct_mapping(loader, node, deep=deep)

    Loader.add_constructor(
        yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG,
        lambda loader, node: mapping(loader, node, deep=True),
    )
    return Loader


def _json_pairs(pairs):
    out = {}
    for key, value in pairs:
        if key in out:
            raise InputError(f"{key}", "a key given once", f"a second '{key}'")
        out[key] = value
    return out


def _count_values(data, field: str, limit: int = MAX_SPEC_VALUES) -> None:
    """Refuse a spec with more than ``limit`` values, aliases expanded (a few
    hundred bytes of nested YAML aliases can stand for billions); stops as soon as it is over."""
    budget = limit
    stack = [data]
    while stack:
        item = stack.pop()
        budget -= 1
        if budget < 0:
            raise InputError(
                field,
                f"at most {limit} values (YAML aliases expanded)",
                "more (a spec this large is not a network of plants)",
            )
        if isinstance(item, dict):
            stack.extend(item.values())
        elif isinstance(item, (list, tuple)):
            stack.extend(item)


def _only(mapping: dict, kind: str, where: str) -> None:
    """Refuse keys that a part of a spec does not have, listing the allowed ones."""
    if not isinstance(mapping, dict):
        raise InputError(where or "SPEC", "a mapping", type(mapping).__name__)
    for key in mapping:
        if key not in _KEYS[kind]:
            name = f"{where}.{key}" if where else str(key)
            raise InputError(name, "one of the keys " + ", ".join(_KEYS[kind]), "an unknown key")


def load(
    path: str | Path,
    field: str = "SPEC",
    *,
    max_bytes: int = MAX_SPEC_BYTES,
    max_values: int = MAX_SPEC_VALUES,
) -> dict:
    """Read a YAML or JSON spec file into a dict; errors name ``field`` (the file's role).
    A design file is read with :data:`MAX_DESIGN_BYTES` and :data:`MAX_DESIGN_VALUES`.

    Raises
    ------
    InputError
        Naming ``field``: a missing, unreadable, oversized, binary or unparsable file, a
        duplicate key, a spec that is not a mapping, or more than ``max_values`` values.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from coop.spec import load
    >>> path = Path(tempfile.mkdtemp()) / "spec.json"
    >>> _ = path.write_text('{"h": 0.2, "plants": []}')
    >>> load(path)
    {'h': 0.2, 'plants': []}
    >>> _ = path.write_text('{"h": 0.1, "h": 0.2}')
    >>> load(path)
    Traceback (most recent call last):
        ...
    coop.errors.InputError: SPEC: h: expected a key given once, got a second 'h'
    """
    if not isinstance(path, (str, os.PathLike)):
        raise InputError(
            field,
            "the path of a YAML or JSON file (a spec already read: coop.spec.network_spec)",
            type(path).__name__,
        )
    path = Path(path)
    if not path.is_file():
        raise InputError(field, "an existing YAML or JSON file", str(path))
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise InputError(field, "a readable file", exc.strerror or type(exc).__name__) from None
    if size > max_bytes:
        raise InputError(field, f"a file of at most {max_bytes} bytes", f"{size} bytes")
    try:
        text = path.read_bytes().decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(
            field, "a UTF-8 text file (YAML or JSON)", f"undecodable bytes at offset {exc.start}"
        ) from None
    except OSError as exc:
        raise InputError(field, "a readable file", exc.strerror or type(exc).__name__) from None
    if "\x00" in text:
        raise InputError(field, "a text file (YAML or JSON)", "a binary file (NUL bytes)")
    try:
        if path.suffix.lower() == ".json":
            data = json.loads(text, object_pairs_hook=_json_pairs)
        else:
            import yaml

            data = yaml.load(text, Loader=_yaml_loader())  # noqa: S506 (a safe loader)
    except InputError as exc:  # a duplicate key
        raise InputError(f"{field}: {exc.field}", exc.expected, exc.got) from None
    except RecursionError:
        raise InputError(
            field, "a spec nested at most a few hundred levels deep", "deeper"
        ) from None
    except Exception as exc:  # yaml.YAMLError, json.JSONDecodeError
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        mark = getattr(exc, "problem_mark", None)  # YAML's: where, and what it found there
        if mark is not None and getattr(exc, "problem", None):
            first = f"{exc.problem} at line {mark.line + 1}, column {mark.column + 1}"
        raise InputError(
            field,
            f"valid JSON ({path.name} is read as JSON, for its name ends in .json)"
            if path.suffix.lower() == ".json"
            else f"valid YAML ({path.name})",
            f"a parse error: {first}",
        ) from None
    if not isinstance(data, dict):
        raise InputError(field, "a mapping with the spec's keys", type(data).__name__)
    _count_values(data, field, max_values)
    return data


def load_design(path: str | Path, field: str = "design") -> dict:
    """A design file (``design --json``, or a gains file in its layout): :func:`load` with
    :data:`MAX_DESIGN_BYTES` and :data:`MAX_DESIGN_VALUES`.

    Examples
    --------
    >>> from coop.spec import load_design
    >>> load_design("no/such/design.json")
    Traceback (most recent call last):
        ...
    coop.errors.InputError: design: expected an existing YAML or JSON file, got no/such/design.json
    """
    return load(path, field, max_bytes=MAX_DESIGN_BYTES, max_values=MAX_DESIGN_VALUES)


def _require(mapping: dict, key: str, where: str) -> Any:
    if not isinstance(mapping, dict):
        raise InputError(where, "a mapping", type(mapping).__name__)
    if key not in mapping:
        raise InputError(f"{where}.{key}" if where else key, "a value", "missing")
    return mapping[key]


def switched(data: dict) -> SwitchedSystem:
    """Build the :class:`SwitchedSystem` described by a switched-system spec.

    Examples
    --------
    >>> from coop.spec import switched
    >>> s = switched({"h": 0.5, "H": [[1.0]], "subsystems": [
    ...     {"A": [[-1.0]], "C": [[1.0]]}, {"A": [[1.0]], "C": [[1.0]]}]})
    >>> s.N
    2
    """
    _only(data, "switched", "")
    subs = _require(data, "subsystems", "")
    if not isinstance(subs, list) or not subs:
        raise InputError("subsystems", "a non-empty list of {A, C} entries")
    for i, sub in enumerate(subs):
        _only(sub, "subsystem", f"subsystems[{i}]")
    A = [_require(s, "A", f"subsystems[{i}]") for i, s in enumerate(subs)]
    C = [_require(s, "C", f"subsystems[{i}]") for i, s in enumerate(subs)]
    per = [isinstance(s, dict) and "H" in s for s in subs]
    if any(per):
        if not all(per):
            missing = per.index(False)
            raise InputError(
                f"subsystems[{missing}].H", "a value when any subsystem has its own H", "missing"
            )
        return switched_system(A, C, [s["H"] for s in subs], h=data.get("h"), per_subsystem_H=True)
    if "H" not in data:
        raise InputError("H", "a shared H or one H per subsystem", "missing")
    return switched_system(A, C, data["H"], h=data.get("h"), per_subsystem_H=False)


def network_spec(data: dict) -> Network:
    """Build the :class:`Network` described by a network spec; each plant must be stabilisable
    (:func:`coop.network` checks it).

    Examples
    --------
    >>> from coop.spec import network_spec
    >>> cart = {"name": "cart", "A": [[0.0]], "B": [[1.0]], "H": [[1.0]],
    ...         "C": [[1.0], [0.0]], "D": [[0.0], [1.0]]}
    >>> net = network_spec({"h": 0.1, "plants": [cart]})
    >>> net.N, net.plants[0].name
    (1, 'cart')
    >>> network_spec({"h": 0.1, "plants": [{**cart, "B": [[0.0]]}]})  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.InputError: ...cart...: expected a stabilisable pair (A, B), ...
    """
    _only(data, "network", "")
    h = _require(data, "h", "")
    items = _require(data, "plants", "")
    if not isinstance(items, list) or not items:
        raise InputError("plants", "a non-empty list of {name, A, B, C, D, H} entries")
    plants, names = [], {}
    for i, item in enumerate(items):
        where = f"plants[{i}]"
        _only(item, "plant", where)
        vertices = item.get("vertices", [])
        if isinstance(vertices, list):
            for j, vertex in enumerate(vertices):
                _only(vertex, "vertex", f"{where}.vertices[{j}]")
        name = item.get("name", f"plant {i + 1}")
        if not isinstance(name, str) or not name.strip():
            raise InputError(f"{where}.name", "a non-empty string", repr(name))
        if name in names:
            raise InputError(
                f"{where}.name",
                "a name no other plant has",
                f"{name!r}, the name of plants[{names[name]}]",
            )
        names[name] = i
        mats = {k: _require(item, k, where) for k in ("A", "B", "C", "D", "H")}
        discrete = item.get("discrete", False)
        if not isinstance(discrete, bool):
            raise InputError(f"{where}.discrete", "true or false", repr(discrete))
        p = plant(
            mats["A"],
            mats["B"],
            mats["C"],
            mats["D"],
            mats["H"],
            name=where,
            discrete=discrete,
            vertices=vertices,
        )
        plants.append(dataclasses.replace(p, name=name))
    return network(plants, h)  # checks that each plant is stabilisable, naming it


def load_network(path: str | Path) -> Network:
    """Read a network spec file (YAML or JSON, the command line's ``SPEC``) and sample it.

    Parameters
    ----------
    path : str or Path
        The spec file: ``h`` and a list of ``plants`` with ``name, A, B, C, D, H`` (teaching
        page of the book; ``data/specs/`` has the thesis's).

    Returns
    -------
    Network
        As :func:`coop.network` builds it.

    Raises
    ------
    InputError
        A missing file, a malformed or oversized spec, or a bad plant, naming the field.

    Examples
    --------
    >>> import coop
    >>> from coop.reproduce.published import data_dir
    >>> net = coop.load_network(data_dir() / "specs" / "chapter4_academic.yaml")
    >>> net.N, net.h
    (2, 0.2)
    """
    return network_spec(load(path))


def load_switched(path: str | Path) -> SwitchedSystem:
    """Read a switched-system spec file (``subsystems`` with ``A, C``, and ``H``) and build it.

    Parameters
    ----------
    path : str or Path
        The spec file (``data/specs/chapter2_example.yaml`` is the thesis's example).

    Returns
    -------
    SwitchedSystem

    Raises
    ------
    InputError
        A missing file or a malformed spec, naming the field.

    Examples
    --------
    >>> import coop
    >>> from coop.reproduce.published import data_dir
    >>> s = coop.load_switched(data_dir() / "specs" / "chapter2_example.yaml")
    >>> s.N, s.n, s.h
    (2, 3, 0.1)
    """
    return switched(load(path))


def rig(data: dict, net: Network) -> tuple:
    """Each plant's :class:`~coop.lab.rig_controller.RigPlant` (its ``u_max`` and ``measure``
    keys) for the network ``network_spec(data)`` built; errors name the plant and the key.

    Examples
    --------
    >>> from coop.spec import network_spec, rig
    >>> cart = {"name": "cart", "A": [[0.0]], "B": [[1.0]], "H": [[1.0]],
    ...         "C": [[1.0], [0.0]], "D": [[0.0], [1.0]]}
    >>> data = {"h": 0.1, "plants": [{**cart, "u_max": 5}]}
    >>> rig(data, network_spec(data))[0].u_max
    (5.0,)
    """
    out = []
    for i, (item, sp) in enumerate(zip(data["plants"], net.plants)):
        where = f"plants[{i}]"
        limits = item.get("u_max")
        if limits is not None:
            values = limits if isinstance(limits, list) else [limits] * sp.m
            if len(values) != sp.m:
                raise InputError(
                    f"{where}.u_max", f"one limit or {sp.m} (one per input)", f"{len(values)}"
                )
            for v in values:
                if v is not None and (
                    isinstance(v, bool)
                    or not isinstance(v, (int, float))
                    or not math.isfinite(v)
                    or v <= 0
                ):
                    raise InputError(
                        f"{where}.u_max", "positive finite limits (or null: none)", repr(v)
                    )
            limits = tuple(None if v is None else float(v) for v in values)
        if "measure" in item:
            m = item["measure"]
            _only(m, "measure", f"{where}.measure")
            measurement = Measurement.build(
                _require(m, "position", f"{where}.measure"),
                _require(m, "velocity", f"{where}.measure"),
                sp.n,
                f"{where}.measure",
                m.get("signals"),
            )
        else:
            measurement = Measurement.full_state(sp.n)
        out.append(RigPlant(measurement, limits))
    return tuple(out)


@contextlib.contextmanager
def _naming(field: str | None):
    """Errors inside named as under ``field`` (the option or file they came from), if given."""
    try:
        yield
    except InputError as exc:
        if field is None:
            raise
        raise InputError(f"{field}: {exc.field}", exc.expected, exc.got) from None


def gains(data: dict, net: Network, field: str | None = None) -> list:
    """``[(L_i, K_i), ...]`` from a gains file with the design output's ``plants`` layout (and,
    if it says, the spec's ``h``); errors named under ``field`` (the option or file), if given.

    Examples
    --------
    >>> from coop.spec import gains, network_spec
    >>> cart = {"name": "cart", "A": [[0.0]], "B": [[1.0]], "H": [[1.0]],
    ...         "C": [[1.0], [0.0]], "D": [[0.0], [1.0]]}
    >>> net = network_spec({"h": 0.1, "plants": [cart]})
    >>> gains({"plants": [{"L": [[-2.0]]}]}, net)
    [([[-2.0]], None)]
    """
    with _naming(field):
        h = data.get("h", net.h)  # gains for another sampling period are other gains
        if not (isinstance(h, (int, float)) and abs(float(h) - net.h) <= 1e-12 * net.h):
            raise InputError("h", f"the spec's sampling period {net.h}", repr(h))
        items = _require(data, "plants", "")
        if not isinstance(items, list) or len(items) != net.N:
            raise InputError("plants", f"one entry with L (and optionally K) per plant ({net.N})")
        return [
            (
                _require(item, "L", f"plants[{i}]"),
                item.get("K") if isinstance(item, dict) else None,
            )
            for i, item in enumerate(items)
        ]


def design_law(data: dict, net: Network, field: str | None = None) -> tuple:
    """``(sequence, gains)`` of a design file (``design --json``) for ``net``: the 0-based
    sequence and one ``(L_i, K_i)`` per plant, the plants' names checked against the spec's;
    errors named under ``field`` (the option or file), if given.

    Examples
    --------
    >>> from coop.spec import design_law, network_spec
    >>> cart = {"name": "cart", "A": [[0.0]], "B": [[1.0]], "H": [[1.0]],
    ...         "C": [[1.0], [0.0]], "D": [[0.0], [1.0]]}
    >>> net = network_spec({"h": 0.1, "plants": [cart]})
    >>> design_law({"sequence": [1, 1], "plants": [{"name": "cart", "L": [[-2.0]]}]}, net)
    ((0, 0), [([[-2.0]], None)])
    >>> design_law({"sequence": [2], "plants": [{"L": [[-2.0]]}]}, net)
    Traceback (most recent call last):
        ...
    coop.errors.InputError: sequence: expected 1-based plant numbers in 1..1, got [2]
    """
    with _naming(field):
        seq = _require(data, "sequence", "")
        if not (
            isinstance(seq, list)
            and seq
            and all(
                isinstance(v, int) and not isinstance(v, bool) and 1 <= v <= net.N for v in seq
            )
        ):
            raise InputError("sequence", f"1-based plant numbers in 1..{net.N}", repr(seq))
        if "kappa" in data and data["kappa"] != len(seq):  # an edited or mismatched file
            raise InputError("kappa", f"the sequence's length, {len(seq)}", repr(data["kappa"]))
        require_serves_all("sequence", tuple(v - 1 for v in seq), net.N)
        items = _require(data, "plants", "")
        if not isinstance(items, list) or len(items) != net.N:
            raise InputError(
                "plants",
                f"one entry per plant of the spec ({net.N})",
                f"{len(items) if isinstance(items, list) else type(items).__name__}",
            )
        for i, (item, sp) in enumerate(zip(items, net.plants)):
            if isinstance(item, dict) and "name" in item and item["name"] != sp.name:
                raise InputError(
                    f"plants[{i}].name",
                    f"{sp.name!r} (the spec's plant {i + 1})",
                    repr(item["name"]),
                )
        return tuple(v - 1 for v in seq), gains(data, net)
