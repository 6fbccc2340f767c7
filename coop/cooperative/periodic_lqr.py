"""The periodic LQR of one plant for a fixed service pattern (beyond the thesis).

For a given pattern (the steps of the period at which the plant is served),
the optimal controller with *phase-dependent* gains ``L[n]`` is the periodic
LQR. It is the exact optimum for that schedule, so it bounds Theorem 4.2's
constant-gain value from below, and its Riccati solution preconditions the
SDP of :mod:`coop.cooperative.codesign`.

Coordinates. At a served step the held input ``u[n-1]`` is overwritten: it
affects neither ``z[n]`` nor ``eta[n+1]``, so the cost-to-go there depends on
``x`` alone. The "reduced" coordinates are therefore ``x`` (size ``n``) at
served steps and ``eta = [x; u[n-1]]`` (size ``n + m``) at held steps, and each
transition is projected onto the next step's coordinates:

    served n -> served n+1:  x' = A_h x + B_h u
    served n -> held n+1:    eta' = [A_h; 0] x + [B_h; I] u
    held n   -> served n+1:  x' = [A_h, B_h] eta
    held n   -> held n+1:    eta' = [[A_h, B_h], [0, I]] eta

with outputs ``z = C_h x + D_h u`` (served) and ``z = [C_h, D_h] eta`` (held).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from coop import objective
from coop.cooperative.model import SampledPlant
from coop.errors import Infeasible, InputError, NumericalError, SolverFailure
from coop.lyapunov import require_stabilisable_in_any_units
from coop.sequences import require_served

__all__ = [
    "Step",
    "reduced_steps",
    "reduced_initial",
    "PeriodicLQR",
    "rotate",
    "rotation_cost",
    "rotation_costs",
    "cost_of",
    "solve",
]


@dataclass(frozen=True)
class Step:
    """One step of the reduced periodic system: ``x+ = F x + G u``, ``z = C x + D u``.

    ``G`` and ``D`` have zero columns at held steps.

    Examples
    --------
    >>> from coop.cooperative.periodic_lqr import reduced_steps
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> [s.served for s in reduced_steps(net.plants[0], (True, False))]
    [True, False]
    """

    served: bool
    F: np.ndarray
    G: np.ndarray
    C: np.ndarray
    D: np.ndarray


def reduced_steps(sp: SampledPlant, pattern: Sequence[bool]) -> list[Step]:
    """The reduced transitions of plant ``sp`` over one period of ``pattern``.

    Examples
    --------
    At a served step the held input is eliminated (``x`` only); at a held step the state is
    ``eta = [x; u[n-1]]``:

    >>> from coop.cooperative.periodic_lqr import reduced_steps
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> [s.F.shape for s in reduced_steps(net.plants[0], (True, False))]
    [(2, 1), (1, 2)]
    """
    pattern = tuple(bool(s) for s in pattern)
    if not pattern:
        raise InputError("pattern", "a non-empty service pattern")
    n, m = sp.n, sp.m
    Ah, Bh, Ch, Dh = sp.model.A, sp.model.B, sp.model.C, sp.model.D
    kappa = len(pattern)
    kinds = {}  # (served, next served) -> Step: four kinds at most, each built once
    for s, nxt in set(zip(pattern, pattern[1:] + pattern[:1])):
        if s:
            F = Ah if nxt else np.vstack([Ah, np.zeros((m, n))])
            G = Bh if nxt else np.vstack([Bh, np.eye(m)])
            kinds[s, nxt] = Step(True, F, G, Ch, Dh)
        else:
            F = np.hstack([Ah, Bh]) if nxt else np.block([[Ah, Bh], [np.zeros((m, n)), np.eye(m)]])
            kinds[s, nxt] = Step(
                False,
                F,
                np.zeros((F.shape[0], 0)),
                np.hstack([Ch, Dh]),
                np.zeros((Ch.shape[0], 0)),
            )
    return [kinds[pattern[k], pattern[(k + 1) % kappa]] for k in range(kappa)]


def reduced_initial(sp: SampledPlant, pattern: Sequence[bool]) -> np.ndarray:
    """``eta[0] = [H; 0]`` in the coordinates of step 0 (``H`` itself if it is served).

    Examples
    --------
    >>> from coop.cooperative.periodic_lqr import reduced_initial
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> sp = net.plants[0]
    >>> reduced_initial(sp, (True, False)).shape, reduced_initial(sp, (False, True)).shape
    ((1, 1), (2, 1))
    """
    return sp.plant.H if pattern[0] else sp.H_aug


@dataclass(frozen=True)
class PeriodicLQR:
    """The periodic LQR of one plant and pattern.

    Attributes
    ----------
    P : tuple of ndarray
        Riccati solution ``P[0..kappa-1]`` in reduced coordinates.
    L : tuple
        Optimal gain ``L[n]`` (``u = L x``) at served steps, ``None`` at held ones.
    cost : float
        ``Tr(eta0' P[0] eta0)``: the exact optimal cost for this pattern.
    iterations : int
        Riccati sweeps over the period until convergence.

    Examples
    --------
    >>> from coop.cooperative import periodic_lqr
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> q = periodic_lqr.solve(net.plants[0], (True, False))
    >>> q.pattern, len(q.P), len(q.L)
    ((True, False), 2, 2)
    """

    pattern: tuple
    P: tuple
    L: tuple
    cost: float
    iterations: int


def rotate(sp: SampledPlant, lqr: PeriodicLQR, r: int) -> PeriodicLQR:
    """The periodic LQR of the pattern rotated to start at phase ``r`` (``pattern[(k + r) %
    kappa]``), read off the same Riccati solution: its ``P[k]`` is ``lqr.P[(k + r) % kappa]``,
    and only the initial condition changes (``H`` if phase ``r`` is served, ``[H; 0]`` if not).
    One solve thus gives every rotation's cost, which :mod:`coop.cooperative.dp` uses.

    Examples
    --------
    >>> from coop.cooperative import periodic_lqr
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> q = periodic_lqr.solve(net.plants[0], (True, False))
    >>> periodic_lqr.rotate(net.plants[0], q, 1).pattern
    (False, True)
    """
    kappa = len(lqr.pattern)
    r %= kappa
    order = [(k + r) % kappa for k in range(kappa)]
    return PeriodicLQR(
        tuple(lqr.pattern[k] for k in order),
        tuple(lqr.P[k] for k in order),
        tuple(lqr.L[k] for k in order),
        rotation_cost(sp, lqr, r),
        lqr.iterations,
    )


def rotation_cost(sp: SampledPlant, lqr: PeriodicLQR, r: int, cost: str = "impulse") -> float:
    """``cost_of(sp, rotate(sp, lqr, r), cost)`` without building the rotation: the impulse at
    phase ``r``, ``Tr(H_r' P[r] H_r)``, or the mean over the phases, which no rotation changes.

    Examples
    --------
    >>> from coop.cooperative import periodic_lqr
    >>> from coop.examples import two_integrators
    >>> sp = two_integrators().plants[0]
    >>> q = periodic_lqr.solve(sp, (True, False))
    >>> periodic_lqr.rotation_cost(sp, q, 1) == periodic_lqr.rotate(sp, q, 1).cost
    True
    """
    return float(rotation_costs(sp, lqr, cost)[r % len(lqr.pattern)])


def rotation_costs(sp: SampledPlant, lqr: PeriodicLQR, cost: str = "impulse") -> np.ndarray:
    """:func:`rotation_cost` of every rotation ``r = 0 .. kappa - 1`` at once (the served and
    the held phases' costs each by one :func:`coop.objective.phase_costs`: the same numbers to
    the last bit as one by one, in a third of the time, 0.09 s against 0.28 s for the six
    pendulums' 1,686 kappa = 12 LQRs).

    Raises
    ------
    NumericalError
        If a cost overflows (see :func:`solve`).

    Examples
    --------
    >>> from coop.cooperative import periodic_lqr
    >>> from coop.examples import two_integrators
    >>> sp = two_integrators().plants[0]
    >>> q = periodic_lqr.solve(sp, (True, False))
    >>> [round(float(c), 4) for c in periodic_lqr.rotation_costs(sp, q)]  # mean: 1.0517
    [1.0017, 1.1017]
    """
    kappa = len(lqr.pattern)
    if objective.check(cost) == "average":
        return np.full(kappa, cost_of(sp, lqr, cost))
    out = np.empty(kappa)
    with np.errstate(over="ignore", invalid="ignore"):
        for served, H in ((True, sp.plant.H), (False, sp.H_aug)):
            phases = [k for k in range(kappa) if lqr.pattern[k] == served]
            out[phases] = objective.phase_costs(H, [lqr.P[k] for k in phases])
    for r in np.flatnonzero(~np.isfinite(out)):  # _cost names the plant and the overflow
        _cost(sp, sp.plant.H if lqr.pattern[r] else sp.H_aug, lqr.P[r])
    return out


def cost_of(sp: SampledPlant, lqr: PeriodicLQR, cost: str = "impulse") -> float:
    """The periodic LQR's optimal value for an objective: the thesis's impulse at phase 0
    (``lqr.cost``), or ``"average"``, the mean over the phases ``n`` of the cost of an impulse
    at phase ``n``, ``Tr(H_n' P[n] H_n)`` (``H_n = H`` at a served phase, ``[H; 0]`` at a held
    one). The Riccati solution is optimal from every phase at once, so both are lower bounds
    of Theorem 4.2 with the same objective.

    Examples
    --------
    >>> from coop.cooperative import periodic_lqr
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> q = periodic_lqr.solve(net.plants[0], (True, False))
    >>> impulse = periodic_lqr.cost_of(net.plants[0], q)
    >>> average = periodic_lqr.cost_of(net.plants[0], q, "average")
    >>> round(impulse, 4), round(average, 4)
    (1.0017, 1.0517)
    """
    if objective.check(cost) == "impulse":
        return lqr.cost
    return objective.reduce(
        [
            objective.phase_costs(sp.plant.H if served else sp.H_aug, [P])[0]
            for served, P in zip(lqr.pattern, lqr.P)
        ],
        cost,
        "cost",
    )


#: How far one Riccati sweep from the lifted DARE's ``P[0]`` may land from it, relative, for the
#: DARE to be taken. A wrong DARE solution misses by far more; a right one misses by the sweep's
#: own rounding, which grows with the conditioning of ``P``: on the six pendulums' patterns
#: served once in 12 steps (cond(P[0]) up to 1.2e14) the sweep missed by up to 1.7e-7 while
#: the DARE's ``P[0]`` was within 6.5e-8 of the converged recursion's. (A check of 1e-8 sent
#: those six patterns to the recursion: 56,000 sweeps, a quarter of the N = 6, kappa = 12
#: search's time, to move the cost by at most 6.5e-8.)
SWEEP_CHECK = 1e-6
#: Periods without a new smallest change after which the Riccati recursion has stalled at its
#: rounding floor: one that converges, however slowly (0.9997 per period on the six pendulums'
#: patterns), or diverges makes a new smallest relative change nearly every period.
STALL_PERIODS = 1000


def _sweep(steps, P_next):
    """One backward Riccati sweep over the period from the value ``P_next`` at the next phase 0.

    A served step's value is taken in Joseph's form, ``(F + G L)' P (F + G L) + (C + D L)'
    (C + D L)``, a sum of positive semidefinite terms, rather than as ``F' P F + C' C - S'
    R^-1 S``: the two agree in exact arithmetic, but the difference of two large terms loses
    every digit once ``|P|`` is large. (The academic pendulum at h = 3 s served every other
    step, whose lifted DARE gives a cost of 5.75e5: the difference form went negative, to
    -2.8e30, within 33 sweeps and was taken for divergence; Joseph's form stays within 2e-6 of
    the DARE. An error in ``L`` enters Joseph's form only to second order.)"""
    kappa = len(steps)
    P, L = [None] * kappa, [None] * kappa
    nxt = P_next
    for k in range(kappa - 1, -1, -1):
        st = steps[k]
        F, C = st.F, st.C
        if st.served:
            R = st.G.T @ nxt @ st.G + st.D.T @ st.D
            S = st.G.T @ nxt @ st.F + st.D.T @ st.C
            gain = -np.linalg.solve(R, S)
            F, C = F + st.G @ gain, C + st.D @ gain
            L[k] = gain
        Q = F.T @ nxt @ F + C.T @ C
        P[k] = (Q + Q.T) / 2
        nxt = P[k]
    return P, L


def _lifted(steps):
    """The system lifted over a period: ``x[kappa] = Phi x0 + Gam u`` with the period's inputs
    stacked in ``u``, and the period's outputs ``Cz x0 + Dz u``."""
    d0 = steps[0].F.shape[1]
    widths = [st.G.shape[1] for st in steps]
    nu = sum(widths)
    Phi, Gam = np.eye(d0), np.zeros((d0, nu))
    Cz, Dz = [], []
    col = 0
    for st, w in zip(steps, widths):  # the step's input is columns col .. col + w of the stack
        Cz.append(st.C @ Phi)
        Dz.append(st.C @ Gam)
        Dz[-1][:, col : col + w] += st.D
        Phi, Gam = st.F @ Phi, st.F @ Gam
        Gam[:, col : col + w] += st.G
        col += w
    return Phi, Gam, np.vstack(Cz), np.vstack(Dz)


def _lifted_P0(steps) -> np.ndarray | None:
    """``P[0]`` from one DARE of the system lifted over a period (:func:`_lifted`), or ``None``
    if that DARE cannot be solved."""
    Phi, Gam, Cz, Dz = _lifted(steps)
    nu = Gam.shape[1]
    R = Dz.T @ Dz
    if np.linalg.matrix_rank(R) < nu:
        return None
    try:
        X = _dare(Phi, Gam, Cz.T @ Cz, R, Cz.T @ Dz)
    except (np.linalg.LinAlgError, ValueError):
        return None
    return (X + X.T) / 2 if np.all(np.isfinite(X)) else None


def _dare(A, B, Q, R, S) -> np.ndarray:
    """The stabilising solution of the DARE of ``(A, B, Q, R, S)``: the algorithm of
    ``scipy.linalg.solve_discrete_are`` (the stable deflating subspace of Arnold and Laub's
    extended pencil, balanced as Benner does and deflated by ``R``'s columns) without its
    argument checks and final symmetry test, because :func:`solve` checks every solution by one
    Riccati sweep (and falls back to the recursion). On the 1,686 DAREs of the six pendulums'
    kappa = 12 search: 0.19 ms against scipy's 0.42 ms, within 3e-10 (relative) of scipy's
    solutions, and the same one failure. Without the balancing it took 0.13 ms but missed
    scipy by up to 2e-4, and 13 patterns fell through the sweep check to the recursion (26 s)."""
    from scipy import linalg

    n, m = B.shape
    H, J = np.zeros((2, 2 * n + m, 2 * n + m))
    H[:n, :n], H[:n, 2 * n :] = A, B
    H[n : 2 * n, :n], H[n : 2 * n, n : 2 * n], H[n : 2 * n, 2 * n :] = -Q, np.eye(n), -S
    H[2 * n :, :n], H[2 * n :, 2 * n :] = S.T, R
    J[:n, :n], J[n : 2 * n, n : 2 * n], J[2 * n :, n : 2 * n] = np.eye(n), A.T, -B.T
    M = np.abs(H) + np.abs(J)
    np.fill_diagonal(M, 0.0)
    scale = np.log2(linalg.matrix_balance(M, separate=True, permute=False)[1][0])
    half = np.round((scale[n : 2 * n] - scale[:n]) / 2)  # diag(D, D^-1) keeps the symplectic form
    scale = 2.0 ** np.r_[half, -half, scale[2 * n :]]
    H *= scale[:, None] / scale
    J *= scale[:, None] / scale
    q = np.linalg.qr(H[:, -m:], mode="complete")[0][:, m:]
    *_, u = linalg.ordqz(q.T @ H[:, : 2 * n], q.T @ J[:, : 2 * n], sort="iuc", check_finite=False)
    return np.linalg.solve(u[:n, :n].T, u[n:, :n].T).T * np.outer(scale[:n], scale[:n])


def solve(
    sp: SampledPlant, pattern: Sequence[bool], tol: float = 1e-12, max_periods: int = 200000
) -> PeriodicLQR:
    """Periodic LQR: one DARE of the lifted system, checked by one Riccati sweep; if that
    fails, the Riccati recursion swept backwards over periods until it converges.

    The lifted problem decides the whole period's inputs from ``x[0]``; for a deterministic
    LQR that is as good as feedback at each step, so its DARE gives the periodic ``P[0]``.

    Raises
    ------
    Infeasible
        If the plant is never served (its held input is an undamped mode), or the recursion
        diverges or does not converge and the period's lifted pair fails the PBH test (the
        pattern cannot stabilise the plant).
    SolverFailure
        If the recursion stalls at a rounding floor coarser than :data:`SWEEP_CHECK` (status
        ``"stalled"``), or diverges where the PBH test cannot tell (``"out of range"``): the
        numbers are beyond double precision, which proves nothing about the pattern.

    Examples
    --------
    >>> from coop.cooperative import periodic_lqr
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> round(periodic_lqr.solve(net.plants[0], (True, False)).cost, 4)
    1.0017
    """
    pattern = tuple(bool(s) for s in pattern)
    require_served(pattern, f"periodic LQR of {sp.name}", sp.name)
    steps = reduced_steps(sp, pattern)
    H0 = reduced_initial(sp, pattern)
    P0 = _lifted_P0(steps)
    if P0 is not None:
        P, L = _sweep(steps, P0)
        if np.abs(P[0] - P0).max() <= SWEEP_CHECK * max(1.0, float(np.abs(P0).max())):
            _require_stabilising(sp, steps, L)
            return PeriodicLQR(pattern, tuple(P), tuple(L), _cost(sp, H0, P[0]), 1)
    # The recursion starts from the lifted DARE's P[0] when there is one (19,000 sweeps from
    # there on a pattern served once in 12 steps, whose recursion contracts by 0.9997 per
    # period, against 95,000 from zero). Newton's method (Kleinman's policy iteration) was
    # tried and is not robust here: the lifted periodic Lyapunov equation of such a pattern
    # has rcond 1e-24.
    # (from zero when the DARE's P[0] is missing or not positive semidefinite: a value P >= 0
    # stays so under the sweep, and the recursion from zero rises monotonically to the solution)
    start_at_dare = P0 is not None and np.linalg.eigvalsh(P0)[0] >= -SWEEP_CHECK * np.abs(P0).max()
    P_next = P0 if start_at_dare else np.zeros((steps[0].F.shape[1],) * 2)
    P0_prev = None
    # the smallest relative change so far, its period, and the largest change since then
    least, least_at, wander = np.inf, 0, 0.0
    for it in range(1, max_periods + 1):
        P, L = _sweep(steps, P_next)
        scale = max(1.0, float(np.abs(P[0]).max()))
        if not np.all(np.isfinite(P[0])) or scale > 1e15:
            _require_divergence(sp, steps, scale, "the Riccati recursion diverges")
        if P0_prev is not None:
            change = float(np.abs(P[0] - P0_prev).max()) / scale
            if change <= tol:
                _require_stabilising(sp, steps, L)
                cost = _cost(sp, H0, P[0])
                return PeriodicLQR(pattern, tuple(P), tuple(L), cost, it)
            if change < least:
                least, least_at, wander = change, it, 0.0
            else:
                wander = max(wander, change)
            if it - least_at >= STALL_PERIODS:
                # Not converging, not diverging: the recursion wanders at its rounding floor. A
                # floor as fine as the lifted DARE's check is a solution; a coarser one is a
                # numerical failure, never a proof that the pattern cannot stabilise the plant.
                if wander <= SWEEP_CHECK:
                    _require_stabilising(sp, steps, L)
                    return PeriodicLQR(pattern, tuple(P), tuple(L), _cost(sp, H0, P[0]), it)
                raise SolverFailure(
                    f"periodic LQR of {sp.name}",
                    "stalled",
                    f"the Riccati recursion wanders by up to {wander:.1e} (relative) per "
                    f"period, above {SWEEP_CHECK:.0e}, for {STALL_PERIODS} periods (|P| "
                    f"{scale:.1e}: beyond double precision, as when a fast unstable plant is "
                    "left unserved for long; a shorter sampling period or a pattern that serves "
                    "it more often is within reach)",
                )
        P0_prev = P[0]
        P_next = P[0]
    _require_divergence(sp, steps, scale, f"no convergence in {max_periods} periods")


def _require_divergence(sp: SampledPlant, steps, scale: float, what: str) -> None:
    """The Riccati recursion left the range of doubles or did not settle (``what``): Infeasible
    if the period's lifted pair fails the PBH test (:func:`coop.lyapunov.require_stabilisable`,
    mode by mode: the pattern cannot stabilise the plant, so the value does grow without
    bound), else SolverFailure: a stabilisable pattern whose cost double precision cannot
    reach."""
    Phi, Gam = _lifted(steps)[:2]
    try:
        require_stabilisable_in_any_units(sp.name, Phi, Gam, discrete=True, modewise=True)
    except NumericalError:  # no verdict at this scale
        raise SolverFailure(
            f"periodic LQR of {sp.name}",
            "out of range",
            f"{what} (|P| = {scale:.1e}), and the PBH test of its period's lifted pair cannot "
            "decide at that pair's scale: a shorter sampling period is within reach",
        ) from None
    except InputError:
        raise Infeasible(
            f"periodic LQR of {sp.name}",
            f"{what}: the pattern cannot stabilise the plant (its period's lifted pair fails "
            "the PBH test)",
        ) from None
    raise SolverFailure(
        f"periodic LQR of {sp.name}",
        "out of range",
        f"{what} (|P| = {scale:.1e}) although the pattern can stabilise the plant (PBH test of "
        "its period's lifted pair): its cost is beyond double precision, as when a fast "
        "unstable plant is left unserved for long; a shorter sampling period or a pattern that "
        "serves it more often is within reach",
    )


def _require_stabilising(sp: SampledPlant, steps, L) -> None:
    """Refuse a Riccati solution whose gains leave the periodic closed loop unstable: where the
    cost does not see a mode on the stability boundary (``C = 0`` with an integrator), the
    recursion converges to ``P = 0, L = 0``, and the infimum of the cost is not attained."""
    # the reduced steps change dimension (a held step has no input state), so the period's
    # product is taken step by step here, not by coop.lyapunov.monodromy (square, one size)
    M = np.eye(steps[0].F.shape[1])
    for st, gain in zip(steps, L):
        M = (st.F + st.G @ gain if st.served else st.F) @ M
    rho = float(np.max(np.abs(np.linalg.eigvals(M))))
    if not rho < 1.0:
        raise Infeasible(
            f"periodic LQR of {sp.name}",
            f"its gains do not stabilise the plant (monodromy spectral radius {rho:.6g}): the "
            "cost (C, D) does not see a mode on the stability boundary, so no gain attains its "
            "infimum; weigh that mode in C",
        )


def _cost(sp: SampledPlant, H0: np.ndarray, P0: np.ndarray) -> float:
    """``Tr(H0' P0 H0)``, or a :class:`NumericalError` naming the plant when it overflows (an
    ``H`` of 1e160 gives a cost no double holds; it is not infeasible)."""
    with np.errstate(over="ignore", invalid="ignore"):
        value = objective.phase_costs(H0, [P0])[0]
    if not np.isfinite(value):
        raise NumericalError(
            f"{sp.name}: the cost Tr(H' P H)",
            f"overflows (|H| = {np.abs(sp.plant.H).max():.3g}, "
            f"|P| = {np.abs(P0).max():.3g}): rescale H or the weights C, D",
        )
    return value
