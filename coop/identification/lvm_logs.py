"""Logs written by LabVIEW: an LVM file (``Write To Measurement File``) read as a table.

An LVM file is text: a file header (``LabVIEW Measurement``, the separator and the decimal
separator), then one segment or more, each a segment header (``Channels``, ``X0``,
``Delta_X``, ...) ending ``***End_of_Header***``, a line naming the columns (``X_Value``, the
channels as they were named in LabVIEW, ``Comment``) and the samples. :func:`read` joins the
segments into one table whose time column is ``X_Value`` (in seconds) or, where the file has no
X column, ``X0 + k Delta_X``; :func:`coop.identification.logs.read_columns` reads the channels'
names as it reads a CSV header (``Cart Position (m)``), and checks the samples as it checks a
CSV's. A file with one X column per channel (``X_Columns`` ``Multi``) is refused, saying how
to write it.
"""

from __future__ import annotations

import io
import re
from pathlib import Path

import numpy as np
import pandas as pd

from coop.errors import InputError

__all__ = ["read"]

#: How the time column is named in the table :func:`read` returns (read as ``time_s``).
TIME = "time [s]"
_END = "***End_of_Header***"


def read(path: str | Path) -> pd.DataFrame | None:
    """The samples of the LVM file at ``path`` as one table (its segments joined), the time
    column first as :data:`TIME`, or None when the file is not an LVM file.

    Raises
    ------
    InputError
        Naming the file: a file header or a segment without ``***End_of_Header***``, one X
        column per channel, a ``Delta_X`` that is not a positive number where the file has no
        X column, or samples that do not read as numbers.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from coop.identification import lvm_logs
    >>> path = Path(tempfile.mkdtemp()) / "run.lvm"
    >>> _ = path.write_text("LabVIEW Measurement\\t\\nSeparator\\tTab\\nDecimal_Separator\\t,\\n"
    ...     "X_Columns\\tNo\\n***End_of_Header***\\t\\n\\nChannels\\t1\\t\\nX0\\t0\\t\\n"
    ...     "Delta_X\\t0,01\\t\\n***End_of_Header***\\t\\nCart Position (m)\\tComment\\n"
    ...     "0,5\\n0,25\\n")
    >>> lvm_logs.read(path)
       time [s]  Cart Position (m)
    0      0.00               0.50
    1      0.01               0.25
    """
    path = Path(path)
    with path.open("rb") as f:
        if not f.read(32).lstrip(b"\xef\xbb\xbf").startswith(b"LabVIEW Measurement"):
            return None
    lines = path.read_bytes().decode("cp1252", errors="replace").splitlines()
    ends = [i for i, line in enumerate(lines) if line.startswith(_END)]
    if len(ends) < 2:
        raise InputError(
            str(path), "an LVM file header and a segment, each ending " + _END, "no segment"
        )
    keys = _keys(lines[: ends[0]])
    sep = "," if keys.get("Separator", "Tab").lower() == "comma" else "\t"
    decimal = keys.get("Decimal_Separator", ".") or "."
    if keys.get("X_Columns", "One").lower() == "multi":
        raise InputError(
            f"{path.name}: X_Columns",
            "One or No (one time column for every channel)",
            "Multi (write the channels with one X column, or none)",
        )
    parts = []
    for k, end in enumerate(ends[1:], 1):
        opens = [i for i in range(ends[k - 1] + 1, end) if _opens(lines[i])]
        seg = _keys(lines[opens[-1] if opens else ends[k - 1] + 1 : end])
        stop = next(
            (i for i in range(end + 2, len(lines)) if _opens(lines[i]) or lines[i] == _END),
            len(lines),
        )
        names = lines[end + 1] if end + 1 < len(lines) else ""
        body = "\n".join(line for line in [names, *lines[end + 2 : stop]] if line.strip())
        try:
            part = pd.read_csv(io.StringIO(body), sep=sep, decimal=decimal, index_col=False)
        except Exception as exc:  # pandas' ParserError, EmptyDataError, ...
            said = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            fields = re.search(r"Expected (\d+) fields in line (\d+), saw (\d+)", said)
            if fields:  # a row longer than the names: a corrupt line
                want, row, saw = fields.groups()
                said = (
                    f"{saw} fields in its sample {int(row) - 1}, where its names line has {want}"
                )
            raise InputError(
                f"{path.name}: segment {k}", "samples under its names", said
            ) from None
        part = part.drop(columns=[c for c in part.columns if str(c).strip() == "Comment"])
        if "X_Value" in part.columns:
            part = part.rename(columns={"X_Value": TIME})
        else:
            part.insert(0, TIME, _x(seg, len(part), decimal, f"{path.name}: segment {k}"))
        parts.append(part)
    table = pd.concat(parts, ignore_index=True)
    return table[[TIME, *[c for c in table.columns if c != TIME]]]


def _opens(line: str) -> bool:
    """Whether a line is the first of a segment header."""
    return line.startswith("Channels")


def _keys(lines: list[str]) -> dict:
    """The ``key<TAB>value`` lines of a header, first value of each (one per channel after)."""
    out = {}
    for line in lines:
        cells = line.split("\t" if "\t" in line else ",")
        if cells and cells[0].strip() and len(cells) > 1:
            out.setdefault(cells[0].strip(), cells[1].strip())
    return out


def _x(segment: dict, n: int, decimal: str, where: str) -> np.ndarray:
    """The times ``X0 + k Delta_X`` of a segment's ``n`` samples (a file without an X column)."""
    try:
        x0, dx = (float(segment.get(k, "").replace(decimal, ".")) for k in ("X0", "Delta_X"))
    except ValueError:
        x0 = dx = float("nan")
    if not (np.isfinite(x0) and np.isfinite(dx) and dx > 0):
        raise InputError(
            f"{where}: Delta_X",
            "a positive sampling period (the file has no X column)",
            repr(segment.get("Delta_X")),
        )
    return x0 + dx * np.arange(n)
