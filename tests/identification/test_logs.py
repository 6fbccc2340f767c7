"""The log loader's error paths: every message names the file and the column."""

import json
import shutil
from pathlib import Path

import numpy as np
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


def test_rows_that_end_with_a_separator_the_header_lacks_read_as_the_plain_log(tmp_path):
    """A logger that ends every data row with a comma, but not its header. Expected: the same
    columns and values as the committed log (pandas' ``index_col=False``, documented for this
    malformed file). Before: pandas read the first column as the index, so every name labelled
    its neighbour's values (a real run was refused as 'time does not increase at data row 30',
    its voltages read as time)."""
    p = _copy(tmp_path)
    _rewrite(p, lambda lines: [lines[0]] + [line + "," for line in lines[1:]])
    same, plain = logs.read(p, "car"), logs.read(CAR, "car")
    assert list(same.columns) == list(plain.columns)
    assert (same.to_numpy() == plain.to_numpy()).all()


def test_a_row_longer_than_the_header_is_named_by_its_line(tmp_path):
    """One corrupt row with two fields more than the header's three: one line naming the file's
    line and both counts (before: pandas' 'Error tokenizing data. C error: ...')."""
    p = _copy(tmp_path)
    _rewrite(p, lambda lines: [ln + ",1,2" if i == 9 else ln for i, ln in enumerate(lines)])
    with pytest.raises(
        InputError, match=r"car_2.5V.csv: line 10: expected a row of 3 fields, as the header"
    ):
        logs.read(p, "car")


@pytest.mark.parametrize("sep", [" ", "T"])
def test_clock_timestamps_read_as_seconds_since_the_first(tmp_path, sep):
    """A logger that writes the wall clock as the time (ISO 8601, with a space or a T). Expected:
    the time read as seconds since the first sample, equal to the committed log's time less its
    first to 1e-9 s (the stamps are written to the microsecond: a round trip through our own
    data), the other columns unchanged, and the conversion reported."""
    import pandas as pd

    plain = logs.read(CAR, "car")
    start = pd.Timestamp("2026-12-22 10:00:00")
    stamps = (start + pd.to_timedelta(plain.time_s, unit="s")).dt.strftime(
        f"%Y-%m-%d{sep}%H:%M:%S.%f"
    )
    p = _copy(tmp_path)
    _rewrite(
        p, lambda ls: [ls[0]] + [st + "," + ln.split(",", 1)[1] for st, ln in zip(stamps, ls[1:])]
    )
    got = logs.read(p, "car")
    np.testing.assert_allclose(got.time_s, plain.time_s - plain.time_s[0], rtol=0, atol=1e-9)
    assert (got.drop(columns="time_s").to_numpy() == plain.drop(columns="time_s").to_numpy()).all()
    assert logs.converted_units(p, logs.KINDS["car"])["time_s"]["from"] == logs.TIMESTAMPS


@pytest.mark.parametrize(
    "header, fmt, cut",
    [
        ("time_s", "%Y-%m-%d %H:%M:%S,%f", 3),  # ISO 8601's decimal comma: Python's logging
        ("time_s", "%H:%M:%S.%f", 0),  # a clock of the day alone, ISO 8601's extended time
        ("Timestamp", "%Y-%m-%dT%H:%M:%S.%f", 0),  # a timestamp's header needs no unit
        ("time", "%H:%M:%S,%f", 3),
        ("Timestamp", "%d.%m.%Y %H:%M:%S,%f", 3),  # a German locale's dotted date
    ],
)
def test_more_iso_clock_timestamps_read_as_seconds(tmp_path, header, fmt, cut):
    """Other ISO 8601 forms a logger writes: the decimal comma (``10:00:00,010``, Python's
    ``logging`` default), the time of day without a date, and a time column of timestamps
    headed ``time`` or ``Timestamp`` with no unit (a timestamp carries its own; a number under
    such a header stays refused). The clock starts at 23:59:59, so the day-only stamps pass
    midnight one second in. Expected: the committed car log's time less its first, to 1e-6 s
    (the stamps keep milliseconds where ``cut`` drops three digits), and the conversion
    reported with the header as written (a round trip through our own data)."""
    import pandas as pd

    plain = logs.read(CAR, "car")
    start = pd.Timestamp("2026-12-22 23:59:59")
    stamps = (start + pd.to_timedelta(plain.time_s - plain.time_s[0], unit="s")).dt.strftime(fmt)
    stamps = stamps.str[:-cut] if cut else stamps
    p = _copy(tmp_path)
    sep = ";" if "," in fmt else ","  # a decimal comma comes with ';' between the columns
    _rewrite(
        p,
        lambda ls: [sep.join([header] + ls[0].split(",")[1:])]
        + [sep.join([st] + ln.split(",")[1:]) for st, ln in zip(stamps, ls[1:])],
    )
    got = logs.read(p, "car")
    tol = 1e-3 if cut else 1e-6
    np.testing.assert_allclose(got.time_s, plain.time_s - plain.time_s[0], rtol=0, atol=tol)
    np.testing.assert_allclose(got.cart_position_m, plain.cart_position_m, rtol=1e-12)
    said = logs.converted_units(p, logs.KINDS["car"])["time_s"]
    assert said["from"] == logs.TIMESTAMPS and said["header"] == header


