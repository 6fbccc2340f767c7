"""Logged data: CSV files (or MAT-files of named signals, :mod:`coop.identification.mat_logs`,
and LabVIEW's LVM files, :mod:`coop.identification.lvm_logs`) with an optional JSON sidecar.

A log is a CSV with a header row. Its sidecar (same name, ``.json``) says::

    {"columns": {"time_s": "s", "voltage_V": "V", "cart_position_m": "m"},
     "sample_rate_Hz": 1000.0, "generator": {...}, "sha256": "<of the CSV>"}

Readers with a real IP02 export their logs with the same columns; the
sidecar is optional. Notes (lines starting with ``#``) may precede the header,
the text may be in the encodings rigs' tools write, and a header may state a column's unit,
converted where it is another one :data:`UNIT_FACTORS` lists, and an angle wrapped to one turn
is unwrapped (see :func:`read_columns`).
The loader rejects, naming the file and the column:
missing columns, non-increasing time, NaNs, a unit in the sidecar that
differs from the expected one, and a CSV whose SHA-256 no longer matches its
sidecar. A reader that fits the stretches between a log's gaps keeps its missing values
instead (``read_columns(..., missing=True)``, :mod:`coop.identification.gaps`).
"""

from __future__ import annotations

import codecs
import hashlib
import io
import json
import re
import zlib
from pathlib import Path

import numpy as np
import pandas as pd

from coop.errors import InputError
from coop.identification import lvm_logs, mat_logs

__all__ = [
    "KINDS",
    "UNIT_FACTORS",
    "MAX_LOG_BYTES",
    "STEP_TOLERANCE",
    "sha256",
    "sidecar_path",
    "write",
    "read",
    "read_columns",
    "converted_units",
    "sample_period",
    "restarts_at",
    "TIMESTAMPS",
    "DURATIONS",
    "UNWRAPPED",
    "WRAP_MOTION_RAD",
    "TIMESTAMP_HEADERS",
    "LOG_FILES",
    "files",
]

#: Largest log read [bytes]: about a million rows, 18 minutes of a rig logged at 1 kHz. The
#: identifications' memory grows with a log's length; a longer log is refused before it is read
#: (decimate it, or split it into runs: every command takes several).
MAX_LOG_BYTES = 64 << 20

#: How far each of a log's time steps may stray from the sampling period, relative to it: the
#: timestamps of a real-time loop on a PC jitter, while the samples are still one period apart.
STEP_TOLERANCE = 0.1

#: Expected columns and units of each kind of log.
KINDS = {
    "car": {"time_s": "s", "voltage_V": "V", "cart_position_m": "m"},
    "pendulum": {"time_s": "s", "pendulum_angle_rad": "rad"},
    "square_wave": {
        "time_s": "s",
        "voltage_V": "V",
        "cart_position_m": "m",
        "pendulum_angle_rad": "rad",
    },
    # any run of the whole rig, open- or closed-loop (coop.identification.cart_pendulum)
    "ip02": {"time_s": "s", "voltage_V": "V", "cart_position_m": "m", "pendulum_angle_rad": "rad"},
    "suspension": {
        "time_s": "s",
        "road_m": "m",
        "sprung_m": "m",
        "unsprung_m": "m",
        "force_N": "N",
    },
}

_FORMATS = {
    "time_s": "{:.6f}",
    "voltage_V": "{:.4f}",
    "cart_position_m": "{:.10f}",
    "pendulum_angle_rad": "{:.10f}",
    "road_m": "{:.9f}",
    "sprung_m": "{:.9f}",
    "unsprung_m": "{:.9f}",
    "force_N": "{:.6f}",
}


#: The files a folder of logs is read for (:func:`files`): text logs, gzip-compressed or not,
#: MAT-files (:mod:`coop.identification.mat_logs`) and LVM files
#: (:mod:`coop.identification.lvm_logs`).
LOG_FILES = ("*.csv", "*.csv.gz", "*.mat", "*.lvm")


def files(folder: str | Path) -> list[Path]:
    """The logs in ``folder``, those :data:`LOG_FILES` names, sorted by name.

    Examples
    --------
    >>> from pathlib import Path
    >>> import coop
    >>> from coop.identification import logs
    >>> real = Path(coop.__file__).resolve().parents[1] / "data" / "real" / "ip02_dfki"
    >>> [p.name for p in logs.files(real / "converted")]
    ['167332dirtran.csv', '167332rtcdist.csv']
    """
    folder = Path(folder)
    return sorted({p for pattern in LOG_FILES for p in folder.glob(pattern) if p.is_file()})


def sha256(path: str | Path) -> str:
    """The hex SHA-256 of a log file, as its sidecar records it.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from coop.identification import logs
    >>> columns = {"time_s": [0.0, 0.1, 0.2], "voltage_V": [1.0, 1.0, 1.0],
    ...            "cart_position_m": [0.0, 0.01, 0.03]}
    >>> path = logs.write(Path(tempfile.mkdtemp()) / "car.csv", columns, "car", {"rig": "virtual"})
    >>> len(logs.sha256(path))  # hex digits
    64
    """
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def sidecar_path(path: str | Path) -> Path:
    """The JSON sidecar (provenance, rig parameters, hash) beside a CSV log.

    Examples
    --------
    >>> from coop.identification.logs import sidecar_path
    >>> sidecar_path("data/ip02/car_2.5V.csv").name
    'car_2.5V.json'
    """
    return Path(path).with_suffix(".json")


