"""Identifying the active suspension from logs (issue: suspension identification).

Expected values: the ground truth is the thesis's suspension of eq. (3.33), as transcribed in
data/thesis-values.json (not read by the identification, which sees only the CSV columns), or
parameters drawn here. Tolerances: 3 % on every ratio the data determine, > 90 % deflection
fit on validation logs (the issue's requirements).
"""

import json
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

#: whole-log suspension fits, tens of seconds each: run by `make test-slow` (CI), not `make test`
pytestmark = pytest.mark.slow

from coop.errors import InputError
from coop.identification import logs
from coop.identification import suspension_fit
from coop.lab.virtual_suspension import Experiment, SuspensionLabConfig, VirtualSuspension
from coop.plants.suspension import SuspensionParameters

ROOT = Path(__file__).resolve().parents[2]
LOGS = ROOT / "data" / "suspension"
TRAIN = [LOGS / "road_chirp.csv", LOGS / "force_chirp.csv"]
VALIDATE = [LOGS / "validation_road_square.csv", LOGS / "validation_chirp_small.csv"]


def ratios(p: SuspensionParameters, gain: float) -> np.ndarray:
    return np.array([p.Ks / p.Ms, p.Kus / p.Mus, p.Bs / p.Ms, p.Bus / p.Mus, p.Mus / p.Ms, gain])


@pytest.fixture(scope="module")
def shipped_fit():
    return suspension_fit.identify_suspension(TRAIN, VALIDATE)


def test_round_trip_on_the_shipped_logs(shipped_fit, thesis):
    truth = SuspensionParameters(**thesis["chapter3_suspension"]["parameters"])
    got = ratios(shipped_fit.parameters, shipped_fit.force_gain)
    assert np.all(np.abs(got / ratios(truth, 1.0) - 1) <= 0.03), got / ratios(truth, 1.0) - 1
    assert shipped_fit.Ms_held == 2.45 and shipped_fit.to_dict()["Ms_held"] is True
    val = [f for f in shipped_fit.fits if f["role"] == "validate"]
    assert len(val) == 2 and all(f["deflection_percent"] > 90 for f in val), val
    # the modes come back too (the thesis's model: about 2.54 Hz and 9.15 Hz)
    ref = suspension_fit.modes(truth)
    for a, b in zip(shipped_fit.modes, ref):
        assert a["frequency_hz"] == pytest.approx(b["frequency_hz"], rel=0.01)


def test_amplitude_dependence_is_the_friction(shipped_fit, tmp_path):
    """With the bearings' Coulomb friction the linear part of the model fits the small-amplitude
    chirp worse than the large training runs; the same experiments on a frictionless rig fit
    alike."""
    by = {f["log"]: f["linear_deflection_percent"] for f in shipped_fit.fits}
    assert (
        by["validation_chirp_small.csv"] < min(by["road_chirp.csv"], by["force_chirp.csv"]) - 1.0
    )
    lab = VirtualSuspension(config=replace(SuspensionLabConfig(), friction_N=0.0), seed=5)
    small = Experiment(
        "small",
        "validate",
        10.0,
        road=dict(amplitude=0.75e-3, f0=1.5, f1=9.0),
        force=dict(amplitude=0.5, f0=3.0, f1=8.0),
    )
    path = logs.write(tmp_path / "small.csv", lab.experiment(small), "suspension", {})
    t, zr, zs, zus, F = suspension_fit.read_log(path)
    zs_hat, zus_hat = suspension_fit.simulate(SuspensionParameters(), 1.0, t, zr, F)
    assert suspension_fit.fit_percent(zs - zus, zs_hat - zus_hat) > 99.0


