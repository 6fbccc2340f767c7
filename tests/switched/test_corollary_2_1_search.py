import numpy as np
import pytest

from coop import sequences
from coop.errors import Infeasible, InputError
from coop.examples import chapter2_example
from coop.switched import best_sequence, time_varying
from coop.switched.best_sequence import corollary_2_1_search
from coop.switched.system import switched_system


def test_enumeration_order_and_thesis_index():
    seqs = list(sequences.sequences(2, 4))
    assert len(seqs) == 16 and seqs[0] == (0, 0, 0, 0)
    assert sequences.thesis_index((0, 1, 0, 1), 2) == 6  # C_6(4) = [1 2 1 2], section 4.1.3
    assert sequences.thesis_index((1, 1, 0, 1, 0, 0), 2) == 53  # C_53(6), section 2.4.3
    assert [sequences.thesis_index(s, 3) for s in sequences.sequences(3, 2)] == list(range(1, 10))


def test_non_stabilising_sequence_marked_infeasible():
    system = switched_system([[[2.0]], [[0.3]]], [[[1.0]], [[1.0]]], [[1.0]])
    with pytest.raises(Infeasible, match="does not stabilise"):
        time_varying.corollary_2_1(system, (0, 0))
    result = best_sequence.corollary_2_1_search(system, 2)
    reasons = {o.sequence: o.reason for o in result.outcomes}
    assert reasons[(0, 0)].startswith("the sequence does not stabilise")
    assert result.best.sequence == (1, 1)
    assert result.n_feasible == 3


def test_no_feasible_sequence_raises():
    system = switched_system([[[2.0]], [[1.5]]], [[[1.0]], [[1.0]]], [[1.0]])
    with pytest.raises(Infeasible, match="no sequence"):
        best_sequence.corollary_2_1_search(system, 2)


def test_scalar_case_exact():
    """One stable scalar mode: J = h^2 c^2 / (1 - a^2) for every kappa."""
    a, c = 0.5, 2.0
    system = switched_system([[[a]]], [[[c]]], [[1.0]])
    for kappa in (1, 2, 3):
        best = best_sequence.corollary_2_1_search(system, kappa).best
        assert best.cost == pytest.approx(c * c / (1 - a * a), rel=1e-6)


def test_tie_goes_to_lowest_index():
    system = switched_system([[[0.5]], [[0.5]]], [[[1.0]], [[1.0]]], [[1.0]])
    assert best_sequence.corollary_2_1_search(system, 2).best.sequence == (0, 0)


def test_bad_kappa():
    system = switched_system([[[0.5]]], [[[1.0]]], [[1.0]])
    with pytest.raises(InputError, match="^kappa: expected an integer >= 1"):
        best_sequence.corollary_2_1_search(system, 0)


def test_an_output_that_sees_nothing_costs_zero_and_still_has_a_best_sequence():
    """C = 0 in every subsystem: z is identically 0, so the exact cost of every stabilising
    sequence is 0 (an identity of eq. 2.42 with Q = 0). Expected: cost 0 within the solver's
    tolerance (|J| < 1e-8), and, every sequence being optimal, the tie rule's choice: the lowest
    thesis index, (1 1) (the search ranked the SDP values, whose noise around 0 picked another).
    Before an earlier fix the objective was divided by the exact cost, 0, and the tie rule's
    ``low * (1 + tol)`` excluded a minimum solved as -1e-11 from its own ties."""
    system = switched_system([[[0.5]], [[0.3]]], [[[0.0]], [[0.0]]], [[1.0]])
    design = time_varying.corollary_2_1(system, (0, 1))
    assert design.exact_cost == 0.0 and abs(design.cost) < 1e-8
    assert abs(design.relative_gap) < 1e-8
    result = best_sequence.corollary_2_1_search(system, 2)
    assert result.n_feasible == 4 and abs(result.best.cost) < 1e-8
    assert result.best.sequence == (0, 0)


@pytest.mark.parametrize("kappa", [1, 2, 3])
def test_sequences_of_equal_cost_tie_exactly_not_by_the_solvers_noise(kappa):
    """Two-state subsystems whose outputs never see the state (C = 0): every sequence costs 0
    exactly (identity of eq. 2.42 with Q = 0). Expected: the lowest thesis index, (1 ... 1), at
    every kappa. Before, the SDP values (8e-10, 5e-11, 4e-11) picked (2), (1 1), (2 2 2)."""
    system = switched_system(
        [np.diag([0.5, 0.5]), np.diag([0.3, 0.2])], [[[0.0, 0.0]], [[0.0, 0.0]]], [[1.0], [0.0]]
    )
    assert best_sequence.corollary_2_1_search(system, kappa).best.sequence == (0,) * kappa


