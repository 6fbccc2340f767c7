"""Packet loss: each update is lost with probability ``p`` (beyond the thesis).

At a step where plant ``i`` is scheduled, its update ``u_i[n] = L x_i[n]`` reaches the actuator
with probability ``1 - p``, independently of every other step; when it is lost the plant holds
``u_i[n] = u_i[n-1]``, exactly as if it had not been served (the held mode of eq. 4.14).

**Periodic schedules, exact.** With fixed (possibly phase-dependent) gains each plant is a
periodic Markov jump linear system on ``eta_i = [x_i; u_i[n-1]]``, and the expected cost from
``eta_i[0] = [H_i; 0]`` is ``Tr(H' P[0] H)`` with the *expected* periodic Lyapunov recursion

    P[k] = (1 - p) (A_s' P[k+1] A_s + C_s' C_s) + p (A_h' P[k+1] A_h + C_h' C_h)   (scheduled)
    P[k] = A_h' P[k+1] A_h + C_h' C_h                                             (not scheduled)

(``A_s, C_s`` the served closed loop of eqs. 4.15-4.17, ``A_h, C_h`` the held one). Over a
period it is an affine map of ``vec P[0]``; its linear part ``T(p)`` is the second-moment
operator, the closed loop is mean-square stable iff ``rho(T(p)) < 1``, and then
``vec P[0] = (I - T)^-1 q`` exactly. :func:`ms_stability_limit` finds the largest ``p``.

**State-dependent rules, Monte Carlo.** The coordinator (4.21) and try-once-discard decide from
the state, so the cost is estimated by simulation: trials are simulated together (vectorised
across trials), in fixed chunks with their own seeds from one ``numpy.random.SeedSequence``,
on any ``concurrent.futures.Executor`` (a dask client's ``get_executor()`` works unchanged). The
result does not depend on the executor or the number of workers.
"""

from __future__ import annotations

import concurrent.futures as cf
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from coop import objective
from coop import validation
from coop.cooperative.laws import grew, horizon, periodic_laws
from coop.cooperative.model import Network, SampledPlant
from coop.cooperative.schedulers import Comparison, PeriodicLaw, law_modes, named_row
from coop.errors import InputError, NotStableError

__all__ = [
    "probability",
    "second_moment_operator",
    "fourth_moment_radius",
    "variance_finite",
    "expected_cost",
    "ms_stability_limit",
    "MonteCarlo",
    "monte_carlo",
    "monte_carlo_laws",
    "StackedModes",
    "stacked_modes",
    "CHUNK",
    "MAX_STEPS",
    "MAX_TRIALS",
    "check_trials",
    "energy_rate",
    "LossRow",
    "LossStudy",
    "loss_study",
]

#: Trials per Monte Carlo task (fixed, so that results do not depend on the executor).
CHUNK = 250
#: Most Monte Carlo trials one estimate may ask for (memory stays bounded by :data:`CHUNK`
#: whatever the count; this bounds the time).
MAX_TRIALS = 10_000_000


def probability(p, name: str = "loss probability p") -> float:
    """A loss probability in ``[0, 1)``, or :class:`InputError` naming ``name``.

    Examples
    --------
    >>> from coop.cooperative.packet_loss import probability
    >>> probability("0.2")
    0.2
    >>> probability(1.0)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.InputError: loss probability p: expected a number in [0, 1), got 1.0
    """
    try:
        p = float(p)
    except (TypeError, ValueError):
        raise InputError(name, "a number in [0, 1)", repr(p)) from None
    if not np.isfinite(p) or not 0.0 <= p < 1.0:
        raise InputError(name, "a number in [0, 1)", repr(p))
    return p


def _modes(sp: SampledPlant, law: PeriodicLaw):
    As, Cs = law_modes(sp, law)
    Ah, _, Ch, _ = sp.held()
    return As, Cs, Ah, Ch


def _kron_T(A: np.ndarray) -> np.ndarray:
    """The matrix of ``P -> A' P A`` on ``vec P`` (column-major)."""
    return np.kron(A.T, A.T)


def _expected_steps(sp: SampledPlant, law: PeriodicLaw, p: float) -> tuple[list, list]:
    """``(M_k, q_k)`` of the expected Lyapunov recursion ``vec P[k] = q_k + M_k vec P[k+1]``
    (module docstring) at each phase of the period."""
    As, Cs, Ah, Ch = _modes(sp, law)
    Th, Qh = _kron_T(Ah), (Ch.T @ Ch).reshape(-1, order="F")
    Ms, qs = [], []
    for k in range(law.kappa):
        if law.L[k] is not None:
            Ms.append((1 - p) * _kron_T(As[k]) + p * Th)
            qs.append((1 - p) * (Cs[k].T @ Cs[k]).reshape(-1, order="F") + p * Qh)
        else:
            Ms.append(Th)
            qs.append(Qh)
    return Ms, qs


