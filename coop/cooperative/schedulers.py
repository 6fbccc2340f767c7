"""Six ways to share the channel, on the same plants and the same cost (beyond the thesis).

For a network and a period kappa, every scheduler is judged by the cost that :func:`coop.design`
reports as ``periodic_cost``: the H2 cost of an impulse ``eta_i[0] = [H_i; 0]`` at phase 0
(eq. 4.4 on the discrete model), or, with ``cost="average"``, its mean over the kappa phases.

``periodic``
    The Theorem 4.2 optimum over ``C(kappa)`` and its gains (eq. 4.28).
``coordinator``
    The state-dependent rule (4.21) with the same gains and Corollary 4.1's ``P_i[n]``; its
    guaranteed cost is the periodic design's (the thesis's argument for (4.21)).
``round-robin``
    The sequence ``1, 2, ..., N`` repeated, with its own Theorem 4.2 gains. It belongs to
    ``C(kappa)`` only when N divides kappa; only then can its guaranteed cost not beat the
    optimum's, and the row says which case holds.
``tod``
    Try-once-discard, maximum-error-first (Walsh, Ye and Bushnell, 2002): at step ``n`` the plant
    with the largest ``eta_i' P_i[k(n)] eta_i`` is served, with the periodic design's gains and
    ``P_i`` the exact Corollary 4.1 solution of the periodic design (the cost-to-go of plant
    ``i`` from phase ``k(n) = n mod kappa`` under the periodic schedule). It has no certificate.
``periodic-lqr``
    The best sequence of ``C(kappa)`` with phase-dependent gains (the periodic LQR of each
    plant's pattern): the exact optimum over periodic schedules of length kappa, so a lower
    bound for every periodic design.
``unconstrained``
    Every plant served at every step (no shared channel): each plant's own LQR. The floor.

Simulated costs are checked against the exact ones wherever a certificate exists.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from coop import objective
from coop import validation
from coop.cooperative import analysis, codesign, dp, periodic_lqr
from coop.cooperative.laws import (
    PeriodicLaw,
    exact_cost,
    horizon,
    law_modes,
    law_trajectory,
    periodic_laws,
    rule_cost,
    rule_run,
    simulated_cost,
)
from coop.cooperative.dp import gains_of
from coop.cooperative.model import Network
from coop.cooperative.search import Design, certify, design
from coop.errors import CoopError, Infeasible, InputError
from coop.sequences import one_based, within_tie
from coop.switched import rules, simulate

__all__ = [
    "NAMES",
    "SchedulerResult",
    "Comparison",
    "PeriodicLaw",
    "compare",
    "tod_rule",
    "exact_cost",
    "simulated_cost",
    "law_modes",
    "named_row",
    "periodic_laws",
    "trajectory",
]

#: The scheduler names, exactly as the CLI's JSON spells them.
NAMES = ("periodic", "coordinator", "round-robin", "tod", "periodic-lqr", "unconstrained")


@dataclass(frozen=True)
class SchedulerResult:
    """One row of the comparison.

    Attributes
    ----------
    name : str
        One of :data:`NAMES`.
    cost : float or None
        The simulated cost (``None`` only if the scheduler is infeasible or its design was not
        solved; ``note`` begins with which, and says why).
    sequence : tuple of int or None
        0-based, for the periodic schedulers.
    guaranteed_cost : float or None
        The certified bound where a certificate exists.
    note : str
        Ties, infeasibility, or the relation to ``C(kappa)``.
    laws : tuple of PeriodicLaw or None
        The periodic schedulers' per-plant laws (for packet loss and trajectories).
    status : str
        ``"solved"``, ``"infeasible"`` (proved) or ``"not solved"`` (a solver or a recursion
        failed, which proves nothing about the scheduler).

    Examples
    --------
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> row = coop.compare(two_integrators(), 2).row("coordinator")
    >>> row.name, row.cost <= row.guaranteed_cost * (1 + 1e-9)  # Theorem 4.1
    ('coordinator', True)
    """

    name: str
    cost: float | None
    sequence: tuple | None
    guaranteed_cost: float | None
    note: str = ""
    laws: tuple | None = field(default=None, repr=False)
    status: str = "solved"

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "cost": self.cost,
            "sequence": None if self.sequence is None else one_based(self.sequence),
            "guaranteed_cost": self.guaranteed_cost,
            "note": self.note,
            "status": self.status,
        }


def named_row(rows, name: str):
    """The row called ``name`` of a table of schedulers (a :class:`Comparison`'s, or a packet-loss
    study's); an unknown name is an :class:`InputError` listing the rows' names.

    Examples
    --------
    >>> import coop
    >>> from coop.cooperative.schedulers import named_row
    >>> from coop.examples import two_integrators
    >>> rows = coop.compare(two_integrators(), 2).rows
    >>> named_row(rows, "tod").name
    'tod'
    >>> named_row(rows, "greedy")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.InputError: scheduler: expected periodic or coordinator or ..., got 'greedy'
    """
    for r in rows:
        if r.name == name:
            return r
    raise InputError("scheduler", " or ".join(r.name for r in rows), repr(name))


@dataclass(frozen=True)
class Comparison:
    """Every scheduler on one network and period (what :func:`compare` returns).

    Examples
    --------
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> c = coop.compare(net, 2)
    >>> c.row("coordinator").cost <= c.row("periodic").guaranteed_cost * (1 + 1e-9)
    True
    """

    network: Network
    kappa: int
    cost_kind: str
    rows: tuple
    design: Design = field(repr=False)
    steps: int = 0
    analysis: object = field(
        default=None, repr=False
    )  # Cor. 4.1 of the design at the nominal plants

    def row(self, name: str) -> SchedulerResult:
        return named_row(self.rows, name)

    def to_dict(self) -> dict:
        """The ``python -m coop compare --json`` object (without ``loss``)."""
        return {
            "kappa": self.kappa,
            "cost": self.cost_kind,
            "steps": self.steps,
            "schedulers": [r.to_dict() for r in self.rows],
        }

    def to_frame(self):
        import pandas as pd

        return pd.DataFrame(
            [
                {
                    "scheduler": r.name,
                    "cost": r.cost,
                    "sequence": ""
                    if r.sequence is None
                    else " ".join(map(str, one_based(r.sequence))),
                    "guaranteed": r.guaranteed_cost,
                    "note": r.note,
                }
                for r in self.rows
            ]
        )


def _lqr_laws(lqrs: Sequence[periodic_lqr.PeriodicLQR]) -> tuple:
    return tuple(PeriodicLaw(tuple(q.L)) for q in lqrs)


def tod_rule(P_blocks: Sequence[Sequence[np.ndarray]], sizes: Sequence[int]) -> rules.Rule:
    """Try-once-discard, maximum-error-first: serve ``argmax_i eta_i' P_i[k(n)] eta_i``.

    ``P_blocks[i][k]`` is plant ``i``'s ``P_i[k]`` on ``eta_i``; ``sizes[i]`` the size of
    ``eta_i`` in the stacked state. Ties go to the lowest plant index.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.cooperative.schedulers import tod_rule
    >>> rule = tod_rule([[np.eye(2)], [2 * np.eye(2)]], [2, 2])  # kappa = 1, two plants
    >>> rule(0, np.array([1.0, 0.0, 0.1, 0.0]))  # eta_1'P_1 eta_1 = 1 > 0.02
    0
    """
    offsets = np.concatenate([[0], np.cumsum(sizes)])
    kappa = len(P_blocks[0])

    def rule(n: int, x: np.ndarray) -> int:
        k = n % kappa
        errs = [
            x[offsets[i] : offsets[i + 1]] @ P_blocks[i][k] @ x[offsets[i] : offsets[i + 1]]
            for i in range(len(sizes))
        ]
        return int(np.argmax(errs))

    return rule


def compare(
    net: Network,
    kappa: int,
    *,
    cost: str = "impulse",
    found: Design | None = None,
    steps: int | None = None,
    robust: bool = False,
) -> Comparison:
    """Every scheduler of :data:`NAMES` on ``net`` with period ``kappa``.

    Parameters
    ----------
    net : Network
    kappa : int
        ``kappa >= N``.
    cost : ``"impulse"`` or ``"average"``
    found : Design, optional
        The Theorem 4.2 design for ``kappa`` and ``cost`` if already computed.
    steps : int, optional
        Simulation horizon; by default the certificate's (the periodic closed loop keeps
        less than 1e-9 of its energy), at least ten times kappa.
    robust : bool
        Use the robust design (``coop.design(..., robust=True)``) for ``periodic``,
        ``coordinator`` and ``tod``; costs are still simulated at the nominal plants, and the
        periodic row's guarantee is the worst vertex's. The other rows stay nominal designs.

    Returns
    -------
    Comparison
        One row per scheduler (:data:`NAMES`), each with its simulated cost, its sequence
        where periodic, and its certified bound where one exists.

    Raises
    ------
    InputError
        A bad kappa or cost.
    Infeasible
        If Theorem 4.2 has no feasible sequence (then no scheduler here has gains).

    References
    ----------
    The coordinator is rule (4.21); the periodic design Theorem 4.2 with Corollary 4.1's exact
    cost; the others are beyond the thesis (chapter 7 of the book).

    Examples
    --------
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> c = coop.compare(net, 2)
    >>> [(r.name, round(r.cost, 3)) for r in c.rows]  # doctest: +NORMALIZE_WHITESPACE
    [('periodic', 2.725), ('coordinator', 2.725), ('round-robin', 2.9), ('tod', 3.196),
     ('periodic-lqr', 2.725), ('unconstrained', 2.62)]
    """
    kappa = validation.integer_at_least("kappa", kappa, 1)
    objective.check(cost)
    d = found if found is not None else design(net, kappa, cost=cost, robust=robust)
    if d.kappa != kappa or d.cost_kind != cost:
        raise InputError(
            "found",
            f"a design for kappa = {kappa} and cost {cost!r}",
            f"kappa = {d.kappa}, cost {d.cost_kind!r}",
        )
    cert = d.certificate
    robust = bool(cert.robust)
    # Corollary 4.1 at the nominal plants (for a robust design the certificate's own analysis
    # is at the worst vertices); the coordinator and tod use these P_i[n]
    nominal = d.nominal_analysis()
    laws = periodic_laws(net, d.sequence, d.gains)
    if steps is None:
        steps = horizon(net, laws, floor=10 * kappa)
    rows = []
    periodic_sim = simulated_cost(net, laws, steps, cost)
    rows.append(
        SchedulerResult(
            "periodic",
            periodic_sim,
            d.sequence,
            cert.guaranteed_cost,
            "robust Theorem 4.2 over C(kappa): cost at the nominal plants, guarantee over every "
            "vertex"
            if robust
            else "Theorem 4.2 optimum over C(kappa)",
            laws,
        )
    )
    system = analysis.closed_loop_system(net, d.gains)
    P = analysis.stacked_P(nominal)
    coord = rule_cost(
        system, lambda r: rules.state_dependent(system, P[r:] + P[:r]), kappa, steps, cost
    )
    rows.append(
        SchedulerResult(
            "coordinator",
            coord,
            None,
            nominal.total(cost),
            "rule (4.21); bound = the periodic schedule's exact cost with these gains",
        )
    )
    rows.append(_round_robin(net, kappa, cost, steps, d))
    sizes = [sp.n + sp.m for sp in net.plants]
    Pb = nominal.P

    def tod(r):
        return tod_rule([list(Pi[r:]) + list(Pi[:r]) for Pi in Pb], sizes)

    note = "max-error-first with P_i[k(n)] of Corollary 4.1 (periodic design)"
    tod_cost, grows = rule_run(system, tod, kappa, steps, cost, net.state_units())
    if grows:  # no guarantee: it can starve a plant
        note += (
            "; it does not stabilise the loop (the state grows over the horizon), so its cost is "
            "that of the horizon, unbounded beyond"
        )
    rows.append(SchedulerResult("tod", tod_cost, None, None, note))
    rows.append(_periodic_lqr_row(net, kappa, cost, steps))
    rows.append(_unconstrained_row(net, cost, steps))
    return Comparison(net, kappa, cost, tuple(rows), d, steps, nominal)


def _round_robin(net: Network, kappa: int, cost: str, steps: int, best: Design) -> SchedulerResult:
    seq = tuple(range(net.N))
    member = kappa % net.N == 0
    try:
        parts = tuple(
            codesign.theorem_4_2(sp, net.pattern(seq, i), cost=cost)
            for i, sp in enumerate(net.plants)
        )
    except CoopError as exc:
        return _unsolved("round-robin", seq, exc)
    cert = certify(net, seq, parts, cost=cost, steps=steps)
    laws = periodic_laws(net, seq, gains_of(parts))
    sim = simulated_cost(net, laws, steps, cost)
    if best.certificate.robust:
        note = "its own nominal Theorem 4.2 gains (the periodic row is a robust design)"
    elif member:
        tie = within_tie(cert.sdp_cost, best.sdp_cost)
        note = "in C(kappa) (N divides kappa): its Theorem 4.2 value " + (
            "ties the optimum's" if tie else "cannot beat the optimum's"
        )
    else:
        note = "not in C(kappa) (N does not divide kappa): not bounded by the optimum"
    return SchedulerResult("round-robin", sim, seq, cert.guaranteed_cost, note, laws)


def _unsolved(name: str, seq, exc: CoopError) -> SchedulerResult:
    """The row of a scheduler without a design: proved infeasible, or not solved (a solver or a
    recursion that failed proves nothing about the scheduler); the note begins with which."""
    status = "infeasible" if isinstance(exc, Infeasible) else "not solved"
    return SchedulerResult(name, None, seq, None, f"{status}: {exc}", status=status)


def _periodic_lqr_row(net: Network, kappa: int, cost: str, steps: int) -> SchedulerResult:
    try:
        opt = dp.periodic_lqr_optimum(net, kappa, cost)
    except CoopError as exc:
        return _unsolved("periodic-lqr", None, exc)
    laws = _lqr_laws(opt.plants)
    sim = simulated_cost(net, laws, steps, cost)
    return SchedulerResult(
        "periodic-lqr",
        sim,
        opt.sequence,
        exact_cost(net, laws, cost),
        "phase-dependent gains (periodic Riccati): lower bound of periodic designs",
        laws,
    )


def _unconstrained_row(net: Network, cost: str, steps: int) -> SchedulerResult:
    lqrs = [periodic_lqr.solve(sp, (True,)) for sp in net.plants]
    laws = _lqr_laws(lqrs)
    sim = simulated_cost(net, laws, steps, cost)
    return SchedulerResult(
        "unconstrained",
        sim,
        None,
        exact_cost(net, laws, cost),
        "every plant served every step (no shared channel): each plant's LQR",
        laws,
    )


def trajectory(
    comparison: Comparison, name: str, plant: int = 0, steps: int | None = None
) -> dict:
    """One plant's state and applied input under a scheduler, from the impulse at phase 0.

    Returns ``{"t": seconds, "x": (steps + 1, n), "u": (steps, m), "served": (steps,) bool}``.

    Examples
    --------
    >>> import coop
    >>> from coop.cooperative.schedulers import trajectory
    >>> from coop.examples import two_integrators
    >>> tr = trajectory(coop.compare(two_integrators(), 2), "periodic", plant=0, steps=10)
    >>> tr["x"].shape, tr["served"][:4].tolist()  # (2 1): plant 1 served at odd steps
    ((11, 1), [False, True, False, True])
    """
    net = comparison.network
    sp = net.plants[plant]
    steps = steps or comparison.steps
    row = comparison.row(name)
    if row.laws is not None:  # a periodic schedule (the unconstrained row: kappa = 1)
        law = row.laws[plant]
        eta = law_trajectory(sp, law, steps)[0][:, :, 0]
        served = np.array([law.L[k % law.kappa] is not None for k in range(steps)])
    else:
        d = comparison.design
        system = analysis.closed_loop_system(net, d.gains)
        # the coordinator's tables at the nominal plants, as compare and loss_study use them (for
        # a robust design the certificate's analysis is at the worst vertices)
        nominal = (
            comparison.analysis if comparison.analysis is not None else d.certificate.analysis
        )
        P = analysis.stacked_P(nominal)
        sizes = [q.n + q.m for q in net.plants]
        rule = (
            rules.state_dependent(system, P)
            if name == "coordinator"
            else tod_rule(nominal.P, sizes)
        )
        tr = simulate.switched(system, rule, system.x0(0)[:, 0], steps)
        off = int(np.sum(sizes[:plant]))
        eta = tr.x[:, off : off + sizes[plant]]
        served = tr.sigma == plant
    t = np.arange(steps + 1) * net.h
    return {"t": t, "x": eta[:, : sp.n], "u": eta[1:, sp.n :], "served": served}
