"""Cost-preserving zero-order hold, eqs. (4.8)-(4.12)."""

import control
import numpy as np
import pytest
from scipy import integrate, linalg

from coop import sampling
from coop.errors import InputError


def _random_plant(rng, n=3, m=2, p=2):
    A = rng.normal(size=(n, n))
    return A, rng.normal(size=(n, m)), rng.normal(size=(p, n)), rng.normal(size=(p, m))


def test_state_matrices_match_control_c2d(rng):
    A, B, C, D = _random_plant(rng)
    model = sampling.zoh_cost_preserving(A, B, C, D, 0.05)
    ref = control.c2d(control.ss(A, B, C, D), 0.05, method="zoh")
    assert np.allclose(model.A, ref.A, atol=1e-12)
    assert np.allclose(model.B, ref.B, atol=1e-12)


def test_output_gramian_matches_quadrature(rng):
    A, B, C, D = _random_plant(rng)
    n, m = B.shape
    F = np.block([[A, B], [np.zeros((m, n)), np.zeros((m, m))]])
    G = np.hstack([C, D])
    h = 0.2
    quad, _ = integrate.quad_vec(
        lambda t: linalg.expm(F.T * t) @ G.T @ G @ linalg.expm(F * t),
        0,
        h,
        epsabs=1e-13,
        epsrel=1e-12,
    )
    model = sampling.zoh_cost_preserving(A, B, C, D, h)
    assert np.allclose(model.Q, quad, rtol=1e-9, atol=1e-12)
    W = np.hstack([model.C, model.D])
    assert np.allclose(W.T @ W, model.Q, atol=1e-10 * np.abs(model.Q).max())


def test_cost_is_preserved_along_a_trajectory(rng):
    """Eq. (4.9): int z'z dt over N periods = sum of z[n]'z[n], for a held input sequence."""
    A, B, C, D = _random_plant(rng)
    A = A - (np.linalg.eigvals(A).real.max() + 0.5) * np.eye(3)
    h, N = 0.1, 30
    model = sampling.zoh_cost_preserving(A, B, C, D, h)
    x0 = rng.normal(size=3)
    u = rng.normal(size=(N, 2))
    # continuous: integrate each interval finely
    x, total = x0.copy(), 0.0
    for k in range(N):

        def f(t, s, uk=u[k]):
            xs = s[:3]
            z = C @ xs + D @ uk
            return np.concatenate([A @ xs + B @ uk, [z @ z]])

        sol = integrate.solve_ivp(f, (0, h), np.concatenate([x, [0.0]]), rtol=1e-11, atol=1e-13)
        x, total = sol.y[:3, -1], total + sol.y[3, -1]
    # discrete
    xd, dsum = x0.copy(), 0.0
    for k in range(N):
        z = model.C @ xd + model.D @ u[k]
        dsum += z @ z
        xd = model.A @ xd + model.B @ u[k]
    assert dsum == pytest.approx(total, rel=1e-7)
    assert np.allclose(xd, x, atol=1e-8)


def test_statespace_and_errors(rng):
    A, B, C, D = _random_plant(rng)
    m1 = sampling.zoh_cost_preserving(control.ss(A, B, C, D), None, None, None, 0.1)
    m2 = sampling.zoh_cost_preserving(A, B, C, D, 0.1)
    assert np.allclose(m1.Q, m2.Q)
    with pytest.raises(InputError, match="^h: expected a finite number > 0"):
        sampling.zoh_cost_preserving(A, B, C, D, 0.0)
    with pytest.raises(InputError, match=r"^plant.B: expected 3 rows"):
        sampling.zoh_cost_preserving(A, B[:2], C, D, 0.1)
    with pytest.raises(InputError, match="h: expected"):
        sampling.transition(A, -1)
