"""Periodic control laws: one plant's gains over a period, and their exact and simulated cost.

A law is what a periodic schedule does to one plant (eq. 4.3): at phase ``k`` the plant is served
with gain ``L[k]`` or holds its input. Under a fixed schedule the plants share nothing, so a
network's cost is the sum of its plants' (Proposition "The problem splits by plant"). This is the
one place where a periodic schedule is costed: exactly, by the periodic Lyapunov equation
(Corollary 4.1), and by simulation (the check that the two agree, in ``certify`` and ``compare``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from coop import lyapunov, objective, validation
from coop.errors import NotStableError
from coop.cooperative.analysis import as_gains
from coop.cooperative.model import Network, SampledPlant

__all__ = [
    "PeriodicLaw",
    "periodic_laws",
    "law_modes",
    "exact_cost",
    "law_steps",
    "law_trajectory",
    "simulated_cost",
    "rule_cost",
    "rule_run",
    "grew",
    "DECAY",
    "horizon",
]

#: A simulation's horizon lasts until the closed loop keeps at most this fraction of its
#: initial energy (:func:`horizon`).
DECAY = 1e-9


@dataclass(frozen=True)
class PeriodicLaw:
    """One plant's control law over a period: at phase ``k`` it is served with gain
    ``[L[k] K[k]]`` (``u[n] = L[k] x[n] + K[k] u[n-1]``, eq. 4.13) or holds (``L[k] is None``).
    Phase-dependent gains allowed; ``K = None`` is zero at every phase.

    Examples
    --------
    >>> from coop.cooperative import laws
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> law = laws.periodic_laws(net, d.sequence, d.gains)[0]  # plant 1 under (2 1)
    >>> law.kappa, [L is None for L in law.L]
    (2, [True, False])
    """

    L: tuple
    K: tuple | None = None

    @property
    def kappa(self) -> int:
        return len(self.L)


def periodic_laws(net: Network, sequence: Sequence[int], gains: Sequence) -> tuple:
    """Constant gains under a sequence, as per-plant :class:`PeriodicLaw`.

    Examples
    --------
    >>> from coop.cooperative import laws
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> [lw.kappa for lw in laws.periodic_laws(net, d.sequence, d.gains)]
    [2, 2]
    """
    seq = tuple(int(j) for j in sequence)
    return tuple(
        PeriodicLaw(
            tuple(g.L if j == i else None for j in seq),
            tuple(g.K if j == i else None for j in seq),
        )
        for i, g in enumerate(as_gains(net, gains))
    )


def law_modes(sp: SampledPlant, law: PeriodicLaw) -> tuple[list, list]:
    """``(A~[k], C~[k])`` of eqs. (4.15)-(4.17) over the law's period, on ``eta = [x; u[n-1]]``.

    Examples
    --------
    >>> from coop.cooperative import laws
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> law = laws.periodic_laws(net, d.sequence, d.gains)[0]
    >>> As, Cs = laws.law_modes(net.plants[0], law)
    >>> [A.shape for A in As], [C.shape for C in Cs]  # eta = [x; u[n-1]], z = [x; u]
    ([(2, 2), (2, 2)], [(2, 2), (2, 2)])
    """
    As, Cs = [], []
    for L, K in zip(law.L, law.K or (None,) * law.kappa):
        A, C = (
            sp.closed_loop(L, K, served=True)
            if L is not None
            else sp.closed_loop(np.zeros((sp.m, sp.n)), None, served=False)
        )
        As.append(A)
        Cs.append(C)
    return As, Cs


def exact_cost(net: Network, laws: Sequence[PeriodicLaw], kind: str = "impulse") -> float:
    """The exact cost of periodic laws (periodic Lyapunov equation, as Corollary 4.1).

    Examples
    --------
    A design's laws cost exactly its guaranteed cost (Corollary 4.1):

    >>> from coop.cooperative import laws
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> exact = laws.exact_cost(net, laws.periodic_laws(net, d.sequence, d.gains))
    >>> abs(exact / d.guaranteed_cost - 1) < 1e-9
    True
    """
    objective.check(kind, "kind")
    total = 0.0
    for sp, law in zip(net.plants, laws):
        As, Cs = law_modes(sp, law)
        P = lyapunov.periodic_lyapunov(As, [C.T @ C for C in Cs])
        total += objective.reduce(objective.phase_costs(sp.H_aug, P), kind)
    return total


def law_steps(sp: SampledPlant, law: PeriodicLaw, steps: int, start: int = 0):
    """``(z[n], eta[n + 1])`` for ``n = 0 .. steps - 1``, one at a time, of one plant under its law
    from the impulse ``eta[0] = [H; 0]`` at phase ``start`` (eqs. 4.15-4.17 at each phase). The
    one simulation of a periodic schedule: :func:`simulated_cost` sums its ``z`` without
    keeping the trajectory (memory does not grow with ``steps``), and :func:`law_trajectory`
    stacks it for :func:`coop.cooperative.schedulers.trajectory`.

    Raises
    ------
    InputError
        If ``steps`` is not an integer >= 1.

    Examples
    --------
    >>> from coop.cooperative import laws
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> law = laws.periodic_laws(net, (1, 0), coop.design(net, 2).gains)[0]
    >>> [z.shape for z, _ in laws.law_steps(net.plants[0], law, 3)]
    [(2, 1), (2, 1), (2, 1)]
    """
    steps = validation.integer_at_least("steps", steps, 1)
    As, Cs = law_modes(sp, law)
    eta = sp.H_aug
    for n in range(steps):
        k = (n + start) % law.kappa
        z = Cs[k] @ eta
        eta = As[k] @ eta
        yield z, eta


def law_trajectory(sp: SampledPlant, law: PeriodicLaw, steps: int, start: int = 0) -> tuple:
    """``(eta, z)`` of one plant under its law from the impulse ``eta[0] = [H; 0]`` at phase
    ``start``: ``eta`` is ``(steps + 1, n + m, q)`` and ``z`` is ``(steps, p, q)``, one column per
    impulse direction (eqs. 4.15-4.17 at each phase), stacked from :func:`law_steps` (so its
    memory grows with ``steps``; a long horizon is better walked with :func:`law_steps`).

    Examples
    --------
    >>> from coop.cooperative import laws
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> law = laws.periodic_laws(net, d.sequence, d.gains)[0]
    >>> eta, z = laws.law_trajectory(net.plants[0], law, 10)
    >>> eta.shape, z.shape
    ((11, 2, 1), (10, 2, 1))
    """
    pairs = list(law_steps(sp, law, steps, start))
    return np.stack([sp.H_aug] + [e for _, e in pairs]), np.stack([z for z, _ in pairs])


def simulated_cost(
    net: Network, laws: Sequence[PeriodicLaw], steps: int, kind: str = "impulse"
) -> float:
    """The cost of periodic laws by simulation: each plant on its own (plants share nothing
    under a fixed schedule), from an impulse at phase 0 or, for ``"average"``, at each phase
    (:func:`law_trajectory`).

    Examples
    --------
    Simulated long enough, the periodic laws cost what Corollary 4.1 says:

    >>> from coop.cooperative import laws
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> periodic = laws.periodic_laws(net, d.sequence, d.gains)
    >>> steps = laws.horizon(net, periodic)
    >>> abs(laws.simulated_cost(net, periodic, steps) / laws.exact_cost(net, periodic) - 1) < 1e-8
    True
    """
    objective.check(kind, "kind")
    total = 0.0
    for sp, law in zip(net.plants, laws):
        shifts = objective.start_phases(kind, law.kappa)
        for r in shifts:
            acc = sum(float(np.sum(z**2)) for z, _ in law_steps(sp, law, steps, r))
            total += acc / len(shifts)
    return total


def rule_cost(system, make_rule, kappa: int, steps: int, kind: str) -> float:
    """The simulated cost of a switching rule on the network's stacked system: from the impulse
    at phase 0, or the mean over every start phase (``"average"``). ``make_rule(r)`` is the rule
    for a start at phase ``r`` (the coordinator (4.21) with its tables rotated by ``r``, say).

    Examples
    --------
    The coordinator (4.21) costs no more than the periodic schedule it is built from:

    >>> from coop.cooperative import analysis, laws
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> system = analysis.closed_loop_system(net, d.gains)
    >>> rule = analysis.coordinator(system, d.certificate.analysis)
    >>> cost = laws.rule_cost(system, lambda r: rule, 2, 200, "impulse")
    >>> cost <= d.guaranteed_cost * (1 + 1e-9)
    True
    """
    return rule_run(system, make_rule, kappa, steps, kind)[0]


def rule_run(
    system, make_rule, kappa: int, steps: int, kind: str, units=None
) -> tuple[float, bool]:
    """``(cost, grows)``: :func:`rule_cost` and, from the same runs, whether the rule fails to
    stabilise the stacked system on the horizon: some impulse response ends ``steps`` steps
    later with more energy ``x'x`` than it started with, or not finite (:func:`grew`). Its cost
    is then that of the horizon only, and grows without bound beyond it. ``units``
    (:meth:`coop.Network.state_units`) divides the states first, so that the energy does not
    depend on the units the plants are written in.

    Examples
    --------
    >>> from coop.cooperative import analysis, laws
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> system = analysis.closed_loop_system(net, coop.design(net, 2).gains)
    >>> laws.rule_run(system, lambda r: lambda n, x: 0, 2, 200, "impulse")[1]  # plant 2 starved
    True
    """
    from coop.switched import simulate

    phases = objective.start_phases(kind, kappa)
    scale = 1.0 if units is None else units  # dividing by 1.0 is exact
    total, grows = 0.0, False
    for r in phases:  # each run's cost and its growth, then the run is dropped
        phase_cost = 0.0
        for run in simulate.impulse_runs(system, make_rule(r), steps):
            phase_cost += run.cost
            with np.errstate(over="ignore", invalid="ignore"):
                x0, x1 = run.x[0] / scale, run.x[-1] / scale
                grows = grows or bool(grew(x0 @ x0, x1 @ x1))
        total += phase_cost
    return total / len(phases), grows


def grew(start, end):
    """The test of :func:`rule_run` (and of the packet-loss Monte Carlo's unstable trials) on the
    energies ``x'x`` at the start and the end of a horizon: more at the end, or not finite.

    Examples
    --------
    >>> from coop.cooperative.laws import grew
    >>> bool(grew(1.0, 0.5)), bool(grew(1.0, 2.0)), bool(grew(1.0, float("inf")))
    (False, True, True)
    """
    return ~np.isfinite(end) | (end > start)


def horizon(
    net: Network,
    laws: Sequence[PeriodicLaw],
    floor: int = 10,
    rate: float | None = None,
    cap: int | None = None,
) -> int:
    """Steps for periodic laws' closed loop to lose all but :data:`DECAY` of its energy.

    The one horizon of the simulations (``certify``, ``compare``, ``loss_study``): whole periods
    ``q`` with ``rate^q <= DECAY``, at least ``floor`` steps, at most ``cap``.

    Parameters
    ----------
    net : Network
    laws : sequence of PeriodicLaw
        One per plant, all of one period ``kappa``.
    floor : int
        The fewest steps returned.
    rate : float, optional
        The factor by which the energy (the second moment of ``eta``) shrinks per period. By
        default the lossless one, ``max_i rho(Phi_i)^2`` over the plants' monodromy matrices
        (eqs. 4.15-4.17 over a period); for a lossy loop pass
        :func:`coop.cooperative.packet_loss.energy_rate`.
    cap : int, optional
        The most steps returned, and the answer when ``rate >= 1`` (the loop does not decay).

    Returns
    -------
    int

    Raises
    ------
    NotStableError
        If ``rate >= 1`` and no ``cap`` is given.

    Examples
    --------
    >>> import coop
    >>> from coop.cooperative import laws
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> law = laws.periodic_laws(net, d.sequence, d.gains)
    >>> laws.horizon(net, law, rate=0.1)  # 9 periods of 2 steps take 0.1 to 1e-9
    18
    >>> laws.horizon(net, law, rate=1.5, cap=500)  # not decaying: the cap
    500
    """
    kappa = laws[0].kappa
    if rate is None:
        rate = (
            max(
                lyapunov.monodromy_radius(law_modes(sp, lw)[0]) for sp, lw in zip(net.plants, laws)
            )
            ** 2
        )
    if rate >= 1.0:
        if cap is None:
            raise NotStableError(
                "horizon", "a closed loop whose energy decays", f"rate {rate:.6g} per period"
            )
        return cap
    periods = int(np.ceil(np.log(DECAY) / np.log(max(rate, 1e-300)))) if rate > 0 else 1
    steps = max(floor, kappa * max(1, periods))
    return int(steps if cap is None else min(cap, steps))
