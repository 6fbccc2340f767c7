"""Recovering unpublished output weights from published gains (an inverse LQR problem).

The thesis does not publish the weights ``C_i, D_i`` behind Table 4.1. It
publishes the kappa = 4 gains for the sequence [1 2 1 2], in which each plant
is served every other step: its input is held for ``2h``. With one served step
per period, Theorem 4.2's constant gain is the periodic LQR gain, which is the
discrete LQR gain of the plant sampled with period ``2h`` by the
cost-preserving hold (eqs. 4.8-4.12) (``tests/cooperative/test_weights.py`` checks this
against :mod:`coop.cooperative.periodic_lqr`). So each plant's weights can be sought, up
to a common scale, as those whose ``2h``-LQR gain equals the published one.

Parametrisation: ``z = [sqrt(q_1) x_1, ..., sqrt(q_n) x_n, sqrt(q_a) (a x + b u), u]``
with ``r = 1`` (only ratios ``q/r`` matter for a gain), where the optional row
``(a, b)`` is an extra output such as a body acceleration. The scale of each
plant's weights does not change its gain and multiplies its cost; the scales
are then fitted to published costs (:func:`fit_scales`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import linalg, optimize

from coop import sampling, validation
from coop.errors import ImplausibleModel, InputError

__all__ = ["output_matrices", "held_lqr_gain", "WeightFit", "recover", "fit_scales"]


def output_matrices(
    q, qa: float = 0.0, extra_row: tuple | None = None, n_inputs: int = 1
) -> tuple[np.ndarray, np.ndarray]:
    """``(C, D)`` of the parametrisation above (state weights ``q``, optional extra row).

    Examples
    --------
    >>> from coop.cooperative.weights import output_matrices
    >>> C, D = output_matrices([1.0, 4.0])  # z = [sqrt(q) x; u]
    >>> C.tolist(), D.tolist()
    ([[1.0, 0.0], [0.0, 2.0], [0.0, 0.0]], [[0.0], [0.0], [1.0]])
    """
    q = np.asarray(q, dtype=float)
    n = q.size
    rows_C = [np.diag(np.sqrt(q))]
    rows_D = [np.zeros((n, n_inputs))]
    if extra_row is not None:
        a, b = (np.atleast_2d(np.asarray(v, dtype=float)) for v in extra_row)
        rows_C.append(np.sqrt(qa) * a)
        rows_D.append(np.sqrt(qa) * b)
    rows_C.append(np.zeros((n_inputs, n)))
    rows_D.append(np.eye(n_inputs))
    return np.vstack(rows_C), np.vstack(rows_D)


def held_lqr_gain(A, B, C, D, period: float) -> np.ndarray:
    """Gain ``L`` (``u = L x``) of the discrete LQR of the plant sampled with ``period``.

    Examples
    --------
    >>> from coop.cooperative.weights import held_lqr_gain, output_matrices
    >>> C, D = output_matrices([1.0, 0.5])
    >>> held_lqr_gain([[0, 1], [0, 0]], [[0], [1]], C, D, 0.1).shape  # a double integrator
    (1, 2)
    """
    m = sampling.zoh_cost_preserving(A, B, C, D, period)
    X = linalg.solve_discrete_are(m.A, m.B, m.C.T @ m.C, m.D.T @ m.D, s=m.C.T @ m.D)
    R = m.B.T @ X @ m.B + m.D.T @ m.D
    S = m.B.T @ X @ m.A + m.D.T @ m.C
    return -np.linalg.solve(R, S)


@dataclass(frozen=True)
class WeightFit:
    """Weights whose held-LQR gain reproduces a target gain.

    Examples
    --------
    See :func:`recover`.
    """

    q: np.ndarray
    qa: float
    gain: np.ndarray
    target: np.ndarray
    relative_residual: float  # max over entries of |L - L_target| / max(|L_target|, floor)

    def matrices(self, extra_row=None) -> tuple[np.ndarray, np.ndarray]:
        return output_matrices(self.q, self.qa, extra_row, self.gain.shape[0])


def recover(
    A,
    B,
    target_gain,
    period: float,
    extra_row: tuple | None = None,
    starts: int = 12,
    seed: int = 0,
    floor: float = 1e-2,
) -> WeightFit:
    """Least-squares search for weights whose ``period``-LQR gain equals ``target_gain``.

    Multi-start in ``log q`` (seeded, so the result is reproducible); the entries
    are compared relative to ``max(|L_target|, floor)``.

    Examples
    --------
    Round trip: the weights that made a gain are found again from the gain alone:

    >>> from coop.cooperative.weights import held_lqr_gain, output_matrices, recover
    >>> A, B = [[0, 1], [0, 0]], [[0], [1]]
    >>> target = held_lqr_gain(A, B, *output_matrices([1.0, 0.5]), 0.1)
    >>> fit = recover(A, B, target, 0.1, starts=3)
    >>> fit.q.round(6).tolist(), fit.relative_residual < 1e-9
    ([1.0, 0.5], True)
    """
    A = validation.matrix("A", A, square=True)
    B = validation.matrix("B", B, rows=A.shape[0])
    target = validation.matrix("target_gain", target_gain, rows=B.shape[1], cols=A.shape[0])
    period = validation.positive("period", period)
    n = A.shape[0]
    k = n + (1 if extra_row is not None else 0)
    scale = np.maximum(np.abs(target), floor)

    def gain_of(logq):
        q = np.exp(logq)
        C, D = output_matrices(
            q[:n], q[n] if extra_row is not None else 0.0, extra_row, B.shape[1]
        )
        return held_lqr_gain(A, B, C, D, period)

    def residual(logq):
        try:
            return ((gain_of(logq) - target) / scale).ravel()
        except (np.linalg.LinAlgError, ValueError):
            return np.full(target.size, 1e3)

    rng = np.random.default_rng(seed)
    best = None
    for _ in range(starts):
        sol = optimize.least_squares(residual, rng.uniform(-3, 8, size=k), bounds=(-30, 25))
        if best is None or sol.cost < best.cost:
            best = sol
    if best is None:
        raise InputError("starts", "at least one start")
    q = np.exp(best.x)
    q[q < 1e-10] = 0.0  # at the lower bound: the weight is zero to the fit's accuracy
    L = gain_of(np.log(np.maximum(q, np.exp(-30))))
    return WeightFit(
        q[:n],
        float(q[n]) if extra_row is not None else 0.0,
        L,
        target,
        float(np.max(np.abs((L - target) / scale))),
    )


def fit_scales(costs: np.ndarray, published: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Non-negative scales ``c`` with ``costs @ c ~= published`` (least squares).

    ``costs[k, i]`` is plant ``i``'s cost at unit scale in row ``k`` (one
    published configuration per row). Returns ``(c, residuals)``; raises
    :class:`~coop.errors.ImplausibleModel` if a scale comes out 0.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.cooperative.weights import fit_scales
    >>> costs = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    >>> c, residual = fit_scales(costs, np.array([2.0, 3.0, 5.0]))
    >>> c.round(9).tolist()
    [2.0, 3.0]
    """
    costs = validation.matrix("costs", costs)
    published = np.asarray(published, dtype=float)
    c, _ = optimize.nnls(costs, published)
    if np.any(c <= 0):  # a plant without cost: its weights would be zero, no design exists
        i = int(np.flatnonzero(c <= 0)[0])
        raise ImplausibleModel(
            f"the scale of plant {i + 1}'s weights",
            "0",
            "the published costs are fitted best without that plant's cost, so these weights "
            "cannot reproduce them",
        )
    return c, costs @ c - published