def write(path: str | Path, columns: dict, kind: str, metadata: dict) -> Path:
    """Write a log as CSV plus sidecar. Values are printed with fixed formats
    (so that a regenerated log is byte-identical).

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from coop.identification import logs
    >>> columns = {"time_s": [0.0, 0.1, 0.2], "voltage_V": [1.0, 1.0, 1.0],
    ...            "cart_position_m": [0.0, 0.01, 0.03]}
    >>> path = logs.write(Path(tempfile.mkdtemp()) / "car.csv", columns, "car", {"rig": "virtual"})
    >>> path.name, logs.sidecar_path(path).exists()
    ('car.csv', True)
    """
    path = Path(path)
    units = KINDS[kind]
    names = list(units)
    buf = io.StringIO()
    buf.write(",".join(names) + "\n")
    arrays = [np.asarray(columns[n], dtype=float) + 0.0 for n in names]  # + 0.0: no "-0.0"
    fmts = [_FORMATS[n] for n in names]
    for row in zip(*arrays):
        buf.write(",".join(f.format(v) for f, v in zip(fmts, row)) + "\n")
    path.write_text(buf.getvalue())
    t = arrays[0]
    side = {
        "kind": kind,
        "columns": units,
        "rows": int(t.size),
        "sample_rate_Hz": round(float(1.0 / np.median(np.diff(t))), 6),
        **metadata,
        "sha256": sha256(path),
    }
    sidecar_path(path).write_text(json.dumps(side, indent=1) + "\n")
    return path


def read(path: str | Path, kind: str) -> pd.DataFrame:
    """Read and validate a log of ``kind`` (a key of :data:`KINDS`).

    Raises
    ------
    InputError
        Naming the file (and column) for every defect listed in the module docstring.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from coop.identification import logs
    >>> columns = {"time_s": [0.0, 0.1, 0.2], "voltage_V": [1.0, 1.0, 1.0],
    ...            "cart_position_m": [0.0, 0.01, 0.03]}
    >>> path = logs.write(Path(tempfile.mkdtemp()) / "car.csv", columns, "car", {"rig": "virtual"})
    >>> list(logs.read(path, "car").columns)
    ['time_s', 'voltage_V', 'cart_position_m']
    >>> logs.read(path, "pendulum")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.InputError: car.csv: column pendulum_angle_rad: expected present (...), got miss...
    """
    if kind not in KINDS:
        raise InputError("kind", f"one of {sorted(KINDS)}", repr(kind))
    return read_columns(path, KINDS[kind])


#: The first bytes of files that are not CSV text but are often taken for a log.
_BINARY = {
    b"\x89HDF": "an HDF5 file (a MAT-file of version 7.3?); save the signals as CSV",
    b"PK\x03\x04": "a zip archive (an Excel or OpenDocument workbook?); save the sheet as CSV",
    b"\xd0\xcf\x11\xe0": "an Excel 97 workbook; save the sheet as CSV",
}


def _text_bytes(path: Path, raw: bytes) -> bytes:
    """A log's bytes as text: a gzip-compressed log is decompressed (to at most
    :data:`MAX_LOG_BYTES`); a binary file is refused, naming what it looks like."""
    if raw.startswith(b"\x1f\x8b"):
        try:
            inflate = zlib.decompressobj(wbits=31)
            raw = inflate.decompress(raw, MAX_LOG_BYTES + 1)
        except zlib.error as exc:
            raise InputError(str(path), "a readable gzip file", str(exc)) from None
        if len(raw) > MAX_LOG_BYTES:
            raise InputError(
                str(path), f"a log of at most {MAX_LOG_BYTES >> 20} MB", "more, decompressed"
            )
    for magic, what in _BINARY.items():
        if raw.startswith(magic):
            raise InputError(str(path), "a CSV text file", what)
    if b"\x00" in raw[:4096] and not raw.startswith((codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE)):
        raise InputError(str(path), "a CSV text file", "a binary file (NUL bytes)")
    return raw


def _encoding(raw: bytes) -> str:
    """The text encoding of a log's bytes: UTF-16 after its byte-order mark (a spreadsheet's
    "Unicode text"), UTF-8 (with or without a mark), else Windows-1252 or Latin-1, which the
    tools of many rigs write (a degree sign in a note or a header)."""
    if raw.startswith((codecs.BOM_UTF16_LE, codecs.BOM_UTF16_BE)):
        return "utf-16"
    for encoding in ("utf-8-sig", "cp1252"):
        try:
            raw.decode(encoding)
            return encoding
        except UnicodeDecodeError:
            pass
    return "latin-1"  # decodes every byte


#: A header that states its unit: ``time [s]``, ``Cart position (m)``, ``force / N``, or as the
#: logs' own names do, after an underscore: ``time_ms``.
_UNIT_HEADER = re.compile(
    r"^(?P<name>.*?)\s*(?:\[(?P<b>[^\]]*)\]|\((?P<p>[^)]*)\)|/(?P<s>[^/]*)|_(?P<u>[^_\W]+))$"
)

#: Units written out or abbreviated otherwise (``Time [sec]``, ``Position (meters)``), each the
#: same as a unit of :data:`UNIT_FACTORS`: ``sec`` is ``s``, ``msec`` is ``ms``.
_UNIT_WORDS = {
    "s": ("sec", "secs", "second", "seconds"),
    "ms": ("msec", "msecs", "millisecond", "milliseconds"),
    "us": ("usec", "microsecond", "microseconds"),
    "m": ("meter", "meters", "metre", "metres"),
    "mm": ("millimeter", "millimeters", "millimetre", "millimetres"),
    "cm": ("centimeter", "centimeters", "centimetre", "centimetres"),
    "rad": ("radian", "radians"),
    "deg": ("degree",),
    "V": ("volt", "volts"),
    "mV": ("millivolt", "millivolts"),
    "N": ("newton", "newtons"),
}
_PREFIXED = {
    "s": {"ms": 1e-3, "us": 1e-6, "\u00b5s": 1e-6, "\u03bcs": 1e-6},
    "m": {"mm": 1e-3, "cm": 1e-2, "um": 1e-6, "\u00b5m": 1e-6, "\u03bcm": 1e-6},
    "rad": {"deg": np.pi / 180, "degrees": np.pi / 180, "\u00b0": np.pi / 180, "mrad": 1e-3},
    "V": {"mV": 1e-3},
    "N": {"kN": 1e3, "mN": 1e-3},
}
#: The units a log's header may state instead of the one expected, and the exact factor to it:
#: a column ``time [ms]`` is read as ``time_s`` times 1e-3 (SI prefixes; a degree is pi/180 rad;
#: the units' names, ``seconds`` or ``msec``, as their symbols). A unit not listed is refused,
#: naming the column.
UNIT_FACTORS = {
    base: {
        **more,
        **{w: f for u, f in [(base, 1.0), *more.items()] for w in _UNIT_WORDS.get(u, ())},
    }
    for base, more in _PREFIXED.items()
}


