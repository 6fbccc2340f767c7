"""A suspension log that cannot be fitted for what it lacks, not for its format: a plate whose
sensor was not logged, a rig nothing excites (fast lane; the fits themselves are in
``test_suspension_fit.py``'s slow lane). Each expected outcome is a refusal naming the column,
written before the change; the edits are of the virtual rig's shipped road chirp."""

from pathlib import Path

import pandas as pd
import pytest

from coop.errors import InputError
from coop.identification import suspension_fit

ROOT = Path(__file__).resolve().parents[2]
TRAIN = [ROOT / "data" / "suspension" / "road_chirp.csv"]


def test_a_plate_not_logged_or_a_rig_not_excited_is_refused_naming_the_column(tmp_path):
    """The road chirp with the sprung (or unsprung) plate's column constant, as a sensor not
    logged writes it: refused naming the column, where before it fitted with exit 0 (held-out
    fit 49.9 %, the deflection's train fit -11.3 %). With road and force both constant nothing
    excites the rig: refused naming both. A stretch between gaps in which neither plate moves
    (the rig at rest between runs) is left out with that reason."""
    df = pd.read_csv(TRAIN[0], comment="#")
    for col in ("sprung_m", "unsprung_m"):
        df.assign(**{col: 0.0}).to_csv(tmp_path / f"no_{col}.csv", index=False)
        with pytest.raises(InputError, match=f"no_{col}.csv: {col}: expected a plate that moves"):
            suspension_fit.read_log(tmp_path / f"no_{col}.csv")
    df.assign(road_m=0.0, force_N=0.0).to_csv(tmp_path / "idle.csv", index=False)
    with pytest.raises(InputError, match="idle.csv: road_m, force_N: .* both constant"):
        suspension_fit.read_log(tmp_path / "idle.csv")
    rest = df.copy()
    rest.loc[5000:, ["road_m", "sprung_m", "unsprung_m", "force_N"]] = 0.0
    rest.loc[4999, "force_N"] = None  # a gap, then the rig at rest
    rest.to_csv(tmp_path / "rest.csv", index=False)
    _, report = suspension_fit.read_stretches(tmp_path / "rest.csv", 1.0)
    assert report["left_out"] == [{"rows": [5001, len(df)], "reason": "neither plate moves"}]
