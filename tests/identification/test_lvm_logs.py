"""LabVIEW's LVM files read as the CSV logs they hold.

Kind of evidence: round trips. The shipped real IP02 run is written in the LVM layout that
National Instruments documents for ``Write To Measurement File`` (a file header, segment
headers ending ``***End_of_Header***``, a line of column names, tab-separated samples), by the
small writer below, not by LabVIEW: the expected values are the CSV's, to the last bit (the
writer prints each double with ``repr``), or to the period's definition where the file has no
X column (``X0 + k Delta_X``).
"""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from coop.errors import InputError
from coop.identification import logs

ROOT = Path(__file__).resolve().parents[2]
REAL_RUN = ROOT / "data" / "real" / "ip02_dfki" / "converted" / "167332dirtran.csv"
FREE = ROOT / "data" / "ip02" / "pendulum_free.csv"


def _lvm(path, table, x_columns="One", decimal=".", segments=1, names=None, h=None):
    """``table`` (time first) as an LVM file of ``segments`` segments."""
    names = names or list(table.columns[1:])
    channels = len(names)

    def num(v):
        return repr(float(v)).replace(".", decimal)

    out = [
        "LabVIEW Measurement\t",
        "Writer_Version\t2",
        "Reader_Version\t2",
        "Separator\tTab",
        f"Decimal_Separator\t{decimal}",
        "Multi_Headings\tNo",
        f"X_Columns\t{x_columns}",
        "Time_Pref\tRelative",
        "Operator\tlab",
        "Date\t2026/12/22",
        "Time\t10:00:00.0000000",
        "***End_of_Header***\t",
        "\t",
    ]
    for rows in np.array_split(np.arange(len(table)), segments):
        part = table.iloc[rows]
        x0 = part.iloc[0, 0]
        out += [
            f"Channels\t{channels}\t",
            "Samples\t" + "\t".join([str(len(part))] * channels) + "\t",
            "Date\t" + "\t".join(["2026/12/22"] * channels) + "\t",
            "X_Dimension\t" + "\t".join(["Time"] * channels) + "\t",
            "X0\t" + "\t".join([num(x0)] * channels) + "\t",
            "Delta_X\t" + "\t".join([num(h or 0.01)] * channels) + "\t",
            "***End_of_Header***" + "\t" * channels,
            "\t".join((["X_Value"] if x_columns == "One" else []) + names + ["Comment"]),
        ]
        for row in part.itertuples(index=False):
            cells = row if x_columns == "One" else row[1:]
            out.append("\t".join(num(v) for v in cells))
    path.write_text("\n".join(out) + "\n")
    return path


@pytest.mark.parametrize("segments", [1, 3])
def test_a_real_run_written_as_an_lvm_file_reads_as_its_csv(tmp_path, segments):
    """The real run as an LVM file with an X column, in one segment and in three (LabVIEW
    writes a segment header each time it is asked to). Expected: the CSV's columns, equal to
    the last bit."""
    csv = logs.read(REAL_RUN, "ip02")
    got = logs.read(_lvm(tmp_path / "run.lvm", csv, segments=segments), "ip02")
    assert list(got.columns) == list(csv.columns)
    assert (got.to_numpy() == csv.to_numpy()).all()
    assert got.attrs["units_converted"] == {}


def test_an_lvm_file_without_x_column_in_another_locale_is_timed_by_its_delta_x(tmp_path):
    """No X column (``X_Columns No``), decimal commas, and the channels named as a LabVIEW user
    names them, the angle in degrees. Expected: time ``X0 + k Delta_X`` (the segment header's
    definition of the samples' times) to 1e-12 s, the positions equal to the bit, the angle to
    1e-15 relative (pi/180 each way), and the degrees reported."""
    csv = logs.read(REAL_RUN, "ip02")
    table = csv.assign(pendulum_angle_rad=np.degrees(csv.pendulum_angle_rad))
    path = _lvm(
        tmp_path / "run.lvm",
        table,
        x_columns="No",
        decimal=",",
        names=["Motor Voltage (V)", "Cart Position (m)", "Pendulum Angle (deg)"],
        h=0.01,
    )
    text = path.read_text()
    assert "\nX_Value" not in text and "0,0" in text
    path.write_text(text.replace("Motor Voltage (V)", "Voltage (V)"))
    got = logs.read(path, "ip02")
    t0 = csv.time_s.iloc[0]
    np.testing.assert_allclose(got.time_s, t0 + 0.01 * np.arange(len(csv)), rtol=0, atol=1e-12)
    assert (got.cart_position_m.to_numpy() == csv.cart_position_m.to_numpy()).all()
    np.testing.assert_allclose(got.pendulum_angle_rad, csv.pendulum_angle_rad, rtol=1e-15)
    said = got.attrs["units_converted"]["pendulum_angle_rad"]
    assert said == {"header": "Pendulum Angle (deg)", "factor": np.pi / 180}


@pytest.mark.parametrize("fmt", ["lvm", "mat"])
def test_identify_pendulum_reads_an_lvm_or_mat_file_as_its_csv(tmp_path, fmt):
    """The command line on the free swing as an LVM file, and as a MAT-file of named vectors
    (scipy's ``savemat``): expected the very JSON of the CSV (the same samples), but for the
    file's name."""
    free = pd.read_csv(FREE)
    if fmt == "lvm":
        path = _lvm(tmp_path / "free.lvm", free, h=0.005)
    else:
        from scipy.io import savemat

        path = tmp_path / "free.mat"
        savemat(path, {c: free[c].to_numpy() for c in free.columns})

    def identify(log):
        res = subprocess.run(
            [sys.executable, "-m", "coop", "identify", "pendulum", str(log), "--json"],
            capture_output=True,
            text=True,
            cwd=ROOT,
            timeout=120,
        )
        assert res.returncode == 0, res.stderr
        out = json.loads(res.stdout)
        out.pop("file", None)
        return out

    assert identify(path) == identify(FREE)


def test_what_is_not_an_lvm_file_of_one_time_column_is_refused_saying_so(tmp_path):
    """Expected one line each, naming the file: one X column per channel (``Multi``), a file
    header with no segment, a sample with more fields than the names line (naming the sample),
    and no X column with a ``Delta_X`` that is not a number."""
    table = pd.read_csv(FREE).iloc[:50]
    multi = _lvm(tmp_path / "multi.lvm", table, x_columns="Multi")
    with pytest.raises(InputError, match=r"multi\.lvm: X_Columns: expected One or No"):
        logs.read(multi, "pendulum")
    head = multi.read_text().split("\t\nChannels")[0]
    (tmp_path / "head.lvm").write_text(head + "\n")
    with pytest.raises(InputError, match=r"head\.lvm: expected an LVM file header and a segment"):
        logs.read(tmp_path / "head.lvm", "pendulum")
    long_row = _lvm(tmp_path / "long.lvm", table)
    long_row.write_text(long_row.read_text() + "0.5\t0.1\t0.2\t0.3\n")
    with pytest.raises(InputError, match=r"long\.lvm: segment 1: .*4 fields in its sample 51, "):
        logs.read(long_row, "pendulum")
    bad = _lvm(tmp_path / "bad.lvm", table, x_columns="No")
    bad.write_text(bad.read_text().replace("Delta_X\t0.01", "Delta_X\tnone"))
    with pytest.raises(InputError, match=r"bad\.lvm: segment 1: Delta_X: expected a positive"):
        logs.read(bad, "pendulum")
