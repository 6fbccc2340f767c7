"""Closed-loop simulation of switched systems and their actual H2 cost (eq. 2.26)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coop import validation
from coop.errors import InputError, NumericalError
from coop.switched.rules import Rule
from coop.switched.system import SwitchedSystem

__all__ = [
    "MAX_STEPS",
    "Trajectory",
    "switched",
    "h2_cost",
    "impulse_runs",
    "SampledDataTrajectory",
    "rk4_step",
    "sampled_data",
]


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

    Examples
    --------
    >>> import numpy as np
    >>> from coop.switched.simulate import Trajectory
    >>> Trajectory(np.zeros((3, 1)), np.zeros(2, int), np.array([[1.0], [2.0]])).cost
    5.0
    """

    x: np.ndarray
    sigma: np.ndarray
    z: np.ndarray

    @property
    def cost(self) -> float:
        """``sum_n z[n]' z[n]`` over the simulated horizon."""
        return float(np.sum(self.z**2))


#: Longest simulation (steps) of a switched system: 10^6, 28 MB of trajectory for 3 states and
#: about 10 s; the costs of chapter 2 converge within a few hundred steps.
MAX_STEPS = 1_000_000


def _steps(steps) -> int:
    """``steps`` as an int in ``1..MAX_STEPS``, or :class:`InputError` naming it."""
    steps = validation.integer_at_least("steps", steps, 1)
    if steps > MAX_STEPS:
        raise InputError(
            "steps",
            f"at most {MAX_STEPS:,} simulation steps (each is a Python step, and the trajectory "
            "is kept)",
            f"{steps:,}",
        )
    return steps


