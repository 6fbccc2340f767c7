"""Chapter 4: networked model (4.13-4.16), periodic LQR, Theorem 4.2 and Corollary 4.1.

Regression values: section 4.1.3 (academic example, data/thesis-values.json) and the DARE
with cross term for N = 1, kappa = 1.
"""

import numpy as np
import pytest
from scipy import linalg

from coop.cooperative import analysis as cooperative_analysis
from coop.cooperative import codesign, literal, periodic_lqr
from coop.cooperative import model as network
from coop.cooperative import search as design_search
from coop.errors import Infeasible, InputError
from coop.examples import chapter4_academic_example, random_plant
from coop.switched import simulate


@pytest.fixture(scope="module")
def net():
    return chapter4_academic_example()


def test_augmented_matrices_eq_4_14(net):
    sp = net.plants[0]
    A, B, C, D = sp.served()
    n, m = sp.n, sp.m
    assert (
        np.allclose(A[:n, :n], sp.model.A) and np.allclose(A[:, n:], 0) and np.allclose(A[n:], 0)
    )
    assert np.allclose(B, np.vstack([sp.model.B, np.eye(m)]))
    Ah, Bh, Ch, Dh = sp.held()
    assert np.allclose(Ah, np.block([[sp.model.A, sp.model.B], [np.zeros((m, n)), np.eye(m)]]))
    assert (
        np.allclose(Bh, 0)
        and np.allclose(Dh, 0)
        and np.allclose(Ch, np.hstack([sp.model.C, sp.model.D]))
    )
    # (4.15): served closed loop with K = [L K]
    L = np.ones((1, 4))
    Acl, _ = sp.closed_loop(L, np.array([[0.5]]))
    assert np.allclose(Acl[:n, :n], sp.model.A + sp.model.B @ L) and np.allclose(Acl[n:, n:], 0.5)


def test_n1_kappa1_equals_dare_with_cross_term(net):
    """N = 1 served at every step: Theorem 4.2 = discrete LQR with cross term (scipy's DARE,
    independent of coop, is the reference)."""
    sp = net.plants[0]
    m = sp.model
    X = linalg.solve_discrete_are(m.A, m.B, m.C.T @ m.C, m.D.T @ m.D, s=m.C.T @ m.D)
    dare = float(np.trace(sp.plant.H.T @ X @ sp.plant.H))
    d = codesign.theorem_4_2(sp, (True,))
    assert d.sdp_cost == pytest.approx(dare, rel=1e-3)
    assert periodic_lqr.solve(sp, (True,)).cost == pytest.approx(dare, rel=1e-9)


@pytest.mark.parametrize("seed", range(8))
def test_lean_dare_is_scipys_solution_and_solves_the_riccati_equation(seed):
    """The periodic LQR's own DARE (scipy's algorithm without its checks) against scipy's
    ``solve_discrete_are`` (an independent implementation) and the Riccati identity
    ``X = A'XA + Q - (A'XB + S)(R + B'XB)^-1 (B'XA + S')`` on random plants with a cross term;
    expected: both within 1e-9 relative."""
    rng = np.random.default_rng(seed)
    n, m = rng.integers(2, 7), rng.integers(1, 4)
    A, B = rng.normal(size=(n, n)), rng.normal(size=(n, m))
    C, D = rng.normal(size=(n + m, n)), rng.normal(size=(n + m, m))
    Q, R, S = C.T @ C, D.T @ D, C.T @ D
    X = periodic_lqr._dare(A, B, Q, R, S)
    ref = linalg.solve_discrete_are(A, B, Q, R, s=S)
    scale = np.abs(ref).max()
    assert np.abs(X - ref).max() <= 1e-9 * scale
    gain = np.linalg.solve(R + B.T @ X @ B, B.T @ X @ A + S.T)
    residual = A.T @ X @ A + Q - (A.T @ X @ B + S) @ gain - X
    assert np.abs(residual).max() <= 1e-9 * scale


