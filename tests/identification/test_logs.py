"""The log loader's error paths: every message names the file and the column."""

import json
import shutil
from pathlib import Path

import pytest

from coop.errors import InputError
from coop.identification import logs

ROOT = Path(__file__).resolve().parents[2]
CAR = ROOT / "data" / "ip02" / "car_2.5V.csv"


def _copy(tmp_path, with_sidecar=True):
    dst = tmp_path / CAR.name
    shutil.copy(CAR, dst)
    if with_sidecar:
        shutil.copy(logs.sidecar_path(CAR), logs.sidecar_path(dst))
    return dst


def test_reads_committed_log():
    df = logs.read(CAR, "car")
    assert list(df.columns) == ["time_s", "voltage_V", "cart_position_m"]


def test_csv_without_sidecar_accepted(tmp_path):
    assert len(logs.read(_copy(tmp_path, with_sidecar=False), "car")) > 100


def _rewrite(path, fn):
    lines = path.read_text().splitlines()
    path.write_text("\n".join(fn(lines)) + "\n")
    logs.sidecar_path(path).unlink(missing_ok=True)


def test_missing_column(tmp_path):
    p = _copy(tmp_path)
    _rewrite(p, lambda ls: [",".join(line.split(",")[:2]) for line in ls])
    with pytest.raises(
        InputError, match=r"car_2.5V.csv: column cart_position_m: expected present"
    ):
        logs.read(p, "car")


def test_non_increasing_time(tmp_path):
    p = _copy(tmp_path)
    _rewrite(p, lambda ls: ls[:3] + [ls[2]] + ls[3:])
    with pytest.raises(InputError, match=r"column time_s: expected strictly increasing time"):
        logs.read(p, "car")


@pytest.mark.parametrize("value", ["nan", "inf", "-inf", "abc"])
def test_nan_and_inf(tmp_path, value):
    """``inf`` is refused like ``NaN`` (issue 20: it was accepted), naming the row."""
    p = _copy(tmp_path)
    _rewrite(p, lambda ls: ls[:5] + [ls[5].rsplit(",", 1)[0] + "," + value] + ls[6:])
    with pytest.raises(
        InputError,
        match=r"column cart_position_m: expected finite numeric values \(no NaN or "
        r"inf\), got .* at data row 5",
    ):
        logs.read(p, "car")


def test_unit_mismatch_in_sidecar(tmp_path):
    p = _copy(tmp_path)
    side = json.loads(logs.sidecar_path(p).read_text())
    side["columns"]["cart_position_m"] = "mm"
    logs.sidecar_path(p).write_text(json.dumps(side))
    with pytest.raises(InputError, match=r"column cart_position_m: expected unit 'm', got 'mm'"):
        logs.read(p, "car")


def test_checksum_mismatch(tmp_path):
    p = _copy(tmp_path)
    p.write_text(p.read_text().replace("0.001000,", "0.001001,", 1))
    with pytest.raises(InputError, match="SHA-256"):
        logs.read(p, "car")


def test_missing_file_and_kind(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        logs.read(tmp_path / "nope.csv", "car")
    with pytest.raises(InputError, match="^kind"):
        logs.read(CAR, "bicycle")


@pytest.mark.parametrize(
    "rewrite",
    [
        lambda line: line.replace(",", ";"),  # a spreadsheet's separator ...
        lambda line: line.replace(",", ";").replace(".", ","),  # ... with decimal commas
        lambda line: line.replace(",", "\t"),  # tab-separated
        lambda line: line.replace(",", ", "),  # spaces after the commas, also in the header
    ],
    ids=["semicolon", "decimal-comma", "tab", "spaced"],
)
def test_other_common_csv_dialects_read_as_the_plain_log(tmp_path, rewrite):
    """The same numbers in another common CSV dialect: expected to read to exactly the same
    columns and values as the committed log (the dialect is a careless input, not a bad one)."""
    p = _copy(tmp_path)
    _rewrite(p, lambda lines: [rewrite(line) for line in lines])
    same = logs.read(p, "car")
    plain = logs.read(CAR, "car")
    assert list(same.columns) == list(plain.columns)
    assert (same.to_numpy() == plain.to_numpy()).all()


def test_a_log_larger_than_the_bound_is_refused_before_it_is_read(tmp_path):
    """Memory stays bounded: a file over MAX_LOG_BYTES (here a sparse one, nothing written) is
    refused naming the file and the bound, without reading it."""
    big = tmp_path / "huge.csv"
    with big.open("wb") as f:
        f.truncate(logs.MAX_LOG_BYTES + 1)
    with pytest.raises(InputError, match=r"huge\.csv: expected a log of at most 64 MB"):
        logs.read(big, "car")
