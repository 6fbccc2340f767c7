"""Corollary 4.1: guaranteed cost of given gains and a sequence; the closed loop as a switched
system.

For gains ``K_i = [L_i K_i]`` and a sequence ``j[0..kappa-1]``, each plant's
closed loop ``eta_i[n+1] = A~_{i j[n]} eta_i[n]`` (eqs. 4.15-4.17) is a
kappa-periodic system. The infimum of Corollary 4.1 (eqs. 4.25-4.26) is then
``sum_i Tr(H_i' P_i[0] H_i)`` with ``P_i`` the exact periodic-Lyapunov solution
(:mod:`coop.lyapunov`), which is also the periodic schedule's actual cost.

The whole network is the switched system (2.23) on the stacked state
``eta = [eta_1; ...; eta_N]`` with one mode per served plant:
``A_j = blkdiag_i(A~_ij)``, ``C_j = blkdiag_i(C~_ij)``. The coordinator of
eq. (4.21) is then exactly the state-dependent rule (2.36) on that system with
``P[n] = blkdiag_i(P_i[n])``, so :mod:`coop.switched.rules` and :mod:`coop.switched.simulate`
serve chapter 4 unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple, Sequence

import numpy as np
from scipy import linalg

from coop import objective
from coop import lyapunov, validation
from coop.cooperative.model import Network
from coop.errors import Infeasible, InputError, NotStableError
from coop.sdp import lmi
from coop.sequences import one_based, require_served
from coop.switched import rules
from coop.switched.system import SwitchedSystem

__all__ = [
    "Gains",
    "as_gains",
    "NetworkAnalysis",
    "corollary_4_1",
    "plant_cost",
    "closed_loop_system",
    "stacked_P",
    "coordinator",
    "coordinator_tables",
    "white_noise_average",
]


class Gains(NamedTuple):
    """``u_i = L_i x_i + K_i u_i[n-1]`` at served steps (eq. 4.3): the pair ``(L_i, K_i)``.

    A design's ``gains`` are these, one per plant; being a tuple, a
    ``Gains`` unpacks as ``L, K = g``, so every function that takes gains takes plain ``(L, K)``
    pairs too (:func:`as_gains` checks them).

    Examples
    --------
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> d = coop.design(two_integrators(), 2)
    >>> g = d.gains[0]
    >>> g.L.shape, g.K
    ((1, 1), array([[0.]]))
    >>> L, K = g  # the same pair
    >>> L is g.L
    True
    """

    L: np.ndarray
    K: np.ndarray


def as_gains(net: Network, gains: Sequence) -> tuple[Gains, ...]:
    """Validate one ``(L_i, K_i)`` (or :class:`Gains`) per plant.

    Examples
    --------
    >>> from coop.cooperative.analysis import as_gains
    >>> from coop.examples import two_integrators
    >>> as_gains(two_integrators(), [([[-1.0]], None)])  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.InputError: gains: expected one (L, K) per plant (2), ...
    """
    try:
        gains = list(gains)
    except TypeError:
        raise InputError(
            "gains", f"one (L, K) per plant ({net.N})", type(gains).__name__
        ) from None
    if len(gains) != net.N:
        raise InputError("gains", f"one (L, K) per plant ({net.N})", f"{len(gains)}")
    return tuple(_gain(f"plants[{i}]", g, sp) for i, (g, sp) in enumerate(zip(gains, net.plants)))


def _gain(field: str, g, sp) -> Gains:
    """One plant's ``(L, K)`` (``K = None``: zero), checked against its sizes."""
    try:
        L, K = g
    except (TypeError, ValueError):
        raise InputError(field, "a pair (L, K) (K may be None)", type(g).__name__) from None
    L = validation.matrix(f"{field}.L", L, rows=sp.m, cols=sp.n)
    K = (
        np.zeros((sp.m, sp.m))
        if K is None
        else validation.matrix(f"{field}.K", K, rows=sp.m, cols=sp.m)
    )
    return Gains(L, K)


