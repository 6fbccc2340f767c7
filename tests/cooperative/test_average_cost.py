"""The average cost (``cost="average"``): the mean over the kappa phases of the phase-n cost."""

import numpy as np
import pytest

import coop
from coop.cooperative import codesign
from coop.examples import chapter4_academic_example


def _sequence_value(net, seq, cost):
    return sum(
        codesign.theorem_4_2(sp, net.pattern(seq, i), cost=cost).sdp_cost
        for i, sp in enumerate(net.plants)
    )


def test_average_cost_does_not_depend_on_rotation_but_impulse_cost_does():
    net = chapter4_academic_example()
    # impulse: 15198.59 and 17429.41 for [1 2 1 2] and [2 1 2 1] are our own earlier output
    # (quoted in issue 19); the thesis prints only the first, as 1.5212e4 (LMI Lab's stopping
    # point above the infimum)
    assert _sequence_value(net, (0, 1, 0, 1), "impulse") == pytest.approx(15198.59, abs=0.01)
    assert _sequence_value(net, (1, 0, 1, 0), "impulse") == pytest.approx(17429.41, abs=0.01)
    a, b = (_sequence_value(net, s, "average") for s in [(0, 1, 0, 1), (1, 0, 1, 0)])
    assert a == pytest.approx(b, rel=1e-6)  # identity: rotation-invariant
    # identity: the mean over phases lies between the two rotations' impulse costs
    assert 15198.59 < a < 17429.41


def test_average_cost_equals_the_white_noise_covariance_computation():
    """Identity by duality: mean_n Tr(H' P[n] H) = mean_n Tr(C_n S[n] C_n') with S the periodic
    covariance of eta[n+1] = A_n eta[n] + H w[n] (unit white noise), computed here by iterating
    the covariance recursion, independently of the Lyapunov solver."""
    net = chapter4_academic_example()
    d = coop.design(net, 4, cost="average")
    total = 0.0
    for i, sp in enumerate(net.plants):
        L, K = d.gains[i]
        modes = [sp.closed_loop(L, K, served=(j == i)) for j in d.sequence]
        H = sp.H_aug
        S = np.zeros((sp.n + sp.m,) * 2)
        for _ in range(400):  # periods; the loop contracts by ~1e-1 per period
            acc = 0.0
            for A, C in modes:
                acc += float(np.trace(C @ S @ C.T))
                S = A @ S @ A.T + H @ H.T
        total += acc / len(modes)
    assert d.guaranteed_cost == pytest.approx(total, rel=1e-9)
    assert d.certificate.verified and d.to_dict()["cost"] == "average"


def test_average_design_is_bounded_below_by_its_periodic_lqr():
    net = chapter4_academic_example()
    d = coop.design(net, 3, cost="average", engine="exhaustive")
    fast = coop.design(net, 3, cost="average")
    assert fast.sequence == d.sequence and fast.sdp_cost == pytest.approx(d.sdp_cost, rel=1e-6)
    assert d.periodic_lqr_cost <= d.guaranteed_cost * (1 + 1e-9)


def test_bad_cost_is_refused():
    with pytest.raises(coop.InputError, match="cost"):
        coop.design(chapter4_academic_example(), 2, cost="mean")


def test_library_white_noise_average_equals_the_designs_average_cost():
    from coop.cooperative import analysis

    net = chapter4_academic_example()
    d = coop.design(net, 4, cost="average")
    assert analysis.white_noise_average(net, d.gains, d.sequence) == pytest.approx(
        d.guaranteed_cost, rel=1e-9
    )
    with pytest.raises(coop.NotStableError, match="covariance"):
        analysis.white_noise_average(net, [(np.zeros((1, 4)), None)] * 2, (0, 1, 0, 1))