@pytest.mark.parametrize(
    "header, cell",
    [
        ("Time", lambda t: f"{t:g} sec"),  # MATLAB's writetable of a timetable (seconds())
        ("Time", lambda t: f"{t * 1e3:g} ms"),  # ... of milliseconds()
        ("time", lambda t: f"{t:.6f} s"),
        ("Time", lambda t: f"{t / 60:.9f} min"),  # ... of minutes()
        ("time_s", lambda t: f"{t:.6f}sec"),
    ],
)
def test_durations_that_state_their_unit_read_as_seconds(tmp_path, header, cell):
    """A time column whose cells carry their unit, as MATLAB writes a timetable's row times
    (``0.005 sec``, ``5 ms``, ``0.0001 min``), under ``Time`` or a header with a unit.
    Expected: the committed car log's time, to the digits written (1e-6 s; the minutes' nine
    digits are 6e-8 s: a round trip through our own data, each unit's factor by its
    definition), and the column reported as read from durations. Before this, ``Time`` was
    refused as stating no unit, and ``time_s`` over such cells as non-numeric."""
    plain = logs.read(CAR, "car")
    p = _copy(tmp_path)
    _rewrite(
        p,
        lambda ls: [",".join([header] + ls[0].split(",")[1:])]
        + [",".join([cell(t)] + ln.split(",")[1:]) for t, ln in zip(plain.time_s, ls[1:])],
    )
    got = logs.read(p, "car")
    np.testing.assert_allclose(got.time_s, plain.time_s, rtol=0, atol=1e-6)
    np.testing.assert_allclose(got.cart_position_m, plain.cart_position_m, rtol=1e-12)
    said = logs.converted_units(p, logs.KINDS["car"])["time_s"]
    assert said == {"header": header, "factor": 1.0, "from": logs.DURATIONS}


def test_pandas_timedeltas_read_as_seconds_and_a_duration_without_a_known_unit_is_refused(
    tmp_path,
):
    """pandas writes a timedelta column as ``0 days 00:00:00.005000``: read as seconds, to the
    microseconds written. A cell whose unit is not one of time (``0.005 V``) is refused naming
    its row, as a cell that is not a number is."""
    import pandas as pd

    plain = logs.read(CAR, "car")
    stamps = pd.to_timedelta(plain.time_s, unit="s").astype(str)
    p = _copy(tmp_path)
    _rewrite(
        p,
        lambda ls: [ls[0].replace("time_s", "Time", 1)]
        + [",".join([st] + ln.split(",")[1:]) for st, ln in zip(stamps, ls[1:])],
    )
    np.testing.assert_allclose(logs.read(p, "car").time_s, plain.time_s, rtol=0, atol=1e-6)
    _rewrite(
        p,
        lambda ls: [",".join(["Time"] + ls[0].split(",")[1:])]
        + [
            ",".join([f"{t:g} {'V' if k == 7 else 'sec'}"] + ln.split(",")[1:])
            for k, (t, ln) in enumerate(zip(plain.time_s, ls[1:]))
        ],
    )
    with pytest.raises(InputError, match=r"column time_s.*at data row 8"):
        logs.read(p, "car")


def test_a_dotted_date_is_day_first(tmp_path):
    """A date written with dots (``1.2.2026``) is day first wherever it is written (DIN 5008,
    most of Europe), unpadded as well. Expected: a clock passing from 31 January to 1 February
    reads as 5 ms steps (read month first, ``31.1`` is no date and ``1.2`` is 2 January)."""
    stamps = ["31.1.2026 23:59:59,990", "31.1.2026 23:59:59,995", "1.2.2026 00:00:00,000"]
    stamps += [f"1.2.2026 00:00:00,{k:03d}" for k in range(5, 50, 5)]
    p = tmp_path / "run.csv"
    p.write_text(
        "time;pendulum_angle_rad\n" + "".join(f"{st};0,{k}\n" for k, st in enumerate(stamps))
    )
    got = logs.read(p, "pendulum")
    np.testing.assert_allclose(got.time_s, 0.005 * np.arange(len(stamps)), rtol=0, atol=1e-9)


def test_a_time_column_without_a_unit_is_refused_saying_so(tmp_path):
    """A time column headed ``time`` whose values are numbers: seconds or milliseconds? Expected:
    refused, naming the header as written and the names it would be read under."""
    p = _copy(tmp_path)
    _rewrite(p, lambda ls: ["time" + ls[0][len("time_s") :]] + ls[1:])
    with pytest.raises(InputError, match=r"column time_s: .*'time' states no unit"):
        logs.read(p, "car")


@pytest.mark.parametrize("sep", [" ", "  ", "|"])
def test_a_text_table_or_a_pipe_separated_log_reads_as_the_csv(tmp_path, sep):
    """A log written as a text table (columns separated by runs of spaces, as ``save -ascii``
    or a fixed-width print leaves them, here with the header indented too) or with ``|``.
    Expected: the same frame as the committed CSV, to the bit (a round trip through our own
    data: only the separators changed)."""
    plain = logs.read(CAR, "car")
    p = _copy(tmp_path)
    lead = " " if sep.strip() == "" else ""
    _rewrite(p, lambda ls: [lead + ln.replace(",", sep) for ln in ls])
    got = logs.read(p, "car")
    assert got.equals(plain)