#: Headers a time column of clock timestamps may have without a unit (a timestamp carries its
#: own), compared in lower case with runs of other characters as ``_``.
TIMESTAMP_HEADERS = ("time", "timestamp", "time_stamp", "datetime", "date_time", "clock")


#: Every unit :data:`UNIT_FACTORS` knows, in lower case (a line of units is made of them).
_KNOWN_UNITS = {u.lower() for base, more in UNIT_FACTORS.items() for u in (base, *more)}


def _with_header_units(names: list[str], expected: dict, log: str, first=()):
    """The column ``names`` of a log, each that states its unit in the header (see
    :data:`_UNIT_HEADER`) read as the expected column it names (``Cart position [m]`` is
    ``cart_position_m``), and the factor each such column's values are multiplied by: 1, or
    that of :data:`UNIT_FACTORS` for a unit it lists (``time [ms]``: 1e-3). A column in another
    unit is an :class:`InputError` naming it. ``first`` holds each column's first value: a
    column of :data:`TIMESTAMP_HEADERS` whose first value is a clock timestamp or a duration with
    its unit is ``time_s``."""
    with_units = {col: unit for col, unit in expected.items() if unit}  # sigma has none
    bases = {col.removesuffix(f"_{unit}").lower(): col for col, unit in with_units.items()}
    bases.update((col.lower(), col) for col in with_units)  # time_s [s]
    out, factors = list(names), {}
    for k, name in enumerate(names):
        match = _UNIT_HEADER.match(name)
        if name in expected or match is None:
            continue
        base = _plain(match["name"])
        unit = next(u for u in match.group("b", "p", "s", "u") if u is not None).strip()
        col = bases.get(base)
        if col is None or col in out or col in names:  # the first column of a name is read
            continue
        known = UNIT_FACTORS.get(expected[col], {})
        factor = {u.lower(): f for u, f in known.items()}.get(unit.lower())
        if unit.lower() != expected[col].lower() and factor is None:
            if match["u"] is not None:  # voltage_cmd beside voltage_V: another signal, not a unit
                continue
            raise InputError(
                f"{log}: column {name!r}",
                f"{col} in {expected[col]}"
                + (
                    f" or one of {', '.join(_PREFIXED[expected[col]])} (converted)"
                    if known
                    else ""
                ),
                f"unit '{unit}' in the header",
            )
        out[k], factors[col] = col, factor or 1.0
    if "time_s" in expected and "time_s" not in out:
        for k, (name, value) in enumerate(zip(names, first)):
            if _plain(name) in TIMESTAMP_HEADERS and _is_clock(value):
                out[k] = "time_s"
                break
    return out, factors


def _plain(name: str) -> str:
    """A header as compared with the expected names: lower case, other characters as ``_``, and
    a word break at a capital after a small letter or digit (``CartPosition``, as MATLAB's
    variable names are often written, is ``cart_position``)."""
    name = re.sub(r"(?<=[a-z0-9])(?=[A-Z])", "_", str(name).strip())
    return re.sub(r"\W+", "_", name.lower()).strip("_")


def _layout(path: Path) -> tuple[bytes, str, int, str, str]:
    """``(text bytes, encoding, lines skipped before the header, header, separator)`` of a log,
    as :func:`read_columns` reads it."""
    raw = _text_bytes(path, path.read_bytes())
    encoding = _encoding(raw)
    head = raw[: 1 << 16].decode(encoding, errors="replace").splitlines()
    # lines before the header that are blank or start with '#' (a logger's notes) are skipped
    lines = [i for i, line in enumerate(head) if line.strip() and line[0] != "#"]
    skip = lines[0] if lines else 0
    stated = re.fullmatch(r"\s*sep=(.)\s*", head[skip] if head else "")  # Excel names it
    if stated and skip + 1 < len(head):
        return raw, encoding, skip + 1, head[skip + 1], stated[1]
    # ... and so are a preamble's lines (``Date: ...``, ``Sample rate: ...``): the header is
    # the last line with as many cells before the first line of numbers, or the one before it
    # where that is a line of units
    for i in lines:
        sep, cells = _sample(head[i])
        if cells:
            above = [j for j in lines if j < i and len(_cells(head[j], sep)) == len(cells)]
            units = len(above) > 1 and all(
                _unit(c).lower() in _KNOWN_UNITS for c in _cells(head[above[-1]], sep) if c
            )
            skip = above[-2 if units else -1] if above else skip
            break
    header = head[skip] if head else ""
    return raw, encoding, skip, header, _separator(header)


def _separator(line: str) -> str:
    """A log exported with ';' (and decimal commas, as spreadsheets in many locales write it),
    with tabs or with '|' reads as one with ','; a header with none of them is split at runs
    of spaces (a text table, ``save -ascii``)."""
    sep = max(",;\t|", key=line.count)
    return sep if line.count(sep) else " "


def _sample(line: str) -> tuple[str, list[str]]:
    """``(separator, cells)`` of a line that is a sample: two cells or more under one of the
    separators, each a number (a decimal comma with ';') or a clock timestamp, or empty (a
    missing value); ``(" ", [])`` for any other line."""
    for sep in ";,\t| ":
        cells = _cells(line, sep)
        filled = [c for c in cells if c]
        if len(cells) > 1 and filled and all(_is_number(c, sep) or _is_clock(c) for c in filled):
            return sep, cells
    return " ", []


