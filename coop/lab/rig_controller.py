"""The networked law of eq. (4.3) on measured positions: the library's own implementation of what
``coop export`` writes as C and Python (beyond the thesis).

Once per period ``h``, with ``n`` counted from :meth:`RigController.reset` (``n = 0`` at the
first tick, phase ``k(n) = n mod kappa``):

1. each plant's state is estimated from its measurement (:mod:`coop.lab.estimator`);
2. ``eta_i = [x_hat_i; u_i[n-1]]`` (the input plant ``i`` holds; zero before the first update);
3. the rule picks the plant to serve, ``sigma[n] = rule(n, eta)`` (the periodic rule (4.4) or
   the coordinator (4.21), from :mod:`coop.switched.rules`);
4. the served plant's input becomes ``sat(L_j x_hat_j + K_j u_j[n-1])``, clipped to its limits;
   the others hold theirs (eq. 4.3). The held input is the clipped one.

The exported code computes the same law from tables (the coordinator's ``S_i[k]``, ``R_i[k]``);
this one from the rule objects, so the two are independent implementations of one law, and the
software-in-the-loop test holds them to each other.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from coop.errors import InputError
from coop.lab.estimator import FilteredDerivative, Measurement
from coop.lab.hardware import saturate

__all__ = ["RigPlant", "RigController"]


@dataclass(frozen=True)
class RigPlant:
    """What a rig adds to a plant of the design: what it measures and its actuator limits.

    Attributes
    ----------
    measurement : Measurement
        The map from measured positions to the state (:mod:`coop.lab.estimator`).
    u_max : tuple of (float or None), or None
        Per input, the symmetric limit ``|u| <= u_max`` (``None``: unlimited).

    Examples
    --------
    >>> import numpy as np
    >>> from coop.lab.estimator import Measurement
    >>> from coop.lab.rig_controller import RigPlant
    >>> m = Measurement(np.array([[1.0], [0.0]]), np.array([[0.0], [1.0]]))
    >>> RigPlant(m, (10.0,)).limit, RigPlant(m).limit
    (array([10.]), None)
    """

    measurement: Measurement
    u_max: tuple | None = None

    @property
    def limit(self):
        """The limit as :func:`coop.lab.hardware.saturate` takes it (``None``: no limit)."""
        if self.u_max is None or all(v is None for v in self.u_max):
            return None
        return np.array([np.inf if v is None else v for v in self.u_max])


class RigController:
    """The law of the module docstring for N plants.

    Parameters
    ----------
    gains : sequence of (L, K)
        Per plant, ``u_i = L_i x_i + K_i u_i[n-1]`` when served.
    rule : callable
        ``rule(n, eta) -> j`` (0-based) on the stacked ``eta = [x_1; u_1; ...; x_N; u_N]``.
    estimators : sequence of FilteredDerivative
        One per plant.
    limits : sequence of (float or None)
        Per plant, the symmetric limit of every input (``None``: unlimited).

    Examples
    --------
    The law a rig runs (what the exported C and Python controllers are tested against):

    >>> from pathlib import Path
    >>> import coop
    >>> from coop import spec
    >>> from coop.export import controller
    >>> specs = Path(coop.__file__).resolve().parents[1] / "data" / "specs"
    >>> data = spec.load(specs / "chapter4_experiment.yaml")
    >>> net = spec.network_spec(data)
    >>> d = coop.design(net, 4)
    >>> law = controller.from_design(net, spec.rig(data, net), d.sequence, d.gains).library_law()
    >>> law.reset()
    >>> u = law.step([0.0, -0.17, 0.0, 0.0, 0.0])  # cart, angle; road, chassis, wheel
    >>> u.shape, law.sigma, bool(abs(u[0]) <= 10.0)  # both inputs; plant 1 served, within 10 V
    ((2,), 0, True)
    """

    def __init__(
        self, gains: Sequence, rule, estimators: Sequence[FilteredDerivative], limits: Sequence
    ):
        self.gains = [
            (
                np.atleast_2d(np.asarray(L, float)),
                None if K is None else np.atleast_2d(np.asarray(K, float)),
            )
            for L, K in gains
        ]
        if not (len(self.gains) == len(estimators) == len(limits)):
            raise InputError(
                "RigController",
                "one gain, estimator and limit per plant",
                f"{len(self.gains)}, {len(estimators)}, {len(limits)}",
            )
        self.rule, self.estimators, self.limits = rule, list(estimators), list(limits)
        self.sizes_y = [e.measurement.p for e in self.estimators]
        self.reset()

    def reset(self) -> None:
        """``coop_init``: tick 0 next, every input zero, the estimators' history cleared."""
        self.n = 0
        self.u = [np.zeros(L.shape[0]) for L, _ in self.gains]
        for e in self.estimators:
            e.reset()
        self.sigma = -1
        self.x_hat = None

    def step(self, y) -> np.ndarray:
        """``coop_step``: one period. ``y`` is every plant's measurement, concatenated in plant
        order; returns every plant's input (held or new), concatenated."""
        y = np.asarray(y, dtype=float)
        if y.shape != (sum(self.sizes_y),):
            raise InputError("y", f"{sum(self.sizes_y)} measurements", f"shape {y.shape}")
        parts = np.split(y, np.cumsum(self.sizes_y)[:-1])
        x_hat = [e.step(p) for e, p in zip(self.estimators, parts)]
        eta = np.concatenate([np.concatenate([x, u]) for x, u in zip(x_hat, self.u)])
        j = int(self.rule(self.n, eta))
        L, K = self.gains[j]
        new = L @ x_hat[j] if K is None else L @ x_hat[j] + K @ self.u[j]
        self.u[j] = saturate(new, self.limits[j])
        self.sigma, self.x_hat = j, x_hat
        self.n += 1
        return np.concatenate(self.u)
