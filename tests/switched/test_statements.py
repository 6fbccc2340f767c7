"""The book's corrections of two statements of the thesis (book/theory.md), checked.

Evidence: each test is an independent counterexample or identity computed here with numpy
eigenvalues and a plain simulation; the expected outcomes are those derived by hand in the
remarks "The typo in (2.29)" and "What the vertices lose" of book/theory.md, written before
these tests were run.
"""

import re
from pathlib import Path

import numpy as np
import pytest

from coop.errors import Infeasible, InputError
from coop.switched import metzler, simulate
from coop.switched import rules
from coop.switched.system import switched_system
from coop.switched.time_varying import corollary_2_1

BOOK = Path(__file__).resolve().parents[2] / "book"


def _max_eig(M):
    return float(np.max(np.linalg.eigvalsh((M + M.T) / 2)))


def test_rows_summing_to_one_make_theorem_2_2_false():
    # A1 = 2I, A2 = 0, C = 0, Pi = [[0, 1], [0, 1]] (rows sum to one), P1 = I, P2 = 2I.
    A = [2 * np.eye(2), np.zeros((2, 2))]
    Pi = np.array([[0.0, 1.0], [0.0, 1.0]])
    P = [np.eye(2), 2 * np.eye(2)]
    for i in range(2):
        mix = sum(Pi[j, i] * P[j] for j in range(2))
        assert _max_eig(A[i].T @ mix @ A[i] - P[i]) < 0  # (2.30) holds with pi_ji
    system = switched_system(A, [np.zeros((1, 2))] * 2, np.eye(2))
    x = simulate.switched(system, rules.min_type(P), [1.0, 0.0], 10).x
    assert np.allclose(np.linalg.norm(x, axis=1), 2.0 ** np.arange(11))  # grows as 2^n
    # The library's class (2.29) is the column one, so this Pi is refused.
    with pytest.raises(InputError, match="columns summing to 1"):
        metzler.theorem_2_2(system, Pi)


def test_the_book_states_the_column_convention():
    theory = (BOOK / "theory.md").read_text()
    notation = (BOOK / "notation.md").read_text()
    column = r"\sum_{j \in \mathcal{K}} \pi_{ji} = 1$ for every $i"
    assert column in theory
    assert r"\sum_j \pi_{ji} = 1$ for every $i" in notation
    for text in (theory, notation):  # the thesis's row form appears only inside the remark
        stated = re.findall(r"\\sum_\{?i\}? \\pi_\{ji\} = 1", text)
        assert len(stated) <= 1 and "typo" in text


def test_vertices_lose_feasibility_at_fixed_kappa():
    A = [np.diag([1.2, 0.0]), np.diag([0.0, 1.2])]
    C = [0.1 * np.eye(2)] * 2
    # Theorem 2.3 at kappa = 1 with lambda = (1/2, 1/2), P = I: (2.35) is -0.27 I.
    lhs = sum(0.5 * (a.T @ a - np.eye(2) + c.T @ c) for a, c in zip(A, C))
    assert np.allclose(lhs, -0.27 * np.eye(2))
    system = switched_system(A, C, np.eye(2))
    for vertex in (0, 1):  # neither A_i is Schur: no vertex of kappa = 1 is feasible
        with pytest.raises(Infeasible):
            corollary_2_1(system, [vertex])
    # kappa = 2 wins it back: A2 A1 = 0, and Corollary 2.1 is feasible for (1 2).
    assert np.allclose(A[1] @ A[0], 0)
    design = corollary_2_1(system, [0, 1])
    assert design.certificate.verified and np.isfinite(design.cost)