def _cells(line: str, sep: str) -> list[str]:
    """The cells of one line, stripped of spaces and quotes."""
    return [c.strip().strip('"') for c in (line.split() if sep == " " else line.split(sep))]


def _is_number(cell: str, sep: str) -> bool:
    """Whether a cell reads as a number (with a decimal comma in a log separated by ';')."""
    try:
        float(cell.replace(",", ".") if sep == ";" else cell)
    except ValueError:
        return False
    return True


def converted_units(path: str | Path, expected: dict) -> dict:
    """The columns of a log that :func:`read_columns` reads converted, because its header
    states another unit :data:`UNIT_FACTORS` lists: column -> ``{"header": as written,
    "factor": what its values were multiplied by}``, with ``"from"`` saying what else was read
    (clock timestamps, :data:`TIMESTAMPS`; durations, :data:`DURATIONS`; an angle wrapped to
    one turn, :data:`UNWRAPPED`); empty for a log in the expected units.
    The log is read as :func:`read_columns` reads it (with missing values and restarts
    allowed), which stores the same in ``DataFrame.attrs["units_converted"]``.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from coop.identification import logs
    >>> path = Path(tempfile.mkdtemp()) / "run.csv"
    >>> _ = path.write_text("time [ms],Pendulum angle (deg)\\n0,1\\n10,2\\n20,3\\n")
    >>> logs.read_columns(path, logs.KINDS["pendulum"]).iloc[1].round(4).tolist()
    [0.01, 0.0349]
    >>> logs.converted_units(path, logs.KINDS["pendulum"])["time_s"]
    {'header': 'time [ms]', 'factor': 0.001}
    """
    return read_columns(path, expected, missing=True, restarts=True).attrs["units_converted"]