def test_academic_example_kappa_4(net, thesis):
    pub = thesis["chapter4_academic_example"]
    design = design_search.exhaustive(net, 4)
    cert = design_search.certify(net, design.sequence, design.plants)
    assert [i + 1 for i in design.sequence] == pub["optimal_sequence"]
    assert design.cost <= pub["guaranteed_cost"]  # at most the printed 1.5212e4
    # Optimality against an independent point: the printed gains' exact cost (Cor. 4.1).
    printed_gains = cooperative_analysis.corollary_4_1(
        net, [(pub["L1"], None), (pub["L2"], None)], design.sequence
    )
    assert design.cost <= printed_gains.cost * (1 + 1e-7)
    for (L, K), key in zip(design.gains, ("L1", "L2")):
        Lp = np.array(pub[key])
        # 0.1 % per entry, as the README states: the printed gains are LMI Lab's stopping point.
        assert np.allclose(L, Lp, rtol=1e-3, atol=0)
        assert np.allclose(K, 0)
    assert cert.verified, cert.checks
    assert cert.periodic_cost == pytest.approx(cert.guaranteed_cost, rel=1e-3)
    assert cert.coordinator_cost <= cert.guaranteed_cost * (1 + 1e-9)
    # never-served sequences are pruned with a reason
    reasons = {v.sequence: v.reason for v in design.values}
    assert "never served" in reasons[(0, 0, 0, 0)] and "never served" in reasons[(1, 1, 1, 1)]


def test_published_gains_cost(net, thesis):
    pub = thesis["chapter4_academic_example"]
    res = cooperative_analysis.corollary_4_1(
        net, [(pub["L1"], None), (pub["L2"], None)], (0, 1, 0, 1)
    )
    # Theorem 4.2's conclusion for the printed gains: their exact cost is below the printed bound.
    assert res.cost <= pub["guaranteed_cost"]
    # Independently of coop.cooperative.analysis: simulate the periodic closed loop from x0 = H.
    assert _simulated_cost(
        net, [np.atleast_2d(pub["L1"]), np.atleast_2d(pub["L2"])], (0, 1, 0, 1)
    ) == pytest.approx(res.cost, rel=1e-6)


def test_periodic_lqr_lower_bound_and_phase_dependent(net):
    """[1 2 2] at kappa = 3: the periodic LQR bounds Theorem 4.2 from below, and the
    phase-dependent variant (an SDP) reaches the periodic LQR (a Riccati recursion): two
    independent methods for the same optimum."""
    seq = (0, 1, 1)
    thm = sum(
        codesign.theorem_4_2(sp, net.pattern(seq, i)).sdp_cost for i, sp in enumerate(net.plants)
    )
    pd = sum(
        codesign.theorem_4_2(sp, net.pattern(seq, i), phase_dependent=True).sdp_cost
        for i, sp in enumerate(net.plants)
    )
    lqr = sum(periodic_lqr.solve(sp, net.pattern(seq, i)).cost for i, sp in enumerate(net.plants))
    assert lqr <= thm * (1 + 1e-7)
    assert thm > lqr * 1.01  # one gain per plant is strictly worse here
    assert pd == pytest.approx(lqr, rel=1e-5)


def test_never_served_and_unstabilisable():
    sp = chapter4_academic_example().plants[0]
    with pytest.raises(Infeasible, match="never served"):
        periodic_lqr.solve(sp, (False, False))
    from coop import lyapunov

    with pytest.raises(InputError, match="stabilisable"):
        lyapunov.require_stabilisable(
            "plant", np.diag([1.0, -1.0]), np.array([[0.0], [1.0]]), discrete=False
        )


def _lifted_dare_cost(sp, pattern):
    """The periodic LQR's cost from scipy's DARE of the period's lifted system (an independent
    solver of the same problem)."""
    steps = periodic_lqr.reduced_steps(sp, pattern)
    Phi, Gam, Cz, Dz = periodic_lqr._lifted(steps)
    X = linalg.solve_discrete_are(Phi, Gam, Cz.T @ Cz, Dz.T @ Dz, s=Cz.T @ Dz)
    H0 = periodic_lqr.reduced_initial(sp, pattern)
    return float(np.trace(H0.T @ X @ H0))


