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
    assert "no sequence of C(kappa) is feasible" in swept.infeasible[0][1]
    assert alone.infeasible == ()


def test_a_sweep_in_which_every_period_is_infeasible_still_says_so():
    """Expected: with kappa = 1 alone there is no row to show, so the Infeasible error of
    Corollary 2.1 is raised as it was (the CLI's one line, exit 1)."""
    with pytest.raises(Infeasible, match="kappa=1: infeasible"):
        study.run(chapter2_example(), [1])
