import numpy as np
import pytest

from coop.errors import Infeasible, InputError, SolverFailure
from coop.examples import chapter2_example
from coop.switched import metzler


def test_grid_is_metzler_and_counts():
    grid = list(metzler.metzler_grid(2, 0.1))
    assert len(grid) == 121
    assert np.allclose(grid[0], [[0, 1], [1, 0]])  # appendix order: p, q from 0
    for Pi in grid:
        assert (Pi >= 0).all() and np.allclose(Pi.sum(axis=0), 1)
    assert len(list(metzler.metzler_grid(3, 0.5))) == 6**3


def test_bad_step():
    with pytest.raises(InputError, match="metzler_step"):
        list(metzler.metzler_grid(2, 0.3))
    with pytest.raises(InputError, match="metzler_step"):
        list(metzler.metzler_grid(2, 0))


def test_bad_pi_and_necessary_condition():
    system = chapter2_example()
    with pytest.raises(InputError, match="^Pi: expected a Metzler matrix"):
        metzler.theorem_2_2(system, [[0.5, 0.5], [0.6, 0.5]])
    with pytest.raises(Infeasible, match=r"\(2.32\)"):
        metzler.theorem_2_2(system, [[1.0, 0.0], [0.0, 1.0]])  # A_i unstable, pi_ii = 1


def test_certificate_rebuilt():
    system = chapter2_example()
    d = metzler.theorem_2_2(system, [[0.0, 1.0], [1.0, 0.0]])
    assert d.certificate.verified and len(d.certificate.margins) == 4


@pytest.mark.parametrize("scale", [1e4, 1e8])
def test_theorem_2_2_does_not_depend_on_the_units_of_the_state(scale):
    """Identity: chapter 2's system with its first state in other units (x = T x~, T =
    diag(scale, 1, 1)) has the same Theorem 2.2 bound for the same Metzler matrix. Expected:
    at Table 2.1's Pi = [[0, 1], [1, 0]], the cost of the SI system within 1e-6 relative and
    a verified certificate. Before: 'optimal_inaccurate' at 1e8 (and, on the whole grid,
    'infeasible' before the SDP was posed in balanced units)."""
    from coop.switched.system import switched_system

    ref = chapter2_example()
    T = np.diag([scale, 1.0, 1.0])
    Ti = np.linalg.inv(T)
    other = switched_system(
        [T @ A @ Ti for A in ref.A], [C @ Ti for C in ref.C], T @ ref.x0(0), per_subsystem_H=False
    )
    Pi = np.array([[0.0, 1.0], [1.0, 0.0]])
    a, b = metzler.theorem_2_2(ref, Pi), metzler.theorem_2_2(other, Pi)
    assert abs(b.cost / a.cost - 1) < 1e-6 and b.certificate.verified, (a.cost, b.cost)


def _failing_where(condition):
    """``_Problems.solve`` with the solver failing on the grid points where ``condition(Pi)``."""
    solve = metzler._Problems.solve

    def stub(self, Pi, solver):
        if condition(Pi):
            raise SolverFailure("Theorem 2.2", "stalled", "stubbed")
        return solve(self, Pi, solver)

    return stub


def test_a_grid_the_solver_failed_on_everywhere_is_undecided_not_infeasible(monkeypatch):
    """Expected: SolverFailure 'undecided' naming how many points failed, never Infeasible (a
    solver failure proves nothing). Identity: the grid's LMIs are feasible at Table 2.1's Pi,
    so 'infeasible' would be false. (The old code said Infeasible.)"""
    monkeypatch.setattr(metzler._Problems, "solve", _failing_where(lambda Pi: True))
    with pytest.raises(SolverFailure, match="failed on 4 of its points") as caught:
        metzler.theorem_2_2_grid(chapter2_example(), 0.5)
    assert caught.value.status == "undecided"


def test_a_best_beside_points_the_solver_failed_on_is_not_called_the_grids_best(
    monkeypatch, capsys
):
    """Expected: the solver failing where pi_11 > 0 leaves the best of the rest (Table 2.1's
    Pi = [[0, 1], [1, 0]], cost 129.9 as printed), with those points counted as unsolved and the
    CLI's text saying the Pi is not certified the grid's best. (The old code counted them with
    the infeasible ones and said nothing.)"""
    from coop.cli import report
    from coop.switched import study

    monkeypatch.setattr(metzler._Problems, "solve", _failing_where(lambda Pi: Pi[0, 0] > 0))
    s = metzler.theorem_2_2_grid(chapter2_example(), 0.5)
    assert s.best.Pi.tolist() == [[0.0, 1.0], [1.0, 0.0]] and round(s.best.cost, 1) == 129.9
    stubbed = [Pi for Pi, _, why in s.costs if Pi[0, 0] > 0 and "(2.32)" not in why]
    assert s.n_unsolved == len(stubbed) > 0
    out = {"results": [], "metzler": study.MetzlerRow(s, 129.9).to_dict()}
    assert out["metzler"]["grid_unsolved"] == s.n_unsolved
    report.switched(out, 0.5)
    assert f"solver failed on {s.n_unsolved} of the 9 grid points" in capsys.readouterr().out


