"""Switching rules for the switched system (2.23).

A rule is a callable ``rule(n, x) -> i`` returning the 0-based subsystem
that is active at step ``n`` given the state ``x[n]``. Ties go to the lowest
index, as MATLAB's ``min`` in the thesis's appendix does.
"""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from coop import validation
from coop.errors import InputError
from coop.switched.system import SwitchedSystem

__all__ = ["Rule", "periodic", "state_dependent", "min_type"]

Rule = Callable[[int, np.ndarray], int]


def periodic(sequence: Sequence[int], n_modes: int | None = None) -> Rule:
    """The periodic rule ``sigma_P[n] = i[k(n)]`` with ``k(n) = n mod kappa``.

    Parameters
    ----------
    sequence : sequence of int
        0-based indices ``i[0], ..., i[kappa-1]``.
    n_modes : int, optional
        The number of subsystems (default: the largest index + 1).

    Returns
    -------
    callable
        ``rule(n, x) -> i``.

    Examples
    --------
    >>> from coop.switched.rules import periodic
    >>> rule = periodic((1, 0, 0))
    >>> [rule(n, None) for n in range(5)]
    [1, 0, 0, 1, 0]
    """
    seq = validation.sequence("sequence", sequence, n_modes or (max(sequence) + 1))
    kappa = len(seq)

    def rule(n: int, x: np.ndarray) -> int:
        return seq[n % kappa]

    rule.__doc__ = f"periodic rule over {seq}"
    return rule


def state_dependent(system: SwitchedSystem, P: Sequence[np.ndarray]) -> Rule:
    """The state-dependent rule of eq. (2.36).

    ``sigma(x[n]) = argmin_i x[n]' (A_i' P[k(n)+1] A_i + C_i' C_i) x[n]``,
    with ``P[kappa] = P[0]``. ``P`` is a Corollary 2.1 certificate.

    Parameters
    ----------
    system : SwitchedSystem
    P : sequence of ndarray
        ``P[0], ..., P[kappa-1]``.

    Returns
    -------
    callable
        ``rule(n, x) -> i``.

    Raises
    ------
    InputError
        If ``P`` is empty.

    Examples
    --------
    By Theorem 2.3 the rule does no worse than the periodic one it is built from:

    >>> from coop.examples import chapter2_example
    >>> from coop.switched import rules, simulate, time_varying
    >>> system = chapter2_example()
    >>> d = time_varying.corollary_2_1(system, (1, 0))
    >>> rule = rules.state_dependent(system, d.P)
    >>> simulate.h2_cost(system, rule, 200) <= d.exact_cost * (1 + 1e-9)
    True
    """
    kappa = len(P)
    if kappa == 0:
        raise InputError("P", "at least one Lyapunov matrix")
    # M[k][i] = A_i' P[k+1] A_i + C_i' C_i, precomputed for every phase k.
    M = [
        [A.T @ P[(k + 1) % kappa] @ A + C.T @ C for A, C in zip(system.A, system.C)]
        for k in range(kappa)
    ]

    def rule(n: int, x: np.ndarray) -> int:
        return int(np.argmin([x @ Mi @ x for Mi in M[n % kappa]]))

    return rule


def min_type(P: Sequence[np.ndarray]) -> Rule:
    """The min-type rule of Theorem 2.2, eq. (2.28): ``sigma(x) = argmin_i x' P_i x``.

    Parameters
    ----------
    P : sequence of ndarray
        ``P_1, ..., P_N``.

    Returns
    -------
    callable
        ``rule(n, x) -> i`` (0-based; ties to the first).

    Raises
    ------
    InputError
        If ``P`` is empty.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.switched.rules import min_type
    >>> min_type([np.diag([1.0, 3.0]), np.diag([2.0, 1.0])])(0, np.array([0.0, 1.0]))
    1
    """
    if len(P) == 0:
        raise InputError("P", "one Lyapunov matrix per subsystem")

    def rule(n: int, x: np.ndarray) -> int:
        return int(np.argmin([x @ Pi @ x for Pi in P]))

    return rule
