"""The section 4.2 experiment run by a controller that sees only what the rigs measure, and the
Lab 2 log it writes (beyond the thesis).

The controller is any object with ``reset()``, ``step(y) -> u`` (flat arrays, plants in order) and
the attributes ``sigma`` (0-based plant served at the last step) and ``x_hat`` (the state
estimates of the last step, one array per plant): the library's
:class:`~coop.lab.rig_controller.RigController`, or an exported C or Python controller loaded by
:mod:`coop.export.build`.

The rigs measure (quantised, with sensor noise, :class:`~coop.lab.experiment.Sensors`):

* the IP02: ``y_1 = [x_c, theta]`` (cart encoder, pendulum encoder, theta from upright);
* the suspension: ``y_2 = [z_r, z_s, z_us]``, the absolute plate positions of Lab 1.

The Lab 2 log is a CSV, one row per sampling instant ``t_n = n h``::

    time_s, sigma, y1_1, ..., x1_1, ..., u1_1, ..., y2_1, ..., x2_1, ..., u2_1, ...

``sigma`` is the plant served at ``t_n`` (1-based, as the thesis numbers plants), ``y<i>_<k>`` the
measurements, ``x<i>_<k>`` the controller's state estimate and ``u<i>_<k>`` the input plant ``i``
receives on ``[t_n, t_n + h)`` (held or new, after the limits). :func:`read_log` needs ``time_s``,
``sigma``, every ``x`` and every ``u``; the ``y`` are optional.
"""

from __future__ import annotations

import io
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from coop import validation
from coop.errors import InputError
from coop.identification import logs
from coop.lab import experiment
from coop.lab.hardware import quantise, saturate
from coop.plants import ip02, suspension
from coop.switched import simulate

__all__ = ["RigLog", "measure", "run", "log_columns", "write_log", "read_log"]


@dataclass(frozen=True)
class RigLog:
    """What the controller saw and did at each sampling instant (``steps`` rows).

    Attributes
    ----------
    t : ndarray, (steps,)
    sigma : ndarray of int, (steps,)
        0-based.
    y, x, u : tuple of ndarray
        Per plant, ``(steps, p_i)``, ``(steps, n_i)`` and ``(steps, m_i)``.

    Examples
    --------
    >>> from pathlib import Path
    >>> import coop
    >>> from coop import spec
    >>> specs = Path(coop.__file__).resolve().parents[1] / "data" / "specs"
    >>> data = spec.load(specs / "chapter4_experiment.yaml")  # section 4.2: pendulum, suspension
    >>> net = spec.network_spec(data)
    >>> d = coop.design(net, 4)
    >>> from coop.export import controller
    >>> from coop.lab import closed_loop
    >>> law = controller.from_design(net, spec.rig(data, net), d.sequence, d.gains).library_law()
    >>> trial, log = closed_loop.run(law, 1.0)  # one second of Lab 2
    >>> log.t.shape, [y.shape for y in log.y]  # 100 periods; the rigs measure 2 and 3 signals
    ((100,), [(100, 2), (100, 3)])
    """

    t: np.ndarray
    sigma: np.ndarray
    y: tuple
    x: tuple
    u: tuple


def measure(states, sensors: experiment.Sensors, rng) -> np.ndarray:
    """The rigs' measurements ``[x_c, theta, z_r, z_s, z_us]`` from the true states (pendulum
    ``[x_c, theta, .., ..]``; suspension ``[z_s - z_us, .., z_us - z_r, .., xf_1, xf_2]``).

    Examples
    --------
    >>> import numpy as np
    >>> from coop.lab import closed_loop, experiment
    >>> states = (np.zeros(4), np.zeros(6))  # both rigs at rest
    >>> closed_loop.measure(states, experiment.Sensors.ideal(), np.random.default_rng(0))
    array([0., 0., 0., 0., 0.])
    """
    xp, xs = states
    zr = float(experiment.filtered_road(xs)[0])
    zus = xs[2] + zr
    zs = xs[0] + zus
    s = sensors
    return np.array(
        [
            quantise(xp[0], s.cart_count_m, s.noise_counts, rng),
            quantise(xp[1], s.pendulum_count_rad, s.noise_counts, rng),
            quantise(zr, s.suspension_count_m, s.noise_counts, rng),
            quantise(zs, s.suspension_count_m, s.noise_counts, rng),
            quantise(zus, s.suspension_count_m, s.noise_counts, rng),
        ]
    )


