"""Exercise 3.1, run: a noisier, shorter suspension log widens the 95 % intervals, but by less
than the first-order factor 10 sqrt(6) of the exercise's key.

Evidence: a round trip through our own synthetic data (the virtual rig). The key's factor is
worked by hand (noise over the square root of the samples: ten times the noise, a sixth of the
samples of the chapter's two 30 s logs). The first run of this test (our own earlier output)
gave widening factors of 4.1 (Ks) to 17.6 (the force gain), all below 24.5: the chapter's
intervals are not set by the sensor noise alone (quantisation adds a floor, and the residual of
the long fit carries model error), so "to first order" overstates the widening. The bounds
below (at least 2, at most the first-order factor) were set from that reasoning, not fitted.
"""

import dataclasses
from pathlib import Path

import pytest

from coop import exercises
from coop.identification import logs
from coop.identification import suspension_fit
from coop.lab.virtual_suspension import EXPERIMENTS, SuspensionLabConfig, VirtualSuspension

DATA = Path(__file__).resolve().parents[2] / "data" / "suspension"


@pytest.mark.slow
def test_noisier_shorter_log_widens_intervals_by_less_than_first_order(tmp_path):
    chapter = suspension_fit.identify_suspension(
        [DATA / "road_chirp.csv", DATA / "force_chirp.csv"], friction=True
    )
    lab = VirtualSuspension(config=SuspensionLabConfig(noise_counts=5.0), seed=3)
    columns = lab.experiment(dataclasses.replace(EXPERIMENTS[0], duration=10.0))
    short = suspension_fit.identify_suspension(
        [logs.write(tmp_path / "short.csv", columns, "suspension", {})], friction=True
    )
    first_order = exercises.expected("3.1")
    ratios = {k: short.confidence95[k] / v for k, v in chapter.confidence95.items() if v}
    assert set(ratios) >= {"Mus", "Ks", "Kus", "Bs", "Bus", "force_gain"}
    for name, ratio in ratios.items():
        assert 2.0 < ratio < first_order, (name, ratio)
