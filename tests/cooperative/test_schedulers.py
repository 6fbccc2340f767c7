"""Six schedulers side by side (periodic, coordinator, round-robin, tod, periodic-lqr,
unconstrained) on the academic example of section 4.1.3."""

import coop
import numpy as np
import pytest
from scipy import linalg

from coop.cooperative import packet_loss, schedulers
from coop.examples import chapter4_academic_example


@pytest.fixture(scope="module")
def comparison():
    return schedulers.compare(chapter4_academic_example(), 4)


def test_names_and_order(comparison):
    assert tuple(r.name for r in comparison.rows) == schedulers.NAMES
    assert schedulers.NAMES == (
        "periodic",
        "coordinator",
        "round-robin",
        "tod",
        "periodic-lqr",
        "unconstrained",
    )
    from coop.errors import InputError

    with pytest.raises(InputError, match="scheduler.*periodic or coordinator or round-robin"):
        comparison.row("fifo")


def test_periodic_row_is_the_thesis_optimum(comparison):
    row = comparison.row("periodic")
    # 15198.6: our own earlier output, not a printed number: the infimum of the reduced
    # Theorem 4.2 SDP for
    # [1 2 1 2] (section 4.1.3), which the solver-free exact cost of its gains (Corollary 4.1)
    # confirms in chapter 4's certificate; the thesis prints 1.5212e4, LMI Lab's stopping
    # point above it
    assert row.cost == pytest.approx(15198.6, abs=0.05)
    assert row.sequence == (0, 1, 0, 1)
    assert row.cost == pytest.approx(row.guaranteed_cost, rel=1e-6)  # simulated = exact


def test_orderings_the_theory_demands(comparison):
    per, coord, rr, lqr, free = (
        comparison.row(n)
        for n in ("periodic", "coordinator", "round-robin", "periodic-lqr", "unconstrained")
    )
    assert coord.cost <= coord.guaranteed_cost * (1 + 1e-9)
    assert rr.guaranteed_cost >= per.guaranteed_cost * (1 - 1e-6)  # N = 2 divides kappa = 4
    assert lqr.guaranteed_cost <= per.guaranteed_cost * (1 + 1e-9)  # phase-dependent gains
    assert free.guaranteed_cost <= lqr.guaranteed_cost
    assert lqr.cost == pytest.approx(lqr.guaranteed_cost, rel=1e-6)
    assert comparison.row("tod").guaranteed_cost is None


def test_unconstrained_is_each_plants_dare(comparison):
    # independent recomputation with scipy's DARE on the cost-preserving model (4.8)-(4.12)
    expected = 0.0
    for sp in comparison.network.plants:
        s = sp.model
        P = linalg.solve_discrete_are(s.A, s.B, s.C.T @ s.C, s.D.T @ s.D, s=s.C.T @ s.D)
        expected += float(np.trace(sp.plant.H.T @ P @ sp.plant.H))
    assert comparison.row("unconstrained").cost == pytest.approx(expected, rel=1e-6)


def test_round_robin_outside_c_kappa_is_said():
    c = schedulers.compare(chapter4_academic_example(), 3)
    assert "not in C(kappa)" in c.row("round-robin").note


def test_vectorised_state_dependent_rules_match_the_scalar_simulation(comparison):
    d = comparison.design
    for name in ("coordinator", "tod"):
        mc = packet_loss.monte_carlo(
            comparison.network,
            d.gains,
            name,
            0.0,
            3,
            steps=comparison.steps,
            kappa=4,
            P_blocks=d.certificate.analysis.P,
        )
        assert mc.mean_cost == pytest.approx(comparison.row(name).cost, rel=1e-9)


def test_trajectory_has_states_inputs_and_service(comparison):
    tr = schedulers.trajectory(comparison, "coordinator", plant=1, steps=20)
    assert tr["x"].shape == (21, 4) and tr["u"].shape == (20, 1) and tr["served"].shape == (20,)
    per = schedulers.trajectory(comparison, "periodic", plant=1, steps=20)
    np.testing.assert_array_equal(per["served"], [n % 2 == 1 for n in range(20)])


def test_average_cost_comparison_uses_the_average_everywhere():
    net = chapter4_academic_example()
    c = schedulers.compare(net, 4, cost="average")
    per = c.row("periodic")
    assert c.to_dict()["cost"] == "average"
    assert per.cost == pytest.approx(per.guaranteed_cost, rel=1e-6)
    # identity: the unconstrained loop is time-invariant, so its average equals its impulse cost
    assert c.row("unconstrained").cost == pytest.approx(
        schedulers.compare(net, 4).row("unconstrained").cost, rel=1e-9
    )


