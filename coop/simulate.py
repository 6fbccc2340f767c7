"""Closed-loop simulation of switched systems and their actual H2 cost (eq. 2.26)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import validation
from .switched import SwitchedSystem
from .switching import Rule


@dataclass(frozen=True)
class Trajectory:
    """One simulated response.

    Attributes
    ----------
    x : ndarray, (steps + 1, n)
        States ``x[0..steps]``.
    sigma : ndarray of int, (steps,)
        The active subsystem at each step (0-based).
    z : ndarray, (steps, p)
        Outputs ``z[n] = C_sigma[n] x[n]``.
    """

    x: np.ndarray
    sigma: np.ndarray
    z: np.ndarray

    @property
    def cost(self) -> float:
        """``sum_n z[n]' z[n]`` over the simulated horizon."""
        return float(np.sum(self.z ** 2))


def switched(system: SwitchedSystem, rule: Rule, x0, steps: int) -> Trajectory:
    """Simulate ``x[n+1] = A_sigma[n] x[n]``, ``z[n] = C_sigma[n] x[n]`` (eq. 2.24).

    Parameters
    ----------
    system : SwitchedSystem
    rule : callable
        ``rule(n, x) -> i`` (see :mod:`coop.switching`).
    x0 : array_like, (n,)
        Initial state.
    steps : int
        Number of steps; the cost sums ``z[0..steps-1]``.
    """
    x0 = validation.matrix("x0", x0, rows=system.n, cols=1)[:, 0]
    steps = validation.integer_at_least("steps", steps, 1)
    x = np.empty((steps + 1, system.n))
    z = np.empty((steps, system.C[0].shape[0]))
    sigma = np.empty(steps, dtype=int)
    x[0] = x0
    for k in range(steps):
        i = rule(k, x[k])
        sigma[k] = i
        z[k] = system.C[i] @ x[k]
        x[k + 1] = system.A[i] @ x[k]
    return Trajectory(x, sigma, z)


def h2_cost(system: SwitchedSystem, rule: Rule, steps: int, m: int = 0) -> float:
    """The actual H2 performance index of eq. (2.26) over ``steps`` steps.

    ``J2(sigma) = sum_r ||z_r||^2`` with ``z_r`` the response from
    ``x[0] = H_m e_r`` (eq. 2.24), for every column ``r`` of ``H_m``.
    """
    H = system.x0(m)
    return sum(switched(system, rule, H[:, r], steps).cost for r in range(H.shape[1]))
