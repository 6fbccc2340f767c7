"""Sequence search: the minimum over ``C(kappa) = K^kappa`` (eq. 2.41).

Sequences are enumerated in the order of the thesis's appendix
(``permutations``): lexicographic with subsystem 1 first, so that the
thesis's index ``l`` of ``C_l(kappa)`` is ``1 + sum_n i[n] N^(kappa-1-n)``
with 0-based ``i[n]``. For example ``C_53(6) = (2 2 1 2 1 1)``.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Iterable, Iterator, Sequence

from . import validation
from .errors import Infeasible
from .switched import SwitchedSystem
from .time_varying import PeriodicDesign, corollary_2_1, format_sequence

#: Costs within this relative distance of the minimum count as ties; ties go
#: to the lowest thesis index, as the appendix's strict ``Js < Jop`` does.
TIE_TOLERANCE = 1e-6


def sequences(N: int, kappa: int) -> Iterator[tuple[int, ...]]:
    """All of ``C(kappa)``, ``N**kappa`` sequences of 0-based indices, in thesis order."""
    N = validation.integer_at_least("N", N, 1)
    kappa = validation.integer_at_least("kappa", kappa, 1)
    return itertools.product(range(N), repeat=kappa)


def thesis_index(sequence: Sequence[int], N: int) -> int:
    """The 1-based index ``l`` of ``sequence`` in ``C(kappa)`` (thesis notation ``C_l(kappa)``)."""
    index = 0
    for i in sequence:
        index = index * N + int(i)
    return index + 1


@dataclass(frozen=True)
class Outcome:
    """One sequence of the search: a design, or the reason it has none."""

    sequence: tuple
    design: PeriodicDesign | None
    reason: str = ""

    @property
    def feasible(self) -> bool:
        return self.design is not None


@dataclass(frozen=True)
class SearchResult:
    """The minimum of Corollary 2.1 over ``C(kappa)``.

    Attributes
    ----------
    kappa : int
    best : PeriodicDesign
        The optimal sequence's design (lowest thesis index among ties).
    outcomes : tuple of Outcome
        Every sequence, in thesis order, with its cost or infeasibility reason.
    """

    kappa: int
    best: PeriodicDesign
    outcomes: tuple

    @property
    def n_feasible(self) -> int:
        return sum(o.feasible for o in self.outcomes)


def pick_best(designs: Iterable, N: int):
    """The design of least cost; ties within :data:`TIE_TOLERANCE` go to the lowest thesis index."""
    designs = list(designs)
    low = min(d.cost for d in designs)
    ties = [d for d in designs if d.cost <= low * (1 + TIE_TOLERANCE)]
    return min(ties, key=lambda d: thesis_index(d.sequence, N))


def corollary_2_1_search(system: SwitchedSystem, kappa: int, m: int = 0,
                         solver: str | None = None, selection: str = "solver",
                         progress: bool = False) -> SearchResult:
    """Solve Corollary 2.1 for every sequence of ``C(kappa)`` and keep the best (eq. 2.41).

    Non-stabilising sequences are pruned exactly (see
    :func:`coop.time_varying.corollary_2_1`) and reported with their reason.

    Raises
    ------
    Infeasible
        If no sequence of length ``kappa`` is feasible.
    """
    kappa = validation.integer_at_least("kappa", kappa, 1)
    seqs = list(sequences(system.N, kappa))
    if progress:
        from tqdm.auto import tqdm
        seqs = tqdm(seqs, desc=f"Cor. 2.1, kappa={kappa}", leave=False)
    outcomes = []
    for seq in seqs:
        try:
            outcomes.append(Outcome(seq, corollary_2_1(system, seq, m, solver, selection)))
        except Infeasible as exc:
            outcomes.append(Outcome(seq, None, exc.reason))
    feasible = [o.design for o in outcomes if o.feasible]
    if not feasible:
        raise Infeasible(f"Corollary 2.1, kappa={kappa}", "no sequence of C(kappa) is feasible")
    return SearchResult(kappa, pick_best(feasible, system.N), tuple(outcomes))


__all__ = ["sequences", "thesis_index", "corollary_2_1_search", "SearchResult", "Outcome",
           "format_sequence", "pick_best"]
