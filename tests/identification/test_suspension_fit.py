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
import pytest

from coop.errors import InputError
from coop.identification import logs
from coop.identification import suspension as ident
from coop.lab.suspension import Experiment, SuspensionLabConfig, VirtualSuspension
from coop.plants.suspension import SuspensionParameters

ROOT = Path(__file__).resolve().parents[2]
LOGS = ROOT / "data" / "suspension"
TRAIN = [LOGS / "road_chirp.csv", LOGS / "force_chirp.csv"]
VALIDATE = [LOGS / "validation_road_square.csv", LOGS / "validation_chirp_small.csv"]


def ratios(p: SuspensionParameters, gain: float) -> np.ndarray:
    return np.array([p.Ks / p.Ms, p.Kus / p.Mus, p.Bs / p.Ms, p.Bus / p.Mus, p.Mus / p.Ms, gain])


@pytest.fixture(scope="module")
def shipped_fit():
    return ident.identify_suspension(TRAIN, VALIDATE)


def test_round_trip_on_the_shipped_logs(shipped_fit, thesis):
    truth = SuspensionParameters(**thesis["chapter3_suspension"]["parameters"])
    got = ratios(shipped_fit.parameters, shipped_fit.force_gain)
    assert np.all(np.abs(got / ratios(truth, 1.0) - 1) <= 0.03), got / ratios(truth, 1.0) - 1
    assert shipped_fit.Ms_held == 2.45 and shipped_fit.to_dict()["Ms_held"] is True
    val = [f for f in shipped_fit.fits if f["role"] == "validate"]
    assert len(val) == 2 and all(f["deflection_percent"] > 90 for f in val), val
    # the modes come back too (the thesis's model: about 2.54 Hz and 9.15 Hz)
    ref = ident.modes(truth)
    for a, b in zip(shipped_fit.modes, ref):
        assert a["frequency_hz"] == pytest.approx(b["frequency_hz"], rel=0.01)


def test_amplitude_dependence_is_the_friction(shipped_fit, tmp_path):
    """With the bearings' Coulomb friction the small-amplitude chirp fits worse than the large
    training runs; the same experiments on a frictionless rig fit alike."""
    by = {f["log"]: f["deflection_percent"] for f in shipped_fit.fits}
    assert by["validation_chirp_small.csv"] < min(by["road_chirp.csv"], by["force_chirp.csv"]) - 1.0
    lab = VirtualSuspension(config=replace(SuspensionLabConfig(), friction_N=0.0), seed=5)
    small = Experiment("small", "validate", 10.0, road=dict(amplitude=0.75e-3, f0=1.5, f1=9.0),
                       force=dict(amplitude=0.5, f0=3.0, f1=8.0))
    path = logs.write(tmp_path / "small.csv", lab.experiment(small), "suspension", {})
    t, zr, zs, zus, F = ident.read_log(path)
    zs_hat, zus_hat = ident.simulate(SuspensionParameters(), 1.0, t, zr, F)
    assert ident.fit_percent(zs - zus, zs_hat - zus_hat) > 99.0


@pytest.mark.slow
def test_other_parameters_and_a_reversed_actuator(tmp_path):
    """Logs from parameters drawn here (and an actuator wired with the opposite sign and another
    gain), on a rig with quantised, noisy sensors but no bearing friction: the 3 % holds. The
    identification starts from the nominal sheet. (With the bearings' friction on, these drawn
    parameters put Bus/Mus about 10 % off: a known limit, stated in the issue note.)"""
    rng = np.random.default_rng(7)
    truth = SuspensionParameters(Ms=2.45, Mus=1.0 * rng.uniform(0.8, 1.2), Ks=900 * rng.uniform(0.7, 1.3),
                                 Kus=2300 * rng.uniform(0.7, 1.3), Bs=7.5 * rng.uniform(0.7, 1.3),
                                 Bus=5.0 * rng.uniform(0.7, 1.3))
    gain = -1.25
    lab = VirtualSuspension(truth, replace(SuspensionLabConfig(), force_gain=gain, friction_N=0.0), seed=11)
    runs = [Experiment("a", "train", 20.0, road=dict(amplitude=5e-3, f0=1.0, f1=10.0), force=dict(amplitude=1.5, f0=0.7, f1=12.0)),
            Experiment("b", "train", 20.0, road=dict(amplitude=1e-3, f0=2.0, f1=6.0), force=dict(amplitude=5.0, f0=1.0, f1=15.0))]
    paths = [logs.write(tmp_path / f"{e.name}.csv", lab.experiment(e), "suspension", {}) for e in runs]
    fit = ident.identify_suspension(paths)
    err = ratios(fit.parameters, fit.force_gain) / ratios(truth, gain) - 1
    assert np.all(np.abs(err) <= 0.03), err


def _write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_bad_logs_are_refused_naming_the_file(tmp_path):
    t = np.arange(0, 5, 0.002)
    rows = "\n".join(f"{x:.6f},0,0,0,0" for x in t)
    head = "time_s,road_m,sprung_m,unsprung_m,force_N\n"
    with pytest.raises(InputError, match="column force_N"):
        ident.read_log(_write(tmp_path, "a.csv", "time_s,road_m,sprung_m,unsprung_m\n0,0,0,0\n"))
    uneven = "\n".join(f"{x:.6f},0,0,0,0" for x in np.sort(np.r_[t, 0.0031]))
    with pytest.raises(InputError, match="uniform"):
        ident.read_log(_write(tmp_path, "b.csv", head + uneven))
    with pytest.raises(InputError, match="c.csv"):
        ident.read_log(_write(tmp_path, "c.csv", head + rows.replace("0.002000,0,0,0,0", "0.002000,nan,0,0,0")))
    short = _write(tmp_path, "d.csv", head + "\n".join(f"{x:.6f},0,0,0,0" for x in t[:200]))
    with pytest.raises(InputError, match="three periods"):
        ident.identify_suspension([short])
    with pytest.raises(InputError, match="Ms"):
        ident.identify_suspension(TRAIN, Ms=0.0)


def test_cli_json_and_one_line_errors(tmp_path):
    res = subprocess.run([sys.executable, "-m", "coop", "identify", "suspension", *map(str, TRAIN),
                          "--validate", str(VALIDATE[0]), "--json"], capture_output=True, text=True,
                         cwd=ROOT, timeout=600)
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert set(out["parameters"]) == {"Ms", "Mus", "Ks", "Kus", "Bs", "Bus", "force_gain"}
    freqs = [m["frequency_hz"] for m in out["modes"]]
    assert freqs == sorted(freqs) and {"frequency_hz", "damping"} == set(out["modes"][0])
    assert [f["role"] for f in out["fit"]] == ["train", "train", "validate"]
    assert {"log", "role", "deflection_percent", "tyre_percent"} == set(out["fit"][0])
    bad = _write(tmp_path, "bad.csv", "time_s,road_m\n0,0\n")
    res = subprocess.run([sys.executable, "-m", "coop", "identify", "suspension", str(bad)],
                         capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert res.returncode == 2 and res.stderr.strip().count("\n") == 0 and "bad.csv" in res.stderr
