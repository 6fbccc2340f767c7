"""Robust Theorem 4.2 over a polytope of plants (common G, Y; one X per vertex)."""

import dataclasses

import numpy as np
import pytest

import coop
from coop.cooperative import codesign, literal
from coop.examples import chapter4_academic_example

A = np.array([[0.0, 1.0], [2.0, -0.5]])
B = np.array([[0.0], [1.0]])
C = np.vstack([np.eye(2), np.zeros((1, 2))])
D = np.array([[0.0], [0.0], [1.0]])
H = np.array([[1.0], [0.5]])


def _net(vertices):
    return coop.network(
        [coop.plant(A, B, C, D, H, "p", vertices=vertices), coop.plant(0.5 * A, B, C, D, H, "q")],
        h=0.1,
    )


def test_a_single_vertex_equal_to_the_nominal_plant_gives_the_nominal_design():
    net = chapter4_academic_example()
    plants = [
        dataclasses.replace(sp.plant, vertices=((sp.plant.A, sp.plant.B),)) for sp in net.plants
    ]
    robust = coop.design(coop.network(plants, net.h), 4, robust=True)
    # 15198.6, within 0.1 %: our own earlier output, not a printed number: the infimum of the
    # reduced Theorem 4.2 SDP for
    # [1 2 1 2] (section 4.1.3), which the solver-free exact cost of its gains (Corollary 4.1)
    # confirms in chapter 4's certificate; the thesis prints 1.5212e4, LMI Lab's stopping
    # point above it
    assert robust.guaranteed_cost == pytest.approx(15198.6, rel=1e-3)
    assert robust.sequence == (0, 1, 0, 1) and robust.certificate.verified


def test_robust_cost_is_never_below_any_vertex_design():
    vertices = [(1.1 * A, 0.9 * B), (0.9 * A, 1.1 * B)]
    robust = coop.design(_net(vertices), 3, robust=True)
    rb = robust.certificate.robust
    assert rb["vertices"] == [2, 1]
    for Av, Bv in vertices:
        at_vertex = coop.network(
            [coop.plant(Av, Bv, C, D, H, "p"), coop.plant(0.5 * A, B, C, D, H, "q")], h=0.1
        )
        assert robust.sdp_cost >= coop.design(at_vertex, 3).sdp_cost * (1 - 1e-7)
    # the certificate: every vertex's exact cost with the common gains at most its SDP value
    assert robust.certificate.checks["every vertex's exact cost <= its plant's SDP value"]
    assert rb["worst_cost"] == pytest.approx(robust.guaranteed_cost)
    assert robust.to_dict()["robust"]["vertex_costs"] == rb["vertex_costs"]


@pytest.mark.parametrize("pattern", [(True, False), (True, True, False)])
def test_literal_robust_lmis_agree_with_the_eliminated_form(pattern):
    sp = _net([(1.1 * A, 0.9 * B), (0.9 * A, 1.1 * B)]).plants[0]
    eliminated = codesign.theorem_4_2(sp, pattern, robust=True).sdp_cost
    printed, _ = literal.theorem_4_2(sp, pattern, robust=True)
    assert printed == pytest.approx(eliminated, rel=1e-4)


def test_bad_vertices_are_refused_with_the_field():
    with pytest.raises(coop.InputError, match=r"p.vertices\[1\].B"):
        coop.plant(A, B, C, D, H, "p", vertices=[(A, B), (A, np.ones((3, 1)))])
    with pytest.raises(coop.InputError, match=r"p.vertices\[0\].A: expected a value"):
        coop.plant(A, B, C, D, H, "p", vertices=[{"B": B}])
    with pytest.raises(coop.InputError, match="robust"):
        coop.design(chapter4_academic_example(), 2, robust=True)


def test_fast_and_exhaustive_engines_agree_on_a_robust_design():
    net = _net([(1.1 * A, 0.9 * B), (0.9 * A, 1.1 * B)])
    fast = coop.design(net, 3, robust=True)
    full = coop.design(net, 3, robust=True, engine="exhaustive")
    assert fast.sequence == full.sequence
    assert fast.sdp_cost == pytest.approx(full.sdp_cost, rel=1e-6)
