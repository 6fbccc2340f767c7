"""Switching sequences ``C(kappa) = K^kappa``, shared by chapters 2 and 4.

Sequences are enumerated in the order of the thesis's appendix (``permutations``):
lexicographic with subsystem 1 first, so that the thesis's index ``l`` of ``C_l(kappa)`` is
``1 + sum_n i[n] N^(kappa-1-n)`` with 0-based ``i[n]``. For example ``C_53(6) = (2 2 1 2 1 1)``.

Inside the library sequences are 0-based tuples; they become 1-based only for display
(:func:`coop.one_based`, :func:`format_sequence`; :func:`zero_based` reads a printed one), as the
thesis, the CLI and the book write them.
"""

from __future__ import annotations

import itertools
from typing import Iterator, Sequence

import numpy as np

from coop import validation
from coop.errors import Infeasible, InputError, OutOfMemory, SolverFailure

__all__ = [
    "TIE_TOLERANCE",
    "MAX_SEQUENCES",
    "format_sequence",
    "one_based",
    "sequences",
    "enumerable",
    "thesis_index",
    "zero_based",
    "ties",
    "within_tie",
    "best_of",
    "contenders",
    "no_sequence",
    "sweep",
    "unserved",
    "require_served",
    "require_serves_all",
    "require_period_serves_all",
]

#: Costs within this relative distance of the minimum count as ties; ties go
#: to the lowest thesis index, as the appendix's strict ``Js < Jop`` does.
TIE_TOLERANCE = 1e-6
#: Most sequences an exhaustive search may enumerate (each costs an SDP): checked before any is
#: listed, so that a long period is refused at once instead of filling the memory.
MAX_SEQUENCES = 1_000_000


def enumerable(N: int, kappas, field: str = "kappa") -> int:
    """The number of sequences in ``C(kappa)`` over all ``kappas``, or :class:`InputError`
    naming ``field`` when it exceeds :data:`MAX_SEQUENCES`.

    Examples
    --------
    >>> from coop.sequences import enumerable
    >>> enumerable(2, range(2, 8))  # Table 4.1's sweep: 4 + 8 + ... + 128
    252
    >>> enumerable(6, [12])  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.InputError: kappa: expected at most 1000000 sequences ...
    """
    total = 0
    for kappa in kappas:
        total += N**kappa
        if total > MAX_SEQUENCES:
            raise InputError(
                field,
                f"at most {MAX_SEQUENCES} sequences to enumerate (N^kappa summed over "
                "kappa; each is an SDP)",
                f"{N}^{kappa} = {N**kappa:.3g} at kappa = {kappa}",
            )
    return total


def sequences(N: int, kappa: int) -> Iterator[tuple[int, ...]]:
    """All of ``C(kappa)``, ``N**kappa`` sequences of 0-based indices, in thesis order.

    Examples
    --------
    >>> from coop.sequences import sequences
    >>> list(sequences(2, 2))
    [(0, 0), (0, 1), (1, 0), (1, 1)]
    """
    N = validation.integer_at_least("N", N, 1)
    kappa = validation.integer_at_least("kappa", kappa, 1)
    return itertools.product(range(N), repeat=kappa)


def thesis_index(sequence: Sequence[int], N: int) -> int:
    """The 1-based index ``l`` of ``sequence`` in ``C(kappa)`` (thesis notation ``C_l(kappa)``).

    Examples
    --------
    >>> from coop.sequences import thesis_index, zero_based
    >>> thesis_index(zero_based((2, 2, 1, 2, 1, 1)), 2)  # the module docstring's C_53(6)
    53
    """
    index = 0
    for i in sequence:
        index = index * N + int(i)
    return index + 1


def _indices(sequence, field: str) -> list[int]:
    """The integer entries of ``sequence``, or an :class:`InputError` naming ``field``."""
    if isinstance(sequence, (str, bytes)) or not hasattr(sequence, "__iter__"):
        raise InputError(field, "a sequence of integer indices", type(sequence).__name__)
    out = []
    for i in sequence:
        integral = isinstance(i, (int, np.integer)) or (
            isinstance(i, (float, np.floating)) and float(i).is_integer()
        )
        if isinstance(i, (bool, np.bool_)) or not integral:
            raise InputError(field, "integer indices", repr(i))
        out.append(int(i))
    return out