def test_excels_separator_line_names_the_separator(tmp_path):
    """Excel writes ``sep=;`` as a CSV's first line. Expected: the committed log, written with
    that line, ';' and decimal commas, reads as the committed CSV to the bit."""
    plain = logs.read(CAR, "car")
    p = _copy(tmp_path)
    _rewrite(p, lambda ls: ["sep=;"] + [ln.replace(",", ";").replace(".", ",") for ln in ls])
    assert logs.read(p, "car").equals(plain)


@pytest.mark.parametrize("units", [False, True])
def test_a_preamble_of_metadata_lines_is_skipped(tmp_path, units):
    """A DAQ export that starts with lines of metadata, not marked ``#`` (``Rig: IP02 #3``,
    ``Sample rate: 1000 Hz``, ``Operator,A. Student``), then the header, then (or not) a line of
    units. Expected: the same frame as the committed log, to the bit; the metadata lines are
    not taken for the header (which told of a row of 4 fields where the header had 3)."""
    plain = logs.read(CAR, "car")
    p = _copy(tmp_path)
    preamble = [
        "Rig: IP02 #3",
        "Date: 2026-12-22",
        "Sample rate: 1000 Hz",
        "Operator,A. Student",
        "",
    ]
    _rewrite(p, lambda ls: preamble + [ls[0]] + (["s,V,m"] if units else []) + ls[1:])
    assert logs.read(p, "car").equals(plain)
    # a first sample with an empty cell is a sample, not the header
    p = _copy(tmp_path)
    _rewrite(p, lambda ls: preamble + [ls[0]] + [ls[1].rsplit(",", 1)[0] + ","] + ls[2:])
    got = logs.read_columns(p, logs.KINDS["car"], missing=True)
    assert np.isnan(got.cart_position_m[0]) and got.iloc[1:].equals(plain.iloc[1:])
    # ... and as a spreadsheet in a decimal-comma locale writes it: ';' and decimal commas
    p = _copy(tmp_path)
    _rewrite(p, lambda ls: preamble + [ln.replace(",", ";").replace(".", ",") for ln in ls])
    assert logs.read(p, "car").equals(plain)


def test_a_log_without_a_header_is_refused_saying_so(tmp_path):
    """A log saved without its header (``writematrix``, ``save -ascii``). Expected: refused,
    saying that its first line is numbers, where the message listed them as column names."""
    p = _copy(tmp_path)
    _rewrite(p, lambda ls: ls[1:])
    with pytest.raises(InputError, match=r"got no header \(its first line is numbers"):
        logs.read(p, "car")


def test_units_written_as_words_read_as_their_symbols(tmp_path):
    """``Time [sec]``, ``Voltage (volts)``, ``Cart position [millimeters]``: the units' names
    and common abbreviations. Expected: read as s, V and mm (the committed log with its position
    written in mm comes back to 1e-12), and only the position reported as converted (the others
    are the expected units under another name)."""
    plain = logs.read(CAR, "car")
    p = _copy(tmp_path)
    rows = [
        f"{t!r},{v!r},{x * 1e3!r}"
        for t, v, x in plain[["time_s", "voltage_V", "cart_position_m"]].itertuples(index=False)
    ]
    p.write_text("Time [sec],Voltage (volts),Cart position [millimeters]\n" + "\n".join(rows))
    logs.sidecar_path(p).unlink(missing_ok=True)
    np.testing.assert_allclose(logs.read(p, "car").to_numpy(), plain.to_numpy(), rtol=1e-12)
    assert logs.converted_units(p, logs.KINDS["car"]) == {
        "cart_position_m": {"header": "Cart position [millimeters]", "factor": 1e-3}
    }


def test_logs_with_a_preamble_joined_with_cat_are_two_runs(tmp_path):
    """Two DAQ exports, each with lines of metadata above its header, joined end to end.
    Expected (missing values and restarts allowed): the second export's metadata and header
    rows are one gap between the runs, the time starts again after it, and the samples are
    those of both runs."""
    one = "Rig: IP02 #3\nSample rate: 100 Hz\ntime_s,pendulum_angle_rad\n" + "".join(
        f"{0.01 * k!r},{0.1 * float(np.cos(0.3 * k))!r}\n" for k in range(50)
    )
    p = tmp_path / "joined.csv"
    p.write_text(one + one)
    df = logs.read_columns(p, logs.KINDS["pendulum"], missing=True, restarts=True)
    assert len(df) == 103 and df.iloc[50:53].isna().all().all()
    assert df.attrs["restarts"] == [53] and df.time_s.iloc[53] == 0.0
    # stamped with the clock, the samples above the second header are text in their first
    # column too, and stay samples
    stamped = "time_s,pendulum_angle_rad\n" + "".join(
        f"2026-12-22 10:00:{k:02d}.000,{0.1 * float(np.cos(0.3 * k))!r}\n" for k in range(50)
    )
    p.write_text(stamped + stamped)
    df = logs.read_columns(p, logs.KINDS["pendulum"], missing=True, restarts=True)
    assert df.time_s.notna().sum() == 100 and df.iloc[50].isna().all()


