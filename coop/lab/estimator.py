"""From measured positions to the state a state feedback needs: the rig's measurement map and the
filtered-derivative velocity estimator that the exported controllers implement (beyond the thesis,
which does not say how its experiment obtained the velocities).

A plant's rig measures ``p`` signals ``y`` (encoder positions). Its state estimate is

    x_hat[n] = M_p y[n] + M_v v[n],
    v[n]     = a v[n-1] + (1 - a) (y[n] - y[n-1]) / h,    a = exp(-2 pi f_c h),

with ``v[0] = 0`` and ``y[-1] = y[0]``: the backward difference of each measured position through
a first-order low-pass with corner ``f_c`` (a = 0: the plain backward difference). This is the
discrete form of the filtered derivative ``2 pi f_c s / (s + 2 pi f_c)`` used for the IP02's
velocities in Quanser's courseware. A rig that measures the whole state is ``M_p = I``,
``M_v = 0`` (:meth:`Measurement.full_state`).

The IP02 measures ``y = [x_c, theta]`` (``x = [x_c, theta, x_c', theta']``); the active
suspension the absolute plate positions ``y = [z_r, z_s, z_us]``, from which
``x = [z_s - z_us, z_s', z_us - z_r, z_us']``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from coop import validation
from coop.errors import InputError

__all__ = ["Measurement", "FilteredDerivative", "pole"]


@dataclass(frozen=True)
class Measurement:
    """What a rig measures of one plant: ``x_hat = position @ y + velocity @ v`` (``n x p`` each).

    Attributes
    ----------
    position, velocity : ndarray, (n, p)
        ``M_p`` and ``M_v`` of the module's equation.
    signals : tuple of str
        The names of the ``p`` measured signals, in order (for logs and generated code).

    Examples
    --------
    A cart whose position is measured: ``x_hat = [y; v]``:

    >>> import numpy as np
    >>> from coop.lab.estimator import Measurement
    >>> m = Measurement(np.array([[1.0], [0.0]]), np.array([[0.0], [1.0]]), ("cart_position_m",))
    >>> m.n, m.p
    (2, 1)
    """

    position: np.ndarray
    velocity: np.ndarray
    signals: tuple = ()

    @property
    def p(self) -> int:
        """Number of measured signals."""
        return self.position.shape[1]

    @property
    def n(self) -> int:
        """Size of the state estimate."""
        return self.position.shape[0]

    @classmethod
    def full_state(cls, n: int) -> "Measurement":
        """The whole state measured: ``y = x`` (no velocity estimation)."""
        return cls(np.eye(n), np.zeros((n, n)), tuple(f"x{k + 1}" for k in range(n)))

    @classmethod
    def build(cls, position, velocity, n: int, where: str, signals=None) -> "Measurement":
        """Validated maps (``n`` rows each, the same number of columns); errors name ``where``."""
        Mp = validation.matrix(f"{where}.position", position, rows=n)
        Mv = validation.matrix(f"{where}.velocity", velocity, rows=n, cols=Mp.shape[1])
        rank = int(np.linalg.matrix_rank(np.hstack([Mp, Mv])))
        if rank < n:
            raise InputError(
                where,
                "maps from which every state can be estimated (rank n of [position velocity])",
                f"rank {rank} of {n}",
            )
        names = (
            tuple(signals)
            if signals is not None
            else tuple(f"y{k + 1}" for k in range(Mp.shape[1]))
        )
        if not all(isinstance(v, str) and v.strip() for v in names):
            raise InputError(f"{where}.signals", "non-empty strings", repr(list(names)))
        if len(names) != Mp.shape[1]:
            raise InputError(f"{where}.signals", f"{Mp.shape[1]} names", f"{len(names)}")
        return cls(Mp, Mv, names)


def pole(cutoff_hz: float | None, h: float) -> float:
    """``a = exp(-2 pi f_c h)`` of the filtered derivative; ``None`` or ``inf``: 0 (no filter).

    Examples
    --------
    >>> from coop.lab.estimator import pole
    >>> pole(None, 0.1), round(pole(10.0, 0.01), 6)  # exp(-2 pi 10 0.01)
    (0.0, 0.533488)
    """
    h = validation.positive("h", h)
    if cutoff_hz is None or cutoff_hz == math.inf:
        return 0.0
    cutoff_hz = validation.positive("velocity filter cutoff [Hz]", cutoff_hz)
    return math.exp(-2 * math.pi * cutoff_hz * h)


class FilteredDerivative:
    """The estimator of the module's equations for one plant (numpy; the library's reference).

    ``FilteredDerivative(measurement, h, cutoff_hz)``; :meth:`reset` before the first sample,
    then ``x_hat = est.step(y)`` once per period.

    Examples
    --------
    Unfiltered, the velocity is the backward difference ``(y[n] - y[n-1]) / h``:

    >>> import numpy as np
    >>> from coop.lab.estimator import FilteredDerivative, Measurement
    >>> m = Measurement(np.array([[1.0], [0.0]]), np.array([[0.0], [1.0]]))
    >>> est = FilteredDerivative(m, 0.1, None)
    >>> est.step([0.0]).tolist(), est.step([0.1]).round(9).tolist()
    ([0.0, 0.0], [0.1, 1.0])
    """

    def __init__(self, measurement: Measurement, h: float, cutoff_hz: float | None):
        self.measurement = measurement
        self.h = validation.positive("h", h)
        self.a = pole(cutoff_hz, h)
        self.reset()

    def reset(self) -> None:
        """Forget the past: the next sample starts with ``v = 0``."""
        self.v = np.zeros(self.measurement.p)
        self.y_prev = None

    def step(self, y) -> np.ndarray:
        """The state estimate from this period's measurement ``y`` (length ``p``)."""
        y = np.asarray(y, dtype=float)
        prev = y if self.y_prev is None else self.y_prev
        self.v = self.a * self.v + (1.0 - self.a) * ((y - prev) / self.h)
        self.y_prev = y.copy()
        m = self.measurement
        return m.position @ y + m.velocity @ self.v
