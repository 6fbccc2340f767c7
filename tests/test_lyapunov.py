import numpy as np
import pytest

from coop import lyapunov
from coop.errors import NotStableError


def test_periodic_lyapunov_equations_hold(rng):
    As = [rng.normal(size=(3, 3)) * 0.4 for _ in range(4)]
    assert lyapunov.monodromy_radius(As) < 1
    Qs = [np.eye(3) * (k + 1) for k in range(4)]
    P = lyapunov.periodic_lyapunov(As, Qs)
    for k in range(4):
        res = As[k].T @ P[(k + 1) % 4] @ As[k] + Qs[k] - P[k]
        assert np.linalg.norm(res) < 1e-10 * np.linalg.norm(P[k])


def test_periodic_cost_equals_simulation(rng):
    As = [rng.normal(size=(2, 2)) * 0.5 for _ in range(3)]
    Cs = [rng.normal(size=(1, 2)) for _ in range(3)]
    P = lyapunov.periodic_lyapunov(As, [c.T @ c for c in Cs])
    x0 = rng.normal(size=2)
    x, cost = x0.copy(), 0.0
    for n in range(3000):
        z = Cs[n % 3] @ x
        cost += float(z @ z)
        x = As[n % 3] @ x
    assert cost == pytest.approx(x0 @ P[0] @ x0, rel=1e-10)


def test_unstable_monodromy_raises():
    As = [np.array([[2.0]]), np.array([[0.9]])]
    with pytest.raises(NotStableError, match="spectral radius 1.8"):
        lyapunov.periodic_lyapunov(As, [np.eye(1)] * 2)


def test_a_controllable_mode_beside_a_far_larger_one_is_stabilisable():
    """Modewise: a discrete double integrator (a Jordan block at 1) beside a mode at 1e11,
    each driven by the input: controllable by construction (the blocks' eigenvalues differ, and
    each block is controllable alone: the Jordan block through its last state). Expected:
    accepted modewise; the test on ``[lambda I - A, B]`` whole has a relative margin of 1e-11
    at lambda = 1 (the other mode sets the largest singular value) and refuses it, as it did
    the academic pendulum's lifted pair at h = 3 s. The same integrator with the input missing
    its last state is refused modewise too (the mode at 1 cannot be moved)."""
    from coop.errors import InputError
    from coop.lyapunov import require_stabilisable

    A = np.array([[1.0, 1.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1e11]])
    require_stabilisable("plant", A, np.array([[0.0], [1.0], [1.0]]), discrete=True, modewise=True)
    with pytest.raises(InputError, match=r"eigenvalue 1"):
        require_stabilisable(
            "plant", A, np.array([[1.0], [0.0], [1.0]]), discrete=True, modewise=True
        )
    with pytest.raises(InputError):  # the whole-pair test: too badly scaled to tell
        require_stabilisable("plant", A, np.array([[0.0], [1.0], [1.0]]), discrete=True)