def test_a_line_of_units_under_the_names_is_read_as_the_header_units(tmp_path):
    """Acquisition tools write the units as a second header line (``ms, V, mm`` under ``time,
    voltage, cart position``). Expected: read as ``time [ms]`` and so on, each converted exactly
    (the committed log, its time written in ms and its position in mm, comes back to 1e-12),
    and reported under units_converted with the header as the line of units made it."""
    plain = logs.read(CAR, "car")
    p = _copy(tmp_path)
    rows = [
        f"{t * 1e3!r},{v!r},{x * 1e3!r}"
        for t, v, x in plain[["time_s", "voltage_V", "cart_position_m"]].itertuples(index=False)
    ]
    p.write_text("time,voltage,cart position\nms,V,mm\n" + "\n".join(rows) + "\n")
    logs.sidecar_path(p).unlink(missing_ok=True)
    got = logs.read(p, "car")
    np.testing.assert_allclose(got.to_numpy(), plain.to_numpy(), rtol=1e-12, atol=1e-15)
    said = logs.converted_units(p, logs.KINDS["car"])
    assert said == {
        "time_s": {"header": "time [ms]", "factor": 1e-3},
        "cart_position_m": {"header": "cart position [mm]", "factor": 1e-3},
    }
    assert said == logs.read(p, "car").attrs["units_converted"]


def test_a_line_of_units_that_contradicts_a_name_is_refused(tmp_path):
    """``cart_position_m`` over ``mm``: the name says metres, the line below millimetres.
    Expected: refused, naming the column and both units, not guessed."""
    p = _copy(tmp_path)
    _rewrite(p, lambda ls: [ls[0], "s,V,mm"] + ls[1:])
    with pytest.raises(InputError, match=r"column cart_position_m: expected its name's unit, m, "):
        logs.read(p, "car")


def test_logs_with_a_line_of_units_joined_with_cat_are_two_runs(tmp_path):
    """Two copies of a log with a line of units, joined end to end. Expected (missing values
    and restarts allowed, as the stretch readers read): the second header and its line of
    units are a gap between the runs, and the time starts again at the second run's first
    sample; strictly read, the second header is refused naming its data row."""
    p = tmp_path / "joined.csv"
    one = "time_s,pendulum_angle_rad\ns,rad\n" + "".join(
        f"{0.01 * k!r},{0.1 * float(np.cos(0.3 * k))!r}\n" for k in range(50)
    )
    p.write_text(one + one)
    df = logs.read_columns(p, logs.KINDS["pendulum"], missing=True, restarts=True)
    assert len(df) == 102 and df.iloc[50:52].isna().all().all()
    assert df.attrs["restarts"] == [52]
    with pytest.raises(InputError, match="a header or comment line again at data row 51"):
        logs.read(p, "pendulum")


def test_a_time_stamped_twice_says_the_clock_may_be_coarse(tmp_path):
    """A PC clock that ticks every 15.6 ms stamps two 10 ms samples alike. Expected: refused at
    the row that repeats its predecessor's time, saying that the clock may be coarser than the
    sampling; a step back (not a repeat) is refused without that hint."""
    p = tmp_path / "coarse.csv"
    p.write_text("time_s,pendulum_angle_rad\n0.0,0.1\n0.0,0.2\n0.015625,0.3\n0.03125,0.2\n")
    with pytest.raises(InputError, match=r"at data row 2 \(the same time as the row before: a"):
        logs.read(p, "pendulum")
    p.write_text("time_s,pendulum_angle_rad\n0.0,0.1\n0.01,0.2\n0.005,0.3\n0.02,0.2\n")
    with pytest.raises(InputError, match=r"at data row 3$"):
        logs.read(p, "pendulum")


def test_two_columns_of_one_name_are_refused(tmp_path):
    """A logger that writes the commanded and the measured voltage both as ``voltage_V``.
    Expected: refused, naming the column and both positions (which one is meant cannot be
    told), where the first was read silently; a column that is not read may repeat."""
    p = tmp_path / "two.csv"
    p.write_text(
        "time_s,voltage_V,cart_position_m,voltage_V\n0,1,0,2\n0.1,1,0.01,2\n0.2,1,0.03,2\n"
    )
    with pytest.raises(
        InputError,
        match=r"column voltage_V: expected one column of each name, "
        r"got two \(columns 2 and 4",
    ):
        logs.read(p, "car")
    p.write_text(
        "time_s,note,voltage_V,cart_position_m,note\n0,a,1,0,b\n0.1,a,1,0.01,b\n0.2,a,1,0.03,b\n"
    )
    assert len(logs.read(p, "car")) == 3


def test_timestamps_across_a_change_to_summer_time_read_as_one_clock(tmp_path):
    """Stamps with their UTC offsets, across the change to summer time (01:59:59.990+01:00, then
    03:00:00.000+02:00): 10 ms apart on one clock (the offsets' definition), not an hour."""
    p = tmp_path / "tz.csv"
    p.write_text(
        "time_s,pendulum_angle_rad\n2026-03-29T01:59:59.990+01:00,0.1\n"
        "2026-03-29T03:00:00.000+02:00,0.2\n2026-03-29T03:00:00.010+02:00,0.3\n"
    )
    np.testing.assert_allclose(logs.read(p, "pendulum").time_s, [0.0, 0.01, 0.02], atol=1e-12)


