"""Identification of the IP02 from logged data (thesis section 3.1.1, eqs. 3.13-3.29).

Car/motor (pendulum removed, eq. 3.13): each step log gives the gain
``kappa_0 = Aeq/Beq`` and time constant ``tau = Meq/Beq`` of eq. (3.14)-(3.15),
by the thesis's 63 % method and by a least-squares fit of the position; runs
with an added mass ``Mk`` give ``tau'`` (3.17), and eq. (3.18) gives
``Beq, Meq, Aeq``.

Pendulum (car locked, eq. 3.19): the damped frequency from the spacing of the
extrema (3.25), the damping from the logarithmic decrement (3.28), then
``Jp`` and ``Bp`` from (3.29).

Two refinements beyond the thesis are offered, each as a separate ``method``,
because the logs contain what the linear models omit:

* ``"coulomb"`` (car): a constant Coulomb force lowers every steady-state
  velocity by the same ``Fc/Beq`` but leaves ``tau`` unchanged, so the gain is
  the *slope* of steady-state velocity against step amplitude (a line fitted
  through all runs), not the mean of per-run ratios;
* ``"corrected"`` (pendulum): each half-period is corrected for the
  large-amplitude lengthening of a nonlinear pendulum (factor ``2K(k)/pi``,
  ``k = sin(A/2)``), and successive amplitudes are fitted by
  ``A[i+1] = r A[i] - b``: ``r`` is the viscous ratio ``exp(-pi/tg(phi))`` of
  eq. (3.27), ``b`` the Coulomb drop per half swing. The amplitudes are measured from the
  angle the pendulum rests at, estimated from the extrema, so that an encoder zeroed a little
  off the bottom (common on a real rig) does not read as damping.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
from scipy import optimize, special

from coop import validation
from coop.errors import ImplausibleModel, InputError
from coop.identification import gaps
from coop.identification.criteria import near_sheet
from coop.plants.ip02 import pendulum_from_frequency

__all__ = [
    "CAR_METHODS",
    "PENDULUM_METHODS",
    "velocity",
    "detect_step",
    "StepFit",
    "fit_step",
    "fit_step_log",
    "CarIdentification",
    "identify_car",
    "extrema",
    "PendulumIdentification",
    "identify_pendulum",
    "identify_pendulum_log",
    "PLAUSIBLE_FACTOR",
]

CAR_METHODS = ("thesis", "coulomb")
PENDULUM_METHODS = ("thesis", "corrected")


def velocity(t: np.ndarray, x: np.ndarray, window_s: float = 0.01) -> np.ndarray:
    """Velocity from an encoder position by a central difference over ``window_s``.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.identification import thesis_ip02
    >>> t = np.arange(0.0, 3.0, 0.001)
    >>> V = np.where(t >= 0.5, 2.0, 0.0)  # a 2 V step at 0.5 s
    >>> s = np.clip(t - 0.5, 0.0, None)
    >>> x = 0.2 * (s - 0.2 * (1 - np.exp(-s / 0.2)))  # eq. (3.16): v_ss = 0.2 m/s, tau = 0.2 s
    >>> round(float(thesis_ip02.velocity(t, x)[-1]), 4)  # the steady state, 0.2 m/s
    0.2
    """
    dt = float(np.median(np.diff(t)))
    k = max(1, int(round(window_s / dt / 2)))
    v = np.empty_like(x)
    v[k:-k] = (x[2 * k :] - x[: -2 * k]) / (t[2 * k :] - t[: -2 * k])
    v[:k] = v[k]
    v[-k:] = v[-k - 1]
    return v


def detect_step(t: np.ndarray, V: np.ndarray, name: str = "log") -> tuple[float, float]:
    """Step instant and amplitude from the ``voltage_V`` column (where it changes).

    Examples
    --------
    >>> import numpy as np
    >>> from coop.identification import thesis_ip02
    >>> t = np.arange(0.0, 3.0, 0.001)
    >>> V = np.where(t >= 0.5, 2.0, 0.0)  # a 2 V step at 0.5 s
    >>> s = np.clip(t - 0.5, 0.0, None)
    >>> x = 0.2 * (s - 0.2 * (1 - np.exp(-s / 0.2)))  # eq. (3.16): v_ss = 0.2 m/s, tau = 0.2 s
    >>> thesis_ip02.detect_step(t, V)
    (0.5, 2.0)
    """
    dev = np.abs(V - V[0])
    if dev.max() <= 0:
        raise InputError(f"{name}: column voltage_V", "a voltage step", "a constant voltage")
    k = int(np.flatnonzero(dev > 0.5 * dev.max())[0])
    # the step lasts while the voltage stays near its first value (a step may end before the log)
    away = np.flatnonzero(np.abs(V[k:] - V[k]) > 0.5 * dev.max())
    held = V[k : k + int(away[0])] if away.size else V[k:]
    return float(t[k]), float(np.median(held) - np.median(V[:k]) if k > 0 else np.median(held))


@dataclass(frozen=True)
class StepFit:
    """First-order fit (3.14) of one step log.

    ``gain`` is ``v_ss / amplitude`` (kappa_0 of eq. 3.15), ``tau`` the time constant.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.identification import thesis_ip02
    >>> t = np.arange(0.0, 3.0, 0.001)
    >>> V = np.where(t >= 0.5, 2.0, 0.0)  # a 2 V step at 0.5 s
    >>> s = np.clip(t - 0.5, 0.0, None)
    >>> x = 0.2 * (s - 0.2 * (1 - np.exp(-s / 0.2)))  # eq. (3.16): v_ss = 0.2 m/s, tau = 0.2 s
    >>> fit = thesis_ip02.fit_step(t, x, V)
    >>> fit.amplitude, round(fit.gain, 6)  # kappa_0 = v_ss / amplitude
    (2.0, 0.1)
    """

    file: str
    amplitude: float
    t_step: float
    v_ss: float
    tau: float
    method: str
    rows_left_out: int = 0  # rows of the log with a missing value (fit_step_log leaves them out)

    @property
    def gain(self) -> float:
        return self.v_ss / self.amplitude


def fit_step(t, x, V, method: str = "least-squares", name: str = "log") -> StepFit:
    """Fit eq. (3.16) to one step log.

    ``method="63%"``: the thesis's two steps (steady state from the last 15 % of
    the record, ``tau`` where the velocity first reaches 63.2 % of it).
    ``method="least-squares"`` (the default, as on the command line): the position after the
    step is fitted by ``x0 + v_ss (s - tau (1 - exp(-s/tau)))``, ``s = t - t_step``, which uses
    the whole record and needs no differentiation.

    Examples
    --------
    Round trip through a noise-free step of known ``v_ss`` and ``tau``:

    >>> import numpy as np
    >>> from coop.identification import thesis_ip02
    >>> t = np.arange(0.0, 3.0, 0.001)
    >>> V = np.where(t >= 0.5, 2.0, 0.0)  # a 2 V step at 0.5 s
    >>> s = np.clip(t - 0.5, 0.0, None)
    >>> x = 0.2 * (s - 0.2 * (1 - np.exp(-s / 0.2)))  # eq. (3.16): v_ss = 0.2 m/s, tau = 0.2 s
    >>> fit = thesis_ip02.fit_step(t, x, V)
    >>> round(fit.v_ss, 6), round(fit.tau, 6)
    (0.2, 0.2)
    """
    t, x, V = (np.asarray(a, dtype=float) for a in (t, x, V))
    t_step, amp = detect_step(t, V, name)
    # a step that ends before the log does (the handout's steps, which must stop before the end
    # of the track) is fitted while it is applied
    ends = np.flatnonzero((t > t_step) & (np.abs(V - V[t >= t_step][0]) > 0.5 * abs(amp)))
    after = (t >= t_step) & ((t < t[ends[0]]) if ends.size else True)
    s, xa = t[after] - t_step, x[after]
    v = velocity(t, x)[after]
    tail = s >= 0.85 * s[-1]
    v_ss = float(np.mean(v[tail]))
    if v_ss == 0 or np.sign(v_ss) != np.sign(amp):
        raise InputError(
            f"{name}: column cart_position_m",
            "a cart that moves with the step",
            f"steady velocity {v_ss:.3g} m/s",
        )
    target = 0.632 * v_ss
    idx = int(np.flatnonzero(np.abs(v) >= abs(target))[0])
    if idx == 0:
        tau63 = 0.0
    else:
        s0, s1, v0, v1 = s[idx - 1], s[idx], v[idx - 1], v[idx]
        tau63 = float(s0 + (target - v0) * (s1 - s0) / (v1 - v0))
    if method == "63%":
        return StepFit(name, amp, t_step, v_ss, tau63, method)
    if method != "least-squares":
        raise InputError("method", "'63%' or 'least-squares'", repr(method))

    def resid(q):
        x0, vss, tau = q
        return x0 + vss * (s - tau * (1 - np.exp(-s / tau))) - xa

    # tau between a tenth of a millisecond and ten times the record (a log timed in another
    # unit than seconds has its tau there too, and is judged by the plausibility check)
    longest = 10 * max(float(s[-1]), 1e-3)
    sol = optimize.least_squares(
        resid,
        [xa[0], v_ss, min(max(tau63, 1e-3), longest)],
        bounds=([-np.inf, -np.inf, 1e-4], [np.inf, np.inf, longest]),
    )
    if not sol.success:
        raise InputError(f"{name}", "a log the first-order model can fit", sol.message)
    return StepFit(name, amp, t_step, float(sol.x[1]), float(sol.x[2]), method)


def fit_step_log(path, method: str = "least-squares", name: str | None = None) -> StepFit:
    """:func:`fit_step` on a car log file (columns checked by
    :func:`coop.identification.logs.read`);
    the fit is named ``name``, or the path as given. A row with a missing value (an empty cell,
    ``NA``, ``nan``: a failed sensor read) is left out and counted in ``rows_left_out``: the
    fit takes each sample at its own time, so a missing row, like a dropped sample, is one
    sample fewer.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.identification import thesis_ip02
    >>> t = np.arange(0.0, 3.0, 0.001)
    >>> V = np.where(t >= 0.5, 2.0, 0.0)  # a 2 V step at 0.5 s
    >>> s = np.clip(t - 0.5, 0.0, None)
    >>> x = 0.2 * (s - 0.2 * (1 - np.exp(-s / 0.2)))  # eq. (3.16): v_ss = 0.2 m/s, tau = 0.2 s
    >>> import tempfile
    >>> from pathlib import Path
    >>> from coop.identification import logs
    >>> columns = {"time_s": t, "voltage_V": V, "cart_position_m": x}
    >>> path = logs.write(Path(tempfile.mkdtemp()) / "car.csv", columns, "car", {})
    >>> round(thesis_ip02.fit_step_log(path).tau, 4)  # the file's fixed formats round the log
    0.2
    """
    df, left_out = gaps.complete(path, "car")
    fit = fit_step(
        df.time_s.to_numpy(),
        df.cart_position_m.to_numpy(),
        df.voltage_V.to_numpy(),
        method,
        str(path) if name is None else name,
    )
    return dataclasses.replace(fit, rows_left_out=left_out)


@dataclass(frozen=True)
class CarIdentification:
    """``Aeq, Meq, Beq`` from eq. (3.18), with the runs they came from.

    Examples
    --------
    See :func:`identify_car`.
    """

    Aeq: float
    Meq: float
    Beq: float
    method: str
    runs_without: tuple
    runs_with: tuple
    coulomb_N: float | None = None  # estimated Coulomb force ("coulomb" method)
    per_amplitude: tuple = field(default=())  # (amplitude, Aeq, Meq, Beq) ("thesis" method)

    def to_dict(self) -> dict:
        """The ``python -m coop identify car --json`` object."""
        out = {
            "Aeq": self.Aeq,
            "Meq": self.Meq,
            "Beq": self.Beq,
            "runs": [
                {"file": r.file, "gain": r.gain, "tau": r.tau, "rows_left_out": r.rows_left_out}
                for r in self.runs_without + self.runs_with
            ],
            "method": self.method,
            "fit": self.runs_without[0].method,
        }
        if self.coulomb_N is not None:
            out["coulomb_N"] = self.coulomb_N
        return out


#: How far [factor] an identified Aeq, Meq or Beq may lie from the manufacturer's sheet
#: (:func:`coop.plants.ip02.quanser_sheet_parameters`) before it is refused as implausible;
#: and the largest free-swing Jp, in multiples of Mp lp^2 (a uniform rod's is a third: Jp
#: thirty times a rod's is a swing timed in another unit, or a wrong lp).
PLAUSIBLE_FACTOR = 10.0


def _plausible_car(car: "CarIdentification") -> "CarIdentification":
    """Refuse a car identification no IP02 can have: a parameter that is not positive or lies a
    factor of :data:`PLAUSIBLE_FACTOR` from the sheet, or a negative dry friction."""
    from coop.plants.ip02 import quanser_sheet_parameters

    sheet = quanser_sheet_parameters()
    for name, unit in (("Aeq", "N/V"), ("Meq", "kg"), ("Beq", "kg/s")):
        near_sheet(
            name,
            getattr(car, name),
            getattr(sheet, name),
            PLAUSIBLE_FACTOR,
            "check the time and position columns' units (s, m), the voltage's sign and the added "
            "mass",
            unit,
        )
    if car.coulomb_N is not None and car.coulomb_N < -0.05 * car.Aeq:
        raise ImplausibleModel(
            "coulomb_N",
            f"{car.coulomb_N:.4g} N (a negative dry friction)",
            "the steady velocities grow faster than the amplitude: check the units and that "
            "every step starts from rest",
        )
    return car


def identify_car(
    runs_without, runs_with, added_mass: float, method: str = "coulomb"
) -> CarIdentification:
    """Combine step fits without and with the added mass into ``Aeq, Meq, Beq`` (eq. 3.18).

    ``method="thesis"``: for each amplitude, ``Beq = Mk/(tau' - tau)``,
    ``Meq = Beq tau``, ``Aeq = Beq kappa_0``, then the mean over amplitudes
    (Table 3.2 is "the mean of the values").
    ``method="coulomb"`` (the default, as on the command line): ``tau`` and ``tau'`` averaged over
    their runs, and
    ``kappa_0`` the slope of ``v_ss`` against amplitude over all runs (a
    Coulomb force shifts the line, not its slope); the intercept gives the
    Coulomb force ``Fc = -intercept * Beq``.

    Examples
    --------
    Eq. (3.18) by hand: ``Beq = Mk / (tau' - tau)``, ``Meq = Beq tau``, ``Aeq = Beq kappa_0``, with
    ``tau = 0.2`` s, ``tau' = 0.3`` s and ``Mk = 0.369`` kg: ``Beq = 3.69``, ``Meq = 0.738``:

    >>> import numpy as np
    >>> from coop.identification import thesis_ip02
    >>> t = np.arange(0.0, 3.0, 0.001)
    >>> V = np.where(t >= 0.5, 2.0, 0.0)  # a 2 V step at 0.5 s
    >>> s = np.clip(t - 0.5, 0.0, None)
    >>> x = 0.2 * (s - 0.2 * (1 - np.exp(-s / 0.2)))  # eq. (3.16): v_ss = 0.2 m/s, tau = 0.2 s
    >>> light = thesis_ip02.fit_step(t, x, V)
    >>> heavy = thesis_ip02.fit_step(t, 0.2 * (s - 0.3 * (1 - np.exp(-s / 0.3))), V)
    >>> car = thesis_ip02.identify_car([light], [heavy], 0.369, method="thesis")
    >>> round(car.Beq, 6), round(car.Meq, 6), round(car.Aeq, 6)
    (3.69, 0.738, 0.369)
    """
    Mk = validation.positive("added_mass", added_mass)
    runs_without, runs_with = tuple(runs_without), tuple(runs_with)
    if not runs_without:
        raise InputError("runs_without", "at least one step fit without the added mass")
    if not runs_with:
        raise InputError("runs_with", "at least one step fit with the added mass")
    if method == "thesis":
        per = []
        for r in runs_without:
            partner = min(runs_with, key=lambda w: abs(w.amplitude - r.amplitude))
            if partner.tau <= r.tau:
                raise InputError(
                    partner.file,
                    "a longer time constant with the added mass",
                    f"tau' = {partner.tau:.4g} <= tau = {r.tau:.4g}",
                )
            Beq = Mk / (partner.tau - r.tau)
            per.append((r.amplitude, Beq * r.gain, Beq * r.tau, Beq))
        arr = np.array([q[1:] for q in per])
        Aeq, Meq, Beq = arr.mean(axis=0)
        return _plausible_car(
            CarIdentification(
                float(Aeq),
                float(Meq),
                float(Beq),
                method,
                runs_without,
                runs_with,
                per_amplitude=tuple(per),
            )
        )
    if method != "coulomb":
        raise InputError("method", f"one of {CAR_METHODS}", repr(method))
    tau = float(np.mean([r.tau for r in runs_without]))
    tau_m = float(np.mean([r.tau for r in runs_with]))
    if tau_m <= tau:
        raise InputError(
            "runs_with",
            "a longer mean time constant with the added mass",
            f"tau' = {tau_m:.4g} <= tau = {tau:.4g}",
        )
    runs = runs_without + runs_with
    amps = np.array([abs(r.amplitude) for r in runs])
    vss = np.array([abs(r.v_ss) for r in runs])
    if np.ptp(amps) == 0:
        raise InputError("step logs", "at least two different amplitudes for the 'coulomb' method")
    slope, intercept = np.polyfit(amps, vss, 1)
    Beq = Mk / (tau_m - tau)
    return _plausible_car(
        CarIdentification(
            float(Beq * slope),
            float(Beq * tau),
            float(Beq),
            method,
            runs_without,
            runs_with,
            coulomb_N=float(-intercept * Beq),
        )
    )


def extrema(t, a, name: str = "log") -> tuple[np.ndarray, np.ndarray]:
    """Times and values of the alternating maxima and minima of an oscillation.

    The quantised signal is smoothed over a tenth of the estimated period to
    find candidates; each extremum is then refined by a parabola fitted to the
    raw samples around it.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.identification import thesis_ip02
    >>> t = np.arange(0.0, 20.0, 0.001)
    >>> a = 0.2 * np.exp(-0.05 * t) * np.cos(5.0 * np.sqrt(1 - 1e-4) * t)  # omega_n = 5, xi = 0.01
    >>> times, values = thesis_ip02.extrema(t, a)
    >>> round(float(times[2] - times[0]), 3)  # one period, 2 pi / omega_d
    1.257
    """
    t, a = np.asarray(t, dtype=float), np.asarray(a, dtype=float)
    dt = float(np.median(np.diff(t)))
    crossings = np.flatnonzero(np.diff(np.signbit(a - np.median(a))))
    if crossings.size < 4:
        raise InputError(
            f"{name}: column pendulum_angle_rad", "an oscillation (at least two periods)"
        )
    half = float(np.median(np.diff(t[crossings])))
    w = max(1, int(round(0.1 * 2 * half / dt)))
    smooth = np.convolve(a, np.ones(2 * w + 1) / (2 * w + 1), mode="same")
    d = np.diff(smooth)
    cand = np.flatnonzero((d[:-1] > 0) & (d[1:] <= 0) | (d[:-1] < 0) & (d[1:] >= 0)) + 1
    cand = cand[(cand > w) & (cand < a.size - w - 1)]
    times, values, last_sign = [], [], 0
    for i in cand:
        seg = slice(i - w, i + w + 1)
        c2, c1, c0 = np.polyfit(t[seg] - t[i], a[seg], 2)
        if c2 == 0:
            continue
        ts = -c1 / (2 * c2)
        if abs(ts) > w * dt:
            continue
        sign = 1 if c2 < 0 else -1  # maximum or minimum
        if sign == last_sign or (times and t[i] + ts - times[-1] < 0.5 * half):
            continue
        times.append(t[i] + ts)
        values.append(c0 - c1**2 / (4 * c2))
        last_sign = sign
    return np.array(times), np.array(values)


@dataclass(frozen=True)
class PendulumIdentification:
    """``xi, omega_n`` (eqs. 3.25, 3.28, 3.23) and ``Jp, Bp`` (eq. 3.29).

    Examples
    --------
    See :func:`identify_pendulum`.
    """

    xi: float
    omega_n: float
    omega_d: float
    Jp: float
    Bp: float
    n_extrema: int
    method: str
    coulomb_Nm: float | None = None
    rows_left_out: int = 0  # rows of the log with a missing value (identify_pendulum_log)

    def to_dict(self) -> dict:
        """The ``python -m coop identify pendulum --json`` object."""
        return {
            "xi": self.xi,
            "omega_n": self.omega_n,
            "Jp": self.Jp,
            "Bp": self.Bp,
            "n_extrema": self.n_extrema,
            "method": self.method,
            "rows_left_out": self.rows_left_out,
        }


def identify_pendulum(
    t,
    a,
    Mp: float,
    lp: float,
    g: float = 9.81,
    method: str = "corrected",
    t_max: float | None = None,
    name: str = "log",
) -> PendulumIdentification:
    """Identify the locked-cart pendulum from its free oscillation (eqs. 3.19-3.29).

    Parameters
    ----------
    t, a : array_like
        Time [s] and angle from the hanging position [rad].
    Mp, lp : float
        Pendulum mass [kg] and pivot-to-centre distance [m] (not identified).
    method : {"corrected", "thesis"}
        See the module docstring; ``"corrected"`` is the default, as on the command line.
    t_max : float, optional
        Use only extrema before ``t_max`` (e.g. to avoid the Coulomb-dominated tail).

    Examples
    --------
    A synthetic free oscillation of known ``omega_n`` and ``xi`` (round trip):

    >>> import numpy as np
    >>> from coop.identification import thesis_ip02
    >>> t = np.arange(0.0, 20.0, 0.001)
    >>> a = 0.2 * np.exp(-0.05 * t) * np.cos(5.0 * np.sqrt(1 - 1e-4) * t)  # omega_n = 5, xi = 0.01
    >>> p = thesis_ip02.identify_pendulum(t, a, Mp=0.230, lp=0.3302)
    >>> abs(p.omega_n / 5.0 - 1) < 2e-3, abs(p.xi / 0.01 - 1) < 1e-3
    (True, True)
    >>> thesis_ip02.identify_pendulum(t, a, Mp=0.230, lp=0.5)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.ImplausibleModel: Jp came out ...: ... is above sqrt(g / lp) = 4.429, ...
    """
    Mp = validation.positive("Mp", Mp)
    lp = validation.positive("lp", lp)
    g = validation.positive("g", g)
    if method not in PENDULUM_METHODS:
        raise InputError("method", f"one of {PENDULUM_METHODS}", repr(method))
    peak = float(np.max(np.abs(np.asarray(a, dtype=float)))) if np.size(a) else 0.0
    if peak > math.pi:
        a = np.asarray(a, dtype=float)
        wrapped = (a + math.pi) % (2 * math.pi) - math.pi  # the same angles in [-pi, pi)
        if abs(abs(float(np.median(a))) - math.pi) < 0.5:  # a swing about upright's zero
            hint = "about +-pi (the angle from upright? subtract pi: alpha = theta - pi)"
        elif np.max(np.abs(wrapped)) < 0.9 * math.pi:  # a swing about 0 written in [0, 2 pi)
            hint = "that wrap to a swing about 0 (written in [0, 2 pi)? use [-pi, pi))"
        else:
            hint = "(degrees or milliradians?)"
        raise InputError(
            f"{name}: column pendulum_angle_rad",
            "a free swing within +-pi rad of hanging (radians)",
            f"angles up to {peak:.4g} {hint}",
        )
    ti, ai = extrema(t, a, name)
    before = ""
    if t_max is not None:
        keep = ti <= validation.positive("t_max", t_max)
        ti, ai = ti[keep], ai[keep]
        before = f" before t_max = {t_max:g} s"
    m = ti.size
    if m < 3:
        raise InputError(
            f"{name}: column pendulum_angle_rad", f"at least 3 extrema{before}", f"{m}"
        )
    amp = np.abs(ai)
    dts = np.diff(ti)
    if method == "thesis":
        omega_d = (m - 1) * math.pi / float(np.sum(dts))  # (3.25)
        tg_phi = (m - 1) * math.pi / float(np.sum(np.log(amp[:-1]) - np.log(amp[1:])))  # (3.28)
        coulomb = None
    else:
        # the angle it rests at: an encoder zeroed off the bottom shifts every extremum, and
        # |a| then alternates A + c, A - c, which the decay fit reads as damping (0.05 rad made
        # xi 25 times too large). Each extremum's midpoint with the mean of its two neighbours
        # is c up to the decay's curvature, of alternating sign: their mean is c (on a clean
        # decay at xi = 0.01, 1e-6 rad off; consecutive midpoints alone were 3e-5 off).
        amp = np.abs(ai - float(np.mean(0.5 * ai[1:-1] + 0.25 * (ai[:-2] + ai[2:]))))
        mean_amp = 0.5 * (amp[:-1] + amp[1:])
        factor = 2 * special.ellipk(np.sin(mean_amp / 2) ** 2) / math.pi  # T(A)/T(0)
        omega_d = (m - 1) * math.pi / float(np.sum(dts / factor))
        r, b = np.polyfit(amp[:-1], amp[1:], 1)
        r, b = float(r), -float(b)
        if not 0 < r < 1:
            raise InputError(
                f"{name}: column pendulum_angle_rad",
                "a decaying oscillation",
                f"amplitude ratio {r:.4g}",
            )
        tg_phi = -math.pi / math.log(r)
        coulomb = b * Mp * lp * g / 2
    xi = 1.0 / math.sqrt(1.0 + tg_phi**2)  # (3.23)
    omega_n = omega_d / math.sqrt(1.0 - xi**2)
    Jp, Bp = pendulum_from_frequency(omega_n, xi, Mp, lp, g)  # (3.29)
    if Jp < 0:
        raise ImplausibleModel(
            "Jp",
            f"{Jp:.4g} kg m^2 (< 0)",
            f"omega_n = {omega_n:.4g} rad/s is above sqrt(g / lp) = {math.sqrt(g / lp):.4g}, "
            "which no pendulum of this Mp and lp reaches: check lp, g and the log's time column",
        )
    if Jp > PLAUSIBLE_FACTOR * Mp * lp**2:  # a uniform rod's Jp is Mp lp^2 / 3
        raise ImplausibleModel(
            "Jp",
            f"{Jp:.4g} kg m^2, {Jp / (Mp * lp**2):.3g} times Mp lp^2 (a uniform rod's is 1/3)",
            f"omega_n = {omega_n:.4g} rad/s is {math.sqrt(g / lp) / omega_n:.3g} times below "
            f"sqrt(g / lp) = {math.sqrt(g / lp):.4g}, the simple pendulum's: check the log's "
            "time column (in s, not ms) and lp",
        )
    if Bp < 0 or not 0 <= xi < 1:
        raise ImplausibleModel(
            "Bp",
            f"{Bp:.4g} N m s/rad (damping ratio {xi:.3g})",
            "the swing does not decay as a damped pendulum's: check that the log is a free "
            "oscillation about the hanging position, in radians",
        )
    return PendulumIdentification(xi, omega_n, omega_d, Jp, Bp, m, method, coulomb)


def identify_pendulum_log(
    path,
    Mp: float,
    lp: float,
    g: float = 9.81,
    method: str = "corrected",
    t_max: float | None = None,
) -> PendulumIdentification:
    """:func:`identify_pendulum` on a free-oscillation log file (columns checked by
    :func:`coop.identification.logs.read`). A row with a missing value (a failed encoder read)
    is left out and counted in ``rows_left_out``: the extrema are refined on each sample's own
    time, so a missing row, like a dropped sample, is one sample fewer.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.identification import thesis_ip02
    >>> t = np.arange(0.0, 20.0, 0.001)
    >>> a = 0.2 * np.exp(-0.05 * t) * np.cos(5.0 * np.sqrt(1 - 1e-4) * t)  # omega_n = 5, xi = 0.01
    >>> import tempfile
    >>> from pathlib import Path
    >>> from coop.identification import logs
    >>> path = logs.write(Path(tempfile.mkdtemp()) / "p.csv",
    ...                   {"time_s": t, "pendulum_angle_rad": a}, "pendulum", {})
    >>> abs(thesis_ip02.identify_pendulum_log(path, 0.230, 0.3302).omega_n / 5.0 - 1) < 2e-3
    True
    """
    df, left_out = gaps.complete(path, "pendulum")
    fit = identify_pendulum(
        df.time_s.to_numpy(), df.pendulum_angle_rad.to_numpy(), Mp, lp, g, method, t_max, str(path)
    )
    return dataclasses.replace(fit, rows_left_out=left_out)
