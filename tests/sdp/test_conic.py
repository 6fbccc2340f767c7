"""Direct assembly of SDPs for Clarabel (coop.sdp.conic) against closed forms and against cvxpy."""

import numpy as np
import pytest

from coop.cooperative import codesign, literal, periodic_lqr
from coop.cooperative import model
from coop.errors import Infeasible
from coop.examples import cart_pendulum, random_plant
from coop.sdp import conic


def test_affine_algebra_evaluates_like_numpy():
    rng = np.random.default_rng(0)
    sdp = conic.SDP("algebra")
    X = sdp.variable(3, symmetric=True)
    Y = sdp.variable(2, 3)
    A, B, C = rng.normal(size=(3, 3)), rng.normal(size=(2, 2)), rng.normal(size=(3, 2))
    M = conic.bmat([[A @ X @ A.T - 2 * X, (Y.T @ B) + C], [(B.T @ Y) + C.T, np.eye(2) / 3]])
    x = rng.normal(size=sdp.nv)
    Xv = np.zeros((3, 3))
    Xv[np.triu_indices(3)] = x[:6]
    Xv = Xv + np.triu(Xv, 1).T
    Yv = x[6:].reshape(2, 3)
    want = np.block([[A @ Xv @ A.T - 2 * Xv, Yv.T @ B + C], [B.T @ Yv + C.T, np.eye(2) / 3]])
    assert np.allclose(M.value(x), want)
    assert np.allclose(X.value(x), Xv) and np.allclose(Y.value(x), Yv)
    assert conic.trace(X).value(x)[0, 0] == pytest.approx(np.trace(Xv))
    with pytest.raises(TypeError, match="not affine"):
        X @ X


def test_closed_form_min_trace_above_a_matrix():
    """min Tr(X) s.t. X >= C, X >= 0 is the sum of C's positive eigenvalues."""
    rng = np.random.default_rng(1)
    Q = np.linalg.qr(rng.normal(size=(4, 4)))[0]
    C = Q @ np.diag([3.0, 1.5, -1.0, -2.0]) @ Q.T
    sdp = conic.SDP("min trace")
    X = sdp.variable(4, symmetric=True)
    sdp.psd(X - C)
    sdp.psd(X)
    sdp.minimize(conic.trace(X))
    sol = sdp.solve()
    assert sol.value == pytest.approx(4.5, rel=1e-7)  # worked by hand: 3.0 + 1.5
    assert sol.solve_time > 0


def test_infeasible_is_reported_as_such():
    sdp = conic.SDP("infeasible on purpose")
    X = sdp.variable(2, symmetric=True)
    sdp.psd(X - np.eye(2))
    sdp.psd(-X)
    sdp.minimize(conic.trace(X))
    with pytest.raises(Infeasible, match="infeasible on purpose"):
        sdp.solve()


def _pendulums():
    plants = [
        cart_pendulum(m, 1.0, 10.0, 9.8, 0.5, [[0], [0], [a], [0]], f"p{i}")
        for i, (m, a) in enumerate([(2, 1.0), (4, -0.8)])
    ]
    return model.network(plants, 0.2)


@pytest.mark.parametrize("pattern", ["S", "Sh", "hSh", "ShhS", "hShhS"])
def test_theorem_4_2_direct_equals_cvxpy(pattern):
    """The directly assembled SDP and the cvxpy one (same LMIs from codesign._build) agree."""
    pattern = tuple(c == "S" for c in pattern)
    for sp in _pendulums().plants:
        direct = codesign.theorem_4_2(sp, pattern)
        via_cvxpy = codesign.theorem_4_2(sp, pattern, assembly="cvxpy")
        assert direct.sdp_cost == pytest.approx(via_cvxpy.sdp_cost, rel=1e-6)
        assert np.allclose(
            direct.gain, via_cvxpy.gain, rtol=1e-3, atol=1e-6 * np.abs(via_cvxpy.gain).max()
        )
        assert min(direct.margins.values()) > -1e-6
        assert direct.lqr_cost <= direct.sdp_cost * (1 + 1e-7)  # equal for "S", up to tolerance


def test_round_off_is_dropped_so_a_hard_pattern_solves():
    """Served twice in eight steps: via cvxpy Clarabel stops at 'optimal_inaccurate' on every rung
    of the ladder; assembled directly, with round-off of structural zeros dropped
    (conic.DROP), it is 'Solved' and its certificate checks."""
    sp = _pendulums().plants[0]
    d = codesign.theorem_4_2(sp, tuple(c == "S" for c in "hShhhhSh"))
    assert min(d.margins.values()) > -1e-6
    assert d.lqr_cost <= d.sdp_cost <= 1.01 * d.lqr_cost


def test_rotation_shares_the_periodic_lqr():
    sp = _pendulums().plants[0]
    pattern = (True, False, False, True, False)
    lqr = periodic_lqr.solve(sp, pattern)
    for r in range(len(pattern)):
        rotated = pattern[r:] + pattern[:r]
        fresh = periodic_lqr.solve(sp, rotated)
        shared = periodic_lqr.rotate(sp, lqr, r)
        assert shared.pattern == rotated
        assert shared.cost == pytest.approx(fresh.cost, rel=1e-8)
        for a, b in zip(shared.P, fresh.P):
            assert np.allclose(a, b, rtol=1e-7, atol=1e-9 * np.abs(b).max())


def test_dpp_literal_equals_boolean_literal():
    """The DPP-parametrised literal LMIs (sigma_k parameters, used by the benchmark's "build
    once, solve many" row) give the printed LMIs' value once sigma is set to the pattern."""
    import cvxpy as cp

    sp = model.network([random_plant(np.random.default_rng(2))], 0.1).plants[0]
    sigma = [cp.Parameter(nonneg=True) for _ in range(3)]
    W, _, _, cons = literal.lmis(sp, tuple(sigma))
    problem = cp.Problem(cp.Minimize(cp.trace(W)), cons)
    assert problem.is_dpp()
    for pattern in [(True, False, False), (False, True, True)]:
        for par, v in zip(sigma, pattern):
            par.value = float(v)
        problem.solve(solver="CLARABEL")
        printed, _ = literal.theorem_4_2(sp, pattern)
        assert problem.value == pytest.approx(printed, rel=1e-5)
        assert problem.value == pytest.approx(codesign.theorem_4_2(sp, pattern).sdp_cost, rel=1e-4)
