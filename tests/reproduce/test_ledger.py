"""The ledger's rules: kinds, printed-precision tolerances, literal expectations, binding."""

import math

import pytest

from coop.reproduce.ledger import EVIDENCE, KINDS, Ledger, headline, load_all
from coop.reproduce.published import Printed, printed


def test_printed_half_unit():
    # Expected values worked by hand from the printed digits.
    assert Printed("127.691").half_unit == pytest.approx(5e-4)
    assert Printed("129.9").half_unit == pytest.approx(5e-2)
    assert Printed("1.5212e4").half_unit == pytest.approx(0.5)
    assert Printed("-0.0034").half_unit == pytest.approx(5e-5)
    assert Printed("53").half_unit == pytest.approx(0.5)
    assert Printed("4.1164").relative_half_unit == pytest.approx(0.5e-4 / 4.1164)


def test_printed_values_keep_their_digits():
    # As printed in the thesis (Table 2.1, Table 3.2, section 4.1.3).
    assert printed("chapter2_example", "table_2_1", "guaranteed_cost_cor_2_1")[0].text == "129.9"
    assert printed("chapter3_ip02", "table_3_2_identified_car", "Meq_kg").text == "1.1570"
    assert printed("chapter4_academic_example", "guaranteed_cost").half_unit == pytest.approx(0.5)


def test_default_tolerance_is_half_a_printed_unit():
    led = Ledger("x", "x.html")
    e = led.check("T", "a", Printed("127.691"), 127.6914, kind="published")
    assert e.status == "matches" and e.tolerance == pytest.approx(5e-4 / 127.691)
    with pytest.raises(AssertionError, match="relative difference"):
        led.check("T", "b", Printed("127.691"), 127.687, kind="published")


def test_published_needs_printed_value_and_looser_tolerance_needs_reason():
    led = Ledger("x", "x.html")
    with pytest.raises(ValueError, match="printed value"):
        led.check("T", "a", 1.0, 1.0, kind="published")
    with pytest.raises(ValueError, match="reason"):
        led.check("T", "a", Printed("1.00"), 1.0, kind="published", tolerance=0.1)
    with pytest.raises(ValueError, match="tolerance: required"):
        led.check("T", "a", 1.0, 1.0, kind="identity")
    with pytest.raises(ValueError, match="kind"):
        led.check("T", "a", 1.0, 1.0, kind="reproduced", tolerance=0.1, reason="r")
    e = led.check(
        "T", "a", Printed("1.00"), 1.04, kind="published", tolerance=0.05, reason="stated"
    )
    assert e.status == "matches" and e.reason == "stated"


def test_differs_needs_note_and_is_not_asserted():
    led = Ledger("x", "x.html")
    with pytest.raises(AssertionError, match="needs a note"):
        led.check("T", "c", Printed("100"), 120.0, kind="published", expect="differs")
    e = led.check(
        "T", "d", Printed("100"), 120.0, kind="published", expect="differs", note="explained"
    )
    assert e.status == "differs" and e.as_expected


def test_at_most_relation():
    led = Ledger("x", "x.html")
    assert (
        led.check(
            "T", "a", Printed("1.5212e4"), 15198.6, kind="published", relation="at most"
        ).status
        == "matches"
    )
    with pytest.raises(AssertionError):
        led.check("T", "b", Printed("1.5212e4"), 15213.0, kind="published", relation="at most")


def test_fitted_entries_name_a_registered_fit():
    led = Ledger("x", "x.html")
    with pytest.raises(ValueError, match="fit"):
        led.check("T", "a", Printed("4.1164"), 4.1165, kind="fitted", expect="differs", note="n")
    led.fit("scales", parameters=2, distinct_numbers=4, what="two scales")
    e = led.check(
        "T",
        "a",
        Printed("4.1164"),
        4.1170,
        kind="fitted",
        fit="scales",
        expect="differs",
        note="residual",
    )
    assert e.kind == "fitted" and e.status == "close"


