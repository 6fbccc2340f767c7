import re

import numpy as np
import pytest

from coop import validation
from coop.errors import InputError
from conftest import pendulum_in_units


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


@pytest.mark.parametrize(
    "value, where",
    [
        ([[0, 1, 0], [0, 0, 1, 96], [0, 0, 1]], "row 2 with 4 entries, row 1 with 3"),  # 1,96
        ([[1, 2], 3], "row 2 = 3, not a list of entries"),
        ([[1, 0], [0, None]], "entry (2, 2) = None"),  # YAML ~ or null
        ([[1, 0], [0, True]], "entry (2, 2) = True"),  # YAML 1.1 reads yes and on as true
        ([[1, "x"]], "entry 2 = 'x'"),
        ([[1, [2]], [3, 4]], "entry (1, 2) = [2]"),
    ],
)
def test_a_careless_matrix_entry_is_named_by_its_position(value, where):
    """Expected: one line naming the matrix and the row or entry, whatever the matrix's size
    (the value's repr, cut at 60 characters, hid a ragged row of a larger matrix; None was read
    as NaN and True as 1). A number written as text, as YAML reads 1e-3, is still a number."""
    with pytest.raises(
        InputError, match=rf"^A: expected a numeric matrix, got {re.escape(where)}$"
    ):
        validation.matrix("A", value)
    assert validation.matrix("A", [["1e-3", 2]]).tolist() == [[0.001, 2.0]]
    assert validation.matrix("A", [np.zeros(2), np.ones(2)]).tolist() == [[0, 0], [1, 1]]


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


def test_a_period_far_below_the_plants_time_scale_says_to_lengthen_h():
    """The double integrator is controllable at every h > 0 in exact arithmetic, but at h = 1e-9 s
    (its time scale is 1 s) its sampled pair is too badly scaled for the rank test, balanced or
    not. Expected: a NumericalError naming h and the direction to change it, not a wrong claim
    that the plant is unstabilisable."""
    import coop
    from coop.errors import NumericalError

    p = coop.plant([[0, 1], [0, 0]], [[0], [1]], [[1, 0], [0, 0]], [[0], [1]], [[1], [0]])
    with pytest.raises(NumericalError, match=re.escape("h = 1e-09") + ".*a longer h is needed"):
        coop.network([p], 1e-9)


def test_a_period_far_above_the_plants_time_scale_is_a_failure_not_infeasible():
    """The same plant at h = 1e6 s: its sampled pair, balanced, passes the rank test (it used to
    be refused there for its scale alone), and served at every step it is stabilisable, but its
    Riccati recursion cannot settle in double precision. Expected: the design ends in a
    SolverFailure ('out of range', advising a shorter period), never Infeasible."""
    import coop
    from coop.errors import SolverFailure

    p = coop.plant([[0, 1], [0, 0]], [[0], [1]], [[1, 0], [0, 0]], [[0], [1]], [[1], [0]])
    with pytest.raises(SolverFailure, match=r"out of range.*shorter sampling period"):
        coop.design(coop.network([p], 1e6), 1)


@pytest.mark.parametrize("scale", [1e8, 1e12])
def test_a_stabilisable_plant_in_mixed_units_is_not_refused(scale):
    """Identity: a similarity transform keeps stabilisability, so the pendulum with its cart
    position in units of 1e-8 or 1e-12 m must pass coop.network's check. Expected: no error
    (before: 'the mode at eigenvalue 0 cannot be moved by B', the rank test's margin lost to
    the scale)."""
    import coop

    coop.network([coop.plant(*pendulum_in_units(scale), name="p")], 0.2)


def test_a_plant_too_badly_scaled_to_decide_is_a_numerical_error_not_a_verdict():
    """The same pendulum with its cart position in units of 1e-15 m: its entries span more
    than half a double's digits even rescaled. Expected: a NumericalError naming (A, B) that
    says the test cannot decide, not an InputError claiming a mode cannot be moved."""
    import coop
    from coop.errors import NumericalError

    with pytest.raises(NumericalError, match=r"\(A, B\): the stabilisability test cannot decide"):
        coop.network([coop.plant(*pendulum_in_units(1e15), name="p")], 0.2)


@pytest.mark.parametrize("scale", [1.0, 1e3])
def test_an_unstabilisable_plant_is_refused_at_any_reasonable_scale(scale):
    """A double integrator driven only in its position (x1' = x2 + u, x2' = 0): the mode at 0
    of x2 cannot be moved (PBH). Expected: InputError naming the eigenvalue, with the states in
    the same units or in units 1,000 apart."""
    import coop

    T = np.diag([scale, 1.0])
    A = T @ np.array([[0, 1], [0, 0.0]]) @ np.linalg.inv(T)
    p = coop.plant(A, T @ np.array([[1.0], [0.0]]), [[1, 0], [0, 0]], [[0], [1]], [[1], [1]])
    with pytest.raises(InputError, match=r"eigenvalue 0\+0j cannot be moved by B"):
        coop.network([p], 0.1)


@pytest.mark.parametrize(
    "scales, message, plant_message",
    [
        ([0.0, 1.0, 1.0], "w: expected 3 nonzero scales", "t: expected 4 nonzero scales"),
        ([1.0, 1.0], "w: expected 3 scales, one per", "t: expected 4 scales, one per"),
        ([np.nan, 1.0, 1.0], "w: expected finite entries", "t: expected finite entries"),
        ("mm", "w: expected a numeric matrix", "t: expected a numeric matrix"),
    ],
)
def test_a_change_of_units_with_bad_scales_is_refused(scales, message, plant_message):
    """``in_units`` of a switched system (3 states) and of a sampled plant (4 states, 1 input;
    the same scales and one more). Expected: an InputError naming the scales; before, a zero or
    NaN scale gave NaN matrices silently, and a wrong length a numpy broadcasting error."""
    import coop
    from coop.examples import chapter2_example, chapter4_academic_example

    with pytest.raises(InputError, match=f"^{re.escape(message)}"):
        chapter2_example().in_units(scales)
    plant = chapter4_academic_example().plants[0]
    t = scales + [1.0] if isinstance(scales, list) else scales
    with pytest.raises(InputError, match=f"^{re.escape(plant_message)}"):
        plant.in_units(t, [1.0])
    assert isinstance(plant.in_units([1e-3, 1, 1, 1], [2.0]), coop.SampledPlant)
