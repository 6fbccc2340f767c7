import re

import numpy as np
import pytest

from coop import validation
from coop.errors import InputError


def test_matrix_names_field_on_nonfinite():
    with pytest.raises(InputError, match=r"^A: expected finite entries"):
        validation.matrix("A", [[1, np.nan], [0, 1]])


def test_matrix_shape_errors_name_field():
    with pytest.raises(InputError, match=r"^C: expected 3 columns, got shape \(1, 2\)"):
        validation.matrix("C", [[1, 2]], cols=3)
    with pytest.raises(InputError, match="square"):
        validation.matrix("A", np.ones((2, 3)), square=True)
    with pytest.raises(InputError, match="numeric"):
        validation.matrix("H", [["a"], ["b"]])
    with pytest.raises(InputError, match="numeric"):
        validation.matrix("H", [[1, 2], [3]])  # ragged


def test_vector_read_as_column_when_rows_given():
    assert validation.matrix("H", [1, 2, 3], rows=3).shape == (3, 1)
    assert validation.matrix("C", [1, 2, 3], cols=3).shape == (1, 3)


@pytest.mark.parametrize("bad", [0, -0.1, float("nan"), float("inf"), "0.1", True])
def test_positive_rejects(bad):
    with pytest.raises(InputError, match="^h: expected"):
        validation.positive("h", bad)


@pytest.mark.parametrize("bad", [0, -1, 1.5, "2"])
def test_kappa_at_least_one(bad):
    with pytest.raises(InputError, match="^kappa: expected an integer >= 1"):
        validation.integer_at_least("kappa", bad, 1)


def test_sequence_bounds():
    assert validation.sequence("sequence", [0, 1, 1], 2) == (0, 1, 1)
    with pytest.raises(InputError, match="indices in 0..1"):
        validation.sequence("sequence", [0, 2], 2)
    with pytest.raises(InputError, match="non-empty"):
        validation.sequence("sequence", [], 2)


@pytest.mark.parametrize("h, advice", [(1e6, "a shorter h"), (1e-9, "a longer h")])
def test_a_period_far_from_the_plants_time_scale_says_which_way_to_move_h(h, advice):
    """The double integrator is controllable at every h > 0 in exact arithmetic, but at h = 1e6 s
    or 1e-9 s (its time scale is 1 s) its sampled pair is too badly scaled for the rank test.
    Expected: a NumericalError naming h and the direction to change it, not a wrong claim that
    the plant is unstabilisable."""
    import coop
    from coop.errors import NumericalError

    p = coop.plant([[0, 1], [0, 0]], [[0], [1]], [[1, 0], [0, 0]], [[0], [1]], [[1], [0]])
    with pytest.raises(NumericalError, match=re.escape(f"h = {h:g}") + f".*{advice} is needed"):
        coop.network([p], h)
