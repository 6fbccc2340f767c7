"""The thesis's published numbers, as transcribed in ``data/thesis-values.json``.

The file lives in the repository's ``data/`` folder (set ``COOP_DATA`` to use
another folder). Indices in it are 1-based, as in the thesis.

Numbers are written there **as printed** (``129.9``, ``127.691``, ``1.5212e4``), so that
:func:`printed` can recover how many digits the thesis gives and the ledger can take its
default tolerance from them: half a unit in the last printed digit.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from decimal import Decimal
from functools import lru_cache
from pathlib import Path

from coop.errors import InputError

__all__ = ["data_dir", "values", "Printed", "printed"]


def data_dir() -> Path:
    """The repository's ``data/`` folder (or ``$COOP_DATA``).

    Examples
    --------
    >>> from coop.reproduce.published import data_dir
    >>> (data_dir() / "thesis-values.json").is_file()
    True
    """
    env = os.environ.get("COOP_DATA")
    path = Path(env) if env else Path(__file__).resolve().parents[2] / "data"
    if not path.is_dir():
        raise InputError(
            "COOP_DATA",
            "the coop repository's data/ folder (run from a clone, or set COOP_DATA)",
            str(path),
        )
    return path


def _path() -> Path:
    path = data_dir() / "thesis-values.json"
    if not path.is_file():
        raise InputError(
            "data/thesis-values.json", "the transcribed thesis values", "missing file"
        )
    return path


@lru_cache(maxsize=None)
def values() -> dict:
    """All published values (the parsed ``thesis-values.json``), as floats and ints."""
    return json.loads(_path().read_text())


@dataclass(frozen=True)
class Printed:
    """A number as the thesis prints it: its value and its printed digits.

    ``Printed("127.691").half_unit == 0.0005``; ``Printed("1.5212e4").half_unit == 0.5``.

    Examples
    --------
    >>> from coop.reproduce.published import Printed
    >>> p = Printed("129.91")
    >>> p.value, p.half_unit  # half a unit of the last printed digit
    (129.91, 0.005)
    """

    text: str

    @property
    def _decimal(self) -> Decimal:
        return Decimal(self.text)

    @property
    def value(self) -> float:
        return float(self._decimal)

    @property
    def half_unit(self) -> float:
        """Half a unit in the last printed digit (absolute)."""
        return 0.5 * 10.0 ** self._decimal.as_tuple().exponent

    @property
    def relative_half_unit(self) -> float:
        """:attr:`half_unit` relative to the value (absolute for a printed zero)."""
        return self.half_unit / abs(self.value) if self.value != 0 else self.half_unit

    def __float__(self) -> float:
        return self.value

    def __str__(self) -> str:
        return self.text


def _wrap(node):
    if isinstance(node, dict):
        return {k: _wrap(v) for k, v in node.items()}
    if isinstance(node, list):
        return [_wrap(v) for v in node]
    if isinstance(node, (Decimal, int)) and not isinstance(node, bool):
        return Printed(str(node))
    return node


@lru_cache(maxsize=None)
def _printed_tree() -> dict:
    return _wrap(json.loads(_path().read_text(), parse_float=Decimal))


def printed(*keys):
    """The published value at ``keys`` as :class:`Printed` (lists stay lists).

    ``printed("chapter4_experiment", "table_4_1", "guaranteed_cost")[0]`` is ``Printed("4.1164")``.
    An index may be given as an int for a list.

    Examples
    --------
    >>> from coop.reproduce.published import printed
    >>> [p.text for p in printed("chapter2_example", "table_2_1", "guaranteed_cost_cor_2_1")][:2]
    ['129.9', '137.21']
    >>> printed("chapter9")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.InputError: data/thesis-values.json: expected an entry at ['chapter9'], got missing
    """
    node = _printed_tree()
    for depth, key in enumerate(keys):
        try:
            node = node[key]
        except (KeyError, IndexError, TypeError):
            raise InputError(
                "data/thesis-values.json", f"an entry at {list(keys[: depth + 1])}", "missing"
            ) from None
    return node