@dataclass(frozen=True)
class NetworkAnalysis:
    """Corollary 4.1 for given gains and sequence (what :func:`coop.corollary_4_1` returns).

    Examples
    --------
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> a = coop.corollary_4_1(net, d.gains, d.sequence)
    >>> len(a.costs), round(a.total("average"), 4) >= 0
    (2, True)

    Attributes
    ----------
    sequence : tuple of int (0-based)
    costs : tuple of float
        Each plant's ``Tr(H_i' P_i[0] H_i)``.
    P : tuple of tuple of ndarray
        ``P_i[n]`` on the full ``eta_i`` (exact periodic-Lyapunov solutions).
    certificate : lmi.Certificate
        Margins of (4.26) rebuilt from ``P`` (zero up to round-off: the
        infimum; any larger ``P`` is strict).
    """

    sequence: tuple
    costs: tuple
    P: tuple
    certificate: lmi.Certificate
    phase_costs: tuple = ()  # per plant, the cost of an impulse at each phase n: Tr(H' P_i[n] H)

    @property
    def cost(self) -> float:
        """The guaranteed cost ``sum_i Tr(H_i' P_i[0] H_i)`` (Corollary 4.1)."""
        return float(sum(self.costs))

    def to_dict(self) -> dict:
        """The ``python -m coop analyze --json`` object (1-based sequence)."""
        return {
            "guaranteed_cost": self.cost,
            "plant_costs": list(self.costs),
            "sequence": one_based(self.sequence),
            "certificate": {
                "verified": self.certificate.verified,
                "min_margin": self.certificate.min_margin,
            },
        }

    def plant_cost(self, i: int, kind: str = "impulse") -> float:
        """Plant ``i``'s exact cost: the thesis's impulse at phase 0, or the mean over phases."""
        return objective.reduce(self.phase_costs[i], kind)

    def total(self, kind: str = "impulse") -> float:
        """The network's exact cost for an objective (the sum over plants)."""
        return float(sum(self.plant_cost(i, kind) for i in range(len(self.costs))))


def corollary_4_1(net: Network, gains: Sequence, sequence: Sequence[int]) -> NetworkAnalysis:
    """Guaranteed cost (4.25) of given gains under a sequence.

    Raises
    ------
    Infeasible
        If some plant is never served, or its periodic closed loop is not stable under the
        sequence (then (4.26) has no solution), naming the plant.

    Parameters
    ----------
    net : Network
    gains : sequence of (L, K)
        Each plant's gains of eq. (4.17) (a :class:`coop.Design`'s ``gains``).
    sequence : sequence of int
        0-based.

    Returns
    -------
    NetworkAnalysis
        The exact cost per plant (the periodic Lyapunov solution of (4.26), which is also the
        infimum of (4.25) for this sequence), the ``P_i[n]`` of the coordinator (4.21), and a
        certificate of the rebuilt inequalities.

    References
    ----------
    Thesis Corollary 4.1, eqs. (4.25)-(4.26).

    Examples
    --------
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> a = coop.corollary_4_1(net, d.gains, d.sequence)
    >>> round(a.cost, 4), a.certificate.verified
    (2.7246, True)
    """
    validation.instance("net", net, Network, "coop.network")
    seq = validation.sequence("sequence", sequence, net.N)
    gains = as_gains(net, gains)
    costs, Ps, lmis, scales, phase = [], [], {}, {}, []
    for i, (sp, g) in enumerate(zip(net.plants, gains)):
        P, residuals, sizes = _plant_periodic(
            sp, g, net.pattern(seq, i), sp.name or f"plant {i + 1}"
        )
        phase.append(tuple(objective.phase_costs(sp.H_aug, P)))
        costs.append(phase[-1][0])
        Ps.append(tuple(P))
        for k, (r, size) in enumerate(zip(residuals, sizes)):
            lmis[f"(4.26) plant {i + 1}, n={k}"] = r
            scales[f"(4.26) plant {i + 1}, n={k}"] = size
    flat = [p for P in Ps for p in P]
    return NetworkAnalysis(
        seq, tuple(costs), tuple(Ps), lmi.certificate(flat, lmis, scales), tuple(phase)
    )


