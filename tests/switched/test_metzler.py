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
