"""Lyapunov equations and stability tests, constant and periodic (thesis sections 2.1 and 2.4).

Constant: ``A'P + PA + Q = 0`` (Lemma 2.1, eq. 2.7) or ``A'PA - P + Q = 0``.

Periodic: Linear periodic systems: monodromy and the periodic Lyapunov equation.

A sequence ``i[0], ..., i[kappa-1]`` repeated forever turns a switched system
(2.23) into a kappa-periodic linear system ``x[n+1] = A_{i[k(n)]} x[n]``.
Its exact quadratic cost from ``x[0]`` is ``x[0]' P[0] x[0]``, where ``P``
solves the periodic Lyapunov equation

    P[n] = A_n' P[n+1] A_n + Q_n,   n = 0..kappa-1,   P[kappa] = P[0],

which is Corollary 2.1's inequality (2.42) (and Corollary 4.1's (4.26))
holding with equality. Any feasible ``P`` of those LMIs satisfies
``P[n] >= P_exact[n]``, so ``Tr(H' P_exact[0] H)`` is the infimum they
compute, and the periodic rule's actual cost (DEAECTO; GEROMEL, 2018).
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
from scipy import linalg

from coop import validation
from coop.errors import InputError, NotStableError, NumericalError

__all__ = [
    "BALANCE_SPREAD",
    "balanced",
    "balancing_scales",
    "pair_scales",
    "lyapunov",
    "monodromy",
    "monodromy_radius",
    "periodic_lyapunov",
    "require_stabilisable",
    "require_stabilisable_in_any_units",
    "require_stable",
    "scale_spread",
    "UNDECIDABLE_SPREAD",
    "spectral_abscissa",
    "spectral_radius",
]


def spectral_abscissa(A: np.ndarray) -> float:
    """The spectral abscissa ``max Re(lambda(A))``; ``A`` is Hurwitz iff it is negative.

    Parameters
    ----------
    A : ndarray, (n, n)

    Returns
    -------
    float

    Examples
    --------
    >>> import numpy as np
    >>> from coop.lyapunov import spectral_abscissa
    >>> spectral_abscissa(np.array([[0.0, 1.0], [-2.0, -3.0]]))  # eigenvalues -1, -2
    -1.0
    """
    return float(np.max(np.linalg.eigvals(A).real))


def spectral_radius(A: np.ndarray) -> float:
    """The spectral radius ``max |lambda(A)|``; ``A`` is Schur iff it is below 1.

    Parameters
    ----------
    A : ndarray, (n, n)

    Returns
    -------
    float

    Examples
    --------
    >>> import numpy as np
    >>> from coop.lyapunov import spectral_radius
    >>> spectral_radius(np.array([[0.5, 1.0], [0.0, -0.8]]))
    0.8
    """
    return float(np.max(np.abs(np.linalg.eigvals(A))))


def require_stable(name: str, A: np.ndarray, discrete: bool) -> None:
    """Raise :class:`NotStableError` unless ``A`` is Hurwitz (or Schur if ``discrete``).

    The hypothesis of Lemma 2.1: the integral (2.7) (or its sum) exists only for a stable ``A``.

    Parameters
    ----------
    name : str
        The input's name in the error message.
    A : ndarray, (n, n)
    discrete : bool
        Schur (``True``) or Hurwitz (``False``).

    Raises
    ------
    NotStableError
        Naming ``name``, the stability expected and the spectral radius or abscissa found.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.lyapunov import require_stable
    >>> require_stable("A", -np.eye(2), discrete=False)  # Hurwitz: nothing happens
    >>> require_stable("A", np.eye(2), discrete=True)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.NotStableError: A: expected a Schur-stable matrix ..., got spectral radius 1
    """
    if discrete:
        rho = spectral_radius(A)
        if rho >= 1:
            raise NotStableError(
                name, "a Schur-stable matrix (spectral radius < 1)", f"spectral radius {rho:.6g}"
            )
    else:
        alpha = spectral_abscissa(A)
        if alpha >= 0:
            raise NotStableError(
                name,
                "a Hurwitz matrix (all eigenvalues in Re < 0)",
                f"spectral abscissa {alpha:.6g}",
            )


#: Eigenvalues this close (relative) are one cluster in :func:`require_stabilisable` (a Jordan
#: block's eigenvalues are computed apart by about the square root of the rounding).
CLUSTER = 1e-6


def require_stabilisable(
    name: str,
    A: np.ndarray,
    B: np.ndarray,
    discrete: bool,
    tol: float = 1e-9,
    modewise: bool = False,
) -> None:
    """Raise :class:`InputError` unless ``(A, B)`` is stabilisable (PBH test).

    Every eigenvalue ``lambda`` of ``A`` outside the stability region must satisfy
    ``rank [lambda I - A, B] = n``; the rank is decided by the smallest singular value, relative
    to the largest, against ``tol`` (for a model in mixed units, test :func:`balanced`'s pair).
    With ``modewise`` it is tested on the modes at ``lambda``
    alone (their left invariant subspace, eigenvalues within :data:`CLUSTER` taken together),
    so that modes of a far larger scale do not drown the margin; without, a pair too badly
    scaled to compute with fails, which :func:`coop.network` reports as such.

    Parameters
    ----------
    name : str
        The plant's name in the error message.
    A : ndarray, (n, n)
    B : ndarray, (n, m)
    discrete : bool
        Stability region ``|lambda| < 1`` (``True``) or ``Re lambda < 0``.
    tol : float
        The relative rank tolerance.
    modewise : bool
        Test each cluster of eigenvalues on its own invariant subspace.

    Raises
    ------
    InputError
        Naming ``name`` and the eigenvalue that ``B`` cannot move.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.lyapunov import require_stabilisable
    >>> A = np.diag([2.0, 0.5])
    >>> require_stabilisable("plant", A, np.array([[1.0], [0.0]]), discrete=True)
    >>> require_stabilisable("plant", A, np.array([[0.0], [1.0]]), discrete=True)
    ... # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.InputError: plant: expected a stabilisable pair (A, B), got ... 2+0j ...
    """
    A = np.asarray(A, dtype=float)
    n, seen = A.shape[0], []
    for lam in np.linalg.eigvals(A):
        unstable = abs(lam) >= 1 - 1e-12 if discrete else lam.real >= -1e-12
        if not unstable or any(abs(lam - mu) <= CLUSTER * max(1.0, abs(lam)) for mu in seen):
            continue
        seen.append(lam)
        # Modewise, the test on the modes at lam alone: ``Z1`` spans the left invariant
        # subspace of the eigenvalues near lam (a Jordan block's, numerically split, stay
        # together), and ``xi = Z1' x`` follows ``xi+ = T11' xi + Z1' B u``. Unlike
        # [lam I - A, B] whole, the margin is not drowned by the other modes' scale (a
        # controllable integrator beside a mode of 1e9 showed 1e-11 there, and 0.08 here).
        if modewise:
            T, Z, k = linalg.schur(
                A.T.astype(complex),
                output="complex",
                sort=lambda z, lam=lam: abs(z - lam) <= CLUSTER * max(1.0, abs(lam)),
            )
            M = np.hstack([lam * np.eye(k) - T[:k, :k].conj().T, Z[:, :k].conj().T @ B])
        else:
            M = np.hstack([lam * np.eye(n) - A, np.asarray(B, dtype=complex)])
        sv = np.linalg.svd(M, compute_uv=False)
        if sv[-1] <= tol * max(1.0, sv[0]):
            raise InputError(
                name,
                "a stabilisable pair (A, B)",
                f"the mode at eigenvalue {complex(lam):.6g} cannot be moved by B",
            )


def require_stabilisable_in_any_units(
    name: str, A, B, discrete: bool, modewise: bool = False
) -> None:
    """:func:`require_stabilisable` of the pair :func:`balanced`, so that a model in mixed
    units is judged as in comparable ones; a failure where the balanced entries still span
    more than :data:`UNDECIDABLE_SPREAD` (:func:`scale_spread`) is no verdict on the model.

    Raises
    ------
    InputError
        The model is not stabilisable (as :func:`require_stabilisable`).
    NumericalError
        The test cannot decide at the model's scale.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.lyapunov import require_stabilisable_in_any_units
    >>> T = np.diag([1e8, 1.0])  # x1 in units of 1e-8: a stabilisable double integrator
    >>> A, B = T @ np.array([[0.0, 1.0], [0.0, 0.0]]) @ np.linalg.inv(T), np.array([[0.0], [1.0]])
    >>> require_stabilisable_in_any_units("plant", A, B, discrete=False)  # nothing happens
    """
    try:
        require_stabilisable(name, *balanced(A, B), discrete=discrete, modewise=modewise)
    except InputError:
        spread = scale_spread(A, B)
        if spread <= UNDECIDABLE_SPREAD:
            raise
        raise NumericalError(
            name,
            f"the stabilisability test cannot decide: the entries span {spread:.1e} even with "
            "the states rescaled (write the model in units of comparable scale)",
        ) from None


def balanced(A, B) -> tuple[np.ndarray, np.ndarray]:
    """``(D^-1 A D, D^-1 B E)``: the pair with its states and inputs rescaled by the powers of
    two of :func:`pair_scales`, exact in floating point. It has the same stabilisability, and a
    model in mixed units (a position in um beside an angle in rad) comes out in comparable ones:
    chapter 4's pendulum with its cart position in units of 1e-8 m has a PBH margin
    (:func:`require_stabilisable`) of 3e-10 as written (below its tolerance of 1e-9), 4e-5
    balanced.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.lyapunov import balanced
    >>> A, B = balanced(np.array([[0.0, 1e6], [0.0, 0.0]]), np.array([[0.0], [1.0]]))
    >>> float(A[0, 1]), float(B[1, 0])  # x1, x2 and u rescaled by powers of two
    (976.5625, 1024.0)
    """
    A, B = np.asarray(A, dtype=float), np.asarray(B, dtype=float)
    scales = pair_scales(A, B, spread=1.0)
    if scales is None:  # one scale for all (or entries that are not finite): nothing to do
        return A, B
    t, e = scales
    return A / t[:, None] * t, B / t[:, None] * e


def pair_scales(A, B, spread: float | None = None) -> tuple[np.ndarray, np.ndarray] | None:
    """The power-of-two scales ``(t, e)`` of the states and inputs in which ``(A, B)`` is
    balanced (:func:`balancing_scales` of ``[A B; 0 0]``), or ``None`` where they are within
    ``spread`` (default :data:`BALANCE_SPREAD`) of each other.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.lyapunov import pair_scales
    >>> t, e = pair_scales(np.array([[0.0, 1e6], [0.0, 0.0]]), np.array([[0.0], [1.0]]))
    >>> float(t[0] / t[1]), float(e[0] / t[1])  # x1 in units 2^10 times larger, u like x1
    (1024.0, 1024.0)
    """
    A, B = np.asarray(A, dtype=float), np.asarray(B, dtype=float)
    n, m = B.shape
    w = balancing_scales(np.block([[A, B], [np.zeros((m, n + m))]]), spread=spread)
    return None if w is None else (w[:n], w[n:])


def balancing_scales(*matrices, spread: float | None = None) -> np.ndarray | None:
    """The power-of-two scales ``w`` for which ``D^-1 M D`` (``D = diag(w)``) is balanced for
    every one of the square ``matrices`` together (``scipy.linalg.matrix_balance`` of the sum of
    their absolute values), or ``None`` where they are within ``spread`` (default
    :data:`BALANCE_SPREAD`) of each other: the states are then in comparable units already.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.lyapunov import balancing_scales
    >>> balancing_scales(np.array([[0.0, 1.0], [-1.0, -1.0]])) is None  # comparable units
    True
    >>> w = balancing_scales(np.array([[0.0, 1e6], [-1e-6, -1.0]]))  # x1 in units of 1e-6
    >>> float(w[0] / w[1])
    1048576.0
    """
    M = sum(np.abs(np.asarray(m, dtype=float)) for m in matrices)
    if not np.all(np.isfinite(M)):
        return None
    with np.errstate(invalid="ignore"):  # scipy casts the scales to ints as if permutations
        w = linalg.matrix_balance(M, permute=False, separate=True)[1][0]
    return None if w.max() <= (BALANCE_SPREAD if spread is None else spread) * w.min() else w


def scale_spread(A, B) -> float:
    """How far apart the entries of ``(A, B)`` are once its states and inputs are rescaled
    (:func:`balanced`): the ratio of its largest to its smallest nonzero entry. Where it exceeds
    :data:`UNDECIDABLE_SPREAD`, a failed rank test may be the scale's, not the model's.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.lyapunov import scale_spread
    >>> scale_spread(np.array([[0.0, 1e6], [0.0, 0.0]]), np.array([[0.0], [1.0]]))  # 1024 / 976.6
    1.048576
    """
    M = np.abs(np.hstack(balanced(A, B)))
    nonzero = M[M > 0]
    return float(nonzero.max() / nonzero.min()) if nonzero.size else 1.0


#: Largest spread of the power-of-two scales that balance a model (:func:`balancing_scales`) at
#: which it is computed with in the units given (the thesis's plants: at most 16, chapter 2's
#: system 4); beyond it the Lyapunov equation of :func:`periodic_lyapunov` and the SDPs of
#: Corollary 2.1 and Theorem 4.2 are solved in the balanced units and mapped back.
BALANCE_SPREAD = 2.0**5

#: Largest :func:`scale_spread` at which a failed stabilisability test is taken as the model's:
#: half the digits of a double (1 / sqrt(eps)).
UNDECIDABLE_SPREAD = 1.0 / np.sqrt(np.finfo(float).eps)


def lyapunov(A: Any, Q: Any, discrete: bool = False) -> np.ndarray:
    """Solve the Lyapunov equation of Lemma 2.1.

    Continuous time: ``A' P + P A + Q = 0`` (Lemma 2.1, eq. 2.7).
    Discrete time: ``A' P A - P + Q = 0``.

    Parameters
    ----------
    A : array_like, (n, n)
        Hurwitz (continuous) or Schur (discrete) matrix.
    Q : array_like, (n, n)
        Symmetric right-hand side.
    discrete : bool
        Which equation.

    Returns
    -------
    ndarray
        The unique symmetric solution ``P``.

    Raises
    ------
    NotStableError
        If ``A`` is not stable; the equation's solution is then not the
        integral (2.7) and Lemma 2.1 does not apply.
    InputError
        If ``A`` is not square or has non-finite entries, or ``Q`` is not symmetric of the
        same size.

    References
    ----------
    Thesis Lemma 2.1, eq. (2.7).

    Examples
    --------
    >>> import numpy as np
    >>> from coop.lyapunov import lyapunov
    >>> lyapunov([[-1.0]], [[2.0]])  # -2 P + 2 = 0
    array([[1.]])
    >>> lyapunov([[0.5]], [[0.75]], discrete=True)  # 0.25 P - P + 0.75 = 0
    array([[1.]])
    """
    A = validation.matrix("A", A, square=True)
    n = A.shape[0]
    Q = validation.matrix("Q", Q, rows=n, cols=n)
    if not np.allclose(Q, Q.T, atol=1e-12 * max(1.0, np.abs(Q).max())):
        raise InputError("Q", "a symmetric matrix")
    require_stable("A", A, discrete)
    if discrete:
        P = linalg.solve_discrete_lyapunov(A.T, Q)
    else:
        P = linalg.solve_continuous_lyapunov(A.T, -Q)
    return (P + P.T) / 2


def monodromy(As: Sequence[np.ndarray]) -> np.ndarray:
    """The monodromy matrix ``A_{kappa-1} ... A_1 A_0``: the map from ``x[0]`` to ``x[kappa]``.

    Parameters
    ----------
    As : sequence of ndarray
        ``A_0, ..., A_{kappa-1}``, square and of one size.

    Returns
    -------
    ndarray

    Examples
    --------
    >>> import numpy as np
    >>> from coop.lyapunov import monodromy
    >>> A0, A1 = np.array([[1.0, 1.0], [0.0, 1.0]]), np.array([[0.0, 0.0], [0.0, 2.0]])
    >>> monodromy([A0, A1])  # A1 @ A0
    array([[0., 0.],
           [0., 2.]])
    """
    Phi = np.eye(As[0].shape[0])
    for A in As:
        Phi = A @ Phi
    return Phi


def monodromy_radius(As: Sequence[np.ndarray]) -> float:
    """Spectral radius of the monodromy matrix; the periodic system is stable iff < 1.

    Parameters
    ----------
    As : sequence of ndarray
        ``A_0, ..., A_{kappa-1}`` of the periodic system ``x[n+1] = A_{n mod kappa} x[n]``.

    Returns
    -------
    float

    Examples
    --------
    >>> import numpy as np
    >>> from coop.lyapunov import monodromy_radius
    >>> A1, A2 = np.diag([2.0, 0.0]), np.diag([0.0, 2.0])  # each unstable alone
    >>> monodromy_radius([A1, A2])  # A2 A1 = 0: switching stabilises
    0.0
    """
    return float(np.max(np.abs(np.linalg.eigvals(monodromy(As)))))


def periodic_lyapunov(As: Sequence[np.ndarray], Qs: Sequence[np.ndarray]) -> list[np.ndarray]:
    """Solve ``P[n] = A_n' P[n+1] A_n + Q_n`` with ``P[kappa] = P[0]``.

    Parameters
    ----------
    As : sequence of ndarray
        ``A_0, ..., A_{kappa-1}``; square, all the same size.
    Qs : sequence of ndarray
        ``Q_0, ..., Q_{kappa-1}``; symmetric positive semidefinite.

    Returns
    -------
    list of ndarray
        ``P[0], ..., P[kappa-1]``.

    Raises
    ------
    NotStableError
        If the monodromy matrix is not Schur stable: then no bounded periodic
        solution exists and the corresponding LMIs are infeasible.

    References
    ----------
    Corollary 2.1's (2.42) and Corollary 4.1's (4.26) with equality (module docstring).

    Examples
    --------
    >>> import numpy as np
    >>> from coop.lyapunov import periodic_lyapunov
    >>> P = periodic_lyapunov([np.array([[0.5]]), np.array([[0.0]])], [np.eye(1), np.eye(1)])
    >>> [float(p[0, 0]) for p in P]  # P[0] = 1 + 0.25 P[1], P[1] = 1
    [1.25, 1.0]
    """
    kappa = len(As)
    rho = monodromy_radius(As)
    if rho >= 1:
        raise NotStableError(
            "sequence",
            "a stabilising sequence (monodromy spectral radius < 1)",
            f"spectral radius {rho:.6g}",
        )
    n = As[0].shape[0]
    # Lift to one period: P[0] = Phi' P[0] Phi + sum_n Psi_n' Q_n Psi_n, Psi_n = A_{n-1}..A_0.
    Psi = np.eye(n)
    Qbar = np.zeros((n, n))
    for A, Q in zip(As, Qs):
        Qbar += Psi.T @ Q @ Psi
        Psi = A @ Psi
    w = balancing_scales(Psi)
    if w is not None:  # states in mixed units: solved in balanced ones
        Pb = linalg.solve_discrete_lyapunov((Psi / w[:, None] * w).T, Qbar * np.outer(w, w))
        P0 = Pb / np.outer(w, w)  # P0 = D^-1 Pb D^-1 for Psi_b = D^-1 Psi D, exactly
    else:
        P0 = linalg.solve_discrete_lyapunov(Psi.T, Qbar)
    P0 = (P0 + P0.T) / 2
    P = [None] * kappa
    nxt = P0
    for k in range(kappa - 1, -1, -1):
        cur = As[k].T @ nxt @ As[k] + Qs[k]
        P[k] = (cur + cur.T) / 2
        nxt = P[k]
    # P[0] from the backward sweep equals P0 up to round-off; keep the sweep's
    # value so that every equation of the period holds to the same accuracy.
    return P
