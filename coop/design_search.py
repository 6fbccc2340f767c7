"""Theorem 4.2 over all sequences of ``C(kappa)`` (eq. 4.28), and the certificate of the result.

The LMIs of Theorem 4.2 share no variable between plants and the objective is
a sum, so a sequence's value is the sum of per-plant values, and a plant's
value depends only on its service pattern. Each (plant, pattern) is solved
once and cached. Sequences that never serve some plant are pruned before
solving and reported infeasible with that reason.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable, Sequence

import numpy as np

from . import codesign, cooperative_analysis, periodic_lqr, simulate, switching, validation
from .errors import CoopError, Infeasible, InputError
from .lmi import RELATIVE_TOLERANCE
from .network import Network, base_pattern
from .periodic import monodromy_radius
from .search import TIE_TOLERANCE, sequences, thesis_index
from .time_varying import format_sequence


@dataclass(frozen=True)
class SequenceValue:
    """One sequence of the search: its Theorem 4.2 value and periodic-LQR bound, or why it has none."""

    sequence: tuple
    cost: float | None
    lqr_cost: float | None
    reason: str = ""

    @property
    def feasible(self) -> bool:
        return self.cost is not None


@dataclass(frozen=True)
class NetworkDesign:
    """The best sequence of Theorem 4.2 over the searched kappas, with every sequence's value."""

    kappa: int
    sequence: tuple
    cost: float
    plants: tuple               # codesign.PlantDesign per plant
    values: tuple               # SequenceValue for every sequence searched
    phase_dependent: bool = False

    @property
    def lqr_cost(self) -> float:
        return float(sum(p.lqr_cost for p in self.plants))

    @property
    def gains(self) -> tuple:
        m = [p.gain.shape[0] for p in self.plants]
        return tuple((p.gain, np.zeros((mi, mi))) for p, mi in zip(self.plants, m))

    @property
    def n_solved(self) -> int:
        return len(self.values)

    @property
    def n_feasible(self) -> int:
        return sum(v.feasible for v in self.values)


class _Cache:
    def __init__(self, net: Network, phase_dependent: bool, solver: str | None):
        self.net, self.pd, self.solver = net, phase_dependent, solver
        self.lqr, self.design = {}, {}

    def plant(self, i: int, pattern: tuple):
        """``(periodic LQR or error, Theorem 4.2 design or error)`` for plant ``i`` and a pattern.

        A repeated pattern is solved on its shortest period (:func:`coop.network.base_pattern`)."""
        pattern = base_pattern(pattern)
        key = (i, pattern)
        if key not in self.design:
            sp = self.net.plants[i]
            try:
                self.lqr[key] = periodic_lqr.solve(sp, pattern)
            except CoopError as exc:
                self.lqr[key] = self.design[key] = exc
            else:
                try:
                    self.design[key] = codesign.theorem_4_2(sp, pattern, self.pd, self.solver,
                                                            self.lqr[key])
                except CoopError as exc:
                    self.design[key] = exc
        return self.lqr[key], self.design[key]


def theorem_4_2_search(net: Network, kappas: int | Iterable[int], phase_dependent: bool = False,
                       solver: str | None = None, progress: bool = False) -> NetworkDesign:
    """Minimise Theorem 4.2 over every sequence of ``C(kappa)`` for each kappa given (eq. 4.28).

    Ties within :data:`coop.search.TIE_TOLERANCE` go to the smaller kappa, then
    to the lowest thesis index.

    Raises
    ------
    Infeasible
        If no sequence is feasible.
    """
    kappas = [kappas] if isinstance(kappas, int) else list(kappas)
    kappas = [validation.integer_at_least("kappa", k, 1) for k in kappas]
    if max(kappas) < net.N:
        raise InputError("kappa", f"kappa >= N = {net.N}, so that a sequence can serve every plant",
                         f"{max(kappas)}")
    cache = _Cache(net, phase_dependent, solver)
    values, feasible = [], []
    seqs = [s for k in kappas for s in sequences(net.N, k)]
    if progress:
        from tqdm.auto import tqdm
        seqs = tqdm(seqs, desc="Theorem 4.2 sequences", leave=False)
    for seq in seqs:
        missing = [i + 1 for i in range(net.N) if i not in seq]
        if missing:
            values.append(SequenceValue(seq, None, None, f"plant(s) {missing} never served: pruned"))
            continue
        pairs = [cache.plant(i, net.pattern(seq, i)) for i in range(net.N)]
        lqrs = [q for q, _ in pairs]
        parts = [d for _, d in pairs]
        bound = None if any(isinstance(q, CoopError) for q in lqrs) else float(sum(q.cost for q in lqrs))
        bad = [p for p in parts if isinstance(p, CoopError)]
        if bad:
            values.append(SequenceValue(seq, None, bound, str(bad[0])))
            continue
        cost = float(sum(p.sdp_cost for p in parts))
        values.append(SequenceValue(seq, cost, bound))
        feasible.append((seq, cost, tuple(parts)))
    if not feasible:
        raise Infeasible("Theorem 4.2", f"no sequence is feasible for kappa in {kappas}")
    low = min(c for _, c, _ in feasible)
    ties = [f for f in feasible if f[1] <= low * (1 + TIE_TOLERANCE)]
    seq, cost, parts = min(ties, key=lambda f: (len(f[0]), thesis_index(f[0], net.N)))
    return NetworkDesign(len(seq), seq, cost, parts, tuple(values), phase_dependent)