def test_non_binding_ledger_records_without_asserting(tmp_path):
    led = Ledger("x", "x.html", binding=False)
    e = led.check("T", "a", Printed("100"), 150.0, kind="published")
    assert e.status == "differs" and not e.as_expected and not e.binding
    led2 = Ledger("y", "y.html")
    e2 = led2.check(
        "T", "a", 1.0, 2.0, kind="round-trip", tolerance=0.01, reason="noise", binding=False
    )
    assert not e2.binding
    with pytest.raises(AssertionError, match="non-finite"):
        led2.check("T", "e", 1.0, math.nan, kind="identity", tolerance=1e-3, reason="r")
    led.save(tmp_path)
    (saved,) = load_all(tmp_path)
    assert saved["binding"] is False
    assert [x["status"] for x in saved["entries"]] == ["differs"]
    assert saved["entries"][0]["as_expected"] is False


def test_at_least_relation_and_the_real_data_kind():
    led = Ledger("ch", "page.ipynb")
    e = led.check(
        "Real IP02",
        "theta fit [%]",
        95.0,
        96.2,
        kind="real data",
        tolerance=0.0,
        reason="a target",
        relation="at least",
    )
    assert e.status == "matches" and e.kind == "real data"
    with pytest.raises(AssertionError):
        led.check(
            "Real IP02",
            "x fit [%]",
            90.0,
            89.0,
            kind="real data",
            tolerance=0.0,
            reason="a target",
            relation="at least",
        )
    assert "real data" in KINDS and "real data" not in EVIDENCE


def test_an_expected_difference_that_vanishes_stops_the_notebook():
    # Expected (issue 23): a binding "differs" row that matches is an "unexpected match".
    led = Ledger("x", "x.html")
    with pytest.raises(AssertionError, match="unexpected match"):
        led.check("T", "a", Printed("100"), 100.0, kind="published", expect="differs", note="n")
    # Not binding: recorded, flagged as not as expected.
    loose = Ledger("x", "x.html", binding=False)
    e = loose.check("T", "a", Printed("100"), 100.0, kind="published", expect="differs", note="n")
    assert e.status == "matches" and not e.as_expected


def test_undetermined_rows_are_shown_not_asserted_and_not_counted():
    led = Ledger("x", "x.html")
    with pytest.raises(AssertionError, match="needs a note"):
        led.check("T", "a", Printed("100"), 120.0, kind="published", expect="undetermined")
    a = led.check(
        "T", "a", Printed("100"), 120.0, kind="published", expect="undetermined", note="n"
    )
    b = led.check(
        "T", "b", Printed("100"), 100.0, kind="published", expect="undetermined", note="n"
    )
    assert a.as_expected and b.as_expected and a.group == b.group == "undetermined"


def test_headline_counts_thesis_numbers_at_printed_precision_only(tmp_path):
    # The headline's definition (issue 23), on hand-made rows whose groups are known:
    led = Ledger("x", "x.html")
    led.check("T", "printed precision", Printed("129.9"), 129.93, kind="published")  # thesis
    led.check(
        "T", "an index", Printed("53"), 53, kind="published", tolerance=0.0, reason="exact"
    )  # thesis
    led.check(
        "T", "widened", Printed("1.3931"), 1.3935, kind="published", tolerance=1e-3, reason="r"
    )  # wider tolerance
    led.check("T", "bound", Printed("129.91"), 129.90, kind="published", relation="at most")
    led.check("T", "peer", Printed("576.2013"), 576.2013, kind="peer")
    led.check(
        "T",
        "P entry",
        Printed("2.1"),
        3.0,
        kind="published",
        expect="undetermined",
        note="not pinned",
    )
    led.check("T", "identity", 1.0, 1.0, kind="identity", tolerance=1e-9, reason="r")
    led.check(
        "T",
        "differs",
        Printed("127.691"),
        127.69,
        kind="published",
        expect="differs",
        note="LMI Lab",
    )
    led.fit("weights", 2, 4, "two weights to four printed numbers")
    led.check(
        "T",
        "given the fit",
        Printed("6"),
        6,
        kind="published",
        tolerance=0.0,
        reason="an index",
        fit="weights",
    )
    led.save(tmp_path)
    counts = headline(load_all(tmp_path)[0]["entries"])
    assert counts["thesis, given a fit"]["rows"] == 1
    assert counts["thesis"] == {"rows": 3, "match": 2, "expected_differ": 1, "unexpected": 0}
    assert [
        counts[g]["rows"]
        for g in (
            "thesis, wider tolerance",
            "thesis, bound",
            "undetermined",
            "peer",
            "identity",
            "fitted",
        )
    ] == [1, 1, 1, 1, 1, 0]