def second_moment_operator(sp: SampledPlant, law: PeriodicLaw, p: float) -> np.ndarray:
    """``T(p)``: the linear part of the expected Lyapunov map over one period, on ``vec P[0]``.

    Examples
    --------
    >>> import coop
    >>> from coop.cooperative import laws, packet_loss
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> periodic = laws.periodic_laws(net, d.sequence, d.gains)
    >>> packet_loss.second_moment_operator(net.plants[0], periodic[0], 0.1).shape  # on vec P[0]
    (4, 4)
    """
    T = np.eye(sp.H_aug.shape[0] ** 2)
    for M in _expected_steps(sp, law, p)[0]:  # P[0] = M_0 M_1 ... M_{kappa-1} P[kappa] + ...
        T = T @ M
    return T


def _expected_P(sp: SampledPlant, law: PeriodicLaw, p: float) -> list:
    Ms, qs = _expected_steps(sp, law, p)
    d, kappa = sp.H_aug.shape[0], law.kappa
    # vec P[0] = q_0 + M_0 q_1 + M_0 M_1 q_2 + ... + (M_0 ... M_{kappa-1}) vec P[0]
    T, q = np.eye(d * d), np.zeros(d * d)
    for k in range(kappa):
        q = q + T @ qs[k]
        T = T @ Ms[k]
    rho = float(np.max(np.abs(np.linalg.eigvals(T))))
    if rho >= 1.0:
        raise NotStableError(
            f"{sp.name}: expected cost at p = {p:g}",
            "a mean-square stable closed loop (spectral radius of the second-moment operator < 1)",
            f"{rho:.6g}",
        )
    P0 = np.linalg.solve(np.eye(d * d) - T, q).reshape(d, d, order="F")
    P = [None] * kappa
    P[0] = (P0 + P0.T) / 2
    nxt = P[0]
    for k in range(kappa - 1, 0, -1):
        v = qs[k] + Ms[k] @ nxt.reshape(-1, order="F")
        P[k] = v.reshape(d, d, order="F")
        P[k] = (P[k] + P[k].T) / 2
        nxt = P[k]
    return P


def expected_cost(
    net: Network, laws: Sequence[PeriodicLaw], p: float, kind: str = "impulse"
) -> float:
    """The exact expected cost of periodic laws under loss probability ``p``.

    Raises
    ------
    NotStableError
        If some plant is not mean-square stable at ``p`` (the expected cost is infinite).

    Examples
    --------
    At ``p = 0`` it is the guaranteed cost; losses raise it:

    >>> import coop
    >>> from coop.cooperative import laws, packet_loss
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> periodic = laws.periodic_laws(net, d.sequence, d.gains)
    >>> abs(packet_loss.expected_cost(net, periodic, 0.0) / d.guaranteed_cost - 1) < 1e-9
    True
    >>> packet_loss.expected_cost(net, periodic, 0.1) > d.guaranteed_cost
    True
    """
    p = probability(p)
    objective.check(kind, "kind")
    total = 0.0
    for sp, law in zip(net.plants, laws):
        total += objective.reduce(objective.phase_costs(sp.H_aug, _expected_P(sp, law, p)), kind)
    return total


def _symmetric_basis(d: int) -> np.ndarray:
    """An orthonormal basis (columns) of the symmetric tensors of order 4 on ``R^d``,
    ``C(d + 3, 4)`` of them, as vectors of length ``d^4``."""
    import itertools

    cols = []
    for idx in itertools.combinations_with_replacement(range(d), 4):
        v = np.zeros((d,) * 4)
        for perm in set(itertools.permutations(idx)):
            v[perm] = 1.0
        cols.append(v.reshape(-1) / np.linalg.norm(v))
    return np.column_stack(cols)


