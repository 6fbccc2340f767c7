"""Logs with gaps (dropped samples, missing values) identified as the runs between them.

Kinds of evidence:
- an identity the method demands: the fit's prediction windows and velocity filter never reach
  across a gap, so a log split at its gap fits exactly as its two stretches given as two logs
  (real data, the shipped DFKI run, edited);
- the memory bound (MAX_WINDOWS per log) is the module's contract, checked on a synthetic log;
- refusals: a gap is not a licence for uneven sampling, and a log with no stretch long enough
  is one line naming the file.
"""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from coop.errors import InputError
from coop.identification import cart_pendulum as cp
from coop.identification import gaps, logs

ROOT = Path(__file__).resolve().parents[2]
REAL = ROOT / "data" / "real" / "ip02_dfki" / "converted"
RUN = REAL / "167332dirtran.csv"  # 518 rows at 100 Hz
OTHER = REAL / "167332rtcdist.csv"


def test_a_log_split_at_its_gap_fits_as_its_two_stretches_given_apart(tmp_path):
    """Rows 260-265 of the real run dropped (a logger that missed six deadlines). Expected
    before the run: two runs, rows 1-259 and 260-512 of the edited file (259 and 253 samples,
    each above the 201 a run needs), named by their rows; the fit equal, to 1e-9 relative, to
    the fit of the two stretches written as two files (identity: no window crosses the gap);
    the report lists both stretches and 6 rows fewer than the original."""
    df = pd.read_csv(RUN)
    df.drop(index=range(259, 265)).to_csv(tmp_path / "gap.csv", index=False)
    df.iloc[:259].to_csv(tmp_path / "first.csv", index=False)
    df.iloc[265:].to_csv(tmp_path / "second.csv", index=False)
    runs, report = cp.read_runs(tmp_path / "gap.csv")
    assert [r.name for r in runs] == ["gap.csv rows 1-259", "gap.csv rows 260-512"]
    assert report == {
        "rows": 512,
        "used": [[1, 259], [260, 512]],
        "left_out": [],
        "rows_left_out": 0,
        "restarts": [],
    }
    split = cp.identify_cart_pendulum([tmp_path / "gap.csv"], [OTHER], sheet="sheet-medium")
    apart = cp.identify_cart_pendulum(
        [tmp_path / "first.csv", tmp_path / "second.csv"], [OTHER], sheet="sheet-medium"
    )
    np.testing.assert_allclose(
        split.combinations.vector(), apart.combinations.vector(), rtol=1e-9, atol=1e-12
    )
    assert split.gaps == {"gap.csv": report} and apart.gaps == {}
    assert [r["log"] for r in split.fits][:2] == [r.name for r in runs]


@pytest.mark.parametrize("cell", ["", "NaN", "NA"])
def test_a_missing_value_splits_the_log_there(tmp_path, cell):
    """An empty, NaN or NA cell at data row 300 (a failed sensor read). Expected: the stretches
    rows 1-299 and 301-518, the row itself left out, and the same runs as the rows around it
    (the value is not interpolated)."""
    lines = RUN.read_text().splitlines()
    fields = lines[300].split(",")
    fields[2] = cell
    lines[300] = ",".join(fields)
    (tmp_path / "hole.csv").write_text("\n".join(lines) + "\n")
    runs, report = cp.read_runs(tmp_path / "hole.csv")
    assert report["used"] == [[1, 299], [301, 518]] and report["rows_left_out"] == 1
    whole = pd.read_csv(RUN)
    np.testing.assert_array_equal(runs[1].x, whole.cart_position_m.to_numpy()[300:])


def test_a_log_without_gaps_reads_as_one_run_unchanged():
    """The shipped run: one run named by the file, no report, the same arrays as read_run."""
    runs, report = cp.read_runs(RUN)
    one = cp.read_run(RUN)
    assert report == {} and [r.name for r in runs] == [RUN.name]
    np.testing.assert_array_equal(runs[0].state, one.state)


