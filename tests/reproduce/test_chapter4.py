"""Table 4.1's rows as result objects: 0-based inside, the CLI's 1-based JSON row outside.

Expected values: the thesis's printed Table 4.1 (data/thesis-values.json: kappa = 2 prints the
sequence [1 2], kappa = 3 prints [1 2 2]) and the JSON keys that `reproduce table-4.1 --json`
has always had (users' scripts read them)."""

from pathlib import Path

from coop import spec
from coop.reproduce import chapter4

ROOT = Path(__file__).resolve().parents[2]
ROW_KEYS = {
    "kappa",
    "guaranteed_cost",
    "sequence",
    "sequences_solved",
    "sequences_feasible",
    "sdps_solved",
    "certified",
    "periodic_lqr_cost",
    "published",
}


def test_table_4_1_rows_are_zero_based_and_render_the_json_row():
    net = spec.network_spec(spec.load(ROOT / "data" / "specs" / "chapter4_experiment.yaml"))
    rows = chapter4.table_4_1(net, kappas=(2, 3))
    assert [r.kappa for r in rows] == [2, 3]
    assert rows[0].published_sequence == (0, 1) and rows[1].published_sequence == (0, 1, 1)
    for r in rows:
        assert r.certified and set(r.sequence) <= {0, 1}
        d = r.to_dict()
        assert set(d) == ROW_KEYS
        assert d["sequence"] == [i + 1 for i in r.sequence]
        assert d["published"]["sequence"] == [i + 1 for i in r.published_sequence]
        assert d["guaranteed_cost"] == r.result.cost
    # the recomputed optima are the printed ones (the weights were fitted to costs, not sequences)
    assert [r.sequence for r in rows] == [r.published_sequence for r in rows]