def fourth_moment_radius(sp: SampledPlant, law: PeriodicLaw, p: float) -> float:
    """Spectral radius of the fourth-moment operator over one period, ``E[eta (x) eta (x) eta (x)
    eta]`` (each mode acting on all four indices, weighted by its probability). The cost's
    variance is finite only where it is below 1, which can fail well before mean-square
    stability; then a Monte Carlo confidence interval is not valid.

    The fourth moment is a symmetric tensor, and the operator maps symmetric tensors to
    symmetric tensors, so it is restricted to that subspace (dimension ``C(d + 3, 4)``, 70 for
    ``d = 5`` instead of 625) and its eigenvalues are computed densely.

    Examples
    --------
    >>> import coop
    >>> from coop.cooperative import laws, packet_loss
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> periodic = laws.periodic_laws(net, d.sequence, d.gains)
    >>> packet_loss.fourth_moment_radius(net.plants[0], periodic[0], 0.1) < 1
    True
    """
    As, _, Ah, _ = _modes(sp, law)
    d = Ah.shape[0]
    S = _symmetric_basis(d)

    def act(A, X):
        # (A (x) A (x) A (x) A) X: contract the first index and move it last, four times
        for _ in range(4):
            X = (A @ X.reshape(d, -1)).reshape(d, d, d, d).transpose(1, 2, 3, 0)
        return X

    Y = S.T.reshape(-1, d, d, d, d)  # one symmetric basis tensor per row
    out = []
    for X in Y:
        for k in range(law.kappa):
            X = (1 - p) * act(As[k], X) + p * act(Ah, X) if law.L[k] is not None else act(Ah, X)
        out.append(X.reshape(-1))
    M = S.T @ np.column_stack(out)
    return float(np.max(np.abs(np.linalg.eigvals(M))))


def variance_finite(net: Network, laws: Sequence[PeriodicLaw], p: float) -> bool:
    """Whether the cost of periodic laws has a finite variance at ``p`` (fourth moments decay).

    Examples
    --------
    >>> import coop
    >>> from coop.cooperative import laws, packet_loss
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> periodic = laws.periodic_laws(net, d.sequence, d.gains)
    >>> packet_loss.variance_finite(net, periodic, 0.1)
    True
    """
    return all(fourth_moment_radius(sp, law, p) < 1.0 for sp, law in zip(net.plants, laws))


def energy_rate(net: Network, laws: Sequence[PeriodicLaw], p: float) -> float:
    """The factor by which periodic laws' second moment ``E[eta eta']`` grows per period at
    loss probability ``p``: the largest spectral radius of the plants'
    :func:`second_moment_operator` (the loop is mean-square stable iff it is below 1). It is
    the ``rate`` of :func:`coop.cooperative.laws.horizon` under loss.

    Examples
    --------
    Without loss it is the square of the monodromy's spectral radius, the lossless rate:

    >>> from coop.lyapunov import monodromy_radius
    >>> import coop
    >>> from coop.cooperative import laws, packet_loss
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> periodic = laws.periodic_laws(net, d.sequence, d.gains)
    >>> rho = max(
    ...     monodromy_radius(laws.law_modes(sp, lw)[0]) for sp, lw in zip(net.plants, periodic)
    ... )
    >>> abs(packet_loss.energy_rate(net, periodic, 0.0) / rho**2 - 1) < 1e-9
    True
    """
    return max(
        float(np.max(np.abs(np.linalg.eigvals(second_moment_operator(sp, law, p)))))
        for sp, law in zip(net.plants, laws)
    )


def ms_stability_limit(
    net: Network, laws: Sequence[PeriodicLaw], grid: int = 200, tol: float = 1e-6
) -> float:
    """The largest loss probability at which periodic laws stay mean-square stable.

    ``rho(T(p))`` is scanned on ``grid`` points of ``[0, 1)``; the first crossing of 1 is
    refined by bisection to ``tol``. Returns 1.0 if no crossing is found below 1 (the loop is
    mean-square stable for every ``p < 1`` on the grid). Raises :class:`NotStableError` if the
    lossless loop is not stable.

    Examples
    --------
    >>> import coop
    >>> from coop.cooperative import laws, packet_loss
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> periodic = laws.periodic_laws(net, d.sequence, d.gains)
    >>> p_max = packet_loss.ms_stability_limit(net, periodic)
    >>> rate = [packet_loss.energy_rate(net, periodic, q) for q in (0.99 * p_max, 1.01 * p_max)]
    >>> rate[0] < 1 < rate[1]
    True
    """
    if energy_rate(net, laws, 0.0) >= 1.0:
        raise NotStableError(
            "ms_stability_limit", "a stable lossless closed loop", "rho >= 1 at p = 0"
        )
    ps = np.linspace(0.0, 1.0, grid + 1)[1:-1]
    lo, hi = 0.0, None
    for p in ps:
        if energy_rate(net, laws, float(p)) >= 1.0:
            hi = float(p)
            break
        lo = float(p)
    if hi is None:
        return 1.0
    while hi - lo > tol:
        mid = (lo + hi) / 2
        if energy_rate(net, laws, mid) >= 1.0:
            hi = mid
        else:
            lo = mid
    return lo