@pytest.mark.parametrize(
    "stamps",
    [
        # month first, a 12-hour clock passing noon (the date the same throughout: either
        # order gives the same seconds)
        ["12/22/2026 11:59:59.990 AM", "12/22/2026 11:59:59.995 AM", "12/22/2026 12:00:00.000 PM"],
        # day first (22 is no month), passing midnight, with a decimal comma
        ["22/12/2026 23:59:59,990", "22/12/2026 23:59:59,995", "23/12/2026 00:00:00,000"],
        # month first (22 is no month), a 12-hour clock passing midnight
        ["12/22/2026 11:59:59.990 PM", "12/22/2026 11:59:59.995 PM", "12/23/2026 12:00:00.000 AM"],
    ],
    ids=["us-noon", "day-first-midnight", "month-first-midnight"],
)
def test_slashed_dates_read_where_the_column_says_their_order(tmp_path, stamps):
    """Dates with slashes are day or month first: a column whose days and months cannot be
    told apart is read only if its date never changes (then either order gives the same
    seconds); a day above 12 (or a month field above 12) says the order. Expected: 5 ms steps
    (the stamps' own arithmetic), 12 PM being noon and 12 AM midnight."""
    p = tmp_path / "run.csv"
    p.write_text(
        "time;pendulum_angle_rad\n" + "".join(f"{st};0,{k}\n" for k, st in enumerate(stamps))
    )
    got = logs.read(p, "pendulum")
    np.testing.assert_allclose(got.time_s, [0.0, 0.005, 0.01], rtol=0, atol=1e-9)


def test_slashed_dates_that_change_and_cannot_say_their_order_are_refused(tmp_path):
    """5/12 to 6/12: the 5th to the 6th of December, or May to June? Expected: refused in one
    line naming the column and what to write instead (ISO 8601)."""
    p = tmp_path / "run.csv"
    p.write_text(
        "time,pendulum_angle_rad\n5/12/2026 23:59:59.995,0.1\n6/12/2026 00:00:00.000,0.2\n"
        "6/12/2026 00:00:00.005,0.3\n"
    )
    with pytest.raises(InputError, match=r"column time_s: expected dates in one order.*ISO 8601"):
        logs.read(p, "pendulum")


@pytest.mark.parametrize("stamp, words", [("ten", "finite numeric values")])
def test_a_time_column_that_is_neither_seconds_nor_iso_timestamps_is_refused(
    tmp_path, stamp, words
):
    """A word is not numeric: one line naming the column and data row 1."""
    p = _copy(tmp_path)
    _rewrite(p, lambda ls: [ls[0]] + [stamp + "," + ln.split(",", 1)[1] for ln in ls[1:]])
    with pytest.raises(InputError, match=f"time_s: expected {words}.* at data row 1"):
        logs.read(p, "car")


def test_a_log_larger_than_the_bound_is_refused_before_it_is_read(tmp_path):
    """Memory stays bounded: a file over MAX_LOG_BYTES (here a sparse one, nothing written) is
    refused naming the file and the bound, without reading it."""
    big = tmp_path / "huge.csv"
    with big.open("wb") as f:
        f.truncate(logs.MAX_LOG_BYTES + 1)
    with pytest.raises(InputError, match=r"huge\.csv: expected a log of at most 64 MB"):
        logs.read(big, "car")


def _write_bytes(path, data: bytes):
    path.write_bytes(data)
    logs.sidecar_path(path).unlink(missing_ok=True)
    return path


@pytest.mark.parametrize(
    "encode",
    [
        lambda text: text.encode("utf-16"),  # a spreadsheet's "Unicode text", with its BOM
        lambda text: ("# Winkel in °, Zeit in s\n" + text).encode("cp1252"),  # a Windows tool
        lambda text: ("# angle in °\n\n# rig 3\n" + text).encode("latin-1"),
        lambda text: ("# logged 2026-12-21 on rig 3\n" + text).encode("utf-8"),
    ],
    ids=["utf-16", "cp1252-note", "latin-1-notes", "utf-8-note"],
)
def test_other_encodings_and_a_loggers_notes_read_as_the_plain_log(tmp_path, encode):
    """Round trip through the committed log re-encoded: expected to read to exactly the plain
    log's values (UTF-16, Windows-1252 and Latin-1 are what rigs' tools write, and lines of
    notes starting with '#' before the header are common; neither is a defect of the data)."""
    p = _write_bytes(tmp_path / "car.csv", encode(CAR.read_text()))
    same, plain = logs.read(p, "car"), logs.read(CAR, "car")
    assert list(same.columns) == list(plain.columns)
    assert (same.to_numpy() == plain.to_numpy()).all()


@pytest.mark.parametrize("tail", ["0.9,0.1", "1.2"], ids=["two-fields", "one-field"])
def test_a_last_row_cut_short_by_a_stopped_logger_is_not_a_sample(tmp_path, tail):
    """A logger stopped mid-write leaves a last row with fewer fields and no newline: expected
    to read as the log without that row (it was never a sample). The same short row in the
    middle of the log is a defect, refused naming the row as a missing value."""
    text = CAR.read_text()
    p = _write_bytes(tmp_path / "car.csv", (text + tail).encode())
    assert (logs.read(p, "car").to_numpy() == logs.read(CAR, "car").to_numpy()).all()
    lines = text.splitlines()
    _write_bytes(p, "\n".join(lines[:6] + [tail] + lines[6:]).encode() + b"\n")
    with pytest.raises(
        InputError, match=r"got a missing value \(empty, NA or nan\) at data row 6"
    ):
        logs.read(p, "car")


def test_a_path_that_is_not_a_regular_file_says_so(tmp_path):
    """/dev/null exists: expected 'not a regular file', not 'no such file'."""
    with pytest.raises(InputError, match="expected an existing CSV file, got not a regular file"):
        logs.read(tmp_path, "car")


