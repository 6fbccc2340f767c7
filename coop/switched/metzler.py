"""Theorem 2.2: Lyapunov-Metzler inequalities (GEROMEL; COLANERI, 2006b).

For a Metzler matrix ``Pi`` of the subclass (2.29) (``pi_ji >= 0``, every
column summing to one), find ``P_i > 0`` with (eq. 2.30)

    A_i' (sum_j pi_ji P_j) A_i - P_i + C_i' C_i < 0,   i in K,

and the bound (2.31) ``J2 < min_i Tr(H_m' P_i H_m)``. The inequalities are
bilinear in ``(Pi, P)``; for fixed ``Pi`` they are LMIs, so the thesis grids
``Pi`` (step 0.1 on ``[0, 1]^2`` for ``N = 2``). The bound is a *minimum over
i*, so for each ``Pi`` one SDP per ``i`` minimises ``Tr(H_m' P_i H_m)``, and
the best is kept.

Note. The thesis's appendix (``Example_LyapunoMetzler``) instead minimises
``Tr(H'(P_1 + P_2)H)`` through an extra variable ``W``. That is not the bound
(2.31) and gives a larger value on the chapter-2 example; Table 2.1's 129.91
is the minimum over ``i``.

The grid for general ``N`` puts each column of ``Pi`` on the simplex grid of
the given step, which has ``C(1/step + N - 1, N - 1)`` points per column.
Each ``Pi`` enters a DPP-parametrised problem compiled once per objective.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Iterator

import numpy as np

from coop import validation
from coop.errors import Infeasible, InputError, SolverFailure
from coop.lyapunov import spectral_radius
from coop.sdp import lmi
from coop.sdp.lmi import cp
from coop.sequences import best_of, contenders
from coop.switched.system import SwitchedSystem

__all__ = [
    "MAX_GRID_POINTS",
    "grid_size",
    "metzler_grid",
    "MetzlerDesign",
    "MetzlerSearch",
    "theorem_2_2",
    "theorem_2_2_grid",
]

#: Most Metzler matrices a grid may hold (one SDP each), checked before the grid is built.
MAX_GRID_POINTS = 100_000


def grid_size(N: int, step: float) -> tuple[int, int]:
    """``(points, 1 / step)`` of the Metzler grid of :func:`metzler_grid`, or :class:`InputError`:
    a step that does not divide 1, or a grid of more than :data:`MAX_GRID_POINTS` points (it is
    counted, never built).

    Examples
    --------
    >>> from coop.switched.metzler import grid_size
    >>> grid_size(2, 0.1)  # section 2.4.3: 11 points per column, two columns
    (121, 10)
    >>> grid_size(2, 0.3)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.InputError: metzler_step: expected a step that divides 1 ...
    """
    step = validation.positive("metzler_step", step)
    if step > 1:
        raise InputError("metzler_step", "a grid step in (0, 1]", repr(step))
    k = int(round(1 / step))
    if abs(k * step - 1) > 1e-9:
        raise InputError("metzler_step", "a step that divides 1 (e.g. 0.1, 0.25, 0.5)", repr(step))
    points = math.comb(k + N - 1, N - 1) ** N
    if points > MAX_GRID_POINTS:
        raise InputError(
            "metzler_step",
            f"a grid of at most {MAX_GRID_POINTS} Metzler matrices (each is an SDP)",
            f"{points:.3g} points at step {step:g} for N = {N}",
        )
    return points, k


def metzler_grid(N: int, step: float) -> Iterator[np.ndarray]:
    """Metzler matrices of class (2.29) whose columns lie on a simplex grid.

    For ``N = 2`` the order is the appendix's: ``Pi = [[p, 1-q], [1-p, q]]``
    with ``p`` outer and ``q`` inner, both over ``0:step:1``.

    Examples
    --------
    >>> from coop.switched.metzler import metzler_grid
    >>> grid = list(metzler_grid(2, 0.5))
    >>> len(grid), grid[-1].tolist()
    (9, [[1.0, 0.0], [0.0, 1.0]])
    """
    N = validation.integer_at_least("N", N, 1)
    k = grid_size(N, step)[1]
    # Column i: a point of the simplex grid, its i-th entry (the diagonal) first for N = 2.
    compositions = [c for c in itertools.product(range(k + 1), repeat=N) if sum(c) == k]
    columns = []
    for i in range(N):
        cols = [np.array(c, dtype=float) / k for c in compositions]
        cols.sort(key=lambda v: v[i])  # diagonal entry increasing, as p, q run 0..1
        columns.append(cols)
    for choice in itertools.product(*columns):
        yield np.column_stack(choice)


@dataclass(frozen=True)
class MetzlerDesign:
    """Theorem 2.2 solved for one ``Pi``.

    Attributes
    ----------
    Pi : ndarray
    cost : float
        ``min_i Tr(H_m' P_i H_m)``, the guaranteed cost (2.31).
    objective_index : int
        The ``i`` (0-based) attaining it.
    P : tuple of ndarray
        ``P_1..P_N`` from the SDP that minimised ``Tr(H_m' P_i H_m)`` for that ``i``.
        Only ``P_i`` is pinned by that objective.
    certificate : lmi.Certificate

    Examples
    --------
    >>> import numpy as np
    >>> from coop.examples import chapter2_example
    >>> from coop.switched.metzler import theorem_2_2
    >>> d = theorem_2_2(chapter2_example(), np.array([[0.0, 1.0], [1.0, 0.0]]))
    >>> d.certificate.verified, len(d.P)
    (True, 2)
    """

    Pi: np.ndarray
    cost: float
    objective_index: int
    P: tuple
    certificate: lmi.Certificate


@dataclass(frozen=True)
class MetzlerSearch:
    """The grid search over ``Pi``: its best design and how the grid's points went.

    Attributes
    ----------
    best : MetzlerDesign
    step : float
    n_grid, n_feasible, n_pruned : int
        Grid points; those solved feasibly; those refused by (2.32) without an SDP.
    n_unsolved : int
        Grid points whose SDPs the solver failed on (neither solved nor proved infeasible):
        where it is not 0, ``best`` is the best of the others, not certified the grid's best.
    costs : tuple
        ``(Pi, cost or None, reason)`` of every grid point, in the appendix's order.

    Examples
    --------
    >>> from coop.examples import chapter2_example
    >>> from coop.switched.metzler import theorem_2_2_grid
    >>> s = theorem_2_2_grid(chapter2_example(), 0.5)
    >>> s.n_grid, s.n_feasible + s.n_pruned <= s.n_grid, len(s.costs)
    (9, True, 9)
    """

    best: MetzlerDesign
    step: float
    n_grid: int
    n_feasible: int
    n_pruned: int
    costs: tuple  # (Pi, cost or None, reason)
    n_unsolved: int = 0


class _Problems:
    """The SDPs of Theorem 2.2 for one system, compiled once (``Pi`` is a parameter)."""

    def __init__(self, system: SwitchedSystem, m: int, objective: str = "min"):
        N, n = system.N, system.n
        # states in mixed units: posed in the units of SwitchedSystem.balancing_units (as
        # Corollary 2.1), P mapped back; left at the balancing's own scale (H of norm 1.5e3 for
        # states 1e8 apart) the grid's best point was 'optimal_inaccurate'
        w = system.balancing_units(m)
        self.balanced = balanced = system.in_units(w)
        self.ww = np.outer(w, w)
        self.H = balanced.x0(m)
        self.Pi = cp.Parameter((N, N), nonneg=True)
        self.P = [cp.Variable((n, n), symmetric=True) for _ in range(N)]
        cons = []
        for i, (A, C) in enumerate(zip(balanced.A, balanced.C)):
            mix = sum(self.Pi[j, i] * (A.T @ self.P[j] @ A) for j in range(N))
            cons.append(lmi.psd(self.P[i] - mix - C.T @ C))
            cons.append(self.P[i] >> 0)
        if objective == "min":  # the bound (2.31): one SDP per i
            targets = [self.P[i] for i in range(N)]
        elif objective == "sum":  # the appendix's objective Tr(H'(P_1 + ... + P_N)H)
            targets = [sum(self.P)]
        else:
            raise InputError(
                "objective", "'min' (eq. 2.31) or 'sum' (the appendix's code)", repr(objective)
            )
        self.objective = objective
        self.problems = [
            cp.Problem(cp.Minimize(cp.trace(self.H.T @ t @ self.H)), cons) for t in targets
        ]

    def rebuilt(self, Pi, P) -> dict:
        """The LMIs (2.30) of ``P`` (in the system's units), rebuilt in the units they were
        solved in: a congruence keeps definiteness, and the margins relative to each matrix's
        size are then not swamped by the states' units."""
        out = {}
        P = [p * self.ww for p in P]
        for i, (A, C) in enumerate(zip(self.balanced.A, self.balanced.C)):
            mix = sum(Pi[j, i] * P[j] for j in range(len(P)))
            out[f"(2.30) i={i}"] = P[i] - A.T @ mix @ A - C.T @ C
            out[f"P_{i} > 0"] = P[i]
        return out

    def solve(self, Pi: np.ndarray, solver: str | None) -> MetzlerDesign:
        self.Pi.value = Pi
        solved, errors = [], []
        for i, prob in enumerate(self.problems):
            try:
                value = lmi.solve(
                    prob, f"Theorem 2.2, Pi={Pi.tolist()}, min Tr(H'P_{i + 1}H)", solver
                )
            except (Infeasible, SolverFailure) as exc:
                errors.append(exc)
                continue
            solved.append((value, i, tuple((p.value + p.value.T) / 2 / self.ww for p in self.P)))
        if not solved:  # the objectives share the LMIs: one proof of infeasibility is enough
            raise next((e for e in errors if isinstance(e, Infeasible)), errors[0])
        value, i, P = best_of(solved, lambda b: b[0], lambda b: b[1])  # ties: the first index
        return MetzlerDesign(Pi.copy(), value, i, P, lmi.certificate(P, self.rebuilt(Pi, P)))


def _necessary_condition(system: SwitchedSystem, Pi: np.ndarray) -> str:
    """Eq. (2.32): ``sqrt(pi_ii) A_i`` must be Schur stable. Returns a reason or ''."""
    for i, A in enumerate(system.A):
        rho = np.sqrt(Pi[i, i]) * spectral_radius(A)
        if rho >= 1:
            return f"(2.32) fails: sqrt(pi_{i + 1}{i + 1}) A_{i + 1} has spectral radius {rho:.4g}"
    return ""


def theorem_2_2(
    system: SwitchedSystem, Pi, m: int = 0, solver: str | None = None, objective: str = "min"
) -> MetzlerDesign:
    """Solve Theorem 2.2 for a given Metzler matrix ``Pi`` (eqs. 2.29-2.31).

    ``objective="min"`` minimises the bound (2.31), ``min_i Tr(H_m' P_i H_m)``.
    ``objective="sum"`` minimises the appendix's ``Tr(H_m' (P_1 + ... + P_N) H_m)``
    instead (reported as ``cost``; ``objective_index`` is then 0), to show
    that it is not what Table 2.1 reports.

    Raises
    ------
    InputError
        If ``Pi`` is not of class (2.29).
    Infeasible
        If the necessary condition (2.32) fails or the solver certifies infeasibility.
    SolverFailure
        If the solver fails or is inaccurate.

    Returns
    -------
    MetzlerDesign

    References
    ----------
    Thesis Theorem 2.2, eqs. (2.28)-(2.32), with columns of ``Pi`` summing to one (the book's
    remark on the printed row sums).

    Examples
    --------
    >>> import numpy as np
    >>> from coop.examples import chapter2_example
    >>> from coop.switched.metzler import theorem_2_2
    >>> d = theorem_2_2(chapter2_example(), np.array([[0.0, 1.0], [1.0, 0.0]]))
    >>> round(d.cost, 2), d.objective_index  # the bound (2.31), attained at P_2
    (129.9, 1)
    """
    validation.instance("system", system, SwitchedSystem, "coop.switched_system")
    Pi = validation.matrix("Pi", Pi, rows=system.N, cols=system.N)
    if np.any(Pi < 0) or not np.allclose(Pi.sum(axis=0), 1.0):
        raise InputError(
            "Pi", "a Metzler matrix of class (2.29): entries >= 0, columns summing to 1"
        )
    reason = _necessary_condition(system, Pi)
    if reason:
        raise Infeasible("Theorem 2.2", reason)
    return _Problems(system, m, objective).solve(Pi, solver)


def theorem_2_2_grid(
    system: SwitchedSystem,
    step: float = 0.1,
    m: int = 0,
    solver: str | None = None,
    progress: bool = False,
) -> MetzlerSearch:
    """Grid search of Theorem 2.2 over ``Pi`` (section 2.4.3: step 0.1).

    Grid points that fail the necessary condition (2.32) are pruned without
    solving; the others are solved (one SDP per objective index ``i``).
    Ties (:func:`coop.sequences.within_tie`, the one tie rule of every search) go to the first
    grid point in the appendix's order.

    Parameters
    ----------
    system : SwitchedSystem
    step : float
        The grid step of each column of ``Pi`` (``1/step`` an integer).
    m : int
        ``sigma[-1]`` (0-based).
    solver : str, optional
    progress : bool
        Show a progress bar.

    Returns
    -------
    MetzlerSearch
        ``best`` (the :class:`MetzlerDesign` of least bound (2.31)) and the grid's counts.

    Raises
    ------
    InputError
        A bad step, or a grid larger than :data:`MAX_GRID_POINTS`.
    Infeasible
        If no grid point is feasible.
    SolverFailure
        ``'undecided'``: no grid point was solved, and the solver failed on some.

    Examples
    --------
    >>> import coop
    >>> from coop.examples import chapter2_example
    >>> g = coop.theorem_2_2_grid(chapter2_example(), 0.5)
    >>> round(g.best.cost, 1), g.best.Pi.tolist()
    (129.9, [[0.0, 1.0], [1.0, 0.0]])
    """
    validation.instance("system", system, SwitchedSystem, "coop.switched_system")
    grid = list(metzler_grid(system.N, step))
    problems = _Problems(system, m)
    it = grid
    if progress:
        from tqdm.auto import tqdm

        it = tqdm(grid, desc="Theorem 2.2 grid", leave=False)
    costs, solved, pruned, unsolved = [], [], 0, 0
    for Pi in it:
        reason = _necessary_condition(system, Pi)
        if reason:
            pruned += 1
            costs.append((Pi, None, reason))
            continue
        try:
            design = problems.solve(Pi, solver)
        except (Infeasible, SolverFailure) as exc:
            unsolved += isinstance(exc, SolverFailure)
            costs.append((Pi, None, str(exc)))
            continue
        # in grid order, only what the tie rule could still choose (up to 100,000 points)
        solved = contenders(solved, (len(costs), design), lambda s: s[1].cost)
        costs.append((Pi, design.cost, ""))
    if not solved:  # proved only where the solver failed on no grid point
        grid_text = f"no Metzler matrix on the grid of step {step} is"
        if unsolved:
            raise SolverFailure(
                "Theorem 2.2",
                "undecided",
                f"{grid_text} proved feasible (the solver failed on {unsolved} of its points)",
            )
        raise Infeasible("Theorem 2.2", f"{grid_text} feasible")
    best = best_of(solved, lambda s: s[1].cost, lambda s: s[0])[1]
    n_feasible = sum(c is not None for _, c, _ in costs)
    return MetzlerSearch(best, step, len(grid), n_feasible, pruned, tuple(costs), unsolved)