def test_a_stabilisable_pattern_beyond_double_precision_is_a_failure_not_infeasible():
    """The academic pendulum at h = 1 s served once in 5 steps. Independent witness that the
    pattern can stabilise it: over the period the held input gives ``x[5] = A^5 x + (A^4 + ...
    + I) B u[0]``, and placing that pair's poles at 0.1 to 0.4 (scipy) gives a stable
    monodromy. Expected: the periodic LQR, whose Riccati recursion wanders at about 2e-3
    (|P| ~ 3e5), says so as a SolverFailure "stalled", never Infeasible (before: Infeasible
    after 200,000 periods, 15 s each). Served once in 4 steps it is solved, to 1e-4 of scipy's
    lifted DARE (before: Infeasible too), and the search counts every sequence of C(4) that
    serves both plants, 2^4 - 2 = 14, as feasible (before: 6)."""
    from scipy.signal import place_poles

    from coop.errors import SolverFailure

    net = chapter4_academic_example(1.0)
    sp = net.plants[0]
    A, B = sp.model.A, sp.model.B
    lifted_B = sum(np.linalg.matrix_power(A, j) for j in range(5)) @ B
    A5 = np.linalg.matrix_power(A, 5)
    K = place_poles(A5, lifted_B, [0.1, 0.2, 0.3, 0.4]).gain_matrix
    assert max(abs(np.linalg.eigvals(A5 - lifted_B @ K))) < 0.5  # the witness
    with pytest.raises(SolverFailure, match="stalled"):
        periodic_lqr.solve(sp, (True, False, False, False, False))
    once_in_4 = (True, False, False, False)
    assert periodic_lqr.solve(sp, once_in_4).cost == pytest.approx(
        _lifted_dare_cost(sp, once_in_4), rel=1e-4
    )
    assert design_search.design(net, 4).sequences_feasible == 14


def test_the_riccati_sweep_keeps_its_digits_where_the_cost_is_large():
    """The academic pendulum at h = 2 s served every other step: |P| ~ 1e5 beside an open-loop
    growth of 1e3 a step. Expected: the periodic LQR's cost equals, to 1e-6, that of scipy's
    DARE of the period's lifted system; before, the sweep's difference form (F'PF + C'C -
    S'R^-1 S) lost its digits, the DARE's value failed the sweep check and the recursion
    never settled: Infeasible after 200,000 periods."""
    sp = chapter4_academic_example(2.0).plants[0]
    assert periodic_lqr.solve(sp, (True, False)).cost == pytest.approx(
        _lifted_dare_cost(sp, (True, False)), rel=1e-6
    )


def test_a_pattern_whose_lifted_pair_is_uncontrollable_at_a_unit_mode_is_infeasible():
    """An undamped oscillator (w = 1 rad/s) sampled at h = pi/2 and served once in 2 steps:
    over the period ``A^2 = -I`` and one input direction, so a mode with |lambda| = 1 cannot be
    moved (an identity of the PBH test). Expected: Infeasible, named as the PBH test's."""
    osc = dict(A=[[0, 1], [-1, 0]], B=[[0], [1]], C=[[1, 0], [0, 1], [0, 0]], D=[[0], [0], [1]])
    net = network.network(
        [network.plant(name=n, H=[[1], [0]], **osc) for n in ("a", "b")], np.pi / 2
    )
    A2 = np.linalg.matrix_power(net.plants[0].model.A, 2)
    assert np.allclose(A2, -np.eye(2))
    with pytest.raises(Infeasible, match="PBH"):
        periodic_lqr.solve(net.plants[0], (True, False), max_periods=2000)


