"""The virtual active-suspension rig: synthetic logs for identifying the suspension (chapter 3).

Ground truth: the linear model of eqs. (3.31)-(3.32) at given parameters (by default the
thesis's, Table 3.5 / eq. 3.33). What real hardware adds on top:

* Coulomb friction in the plate bearings, between the sprung and the unsprung plate, smoothed
  as ``Fc tanh(v / v_s)`` (:func:`coop.lab.hardware.coulomb`), so the response depends on the
  amplitude;
* encoder quantisation and Gaussian noise on the three plate positions (road, sprung, unsprung);
* an actuator with a configurable gain and sign (``force_gain``: the force applied is
  ``force_gain * sat(F_commanded)``) and saturation at ``force_limit_N``;
* what a real rig adds beyond that, each off by default: sensor offsets and linear drifts of the
  three positions (``offset_m``, ``drift_m_per_s``: encoders zeroed by hand, warming up), an
  actuator that follows its command with a first-order lag (``actuator_tau_s``), and a log that
  starts while the rig is already moving (``preroll_s`` of the experiment run before logging).

The rig integrates in absolute coordinates ``[z_s, z_s', z_us, z_us']`` with RK4 at
``substeps`` per sample, and logs at ``rate_hz`` the columns
``time_s, road_m, sprung_m, unsprung_m, force_N`` (the *commanded* force). The sensor constants
are assumptions of this project (the thesis gives none); the sidecar of each log says so.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from coop import validation
from coop.lab.hardware import coulomb, quantise
from coop.plants.suspension import SuspensionParameters
from coop.switched.simulate import rk4_step

__all__ = ["SuspensionLabConfig", "VirtualSuspension", "chirp", "square_wave", "EXPERIMENTS"]


@dataclass(frozen=True)
class SuspensionLabConfig:
    """What the rig adds to the linear model (assumed values, stated in every sidecar).

    Examples
    --------
    >>> from coop.lab.virtual_suspension import SuspensionLabConfig
    >>> c = SuspensionLabConfig()
    >>> c.friction_N, c.rate_hz, c.force_limit_N
    (0.03, 500.0, 15.0)
    """

    friction_N: float = 0.03  # Coulomb friction between the plates [N]
    count_m: float = 2.0e-6  # encoder resolution of each plate position [m/count]
    noise_counts: float = 0.5  # sensor noise [counts, 1 sigma]
    force_gain: float = 1.0  # actuator gain and sign: applied = gain * sat(commanded)
    force_limit_N: float = 15.0  # actuator saturation [N]
    rate_hz: float = 500.0  # logging rate (2 ms)
    substeps: int = 4  # RK4 steps per logged sample
    friction_smoothing: float = 1e-3  # v_s of tanh(v / v_s) [m/s]
    offset_m: tuple = (0.0, 0.0, 0.0)  # sensor offsets of road, sprung, unsprung [m]
    drift_m_per_s: tuple = (0.0, 0.0, 0.0)  # their linear drifts [m/s]
    actuator_tau_s: float = 0.0  # first-order lag of the applied force [s] (0: none)
    preroll_s: float = 0.0  # experiment time before the log starts [s]

    @classmethod
    def ideal(cls, force_gain: float = 1.0) -> "SuspensionLabConfig":
        """No friction, exact sensors, no saturation: the linear model itself."""
        return cls(
            friction_N=0.0,
            count_m=0.0,
            noise_counts=0.0,
            force_gain=force_gain,
            force_limit_N=math.inf,
        )


def chirp(amplitude: float, f0: float, f1: float, duration: float, fade: float = 1.0):
    """A linear chirp from ``f0`` to ``f1`` Hz over ``duration`` s, faded in and out over ``fade``
    s (so it starts from rest): returns ``signal(t) -> (value, derivative)``.

    Examples
    --------
    >>> from coop.lab.virtual_suspension import chirp
    >>> signal = chirp(0.01, 0.5, 5.0, 10.0)
    >>> signal(0.0)  # faded in: it starts from rest
    (0.0, 0.0)
    """
    k = (f1 - f0) / duration

    def signal(t: float):
        if t <= 0.0 or t >= duration:
            return 0.0, 0.0
        phase = 2 * math.pi * (f0 * t + 0.5 * k * t * t)
        dphase = 2 * math.pi * (f0 + k * t)
        w, dw = 1.0, 0.0
        if t < fade:
            w, dw = (
                math.sin(0.5 * math.pi * t / fade) ** 2,
                0.5 * math.pi / fade * math.sin(math.pi * t / fade),
            )
        elif t > duration - fade:
            s = duration - t
            w, dw = (
                math.sin(0.5 * math.pi * s / fade) ** 2,
                -0.5 * math.pi / fade * math.sin(math.pi * s / fade),
            )
        return amplitude * w * math.sin(phase), amplitude * (
            dw * math.sin(phase) + w * dphase * math.cos(phase)
        )

    return signal


def square_wave(amplitude: float, period: float, rise: float = 0.02, start: float = 0.5):
    """A road square wave of ``amplitude`` m and ``period`` s, with raised-cosine edges of
    ``rise`` s (a real road plate cannot jump): ``signal(t) -> (value, derivative)``.

    Examples
    --------
    >>> from coop.lab.virtual_suspension import square_wave
    >>> road = square_wave(0.01, 2.0)  # 1 cm, 2 s, rising at 0.5 s
    >>> road(0.0), road(0.7)
    ((0.0, 0.0), (0.01, 0.0))
    """

    def edge(s):
        if s <= 0:
            return 0.0, 0.0
        if s >= rise:
            return 1.0, 0.0
        return 0.5 - 0.5 * math.cos(math.pi * s / rise), 0.5 * math.pi / rise * math.sin(
            math.pi * s / rise
        )

    def signal(t: float):
        if t < start:
            return 0.0, 0.0
        s = (t - start) % period
        if s < period / 2:
            v, d = edge(s)
        else:
            v, d = edge(s - period / 2)
            v, d = 1.0 - v, -d
        return amplitude * v, amplitude * d

    return signal


def _zero(t: float):
    return 0.0, 0.0


@dataclass(frozen=True)
class Experiment:
    """One logged run: the road and force signals and the duration.

    Examples
    --------
    >>> from coop.lab.virtual_suspension import Experiment, VirtualSuspension
    >>> log = VirtualSuspension().experiment(Experiment("quiet", "train", 0.5))
    >>> sorted(log), len(log["time_s"])  # half a second at 500 Hz
    (['force_N', 'road_m', 'sprung_m', 'time_s', 'unsprung_m'], 251)
    """

    name: str
    role: str  # "train" or "validate"
    duration: float
    road: dict = field(default_factory=dict)  # keyword arguments of chirp or square_wave
    force: dict = field(default_factory=dict)  # keyword arguments of chirp (empty: no force)
    road_kind: str = "chirp"


#: The experiments of the identification lab (30 s each, 2 ms sampling): two training runs
#: with large amplitudes (where the bearings' Coulomb friction matters least) and two validation
#: runs, a road square wave and a chirp with small amplitudes (where it matters most).
EXPERIMENTS = (
    Experiment(
        "road_chirp",
        "train",
        30.0,
        road=dict(amplitude=5e-3, f0=1.0, f1=10.0),
        force=dict(amplitude=1.5, f0=0.7, f1=12.0),
    ),
    Experiment(
        "force_chirp",
        "train",
        30.0,
        road=dict(amplitude=1e-3, f0=2.0, f1=6.0),
        force=dict(amplitude=5.0, f0=1.0, f1=15.0),
    ),
    Experiment(
        "validation_road_square",
        "validate",
        30.0,
        road_kind="square",
        road=dict(amplitude=5e-3, period=3.0),
    ),
    Experiment(
        "validation_chirp_small",
        "validate",
        30.0,
        road=dict(amplitude=0.75e-3, f0=1.5, f1=9.0),
        force=dict(amplitude=0.5, f0=3.0, f1=8.0),
    ),
)


class VirtualSuspension:
    """A seeded virtual Quanser active suspension (see the module docstring).

    Examples
    --------
    With neither road nor force the plates stay at rest, up to the encoders' noise:

    >>> import numpy as np
    >>> from coop.lab.virtual_suspension import VirtualSuspension
    >>> log = VirtualSuspension(seed=0).run(duration=0.5)
    >>> bool(np.abs(log["sprung_m"]).max() < 1e-5)  # a few 2-um counts
    True
    """

    def __init__(
        self,
        params: SuspensionParameters = SuspensionParameters(),
        config: SuspensionLabConfig = SuspensionLabConfig(),
        seed: int = 0,
    ):
        for name in ("Ms", "Mus", "Ks", "Kus"):
            validation.positive(f"params.{name}", getattr(params, name))
        self.p, self.c = params, config
        self.rng = np.random.default_rng(seed)

    def _rhs(self, road, force):
        p, c = self.p, self.c

        def f(t, x):
            zs, vs, zus, vus = x[:4]
            zr, vr = road(t)
            F = c.force_gain * max(-c.force_limit_N, min(c.force_limit_N, force(t)[0]))
            if c.actuator_tau_s > 0:  # the applied force is a fifth state, lagging its command
                F, dF = x[4], (F - x[4]) / c.actuator_tau_s
            spring = p.Ks * (zs - zus) + p.Bs * (vs - vus)
            ff = coulomb(vs - vus, c.friction_N, c.friction_smoothing)
            tyre = p.Kus * (zus - zr) + p.Bus * (vus - vr)
            dx = [vs, (-spring + F - ff) / p.Ms, vus, (spring - tyre - F + ff) / p.Mus]
            return np.array(dx + [dF] if c.actuator_tau_s > 0 else dx)

        return f

    def run(self, road=_zero, force=_zero, duration: float = 30.0) -> dict:
        """Simulate from rest and log ``time_s, road_m, sprung_m, unsprung_m, force_N``."""
        duration = validation.positive("duration", duration)
        c = self.c
        skip = int(round(c.preroll_s * c.rate_hz))
        n = int(round(duration * c.rate_hz)) + 1 + skip
        dt = 1.0 / c.rate_hz / c.substeps
        f = self._rhs(road, force)
        x = np.zeros(5 if c.actuator_tau_s > 0 else 4)
        states = np.empty((n, x.size))
        for k in range(n):
            t0 = k / c.rate_hz
            states[k] = x
            for j in range(c.substeps):
                x = rk4_step(f, t0 + j * dt, x, dt)
        t = np.arange(n) / c.rate_hz
        zr = np.array([road(tk)[0] for tk in t])
        F = np.array([force(tk)[0] for tk in t])
        t, zr, F, states = t[skip:] - t[skip], zr[skip:], F[skip:], states[skip:]
        read = lambda v: quantise(v, c.count_m, c.noise_counts, self.rng)  # noqa: E731
        positions = [zr, states[:, 0], states[:, 2]]
        if any(c.offset_m) or any(c.drift_m_per_s):
            positions = [
                v + off + drift * t
                for v, off, drift in zip(positions, c.offset_m, c.drift_m_per_s)
            ]
        return {
            "time_s": t,
            "road_m": read(positions[0]),
            "sprung_m": read(positions[1]),
            "unsprung_m": read(positions[2]),
            "force_N": F,
        }

    def experiment(self, e: Experiment) -> dict:
        """One of :data:`EXPERIMENTS` (or your own :class:`Experiment`)."""
        road = (
            (
                square_wave(**e.road)
                if e.road_kind == "square"
                else chirp(duration=e.duration, **e.road)
            )
            if e.road
            else _zero
        )
        force = chirp(duration=e.duration, **e.force) if e.force else _zero
        return self.run(road, force, e.duration)

    def provenance(self) -> dict:
        """What generated the logs (for the sidecar): ground truth and the rig's assumptions."""
        return {
            "ground_truth": asdict(self.p),
            "rig": {k: (None if v == math.inf else v) for k, v in asdict(self.c).items()},
        }
