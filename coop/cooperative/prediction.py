"""Periodic schedules with model-based prediction and an LQG cost (beyond the thesis).

The formulation of Demirel, Gallo, Gross, Johansson and Mesbahi ("Performance analysis of
networked control systems under periodic communication schedules", arXiv:2006.08015, code
published as ``periodic-schedules``), written here from its equations, so that the book can
state where it meets the thesis's.

Each plant ``x[n+1] = A x[n] + B u[n] + w[n]``, ``y[n] = C x[n] + v[n]`` (discrete time, ``w`` and
``v`` white with covariances ``W`` and ``V``) has a collocated controller and actuator that act
at *every* step, ``u[n] = -L xhat[n]`` with the plant's own LQR gain for ``(Q, R)``; a periodic
schedule only decides when the *sensor* reaches the controller. Between updates the controller
runs the model open loop (a prediction); at an update the Kalman filter corrects it. By the
separation principle the per-step average of ``E[x'Qx + u'Ru]`` is

    J_i = Tr(S W) + Tr(F M) + (1/kappa) sum_n Tr(M Z[tau_i(n)])

with ``S`` the control Riccati solution, ``L = (B'SB + R)^-1 B'SA``, ``M = L'(B'SB + R)L``, ``P``
the filter Riccati solution, ``K = P C'(C P C' + V)^-1``, ``F = (I - K C) P``, ``N = K C P``,
``Z[0] = 0``, ``Z[t] = A Z[t-1] A' + N``, and ``tau_i(n)`` the steps since plant ``i``'s last
update at phase ``n`` of the periodic schedule (0 when it is updated).

**Where the formulations meet.** With perfect state measurement (``C = I``, ``V = 0``: then
``P = W``, ``K = I``, ``F = 0``, ``N = W``) and every plant updated at every step, ``J_i =
Tr(S W)``. That is exactly the average cost of this library's ``unconstrained`` scheduler for
the discrete plant ``z = [Q^1/2 x; R^1/2 u]`` with disturbance input ``H = W^1/2``
(:func:`to_plants`). Away from that point the two differ: the thesis's controller *holds* the
last input between updates and co-designs the gain with the schedule, this one *predicts* with
the model and keeps the LQR gain; and measurement noise adds ``Tr(F M)`` and a larger ``N``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
from scipy import linalg

from coop import validation
from coop.cooperative.model import Plant, plant
from coop.errors import InputError

__all__ = [
    "LQGPlant",
    "lqg_plant",
    "random_plants",
    "schedule_cost",
    "elapsed",
    "to_plants",
    "perfect_measurement",
    "best_schedule",
]


@dataclass(frozen=True)
class LQGPlant:
    """A discrete plant with its LQG weights and noise covariances (``V = None``: perfect
    state measurement, ``C = I``).

    Examples
    --------
    >>> from coop.cooperative import prediction
    >>> plants = prediction.random_plants(n=2, m=1, p=1, N=2)  # the published example's generator
    >>> plants[0].A.shape, plants[0].name
    ((2, 2), 'plant 1')
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    Q: np.ndarray
    R: np.ndarray
    W: np.ndarray
    V: np.ndarray | None
    name: str = ""


def lqg_plant(A, B, C, Q, R, W, V, name: str = "plant") -> LQGPlant:
    """Validate an :class:`LQGPlant`; errors name the matrix.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.cooperative.prediction import lqg_plant
    >>> I = np.eye(1)
    >>> lqg_plant(I, I, I, I, I, I, I, "cart").name
    'cart'
    >>> lqg_plant(np.eye(2), I, I, I, I, I, I, "cart")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.InputError: cart.B: expected 2 rows, got shape (1, 1)
    """
    A = validation.matrix(f"{name}.A", A, square=True)
    n = A.shape[0]
    B = validation.matrix(f"{name}.B", B, rows=n)
    C = validation.matrix(f"{name}.C", C, cols=n)
    Q = validation.matrix(f"{name}.Q", Q, rows=n, cols=n)
    R = validation.matrix(f"{name}.R", R, rows=B.shape[1], cols=B.shape[1])
    W = validation.matrix(f"{name}.W", W, rows=n, cols=n)
    if V is not None:
        V = validation.matrix(f"{name}.V", V, rows=C.shape[0], cols=C.shape[0])
    return LQGPlant(A, B, C, Q, R, W, V, name)


def perfect_measurement(p: LQGPlant) -> LQGPlant:
    """The same plant with ``C = I`` and ``V = 0`` (the state is measured exactly).

    Examples
    --------
    >>> from coop.cooperative import prediction
    >>> plants = prediction.random_plants(n=2, m=1, p=1, N=2)  # the published example's generator
    >>> exact = prediction.perfect_measurement(plants[0])
    >>> exact.V is None, exact.C.tolist()
    (True, [[1.0, 0.0], [0.0, 1.0]])
    """
    return LQGPlant(p.A, p.B, np.eye(p.A.shape[0]), p.Q, p.R, p.W, None, p.name)