def one_based(sequence: Sequence[int]) -> list[int]:
    """A 0-based sequence as the thesis writes it (plants and subsystems numbered from 1).

    Parameters
    ----------
    sequence : sequence of int
        0-based indices, as the library uses them.

    Returns
    -------
    list of int

    Raises
    ------
    InputError
        If an entry is not a non-negative integer.

    Examples
    --------
    >>> import coop
    >>> coop.one_based((0, 1, 0, 1))
    [1, 2, 1, 2]
    """
    return [i + 1 for i in _indices(sequence, "sequence")]


def zero_based(sequence: Sequence[int]) -> tuple[int, ...]:
    """A sequence as the thesis prints it (numbered from 1), as the library holds it: 0-based.

    Examples
    --------
    >>> from coop.sequences import zero_based
    >>> zero_based([1, 2, 2])
    (0, 1, 1)
    """
    return tuple(i - 1 for i in _indices(sequence, "sequence"))


def format_sequence(sequence: Sequence[int]) -> str:
    """The thesis's 1-based notation, e.g. ``(2 2 1 2 1 1)``.

    Examples
    --------
    >>> from coop.sequences import format_sequence
    >>> format_sequence((1, 1, 0, 1, 0, 0))
    '(2 2 1 2 1 1)'
    """
    return "(" + " ".join(map(str, one_based(sequence))) + ")"


def within_tie(cost: float, low: float) -> bool:
    """Whether ``cost`` ties the minimum ``low``: within :data:`TIE_TOLERANCE` of it.

    Examples
    --------
    >>> from coop.sequences import within_tie
    >>> within_tie(1.0 + 1e-7, 1.0), within_tie(1.0 + 1e-5, 1.0)
    (True, False)
    >>> within_tie(-1e-12, -1e-12)  # a zero cost, as a solver returns it
    True
    """
    return cost <= low + TIE_TOLERANCE * abs(low)  # abs: a zero cost solved as -1e-12 ties itself


def ties(items, cost):
    """The items whose ``cost(item)`` ties the least (:func:`within_tie`), in their order.

    Examples
    --------
    >>> from coop.sequences import ties
    >>> ties([3.0, 1.0, 1.0 + 1e-9, 2.0], float)
    [1.0, 1.000000001]
    """
    items = list(items)
    low = min(cost(x) for x in items)
    return [x for x in items if within_tie(cost(x), low)]


def best_of(items, cost, tiebreak):
    """The item of least ``cost``; among ties (:func:`within_tie`), the least ``tiebreak``.

    The one tie rule of every search: the thesis's appendix keeps the first sequence it meets
    with a strictly lower cost, so ties go to the lowest thesis index (and, across periods, to
    the shorter period).

    Examples
    --------
    >>> best_of([("b", 1.0), ("a", 1.0 + 1e-9), ("c", 0.5 + 1.0)], lambda x: x[1],
    ...         lambda x: x[0])
    ('a', 1.000000001)
    """
    return min(ties(items, cost), key=tiebreak)


def contenders(kept: list, item, cost) -> list:
    """``kept`` after meeting ``item``, for a search that meets its items in tie-break order and
    keeps only those :func:`best_of` could still choose: an item at or above an earlier one's
    cost loses every tie to it, and one no longer tied with the least cost can never be chosen.
    ``best_of(kept, cost, order)`` at the end is ``best_of`` over every item met, while memory
    holds only the near-ties.

    Examples
    --------
    >>> from coop.sequences import best_of, contenders
    >>> kept = []
    >>> for item in [("a", 1.0), ("b", 1.5), ("c", 1.0 - 1e-9), ("d", 0.5)]:
    ...     kept = contenders(kept, item, lambda x: x[1])
    ...     print([name for name, _ in kept])
    ['a']
    ['a']
    ['a', 'c']
    ['d']
    """
    if kept and cost(item) >= cost(kept[-1]):  # kept[-1] is the least so far
        return kept
    return [k for k in kept if within_tie(cost(k), cost(item))] + [item]


def no_sequence(problem: str, detail: str, undecided: bool) -> Infeasible | SolverFailure:
    """The error of a search that found no feasible sequence (chapters 2 and 4, every engine):
    :class:`~coop.errors.Infeasible` when every sequence's failure was proved, else
    :class:`~coop.errors.SolverFailure` ``'undecided'`` (the solver left some open, which
    proves nothing).

    Examples
    --------
    >>> from coop.sequences import no_sequence
    >>> print(no_sequence("Theorem 4.2, kappa=2", " (2 SDPs failed)", False))
    Theorem 4.2, kappa=2: infeasible (no sequence is feasible (2 SDPs failed))
    >>> no_sequence("Theorem 4.2, kappa=2", "", True).status
    'undecided'
    """
    if undecided:
        return SolverFailure(problem, "undecided", f"no sequence is proved feasible{detail}")
    return Infeasible(problem, f"no sequence is feasible{detail}")


