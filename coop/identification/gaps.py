"""Logs with gaps: a real logger drops samples and leaves cells empty.

A rig's data logger that misses its deadline skips samples (the time column jumps by a few
periods), and one whose sensor read failed writes an empty cell, ``NA`` or ``nan``. The
identifications that fit short windows or segments with their own initial state (the whole
IP02, :mod:`coop.identification.cart_pendulum`; the suspension,
:mod:`coop.identification.suspension_fit`) need only stretches sampled uniformly and complete:
this module finds them, so that a log with gaps is fitted as the runs between its gaps, and no
window, filter or initial state reaches across one. Nothing is interpolated. The fits that take
each sample at its own time (a car's step, a free swing) need no stretches: they leave out the
rows with a missing value (:func:`complete`), as a dropped sample is left out.

A *gap* is a row with a missing value in any column, a time step longer than
``1 +`` :data:`~coop.identification.logs.STEP_TOLERANCE` times the log's period (the median of
its steps between complete rows), or a *restart*: the time column starting again, where runs
were logged one after another into one file, each on its own clock
(:func:`~coop.identification.logs.restarts_at`). A step shorter than the tolerance allows
is no gap: it is sampling that is not uniform, refused as before (by
:func:`~coop.identification.logs.sample_period` on each stretch).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from coop.errors import InputError
from coop.identification import logs

__all__ = ["Stretch", "stretches", "report", "split", "complete"]


@dataclass(frozen=True)
class Stretch:
    """Rows ``start`` to ``stop - 1`` (0-based, as ``DataFrame.iloc`` takes them) of
    a log: complete and with no dropped sample between them.

    Examples
    --------
    >>> from coop.identification.gaps import Stretch
    >>> Stretch(0, 200).rows  # data rows as error messages and the CSV's reader count them
    (1, 200)
    """

    start: int
    stop: int

    @property
    def rows(self) -> tuple[int, int]:
        """First and last data row, 1-based (the header is row 0)."""
        return self.start + 1, self.stop

    @property
    def size(self) -> int:
        """Samples in the stretch."""
        return self.stop - self.start


def stretches(df: pd.DataFrame, name: str) -> list[Stretch]:
    """The stretches of a log between its gaps (see the module), in order.

    Parameters
    ----------
    df : pandas.DataFrame
        The log as :func:`coop.identification.logs.read_columns` reads it with
        ``missing=True`` and ``restarts=True``: a ``time_s`` column, missing values as NaN.
    name : str
        The log's name, for the error.

    Returns
    -------
    list of Stretch
        One for a log without gaps; each of at least two complete rows.

    Raises
    ------
    InputError
        Naming ``name``'s ``time_s`` column when no two consecutive complete rows are left to
        tell the sampling period.

    Examples
    --------
    >>> import numpy as np
    >>> import pandas as pd
    >>> from coop.identification import gaps
    >>> t = 0.01 * np.r_[0:100, 103:200]  # three samples dropped after the 100th
    >>> x = np.ones(t.size)
    >>> x[150] = np.nan  # and one value missing
    >>> [s.rows for s in gaps.stretches(pd.DataFrame({"time_s": t, "x": x}), "run.csv")]
    [(1, 100), (101, 150), (152, 197)]
    """
    complete = df.notna().all(axis=1).to_numpy()
    t = df["time_s"].to_numpy(dtype=float)
    steps = np.diff(t)
    # consecutive complete rows in order: not across a missing value or a restart (a step back;
    # read_columns(..., restarts=True) refused any other)
    pairs = complete[1:] & complete[:-1] & (steps > 0)
    if not pairs.any():
        raise InputError(
            f"{name}: time_s",
            "two consecutive rows without a missing value (to tell the sampling period)",
            "none",
        )
    period = float(np.median(steps[pairs]))
    # a break before row i + 1: no pair there, or a step over the tolerance (samples dropped)
    breaks = ~pairs | (steps > (1 + logs.STEP_TOLERANCE) * period)
    edges = np.r_[0, np.flatnonzero(breaks) + 1, t.size]
    return [
        Stretch(int(lo), int(hi))
        for lo, hi in zip(edges[:-1], edges[1:])
        if complete[lo:hi].all() and hi - lo >= 2
    ]


def report(
    total: int,
    used: list[Stretch],
    left_out: list[tuple[Stretch, str]],
    restarts: Sequence[int] = (),
) -> dict:
    """What a command says of a log of ``total`` rows that it split at its gaps: the stretches
    it ``used``, those it ``left_out``, each with the reason, and the rows (0-based) at which
    its time column ``restarts`` (:func:`~coop.identification.logs.restarts_at`), as data rows.

    Examples
    --------
    >>> from coop.identification.gaps import Stretch, report
    >>> report(300, [Stretch(0, 100), Stretch(110, 300)], [(Stretch(101, 110), "too short")])
    ... # doctest: +NORMALIZE_WHITESPACE
    {'rows': 300, 'used': [[1, 100], [111, 300]],
     'left_out': [{'rows': [102, 110], 'reason': 'too short'}], 'rows_left_out': 10,
     'restarts': []}
    """
    return {
        "rows": total,
        "used": [list(s.rows) for s in used],
        "left_out": [{"rows": list(s.rows), "reason": why} for s, why in left_out],
        "rows_left_out": total - sum(s.size for s in used),
        "restarts": [i + 1 for i in restarts],
    }


def split(
    path: str | Path, kind: str, unusable: Callable[[pd.DataFrame], str | None], need: str
) -> tuple[list[tuple[str, pd.DataFrame]], dict]:
    """Read a log of ``kind`` (a key of :data:`~coop.identification.logs.KINDS`) as the
    stretches between its gaps that a fit can use.

    Parameters
    ----------
    path : str or Path
        The log.
    kind : str
        Its columns, as :func:`coop.identification.logs.read` takes them.
    unusable : callable
        Given a stretch's rows, why a fit cannot use them (too short, motionless), or ``None``.
    need : str
        What a usable stretch is, for the error when none is.

    Returns
    -------
    parts : list of (str, pandas.DataFrame)
        ``[(file name, rows)]`` for a log without gaps (taken whatever ``unusable`` says, so
        that its checks name the file as before); else each usable stretch, named
        ``"LOG rows FIRST-LAST"`` (data rows, 1-based).
    report : dict
        ``{}`` for a log without gaps, else :func:`report`.

    Raises
    ------
    InputError
        The log's own defects (:func:`~coop.identification.logs.read_columns`), or a log with
        gaps and no usable stretch, naming the file and the longest stretch.

    Examples
    --------
    >>> import tempfile
    >>> import numpy as np
    >>> from pathlib import Path
    >>> from coop.identification import gaps, logs
    >>> t = 0.01 * np.r_[0:300, 305:600]  # five samples dropped
    >>> path = logs.write(Path(tempfile.mkdtemp()) / "pendulum.csv",
    ...                   {"time_s": t, "pendulum_angle_rad": np.sin(t)}, "pendulum", {})
    >>> parts, said = gaps.split(path, "pendulum", lambda rows: None, "any stretch")
    >>> [name for name, _ in parts], said["used"]
    (['pendulum.csv rows 1-300', 'pendulum.csv rows 301-595'], [[1, 300], [301, 595]])
    """
    path = Path(path)
    df = logs.read_columns(path, logs.KINDS[kind], missing=True, restarts=True)
    parts = stretches(df, path.name)
    if len(parts) == 1 and parts[0].size == len(df):
        return [(path.name, df)], {}
    kept, left_out = [], []
    for s in parts:
        why = unusable(df.iloc[s.start : s.stop])
        if why is None:
            kept.append(s)
        else:
            left_out.append((s, why))
    if not kept:
        t = df.time_s.to_numpy()
        longest, why = max(left_out, key=lambda sw: sw[0].size, default=(Stretch(0, 1), ""))
        raise InputError(
            f"{path.name}: time_s",
            f"a stretch between the log's gaps (dropped samples, missing values, restarts) {need}",
            f"{len(parts)} stretches, the longest {longest.size} samples "
            f"({t[longest.stop - 1] - t[longest.start]:.3g} s, rows {longest.rows[0]}-"
            f"{longest.rows[1]})" + (f", left out: {why}" if why else ""),
        )
    named = [
        (f"{path.name} rows {s.rows[0]}-{s.rows[1]}", df.iloc[s.start : s.stop]) for s in kept
    ]
    return named, report(len(df), kept, left_out, df.attrs["restarts"])


def complete(path: str | Path, kind: str) -> tuple[pd.DataFrame, int]:
    """A log of ``kind``'s rows without a missing value, for a fit that takes each sample at its
    own time: a row left out is then one sample fewer, as a dropped sample is.

    Parameters
    ----------
    path : str or Path
        The log.
    kind : str
        Its columns, as :func:`coop.identification.logs.read` takes them.

    Returns
    -------
    rows : pandas.DataFrame
        The complete rows, in order.
    left_out : int
        How many rows had a missing value (an empty cell, ``NA``, ``nan``).

    Raises
    ------
    InputError
        The log's own defects (:func:`~coop.identification.logs.read_columns`), or fewer than 3
        complete rows, naming the file.

    Examples
    --------
    >>> import tempfile
    >>> import numpy as np
    >>> from pathlib import Path
    >>> from coop.identification import gaps, logs
    >>> a = np.sin(np.arange(10.0))
    >>> a[4] = np.nan  # a failed encoder read
    >>> columns = {"time_s": 0.01 * np.arange(10), "pendulum_angle_rad": a}
    >>> path = logs.write(Path(tempfile.mkdtemp()) / "swing.csv", columns, "pendulum", {})
    >>> rows, left_out = gaps.complete(path, "pendulum")
    >>> len(rows), left_out
    (9, 1)
    """
    df = logs.read_columns(path, logs.KINDS[kind], missing=True)
    keep = df.notna().all(axis=1).to_numpy()
    if keep.sum() < 3:
        raise InputError(
            f"{Path(path).name}: column time_s",
            "at least 3 rows without a missing value",
            f"{int(keep.sum())}",
        )
    return df[keep], int((~keep).sum())
