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
    other = sum(
        codesign.theorem_4_2(sp, net.pattern((0, 1, 0, 1), i), cost="average").sdp_cost
        for i, sp in enumerate(net.plants)
    )
    assert exercises.check("7.3", other)


def test_meeting_point_answer_is_our_unconstrained_floor():
    from coop.cooperative import periodic_lqr, prediction
    from coop.reproduce import chapter7

    plants = [prediction.perfect_measurement(p) for p in chapter7.demirel_plants()]
    net = coop.network(prediction.to_plants(plants), 1.0)
    ours = sum(
        periodic_lqr.cost_of(sp, periodic_lqr.solve(sp, (True,)), "average") for sp in net.plants
    )
    assert exercises.check("7.5", ours)


@pytest.mark.parametrize(
    "label, answer, field",
    [("9.9", 1.0, "exercise"), ("7.2", "a lot", "answer"), ("7.2", np.nan, "finite")],
)
def test_bad_label_or_answer_is_refused(label, answer, field):
    with pytest.raises(coop.InputError, match=field):
        exercises.check(label, answer)


def test_counting_answers_agree_with_the_search_that_they_describe():
    """The hand-worked counts of chapter 6's exercises against the DP's own statistics."""
    from coop.cooperative import dp
    from coop.examples import pendulum_network

    r = dp.search(pendulum_network(3, 0.2), 5)
    assert exercises.check("6.1", r.stats.sequences - r.stats.never_serving)
    # one plant: no pattern is left out for serving it too often (dp._bounds), so the search
    # bounds every non-empty pattern, one periodic LQR per necklace
    r8 = dp.search(pendulum_network(1, 0.2), 8)
    assert exercises.check("6.2", r8.stats.lqr_solved)
    _, S, _ = dp._submask_pairs(10)
    assert exercises.check("6.3", len(S))
    assert not exercises.check("6.1", 151)


def test_chapter_1_to_5_answers_agree_with_the_library():
    """Each hand-worked answer against the library computation the exercise names (independent:
    the answers are closed forms, the library solves Lyapunov/Riccati equations and samples)."""
    import control
    from scipy import linalg

    from coop import sampling, sequences
    from coop.cooperative import analysis
    from coop.plants import ip02

    zeta, w = 0.5, 2.0
    sys_ = control.ss([[0, 1], [-(w**2), -2 * zeta * w]], [[0], [1]], [[1, 0]], [[0]])
    assert exercises.check("1.3", coop.h2_norm(sys_) ** 2)
    assert exercises.check(
        "1.4", sampling.zoh_cost_preserving([[0.0]], [[1.0]], [[1.0]], [[0.0]], 0.1).Q[1, 1]
    )
    assert exercises.check("2.3", sequences.thesis_index((1, 1, 0, 1, 0, 0), 2))
    assert not exercises.check("2.3", 52)
    assert exercises.check("2.4", 0.25)
    net = coop.network(
        [coop.plant([[1.2]], [[1]], [[1], [0]], [[0], [1]], [[1]], "s", discrete=True)], 1.0
    )
    assert exercises.check("4.3", analysis.corollary_4_1(net, [([[-1.0]], None)], (0,)).cost)
    assert exercises.check(
        "4.4", float(linalg.solve_discrete_are([[2.0]], [[1.0]], [[1.0]], [[1.0]])[0, 0])
    )
    net2 = coop.network(
        [coop.plant([[2.0]], [[1]], [[1], [0]], [[0], [1]], [[1]], "s", discrete=True)], 1.0
    )
    assert exercises.check("4.4", coop.design(net2, 1).guaranteed_cost)
    assert exercises.check("5.3", sum(1 for s in sequences.sequences(2, 7) if len(set(s)) == 2))
    A, _ = ip02.linearised(ip02.parameter_set("identified"))
    assert exercises.check("5.4", max(np.linalg.eigvals(A).real))


def test_decrement_answer_matches_the_thesis_identification_formula():
    # eqs. (3.23) and (3.28) as coop.identification.thesis_ip02 implements them, on a synthetic
    # decay
    import math

    ratio = 0.9
    tg_phi = math.pi / math.log(1 / ratio)  # (3.28) with one pair of extrema
    assert exercises.check("3.4", 1 / math.sqrt(1 + tg_phi**2))


