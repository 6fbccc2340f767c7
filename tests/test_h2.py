"""Lyapunov equations and the H2 norm (thesis Lemma 2.1, eqs. 2.18 and 2.20),
cross-checked against scipy and python-control on random stable systems."""

import control
import numpy as np
import pytest
from conftest import random_stable
from scipy import linalg

from coop import h2, lyapunov
from coop.errors import InputError, NotStableError


@pytest.mark.parametrize("discrete", [False, True])
def test_lyapunov_solves_equation(rng, discrete):
    for n in (1, 3, 6):
        A, _, _ = random_stable(rng, n, discrete=discrete)
        Q = np.eye(n) + 0.1 * np.ones((n, n))
        P = lyapunov.lyapunov(A, Q, discrete=discrete)
        res = A.T @ P @ A - P + Q if discrete else A.T @ P + P @ A + Q
        assert np.linalg.norm(res) < 1e-9 * np.linalg.norm(P)
        assert np.linalg.eigvalsh(P).min() > 0  # Lemma 2.1: P > 0 for Q > 0


def test_lyapunov_integral_form(rng):
    """Eq. (2.7): P = int_0^inf e^{A't} Q e^{At} dt, by quadrature on a long horizon."""
    A, _, _ = random_stable(rng, 3)
    Q = np.eye(3)
    t = np.linspace(0, 40, 40001)
    vals = np.array([linalg.expm(A.T * tk) @ Q @ linalg.expm(A * tk) for tk in t[::10]])
    P_quad = np.trapezoid(vals, t[::10], axis=0)
    assert np.allclose(lyapunov.lyapunov(A, Q), P_quad, rtol=1e-3, atol=1e-6)


def test_lyapunov_rejects_unstable():
    with pytest.raises(NotStableError, match="^A: expected a Hurwitz"):
        lyapunov.lyapunov([[1.0, 0], [0, -1]], np.eye(2))
    with pytest.raises(NotStableError, match="Schur"):
        lyapunov.lyapunov([[1.0, 0], [0, 0.5]], np.eye(2), discrete=True)


def test_h2_gramian_lmi_control_agree(rng):
    for _ in range(8):
        n, nw, nz = rng.integers(1, 5, size=3)
        A, H, C = random_stable(rng, int(n), int(nw), int(nz))
        g = h2.h2_squared_gramian(A, H, C)
        res = h2.h2_squared_lmi(A, H, C)
        ref = control.norm(control.ss(A, H, C, np.zeros((nz, nw))), 2) ** 2
        assert g == pytest.approx(ref, rel=1e-8)
        assert res.value == pytest.approx(g, rel=1e-5)
        assert res.certificate.verified


def test_h2_discrete_against_control(rng):
    A, H, C = random_stable(rng, 4, 2, 2, discrete=True)
    g = h2.h2_squared_gramian(A, H, C, discrete=True)
    ref = control.norm(control.ss(A, H, C, np.zeros((2, 2)), 1.0), 2) ** 2
    assert g == pytest.approx(ref, rel=1e-8)
    assert h2.h2_squared_lmi(A, H, C, discrete=True).value == pytest.approx(g, rel=1e-5)


def test_statespace_input(rng):
    A, H, C = random_stable(rng, 3)
    sys = control.ss(A, H, C, 0)
    assert h2.h2_squared_gramian(sys) == pytest.approx(h2.h2_squared_gramian(A, H, C))


def test_lmi_margin_gives_upper_bound_converging(rng):
    """Eq. (2.22): strict solutions lie above Po; the value decreases to the norm."""
    A, H, C = random_stable(rng, 3)
    g = h2.h2_squared_gramian(A, H, C)
    values = [h2.h2_squared_lmi(A, H, C, margin=e).value for e in (1e-1, 1e-3, 1e-5)]
    assert values[0] > values[1] > values[2] > g * (1 - 1e-6)
    assert values[2] == pytest.approx(g, rel=1e-3)


def test_not_strictly_proper_rejected(rng):
    A, H, C = random_stable(rng, 2)
    with pytest.raises(InputError, match="^E: expected E = 0"):
        h2.h2_squared_gramian(A, H, C, E=[[1.0]])
    with pytest.raises(InputError, match="^E:"):
        h2.h2_squared_lmi(A, H, C, E=[[1.0]])


def test_unstable_rejected():
    A = np.array([[0.5, 1.0], [0.0, -1.0]])
    with pytest.raises(NotStableError):
        h2.h2_squared_gramian(A, [[1.0], [1.0]], [[1.0, 0.0]])


def test_lmi_unstable_reported_infeasible_or_failed():
    from coop.errors import Infeasible, SolverFailure

    A = np.array([[0.5, 1.0], [0.0, -1.0]])
    with pytest.raises((Infeasible, SolverFailure)):
        h2.h2_squared_lmi(A, [[1.0], [1.0]], [[1.0, 0.0]])


def test_parseval(rng):
    """Theorem 2.1: time-domain energy = frequency-domain integral = Gramian value."""
    A, H, C = random_stable(rng, 3)
    g = h2.h2_squared_gramian(A, H, C)
    _, _, e_time = h2.impulse_energy(A, H, C, t_final=60.0, n_points=60001)
    assert e_time == pytest.approx(g, rel=1e-4)
    assert h2.frequency_energy(A, H, C) == pytest.approx(g, rel=1e-4)
