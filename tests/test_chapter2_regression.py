"""Regression against the thesis's section 2.4.3: Table 2.1, Theorem 2.2 and eq. (2.46).

Tolerances: 0.1 % on guaranteed costs (the issue's requirement); 0.5 % on the entries of the
pinned P of eq. (2.46), printed with four decimals.
"""
import numpy as np
import pytest

from coop import metzler, simulate, study, switching
from coop.plants.examples import chapter2_example
from coop.search import corollary_2_1_search, thesis_index


@pytest.fixture(scope="module")
def system():
    return chapter2_example()


@pytest.fixture(scope="module")
def table(thesis):
    return thesis["chapter2_example"]["table_2_1"]


@pytest.mark.parametrize("kappa", [2, 3, 4, 5, 6])
def test_table_2_1_guaranteed_cost(system, table, kappa):
    result = corollary_2_1_search(system, kappa)
    j = table["kappa"].index(kappa)
    best = result.best
    assert best.cost == pytest.approx(table["guaranteed_cost_cor_2_1"][j], rel=1e-3)
    assert best.certificate.verified
    # Verified independently of the solver: the exact periodic Lyapunov cost.
    assert best.cost == pytest.approx(best.exact_cost, rel=1e-5)
    # The periodic rule's actual cost equals the guaranteed cost (thesis, Table 2.1 column 3).
    steps = study.default_steps(system, table["simulation_horizon_s"])
    periodic_cost = simulate.h2_cost(system, switching.periodic(best.sequence, 2), steps)
    assert periodic_cost == pytest.approx(table["periodic_switching_cost"][j], rel=1e-3)
    # Theorem 2.3: the state-dependent rule never does worse than the guarantee.
    sd = simulate.h2_cost(system, switching.state_dependent(system, best.P), steps)
    assert sd <= best.cost


def test_kappa_6_sequence(system, table):
    best = corollary_2_1_search(system, 6).best
    assert [i + 1 for i in best.sequence] == table["optimal_sequence_kappa_6"]
    assert thesis_index(best.sequence, 2) == 53  # C_53(6), section 2.4.3


def test_state_dependent_matches_for_small_kappa(system, table):
    """With Clarabel's optimal point, kappa = 2..4 reproduce the published state-dependent
    costs; kappa = 5, 6 depend on the (non-unique) P[n] and are discussed in the book."""
    steps = 100
    for kappa in (2, 3, 4):
        best = corollary_2_1_search(system, kappa).best
        sd = simulate.h2_cost(system, switching.state_dependent(system, best.P), steps)
        j = table["kappa"].index(kappa)
        assert sd == pytest.approx(table["state_dependent_switching_cost"][j], rel=1e-3)


def test_theorem_2_2_grid(system, thesis):
    pub = thesis["chapter2_example"]["theorem_2_2"]
    result = metzler.theorem_2_2_grid(system, pub["metzler_grid_step"])
    best = result.best
    assert best.cost == pytest.approx(pub["guaranteed_cost"], rel=1e-3)
    assert np.allclose(best.Pi, pub["Pi"])
    assert best.certificate.verified
    assert result.n_grid == 121
    pinned = best.objective_index
    assert pinned == 1
    P_pub = np.array(pub[f"P{pinned + 1}"])
    assert np.allclose(best.P[pinned], P_pub, rtol=5e-3, atol=5e-3 * np.abs(P_pub).max())


def test_appendix_objective_is_not_the_bound(system):
    """The appendix minimises Tr(H'(P1 + P2)H): larger than the bound (2.31) of Table 2.1."""
    Pi = np.array([[0.0, 1.0], [1.0, 0.0]])
    bound = metzler.theorem_2_2(system, Pi).cost
    appendix = metzler.theorem_2_2(system, Pi, objective="sum").cost
    assert appendix > 2 * bound