def test_every_exercise_states_its_source_and_a_finite_answer():
    for label, ex in exercises.EXERCISES.items():
        assert ex.source and ex.question
        assert np.isfinite(exercises.expected(label))


def test_natural_frequency_answer_matches_the_identification_code():
    """Exercise 3.5 against coop.identification.thesis_ip02 on a synthetic free oscillation whose
    extrema are 0.5 s apart and shrink by 0.9 (the thesis's method, eqs. 3.25 and 3.28)."""
    import math

    from coop.identification import thesis_ip02

    xi = exercises.expected("3.4")
    wn = exercises.expected("3.5")
    wd = wn * math.sqrt(1 - xi**2)
    t = np.arange(0.0, 8.0, 1e-4)
    alpha = 0.1 * np.exp(-xi * wn * t) * np.cos(wd * t)
    assert abs(wd - 2 * math.pi) < 1e-9
    # the thesis's eqs. (3.25), (3.28): the signal is linear, so no large-amplitude correction
    # a 1 Hz pendulum needs lp < g / omega_n^2 = 0.25 m (Jp >= 0); the thesis's 0.3302 m would be
    # refused as implausible, and omega_n does not depend on Mp and lp
    res = thesis_ip02.identify_pendulum(t, alpha, Mp=0.230, lp=0.2, method="thesis")
    assert exercises.check("3.4", res.xi) and exercises.check("3.5", res.omega_n)


def test_interval_scaling_answer_against_least_squares_standard_errors():
    """Exercise 3.1's scaling law against the exact standard error of a least-squares slope:
    ten times the noise and a sixth of the samples (same record, coarser sampling; enough
    samples that the finite-sample correction is below the checker's 1e-4)."""

    def slope_se(sigma, n):
        x = np.linspace(0.0, 1.0, n)
        X = np.column_stack([x, np.ones(n)])
        return sigma * np.sqrt(np.linalg.inv(X.T @ X)[0, 0])

    assert exercises.check("3.1", slope_se(10.0, 15000) / slope_se(1.0, 90000))
    assert not exercises.check("3.1", 10.0)


def _exercise_texts():
    """(notebook, label, exercise text) of every exercise in the chapters."""
    import json
    import re
    from pathlib import Path

    root = Path(__file__).resolve().parents[1] / "notebooks"
    out = []
    for path in sorted(root.glob("0*.ipynb")):
        for cell in json.loads(path.read_text())["cells"]:
            if cell["cell_type"] == "markdown":
                for label, body in re.findall(
                    r":::\{exercise\}\n:label: (\S+)\n(.*?)\n:::", "".join(cell["source"]), re.S
                ):
                    out.append((path.name, label, " ".join(body.split())))
    return out


def test_every_checked_exercise_states_its_tolerance():
    """Issue 23: each exercise that names a checker says how close is right, and the statement
    is the checker's own rule (exercises.RTOL for numbers, exact for counts)."""
    import re

    seen = set()
    for name, label, text in _exercise_texts():
        for key in re.findall(r'check\("([0-9.]+)"', text):
            seen.add(key)
            rtol = exercises.EXERCISES[key].rtol
            stated = (
                "relative error of 1e-4" in text
                if rtol == exercises.RTOL
                else "only the exact value" in text
            )
            assert rtol in (0.0, exercises.RTOL), (key, rtol)
            assert stated, (
                f"{name} {label}: exercise {key} does not state its tolerance ({rtol:g})"
            )
    assert seen == set(exercises.EXERCISES), set(exercises.EXERCISES) ^ seen


def test_every_chapter_has_a_proof_exercise():
    chapters = {name for name, _, _ in _exercise_texts()}
    with_proof = {
        name
        for name, _, text in _exercise_texts()
        if text.startswith(("Prove", "Show that")) or " show that " in text
    }
    assert chapters == with_proof, chapters - with_proof


def test_exercise_3_1_key_is_ten_root_six():
    # worked by hand: a 10 s log has a sixth of the samples of the chapter's two 30 s logs
    assert exercises.check("3.1", 10 * 6**0.5) and not exercises.check("3.1", 10 * 3**0.5)