@pytest.mark.slow
def test_other_parameters_and_a_reversed_actuator(tmp_path):
    """Logs from parameters drawn here, an actuator wired with the opposite sign and another
    gain, on the default rig: quantised, noisy sensors and the bearings' Coulomb friction
    (0.03 N). The identification starts from the nominal sheet and never sees the truth.
    Expected: every ratio within 3 % (the issue's requirement), the friction within 10 % of the
    rig's 0.03 N; and the linear model alone (friction=False) is further off on the damping,
    which is the bias the friction term removes."""
    rng = np.random.default_rng(7)
    truth = SuspensionParameters(
        Ms=2.45,
        Mus=1.0 * rng.uniform(0.8, 1.2),
        Ks=900 * rng.uniform(0.7, 1.3),
        Kus=2300 * rng.uniform(0.7, 1.3),
        Bs=7.5 * rng.uniform(0.7, 1.3),
        Bus=5.0 * rng.uniform(0.7, 1.3),
    )
    gain = -1.25
    config = replace(SuspensionLabConfig(), force_gain=gain)
    assert config.friction_N == 0.03
    lab = VirtualSuspension(truth, config, seed=11)
    runs = [
        Experiment(
            "a",
            "train",
            20.0,
            road=dict(amplitude=5e-3, f0=1.0, f1=10.0),
            force=dict(amplitude=1.5, f0=0.7, f1=12.0),
        ),
        Experiment(
            "b",
            "train",
            20.0,
            road=dict(amplitude=1e-3, f0=2.0, f1=6.0),
            force=dict(amplitude=5.0, f0=1.0, f1=15.0),
        ),
    ]
    paths = [
        logs.write(tmp_path / f"{e.name}.csv", lab.experiment(e), "suspension", {}) for e in runs
    ]
    fit = suspension_fit.identify_suspension(paths)
    assert fit.model == "friction", fit.selection  # chosen on held-out blocks
    err = ratios(fit.parameters, fit.force_gain) / ratios(truth, gain) - 1
    assert np.all(np.abs(err) <= 0.03), err
    assert fit.friction_N == pytest.approx(0.03, rel=0.1)
    linear = suspension_fit.identify_suspension(paths, friction=False)
    err_linear = ratios(linear.parameters, linear.force_gain) / ratios(truth, gain) - 1
    assert linear.friction_N == 0.0 and "friction_N" not in linear.confidence95
    assert np.max(np.abs(err_linear[2:4])) > 2 * np.max(np.abs(err[2:4])), (err_linear, err)


def test_friction_direction_follows_the_relative_velocity():
    """d(t) = tanh(v / v0) of the filtered relative velocity: for a 2 Hz relative motion of
    5 mm amplitude (peak speed 63 mm/s, far above v0 = 2 mm/s) it is the sign of the analytic
    velocity cos(2 pi 2 t) away from its zeros, through 1 um encoder steps."""
    t = np.arange(0, 4, 0.002)
    rel = 5e-3 * np.sin(2 * np.pi * 2 * t)
    zs = np.round(rel / 1e-6) * 1e-6
    d = suspension_fit.friction_direction(t, zs, np.zeros_like(t))
    v = np.cos(2 * np.pi * 2 * t)
    away = (np.abs(v) > 0.2) & (t > 0.1) & (t < 3.9)
    assert np.all(np.sign(d[away]) == np.sign(v[away]))
    assert np.all(np.abs(d[away]) > 0.99)


def _write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_bad_logs_are_refused_naming_the_file(tmp_path):
    t = np.arange(0, 5, 0.002)
    rows = "\n".join(f"{x:.6f},0,0,0,0" for x in t)
    head = "time_s,road_m,sprung_m,unsprung_m,force_N\n"
    with pytest.raises(InputError, match="column force_N"):
        suspension_fit.read_log(
            _write(tmp_path, "a.csv", "time_s,road_m,sprung_m,unsprung_m\n0,0,0,0\n")
        )
    uneven = "\n".join(f"{x:.6f},0,0,0,0" for x in np.sort(np.r_[t, 0.0031]))
    with pytest.raises(InputError, match="uniform"):
        suspension_fit.read_log(_write(tmp_path, "b.csv", head + uneven))
    with pytest.raises(InputError, match="c.csv"):
        suspension_fit.read_log(
            _write(
                tmp_path, "c.csv", head + rows.replace("0.002000,0,0,0,0", "0.002000,nan,0,0,0")
            )
        )
    moving = "\n".join(f"{x:.6f},0,{np.sin(x):.6f},{np.cos(x):.6f},{x:.3f}" for x in t[:200])
    short = _write(tmp_path, "d.csv", head + moving)
    with pytest.raises(InputError, match="three periods"):
        suspension_fit.identify_suspension([short])
    with pytest.raises(InputError, match="Ms"):
        suspension_fit.identify_suspension(TRAIN, Ms=0.0)


