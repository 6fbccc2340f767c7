"""Cost-preserving zero-order-hold discretisation (thesis eqs. 4.8-4.12).

For ``x' = A x + B u``, ``z = C x + D u`` with ``u`` held constant on each
sampling interval of length ``h`` (eq. 4.2), the discrete-time model (4.8)

    x[n+1] = A_h x[n] + B_h u[n],   z[n] = C_h x[n] + D_h u[n]

preserves the *cost*: ``int_0^inf z(t)' z(t) dt = sum_n z[n]' z[n]`` (eq. 4.9).
With ``F = [[A, B], [0, 0]]`` and ``G = [C, D]`` (eq. 4.10),
``expm(F h) = [[A_h, B_h], [0, I]]`` (eq. 4.11) and

    int_0^h expm(F' t) G' G expm(F t) dt = [C_h D_h]' [C_h D_h]     (eq. 4.12).

The integral is computed exactly with Van Loan's block exponential
(C. F. Van Loan, "Computing integrals involving the matrix exponential",
IEEE TAC 23(3), 1978), not by quadrature as in the thesis's appendix
(``quadv``): for ``M = [[-F', G'G], [0, F]] h``, ``expm(M) = [[*, E12], [0, E22]]``
and the integral is ``E22' E12``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import linalg

from coop import validation

__all__ = [
    "transition",
    "SampledModel",
    "output_gramian",
    "zoh_cost_preserving",
    "already_sampled",
]


def transition(A: Any, h: Any) -> np.ndarray:
    """``expm(A h)``: the state transition over one sampling period (chapter 2, ``A_i = e^{A_ci
    h}``).

    Parameters
    ----------
    A : array_like, (n, n)
    h : float
        ``h > 0``.

    Returns
    -------
    ndarray, (n, n)

    Raises
    ------
    InputError
        If ``A`` is not square or finite, or ``h <= 0``.

    Examples
    --------
    >>> from coop.sampling import transition
    >>> transition([[0.0, 1.0], [0.0, 0.0]], 0.5)  # a double integrator
    array([[1. , 0.5],
           [0. , 1. ]])
    """
    A = validation.matrix("A", A, square=True)
    h = validation.positive("h", h)
    return linalg.expm(A * h)


@dataclass(frozen=True)
class SampledModel:
    """The cost-preserving discrete model (4.8) and the weight of eq. (4.12).

    Attributes
    ----------
    A, B, C, D : ndarray
        ``A_h, B_h, C_h, D_h``. ``[C D]`` has ``n + m`` rows (a square root
        of ``Q``; rank-deficient directions give zero rows).
    Q : ndarray
        The ``(n+m) x (n+m)`` integral of eq. (4.12), ``[C D]' [C D]``.
    h : float
        The sampling period.

    Examples
    --------
    >>> from coop.sampling import zoh_cost_preserving
    >>> m = zoh_cost_preserving([[-1.0]], [[1.0]], [[1.0], [0.0]], [[0.0], [1.0]], 0.1)
    >>> m.Q.shape, m.C.shape  # [C_h D_h] is a square root of Q
    ((2, 2), (2, 1))
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    Q: np.ndarray
    h: float


def output_gramian(F: np.ndarray, G: np.ndarray, h: float) -> np.ndarray:
    """``int_0^h expm(F' t) G' G expm(F t) dt`` by Van Loan's method (eq. 4.12).

    Parameters
    ----------
    F : ndarray, (k, k)
    G : ndarray, (p, k)
    h : float

    Returns
    -------
    ndarray, (k, k)
        Symmetric.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.sampling import output_gramian
    >>> Q = output_gramian(np.array([[-1.0]]), np.array([[1.0]]), 2.0)
    >>> bool(np.isclose(Q[0, 0], (1 - np.exp(-4.0)) / 2))  # int_0^2 exp(-2 t) dt
    True
    """
    k = F.shape[0]
    M = np.zeros((2 * k, 2 * k))
    M[:k, :k] = -F.T
    M[:k, k:] = G.T @ G
    M[k:, k:] = F
    E = linalg.expm(M * h)
    Q = E[k:, k:].T @ E[:k, k:]
    return (Q + Q.T) / 2