def _integrator_and(other: dict):
    """The double integrator of coop.examples beside ``other`` (a plant's matrices), at h = 0.2."""
    cart = network.plant([[0, 1], [0, 0]], [[0], [1]], [[1, 0], [0, 0]], [[0], [1]], [[1], [0]])
    return network.network([cart, network.plant(name="b", **other)], 0.2)


def test_a_plant_whose_cost_never_sees_its_response_is_designed_at_cost_0():
    """Plant b is stable and its output z = [x2; u] never sees the response to H = e1 (x2 stays
    0 and u = 0 is optimal), so its optimal cost is 0 and the network's optimum is plant a's
    alone (an identity: the cost is a sum over plants). Expected: the design is verified, b's
    share of the exact cost is below 1e-8 of the total, and the SDP value equals plant a's own
    Theorem 4.2 value for the pattern the sequence gives it (1e-8 relative: the same SDP).
    Before the fix the SDP was scaled by b's periodic-LQR cost, -3e-34, and Clarabel reported
    'infeasible' for a feasible problem."""
    net = _integrator_and(
        dict(A=[[-1, 0], [0, -2]], B=[[0], [1]], C=[[0, 1], [0, 0]], D=[[0], [1]], H=[[1], [0]])
    )
    d = design_search.design(net, 3)
    assert d.certificate.verified
    costs = cooperative_analysis.corollary_4_1(net, d.gains, d.sequence).costs
    assert abs(costs[1]) < 1e-8 * d.guaranteed_cost
    alone = codesign.theorem_4_2(net.plants[0], net.pattern(d.sequence, 0)).sdp_cost
    assert abs(d.sdp_cost / alone - 1) < 1e-8  # the same SDP for a, plus b's share


def test_a_cost_blind_to_an_integrator_or_a_zero_H_is_refused_naming_why():
    """z = u on a double integrator: the cost's infimum, 0, is approached by ever slower control
    and attained by no stabilising gain (the Riccati recursion converges to P = 0, L = 0).
    Expected: the periodic LQR refuses it, and both engines say why (before: 'no sequence is
    feasible' with no cause, after the LQR had returned an unstable L = 0 as optimal). H = 0
    is refused when the network is built, naming the field."""
    blind = _integrator_and(
        dict(A=[[0, 1], [0, 0]], B=[[0], [1]], C=[[0, 0]], D=[[1]], H=[[1], [0]])
    )
    with pytest.raises(Infeasible, match="do not stabilise"):
        periodic_lqr.solve(blind.plants[1], (True, False))
    for engine in ("fast", "exhaustive"):
        with pytest.raises(Infeasible, match="stability boundary"):
            design_search.design(blind, 2, engine=engine)
    with pytest.raises(InputError, match=r"plants\[1\] \(b\)\.H: .*not zero"):
        _integrator_and(dict(A=[[-1.0]], B=[[1.0]], C=[[1.0], [0.0]], D=[[0.0], [1.0]], H=[[0.0]]))


@pytest.mark.parametrize(
    "seed, pattern",
    [(1, (True,)), (1, (True, False)), (2, (True, False, False)), (2, (False, True, True))],
)
def test_reduced_form_equals_literal_oracle(seed, pattern):
    """The eliminated, preconditioned SDP equals eqs. (4.29)-(4.31) as printed."""
    rng = np.random.default_rng(seed)
    sp = network.network([random_plant(rng)], 0.1).plants[0]
    reduced = codesign.theorem_4_2(sp, pattern).sdp_cost
    printed, _ = literal.theorem_4_2(sp, pattern)
    assert reduced == pytest.approx(printed, rel=1e-4)


def test_random_plants_bound_and_decomposition():
    """On small random plants: the guaranteed cost is never below the simulated periodic cost,
    and the joint SDP of the thesis (all plants' literal LMIs in one problem, as the appendix
    solves it) equals the sum of the per-plant, eliminated designs (block separability)."""
    rng = np.random.default_rng(5)
    for trial in range(3):
        plants = [random_plant(rng) for _ in range(2)]
        net = network.network(plants, 0.1)
        design = design_search.exhaustive(net, 3)
        cert = design_search.certify(net, design.sequence, design.plants)
        assert design.cost >= cert.periodic_cost * (1 - 1e-6)
        assert cert.verified, cert.checks
        joint = literal.theorem_4_2_joint(net.plants, design.sequence)
        assert joint == pytest.approx(design.cost, rel=1e-4)


