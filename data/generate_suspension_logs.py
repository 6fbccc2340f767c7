"""Write the virtual-lab active-suspension logs into data/suspension/.

These are SYNTHETIC logs from coop.lab.virtual_suspension (the thesis identifies no suspension and
publishes no logs). Ground truth: the thesis's parameters of eq. (3.33) (Quanser's sheet), plus
the rig's assumed Coulomb friction, encoder quantisation, noise and actuator model
(SuspensionLabConfig defaults); every sidecar records both.

    python data/generate_suspension_logs.py [OUT_DIR]

tests/lab/test_suspension_lab.py regenerates them into a temporary folder and checks that every
CSV is byte-identical to the committed one (same SHA-256).
"""
from __future__ import annotations

import sys
from pathlib import Path

from coop.identification import logs
from coop.lab.virtual_suspension import EXPERIMENTS, VirtualSuspension

SEED = 2026


def main(out: Path = Path(__file__).resolve().parent / "suspension") -> list[Path]:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    lab = VirtualSuspension(seed=SEED)
    written = []
    for e in EXPERIMENTS:
        meta = {"synthetic": True, "generator": "coop.lab.virtual_suspension.VirtualSuspension",
                "seed": SEED, "experiment": e.name, "role": e.role,
                "road": dict(e.road, kind=e.road_kind) if e.road else None, "force": e.force or None,
                **lab.provenance(),
                "note": "synthetic log from a virtual lab; not a measurement of a real rig"}
        written.append(logs.write(out / f"{e.name}.csv", lab.experiment(e), "suspension", meta))
    return written


if __name__ == "__main__":
    for path in main(*(Path(a) for a in sys.argv[1:2])):
        print(path)