def read_columns(
    path: str | Path, expected: dict, missing: bool = False, restarts: bool = False
) -> pd.DataFrame:
    """Read and validate a log that must have the columns ``expected`` (name -> unit), as
    :func:`read` does for the fixed kinds; the columns come back in that order. A MAT-file of
    named signals (MATLAB's ``save``) is read as a log whose header is the signals' names
    (:func:`coop.identification.mat_logs.read`), and an LVM file (LabVIEW's) as one whose
    header is its channels' names (:func:`coop.identification.lvm_logs.read`); both are then
    checked as a text log is. With
    ``missing``, a missing value (an empty cell, ``NA``, ``nan``) is kept as NaN, for a reader
    that fits the stretches between them (:mod:`coop.identification.gaps`); any other value
    that is not a finite number is refused all the same. With ``restarts``, the time column may
    start again (runs logged one after another into one file, each on its own clock): a step
    back to before the middle of the run it ends (:func:`restarts_at`); any other step that does
    not increase is refused all the same. A row that repeats the header or is a comment (logs
    joined end to end, ``cat a.csv b.csv``) is then, with ``missing`` too, read as missing values,
    a gap between the runs; otherwise it is refused, naming its row.
    The separator is the header's commonest of ``,``, ``;`` (then with decimal commas), tab and
    ``|``, else runs of spaces (a text table); spaces around names and after separators are
    dropped; a first line ``sep=;``, as Excel writes it, names the separator. A line of units under
    the names (``ms, V, mm``) states the columns' units as a header's brackets do. The text may be
    UTF-8, UTF-16 (with its byte-order mark), Windows-1252 or Latin-1; blank lines and lines
    starting with ``#`` before the header are skipped, and a last row cut short without a newline
    (a logger stopped mid-write) is not read as a sample. A header may state a column's unit in
    brackets, parentheses or after a slash, with spaces and capitals in its name
    (``Cart position [m]`` reads as ``cart_position_m``), or in the logs' own form
    (``cart_position_mm``); a unit that :data:`UNIT_FACTORS` lists is converted (``time [ms]``,
    ``angle [deg]``), another is refused naming the column. A time column of ISO 8601 clock
    timestamps (``2026-12-22 10:00:00.010``, as a logger that writes the wall clock leaves it; with
    the decimal comma, ``10:00:00,010``; with a dotted date, day first, ``22.12.2026``; with a
    slashed one in the order its column shows, ``22/12/2026`` or ``12/22/2026``, on a 12- or
    24-hour clock; or the time of day alone, which may pass midnight) is read
    as seconds since its first (:data:`TIMESTAMPS`), under a header with a unit or one of
    :data:`TIMESTAMP_HEADERS` (``time``, ``Timestamp``); a bare ``time`` over numbers is refused
    (seconds or milliseconds?). So is a time column of durations that state their unit
    (``0.005 sec``, ``5 ms``, ``0.0001 min``, as MATLAB writes a timetable's row times;
    ``0 days 00:00:00.005000``, as pandas writes a timedelta), read in seconds
    (:data:`DURATIONS`). An angle (a column in ``rad``) logged wrapped to one turn, as
    ``atan2`` or a modulo leaves it, is unwrapped (:data:`UNWRAPPED`, :data:`WRAP_MOTION_RAD`).

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from coop.identification import logs
    >>> columns = {"time_s": [0.0, 0.1, 0.2], "voltage_V": [1.0, 1.0, 1.0],
    ...            "cart_position_m": [0.0, 0.01, 0.03]}
    >>> path = logs.write(Path(tempfile.mkdtemp()) / "car.csv", columns, "car", {"rig": "virtual"})
    >>> list(logs.read_columns(path, {"cart_position_m": "m", "time_s": "s"}).columns)
    ['cart_position_m', 'time_s']
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(
            str(path),
            "an existing CSV file",
            "not a regular file" if path.exists() else "no such file",
        )
    if path.stat().st_size > MAX_LOG_BYTES:
        raise InputError(
            str(path),
            f"a log of at most {MAX_LOG_BYTES >> 20} MB (decimate it, or split it into runs)",
            f"{path.stat().st_size / (1 << 20):.0f} MB",
        )
    side = sidecar_path(path)
    if side.is_file():
        try:
            meta = json.loads(side.read_bytes().decode("utf-8"))
        except UnicodeDecodeError as exc:
            raise InputError(
                str(side), "a UTF-8 JSON sidecar", f"undecodable bytes at offset {exc.start}"
            ) from None
        except json.JSONDecodeError as exc:
            raise InputError(str(side), "a JSON sidecar", f"a parse error: {exc}") from None
        if not isinstance(meta, dict):
            raise InputError(str(side), "a JSON object (the log's sidecar)", type(meta).__name__)
        columns = meta.get("columns", {})
        if not isinstance(columns, dict) or not all(isinstance(u, str) for u in columns.values()):
            raise InputError(
                f"{side.name}: columns",
                "an object of column name to unit string",
                type(columns).__name__,
            )
        if "sha256" in meta and not isinstance(meta["sha256"], str):
            raise InputError(f"{side.name}: sha256", "a hex string", type(meta["sha256"]).__name__)
        for col, unit in columns.items():
            if col in expected and unit != expected[col]:
                raise InputError(
                    f"{path.name}: column {col}",
                    f"unit '{expected[col]}'",
                    f"'{unit}' in the sidecar",
                )
        if "sha256" in meta and meta["sha256"] != sha256(path):
            raise InputError(
                f"{path.name}",
                "the SHA-256 recorded in its sidecar",
                "a different checksum (the CSV changed after its sidecar was written)",
            )
    table = mat_logs.read(path, MAX_LOG_BYTES)
    if table is None:
        table = lvm_logs.read(path)
    if table is not None:  # MATLAB's save, LabVIEW's LVM: the channels' names are the header
        df, written, units, again, sep = table, list(table.columns), None, np.empty(0, int), ","
    else:
        df, written, units, again, sep = _text_table(path, expected, restarts and missing)
    if units is not None:
        written = [w if not u or w in expected else f"{w} [{u}]" for w, u in zip(written, units)]
    first = [df[c].loc[df[c].first_valid_index()] if df[c].notna().any() else None for c in df]
    df.columns, factors = _with_header_units(written, expected, path.name, first)
    converted = {
        col: {"header": was, "factor": factors[col]}
        for was, col in zip(written, df.columns)
        if factors.get(col, 1.0) != 1.0 and was != col
    }
    if again.size:  # logs joined end to end: a second log's preamble is a gap between runs
        df.iloc[again] = None
    for col in expected:
        if col not in df.columns:
            names = ", ".join(f"{c} [{unit}]" for c, unit in expected.items())
            bare = [w for w in written if _plain(w) == col.rsplit("_", 1)[0]]
            raise InputError(  # another tool's names: say what to rename them to
                f"{path.name}: column {col}",
                f"present (a log's columns are {names}, in those units)",
                f"'{bare[0]}' states no unit (name it {col} or '{bare[0]} [{expected[col]}]')"
                if bare
                else "no header (its first line is numbers: add a line naming the columns)"
                # (pandas names a repeated "0.0" "0.0.1")
                if all(
                    _is_number(w.split(".")[0] if w.count(".") > 1 else w, sep) for w in written
                )
                else f"missing (the file's columns: {[c[:40] for c in written[:12]]}"
                + (f" and {len(written) - 12} more)" if len(written) > 12 else ")"),
            )
        text = col == "time_s" and df[col].dtype.kind == "O"
        if text and _is_clock(first[list(df.columns).index(col)]):
            values, how = _seconds(df[col], path.name, missing)
            factors = {**factors, col: 1.0}  # seconds already, whatever the header's unit
            was = written[list(df.columns).index(col)]
            converted[col] = {"header": was, "factor": 1.0, "from": how}
        else:
            values = pd.to_numeric(df[col], errors="coerce")
        bad = values.isna().to_numpy() | ~np.isfinite(
            values.to_numpy(dtype=float, na_value=np.nan)
        )
        if missing:
            bad &= ~df[col].isna().to_numpy()
        if bad.any():
            row = int(np.flatnonzero(bad)[0])
            raw_value = df[col].iloc[row]
            raise InputError(
                f"{path.name}: column {col}",
                "finite numeric values (no NaN or inf)",
                f"{'a missing value (empty, NA or nan)' if pd.isna(raw_value) else raw_value} "
                f"at data row {row + 1}",
            )
        df[col] = values.astype(float) * factors.get(col, 1.0)
    t = df["time_s"].to_numpy()
    if t.size < 3:
        raise InputError(f"{path.name}: column time_s", "at least 3 samples", f"{t.size}")
    timed = np.flatnonzero(np.isfinite(t))  # every row, unless missing values are kept
    starts = restarts_at(t) if restarts else []
    allowed = set(starts)
    bad = [i for i in timed[1:][np.diff(t[timed]) <= 0] if i not in allowed]
    if bad:
        raise InputError(
            f"{path.name}: column time_s",
            "strictly increasing time"
            + (" (or a restart, back to before the middle of its run)" if restarts else ""),
            f"time does not increase at data row {int(bad[0]) + 1}"
            + (
                " (the same time as the row before: a clock coarser than the sampling? write "
                "each sample's index times the period)"
                if t[bad[0]] == t[timed[np.searchsorted(timed, bad[0]) - 1]]
                else ""
            ),
        )
    for col in (c for c, unit in expected.items() if unit == "rad"):
        angle = _unwrapped(df[col].to_numpy(), starts)
        if angle is not None:  # a logger's atan2 or modulo: one turn, wrapped
            df[col] = angle
            was = written[list(df.columns).index(col)]
            converted[col] = {"header": was, "factor": factors.get(col, 1.0), "from": UNWRAPPED}
    df.attrs["path"] = str(path)
    df.attrs["units_converted"] = converted  # as converted_units reports them
    df.attrs["restarts"] = starts  # rows (0-based) where the time starts again, if allowed
    return df[list(expected)]


def _text_table(path: Path, expected: dict, joined: bool):
    """``(rows, names as written, line of units or None, rows that repeat the header, separator)``
    of a text log, as :func:`read_columns` reads it; ``joined``: a repeated header is a gap
    (logs joined with ``cat``), else refused."""
    raw, encoding, skip, header, sep = _layout(path)
    last = raw[-4096:].decode(encoding, errors="replace").rsplit("\n", 1)[-1]
    # a logger stopped in the middle of a row leaves it short, without a newline: not a sample
    cut_short = last.strip() != "" and len(_cells(last, sep)) < len(_cells(header, sep))
    try:
        df = pd.read_csv(
            io.BytesIO(raw),
            sep=r"\s+" if sep == " " else sep,
            skipinitialspace=True,
            decimal="," if sep == ";" else ".",
            encoding=encoding,
            skiprows=skip,
            # rows that end with a separator the header lacks: without this, pandas reads the
            # first column as the index and every name labels its neighbour's values
            index_col=False,
        )
    except Exception as exc:
        said = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        fields = re.search(r"Expected (\d+) fields in line (\d+), saw (\d+)", said)
        if fields:  # a row longer than the header: a corrupt line, or two logs' columns mixed
            want, line, saw = fields.groups()
            raise InputError(
                f"{path.name}: line {line}",
                f"a row of {want} fields, as the header has",
                f"{saw} fields",
            ) from None
        raise InputError(str(path), "a CSV file with a header row", said) from None
    if cut_short:
        df = df.iloc[:-1]
    written = [str(c).strip() for c in df.columns]
    for w in written:  # pandas names a second column of one name NAME.1: which one is meant?
        if f"{w}.1" in written and (w in expected or _UNIT_HEADER.match(w)):
            raise InputError(
                f"{path.name}: column {w}",
                "one column of each name",
                f"two (columns {written.index(w) + 1} and {written.index(f'{w}.1') + 1}; "
                "rename or drop one)",
            )
    header_lines = [written]
    units = _units_row(df, written, expected, path.name)
    if units is not None:  # a line of units under the names, as acquisition tools write one
        header_lines.append([str(c).strip() for c in df.iloc[0]])
        df = df.iloc[1:].reset_index(drop=True)
    again = _header_again(df, header_lines)
    if again.size and not joined:
        raise InputError(
            f"{path.name}",
            "one header row",
            f"a header or comment line again at data row {int(again[0]) + 1} (logs joined end "
            "to end? give each as a file of its own)",
        )
    return df, written, units, again, sep


def _unit(cell: str) -> str:
    """A cell of a line of units as the unit it names: ``[ms]`` and ``(ms)`` are ``ms``."""
    return re.sub(r"^[\[(](.*)[\])]$", r"\1", cell.strip()).strip()


def _units_row(df: pd.DataFrame, written: list[str], expected: dict, log: str):
    """The units a log's first data row states, one per column (``s, V, mm``, a line of units
    under the names), or None when it is a sample. It is one when none of its cells is a number
    and one at least is a unit :data:`UNIT_FACTORS` knows; a unit there that contradicts an
    expected column's own name (``cart_position_m`` over ``mm``) is refused."""
    if df.empty:
        return None
    cells = ["" if pd.isna(c) else str(c).strip() for c in df.iloc[0]]
    units = [_unit(c) for c in cells]
    if (
        not any(u.lower() in _KNOWN_UNITS for u in units)
        or pd.to_numeric(pd.Series([c for c in cells if c]), errors="coerce").notna().any()
    ):
        return None
    for w, u in zip(written, units):
        if w in expected and u and u.lower() != expected[w].lower():
            raise InputError(
                f"{log}: column {w}",
                f"its name's unit, {expected[w]}",
                f"'{u}' in the line of units under the header",
            )
    return units


