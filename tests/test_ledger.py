import pytest

from coop.reproduce.ledger import Ledger, load_all


def test_check_asserts_on_drift(tmp_path):
    led = Ledger("x", "x.html")
    led.check("Table", "a", 100.0, 100.05, 1e-3)
    with pytest.raises(AssertionError, match="relative difference"):
        led.check("Table", "b", 100.0, 101.0, 1e-3)
    with pytest.raises(AssertionError, match="needs a note"):
        led.check("Table", "c", 100.0, 120.0, 1e-3, expect="differs")
    e = led.check("Table", "d", 100.0, 120.0, 1e-3, expect="differs", note="explained")
    assert e.status == "differs"
    with pytest.raises(AssertionError, match="non-finite"):
        led.check("Table", "e", 100.0, float("nan"), 1e-3)
    led.save(tmp_path)
    (saved,) = load_all(tmp_path)
    assert [x["status"] for x in saved["entries"]] == ["matches", "differs"]