def random_plants(n: int, m: int, p: int, N: int, seed: int = 20) -> list[LQGPlant]:
    """The random plants of the published example (``systems(n, m, p, N, M, seed)``), drawn in
    the same order from numpy's legacy generator seeded with ``seed``: per plant, ``A`` uniform
    on [0, 1) redrawn until its largest eigenvalue is at least 1 (unstable), then ``B``, ``C``
    uniform, then ``Q, R, W, V`` each ``(M + M')/2 + k I`` with ``M`` uniform ``k x k``.

    Examples
    --------
    >>> from coop.cooperative import prediction
    >>> plants = prediction.random_plants(n=2, m=1, p=1, N=2)  # the published example's generator
    >>> import numpy as np
    >>> len(plants), bool(max(abs(np.linalg.eigvals(plants[0].A))) >= 1)  # unstable
    (2, True)
    """
    rng = np.random.RandomState(seed)

    def spd(k):
        M = rng.rand(k, k)
        return 0.5 * (M + M.T) + k * np.eye(k)

    out = []
    for i in range(N):
        for _ in range(9999):
            A = rng.rand(n, n)
            if not np.max(linalg.eigvals(A)) < 1:
                break
        B, C = rng.rand(n, m), rng.rand(p, n)
        Q, R, W, V = spd(n), spd(m), spd(n), spd(p)
        out.append(LQGPlant(A, B, C, Q, R, W, V, f"plant {i + 1}"))
    return out


def elapsed(sequence: Sequence[int], i: int) -> list[int]:
    """``tau_i(n)``: steps since plant ``i`` (0-based) was last updated, at each phase of the
    periodic sequence (0 at its own updates).

    Examples
    --------
    >>> from coop.cooperative.prediction import elapsed
    >>> elapsed((0, 1, 1), 0), elapsed((0, 1, 1), 1)
    ([0, 1, 2], [1, 0, 0])
    """
    seq = list(sequence)
    if i not in seq:
        raise InputError("sequence", f"a sequence that updates plant {i + 1}", str(seq))
    k, out = 0, []
    for j in seq * 2:  # two periods: the second has seen an update of plant i
        k = 0 if j == i else k + 1
        out.append(k)
    return out[len(seq) :]


def _plant_terms(p: LQGPlant):
    S = linalg.solve_discrete_are(p.A, p.B, p.Q, p.R)
    G = p.B.T @ S @ p.B + p.R
    L = np.linalg.solve(G, p.B.T @ S @ p.A)
    M = L.T @ G @ L
    n = p.A.shape[0]
    if p.V is None:
        F, N = np.zeros((n, n)), p.W
    else:
        P = linalg.solve_discrete_are(p.A.T, p.C.T, p.W, p.V)
        K = P @ p.C.T @ np.linalg.inv(p.C @ P @ p.C.T + p.V)
        F, N = (np.eye(n) - K @ p.C) @ P, K @ p.C @ P
    return S, M, F, N


def _loop_cost(p: LQGPlant, terms, taus) -> float:
    S, M, F, N = terms
    Z = [np.zeros_like(p.A)]
    for _ in range(max(taus)):
        Z.append(p.A @ Z[-1] @ p.A.T + N)
    return float(np.trace(S @ p.W) + np.trace(F @ M) + np.mean([np.trace(M @ Z[t]) for t in taus]))


def schedule_cost(plants: Sequence[LQGPlant], sequence: Sequence[int] | None) -> float:
    """The per-step average LQG cost of a periodic sequence (0-based; ``None``: every plant
    updated at every step), summed over the plants (module docstring).

    Examples
    --------
    Updating every plant at every step (``None``) is the lower bound of any schedule:

    >>> from coop.cooperative import prediction
    >>> plants = prediction.random_plants(n=2, m=1, p=1, N=2)  # the published example's generator
    >>> prediction.schedule_cost(plants, None) < prediction.schedule_cost(plants, (0, 1))
    True
    """
    return sum(
        _loop_cost(p, _plant_terms(p), [0] if sequence is None else elapsed(sequence, i))
        for i, p in enumerate(plants)
    )


def to_plants(plants: Sequence[LQGPlant]) -> list[Plant]:
    """The same plants in this library's formulation: discrete, state feedback, ``z = [Q^1/2 x;
    R^1/2 u]``, disturbance input ``H = W^1/2`` (its columns' costs add up to the white-noise
    average).

    Examples
    --------
    >>> from coop.cooperative import prediction
    >>> plants = prediction.random_plants(n=2, m=1, p=1, N=2)  # the published example's generator
    >>> [p.name for p in prediction.to_plants(plants)]
    ['plant 1', 'plant 2']
    """
    out = []
    for p in plants:
        n, m = p.B.shape
        Qh, Rh, Wh = (np.real(linalg.sqrtm(X)) for X in (p.Q, p.R, p.W))
        C = np.vstack([Qh, np.zeros((m, n))])
        D = np.vstack([np.zeros((n, m)), Rh])
        out.append(plant(p.A, p.B, C, D, Wh, p.name, discrete=True))
    return out


def best_schedule(plants: Sequence[LQGPlant], kappa: int) -> tuple[tuple, float]:
    """The cheapest sequence of ``C(kappa)`` for :func:`schedule_cost`, by exhaustive search
    (``N^kappa`` sequences; ties go to the lowest thesis index). Returns ``(sequence, cost)``.

    Examples
    --------
    >>> from coop.cooperative import prediction
    >>> plants = prediction.random_plants(n=2, m=1, p=1, N=2)  # the published example's generator
    >>> sequence, cost = prediction.best_schedule(plants, 3)
    >>> sequence, round(cost, 2)
    ((0, 0, 1), 288.07)
    """
    from coop.sequences import (
        best_of,
        require_period_serves_all,
        sequences,
        thesis_index,
        unserved,
    )

    N = len(plants)
    terms = [_plant_terms(p) for p in plants]
    rows = [
        (
            seq,
            sum(_loop_cost(p, t, elapsed(seq, i)) for i, (p, t) in enumerate(zip(plants, terms))),
        )
        for seq in sequences(N, kappa)
        if not unserved(seq, N)
    ]
    if not rows:
        require_period_serves_all(N, kappa)
    return best_of(rows, lambda r: r[1], lambda r: thesis_index(r[0], N))
