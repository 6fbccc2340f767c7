"""The experiment of thesis section 4.2, in the virtual lab.

Plant 1 is the IP02 pendulum (eq. 3.30 for design; the nonlinear eqs. 3.1-3.2
with Coulomb friction for the virtual lab), plant 2 the active suspension
(eq. 3.33), excited by the road: a 0.02 m square wave with a 4 s period and 50 %
duty, differentiated by ``F(s) = 2.5e5 s / (s^2 + 1e3 s + 2.5e5)`` to give
``w = zr_dot``. Both share one channel with ``h = 0.01`` s.

The networked controller runs at the sampling instants: it measures each
plant (quantised positions, velocities by backward differences, noise), forms
``eta_i = [x_i; u_i[n-1]]``, asks a switching rule (the coordinator 4.21 or
the periodic schedule) which plant to serve, updates that plant's input with
``L_i x_i`` and holds the others (eq. 4.3). The amplifiers saturate (:class:`Actuators`): the
IP02's at +-10 V, the limit of its power module; the held input is the saturated one, which is
what the plant receives.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from coop import validation
from coop.lab.hardware import coulomb, quantise, saturate
from coop.plants import ip02, suspension
from coop.switched import rules
from coop.switched import simulate

__all__ = [
    "ROAD_AMPLITUDE_M",
    "ROAD_PERIOD_S",
    "ROAD_FILTER_GAIN",
    "road_height",
    "road_filter_rhs",
    "road_velocity",
    "filtered_road",
    "chassis_position",
    "Sensors",
    "Friction",
    "Actuators",
    "pendulum_rhs",
    "suspension_rhs",
    "NetworkController",
    "Trial",
    "run",
    "spread",
    "periodic_rule_factory",
]

ROAD_AMPLITUDE_M = 0.02
ROAD_PERIOD_S = 4.0
#: The numerator and constant term of ``F(s) = 2.5e5 s / (s^2 + 1e3 s + 2.5e5)`` (DC gain 1).
ROAD_FILTER_GAIN = 2.5e5


def road_height(
    t: float, amplitude: float = ROAD_AMPLITUDE_M, period: float = ROAD_PERIOD_S
) -> float:
    """The square-wave road profile ``zr(t)``: ``amplitude`` for the first half of each period.

    Examples
    --------
    >>> from coop.lab.experiment import road_height
    >>> road_height(0.1), road_height(2.9)  # 2 cm for the first half of each 4 s period
    (0.02, 0.0)
    """
    return amplitude if (t % period) < period / 2 else 0.0


def road_filter_rhs(xf: np.ndarray, zr: float) -> np.ndarray:
    """``F(s) = 2.5e5 s / (s^2 + 1e3 s + 2.5e5)`` in controllable form; ``w = 2.5e5 xf[1]``.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.lab.experiment import road_filter_rhs
    >>> road_filter_rhs(np.zeros(2), 0.01)
    array([0.  , 0.01])
    """
    return np.array([xf[1], -1e3 * xf[1] - ROAD_FILTER_GAIN * xf[0] + zr])


def road_velocity(xf: np.ndarray) -> float:
    """The disturbance ``w``: the filtered road's velocity.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.lab.experiment import road_velocity
    >>> float(road_velocity(np.array([0.0, 1e-6])))  # 2.5e5 xf_2
    0.25
    """
    return ROAD_FILTER_GAIN * xf[1]


def filtered_road(x: np.ndarray) -> np.ndarray:
    """The road height the suspension sees, ``z_r = 2.5e5 xf_1`` (its derivative is ``w``), from
    rows of suspension states ``[..., xf_1, xf_2]`` (the plant state of eq. 3.31, then the
    filter).

    Examples
    --------
    >>> import numpy as np
    >>> from coop.lab.experiment import filtered_road
    >>> filtered_road(np.array([[0.0, 0.0, 0.0, 0.0, 8e-8, 0.0]]))  # 2.5e5 xf_1
    array([0.02])
    """
    return ROAD_FILTER_GAIN * np.atleast_2d(x)[:, 4]


def chassis_position(x: np.ndarray) -> np.ndarray:
    """The sprung mass's (chassis's) absolute displacement ``z_s`` from suspension states.

    ``x`` holds rows ``[z_s - z_us, zs_dot, z_us - z_r, zus_dot, xf_1, xf_2]`` (the plant state of
    eq. 3.31 and the road filter), so ``z_s = (z_s - z_us) + (z_us - z_r) + z_r``, where the road
    the plant sees is the filtered one, ``z_r = 2.5e5 xf_1`` (its derivative is ``w``).

    Examples
    --------
    ``z_s = (z_s - z_us) + (z_us - z_r) + z_r``:

    >>> import numpy as np
    >>> from coop.lab.experiment import chassis_position
    >>> chassis_position(np.array([[0.01, 0.0, 0.002, 0.0, 8e-8, 0.0]])).round(9)
    array([0.032])
    """
    x = np.atleast_2d(x)
    return x[:, 0] + x[:, 2] + filtered_road(x)


@dataclass(frozen=True)
class Sensors:
    """Sensor model of the virtual lab (positions quantised, noise in counts).

    Examples
    --------
    >>> from coop.lab.experiment import Sensors
    >>> Sensors().cart_count_m, Sensors.ideal().noise_counts  # 22.7 um counts; ideal: no noise
    (2.27485e-05, 0.0)
    """

    cart_count_m: float = 22.7485e-6
    pendulum_count_rad: float = 2 * math.pi / 4096
    suspension_count_m: float = 1e-5  # assumed; the thesis does not give it
    noise_counts: float = 0.3
    velocity_filter_rad_s: float = 0.0  # optional first-order filter on the differenced positions

    @classmethod
    def ideal(cls) -> "Sensors":
        return cls(0.0, 0.0, 0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Friction:
    """Coulomb friction of the virtual lab (smoothed with tanh(v / 1e-3)).

    Examples
    --------
    >>> from coop.lab.experiment import Friction
    >>> Friction().cart_N, Friction.none().cart_N
    (0.15, 0.0)
    """

    cart_N: float = 0.15
    pendulum_Nm: float = 2.0e-4
    suspension_N: float = 0.5  # between sprung and unsprung masses; assumed

    @classmethod
    def none(cls) -> "Friction":
        return cls(0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Actuators:
    """Amplifier limits of the virtual lab, one per plant (``None``: unlimited).

    The IP02's power module delivers at most +-10 V (the lab handout's limit). The thesis gives
    no limit for the active suspension's actuator; 15 N is this project's assumption, the one
    its virtual suspension rig has
    (:class:`coop.lab.virtual_suspension.SuspensionLabConfig`) and the lab handout states.

    Examples
    --------
    >>> from coop.lab.experiment import Actuators
    >>> Actuators().limits, Actuators.none().limits
    ((10.0, 15.0), (None, None))
    """

    voltage_limit_V: float | None = ip02.VOLTAGE_LIMIT_V
    force_limit_N: float | None = 15.0

    @classmethod
    def none(cls) -> "Actuators":
        return cls(None, None)

    @property
    def limits(self) -> tuple[float | None, float | None]:
        return (self.voltage_limit_V, self.force_limit_N)


def pendulum_rhs(p: ip02.IP02Parameters, friction: Friction):
    """Nonlinear IP02 (eqs. 3.1-3.2) with Coulomb friction; input ``Vm`` [V].

    Examples
    --------
    Upright and at rest, without voltage, the pendulum stays (an equilibrium):

    >>> import numpy as np
    >>> from coop.lab.experiment import Friction, pendulum_rhs
    >>> from coop.plants.ip02 import parameter_set
    >>> pendulum_rhs(parameter_set("identified"), Friction.none())(0.0, np.zeros(4), [0.0])
    array([0., 0., 0., 0.])
    """

    def f(t, x, u):
        force = p.Aeq * float(u[0]) - coulomb(x[2], friction.cart_N)
        torque = -coulomb(x[3], friction.pendulum_Nm)
        a, alpha = ip02.accelerations(p, x, force, torque)
        return np.array([x[2], x[3], a, alpha])

    return f


def suspension_rhs(
    p: suspension.SuspensionParameters,
    friction: Friction,
    road_amplitude: float = ROAD_AMPLITUDE_M,
):
    """Suspension (eq. 3.31) driven by the filtered road, plus Coulomb friction between the masses.

    State ``[x_1..x_4, xf_1, xf_2]``: the plant state of eq. (3.31) and the road filter; the road
    is :func:`road_height` with ``road_amplitude`` (0: a flat road).

    Examples
    --------
    At rest when the road steps up by 2 cm, only the road filter moves at first:

    >>> import numpy as np
    >>> from coop.lab.experiment import Friction, suspension_rhs
    >>> from coop.plants.suspension import SuspensionParameters
    >>> suspension_rhs(SuspensionParameters(), Friction.none())(0.0, np.zeros(6), [0.0])
    array([0.  , 0.  , 0.  , 0.  , 0.  , 0.02])
    """
    A, B, H = suspension.matrices(p)

    def f(t, x, u):
        w = road_velocity(x[4:6])
        dx = A @ x[:4] + B[:, 0] * float(u[0]) + H[:, 0] * w
        fc = coulomb(x[1] - x[3], friction.suspension_N)  # on the relative velocity
        dx[1] -= fc / p.Ms
        dx[3] += fc / p.Mus
        return np.concatenate([dx, road_filter_rhs(x[4:6], road_height(t, road_amplitude))])

    return f


class NetworkController:
    """The networked state feedback of eq. (4.3) with a switching rule on the measured ``eta``.

    Parameters
    ----------
    gains : sequence of (L, K)
        Per-plant gains (``K`` is the feedback of the held input; zero here).
    rule : callable
        ``rule(n, eta) -> i`` on the stacked ``eta = [x_1; u_1; x_2; u_2]``.
    sensors : Sensors
    h : float
    rng : numpy Generator (sensor noise)
    actuators : Actuators
        Saturation of each plant's amplifier; the held input is the saturated one.

    Examples
    --------
    >>> from pathlib import Path
    >>> import coop
    >>> from coop import spec
    >>> specs = Path(coop.__file__).resolve().parents[1] / "data" / "specs"
    >>> data = spec.load(specs / "chapter4_experiment.yaml")  # section 4.2: pendulum, suspension
    >>> net = spec.network_spec(data)
    >>> d = coop.design(net, 4)
    >>> import numpy as np
    >>> from coop.lab import experiment
    >>> rule = experiment.periodic_rule_factory(d.sequence)()
    >>> sensors = experiment.Sensors.ideal()
    >>> c = experiment.NetworkController(d.gains, rule, sensors, net.h, np.random.default_rng(0))
    >>> [x.shape for x in c.measure([np.zeros(4), np.zeros(6)])]  # each plant's measured x_i
    [(4,), (4,)]
    """

    def __init__(
        self, gains, rule, sensors: Sensors, h: float, rng, actuators: Actuators = Actuators()
    ):
        self.gains = [(np.atleast_2d(L), np.atleast_2d(K)) for L, K in gains]
        self.rule, self.sensors, self.h, self.rng = rule, sensors, h, rng
        self.limits = actuators.limits
        self.u_prev = [np.zeros(L.shape[0]) for L, _ in self.gains]
        self.last_pos = None
        self.vel = np.zeros(2)
        wc = sensors.velocity_filter_rad_s
        self.alpha = math.exp(-h * wc) if wc > 0 else 0.0

    def _quantise(self, value: float, count: float) -> float:
        return quantise(value, count, self.sensors.noise_counts, self.rng)

    def measure(self, states) -> list[np.ndarray]:
        s = self.sensors
        xp, xs = states[0], states[1]
        pos = np.array(
            [
                self._quantise(xp[0], s.cart_count_m),
                self._quantise(xp[1], s.pendulum_count_rad),
                self._quantise(xs[0], s.suspension_count_m),
                self._quantise(xs[2], s.suspension_count_m),
            ]
        )
        if s == Sensors.ideal():
            vel = np.array([xp[2], xp[3], xs[1], xs[3]])
        else:
            # velocities by backward differences of the measured positions; the suspension's
            # absolute velocities (zs_dot, zus_dot) are taken from accelerometer-like sensors
            # with the same relative noise, since positions give only relative motion
            prev = pos if self.last_pos is None else self.last_pos
            dv = (pos - prev) / self.h
            self.vel = self.alpha * self.vel + (1 - self.alpha) * dv[:2]  # filtered derivative
            vel = np.array(
                [
                    self.vel[0],
                    self.vel[1],
                    xs[1] * (1 + 0.01 * self.rng.standard_normal()),
                    xs[3] * (1 + 0.01 * self.rng.standard_normal()),
                ]
            )
        self.last_pos = pos
        return [
            np.array([pos[0], pos[1], vel[0], vel[1]]),
            np.array([pos[2], vel[2], pos[3], vel[3]]),
        ]

    def __call__(self, n, t, states):
        meas = self.measure(states)
        eta = np.concatenate([np.concatenate([x, u]) for x, u in zip(meas, self.u_prev)])
        sigma = self.rule(n, eta)
        L, K = self.gains[sigma]
        self.u_prev[sigma] = saturate(L @ meas[sigma] + K @ self.u_prev[sigma], self.limits[sigma])
        return sigma, [u.copy() for u in self.u_prev]


@dataclass(frozen=True)
class Trial:
    """One run of the experiment: the sampled-data trajectory and what it was run with.

    Examples
    --------
    >>> from pathlib import Path
    >>> import coop
    >>> from coop import spec
    >>> specs = Path(coop.__file__).resolve().parents[1] / "data" / "specs"
    >>> data = spec.load(specs / "chapter4_experiment.yaml")  # section 4.2: pendulum, suspension
    >>> net = spec.network_spec(data)
    >>> d = coop.design(net, 4)
    >>> from coop.lab import experiment
    >>> trial = experiment.run(d.gains, experiment.periodic_rule_factory(d.sequence), 1.0)
    >>> trial.pendulum.name, round(trial.theta0, 4)  # the nominal rig from -10 degrees
    ('identified', -0.1745)
    """

    trajectory: simulate.SampledDataTrajectory
    pendulum: ip02.IP02Parameters
    suspension: suspension.SuspensionParameters
    theta0: float


def run(
    gains,
    rule_factory,
    horizon_s: float,
    h: float = 0.01,
    theta0: float = -math.pi / 18,
    pendulum: ip02.IP02Parameters | None = None,
    suspension_params: suspension.SuspensionParameters | None = None,
    sensors: Sensors = Sensors(),
    friction: Friction = Friction(),
    seed: int = 0,
    substeps: int = 10,
    actuators: Actuators = Actuators(),
) -> Trial:
    """One run: pendulum from ``x0 = [0, theta0, 0, 0]``, suspension at rest on the road.

    ``rule_factory()`` returns a fresh switching rule (``rule(n, eta) -> i``). ``actuators``
    saturates the inputs (the IP02 at +-10 V by default; ``Actuators.none()`` for the linear law).

    Examples
    --------
    >>> from pathlib import Path
    >>> import coop
    >>> from coop import spec
    >>> specs = Path(coop.__file__).resolve().parents[1] / "data" / "specs"
    >>> data = spec.load(specs / "chapter4_experiment.yaml")  # section 4.2: pendulum, suspension
    >>> net = spec.network_spec(data)
    >>> d = coop.design(net, 4)
    >>> from coop.lab import experiment
    >>> trial = experiment.run(d.gains, experiment.periodic_rule_factory(d.sequence), 1.0)
    >>> trial.trajectory.sigma[:6].tolist()  # the sequence (1 2 1 2), 0-based
    [0, 1, 0, 1, 0, 1]
    """
    horizon_s = validation.positive("horizon_s", horizon_s)
    p = pendulum or ip02.parameter_set("identified")
    s = suspension_params or suspension.SuspensionParameters()
    rng = np.random.default_rng(seed)
    ctrl = NetworkController(gains, rule_factory(), sensors, h, rng, actuators)
    traj = simulate.sampled_data(
        [pendulum_rhs(p, friction), suspension_rhs(s, friction)],
        [[0.0, theta0, 0.0, 0.0], np.zeros(6)],
        ctrl,
        h,
        int(round(horizon_s / h)),
        substeps,
    )
    return Trial(traj, p, s, theta0)


def spread(seed: int, relative: float = 0.02, theta_relative: float = 0.05):
    """A random spread of the parameters and the initial angle (one virtual-lab trial).

    Examples
    --------
    >>> from coop.lab.experiment import spread
    >>> pendulum, suspension, theta0 = spread(1)  # one trial's rig, 2 % about the nominal
    >>> pendulum.name, abs(suspension.Ks / 900.0 - 1) < 0.1
    ('trial', True)
    """
    rng = np.random.default_rng(seed)
    base = ip02.parameter_set("identified")
    factors = 1 + relative * rng.standard_normal(5)
    p = replace(
        base,
        Meq=base.Meq * factors[0],
        Beq=base.Beq * factors[1],
        Aeq=base.Aeq * factors[2],
        Jp=base.Jp * factors[3],
        Bp=base.Bp * factors[4],
        name="trial",
    )
    sb = suspension.SuspensionParameters()
    fs = 1 + relative * rng.standard_normal(4)
    s = replace(sb, Ks=sb.Ks * fs[0], Bs=sb.Bs * fs[1], Kus=sb.Kus * fs[2], Bus=sb.Bus * fs[3])
    theta0 = -math.pi / 18 * (1 + theta_relative * rng.standard_normal())
    return p, s, theta0


def periodic_rule_factory(sequence, N: int = 2):
    """A fresh periodic rule (eq. 4.4) for each trial of :func:`run`: the schedule without the
    coordinator.

    Examples
    --------
    >>> from coop.lab.experiment import periodic_rule_factory
    >>> rule = periodic_rule_factory((0, 1, 1))()
    >>> [rule(n, None) for n in range(4)]
    [0, 1, 1, 0]
    """
    return lambda: rules.periodic(sequence, N)