def test_jittered_timestamps_of_a_suspension_log_read_as_one_sample_per_period(tmp_path):
    """A suspension log whose timestamps a PC loop jittered by up to 2 % of the period (the
    samples themselves one period apart): expected to read as the logged one, uniform time at
    the median step (within 0.1 % of the logged 2 ms) and the same samples; it was refused at
    any jitter above 0.1 %. Jitter above STEP_TOLERANCE is still refused."""
    from coop.identification import suspension_fit

    plain = ROOT / "data" / "suspension" / "validation_chirp_small.csv"
    df = logs.read(plain, "suspension")
    rng = np.random.default_rng(1)
    df.assign(time_s=df.time_s + rng.uniform(-4e-5, 4e-5, len(df))).to_csv(
        tmp_path / "jitter.csv", index=False
    )
    t, *signals = suspension_fit.read_log(tmp_path / "jitter.csv")
    t0, *signals0 = suspension_fit.read_log(plain)
    assert np.max(np.abs(np.diff(t) / 0.002 - 1)) < 1e-3 and t[0] == pytest.approx(t0[0], abs=4e-5)
    assert all(np.array_equal(a, b) for a, b in zip(signals, signals0))
    df.assign(time_s=df.time_s + rng.uniform(-3e-4, 3e-4, len(df))).to_csv(
        tmp_path / "bad.csv", index=False
    )
    with pytest.raises(InputError, match=r"bad\.csv: time_s: expected uniform sampling"):
        suspension_fit.read_log(tmp_path / "bad.csv")


def test_an_ip02_log_timed_in_milliseconds_is_refused_at_once(tmp_path):
    """The real DFKI run with its time column in ms (every step 10 'seconds'): expected refused
    while reading, naming time_s and the velocity filter's Nyquist bound (it took 100 s to fit and
    then blamed the units of m, rad and V)."""
    from coop.identification import cart_pendulum

    real = ROOT / "data" / "real" / "ip02_dfki" / "converted" / "167332dirtran.csv"
    df = logs.read(real, "ip02")
    df.assign(time_s=df.time_s * 1000).to_csv(tmp_path / "ms.csv", index=False)
    with pytest.raises(InputError, match=r"ms\.csv: time_s: expected a sampling period below "):
        cart_pendulum.read_run(tmp_path / "ms.csv")


def test_a_gzipped_log_reads_as_the_plain_one_and_cannot_inflate_past_the_bound(tmp_path):
    """A log compressed with gzip (as rigs' archives keep them): expected to read to exactly the
    plain log's values. One that would inflate past MAX_LOG_BYTES (a zip bomb: 65 MB of one
    character, a few hundred kB compressed) is refused without inflating it whole."""
    import gzip

    p = _write_bytes(tmp_path / "car.csv.gz", gzip.compress(CAR.read_bytes()))
    assert (logs.read(p, "car").to_numpy() == logs.read(CAR, "car").to_numpy()).all()
    bomb = _write_bytes(tmp_path / "bomb.csv", gzip.compress(b"0" * (logs.MAX_LOG_BYTES + 1)))
    assert bomb.stat().st_size < 1 << 20
    with pytest.raises(InputError, match=r"bomb\.csv: expected a log of at most 64 MB, got more"):
        logs.read(bomb, "car")


@pytest.mark.parametrize(
    "head, what",
    [
        (b"\x89HDF\r\n\x1a\n\x00\x00", "an HDF5 file"),
        (b"PK\x03\x04\x14\x00\x06\x00", "a zip archive"),
        (b"\xd0\xcf\x11\xe0\xa1\xb1\x1a\xe1", "an Excel 97 workbook"),
        (b"time_s,voltage_V\x00\x00\x01\x02", "a binary file"),
    ],
    ids=["hdf5", "xlsx", "xls", "nul"],
)
def test_a_binary_file_taken_for_a_log_is_named_for_what_it_is(tmp_path, head, what):
    """A workbook or an HDF5 file passed where a CSV belongs: expected one line saying what the
    file looks like (it printed its binary header as the 'columns' found). A MAT-file is read
    (tests/identification/test_mat_logs.py); a corrupt one says it is not readable."""
    p = _write_bytes(tmp_path / "run.csv", head + bytes(range(256)) * 4)
    with pytest.raises(InputError, match=rf"run\.csv: expected a CSV text file, got {what}"):
        logs.read(p, "car")
    mat = _write_bytes(tmp_path / "run.mat", b"MATLAB 5.0 MAT-file" + bytes(range(256)) * 4)
    with pytest.raises(InputError, match=r"run\.mat: expected a readable MAT-file, got "):
        logs.read(mat, "car")


def test_a_log_with_another_tools_column_names_is_told_what_to_rename_them_to(tmp_path):
    """Expected: a QUARC-style export whose voltage column has another name (``Motor Voltage
    (V)``) is refused in one line that names that column, every column an IP02 log must have
    with its unit, and the file's own names as written (the other three, ``Time (s)`` and so
    on, state their units and are read as time_s, cart_position_m and pendulum_angle_rad)."""
    path = tmp_path / "quarc.csv"
    path.write_text(
        "Time (s),Cart Position (m),Pendulum Angle (rad),Motor Voltage (V)\n"
        + "".join(f"{0.01 * k},0,0,1\n" for k in range(10))
    )
    with pytest.raises(InputError) as exc:
        logs.read(path, "ip02")
    text = str(exc.value)
    assert text.startswith("quarc.csv: column voltage_V: expected present")
    for name, unit in logs.KINDS["ip02"].items():
        assert f"{name} [{unit}]" in text
    assert "'Cart Position (m)'" in text and "\n" not in text


