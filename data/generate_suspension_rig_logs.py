"""Write the virtual-lab logs of a *worn* active suspension into data/suspension/imperfect/.

SYNTHETIC logs, like data/generate_suspension_logs.py's, of a rig that differs from the sheet and
shows what a real one adds (coop.lab.virtual_suspension): stiffer springs (a first mode near 3.8 Hz, where
the sheet has 2.5 Hz), an actuator mounted the other way round with 80 % of the nominal gain and a
15 ms lag, encoders of 10 um zeroed at different plate positions and drifting, more Coulomb
friction, and logs that start while the rig is already moving. The identification sees none of
this except through the columns; the tests check what it recovers (tests/identification/).

    python data/generate_suspension_rig_logs.py [OUT_DIR]

tests/lab/test_suspension_lab.py regenerates them and checks every CSV byte for byte.
"""
from __future__ import annotations

import sys
from pathlib import Path

from coop.identification import logs
from coop.lab.virtual_suspension import EXPERIMENTS, SuspensionLabConfig, VirtualSuspension
from coop.plants.suspension import SuspensionParameters

SEED = 2027
#: The worn rig's ground truth (not the sheet's) and its imperfections.
TRUTH = SuspensionParameters(Ms=2.45, Mus=1.05, Ks=3500.0, Kus=2300.0, Bs=10.0, Bus=6.0)
RIG = SuspensionLabConfig(friction_N=0.1, count_m=1.0e-5, noise_counts=0.3, force_gain=-0.8,
                          actuator_tau_s=0.015, offset_m=(0.6e-3, -1.5e-3, 0.9e-3),
                          drift_m_per_s=(0.0, 3.0e-5, -2.0e-5), preroll_s=1.5)


def main(out: Path = Path(__file__).resolve().parent / "suspension" / "imperfect") -> list[Path]:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    lab = VirtualSuspension(TRUTH, RIG, seed=SEED)
    written = []
    for e in EXPERIMENTS:
        meta = {"synthetic": True, "generator": "coop.lab.virtual_suspension.VirtualSuspension",
                "seed": SEED, "experiment": e.name, "role": e.role,
                "road": dict(e.road, kind=e.road_kind) if e.road else None, "force": e.force or None,
                **lab.provenance(),
                "note": "synthetic log of a worn virtual rig (offsets, drift, actuator lag, "
                        "coarse encoders, a moving start); not a measurement of a real rig"}
        written.append(logs.write(out / f"{e.name}.csv", lab.experiment(e), "suspension", meta))
    return written


if __name__ == "__main__":
    for path in main(*(Path(a) for a in sys.argv[1:2])):
        print(path)