def test_cli_json_and_one_line_errors(tmp_path, coop_command):
    # the JSON contract's command (both validation logs), run once for both tests
    contract = json.loads((ROOT / "tests" / "cli" / "json_contract.json").read_text())
    res = coop_command(contract["identify-suspension"]["argv"])
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert set(out["parameters"]) == {"Ms", "Mus", "Ks", "Kus", "Bs", "Bus", "force_gain"}
    assert 0.0 < out["friction_N"] < 0.1  # the rig's 0.03 N, fitted beside the linear model
    freqs = [m["frequency_hz"] for m in out["modes"]]
    assert freqs == sorted(freqs) and {"frequency_hz", "damping"} == set(out["modes"][0])
    assert [f["role"] for f in out["fit"]] == ["train", "train", "validate", "validate"]
    assert {
        "log",
        "role",
        "deflection_percent",
        "tyre_percent",
        "linear_deflection_percent",
        "linear_tyre_percent",
    } <= set(out["fit"][0])
    assert out["model"] in ("friction", "linear") and "held_out_percent" in out["selection"]
    bad = _write(tmp_path, "bad.csv", "time_s,road_m\n0,0\n")
    res = subprocess.run(
        [sys.executable, "-m", "coop", "identify", "suspension", str(bad)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=600,
    )
    assert res.returncode == 2 and res.stderr.strip().count("\n") == 0 and "bad.csv" in res.stderr


def test_deflection_response_against_the_thesis_form_and_statics():
    """Two independent routes to |(zs - zus)/F|: the identification's state form and the
    thesis's eq. (3.31) form (coop.plants.suspension.matrices, deflection state x1). At DC,
    the sprung mass's statics give Ks (zs - zus) = gain F, so the magnitude is |gain| / Ks."""
    from coop.plants.suspension import matrices

    p = SuspensionParameters()
    f = np.array([0.5, 1.7, 3.0, 9.0])
    A, B, _ = matrices(p)
    direct = [abs(np.linalg.solve(2j * np.pi * fi * np.eye(4) - A, -1.5 * B[:, 0])[0]) for fi in f]
    assert np.allclose(suspension_fit.deflection_response(p, -1.5, f), direct, rtol=1e-10)
    assert suspension_fit.deflection_response(p, -1.5, [1e-7])[0] == pytest.approx(
        1.5 / p.Ks, rel=1e-6
    )


def test_a_long_log_is_fitted_on_spread_windows_and_scored_whole(tmp_path, thesis):
    """A 120 s log of the virtual rig at 500 Hz (60,001 samples, twice MAX_FIT_SAMPLES): the fit
    simulates FIT_WINDOWS windows of 15 s spread over it (fitted_s 60 s) instead of the whole
    log, so its time stops growing with the log's length (18 s against 74 s whole, by hand).
    Expected, before the run: every ratio within 3 % of the rig's truth (the issue's
    requirement; by hand the whole-log fit and the windows' both came within 0.4 %), and the
    scores, taken on the whole log, above 99 %."""
    truth = SuspensionParameters(**thesis["chapter3_suspension"]["parameters"])
    lab = VirtualSuspension(seed=3)
    run = Experiment(
        "long",
        "train",
        120.0,
        road=dict(amplitude=3e-3, f0=0.5, f1=12.0),
        force=dict(amplitude=3.0, f0=0.7, f1=15.0),
    )
    path = logs.write(tmp_path / "long.csv", lab.experiment(run), "suspension", {})
    fit = suspension_fit.identify_suspension([path], starts=1)
    (row,) = fit.fits
    windows = suspension_fit.FIT_WINDOWS
    size = suspension_fit.MAX_FIT_SAMPLES // windows
    assert row["fitted_s"] == pytest.approx(windows * (size - 1) * 0.002)
    err = ratios(fit.parameters, fit.force_gain) / ratios(truth, 1.0) - 1
    assert np.all(np.abs(err) <= 0.03), err
    assert row["deflection_percent"] > 99 and row["tyre_percent"] > 99, row


def test_a_long_stretchs_offsets_are_fitted_chunk_by_chunk_as_if_whole(monkeypatch):
    """The whole-log scores of a long log estimate its initial state, offsets and drifts from
    normal equations summed over chunks of samples (memory: a 37-minute log at 500 Hz peaked at
    579 MB with the basis formed whole, 321 MB chunked; ``benchmarks/long_logs.py``). Expected:
    an identity, the same least-squares problem summed in parts, so a 30 s log cut into four
    chunks gives the response of one chunk to round-off (1e-9 of the plates' travel; the chunks'
    free responses start from Ad^4096, one power for each)."""
    data = suspension_fit.read_log(ROOT / "data" / "suspension" / "road_chirp.csv")
    seg = suspension_fit._segment("road_chirp.csv", data)
    theta = np.r_[np.log([2.0, 900.0, 2300.0, 7.5, 5.0]), 1.0, 0.05, 0.03]
    whole = suspension_fit._response(seg, theta, 2.45, offsets=True)
    monkeypatch.setattr(suspension_fit, "OFFSET_CHUNK", 4096)
    assert seg.t.size > 3 * 4096
    chunked = suspension_fit._response(seg, theta, 2.45, offsets=True)
    for a, b in zip(whole, chunked):
        assert np.max(np.abs(a - b)) <= 1e-9 * np.ptp(a)


def test_a_log_with_gaps_is_predicted_stretch_by_stretch(shipped_fit, tmp_path):
    """``SuspensionFit.predict`` on a held-out log with three empty rows in its middle (a logger
    that missed a read). Expected: one value per data row; NaN on the three rows; on each
    stretch, exactly what the prediction of that stretch written as a log of its own gives
    (an identity: the same arrays, initial state and offsets); on the log without the gap, the
    prediction has the log's length and no NaN."""
    logs_dir = ROOT / "data" / "suspension"
    fit = shipped_fit
    whole = pd.read_csv(logs_dir / "validation_road_square.csv")
    mid = len(whole) // 2
    gappy = whole.astype(object)
    gappy.iloc[mid : mid + 3, 1:] = None
    gappy.to_csv(tmp_path / "gappy.csv", index=False)
    whole.iloc[:mid].to_csv(tmp_path / "first.csv", index=False)
    whole.iloc[mid + 3 :].to_csv(tmp_path / "second.csv", index=False)
    zs, zus = fit.predict(tmp_path / "gappy.csv")
    assert zs.shape == zus.shape == (len(whole),)
    assert np.isnan(zs[mid : mid + 3]).all() and np.isnan(zus[mid : mid + 3]).all()
    for part, rows in (("first.csv", slice(0, mid)), ("second.csv", slice(mid + 3, None))):
        alone = fit.predict(tmp_path / part)
        np.testing.assert_allclose(zs[rows], alone[0], rtol=0, atol=1e-12)
        np.testing.assert_allclose(zus[rows], alone[1], rtol=0, atol=1e-12)
    plain = fit.predict(logs_dir / "validation_road_square.csv")[0]
    assert plain.shape == (len(whole),) and np.isfinite(plain).all()