def _plant_periodic(sp, g: Gains, pattern: Sequence[bool], name: str):
    """One plant's periodic Lyapunov solution of (4.26) under its service pattern, and the
    residuals ``P[n] - A[n]' P[n+1] A[n] - C[n]' C[n]`` of (4.26) rebuilt from it."""
    require_served(pattern, f"Corollary 4.1, {name}", "the plant")
    As, Cs = zip(*(sp.closed_loop(g.L, g.K, served=served) for served in pattern))
    try:
        P = lyapunov.periodic_lyapunov(list(As), [C.T @ C for C in Cs])
    except NotStableError as exc:
        raise Infeasible(
            f"Corollary 4.1, {name}",
            f"the closed loop is not stable under the sequence: {exc.got}",
        ) from None
    kappa = len(pattern)
    residuals, scales = [], []
    for k in range(kappa):
        APA = As[k].T @ P[(k + 1) % kappa] @ As[k]
        CC = Cs[k].T @ Cs[k]
        residuals.append(P[k] - APA - CC)
        scales.append(
            float(np.linalg.norm(P[k], 2) + np.linalg.norm(APA, 2) + np.linalg.norm(CC, 2))
        )
    return P, residuals, scales


def plant_cost(sp, gains, pattern: Sequence[bool], kind: str = "impulse", name: str = "") -> float:
    """Corollary 4.1 (4.25)-(4.26) for one plant alone: its exact cost with gains ``(L, K)`` when
    it is served at the phases where ``pattern`` is True (the other plants do not enter; this is
    what :func:`coop.corollary_4_1` sums). ``kind``: the impulse at phase 0, or the mean over
    phases.

    Raises
    ------
    Infeasible
        If the plant's periodic closed loop is not stable under the pattern.

    Examples
    --------
    The network's cost is the sum of its plants' (the problem splits by plant):

    >>> from coop.cooperative.analysis import plant_cost
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> costs = [plant_cost(sp, g, [j == i for j in d.sequence])
    ...          for i, (sp, g) in enumerate(zip(net.plants, d.gains))]
    >>> abs(sum(costs) / d.guaranteed_cost - 1) < 1e-9
    True
    """
    g = _gain("gains", gains, sp)
    P, _, _ = _plant_periodic(sp, g, tuple(bool(s) for s in pattern), name or sp.name or "plant")
    return objective.reduce(objective.phase_costs(sp.H_aug, P), kind)


def closed_loop_system(net: Network, gains: Sequence) -> SwitchedSystem:
    """The network under gains as a switched system on the stacked state (one mode per plant).

    Examples
    --------
    >>> from coop.cooperative.analysis import closed_loop_system
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> s = closed_loop_system(net, d.gains)
    >>> s.N, s.n  # one mode per plant served; eta_1 and eta_2 stacked
    (2, 4)
    """
    gains = as_gains(net, gains)
    nw = max(sp.plant.H.shape[1] for sp in net.plants)
    A_modes, C_modes = [], []
    for j in range(net.N):
        blocks_A, blocks_C = [], []
        for i, (sp, g) in enumerate(zip(net.plants, gains)):
            A, C = sp.closed_loop(g.L, g.K, served=(j == i))
            blocks_A.append(A)
            blocks_C.append(C)
        A_modes.append(linalg.block_diag(*blocks_A))
        C_modes.append(linalg.block_diag(*blocks_C))
    H = np.vstack(
        [
            np.hstack([sp.H_aug, np.zeros((sp.H_aug.shape[0], nw - sp.H_aug.shape[1]))])
            for sp in net.plants
        ]
    )
    return SwitchedSystem(tuple(A_modes), tuple(C_modes), (H,) * net.N, net.h)


def stacked_P(analysis: NetworkAnalysis) -> list[np.ndarray]:
    """``P[n] = blkdiag_i(P_i[n])`` for the coordinator (4.21).

    Examples
    --------
    >>> from coop.cooperative.analysis import stacked_P
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> [P.shape for P in stacked_P(d.certificate.analysis)]
    [(4, 4), (4, 4)]
    """
    kappa = len(analysis.sequence)
    return [linalg.block_diag(*[P[k] for P in analysis.P]) for k in range(kappa)]


def coordinator(system: SwitchedSystem, analysis: NetworkAnalysis) -> rules.Rule:
    """The coordinator of eq. (4.21): ``sigma = argmin_j sum_i eta_i'(A~_ij' P_i[k(n)+1] A~_ij +
    C~_ij' C~_ij) eta_i``.

    Examples
    --------
    >>> from coop.cooperative import analysis
    >>> from coop.switched import simulate
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> system = analysis.closed_loop_system(net, d.gains)
    >>> rule = analysis.coordinator(system, d.certificate.analysis)
    >>> simulate.h2_cost(system, rule, 200) <= d.guaranteed_cost * (1 + 1e-9)  # Theorem 4.1
    True
    """
    return rules.state_dependent(system, stacked_P(analysis))


