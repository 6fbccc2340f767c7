"""The chapter-2 study of a switched system, for any N and kappa (Table 2.1's columns).

For each kappa: the best sequence of Corollary 2.1 (guaranteed cost, eq. 2.41),
the actual cost of the periodic rule over that sequence, and the actual cost
of the state-dependent rule (2.36) built from the returned ``P[n]``; and,
optionally, Theorem 2.2 over a grid of Metzler matrices with the actual cost
of its min-type rule (2.28).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

from coop import validation
from coop.errors import Infeasible, InputError
from coop.sdp import lmi
from coop.sequences import enumerable, one_based, sweep, thesis_index
from coop.switched import metzler, simulate
from coop.switched import rules
from coop.switched.best_sequence import SwitchedSearchResult, corollary_2_1_search
from coop.switched.system import SwitchedSystem

__all__ = ["KappaRow", "MetzlerRow", "Study", "default_steps", "kappa_row", "metzler_row", "run"]


@dataclass(frozen=True)
class KappaRow:
    """One row of the study (one kappa): what :func:`kappa_row` returns.

    Attributes
    ----------
    kappa : int
    search : SwitchedSearchResult
        Corollary 2.1 over ``C(kappa)``.
    periodic_cost, state_dependent_cost : float
        The simulated costs (2.26) of the best sequence's periodic rule and of the
        state-dependent rule (2.36).
    N : int
        The number of subsystems (for the thesis index).

    Examples
    --------
    >>> from coop.examples import chapter2_example
    >>> from coop.switched.study import kappa_row
    >>> row = kappa_row(chapter2_example(), 2, 100)
    >>> row.state_dependent_cost <= row.periodic_cost * (1 + 1e-9)  # Theorem 2.3
    True
    """

    kappa: int
    search: SwitchedSearchResult
    periodic_cost: float
    state_dependent_cost: float
    N: int  # the number of subsystems (for the thesis index)

    @property
    def guaranteed_cost(self) -> float:
        return self.search.best.cost

    @property
    def sequence(self) -> tuple:
        return self.search.best.sequence

    def to_dict(self) -> dict:
        best = self.search.best
        N = self.N
        return {
            "kappa": self.kappa,
            "guaranteed_cost": best.cost,
            "exact_periodic_cost": best.exact_cost,
            "sequence": one_based(best.sequence),
            "thesis_index": thesis_index(best.sequence, N),
            "periodic_cost": self.periodic_cost,
            "state_dependent_cost": self.state_dependent_cost,
            "sequences_solved": len(self.search.outcomes),
            "sequences_feasible": self.search.n_feasible,
            "unresolved_sequences": [one_based(q) for q in self.search.unresolved],
            "certificate": {
                "verified": best.certificate.verified,
                "min_margin": best.certificate.min_margin,
            },
        }


@dataclass(frozen=True)
class MetzlerRow:
    """Theorem 2.2 on the grid, and its min-type rule's actual cost (:func:`metzler_row`).

    Examples
    --------
    >>> from coop.examples import chapter2_example
    >>> from coop.switched.study import metzler_row
    >>> row = metzler_row(chapter2_example(), 0.5, 100)
    >>> row.min_type_cost <= row.search.best.cost * (1 + 1e-6)  # (2.31) bounds the rule
    True
    """

    search: metzler.MetzlerSearch
    min_type_cost: float

    def to_dict(self) -> dict:
        best = self.search.best
        return {
            "guaranteed_cost": best.cost,
            "Pi": best.Pi.tolist(),
            "objective_index": best.objective_index + 1,
            "min_type_cost": self.min_type_cost,
            "grid_points": self.search.n_grid,
            "grid_feasible": self.search.n_feasible,
            "grid_unsolved": self.search.n_unsolved,
            "certificate": {
                "verified": best.certificate.verified,
                "min_margin": best.certificate.min_margin,
            },
        }


def default_steps(system: SwitchedSystem, horizon_s: float = 10.0) -> int:
    """Simulation steps: ``horizon_s / h`` (10 s as in Table 2.1), or 100 for a discrete spec.

    Examples
    --------
    >>> from coop.examples import chapter2_example
    >>> from coop.switched.study import default_steps
    >>> default_steps(chapter2_example())  # 10 s at h = 0.1 s
    100
    """
    if system.h is None:
        return 100
    return max(1, int(round(validation.positive("horizon", horizon_s) / system.h)))


def kappa_row(
    system: SwitchedSystem,
    kappa: int,
    steps: int,
    m: int = 0,
    solver: str | None = None,
    progress: bool = False,
) -> KappaRow:
    """Corollary 2.1 for one kappa, with both rules simulated over ``steps`` steps.

    Returns
    -------
    KappaRow
        The search over ``C(kappa)`` and the simulated costs of its best sequence's periodic
        rule and of the state-dependent rule (2.36) built from its certificate.

    Examples
    --------
    >>> from coop.examples import chapter2_example
    >>> from coop.switched.study import kappa_row
    >>> row = kappa_row(chapter2_example(), 2, 100)
    >>> row.search.best.sequence, round(row.guaranteed_cost, 2)  # Table 2.1: (2 1), 129.91
    ((1, 0), 129.9)
    >>> row.to_dict()["sequence"]
    [2, 1]
    """
    search = corollary_2_1_search(system, kappa, m, solver, progress=progress)
    best = search.best
    periodic_cost = simulate.h2_cost(system, rules.periodic(best.sequence, system.N), steps, m)
    sd_cost = simulate.h2_cost(system, rules.state_dependent(system, best.P), steps, m)
    return KappaRow(kappa, search, periodic_cost, sd_cost, system.N)


def metzler_row(
    system: SwitchedSystem,
    step: float,
    steps: int,
    m: int = 0,
    solver: str | None = None,
    progress: bool = False,
) -> MetzlerRow:
    """Theorem 2.2 on a grid of step ``step``, with the min-type rule simulated.

    Returns
    -------
    MetzlerRow

    Examples
    --------
    >>> from coop.examples import chapter2_example
    >>> from coop.switched.study import metzler_row
    >>> row = metzler_row(chapter2_example(), 0.5, 100)
    >>> row.search.best.Pi.tolist(), row.search.n_grid
    ([[0.0, 1.0], [1.0, 0.0]], 9)
    """
    search = metzler.theorem_2_2_grid(system, step, m, solver, progress)
    cost = simulate.h2_cost(system, rules.min_type(search.best.P), steps, m)
    return MetzlerRow(search, cost)


@dataclass(frozen=True)
class Study:
    """The study's rows; unpacks as ``rows, metzler`` (as it always has).

    ``partial`` is True when Ctrl-C stopped it: ``rows`` are the periods finished before, and
    the Metzler row is missing unless it was finished too. ``infeasible`` holds
    ``(kappa, reason)`` for every period at which no sequence of ``C(kappa)`` is feasible
    (at kappa = 1 when every subsystem alone is unstable): a row of the sweep, not its end;
    ``unsolved`` the same for a period at which the solver decided no sequence.

    Examples
    --------
    >>> from coop.examples import chapter2_example
    >>> from coop.switched.study import run
    >>> study = run(chapter2_example(), [2])
    >>> rows, metzler = study
    >>> len(rows), metzler, study.partial
    (1, None, False)
    """

    rows: list
    metzler: MetzlerRow | None
    partial: bool = False
    infeasible: tuple = ()
    unsolved: tuple = ()  # (kappa, reason): the solver left every sequence undecided

    def __iter__(self):
        return iter((self.rows, self.metzler))


def run(
    system: SwitchedSystem,
    kappas: Iterable[int],
    metzler_step: float | None = None,
    steps: int | None = None,
    m: int = 0,
    solver: str | None = None,
    progress: bool = False,
) -> Study:
    """The whole study: one :class:`KappaRow` per kappa and, if asked, a :class:`MetzlerRow`.

    Ctrl-C returns the periods finished so far, marked ``partial``; before the first is
    finished it propagates. A period at which no sequence is feasible is recorded in
    :attr:`Study.infeasible`, one at which the solver decided none in :attr:`Study.unsolved`,
    and the sweep goes on.

    Raises
    ------
    InputError
        A bad ``kappa``, ``steps``, ``m``, solver name or grid step, or more sequences than
        :data:`coop.sequences.MAX_SEQUENCES`; all checked before any SDP.
    Infeasible, SolverFailure
        If no period of ``kappas`` has a feasible sequence (the first period's error).

    Examples
    --------
    >>> from coop.examples import chapter2_example
    >>> from coop.switched.study import run
    >>> rows, met = run(chapter2_example(), [2, 3], metzler_step=0.5)
    >>> [r.kappa for r in rows], met is not None
    ([2, 3], True)
    """
    steps = (
        default_steps(system) if steps is None else validation.integer_at_least("steps", steps, 1)
    )
    kappas = [validation.integer_at_least("kappa", k, 1) for k in kappas]
    solver = None if solver is None else lmi.solver_name(solver)
    enumerable(system.N, kappas)  # every period checked before the first
    if metzler_step is not None:
        metzler.grid_size(system.N, metzler_step)
    m = validation.integer_at_least("m", m, 0)
    if m >= system.N:
        raise InputError("m", f"a subsystem index in 0..{system.N - 1}", repr(m))
    if progress:
        from tqdm.auto import tqdm

        kappas = tqdm(kappas, desc="kappa")
    rows, failed, partial = sweep(
        kappas, lambda k: kappa_row(system, k, steps, m, solver, progress)
    )
    infeasible = tuple((k, exc.reason) for k, exc in failed if isinstance(exc, Infeasible))
    unsolved = tuple((k, str(exc)) for k, exc in failed if not isinstance(exc, Infeasible))
    met = None
    if metzler_step is not None and not partial:
        try:
            met = metzler_row(system, metzler_step, steps, m, solver, progress)
        except KeyboardInterrupt:
            if not rows:
                raise
            partial = True
    return Study(rows, met, partial, infeasible, unsolved)
