"""The virtual suspension rig: reproducible logs, and with the hardware effects switched off it
is the linear model of eqs. (3.31)-(3.32) itself."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from conftest import regenerated_logs_match

from coop.identification import suspension_fit
from coop.lab.virtual_suspension import Experiment, SuspensionLabConfig, VirtualSuspension
from coop.plants.suspension import SuspensionParameters

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "data" / "suspension"


@pytest.mark.slow
def test_regenerated_logs_are_identical(tmp_path):
    for side in regenerated_logs_match("generate_suspension_logs", DATA, tmp_path):
        assert side["synthetic"] is True and side["kind"] == "suspension"


def test_ideal_rig_is_the_linear_model(tmp_path):
    """An independent integration (the rig's RK4 in absolute coordinates) against the model's
    first-order-hold simulation in the transformed states: they agree to 1e-4 of the signal."""
    lab = VirtualSuspension(config=SuspensionLabConfig.ideal(), seed=0)
    e = Experiment(
        "x",
        "train",
        6.0,
        road=dict(amplitude=3e-3, f0=1.0, f1=8.0),
        force=dict(amplitude=2.0, f0=1.0, f1=8.0),
    )
    cols = lab.experiment(e)
    zs_hat, zus_hat = suspension_fit.simulate(
        SuspensionParameters(), 1.0, cols["time_s"], cols["road_m"], cols["force_N"]
    )
    scale = np.abs(cols["sprung_m"]).max()
    assert np.max(np.abs(zs_hat - cols["sprung_m"])) < 1e-4 * scale
    assert np.max(np.abs(zus_hat - cols["unsprung_m"])) < 1e-4 * scale


@pytest.mark.slow
def test_regenerated_worn_rig_logs_are_identical(tmp_path):
    """The worn rig's logs (offsets, drift, actuator lag, coarse encoders, a moving start)."""
    sides = regenerated_logs_match("generate_suspension_rig_logs", DATA / "imperfect", tmp_path)
    for side in sides:
        assert side["synthetic"] is True and side["rig"]["actuator_tau_s"] == 0.015


def test_rig_imperfections_are_what_the_config_says():
    """Offsets and drifts add to the positions exactly; a lagged actuator is the ideal one
    filtered: at rest with no input, the logged plates read offset + drift * t."""
    config = SuspensionLabConfig(
        friction_N=0.0,
        count_m=0.0,
        noise_counts=0.0,
        offset_m=(1e-3, -2e-3, 3e-3),
        drift_m_per_s=(0.0, 1e-4, -1e-4),
    )
    cols = VirtualSuspension(config=config, seed=0).run(duration=2.0)
    t = cols["time_s"]
    assert np.allclose(cols["road_m"], 1e-3) and np.allclose(cols["sprung_m"], -2e-3 + 1e-4 * t)
    assert np.allclose(cols["unsprung_m"], 3e-3 - 1e-4 * t)
    lagged = replace(SuspensionLabConfig.ideal(), actuator_tau_s=0.02)
    e = Experiment("x", "train", 3.0, force=dict(amplitude=2.0, f0=1.0, f1=8.0))
    slow = VirtualSuspension(config=lagged, seed=0).experiment(e)
    fast = VirtualSuspension(config=SuspensionLabConfig.ideal(), seed=0).experiment(e)
    zs_slow, _ = suspension_fit.simulate(
        SuspensionParameters(), 1.0, slow["time_s"], slow["road_m"], slow["force_N"], tau=0.02
    )
    scale = np.abs(slow["sprung_m"]).max()
    assert np.max(np.abs(zs_slow - slow["sprung_m"])) < 1e-3 * scale
    assert np.max(np.abs(fast["sprung_m"] - slow["sprung_m"])) > 0.05 * scale