def test_stretches_too_short_are_left_out_with_the_reason_and_none_long_enough_is_refused(
    tmp_path,
):
    """A gap at row 150 leaves 150 samples before it: fewer than 201 (2 s at 100 Hz), so left
    out with that reason, the rest fitted. Gaps every 100 rows leave no stretch long enough:
    one line naming the file and the longest stretch, 100 samples and its 0.99 s at 10 ms."""
    df = pd.read_csv(RUN)
    df.drop(index=[150]).to_csv(tmp_path / "early.csv", index=False)
    runs, report = cp.read_runs(tmp_path / "early.csv")
    assert len(runs) == 1 and report["left_out"] == [
        {"rows": [1, 150], "reason": "fewer than the 201 samples of a run (2.0 s)"}
    ]
    df.drop(index=range(100, 518, 100)).to_csv(tmp_path / "holes.csv", index=False)
    with pytest.raises(
        InputError, match=r"holes.csv: time_s: .*gaps.* the longest 100 samples \(0.99 s"
    ):
        cp.read_runs(tmp_path / "holes.csv")


def test_a_gap_is_no_licence_for_uneven_sampling(tmp_path):
    """Steps shorter than the period (a clock that runs fast in one stretch) are no gap: the
    stretch is refused as not uniformly sampled, as a log without gaps is. A time that goes back
    across a missing row is still refused as not increasing."""
    df = pd.read_csv(RUN)
    df.loc[300:, "time_s"] = df.time_s[300] + 0.5 * (df.time_s[300:] - df.time_s[300])
    df.to_csv(tmp_path / "fast.csv", index=False)
    with pytest.raises(InputError, match="uniform sampling"):
        cp.read_runs(tmp_path / "fast.csv")
    df = pd.read_csv(RUN)
    df.loc[200, "voltage_V"] = np.nan
    df.loc[201, "time_s"] = df.time_s[199] - 0.001
    df.to_csv(tmp_path / "back.csv", index=False)
    with pytest.raises(InputError, match="strictly increasing time.*data row 202"):
        cp.read_runs(tmp_path / "back.csv")


def test_runs_logged_one_after_another_fit_as_the_runs_given_apart(tmp_path):
    """The two shipped real runs (518 and 503 rows at 100 Hz) written into one file, each on
    its own clock from 0 (a logger that appends a run to the file). Expected before the run:
    two runs, rows 1-518 and 519-1021, a restart at data row 519, nothing left out; the fit
    equal, to 1e-9 relative, to the two files' (identity: no window or filter crosses the
    restart). A clock's glitch (time back by 1 ms, not to before the middle of its run) is
    still refused, naming its row."""
    first, second = pd.read_csv(RUN), pd.read_csv(OTHER)
    pd.concat([first, second]).to_csv(tmp_path / "both.csv", index=False)
    runs, report = cp.read_runs(tmp_path / "both.csv")
    n = len(first)
    assert [r.name for r in runs] == [
        f"both.csv rows 1-{n}",
        f"both.csv rows {n + 1}-{n + len(second)}",
    ]
    assert report["restarts"] == [n + 1] and report["rows_left_out"] == 0
    one = cp.identify_cart_pendulum([tmp_path / "both.csv"], sheet="sheet-medium")
    two = cp.identify_cart_pendulum([RUN, OTHER], sheet="sheet-medium")
    np.testing.assert_allclose(
        one.combinations.vector(), two.combinations.vector(), rtol=1e-9, atol=1e-12
    )
    second.loc[0, "time_s"] = first.time_s.iloc[-1] - 0.001
    pd.concat([first, second.iloc[:1]]).to_csv(tmp_path / "glitch.csv", index=False)
    with pytest.raises(InputError, match=f"strictly increasing time.*data row {n + 1}"):
        cp.read_runs(tmp_path / "glitch.csv")


