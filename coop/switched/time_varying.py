"""Corollary 2.1: H2 guaranteed cost from a periodic time-varying Lyapunov function.

For one sequence ``i[0..kappa-1]`` of ``C(kappa)`` this solves (eqs. 2.41-2.42)::

    inf_{P[n] > 0}  Tr(H_m' P[0] H_m)
    s.t.  A_{i[n]}' P[n+1] A_{i[n]} - P[n] + C_{i[n]}' C_{i[n]} < 0,  n = 0..kappa-1,
          P[kappa] = P[0].

The minimum over the sequences is in :mod:`coop.switched.best_sequence`.

Only ``P[0]`` (and only along ``H_m``) is pinned by the objective: many
``P[1..kappa-1]`` are optimal, and the state-dependent rule (2.36) that uses
them behaves differently for each. ``selection`` picks one of them openly:

``"solver"``
    whatever the SDP solver returns (the thesis's situation);
``"minimal"``
    the exact periodic Lyapunov solution, the smallest feasible ``P[n]`` in
    the semidefinite order (the limit of every minimising sequence's lower
    envelope);

(A third choice, the largest ``sum_n Tr(P[n])`` within a relative ``delta``
of the optimum, was tried and dropped: Clarabel returns ``optimal_inaccurate``
or fails on it for kappa >= 4 on the chapter-2 example, because that set is
very elongated.)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from coop import lyapunov, validation
from coop.errors import Infeasible, InputError, NotStableError
from coop.sdp import lmi
from coop.sdp.lmi import cp
from coop.sequences import format_sequence
from coop.switched.system import SwitchedSystem

__all__ = ["SELECTIONS", "PeriodicDesign", "corollary_2_1"]

SELECTIONS = ("solver", "minimal")


@dataclass(frozen=True)
class PeriodicDesign:
    """A solved instance of Corollary 2.1 for one sequence.

    Attributes
    ----------
    sequence : tuple of int
        0-based subsystem indices ``i[0..kappa-1]``.
    cost : float
        The SDP's optimal value: the guaranteed cost (2.37) (an infimum).
    exact_cost : float
        ``Tr(H_m' P_exact[0] H_m)`` from the periodic Lyapunov equation: the
        periodic rule's true infinite-horizon cost, computed without a solver.
    P : tuple of ndarray
        ``P[0..kappa-1]`` as selected (see ``selection``).
    selection : str
        Which of the optimal ``P`` was kept.
    certificate : lmi.Certificate
        Margins of every inequality (2.42) and of ``P[n] > 0`` rebuilt from ``P``.

    Examples
    --------
    >>> from coop.examples import chapter2_example
    >>> from coop.switched.time_varying import corollary_2_1
    >>> d = corollary_2_1(chapter2_example(), (1, 0))
    >>> d.kappa, d.certificate.verified, abs(d.relative_gap) < 1e-6
    (2, True, True)
    """

    sequence: tuple
    cost: float
    exact_cost: float
    P: tuple
    selection: str
    certificate: lmi.Certificate

    @property
    def kappa(self) -> int:
        return len(self.sequence)

    @property
    def relative_gap(self) -> float:
        """``(cost - exact_cost) / exact_cost``: the solver's deviation from the exact infimum
        (the absolute deviation where the exact cost is 0)."""
        return (self.cost - self.exact_cost) / (self.exact_cost or 1.0)


def _rebuilt_lmis(system: SwitchedSystem, sequence, P) -> dict:
    kappa = len(sequence)
    out = {}
    for k, i in enumerate(sequence):
        A, C = system.A[i], system.C[i]
        out[f"(2.42) n={k}"] = P[k] - A.T @ P[(k + 1) % kappa] @ A - C.T @ C
        out[f"P[{k}] > 0"] = P[k]
    return out


def corollary_2_1(
    system: SwitchedSystem,
    sequence: Sequence[int],
    m: int = 0,
    solver: str | None = None,
    selection: str = "solver",
) -> PeriodicDesign:
    """Solve Corollary 2.1 (eqs. 2.41-2.42) for one sequence.

    Parameters
    ----------
    system : SwitchedSystem
        The switched system (2.23).
    sequence : sequence of int
        0-based subsystem indices of one element of ``C(kappa)``.
    m : int
        ``sigma[-1]``: ``x[0] = H_m`` (0-based).
    solver : str, optional
        cvxpy solver name (Clarabel by default).
    selection : {"solver", "minimal"}
        Which optimal ``P[n]`` to return (module docstring).

    Raises
    ------
    Infeasible
        If the sequence does not stabilise the periodic system (monodromy
        spectral radius >= 1): the strict LMIs (2.42) then have no solution.
        This is checked exactly before any SDP is built.
    SolverFailure
        If the SDP solver fails or is inaccurate.
    InputError
        If ``sequence`` has an index outside ``0..N-1`` or ``selection`` is unknown.

    Returns
    -------
    PeriodicDesign

    References
    ----------
    Thesis Corollary 2.1, eqs. (2.37)-(2.42); section 2.4.3 for the example.

    Examples
    --------
    Table 2.1's kappa = 2 optimum, (2 1) in the thesis's numbering; the solver's value
    equals the exact cost of the periodic Lyapunov equation, computed without a solver:

    >>> from coop.examples import chapter2_example
    >>> from coop.switched.time_varying import corollary_2_1
    >>> d = corollary_2_1(chapter2_example(), (1, 0))
    >>> round(d.exact_cost, 2)
    129.9
    """
    validation.instance("system", system, SwitchedSystem, "coop.switched_system")
    seq = validation.sequence("sequence", sequence, system.N)
    if selection not in SELECTIONS:
        raise InputError("selection", f"one of {SELECTIONS}", repr(selection))
    name = f"Corollary 2.1, sequence {format_sequence(seq)}"
    H = system.x0(m)
    As = [system.A[i] for i in seq]
    Qs = [system.C[i].T @ system.C[i] for i in seq]
    try:
        P_exact = lyapunov.periodic_lyapunov(As, Qs)
    except NotStableError as exc:
        raise Infeasible(name, f"the sequence does not stabilise the system: {exc.got}") from None
    exact = float(np.trace(H.T @ P_exact[0] @ H))

    kappa, n = len(seq), system.n
    # states in mixed units: the SDP is solved in balanced ones (SwitchedSystem.in_units) and
    # P = D^-1 P~ D^-1 mapped back; the cost is the same
    w = system.balancing_units(m)
    balanced, ww = system.in_units(w), np.outer(w, w)
    Ab, Cb, Hb = [balanced.A[i] for i in seq], [balanced.C[i] for i in seq], balanced.x0(m)
    P = [cp.Variable((n, n), symmetric=True) for _ in range(kappa)]
    cons = []
    for k in range(kappa):
        cons.append(lmi.psd(P[k] - Ab[k].T @ P[(k + 1) % kappa] @ Ab[k] - Cb[k].T @ Cb[k]))
        cons.append(P[k] >> 0)
    objective = cp.trace(Hb.T @ P[0] @ Hb)
    # Objective scaled to O(1) by the exact value: the solver's tolerances are
    # then relative, whatever the units of the cost (an output that never sees the state's
    # response has cost 0, and is left unscaled).
    scale = exact if exact > 0 else 1.0
    cost = scale * lmi.solve(cp.Problem(cp.Minimize(objective / scale), cons), name, solver)

    if selection == "solver":
        Pv = [(p.value + p.value.T) / 2 / ww for p in P]
    else:
        Pv = P_exact
    # the LMIs are rebuilt in the units they were solved in: a congruence keeps definiteness,
    # and the margins relative to each matrix's size are then not swamped by the states' units
    cert = lmi.certificate(Pv, _rebuilt_lmis(balanced, seq, [p * ww for p in Pv]))
    return PeriodicDesign(seq, cost, exact, tuple(Pv), selection, cert)
