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
from coop.plants.suspension import SuspensionParameters, matrices

__all__ = ["SuspensionFit", "fit_percent", "identify_suspension", "modes", "read_log", "simulate"]

#: The fitted parameters, in order (Ms is held).
FITTED = ("Mus", "Ks", "Kus", "Bs", "Bus", "force_gain")
#: Default held sprung mass [kg]: the manufacturer's sheet (thesis, before eq. 3.33).
DEFAULT_MS = 2.45


def read_log(path: str | Path):
    """A suspension log as arrays ``(t, zr, zs, zus, F)``, validated (see :func:`logs.read`).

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


def _dlsim(Ad, Bd, Cd, Dd, u, x0):
    """The discrete simulation by one linear filter per input and output (fast, in C)."""
    n = u.shape[0]
    y = np.zeros((n, Cd.shape[0]))
    for j in range(u.shape[1]):
        for i in range(Cd.shape[0]):
            num, den = signal.ss2tf(Ad, Bd[:, j:j + 1], Cd[i:i + 1], Dd[i:i + 1, j:j + 1])
            y[:, i] += signal.lfilter(num[0], den, u[:, j])
    return y


def fit_percent(y, y_hat) -> float:
    """The normalised RMSE fit, ``100 (1 - |y - y_hat| / |y - mean(y)|)`` [%]."""
    y, y_hat = np.asarray(y, float), np.asarray(y_hat, float)
    spread = np.linalg.norm(y - y.mean())
    if spread == 0:
        raise InputError("y", "a signal that varies (its fit is undefined otherwise)")
    return float(100.0 * (1.0 - np.linalg.norm(y - y_hat) / spread))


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
                "Ms_held": True, "confidence95": dict(self.confidence95), "residual": self.residual,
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


def _params(theta, Ms):
    Mus, Ks, Kus, Bs, Bus = np.exp(theta[:5])
    return SuspensionParameters(Ms=Ms, Mus=Mus, Ks=Ks, Kus=Kus, Bs=Bs, Bus=Bus), float(theta[5])


def _fit_row(name, role, data, p, gain) -> dict:
    t, zr, zs, zus, F = data
    zs_hat, zus_hat = simulate(p, gain, t, zr, F)
    return {"log": name, "role": role,
            "deflection_percent": fit_percent(zs - zus, zs_hat - zus_hat),
            "tyre_percent": fit_percent(zus - zr, zus_hat - zr)}


def identify_suspension(train, validate=(), Ms: float = DEFAULT_MS, starts: int = 4, seed: int = 0,
                        start_from: SuspensionParameters = SuspensionParameters()) -> SuspensionFit:
    """Fit ``Mus, Ks, Kus, Bs, Bus`` and ``force_gain`` to logs, with ``Ms`` held.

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

    def residuals(theta):
        prm, gain = _params(theta, Ms)
        out = []
        for p in train:
            t, zr, zs, zus, F = data[p]
            zs_hat, zus_hat = simulate(prm, gain, t, zr, F)
            out += [(zs_hat - zs) / scales[p][0], (zus_hat - zus) / scales[p][1]]
        return np.concatenate(out)

    ratio = Ms / nominal.Ms      # a start consistent with the held mass
    base = np.log([nominal.Mus * ratio, nominal.Ks * ratio, nominal.Kus * ratio, nominal.Bs * ratio,
                   nominal.Bus * ratio])
    rng = np.random.default_rng(seed)
    candidates = [np.append(base, s) for s in (1.0, -1.0)]
    for _ in range(starts - 1):
        spread = base + rng.uniform(-np.log(2), np.log(2), size=5)
        candidates += [np.append(spread, s * rng.uniform(0.5, 2.0)) for s in (1.0, -1.0)]
    best = None
    for x0 in candidates:
        res = optimize.least_squares(residuals, x0, method="lm", x_scale="jac", max_nfev=2000,
                                      ftol=1e-12, xtol=1e-12, gtol=1e-12)
        if best is None or res.cost < best.cost:
            best = res
    prm, gain = _params(best.x, Ms)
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
    fits = [_fit_row(p.name, "train", data[p], prm, gain) for p in train] + \
           [_fit_row(p.name, "validate", data[p], prm, gain) for p in validate]
    return SuspensionFit(prm, gain, Ms, conf, float(np.sqrt(2 * best.cost / m)), len(candidates),
                         fits, modes(prm))
