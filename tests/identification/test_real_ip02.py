"""The IP02 identified from real closed-loop logs (data/real/ip02_dfki) and from any run.

Kinds of evidence, as the book labels them:
- the targets on a held-out real run are the issue's (issue 21), written before the fit existed:
  the run that trains is named in each test; the other shipped run is held out;
- the converter's voltage map is checked against an identity the thesis's eqs. (3.4)-(3.5)
  demand (``Aeq V - Beq_emf xdot = F`` for the map the source used);
- the virtual lab's square wave is a round trip through our own synthetic data.
"""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from coop.errors import ImplausibleModel, InputError
from coop.identification import cart_pendulum as cp
from coop.identification import logs
from coop.plants import ip02

ROOT = Path(__file__).resolve().parents[2]
REAL = ROOT / "data" / "real" / "ip02_dfki"
RUNS = ("167332dirtran.csv", "167332rtcdist.csv")


def _convert_module():
    import importlib.util

    spec = importlib.util.spec_from_file_location("ip02_dfki_convert", REAL / "convert.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def fits():
    """Each shipped run fitted alone, scored on the other: {training run: fit}."""
    runs = {name: cp.read_run(REAL / "converted" / name) for name in RUNS}
    return {
        name: cp.identify_cart_pendulum([runs[name]], [runs[other]])
        for name, other in zip(RUNS, RUNS[::-1])
    }


def test_shipped_raw_files_are_the_published_ones_with_their_licence():
    side = json.loads((REAL / "converted" / "167332dirtran.json").read_text())
    for name in RUNS:
        recorded = json.loads((REAL / "converted" / name.replace(".csv", ".json")).read_text())[
            "source"
        ]["sha256"]
        assert logs.sha256(REAL / name) == recorded
    assert "BSD 3-Clause" in (REAL / "LICENSE").read_text()
    assert side["source"]["commit"] == "fb4dbdd855ae4b8ba6c3f0a596ff40b3d6d51935"
    assert side["sheet"] == "sheet-medium"


def test_converter_regenerates_the_shipped_logs_byte_for_byte(tmp_path):
    convert = _convert_module()
    for name in RUNS:
        out = convert.convert(REAL / name, tmp_path)
        assert out.read_bytes() == (REAL / "converted" / name).read_bytes()


def test_voltage_map_is_the_identity_that_eqs_3_4_and_3_5_demand():
    """Identity: with eta = 1, Aeq V - (Beq - Bc) xdot = F for the source's map (eqs. 3.4-3.5)."""
    convert = _convert_module()
    m = convert.MAP
    lumped = ip02.lumped_constants(
        0.94,
        3.9e-7,
        m["Kg"],
        m["r_mp_m"],
        m["Kt_N_m_per_A"],
        m["Km_V_s_per_rad"],
        m["Rm_ohm"],
        1.0,
        1.0,
    )
    F, v = np.array([-6.0, 0.0, 2.5, 6.0]), np.array([0.3, -0.7, 0.0, 1.1])
    np.testing.assert_allclose(
        lumped.Aeq * convert.voltage(F, v) - lumped.Beq_motor * v, F, rtol=1e-12, atol=1e-12
    )
    assert ip02.parameter_set("sheet-medium").Aeq == pytest.approx(lumped.Aeq, rel=1e-12)


def test_converter_takes_any_run_in_the_published_format_and_refuses_others(tmp_path):
    """Another run of the rig in the same format: a time-shifted, shortened copy of a shipped one;
    a raw file that is not in the format stops with exit 2 and one line naming the column."""
    raw = pd.read_csv(REAL / "167332rtcdist.csv").iloc[50:400].copy()
    raw["time"] -= raw["time"].iloc[0]
    raw.to_csv(tmp_path / "other_run.csv", index=False)
    res = subprocess.run(
        [
            sys.executable,
            str(REAL / "convert.py"),
            str(tmp_path / "other_run.csv"),
            "--out",
            str(tmp_path / "out"),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 0, res.stderr
    run = cp.read_run(tmp_path / "out" / "other_run.csv")
    assert run.sheet == "sheet-medium" and run.t.size == 350
    raw.drop(columns=["force"]).to_csv(tmp_path / "no_force.csv", index=False)
    res = subprocess.run(
        [
            sys.executable,
            str(REAL / "convert.py"),
            str(tmp_path / "no_force.csv"),
            "--out",
            str(tmp_path / "out"),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 2
    assert res.stderr.strip().count("\n") == 0 and "column force" in res.stderr


def test_loader_refuses_jumps_that_are_not_a_wrap_and_uneven_sampling(tmp_path):
    df = pd.read_csv(REAL / "converted" / "167332dirtran.csv")
    glitch = df.copy()
    glitch.loc[300, "pendulum_angle_rad"] += 4.0  # not within WRAP_MOTION_RAD of a turn
    glitch.to_csv(tmp_path / "glitch.csv", index=False)
    with pytest.raises(InputError, match="unwrapped.*at data row 301"):
        cp.read_run(tmp_path / "glitch.csv")
    uneven = df.copy()
    uneven.loc[100:, "time_s"] += 0.5
    uneven.to_csv(tmp_path / "uneven.csv", index=False)
    with pytest.raises(InputError, match="uniform sampling"):
        cp.read_run(tmp_path / "uneven.csv")
    df.iloc[:150].to_csv(tmp_path / "short.csv", index=False)
    with pytest.raises(InputError, match="at least 201 samples"):
        cp.read_run(tmp_path / "short.csv")


@pytest.mark.parametrize("fold", ["atan2", "modulo", "upright"])
def test_real_runs_logged_wrapped_to_one_turn_read_as_the_runs_shipped(tmp_path, fold):
    """The real swing-up run passes through upright (alpha = -pi) and, swinging up, through
    hanging: a logger's atan2 ((-pi, pi]) or modulo ([0, 2 pi)) folds it, and one that logs the
    angle from upright (theta = alpha + pi) folds it at hanging. Expected: the run read from the
    folded file has the shipped run's angle and angular velocity, to the 10 digits written (an
    identity: the unwrap adds whole turns, and the first sample is kept within pi of zero); the
    angle from upright reads as alpha + pi up to whole turns, for the fit's plausibility checks
    to refuse (the sign and offset tests above). Before this, all three were refused as
    'wrapped'."""
    df = pd.read_csv(REAL / "converted" / "167332dirtran.csv")
    alpha = df.pendulum_angle_rad.to_numpy()
    folded = {
        "atan2": np.angle(np.exp(1j * alpha)),
        "modulo": np.mod(alpha, 2 * math.pi),
        "upright": np.angle(np.exp(1j * (alpha + math.pi))),
    }[fold]
    assert (np.abs(np.diff(folded)) > 3).any()  # the fold made jumps
    df.assign(pendulum_angle_rad=folded).to_csv(
        tmp_path / "run.csv", index=False, float_format="%.10f"
    )
    run, shipped = cp.read_run(tmp_path / "run.csv"), cp.read_run(REAL / "converted" / RUNS[0])
    if fold == "upright":
        turns = (run.alpha - shipped.alpha - math.pi) / (2 * math.pi)
        assert np.allclose(turns, np.round(turns[0]), rtol=0, atol=1e-9)
    else:
        assert np.allclose(run.alpha, shipped.alpha, rtol=0, atol=1e-9)
    assert np.allclose(run.omega, shipped.omega, rtol=0, atol=1e-6)
    said = logs.read(tmp_path / "run.csv", "ip02").attrs["units_converted"]
    assert said == {
        "pendulum_angle_rad": {
            "header": "pendulum_angle_rad",
            "factor": 1.0,
            "from": logs.UNWRAPPED,
        }
    }


def test_a_run_whose_cart_or_voltage_was_not_logged_is_refused_naming_the_column(tmp_path):
    """The real run with its cart position constant (an encoder not logged, or the cart locked)
    while the pendulum swings: refused naming the column, where before it fitted (Mp 0.71 kg,
    exit 0). With its voltage constant in every training log, eqs. (3.1)-(3.2) are homogeneous
    in the combinations (any common scale of M, Beq, Fc, Mp lp, J, Bp fits: an identity of the
    equations), so the fit cannot be; refused naming voltage_V, where before it fitted (Mp
    1.1 kg, exit 0). A constant voltage in one run beside a driven one is accepted."""
    df = pd.read_csv(REAL / "converted" / "167332dirtran.csv")
    df.assign(cart_position_m=0.01).to_csv(tmp_path / "nocart.csv", index=False)
    with pytest.raises(InputError, match="cart_position_m.*cart's position is constant"):
        cp.read_run(tmp_path / "nocart.csv")
    df.assign(voltage_V=0.0).to_csv(tmp_path / "novolts.csv", index=False)
    with pytest.raises(InputError, match="voltage_V: .* a constant 0 V in every one"):
        cp.identify_cart_pendulum([tmp_path / "novolts.csv"], sheet="sheet-medium")
    fit = cp.identify_cart_pendulum(
        [tmp_path / "novolts.csv", REAL / "converted" / "167332rtcdist.csv"],
        sheet="sheet-medium",
    )
    assert len(fit.fits) == 2


def test_a_run_that_starts_at_rest_is_scored_where_its_fit_is_defined(fits, tmp_path):
    """Real data, edited: the held-out run preceded by 2.5 s with the rig at rest (as a logger
    started before the controller logs it). Expected before the run: no error; the 2 s free
    simulation, all at rest, has no defined fit (``None``); the 0.1 s predicted change, whose
    windows over the rest are zero on both sides, scores within 1 point of the unedited run's.
    A run in which nothing moves is refused, naming the file."""
    df = pd.read_csv(REAL / "converted" / RUNS[1])
    h = float(np.median(np.diff(df.time_s)))
    rest = pd.DataFrame({c: np.zeros(250) for c in df.columns})
    rest["time_s"] = df.time_s.iloc[0] + h * np.arange(250)
    late = df.assign(time_s=df.time_s + 250 * h)
    pd.concat([rest, late]).to_csv(tmp_path / "rest_first.csv", index=False)
    fit = cp.identify_cart_pendulum([REAL / "converted" / RUNS[0]], [tmp_path / "rest_first.csv"])
    row = next(r for r in fit.fits if r["role"] == "validate")
    plain = next(r for r in fits[RUNS[0]].fits if r["role"] == "validate")
    assert row["x_sim_percent"] is None and row["theta_sim_percent"] is None, row
    for key in ("x_ahead_percent", "theta_ahead_percent"):
        assert abs(row[key] - plain[key]) < 1.0, (key, row[key], plain[key])
    still = df.assign(cart_position_m=0.0, pendulum_angle_rad=0.0)
    still.to_csv(tmp_path / "still.csv", index=False)
    with pytest.raises(InputError, match="still.csv.*neither the cart nor the pendulum moves"):
        cp.read_run(tmp_path / "still.csv")


def test_a_log_without_its_sidecar_says_which_sheet_it_fell_back_to(tmp_path):
    """Real data: the copy of a run without its sidecar falls back to quanser-sheet, whose long
    pendulum's lp is not this rig's; expected: the refusal says where lp came from and how to
    name the rig's sheet, and naming it fits."""
    (tmp_path / RUNS[0]).write_bytes((REAL / "converted" / RUNS[0]).read_bytes())
    with pytest.raises(ImplausibleModel, match="from the sheet quanser-sheet.*--sheet"):
        cp.identify_cart_pendulum([tmp_path / RUNS[0]])
    assert cp.identify_cart_pendulum([tmp_path / RUNS[0]], sheet="sheet-medium").parameters.Jp > 0


@pytest.mark.parametrize("train", RUNS)
def test_held_out_real_run_meets_the_issue_targets(fits, train):
    """Real data; targets of issue 21: theta >= 95 % and x >= 90 % over the 2 s simulation,
    theta >= 97 % and x >= 90 % on the 0.1 s change, both baselines beaten on every score."""
    fit = fits[train]
    row = next(r for r in fit.fits if r["role"] == "validate")
    assert row["log"] != train
    assert row["theta_sim_percent"] >= 95.0 and row["x_sim_percent"] >= 90.0, row
    assert row["theta_ahead_percent"] >= 97.0 and row["x_ahead_percent"] >= 90.0, row
    for baseline in ("sheet", "extrapolation"):
        other = next(r for r in fit.baselines[baseline] if r["log"] == row["log"])
        for key in (
            "x_sim_percent",
            "theta_sim_percent",
            "x_ahead_percent",
            "theta_ahead_percent",
        ):
            assert row[key] > other[key], (baseline, key, row[key], other[key])


def test_natural_frequency_agrees_with_the_held_out_run_to_2_percent(fits):
    """Real data: the frequency from one run against the frequency the other run shows alone."""
    a, b = (fits[name].natural_frequency_rad_s for name in RUNS)
    assert a == pytest.approx(b, rel=0.02)
    assert 6.4 < a < 7.2  # the sheet's 6.52 rad/s, the issue's measured 6.8


def test_what_the_real_logs_say_about_the_sheet():
    """Real data, against the issue's account of a careful fit: the mass within 2 % of the sheet,
    the damping well below it, the coupling Mp lp about 2.2 times the sheet's; and the pendulum
    equation alone consistent with gravity (``Mp lp / J = omega_n^2 / g`` holds by construction
    of the model, so the check is on the cart equation's coupling)."""
    fit = cp.identify_cart_pendulum([REAL / "converted" / name for name in RUNS])
    sheet = cp.Combinations.of(ip02.parameter_set("sheet-medium"))
    c = fit.combinations
    assert c.M == pytest.approx(sheet.M, rel=0.02)
    assert c.Beq < 0.8 * sheet.Beq
    assert 1.9 < c.Mp_lp / sheet.Mp_lp < 2.5
    p = fit.parameters
    assert p.lp == 0.1778 and p.Jp > 0 and p.Meq > 0 and p.Bp >= 0 and fit.coulomb_N > 0


def test_holding_the_sheets_mass_is_refused_as_impossible():
    """With Mp held at the sheet's 0.127 kg, the identified coupling puts lp beyond the pendulum's
    length and Jp below zero: refused, naming Jp."""
    with pytest.raises(ImplausibleModel, match="Jp came out"):
        cp.identify_cart_pendulum([REAL / "converted" / RUNS[0]], hold="Mp")


@pytest.mark.slow
def test_round_trip_through_the_virtual_labs_square_wave():
    """Round trip: the virtual lab's truth is the thesis's identified set (with Coulomb friction on
    cart and pivot, quantised sensors); with Aeq held at its truth the combinations come back."""
    fit = cp.identify_cart_pendulum(
        [ROOT / "data" / "ip02" / "validation_square_1.5Hz_4V.csv"], sheet="identified"
    )
    truth = cp.Combinations.of(ip02.parameter_set("identified"))
    c = fit.combinations
    assert c.M == pytest.approx(truth.M, rel=0.02)
    assert c.Mp_lp == pytest.approx(truth.Mp_lp, rel=0.05)
    assert c.J == pytest.approx(truth.J, rel=0.05)
    assert fit.natural_frequency_rad_s == pytest.approx(truth.natural_frequency(9.81), rel=0.005)


def test_fit_windows_are_spaced_in_time_and_capped_so_memory_is_bounded():
    """The module's contract (WINDOW_SPACING_S, MAX_WINDOWS): the shipped 100 Hz run uses a
    window at every sample (so its fit is the one the issue's targets were met with); the virtual
    lab's 1 kHz run starts one every 10 samples; a run of 200 s at 1 kHz gets at most
    MAX_WINDOWS. Before, every sample started a window: a 16 s log at 1 kHz took 2.8 GB
    (benchmarks/long_logs.py measures the time and memory)."""
    real = cp.read_run(REAL / "converted" / RUNS[0])
    k = cp._steps(cp.FIT_HORIZON_S, real.h)
    assert cp._windows(real, k)[0].shape[1] == real.t.size - k
    fast = cp.read_run(ROOT / "data" / "ip02" / "validation_square_1.5Hz_4V.csv")
    k = cp._steps(cp.FIT_HORIZON_S, fast.h)
    assert cp._windows(fast, k)[0].shape[1] == len(range(0, fast.t.size - k, 10))
    n = 200_001
    zeros = np.zeros(n)
    long = cp.Run("long", fast.h, fast.h * np.arange(n), zeros, zeros, zeros, zeros, zeros)
    assert cp._windows(long, k)[0].shape[1] <= cp.MAX_WINDOWS


@pytest.mark.parametrize(
    "change, code, words",
    [
        ("mm", 1, "came out"),
        ("angle_sign", 1, "came out"),
        ("degrees", 2, "unwrapped angle in radians"),
    ],
)
def test_wrong_units_and_signs_give_one_line_and_no_model(tmp_path, change, code, words):
    df = pd.read_csv(REAL / "converted" / "167332dirtran.csv")
    if change == "mm":
        df["cart_position_m"] *= 1000
    elif change == "angle_sign":
        df["pendulum_angle_rad"] *= -1
    else:
        df["pendulum_angle_rad"] = np.degrees(df["pendulum_angle_rad"])
    df.to_csv(tmp_path / "log.csv", index=False)
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "coop",
            "identify",
            "ip02",
            str(tmp_path / "log.csv"),
            "--sheet",
            "sheet-medium",
            "--json",
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
    )
    assert res.returncode == code, res.stderr
    assert res.stdout == "" and res.stderr.count("\n") == 1 and words in res.stderr