@dataclass(frozen=True)
class StackedModes:
    """The network on the stacked state, one mode per served plant plus ``N`` = nobody served
    (every plant holds: the update was lost).

    Examples
    --------
    >>> import coop
    >>> from coop.cooperative import laws, packet_loss
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> periodic = laws.periodic_laws(net, d.sequence, d.gains)
    >>> packet_loss.stacked_modes(net, d.gains).A.shape  # plant 1, plant 2, nobody (lost)
    (3, 4, 4)
    """

    A: np.ndarray  # (N + 1, d, d)
    Q: np.ndarray  # (N + 1, d, d): C_j' C_j
    H: np.ndarray  # (d, q): the stacked impulse directions (one column per disturbance)
    sizes: tuple
    units: np.ndarray | None = None  # (d,): Network.state_units, for the energies x'x


def stacked_modes(net: Network, gains: Sequence) -> StackedModes:
    """:class:`StackedModes` for constant gains ``(L_i, K_i)``.

    Examples
    --------
    >>> import coop
    >>> from coop.cooperative import laws, packet_loss
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> periodic = laws.periodic_laws(net, d.sequence, d.gains)
    >>> modes = packet_loss.stacked_modes(net, d.gains)
    >>> modes.Q.shape, modes.H.shape  # one disturbance per plant, stacked: H = [H_1; H_2]
    ((3, 4, 4), (4, 1))
    """
    from coop.cooperative import analysis

    system = analysis.closed_loop_system(net, gains)
    held_A, held_C = [], []
    for sp in net.plants:
        A, _, C, _ = sp.held()
        held_A.append(A)
        held_C.append(C)
    from scipy import linalg

    A = np.stack(list(system.A) + [linalg.block_diag(*held_A)])
    Cs = list(system.C) + [linalg.block_diag(*held_C)]
    Q = np.stack([C.T @ C for C in Cs])
    sizes = tuple(sp.n + sp.m for sp in net.plants)
    return StackedModes(A, Q, system.x0(0), sizes, net.state_units())


@dataclass(frozen=True)
class MonteCarlo:
    """A Monte Carlo estimate of the expected cost.

    Examples
    --------
    The estimate brackets the exact expected cost:

    >>> import coop
    >>> from coop.cooperative import laws, packet_loss
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> periodic = laws.periodic_laws(net, d.sequence, d.gains)
    >>> mc = packet_loss.monte_carlo_laws(net, periodic, 0.1, 2000, seed=0, steps=60)
    >>> exact = packet_loss.expected_cost(net, periodic, 0.1)
    >>> mc.trials, mc.diverged, mc.ci95[0] < exact < mc.ci95[1]
    (2000, 0, True)
    """

    name: str
    probability: float
    trials: int
    mean_cost: float | None  # None when a trial diverged: the mean is then undefined
    ci95: tuple | None
    unstable_fraction: float  # trials that diverged or ended above their initial energy
    steps: int
    costs: np.ndarray
    diverged: int = 0  # trials whose state overflowed to inf or NaN
    partial: bool = False  # Ctrl-C stopped it: ``trials`` is the count done

    def to_dict(self) -> dict:
        return {
            "mean_cost": self.mean_cost,
            "ci95": None if self.ci95 is None else list(self.ci95),
            "unstable_fraction": self.unstable_fraction,
            "diverged": self.diverged > 0,
            "diverged_trials": self.diverged,
            "trials_done": self.trials,
            "partial": self.partial,
        }


def _chunk(args):
    """Simulate ``n`` trials together; returns (cost per trial, unstable flag per trial)."""
    (modes, rule, rule_data, kappa, p, n, steps, seed, average) = args
    rng = np.random.default_rng(seed)
    A, Q, H = modes.A, modes.Q, modes.H
    N = A.shape[0] - 1
    q = H.shape[1]
    start = (np.arange(n) % kappa) if average else np.zeros(n, dtype=int)
    # (n, q, d): one trajectory per trial and impulse column; the columns' costs add up (as in
    # eq. 2.26), each column with its own decisions and the trial's losses
    x = np.repeat(H.T[None, :, :], n, axis=0)
    e0 = _energy(x, modes.units)
    cost = np.zeros(n)
    with np.errstate(over="ignore", invalid="ignore"):  # a diverging trial is counted below
        cost, x = _run_rule(x, cost, start, steps, kappa, rule, rule_data, q, N, rng, p, A, Q)
        e1 = _energy(x, modes.units)
    return cost, grew(e0, e1)


