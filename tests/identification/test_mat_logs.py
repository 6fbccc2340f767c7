"""Logs saved by MATLAB (MAT-files of named signals) read as the CSV logs they hold.

Kinds of evidence: the round trips write the shipped CSV logs' columns into MAT-files with
scipy's ``savemat`` (our own data, through another writer) and expect the very same values
back, bit for bit (a MAT-file stores doubles exactly); the refusals are of files built to
hold what a rig's MATLAB leaves that is not named signals, each expected to say what it holds.
"""

import struct
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
from scipy.io import savemat

from coop.errors import InputError
from coop.identification import logs, mat_logs

ROOT = Path(__file__).resolve().parents[2]
REAL_RUN = ROOT / "data" / "real" / "ip02_dfki" / "converted" / "167332dirtran.csv"
FREE = ROOT / "data" / "ip02" / "pendulum_free.csv"


@pytest.mark.parametrize(
    "layout",
    ["vectors", "compressed", "version-4", "one-struct", "column-vectors", "other-names"],
)
def test_a_real_run_saved_as_a_mat_file_reads_as_its_csv(tmp_path, layout):
    """The real IP02 run saved by ``savemat`` as named vectors (version 5, compressed or not;
    version 4; as the fields of one struct; as column vectors, with a gain vector beside them;
    with CamelCase names and the angle in degrees). Expected: the CSV's columns, equal to the
    last bit (the degrees to 1e-15 relative: one multiplication by pi/180 each way), and the
    degrees reported as converted."""
    csv = logs.read(REAL_RUN, "ip02")
    columns = {c: csv[c].to_numpy() for c in csv.columns}
    path = tmp_path / "run.mat"
    if layout == "one-struct":
        savemat(path, {"run": columns})
    elif layout == "column-vectors":
        savemat(path, {**{c: v[:, None] for c, v in columns.items()}, "K": np.ones(4)})
    elif layout == "other-names":
        savemat(
            path,
            {
                "Time_s": columns["time_s"],
                "MotorVoltage_V": columns["voltage_V"],  # not voltage: refused below
                "CartPosition_m": columns["cart_position_m"],
                "PendulumAngle_deg": np.degrees(columns["pendulum_angle_rad"]),
            },
        )
        with pytest.raises(InputError, match=r"column voltage_V: expected present.*MotorVol"):
            logs.read(path, "ip02")
        columns["Voltage_V"] = columns.pop("voltage_V")
        savemat(
            path,
            {
                "Time_s": columns["time_s"],
                "Voltage_V": columns["Voltage_V"],
                "CartPosition_m": columns["cart_position_m"],
                "PendulumAngle_deg": np.degrees(columns["pendulum_angle_rad"]),
            },
        )
    else:
        savemat(
            path,
            columns,
            format="4" if layout == "version-4" else "5",
            do_compression=layout == "compressed",
        )
    got = logs.read(path, "ip02")
    assert list(got.columns) == list(csv.columns)
    exact = [c for c in csv.columns if not (layout == "other-names" and c.startswith("pend"))]
    assert (got[exact].to_numpy() == csv[exact].to_numpy()).all()
    np.testing.assert_allclose(got.pendulum_angle_rad, csv.pendulum_angle_rad, rtol=1e-15)
    if layout == "other-names":
        said = got.attrs["units_converted"]["pendulum_angle_rad"]
        assert said["header"] == "PendulumAngle_deg" and said["factor"] == np.pi / 180


def _refusal(tmp_path, variables, **kw):
    savemat(tmp_path / "run.mat", variables, **kw)
    with pytest.raises(InputError) as exc:
        logs.read(tmp_path / "run.mat", "pendulum")
    return str(exc.value)


def test_what_is_not_named_signals_is_refused_saying_what_the_file_holds(tmp_path):
    """Expected one line each, naming the file and what it holds: QUARC's To File matrix (time
    in its first row, no names), a Simulink structure with time, signals of two lengths, and
    text alone; a version 7.3 file (HDF5) is refused saying how to save it."""
    t = 0.01 * np.arange(100)
    quarc = _refusal(tmp_path, {"data": np.vstack([t, np.sin(t)])})
    assert "a matrix 'data' of 2 x 100 without names" in quarc and "To File" in quarc
    sim = {"time": t, "signals": {"values": np.sin(t)[:, None], "dimensions": 1}}
    simulink = _refusal(tmp_path, {"out": sim})
    assert "a Simulink structure with time, 'out'" in simulink
    uneven = _refusal(tmp_path, {"time_s": t, "pendulum_angle_rad": np.sin(t)[:-1]})
    assert uneven == (
        "run.mat: pendulum_angle_rad: expected one sample per row of every signal (time_s has "
        "100), got 99 samples"
    )
    complex_ = _refusal(tmp_path, {"time_s": t, "pendulum_angle_rad": np.sin(t) + 1j})
    assert complex_ == "run.mat: pendulum_angle_rad: expected real numbers, got complex values"
    text = _refusal(tmp_path, {"note": "a run"})
    assert "no vector of numbers (variables: note)" in text
    (tmp_path / "new.mat").write_bytes(b"MATLAB 7.3 MAT-file, Platform: GLNXA64" + bytes(600))
    with pytest.raises(InputError, match=r"version 7 or older, got version 7\.3 \(HDF5\)") as v73:
        logs.read(tmp_path / "new.mat", "pendulum")
    for said in (quarc, simulink, uneven, text, str(v73.value)):
        assert said.startswith(("run.mat", str(tmp_path))) and "\n" not in said


def test_a_mat_file_that_would_inflate_past_the_bound_is_refused_before_it_is_loaded(tmp_path):
    """A compressed MAT-file of 16 MB of zeros is a few kilobytes: expected refused against a
    1 MB bound, with at most a few MB allocated on the way (the inflation is counted in
    chunks, never held; loadmat would allocate all 16 MB first)."""
    savemat(tmp_path / "bomb.mat", {"time_s": np.zeros(2 << 20)}, do_compression=True)
    assert (tmp_path / "bomb.mat").stat().st_size < 1 << 16
    tracemalloc.start()
    with pytest.raises(InputError, match="at most 1 MB of data, got more, inflated"):
        mat_logs.read(tmp_path / "bomb.mat", 1 << 20)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 4 << 20, peak


def test_a_corrupt_mat_file_that_crashes_scipys_reader_is_one_line(tmp_path):
    """A data element whose type byte is not one of MAT's (found by fuzzing the readers: scipy
    1.17's loadmat ends the process with a segmentation fault on it). Expected: this process
    lives on, and the file is refused in one line saying its reader could not parse it."""
    t = 0.01 * np.arange(300)
    savemat(tmp_path / "run.mat", {"time_s": t, "pendulum_angle_rad": np.sin(t)})
    raw = bytearray((tmp_path / "run.mat").read_bytes())
    tag = struct.pack("<II", 9, 8 * t.size)  # miDOUBLE, 300 doubles: a vector's data
    at = raw.rindex(tag)
    raw[at] = 176  # a type MAT does not have
    (tmp_path / "run.mat").write_bytes(bytes(raw))
    with pytest.raises(InputError) as exc:
        logs.read(tmp_path / "run.mat", "pendulum")
    said = str(exc.value)
    assert said.startswith(f"{tmp_path / 'run.mat'}: expected a readable MAT-file, got ")
    assert "\n" not in said
