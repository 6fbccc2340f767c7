"""The notebooks' parameters, checked before any work (papermill ``-p`` values arrive untyped).

Each chapter's first cell after its ``parameters`` cell calls :func:`check` with one validator per
parameter::

    globals().update(check(globals(), kappa=count, h=positive, kappas=list_of(count),
                           ledger_dir=folder))

A wrong value stops the notebook at once with one line naming the parameter, what was expected
and what was given (``notebook parameter kappa_sweep: expected a list of integers >= 1, got 5``),
instead of a ``TypeError`` twenty seconds in. A relative folder or file (``ledger_dir``) is
resolved against the project's ``notebooks/`` folder, where the defaults are written from, not
against the caller's working directory; an absolute one is kept.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from coop.errors import InputError
from coop.identification.logs import sha256

__all__ = [
    "NOTEBOOKS",
    "count",
    "at_least",
    "non_negative_int",
    "positive",
    "non_negative",
    "boolean",
    "text",
    "choice",
    "list_of",
    "containing",
    "optional",
    "folder",
    "holding",
    "file",
    "check",
    "shipped",
]

#: The folder relative paths are read from: the project's ``notebooks/`` (a source checkout),
#: else the working directory.
NOTEBOOKS = Path(__file__).resolve().parents[2] / "notebooks"


class _Bad(Exception):
    """A value that does not fit (internal: :func:`check` turns it into an InputError)."""


def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def count(v):
    """An integer >= 1.

    Examples
    --------
    >>> from coop.reproduce import parameters as P
    >>> P.check({"x": 3}, x=P.count)["x"]
    3
    >>> P.check({"x": 0}, x=P.count)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.InputError: notebook parameter x: expected ...
    """
    if not _is_int(v) or v < 1:
        raise _Bad("an integer >= 1")
    return v


def at_least(low: int, why: str = ""):
    """An integer >= ``low``: a period that another parameter (or the chapter) bounds below,
    such as ``kappa >= N``, with ``why`` in the message.

    Examples
    --------
    >>> from coop.reproduce import parameters as P
    >>> P.check({"k": 3}, k=P.at_least(3, "the cross-check runs N = 3"))["k"]
    3
    >>> P.check({"k": 2}, k=P.at_least(3, "the cross-check runs N = 3"))  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.InputError: notebook parameter k: expected an integer >= 3 (the cross-check ...
    """

    def validate(v):
        if not _is_int(v) or v < low:
            raise _Bad(f"an integer >= {low}" + (f" ({why})" if why else ""))
        return v

    return validate


def non_negative_int(v):
    """An integer >= 0 (a seed).

    Examples
    --------
    >>> from coop.reproduce import parameters as P
    >>> P.check({"x": 0}, x=P.non_negative_int)["x"]
    0
    >>> P.check({"x": -1}, x=P.non_negative_int)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.InputError: notebook parameter x: expected ...
    """
    if not _is_int(v) or v < 0:
        raise _Bad("an integer >= 0")
    return v


def positive(v):
    """A finite number > 0.

    Examples
    --------
    >>> from coop.reproduce import parameters as P
    >>> P.check({"x": 0.5}, x=P.positive)["x"]
    0.5
    >>> P.check({"x": 0}, x=P.positive)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.InputError: notebook parameter x: expected ...
    """
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
        raise _Bad("a finite number > 0")
    return float(v)


def non_negative(v):
    """A finite number >= 0.

    Examples
    --------
    >>> from coop.reproduce import parameters as P
    >>> P.check({"x": 0.0}, x=P.non_negative)["x"]
    0.0
    >>> P.check({"x": -0.5}, x=P.non_negative)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.InputError: notebook parameter x: expected ...
    """
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
        raise _Bad("a finite number >= 0")
    return float(v)


def boolean(v):
    """True or False.

    Examples
    --------
    >>> from coop.reproduce import parameters as P
    >>> P.check({"x": True}, x=P.boolean)["x"]
    True
    >>> P.check({"x": 'yes'}, x=P.boolean)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.InputError: notebook parameter x: expected ...
    """
    if not isinstance(v, bool):
        raise _Bad("True or False")
    return v


def text(v):
    """A non-empty string.

    Examples
    --------
    >>> from coop.reproduce import parameters as P
    >>> P.check({"x": '63%'}, x=P.text)["x"]
    '63%'
    >>> P.check({"x": 3}, x=P.text)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.InputError: notebook parameter x: expected ...
    """
    if not isinstance(v, str) or not v.strip():
        raise _Bad("a non-empty string")
    return v


def choice(*options):
    """One of ``options``.

    Examples
    --------
    >>> from coop.reproduce import parameters as P
    >>> P.check({"cost": "impluse"}, cost=P.choice("impulse", "average"))  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.InputError: notebook parameter cost: expected one of 'impulse', 'average', ...
    """

    def validate(v):
        if v not in options:
            raise _Bad("one of " + ", ".join(map(repr, options)))
        return v

    validate.__doc__ = "one of " + ", ".join(map(repr, options))
    return validate


def list_of(item):
    """A non-empty list whose every entry passes ``item``. A string written as a JSON list is
    read as that list: ``papermill -p kappas "[2, 3]"`` passes the string ``"[2, 3]"``.

    Examples
    --------
    >>> from coop.reproduce import parameters as P
    >>> P.check({"kappas": [2, 3]}, kappas=P.list_of(P.count))["kappas"]
    [2, 3]
    >>> P.check({"kappas": "[2, 3]"}, kappas=P.list_of(P.count))["kappas"]  # from papermill -p
    [2, 3]
    """

    def validate(v):
        if isinstance(v, str) and v.strip().startswith("["):
            try:
                v = json.loads(v)
            except ValueError:
                raise _Bad(f"{_entry_message(item)}, written as a JSON list") from None
        if not isinstance(v, (list, tuple)) or not v:
            raise _Bad(_entry_message(item))
        try:
            return [item(x) for x in v]
        except _Bad as exc:
            raise _Bad(f"a non-empty list, each entry {exc}") from None

    return validate


def containing(*options, why: str = ""):
    """A list (already checked by :func:`list_of`) that holds at least one of ``options``: the
    periods a later cell cannot do without, with ``why`` in the message.

    Examples
    --------
    >>> from coop.reproduce import parameters as P
    >>> P.check({"kappas": [2, 3]}, kappas=P.containing(3, 5))["kappas"]
    [2, 3]
    >>> P.check({"kappas": [4, 6]}, kappas=P.containing(3, 5, why="a fit"))  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.InputError: notebook parameter kappas: expected a list holding 3 or 5 (a fit), ...
    """

    def validate(v):
        if not any(o in v for o in options):
            raise _Bad(
                f"a list holding {' or '.join(map(str, options))}" + (f" ({why})" if why else "")
            )
        return v

    return validate


def _entry_message(item) -> str:
    try:
        item(object())
    except _Bad as exc:
        return f"a non-empty list, each entry {exc}"
    return "a non-empty list"


def optional(item):
    """``None`` or a value that passes ``item``.

    Examples
    --------
    >>> from coop.reproduce import parameters as P
    >>> P.check({"t_max": None}, t_max=P.optional(P.positive))["t_max"] is None
    True
    """

    def validate(v):
        if v is None:
            return None
        try:
            return item(v)
        except _Bad as exc:
            raise _Bad(f"None or {exc}") from None

    return validate


def _resolve(v) -> Path:
    if not isinstance(v, (str, Path)) or not str(v).strip():
        raise _Bad("a path (absolute, or relative to notebooks/)")
    path = Path(v).expanduser()
    if path.is_absolute():
        return path
    base = NOTEBOOKS if NOTEBOOKS.is_dir() else Path.cwd()
    return (base / path).resolve()


def folder(v):
    """A folder path; a relative one is resolved against the project's ``notebooks/``.

    Examples
    --------
    A relative folder is read from the project's ``notebooks/``, wherever papermill runs:

    >>> from coop.reproduce import parameters as P
    >>> P.check({"d": "../data"}, d=P.folder)["d"].endswith("data")
    True
    """
    return str(_resolve(v))


def holding(*patterns, each: int = 1):
    """A folder (as :func:`folder`) holding a file for each glob pattern (``each`` of them at
    least): a chapter's logs, named as the lab handout names them, so that a folder of one's own
    logs that lacks one is refused at once, listing what is missing. A pattern may be a tuple of
    alternatives (``coop.identification.logs.LOG_FILES``: a log in any format read).

    Examples
    --------
    >>> from coop.reproduce import parameters as P
    >>> P.check({"d": "../data/ip02"}, d=P.holding("pendulum_free.csv"))["d"].endswith("ip02")
    True
    >>> P.check({"d": "../data"}, d=P.holding("car_*.csv"))  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.InputError: notebook parameter d: expected a folder holding car_*.csv (missing: ...
    >>> real = "../data/real/ip02_dfki/converted"
    >>> P.check({"d": real}, d=P.holding(("*.csv", "*.mat"), each=2))["d"].endswith("converted")
    True
    >>> P.check({"d": "../data/ip02"}, d=P.holding("pendulum_*.csv", each=2))  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.InputError: notebook parameter d: expected a folder holding at least 2 files ...
    """

    def validate(v):
        path = _resolve(v)
        patterns_ = [p if isinstance(p, str) else " or ".join(p) for p in patterns]
        found = {said: len(_glob(path, p)) for said, p in zip(patterns_, patterns)}
        missing = [p if each == 1 else f"{p}: {n} found" for p, n in found.items() if n < each]
        if missing:
            many = "" if each == 1 else f"at least {each} files for each of "
            raise _Bad(
                f"a folder holding {many}{', '.join(patterns_)} (missing: {', '.join(missing)})"
            )
        return str(path)

    return validate


def file(v):
    """A file path, resolved like :func:`folder`.

    Examples
    --------
    >>> from coop.reproduce import parameters as P
    >>> P.check({"f": "../data/thesis-values.json"}, f=P.file)["f"].endswith("thesis-values.json")
    True
    """
    return str(_resolve(v))


def shipped(folder_, default, pattern: str | tuple = "*.csv") -> bool:
    """Whether ``folder_`` holds the files ``pattern`` (or any of a tuple of patterns) matches in
    ``default`` and no others, each the same to the byte (by name and SHA-256): the data a
    chapter's expectations were written for. Both paths are resolved like :func:`folder`.

    A chapter asserts what it expected of the logs it ships; with someone else's logs it shows
    the same rows, marked not binding (:class:`coop.reproduce.ledger.Ledger`), because a
    target written for one rig's runs is no statement about another's.

    Examples
    --------
    >>> from coop.reproduce import parameters as P
    >>> P.shipped("../data/ip02", "../data/ip02")
    True
    >>> P.shipped("../data/ip02", "../data/suspension")
    False
    """

    def contents(v) -> dict:
        return {p.name: sha256(p) for p in _glob(_resolve(v), pattern)}

    mine = contents(folder_)
    return bool(mine) and mine == contents(default)


def _glob(path: Path, pattern: str | tuple) -> list[Path]:
    """The files in ``path`` that ``pattern``, or any of a tuple of patterns, matches."""
    alternatives = (pattern,) if isinstance(pattern, str) else pattern
    return sorted({p for a in alternatives for p in path.glob(a) if p.is_file()})


def check(namespace: dict, **schema) -> dict:
    """The parameters named in ``schema``, read from ``namespace`` (the notebook's
    ``globals()``) and validated; returns them cleaned (paths resolved), for
    ``globals().update``.

    Raises
    ------
    InputError
        ``notebook parameter NAME``, what was expected, and the value given.

    Examples
    --------
    >>> from coop.reproduce import parameters as P
    >>> P.check({"kappa": 4, "trials": 50}, kappa=P.count, trials=P.count)
    {'kappa': 4, 'trials': 50}
    """
    out = {}
    for name, validate in schema.items():
        if name not in namespace:
            raise InputError(
                f"notebook parameter {name}",
                "a value (it is declared in the parameters cell)",
                "missing",
            )
        value = namespace[name]
        try:
            out[name] = validate(value)
        except _Bad as exc:
            raise InputError(
                f"notebook parameter {name}", str(exc), f"{value!r} ({type(value).__name__})"
            ) from None
    return out