def sweep(periods, solve, stop=lambda result: False):
    """``solve`` each of ``periods`` in turn, as every sweep over kappa does (chapters 2 and 4).

    A period without a result (:class:`~coop.errors.Infeasible`,
    :class:`~coop.errors.SolverFailure`, or :class:`~coop.errors.OutOfMemory`: a longer period
    poses more LMIs, so a shorter one may fit where it does not) is recorded and the sweep goes
    on; when no period has one, the first period's error is raised. Ctrl-C, or a result for
    which ``stop`` is true (an interrupted period's partial result), ends the sweep with what
    was found; before any result the interrupt propagates.

    Returns
    -------
    results : list
        The periods' results, in order.
    failed : list of (period, error)
        The periods without one.
    interrupted : bool
        Whether the sweep ended early.

    Examples
    --------
    >>> from coop.errors import Infeasible
    >>> from coop.sequences import sweep
    >>> def solve(kappa):
    ...     if kappa < 2:
    ...         raise Infeasible("Theorem 4.2", "kappa < N")
    ...     return kappa
    >>> results, failed, interrupted = sweep([1, 2, 3], solve)
    >>> results, [(k, e.reason) for k, e in failed], interrupted
    ([2, 3], [(1, 'kappa < N')], False)
    """
    results, failed = [], []
    try:
        for period in periods:
            try:
                found = solve(period)
            except (Infeasible, SolverFailure, OutOfMemory) as exc:
                failed.append((period, exc))
                continue
            results.append(found)
            if stop(found):
                return results, failed, True
    except KeyboardInterrupt:
        if not results:
            raise
        return results, failed, True
    if not results and failed:
        raise failed[0][1]
    return results, failed, False


def unserved(sequence: Sequence[int], N: int) -> tuple[int, ...]:
    """The plants (0-based) that ``sequence`` never serves: each holds its input forever, whose
    eigenvalue 1 never decays, so no such sequence has a finite cost (eq. 4.14 with
    ``delta = 0`` at every step).

    Examples
    --------
    >>> unserved((0, 0, 2), 3)
    (1,)
    """
    present = set(int(j) for j in sequence)
    return tuple(i for i in range(N) if i not in present)


def require_serves_all(field: str, sequence: Sequence[int], N: int) -> None:
    """An :class:`~coop.errors.InputError` naming ``field`` if the (0-based) ``sequence``, as
    given by a user or a file, leaves a plant unserved (:func:`unserved`); the plants are named
    1-based, as the user writes them.

    Examples
    --------
    >>> from coop.sequences import require_serves_all
    >>> require_serves_all("--sequence", (0, 1, 0), 2)  # both served: nothing happens
    >>> require_serves_all("--sequence", (0, 0), 2)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.InputError: --sequence: expected a sequence that serves every plant, got...
    """
    missing = one_based(unserved(sequence, N))
    if missing:
        raise InputError(
            field,
            "a sequence that serves every plant",
            f"plant(s) {missing} never served (their held inputs never decay)",
        )


def require_served(pattern: Sequence[bool], what: str, plant: str = "the plant") -> None:
    """Raise :class:`~coop.errors.Infeasible` naming ``plant`` if its service ``pattern`` has no
    served step (see :func:`unserved`).

    Examples
    --------
    >>> from coop.sequences import require_served
    >>> require_served([True, False], "Theorem 4.2")  # served once: nothing happens
    >>> require_served([False, False], "Theorem 4.2", "plant 2")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.Infeasible: Theorem 4.2: ...plant 2 is never served...
    """
    if not any(bool(s) for s in pattern):
        raise Infeasible(
            what, f"{plant} is never served, so its held input never decays (no finite cost)"
        )


def require_period_serves_all(N: int, kappa: int, field: str = "kappa") -> int:
    """``kappa`` if a sequence of that length can serve each of ``N`` plants (``kappa >= N``), else
    an :class:`~coop.errors.InputError` naming ``field``.

    Examples
    --------
    >>> from coop.sequences import require_period_serves_all
    >>> require_period_serves_all(2, 4)
    4
    >>> require_period_serves_all(3, 2)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.InputError: kappa: expected kappa >= N = 3, ...
    """
    if kappa < N:
        raise InputError(
            field, f"kappa >= N = {N}, so that a sequence can serve every plant", f"{kappa}"
        )
    return kappa
