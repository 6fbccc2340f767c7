"""The cost objective: one type, checked in one place.

``"impulse"``
    The thesis's cost: an impulse ``eta_i[0] = [H_i; 0]`` at phase 0 (eqs. 4.25, 4.28).
``"average"``
    The mean over the kappa phases of an impulse at each phase: the per-step average of ``z'z``
    under unit white noise through ``H`` (beyond the thesis; it does not depend on the rotation
    of the sequence).

Every function that takes an objective (``cost=`` in the design entry points and the JSON,
``kind=`` in the cost evaluators) validates it with :func:`check`, so a misspelt ``"impluse"`` is
an :class:`~coop.errors.InputError` everywhere, never silently one objective or the other.
"""
from __future__ import annotations

from typing import Literal

from coop.errors import InputError

__all__ = ["Cost", "COSTS", "check"]

#: The objective's type.
Cost = Literal["impulse", "average"]
#: Its values, the thesis's first.
COSTS = ("impulse", "average")


def check(value, field: str = "cost") -> str:
    """``value`` if it is one of :data:`COSTS`, else an :class:`InputError` naming ``field``."""
    if not isinstance(value, str) or value not in COSTS:
        raise InputError(field, " or ".join(map(repr, COSTS)), repr(value))
    return value
