"""The chapter-2 study over a range of periods, some of which no sequence makes feasible."""

import numpy as np
import pytest

from coop.errors import Infeasible
from coop.examples import chapter2_example
from coop.reproduce import published
from coop.switched import study


def test_a_period_no_sequence_makes_feasible_is_a_row_of_its_own_not_the_end_of_the_sweep():
    """Expected before the run: chapter 2's example at kappa = 1 and 2. At kappa = 1 the
    sequences are the two subsystems held alone, and both are unstable (spectral radii 1.127 and
    1.041 > 1), so Corollary 2.1 (whose LMI with one subsystem demands A' P A - P < 0, a Schur
    stable A) is infeasible there: an identity that the equation demands. The sweep used to
    stop at kappa = 1; now kappa = 1 is reported infeasible with the reason and kappa = 2 is
    the row it is alone (Table 2.1 prints 129.9 for kappa = 2: an independent
    recomputation's row, to the printed digits)."""
    system = chapter2_example()
    assert min(max(abs(np.linalg.eigvals(A))) for A in system.A) > 1
    swept = study.run(system, [1, 2])
    alone = study.run(system, [2])
    assert [r.kappa for r in swept.rows] == [2]
    assert swept.rows[0].to_dict() == alone.rows[0].to_dict()
    printed = published.printed("chapter2_example", "table_2_1", "guaranteed_cost_cor_2_1")[0]
    assert abs(swept.rows[0].guaranteed_cost - printed.value) <= printed.half_unit
    assert [k for k, _ in swept.infeasible] == [1]
    assert "no sequence is feasible in C(kappa)" in swept.infeasible[0][1]
    assert alone.infeasible == ()


def test_a_sweep_in_which_every_period_is_infeasible_still_says_so():
    """Expected: with kappa = 1 alone there is no row to show, so the Infeasible error of
    Corollary 2.1 is raised as it was (the CLI's one line, exit 1)."""
    with pytest.raises(Infeasible, match="kappa=1: infeasible"):
        study.run(chapter2_example(), [1])


def _failing_on(monkeypatch, bad):
    """Corollary 2.1 with the solver failing on the sequences ``bad`` (0-based)."""
    from coop.errors import SolverFailure
    from coop.switched import best_sequence

    real = best_sequence.corollary_2_1

    def corollary_2_1(system, seq, *args, **kwargs):
        if tuple(seq) in bad:
            raise SolverFailure("Corollary 2.1", "AlmostSolved", "stub")
        return real(system, seq, *args, **kwargs)

    monkeypatch.setattr(best_sequence, "corollary_2_1", corollary_2_1)


def test_a_sequence_the_solver_fails_on_is_an_outcome_and_the_best_is_not_certified(
    monkeypatch, capsys
):
    """Table 2.1 at kappa = 2 with the solver failing on its optimum (2 1) (129.9). Expected:
    the search goes on, keeps the best it decided, (1 2) at 179.0 (the other feasible sequence
    of C(2); printed in pick_best's example), lists (2 1) as unresolved, and the report warns
    that the best is not certified (before: the failure ended the study)."""
    from coop.cli import report

    _failing_on(monkeypatch, {(1, 0)})
    s = study.run(chapter2_example(), [2])
    row = s.rows[0]
    assert row.sequence == (0, 1) and round(row.guaranteed_cost, 1) == 179.0
    assert row.search.unresolved == ((1, 0),)
    assert row.to_dict()["unresolved_sequences"] == [[2, 1]]
    report.switched({"results": [row.to_dict()], "partial": False})
    assert "not certified optimal" in capsys.readouterr().out


def test_a_period_the_solver_decides_nothing_in_is_a_row_and_the_sweep_goes_on(monkeypatch):
    """Every feasible sequence of C(2), (1 2) and (2 1), failing in the solver, beside kappa =
    3. Expected: kappa = 2 in ``Study.unsolved`` with a SolverFailure 'undecided' reason (not
    called infeasible: (1 1) and (2 2) are, but the other two were never decided), kappa = 3 a
    row as when run alone; kappa = 2 alone raises that SolverFailure."""
    from coop.errors import SolverFailure

    _failing_on(monkeypatch, {(0, 1), (1, 0)})
    s = study.run(chapter2_example(), [2, 3])
    assert [r.kappa for r in s.rows] == [3] and s.infeasible == ()
    assert [k for k, _ in s.unsolved] == [2] and "undecided" in s.unsolved[0][1]
    assert s.rows[0].to_dict() == study.run(chapter2_example(), [3]).rows[0].to_dict()
    with pytest.raises(SolverFailure, match="kappa=2.*undecided"):
        study.run(chapter2_example(), [2])