def test_a_rule_that_does_not_stabilise_the_loop_is_labelled_so_not_given_a_cost_as_if_finite():
    """Expected (measured before the label existed): on eight seeded random plants (2 to 4
    states, kappa = 8) max-error-first starves some plant and its simulated cost over the
    horizon is about 1e12 against the periodic design's 98. The row now says that the rule does
    not stabilise the loop; the evidence that it grows is independent of the label: the same
    rule simulated over twice the horizon costs far more (a convergent sum would barely move),
    while the coordinator's cost does not move (Theorem 4.1 bounds it)."""
    import coop
    from coop.cooperative import analysis, laws

    rng = np.random.default_rng(1)
    plants = []
    for i in range(8):
        n = 2 + i % 3
        C = np.vstack([np.eye(n), np.zeros((1, n))])
        D = np.vstack([np.zeros((n, 1)), np.ones((1, 1))])
        A, B, H = 0.8 * rng.normal(size=(n, n)), rng.normal(size=(n, 1)), rng.normal(size=(n, 1))
        plants.append(coop.plant(A, B, C, D, H, name=f"p{i + 1}"))
    net = coop.network(plants, 0.1)
    c = coop.compare(net, 8)
    assert "does not stabilise the loop" in c.row("tod").note
    assert "does not stabilise" not in c.row("coordinator").note
    system = analysis.closed_loop_system(net, c.design.gains)
    Pb, sizes = c.analysis.P, [sp.n + sp.m for sp in net.plants]
    tod = schedulers.tod_rule(Pb, sizes)
    longer = laws.rule_cost(system, lambda r: tod, 8, 2 * c.steps, "impulse")
    assert longer > 10 * c.row("tod").cost
    coordinator = analysis.coordinator(system, c.analysis)
    again = laws.rule_cost(system, lambda r: coordinator, 8, 2 * c.steps, "impulse")
    assert abs(again / c.row("coordinator").cost - 1) < 1e-9


def test_a_row_whose_design_was_not_solved_is_not_called_infeasible(capsys):
    """The academic example at h = 1 s, kappa = 4: the periodic-LQR optimum needs patterns whose
    Riccati recursion stalls beyond double precision, each one stabilisable (the pole-placement
    witness in ``test_theorem_4_2.py``'s test of such a pattern).
    Expected: its row has no cost and a note that begins "not solved:" (before: "infeasible:"),
    and the text report's cost column says the same."""
    from coop.cli import report

    c = schedulers.compare(chapter4_academic_example(1.0), 4)
    row = c.row("periodic-lqr")
    assert row.cost is None and row.status == "not solved", row
    assert row.note.startswith("not solved: "), row.note
    assert "stalled" in row.note
    report.compare(c.to_dict())
    line = next(x for x in capsys.readouterr().out.splitlines() if "periodic-lqr" in x)
    assert line.split()[1:3] == ["not", "solved"], line


def test_the_comparison_does_not_depend_on_the_units_the_plants_are_written_in():
    """Identity: a change of the states' units (pendulum 1's cart position in units of 1e-8 m,
    x = T x~) changes no cost and no rule's decisions. Expected: every row of compare at
    kappa = 4 has the same cost (1e-6 relative) and the same note as in SI units. Before: the
    tod row was said not to stabilise the loop in the new units only (its growth test weighed
    x'x, dominated by the rescaled position), and the design's SDPs failed beyond 1e-8 m."""
    ref_net = chapter4_academic_example()
    first, second = (sp.plant for sp in ref_net.plants)
    T = np.diag([1e8, 1.0, 1.0, 1.0])
    Ti = np.linalg.inv(T)
    scaled = coop.plant(T @ first.A @ Ti, T @ first.B, first.C @ Ti, first.D, T @ first.H)
    ref = schedulers.compare(ref_net, 4)
    other = schedulers.compare(coop.network([scaled, second], ref_net.h), 4)
    for a, b in zip(ref.rows, other.rows):
        assert a.name == b.name and a.note == b.note, (a.name, a.note, b.note)
        assert abs(b.cost / a.cost - 1) < 1e-6, (a.name, a.cost, b.cost)
