"""Table 2.1 and Theorem 2.2's cost, recomputed beside the published values (section 2.4.3)."""
from __future__ import annotations

from coop.examples import chapter2_example
from coop.reproduce.published import values
from coop.switched import study


def table_2_1(kappas=None, metzler_step: float | None = 0.1, steps: int | None = None,
              solver: str | None = None, progress: bool = False) -> dict:
    """Recompute Table 2.1 (and Theorem 2.2's 129.91) for the example of eqs. (2.43)-(2.44).

    Returns the dictionary printed by ``python -m coop reproduce table-2.1 --json``:
    ``{"rows": [{kappa, guaranteed_cost, periodic_cost, state_dependent_cost,
    sequence, published: {...}}], "metzler_cost": .., "metzler": {...}}``.
    """
    pub = values()["chapter2_example"]
    table = pub["table_2_1"]
    kappas = list(table["kappa"]) if kappas is None else list(kappas)
    system = chapter2_example(pub["h"])
    steps = steps if steps is not None else study.default_steps(system, table["simulation_horizon_s"])
    rows, met = study.run(system, kappas, metzler_step, steps, solver=solver, progress=progress)
    out_rows = []
    for row in rows:
        d = row.as_dict(system.N)
        if row.kappa in table["kappa"]:
            j = table["kappa"].index(row.kappa)
            d["published"] = {
                "guaranteed_cost": table["guaranteed_cost_cor_2_1"][j],
                "periodic_cost": table["periodic_switching_cost"][j],
                "state_dependent_cost": table["state_dependent_switching_cost"][j],
            }
            if row.kappa == 6:
                d["published"]["sequence"] = table["optimal_sequence_kappa_6"]
        else:
            d["published"] = {}
        out_rows.append(d)
    result = {"rows": out_rows, "steps": steps}
    if met is not None:
        result["metzler_cost"] = met.search.best.cost
        result["metzler"] = dict(met.as_dict(), published={
            "guaranteed_cost": pub["theorem_2_2"]["guaranteed_cost"], "Pi": pub["theorem_2_2"]["Pi"]})
    return result
