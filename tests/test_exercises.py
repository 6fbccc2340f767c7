"""coop.exercises: the book's checkable exercises accept the right answer and refuse others."""
import numpy as np
import pytest

import coop
from coop import exercises
from coop.cooperative import codesign
from coop.examples import chapter4_academic_example


def test_hand_worked_answer_is_accepted_and_a_wrong_one_is_not():
    # exercise 7.2, worked by hand in its solution: p = 1 / (a (2a + 1)) = 1/10 for a = 2
    assert exercises.check("7.2", 0.1)
    verdict = exercises.check("7.2", 0.11)
    assert not verdict and "too high" in verdict.message


def test_average_cost_answer_is_the_rotation_invariant_value():
    # identity: the average cost of [2 1 2 1] equals that of [1 2 1 2]
    net = chapter4_academic_example()
    other = sum(codesign.theorem_4_2(sp, net.pattern((0, 1, 0, 1), i), cost="average").sdp_cost
                for i, sp in enumerate(net.plants))
    assert exercises.check("7.3", other)


def test_meeting_point_answer_is_our_unconstrained_floor():
    from coop.cooperative import periodic_lqr, prediction
    from coop.reproduce import chapter7
    plants = [prediction.perfect_measurement(p) for p in chapter7.demirel_plants()]
    net = coop.network(prediction.to_plants(plants), 1.0)
    ours = sum(periodic_lqr.cost_of(sp, periodic_lqr.solve(sp, (True,)), "average") for sp in net.plants)
    assert exercises.check("7.5", ours)


@pytest.mark.parametrize("label, answer, field", [("9.9", 1.0, "exercise"), ("7.2", "a lot", "answer"),
                                                  ("7.2", np.nan, "finite")])
def test_bad_label_or_answer_is_refused(label, answer, field):
    with pytest.raises(coop.InputError, match=field):
        exercises.check(label, answer)


def test_counting_answers_agree_with_the_search_that_they_describe():
    """The hand-worked counts of chapter 6's exercises against the DP's own statistics."""
    from coop.cooperative import dp
    from coop.examples import pendulum_network
    r = dp.search(pendulum_network(3, 0.2), 5)
    assert exercises.check("6.1", r.stats.sequences - r.stats.never_serving)
    r8 = dp.search(pendulum_network(2, 0.2), 8)
    assert exercises.check("6.2", r8.stats.lqr_solved // 2)          # per plant
    T, S, _ = dp._submask_pairs(10)
    assert exercises.check("6.3", len(T))
    assert not exercises.check("6.1", 151)
