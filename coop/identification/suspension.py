"""Grey-box identification of the active suspension from logged data (beyond the thesis).

The thesis takes the suspension's parameters from the manufacturer's sheet (eq. 3.33). Here they
are fitted to logs of ``time_s, road_m, sprung_m, unsprung_m, force_N`` with the model structure
of eqs. (3.31)-(3.32):

    Ms zs''  = -Ks (zs - zus) - Bs (zs' - zus') + g F
    Mus zus'' =  Ks (zs - zus) + Bs (zs' - zus') - Kus (zus - zr) - Bus (zus' - zr') - g F

where ``g`` is the ``force_gain`` multiplying the nominal actuator column of B (1 is the
thesis's convention; a negative value means the opposite sign). The data fix only ratios to the
masses, so ``Ms`` is held at a given value (default 2.45 kg, the sheet's) and every result says so.

To avoid differentiating the logged road, the model is simulated in the states
``[zs, zs', zus, xi]`` with ``xi = zus' - (Bus/Mus) zr``, which takes ``zr`` itself as input;
it is sampled with a first-order hold (inputs linear between samples) and run from rest.
The criterion is the simulation error of the two plate positions over all training logs (each
log's signals scaled by their spread), minimised by ``scipy.optimize.least_squares`` (Levenberg-Marquardt) in log
coordinates from the nominal sheet and a few spread starts. Confidence intervals come from the
Jacobian at the optimum (95 %), inflated by the residuals' integrated autocorrelation time: the
simulation errors are strongly correlated in time, and treating them as white would make the
intervals far too narrow. They describe noise, not the model error that friction causes.

The bearings' Coulomb friction between the plates biases a linear fit (the damping terms absorb
it, and differently for each amplitude). With ``friction=True`` (the default) the fit carries it
as one more parameter, ``friction_N``: a force ``-friction_N * d(t)`` in the actuator's channel,
where the direction ``d(t)`` is estimated from the logged relative velocity
(:func:`friction_direction`). The model stays linear in its states with ``d`` as a known input,
so the fast simulation is kept. The parameters returned describe the linear model the design
uses; the fits reported are of that linear model alone (friction left out), which is why a
small-amplitude log fits worse than a large one.

Fit quality is the normalised RMSE fit ``100 (1 - |y - y_hat| / |y - mean(y)|)`` of the
suspension deflection ``zs - zus`` and the tyre deflection ``zus - zr``, per log.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import linalg, optimize, signal

from coop import validation
from coop.errors import InputError
from coop.identification import logs
from coop.identification.criteria import fit_percent
from coop.plants.suspension import SuspensionParameters, matrices

__all__ = ["SuspensionFit", "deflection_response", "friction_direction", "identify_suspension",
           "modes", "read_log", "simulate"]

#: The fitted parameters, in order (Ms is held).
FITTED = ("Mus", "Ks", "Kus", "Bs", "Bus", "force_gain", "friction_N")
#: Low-pass cutoff [Hz] and sign-softening velocity [m/s] of :func:`friction_direction`: above the
#: wheel mode (about 9 Hz) and the experiments' 15 Hz, and a few times the velocity noise of
#: differenced 2 ms encoder readings after that filter.
FRICTION_CUTOFF_HZ = 40.0
FRICTION_VELOCITY_M_S = 2e-3
#: Finite-difference step of the least-squares Jacobian, relative above 1 (see :func:`_jacobian`).
DIFF_STEP = 1e-5
#: Default held sprung mass [kg]: the manufacturer's sheet (thesis, before eq. 3.33).
DEFAULT_MS = 2.45


def read_log(path: str | Path):
    """A suspension log as arrays ``(t, zr, zs, zus, F)``, validated (see :func:`coop.identification.logs.read`).

    Raises
    ------
    InputError
        Naming the file: missing columns, non-finite values, time not increasing or not
        uniform, or a log too short to contain one period of the lowest mode.
    """
    df = logs.read(path, "suspension")
    t = df.time_s.to_numpy()
    name = Path(path).name
    dt = np.diff(t)
    if dt.size < 10:
        raise InputError(f"{name}: time_s", "at least 10 samples", f"{t.size}")
    if np.max(np.abs(dt - dt.mean())) > 1e-3 * dt.mean() + 1e-9:
        raise InputError(f"{name}: time_s", "uniform sampling", f"steps from {dt.min():.6g} to {dt.max():.6g} s")
    return t, df.road_m.to_numpy(), df.sprung_m.to_numpy(), df.unsprung_m.to_numpy(), df.force_N.to_numpy()


def _continuous(p: SuspensionParameters, gain: float):
    """``(A, B)`` in the states ``[zs, zs', zus, xi]``, inputs ``[zr, F]`` (see the module)."""
    r = p.Bus / p.Mus
    A = np.array([
        [0.0, 1.0, 0.0, 0.0],
        [-p.Ks / p.Ms, -p.Bs / p.Ms, p.Ks / p.Ms, p.Bs / p.Ms],
        [0.0, 0.0, 0.0, 1.0],
        [p.Ks / p.Mus, p.Bs / p.Mus, -(p.Ks + p.Kus) / p.Mus, -(p.Bs + p.Bus) / p.Mus],
    ])
    # zus' = xi + r zr, so every zus' in the equations brings r * zr with it
    B = np.array([
        [0.0, 0.0],
        [p.Bs / p.Ms * r, gain / p.Ms],
        [r, 0.0],
        [p.Kus / p.Mus - (p.Bs + p.Bus) / p.Mus * r, -gain / p.Mus],
    ])
    return A, B


def simulate(p: SuspensionParameters, gain: float, t, zr, F):
    """Plate positions ``(zs, zus)`` of the linear model from rest, for logged ``zr`` and ``F``."""
    A, B = _continuous(p, gain)
    C = np.array([[1.0, 0, 0, 0], [0, 0, 1.0, 0]])
    h = float(t[1] - t[0])
    Ad, Bd, Cd, Dd, _ = signal.cont2discrete((A, B, C, np.zeros((2, 2))), h, method="foh")
    u = np.column_stack([zr, F])
    x = np.zeros(4)
    # scipy's FOH form: x[k+1] = Ad x[k] + Bd u[k], y = Cd x + Dd u (Dd carries the hold)
    ys = _dlsim(Ad, Bd, Cd, Dd, u, x)
    return ys[:, 0], ys[:, 1]


def deflection_response(p: SuspensionParameters, gain: float, frequencies_hz) -> np.ndarray:
    """The model's magnitude ``|(z_s - z_us)(j 2 pi f) / F(j 2 pi f)|`` [m/N], at each frequency.

    This is the Bode magnitude from the actuator force to the suspension deflection of
    eqs. (3.31)-(3.32) with the actuator column scaled by ``gain``, the curve that an empirical
    estimate from a log (``csd(F, zs - zus) / welch(F)``) is compared with.
    """
    A, B = _continuous(p, gain)
    c = np.array([1.0, 0.0, -1.0, 0.0])
    s = 2j * np.pi * np.asarray(frequencies_hz, dtype=float)
    return np.array([abs(c @ np.linalg.solve(si * np.eye(4) - A, B[:, 1])) for si in np.atleast_1d(s)])


def _dlsim(Ad, Bd, Cd, Dd, u, x0):
    """The discrete simulation by one linear filter per input and output (fast, in C)."""
    n = u.shape[0]
    y = np.zeros((n, Cd.shape[0]))
    for j in range(u.shape[1]):
        for i in range(Cd.shape[0]):
            num, den = signal.ss2tf(Ad, Bd[:, j:j + 1], Cd[i:i + 1], Dd[i:i + 1, j:j + 1])
            y[:, i] += signal.lfilter(num[0], den, u[:, j])
    return y


def modes(p: SuspensionParameters) -> list[dict]:
    """Open-loop modes of eq. (3.32): ``[{frequency_hz, damping}]``, ascending in frequency."""
    A, _, _ = matrices(p)
    out = {}
    for lam in np.linalg.eigvals(A):
        wn = abs(lam)
        key = round(float(wn), 9)
        out[key] = {"frequency_hz": float(wn / (2 * np.pi)), "damping": float(-lam.real / wn)}
    return [out[k] for k in sorted(out)]


@dataclass(frozen=True)
class SuspensionFit:
    """The identified suspension."""

    parameters: SuspensionParameters
    force_gain: float
    Ms_held: float
    friction_N: float            # the Coulomb friction between the plates (0 if not fitted)
    confidence95: dict           # parameter -> half-width of the 95 % interval (same units)
    residual: float              # RMS of the scaled residuals at the optimum
    starts: int
    fits: list                   # [{log, role, deflection_percent, tyre_percent}]
    modes: list

    def to_dict(self) -> dict:
        """The ``python -m coop identify suspension --json`` object."""
        p = self.parameters
        return {"parameters": {"Ms": p.Ms, "Mus": p.Mus, "Ks": p.Ks, "Kus": p.Kus, "Bs": p.Bs,
                               "Bus": p.Bus, "force_gain": self.force_gain},
                "friction_N": self.friction_N, "Ms_held": True, "confidence95": dict(self.confidence95),
                "residual": self.residual,
                "modes": list(self.modes), "fit": list(self.fits)}


def _correlation_time(r: np.ndarray, segments: int) -> float:
    """Integrated autocorrelation time of the residual segments (1 for white residuals):
    ``1 + 2 sum_k rho_k`` up to the first negative ``rho_k``, averaged over the segments."""
    taus = []
    for seg in np.array_split(r, segments):
        seg = seg - seg.mean()
        spec = np.fft.rfft(seg, 2 * seg.size)
        acf = np.fft.irfft(spec * np.conj(spec))[:seg.size]
        if acf[0] <= 0:
            continue
        rho = acf / acf[0]
        negative = np.nonzero(rho < 0)[0]
        cut = negative[0] if negative.size else rho.size
        taus.append(1.0 + 2.0 * rho[1:cut].sum())
    return float(max(np.mean(taus), 1.0)) if taus else 1.0


def friction_direction(t, zs, zus, cutoff_hz: float = FRICTION_CUTOFF_HZ,
                       velocity_scale: float = FRICTION_VELOCITY_M_S) -> np.ndarray:
    """The direction of the plates' Coulomb friction, estimated from the logged positions:
    ``tanh(v / v0)`` of the relative velocity ``v = d(zs - zus)/dt``.

    The relative position is low-passed without phase lag (a fourth-order Butterworth at
    ``cutoff_hz``, run forwards and backwards, which an offline fit can afford) and then
    differentiated, so that encoder steps do not flip the sign; ``v0`` softens the sign where
    the plates nearly stop. The friction force is then ``friction_N * direction``, an input in the
    actuator's channel with one unknown amplitude, so the model stays linear in its states.
    """
    h = float(t[1] - t[0])
    b, a = signal.butter(4, min(cutoff_hz * 2 * h, 0.99))
    rel = signal.filtfilt(b, a, np.asarray(zs, float) - np.asarray(zus, float))
    return np.tanh(np.gradient(rel, h) / velocity_scale)


def _jacobian(residuals, x) -> np.ndarray:
    """Forward differences with the step ``DIFF_STEP * max(1, |x_j|)``.

    The simulation is accurate to about 1e-8 relative (transfer functions with poles near
    z = 1), so the default step of about 1.5e-8 gives a Jacobian with errors of several per cent,
    and Levenberg-Marquardt stalls short of the optimum. MINPACK's own steps are also relative
    to ``|x_j|``, which vanishes for a log-mass near 0 (1 kg) or a friction near 0 N; this step
    never falls below ``DIFF_STEP``.
    """
    r0 = residuals(x)
    jac = np.empty((r0.size, x.size))
    for j in range(x.size):
        step = DIFF_STEP * max(1.0, abs(x[j]))
        xj = x.copy()
        xj[j] += step
        jac[:, j] = (residuals(xj) - r0) / step
    return jac


def _params(theta, Ms):
    Mus, Ks, Kus, Bs, Bus = np.exp(theta[:5])
    friction = float(theta[6]) if theta.size > 6 else 0.0
    return SuspensionParameters(Ms=Ms, Mus=Mus, Ks=Ks, Kus=Kus, Bs=Bs, Bus=Bus), float(theta[5]), friction


def _fit_row(name, role, data, p, gain) -> dict:
    t, zr, zs, zus, F = data
    zs_hat, zus_hat = simulate(p, gain, t, zr, F)
    return {"log": name, "role": role,
            "deflection_percent": fit_percent(zs - zus, zs_hat - zus_hat),
            "tyre_percent": fit_percent(zus - zr, zus_hat - zr)}


def identify_suspension(train, validate=(), Ms: float = DEFAULT_MS, starts: int = 4, seed: int = 0,
                        start_from: SuspensionParameters = SuspensionParameters(),
                        friction: bool = True) -> SuspensionFit:
    """Fit ``Mus, Ks, Kus, Bs, Bus``, ``force_gain`` and (``friction``) the plates' Coulomb
    friction ``friction_N`` to logs, with ``Ms`` held.

    Parameters
    ----------
    train, validate : sequence of paths
        Logs to fit, and logs only to report the fit on.
    Ms : float
        The held sprung mass [kg] (the data fix only ratios to the masses).
    starts : int
        Least-squares starts: the nominal sheet (``start_from``, scaled to ``Ms``) and
        ``starts - 1`` seeded starts spread by a factor of up to 2 around it, each with both
        actuator signs. The best is kept.
    friction : bool
        Fit the Coulomb friction between the plates as a force along the estimated direction of
        their relative velocity (see the module). ``False`` fits the linear model alone.

    Raises
    ------
    InputError
        Bad logs (naming the file and the column), ``Ms <= 0``, no training log.
    """
    Ms = validation.positive("Ms", Ms)
    starts = validation.integer_at_least("starts", starts, 1)
    train, validate = [Path(p) for p in train], [Path(p) for p in validate]
    if not train:
        raise InputError("LOG", "at least one training log")
    data = {p: read_log(p) for p in train + validate}
    nominal = start_from
    lowest = min(m["frequency_hz"] for m in modes(nominal))
    for p in train:
        t = data[p][0]
        if t[-1] - t[0] < 3.0 / lowest:
            raise InputError(f"{p.name}: time_s", f"a log of at least {3.0 / lowest:.1f} s "
                             f"(three periods of the lowest nominal mode, {lowest:.2f} Hz)",
                             f"{t[-1] - t[0]:.3g} s")

    scales = {p: (np.std(data[p][2]) or 1.0, np.std(data[p][3]) or 1.0) for p in train}
    direction = {p: friction_direction(data[p][0], data[p][2], data[p][3]) for p in train}

    size = 2 * sum(data[p][0].size for p in train)

    def residuals(theta):
        prm, gain, fc = _params(theta, Ms)
        out = []
        try:
            with np.errstate(all="ignore"):
                for p in train:
                    t, zr, zs, zus, F = data[p]
                    zs_hat, zus_hat = simulate(prm, 1.0, t, zr, gain * F - fc * direction[p])
                    out += [(zs_hat - zs) / scales[p][0], (zus_hat - zus) / scales[p][1]]
            r = np.concatenate(out)
        except (linalg.LinAlgError, ValueError, OverflowError):
            r = None
        # a trial step into absurd parameters (a model that overflows) is answered with a huge
        # residual, so that Levenberg-Marquardt rejects it and shortens the step
        return r if r is not None and np.all(np.isfinite(r)) else np.full(size, 1e6)

    ratio = Ms / nominal.Ms      # a start consistent with the held mass
    base = np.log([nominal.Mus * ratio, nominal.Ks * ratio, nominal.Kus * ratio, nominal.Bs * ratio,
                   nominal.Bus * ratio])
    rng = np.random.default_rng(seed)
    extra = [0.0] if friction else []          # friction starts at none
    candidates = [np.r_[base, s, extra] for s in (1.0, -1.0)]
    for _ in range(starts - 1):
        spread = base + rng.uniform(-np.log(2), np.log(2), size=5)
        candidates += [np.r_[spread, s * rng.uniform(0.5, 2.0), extra] for s in (1.0, -1.0)]
    best = None
    for x0 in candidates:
        res = optimize.least_squares(residuals, x0, jac=lambda x: _jacobian(residuals, x), method="lm",
                                      x_scale="jac", max_nfev=2000, ftol=1e-12, xtol=1e-12, gtol=1e-12)
        if best is None or res.cost < best.cost:
            best = res
    prm, gain, fc = _params(best.x, Ms)
    m, k = best.fun.size, best.x.size
    s2 = 2 * best.cost / max(m - k, 1) * _correlation_time(best.fun, len(train) * 2)
    try:
        cov = s2 * linalg.inv(best.jac.T @ best.jac)
        sd = np.sqrt(np.clip(np.diag(cov), 0, None))
    except linalg.LinAlgError:
        sd = np.full(k, np.inf)
    values = [prm.Mus, prm.Ks, prm.Kus, prm.Bs, prm.Bus]
    conf = {name: float(1.96 * v * s) for name, v, s in zip(FITTED[:5], values, sd[:5])}
    conf["force_gain"] = float(1.96 * sd[5])
    if friction:
        conf["friction_N"] = float(1.96 * sd[6])
    fits = [_fit_row(p.name, "train", data[p], prm, gain) for p in train] + \
           [_fit_row(p.name, "validate", data[p], prm, gain) for p in validate]
    return SuspensionFit(prm, gain, Ms, fc, conf, float(np.sqrt(2 * best.cost / m)), len(candidates),
                         fits, modes(prm))
