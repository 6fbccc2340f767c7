"""The IP02 identified from any logged run, open- or closed-loop (beyond the thesis's step tests).

The thesis identifies the cart and the pendulum in separate experiments (eqs. 3.13-3.29): steps
with the pendulum removed, a free swing with the cart locked. A rig that is already running, for
instance under a swing-up controller, logs voltage, cart position and pendulum angle together.
This module fits the thesis's nonlinear model to such logs.

Model
-----
Eqs. (3.1)-(3.2) driven by the motor voltage ``Vm``, with a Coulomb force on the cart (the
friction the thesis names as the cause of its 0.7 V mismatch, Figure 3.3):

.. math::

   (M_p + M_{eq})\\ddot x_c + B_{eq}\\dot x_c + F_c \\tanh(\\dot x_c / v_0)
     - M_p l_p \\cos\\theta\\,\\ddot\\theta &\\\\
     + M_p l_p \\sin\\theta\\,\\dot\\theta^2 &= A_{eq} V_m,

   (M_p l_p^2 + J_p)\\ddot\\theta + B_p\\dot\\theta - M_p l_p\\cos\\theta\\,\\ddot x_c
     - M_p l_p g \\sin\\theta &= 0,

with ``theta = 0`` upright. Logs carry ``alpha = theta - pi``, the angle from the **hanging**
position, positive counter-clockwise seen with positive ``x_c`` to the right (the book's
notation page), unwrapped (a log wrapped to one turn is unwrapped as it is read,
:func:`coop.identification.logs.read_columns`).

What the logs determine
-----------------------
Voltage enters only through ``Aeq Vm``, so only ratios to ``Aeq`` are identifiable: ``Aeq`` is
held at the sheet's value. Six combinations remain, and they are what is fitted:
``M = Mp + Meq``, ``Beq``, ``Fc``, the coupling ``Mp lp``, the pivot inertia
``J = Mp lp^2 + Jp`` and ``Bp``. The pendulum equation alone fixes only ``Mp lp / J`` and
``Bp / J``; the absolute scale of the coupling comes from the cart equation, through the
pendulum's reaction on the cart. The thesis's own names need one more measured quantity: ``lp``
(pivot to centre of mass, measured with a ruler; the default) or ``Mp`` (weighed). A derived
parameter that comes out impossible (``Jp < 0``, ``Meq <= 0``) raises
:class:`~coop.errors.ImplausibleModel` naming it.

Fit
---
Output error over short windows: from every sample ``n`` (every :data:`WINDOW_SPACING_S` of a
faster log, at most :data:`MAX_WINDOWS` windows per run) the model is re-initialised from the
measured state (positions as logged; velocities from positions low-passed without phase lag,
a second-order Butterworth at ``cutoff_hz`` run forwards and backwards, then differentiated)
and simulated ``fit_horizon_s`` ahead (:data:`FIT_HORIZON_S`, 0.2 s) with the logged voltage held
over each period (fourth-order Runge-Kutta, steps of at most :data:`MAX_STEP_S`). The residuals
are the predicted positions at every step (every :data:`WINDOW_SPACING_S`) of every window,
each signal scaled by the spread of
its change over the window in that log. A free simulation over a whole swing-up is no criterion:
near upright the
unstable equilibrium amplifies any error, and a 5 s simulation drifts away from the log
whatever the parameters.

Scores, per log (:func:`scores`): the fit (:func:`coop.identification.criteria.fit_percent`)
of a ``SIMULATION_S`` free simulation from the log's first sample, and the fit of the
predicted *change* of ``x_c`` and ``alpha`` over :data:`AHEAD_S` (0.1 s, ten steps at 10 ms). The
same scores for two
baselines: the manufacturer's sheet model and extrapolation of the current velocity.
"""

from __future__ import annotations

import json
import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy import optimize, signal

from coop import validation
from coop.errors import ImplausibleModel, InputError
from coop.identification import gaps, logs
from coop.identification.criteria import fit_percent, near_sheet
from coop.plants.ip02 import IP02Parameters, accelerations, parameter_set

__all__ = [
    "Run",
    "read_run",
    "read_runs",
    "filtered_derivative",
    "Combinations",
    "simulate",
    "scores",
    "extrapolation_scores",
    "CartPendulumFit",
    "identify_cart_pendulum",
    "EquationError",
    "equation_error",
    "DERIVATIVE_CUTOFF_HZ",
    "FIT_HORIZON_S",
    "AHEAD_S",
    "SIMULATION_S",
    "COULOMB_VELOCITY_M_S",
    "MAX_STEP_S",
    "PLAUSIBLE_FACTOR",
]

#: Cut-off [Hz] of the zero-phase low-pass before differentiating the positions: well above the
#: pendulum's 1.1 Hz and the swing-up's content, well below the 50 Hz Nyquist rate of a 10 ms
#: log, where the encoders' steps (22.7 um, 1.5 mrad) dominate the differences.
DERIVATIVE_CUTOFF_HZ = 10.0
#: Length [s] of each prediction window of the fit: 0.2 s, 20 steps at 10 ms. On the shipped runs,
#: each fitted alone and scored on the other, 0.2 s windows met every target where 0.1 s windows
#: missed the free-simulation targets by up to 1.2 points; 0.4 s windows scored the 2 s
#: simulation of x lower again.
FIT_HORIZON_S = 0.2
#: Horizon [s] of the scored prediction: 0.1 s, 10 steps at 10 ms.
AHEAD_S = 0.1
#: Length [s] of the free simulation that is scored.
SIMULATION_S = 2.0
#: Prediction windows start this often [s], and the fit compares each window's positions this
#: often: every sample of a log at 100 Hz or slower (the real rig's), every tenth at 1 kHz, so
#: that the fit's time and memory grow with a log's duration, not with its sampling rate.
WINDOW_SPACING_S = 0.01
#: Most prediction windows of one run: a longer run's windows start further apart (memory stays
#: bounded; at 100 Hz, runs up to 20 s use every sample).
MAX_WINDOWS = 2000
#: Velocity [m/s] that softens the Coulomb force's sign, ``tanh(v / v0)``: about four encoder
#: counts per 10 ms sample.
COULOMB_VELOCITY_M_S = 0.01
#: Longest Runge-Kutta step [s]: 4 steps per 10 ms period.
MAX_STEP_S = 2.5e-3
#: Largest step-to-step change of the angle [rad] that an unwrapped log can show.
_WRAP_JUMP = 3.0


