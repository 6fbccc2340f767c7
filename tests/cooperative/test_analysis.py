"""Corollary 4.1 per plant: plant_cost is what corollary_4_1 sums, and the robust certificate's
vertex costs equal Corollary 4.1 on whole networks with one plant moved to a vertex (the way
the certificate computed them before; the other plants do not enter a plant's cost)."""

import pytest

import coop
from coop.cooperative import analysis
from coop.cooperative.model import Network
from coop.errors import InputError
from coop.examples import chapter4_academic_example
from coop.reproduce.chapter7 import robust_experiment_network


def test_plant_cost_is_what_corollary_4_1_sums():
    net = chapter4_academic_example()
    d = coop.design(net, 4)
    a = analysis.corollary_4_1(net, d.gains, d.sequence)
    for i, sp in enumerate(net.plants):
        for kind in ("impulse", "average"):
            got = analysis.plant_cost(sp, d.gains[i], net.pattern(d.sequence, i), kind)
            assert got == pytest.approx(a.plant_cost(i, kind), rel=1e-12)
    with pytest.raises(InputError, match="gains.L"):
        analysis.plant_cost(net.plants[0], ([[1.0, 2.0]], None), (True, False))


def test_robust_vertex_costs_equal_whole_network_analyses():
    net = robust_experiment_network()
    d = coop.design(net, 4, robust=True)
    rows = d.certificate.robust["vertex_costs"]
    for i, sp in enumerate(net.plants):
        for v in range(sp.n_vertices):
            plants = list(net.plants)
            plants[i] = sp.at_vertex(v)
            whole = analysis.corollary_4_1(Network(tuple(plants), net.h), d.gains, d.sequence)
            assert rows[i][v] == pytest.approx(whole.plant_cost(i), rel=1e-12)


def test_a_never_served_plant_is_named_as_such():
    # served at no phase, a plant holds its input for ever: eq. (4.14)'s held A has the
    # eigenvalue 1, so (4.26) has no solution and the cost is not finite
    net = chapter4_academic_example()
    d = coop.design(net, 2)
    with pytest.raises(coop.Infeasible, match=r"Corollary 4.1, pendulum 2: .*never served"):
        analysis.corollary_4_1(net, d.gains, (0, 0, 0, 0))


def test_a_misspelt_objective_is_refused_everywhere():
    """Issue 20, class 10: one objective type (coop.objective), checked in every function that
    takes it; ``"impluse"`` was read as "average" by one evaluator and as "impulse" by another."""
    import coop
    from coop import examples
    from coop.cooperative import packet_loss, schedulers

    net = examples.chapter4_academic_example()
    c = coop.compare(net, 2)
    laws = c.row("periodic").laws
    calls = [
        lambda: schedulers.exact_cost(net, laws, "impluse"),
        lambda: schedulers.simulated_cost(net, laws, 10, "impluse"),
        lambda: packet_loss.expected_cost(net, laws, 0.1, "impluse"),
        lambda: packet_loss.monte_carlo_laws(net, laws, 0.1, 2, steps=5, kind="impluse"),
        lambda: c.analysis.total("impluse"),
        lambda: coop.design(net, 2, cost="impluse"),
        lambda: coop.compare(net, 2, cost="impluse"),
    ]
    for call in calls:
        with pytest.raises(coop.InputError, match="'impulse' or 'average'"):
            call()


def test_periodic_laws_keep_the_gain_on_the_held_input():
    """A law ``u[n] = L x[n] + K u[n-1]`` (eq. 4.13) with K != 0 is costed with its K by both the
    periodic Lyapunov equation and the simulation. Expected: both equal Corollary 4.1 of the same
    (L, K) (analysis.py, a separate implementation of eqs. 4.15-4.26), and differ from the K = 0
    cost; before the law held K, they returned the K = 0 cost and ``certify`` failed its check."""
    import numpy as np

    from coop.cooperative import laws

    net = chapter4_academic_example()
    d = coop.design(net, 3)
    gains = [(g[0], -0.05 * np.eye(sp.m)) for g, sp in zip(d.gains, net.plants)]
    want = analysis.corollary_4_1(net, gains, d.sequence).total("impulse")
    periodic = laws.periodic_laws(net, d.sequence, gains)
    assert laws.exact_cost(net, periodic) == pytest.approx(want, rel=1e-9)
    steps = laws.horizon(net, periodic)
    assert laws.simulated_cost(net, periodic, steps, "impulse") == pytest.approx(want, rel=1e-6)
    assert abs(want / d.guaranteed_cost - 1) > 1e-3
