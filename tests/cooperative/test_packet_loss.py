"""Packet loss: exact expected cost of periodic laws, stability limit, Monte Carlo."""

import concurrent.futures as cf

import numpy as np
import pytest

import coop
from coop.cooperative import packet_loss, schedulers
from coop.examples import chapter4_academic_example


def _scalar(a):
    net = coop.network(
        [coop.plant([[a]], [[1.0]], [[1.0], [0.0]], [[0.0], [1.0]], [[1.0]], "s", discrete=True)],
        1.0,
    )
    return net, [schedulers.PeriodicLaw((np.array([[-a]]),))]  # deadbeat gain, served every step


@pytest.mark.parametrize("a", [1.5, 2.0, 3.0])
def test_stability_limit_of_a_scalar_deadbeat_loop_with_held_input(a):
    """Worked by hand: x+ = a x + u, u = -a x when delivered, u held when lost. The second
    moments (E x^2, E x u, E u^2) obey m' = p (a^2 m + 2 a c + v), c' = p (a c + v),
    v' = (1 - p) a^2 m + p v, and det(I - T(p)) = (1 - p)(1 - p a (2 a + 1)), so the loop is
    mean-square stable exactly for p < 1 / (a (2 a + 1))."""
    net, laws = _scalar(a)
    assert packet_loss.ms_stability_limit(net, laws) == pytest.approx(
        1 / (a * (2 * a + 1)), abs=2e-6
    )


def test_expected_cost_equals_enumeration_over_loss_patterns():
    """Independent recomputation: every loss pattern, weighted by its probability and simulated
    exactly. With the deadbeat gain two deliveries in a row bring eta to exactly 0, so a pattern
    ends there; patterns of probability below 1e-16 are dropped (their total weight is far
    below the tolerance)."""
    a, p = 0.8, 0.05
    net, laws = _scalar(a)
    sp = net.plants[0]
    served = sp.closed_loop(np.array([[-a]]), None, served=True)
    A_h, _, C_h, _ = sp.held()
    total = 0.0
    stack = [(sp.H_aug[:, 0], 1.0)]
    while stack:
        eta, weight = stack.pop()
        if weight < 1e-16 or not np.any(eta):
            continue
        for (A, C), w in ((served, 1 - p), ((A_h, C_h), p)):
            total += weight * w * float(np.sum((C @ eta) ** 2))
            stack.append((A @ eta, weight * w))
    assert packet_loss.expected_cost(net, laws, p) == pytest.approx(total, rel=1e-9)


def test_lossless_expected_cost_is_the_guaranteed_cost():
    net = chapter4_academic_example()
    c = schedulers.compare(net, 4)
    row = c.row("periodic")
    assert packet_loss.expected_cost(net, row.laws, 0.0) == pytest.approx(
        row.guaranteed_cost, rel=1e-9
    )


def test_monte_carlo_agrees_with_the_exact_expected_cost_and_not_with_the_executor():
    # section 4.2's network at p = 0.2, well inside its limit (0.647), where the cost's variance
    # is finite (fourth moments decay), so that the 95 % interval is meaningful
    from coop.reproduce import chapter7

    net = chapter7.experiment_network()
    c = schedulers.compare(net, 4)
    laws = c.row("periodic").laws
    p = 0.2
    assert packet_loss.variance_finite(net, laws, p)
    exact = packet_loss.expected_cost(net, laws, p)
    mc = packet_loss.monte_carlo_laws(net, laws, p, 600, seed=3, steps=c.steps)
    assert mc.ci95[0] <= exact <= mc.ci95[1]
    with cf.ThreadPoolExecutor(2) as ex:
        again = packet_loss.monte_carlo_laws(net, laws, p, 600, seed=3, steps=c.steps, executor=ex)
    np.testing.assert_array_equal(mc.costs, again.costs)


def test_fourth_moment_radius_matches_the_dense_kronecker_operator():
    net, laws = _scalar(1.2)
    sp, law, p = net.plants[0], laws[0], 0.05
    As, Ah = sp.closed_loop(law.L[0], None)[0], sp.held()[0]
    k4 = lambda A: np.kron(np.kron(A, A), np.kron(A, A))  # noqa: E731
    dense = float(np.max(np.abs(np.linalg.eigvals((1 - p) * k4(As) + p * k4(Ah)))))
    assert packet_loss.fourth_moment_radius(sp, law, p) == pytest.approx(dense, rel=1e-8)


def test_bad_probability_and_trials_are_refused():
    net, laws = _scalar(0.5)
    for p in (-0.1, 1.0, float("nan")):
        with pytest.raises(coop.InputError, match="loss probability"):
            packet_loss.expected_cost(net, laws, p)
    with pytest.raises(coop.InputError, match="trials"):
        packet_loss.monte_carlo_laws(net, laws, 0.1, 0, steps=10)
    with pytest.raises(coop.NotStableError, match="mean-square"):
        packet_loss.expected_cost(*_scalar(3.0), 0.5)


def test_an_infeasible_scheduler_is_stated_in_the_loss_study_not_simulated():
    import dataclasses

    net = chapter4_academic_example()
    c = schedulers.compare(net, 4)
    rows = tuple(
        dataclasses.replace(r, cost=None, laws=None, note="infeasible: test")
        if r.name == "round-robin"
        else r
        for r in c.rows
    )
    study = packet_loss.loss_study(dataclasses.replace(c, rows=rows), 0.001, 20, steps=c.steps)
    rr = study.row("round-robin").to_dict()
    assert (
        rr["mean_cost"] is None
        and rr["expected_cost"] is None
        and rr["note"] == "infeasible: test"
    )
    assert study.row("periodic").monte_carlo is not None


@pytest.mark.parametrize("rule", ["coordinator", "tod"])
def test_without_loss_every_state_dependent_trial_is_the_deterministic_closed_loop(rule):
    """Expected: at p = 0 no update is lost, so each Monte Carlo trial of rule (4.21) (or the
    max-error-first rule) is the switched closed loop that ``coop.switched.simulate.h2_cost``
    runs one column at a time (eq. 2.26 over the same steps): an identity between two
    implementations, to round-off (1e-9). Three plants of different sizes, so that the rows of
    one step go to different plants and modes (the Monte Carlo advances them in groups)."""
    from coop.cooperative import analysis
    from coop.switched import simulate

    rng = np.random.default_rng(4)
    plants = []
    for i, n in enumerate((2, 3, 1)):
        C = np.vstack([np.eye(n), np.zeros((1, n))])
        D = np.vstack([np.zeros((n, 1)), np.ones((1, 1))])
        A, B, H = rng.normal(size=(n, n)), rng.normal(size=(n, 1)), rng.normal(size=(n, 1))
        plants.append(coop.plant(A, B, C, D, H, name=f"p{i}"))
    net = coop.network(plants, 0.1)
    d = coop.design(net, 4)
    an = coop.corollary_4_1(net, d.gains, d.sequence)
    steps = 60
    mc = packet_loss.monte_carlo(net, d.gains, rule, 0.0, 4, steps=steps, kappa=4, P_blocks=an.P)
    system = analysis.closed_loop_system(net, d.gains)
    law = analysis.coordinator(system, an) if rule == "coordinator" else None
    if law is None:  # max-error-first: the plant with the largest eta_i' P_i[k] eta_i
        law = schedulers.tod_rule(an.P, [sp.n + sp.m for sp in net.plants])
    direct = simulate.h2_cost(system, law, steps)
    assert np.allclose(mc.costs, direct, rtol=1e-9, atol=0), (mc.costs, direct)
