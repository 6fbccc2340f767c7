"""Regression against the thesis's section 2.4.3: Table 2.1, Theorem 2.2 and eq. (2.46).

Sources and tolerances. Every expected value is Table 2.1 or eq. (2.46) as printed
(``data/thesis-values.json``), or an identity the thesis states:
- the periodic rule's actual cost: half a unit of its printed digit;
- the guaranteed costs are SDP infima, and LMI Lab stops above an infimum, so the printed value
  must not be below ours by more than half a unit, and may exceed it by at most 1e-4 relative;
- the state-dependent rule's cost is solver-dependent (P[1..kappa-1] are not unique), so only
  what Corollary 2.1 guarantees, (2.37), is asserted: it is at most the guaranteed cost.
"""

import numpy as np
import pytest

from coop.examples import chapter2_example
from coop.reproduce.published import printed
from coop.sequences import thesis_index
from coop.switched import metzler, simulate, study
from coop.switched import rules
from coop.switched.best_sequence import corollary_2_1_search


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
    pub = printed("chapter2_example", "table_2_1", "guaranteed_cost_cor_2_1")[j]
    assert best.cost <= pub.value + pub.half_unit  # a bound cannot be beaten
    assert best.cost == pytest.approx(pub.value, rel=1e-4)
    assert best.certificate.verified
    # Verified independently of the solver: the exact periodic Lyapunov cost.
    assert best.cost == pytest.approx(best.exact_cost, rel=1e-5)
    # The periodic rule's actual cost equals the guaranteed cost (thesis, Table 2.1 column 3).
    steps = study.default_steps(system, table["simulation_horizon_s"])
    periodic_cost = simulate.h2_cost(system, rules.periodic(best.sequence, 2), steps)
    pub_periodic = printed("chapter2_example", "table_2_1", "periodic_switching_cost")[j]
    assert abs(periodic_cost - pub_periodic.value) <= pub_periodic.half_unit
    # Corollary 2.1, (2.37): the state-dependent rule never does worse than the guarantee.
    sd = simulate.h2_cost(system, rules.state_dependent(system, best.P), steps)
    assert sd <= best.cost


def test_kappa_6_sequence(system, table):
    best = corollary_2_1_search(system, 6).best
    assert [i + 1 for i in best.sequence] == table["optimal_sequence_kappa_6"]
    assert thesis_index(best.sequence, 2) == 53  # C_53(6), section 2.4.3


def test_theorem_2_2_grid(system, thesis):
    pub = thesis["chapter2_example"]["theorem_2_2"]
    result = metzler.theorem_2_2_grid(system, pub["metzler_grid_step"])
    best = result.best
    bound = printed("chapter2_example", "theorem_2_2", "guaranteed_cost")  # 129.91
    assert best.cost <= bound.value + bound.half_unit
    assert best.cost == pytest.approx(bound.value, rel=1e-4)
    assert np.allclose(best.Pi, pub["Pi"])
    assert best.certificate.verified
    assert result.n_grid == 121
    pinned = best.objective_index
    assert pinned == 1
    P_pub = np.array(pub[f"P{pinned + 1}"])
    # The objective pins only Tr(H'P_2H): the entries are the solver's choice among optimal
    # points, so two interior-point solvers agree to 0.5 %, not to the printed four decimals.
    assert np.allclose(best.P[pinned], P_pub, rtol=5e-3, atol=5e-3 * np.abs(P_pub).max())


def test_appendix_objective_is_not_the_bound(system):
    """The appendix minimises Tr(H'(P1 + P2)H): larger than the bound (2.31) of Table 2.1."""
    Pi = np.array([[0.0, 1.0], [1.0, 0.0]])
    bound = metzler.theorem_2_2(system, Pi).cost
    appendix = metzler.theorem_2_2(system, Pi, objective="sum").cost
    assert appendix > 2 * bound