def switched(system: SwitchedSystem, rule: Rule, x0, steps: int) -> Trajectory:
    """Simulate ``x[n+1] = A_sigma[n] x[n]``, ``z[n] = C_sigma[n] x[n]`` (eq. 2.24).

    Parameters
    ----------
    system : SwitchedSystem
    rule : callable
        ``rule(n, x) -> i`` (see :mod:`coop.switched.rules`).
    x0 : array_like, (n,)
        Initial state.
    steps : int
        Number of steps; the cost sums ``z[0..steps-1]``.

    Returns
    -------
    Trajectory

    Raises
    ------
    InputError
        If ``x0`` is not a finite vector of ``n`` entries, ``steps < 1`` or
        ``steps > MAX_STEPS``.

    Examples
    --------
    >>> from coop.examples import chapter2_example
    >>> from coop.switched import rules, simulate
    >>> tr = simulate.switched(chapter2_example(), rules.periodic((0, 1)), [1.0, 0.0, 0.0], 3)
    >>> tr.sigma.tolist(), tr.x.shape
    ([0, 1, 0], (4, 3))
    """
    x0 = validation.matrix("x0", x0, rows=system.n, cols=1)[:, 0]
    steps = _steps(steps)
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

    Parameters
    ----------
    system : SwitchedSystem
    rule : callable
        ``rule(n, x) -> i``.
    steps : int
        The horizon (the sum is truncated there).
    m : int
        ``sigma[-1]``, which picks ``H_m`` (0-based).

    Returns
    -------
    float

    Examples
    --------
    A periodic rule's simulated cost is its exact cost, Corollary 2.1's infimum (eq. 2.42 with
    equality), once the horizon is long:

    >>> from coop.examples import chapter2_example
    >>> from coop.switched import rules, simulate, time_varying
    >>> system = chapter2_example()
    >>> exact = time_varying.corollary_2_1(system, (0, 1)).exact_cost
    >>> abs(simulate.h2_cost(system, rules.periodic((0, 1)), 200) / exact - 1) < 1e-9
    True
    """
    return sum(run.cost for run in impulse_runs(system, rule, steps, m))


def impulse_runs(system: SwitchedSystem, rule: Rule, steps: int, m: int = 0):
    """The runs that :func:`h2_cost` sums, one at a time: a :class:`Trajectory` from
    ``x[0] = H_m e_r`` for every column ``r`` of ``H_m`` (eq. 2.24), over ``steps`` steps.

    Examples
    --------
    >>> from coop.examples import chapter2_example
    >>> from coop.switched import rules, simulate
    >>> runs = list(simulate.impulse_runs(chapter2_example(), rules.periodic((0, 1)), 5))
    >>> len(runs), runs[0].x.shape  # H_1 has one column; the state has three entries
    (1, (6, 3))
    """
    H = system.x0(m)
    for r in range(H.shape[1]):
        yield switched(system, rule, H[:, r], steps)


@dataclass(frozen=True)
class SampledDataTrajectory:
    """A sampled-data run: continuous plants, inputs held between sampling instants.

    Attributes
    ----------
    t : ndarray, (steps + 1,)
        Sampling instants ``n h``.
    x : tuple of ndarray
        Each plant's continuous state at the sampling instants, ``(steps + 1, n_i)``.
    u : tuple of ndarray
        Each plant's input applied on ``[t_n, t_n+1)``, ``(steps, m_i)``.
    sigma : ndarray of int, (steps,)
        The plant served at each step (0-based).

    Examples
    --------
    >>> from coop.switched.simulate import sampled_data
    >>> run = sampled_data([lambda t, x, u: u], [[1.0]], lambda n, t, xs: (0, [-xs[0]]), 0.1, 2)
    >>> run.t.tolist(), run.sigma.tolist()
    ([0.0, 0.1, 0.2], [0, 0])
    """

    t: np.ndarray
    x: tuple
    u: tuple
    sigma: np.ndarray


def rk4_step(f, t, x, dt):
    """One classical Runge-Kutta step of ``x' = f(t, x)`` (numpy arrays).

    Examples
    --------
    >>> import numpy as np
    >>> from coop.switched.simulate import rk4_step
    >>> x = rk4_step(lambda t, x: -x, 0.0, np.array([1.0]), 0.1)
    >>> bool(abs(x[0] - np.exp(-0.1)) < 1e-6)  # fourth order: error ~ dt^5 / 120
    True
    """
    k1 = f(t, x)
    k2 = f(t + dt / 2, x + dt / 2 * k1)
    k3 = f(t + dt / 2, x + dt / 2 * k2)
    k4 = f(t + dt, x + dt * k3)
    return x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def sampled_data(
    derivatives, x0, decide, h: float, steps: int, substeps: int = 10
) -> SampledDataTrajectory:
    """Simulate continuous plants under a zero-order hold (eq. 4.2).

    Parameters
    ----------
    derivatives : sequence of callables
        ``f_i(t, x_i, u_i) -> dx_i/dt`` for each plant (nonlinear models welcome).
    x0 : sequence of array_like
        Initial continuous states.
    decide : callable
        ``decide(n, t, states) -> (sigma, inputs)`` at each sampling instant,
        from the true states (a controller applies its own sensor model).
    h : float
        Sampling period.
    steps : int
        Number of sampling periods.
    substeps : int
        RK4 steps per sampling period.

    Returns
    -------
    SampledDataTrajectory

    Raises
    ------
    NumericalError
        When a plant's state stops being finite (an unstable closed loop overflowed), naming
        the plant and the time, before ``decide`` is handed it.

    Examples
    --------
    An integrator ``x' = u`` with ``u = -x`` held over ``h = 0.1``: ``x`` shrinks by ``0.9`` a
    period, exactly as its sampled model says.

    >>> from coop.switched.simulate import sampled_data
    >>> run = sampled_data([lambda t, x, u: u], [[1.0]],
    ...                    lambda n, t, xs: (0, [-xs[0]]), 0.1, 3)
    >>> [round(float(x), 6) for x in run.x[0][:, 0]]
    [1.0, 0.9, 0.81, 0.729]
    """
    h = validation.positive("h", h)
    steps = _steps(steps)
    substeps = validation.integer_at_least("substeps", substeps, 1)
    states = [np.array(x, dtype=float) for x in x0]
    xs = [np.empty((steps + 1, s.size)) for s in states]
    us, sigma = [], np.empty(steps, dtype=int)
    dt = h / substeps
    for n in range(steps):
        t = n * h
        for i, s in enumerate(states):
            xs[i][n] = s
        sig, inputs = decide(n, t, [s.copy() for s in states])
        sigma[n] = sig
        us.append([np.atleast_1d(np.asarray(u, dtype=float)) for u in inputs])
        for i, f in enumerate(derivatives):
            u = us[-1][i]
            for k in range(substeps):
                states[i] = rk4_step(lambda tt, xx: f(tt, xx, u), t + k * dt, states[i], dt)
            if not np.all(np.isfinite(states[i])):  # before a controller is handed NaN
                raise NumericalError(
                    "simulation",
                    f"plant {i + 1}'s state diverged (not finite) by t = {t + h:.6g} s: the "
                    "closed loop is unstable on this plant",
                )
    for i, s in enumerate(states):
        xs[i][steps] = s
    u_arrays = tuple(np.array([step[i] for step in us]) for i in range(len(states)))
    return SampledDataTrajectory(np.arange(steps + 1) * h, tuple(xs), u_arrays, sigma)