def test_the_text_output_says_when_a_certificate_is_not_verified(capsys):
    """Expected: a Corollary 2.1 row or a Theorem 2.2 best whose rebuilt LMIs fail their margins
    is printed with a WARNING that its cost is not guaranteed (the JSON's certificate.verified
    is false); verified ones print none. (The old text printed the cost alone.)"""
    from coop.cli import report
    from coop.switched import study

    system = chapter2_example()
    row = study.kappa_row(system, 2, 20).to_dict()
    met = study.MetzlerRow(metzler.theorem_2_2_grid(system, 0.5), 129.9).to_dict()
    report.switched({"results": [row], "metzler": met}, 0.5)
    assert "NOT verified" not in capsys.readouterr().out
    row["certificate"]["verified"] = met["certificate"]["verified"] = False
    report.switched({"results": [row], "metzler": met}, 0.5)
    text = capsys.readouterr().out
    assert "kappa = 2: the certificate is NOT verified" in text
    assert "its certificate is NOT verified" in text


def test_grid_points_of_equal_bound_tie_by_the_one_tie_rule():
    """Two identical subsystems (a = 0.5, c = 1, H = 1): P_i = P* = 4/3 is feasible for every
    Metzler Pi, and no Pi can bound the min-type rule below its cost, which is 4/3 whatever is
    switched (closed form sum 0.25^k). So every grid point and objective index ties at 4/3.
    Expected: the cost 4/3 (1e-6), and the tie rule of every search (coop.sequences.best_of):
    the first grid point, [[0, 1], [1, 0]], and the first objective index."""
    from coop.switched.system import switched_system

    system = switched_system([[[0.5]], [[0.5]]], [[[1.0]], [[1.0]]], [[1.0]])
    grid = metzler.theorem_2_2_grid(system, 0.5)
    assert grid.n_feasible == 9
    assert all(abs(c / (4 / 3) - 1) < 1e-6 for _, c, _ in grid.costs)
    assert grid.best.Pi.tolist() == [[0.0, 1.0], [1.0, 0.0]]
    assert grid.best.objective_index == 0 and abs(grid.best.cost / (4 / 3) - 1) < 1e-6


def test_a_later_grid_point_within_the_tie_tolerance_does_not_displace_the_first(monkeypatch):
    """Expected, by the one tie rule (coop.sequences.within_tie: within 1e-6 relative): a later
    grid point whose bound is lower by 1e-8 relative ties the first, which is kept; one lower by
    1e-4 wins. (The grid's own rule was 1e-9, so the first case went to the later point.)"""
    order = [Pi.tolist() for Pi in metzler.metzler_grid(2, 0.5)]

    def solving_with(costs):
        def stub(self, Pi, solver):
            cost = costs.get(order.index(Pi.tolist()), 2.0)
            return metzler.MetzlerDesign(Pi.copy(), cost, 0, (np.eye(3),) * 2, None)

        return stub

    system = chapter2_example()  # 4 of its 9 points pass (2.32): indices 0, 1, 3, 4
    monkeypatch.setattr(metzler._Problems, "solve", solving_with({0: 1.0, 4: 1.0 - 1e-8}))
    assert order.index(metzler.theorem_2_2_grid(system, 0.5).best.Pi.tolist()) == 0
    monkeypatch.setattr(metzler._Problems, "solve", solving_with({0: 1.0, 4: 1.0 - 1e-4}))
    assert order.index(metzler.theorem_2_2_grid(system, 0.5).best.Pi.tolist()) == 4


@pytest.mark.parametrize("seed", range(5))
def test_the_grids_best_is_the_tie_rules_choice_over_every_point(monkeypatch, seed):
    """The grid keeps only the designs the tie rule could still choose (memory). Expected: its
    best is exactly coop.sequences.best_of over every solved point's cost (the rule's
    definition), for bounds that are ties and near-ties of each other (1 + 1e-6 * U(-2, 2))."""
    from coop.sequences import best_of

    rng = np.random.default_rng(seed)

    def stub(self, Pi, solver):
        cost = 1.0 + 1e-6 * rng.uniform(-2, 2)
        return metzler.MetzlerDesign(Pi.copy(), cost, 0, (np.eye(3),) * 2, None)

    monkeypatch.setattr(metzler._Problems, "solve", stub)
    grid = metzler.theorem_2_2_grid(chapter2_example(), 0.05)
    solved = [(i, c) for i, (_, c, _) in enumerate(grid.costs) if c is not None]
    assert len(solved) > 100
    chosen = best_of(solved, lambda s: s[1], lambda s: s[0])[0]
    assert grid.best.Pi.tolist() == grid.costs[chosen][0].tolist()
