"""Sequence search: the minimum of Corollary 2.1 over ``C(kappa) = K^kappa`` (eq. 2.41).

The sequences, their order and the thesis's index are in :mod:`coop.sequences`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

from coop import validation
from coop.errors import Infeasible, SolverFailure
from coop.sequences import best_of, enumerable, no_sequence, one_based, sequences, thesis_index
from coop.switched.system import SwitchedSystem
from coop.switched.time_varying import PeriodicDesign, corollary_2_1


@dataclass(frozen=True)
class Outcome:
    """One sequence of the search: a design, or the reason it has none.

    Examples
    --------
    >>> from coop.examples import chapter2_example
    >>> from coop.switched.best_sequence import corollary_2_1_search
    >>> outcomes = corollary_2_1_search(chapter2_example(), 2).outcomes
    >>> [(o.sequence, o.feasible) for o in outcomes][:2]
    [((0, 0), False), ((0, 1), True)]
    """

    sequence: tuple
    design: PeriodicDesign | None
    reason: str = ""
    undecided: bool = False  # the solver failed: neither a design nor proved infeasible

    @property
    def feasible(self) -> bool:
        return self.design is not None


@dataclass(frozen=True)
class SwitchedSearchResult:
    """The minimum of Corollary 2.1 over ``C(kappa)`` (what :func:`corollary_2_1_search`
    returns; the design search's is :class:`coop.cooperative.dp.SearchResult`).

    Examples
    --------
    >>> import coop
    >>> from coop.examples import chapter2_example
    >>> r = coop.corollary_2_1_search(chapter2_example(), 2)
    >>> r.kappa, r.n_feasible, len(r.outcomes)
    (2, 2, 4)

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

    @property
    def unresolved(self) -> tuple:
        """The sequences the solver left undecided: any of them might beat :attr:`best` (there
        is no lower bound to rule them out), so ``best`` is the optimum only when this is
        empty."""
        return tuple(o.sequence for o in self.outcomes if o.undecided)


def pick_best(designs: Iterable, N: int):
    """The design of least cost; ties within :data:`coop.sequences.TIE_TOLERANCE` go to the lowest
    thesis index.

    Designs are ranked by their ``exact_cost``
    (:class:`~coop.switched.time_varying.PeriodicDesign`): the SDP's infimum is the periodic
    Lyapunov solution's cost (every feasible ``P[n]`` dominates it), computed without a solver,
    so sequences whose costs are equal, such as zero costs or a sequence and its repetition, tie
    exactly instead of by the solver's tolerance (in the chapter-2 example the SDP values of
    (2 1 2 1) and (2 1) differ by 6e-6).

    Examples
    --------
    >>> from coop.examples import chapter2_example
    >>> from coop.switched.best_sequence import pick_best
    >>> from coop.switched.time_varying import corollary_2_1
    >>> system = chapter2_example()
    >>> designs = [corollary_2_1(system, s) for s in [(0, 1), (1, 0)]]
    >>> pick_best(designs, 2).sequence  # 129.9 against 179.0
    (1, 0)
    """
    return best_of(designs, lambda d: d.exact_cost, lambda d: thesis_index(d.sequence, N))


def corollary_2_1_search(
    system: SwitchedSystem,
    kappa: int,
    m: int = 0,
    solver: str | None = None,
    selection: str = "solver",
    progress: bool = False,
) -> SwitchedSearchResult:
    """Solve Corollary 2.1 for every sequence of ``C(kappa)`` and keep the best (eq. 2.41).

    Non-stabilising sequences are pruned exactly (see
    :func:`coop.switched.time_varying.corollary_2_1`) and reported with their reason.

    Parameters
    ----------
    system : SwitchedSystem
    kappa : int
        The period; ``N^kappa`` sequences are solved (bounded by ``coop.sequences.MAX_SEQUENCES``).
    m : int
        ``sigma[-1]`` (0-based): the impulse enters through ``H_m``.
    solver : str, optional
    selection : ``"solver"`` or ``"minimal"``
        Which optimal ``P[n]`` to keep (:func:`coop.switched.time_varying.corollary_2_1`).
    progress : bool
        Show a progress bar.

    Returns
    -------
    SwitchedSearchResult
        ``best`` (the :class:`~coop.switched.time_varying.PeriodicDesign` of least cost; ties
        go to the lowest thesis index) and every sequence's outcome.

    Raises
    ------
    Infeasible
        If no sequence of length ``kappa`` is feasible.
    SolverFailure
        If none is proved feasible and the solver failed on some (status ``"undecided"``);
        a sequence the solver failed on is otherwise an outcome (``undecided``), listed in
        :attr:`SwitchedSearchResult.unresolved`.

    Examples
    --------
    >>> import coop
    >>> from coop.examples import chapter2_example
    >>> r = coop.corollary_2_1_search(chapter2_example(), 2)
    >>> coop.one_based(r.best.sequence), round(r.best.cost, 1)   # Table 2.1, kappa = 2
    ([2, 1], 129.9)
    """
    validation.instance("system", system, SwitchedSystem, "coop.switched_system")
    kappa = validation.integer_at_least("kappa", kappa, 1)
    enumerable(system.N, [kappa])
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
        except SolverFailure as exc:  # one sequence's failure is that sequence's outcome
            outcomes.append(Outcome(seq, None, str(exc), undecided=True))
    feasible = [o.design for o in outcomes if o.feasible]
    if not feasible:
        failed = [o for o in outcomes if o.undecided]
        first = (failed or outcomes)[0]
        which = f"({' '.join(map(str, one_based(first.sequence)))}): {first.reason}"
        raise no_sequence(
            f"Corollary 2.1, kappa={kappa}",
            f" in C(kappa); the first{' it failed on' if failed else ''}, {which}",
            bool(failed),
        )
    return SwitchedSearchResult(kappa, pick_best(feasible, system.N), tuple(outcomes))


__all__ = [
    "corollary_2_1_search",
    "SwitchedSearchResult",
    "Outcome",
    "pick_best",
]
