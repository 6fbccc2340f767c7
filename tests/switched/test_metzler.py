import numpy as np
import pytest

from coop.errors import Infeasible, InputError
from coop.examples import chapter2_example
from coop.switched import metzler


def test_grid_is_metzler_and_counts():
    grid = list(metzler.metzler_grid(2, 0.1))
    assert len(grid) == 121
    assert np.allclose(grid[0], [[0, 1], [1, 0]])  # appendix order: p, q from 0
    for Pi in grid:
        assert (Pi >= 0).all() and np.allclose(Pi.sum(axis=0), 1)
    assert len(list(metzler.metzler_grid(3, 0.5))) == 6**3


def test_bad_step():
    with pytest.raises(InputError, match="metzler_step"):
        list(metzler.metzler_grid(2, 0.3))
    with pytest.raises(InputError, match="metzler_step"):
        list(metzler.metzler_grid(2, 0))


def test_bad_pi_and_necessary_condition():
    system = chapter2_example()
    with pytest.raises(InputError, match="^Pi: expected a Metzler matrix"):
        metzler.theorem_2_2(system, [[0.5, 0.5], [0.6, 0.5]])
    with pytest.raises(Infeasible, match=r"\(2.32\)"):
        metzler.theorem_2_2(system, [[1.0, 0.0], [0.0, 1.0]])  # A_i unstable, pi_ii = 1


def test_certificate_rebuilt():
    system = chapter2_example()
    d = metzler.theorem_2_2(system, [[0.0, 1.0], [1.0, 0.0]])
    assert d.certificate.verified and len(d.certificate.margins) == 4


@pytest.mark.parametrize("scale", [1e4, 1e8])
def test_theorem_2_2_does_not_depend_on_the_units_of_the_state(scale):
    """Identity: chapter 2's system with its first state in other units (x = T x~, T =
    diag(scale, 1, 1)) has the same Theorem 2.2 bound for the same Metzler matrix. Expected:
    at Table 2.1's Pi = [[0, 1], [1, 0]], the cost of the SI system within 1e-6 relative and
    a verified certificate. Before: 'optimal_inaccurate' at 1e8 (and, on the whole grid,
    'infeasible' before the SDP was posed in balanced units)."""
    from coop.switched.system import switched_system

    ref = chapter2_example()
    T = np.diag([scale, 1.0, 1.0])
    Ti = np.linalg.inv(T)
    other = switched_system(
        [T @ A @ Ti for A in ref.A], [C @ Ti for C in ref.C], T @ ref.x0(0), per_subsystem_H=False
    )
    Pi = np.array([[0.0, 1.0], [1.0, 0.0]])
    a, b = metzler.theorem_2_2(ref, Pi), metzler.theorem_2_2(other, Pi)
    assert abs(b.cost / a.cost - 1) < 1e-6 and b.certificate.verified, (a.cost, b.cost)