#: What an angle logged wrapped to one turn is read as (:func:`read_columns`).
UNWRAPPED = "an angle wrapped to one turn, unwrapped"


#: Most an angle may move [rad] in the sample where it wraps: five times the fastest step of the
#: real swing-up runs (0.17 rad at 100 Hz). A step of more than pi that is not within this of a
#: whole turn is a glitch, not a wrap.
WRAP_MOTION_RAD = 1.0


def _unwrapped(angle: np.ndarray, starts: list[int]) -> np.ndarray | None:
    """``angle`` [rad] unwrapped (``numpy.unwrap``) where it was logged wrapped to one turn,
    as ``atan2`` ((-pi, pi]) or a modulo ([0, 2 pi)) leaves it: its values within one turn of
    each other, and steps of more than pi between samples, each within :data:`WRAP_MOTION_RAD`
    of a whole turn (a log in degrees spans more than a turn, and a glitch jumps by less: both
    are left alone, for the fits to refuse). Each run between the restarts ``starts`` is
    unwrapped on its own, its first sample kept within pi of zero; missing values are skipped.
    None when ``angle`` is not wrapped."""
    rows = np.flatnonzero(np.isfinite(angle))
    steps = np.abs(np.diff(angle[rows]))
    jumps = steps[steps > np.pi]
    if (
        not jumps.size
        or np.ptp(angle[rows]) > 2 * np.pi * (1 + 1e-9)
        or (jumps < 2 * np.pi - WRAP_MOTION_RAD).any()
    ):
        return None
    out = angle.copy()
    for run in np.split(rows, np.searchsorted(rows, starts)):
        if run.size:
            turns = np.unwrap(angle[run])
            out[run] = turns - 2 * np.pi * np.round(turns[0] / (2 * np.pi))
    return out


#: What a time column of clock timestamps is read as (:func:`read_columns`).
TIMESTAMPS = "clock timestamps, as seconds since the first"


#: What a time column of durations that state their unit is read as (:func:`read_columns`).
DURATIONS = "durations that state their unit, as seconds"

