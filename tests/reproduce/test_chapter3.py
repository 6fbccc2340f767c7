"""Chapter 3's artefacts as result objects (the CLI's JSON is their to_dict();
tests/cli/test_cli.py
checks its values against the thesis).

Expected values: identities the tables demand. Table 3.4's identified column is Tables 3.2 and
3.3's values, and its variation is 100 (identified - Quanser) / Quanser with Quanser's sheet
values (coop.plants.ip02's "quanser" set); eq. (3.30)'s printed matrices are the
transcription's."""

import numpy as np
import pytest

from coop.plants import ip02
from coop.reproduce import chapter3


@pytest.fixture(scope="module")
def tables():
    return chapter3.table_3_2(), chapter3.table_3_3()


def test_table_3_4_is_built_from_tables_3_2_and_3_3(tables):
    car, pend = tables
    rows = chapter3.table_3_4(car, pend)
    assert set(rows) == {"Aeq", "Beq", "Meq", "Bp", "Jp"}
    quanser = ip02.parameter_set("quanser")
    for key, row in rows.items():
        assert row.identified == getattr(car if key in ("Aeq", "Beq", "Meq") else pend, key)
        assert row.quanser == getattr(quanser, key)
        assert row.variation_percent == pytest.approx(
            100 * (row.identified / row.quanser - 1), rel=1e-12
        )
        assert row.to_dict()["identified"] == row.identified


def test_objects_render_the_json_objects(tables, thesis):
    car, pend = tables
    assert car.to_dict()["Aeq"] == car.Aeq and len(car.to_dict()["runs"]) == len(car.runs) == 8
    assert pend.to_dict()["omega_n"] == pend.omega_n
    e = chapter3.eq_3_30()
    assert isinstance(e.A, np.ndarray) and e.to_dict()["A"] == e.A.tolist()
    assert e.to_dict()["published"]["A"] == thesis["chapter3_ip02"]["eq_3_30_A"]
    s = chapter3.eq_3_33()
    assert s.to_dict()["published"]["H"] == thesis["chapter3_suspension"]["eq_3_33_H"]