def filtered_derivative(h: float, y, cutoff_hz: float = DERIVATIVE_CUTOFF_HZ):
    """``(y_f, dy_f/dt)``: ``y`` low-passed without phase lag (second-order Butterworth at
    ``cutoff_hz``, forwards and backwards) and its central-difference derivative.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.identification.cart_pendulum import filtered_derivative
    >>> t = np.arange(0.0, 2.0, 0.01)
    >>> y_f, dy = filtered_derivative(0.01, np.sin(2 * np.pi * t))  # 1 Hz, well below 10 Hz
    >>> round(float(dy[100]), 2), round(2 * np.pi, 2)  # the slope at t = 1 s
    (6.28, 6.28)
    """
    h = validation.positive("h", h)
    cutoff_hz = validation.positive("cutoff_hz", cutoff_hz)
    y = np.asarray(y, dtype=float)
    b, a = signal.butter(2, min(2.0 * h * cutoff_hz, 0.99))
    yf = signal.filtfilt(
        b, a, y, padtype="odd", padlen=min(3 * max(len(a), len(b)) * 10, y.size - 1)
    )
    return yf, np.gradient(yf, h)


@dataclass(frozen=True)
class Run:
    """One logged run, ready for fitting: positions as logged, velocities filtered.

    Examples
    --------
    >>> from pathlib import Path
    >>> import coop
    >>> from coop.identification import cart_pendulum
    >>> root = Path(coop.__file__).resolve().parents[1]
    >>> real = root / "data" / "real" / "ip02_dfki" / "converted"
    >>> run = cart_pendulum.read_run(real / "167332dirtran.csv")  # a real rig's closed-loop run
    >>> round(run.h, 9), run.state.shape
    (0.01, (4, 518))
    """

    name: str
    h: float
    t: np.ndarray
    V: np.ndarray
    x: np.ndarray
    alpha: np.ndarray
    v: np.ndarray
    omega: np.ndarray
    sheet: str | None = None  # the parameter set the log's sidecar names for its rig
    max_windows: int = MAX_WINDOWS  # fewer for a stretch between gaps: its share of its log's

    @property
    def state(self) -> np.ndarray:
        """The measured state ``[x_c, alpha, x_c', alpha']`` at every sample, ``(4, n)``."""
        return np.array([self.x, self.alpha, self.v, self.omega])


def read_run(path, cutoff_hz: float = DERIVATIVE_CUTOFF_HZ) -> Run:
    """Read an IP02 run (columns ``time_s, voltage_V, cart_position_m, pendulum_angle_rad``,
    checked by :func:`coop.identification.logs.read`) and filter its velocities.

    Raises
    ------
    InputError
        Naming the file: the log's own defects, sampling that is not uniform (within 10 %), a
        jump of the angle of more than 3 rad between samples that is not a wrap of one turn
        (an angle in degrees, or a glitch), or fewer samples than the
        free simulation and one prediction window need, or a run in which neither the cart nor the
        pendulum moves.

    Examples
    --------
    >>> from pathlib import Path
    >>> import coop
    >>> from coop.identification import cart_pendulum
    >>> root = Path(coop.__file__).resolve().parents[1]
    >>> real = root / "data" / "real" / "ip02_dfki" / "converted"
    >>> run = cart_pendulum.read_run(real / "167332dirtran.csv")  # a real rig's closed-loop run
    >>> run.name, run.t.size
    ('167332dirtran.csv', 518)
    """
    path = Path(path)
    return _run(logs.read(path, "ip02"), path.name, path, cutoff_hz)


def _need(h: float) -> int:
    """Fewest samples of a run: the free simulation's and four prediction windows."""
    return max(int(round(SIMULATION_S / h)) + 1, 4 * _steps(FIT_HORIZON_S, h))


def _still(df) -> str | None:
    """Why the rows ``df`` hold nothing to identify, or ``None``: neither the cart nor the
    pendulum moves, or the pendulum swings on a cart that does not (its encoder not logged, or
    the cart locked: eqs. (3.1)-(3.2) have it free on its track)."""
    if np.ptp(df.cart_position_m) > 0:
        return None
    if np.ptp(df.pendulum_angle_rad) == 0:
        return "neither the cart nor the pendulum moves"
    return (
        "the pendulum swings but the cart's position is constant (its encoder not logged, or "
        "the cart locked? a locked-cart swing is identify pendulum's)"
    )