def _energy(x, units):
    """Each trial's ``x'x`` over its impulse columns (``x``: (trials, q, d)), the states divided
    by ``units`` first (:meth:`coop.Network.state_units`; ``None``: as they are)."""
    if units is not None:
        x = x / units
    return np.einsum("tqd,tqd->t", x, x)


def _run_rule(x, cost, start, steps, kappa, rule, rule_data, q, N, rng, p, A, Q):
    """The steps of :func:`_chunk` (the state-dependent rules). The rows of ``x`` (a trial's
    impulse column each) that share a phase, then a mode, are advanced together: one matrix
    product each, not a gather of every row's ``(N, d, d)`` matrices (at N = 8, 30 states,
    that took 8x longer)."""
    n, _, d = x.shape
    pick = np.argmin if rule == "coordinator" else np.argmax
    x = x.reshape(n * q, d)
    for step in range(steps):
        phase = np.repeat((start + step) % kappa, q)
        sigma = np.empty(n * q, dtype=int)
        for k in np.unique(phase):
            rows = phase == k
            xs = x[rows]
            # each plant's value x' M_j x (M = rule_data[k], (N, d, d))
            sigma[rows] = pick(
                np.einsum("rjd,rd->rj", np.tensordot(xs, rule_data[k], (1, 2)), xs), axis=1
            )
        lost = np.repeat(rng.random(n) < p, q)
        mode = np.where(lost, N, sigma)
        step_cost, moved = np.empty(n * q), np.empty_like(x)
        for j in np.unique(mode):
            rows = mode == j
            xs = x[rows]
            step_cost[rows] = np.einsum("rd,rd->r", xs @ Q[j], xs)
            moved[rows] = xs @ A[j].T
        cost += step_cost.reshape(n, q).sum(axis=1)
        x = moved
    return cost, x.reshape(n, q, d)


def _chunk_laws(args):
    """Periodic laws: each plant on its own (a fixed schedule decouples them), vectorised."""
    (modes_per_plant, kappa, p, n, steps, seed, average) = args
    rng = np.random.default_rng(seed)
    start = (np.arange(n) % kappa) if average else np.zeros(n, dtype=int)
    cost, unstable = np.zeros(n), np.zeros(n, dtype=bool)
    with np.errstate(over="ignore", invalid="ignore"):  # a diverging trial is counted as such
        for As, Qs, Ah, Qh, scheduled, H, units in modes_per_plant:
            A = np.concatenate([As, Ah[None]])  # index kappa = lost (hold)
            Q = np.concatenate([Qs, Qh[None]])
            x = np.repeat(H.T[None, :, :], n, axis=0)
            e0 = _energy(x, units)
            for step in range(steps):
                k = (start + step) % kappa
                lost = scheduled[k] & (rng.random(n) < p)
                mode = np.where(lost, kappa, k)
                cost += np.einsum("tqd,tde,tqe->t", x, Q[mode], x)
                x = np.einsum("tde,tqe->tqd", A[mode], x)
            e1 = _energy(x, units)
            unstable |= grew(e0, e1)
    return cost, unstable


def monte_carlo_laws(
    net: Network,
    laws: Sequence[PeriodicLaw],
    p: float,
    trials: int,
    *,
    seed: int = 0,
    steps: int,
    kind: str = "impulse",
    executor: cf.Executor | None = None,
    name: str = "periodic",
) -> MonteCarlo:
    """Monte Carlo expected cost of periodic laws under loss ``p`` (the check of
    :func:`expected_cost`; also for phase-dependent gains and for every plant served each step).
    Each plant's scheduled updates are lost independently with probability ``p``.

    Examples
    --------
    >>> import coop
    >>> from coop.cooperative import laws, packet_loss
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> periodic = laws.periodic_laws(net, d.sequence, d.gains)
    >>> mc = packet_loss.monte_carlo_laws(net, periodic, 0.1, 500, seed=1, steps=60)
    >>> mc.name, mc.probability, mc.costs.shape
    ('periodic', 0.1, (500,))
    """
    p = probability(p)
    trials = check_trials(trials)
    steps = validation.integer_at_least("steps", steps, 1)
    objective.check(kind, "kind")
    kappa = laws[0].kappa
    if any(law.kappa != kappa for law in laws):
        raise InputError("laws", "one period for every plant", str([law.kappa for law in laws]))
    per_plant = []
    for sp, law in zip(net.plants, laws):
        As, Cs, Ah, Ch = _modes(sp, law)
        per_plant.append(
            (
                np.stack(As),
                np.stack([C.T @ C for C in Cs]),
                Ah,
                Ch.T @ Ch,
                np.array([L is not None for L in law.L]),
                sp.H_aug,
                sp.state_units(),
            )
        )
    tasks = [
        (per_plant, kappa, p, n, steps, ss, kind == "average") for n, ss in _chunks(trials, seed)
    ]
    return _summarise(name, p, trials, steps, _run_chunks(_chunk_laws, tasks, executor))


