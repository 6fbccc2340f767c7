"""What real hardware adds to a model, shared by the virtual labs (:mod:`coop.lab.virtual_ip02`,
:mod:`coop.lab.experiment`): Coulomb friction, smoothed so that the integrator stays accurate,
encoder quantisation with sensor noise, and actuator saturation. The integrator is the one RK4
step of
:func:`coop.switched.simulate.rk4_step`."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["coulomb", "quantise", "saturate"]

#: Velocity scale of the smoothed sign, ``tanh(v / v_s)`` [m/s or rad/s].
SMOOTHING = 1e-3


def coulomb(velocity: float, level: float, smoothing: float = SMOOTHING) -> float:
    """Coulomb friction ``level * sign(v)``, smoothed as ``level * tanh(v / smoothing)``.

    Examples
    --------
    >>> from coop.lab.hardware import coulomb
    >>> coulomb(1.0, 0.5), coulomb(-1.0, 0.5), coulomb(0.0, 0.5)
    (0.5, -0.5, 0.0)
    """
    return level * math.tanh(velocity / smoothing)


def quantise(values, count: float, noise_counts: float, rng):
    """An encoder reading: ``round(values / count + noise) * count`` with Gaussian noise of
    ``noise_counts`` counts (``count = 0``: an ideal sensor, the values themselves).
    Arrays and scalars alike; one normal draw per value, in order.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.lab.hardware import quantise
    >>> quantise(np.array([0.0012, -0.0049]), 0.001, 0.0, np.random.default_rng(0))  # 1 mm counts
    array([ 0.001, -0.005])
    """
    if count == 0:
        return np.array(values, copy=True) if np.ndim(values) else values
    if np.ndim(values) == 0:
        return round(values / count + noise_counts * rng.standard_normal()) * count
    noisy = np.asarray(values) / count + noise_counts * rng.standard_normal(np.shape(values))
    return np.round(noisy) * count


def saturate(values, limit: float | None):
    """An amplifier's output: ``values`` clipped to ``[-limit, limit]`` (``None``: no limit).

    Examples
    --------
    >>> from coop.lab.hardware import saturate
    >>> saturate([3.0, -3.0, 1.0], 2.0), saturate([3.0], None)
    (array([ 2., -2.,  1.]), array([3.]))
    """
    if limit is None:
        return np.array(values, dtype=float, copy=True)
    return np.clip(values, -limit, limit)
