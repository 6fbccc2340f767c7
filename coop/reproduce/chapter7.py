"""Chapter 7 (beyond the thesis): the networks, polytopes and published comparison it uses.

* :func:`experiment_network`: section 4.2's network from ``data/specs/chapter4_experiment.yaml``;
* :func:`robust_experiment_spec`: the same spec with the IP02's polytope, one vertex per
  parameter set of chapter 3 (identified, Quanser's Table 3.4 column, Quanser's own sheet),
  written to ``data/specs/chapter7_robust_experiment.yaml`` by ``data/write_robust_spec.py``;
* :func:`demirel_table`: the periodic-scheduling study of Demirel et al. recomputed beside its
  printed table (``data/demirel2020.json``), with this library's formulation on the same plants.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import lru_cache

from coop import spec
from coop.cooperative import prediction
from coop.cooperative.model import Network, network
from coop.cooperative.search import design
from coop.plants import ip02
from coop.reproduce.published import Printed, data_dir
from coop.sequences import zero_based

__all__ = [
    "ROBUST_SETS",
    "experiment_network",
    "robust_experiment_spec",
    "robust_experiment_network",
    "DemirelRow",
    "demirel_published",
    "demirel_plants",
    "demirel_table",
    "meeting_point",
    "loss_curves",
    "polytope_study",
    "PolytopeStudy",
]

#: The IP02 parameter sets whose linearisations (eq. 3.30) are the polytope's vertices.
ROBUST_SETS = ("identified", "quanser", "quanser-sheet")


def experiment_network() -> Network:
    """Section 4.2's network (IP02 + active suspension, h = 0.01 s, recovered weights).

    Examples
    --------
    >>> from coop.reproduce.chapter7 import experiment_network
    >>> experiment_network().N
    2
    """
    return spec.network_spec(spec.load(data_dir() / "specs" / "chapter4_experiment.yaml"))


def robust_experiment_spec(sets=ROBUST_SETS) -> dict:
    """The experiment's spec with ``vertices`` on the pendulum: eq. (3.30) for each set.

    Examples
    --------
    >>> from coop.reproduce.chapter7 import robust_experiment_spec
    >>> sorted(robust_experiment_spec())
    ['h', 'plants']
    """
    data = spec.load(data_dir() / "specs" / "chapter4_experiment.yaml")
    vertices = []
    for name in sets:
        A, B = ip02.linearised(ip02.parameter_set(name))
        vertices.append({"A": A.tolist(), "B": B.tolist()})
    data["plants"][0]["vertices"] = vertices
    return data


def robust_experiment_network() -> Network:
    """The shipped ``data/specs/chapter7_robust_experiment.yaml`` as a network.

    Examples
    --------
    >>> from coop.reproduce.chapter7 import robust_experiment_network
    >>> [sp.n_vertices for sp in robust_experiment_network().plants]  # three IP02 parameter sets
    [3, 1]
    """
    return spec.network_spec(spec.load(data_dir() / "specs" / "chapter7_robust_experiment.yaml"))


@lru_cache(maxsize=None)
def demirel_published() -> dict:
    """The published periodic-scheduling study's numbers, as transcribed in
    ``data/demirel2020.json``."""
    return json.loads((data_dir() / "demirel2020.json").read_text())


def demirel_plants() -> list:
    """The study's three plants, drawn by :func:`coop.cooperative.prediction.random_plants`.

    Examples
    --------
    >>> from coop.reproduce.chapter7 import demirel_plants
    >>> len(demirel_plants())
    3
    """
    g = demirel_published()["generator"]
    return prediction.random_plants(g["n"], g["m"], g["p"], g["N"], g["seed"])


@dataclass(frozen=True)
class DemirelRow:
    """One period of the comparison (sequences 0-based).

    Attributes
    ----------
    printed_sequence, printed_loss
        As the study prints them.
    recomputed_loss : float
        Our evaluation of the printed sequence in the study's formulation.
    search_sequence, search_loss
        The exhaustive optimum of the study's formulation by our search (``None`` above
        ``max_search_period``).
    perfect_loss : float or None
        The study's formulation with perfect state measurement, on ``search_sequence``.
    held_sequence, held_cost
        This library's formulation on the same plants with perfect measurement (held inputs,
        Theorem 4.2 gains co-designed with the sequence, average cost); ``None`` above
        ``max_search_period``.

    Examples
    --------
    See :func:`demirel_table`.
    """

    period: int
    printed_sequence: tuple
    printed_loss: Printed
    recomputed_loss: float
    search_sequence: tuple | None
    search_loss: float | None
    perfect_loss: float | None
    held_sequence: tuple | None
    held_cost: float | None


def demirel_table(max_search_period: int = 7, progress: bool = False) -> list[DemirelRow]:
    """Every printed row of the study, recomputed, with both formulations beside it.

    Examples
    --------
    The published period-3 loss, recomputed:

    >>> from coop.reproduce.chapter7 import demirel_table
    >>> row = demirel_table(3)[0]
    >>> row.printed_loss.text, round(row.recomputed_loss, 4)
    ('576.2013', 576.2013)
    """
    plants = demirel_plants()
    perfect = [prediction.perfect_measurement(p) for p in plants]
    net = network(prediction.to_plants(perfect), 1.0)
    rows = []
    table = demirel_published()["table"]
    if progress:
        from tqdm.auto import tqdm

        table = tqdm(table, desc="periods", leave=False)
    for item in table:
        kappa = int(item["period"])
        seq = zero_based(item["sequence"])
        search = perfect_loss = held = None
        if kappa <= max_search_period:
            search = prediction.best_schedule(plants, kappa)
            perfect_loss = prediction.schedule_cost(perfect, search[0])
            held = design(net, kappa, cost="average")
        rows.append(
            DemirelRow(
                kappa,
                seq,
                Printed(item["total_loss"]),
                prediction.schedule_cost(plants, seq),
                None if search is None else search[0],
                None if search is None else search[1],
                perfect_loss,
                None if held is None else held.sequence,
                None if held is None else held.guaranteed_cost,
            )
        )
    return rows


def meeting_point() -> tuple[float, float]:
    """Every plant updated at every step with perfect measurement: the study's ``Tr(S W)`` and
    this library's ``unconstrained`` average cost of the same plants, which must be equal.

    Examples
    --------
    >>> from coop.reproduce.chapter7 import meeting_point
    >>> a, b = meeting_point()
    >>> abs(a - b) < 1e-9 * a
    True
    """
    from coop.cooperative import periodic_lqr

    plants = [prediction.perfect_measurement(p) for p in demirel_plants()]
    net = network(prediction.to_plants(plants), 1.0)
    ours = 0.0
    for sp in net.plants:
        lqr = periodic_lqr.solve(sp, (True,))
        ours += periodic_lqr.cost_of(sp, lqr, "average")
    return prediction.schedule_cost(plants, None), ours


def loss_curves(
    comparison, ps, trials: int, *, seed: int = 0, executor=None, progress: bool = False
):
    """Every scheduler's cost against the loss probability: one
    :func:`coop.loss_study` per ``p`` (the stability limits computed once).
    Returns a pandas DataFrame with one row per ``(p, scheduler)``.

    Examples
    --------
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> from coop.reproduce.chapter7 import loss_curves
    >>> curves = loss_curves(coop.compare(two_integrators(), 2), [0.1], 50)
    >>> sorted(set(curves["scheduler"]))[:3]
    ['coordinator', 'periodic', 'periodic-lqr']
    """
    import pandas as pd

    from coop.cooperative import packet_loss

    net = comparison.network
    limits = {
        r.name: packet_loss.ms_stability_limit(net, r.laws)
        for r in comparison.rows
        if r.laws is not None and r.cost is not None
    }
    grid = list(ps)
    if progress:
        from tqdm.auto import tqdm

        grid = tqdm(grid, desc="loss probabilities", leave=False)
    rows = []
    for p in grid:
        study = packet_loss.loss_study(
            comparison, p, trials, seed=seed, executor=executor, limits=limits
        )
        for r in study.rows:
            mc = r.monte_carlo
            if mc is None:  # an infeasible scheduler: no cost to plot
                continue
            rows.append(
                {
                    "p": float(p),
                    "scheduler": r.name,
                    "expected_cost": r.expected_cost,
                    "mean_cost": mc.mean_cost,
                    "ci_low": mc.ci95[0],
                    "ci_high": mc.ci95[1],
                    "unstable_fraction": mc.unstable_fraction,
                    "variance_finite": r.variance_finite,
                    "ms_stability_limit": r.ms_stability_limit,
                    "steps": study.steps,
                }
            )
    return pd.DataFrame(rows)


@dataclass(frozen=True)
class PolytopeStudy:
    """Nominal and robust designs on plants drawn inside the polytope
    (:mod:`coop.cooperative.robustness`).

    Examples
    --------
    See :func:`polytope_study`.
    """

    nominal: object  # coop.Design on the nominal plants
    robust: object  # coop.Design with robust=True
    nominal_costs: object  # robustness.PolytopeCosts of the nominal design
    robust_costs: object
    nominal_at_nominal: float  # exact cost of each design at the nominal plants
    robust_at_nominal: float

    @property
    def price_of_robustness(self) -> float:
        """Relative extra cost of the robust design at the nominal plants."""
        return self.robust_at_nominal / self.nominal_at_nominal - 1


def polytope_study(net: Network, kappa: int, samples: int = 200, seed: int = 0) -> PolytopeStudy:
    """Design nominally and robustly on ``net`` (plants with vertices), then evaluate both on the
    same ``samples`` plants drawn uniformly inside the continuous-time polytopes.

    Examples
    --------
    >>> from coop.reproduce.chapter7 import polytope_study, robust_experiment_network
    >>> study = polytope_study(robust_experiment_network(), 2, samples=5)
    >>> study.price_of_robustness >= 0  # the robust design costs more at the nominal plants
    True
    """
    import numpy as np

    from coop.cooperative import analysis, robustness

    nominal = design(net, kappa)
    robust = design(net, kappa, robust=True)
    draws = robustness.draw(net, np.random.default_rng(seed), samples)
    nc = robustness.costs_over_polytope(net, nominal.gains, nominal.sequence, draws)
    rc = robustness.costs_over_polytope(net, robust.gains, robust.sequence, draws)
    return PolytopeStudy(
        nominal,
        robust,
        nc,
        rc,
        nominal.guaranteed_cost,  # Cor. 4.1 at the nominal plants already
        analysis.corollary_4_1(net, robust.gains, robust.sequence).cost,
    )