def run(
    controller,
    horizon_s: float,
    h: float = 0.01,
    theta0: float = -math.pi / 18,
    suspension_x0=None,
    road_amplitude: float = experiment.ROAD_AMPLITUDE_M,
    pendulum: ip02.IP02Parameters | None = None,
    suspension_params: suspension.SuspensionParameters | None = None,
    sensors: experiment.Sensors = experiment.Sensors(),
    friction: experiment.Friction = experiment.Friction(),
    seed: int = 0,
    substeps: int = 10,
    actuators: experiment.Actuators = experiment.Actuators(),
    measure_state: bool = False,
):
    """The experiment with ``controller`` in the loop: ``(Trial, RigLog)``.

    ``measure_state=True``: the controller receives the true states (pendulum, then the four
    suspension states) instead of the rigs' readings, for a state-feedback reference (its rigs
    must then measure the whole state, :meth:`~coop.lab.estimator.Measurement.full_state`).

    The pendulum starts at ``[0, theta0, 0, 0]``, the suspension at ``suspension_x0`` (the four
    states of eq. 3.31; default at rest) with the road of :func:`coop.lab.experiment.road_height`
    of
    ``road_amplitude`` (0: flat). The amplifiers clip what the controller sends
    (``actuators``), as the rigs' do.

    Examples
    --------
    >>> from pathlib import Path
    >>> import coop
    >>> from coop import spec
    >>> specs = Path(coop.__file__).resolve().parents[1] / "data" / "specs"
    >>> data = spec.load(specs / "chapter4_experiment.yaml")  # section 4.2: pendulum, suspension
    >>> net = spec.network_spec(data)
    >>> d = coop.design(net, 4)
    >>> from coop.export import controller
    >>> from coop.lab import closed_loop
    >>> law = controller.from_design(net, spec.rig(data, net), d.sequence, d.gains).library_law()
    >>> trial, log = closed_loop.run(law, 1.0)  # one second of Lab 2
    >>> trial.trajectory.x[0].shape  # the pendulum's true state at the 101 instants
    (101, 4)
    """
    horizon_s = validation.positive("horizon_s", horizon_s)
    h = validation.positive("h", h)
    p = pendulum or ip02.parameter_set("identified")
    s = suspension_params or suspension.SuspensionParameters()
    xs0 = np.zeros(6)
    if suspension_x0 is not None:
        xs0[:4] = validation.matrix("suspension_x0", suspension_x0, rows=4, cols=1)[:, 0]
    rng = np.random.default_rng(seed)
    controller.reset()
    rows = {"y": [], "x": [], "u": [], "sigma": []}
    limits = actuators.limits

    def decide(n, t, states):
        y = (
            np.concatenate([states[0], states[1][:4]])
            if measure_state
            else measure(states, sensors, rng)
        )
        u = np.asarray(controller.step(y), dtype=float)
        rows["y"].append(y)
        rows["x"].append(np.concatenate([np.asarray(x, float) for x in controller.x_hat]))
        rows["u"].append(u)
        rows["sigma"].append(int(controller.sigma))
        return int(controller.sigma), [saturate(u[:1], limits[0]), saturate(u[1:2], limits[1])]

    traj = simulate.sampled_data(
        [
            experiment.pendulum_rhs(p, friction),
            experiment.suspension_rhs(s, friction, road_amplitude),
        ],
        [[0.0, theta0, 0.0, 0.0], xs0],
        decide,
        h,
        int(round(horizon_s / h)),
        substeps,
    )
    y, x, u = (np.array(rows[k]) for k in ("y", "x", "u"))
    split = 4 if measure_state else 2
    log = RigLog(
        traj.t[:-1],
        np.array(rows["sigma"]),
        (y[:, :split], y[:, split:]),
        (x[:, :4], x[:, 4:]),
        (u[:, :1], u[:, 1:]),
    )
    return experiment.Trial(traj, p, s, theta0), log


def log_columns(sizes) -> list[str]:
    """The Lab 2 log's columns for plants of ``(p_i, n_i, m_i)`` (``p_i = 0``: no ``y``).

    Examples
    --------
    >>> from coop.lab.closed_loop import log_columns
    >>> log_columns([(1, 2, 1)])  # one plant: 1 measured signal, 2 states, 1 input
    ['time_s', 'sigma', 'y1_1', 'x1_1', 'x1_2', 'u1_1']
    """
    cols = ["time_s", "sigma"]
    for i, (p, n, m) in enumerate(sizes, start=1):
        cols += [f"y{i}_{k}" for k in range(1, p + 1)]
        cols += [f"x{i}_{k}" for k in range(1, n + 1)]
        cols += [f"u{i}_{k}" for k in range(1, m + 1)]
    return cols


