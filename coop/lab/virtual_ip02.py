"""A seeded virtual IP02 laboratory: synthetic logs for chapter 3's experiments.

The thesis's laboratory logs are not public. This simulator stands in for the
real rig and is deliberately *higher fidelity* than the models that are
identified from it:

* the nonlinear cart-pendulum of eqs. (3.1)-(3.2) (``coop.plants.ip02``);
* Coulomb friction on the cart and at the pendulum pivot (smoothed with
  ``tanh(v / v_s)`` so that the integrator stays accurate);
* amplifier saturation of the motor voltage;
* encoder quantisation (cart 22.7485 um/count, pendulum 2 pi/4096 rad/count)
  and sensor noise (Gaussian, in counts, before quantisation).

Its ground truth is a :class:`~coop.plants.ip02.IP02Parameters` set (by default
the thesis's identified one) plus a :class:`LabConfig`. Logs are sampled at
fixed rates; time integration is fixed-step RK4 with sub-steps, in plain
floating point, so a seed reproduces a log exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from coop import validation
from coop.lab.hardware import coulomb, quantise
from coop.plants.ip02 import IP02Parameters, accelerations
from coop.switched.simulate import rk4_step

__all__ = ["LabConfig", "VirtualIP02"]


@dataclass(frozen=True)
class LabConfig:
    """Non-idealities of the virtual rig (SI units).

    Examples
    --------
    >>> from coop.lab.virtual_ip02 import LabConfig
    >>> c = LabConfig()
    >>> c.cart_coulomb_N, c.amplifier_limit_V, c.car_rate_Hz
    (0.15, 10.0, 1000.0)
    """

    cart_coulomb_N: float = 0.15  # dry friction force on the cart
    pendulum_coulomb_Nm: float = 2.0e-4  # dry friction torque at the pivot
    cart_count_m: float = 22.7485e-6  # cart encoder resolution
    pendulum_count_rad: float = 2 * math.pi / 4096  # pendulum encoder resolution
    noise_counts: float = 0.3  # sensor noise std, in encoder counts
    amplifier_limit_V: float = 10.0  # saturation of the power amplifier
    friction_smoothing: float = 1e-3  # v_s of tanh(v / v_s), m/s or rad/s
    car_rate_Hz: float = 1000.0
    pendulum_rate_Hz: float = 200.0
    substeps: int = 4

    @classmethod
    def ideal(cls) -> "LabConfig":
        """No friction beyond the viscous terms, exact sensors: the model itself (eqs. 3.1-3.2)."""
        return cls(
            cart_coulomb_N=0.0,
            pendulum_coulomb_Nm=0.0,
            cart_count_m=0.0,
            pendulum_count_rad=0.0,
            noise_counts=0.0,
        )


class VirtualIP02:
    """The virtual rig: ``VirtualIP02(params, config, seed)``.

    Parameters
    ----------
    params : IP02Parameters
        Ground truth of the models (eqs. 3.1-3.5).
    config : LabConfig
        Friction, sensors, amplifier and sampling.
    seed : int
        Seed of the sensor noise; each experiment draws from one generator
        in call order, so the same sequence of calls gives the same logs.

    Examples
    --------
    A car step and a free pendulum, as Lab 1 logs them (the same seed gives the same logs):

    >>> from coop.lab.virtual_ip02 import VirtualIP02
    >>> from coop.plants.ip02 import parameter_set
    >>> rig = VirtualIP02(parameter_set("identified"), seed=0)
    >>> car = rig.car_step(2.5, duration=1.0)
    >>> sorted(car), len(car["time_s"]), float(max(car["voltage_V"]))
    (['cart_position_m', 'time_s', 'voltage_V'], 1001, 2.5)
    >>> sorted(rig.pendulum_free(duration=5.0))
    ['pendulum_angle_rad', 'time_s']
    >>> import numpy as np
    >>> again = VirtualIP02(parameter_set("identified"), seed=0).car_step(2.5, duration=1.0)
    >>> all(np.array_equal(again[k], car[k]) for k in car)
    True
    """

    def __init__(self, params: IP02Parameters, config: LabConfig = LabConfig(), seed: int = 0):
        self.p = params
        self.c = config
        self.rng = np.random.default_rng(seed)

    def _amp(self, V: float) -> float:
        lim = self.c.amplifier_limit_V
        return max(-lim, min(lim, V))

    def _friction(self, v: float, level: float) -> float:
        return coulomb(v, level, self.c.friction_smoothing)

    def _run(self, rhs, x0, rate, duration):
        rate = validation.positive("rate", rate)
        duration = validation.positive("duration", duration)
        n = int(round(duration * rate)) + 1
        dt = 1.0 / rate / self.c.substeps
        out = np.empty((n, len(x0)))
        x = np.array(x0, dtype=float)
        t = 0.0
        for k in range(n):
            out[k] = x
            for _ in range(self.c.substeps):
                # the input is held over each substep (evaluated at its start), as a DAC does
                x = rk4_step(lambda _t, s: np.asarray(rhs(t, s), dtype=float), t, x, dt)
                t += dt
            t = (k + 1) / rate
        return np.arange(n) / rate, out

    def car_step(
        self,
        amplitude_V: float,
        added_mass_kg: float = 0.0,
        t_step: float = 0.25,
        duration: float | None = None,
        pulse_s: float | None = None,
    ) -> dict:
        """Car/motor step test with the pendulum removed (eq. 3.13, Mp = 0).

        ``(Meq + Mk) xc'' + Beq xc' = Aeq sat(Vm) - Fc tanh(xc'/v_s)``. The
        duration is chosen so that the cart stays within 0.7 m of travel
        (the rail is 0.814 m) unless given. ``pulse_s``: the voltage returns to 0 after that
        long (the handout's steps, :mod:`coop.lab.step_test`); by default it is held.
        """
        p, c = self.p, self.c
        M = p.Meq + added_mass_kg
        if duration is None:
            v_ss = abs(p.Aeq * amplitude_V) / p.Beq
            duration = t_step + min(2.0, 0.7 / max(v_ss, 1e-6) + M / p.Beq)
        end = math.inf if pulse_s is None else t_step + validation.positive("pulse_s", pulse_s)

        def volts(t):
            return amplitude_V if t_step <= t < end else 0.0

        def rhs(t, s):
            force = p.Aeq * self._amp(volts(t)) - self._friction(s[1], c.cart_coulomb_N)
            return [s[1], (force - p.Beq * s[1]) / M]

        t, x = self._run(rhs, [0.0, 0.0], c.car_rate_Hz, duration)
        V = np.where((t >= t_step) & (t < end), amplitude_V, 0.0)
        pos = quantise(x[:, 0], c.cart_count_m, c.noise_counts, self.rng)
        return {"time_s": t, "voltage_V": V, "cart_position_m": pos}

    def pendulum_free(self, alpha0_rad: float = -0.6243, duration: float = 120.0) -> dict:
        """Locked-cart free oscillation (eq. 3.19 with the nonlinear restoring torque).

        ``(Mp lp^2 + Jp) a'' + Bp a' + Mp lp g sin(a) + Tc tanh(a'/v_s) = 0``,
        released from rest at ``alpha0`` (angle from the hanging position).
        """
        p, c = self.p, self.c
        J = p.Mp * p.lp**2 + p.Jp
        k = p.Mp * p.lp * p.g

        def rhs(t, s):
            return [
                s[1],
                -(p.Bp * s[1] + k * math.sin(s[0]) + self._friction(s[1], c.pendulum_coulomb_Nm))
                / J,
            ]

        t, x = self._run(rhs, [alpha0_rad, 0.0], c.pendulum_rate_Hz, duration)
        ang = quantise(x[:, 0], c.pendulum_count_rad, c.noise_counts, self.rng)
        return {"time_s": t, "pendulum_angle_rad": ang}

    def square_wave(
        self, frequency_Hz: float = 1.5, amplitude_V: float = 4.0, duration: float = 4.0
    ) -> dict:
        """Cart with the hanging pendulum driven by a square wave (Figure 3.5).

        Full nonlinear eqs. (3.1)-(3.2) about ``theta = pi``; the logged angle is
        ``alpha = theta - pi``.
        """
        p, c = self.p, self.c
        period = 1.0 / validation.positive("frequency_Hz", frequency_Hz)

        def volts(t):
            return amplitude_V if (t % period) < period / 2 else -amplitude_V

        def rhs(t, s):
            force = p.Aeq * self._amp(volts(t)) - self._friction(s[2], c.cart_coulomb_N)
            torque = -self._friction(s[3], c.pendulum_coulomb_Nm)
            a, alpha = accelerations(p, s, force, torque)
            return [s[2], s[3], a, alpha]

        t, x = self._run(rhs, [0.0, math.pi, 0.0, 0.0], c.car_rate_Hz, duration)
        V = np.array([volts(tk) for tk in t])
        pos = quantise(x[:, 0], c.cart_count_m, c.noise_counts, self.rng)
        ang = quantise(x[:, 1] - math.pi, c.pendulum_count_rad, c.noise_counts, self.rng)
        return {"time_s": t, "voltage_V": V, "cart_position_m": pos, "pendulum_angle_rad": ang}