#: A duration that states its unit, as MATLAB writes a timetable's row times (``0.005 sec``).
_DURATION = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([^\W\d_]+)\s*$")
#: A duration as pandas writes a timedelta (``0 days 00:00:00.005000``).
_TIMEDELTA = re.compile(r"^\s*-?\d+ days? \d\d:\d\d:\d\d(?:\.\d+)?\s*$")


def _is_clock(value) -> bool:
    """Whether a time cell says what it is, rather than being a number of seconds: a duration
    that states its unit or a clock timestamp."""
    return _is_duration(value) or _is_timestamp(value)


def _is_duration(value) -> bool:
    """Whether a time cell is a duration that states its unit: ``0.005 sec`` (as MATLAB writes a
    timetable's row times) or ``0 days 00:00:00.005000`` (as pandas writes a timedelta)."""
    if not isinstance(value, str):
        return False
    number_unit = _DURATION.match(value)
    return bool(number_unit and number_unit[2].lower() in _DURATION_UNITS) or bool(
        _TIMEDELTA.match(value)
    )


def _is_timestamp(value) -> bool:
    """Whether a time cell is a clock timestamp (``2026-12-22 10:00:00.010``), as a logger that
    writes the wall clock leaves it."""
    if not isinstance(value, str) or not re.search(r"\d[-:T/]\d", value):
        return False
    try:
        pd.Timestamp(_DECIMAL_COMMA.sub(r"\1.", value.strip()))
    except (ValueError, TypeError):
        return False
    return True


#: ISO 8601's decimal comma after the seconds (``10:00:00,010``, as Python's ``logging`` writes).
_DECIMAL_COMMA = re.compile(r"(:\d\d),(?=\d)")
#: A date of day, month and year: dotted, day first wherever it is written (``22.12.2026``:
#: DIN 5008, most of Europe), or slashed, day or month first (``22/12/2026``, ``12/22/2026``).
_DATE = re.compile(r"^(\d{1,2})([./])(\d{1,2})\2(\d{4})(?=[ T]|$)")
#: A time on a 12-hour clock (``11:59:59.990 PM``).
_TWELVE_HOUR = re.compile(r"(\d{1,2})(:\d\d:\d\d(?:\.\d+)?)\s*([AaPp])\.?[Mm]\.?$")


def _dates_as_iso(stamps: pd.Series, name: str) -> pd.Series:
    """A column's dates (:data:`_DATE`) in ISO 8601's order. Dotted dates are day first; for
    slashed ones the column shows the order: a first field above 12 is a day, a second one a
    month; where neither is, the dates are read only if they never change (either order then
    gives the same seconds), and are otherwise refused."""
    fields = stamps.str.extract(_DATE)
    if fields[0].isna().all():
        return stamps
    first, second = (pd.to_numeric(fields[k], errors="coerce") for k in (0, 2))
    day_first = bool((first > 12).any() or (fields[1] == ".").any())
    month_first = bool((second > 12).any())
    if day_first == month_first and (day_first or fields.dropna().drop_duplicates().shape[0] > 1):
        raise InputError(
            f"{name}: column time_s",
            "dates in one order, day or month first (ISO 8601, 2026-12-22, says which)",
            "fields above 12 both first and second"
            if day_first
            else "dates that change, no field above 12 showing which is the day",
        )
    day, month = (1, 3) if day_first or not month_first else (3, 1)

    def iso(date: re.Match) -> str:
        return f"{date[4]}-{int(date[month]):02d}-{int(date[day]):02d}"

    return stamps.str.replace(_DATE, iso, regex=True)


def _hours_of_the_day(time: re.Match) -> str:
    """A 12-hour clock's time (:data:`_TWELVE_HOUR`) on the 24-hour clock: 12 AM is midnight,
    12 PM noon."""
    hour = int(time[1]) % 12 + (12 if time[3].lower() == "p" else 0)
    return f"{hour:02d}{time[2]}"


#: A time of day without a date (ISO 8601's extended format, ``10:00:00.010``).
_TIME_OF_DAY = r"\d{1,2}:\d\d:\d\d(?:\.\d+)?"
_DAY_S = 86400.0
#: The units of time a duration may state, in seconds (MATLAB's ``sec``, ``min``, ``hr``,
#: ``days``).
_DURATION_UNITS = {
    **{u.lower(): f for u, f in [("s", 1.0), *UNIT_FACTORS["s"].items()]},
    **dict.fromkeys(("min", "mins", "minute", "minutes"), 60.0),
    **dict.fromkeys(("h", "hr", "hrs", "hour", "hours"), 3600.0),
    **dict.fromkeys(("d", "day", "days"), _DAY_S),
}


