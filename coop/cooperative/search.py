"""Theorem 4.2 over all sequences of ``C(kappa)`` (eq. 4.28), and the certificate of the result.

:func:`coop.design` is the one entry point (either engine); it returns a certified
:class:`coop.Design`.

The LMIs of Theorem 4.2 share no variable between plants and the objective is
a sum, so a sequence's value is the sum of per-plant values, and a plant's
value depends only on its service pattern. Each (plant, pattern) is solved
once and cached. Sequences that never serve some plant are pruned before
solving and reported infeasible with that reason.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable

import numpy as np

from coop import objective
from coop import validation
from coop.cooperative import analysis as cooperative_analysis
from coop.cooperative import codesign, laws, periodic_lqr
from coop.cooperative import dp
from coop.cooperative.dp import SearchResult, SearchStats, SequenceValue, gains_of
from coop.cooperative.model import Network, base_pattern
from coop.errors import CoopError, Infeasible, InputError, OutOfMemory, UnverifiedDesign
from coop.sdp import lmi
from coop.sdp.lmi import BOUND_TOLERANCE, RELATIVE_TOLERANCE
from coop.sequences import (
    best_of,
    enumerable,
    format_sequence,
    no_sequence,
    one_based,
    sequences,
    sweep,
    thesis_index,
    require_period_serves_all,
    unserved,
)
from coop.switched import rules


class _Cache:
    def __init__(
        self, net: Network, solver: str | None, cost: str = "impulse", robust: bool = False
    ):
        self.net, self.solver, self.cost, self.robust = net, solver, cost, robust
        self.lqr, self.design = {}, {}

    def plant(self, i: int, pattern: tuple):
        """``(periodic LQR or error, Theorem 4.2 design or error)`` for plant ``i`` and a pattern.

        A repeated pattern is solved on its shortest period
        (:func:`coop.cooperative.model.base_pattern`)."""
        pattern = base_pattern(pattern)
        key = (i, pattern)
        if key not in self.design:
            sp = self.net.plants[i]
            try:
                self.lqr[key] = periodic_lqr.solve(sp.at_vertex(0) if self.robust else sp, pattern)
            except OutOfMemory:  # the whole problem's size, not the pattern's outcome
                raise
            except CoopError as exc:
                self.lqr[key] = self.design[key] = exc
            else:
                try:
                    self.design[key] = codesign.theorem_4_2(
                        sp,
                        pattern,
                        solver=self.solver,
                        lqr=self.lqr[key],
                        cost=self.cost,
                        robust=self.robust,
                    )
                except OutOfMemory:
                    raise
                except CoopError as exc:
                    self.design[key] = exc
        return self.lqr[key], self.design[key]


def exhaustive(
    net: Network,
    kappas: int | Iterable[int],
    solver: str | None = None,
    progress: bool = False,
    cost: str = "impulse",
    robust: bool = False,
) -> SearchResult:
    """Minimise Theorem 4.2 over every sequence of ``C(kappa)`` for each kappa given (eq. 4.28),
    as the thesis's appendix does: the engine ``coop.design(..., engine="exhaustive")`` runs.

    Ties within :data:`coop.sequences.TIE_TOLERANCE` go to the smaller kappa, then
    to the lowest thesis index. ``values`` lists every sequence; ``unresolved`` the failed ones
    whose periodic-LQR lower bound does not exceed the optimum (the only ones that could hide a
    better design: empty means the optimum is certified despite any solver failure).

    Raises
    ------
    Infeasible
        If no sequence is feasible.
    SolverFailure
        If no sequence is solved and the solver left some undecided (not proved infeasible).

    Examples
    --------
    >>> from coop.cooperative.search import exhaustive
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> e = exhaustive(net, 2)
    >>> e.sequence, len(e.values)  # every sequence of C(2), with its value or reason
    ((1, 0), 4)
    """
    kappas = validation.periods("kappa", kappas)
    require_period_serves_all(net.N, max(kappas))
    enumerable(net.N, kappas)
    cache = _Cache(net, solver, cost, robust)
    values, feasible, never_serving, undecided = [], [], 0, False
    seqs = [s for k in kappas for s in sequences(net.N, k)]
    if progress:
        from tqdm.auto import tqdm

        seqs = tqdm(seqs, desc="Theorem 4.2 sequences", leave=False)
    for seq in seqs:
        missing = one_based(unserved(seq, net.N))
        if missing:
            values.append(
                SequenceValue(seq, None, None, f"plant(s) {missing} never served: pruned")
            )
            never_serving += 1
            continue
        pairs = [cache.plant(i, net.pattern(seq, i)) for i in range(net.N)]
        lqrs = [q for q, _ in pairs]
        parts = [d for _, d in pairs]
        bound = (
            None
            if any(isinstance(q, CoopError) for q in lqrs)
            else float(
                sum(periodic_lqr.cost_of(net.plants[i], q, cost) for i, q in enumerate(lqrs))
            )
        )
        bad = [p for p in parts if isinstance(p, CoopError)]
        if bad:
            values.append(SequenceValue(seq, None, bound, str(bad[0])))
            undecided = undecided or not isinstance(bad[0], Infeasible)
            continue
        value = float(sum(p.sdp_cost for p in parts))
        values.append(SequenceValue(seq, value, bound))
        feasible.append((seq, value, tuple(parts), bound))
    if not feasible:
        why = next((v.reason for v in values if not v.reason.endswith("pruned")), "")
        why = f"; the first: {why}" if why else ""
        raise no_sequence("Theorem 4.2", f" for kappa in {kappas}{why}", undecided)
    seq, value, parts, bound = best_of(
        feasible, lambda f: f[1], lambda f: (len(f[0]), thesis_index(f[0], net.N))
    )
    unresolved = tuple(
        v for v in values if not v.feasible and v.lqr_cost is not None and v.lqr_cost <= value
    )
    solved = [d for d in cache.design.values() if not isinstance(d, CoopError)]
    stats = SearchStats(
        sequences=len(values), sdps_solved=len(solved), never_serving=never_serving
    )
    return SearchResult(
        len(seq),
        seq,
        value,
        bound,
        False,
        not unresolved,
        stats,
        parts,
        len(feasible),
        values=tuple(values),
        unresolved=unresolved,
    )


@dataclass(frozen=True)
class Certification:
    """What a design claims, checked without trusting the solver.

    Attributes
    ----------
    guaranteed_cost : float
        Corollary 4.1's exact cost of the designed gains under the sequence
        (the tight bound; at most the SDP value).
    sdp_cost : float
    periodic_cost : float
        Simulated cost of the periodic schedule (eq. 4.4, discrete model).
    coordinator_cost : float
        Simulated cost of the coordinator (4.21).
    min_margin : float
        Smallest relative margin of the rebuilt LMIs (4.29)-(4.31) and (4.26).
    verified : bool
    analysis : cooperative_analysis.NetworkAnalysis

    Examples
    --------
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> d = coop.design(two_integrators(), 2)
    >>> c = d.certificate
    >>> c.verified, c.guaranteed_cost <= c.sdp_cost * (1 + 1e-6), sorted(c.checks)[0]
    (True, True, 'LMI margins >= -tolerance')
    """

    guaranteed_cost: float
    sdp_cost: float
    periodic_cost: float
    coordinator_cost: float
    min_margin: float
    verified: bool
    analysis: object = field(repr=False)
    checks: dict = field(default_factory=dict)
    robust: dict = field(
        default_factory=dict
    )  # vertices, vertex_costs, worst_cost (robust designs)
    # the item with the smallest margin, in words (which LMI or residual, and of what scale)
    worst: str = ""


def certify(
    net: Network,
    sequence,
    plants,
    *,
    cost: str = "impulse",
    robust: bool = False,
    steps: int | None = None,
) -> Certification:
    """Rebuild the gains of ``plants`` (each plant's
    :class:`~coop.cooperative.codesign.PlantDesign`
    for ``sequence``), compute their exact cost (Cor. 4.1), rebuild the LMI margins, and simulate
    the periodic schedule and the coordinator (eq. 4.21).

    With ``cost == "average"`` every cost is the mean over the kappa phases of an impulse at that
    phase (simulated from each phase in turn). For a ``robust`` design, Corollary 4.1 is
    evaluated at every vertex of every plant with the common gains; each must be at most its
    plant's SDP value, and the simulations run on the network of the worst vertices, whose exact
    cost is the robust guaranteed cost.

    Parameters
    ----------
    net : Network
    sequence : sequence of int
        0-based, one element of ``C(kappa)``.
    plants : sequence of PlantDesign
        One Theorem 4.2 design per plant, for its service pattern under ``sequence``
        (:func:`coop.cooperative.codesign.theorem_4_2`).
    cost : ``"impulse"`` or ``"average"``
        The objective (:mod:`coop.objective`).
    robust : bool
        Check every vertex of every plant's polytope.
    steps : int, optional
        The simulations' horizon (by default long enough for the closed loop to decay).

    Returns
    -------
    Certification
        ``verified`` is True when every check in ``checks`` passes.

    Raises
    ------
    InputError
        A bad sequence, or not one design per plant.
    Infeasible
        For phase-dependent designs (they are certified by their periodic LQR).

    References
    ----------
    Corollary 4.1, eqs. (4.25)-(4.26); the coordinator (4.21); eqs. (4.29)-(4.31) rebuilt.

    Examples
    --------
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> from coop.cooperative import codesign
    >>> seq = (1, 0)
    >>> parts = [codesign.theorem_4_2(sp, net.pattern(seq, i)) for i, sp in enumerate(net.plants)]
    >>> c = coop.certify(net, seq, parts)
    >>> c.verified, round(c.guaranteed_cost, 4), round(c.periodic_cost, 4)
    (True, 2.7246, 2.7246)
    """
    validation.instance("net", net, Network, "coop.network")
    sequence, kind = validation.sequence("sequence", sequence, net.N), objective.check(cost)
    if len(plants) != net.N:
        raise InputError(
            "plants", f"one Theorem 4.2 PlantDesign per plant ({net.N})", str(len(plants))
        )
    if any(p.phase_dependent for p in plants):
        raise Infeasible(
            "certify",
            "phase-dependent designs are certified by their periodic LQR; "
            "Corollary 4.1 is for constant gains",
        )
    gains, sdp_cost = gains_of(plants), float(sum(p.sdp_cost for p in plants))
    robust_costs = {}
    if robust:
        vertex_costs, worst = [], []
        for i, sp in enumerate(net.plants):
            # each plant's Corollary 4.1 at each of its vertices, alone (the others do not enter)
            pattern = net.pattern(sequence, i)
            row = [
                cooperative_analysis.plant_cost(
                    sp.at_vertex(v),
                    gains[i],
                    pattern,
                    kind,
                    f"{sp.name or f'plant {i + 1}'}, vertex {v + 1}",
                )
                for v in range(sp.n_vertices)
            ]
            vertex_costs.append(row)
            worst.append(sp.at_vertex(int(np.argmax(row))))
        robust_costs = {
            "vertices": [sp.n_vertices for sp in net.plants],
            "vertex_costs": vertex_costs,
            "worst_cost": float(sum(max(r) for r in vertex_costs)),
        }
        net = Network(tuple(worst), net.h)
    analysis = cooperative_analysis.corollary_4_1(net, gains, sequence)
    exact = analysis.total(kind)
    system = cooperative_analysis.closed_loop_system(net, gains)
    kappa = len(sequence)
    periodic = laws.periodic_laws(net, sequence, gains)
    if steps is None:
        steps = laws.horizon(net, periodic)
    P = cooperative_analysis.stacked_P(analysis)
    # the periodic schedule simulated plant by plant (coop.cooperative.laws, as compare does)
    periodic_cost = laws.simulated_cost(net, periodic, steps, kind)
    coord_cost = laws.rule_cost(
        system, lambda r: rules.state_dependent(system, P[r:] + P[:r]), kappa, steps, kind
    )
    items = {
        f"{sp.name or f'plant {i + 1}'}, Theorem 4.2 {name}": m
        for i, (sp, p) in enumerate(zip(net.plants, plants))
        for name, m in p.margins.items()
    }
    items.update(analysis.certificate.margins)
    min_margin = min(items.values())
    worst_name = min(items, key=items.get)
    worst = (
        analysis.certificate.describe_worst()
        if worst_name in analysis.certificate.margins
        else f"{worst_name}: margin {items[worst_name]:.3g}"
    )
    checks = {
        "LMI margins >= -tolerance": min_margin >= -RELATIVE_TOLERANCE,
        "exact cost <= SDP value": exact <= sdp_cost * (1 + BOUND_TOLERANCE),
        "simulated periodic cost = guaranteed cost (0.1 %)": abs(periodic_cost / exact - 1)
        <= 1e-3,
        "coordinator cost <= guaranteed cost": coord_cost <= exact * (1 + 1e-9),
    }
    if robust:
        checks["every vertex's exact cost <= its plant's SDP value"] = all(
            c <= p.sdp_cost * (1 + BOUND_TOLERANCE)
            for row, p in zip(robust_costs["vertex_costs"], plants)
            for c in row
        )
    return Certification(
        exact,
        sdp_cost,
        periodic_cost,
        coord_cost,
        min_margin,
        all(checks.values()),
        analysis,
        checks,
        robust_costs,
        worst,
    )


__all__ = [
    "Certification",
    "Design",
    "SequenceValue",
    "certify",
    "design",
    "exhaustive",
]


# --- The one entry point -----------------------------------------------------------------------


@dataclass(frozen=True)
class Design:
    """A certified Theorem 4.2 design: what :func:`design` returns.

    Attributes
    ----------
    network : Network
        The sampled plants the design is for.
    kappa : int
        The period chosen (the best of those searched; ties go to the smaller kappa).
    sequence : tuple of int
        The optimal sequence, 0-based (plant ``sequence[n]`` is served at phase ``n``).
    gains : list of (L, K)
        Each plant's gains of eq. (4.17), ``u_i = L_i x_i + K_i u_i[-1]``; ``K_i = 0`` exactly.
    sdp_cost : float
        The Theorem 4.2 value (eq. 4.28) of the sequence.
    certificate : Certification
        The design checked without trusting the solver; ``certificate.guaranteed_cost`` is the
        exact Corollary 4.1 cost of the gains, the tight bound.
    periodic_lqr_cost : float
        The periodic LQR of the same sequence (phase-dependent gains), a lower bound.
    partial : bool
        True if the search was interrupted (Ctrl-C) and this is the best found so far.
    certified_optimum : bool
        True if no failed SDP could hide a better sequence.
    stats : dict
        The search's counts (``search`` in the CLI's JSON).
    values : tuple of SequenceValue
        Every solved sequence's value (the exhaustive engine lists all; the fast one only the
        optimum, since it never lists the sequences).
    cost_kind : str
        The objective: ``"impulse"`` (the thesis's) or ``"average"``; ``cost`` in the JSON.
    unsolved_periods : tuple of (int, str)
        The periods of a sweep that have no design, each with the reason: proved infeasible,
        or left undecided by the solver (then :attr:`certified_optimum` is False: such a period
        might hold a better design).

    Examples
    --------
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> d = coop.design(two_integrators(), 2)
    >>> d.kappa, coop.one_based(d.sequence), sorted(d.to_dict())[:3]
    (2, [2, 1], ['certificate', 'controller', 'coordinator_cost'])
    """

    network: Network
    kappa: int
    sequence: tuple
    gains: list
    sdp_cost: float
    certificate: "Certification"
    periodic_lqr_cost: float
    partial: bool
    certified_optimum: bool
    stats: dict
    values: tuple
    sequences_solved: int
    sequences_feasible: int
    unresolved: tuple = ()
    cost_kind: str = "impulse"  # the objective: "impulse" (eq. 4.28) or "average"
    unsolved_periods: tuple = ()  # (kappa, reason) of each period searched without a design

    @property
    def guaranteed_cost(self) -> float:
        """Corollary 4.1's exact cost of the designed gains (at most :attr:`sdp_cost`)."""
        return self.certificate.guaranteed_cost

    def to_dict(self) -> dict:
        """The ``python -m coop design --json`` object (1-based sequences, lists)."""
        cert = self.certificate
        return {
            "kappa": self.kappa,
            "guaranteed_cost": cert.guaranteed_cost,
            "sdp_cost": self.sdp_cost,
            "sequence": one_based(self.sequence),
            "plants": [
                {"name": sp.name, "L": np.asarray(L).tolist(), "K": np.asarray(K).tolist()}
                for sp, (L, K) in zip(self.network.plants, self.gains)
            ],
            "sequences_solved": self.sequences_solved,
            "sequences_feasible": self.sequences_feasible,
            "certificate": {
                "verified": cert.verified,
                "min_margin": cert.min_margin,
                "checks": cert.checks,
                "worst": cert.worst,
            },
            "periodic_cost": cert.periodic_cost,
            "coordinator_cost": cert.coordinator_cost,
            "periodic_lqr_cost": self.periodic_lqr_cost,
            "unresolved_sequences": [one_based(v.sequence) for v in self.unresolved],
            "unsolved_periods": [{"kappa": k, "reason": r} for k, r in self.unsolved_periods],
            "search": dict(self.stats),
            "cost": self.cost_kind,
            **({"robust": dict(cert.robust)} if cert.robust else {}),
            "h": self.network.h,
            "controller": self.controller_data(),
        }

    def controller_data(self) -> dict:
        """What a real-time controller stores (``controller`` in the design's JSON; ``coop
        export`` reads it): per plant and phase, Corollary 4.1's ``P_i[k]`` at the nominal plants
        and the coordinator's ``S_i[k]``, ``R_i[k]``
        (:func:`~coop.cooperative.analysis.coordinator_tables`),
        with the phase convention they assume."""
        nominal = self.nominal_analysis()
        tables = cooperative_analysis.coordinator_tables(self.network, self.gains, nominal)
        return {
            "phase": "k(n) = n mod kappa, n = 0 at the first sampling instant after the "
            "controller "
            "starts; P_i[kappa] = P_i[0]; eta_i[n] = [x_i[n]; u_i[n-1]], u_i[-1] = 0",
            "score": "serve argmin_j sum_{i != j} eta_i' R_i[k] eta_i + eta_j' S_j[k] eta_j "
            "(rule 4.21; ties to the lowest index)",
            "sampling_period": self.network.h,
            "plants": [
                {
                    "name": sp.name,
                    "P": [P.tolist() for P in nominal.P[i]],
                    "S": [m.tolist() for m in S],
                    "R": [m.tolist() for m in R],
                }
                for i, (sp, (S, R)) in enumerate(zip(self.network.plants, tables))
            ],
        }

    def nominal_analysis(self) -> "cooperative_analysis.NetworkAnalysis":
        """Corollary 4.1 of the gains and sequence at the nominal plants: the certificate's own
        for a nominal design; recomputed at the nominal plants for a robust one (whose
        certificate is at the worst vertices)."""
        cert = self.certificate
        if not cert.robust:
            return cert.analysis
        return cooperative_analysis.corollary_4_1(self.network, self.gains, self.sequence)

    def to_frame(self):
        """Every solved sequence as a pandas DataFrame: 1-based sequence, Theorem 4.2 value,
        periodic-LQR bound and, for a sequence without a value, the reason."""
        import pandas as pd

        return pd.DataFrame(
            [
                {
                    "kappa": len(v.sequence),
                    "sequence": format_sequence(v.sequence),
                    "theorem_4_2": v.cost,
                    "periodic_lqr": v.lqr_cost,
                    "reason": v.reason,
                }
                for v in self.values
            ]
        )


ENGINES = ("fast", "exhaustive")


def design(
    network: Network,
    kappa,
    *,
    engine: str = "fast",
    executor=None,
    progress: bool = False,
    solver: str | None = None,
    cost: str = "impulse",
    robust: bool = False,
    accept_unverified: bool = False,
) -> Design:
    """Theorem 4.2's best sequence and gains over ``C(kappa)`` (eq. 4.28), certified.

    Parameters
    ----------
    network : Network
        From :func:`coop.network`.
    kappa : int or iterable of int
        The period, or several (a ``range``); the best is chosen, ties going to the smaller kappa.
    engine : ``"fast"`` or ``"exhaustive"``
        ``"fast"`` (default): exact bounded dynamic programming over service patterns
        (:mod:`coop.cooperative.dp`), which never lists the ``N^kappa`` sequences.
        ``"exhaustive"``: every sequence solved, as the thesis's appendix does.
    executor : concurrent.futures.Executor, optional
        Runs the fast engine's SDPs and LQRs (a process pool, or a dask client's
        ``get_executor()``).
    progress : bool
        A progress bar over the search.
    cost : ``"impulse"`` or ``"average"``
        ``"impulse"`` (default): the thesis's cost, an impulse at phase 0 (eq. 4.28).
        ``"average"``: the mean over the kappa phases of the cost of an impulse at that phase,
        which is the per-step average of ``z'z`` under unit white noise through ``H`` and does
        not depend on the rotation of the sequence (beyond the thesis).
    robust : bool
        Design one gain per plant for every vertex of its polytope (``Plant.vertices``),
        minimising the worst vertex's cost (beyond the thesis; plants without vertices are their
        own single vertex).
    accept_unverified : bool
        Return a design whose certificate did not verify (marked ``certificate.verified =
        False``) instead of raising :class:`~coop.errors.UnverifiedDesign`.

    Returns
    -------
    Design
        Certified before it is returned (:func:`certify`).

    Raises
    ------
    InputError
        A bad kappa or engine (the message names it).
    Infeasible
        If no sequence is feasible (of a sweep: at any of its periods; a period without a
        design is otherwise reported in :attr:`Design.unsolved_periods` and the sweep goes on).
    SolverFailure
        If the solver fails where it matters (of a sweep: at every period, as the first
        period's error).
    UnverifiedDesign
        If the design's certificate does not verify (the exception holds the design, and names
        the failing checks and the worst item).

    References
    ----------
    Thesis Theorem 4.2, eqs. (4.28)-(4.31), solved per plant in the eliminated form of
    :mod:`coop.cooperative.codesign`; the gains' exact cost is Corollary 4.1, eq. (4.25).

    Examples
    --------
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> coop.one_based(d.sequence), round(d.guaranteed_cost, 4), d.certificate.verified
    ([2, 1], 2.7246, True)
    """
    validation.instance("network", network, Network, "coop.network")
    kappas = validation.periods("kappa", kappa)
    solver = None if solver is None else lmi.solver_name(solver)
    if engine not in ENGINES:
        raise InputError("engine", " or ".join(map(repr, ENGINES)), repr(engine))
    # every period is checked before the first is solved
    if engine == "fast":
        for k in kappas:
            dp.check_kappa(network.N, k)
    else:
        enumerable(network.N, kappas)
    if executor is not None and not callable(getattr(executor, "map", None)):
        raise InputError(
            "executor", "a concurrent.futures.Executor (or None)", type(executor).__name__
        )
    objective.check(cost)
    if robust and not any(sp.vertex_models for sp in network.plants):
        raise InputError(
            "robust",
            "at least one plant with vertices (Plant.vertices, or 'vertices' in the spec)",
            "no plant has vertices",
        )
    failed, interrupted = [], False  # (kappa, error) of the periods without a design (a sweep)
    if engine == "exhaustive":
        best = exhaustive(
            network, kappas, solver=solver, progress=progress, cost=cost, robust=robust
        )
        results, values = [best], best.values
    else:
        # Ctrl-C: a period interrupted in its SDP rounds returns what it found, marked partial,
        # and no later period starts; interrupted before any period found a design, it propagates
        # A period with no design (proved infeasible, or left undecided by the solver) is
        # reported and the sweep goes on; only when every period fails is its first error raised
        results, failed, interrupted = sweep(
            kappas,
            lambda k: dp.search(
                network, k, solver, executor, progress=progress, cost=cost, robust=robust
            ),
            stop=lambda found: found.partial,
        )
        best = best_of(results, lambda r: r.cost, lambda r: r.kappa)
        values = (
            SequenceValue(best.sequence, best.cost, best.lower_bound),
        )  # it never lists the rest
    partial = interrupted or any(r.partial for r in results)
    certified = not partial and all(r.certified for r in results)
    # an infeasible period holds no design; an undecided one might hold a better one
    certified = certified and all(isinstance(exc, Infeasible) for _, exc in failed)
    stats = {"engine": "exhaustive"}
    if engine == "fast":
        stats = {
            "engine": "fast",
            "partial": partial,
            "certified_optimum": certified,
            **SearchStats.summed(r.stats for r in results),
        }
    cert = certify(network, best.sequence, best.plants, cost=cost, robust=robust)
    result = Design(
        network,
        best.kappa,
        best.sequence,
        list(best.gains),
        best.cost,
        cert,
        best.lqr_cost,
        partial,
        certified,
        stats,
        values,
        sum(r.stats.sequences for r in results),
        sum(r.sequences_feasible for r in results),
        best.unresolved,
        cost,
        tuple((k, str(exc)) for k, exc in failed),
    )
    if not cert.verified and not accept_unverified:
        raise UnverifiedDesign(
            result, ", ".join(k for k, ok in cert.checks.items() if not ok), cert.worst
        )
    return result