def _run(df, name: str, path: Path, cutoff_hz: float, max_windows: int = 0) -> Run:
    """:func:`read_run`'s checks and filtering of a log's rows ``df``, named ``name``."""
    t = df.time_s.to_numpy()
    h = logs.sample_period(t, name)
    if h >= 0.5 / cutoff_hz:
        raise InputError(
            f"{name}: time_s",
            f"a sampling period below {0.5 / cutoff_hz:g} s (the velocity filter's "
            f"{cutoff_hz:g} Hz corner must lie below the Nyquist frequency); is the time in ms?",
            f"one sample every {h:.6g} s",
        )
    alpha = df.pendulum_angle_rad.to_numpy()
    jumps = np.flatnonzero(np.abs(np.diff(alpha)) > _WRAP_JUMP)
    if jumps.size:
        raise InputError(
            f"{name}: pendulum_angle_rad",
            "an unwrapped angle in radians (one wrapped to one turn is unwrapped as read; an "
            "angle in degrees, or a glitch, shows as such a jump)",
            f"a jump of {alpha[jumps[0] + 1] - alpha[jumps[0]]:.3g} rad at data row "
            f"{int(df.index[jumps[0]]) + 2}",
        )
    if t.size < _need(h):
        raise InputError(
            f"{name}: time_s", f"at least {_need(h)} samples ({SIMULATION_S} s)", f"{t.size}"
        )
    x = df.cart_position_m.to_numpy()
    still = _still(df)
    if still:
        raise InputError(
            f"{name}: cart_position_m, pendulum_angle_rad", "a run in which the cart moves", still
        )
    _, v = filtered_derivative(h, x, cutoff_hz)
    _, omega = filtered_derivative(h, alpha, cutoff_hz)
    sheet = None
    side = logs.sidecar_path(path)
    if side.is_file():
        sheet = json.loads(side.read_text()).get("sheet")
    return Run(
        name,
        h,
        t,
        df.voltage_V.to_numpy(),
        x,
        alpha,
        v,
        omega,
        sheet if isinstance(sheet, str) else None,
        max_windows or MAX_WINDOWS,
    )