def write_log(path, log: RigLog) -> Path:
    """Write a Lab 2 log (CSV, every value to full double precision).

    Examples
    --------
    >>> from pathlib import Path
    >>> import coop
    >>> from coop import spec
    >>> specs = Path(coop.__file__).resolve().parents[1] / "data" / "specs"
    >>> data = spec.load(specs / "chapter4_experiment.yaml")  # section 4.2: pendulum, suspension
    >>> net = spec.network_spec(data)
    >>> d = coop.design(net, 4)
    >>> from coop.export import controller
    >>> from coop.lab import closed_loop
    >>> law = controller.from_design(net, spec.rig(data, net), d.sequence, d.gains).library_law()
    >>> trial, log = closed_loop.run(law, 1.0)  # one second of Lab 2
    >>> import tempfile
    >>> path = closed_loop.write_log(Path(tempfile.mkdtemp()) / "lab2.csv", log)
    >>> path.read_text().splitlines()[0].split(",")[:3]
    ['time_s', 'sigma', 'y1_1']
    """
    path = Path(path)
    sizes = [(y.shape[1], x.shape[1], u.shape[1]) for y, x, u in zip(log.y, log.x, log.u)]
    buf = io.StringIO()
    buf.write(",".join(log_columns(sizes)) + "\n")
    for r in range(log.t.size):
        values = [repr(float(log.t[r])), str(int(log.sigma[r]) + 1)]
        for y, x, u in zip(log.y, log.x, log.u):
            values += [repr(float(v)) for v in (*y[r], *x[r], *u[r])]
        buf.write(",".join(values) + "\n")
    path.write_text(buf.getvalue())
    return path


def read_log(path, sizes) -> RigLog:
    """Read a Lab 2 log for plants of ``(n_i, m_i)``; a missing column, a ``sigma`` outside
    ``1..N`` or a non-finite value is an :class:`InputError` naming it.

    Examples
    --------
    A log read back is the log written (full double precision):

    >>> from pathlib import Path
    >>> import coop
    >>> from coop import spec
    >>> specs = Path(coop.__file__).resolve().parents[1] / "data" / "specs"
    >>> data = spec.load(specs / "chapter4_experiment.yaml")  # section 4.2: pendulum, suspension
    >>> net = spec.network_spec(data)
    >>> d = coop.design(net, 4)
    >>> from coop.export import controller
    >>> from coop.lab import closed_loop
    >>> law = controller.from_design(net, spec.rig(data, net), d.sequence, d.gains).library_law()
    >>> trial, log = closed_loop.run(law, 1.0)  # one second of Lab 2
    >>> import tempfile
    >>> import numpy as np
    >>> path = closed_loop.write_log(Path(tempfile.mkdtemp()) / "lab2.csv", log)
    >>> back = closed_loop.read_log(path, [(4, 1), (4, 1)])
    >>> bool(np.array_equal(back.sigma, log.sigma) and np.array_equal(back.u[1], log.u[1]))
    True
    """
    sizes = [tuple(s) for s in sizes]
    need = {"time_s": "s", "sigma": ""}
    for i, (n, m) in enumerate(sizes, start=1):
        need.update({f"x{i}_{k}": "" for k in range(1, n + 1)})
        need.update({f"u{i}_{k}": "" for k in range(1, m + 1)})
    df = logs.read_columns(path, need)
    sigma = df["sigma"].to_numpy()
    N = len(sizes)
    bad = np.flatnonzero((sigma != np.round(sigma)) | (sigma < 1) | (sigma > N))
    if bad.size:
        raise InputError(
            f"{Path(path).name}: column sigma",
            f"plant numbers 1..{N}",
            f"{sigma[bad[0]]:g} at data row {int(bad[0]) + 1}",
        )
    x = tuple(
        df[[f"x{i}_{k}" for k in range(1, n + 1)]].to_numpy() for i, (n, _) in enumerate(sizes, 1)
    )
    u = tuple(
        df[[f"u{i}_{k}" for k in range(1, m + 1)]].to_numpy() for i, (_, m) in enumerate(sizes, 1)
    )
    return RigLog(df["time_s"].to_numpy(), sigma.astype(int) - 1, (), x, u)