def test_coordinator_is_state_dependent_rule_on_stacked_system(net):
    design = design_search.exhaustive(net, 2)
    analysis = cooperative_analysis.corollary_4_1(net, design.gains, design.sequence)
    system = cooperative_analysis.closed_loop_system(net, design.gains)
    rule = cooperative_analysis.coordinator(system, analysis)
    traj = simulate.switched(system, rule, system.x0()[:, 0], 200)
    assert set(np.unique(traj.sigma)) <= {0, 1}
    assert traj.cost <= analysis.cost * (1 + 1e-9)


def test_corollary_4_1_unstable_gains(net):
    with pytest.raises(Infeasible, match="not stable"):
        cooperative_analysis.corollary_4_1(net, [(np.zeros((1, 4)), None)] * 2, (0, 1))
    with pytest.raises(InputError, match=r"plants\[0\].L: expected 4 columns"):
        cooperative_analysis.corollary_4_1(net, [(np.zeros((1, 3)), None)] * 2, (0, 1))


def test_shipped_academic_spec_is_the_library_example():
    """data/specs/chapter4_academic.yaml describes the same plants as coop.examples."""
    from pathlib import Path

    from coop import spec

    path = Path(__file__).resolve().parents[2] / "data" / "specs" / "chapter4_academic.yaml"
    shipped = spec.network_spec(spec.load(path))
    lib = chapter4_academic_example()
    assert shipped.h == lib.h
    for a, b in zip(shipped.plants, lib.plants):
        for key in ("A", "B", "C", "D", "H"):
            assert np.allclose(getattr(a.plant, key), getattr(b.plant, key)), (a.name, key)


def _simulated_cost(net, Ls, sequence, periods=400):
    """Sum of z'z of the networked loop (4.13)-(4.16) from x0 = H, held input zero, simulated
    step by step with each plant's sampled model: at a served step u = L x, else u is held."""
    total = 0.0
    for i, sp in enumerate(net.plants):
        m = sp.model
        x = np.array(sp.plant.H, dtype=float).reshape(-1)
        u = np.zeros(m.B.shape[1])
        for k in range(periods * len(sequence)):
            if sequence[k % len(sequence)] == i:
                u = (Ls[i] @ x).reshape(-1)
            z = m.C @ x + m.D @ u
            total += float(z @ z)
            x = m.A @ x + m.B @ u
    return total


def test_the_literal_oracle_refuses_a_point_outside_its_lmis():
    """On the academic example the literal LMIs' solver point claims less than its own gain's
    exact cost (found in issue 24's session: Tr(W) = 3,402 for plant 1 against an exact 5,463).
    Theorem 4.2 demands exact <= value, so the oracle reports a solver failure instead of a
    value (an identity the theorem demands, checked solver-free by Corollary 4.1)."""
    from coop.errors import SolverFailure

    net = chapter4_academic_example()
    with pytest.raises(SolverFailure, match="exact cost .* exceeds the claimed value"):
        literal.theorem_4_2(net.plants[0], net.pattern((0, 1, 0, 1), 0))


