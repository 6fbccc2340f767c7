"""The virtual suspension rig: reproducible logs, and with the hardware effects switched off it
is the linear model of eqs. (3.31)-(3.32) itself."""
from pathlib import Path

import numpy as np
from conftest import regenerated_logs_match

from coop.identification import suspension as ident
from coop.lab.suspension import Experiment, SuspensionLabConfig, VirtualSuspension
from coop.plants.suspension import SuspensionParameters

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "data" / "suspension"


def test_regenerated_logs_are_identical(tmp_path):
    for side in regenerated_logs_match("generate_suspension_logs", DATA, tmp_path):
        assert side["synthetic"] is True and side["kind"] == "suspension"


def test_ideal_rig_is_the_linear_model(tmp_path):
    """An independent integration (the rig's RK4 in absolute coordinates) against the model's
    first-order-hold simulation in the transformed states: they agree to 1e-4 of the signal."""
    lab = VirtualSuspension(config=SuspensionLabConfig.ideal(), seed=0)
    e = Experiment("x", "train", 6.0, road=dict(amplitude=3e-3, f0=1.0, f1=8.0), force=dict(amplitude=2.0, f0=1.0, f1=8.0))
    cols = lab.experiment(e)
    zs_hat, zus_hat = ident.simulate(SuspensionParameters(), 1.0, cols["time_s"], cols["road_m"], cols["force_N"])
    scale = np.abs(cols["sprung_m"]).max()
    assert np.max(np.abs(zs_hat - cols["sprung_m"])) < 1e-4 * scale
    assert np.max(np.abs(zus_hat - cols["unsprung_m"])) < 1e-4 * scale
