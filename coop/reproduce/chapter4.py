"""Chapter 4 artefacts: the academic example of section 4.1.3 (eq. 4.35), Theorem 4.2 at kappa = 4."""
from __future__ import annotations

import numpy as np

from .. import design_search
from ..plants.examples import chapter4_academic_example
from .published import values


def design_report(net, design: design_search.NetworkDesign, cert: design_search.Certification) -> dict:
    """The ``python -m coop design --json`` object for a certified design."""
    return {
        "kappa": design.kappa,
        "guaranteed_cost": cert.guaranteed_cost,
        "sdp_cost": design.cost,
        "sequence": [i + 1 for i in design.sequence],
        "plants": [{"name": sp.name, "L": L.tolist(), "K": K.tolist()}
                   for sp, (L, K) in zip(net.plants, design.gains)],
        "sequences_solved": design.n_solved,
        "sequences_feasible": design.n_feasible,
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