def zoh_cost_preserving(A: Any, B: Any, C: Any, D: Any, h: Any) -> SampledModel:
    """Discretise ``(A, B, C, D)`` with period ``h`` preserving the quadratic cost.

    Implements eqs. (4.10)-(4.12). ``A`` may also be a ``control.StateSpace``
    (then ``B``, ``C`` and ``D`` must be ``None``).

    Parameters
    ----------
    A, B, C, D : array_like
        Continuous-time matrices of eq. (4.1) (``n x n``, ``n x m``,
        ``p x n``, ``p x m``).
    h : float
        Sampling period, ``h > 0``.

    Returns
    -------
    SampledModel

    Raises
    ------
    InputError
        Naming the matrix of wrong shape or with non-finite entries, or ``h <= 0``.

    References
    ----------
    Thesis eqs. (4.8)-(4.12); Van Loan (1978).

    Examples
    --------
    The cost of ``x' = -x`` from ``x(0) = 1`` with ``u = 0`` is ``int exp(-2t) dt = 1/2``; the
    sampled model's sum ``sum_n |C_h x[n]|^2`` is the same (eq. 4.9):

    >>> import numpy as np
    >>> from coop.sampling import zoh_cost_preserving
    >>> m = zoh_cost_preserving([[-1.0]], [[1.0]], [[1.0], [0.0]], [[0.0], [1.0]], 0.1)
    >>> x, total = 1.0, 0.0
    >>> for _ in range(2000):
    ...     total += float(np.sum((m.C * x) ** 2))
    ...     x = float(m.A[0, 0]) * x
    >>> round(total, 9)
    0.5
    """
    if B is None and C is None and D is None:
        A, B, C, D = validation.state_space("sys", A)
    else:
        A, B, C, D = validation.state_space("plant", (A, B, C, D))
    h = validation.positive("h", h)
    n, m = B.shape
    F = np.zeros((n + m, n + m))
    F[:n, :n] = A
    F[:n, n:] = B
    G = np.hstack([C, D])
    EF = linalg.expm(F * h)
    Q = output_gramian(F, G, h)
    s, V = np.linalg.eigh(Q)
    s = np.clip(s, 0.0, None)
    W = (np.sqrt(s)[:, None] * V.T)[::-1]  # largest directions first
    return SampledModel(A=EF[:n, :n], B=EF[:n, n:], C=W[:, :n], D=W[:, n:], Q=Q, h=h)


def already_sampled(A: Any, B: Any, C: Any, D: Any, h: Any) -> SampledModel:
    """A plant given in discrete time at the network's period ``h`` (beyond the thesis).

    ``x[n+1] = A x[n] + B u[n]`` and ``z[n] = C x[n] + D u[n]`` are used as they are: there is
    no continuous-time cost to preserve, so the weight of eq. (4.12) is simply
    ``Q = [C D]' [C D]``. A discrete plant with a negative real eigenvalue (for example) has no
    real continuous-time equivalent, so it can only be given this way.

    Parameters
    ----------
    A, B, C, D : array_like
        The discrete-time matrices (``n x n``, ``n x m``, ``p x n``, ``p x m``).
    h : float
        The network's period, ``h > 0``.

    Returns
    -------
    SampledModel

    Raises
    ------
    InputError
        Naming the matrix of wrong shape or with non-finite entries, or ``h <= 0``.

    Examples
    --------
    >>> from coop.sampling import already_sampled
    >>> m = already_sampled([[-0.5]], [[1.0]], [[1.0]], [[0.0]], 0.1)
    >>> m.Q
    array([[1., 0.],
           [0., 0.]])
    """
    A, B, C, D = validation.state_space("plant", (A, B, C, D))
    h = validation.positive("h", h)
    G = np.hstack([C, D])
    return SampledModel(A=A, B=B, C=C, D=D, Q=G.T @ G, h=h)
