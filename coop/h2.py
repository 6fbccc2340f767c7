"""The H2 norm of LTI systems (thesis sections 2.2-2.3), two ways, and Parseval.

The system is eq. (2.1): ``x' = A x + H w``, ``z = C x + E w`` (continuous
time), or its discrete-time analogue ``x[n+1] = A x[n] + H w[n]``.

The H2 norm is computed two ways, as in the thesis:

* :func:`coop.h2_squared_gramian`: ``Tr(H' Po H)`` with the observability Gramian
  ``Po`` of eq. (2.18)-(2.19);
* :func:`h2_squared_lmi`: the LMI infimum of eq. (2.20).

All functions return the *squared* norm, the quantity the thesis works with
(``J2`` is a squared norm), except :func:`coop.h2_norm`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import linalg

from coop import validation
from coop.errors import InputError
from coop.lyapunov import lyapunov, require_stable
from coop.sdp import lmi
from coop.sdp.lmi import cp

__all__ = [
    "LMIResult",
    "LTISystem",
    "as_system",
    "frequency_energy",
    "h2_norm",
    "h2_squared_gramian",
    "h2_squared_lmi",
    "impulse_energy",
]


@dataclass(frozen=True)
class LTISystem:
    """A validated system ``(A, H, C, E)`` of eq. (2.1), as :func:`as_system` returns it.

    Attributes
    ----------
    A, H, C, E : ndarray
        State, input, output and feedthrough matrices (``E`` zeros when not given).
    discrete : bool

    Examples
    --------
    >>> from coop.h2 import as_system
    >>> as_system([[-1.0]], [[1.0]], [[1.0]]).E
    array([[0.]])
    """

    A: np.ndarray
    H: np.ndarray
    C: np.ndarray
    E: np.ndarray
    discrete: bool


def as_system(
    A: Any, H: Any = None, C: Any = None, E: Any = None, discrete: bool | None = None
) -> LTISystem:
    """Validate a system given as matrices or as a ``control.StateSpace``.

    A ``control.StateSpace`` passed as ``A`` supplies ``H = B`` and ``E = D``;
    its ``dt`` decides ``discrete`` unless that is given.

    Parameters
    ----------
    A : array_like or control.StateSpace
        The state matrix ``(n, n)``, or a whole system.
    H, C, E : array_like, optional
        ``(n, nw)``, ``(nz, n)`` and ``(nz, nw)`` of eq. (2.1); ``H`` and ``C`` are required
        with matrices, ``E`` defaults to zeros.
    discrete : bool, optional
        Discrete time; ``False`` for matrices unless given.

    Returns
    -------
    LTISystem

    Raises
    ------
    InputError
        Naming the matrix whose shape or entries (non-finite) are wrong, or the missing ones.

    Examples
    --------
    >>> import control
    >>> from coop.h2 import as_system
    >>> sys = as_system(control.ss([[-1.0]], [[1.0]], [[2.0]], [[0.0]], 0.1))
    >>> sys.discrete, float(sys.C[0, 0])
    (True, 2.0)
    >>> as_system([[-1.0]], [[1.0]], [[1.0, 0.0]])  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.InputError: C: expected ...
    """
    if all(hasattr(A, attr) for attr in ("A", "B", "C", "D")):
        sys = A
        if discrete is None:
            dt = getattr(sys, "dt", 0)
            discrete = bool(dt) and dt is not None
        A, H, C, E = validation.state_space("sys", sys)
    else:
        if H is None or C is None:
            raise InputError(
                "H, C", "the input matrix H and output matrix C (or a control.StateSpace)"
            )
        A = validation.matrix("A", A, square=True)
        n = A.shape[0]
        H = validation.matrix("H", H, rows=n)
        C = validation.matrix("C", C, cols=n)
        E = (
            np.zeros((C.shape[0], H.shape[1]))
            if E is None
            else validation.matrix("E", E, rows=C.shape[0], cols=H.shape[1])
        )
    return LTISystem(A, H, C, E, bool(discrete))


def _finite_norm(sys: LTISystem) -> LTISystem:
    """``sys``, if its H2 norm can be finite: a continuous-time system must be strictly proper."""
    if not sys.discrete and np.any(sys.E != 0):
        raise InputError(
            "E",
            "E = 0 (a strictly proper system); the continuous-time H2 norm "
            "of a system with feedthrough is infinite, eq. (2.17)",
        )
    return sys


def h2_squared_gramian(
    A: Any, H: Any = None, C: Any = None, E: Any = None, discrete: bool | None = None
) -> float:
    """Squared H2 norm via the observability Gramian, eq. (2.18).

    ``||H_wz||_2^2 = Tr(H' Po H)`` with ``A' Po + Po A + C' C = 0``. In
    discrete time, ``A' Po A - Po + C' C = 0`` and the feedthrough adds
    ``Tr(E' E)``.

    Parameters
    ----------
    A : array_like or control.StateSpace
        The state matrix, or a whole system.
    H, C, E : array_like, optional
        The input, output and feedthrough matrices of eq. (2.1).
    discrete : bool, optional
        Discrete time (detected from a ``control.StateSpace``).

    Returns
    -------
    float
        ``Tr(H' Po H)`` (plus ``Tr(E'E)`` in discrete time).

    Raises
    ------
    InputError
        If a continuous-time system is not strictly proper (``E != 0``): its
        H2 norm is infinite, eq. (2.16)-(2.17).
    NotStableError
        If ``A`` is not stable.

    Examples
    --------
    >>> import coop
    >>> coop.h2_squared_gramian([[-1.0]], [[1.0]], [[1.0]])   # Po = 1/2 solves -2 Po + 1 = 0
    0.5
    """
    sys = _finite_norm(as_system(A, H, C, E, discrete))
    Po = lyapunov(sys.A, sys.C.T @ sys.C, discrete=sys.discrete)
    value = float(np.trace(sys.H.T @ Po @ sys.H))
    if sys.discrete:
        value += float(np.trace(sys.E.T @ sys.E))
    return value


def h2_norm(
    A: Any, H: Any = None, C: Any = None, E: Any = None, discrete: bool | None = None
) -> float:
    """The H2 norm itself, eq. (2.14): the square root of :func:`h2_squared_gramian`.

    Parameters
    ----------
    A : array_like or control.StateSpace
        The state matrix, or a whole system (then ``H, C, E`` are taken from it).
    H, C, E : array_like, optional
        The input, output and feedthrough matrices of eq. (2.1).
    discrete : bool, optional
        Discrete time (detected from a ``control.StateSpace``).

    Returns
    -------
    float

    Raises
    ------
    InputError, NotStableError
        As :func:`h2_squared_gramian`.

    Examples
    --------
    >>> import coop
    >>> round(coop.h2_norm([[-1.0]], [[1.0]], [[1.0]]), 6)   # 1/(s + 1): sqrt(1/2)
    0.707107
    """
    return float(np.sqrt(h2_squared_gramian(A, H, C, E, discrete)))


@dataclass(frozen=True)
class LMIResult:
    """Result of the LMI (2.20): value, minimiser and rebuilt certificate.

    Attributes
    ----------
    value : float
        The optimal ``Tr(H' P H)`` (plus ``Tr(E'E)`` in discrete time).
    P : ndarray
        The minimiser, symmetrised.
    certificate : coop.sdp.lmi.Certificate
        The LMI (2.20) and ``P > 0`` rebuilt from ``P`` with their eigenvalue margins.

    Examples
    --------
    >>> from coop.h2 import h2_squared_lmi
    >>> r = h2_squared_lmi([[-1.0]], [[1.0]], [[1.0]])
    >>> r.certificate.verified
    True
    """

    value: float
    P: np.ndarray
    certificate: lmi.Certificate


def h2_squared_lmi(
    A: Any,
    H: Any = None,
    C: Any = None,
    E: Any = None,
    discrete: bool | None = None,
    margin: float = 0.0,
    solver: str | None = None,
) -> LMIResult:
    """Squared H2 norm as the LMI infimum of eq. (2.20).

    ``inf { Tr(H' P H) : P > 0, A' P + P A + C' C < 0 }``, posed as
    ``A' P + P A + C' C <= -margin * I`` (discrete time:
    ``A' P A - P + C' C <= -margin * I``). With ``margin = 0`` the value is
    the infimum, which equals :func:`coop.h2_squared_gramian` (eq. 2.22); with
    ``margin > 0`` every returned ``P`` is a strict certificate and the value
    lies above the norm, approaching it as ``margin -> 0``.

    Parameters
    ----------
    A : array_like or control.StateSpace
        The state matrix, or a whole system.
    H, C, E : array_like, optional
        As :func:`as_system`.
    discrete : bool, optional
    margin : float
        ``>= 0``; the strictness of the Lyapunov inequality.
    solver : str, optional
        A cvxpy solver name; Clarabel by default.

    Returns
    -------
    LMIResult

    Raises
    ------
    InputError
        If a continuous-time system has ``E != 0`` (infinite norm, eq. 2.17), or ``margin`` is
        negative or not finite.
    Infeasible
        If the LMI is infeasible (``A`` not stable).
    SolverFailure
        If the solver fails or is inaccurate.

    References
    ----------
    Thesis eqs. (2.20)-(2.22).

    Examples
    --------
    >>> from coop.h2 import h2_squared_lmi
    >>> round(h2_squared_lmi([[-1.0]], [[1.0]], [[1.0]]).value, 6)  # the Gramian's 1/2
    0.5
    """
    sys = _finite_norm(as_system(A, H, C, E, discrete))
    margin = float(margin)
    if not np.isfinite(margin) or margin < 0:
        raise InputError("margin", "a finite number >= 0", repr(margin))
    n = sys.A.shape[0]
    P = cp.Variable((n, n), symmetric=True)
    Q = sys.C.T @ sys.C
    if sys.discrete:
        lhs = sys.A.T @ P @ sys.A - P + Q
    else:
        lhs = sys.A.T @ P + P @ sys.A + Q
    constraints = [lmi.psd(-lhs - margin * np.eye(n)), P >> 0]
    problem = cp.Problem(cp.Minimize(cp.trace(sys.H.T @ P @ sys.H)), constraints)
    value = lmi.solve(problem, "H2 LMI (2.20)", solver)
    if sys.discrete:
        value += float(np.trace(sys.E.T @ sys.E))
    Pv = (P.value + P.value.T) / 2
    if sys.discrete:
        rebuilt = -(sys.A.T @ Pv @ sys.A - Pv + Q)
    else:
        rebuilt = -(sys.A.T @ Pv + Pv @ sys.A + Q)
    cert = lmi.certificate(
        [Pv], {"(2.20) Lyapunov inequality": rebuilt - margin * np.eye(n), "P > 0": Pv}
    )
    return LMIResult(value, Pv, cert)


def impulse_energy(
    A: Any, H: Any = None, C: Any = None, t_final: float = 20.0, n_points: int = 20001
) -> tuple[np.ndarray, np.ndarray, float]:
    """Time-domain side of Parseval (eq. 2.15): the impulse response and its energy.

    Returns the sample times, the response ``h(t) = C e^{At} H`` (shape
    ``(len(t), nz, nw)``) and ``int_0^T Tr(h' h) dt`` by the trapezoidal
    rule. For a stable system and ``T`` long enough this approaches the
    squared H2 norm.

    Parameters
    ----------
    A, H, C : array_like
        A continuous-time system of eq. (2.1) (``E = 0``), or a ``control.StateSpace`` as ``A``.
    t_final : float
        ``T > 0`` [s].
    n_points : int
        ``>= 3`` sample times on ``[0, T]``.

    Returns
    -------
    t : ndarray, (n_points,)
    response : ndarray, (n_points, nz, nw)
    energy : float

    Examples
    --------
    >>> from coop.h2 import impulse_energy
    >>> t, h, energy = impulse_energy([[-1.0]], [[1.0]], [[1.0]])  # h(t) = exp(-t)
    >>> round(energy, 6)
    0.5
    """
    sys = as_system(A, H, C, None, False)
    t_final = validation.positive("t_final", t_final)
    n_points = validation.integer_at_least("n_points", n_points, 3)
    t = np.linspace(0.0, t_final, n_points)
    step = linalg.expm(sys.A * (t[1] - t[0]))
    x = sys.H.copy()
    resp = np.empty((n_points, sys.C.shape[0], sys.H.shape[1]))
    for k in range(n_points):
        resp[k] = sys.C @ x
        x = step @ x
    energy = float(np.trapezoid(np.sum(resp**2, axis=(1, 2)), t))
    return t, resp, energy


def frequency_energy(
    A: Any, H: Any = None, C: Any = None, omega_max: float = 1e4, n_points: int = 200001
) -> float:
    """Frequency-domain side of Parseval (eq. 2.13-2.14).

    ``(1/pi) int_0^inf Tr(H(jw)^~ H(jw)) dw`` with ``H(s) = C (sI - A)^-1 H``,
    integrated on a logarithmic grid up to ``omega_max``; the tail beyond it
    is added analytically from the ``1/w^2`` decay of a strictly proper system.

    Parameters
    ----------
    A, H, C : array_like
        A stable continuous-time system of eq. (2.1) (``E = 0``).
    omega_max : float
        ``> 0`` [rad/s], the end of the grid.
    n_points : int
        Grid points on ``[1e-4, omega_max]`` (plus ``w = 0``).

    Returns
    -------
    float

    Raises
    ------
    NotStableError
        If ``A`` is not Hurwitz.

    Examples
    --------
    >>> from coop.h2 import frequency_energy
    >>> round(frequency_energy([[-1.0]], [[1.0]], [[1.0]]), 4)  # (1/pi) int 1/(1 + w^2) dw
    0.5
    """
    sys = as_system(A, H, C, None, False)
    require_stable("A", sys.A, False)
    omega_max = validation.positive("omega_max", omega_max)
    n = sys.A.shape[0]
    w = np.concatenate([[0.0], np.logspace(-4, np.log10(omega_max), n_points)])
    eye = np.eye(n)
    vals = np.empty_like(w)
    for start in range(0, w.size, 20000):  # batched solves, bounded memory
        wk = w[start : start + 20000]
        G = sys.C @ np.linalg.solve(1j * wk[:, None, None] * eye - sys.A, sys.H)
        vals[start : start + wk.size] = np.sum(np.abs(G) ** 2, axis=(1, 2))
    integral = float(np.trapezoid(vals, w))
    tail = vals[-1] * w[-1]  # int_W^inf c/w^2 dw with c = vals[-1] W^2
    return float((integral + tail) / np.pi)
