"""Chapter 7's inputs: the shipped robust spec, and the published periodic-scheduling study."""

import pytest
import yaml

from coop.cooperative import prediction
from coop.reproduce import chapter7
from coop.reproduce.published import data_dir


def test_shipped_robust_spec_is_what_the_script_writes():
    shipped = yaml.safe_load(
        (data_dir() / "specs" / "chapter7_robust_experiment.yaml").read_text()
    )
    assert shipped == chapter7.robust_experiment_spec()
    assert len(shipped["plants"][0]["vertices"]) == len(chapter7.ROBUST_SETS) == 3


def test_demirel_printed_losses_are_recomputed_from_their_equations():
    """Independent recomputation of a published table (Demirel et al., data/demirel2020.json):
    the plants are redrawn from the seed and each printed sequence evaluated. Expected to match
    to the printed 4 decimals everywhere except period 7: the printed sequence costs 380.4944,
    and the study prints 380.4990 (written down before the run; the book says so)."""
    rows = chapter7.demirel_table(max_search_period=0)
    for r in rows:
        if r.period == 7:
            assert r.recomputed_loss == pytest.approx(380.4944, abs=5e-5)
            assert abs(r.recomputed_loss - r.printed_loss.value) > 4e-3
        else:
            assert abs(r.recomputed_loss - r.printed_loss.value) <= r.printed_loss.half_unit


def test_the_formulations_meet_when_every_plant_is_updated_every_step():
    theirs, ours = chapter7.meeting_point()
    assert ours == pytest.approx(theirs, rel=1e-9)


def test_exhaustive_search_finds_the_printed_optimum_up_to_rotation():
    plants = chapter7.demirel_plants()
    seq, cost = prediction.best_schedule(plants, 4)
    # printed: period 4, [2 1 3 1], 385.9708
    assert cost == pytest.approx(385.9708, abs=5e-5)
    assert sorted(seq) == sorted(i - 1 for i in (2, 1, 3, 1))