def read_runs(path, cutoff_hz: float = DERIVATIVE_CUTOFF_HZ) -> tuple[list[Run], dict]:
    """Read an IP02 log that may have gaps (:mod:`coop.identification.gaps`: dropped samples,
    missing values) as the runs between them, each filtered on its own so that no window or
    filter reaches across a gap. A log without gaps is :func:`read_run`'s one run.

    Returns
    -------
    runs : list of Run
        Named ``"LOG rows FIRST-LAST"`` (data rows, 1-based) when the log has gaps. Together
        they start at most :data:`MAX_WINDOWS` prediction windows, as one run does.
    gaps : dict
        ``{}`` for a log without gaps, else :func:`coop.identification.gaps.report`: the rows
        used and the stretches left out (too short for a run, or motionless), with the reason.

    Raises
    ------
    InputError
        As :func:`read_run` does for each stretch it keeps; naming the file when no stretch
        between its gaps is long enough for a run.

    Examples
    --------
    >>> from pathlib import Path
    >>> import coop
    >>> from coop.identification import cart_pendulum
    >>> root = Path(coop.__file__).resolve().parents[1]
    >>> real = root / "data" / "real" / "ip02_dfki" / "converted"
    >>> runs, gaps = cart_pendulum.read_runs(real / "167332dirtran.csv")  # no gap in this one
    >>> [run.name for run in runs], gaps
    (['167332dirtran.csv'], {})
    """
    path = Path(path)

    def unusable(part) -> str | None:
        need = _need(float(np.median(np.diff(part.time_s.to_numpy()))))
        if len(part) < need:
            return f"fewer than the {need} samples of a run ({SIMULATION_S} s)"
        return _still(part)

    parts, report = gaps.split(
        path, "ip02", unusable, f"of at least {SIMULATION_S} s in which the rig moves"
    )
    used = sum(len(part) for _, part in parts)
    runs = [
        _run(part, name, path, cutoff_hz, max(1, MAX_WINDOWS * len(part) // used))
        for name, part in parts
    ]
    return runs, report


@dataclass(frozen=True)
class Combinations:
    """The six quantities the logs determine (with ``Aeq`` held), in SI units.

    Examples
    --------
    >>> from coop.identification.cart_pendulum import Combinations
    >>> from coop.plants.ip02 import parameter_set
    >>> c = Combinations.of(parameter_set("identified"))
    >>> round(c.M, 3), round(c.Mp_lp, 6)  # Mp + Meq, Mp lp
    (1.387, 0.075946)
    """

    M: float  # Mp + Meq [kg]
    Beq: float  # [kg/s], back-EMF included (the model is driven by voltage)
    coulomb_N: float  # Fc [N]
    Mp_lp: float  # [kg m]
    J: float  # Mp lp^2 + Jp [kg m^2], the pendulum's inertia about its pivot
    Bp: float  # [N m s/rad]

    NAMES = ("M", "Beq", "coulomb_N", "Mp_lp", "J", "Bp")

    @classmethod
    def of(cls, p: IP02Parameters, coulomb_N: float = 0.0) -> "Combinations":
        """The combinations of a full parameter set."""
        return cls(p.Mp + p.Meq, p.Beq, coulomb_N, p.Mp * p.lp, p.Mp * p.lp**2 + p.Jp, p.Bp)

    def vector(self) -> np.ndarray:
        return np.array([getattr(self, n) for n in self.NAMES])

    def natural_frequency(self, g: float) -> float:
        """The small-oscillation frequency about hanging with the cart locked, eq. (3.20):
        ``omega_n = sqrt(Mp lp g / J)`` [rad/s]."""
        return math.sqrt(self.Mp_lp * g / self.J)

    def parameters(self, Aeq: float, g: float, hold: str, value: float) -> IP02Parameters:
        """The thesis's parameters, with ``hold`` (``"lp"`` or ``"Mp"``) fixed at ``value``.

        Raises
        ------
        ImplausibleModel
            If ``Meq`` or ``Jp`` comes out negative (the held value cannot be this rig's).
        """
        if hold == "lp":
            lp, Mp = value, self.Mp_lp / value
        elif hold == "Mp":
            Mp, lp = value, self.Mp_lp / value
        else:
            raise InputError("hold", "'lp' or 'Mp'", repr(hold))
        Meq, Jp = self.M - Mp, self.J - Mp * lp**2
        if Meq <= 0:
            raise ImplausibleModel(
                "Meq",
                f"{Meq:.4g} kg",
                f"with {hold} held at {value:g} the pendulum outweighs the cart "
                f"(M = {self.M:.4g} kg); check {hold} and the logs' units",
            )
        if Jp < 0:
            raise ImplausibleModel(
                "Jp",
                f"{Jp:.4g} kg m^2 (< 0)",
                f"with {hold} held at {value:g}, Mp lp^2 = {Mp * lp**2:.4g} exceeds the "
                f"identified pivot inertia J = {self.J:.4g}; hold the other quantity "
                f"(--hold {'Mp' if hold == 'lp' else 'lp'}) or check {hold}",
            )
        return IP02Parameters(
            Mp=Mp,
            lp=lp,
            Jp=Jp,
            Bp=self.Bp,
            Meq=Meq,
            Beq=self.Beq,
            Aeq=Aeq,
            g=g,
            name="identified (closed loop)",
        )


def _model(c: Combinations, Aeq: float, g: float) -> IP02Parameters | None:
    """A parameter set with the same combinations, for the dynamics: ``Jp = 0``,
    ``lp = J / (Mp lp)``, ``Mp = (Mp lp)^2 / J`` leave ``Mp lp``, ``Mp lp^2 + Jp`` and ``Mp + Meq``
    as they are. ``None`` where no rigid body has them (``M J <= (Mp lp)^2``: the mass matrix of
    eqs. 3.1-3.2 would be singular), as at some trial points of the fit."""
    if not c.M * c.J > c.Mp_lp**2:
        return None
    Mp = c.Mp_lp**2 / c.J
    return IP02Parameters(
        Mp=Mp, lp=c.J / c.Mp_lp, Jp=0.0, Bp=c.Bp, Meq=c.M - Mp, Beq=c.Beq, Aeq=Aeq, g=g
    )


def _rhs(p: IP02Parameters, coulomb_N: float, s: np.ndarray, V) -> np.ndarray:
    """``ds/dt`` for states ``s = [x_c, alpha, x_c', alpha']`` (``(4, n)``) and voltages ``V``:
    eqs. (3.1)-(3.2) through :func:`coop.plants.ip02.accelerations`, in ``theta = alpha + pi``."""
    x, alpha, v, w = s
    force = p.Aeq * V - coulomb_N * np.tanh(v / COULOMB_VELOCITY_M_S)
    xdd, add = accelerations(p, np.array([x, alpha + math.pi, v, w]), force)
    return np.array([v, w, xdd, add])


def _steps(seconds: float, h: float) -> int:
    """A horizon in sampling periods (at least one)."""
    return max(1, int(round(seconds / h)))


def simulate(c: Combinations, Aeq: float, g: float, s0, V, h: float) -> np.ndarray:
    """Simulate eqs. (3.1)-(3.2) from states ``s0`` (``(4, n)``: ``n`` runs at once) with the
    voltages ``V`` (``(k, n)``) held over each period ``h``. Returns ``(k + 1, 4, n)``, the
    initial state first (fourth-order Runge-Kutta, steps of at most :data:`MAX_STEP_S`); all
    ``NaN`` for
    combinations that no rigid body has.

    Examples
    --------
    The hanging pendulum at rest (``alpha = 0``) stays at rest without voltage:

    >>> import numpy as np
    >>> from coop.identification.cart_pendulum import Combinations, simulate
    >>> from coop.plants.ip02 import parameter_set
    >>> c = Combinations.of(parameter_set("identified"))
    >>> s = simulate(c, 1.0274, 9.81, np.zeros((4, 1)), np.zeros((5, 1)), 0.01)
    >>> s.shape, bool(np.abs(s).max() < 1e-12)
    ((6, 4, 1), True)
    """
    s = np.array(s0, dtype=float)
    V = np.asarray(V, dtype=float)
    out = np.full((V.shape[0] + 1,) + s.shape, np.nan)
    out[0] = s
    p = _model(c, Aeq, g)
    if p is None:
        return out
    substeps = max(1, math.ceil(h / MAX_STEP_S - 1e-9))
    dt = h / substeps
    with np.errstate(all="ignore"):
        for k in range(V.shape[0]):
            u = V[k]
            for _ in range(substeps):
                k1 = _rhs(p, c.coulomb_N, s, u)
                k2 = _rhs(p, c.coulomb_N, s + 0.5 * dt * k1, u)
                k3 = _rhs(p, c.coulomb_N, s + 0.5 * dt * k2, u)
                k4 = _rhs(p, c.coulomb_N, s + dt * k3, u)
                s = s + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            out[k + 1] = s
    return out


def _windows(run: Run, k: int):
    """The ``k``-step windows of a run, starting every :data:`WINDOW_SPACING_S` (at most
    :data:`MAX_WINDOWS` of them): start states ``(4, n)``, voltages ``(k, n)``, and the measured
    positions ``(2, k + 1, n)``."""
    count = run.t.size - k
    stride = max(_steps(WINDOW_SPACING_S, run.h), -(-count // run.max_windows))
    starts = np.arange(0, count, stride)
    idx = starts[None, :] + np.arange(k + 1)[:, None]
    return run.state[:, starts], run.V[idx[:-1]], np.array([run.x[idx], run.alpha[idx]])


def _simulate_many(c: Combinations, Aeq: float, g: float, items) -> list[np.ndarray]:
    """:func:`simulate` for each ``(s0, V, h)`` of ``items``, in one call for all those of one
    period and horizon (a log split at its gaps is many runs: a call per run made its fit 5
    times as slow, ``benchmarks/long_logs.py --gap-every 3``). Each column simulates alone, so
    each result is what its own call gives; periods equal to 9 digits are one (a stretch's
    median step differs from its neighbour's in the last bits of the timestamps) and simulate
    with the first one's."""
    out, batches = [None] * len(items), {}
    for i, (_, V, h) in enumerate(items):
        batches.setdefault((float(f"{h:.9g}"), V.shape[0]), []).append(i)
    for idx in batches.values():
        S = simulate(
            c,
            Aeq,
            g,
            np.hstack([items[i][0] for i in idx]),
            np.hstack([items[i][1] for i in idx]),
            items[idx[0]][2],
        )
        edges = np.cumsum([0] + [items[i][0].shape[1] for i in idx])
        for i, lo, hi in zip(idx, edges[:-1], edges[1:]):
            out[i] = S[:, :, lo:hi]
    return out


def _score_row(name: str, role: str, sim_x, sim_a, ahead_x, ahead_a) -> dict:
    return {
        "log": name,
        "role": role,
        "x_sim_percent": sim_x,
        "theta_sim_percent": sim_a,
        "x_ahead_percent": ahead_x,
        "theta_ahead_percent": ahead_a,
    }


def scores(c: Combinations, Aeq: float, g: float, run: Run, role: str = "validate") -> dict:
    """The fits of a model on one run: a :data:`SIMULATION_S` free simulation from the first
    sample (``x_sim_percent``, ``theta_sim_percent``) and the change predicted :data:`AHEAD_S`
    ahead from every sample (``x_ahead_percent``, ``theta_ahead_percent``), each by
    :func:`~coop.identification.criteria.fit_percent` (``None`` where the model diverged, or
    where the measured signal does not vary over the window and the fit is undefined).

    Examples
    --------
    >>> from pathlib import Path
    >>> import coop
    >>> from coop.identification import cart_pendulum
    >>> root = Path(coop.__file__).resolve().parents[1]
    >>> real = root / "data" / "real" / "ip02_dfki" / "converted"
    >>> run = cart_pendulum.read_run(real / "167332dirtran.csv")  # a real rig's closed-loop run
    >>> c = cart_pendulum.Combinations.of(coop.plants.ip02.parameter_set("identified"))
    >>> sorted(cart_pendulum.scores(c, 1.0274, 9.81, run))  # another rig's parameters: a poor fit
    ['log', 'role', 'theta_ahead_percent', 'theta_sim_percent', 'x_ahead_percent', 'x_sim_percent']
    """
    return _scores(c, Aeq, g, [run], role)[0]


def _scores(c: Combinations, Aeq: float, g: float, runs, role: str) -> list[dict]:
    """:func:`scores` of each of ``runs``, simulated together (:func:`_simulate_many`)."""
    items, measured = [], []
    for run in runs:
        n = _steps(SIMULATION_S, run.h)
        s0, V, Y = _windows(run, _steps(AHEAD_S, run.h))
        items += [(run.state[:, :1], run.V[:n, None], run.h), (s0, V, run.h)]
        measured.append((n, Y))
    sims = _simulate_many(c, Aeq, g, items)
    rows = []
    for run, (n, meas), free, S in zip(runs, measured, sims[::2], sims[1::2]):
        pred = np.array([S[:, 0], S[:, 1]])
        change_hat, change = pred[:, -1] - meas[:, 0], meas[:, -1] - meas[:, 0]
        rows.append(
            _score_row(
                run.name,
                role,
                _fit(run.x[: n + 1], free[:, 0, 0]),
                _fit(run.alpha[: n + 1], free[:, 1, 0]),
                _fit(change[0], change_hat[0]),
                _fit(change[1], change_hat[1]),
            )
        )
    return rows


def extrapolation_scores(run: Run, role: str = "validate") -> dict:
    """The same scores as :func:`scores` for the naive baseline: each position moves on at its
    current (filtered) velocity.

    Examples
    --------
    >>> from pathlib import Path
    >>> import coop
    >>> from coop.identification import cart_pendulum
    >>> root = Path(coop.__file__).resolve().parents[1]
    >>> real = root / "data" / "real" / "ip02_dfki" / "converted"
    >>> run = cart_pendulum.read_run(real / "167332dirtran.csv")  # a real rig's closed-loop run
    >>> round(cart_pendulum.extrapolation_scores(run)["theta_ahead_percent"], 1)
    72.5
    """
    n = _steps(SIMULATION_S, run.h)
    tau = np.arange(n + 1) * run.h
    k = _steps(AHEAD_S, run.h)
    change = np.array([run.x[k:] - run.x[:-k], run.alpha[k:] - run.alpha[:-k]])
    change_hat = np.array([run.v[:-k], run.omega[:-k]]) * k * run.h
    return _score_row(
        run.name,
        role,
        _fit(run.x[: n + 1], run.x[0] + run.v[0] * tau),
        _fit(run.alpha[: n + 1], run.alpha[0] + run.omega[0] * tau),
        _fit(change[0], change_hat[0]),
        _fit(change[1], change_hat[1]),
    )


def _fit(y, y_hat) -> float | None:
    """:func:`fit_percent`, or ``None`` where the model's output diverged (not finite) or the
    measured signal does not vary over the window (a rig at rest when the log starts, a pendulum
    that never swings: the fit is undefined there, and the other scores still judge the run)."""
    y_hat = np.asarray(y_hat, float)
    if not np.all(np.isfinite(y_hat)) or np.ptp(y) == 0:
        return None
    return fit_percent(y, y_hat)


@dataclass(frozen=True)
class CartPendulumFit:
    """The IP02 identified from logged runs, with its scores and the baselines'.

    Examples
    --------
    See :func:`identify_cart_pendulum`.
    """

    parameters: IP02Parameters
    coulomb_N: float
    combinations: Combinations
    held: dict  # {"Aeq": value, "lp" or "Mp": value}
    sheet: IP02Parameters
    natural_frequency_rad_s: float
    # [{log, role, x_sim_percent, theta_sim_percent, x_ahead_percent, theta_ahead_percent}]
    fits: list
    baselines: dict  # {"sheet": [...], "extrapolation": [...]}
    residual: float  # RMS of the scaled training residuals
    settings: dict = field(default_factory=dict)
    partial: bool = False  # Ctrl-C stopped the fit: the best point it had evaluated
    gaps: dict = field(default_factory=dict)  # logs split at their gaps: gaps.report of each

    def to_dict(self) -> dict:
        """The ``python -m coop identify ip02 --json`` object."""
        p = self.parameters
        c = self.combinations
        return {
            "parameters": {
                "Mp": p.Mp,
                "lp": p.lp,
                "Jp": p.Jp,
                "Bp": p.Bp,
                "Meq": p.Meq,
                "Beq": p.Beq,
                "Aeq": p.Aeq,
                "coulomb_N": self.coulomb_N,
            },
            "natural_frequency_rad_s": self.natural_frequency_rad_s,
            "fit": list(self.fits),
            "baselines": {k: list(v) for k, v in self.baselines.items()},
            "held": dict(self.held),
            "combinations": {n: getattr(c, n) for n in Combinations.NAMES},
            "sheet": {
                "name": self.sheet.name,
                "Mp": self.sheet.Mp,
                "lp": self.sheet.lp,
                "Jp": self.sheet.Jp,
                "Bp": self.sheet.Bp,
                "Meq": self.sheet.Meq,
                "Beq": self.sheet.Beq,
                "Aeq": self.sheet.Aeq,
                "natural_frequency_rad_s": Combinations.of(self.sheet).natural_frequency(
                    self.sheet.g
                ),
            },
            "residual": self.residual,
            "settings": dict(self.settings),
            "partial": self.partial,
            "gaps": dict(self.gaps),
        }


#: How far [factor] an identified mass, inertia or coupling may lie from the sheet's before the
#: result is refused as implausible (the coupling of the real logs is 2.2 times the sheet's).
PLAUSIBLE_FACTOR = 10.0


def _plausible(c: Combinations, sheet: Combinations) -> None:
    """Refuse masses, inertias, couplings and damping far from the sheet's: a unit (mm, degrees)
    or a sign (of the voltage, of the angle) that differs from the log format's."""
    for name, unit in (("M", "kg"), ("Mp_lp", "kg m"), ("J", "kg m^2"), ("Beq", "kg/s")):
        near_sheet(
            name,
            getattr(c, name),
            getattr(sheet, name),
            PLAUSIBLE_FACTOR,
            "check the logs' units (m, rad, V), the signs of the voltage and of the angle (from "
            "hanging, theta = alpha + pi), and that the sheet is this rig's",
            unit,
        )


def _as_runs(paths, cutoff_hz: float, split: dict) -> list[Run]:
    """The runs of ``paths`` (logs split at their gaps, :func:`read_runs`, or runs); the gap
    report of each log that was split goes into ``split``, by its name."""
    runs = []
    for p in paths:
        if isinstance(p, Run):
            runs.append(p)
            continue
        more, report = read_runs(p, cutoff_hz)
        runs += more
        if report:
            split[Path(p).name] = report
    return runs


def identify_cart_pendulum(
    train,
    validate=(),
    sheet: IP02Parameters | str | None = None,
    hold: str = "lp",
    held_value: float | None = None,
    fit_horizon_s: float = FIT_HORIZON_S,
    cutoff_hz: float = DERIVATIVE_CUTOFF_HZ,
    fixed: dict | None = None,
) -> CartPendulumFit:
    """Fit eqs. (3.1)-(3.2) with a Coulomb cart force to logged runs (see the module). A Ctrl-C
    during the fit returns the best point it had evaluated, scored and marked ``partial``;
    before the first evaluation the ``KeyboardInterrupt`` propagates.

    Parameters
    ----------
    train, validate : sequence of paths or :class:`Run`
        Runs to fit, and runs only to score.
    sheet : IP02Parameters or str, optional
        The manufacturer's parameters of the rig (a :func:`coop.plants.ip02.parameter_set` name
        or a set): the baseline model, the start of the fit, the held ``Aeq`` and ``g``, and the
        held ``lp`` or ``Mp``. Default: the set the first training log's sidecar names, else
        ``"quanser-sheet"`` (the thesis's long pendulum).
    hold : {"lp", "Mp"}
        The measured quantity that turns the identified coupling ``Mp lp`` into the thesis's
        names (see the module).
    held_value : float, optional
        Its value; default the sheet's.
    fit_horizon_s : float
        Length [s] of the fit's prediction windows (the scores' horizons are fixed:
        :data:`AHEAD_S`, :data:`SIMULATION_S`).
    cutoff_hz : float
        The velocity filter's cut-off (:func:`filtered_derivative`).
    fixed : dict, optional
        Combinations held at given values instead of fitted (``{"Mp_lp": 0.0226}``: names of
        :class:`Combinations`), to ask what the logs say with one of them imposed.

    Raises
    ------
    InputError
        Bad logs (naming the file and the column) or arguments.
    ImplausibleModel
        A derived parameter is impossible, or the model does not explain a training log (its
        predicted change fits below 50 %: units, sign convention or columns are likely wrong).

    Examples
    --------
    The thesis's method on a real rig's logs (DFKI's IP02, BSD-licensed, shipped in ``data/real``):
    fitted on one run, judged on another:

    >>> from pathlib import Path
    >>> import coop
    >>> from coop.identification import cart_pendulum
    >>> root = Path(coop.__file__).resolve().parents[1]
    >>> real = root / "data" / "real" / "ip02_dfki" / "converted"
    >>> run = cart_pendulum.read_run(real / "167332dirtran.csv")  # a real rig's closed-loop run
    >>> fit = cart_pendulum.identify_cart_pendulum([real / "167332dirtran.csv"],
    ...                                             [real / "167332rtcdist.csv"])
    >>> [f["role"] for f in fit.fits]
    ['train', 'validate']
    >>> fit.parameters.Meq > 0 and fit.parameters.Jp > 0
    True
    """
    fit_horizon_s = validation.positive("fit_horizon_s", fit_horizon_s)
    cutoff_hz = validation.positive("cutoff_hz", cutoff_hz)
    split = {}
    train = _as_runs(train, cutoff_hz, split)
    validate = _as_runs(validate, cutoff_hz, split)
    if not train:
        raise InputError("LOG", "at least one training log")
    if all(np.ptp(r.V) == 0 for r in train):
        raise InputError(  # V = 0: any scale of the combinations fits, the voltage sets it
            "voltage_V",
            "a voltage that changes in at least one training log (the parameters are found "
            "relative to Aeq through it)",
            f"a constant {train[0].V[0]:g} V in every one (the amplifier's input not logged?)",
        )
    if sheet is None:
        sheet = train[0].sheet or "quanser-sheet"
    if isinstance(sheet, str):
        sheet = parameter_set(sheet)
    if not isinstance(sheet, IP02Parameters):
        raise InputError("sheet", "an IP02Parameters or a parameter-set name", repr(sheet))
    if hold not in ("lp", "Mp"):
        raise InputError("hold", "'lp' or 'Mp'", repr(hold))
    from_sheet = held_value is None
    held_value = validation.positive(hold, getattr(sheet, hold) if from_sheet else held_value)
    Aeq, g = sheet.Aeq, sheet.g
    fixed = dict(fixed or {})
    unknown = sorted(set(fixed) - set(Combinations.NAMES))
    if unknown:
        raise InputError(f"fixed[{unknown[0]!r}]", f"one of {', '.join(Combinations.NAMES)}")
    start = Combinations.of(sheet, coulomb_N=0.5).vector()
    free = np.array([n not in fixed for n in Combinations.NAMES])
    for i, n in enumerate(Combinations.NAMES):
        if n in fixed:
            start[i] = (
                validation.positive(f"fixed[{n!r}]", fixed[n])
                if n not in ("coulomb_N", "Bp")
                else float(fixed[n])
            )

    def full(q):
        x = start.copy()
        x[free] = q
        return x

    x0 = start[free]
    spreads = {}
    for run in train:
        k = _steps(fit_horizon_s, run.h)
        spreads[run.name] = (
            np.std(run.x[k:] - run.x[:-k]) or 1.0,
            np.std(run.alpha[k:] - run.alpha[:-k]) or 1.0,
        )

    best = {}  # the lowest-cost point evaluated: what a Ctrl-C during the fit returns
    # the windows do not depend on the parameters: taken once (simulated together each time)
    windows = []
    for run in train:
        k, j = _steps(fit_horizon_s, run.h), _steps(WINDOW_SPACING_S, run.h)
        at = np.unique(np.r_[np.arange(j, k + 1, j), k])  # every WINDOW_SPACING_S, and k
        s0, V, meas = _windows(run, k)
        windows.append(((s0, V, run.h), meas, at, spreads[run.name]))

    def residuals(q):
        c = Combinations(*full(q))
        out = []
        sims = _simulate_many(c, Aeq, g, [w[0] for w in windows])
        for S, (_, meas, at, (sx, sa)) in zip(sims, windows):
            pred = np.array([S[:, 0], S[:, 1]])
            out += [
                ((pred[0, at] - meas[0, at]) / sx).ravel(),
                ((pred[1, at] - meas[1, at]) / sa).ravel(),
            ]
        r = np.concatenate(out)
        # a trial step into a diverging model is answered with a large, finite residual
        r = np.where(np.isfinite(r), np.clip(r, -1e6, 1e6), 1e6)
        if not best or r @ r < best["cost"]:
            best.update(cost=float(r @ r), q=np.array(q, float), size=r.size)
        return r

    lower = np.array([1e-3, 0.0, 0.0, 1e-5, 1e-6, 0.0])[free]
    upper = np.full(int(free.sum()), np.inf)
    partial = False
    try:
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore", RuntimeWarning)
            res = optimize.least_squares(
                residuals,
                np.clip(x0, lower + 1e-9, None),
                bounds=(lower, upper),
                x_scale=np.maximum(np.abs(x0), np.array([0.1, 1.0, 0.1, 1e-3, 1e-4, 1e-3])[free]),
                method="trf",
                max_nfev=200,
            )
    except KeyboardInterrupt:
        if not best:
            raise
        partial = True
    else:
        if not res.success and res.status <= 0:
            raise ImplausibleModel("the fit", "without converging", res.message)
    c = Combinations(*full(best["q"] if partial else res.x))
    residual = (
        np.sqrt(best["cost"] / best["size"]) if partial else np.sqrt(2 * res.cost / res.fun.size)
    )
    fits = _scores(c, Aeq, g, train, "train") + _scores(c, Aeq, g, validate, "validate")
    for row in fits[: len(train)]:
        ahead = [row[k] for k in ("x_ahead_percent", "theta_ahead_percent") if row[k] is not None]
        worst = min(ahead, default=-np.inf)  # no defined score: the model diverged on this log
        if worst < 50.0:
            raise ImplausibleModel(
                f"the fit of {row['log']}",
                f"{worst:.3g} % on the predicted change",
                "the model does not explain this log: check the units (m, rad, V), "
                "that the angle is from the hanging position, and the column order"
                + (" (the fit was interrupted before it converged)" if partial else ""),
            )
    _plausible(c, Combinations.of(sheet))
    try:
        parameters = c.parameters(Aeq, g, hold, held_value)
    except ImplausibleModel as exc:
        if not from_sheet:
            raise
        raise ImplausibleModel(
            exc.what,
            exc.value,
            f"{exc.cause} ({hold} came from the sheet {sheet.name}; is it this rig's? --sheet)",
        ) from None
    sheet_c = Combinations.of(sheet)
    baselines = {
        "sheet": _scores(sheet_c, Aeq, g, train, "train")
        + _scores(sheet_c, Aeq, g, validate, "validate"),
        "extrapolation": [
            extrapolation_scores(r, role)
            for role, group in (("train", train), ("validate", validate))
            for r in group
        ],
    }
    return CartPendulumFit(
        parameters,
        c.coulomb_N,
        c,
        {"Aeq": Aeq, hold: held_value},
        sheet,
        c.natural_frequency(g),
        fits,
        baselines,
        float(residual),
        {
            "fit_horizon_s": fit_horizon_s,
            "ahead_s": AHEAD_S,
            "cutoff_hz": cutoff_hz,
            "simulation_s": SIMULATION_S,
            "coulomb_velocity_m_s": COULOMB_VELOCITY_M_S,
            "fixed": fixed,
        },
        partial,
        split,
    )


@dataclass(frozen=True)
class EquationError:
    """Eqs. (3.1) and (3.2) fitted one at a time, by linear least squares on filtered
    accelerations (:func:`equation_error`): a diagnostic of *which* term of the model a
    parameter absorbs, not an identification (the accelerations are twice-differentiated
    positions, and the fit does not simulate).

    Examples
    --------
    See :func:`equation_error`.
    """

    omega_n: float  # sqrt(Mp lp g / J) from eq. (3.2)'s gravity term [rad/s]
    coupling_ratio: (
        float  # eq. (3.2)'s coupling Mp lp / J over its gravity term's Mp lp g / J, times g
    )
    M: float  # eq. (3.1): Mp + Meq [kg]
    Beq: float  # [kg/s]
    coulomb_N: float  # [N]
    tangential_Mp_lp: float  # the coefficient of cos(theta) theta'' in eq. (3.1) [kg m]
    centripetal_Mp_lp: float  # the coefficient of sin(theta) theta'^2 in eq. (3.1) [kg m]


def equation_error(run: Run, Aeq: float, cutoff_hz: float = DERIVATIVE_CUTOFF_HZ) -> EquationError:
    """Fit each equation of the model alone, with every term's coefficient free.

    Eq. (3.2) divided by the pivot inertia, ``alpha'' = -w2 sin(alpha) - beta alpha' - gamma
    cos(alpha) x_c''``, gives ``omega_n = sqrt(w2)`` and ``coupling_ratio = gamma g / w2``, which
    the rigid pendulum makes 1 (the same ``Mp lp`` multiplies gravity and the cart's
    acceleration; a wrong cart-position scale would show here). Eq. (3.1) with its two reaction
    terms apart, ``M x_c'' + Beq x_c' + Fc tanh(x_c'/v0) + c1 cos(alpha) alpha'' - c2 sin(alpha)
    alpha'^2 = Aeq Vm``, gives ``c1`` (tangential) and ``c2`` (centripetal), each ``Mp lp`` for the
    rigid pendulum. Accelerations come from positions low-passed at ``cutoff_hz`` without phase
    lag; ten samples at each end are dropped.

    Examples
    --------
    >>> from pathlib import Path
    >>> import coop
    >>> from coop.identification import cart_pendulum
    >>> root = Path(coop.__file__).resolve().parents[1]
    >>> real = root / "data" / "real" / "ip02_dfki" / "converted"
    >>> run = cart_pendulum.read_run(real / "167332dirtran.csv")  # a real rig's closed-loop run
    >>> e = cart_pendulum.equation_error(run, 1.7235)
    >>> e.omega_n > 0
    True
    """
    Aeq = validation.positive("Aeq", Aeq)
    _, v = filtered_derivative(run.h, run.x, cutoff_hz)
    alpha, w = filtered_derivative(run.h, run.alpha, cutoff_hz)
    xdd, add = np.gradient(v, run.h), np.gradient(w, run.h)
    keep = slice(10, -10)
    pend = np.column_stack([-np.sin(alpha), -w, -np.cos(alpha) * xdd])[keep]
    (w2, _, gamma), *_ = np.linalg.lstsq(pend, add[keep], rcond=None)
    cart = np.column_stack(
        [xdd, v, np.tanh(v / COULOMB_VELOCITY_M_S), np.cos(alpha) * add, -np.sin(alpha) * w**2]
    )[keep]
    (M, B, Fc, c1, c2), *_ = np.linalg.lstsq(cart, Aeq * run.V[keep], rcond=None)
    if not w2 > 0:
        raise ImplausibleModel(
            f"the pendulum equation of {run.name}",
            f"omega_n^2 = {w2:.3g}",
            "no restoring gravity torque: check the angle's zero (hanging) and sign",
        )
    return EquationError(
        float(math.sqrt(w2)),
        float(gamma * 9.81 / w2),
        float(M),
        float(B),
        float(Fc),
        float(c1),
        float(c2),
    )
