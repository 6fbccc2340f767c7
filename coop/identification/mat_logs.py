"""Logs saved by MATLAB: a MAT-file of named signals read as a table of columns.

A rig run from MATLAB or Simulink leaves its signals in the workspace; ``save run.mat time_s
voltage_V cart_position_m pendulum_angle_rad`` (or the same vectors as fields of one struct)
keeps them under their names, which :func:`coop.identification.logs.read_columns` then reads
as it reads a CSV header: ``CartPosition_m`` or ``theta_deg`` alike. MAT-files of versions 4,
6 and 7 are read (``scipy.io.loadmat``); version 7.3 is HDF5, which needs a library coop
does not depend on, and is refused saying how to save it. What cannot be read as named signals
is refused, saying what the file holds: a matrix without names for its rows (QUARC's To File
block, time in its first row), a Simulink structure with time, or a MATLAB object (a table or
a timeseries). scipy's reader is run in a process of its own, for it crashes the process on
some corrupt files; a file it cannot parse is refused in one line all the same.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import struct
import subprocess
import sys
import zlib
from pathlib import Path

import numpy as np
import pandas as pd

from coop.errors import InputError

__all__ = ["read"]

#: How to save signals as this module reads them (said by every refusal).
_SAVE = "save each signal as a vector of its own (save run.mat -v7 time_s voltage_V ...)"


def read(path: str | Path, max_bytes: int) -> pd.DataFrame | None:
    """The named signals of the MAT-file at ``path`` as a table, one column per signal in the
    order they were saved, or None when the file is not a MAT-file (a text log).

    The signals are the file's numeric vectors of the greatest length (shorter ones, a gain
    vector saved beside the run, are left out), or, where the file holds one struct and no
    vector, that struct's fields. At most ``max_bytes`` of data are inflated from a compressed
    file (the bound of a text log's size).

    Raises
    ------
    InputError
        Naming the file: a MAT-file of version 7.3, one that does not load, one whose data
        inflate past ``max_bytes``, signals of two lengths, a complex vector, or nothing to
        read as signals.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import numpy as np
    >>> from scipy.io import savemat
    >>> from coop.identification import mat_logs
    >>> path = Path(tempfile.mkdtemp()) / "run.mat"
    >>> savemat(path, {"time_s": 0.01 * np.arange(4), "CartPosition_m": np.zeros(4),
    ...                "K": np.ones(2)})
    >>> mat_logs.read(path, 1 << 20).columns.tolist()  # K is not a signal
    ['time_s', 'CartPosition_m']
    """
    path = Path(path)
    with path.open("rb") as f:
        head = f.read(128)
    if head.startswith(b"MATLAB 7.3"):
        raise InputError(
            str(path), "a MAT-file of version 7 or older", f"version 7.3 (HDF5): {_SAVE}"
        )
    # version 4 has no text header: a binary file named .mat (zero bytes in its first header)
    v4 = path.suffix.lower() == ".mat" and b"\x00" in head[:20] and not head.startswith(b"MATLAB")
    if not head.startswith(b"MATLAB 5.0") and not v4:
        return None
    raw = path.read_bytes()
    if not v4 and _inflated(raw, max_bytes) > max_bytes:
        raise InputError(
            str(path), f"a MAT-file of at most {max_bytes >> 20} MB of data", "more, inflated"
        )
    saved = _load(raw, path)
    source = saved  # the signals' variables: the file's, or its one struct's fields
    structs = [k for k, v in saved.items() if isinstance(v, dict)]
    if not _signals(saved) and len(structs) == 1:
        if {"time", "signals"} <= set(saved[structs[0]]):
            raise InputError(
                str(path),
                "named signals",
                f"a Simulink structure with time, '{structs[0]}', whose signals have no "
                f"names to read: {_SAVE}",
            )
        source = saved[structs[0]]
    signals = _signals(source)
    if not signals:
        raise InputError(str(path), "named signals (numeric vectors)", _what(saved))
    for k, v in source.items():
        if isinstance(v, np.ndarray) and v.ndim == 1 and v.dtype.kind == "c":
            raise InputError(f"{path.name}: {k}", "real numbers", "complex values")
    n = max(v.size for v in signals.values())
    uneven = [k for k, v in signals.items() if n / 2 < v.size < n]
    if uneven:
        longest = next(k for k, v in signals.items() if v.size == n)
        raise InputError(
            f"{path.name}: {uneven[0]}",
            f"one sample per row of every signal ({longest} has {n})",
            f"{signals[uneven[0]].size} samples",
        )
    return pd.DataFrame({k: v.astype(float) for k, v in signals.items() if v.size == n})


def _signals(saved: dict) -> dict:
    """The numeric vectors among ``saved`` values (two samples or more)."""
    return {
        str(k): v
        for k, v in saved.items()
        if isinstance(v, np.ndarray) and v.ndim == 1 and v.dtype.kind in "biuf" and v.size > 1
    }


def _what(saved: dict) -> str:
    """What a MAT-file with no named signals holds, and how to save it so that it is read."""
    for k, v in saved.items():
        if isinstance(v, _Matrix):
            return (
                f"a matrix '{k}' of {v.shape[0]} x {v.shape[1]} without names for its signals "
                f"(QUARC's To File writes one, time in its first row): {_SAVE}"
            )
    if any(isinstance(v, _Object) for v in saved.values()):
        return f"a MATLAB object (a table or a timeseries?), which cannot be read: {_SAVE}"
    return f"no vector of numbers (variables: {', '.join(saved) or 'none'}): {_SAVE}"


def _inflated(raw: bytes, limit: int) -> int:
    """Bytes of data in a MAT-file of version 5 (its elements, compressed ones inflated), counted
    until past ``limit``: a few kilobytes can inflate to gigabytes, which ``loadmat`` would
    allocate before anything could check them."""
    order = "<" if raw[126:128] == b"IM" else ">"
    pos, total = 128, 0
    while pos + 8 <= len(raw) and total <= limit:
        kind, size = struct.unpack(order + "II", raw[pos : pos + 8])
        body = raw[pos + 8 : pos + 8 + size]
        if kind == 15:  # miCOMPRESSED: one element, zlib-compressed
            inflate, rest = zlib.decompressobj(), body
            try:
                while rest and total <= limit:
                    total += len(inflate.decompress(rest, 1 << 20))
                    rest = inflate.unconsumed_tail
            except zlib.error:
                return total  # loadmat says what is wrong with it
        else:  # (a size past the file's end is loadmat's to refuse)
            total += len(body)
        pos += 8 + size
    return total


#: Longest a MAT-file's reading may take [s] (a log of the bounded size loads in about one).
LOAD_SECONDS = 120


class _Matrix:
    """A numeric matrix of a MAT-file, by its shape (its values are not read)."""

    def __init__(self, shape):
        self.shape = tuple(shape)


class _Object:
    """A MATLAB object of a MAT-file (a table, a timeseries): nothing scipy can read."""


#: The last MAT-files loaded, by the SHA-256 of their bytes: a command reads a log more than
#: once (its fit, then the units it converted), and each load starts a process.
_LOADED: dict = {}


def _load(raw: bytes, path: Path) -> dict:
    """:func:`_load_apart`, remembered for the last two files."""
    digest = hashlib.sha256(raw).hexdigest()
    if digest not in _LOADED:
        loaded = _load_apart(raw, path)
        while len(_LOADED) >= 2:
            _LOADED.pop(next(iter(_LOADED)))
        _LOADED[digest] = loaded
    return _LOADED[digest]


def _load_apart(raw: bytes, path: Path) -> dict:
    """The variables of a MAT-file's bytes ``raw``, loaded by ``scipy.io.loadmat`` in a process
    of its own: scipy's reader crashes the process on some corrupt files (a data element of an
    unknown type ends it with a segmentation fault), which would end the command without a
    line. Vectors come back as arrays, a matrix as its shape (:class:`_Matrix`), a struct as a
    dict of its fields, a MATLAB object as :class:`_Object`, anything else as None."""
    root = str(Path(__file__).resolve().parents[2])
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([root, os.environ.get("PYTHONPATH", "")])}
    try:
        child = subprocess.run(
            [sys.executable, "-c", "from coop.identification import mat_logs; mat_logs._child()"],
            input=raw,
            capture_output=True,
            env=env,
            timeout=LOAD_SECONDS,
        )
    except subprocess.TimeoutExpired:
        raise InputError(
            str(path), "a readable MAT-file", f"no answer from its reader in {LOAD_SECONDS} s"
        ) from None
    if child.returncode != 0:
        raise InputError(
            str(path),
            "a readable MAT-file",
            "a file the MAT reader (scipy) could not parse: it "
            + ("crashed on it (a corrupt file?)" if child.returncode < 0 else "failed on it"),
        )
    arrays = np.load(io.BytesIO(child.stdout), allow_pickle=False)
    meta = json.loads(str(arrays["meta"]))
    if "error" in meta:
        raise InputError(str(path), "a readable MAT-file", meta["error"])

    def build(entries: list) -> dict:
        out = {}
        for e in entries:
            kind = e["kind"]
            out[e["name"]] = (
                arrays[e["key"]]
                if kind == "vector"
                else _Matrix(e["shape"])
                if kind == "matrix"
                else build(e["fields"])
                if kind == "struct"
                else _Object()
                if kind == "object"
                else None
            )
        return out

    return build(meta["variables"])


def _child() -> None:
    """The child process of :func:`_load`: a MAT-file's bytes on stdin, its variables described
    on stdout (an ``.npz`` of the vectors and a JSON ``meta``, no pickles)."""
    from scipy import io as sio

    arrays: dict = {}

    def describe(name, value, depth=0) -> dict:
        if isinstance(value, np.ndarray) and value.dtype.kind in "biufc" and value.ndim <= 2:
            if value.ndim == 1:
                arrays[key := f"a{len(arrays)}"] = value
                return {"name": name, "kind": "vector", "key": key}
            if value.ndim == 2:
                return {"name": name, "kind": "matrix", "shape": list(value.shape)}
        if isinstance(value, dict) and depth == 0:
            fields = [describe(str(k), v, 1) for k, v in value.items()]
            return {"name": name, "kind": "struct", "fields": fields}
        if type(value).__name__.startswith("Matlab"):
            return {"name": name, "kind": "object"}
        return {"name": name, "kind": "other"}

    raw = sys.stdin.buffer.read()
    try:
        data = sio.loadmat(io.BytesIO(raw), squeeze_me=True, simplify_cells=True)
        saved = [(str(k), v) for k, v in data.items() if not str(k).startswith("__")]
        meta = {"variables": [describe(k, v) for k, v in saved]}
    except Exception as exc:  # scipy's MatReadError, ValueError, zlib.error, ...
        meta = {"error": str(exc).splitlines()[0] if str(exc) else type(exc).__name__}
    out = io.BytesIO()
    np.savez(out, meta=np.array(json.dumps(meta)), **arrays)
    sys.stdout.buffer.write(out.getvalue())
