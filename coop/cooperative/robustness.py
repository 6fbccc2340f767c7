"""How a design fares on plants drawn inside the polytopes (beyond the thesis).

The robust Theorem 4.2 (``coop.design(..., robust=True)``) certifies the *sampled* vertices and,
because its LMIs are affine in ``(A_h, B_h, X)`` for a common ``G, Y``, every plant in their
discrete-time convex hull. The polytope a user writes is of continuous-time ``(A, B)``, and the
matrix exponential is not affine, so a plant inside the continuous-time polytope is covered only
approximately. This module measures that: it draws plants uniformly inside each plant's
polytope (Dirichlet weights on its vertices), samples them with the network's ``h``, and
computes the exact Corollary 4.1 cost of given gains and sequence on each, or records that the
closed loop is unstable.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from coop import validation
from coop.cooperative import analysis
from coop.cooperative.model import Network, network
from coop.errors import Infeasible, InputError

__all__ = ["PolytopeCosts", "draw", "costs_over_polytope"]


def draw(net: Network, rng: np.random.Generator, samples: int) -> list[list]:
    """``samples`` draws of every plant's ``(A, B)``: uniform in its polytope (Dirichlet(1, ..., 1)
    weights on the vertices); a plant without vertices stays nominal.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.cooperative.robustness import draw
    >>> from coop.examples import two_integrators
    >>> draws = draw(two_integrators(), np.random.default_rng(0), 3)  # no vertices: nominal
    >>> len(draws), len(draws[0])
    (3, 2)
    """
    out = []
    for _ in range(samples):
        row = []
        for sp in net.plants:
            p = sp.plant
            if not p.vertices:
                row.append((p.A, p.B))
                continue
            w = rng.dirichlet(np.ones(len(p.vertices)))
            row.append(
                (
                    sum(wi * A for wi, (A, _) in zip(w, p.vertices)),
                    sum(wi * B for wi, (_, B) in zip(w, p.vertices)),
                )
            )
        out.append(row)
    return out


@dataclass(frozen=True)
class PolytopeCosts:
    """Exact costs of one design on plants drawn inside the polytopes.

    Attributes
    ----------
    costs : ndarray
        The Corollary 4.1 cost of each stable draw (unstable draws are *not* in it).
    unstable : int
        Draws on which the periodic closed loop is unstable.
    samples : int

    Examples
    --------
    >>> import numpy as np
    >>> from coop.cooperative.robustness import costs_over_polytope, draw
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> pc = costs_over_polytope(net, d.gains, d.sequence, draw(net, np.random.default_rng(0), 2))
    >>> pc.samples, pc.unstable
    (2, 0)
    """

    costs: np.ndarray
    unstable: int
    samples: int

    @property
    def unstable_fraction(self) -> float:
        return self.unstable / self.samples


def costs_over_polytope(
    net: Network,
    gains: Sequence,
    sequence: Sequence[int],
    draws: Sequence[Sequence],
    kind: str = "impulse",
) -> PolytopeCosts:
    """The exact cost (Corollary 4.1; ``kind`` is ``"impulse"`` or ``"average"``) of ``gains``
    under ``sequence`` for each draw of :func:`draw`.

    Examples
    --------
    Without vertices every draw is the nominal plant, so every cost is the guaranteed one:

    >>> import numpy as np
    >>> from coop.cooperative.robustness import costs_over_polytope, draw
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> pc = costs_over_polytope(net, d.gains, d.sequence, draw(net, np.random.default_rng(0), 2))
    >>> bool(np.allclose(pc.costs, d.guaranteed_cost))
    True
    """
    if not draws:
        raise InputError("draws", "at least one draw of the plants")
    costs, unstable = [], 0
    for row in draws:
        if len(row) != net.N:
            raise InputError("draws", f"one (A, B) per plant ({net.N})", str(len(row)))
        plants = [
            dataclasses.replace(
                sp.plant, A=validation.matrix("A", A), B=validation.matrix("B", B), vertices=()
            )
            for sp, (A, B) in zip(net.plants, row)
        ]
        try:
            res = analysis.corollary_4_1(network(plants, net.h), gains, sequence)
        except Infeasible:
            unstable += 1
            continue
        costs.append(res.total(kind))
    return PolytopeCosts(np.asarray(costs), unstable, len(draws))
