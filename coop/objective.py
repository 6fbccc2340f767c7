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

from typing import Literal, Sequence

import numpy as np

from coop.errors import InputError

__all__ = ["Cost", "COSTS", "check", "phase_costs", "reduce", "start_phases"]

#: The objective's type.
Cost = Literal["impulse", "average"]
#: Its values, the thesis's first.
COSTS = ("impulse", "average")


def check(value, field: str = "cost") -> str:
    """``value`` if it is one of :data:`COSTS`, else an :class:`InputError` naming ``field``.

    Examples
    --------
    >>> check("average")
    'average'
    >>> check("impluse")
    Traceback (most recent call last):
        ...
    coop.errors.InputError: cost: expected 'impulse' or 'average', got 'impluse'
    """
    if not isinstance(value, str) or value not in COSTS:
        raise InputError(field, " or ".join(map(repr, COSTS)), repr(value))
    return value


def phase_costs(H: np.ndarray, P: Sequence[np.ndarray]) -> list[float]:
    """The cost of an impulse through ``H`` at each phase: ``Tr(H' P[n] H)`` (as in eq. 4.25),
    every phase at once (the ``P[n]`` stacked: the same numbers to the last bit as one by one,
    and the periodic LQR's bounds take thousands of them).

    Examples
    --------
    >>> import numpy as np
    >>> phase_costs(np.eye(2), [np.eye(2), 2 * np.eye(2)])
    [2.0, 4.0]
    """
    if len(P) == 0:
        return []
    return np.trace(H.T @ np.stack(P) @ H, axis1=1, axis2=2).tolist()


def reduce(costs: Sequence[float], kind: str, field: str = "kind") -> float:
    """The objective's value from the per-phase costs: the first (the thesis's impulse at phase
    0) or their mean (``"average"``). The one place where the two objectives differ.

    Examples
    --------
    >>> reduce([2.0, 4.0], "impulse"), reduce([2.0, 4.0], "average")
    (2.0, 3.0)
    """
    if check(kind, field) == "impulse":
        return float(costs[0])
    return float(np.mean(costs))


def start_phases(kind: str, kappa: int) -> range:
    """The phases at which a simulated impulse starts: phase 0 for the thesis's cost, every
    phase for ``"average"`` (whose value is the mean over them).

    Examples
    --------
    >>> list(start_phases("impulse", 3)), list(start_phases("average", 3))
    ([0], [0, 1, 2])
    """
    return range(kappa) if check(kind, "kind") == "average" else range(1)
