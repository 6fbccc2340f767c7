"""Write the virtual-lab IP02 logs of thesis section 3.1 into data/ip02/.

These are SYNTHETIC logs from coop.lab.virtual_ip02 (the thesis's laboratory
logs are not public). Ground truth: the thesis's identified parameters
(Tables 3.2-3.3, parameter set "identified") plus the LabConfig defaults
(Coulomb friction, encoder quantisation, noise, amplifier limit).

    python data/generate_ip02_logs.py [OUT_DIR]

tests/test_ip02_data.py regenerates them into a temporary folder and checks
that every CSV is byte-identical to the committed one (same SHA-256).
"""
from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

from coop.identification import logs
from coop.lab.virtual_ip02 import LabConfig, VirtualIP02
from coop.plants import ip02

SEED = 2019
ADDED_MASS = 0.369          # Mk [kg], section 3.1.1
AMPLITUDES = (2.5, 3.0, 3.5, 4.0)   # V, Table 3.2
VALIDATION = (0.7, 3.0)     # V, Figure 3.3
ALPHA0 = -0.6243            # rad, Table 3.3 / section 3.1.1


def experiments():
    """(file name, kind, description, callable(lab) -> columns), in generation order."""
    out = []
    for amp in AMPLITUDES:
        out.append((f"car_{amp:.1f}V.csv", "car", {"test": "car/motor step, pendulum removed",
                                                  "amplitude_V": amp, "added_mass_kg": 0.0},
                    lambda lab, a=amp: lab.car_step(a)))
        out.append((f"car_{amp:.1f}V_mass.csv", "car", {"test": "car/motor step, pendulum removed",
                                                       "amplitude_V": amp, "added_mass_kg": ADDED_MASS},
                    lambda lab, a=amp: lab.car_step(a, ADDED_MASS)))
    for amp in VALIDATION:
        out.append((f"validation_car_{amp:.1f}V.csv", "car", {"test": "validation step (Figure 3.3)",
                                                             "amplitude_V": amp, "added_mass_kg": 0.0},
                    lambda lab, a=amp: lab.car_step(a)))
    out.append(("pendulum_free.csv", "pendulum", {"test": "locked-cart free oscillation (Figure 3.4)",
                                                   "alpha0_rad": ALPHA0, "duration_s": 120.0},
                lambda lab: lab.pendulum_free(ALPHA0, 120.0)))
    out.append(("validation_square_1.5Hz_4V.csv", "square_wave",
                {"test": "square wave on Vm, cart with hanging pendulum (Figure 3.5)",
                 "frequency_Hz": 1.5, "amplitude_V": 4.0},
                lambda lab: lab.square_wave(1.5, 4.0, 4.0)))
    return out


def main(out_dir: str | Path = Path(__file__).resolve().parent / "ip02") -> list[Path]:
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    params = ip02.parameter_set("identified")
    config = LabConfig()
    lab = VirtualIP02(params, config, seed=SEED)
    written = []
    for name, kind, experiment, run in experiments():
        meta = {"synthetic": True,
                "provenance": "virtual lab (coop.lab.virtual_ip02), NOT the thesis's laboratory data",
                "generator": {"script": "data/generate_ip02_logs.py", "seed": SEED,
                              "parameter_set": params.name,
                              "parameters": {k: v for k, v in dataclasses.asdict(params).items()
                                             if k != "name"},
                              "lab_config": dataclasses.asdict(config)},
                "experiment": experiment}
        written.append(logs.write(out_dir / name, run(lab), kind, meta))
    return written


if __name__ == "__main__":
    for path in main(*sys.argv[1:]):
        print(path)
