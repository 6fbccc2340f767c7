"""Table 2.1 and Theorem 2.2's cost, recomputed beside the published values (section 2.4.3)."""

from __future__ import annotations

from dataclasses import dataclass

from coop.examples import chapter2_example
from coop.reproduce.published import values
from coop.switched import study

__all__ = ["Table21", "table_2_1"]


@dataclass(frozen=True)
class Table21:
    """Table 2.1 recomputed: one :class:`coop.switched.study.KappaRow` per kappa (0-based
    sequences), the published row of each printed kappa, and Theorem 2.2 on the Metzler grid.

    ``to_dict()`` is the ``python -m coop reproduce table-2.1 --json`` object:
    ``{"rows": [{kappa, guaranteed_cost, periodic_cost, state_dependent_cost, sequence (1-based),
    ..., published: {...}}], "steps": .., "metzler_cost": .., "metzler": {...}}``.

    Examples
    --------
    See :func:`table_2_1`.
    """

    rows: tuple  # study.KappaRow
    published: tuple  # per row: {guaranteed_cost, periodic_cost, state_dependent_cost
    # [, sequence]} or {} for a kappa the thesis does not print
    steps: int
    N: int
    metzler: study.MetzlerRow | None
    metzler_published: dict

    def to_dict(self) -> dict:
        out = {
            "rows": [
                dict(row.to_dict(), published=dict(pub))
                for row, pub in zip(self.rows, self.published)
            ],
            "steps": self.steps,
        }
        if self.metzler is not None:
            out["metzler_cost"] = self.metzler.search.best.cost
            out["metzler"] = dict(self.metzler.to_dict(), published=dict(self.metzler_published))
        return out


def table_2_1(
    kappas=None,
    metzler_step: float | None = 0.1,
    steps: int | None = None,
    solver: str | None = None,
    progress: bool = False,
) -> Table21:
    """Recompute Table 2.1 (and Theorem 2.2's 129.91) for the example of eqs. (2.43)-(2.44).

    Examples
    --------
    Table 2.1's first row, kappa = 2 (printed: (2 1) and 129.9):

    >>> from coop.reproduce.chapter2 import table_2_1
    >>> t = table_2_1(kappas=[2], metzler_step=None)
    >>> row = t.rows[0]
    >>> row.search.best.sequence, round(row.guaranteed_cost, 1)
    ((1, 0), 129.9)
    """
    pub = values()["chapter2_example"]
    table = pub["table_2_1"]
    kappas = list(table["kappa"]) if kappas is None else list(kappas)
    system = chapter2_example(pub["h"])
    steps = (
        steps if steps is not None else study.default_steps(system, table["simulation_horizon_s"])
    )
    rows, met = study.run(system, kappas, metzler_step, steps, solver=solver, progress=progress)
    published = []
    for row in rows:
        p = {}
        if row.kappa in table["kappa"]:
            j = table["kappa"].index(row.kappa)
            p = {
                "guaranteed_cost": table["guaranteed_cost_cor_2_1"][j],
                "periodic_cost": table["periodic_switching_cost"][j],
                "state_dependent_cost": table["state_dependent_switching_cost"][j],
            }
            if row.kappa == 6:
                p["sequence"] = table["optimal_sequence_kappa_6"]
        published.append(p)
    return Table21(
        tuple(rows),
        tuple(published),
        steps,
        system.N,
        met,
        {"guaranteed_cost": pub["theorem_2_2"]["guaranteed_cost"], "Pi": pub["theorem_2_2"]["Pi"]},
    )
