"""The measured cost of a closed-loop run, and the bound the design guarantees for its start
(beyond the thesis: how a lab compares a run with the design).

A run is logged at the sampling instants ``t_n = n h``: each plant's state ``x_i[n]`` (as the
controller estimated it, or as measured) and the input ``u_i[n]`` it received on
``[t_n, t_n + h)``. Its **measured cost** is the sum over the log of ``z'z`` at the sampling
instants, with the cost-preserving output of eq. (4.12),

    J_meas = sum_n sum_i || C_h,i x_i[n] + D_h,i u_i[n] ||^2,

which for the linear plant under a zero-order hold equals ``int z'z dt`` exactly, so it is on
the same terms as the H2 cost the design guarantees. For a continuous plant the plain Riemann
sum ``h sum_n ||C_i x_i(t_n) + D_i u_i[n]||^2`` of the continuous output is given too.

For a run without disturbances, rules (4.4) and (4.21) guarantee ``J <= V(eta[0], 0) =
sum_i eta_i[0]' P_i[0] eta_i[0]`` with ``eta_i[0] = [x_i[0]; 0]`` for **any** start (the
Lyapunov argument of Theorem 4.1: ``V(eta[n+1], n+1) + z[n]'z[n] <= V(eta[n], n)`` at every
step), with ``P_i`` of Corollary 4.1: :func:`bound_from_start`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from coop import validation
from coop.cooperative.analysis import NetworkAnalysis
from coop.cooperative.model import Network
from coop.errors import InputError, NumericalError

__all__ = ["MeasuredCost", "measured_cost", "bound_from_start"]


@dataclass(frozen=True)
class MeasuredCost:
    """A run's cost, per plant and in total.

    Attributes
    ----------
    plant_costs : tuple of float
        ``sum_n ||C_h x_i[n] + D_h u_i[n]||^2`` per plant (eq. 4.12's weights).
    riemann_costs : tuple of float or None
        ``h sum_n ||C x_i + D u_i||^2`` with the continuous weights (``None`` for a discrete
        plant).
    steps : int

    Examples
    --------
    >>> import numpy as np
    >>> from coop.cooperative.measured_cost import measured_cost
    >>> from coop.examples import two_integrators
    >>> x = [np.ones((3, 1)), np.zeros((3, 1))]
    >>> u = [np.zeros((3, 1)), np.zeros((3, 1))]
    >>> c = measured_cost(two_integrators(), x, u)
    >>> c.steps, round(c.plant_costs[0], 9)  # x = 1 for 3 steps of 0.1 s
    (3, 0.3)
    """

    plant_costs: tuple
    riemann_costs: tuple
    steps: int

    @property
    def total(self) -> float:
        """The measured cost of the network."""
        return float(sum(self.plant_costs))

    def to_dict(self) -> dict:
        """The ``measured_cost``, ``plant_costs``, ``riemann_costs`` and ``steps`` of the JSON."""
        return {
            "measured_cost": self.total,
            "plant_costs": list(self.plant_costs),
            "riemann_costs": list(self.riemann_costs),
            "steps": self.steps,
        }


def measured_cost(net: Network, x: Sequence, u: Sequence) -> MeasuredCost:
    """The measured cost of the module docstring from per-plant arrays ``x[i]`` of shape
    ``(steps, n_i)`` and ``u[i]`` of shape ``(steps, m_i)``.

    Examples
    --------
    For the integrator (plant 1, ``z = [x; u]``), a state held at ``x = 1`` with ``u = 0`` for 3
    steps of 0.1 s costs ``3 x 0.1 = 0.3``:

    >>> import numpy as np
    >>> from coop.cooperative.measured_cost import measured_cost
    >>> from coop.examples import two_integrators
    >>> c = measured_cost(two_integrators(), [np.ones((3, 1))] * 2, [np.zeros((3, 1))] * 2)
    >>> round(c.plant_costs[0], 9)
    0.3
    """
    if len(x) != net.N or len(u) != net.N:
        raise InputError("log", f"states and inputs of {net.N} plants", f"{len(x)} and {len(u)}")
    costs, riemann, steps = [], [], None
    for i, sp in enumerate(net.plants):
        xi = validation.matrix(f"log: x of {sp.name}", x[i], cols=sp.n)
        ui = validation.matrix(f"log: u of {sp.name}", u[i], rows=xi.shape[0], cols=sp.m)
        steps = xi.shape[0] if steps is None else steps
        if xi.shape[0] != steps:
            raise InputError(
                f"log: x of {sp.name}", f"{steps} rows (the other plants')", f"{xi.shape[0]}"
            )
        with np.errstate(over="ignore", invalid="ignore"):
            z = xi @ sp.model.C.T + ui @ sp.model.D.T
            costs.append(float(np.sum(z * z)))
            zc = xi @ sp.plant.C.T + ui @ sp.plant.D.T
            riemann.append(None if sp.plant.discrete else float(net.h * np.sum(zc * zc)))
        if not np.isfinite(costs[-1]):  # finite entries, but a sum no double holds
            raise NumericalError(
                f"log: the measured cost of {sp.name}",
                f"overflows (|x| up to {np.abs(xi).max():.3g}, |u| up to {np.abs(ui).max():.3g}):"
                " check the log's units and that the run did not diverge",
            )
    return MeasuredCost(tuple(costs), tuple(riemann), int(steps))


def bound_from_start(analysis: NetworkAnalysis, x0: Sequence) -> float:
    """``sum_i [x_i0; 0]' P_i[0] [x_i0; 0]``: what the periodic rule and the coordinator
    guarantee for a run without disturbances that starts at ``x_i[0] = x0[i]`` at phase 0.

    Examples
    --------
    >>> from coop.cooperative.measured_cost import bound_from_start
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> a = d.certificate.analysis
    >>> bound_from_start(a, [[1.0], [0.0]]) > 0
    True
    """
    total = 0.0
    for i, P in enumerate(analysis.P):
        d = P[0].shape[0]
        xi = np.asarray(x0[i], dtype=float).ravel()
        if xi.size > d:
            raise InputError(f"x0[{i}]", f"at most {d} states", f"{xi.size}")
        eta = np.concatenate([xi, np.zeros(d - xi.size)])
        with np.errstate(over="ignore", invalid="ignore"):
            total += float(eta @ P[0] @ eta)
    if not np.isfinite(total):
        raise NumericalError(
            "the bound from the log's start", "overflows: check the log's units (its first state)"
        )
    return total