@pytest.mark.parametrize(
    "pattern",
    [
        (True,) + (False,) * 11,  # one long held run
        (False, False, True, False, False, False, True, False),  # phase 0 kept, held
        (True, False, True, False, False, True),
    ],
)
@pytest.mark.parametrize("cost", ["impulse", "average"])
def test_composed_held_runs_equal_the_uncomposed_sdp(monkeypatch, pattern, cost):
    """Proposition "Runs of held steps compose into one LMI" (book/theory.md). Expected, before
    it was run: the composed SDP has the value of the one with every phase's LMI (to the
    solver's accuracy, 1e-5 relative, the uncomposed form's error on long held runs), its
    rebuilt margins are non-negative to 1e-7, and its value bounds its own gain's exact cost
    (Corollary 4.1, a separate Lyapunov solve) from above. The last failed at first for the
    average cost, which was then not composed: the uncomposed SDP stopped 3.5e-5 below its
    gain's exact cost on the long held run (cost 3.2e10), so the average's phases are now read
    through the runs too (``codesign._reads``)."""
    from coop.examples import pendulum_network

    sp = pendulum_network(2).plants[1]
    composed = codesign.theorem_4_2(sp, pattern, cost=cost)
    runs = codesign._runs
    monkeypatch.setattr(codesign, "_runs", lambda steps, kept: runs(steps, set(range(len(steps)))))
    whole = codesign.theorem_4_2(sp, pattern, cost=cost)
    assert len(whole.margins) == len(pattern) + 1  # one LMI a phase, and (4.31)
    assert len(composed.margins) < len(whole.margins)
    assert composed.sdp_cost == pytest.approx(whole.sdp_cost, rel=1e-5)
    assert min(composed.margins.values()) >= -1e-7
    exact = cooperative_analysis.plant_cost(sp, (composed.gain, None), pattern, cost)
    assert exact <= composed.sdp_cost * (1 + 1e-7)


def test_a_solution_whose_G_is_singular_is_a_solver_failure_not_a_traceback():
    """The gain is read as L = Y G^-1 (Theorem 4.2); a solver that returns a singular G (Clarabel
    did for two double integrators at h = 1e4 s, kappa = 2) gives no design. Here the solved
    values are stubbed to zero, so G = 0. Expected: SolverFailure with status 'singular G'
    naming the plant and pattern (before: numpy's LinAlgError escaped `coop design`)."""
    from coop.cooperative import codesign
    from coop.errors import SolverFailure
    from coop.examples import two_integrators

    sp = two_integrators().plants[0]
    built = codesign._build(sp, (True, False), False, None, codesign._Direct, "impulse", False)
    with pytest.raises(SolverFailure, match=r"pattern Sh: solver returned status 'singular G'"):
        built.design(lambda e: e.value(np.zeros(built.backend.nv)))


@pytest.mark.parametrize("scale", [1e6, 1e8, 1e12])
def test_a_design_in_mixed_units_is_the_design_in_consistent_ones(scale):
    """Identity: the H2 cost is invariant under a change of the states' units (x = T x~ with
    C T, T^-1 H), and the gain maps as L = L~ T^-1. Chapter 4's pendulum 1 with its cart
    position in units of 1/scale m, beside pendulum 2 in SI units. Expected: at kappa = 2 and 3
    the same sequence and guaranteed cost as in SI units (1e-6 relative), L T equal to the SI
    gain (1e-4 relative), the certificate verified. Before: at 1e6 one pattern's SDP value was
    1.6 % too high; at 1e8 and 1e12 the SDPs failed in the solver."""
    import coop

    ref_net = chapter4_academic_example()
    first, second = (sp.plant for sp in ref_net.plants)
    T = np.diag([scale, 1.0, 1.0, 1.0])
    Ti = np.linalg.inv(T)
    scaled = coop.plant(T @ first.A @ Ti, T @ first.B, first.C @ Ti, first.D, T @ first.H)
    net = coop.network([scaled, second], ref_net.h)
    for kappa in (2, 3):
        ref = coop.design(ref_net, kappa)
        d = coop.design(net, kappa)
        assert d.sequence == ref.sequence and d.certificate.verified
        assert abs(d.guaranteed_cost / ref.guaranteed_cost - 1) < 1e-6
        L = np.asarray(d.gains[0][0]) @ np.diag([scale, 1.0, 1.0, 1.0])
        assert np.allclose(L, ref.gains[0][0], rtol=1e-4, atol=1e-9), (L, ref.gains[0][0])
