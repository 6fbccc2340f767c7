"""Grey-box identification of the active suspension from logged data (beyond the thesis).

The thesis takes the suspension's parameters from the manufacturer's sheet (eq. 3.33). Here they
are fitted to logs of ``time_s, road_m, sprung_m, unsprung_m, force_N`` with the model structure
of eqs. (3.31)-(3.32):

    Ms zs''  = -Ks (zs - zus) - Bs (zs' - zus') + g F - Fc d
    Mus zus'' =  Ks (zs - zus) + Bs (zs' - zus') - Kus (zus - zr) - Bus (zus' - zr') - g F + Fc d

where ``g`` is the ``force_gain`` multiplying the nominal actuator column of B (1 is the
thesis's convention; a negative value means the opposite sign) and ``Fc d`` the plates' Coulomb
friction (below). The data fix only ratios to the masses, so ``Ms`` is held at a given value
(default 2.45 kg, the sheet's) and every result says so.

To avoid differentiating the logged road, the model is simulated in the states
``[zs, zs', zus, xi]`` with ``xi = zus' - (Bus/Mus) zr``, which takes ``zr`` itself as input;
it is sampled with a first-order hold (inputs linear between samples).

What a real rig adds, and how the fit meets it:

* **Initial state and sensor offsets.** A log rarely starts at rest, and encoders zeroed by hand
  carry offsets that drift with temperature. For every log (and every block of a log, below) the
  fit estimates, besides the parameters, the initial state (four numbers) and an offset and a
  linear drift of each plate position (four more). They enter the simulated positions linearly,
  so for each trial of the parameters they are eliminated by linear least squares (variable
  projection): the residual is the part of the simulation error that no initial state, offset
  or drift explains. The fits reported for every log, training or held out, are computed the
  same way, as MATLAB's ``compare`` estimates initial conditions. ``offsets=False`` simulates
  from rest with no offsets, as earlier versions did.
* **Friction or not, chosen on held-out data.** The bearings' Coulomb friction between the plates
  biases a linear fit (the damping terms absorb it, differently at each amplitude), so the
  model can carry one more parameter, ``friction_N``: a force ``-friction_N * d(t)`` in the
  actuator's channel, along the direction ``d(t)`` of the logged relative velocity
  (:func:`friction_direction`); with ``d`` a known input the model stays linear in its states.
  On a rig whose friction is not of that form the extra input can cost accuracy, so by default
  (``friction=None``) both models are fitted and the one with the better **held-out** fit is
  kept (the friction model only if it is better by more than :data:`SELECTION_MARGIN` points):
  each training log is cut into :data:`SELECTION_BLOCKS` blocks, the model is fitted on
  the even blocks and scored on the odd ones, then the other way round (each block with its own
  initial state and offsets). The training fit never decides, since the larger model always
  fits its own data at least as well.
* **The model reported is the model estimated.** Each log's ``deflection_percent`` and
  ``tyre_percent`` are the fits of the chosen model (with its friction input, if it has one);
  ``linear_deflection_percent`` and ``linear_tyre_percent`` beside them are the linear part's
  alone, which is what the design uses.
* **A slower actuator.** The force applied follows the command through a first-order lag whose
  time constant ``actuator_tau_s`` is fitted (``actuator_lag=True``, the default); a lag of a
  few milliseconds shifts the phase at the wheel mode enough to cost a linear fit tens of points.
  The design's model leaves the lag out, as the thesis's does.
* **The first mode.** The fit starts from the sheet with its stiffnesses scaled so that its first
  mode sits at the measured force-to-deflection peak (Welch estimate over the training logs,
  :func:`response_peak_hz`): a worn rig can sit far from the sheet. The measured peak is reported
  beside the identified model's, so a fit that moved the body mode shows it.

The criterion is the simulation error of the two plate positions over all training logs (each
log's signals scaled by their spread), minimised by ``scipy.optimize.least_squares``
(Levenberg-Marquardt) in log coordinates, first for the linear model from the mode-matched
sheet and a few spread starts, then for the friction model from the linear optimum. Confidence
intervals
come from the Jacobian at the optimum (95 %), inflated by the residuals' integrated
autocorrelation time: the simulation errors are strongly correlated in time, and treating them as
white would make the intervals far too narrow. They describe noise, not model error.

Fit quality is the normalised RMSE fit ``100 (1 - |y - y_hat| / |y - mean(y)|)``
(:func:`coop.identification.criteria.fit_percent`) of the suspension deflection ``zs - zus`` and
the tyre deflection ``zus - zr``, per log.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy import linalg, optimize, signal

from coop import validation
from coop.errors import ImplausibleModel, InputError
from coop.identification import gaps, logs
from coop.identification.criteria import fit_percent, near_sheet
from coop.plants.suspension import SuspensionParameters, matrices

__all__ = [
    "SuspensionFit",
    "deflection_response",
    "friction_direction",
    "identify_suspension",
    "response_peak_hz",
    "SELECTION_BLOCKS",
    "MAX_FIT_SAMPLES",
    "FIT_WINDOWS",
    "SELECTION_MARGIN",
    "PLAUSIBLE_FACTOR",
    "MAX_LAG_S",
    "modes",
    "read_log",
    "read_stretches",
    "simulate",
]

#: The fitted parameters, in order (Ms is held).
FITTED = ("Mus", "Ks", "Kus", "Bs", "Bus", "force_gain", "actuator_tau_s", "friction_N")
#: Starts of the actuator's lag [s], fitted as sqrt(tau) so that it stays >= 0: one 2 ms sample
#: and ten.
TAU_STARTS_S = (2e-3, 2e-2)
#: Evaluations allowed to each of the random starts (the best is then refined without a limit).
START_EVALUATIONS = 300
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
    """A suspension log as arrays ``(t, zr, zs, zus, F)``, validated (see
    :func:`coop.identification.logs.read`).

    Raises
    ------
    InputError
        Naming the file: missing columns, non-finite values, time not increasing or not
        uniform, a log too short to contain one period of the lowest mode, a plate whose
        position is constant (its sensor not logged), or neither road nor force moving (nothing
        excites the rig).

    Examples
    --------
    >>> from pathlib import Path
    >>> import coop
    >>> from coop.identification import suspension_fit
    >>> logs = Path(coop.__file__).resolve().parents[1] / "data" / "suspension"  # virtual rig
    >>> t, zr, zs, zus, F = suspension_fit.read_log(logs / "road_chirp.csv")
    >>> t.size, round(float(t[1] - t[0]), 6)  # 30 s at 500 Hz
    (15001, 0.002)
    """
    return _arrays(logs.read(path, "suspension"), Path(path).name)


def read_stretches(path: str | Path, min_seconds: float) -> tuple[list[tuple[str, tuple]], dict]:
    """A suspension log that may have gaps (:mod:`coop.identification.gaps`: dropped samples,
    missing values) as its stretches between them, each of at least ``min_seconds``, as
    :func:`read_log`'s arrays: each is fitted with its own initial state and offsets, as a log
    of its own.

    Returns
    -------
    parts : list of (str, tuple)
        ``[(name, (t, zr, zs, zus, F))]``: the file's name alone for a log without gaps (whatever
        its length: the fit checks it), else ``"LOG rows FIRST-LAST"`` per stretch kept.
    gaps : dict
        ``{}`` for a log without gaps, else :func:`coop.identification.gaps.report`.

    Raises
    ------
    InputError
        As :func:`read_log`; naming the file when no stretch between its gaps is long enough.

    Examples
    --------
    >>> from pathlib import Path
    >>> import coop
    >>> from coop.identification import suspension_fit
    >>> logs = Path(coop.__file__).resolve().parents[1] / "data" / "suspension"  # virtual rig
    >>> parts, gaps = suspension_fit.read_stretches(logs / "road_chirp.csv", 3.0)  # no gap
    >>> [name for name, _ in parts], gaps
    (['road_chirp.csv'], {})
    """

    def unusable(part) -> str | None:
        span = float(part.time_s.iloc[-1] - part.time_s.iloc[0])
        if span < min_seconds:
            return f"shorter than {min_seconds:.3g} s ({span:.3g} s)"
        if np.ptp(part.sprung_m) == 0 and np.ptp(part.unsprung_m) == 0:
            return "neither plate moves"  # the rig at rest between runs
        return None

    parts, report = gaps.split(path, "suspension", unusable, f"of at least {min_seconds:.3g} s")
    return [(name, _arrays(part, name)) for name, part in parts], report


def _arrays(df, name: str) -> tuple:
    """:func:`read_log`'s checks of a log's rows ``df`` and its arrays."""
    t = df.time_s.to_numpy()
    if t.size < 11:
        raise InputError(f"{name}: time_s", "at least 10 samples", f"{t.size}")
    h = logs.sample_period(t, name)
    for col in ("sprung_m", "unsprung_m"):
        if np.ptp(df[col]) == 0:  # the fit compares both plates' motion: one is not measured
            raise InputError(
                f"{name}: {col}",
                "a plate that moves (the fit compares both plates' motion)",
                f"a constant {df[col].iloc[0]:g} m (its sensor not logged?)",
            )
    if np.ptp(df.road_m) == 0 and np.ptp(df.force_N) == 0:
        raise InputError(
            f"{name}: road_m, force_N",
            "a road or an actuator force that excites the rig",
            "both constant",
        )
    if np.max(np.abs(np.diff(t) - h)) > 1e-3 * h:  # jittered timestamps: one sample each period
        t = t[0] + h * np.arange(t.size)
    return (
        t,
        df.road_m.to_numpy(),
        df.sprung_m.to_numpy(),
        df.unsprung_m.to_numpy(),
        df.force_N.to_numpy(),
    )


def _continuous(p: SuspensionParameters, gain: float, tau: float = 0.0):
    """``(A, B)`` in the states ``[zs, zs', zus, xi]`` (and the applied force when ``tau > 0``),
    inputs ``[zr, F, d]`` (see the module): ``F`` the commanded force, through the actuator's gain
    and, with ``tau > 0``, its first-order lag; ``d`` a force between the plates applied directly
    (the fit passes the friction, ``-Fc * direction``, there)."""
    r = p.Bus / p.Mus
    A = np.array(
        [
            [0.0, 1.0, 0.0, 0.0],
            [-p.Ks / p.Ms, -p.Bs / p.Ms, p.Ks / p.Ms, p.Bs / p.Ms],
            [0.0, 0.0, 0.0, 1.0],
            [p.Ks / p.Mus, p.Bs / p.Mus, -(p.Ks + p.Kus) / p.Mus, -(p.Bs + p.Bus) / p.Mus],
        ]
    )
    # zus' = xi + r zr, so every zus' in the equations brings r * zr with it
    road = np.array([0.0, p.Bs / p.Ms * r, r, p.Kus / p.Mus - (p.Bs + p.Bus) / p.Mus * r])
    force = np.array([0.0, 1.0 / p.Ms, 0.0, -1.0 / p.Mus])  # one newton between the plates
    if tau <= 0:
        return A, np.column_stack([road, gain * force, force])
    A5 = np.zeros((5, 5))
    A5[:4, :4], A5[:4, 4], A5[4, 4] = A, gain * force, -1.0 / tau
    B5 = np.zeros((5, 3))
    B5[:4, 0], B5[4, 1], B5[:4, 2] = road, 1.0 / tau, force
    return A5, B5


def _discrete(p: SuspensionParameters, gain: float, h: float, tau: float = 0.0):
    """scipy's first-order-hold form ``x[k+1] = Ad x[k] + Bd u[k]``, ``y = Cd x + Dd u`` (``Dd``
    carries the hold) of the model, inputs ``[zr, F, d]``, outputs ``[zs, zus]``."""
    A, B = _continuous(p, gain, tau)
    C = np.zeros((2, A.shape[0]))
    C[0, 0] = C[1, 2] = 1.0
    Ad, Bd, Cd, Dd, _ = signal.cont2discrete((A, B, C, np.zeros((2, 3))), h, method="foh")
    return Ad, Bd, Cd, Dd


def simulate(p: SuspensionParameters, gain: float, t, zr, F, tau: float = 0.0, direct=None):
    """Plate positions ``(zs, zus)`` of the linear model from rest, for logged ``zr`` and ``F``
    (with an actuator lag ``tau`` [s], and ``direct``, a force between the plates, if given).

    Examples
    --------
    At rest, without road or force, nothing moves:

    >>> import numpy as np
    >>> from coop.identification.suspension_fit import simulate
    >>> from coop.plants.suspension import SuspensionParameters
    >>> t = np.arange(0.0, 1.0, 0.002)
    >>> zs, zus = simulate(SuspensionParameters(), 1.0, t, np.zeros(t.size), np.zeros(t.size))
    >>> float(np.abs(zs).max()), float(np.abs(zus).max())
    (0.0, 0.0)
    """
    Ad, Bd, Cd, Dd = _discrete(p, gain, float(t[1] - t[0]), tau)
    extra = np.zeros(len(t)) if direct is None else np.asarray(direct, float)
    ys = _dlsim(Ad, Bd, Cd, Dd, np.column_stack([zr, F, extra]))
    return ys[:, 0], ys[:, 1]


def _free_response(Ad, Cd, n: int) -> np.ndarray:
    """``Cd Ad^k`` for ``k < n``: the outputs' response to each unit initial state, ``(n, 2, 4)``,
    by doubling (``Cd Ad^(k + m) = (Cd Ad^k) Ad^m`` for ``m`` = 1, 2, 4, ...), each doubling one
    matrix product of the rows found so far (a stack of ``2 x 4`` products is five times
    slower)."""
    out = np.empty((n,) + Cd.shape)
    out[0] = Cd
    rows = out.reshape(n * Cd.shape[0], Cd.shape[1])  # a view: row p k + i is (Cd Ad^k)[i]
    p, power, m = Cd.shape[0], Ad.copy(), 1
    while m < n:
        k = min(m, n - m)
        rows[p * m : p * (m + k)] = rows[: p * k] @ power
        power, m = power @ power, 2 * m
    return out


def deflection_response(p: SuspensionParameters, gain: float, frequencies_hz) -> np.ndarray:
    """The model's magnitude ``|(z_s - z_us)(j 2 pi f) / F(j 2 pi f)|`` [m/N], at each frequency.

    This is the Bode magnitude from the actuator force to the suspension deflection of
    eqs. (3.31)-(3.32) with the actuator column scaled by ``gain``, the curve that an empirical
    estimate from a log (``csd(F, zs - zus) / welch(F)``) is compared with.

    Examples
    --------
    >>> from coop.identification.suspension_fit import deflection_response
    >>> from coop.plants.suspension import SuspensionParameters
    >>> deflection_response(SuspensionParameters(), 1.0, [1.0, 5.0]).round(6)  # m/N
    array([0.001249, 0.000263])
    """
    A, B = _continuous(p, gain)
    c = np.array([1.0, 0.0, -1.0, 0.0])
    s = 2j * np.pi * np.asarray(frequencies_hz, dtype=float)
    return np.array(
        [abs(c @ np.linalg.solve(si * np.eye(4) - A, B[:, 1])) for si in np.atleast_1d(s)]
    )


def _transfer_functions(Ad, Bd, Cd, Dd):
    """``(num, den)``: every input-output transfer function of ``(Ad, Bd, Cd, Dd)`` over their
    common denominator ``den = det(zI - Ad)``, ``num[i, j]`` the numerator from input ``j`` to
    output ``i`` (coefficients from ``z^n`` down).

    By the Faddeev-LeVerrier recursion, ``adj(zI - A) = sum_k z^(n-1-k) M_k`` with ``M_0 = I``
    and ``M_k = A M_(k-1) + a_k I`` (``a_k`` the coefficients of ``den``), so all numerators
    come from one pass of ``n`` products. ``scipy.signal.ss2tf`` instead takes one
    eigenvalue problem per pair, and with the model's poles near ``z = 1`` its simulation was
    about 6e-7 (relative) off the state-space recursion, against about 2e-9 here (measured on
    random parameters and the shipped logs when this replaced it)."""
    n = Ad.shape[0]
    den = np.poly(Ad)
    num = np.empty(Cd.shape[:1] + Bd.shape[1:] + (n + 1,))
    num[..., 0] = 0.0
    M = np.eye(n)
    for k in range(1, n + 1):
        num[..., k] = Cd @ M @ Bd
        M = Ad @ M + den[k] * np.eye(n)
    num += Dd[..., None] * den
    return num, den


def _dlsim(Ad, Bd, Cd, Dd, u):
    """The discrete simulation from rest by one linear filter per input and output (fast, in C,
    see :func:`_transfer_functions`); inputs that are zero throughout are skipped."""
    y = np.zeros((u.shape[0], Cd.shape[0]))
    used = [j for j in range(u.shape[1]) if np.any(u[:, j])]
    if used:
        num, den = _transfer_functions(Ad, Bd, Cd, Dd)
        for i in range(Cd.shape[0]):
            for j in used:
                y[:, i] += signal.lfilter(num[i, j], den, u[:, j])
    return y


def modes(p: SuspensionParameters) -> list[dict]:
    """Open-loop modes of eq. (3.32): ``[{frequency_hz, damping}]``, ascending in frequency.

    Examples
    --------
    Eq. (3.33)'s two modes, the sprung (body) and unsprung (wheel-hop) ones:

    >>> from coop.identification.suspension_fit import modes
    >>> from coop.plants.suspension import SuspensionParameters
    >>> [round(m["frequency_hz"], 2) for m in modes(SuspensionParameters())]
    [2.54, 9.15]
    """
    A, _, _ = matrices(p)
    out = {}
    for lam in np.linalg.eigvals(A):
        wn = abs(lam)
        key = round(float(wn), 9)
        out[key] = {"frequency_hz": float(wn / (2 * np.pi)), "damping": float(-lam.real / wn)}
    return [out[k] for k in sorted(out)]


@dataclass(frozen=True)
class SuspensionFit:
    """The identified suspension.

    Examples
    --------
    See :func:`identify_suspension`.
    """

    parameters: SuspensionParameters
    force_gain: float
    Ms_held: float
    friction_N: float  # the Coulomb friction between the plates (0 for the linear model)
    confidence95: dict  # parameter -> half-width of the 95 % interval (same units)
    residual: float  # RMS of the scaled residuals at the optimum
    starts: int
    fits: list  # [{log, role, deflection_percent, tyre_percent, linear_..., fitted_s}]
    modes: list
    model: str = "friction"  # the model estimated: "friction" or "linear"
    selection: dict = None  # how it was chosen: {"by", "held_out_percent": {...}, "blocks"}
    offsets: bool = True  # initial state, offsets and drifts estimated per log
    response_peak_hz: dict = None  # {"measured", "model"}: the force-to-deflection peak
    actuator_tau_s: float = 0.0  # the actuator's first-order lag (not in the design's model)
    partial: bool = False  # interrupted (Ctrl-C): the best fit of the stages finished
    gaps: dict = field(default_factory=dict)  # logs split at their gaps: gaps.report of each

    def predict(self, path, linear: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """The plate positions ``(zs, zus)`` the fitted model gives on a log, one value per data
        row: with the log's own initial state, offsets and drifts (if the fit estimated them)
        and, unless ``linear``, the friction force of the friction model. A log with gaps is
        predicted as the fit reads it (:func:`read_stretches`, stretches of three periods of
        the model's first mode at least), each stretch from its own initial state and offsets;
        the rows between them are NaN."""
        p = self.parameters
        theta = np.r_[
            np.log([p.Mus, p.Ks, p.Kus, p.Bs, p.Bus]),
            self.force_gain,
            np.sqrt(self.actuator_tau_s),
            self.friction_N,
        ]
        lowest = min(m["frequency_hz"] for m in self.modes)
        parts, report = read_stretches(path, 3.0 / lowest)
        total = report["rows"] if report else parts[0][1][0].size
        zs, zus = np.full((2, total), np.nan)
        rows = report["used"] if report else [[1, total]]
        for (name, arrays), (first, last) in zip(parts, rows):
            seg = _segment(name, arrays)
            zs[first - 1 : last], zus[first - 1 : last] = _response(
                seg, theta, self.Ms_held, self.offsets, friction=not linear
            )
        return zs, zus

    def to_dict(self) -> dict:
        """The ``python -m coop identify suspension --json`` object."""
        p = self.parameters
        return {
            "parameters": {
                "Ms": p.Ms,
                "Mus": p.Mus,
                "Ks": p.Ks,
                "Kus": p.Kus,
                "Bs": p.Bs,
                "Bus": p.Bus,
                "force_gain": self.force_gain,
            },
            "friction_N": self.friction_N,
            "Ms_held": True,
            "confidence95": dict(self.confidence95),
            "residual": self.residual,
            "modes": list(self.modes),
            "fit": list(self.fits),
            "model": self.model,
            "selection": dict(self.selection or {}),
            "offsets_estimated": self.offsets,
            "actuator_tau_s": self.actuator_tau_s,
            "response_peak_hz": dict(self.response_peak_hz or {}),
            "partial": self.partial,
            "gaps": dict(self.gaps),
        }


def _correlation_time(r: np.ndarray, segments: int) -> float:
    """Integrated autocorrelation time of the residual segments (1 for white residuals):
    ``1 + 2 sum_k rho_k`` up to the first negative ``rho_k``, averaged over the segments."""
    taus = []
    for seg in np.array_split(r, segments):
        seg = seg - seg.mean()
        spec = np.fft.rfft(seg, 2 * seg.size)
        acf = np.fft.irfft(spec * np.conj(spec))[: seg.size]
        if acf[0] <= 0:
            continue
        rho = acf / acf[0]
        negative = np.nonzero(rho < 0)[0]
        cut = negative[0] if negative.size else rho.size
        taus.append(1.0 + 2.0 * rho[1:cut].sum())
    return float(max(np.mean(taus), 1.0)) if taus else 1.0


def friction_direction(
    t,
    zs,
    zus,
    cutoff_hz: float = FRICTION_CUTOFF_HZ,
    velocity_scale: float = FRICTION_VELOCITY_M_S,
) -> np.ndarray:
    """The direction of the plates' Coulomb friction, estimated from the logged positions:
    ``tanh(v / v0)`` of the relative velocity ``v = d(zs - zus)/dt``.

    The relative position is low-passed without phase lag (a fourth-order Butterworth at
    ``cutoff_hz``, run forwards and backwards, which an offline fit can afford) and then
    differentiated, so that encoder steps do not flip the sign; ``v0`` softens the sign where
    the plates nearly stop. The friction force is then ``friction_N * direction``, an input in the
    actuator's channel with one unknown amplitude, so the model stays linear in its states.

    Examples
    --------
    >>> from pathlib import Path
    >>> import coop
    >>> from coop.identification import suspension_fit
    >>> logs = Path(coop.__file__).resolve().parents[1] / "data" / "suspension"  # virtual rig
    >>> t, zr, zs, zus, F = suspension_fit.read_log(logs / "road_chirp.csv")
    >>> d = suspension_fit.friction_direction(t, zs, zus)
    >>> d.shape == t.shape, bool(abs(d).max() <= 1.0)
    (True, True)
    """
    h = float(t[1] - t[0])
    b, a = signal.butter(4, min(cutoff_hz * 2 * h, 0.99))
    rel = signal.filtfilt(b, a, np.asarray(zs, float) - np.asarray(zus, float))
    return np.tanh(np.gradient(rel, h) / velocity_scale)


def _jacobian(residuals, x) -> np.ndarray:
    """Forward differences with the step ``DIFF_STEP * max(1, |x_j|)``.

    The simulation is accurate to about 2e-9 relative (transfer functions with poles near
    z = 1), so the default step of about 1.5e-8 gives a Jacobian with errors of several per cent,
    and Levenberg-Marquardt stalls short of the optimum. MINPACK's own steps are also relative
    to ``|x_j|``, which vanishes for a log-mass near 0 (1 kg) or a friction near 0 N; this step
    never falls below ``DIFF_STEP``.

    Why not ``scipy.optimize.least_squares(diff_step=...)``: with ``method="lm"`` scipy hands
    the differencing to MINPACK's ``lmdif`` (``diff_step**2`` as its ``epsfcn``), whose step is
    ``diff_step * |x_j|`` and has the flaw above; only the trust-region methods step by
    ``diff_step * max(1, |x_j|)``, and changing the method would change every fitted number of
    chapter 3 and the tests that hold them.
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
    """``(parameters, force_gain, tau, friction_N)`` from the full vector
    ``[log Mus, log Ks, log Kus, log Bs, log Bus, gain, sqrt(tau), friction_N]``."""
    Mus, Ks, Kus, Bs, Bus = np.exp(theta[:5])
    return (
        SuspensionParameters(Ms=Ms, Mus=Mus, Ks=Ks, Kus=Kus, Bs=Bs, Bus=Bus),
        float(theta[5]),
        float(theta[6]) ** 2,
        float(theta[7]),
    )


#: Blocks each training log is cut into for the held-out choice between the friction and the
#: linear model (the even blocks train and the odd ones score, then the other way round).
SELECTION_BLOCKS = 6
#: Most samples of one training log that the fit simulates: 60 s at 500 Hz. A longer log is
#: fitted on :data:`FIT_WINDOWS` windows of a quarter of that, spread evenly over it, each with
#: its own initial state and offsets, so that the fit's time stops growing with a log's length
#: (a 120 s log took 50 s, a 15-minute one would take minutes). Its scores are still those of
#: the whole log. Shorter logs are fitted whole, as before.
MAX_FIT_SAMPLES = 30_000
FIT_WINDOWS = 4
#: How much better [fit percentage points] the friction model must predict the held-out blocks
#: to be kept over the linear one.
SELECTION_MARGIN = 0.1


@dataclass(frozen=True)
class _Segment:
    """A stretch of one log with everything the residual needs, precomputed."""

    log: str
    t: np.ndarray
    zr: np.ndarray
    zs: np.ndarray
    zus: np.ndarray
    F: np.ndarray
    direction: np.ndarray  # the friction direction, estimated on the whole log
    scale: tuple  # spreads of zs and zus (of the whole log)

    def part(self, lo: int, hi: int) -> "_Segment":
        sl = slice(lo, hi)
        return _Segment(
            self.log,
            self.t[sl],
            self.zr[sl],
            self.zs[sl],
            self.zus[sl],
            self.F[sl],
            self.direction[sl],
            self.scale,
        )


def _fit_windows(seg: _Segment, limit: int = MAX_FIT_SAMPLES, shortest: int = 1) -> list[_Segment]:
    """The stretches of a training log that the fit simulates (see :data:`MAX_FIT_SAMPLES`):
    at most ``limit`` samples, in windows of at least ``shortest`` (none if fewer are left). A
    log split at its gaps shares its limit among its stretches, so that its fit's time and
    memory are bounded as a log's without gaps are."""
    if seg.t.size <= limit:
        return [seg]
    count = min(FIT_WINDOWS, limit // shortest)
    if count == 0:
        return []
    size = limit // count
    return [seg.part(lo, lo + size) for lo in np.linspace(0, seg.t.size - size, count).astype(int)]


def _segment(name: str, data) -> _Segment:
    t, zr, zs, zus, F = data
    return _Segment(
        name,
        t,
        zr,
        zs,
        zus,
        F,
        friction_direction(t, zs, zus),
        (float(np.std(zs)) or 1.0, float(np.std(zus)) or 1.0),
    )


def _response(seg: _Segment, theta, Ms, offsets: bool, friction: bool = True):
    """The model's plate positions on a segment: the simulation from rest plus, with ``offsets``,
    the initial state, offsets and drifts that fit the segment best (linear least squares on the
    scaled errors; see the module). ``friction=False`` leaves the friction force out (the linear
    part of the model)."""
    prm, gain, tau, fc = _params(theta, Ms)
    Ad, Bd, Cd, Dd = _discrete(prm, gain, float(seg.t[1] - seg.t[0]), tau)
    direct = -fc * seg.direction if friction and fc != 0.0 else np.zeros(seg.t.size)
    y = _dlsim(Ad, Bd, Cd, Dd, np.column_stack([seg.zr, seg.F, direct]))
    if not offsets:
        return y[:, 0], y[:, 1]
    sx, su = seg.scale
    gram, rhs = 0.0, 0.0
    whole = list(_offset_basis(seg, y, Ad, Cd)) if seg.t.size <= OFFSET_CHUNK else None
    for _, basis, err in whole or _offset_basis(seg, y, Ad, Cd):
        gram, rhs = gram + basis.T @ basis, rhs + basis.T @ err
    d = 1.0 / np.sqrt(np.where(np.diag(gram) > 0, np.diag(gram), 1.0))
    scaled = gram * d[:, None] * d[None, :]
    try:  # the normal equations of columns scaled to unit norm: fast, well conditioned here
        coef = d * np.linalg.solve(scaled, d * rhs)
    except np.linalg.LinAlgError:  # singular: the least-norm solution, as lstsq of the basis
        coef = d * np.linalg.lstsq(scaled, d * rhs, rcond=None)[0]
    zs, zus = y[:, 0].copy(), y[:, 1].copy()
    for part, basis, _ in whole or _offset_basis(seg, y, Ad, Cd):  # formed again if chunked
        fitted = basis @ coef
        zs[part] += sx * fitted[: fitted.size // 2]
        zus[part] += su * fitted[fitted.size // 2 :]
    return zs, zus


#: Samples of a stretch whose offset basis (see :func:`_offset_basis`) is formed at once. A
#: stretch that the fit simulates is shorter and takes one chunk; the whole-log scores of a
#: long log accumulate their normal equations chunk by chunk, so that their memory stays that
#: of the log (a 37-minute log at 500 Hz peaked at 579 MB with the basis formed whole).
OFFSET_CHUNK = 1 << 16


def _offset_basis(seg: _Segment, y, Ad, Cd):
    """``(slice, basis, err)`` per chunk of :data:`OFFSET_CHUNK` samples of ``seg``: the scaled
    columns of the initial state's free response, the two offsets and the two drifts, rows
    ``zs`` then ``zus``, and the scaled errors of the simulation ``y`` from rest."""
    n, m = seg.t.size, Ad.shape[0]
    sx, su = seg.scale
    tau_ = (seg.t - seg.t[0]) / max(seg.t[-1] - seg.t[0], 1e-12)
    start, step = Cd, None
    for lo in range(0, n, OFFSET_CHUNK):
        part = slice(lo, min(lo + OFFSET_CHUNK, n))
        k = part.stop - lo
        free = _free_response(Ad, start, k)  # (k, 2, states): Cd Ad^j for j in the chunk
        basis = np.zeros((2 * k, m + 4))  # initial state, offsets (2), drifts (2)
        basis[:k, :m], basis[:k, m], basis[:k, m + 2] = (
            free[:, 0, :] / sx,
            1.0 / sx,
            tau_[part] / sx,
        )
        basis[k:, :m], basis[k:, m + 1], basis[k:, m + 3] = (
            free[:, 1, :] / su,
            1.0 / su,
            tau_[part] / su,
        )
        err = np.concatenate([(seg.zs[part] - y[part, 0]) / sx, (seg.zus[part] - y[part, 1]) / su])
        yield part, basis, err
        if part.stop < n:  # Ad^OFFSET_CHUNK once, for the chunks after the first
            step = np.linalg.matrix_power(Ad, OFFSET_CHUNK) if step is None else step
            start = start @ step


def _fits(seg: _Segment, theta, Ms, offsets) -> dict:
    """The deflection and tyre fits of a segment, of the model and of its linear part."""
    out = {}
    for prefix, friction in (("", True), ("linear_", False)):
        zs_hat, zus_hat = _response(seg, theta, Ms, offsets, friction)
        out[f"{prefix}deflection_percent"] = fit_percent(seg.zs - seg.zus, zs_hat - zus_hat)
        out[f"{prefix}tyre_percent"] = fit_percent(seg.zus - seg.zr, zus_hat - seg.zr)
    return out


def _least_squares(segments, start, free, Ms, offsets, max_nfev: int = 2000):
    """Levenberg-Marquardt over the ``free`` entries of the full vector ``start`` (see
    :func:`_params`; :func:`_jacobian` for the steps). Returns the result and the full optimum."""
    size = 2 * sum(seg.t.size for seg in segments)

    def full(q):
        x = start.copy()
        x[free] = q
        return x

    def residuals(q):
        theta = full(q)
        try:
            with np.errstate(all="ignore"):
                r = np.concatenate(
                    [
                        np.concatenate([zs - seg.zs, zus - seg.zus])
                        / np.repeat(seg.scale, seg.t.size)
                        for seg in segments
                        for zs, zus in [_response(seg, theta, Ms, offsets)]
                    ]
                )
        except (
            linalg.LinAlgError,
            np.linalg.LinAlgError,
            ValueError,
            OverflowError,
            ZeroDivisionError,
        ):
            r = None
        # a trial step into absurd parameters (a model that overflows) is answered with a huge
        # residual, so that Levenberg-Marquardt rejects it and shortens the step
        return r if r is not None and np.all(np.isfinite(r)) else np.full(size, 1e6)

    res = optimize.least_squares(
        residuals,
        start[free],
        jac=lambda x: _jacobian(residuals, x),
        method="lm",
        x_scale="jac",
        max_nfev=max_nfev,
        ftol=1e-12,
        xtol=1e-12,
        gtol=1e-12,
    )
    return res, full(res.x)


def _blocks(seg: _Segment, count: int) -> list[_Segment]:
    edges = np.linspace(0, seg.t.size, count + 1).astype(int)
    return [seg.part(lo, hi) for lo, hi in zip(edges[:-1], edges[1:])]


def _held_out_percent(segments, theta, free, Ms, offsets, blocks: int) -> float:
    """Two-fold cross-validation over alternate blocks of every training log: the mean of the
    deflection and tyre fits of the model, fitted from ``theta`` on one fold, on the other fold."""
    parts = [_blocks(seg, blocks) for seg in segments]
    folds = ([b for p in parts for b in p[0::2]], [b for p in parts for b in p[1::2]])
    scores = []
    for fit_on, score_on in (folds, folds[::-1]):
        _, fold_theta = _least_squares(fit_on, theta, free, Ms, offsets)
        for b in score_on:
            row = _fits(b, fold_theta, Ms, offsets)
            scores.append(0.5 * (row["deflection_percent"] + row["tyre_percent"]))
    return float(np.mean(scores))


def response_peak_hz(logs_data, p: SuspensionParameters | None = None, gain: float = 1.0) -> float:
    """The frequency [Hz] of the largest force-to-deflection magnitude between 0.5 Hz and 15 Hz:
    of the logs (``[(t, zr, zs, zus, F), ...]``, the Welch estimate ``|P_Fy| / P_FF`` with linear
    detrending, averaged over those whose force varies, at frequencies where the force's power is
    at least 1 % of its peak) or, with ``p``, of the model (:func:`deflection_response`).
    ``nan`` when no log drives the actuator.

    Examples
    --------
    >>> from coop.identification.suspension_fit import response_peak_hz
    >>> from coop.plants.suspension import SuspensionParameters
    >>> round(response_peak_hz([], SuspensionParameters()), 2)  # the model's: by the body mode
    2.53
    """
    if p is not None:
        grid = np.linspace(0.5, 15.0, 2901)
        return float(grid[np.argmax(deflection_response(p, gain, grid))])
    curves = []
    for t, _, zs, zus, F in logs_data:
        if np.std(F) == 0:
            continue
        fs = 1.0 / float(t[1] - t[0])
        per = min(F.size, int(2 ** np.ceil(np.log2(max(fs * 8.0, 16)))))  # bins of 1/8 Hz or finer
        f, pff = signal.welch(F, fs=fs, nperseg=per, detrend="linear")
        _, pfy = signal.csd(F, zs - zus, fs=fs, nperseg=per, detrend="linear")
        # only where the force has energy: elsewhere the ratio is the offsets' drift over noise
        driven = pff >= 0.01 * pff.max()
        curves.append((f, np.where(driven, np.abs(pfy) / np.where(pff > 0, pff, np.inf), np.nan)))
    if not curves:
        return float("nan")
    # logs of other lengths or rates have other frequency bins: each is read on the first's
    f = curves[0][0]
    stack = np.array(
        [c if np.array_equal(fc, f) else np.interp(f, fc, c, np.nan, np.nan) for fc, c in curves]
    )
    count = np.sum(np.isfinite(stack), axis=0)
    with np.errstate(all="ignore"):
        mag = np.log(np.nansum(stack, axis=0) / count)  # nan where no log drives the actuator
    band = np.flatnonzero((f >= 0.5) & (f <= 15.0) & np.isfinite(mag))
    if band.size == 0:
        return float("nan")
    i = band[np.argmax(mag[band])]
    if 0 < i < f.size - 1 and np.all(np.isfinite(mag[i - 1 : i + 2])):  # a parabola through the
        # peak bin and its neighbours (log magnitude)
        a, b, c = mag[i - 1], mag[i], mag[i + 1]
        shift = 0.5 * (a - c) / (a - 2 * b + c) if a - 2 * b + c < 0 else 0.0
        return float(f[i] + shift * (f[1] - f[0]))
    return float(f[i])


#: How far [factor] an identified stiffness or damping ratio (to its mass), the mass ratio or the
#: actuator gain's magnitude may lie from the sheet's before it is refused as implausible (a worn
#: rig's springs can be several times the sheet's; a log in millimetres is a thousand times off).
PLAUSIBLE_FACTOR = 20.0
#: Longest plausible actuator lag [s].
MAX_LAG_S = 0.2


def _plausible(
    prm: SuspensionParameters,
    gain: float,
    tau: float,
    friction_N: float,
    sheet: SuspensionParameters,
) -> None:
    """Refuse a fit no active suspension can have (see :data:`PLAUSIBLE_FACTOR`)."""
    cause = (
        "check the logs' units (s, m, N: a time column in ms?), the columns' order, and that "
        "the plates move"
    )
    checks = {
        "Ks/Ms": (prm.Ks / prm.Ms, sheet.Ks / sheet.Ms),
        "Kus/Mus": (prm.Kus / prm.Mus, sheet.Kus / sheet.Mus),
        "Bs/Ms": (prm.Bs / prm.Ms, sheet.Bs / sheet.Ms),
        "Bus/Mus": (prm.Bus / prm.Mus, sheet.Bus / sheet.Mus),
        "Mus/Ms": (prm.Mus / prm.Ms, sheet.Mus / sheet.Ms),
        "|force_gain|": (abs(gain), 1.0),
    }
    for name, (value, ref) in checks.items():
        near_sheet(name, value, ref, PLAUSIBLE_FACTOR, cause)
    if friction_N < 0:
        raise ImplausibleModel(
            "friction_N", f"{friction_N:.4g} N (a negative dry friction)", cause
        )
    if tau > MAX_LAG_S:
        raise ImplausibleModel(
            "actuator_tau_s", f"{tau:.4g} s", f"an actuator lag above {MAX_LAG_S} s; {cause}"
        )


def identify_suspension(
    train,
    validate=(),
    Ms: float = DEFAULT_MS,
    starts: int = 4,
    seed: int = 0,
    start_from: SuspensionParameters = SuspensionParameters(),
    friction: bool | None = None,
    offsets: bool = True,
    actuator_lag: bool = True,
    blocks: int = SELECTION_BLOCKS,
) -> SuspensionFit:
    """Fit ``Mus, Ks, Kus, Bs, Bus``, ``force_gain``, the actuator's lag ``actuator_tau_s`` and, if
    the friction model is chosen, the plates' Coulomb friction ``friction_N`` to logs, with ``Ms``
    held (see the module). A Ctrl-C after the first start returns the best fit of the stages
    finished, marked ``partial`` (its ``selection`` says how far it got); before it, the
    ``KeyboardInterrupt`` propagates.

    Parameters
    ----------
    train, validate : sequence of paths
        Logs to fit, and logs only to report the fit on.
    Ms : float
        The held sprung mass [kg] (the data fix only ratios to the masses).
    starts : int
        Least-squares starts of the linear model: the nominal sheet (``start_from``, scaled to
        ``Ms`` and to the logs' measured first mode, see :func:`response_peak_hz`) and
        ``starts - 1`` seeded starts spread by a factor of up to 2 around it, each with both
        actuator signs. The best is kept; the friction model starts from it.
    friction : bool or None
        ``None`` (the default): fit both the friction and the linear model and keep the one with
        the better held-out fit over alternate blocks of the training logs (the friction model by
        more than :data:`SELECTION_MARGIN`). ``True`` or ``False`` forces one.
    offsets : bool
        Estimate each log's (and block's) initial state, sensor offsets and drifts (the default);
        ``False`` simulates from rest without offsets.
    actuator_lag : bool
        Fit a first-order lag between the commanded and the applied force (the default); its
        time constant is reported, and the linear model the design uses leaves it out.
    blocks : int
        Blocks per training log for the held-out choice (at least 2).

    Raises
    ------
    InputError
        Bad logs (naming the file and the column), ``Ms <= 0``, no training log.

    Examples
    --------
    A round trip through the virtual rig (Table 3.5's values, 0.03 N of friction), one start on
    one log:

    >>> from pathlib import Path
    >>> import coop
    >>> from coop.identification import suspension_fit
    >>> logs = Path(coop.__file__).resolve().parents[1] / "data" / "suspension"  # virtual rig
    >>> fit = suspension_fit.identify_suspension([logs / "force_chirp.csv"], starts=1)
    >>> round(fit.parameters.Ks), round(fit.parameters.Kus), fit.model
    (900, 2299, 'friction')
    """
    Ms = validation.positive("Ms", Ms)
    starts = validation.integer_at_least("starts", starts, 1)
    blocks = validation.integer_at_least("blocks", blocks, 2)
    for name, value in (
        ("friction", friction),
        ("offsets", offsets),
        ("actuator_lag", actuator_lag),
    ):
        allowed = (None, True, False) if name == "friction" else (True, False)
        if value not in allowed or (value is not None and not isinstance(value, bool)):
            raise InputError(name, " or ".join(map(repr, allowed)), repr(value))
    train, validate = [Path(p) for p in train], [Path(p) for p in validate]
    if not train:
        raise InputError("LOG", "at least one training log")
    nominal = start_from
    lowest = min(m["frequency_hz"] for m in modes(nominal))
    split = {}  # a log with gaps: its stretches, each fitted as a log of its own
    logs_of = {"train": [], "validate": []}  # [(name, arrays, which log)]
    for role, paths in (("train", train), ("validate", validate)):
        for p in paths:
            parts, report = read_stretches(p, 3.0 / lowest)
            logs_of[role] += [(name, arrays, len(logs_of[role])) for name, arrays in parts]
            if report:
                split[p.name] = report
    train, validate = logs_of["train"], logs_of["validate"]
    for name, (t, *_), _ in train:
        if t[-1] - t[0] < 3.0 / lowest:
            raise InputError(
                f"{name}: time_s",
                f"a log of at least {3.0 / lowest:.1f} s "
                f"(three periods of the lowest nominal mode, {lowest:.2f} Hz)",
                f"{t[-1] - t[0]:.3g} s",
            )
    whole = [_segment(name, arrays) for name, arrays, _ in train + validate]  # scored whole
    left = {log: MAX_FIT_SAMPLES for *_, log in train}  # a log's stretches share its limit
    windows = []
    for seg, (*_, log) in zip(whole, train):
        # a later stretch's windows span three periods of the lowest mode, as a stretch does
        first = left[log] == MAX_FIT_SAMPLES
        shortest = 1 if first else math.ceil(3.0 / lowest / (seg.t[1] - seg.t[0]))
        windows.append(_fit_windows(seg, left[log], shortest))
        left[log] -= sum(w.t.size for w in windows[-1])
    segments = [w for log in windows for w in log]

    ratio = Ms / nominal.Ms  # a start consistent with the held mass
    # ... and with the measured first mode: the stiffnesses scaled by the squared ratio of the
    # logs' force-to-deflection peak to the sheet's, the dampers by its square root (same damping
    # ratios). A worn rig can sit far from the sheet, outside the spread of the random starts.
    measured_peak = response_peak_hz([arrays for _, arrays, _ in train])
    k = (
        (measured_peak / response_peak_hz(None, nominal)) ** 2
        if np.isfinite(measured_peak)
        else 1.0
    )
    base = np.log(
        [
            nominal.Mus * ratio,
            nominal.Ks * ratio * k,
            nominal.Kus * ratio * k,
            nominal.Bs * ratio * np.sqrt(k),
            nominal.Bus * ratio * np.sqrt(k),
        ]
    )
    h = float(segments[0].t[1] - segments[0].t[0])
    rng = np.random.default_rng(seed)
    candidates = [np.r_[base, s, 0.0, 0.0] for s in (1.0, -1.0)]
    for _ in range(starts - 1):
        spread = base + rng.uniform(-np.log(2), np.log(2), size=5)
        candidates += [np.r_[spread, s * rng.uniform(0.5, 2.0), 0.0, 0.0] for s in (1.0, -1.0)]
    # the starts without the lag (a lag free from the start can run off to absurd values and
    # take thousands of evaluations), then the lag from the best of them, from two values
    no_lag = np.array([True] * 6 + [False, False])
    free_linear = np.array([True] * 6 + [actuator_lag, False])
    linear, fitted, done = None, {}, 0
    try:  # Ctrl-C after the first start keeps the best fit of the stages finished
        for x0 in candidates:
            res, theta = _least_squares(
                segments, x0, no_lag, Ms, offsets, max_nfev=START_EVALUATIONS
            )
            done += 1
            if linear is None or res.cost < linear[0].cost:
                linear = (res, theta, no_lag)
        if actuator_lag:
            for tau0 in TAU_STARTS_S:
                res, theta = _least_squares(
                    segments, np.r_[linear[1][:6], np.sqrt(tau0), 0.0], free_linear, Ms, offsets
                )
                if res.cost < linear[0].cost or linear[2] is no_lag:
                    linear = (res, theta, free_linear)
        else:
            linear = _least_squares(segments, linear[1], free_linear, Ms, offsets) + (free_linear,)
        fitted["linear"] = linear
        if friction is not False:
            free_friction = free_linear.copy()
            free_friction[7] = True
            res, theta = _least_squares(segments, linear[1], free_friction, Ms, offsets)
            fitted["friction"] = (res, theta, free_friction)
        if friction is None:
            usable = max(
                2, min(blocks, int(min(seg.t.size for seg in segments) * h * lowest / 3.0))
            )
            held = {
                m: _held_out_percent(segments, th, fr, Ms, offsets, usable)
                for m, (_, th, fr) in fitted.items()
            }
            # the larger model must earn its parameter: it is kept only if it predicts the
            # held-out blocks better by more than SELECTION_MARGIN points
            model = (
                "friction"
                if "friction" in held and held["friction"] > held["linear"] + SELECTION_MARGIN
                else "linear"
            )
            selection = {
                "by": "held-out fit over alternate blocks of the training logs",
                "blocks": usable,
                "held_out_percent": held,
            }
        else:
            model = "friction" if friction else "linear"
            selection = {"by": f"forced (friction={friction})"}
        partial = False
    except KeyboardInterrupt:
        if linear is None:
            raise
        fitted.setdefault("linear", linear)
        model = "friction" if friction and "friction" in fitted else "linear"
        selection = {
            "by": f"interrupted (Ctrl-C) after {done} of {len(candidates)} starts: the best "
            f"{model} fit of the stages finished"
        }
        partial = True
    best, theta, free = fitted[model]
    prm, gain, tau, fc = _params(theta, Ms)
    _plausible(prm, gain, tau, fc, nominal)
    m, k = best.fun.size, best.x.size
    s2 = 2 * best.cost / max(m - k, 1) * _correlation_time(best.fun, len(segments) * 2)
    sd_free = np.sqrt(np.clip(np.diag(s2 * linalg.pinv(best.jac.T @ best.jac)), 0, None))
    sd = np.zeros(theta.size)
    sd[free] = sd_free
    values = [prm.Mus, prm.Ks, prm.Kus, prm.Bs, prm.Bus]
    conf = {name: float(1.96 * v * s) for name, v, s in zip(FITTED[:5], values, sd[:5])}
    conf["force_gain"] = float(1.96 * sd[5])
    if free[6]:  # the lag was fitted (not when an interrupt came before its stage)
        conf["actuator_tau_s"] = float(
            1.96 * 2 * abs(theta[6]) * sd[6]
        )  # d(tau) = 2 sqrt(tau) d(sqrt(tau))
    if model == "friction":
        conf["friction_N"] = float(1.96 * sd[7])
    rows = (
        [
            {"log": seg.log, "role": "train", **_fits(seg, theta, Ms, offsets)}
            | {"fitted_s": sum(w.t.size - 1 for w in log) * h}  # all of it, or its windows
            for seg, log in zip(whole, windows)
        ]
        + [
            {"log": seg.log, "role": "validate", **_fits(seg, theta, Ms, offsets)}
            | {"fitted_s": 0.0}  # only scored
            for seg in whole[len(train) :]
        ]
    )
    peak = {"measured": measured_peak, "model": response_peak_hz(None, prm, gain)}
    return SuspensionFit(
        prm,
        gain,
        Ms,
        fc,
        conf,
        float(np.sqrt(2 * best.cost / m)),
        len(candidates),
        rows,
        modes(prm),
        model,
        selection,
        offsets,
        peak,
        tau,
        partial,
        split,
    )