def from_fast(result) -> NetworkDesign:
    """A :class:`NetworkDesign` from :func:`coop.sequence_search.search` (its ``values`` hold
    only the optimum, since the fast search never lists the sequences)."""
    best = SequenceValue(result.sequence, result.cost, result.lower_bound)
    return NetworkDesign(result.kappa, result.sequence, result.cost, result.plants, (best,))


def unresolved(design: NetworkDesign) -> list[SequenceValue]:
    """Sequences whose SDP failed and whose periodic-LQR lower bound does not exceed the
    optimum found: the only ones that could hide a better design. Empty means the
    optimum over the search is certified despite any solver failures (a failed
    sequence whose lower bound exceeds the optimum cannot be optimal)."""
    return [v for v in design.values
            if not v.feasible and v.lqr_cost is not None and v.lqr_cost <= design.cost]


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
    """

    guaranteed_cost: float
    sdp_cost: float
    periodic_cost: float
    coordinator_cost: float
    min_margin: float
    verified: bool
    analysis: object = field(repr=False)
    checks: dict = field(default_factory=dict)


def certify(net: Network, design: NetworkDesign, steps: int | None = None) -> Certification:
    """Rebuild the gains, compute their exact cost (Cor. 4.1), rebuild the LMI margins,
    and simulate the periodic schedule and the coordinator (eq. 4.21)."""
    if design.phase_dependent:
        raise Infeasible("certify", "phase-dependent designs are certified by their periodic LQR; "
                         "Corollary 4.1 is for constant gains")
    analysis = cooperative_analysis.corollary_4_1(net, design.gains, design.sequence)
    system = cooperative_analysis.closed_loop_system(net, design.gains)
    if steps is None:
        steps = _steps_for(net, design, analysis)
    periodic_cost = simulate.h2_cost(system, switching.periodic(design.sequence, net.N), steps)
    coord_cost = simulate.h2_cost(system, cooperative_analysis.coordinator(system, analysis), steps)
    sdp_margin = min(min(p.margins.values()) for p in design.plants)
    min_margin = min(sdp_margin, analysis.certificate.min_margin)
    checks = {
        "LMI margins >= -tolerance": min_margin >= -RELATIVE_TOLERANCE,
        "exact cost <= SDP value": analysis.cost <= design.cost * (1 + 1e-6),
        "simulated periodic cost = guaranteed cost (0.1 %)": abs(periodic_cost / analysis.cost - 1) <= 1e-3,
        "coordinator cost <= guaranteed cost": coord_cost <= analysis.cost * (1 + 1e-9),
    }
    return Certification(analysis.cost, design.cost, periodic_cost, coord_cost, min_margin,
                         all(checks.values()), analysis, checks)


def _steps_for(net: Network, design: NetworkDesign, analysis) -> int:
    """Enough steps for the periodic closed loop to lose all but 1e-9 of its energy."""
    kappa = design.kappa
    rho = 0.0
    for i, (sp, (L, K)) in enumerate(zip(net.plants, design.gains)):
        As = [sp.closed_loop(L, K, served=(j == i))[0] for j in design.sequence]
        rho = max(rho, monodromy_radius(As))
    periods = int(np.ceil(np.log(1e-9) / (2 * np.log(max(rho, 1e-12))))) if rho > 0 else 1
    return max(10, kappa * max(1, periods))


__all__ = ["theorem_4_2_search", "certify", "NetworkDesign", "Certification", "SequenceValue",
           "format_sequence"]