def check_trials(trials, name: str = "trials") -> int:
    """``trials`` as an int in ``1..MAX_TRIALS``, or :class:`InputError` naming ``name``.

    Examples
    --------
    >>> from coop.cooperative.packet_loss import check_trials
    >>> check_trials(500)
    500
    >>> check_trials(0)
    Traceback (most recent call last):
        ...
    coop.errors.InputError: trials: expected an integer >= 1, got 0
    """
    trials = validation.integer_at_least(name, trials, 1)
    if trials > MAX_TRIALS:
        raise InputError(name, f"at most {MAX_TRIALS} Monte Carlo trials", repr(trials))
    return trials


def _chunks(trials: int, seed: int) -> list:
    """``(trials, seed)`` of each Monte Carlo task: :data:`CHUNK` trials each, seeds spawned
    from one ``SeedSequence`` (so the estimate does not depend on the executor)."""
    sizes = [CHUNK] * (trials // CHUNK) + ([trials % CHUNK] if trials % CHUNK else [])
    return list(zip(sizes, np.random.SeedSequence(seed).spawn(len(sizes))))


def _run_chunks(task, tasks, executor):
    """``[task(t) for t in tasks]`` (on ``executor`` if given) and whether Ctrl-C stopped it: the
    chunks finished before an interrupt are kept; with none finished, the interrupt propagates."""
    results = []
    try:
        for r in executor.map(task, tasks) if executor else map(task, tasks):
            results.append(r)
    except KeyboardInterrupt:
        if not results:
            raise
        return results, True
    return results, False


def _summarise(name, p, trials, steps, outcome) -> MonteCarlo:
    """The estimate, or, when any trial's cost overflowed (diverged to inf or NaN), no mean and
    no interval: the count of diverged trials says why. ``outcome`` is :func:`_run_chunks`'s; an
    interrupted run is the estimate of the trials done, marked partial."""
    results, partial = outcome
    costs = np.concatenate([c for c, _ in results])
    trials = int(costs.size)
    unstable = np.concatenate([u for _, u in results])
    diverged = int(np.count_nonzero(~np.isfinite(costs)))
    if diverged:
        return MonteCarlo(
            name, p, trials, None, None, float(unstable.mean()), steps, costs, diverged, partial
        )
    mean = float(costs.mean())
    half = 1.96 * float(costs.std(ddof=1)) / float(np.sqrt(trials)) if trials > 1 else 0.0
    return MonteCarlo(
        name,
        p,
        trials,
        mean,
        (mean - half, mean + half),
        float(unstable.mean()),
        steps,
        costs,
        0,
        partial,
    )


def monte_carlo(
    net: Network,
    gains: Sequence,
    rule: str,
    p: float,
    trials: int,
    *,
    seed: int = 0,
    steps: int,
    kappa: int,
    sequence: Sequence[int] | None = None,
    P_blocks: Sequence | None = None,
    kind: str = "impulse",
    executor: cf.Executor | None = None,
    name: str | None = None,
) -> MonteCarlo:
    """Monte Carlo expected cost of a scheduler with constant gains under loss ``p``.

    Parameters
    ----------
    rule : ``"periodic"``, ``"coordinator"`` or ``"tod"``
        ``"periodic"`` needs ``sequence``, and is :func:`monte_carlo_laws` of its
        :func:`~coop.cooperative.laws.periodic_laws` (a lost update holds the served plant's
        input, whichever way it is simulated); ``"coordinator"`` (4.21) and ``"tod"``
        (max ``eta_i' P_i[k] eta_i``) need ``P_blocks[i][k]``, each plant's Corollary 4.1
        ``P_i[k]``. The rules decide from the state as if every update arrived (a lost update is
        not observed by the scheduler).
    trials : int
        At least 1. For ``kind="average"`` trial ``t`` starts its impulse at phase ``t mod kappa``.
    steps : int
        The horizon; a trial whose ``eta' eta`` at the end exceeds its initial value counts as
        unstable.

    Examples
    --------
    >>> import coop
    >>> from coop.cooperative import laws, packet_loss
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> periodic = laws.periodic_laws(net, d.sequence, d.gains)
    >>> mc = packet_loss.monte_carlo(net, d.gains, "periodic", 0.1, 2000, seed=0, steps=60,
    ...                             kappa=2, sequence=d.sequence)
    >>> mc.ci95[0] < packet_loss.expected_cost(net, periodic, 0.1) < mc.ci95[1]
    True
    """
    p = probability(p)
    trials = check_trials(trials)
    steps = validation.integer_at_least("steps", steps, 1)
    objective.check(kind, "kind")
    if rule not in ("periodic", "coordinator", "tod"):
        raise InputError("rule", "'periodic', 'coordinator' or 'tod'", repr(rule))
    N = net.N
    if rule == "periodic":
        if sequence is None:
            raise InputError("sequence", "the periodic sequence", "missing")
        seq = validation.sequence("sequence", sequence, N)
        return monte_carlo_laws(
            net,
            periodic_laws(net, seq, gains),
            p,
            trials,
            seed=seed,
            steps=steps,
            kind=kind,
            executor=executor,
            name=name or rule,
        )
    if P_blocks is None:
        raise InputError("P_blocks", "each plant's P_i[k]", "missing")
    from scipy import linalg

    modes = stacked_modes(net, gains)
    offsets = np.concatenate([[0], np.cumsum(modes.sizes)])
    d = modes.A.shape[1]
    data = np.zeros((kappa, N, d, d))
    for k in range(kappa):
        if rule == "coordinator":
            Pnext = linalg.block_diag(*[Pi[(k + 1) % kappa] for Pi in P_blocks])
            for j in range(N):
                data[k, j] = modes.A[j].T @ Pnext @ modes.A[j] + modes.Q[j]
        else:
            for i in range(N):
                s = slice(offsets[i], offsets[i + 1])
                data[k, i][s, s] = P_blocks[i][k]
    tasks = [
        (modes, rule, data, kappa, p, n, steps, ss, kind == "average")
        for n, ss in _chunks(trials, seed)
    ]
    return _summarise(name or rule, p, trials, steps, _run_chunks(_chunk, tasks, executor))


@dataclass(frozen=True)
class LossRow:
    """One scheduler under loss: the exact expected cost where it exists, and Monte Carlo.

    Examples
    --------
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> study = coop.loss_study(coop.compare(two_integrators(), 2), 0.1, 200)
    >>> row = study.row("periodic")
    >>> row.name, row.expected_cost is not None, row.ms_stability_limit > 0.1
    ('periodic', True, True)
    """

    name: str
    expected_cost: float | None  # exact (periodic schedulers, mean-square stable), else None
    monte_carlo: MonteCarlo | None  # None only for a scheduler that is infeasible (note says why)
    ms_stability_limit: float | None  # periodic schedulers only
    variance_finite: bool | None  # periodic schedulers only: is the CI meaningful?
    note: str = ""

    def to_dict(self) -> dict:
        mc = (
            self.monte_carlo.to_dict()
            if self.monte_carlo is not None
            else {"mean_cost": None, "ci95": None, "unstable_fraction": None}
        )
        return {
            "name": self.name,
            "expected_cost": self.expected_cost,
            **mc,
            "ms_stability_limit": self.ms_stability_limit,
            "variance_finite": self.variance_finite,
            "note": self.note,
        }


@dataclass(frozen=True)
class LossStudy:
    """Every scheduler of a :class:`coop.cooperative.schedulers.Comparison` under loss ``p``
    (what :func:`loss_study` returns).

    Examples
    --------
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> study = coop.loss_study(coop.compare(net, 2), p=0.0, trials=4, seed=0)
    >>> row = study.row("periodic")   # at p = 0, the lossless exact cost
    >>> study.probability, round(row.expected_cost, 4)
    (0.0, 2.7246)
    """

    probability: float
    trials: int
    steps: int
    rows: tuple
    partial: bool = False  # Ctrl-C stopped it: the rows after the interrupted one were not run

    def row(self, name: str) -> LossRow:
        return named_row(self.rows, name)

    def to_dict(self) -> dict:
        """The ``loss`` object of ``python -m coop compare --loss P --json``."""
        return {
            "probability": self.probability,
            "trials": self.trials,
            "steps": self.steps,
            "schedulers": [r.to_dict() for r in self.rows],
            "partial": self.partial,
        }


#: Longest Monte Carlo horizon (steps) that :func:`coop.loss_study` chooses by itself.
MAX_STEPS = 5000


def loss_study(
    comparison,
    p: float,
    trials: int,
    *,
    seed: int = 0,
    steps: int | None = None,
    executor: cf.Executor | None = None,
    limits: dict | None = None,
) -> LossStudy:
    """Every scheduler of ``comparison`` under loss probability ``p``.

    Periodic schedulers (``periodic``, ``round-robin``, ``periodic-lqr``, ``unconstrained``)
    get the exact expected cost (``None`` if not mean-square stable at ``p``), their stability
    limit, and a Monte Carlo run as a check; the coordinator and ``tod`` get Monte Carlo only.
    The horizon is the periodic design's (:func:`coop.cooperative.laws.horizon` at ``p``) unless
    ``steps`` is given.
    ``limits`` (scheduler name to stability limit) saves recomputing them over a grid of ``p``.

    Ctrl-C keeps what is done: the interrupted scheduler's Monte Carlo over the trials finished
    (marked partial, with their count), the schedulers not reached listed as not run, and the
    study marked ``partial``; before any trial is finished the interrupt propagates.

    Parameters
    ----------
    comparison : Comparison
        The schedulers to study (:func:`coop.compare`).
    p : float
        The probability that an update is lost, in ``[0, 1)``.
    trials : int
        Monte Carlo trials per scheduler (at least 1).
    seed : int
        The Monte Carlo's seed (the result is reproducible).
    steps : int, optional
        The horizon.
    executor : concurrent.futures.Executor, optional
        Runs the trials in chunks.
    limits : dict, optional
        Stability limits already computed.

    Returns
    -------
    LossStudy
        One row per scheduler: ``expected_cost`` (exact, periodic schedulers only),
        ``ms_stability_limit`` and ``monte_carlo``.

    Raises
    ------
    InputError
        A bad ``p``, ``trials`` or ``comparison``.

    References
    ----------
    Beyond the thesis: the proposition "Expected cost under packet loss" of the book's
    Statements and derivations.

    Examples
    --------
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> study = coop.loss_study(coop.compare(net, 2), p=0.1, trials=20, seed=0)
    >>> row = study.row("periodic")
    >>> round(row.expected_cost, 3), round(row.ms_stability_limit, 3)
    (2.825, 0.675)
    """
    validation.instance("comparison", comparison, Comparison, "coop.compare")
    p = probability(p)
    trials = check_trials(trials)
    net, kind = comparison.network, comparison.cost_kind
    d = comparison.design
    per = comparison.row("periodic")
    if steps is None:
        steps = horizon(
            net, per.laws, comparison.steps, rate=energy_rate(net, per.laws, p), cap=MAX_STEPS
        )
    steps = validation.integer_at_least("steps", steps, 1)
    rows = []
    # the state-dependent rules use the P_i[n] that coop.compare used (Corollary 4.1 at the
    # nominal plants, also for a robust design)
    P_nominal = comparison.analysis.P
    interrupted = False
    for r in comparison.rows:
        if interrupted:
            rows.append(LossRow(r.name, None, None, None, None, "not run: interrupted (Ctrl-C)"))
            continue
        if r.cost is None:  # infeasible in the comparison: stated, not simulated
            rows.append(LossRow(r.name, None, None, None, None, r.note))
            continue
        if r.laws is not None:
            limit = (
                limits[r.name] if limits and r.name in limits else ms_stability_limit(net, r.laws)
            )
            try:
                exact = expected_cost(net, r.laws, p, kind)
                note = ""
            except NotStableError:
                exact, note = None, f"not mean-square stable at p = {p:g} (limit {limit:.4g})"
            run = lambda r=r: monte_carlo_laws(  # noqa: E731
                net,
                r.laws,
                p,
                trials,
                seed=seed,
                steps=steps,
                kind=kind,
                executor=executor,
                name=r.name,
            )
            finite = lambda r=r: variance_finite(net, r.laws, p)  # noqa: E731
        else:
            exact, limit, note = None, None, "state-dependent: Monte Carlo only"
            run = lambda r=r: monte_carlo(  # noqa: E731
                net,
                d.gains,
                r.name,
                p,
                trials,
                seed=seed,
                steps=steps,
                kappa=d.kappa,
                P_blocks=P_nominal,
                kind=kind,
                executor=executor,
                name=r.name,
            )
            finite = lambda: None  # noqa: E731
        try:
            mc = run()
        except KeyboardInterrupt:  # before this scheduler finished a trial: keep the rows done
            if not rows:
                raise
            interrupted = True
            rows.append(
                LossRow(r.name, exact, None, limit, None, "Monte Carlo interrupted (Ctrl-C)")
            )
            continue
        interrupted = mc.partial
        rows.append(LossRow(r.name, exact, mc, limit, finite(), note))
    return LossStudy(p, trials, steps, tuple(rows), interrupted)