def _seconds(stamps: pd.Series, name: str, missing: bool) -> tuple[pd.Series, str]:
    """A time column of durations or ISO 8601 clock timestamps as seconds, and how it was read
    (:data:`DURATIONS` or :data:`TIMESTAMPS`). Durations that state their unit are read in it,
    a cell that is not one as missing (the caller refuses it, naming its row). Timestamps are
    seconds since the first (the fits need seconds from any origin); a cell that is not one is
    refused, naming its row. The decimal comma is read as a point, a dotted date day first
    (``22.12.2026``), a slashed one in the order its column shows
    (:func:`_dates_as_iso`), a 12-hour clock's time on the 24-hour clock; times of day
    without a date
    are seconds of the day, and a step back by more than half a day is the clock passing
    midnight."""
    if _is_duration(stamps.dropna().iloc[0]):
        number_unit = stamps.str.extract(_DURATION)
        factor = number_unit[1].str.lower().map(_DURATION_UNITS)
        seconds = pd.to_numeric(number_unit[0], errors="coerce") * factor
        pandas = stamps.str.match(_TIMEDELTA).fillna(False).to_numpy(dtype=bool)
        seconds[pandas] = pd.to_timedelta(stamps[pandas], errors="coerce").dt.total_seconds()
        return seconds, DURATIONS
    stamps = stamps.str.strip().str.replace(_DECIMAL_COMMA, r"\1.", regex=True)
    stamps = _dates_as_iso(stamps, name)
    stamps = stamps.str.replace(_TWELVE_HOUR, _hours_of_the_day, regex=True)
    if stamps.dropna().str.fullmatch(_TIME_OF_DAY).all():
        t = pd.to_timedelta(stamps, errors="coerce").dt.total_seconds()
        timed = t.notna().to_numpy()
        steps = np.diff(t.to_numpy()[timed], prepend=t[timed].iloc[0])
        t[timed] += _DAY_S * np.cumsum(steps < -_DAY_S / 2)  # past midnight: the next day
        return t - t[timed].iloc[0], TIMESTAMPS
    try:  # offsets (a change to summer time) to one clock, UTC
        t = pd.to_datetime(stamps, errors="coerce", format="ISO8601", utc=True)
    except (ValueError, TypeError, OverflowError) as exc:
        raise InputError(
            f"{name}: column time_s",
            "clock timestamps in ISO 8601 throughout, or seconds",
            str(exc),
        ) from None
    bad = t.isna().to_numpy() & (~stamps.isna().to_numpy() if missing else True)
    if bad.any():
        row = int(np.flatnonzero(bad)[0])
        raise InputError(
            f"{name}: column time_s",
            "clock timestamps in ISO 8601 (2026-12-22 10:00:00.010) throughout, or seconds",
            f"{stamps.iloc[row]} at data row {row + 1}",
        )
    return (t - t[t.notna()].iloc[0]).dt.total_seconds(), TIMESTAMPS


def _header_again(df: pd.DataFrame, lines: list[list[str]]) -> np.ndarray:
    """Positions of the rows that repeat one of the header's ``lines`` (its names, and its line
    of units if it has one), are a comment (``#``) or are text just above a repeated header:
    not samples, but where logs were joined with ``cat`` (a second log's preamble and header).
    Only the rows whose first cell is a line's first are compared whole, so a long log (of clock
    timestamps, say) is copied as text one column at most."""
    first = df[df.columns[0]]
    if first.dtype.kind in "fiu":  # numbers only: no header or comment row
        return np.empty(0, dtype=int)
    rows = np.flatnonzero(pd.to_numeric(first, errors="coerce").isna().to_numpy())  # text
    cell = first.iloc[rows].astype(str).str.strip()
    found = rows[cell.str.startswith("#").to_numpy()]
    for line in lines:
        at = rows[cell.to_numpy() == line[0]]
        text = df.iloc[at].astype(str).apply(lambda column: column.str.strip())
        found = np.union1d(found, at[(text == line).all(axis=1).to_numpy()])
    # the rows of text just above a repeated header (no number in any cell: not a sample, as
    # one stamped with the clock is) are its log's preamble (``Date: ...``)
    more = []
    for r in found.tolist():
        while r > 0 and r - 1 not in found and _text_only(df.iloc[r - 1]):
            r -= 1
            more.append(r)
    return np.union1d(found, np.array(more, dtype=int))


def _text_only(row: pd.Series) -> bool:
    """Whether a row of a log holds text and no number (a line of a preamble)."""
    return bool(row.notna().any() and pd.to_numeric(row, errors="coerce").isna().all())


def restarts_at(t) -> list[int]:
    """Where a log's time column ``t`` starts again (runs logged one after another into one
    file, each on its own clock): the positions (0-based, as ``DataFrame.iloc`` takes them) of
    the rows after a step back to before the middle of the run it ends, measured from that
    run's first time. A clock's glitch steps back by a few periods; a new run's clock starts
    near where the last one's did. Missing times (NaN) are skipped.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.identification import logs
    >>> t = np.r_[0.0:3.0:0.01, 0.0:2.0:0.01]  # a 3 s run, then a 2 s one on its own clock
    >>> logs.restarts_at(t)
    [300]
    >>> logs.restarts_at(np.r_[0.0, 0.01, 0.02, 0.015, 0.03])  # a glitch, not a restart
    []
    """
    t = np.asarray(t, dtype=float)
    timed = np.flatnonzero(np.isfinite(t))
    out, start = [], t[timed[0]] if timed.size else 0.0
    for k in np.flatnonzero(np.diff(t[timed]) <= 0):
        before, after = t[timed[k]], t[timed[k + 1]]
        if after < start + 0.5 * (before - start):
            out.append(int(timed[k + 1]))
            start = after
    return out


def sample_period(t, name: str, h: float | None = None) -> float:
    """The sampling period of a log's time column ``t``: the median of its steps, each within
    :data:`STEP_TOLERANCE` of it. With ``h`` given (a spec's period), the steps are held to
    ``h`` instead and their median to within 1 % of it.

    Raises
    ------
    InputError
        Naming ``name``'s ``time_s`` column, with the range of its steps.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.identification import logs
    >>> t = 0.01 * np.arange(100) + np.random.default_rng(0).uniform(-4e-4, 4e-4, 100)
    >>> round(logs.sample_period(t, "run.csv"), 3)  # a PC loop's jittered timestamps
    0.01
    >>> logs.sample_period(t, "run.csv", h=0.02)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.InputError: run.csv: time_s: expected samples every h = 0.02 s, ...
    """
    steps = np.diff(np.asarray(t, float))
    median = float(np.median(steps))
    period = median if h is None else h
    if np.max(np.abs(steps - period)) > STEP_TOLERANCE * period or abs(median - period) > (
        0.01 * period
    ):
        raise InputError(
            f"{name}: time_s",
            f"uniform sampling (each step within {STEP_TOLERANCE:.0%} of the median)"
            if h is None
            else f"samples every h = {h:g} s, the spec's period (each step within "
            f"{STEP_TOLERANCE:.0%}, the median within 1 %)",
            f"steps from {steps.min():.6g} to {steps.max():.6g} s",
        )
    return median