def test_a_sequence_and_its_repetition_tie():
    """(2 1 2 1) is (2 1) twice: the same periodic system, so the same cost (identity); the
    chapter-2 example's SDP values differ by 6e-6 relative (129.905307 against 129.904532),
    beyond the tie tolerance. Expected: the exact costs equal to rounding (1e-12), and ranking
    ties them."""
    system = chapter2_example()
    twice, once = (time_varying.corollary_2_1(system, s) for s in [(1, 0, 1, 0), (1, 0)])
    assert abs(twice.exact_cost / once.exact_cost - 1) < 1e-12
    assert sequences.within_tie(twice.exact_cost, once.exact_cost)


def test_a_simulation_longer_than_the_bound_is_refused_before_anything_is_allocated():
    """`coop switched --steps 100000000` ran for minutes and kept growing (910 MB after 2 min):
    the trajectory is kept. Expected: steps above simulate.MAX_STEPS are refused at once,
    naming steps, for both simulators."""
    from coop.switched import rules, simulate

    system = switched_system([[[0.5]], [[0.3]]], [[[1.0]], [[1.0]]], [[1.0]])
    with pytest.raises(InputError, match="steps: expected at most 1,000,000"):
        simulate.switched(system, rules.periodic((0, 1), 2), [1.0], simulate.MAX_STEPS + 1)
    with pytest.raises(InputError, match="steps: expected at most 1,000,000"):
        simulate.sampled_data(None, [1.0], None, 0.1, simulate.MAX_STEPS + 1)


@pytest.mark.parametrize("scale", [1e4, 1e8])
def test_corollary_2_1_does_not_depend_on_the_units_of_the_state(scale):
    """Identity: with x = T x~ (T = diag(scale, 1, 1): the first state in other units) the
    switched system A~ = T A T^-1, C~ = C T^-1, H~ = T H has the same costs, and P = T' P~ T.
    Expected: at kappa = 2 and 3 the same best sequence, guaranteed cost within 1e-6 relative
    of the SI system's, every sequence decided, and T' P~[0] T equal to P[0] (1e-5). Before: at
    1e4 the costs came out 1e-4 high and the solver failed on some sequences; at 1e8 on all."""
    ref = chapter2_example()
    T = np.diag([scale, 1.0, 1.0])
    Ti = np.linalg.inv(T)
    other = switched_system(
        [T @ A @ Ti for A in ref.A], [C @ Ti for C in ref.C], T @ ref.x0(0), per_subsystem_H=False
    )
    for kappa in (2, 3):
        a, b = corollary_2_1_search(ref, kappa), corollary_2_1_search(other, kappa)
        assert b.best.sequence == a.best.sequence and not b.unresolved
        assert abs(b.best.cost / a.best.cost - 1) < 1e-6, (a.best.cost, b.best.cost)
        P0 = T.T @ b.best.P[0] @ T
        assert np.allclose(P0, a.best.P[0], rtol=1e-5, atol=1e-8 * np.abs(a.best.P[0]).max())


def test_a_system_whose_balanced_output_and_impulse_are_far_apart_is_solved():
    """A_1 = [[0.5, 1e9], [0, 0.5]], A_2 = [[0.5, 0], [1e-9, 0.5]], C = [1, 0], H = e_1: the
    impulse never reaches x_2 under A_1, so z[k] = 0.5^k and the cost of sequence (1) is
    sum 0.25^k = 4/3 (closed form, an independent recomputation). Balancing the A_i alone leaves
    C at 1e6 and H at 1e-6 in the balanced units, where Clarabel called the feasible LMI
    infeasible (the old code: Infeasible). Expected: Corollary 2.1 and Theorem 2.2's grid both
    give 4/3 within 1e-6, verified."""
    from coop.switched import metzler

    system = switched_system(
        [[[0.5, 1e9], [0.0, 0.5]], [[0.5, 0.0], [1e-9, 0.5]]],
        [[[1.0, 0.0]], [[1.0, 0.0]]],
        [[1.0], [0.0]],
    )
    d = time_varying.corollary_2_1(system, (0,))
    assert abs(d.cost - 4 / 3) < 1e-6 * 4 / 3 and d.certificate.verified
    g = metzler.theorem_2_2_grid(system, 0.5)
    assert abs(g.best.cost - 4 / 3) < 1e-6 * 4 / 3 and g.best.certificate.verified
