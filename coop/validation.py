"""Input validation: the lowest layer of ``coop``.

Every public function converts its inputs through these helpers, so that a
bad argument is reported with its name and with what was expected.
"""

from __future__ import annotations

from numbers import Integral, Real
from typing import Any

import numpy as np

from coop.errors import InputError

__all__ = [
    "instance",
    "matrix",
    "positive",
    "scales",
    "integer_at_least",
    "periods",
    "sequence",
    "state_space",
]


def _describe(value: Any) -> str:
    if isinstance(value, np.ndarray):
        return f"array of shape {value.shape}"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _entry_problem(value: list | tuple) -> str | None:
    """What keeps a nested list from being a numeric matrix, by position: a row of another
    length, an empty (``null``) entry, a boolean (YAML reads ``yes`` and ``on`` as true) or
    an entry that is not a number (a number written as text, as YAML reads ``1e-3``, is one).
    ``None`` if there is nothing (a long value's repr, cut, would hide where it is)."""
    if any(isinstance(r, np.ndarray) for r in value):
        return None  # rows that are arrays: numpy's conversion says what is wrong
    rows = list(value) if any(isinstance(r, (list, tuple)) for r in value) else [value]
    for i, r in enumerate(rows):
        if not isinstance(r, (list, tuple)):
            return f"row {i + 1} = {_describe(r)}, not a list of entries"
        if len(r) != len(rows[0]):
            return f"row {i + 1} with {len(r)} entries, row 1 with {len(rows[0])}"
    for i, r in enumerate(rows):
        for j, v in enumerate(r):
            at = f"entry ({i + 1}, {j + 1})" if len(rows) > 1 else f"entry {j + 1}"
            if v is None or isinstance(v, (bool, np.bool_, list, tuple)):
                return f"{at} = {_describe(v)}"
            if isinstance(v, complex):
                continue  # refused below, as complex
            try:
                float(v)
            except (TypeError, ValueError):
                return f"{at} = {_describe(v)}"
    return None


