"""Chapter 4 artefacts: the academic example of section 4.1.3 (eq. 4.35) and the experiment of
section 4.2 (recovered weights, Table 4.1)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import codesign, design_search, sequence_search, weights
from .. import network as network_mod
from ..plants import ip02, suspension
from ..plants.examples import chapter4_academic_example
from .published import values


def design_report(net, design: design_search.NetworkDesign, cert: design_search.Certification,
                  solved: int | None = None, feasible: int | None = None) -> dict:
    """The ``python -m coop design --json`` object for a certified design.

    ``solved`` and ``feasible`` override the sequence counts (the fast search covers every
    sequence without listing them)."""
    return {
        "kappa": design.kappa,
        "guaranteed_cost": cert.guaranteed_cost,
        "sdp_cost": design.cost,
        "sequence": [i + 1 for i in design.sequence],
        "plants": [{"name": sp.name, "L": L.tolist(), "K": K.tolist()}
                   for sp, (L, K) in zip(net.plants, design.gains)],
        "sequences_solved": design.n_solved if solved is None else solved,
        "sequences_feasible": design.n_feasible if feasible is None else feasible,
        "certificate": {"verified": cert.verified, "min_margin": cert.min_margin,
                        "checks": cert.checks},
        "periodic_cost": cert.periodic_cost,
        "coordinator_cost": cert.coordinator_cost,
        "periodic_lqr_cost": design.lqr_cost,
        "unresolved_sequences": [[i + 1 for i in v.sequence] for v in design_search.unresolved(design)],
    }


def example_4(kappa: int = 4, solver: str | None = None) -> dict:
    """Theorem 4.2 on the academic example, beside the published cost, sequence and gains."""
    pub = values()["chapter4_academic_example"]
    net = chapter4_academic_example()
    design = design_search.theorem_4_2_search(net, kappa, solver=solver)
    cert = design_search.certify(net, design)
    out = design_report(net, design, cert)
    L_pub = [np.array(pub["L1"]), np.array(pub["L2"])]
    out["gain_relative_difference"] = [
        float(np.linalg.norm(np.array(p["L"]) - Lp) / np.linalg.norm(Lp)) for p, Lp in zip(out["plants"], L_pub)]
    out["published"] = {"kappa": pub["kappa"], "guaranteed_cost": pub["guaranteed_cost"],
                        "sequence": pub["optimal_sequence"], "L1": pub["L1"], "L2": pub["L2"]}
    return out


# --- Section 4.2: the experiment -------------------------------------------------------------


@dataclass(frozen=True)
class ExperimentWeights:
    """The recovered output weights of section 4.2 and how they were found."""

    pendulum: weights.WeightFit
    suspension: weights.WeightFit
    suspension_diagonal_only: weights.WeightFit
    scales: np.ndarray              # c_1, c_2 multiplying each plant's unit-scale weights
    scale_rows: tuple               # (kappa, sequence, published cost) used for the scales
    scale_residuals: np.ndarray
    network: network_mod.Network


def experiment_plants_unit():
    """Design matrices of section 4.2: eq. (3.30) from the identified set, and eq. (3.33)."""
    A1, B1 = ip02.linearised(ip02.parameter_set("identified"))
    A2, B2, H2 = suspension.matrices()
    return (A1, B1), (A2, B2, H2)


def experiment_weights(starts: int = 6, seed: int = 0, h: float | None = None) -> ExperimentWeights:
    """Recover the unpublished weights behind Table 4.1 (see :mod:`coop.weights`).

    1. Pendulum: diagonal state weights whose 2h-LQR gain is the published L1.
    2. Suspension: diagonal weights cannot reproduce L2 (kept, to show it); with an extra
       weight on the body acceleration ``zs'' = A[1] x + B[1] u`` they can, but not uniquely.
    3. The two scales from Table 4.1's costs at kappa = 2, 3, 4, 5, 7 (non-negative least
       squares). kappa = 6 is left out: its published sequence [1 2 2 1 2 2] repeats
       [1 2 2] and cannot cost less than it, yet the published 4.1164 is [1 2]'s value.

    ``h`` defaults to the published 0.01 s; with another ``h`` the weights are still fitted to
    the published gains and costs (which were computed for 0.01 s), so treat it as a what-if.
    """
    pub = values()["chapter4_experiment"]
    h = pub["h"] if h is None else h
    (A1, B1), (A2, B2, H2) = experiment_plants_unit()
    L1, L2 = pub["kappa_4_gains"]["L1"], pub["kappa_4_gains"]["L2"]
    row = (A2[1:2, :], B2[1:2, :])
    f1 = weights.recover(A1, B1, L1, 2 * h, starts=starts, seed=seed)
    f2 = weights.recover(A2, B2, L2, 2 * h, extra_row=row, starts=starts, seed=seed)
    f2d = weights.recover(A2, B2, L2, 2 * h, starts=starts, seed=seed)
    C1, D1 = f1.matrices()
    C2, D2 = f2.matrices(row)
    H1 = np.array(pub["H1"], dtype=float)
    unit = network_mod.network([network_mod.plant(A1, B1, C1, D1, H1, "pendulum"),
                                network_mod.plant(A2, B2, C2, D2, H2, "suspension")], h)
    table = pub["table_4_1"]
    rows = [(k, tuple(i - 1 for i in s), c) for k, s, c in
            zip(table["kappa"], table["optimal_sequence"], table["guaranteed_cost"]) if k != 6]
    M = np.array([[codesign.theorem_4_2(sp, unit.pattern(seq, i)).sdp_cost
                   for i, sp in enumerate(unit.plants)] for _, seq, _ in rows])
    c, res = weights.fit_scales(M, [cost for _, _, cost in rows])
    scaled = network_mod.network([
        network_mod.plant(A1, B1, np.sqrt(c[0]) * C1, np.sqrt(c[0]) * D1, H1, "pendulum"),
        network_mod.plant(A2, B2, np.sqrt(c[1]) * C2, np.sqrt(c[1]) * D2, H2, "suspension")], h)
    return ExperimentWeights(f1, f2, f2d, c, tuple(rows), res, scaled)


def table_4_1(net: network_mod.Network, kappas=(2, 3, 4, 5, 6, 7), solver: str | None = None,
              progress: bool = False) -> list[dict]:
    """Table 4.1 recomputed: the best Theorem 4.2 value and sequence for each kappa.

    Uses the fast, exact search (:mod:`coop.sequence_search`); ``tests/test_sequence_search.py``
    checks it against the exhaustive one."""
    table = values()["chapter4_experiment"]["table_4_1"]
    out = []
    for k in kappas:
        r = sequence_search.search(net, k, solver=solver, progress=progress)
        d = design_search.from_fast(r)
        row = {"kappa": k, "guaranteed_cost": r.cost, "sequence": [i + 1 for i in r.sequence],
               "sequences_solved": r.stats.sequences, "sequences_feasible": r.sequences_feasible,
               "sdps_solved": r.stats.sdps_solved, "certified": r.certified,
               "periodic_lqr_cost": r.lower_bound, "design": d}
        if k in table["kappa"]:
            j = table["kappa"].index(k)
            row["published"] = {"guaranteed_cost": table["guaranteed_cost"][j],
                                "sequence": table["optimal_sequence"][j]}
        out.append(row)
    return out


def experiment_spec(ew: ExperimentWeights) -> dict:
    """The network spec (``python -m coop design``) of the experiment with the recovered weights."""
    plants = []
    for sp in ew.network.plants:
        p = sp.plant
        plants.append({"name": p.name, "A": p.A.tolist(), "B": p.B.tolist(), "C": p.C.tolist(),
                       "D": p.D.tolist(), "H": p.H.tolist()})
    return {"h": ew.network.h, "plants": plants}