def test_logs_joined_with_cat_fit_as_the_logs_given_apart(tmp_path):
    """``cat first.csv second.csv``: the second header stands at data row 519. Expected: a gap
    there (the row left out), the second run from row 520 with its restart, the fit equal to
    the two files' to 1e-9 (identity). A reader that does not split (a car's step log) refuses
    it in one line naming the row and the likely cause."""
    (tmp_path / "cat.csv").write_text(RUN.read_text() + OTHER.read_text())
    runs, report = cp.read_runs(tmp_path / "cat.csv")
    assert report["used"] == [[1, 518], [520, 1022]] and report["restarts"] == [520]
    assert report["rows_left_out"] == 1
    one = cp.identify_cart_pendulum([tmp_path / "cat.csv"], sheet="sheet-medium")
    two = cp.identify_cart_pendulum([RUN, OTHER], sheet="sheet-medium")
    np.testing.assert_allclose(
        one.combinations.vector(), two.combinations.vector(), rtol=1e-9, atol=1e-12
    )
    preamble = "# rig: DFKI IP02\n# logged at 100 Hz\n"
    (tmp_path / "notes.csv").write_text(preamble + RUN.read_text() + preamble + OTHER.read_text())
    _, noted = cp.read_runs(tmp_path / "notes.csv")  # a second preamble is a gap as well
    assert noted["used"] == [[1, 518], [522, 1024]] and noted["rows_left_out"] == 3
    car = ROOT / "data" / "ip02" / "car_3.0V.csv"
    (tmp_path / "cars.csv").write_text(car.read_text() * 2)
    with pytest.raises(InputError, match="header or comment line again at data row 1857 .*joined"):
        logs.read(tmp_path / "cars.csv", "car")


def test_a_log_with_no_usable_stretch_says_why_its_longest_was_left_out(tmp_path):
    """The real run with a gap and its cart encoder not logged (the position constant): every
    stretch is long enough but unusable. Expected: one line naming the longest stretch and why
    it was left out (before: only its length, the reason lost)."""
    df = pd.read_csv(RUN).drop(index=range(259, 265)).assign(cart_position_m=0.0)
    df.to_csv(tmp_path / "nocart.csv", index=False)
    with pytest.raises(InputError, match=r"rows 1-259\), left out: the pendulum swings but the"):
        cp.read_runs(tmp_path / "nocart.csv")


def test_a_log_with_many_gaps_starts_at_most_max_windows(tmp_path):
    """Memory stays bounded: a 1 kHz log of 40 stretches of 3 s (120,000 samples) starts at
    most MAX_WINDOWS prediction windows over all its runs (+1 per run for rounding), as one run
    of that length does."""
    h, per = 1e-3, 3000
    t = np.concatenate([h * (np.arange(per) + i * (per + 5)) for i in range(40)])
    swing = np.sin(2 * np.pi * t)
    logs.write(
        tmp_path / "many.csv",
        {
            "time_s": t,
            "voltage_V": swing,
            "cart_position_m": 0.01 * swing,
            "pendulum_angle_rad": 0.1 * swing,
        },
        "ip02",
        {"rig": "synthetic"},
    )
    runs, report = cp.read_runs(tmp_path / "many.csv")
    assert len(runs) == 40 and report["rows_left_out"] == 0
    k = cp._steps(cp.FIT_HORIZON_S, h)
    assert sum(cp._windows(r, k)[0].shape[1] for r in runs) <= cp.MAX_WINDOWS + len(runs)


def test_the_library_reader_still_refuses_missing_values_by_default(tmp_path):
    """read_columns without ``missing`` (every other reader: car, pendulum, suspension,
    analyze --log) refuses a missing value naming its row, as before."""
    df = pd.read_csv(RUN)
    df.loc[10, "cart_position_m"] = np.nan
    df.to_csv(tmp_path / "hole.csv", index=False)
    with pytest.raises(InputError, match="missing value.*data row 11"):
        logs.read(tmp_path / "hole.csv", "ip02")
    assert (
        logs.read_columns(tmp_path / "hole.csv", logs.KINDS["ip02"], missing=True)[
            "cart_position_m"
        ]
        .isna()
        .sum()
        == 1
    )
    with pytest.raises(InputError, match="two consecutive rows"):
        gaps.stretches(pd.DataFrame({"time_s": [0.0, np.nan, 0.2]}), "x.csv")


