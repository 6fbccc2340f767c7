"""Chapter 4 artefacts: the academic example of section 4.1.3 (eq. 4.35) and the experiment of
section 4.2 (recovered weights, Table 4.1)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coop import validation
from coop.cooperative import codesign, weights
from coop.cooperative import dp
from coop.cooperative import model
from coop.cooperative import search as design_search
from coop.examples import chapter4_academic_example
from coop.plants import ip02, suspension
from coop.reproduce.published import values
from coop.sequences import one_based, unserved, zero_based

__all__ = [
    "Example4",
    "example_4",
    "ExperimentWeights",
    "DISTINCT_COST_KAPPAS",
    "experiment_plants_unit",
    "experiment_weights",
    "ShareScan",
    "share_scan",
    "Table41Row",
    "table_4_1",
    "experiment_spec",
]


@dataclass(frozen=True)
class Example4:
    """Theorem 4.2 on the academic example of section 4.1.3, beside the published cost,
    sequence and gains: the certified design (exhaustive engine), each plant's relative gain
    difference ``|L - L_pub| / |L_pub|``, and the printed values.

    Examples
    --------
    See :func:`example_4`.
    """

    design: design_search.Design
    gain_relative_difference: tuple
    published: dict  # kappa, guaranteed_cost, sequence (1-based, as printed), L1, L2

    def to_dict(self) -> dict:
        """The ``python -m coop reproduce example-4 --json`` object (the design's, and two
        keys)."""
        out = self.design.to_dict()
        out["gain_relative_difference"] = list(self.gain_relative_difference)
        out["published"] = dict(self.published)
        return out


def example_4(kappa: int = 4, solver: str | None = None) -> Example4:
    """Theorem 4.2 on the academic example, beside the published cost, sequence and gains.

    Examples
    --------
    >>> from coop.reproduce.chapter4 import example_4
    >>> ex = example_4(2)
    >>> ex.design.sequence
    (0, 1)
    """
    pub = values()["chapter4_academic_example"]
    net = chapter4_academic_example()
    d = design_search.design(net, kappa, engine="exhaustive", solver=solver)
    L_pub = [np.array(pub["L1"]), np.array(pub["L2"])]
    diff = tuple(
        float(np.linalg.norm(np.asarray(L) - Lp) / np.linalg.norm(Lp))
        for (L, _), Lp in zip(d.gains, L_pub)
    )
    return Example4(
        d,
        diff,
        {
            "kappa": pub["kappa"],
            "guaranteed_cost": pub["guaranteed_cost"],
            "sequence": pub["optimal_sequence"],
            "L1": pub["L1"],
            "L2": pub["L2"],
        },
    )


# --- Section 4.2: the experiment -------------------------------------------------------------


@dataclass(frozen=True)
class ExperimentWeights:
    """The recovered output weights of section 4.2 and how they were found.

    Examples
    --------
    See :func:`experiment_weights`.
    """

    pendulum: weights.WeightFit
    suspension: weights.WeightFit
    suspension_diagonal_only: weights.WeightFit
    scales: np.ndarray  # c_1, c_2 multiplying each plant's unit-scale weights
    scale_rows: tuple  # (kappa, sequence, published cost) used for the scales
    scale_residuals: np.ndarray
    network: model.Network
    unit_network: model.Network  # the same plants with unit-scale weights, at 0.01 s
    unit_costs: np.ndarray  # unit_costs[k, i]: plant i's Theorem 4.2 value in scale row k


#: Table 4.1's rows whose costs are distinct published numbers. kappa = 4 ([1 2 1 2]) repeats
#: [1 2] and so has its value by construction; kappa = 6 prints [1 2 2 1 2 2] (which repeats
#: [1 2 2]) with [1 2]'s cost 4.1164. Neither adds information to a fit.
DISTINCT_COST_KAPPAS = (2, 3, 5, 7)


def experiment_plants_unit():
    """Design matrices of section 4.2: eq. (3.30) from the identified set, and eq. (3.33).

    Examples
    --------
    >>> from coop.reproduce.chapter4 import experiment_plants_unit
    >>> pendulum, suspension = experiment_plants_unit()
    >>> pendulum[0].shape, suspension[0].shape  # (A, ...) of each plant
    ((4, 4), (4, 4))
    """
    A1, B1 = ip02.linearised(ip02.parameter_set("identified"))
    A2, B2, H2 = suspension.matrices()
    return (A1, B1), (A2, B2, H2)


def experiment_weights(
    starts: int = 6, seed: int = 0, h: float | None = None
) -> ExperimentWeights:
    """Recover the unpublished weights behind Table 4.1 (see :mod:`coop.cooperative.weights`).

    1. Pendulum: diagonal state weights whose 2h-LQR gain is the published L1.
    2. Suspension: diagonal weights cannot reproduce L2 (kept, to show it); with an extra
       weight on the body acceleration ``zs'' = A[1] x + B[1] u`` they can, but not uniquely.
    3. The two scales from Table 4.1's distinct costs, at kappa = 2, 3, 5, 7 (non-negative least
       squares): two free parameters fitted to four published numbers. kappa = 4 is [1 2]
       repeated and kappa = 6 prints [1 2]'s cost beside a sequence that repeats [1 2 2]
       (:data:`DISTINCT_COST_KAPPAS`), so neither is a further number to fit.

    The weights are always recovered at the published h = 0.01 s, at which the printed gains
    and Table 4.1 were computed (``unit_network`` is sampled there). ``network`` is sampled at
    ``h`` (default that same 0.01 s): the recovered output weights are those of the continuous
    cost, which eq. (4.12) preserves at any period, so another ``h`` is the what-if "the same
    plants and cost, sampled at h".

    Examples
    --------
    The unpublished weights of section 4.2, recovered from the printed gains (a fit to printed
    numbers, so it is no evidence of reproduction):

    >>> from coop.reproduce.chapter4 import experiment_weights
    >>> ew = experiment_weights(starts=1)
    >>> ew.network.N, ew.pendulum.relative_residual < 1e-3
    (2, True)
    """
    pub = values()["chapter4_experiment"]
    at = pub["h"]  # the period of the printed gains and costs, which the recovery fits
    h = at if h is None else validation.positive("h", h)
    (A1, B1), (A2, B2, H2) = experiment_plants_unit()
    L1, L2 = pub["kappa_4_gains"]["L1"], pub["kappa_4_gains"]["L2"]
    row = (A2[1:2, :], B2[1:2, :])
    f1 = weights.recover(A1, B1, L1, 2 * at, starts=starts, seed=seed)
    f2 = weights.recover(A2, B2, L2, 2 * at, extra_row=row, starts=starts, seed=seed)
    f2d = weights.recover(A2, B2, L2, 2 * at, starts=starts, seed=seed)
    C1, D1 = f1.matrices()
    C2, D2 = f2.matrices(row)
    H1 = np.array(pub["H1"], dtype=float)
    unit = model.network(
        [
            model.plant(A1, B1, C1, D1, H1, "pendulum"),
            model.plant(A2, B2, C2, D2, H2, "suspension"),
        ],
        at,
    )
    table = pub["table_4_1"]
    rows = [
        (k, zero_based(s), c)
        for k, s, c in zip(table["kappa"], table["optimal_sequence"], table["guaranteed_cost"])
        if k in DISTINCT_COST_KAPPAS
    ]
    M = np.array(
        [
            [
                codesign.theorem_4_2(sp, unit.pattern(seq, i)).sdp_cost
                for i, sp in enumerate(unit.plants)
            ]
            for _, seq, _ in rows
        ]
    )
    c, res = weights.fit_scales(M, [cost for _, _, cost in rows])
    scaled = model.network(
        [
            model.plant(A1, B1, np.sqrt(c[0]) * C1, np.sqrt(c[0]) * D1, H1, "pendulum"),
            model.plant(A2, B2, np.sqrt(c[1]) * C2, np.sqrt(c[1]) * D2, H2, "suspension"),
        ],
        h,
    )
    return ExperimentWeights(f1, f2, f2d, c, tuple(rows), res, scaled, unit, M)


@dataclass(frozen=True)
class ShareScan:
    """How Table 4.1 constrains the split of the cost between the two plants.

    For each pendulum share ``s`` of the kappa = 2 cost, the two scales are set so that the
    kappa = 2 optimum costs exactly the printed 4.1164 with that split; then every sequence's
    cost follows (each plant's cost is linear in its scale).

    Examples
    --------
    See :func:`share_scan`.
    """

    shares: np.ndarray
    kappas: tuple
    cost_residual: dict  # kappa -> relative residual of the optimum against the printed cost
    sequence_as_printed: dict  # kappa -> bool array: the optimal sequence is the printed one
    half_unit: dict  # kappa -> half a unit of the printed cost, relative
    failed_patterns: int  # (plant, pattern) SDPs that failed and were left out


def share_scan(ew: ExperimentWeights, shares=None, kappas=(2, 3, 4, 5, 7)) -> ShareScan:
    """Scan the pendulum's share of the kappa = 2 cost (see :class:`ShareScan`).

    Every sequence of every kappa is evaluated at unit scale (one Theorem 4.2 SDP per plant and
    base pattern), so the scan itself needs no further SDPs. kappa = 6 is left out by default:
    its printed sequence is a misprint (see :func:`experiment_weights`).

    Examples
    --------
    >>> from coop.reproduce.chapter4 import experiment_weights, share_scan
    >>> scan = share_scan(experiment_weights(starts=1), shares=[0.5], kappas=(2,))
    >>> scan.kappas, scan.failed_patterns
    ((2,), 0)
    """
    from itertools import product

    from coop.errors import CoopError
    from coop.reproduce.published import printed

    shares = np.linspace(0.0, 1.0, 201) if shares is None else np.asarray(shares, dtype=float)
    unit = ew.unit_network
    cache: dict = {}
    failed = set()

    def value(i, pattern):
        key = (i, model.base_pattern(pattern))
        if key not in cache:
            try:
                cache[key] = codesign.theorem_4_2(unit.plants[i], key[1]).sdp_cost
            except CoopError:
                cache[key] = None
                failed.add(key)
        return cache[key]

    table = printed("chapter4_experiment", "table_4_1")
    kappa_list = [int(k.value) for k in table["kappa"]]
    p2 = table["guaranteed_cost"][kappa_list.index(2)].value
    v2 = np.array([value(0, (True, False)), value(1, (False, True))])
    c1 = shares * p2 / v2[0]
    c2 = (1 - shares) * p2 / v2[1]
    residual, as_printed, half = {}, {}, {}
    for k in kappas:
        seqs, vals = [], []
        for seq in product(range(2), repeat=k):
            if unserved(seq, 2):
                continue  # a plant never served: infeasible (pruned, as in the search)
            v = [value(i, unit.pattern(seq, i)) for i in range(2)]
            if None in v:
                continue
            seqs.append(seq)
            vals.append(v)
        vals = np.array(vals)  # (sequences, 2)
        costs = np.outer(c1, vals[:, 0]) + np.outer(c2, vals[:, 1])  # (shares, sequences)
        best = np.argmin(costs, axis=1)
        j = kappa_list.index(k)
        pub_cost = table["guaranteed_cost"][j]
        pub_seq = zero_based(v.value for v in table["optimal_sequence"][j])
        residual[k] = costs[np.arange(len(shares)), best] / pub_cost.value - 1
        as_printed[k] = np.array([seqs[b] == pub_seq for b in best])
        half[k] = pub_cost.relative_half_unit
    return ShareScan(shares, tuple(kappas), residual, as_printed, half, len(failed))


@dataclass(frozen=True)
class Table41Row:
    """One row of Table 4.1 recomputed: the best Theorem 4.2 design for one kappa.

    Sequences are 0-based tuples (plant ``i`` is served as ``i``); ``to_dict()`` gives the
    1-based JSON row of ``python -m coop reproduce table-4.1 --json``.

    Examples
    --------
    See :func:`table_4_1`.
    """

    kappa: int
    guaranteed_cost: float
    sequence: tuple  # the optimal sequence, 0-based
    sequences_solved: int
    sequences_feasible: int
    sdps_solved: int
    certified: bool  # the search proved this sequence optimal
    periodic_lqr_cost: float  # the periodic LQR of that sequence (a lower bound)
    result: dp.SearchResult  # the fast search's, with each plant's design
    published_cost: float | None = None  # the thesis's value, where it prints this kappa
    published_sequence: tuple | None = None  # the thesis's sequence, 0-based

    def to_dict(self) -> dict:
        out = {
            "kappa": self.kappa,
            "guaranteed_cost": self.guaranteed_cost,
            "sequence": one_based(self.sequence),
            "sequences_solved": self.sequences_solved,
            "sequences_feasible": self.sequences_feasible,
            "sdps_solved": self.sdps_solved,
            "certified": self.certified,
            "periodic_lqr_cost": self.periodic_lqr_cost,
        }
        if self.published_cost is not None:
            out["published"] = {
                "guaranteed_cost": self.published_cost,
                "sequence": one_based(self.published_sequence),
            }
        return out


def table_4_1(
    net: model.Network,
    kappas=(2, 3, 4, 5, 6, 7),
    solver: str | None = None,
    progress: bool = False,
) -> list[Table41Row]:
    """Table 4.1 recomputed: the best Theorem 4.2 value and sequence for each kappa.

    Uses the fast, exact search (:mod:`coop.cooperative.dp`); ``tests/cooperative/test_dp.py``
    checks it against the exhaustive one.

    Examples
    --------
    >>> from coop.reproduce.chapter4 import experiment_weights, table_4_1
    >>> rows = table_4_1(experiment_weights(starts=1).network, kappas=(2, 3))
    >>> [(r.kappa, r.sequence) for r in rows]  # printed: (1 2) and (1 2 2)
    [(2, (0, 1)), (3, (0, 1, 1))]
    """
    table = values()["chapter4_experiment"]["table_4_1"]
    out = []
    for k in kappas:
        r = dp.search(net, k, solver=solver, progress=progress)
        published = {}
        if k in table["kappa"]:
            j = table["kappa"].index(k)
            published = {
                "published_cost": table["guaranteed_cost"][j],
                "published_sequence": zero_based(table["optimal_sequence"][j]),
            }
        out.append(
            Table41Row(
                k,
                r.cost,
                tuple(r.sequence),
                r.stats.sequences,
                r.sequences_feasible,
                r.stats.sdps_solved,
                r.certified,
                r.lower_bound,
                r,
                **published,
            )
        )
    return out


#: What the two rigs measure and their actuator limits (the spec's ``u_max`` and ``measure``, read
#: by ``python -m coop export``; beyond the thesis, which gives neither). The IP02's amplifier
#: delivers +-10 V; the suspension's force limit is the project's assumption, the one its
#: virtual rig has (:class:`coop.lab.virtual_suspension.SuspensionLabConfig`), since the
#: thesis and the Table 3.5 sheet give none.
RIGS = {
    "pendulum": {
        "u_max": 10.0,
        "measure": {
            "signals": ["cart position x_c [m]", "pendulum angle theta from upright [rad]"],
            "position": [[1.0, 0.0], [0.0, 1.0], [0.0, 0.0], [0.0, 0.0]],
            "velocity": [[0.0, 0.0], [0.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
        },
    },
    "suspension": {
        "u_max": 15.0,
        "measure": {
            "signals": ["road z_r [m]", "sprung plate z_s [m]", "unsprung plate z_us [m]"],
            "position": [[0.0, 1.0, -1.0], [0.0, 0.0, 0.0], [-1.0, 0.0, 1.0], [0.0, 0.0, 0.0]],
            "velocity": [[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
        },
    },
}


def experiment_spec(ew: ExperimentWeights) -> dict:
    """The network spec (``python -m coop design``) of the experiment with the recovered weights,
    and each rig's measurements and limits (:data:`RIGS`).

    Examples
    --------
    >>> from coop.reproduce.chapter4 import experiment_spec, experiment_weights
    >>> spec = experiment_spec(experiment_weights(starts=1))
    >>> sorted(spec), len(spec["plants"])
    (['h', 'plants'], 2)
    """
    plants = []
    for sp in ew.network.plants:
        p = sp.plant
        plants.append(
            {
                "name": p.name,
                "A": p.A.tolist(),
                "B": p.B.tolist(),
                "C": p.C.tolist(),
                "D": p.D.tolist(),
                "H": p.H.tolist(),
                **RIGS.get(p.name, {}),
            }
        )
    return {"h": ew.network.h, "plants": plants}