@pytest.mark.parametrize(
    "header",
    [
        "time [s],voltage [V],cart_position [m]",
        "Time (s),Voltage (V),Cart Position (m)",
        "time / s, voltage / v, cart position / m",
        "time_s [s],voltage_V,Cart-Position [m]",
        "Time_s,Voltage_V,CartPosition_m",
        "Time [s],MotorVoltage [V],CartPosition [m]",
    ],
    ids=[
        "brackets",
        "parentheses-capitals",
        "slash-spaces-lowercase-unit",
        "mixed",
        "camel-case",
        "camel-case-brackets",
    ],
)
def test_headers_that_state_their_units_read_as_the_plain_log(tmp_path, header):
    """Round trip: the committed car log with its header rewritten as other tools write it
    (the name with its unit in brackets, parentheses or after a slash; capitals, spaces,
    hyphens; CamelCase, as MATLAB's variable names are often written, a word break at each
    capital; ``MotorVoltage`` is not ``voltage`` and so is a column the log lacks). Expected:
    exactly the plain log's columns and values, or the missing voltage refused naming it."""
    lines = CAR.read_text().splitlines(keepends=True)
    p = _write_bytes(tmp_path / "car.csv", (header + "\n" + "".join(lines[1:])).encode())
    if "Motor" in header:
        with pytest.raises(InputError, match="column voltage_V: expected present.*MotorVoltage"):
            logs.read(p, "car")
        return
    same, plain = logs.read(p, "car"), logs.read(CAR, "car")
    assert list(same.columns) == list(plain.columns)
    assert (same.to_numpy() == plain.to_numpy()).all()


REAL_RUN = ROOT / "data" / "real" / "ip02_dfki" / "converted" / "167332dirtran.csv"


@pytest.mark.parametrize(
    "header, scales",
    [
        (
            "time [ms],voltage [mV],cart_position [mm],pendulum_angle [deg]",
            (1e3, 1e3, 1e3, 180 / np.pi),
        ),
        (
            "Time (us),Voltage (V),Cart Position (cm),Pendulum Angle (\u00b0)",
            (1e6, 1, 1e2, 180 / np.pi),
        ),
        ("time_ms,voltage_mV,cart_position_mm,pendulum_angle_mrad", (1e3, 1e3, 1e3, 1e3)),
    ],
    ids=["brackets", "parentheses-micro-degree-sign", "underscore-suffix"],
)
def test_a_header_in_another_unit_is_read_in_the_expected_one(tmp_path, header, scales):
    """Round trip through a real run (the DFKI IP02 log): its columns written in other units,
    as the header states. Expected: the plain log's values to rounding
    (the factors are the SI prefixes' and pi/180, exact definitions), in time, volts, metres
    and radians. Failed on the old code, which refused every unit but the expected one."""
    plain = logs.read(REAL_RUN, "ip02")
    rows = (plain.to_numpy() * scales).tolist()
    text = header + "\n" + "\n".join(",".join(repr(v) for v in row) for row in rows) + "\n"
    same = logs.read(_write_bytes(tmp_path / "run.csv", text.encode()), "ip02")
    assert list(same.columns) == list(plain.columns)
    np.testing.assert_allclose(same.to_numpy(), plain.to_numpy(), rtol=1e-13, atol=1e-15)
    # and each converted column is reported with its header as written and its factor (the
    # inverse of the test's scale); a column already in its unit is not
    converted = logs.converted_units(tmp_path / "run.csv", logs.KINDS["ip02"])
    written = header.split(",")
    expected = {
        col: (was, 1 / scale)
        for col, was, scale in zip(plain.columns, written, scales)
        if scale != 1
    }
    assert set(converted) == set(expected)
    for col, (was, factor) in expected.items():
        assert converted[col]["header"] == was
        assert converted[col]["factor"] == pytest.approx(factor, rel=1e-15)


def test_a_log_in_the_expected_units_reports_no_conversion():
    assert logs.converted_units(REAL_RUN, logs.KINDS["ip02"]) == {}
    assert logs.converted_units(CAR, logs.KINDS["car"]) == {}


@pytest.mark.parametrize(
    "header, column, unit",
    [
        ("time [min],voltage [V],cart_position [m]", "'time [min]'", "min"),
        ("time (s),voltage (V),Cart Position (in)", "'Cart Position (in)'", "in"),
    ],
    ids=["minutes", "inches"],
)
def test_a_header_naming_a_unit_not_known_is_refused(tmp_path, header, column, unit):
    """Expected: one line naming the column as written, the column and units accepted, and the
    unit found; values in a unit coop does not know are never read as if in the expected one."""
    lines = CAR.read_text().splitlines(keepends=True)
    p = _write_bytes(tmp_path / "car.csv", (header + "\n" + "".join(lines[1:])).encode())
    with pytest.raises(InputError) as exc:
        logs.read(p, "car")
    text = str(exc.value)
    assert text.startswith(f"car.csv: column {column}: expected ") and "\n" not in text
    assert f"unit '{unit}' in the header" in text and "(converted)" in text