def test_a_suspension_log_of_two_runs_on_their_own_clocks_reads_as_the_two(tmp_path):
    """The road chirp's first 10 s and its last 10 s, each with time from 0, one after the
    other in one file. Expected: the two stretches (rows 1-5000, 5001-10000) with the restart
    at data row 5001, their arrays those of the two halves read apart (identity: nothing is
    joined across the restart)."""
    from coop.identification import suspension_fit

    df = pd.read_csv(ROOT / "data" / "suspension" / "road_chirp.csv", comment="#")
    a, b = df.iloc[:5000].copy(), df.iloc[-5000:].copy()
    b["time_s"] -= b.time_s.iloc[0]
    pd.concat([a, b]).to_csv(tmp_path / "both.csv", index=False)
    b.to_csv(tmp_path / "second.csv", index=False)
    parts, report = suspension_fit.read_stretches(tmp_path / "both.csv", 1.0)
    assert report["used"] == [[1, 5000], [5001, 10000]] and report["restarts"] == [5001]
    [(_, second)], _ = suspension_fit.read_stretches(tmp_path / "second.csv", 1.0)
    for got, want in zip(parts[1][1], second):
        np.testing.assert_array_equal(got, want)


@pytest.mark.slow
def test_a_suspension_log_split_at_its_gap_fits_as_its_two_stretches(tmp_path):
    """The virtual rig's road chirp (30 s at 500 Hz) with 0.1 s dropped after 12 s. Expected
    before the run: two stretches (rows 1-6000 and 6001-14951), each fitted with its own
    initial state and offsets, so the fit equals, to 1e-9 relative, that of the two stretches
    written as two files (identity); the fit's rows name the stretches."""
    from coop.identification import suspension_fit

    df = pd.read_csv(ROOT / "data" / "suspension" / "road_chirp.csv", comment="#")
    df.drop(index=range(6000, 6050)).to_csv(tmp_path / "gap.csv", index=False)
    df.iloc[:6000].to_csv(tmp_path / "first.csv", index=False)
    df.iloc[6050:].to_csv(tmp_path / "second.csv", index=False)
    kw = dict(starts=1, friction=False, actuator_lag=False)
    split = suspension_fit.identify_suspension([tmp_path / "gap.csv"], **kw)
    apart = suspension_fit.identify_suspension(
        [tmp_path / "first.csv", tmp_path / "second.csv"], **kw
    )
    assert split.gaps["gap.csv"]["used"] == [[1, 6000], [6001, 14951]]
    assert [r["log"] for r in split.fits] == ["gap.csv rows 1-6000", "gap.csv rows 6001-14951"]
    got = split.to_dict()["parameters"]
    want = apart.to_dict()["parameters"]
    for key in want:
        assert got[key] == pytest.approx(want[key], rel=1e-9), key


@pytest.mark.slow
def test_a_suspension_log_with_gaps_fits_at_most_its_limit(tmp_path, monkeypatch):
    """Memory and time stay bounded: a log's stretches share its MAX_FIT_SAMPLES (here 12,000,
    24 s at 500 Hz) as a log without gaps is held to it. The road chirp with a sample dropped
    at rows 10,001 and 12,501: stretches of 10,000, 2,499 and 2,499 samples. Expected before
    the run: the first fitted whole (19.998 s), the second on the 2,000 samples left, as
    windows of at least 590 (3 periods of the lowest nominal mode, 2.54 Hz): 3 of 666 samples
    (3.99 s), the third not at all; all three scored. A second log without gaps (the force
    chirp, 15,000 samples) keeps its own limit: 4 windows of 3,000 (23.992 s), as before."""
    from coop.identification import suspension_fit

    monkeypatch.setattr(suspension_fit, "MAX_FIT_SAMPLES", 12_000)
    df = pd.read_csv(ROOT / "data" / "suspension" / "road_chirp.csv")
    df.iloc[:15000].drop(index=[10_000, 12_500]).to_csv(tmp_path / "cut.csv", index=False)
    other = ROOT / "data" / "suspension" / "force_chirp.csv"
    fit = suspension_fit.identify_suspension(
        [tmp_path / "cut.csv", other], starts=1, friction=False, actuator_lag=False
    )
    assert [r["fitted_s"] for r in fit.fits] == pytest.approx([19.998, 3.99, 0.0, 23.992])
    assert all(r["deflection_percent"] is not None for r in fit.fits)
