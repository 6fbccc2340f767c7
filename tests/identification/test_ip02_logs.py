"""The committed virtual-lab logs can never drift from their generator unnoticed."""

from pathlib import Path

from conftest import regenerated_logs_match

DATA = Path(__file__).resolve().parents[2] / "data" / "ip02"


def test_regenerated_logs_are_identical(tmp_path):
    for side in regenerated_logs_match("generate_ip02_logs", DATA, tmp_path):
        assert side["synthetic"] is True