def test_another_signal_named_like_a_column_is_left_alone(tmp_path):
    """A name with an underscore suffix that is not a unit (``voltage_cmd`` beside
    ``voltage_V``, ``time_utc`` before ``time_s``) is another signal: the log reads as the plain
    one, not refused for a unit 'cmd'."""
    lines = CAR.read_text().splitlines(keepends=True)
    header = "time_utc," + lines[0].strip() + ",voltage_cmd\n"
    body = "".join(f"0,{line.strip()},1\n" for line in lines[1:])
    same = logs.read(_write_bytes(tmp_path / "car.csv", (header + body).encode()), "car")
    assert (same.to_numpy() == logs.read(CAR, "car").to_numpy()).all()


def _swing(tmp_path, angle, header="pendulum_angle_rad"):
    """A free-swing log of ``angle`` sampled at 100 Hz."""
    rows = [f"time_s,{header}"] + [f"{0.01 * k:.6f},{a:.12f}" for k, a in enumerate(angle)]
    (tmp_path / "swing.csv").write_text("\n".join(rows) + "\n")
    return tmp_path / "swing.csv"


@pytest.mark.parametrize("fold", ["atan2", "modulo", "degrees"])
def test_an_angle_wrapped_to_one_turn_is_unwrapped_and_reported(tmp_path, fold):
    """A logger that writes atan2 ((-pi, pi]) or a modulo ([0, 2 pi)) folds a pendulum turning
    through +-pi to one turn. Expected: the reader gives back the angle as it was before the
    fold, to the 12 digits written (an identity: unwrapping adds whole turns, and the first
    sample is kept within pi of zero), and reports the column under units_converted, with the
    degree's factor (pi/180, its definition) where the header states degrees. Before this, the
    jumps passed the reader and the IP02 fit refused the log ("numpy.unwrap it")."""
    truth = 0.2 + 4.0 * np.sin(np.linspace(0.0, 6.0, 600))  # swings to +-4 rad, through +-pi
    folded = {
        "atan2": np.angle(np.exp(1j * truth)),
        "modulo": np.mod(truth, 2 * np.pi),
        "degrees": np.degrees(np.angle(np.exp(1j * truth))),
    }[fold]
    assert (np.abs(np.diff(folded)) > 3).any()  # the fold made jumps
    header = "pendulum_angle_rad [deg]" if fold == "degrees" else "pendulum_angle_rad"
    df = logs.read(_swing(tmp_path, folded, header=header), "pendulum")
    assert np.allclose(df.pendulum_angle_rad, truth, rtol=0, atol=1e-9)
    said = df.attrs["units_converted"]["pendulum_angle_rad"]
    assert said["from"] == logs.UNWRAPPED and said["header"] == header
    assert said["factor"] == (np.pi / 180 if fold == "degrees" else 1.0)


def test_a_wrapped_angle_is_unwrapped_run_by_run_across_restarts_and_missing_values(tmp_path):
    """Runs logged one after another (the clock restarts) are unwrapped each on its own, its
    first sample within pi of zero, and a missing value is skipped. Expected: each run equals
    its angle before the fold (identity), the second starting near 0 as it was logged, not
    carried on by whole turns from the first run's end."""
    first = 3.0 * np.sin(np.linspace(0.0, 4.0, 300)) + np.linspace(0.0, 3.0, 300)
    second = 0.1 + 3.5 * np.sin(np.linspace(0.0, 5.0, 300))
    truth = np.r_[first, second]
    folded = np.angle(np.exp(1j * truth))
    folded[100] = np.nan
    t = np.r_[0.01 * np.arange(300), 0.01 * np.arange(300)]
    rows = ["time_s,pendulum_angle_rad"] + [
        f"{s:.6f}," + ("" if np.isnan(a) else f"{a:.12f}") for s, a in zip(t, folded)
    ]
    (tmp_path / "two.csv").write_text("\n".join(rows) + "\n")
    df = logs.read_columns(
        tmp_path / "two.csv", logs.KINDS["pendulum"], missing=True, restarts=True
    )
    got = df.pendulum_angle_rad.to_numpy()
    assert df.attrs["restarts"] == [300]
    assert np.isnan(got[100])
    keep = ~np.isnan(got)
    assert np.allclose(got[keep], truth[keep], rtol=0, atol=1e-9)


@pytest.mark.parametrize("kind", ["glitch", "degrees", "turning"])
def test_an_angle_that_is_not_wrapped_is_left_as_it_was_logged(tmp_path, kind):
    """Jumps that are not a fold of one turn are left for the fits to refuse: a glitch of 4 rad
    (not within WRAP_MOTION_RAD of a turn), an unlabelled log in degrees (it spans more than a
    turn), and a pendulum that turns over and over, logged unwrapped (no jump at all).
    Expected: the column read as written, and nothing reported."""
    angle = {
        "glitch": 0.3 * np.sin(np.linspace(0.0, 20.0, 500)),
        "degrees": np.degrees(np.angle(np.exp(1j * 4.0 * np.sin(np.linspace(0.0, 6.0, 500))))),
        "turning": np.linspace(0.0, 30.0, 500),
    }[kind]
    if kind == "glitch":
        angle[200] += 4.0
    df = logs.read(_swing(tmp_path, angle), "pendulum")
    assert np.allclose(df.pendulum_angle_rad, angle, rtol=0, atol=1e-9)
    assert df.attrs["units_converted"] == {}