def matrix(
    name: str, value: Any, rows: int | None = None, cols: int | None = None, square: bool = False
) -> np.ndarray:
    """Return ``value`` as a finite 2-D float array, or raise :class:`InputError`.

    A 1-D input is read as a column vector when ``cols == 1`` (or when its
    length equals a required ``rows > 1``) and as a row otherwise. Scalars are 1 x 1 matrices.

    Parameters
    ----------
    name : str
        Name used in error messages.
    value : array_like
        The matrix.
    rows, cols : int, optional
        Required dimensions.
    square : bool
        Require a square matrix.

    Returns
    -------
    ndarray
        2-D, float.

    Raises
    ------
    InputError
        Naming ``name``: not numeric, complex, not 2-D, empty, non-finite, or the wrong shape.

    Examples
    --------
    >>> from coop.validation import matrix
    >>> matrix("B", [1.0, 2.0], rows=2)  # a 1-D input of the required length: a column
    array([[1.],
           [2.]])
    >>> matrix("A", [[1.0, float("nan")]])
    Traceback (most recent call last):
        ...
    coop.errors.InputError: A: expected finite entries, got NaN or infinite entries
    """
    if value is None:
        raise InputError(name, "a numeric matrix", "None")
    problem = _entry_problem(value) if isinstance(value, (list, tuple)) and value else None
    if problem:
        raise InputError(name, "a numeric matrix", problem)
    try:
        raw = np.asarray(value)
        if np.iscomplexobj(raw):
            raise InputError(name, "real entries", "complex entries")
        arr = np.array(raw, dtype=float)
    except (TypeError, ValueError) as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError(name, "a numeric matrix", _describe(value)) from None
    if arr.ndim == 0:
        arr = arr.reshape(1, 1)
    elif arr.ndim == 1:
        as_column = cols == 1 or (rows is not None and rows > 1 and arr.size == rows)
        arr = arr.reshape(-1, 1) if as_column else arr.reshape(1, -1)
    if arr.ndim != 2:
        raise InputError(name, "a 2-D matrix", f"{arr.ndim}-D array")
    if arr.size == 0:
        raise InputError(name, "a non-empty matrix", f"shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InputError(name, "finite entries", "NaN or infinite entries")
    if square and arr.shape[0] != arr.shape[1]:
        raise InputError(name, "a square matrix", f"shape {arr.shape}")
    if rows is not None and arr.shape[0] != rows:
        raise InputError(name, f"{rows} rows", f"shape {arr.shape}")
    if cols is not None and arr.shape[1] != cols:
        raise InputError(name, f"{cols} columns", f"shape {arr.shape}")
    return arr


def instance(name: str, value: Any, cls: type, source: str) -> Any:
    """``value`` if it is a ``cls`` (built by ``source``), else :class:`InputError` naming
    ``name``: the one check of every public function that takes a network, a switched system or
    a comparison.

    Examples
    --------
    >>> from coop.errors import InputError
    >>> from coop.validation import instance
    >>> instance("error", 1.5, InputError, "coop.errors")
    Traceback (most recent call last):
        ...
    coop.errors.InputError: error: expected a coop.InputError (from coop.errors), got float
    """
    if not isinstance(value, cls):
        raise InputError(name, f"a coop.{cls.__name__} (from {source})", type(value).__name__)
    return value


def scales(name: str, value: Any, n: int) -> np.ndarray:
    """``value`` as ``n`` finite, nonzero scales of a change of units ``x = diag(w) x~``, or
    :class:`InputError` naming ``name``.

    Examples
    --------
    >>> from coop.validation import scales
    >>> scales("t", [1e-3, 1.0], 2)
    array([0.001, 1.   ])
    >>> scales("t", [0.0, 1.0], 2)
    Traceback (most recent call last):
        ...
    coop.errors.InputError: t: expected 2 nonzero scales (x = diag(t) x~), got a zero scale
    """
    w = matrix(name, value).ravel()
    if w.size != n:
        raise InputError(name, f"{n} scales, one per state or input", f"{w.size}")
    if np.any(w == 0):
        raise InputError(name, f"{n} nonzero scales (x = diag({name}) x~)", "a zero scale")
    return w


def positive(name: str, value: Any) -> float:
    """Return ``value`` as a finite float > 0 (a sampling period, a step).

    Examples
    --------
    >>> from coop.validation import positive
    >>> positive("h", 1)
    1.0
    >>> positive("h", 0.0)
    Traceback (most recent call last):
        ...
    coop.errors.InputError: h: expected a finite number > 0, got 0.0
    """
    if isinstance(value, bool) or not isinstance(value, Real):
        raise InputError(name, "a positive number", _describe(value))
    value = float(value)
    if not np.isfinite(value) or value <= 0:
        raise InputError(name, "a finite number > 0", repr(value))
    return value


def integer_at_least(name: str, value: Any, minimum: int) -> int:
    """Return ``value`` as an int >= ``minimum`` (kappa >= 1, horizons).

    Examples
    --------
    >>> from coop.validation import integer_at_least
    >>> integer_at_least("kappa", 4, 1)
    4
    >>> integer_at_least("kappa", True, 1)  # a bool is not a count
    Traceback (most recent call last):
        ...
    coop.errors.InputError: kappa: expected an integer >= 1, got True
    """
    if isinstance(value, bool) or not isinstance(value, Integral):
        raise InputError(name, f"an integer >= {minimum}", _describe(value))
    if value < minimum:
        raise InputError(name, f"an integer >= {minimum}", repr(value))
    return int(value)


def periods(name: str, value: Any) -> list[int]:
    """One period or several: an int ``kappa >= 1``, or an iterable of them (``range(2, 7)``),
    as a non-empty list.

    Examples
    --------
    >>> from coop.validation import periods
    >>> periods("kappa", 4), periods("kappa", range(2, 5))
    ([4], [2, 3, 4])
    """
    if isinstance(value, Integral) and not isinstance(value, bool):
        values = [value]
    else:
        try:
            values = list(value)
        except TypeError:
            raise InputError(
                name, "an integer >= 1 or an iterable of them (e.g. range(2, 7))", _describe(value)
            ) from None
        if not values:
            raise InputError(name, "at least one period", "none")
    return [integer_at_least(name, v, 1) for v in values]


def sequence(name: str, value: Any, n_modes: int) -> tuple[int, ...]:
    """Return a switching sequence of 0-based mode indices.

    ``value`` holds 0-based indices in ``range(n_modes)``; it must be
    non-empty. (The command line converts the thesis's 1-based indices.)

    Examples
    --------
    >>> from coop.validation import sequence
    >>> sequence("sequence", [0, 1, 1], 2)
    (0, 1, 1)
    >>> sequence("sequence", [1, 2], 2)
    Traceback (most recent call last):
        ...
    coop.errors.InputError: sequence: expected indices in 0..1, got 2
    """
    try:
        seq = tuple(int(v) for v in value)
    except (TypeError, ValueError):
        raise InputError(name, "a sequence of integers", _describe(value)) from None
    if not seq:
        raise InputError(name, "a non-empty sequence", "an empty one")
    bad = [v for v in seq if not 0 <= v < n_modes]
    if bad:
        raise InputError(name, f"indices in 0..{n_modes - 1}", f"{bad[0]}")
    return seq


def state_space(name: str, value: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Unpack a ``control.StateSpace`` (or a 4-tuple) into finite arrays.

    Each matrix is checked by :func:`matrix` against the others' sizes, and named
    ``name.A`` ... ``name.D`` in an error.

    Examples
    --------
    >>> from coop.validation import state_space
    >>> [M.shape for M in state_space("plant", ([[0.0]], [[1.0]], [[1.0], [0.0]], [[0.0], [1.0]]))]
    [(1, 1), (1, 1), (2, 1), (2, 1)]
    >>> state_space("plant", ([[0.0]], [[1.0]], [[1.0]], [[0.0, 1.0]]))
    Traceback (most recent call last):
        ...
    coop.errors.InputError: plant.D: expected 1 columns, got shape (1, 2)
    """
    if all(hasattr(value, attr) for attr in ("A", "B", "C", "D")):
        A, B, C, D = value.A, value.B, value.C, value.D
    elif isinstance(value, (tuple, list)) and len(value) == 4:
        A, B, C, D = value
    else:
        raise InputError(name, "a control.StateSpace or a tuple (A, B, C, D)", _describe(value))
    A = matrix(f"{name}.A", A, square=True)
    n = A.shape[0]
    B = matrix(f"{name}.B", B, rows=n)
    C = matrix(f"{name}.C", C, cols=n)
    D = matrix(f"{name}.D", D, rows=C.shape[0], cols=B.shape[1])
    return A, B, C, D