def coordinator_tables(net: Network, gains: Sequence, analysis: NetworkAnalysis) -> tuple:
    """Per plant ``i``, the pair ``(S_i, R_i)`` of lists over the phases ``k = 0..kappa-1``:

    ``S_i[k] = A~_ii' P_i[k+1] A~_ii + C~_ii' C~_ii`` (plant ``i`` served) and
    ``R_i[k] = A~_ih' P_i[k+1] A~_ih + C~_ih' C~_ih`` (plant ``i`` holding), ``P_i[kappa] =
    P_i[0]``.

    The score of rule (4.21) for serving plant ``j`` at phase ``k`` is
    ``sum_{i != j} eta_i' R_i[k] eta_i + eta_j' S_j[k] eta_j``: what a real-time coordinator stores
    (:func:`coordinator` computes the same score on the stacked state).

    Examples
    --------
    >>> from coop.cooperative.analysis import coordinator_tables
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> (S1, R1), (S2, R2) = coordinator_tables(net, d.gains, d.certificate.analysis)
    >>> len(S1), S1[0].shape
    (2, (2, 2))
    """
    gains = as_gains(net, gains)
    kappa = len(analysis.sequence)
    out = []
    for sp, g, P in zip(net.plants, gains, analysis.P):
        As, Cs = sp.closed_loop(g.L, g.K, served=True)
        Ah, Ch = sp.closed_loop(g.L, g.K, served=False)
        S = [As.T @ P[(k + 1) % kappa] @ As + Cs.T @ Cs for k in range(kappa)]
        R = [Ah.T @ P[(k + 1) % kappa] @ Ah + Ch.T @ Ch for k in range(kappa)]
        out.append((S, R))
    return tuple(out)


def white_noise_average(
    net: Network,
    gains: Sequence,
    sequence: Sequence[int],
    tol: float = 1e-13,
    max_periods: int = 100000,
) -> float:
    """The per-step average of ``z'z`` for unit white noise ``w`` entering each plant through
    ``[H_i; 0]`` under a periodic sequence, from the periodic covariance recursion
    ``S[n+1] = A~_n S[n] A~_n' + H H'`` iterated to convergence (beyond the thesis).

    By duality with the periodic Lyapunov equation of Corollary 4.1 it equals the mean over the
    phases of the phase-n impulse cost, ``NetworkAnalysis.total("average")``; this computes it
    the other way, as a check.

    Raises
    ------
    NotStableError
        If the covariance does not converge (the periodic closed loop is not stable).

    Examples
    --------
    The covariance recursion and the mean of the phase costs agree (duality):

    >>> from coop.cooperative.analysis import corollary_4_1, white_noise_average
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> noise = white_noise_average(net, d.gains, d.sequence)
    >>> average = corollary_4_1(net, d.gains, d.sequence).total("average")
    >>> abs(noise / average - 1) < 1e-9
    True
    """
    seq = validation.sequence("sequence", sequence, net.N)
    gains = as_gains(net, gains)
    total = 0.0
    for i, (sp, g) in enumerate(zip(net.plants, gains)):
        modes = [sp.closed_loop(g.L, g.K, served=(j == i)) for j in seq]
        HH = sp.H_aug @ sp.H_aug.T
        S = np.zeros_like(HH)
        previous = None
        for _ in range(max_periods):
            acc = 0.0
            with np.errstate(over="ignore", invalid="ignore"):  # divergence is reported below
                for A, C in modes:
                    acc += float(np.trace(C @ S @ C.T))
                    S = A @ S @ A.T + HH
            if not np.isfinite(acc) or acc > 1e150:
                acc = float("inf")
                break
            if previous is not None and abs(acc - previous) <= tol * max(1.0, abs(acc)):
                total += acc / len(modes)
                break
            previous = acc
        else:
            raise NotStableError(
                f"{sp.name}: white-noise covariance",
                "a converging covariance (a stable periodic closed loop)",
                f"no convergence in {max_periods} periods",
            )
        if not np.isfinite(acc):
            raise NotStableError(
                f"{sp.name}: white-noise covariance",
                "a stable periodic closed loop",
                "a diverging covariance",
            )
    return total
