"""The suspension fit on a worn rig: what real hardware adds (issue 21's list: sensor offsets and
drift, a slower actuator, encoder steps, a log that starts in motion), on the synthetic logs of
data/suspension/imperfect/.

Kind of evidence: round trips through our own synthetic data. The truth is the generator's
(``data/generate_suspension_rig_logs.py``: TRUTH, RIG), which the identification never reads.
Expected, written before the run: every ratio the data determine within 1 %, the actuator's lag
and the friction within 5 %, the first mode within 1 %, every held-out fit at least 95 % (the
issue's real-rig target is 75 %); and each imperfection, left unmodelled, costs the fit.
"""

import importlib.util
from pathlib import Path

import numpy as np
import pytest

#: whole-log suspension fits, tens of seconds each: run by `make test-slow` (CI), not `make test`
pytestmark = pytest.mark.slow

from coop.identification import logs
from coop.identification import suspension_fit
from coop.lab.virtual_suspension import Experiment, SuspensionLabConfig, VirtualSuspension

ROOT = Path(__file__).resolve().parents[2]
WORN = ROOT / "data" / "suspension" / "imperfect"
TRAIN = [WORN / "road_chirp.csv", WORN / "force_chirp.csv"]
VALIDATE = [WORN / "validation_road_square.csv", WORN / "validation_chirp_small.csv"]


def _generator():
    spec = importlib.util.spec_from_file_location(
        "rig", ROOT / "data" / "generate_suspension_rig_logs.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _ratios(p, gain):
    return np.array([p.Ks / p.Ms, p.Kus / p.Mus, p.Bs / p.Ms, p.Bus / p.Mus, p.Mus / p.Ms, gain])


@pytest.fixture(scope="module")
def worn():
    return suspension_fit.identify_suspension(TRAIN, VALIDATE)


def test_worn_rig_round_trip(worn):
    rig = _generator()
    err = _ratios(worn.parameters, worn.force_gain) / _ratios(rig.TRUTH, rig.RIG.force_gain) - 1
    assert np.all(np.abs(err) < 0.01), err
    assert worn.actuator_tau_s == pytest.approx(rig.RIG.actuator_tau_s, rel=0.05)
    assert worn.model == "friction" and worn.friction_N == pytest.approx(
        rig.RIG.friction_N, rel=0.05
    )
    assert worn.modes[0]["frequency_hz"] == pytest.approx(
        suspension_fit.modes(rig.TRUTH)[0]["frequency_hz"], rel=0.01
    )
    # the sheet's first mode is 2.5 Hz; the measured peak puts the start near the rig's 3.5 Hz
    assert worn.response_peak_hz["measured"] == pytest.approx(
        worn.response_peak_hz["model"], rel=0.05
    )


def test_worn_rig_held_out_fits_and_the_model_reported_is_the_model_estimated(worn):
    held = [f for f in worn.fits if f["role"] == "validate"]
    assert len(held) == 2
    for row in held:
        assert row["deflection_percent"] >= 95.0 and row["tyre_percent"] >= 95.0, row
        # the linear part alone (the design's model) fits worse: the rig has friction
        assert row["linear_deflection_percent"] < row["deflection_percent"], row
    sel = worn.selection["held_out_percent"]
    assert sel["friction"] > sel["linear"] + suspension_fit.SELECTION_MARGIN
    out = worn.to_dict()
    assert out["model"] == "friction" and out["actuator_tau_s"] == worn.actuator_tau_s
    assert out["offsets_estimated"] is True


@pytest.mark.slow
def test_each_imperfection_unmodelled_costs_the_fit():
    """Ablations: without the initial state and offsets the held-out deflection fit falls below
    the issue's 75 %; without the actuator's lag it falls below 95 %."""
    rest = suspension_fit.identify_suspension(TRAIN, VALIDATE, offsets=False, friction=True)
    assert min(f["deflection_percent"] for f in rest.fits if f["role"] == "validate") < 75.0
    no_lag = suspension_fit.identify_suspension(TRAIN, VALIDATE, actuator_lag=False, friction=True)
    assert min(f["deflection_percent"] for f in no_lag.fits if f["role"] == "validate") < 95.0


def test_held_out_choice_keeps_the_linear_model_on_a_frictionless_rig(tmp_path):
    """A rig with the worn rig's offsets, lag and moving start but no friction: the friction term
    can only fit noise, so the held-out blocks do not prefer it by the margin, and the linear
    model is kept."""
    rig = _generator()
    config = SuspensionLabConfig(
        friction_N=0.0,
        count_m=1e-5,
        noise_counts=0.3,
        force_gain=-0.8,
        actuator_tau_s=0.015,
        offset_m=(0.6e-3, -1.5e-3, 0.9e-3),
        drift_m_per_s=(0.0, 3e-5, -2e-5),
        preroll_s=1.5,
    )
    lab = VirtualSuspension(rig.TRUTH, config, seed=3)
    e = Experiment(
        "run",
        "train",
        12.0,
        road=dict(amplitude=3e-3, f0=1.0, f1=10.0),
        force=dict(amplitude=3.0, f0=0.7, f1=14.0),
    )
    path = logs.write(tmp_path / "run.csv", lab.experiment(e), "suspension", {})
    fit = suspension_fit.identify_suspension([path], starts=2)
    assert fit.model == "linear", fit.selection
    assert fit.friction_N == 0.0
