"""Convert the DFKI RIC Underactuated Lab's published IP02 runs into coop's log format.

    python data/real/ip02_dfki/convert.py RAW.csv [RAW.csv ...] --out DIR

Input: the published format (README.md beside this file): a header row
``time,cart_pos,pend_pos,cart_vel,pend_vel,force`` in s, m, rad (pi = hanging, 0 = upright,
not wrapped), m/s, rad/s and N. Output, per file, ``DIR/<same name>.csv`` with the columns
``time_s, voltage_V, cart_position_m, pendulum_angle_rad`` of an IP02 run
(``coop.identification.logs.KINDS["ip02"]``) and a JSON sidecar with the provenance, the licence
and the map:

- ``voltage_V``: the commanded force through the source's own map to the motor voltage it sent,
  ``V = F Rm r_mp / (eta_g Kg eta_m Kt) + Kg Km xdot / r_mp`` with the sheet's constants
  (``MAP`` below) and the source's velocity column ``cart_vel``;
- ``cart_position_m``: ``cart_pos`` unchanged;
- ``pendulum_angle_rad``: ``alpha = pend_pos - pi``, the angle from the hanging position, in the
  thesis's direction (``theta = alpha + pi``), unwrapped (``numpy.unwrap``, which leaves an
  already unwrapped log as it is).

Any other run of that rig in the same published format converts the same way. A file that is not
in that format stops the conversion with one line naming the file and what was wrong (exit 2).
"""
from __future__ import annotations

import argparse
import hashlib
import math
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from coop.identification import logs

#: The source's force-to-voltage map and its constants (its README; eta = 1).
MAP = {"formula": "V = F Rm r_mp / (eta_g Kg eta_m Kt) + Kg Km xdot / r_mp",
       "Rm_ohm": 2.6, "r_mp_m": 6.35e-3, "Kg": 3.71, "Kt_N_m_per_A": 7.67e-3,
       "Km_V_s_per_rad": 7.67e-3, "eta_g": 1.0, "eta_m": 1.0,
       "xdot": "the source's cart_vel column (its backward difference of cart_pos)"}
COLUMNS = ("time", "cart_pos", "pend_pos", "cart_vel", "pend_vel", "force")
SOURCE = {"repository": "dfki-ric-underactuated-lab/robust_codesign",
          "commit": "fb4dbdd855ae4b8ba6c3f0a596ff40b3d6d51935",
          "folder": "results/cart_pole/realExperiments/",
          "licence": "BSD 3-Clause, Copyright (c) 2024, DFKI RIC Underactuated Lab "
                     "(data/real/ip02_dfki/LICENSE, which travels with these files)"}


class ConversionError(Exception):
    """A raw file is not in the published format; the message names the file and the field."""


def voltage(force, cart_vel) -> np.ndarray:
    """The motor voltage the source sent for a commanded force ``force`` [N] at the cart velocity
    ``cart_vel`` [m/s], by its map (:data:`MAP`)."""
    m = MAP
    return (np.asarray(force, float) * m["Rm_ohm"] * m["r_mp_m"]
            / (m["eta_g"] * m["Kg"] * m["eta_m"] * m["Kt_N_m_per_A"])
            + m["Kg"] * m["Km_V_s_per_rad"] * np.asarray(cart_vel, float) / m["r_mp_m"])


def read_raw(path: Path) -> pd.DataFrame:
    """The published columns of one raw run, checked: present, numeric, finite, time increasing."""
    try:
        df = pd.read_csv(path)
    except (OSError, UnicodeDecodeError, pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise ConversionError(f"{path}: expected a CSV file with a header row, got "
                              f"{str(exc).splitlines()[0] if str(exc) else type(exc).__name__}") from None
    missing = [c for c in COLUMNS if c not in df.columns]
    if missing:
        raise ConversionError(f"{path.name}: column {missing[0]}: expected the published columns "
                              f"{', '.join(COLUMNS)}, got {', '.join(map(str, df.columns))}")
    for c in COLUMNS:
        values = pd.to_numeric(df[c], errors="coerce").to_numpy(dtype=float)
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            raise ConversionError(f"{path.name}: column {c}: expected finite numbers, "
                                  f"got {df[c].iloc[bad[0]]!r} at data row {int(bad[0]) + 1}")
        df[c] = values
    if len(df) < 3:
        raise ConversionError(f"{path.name}: expected at least 3 rows, got {len(df)}")
    steps = np.diff(df.time.to_numpy())
    if np.any(steps <= 0):
        row = int(np.flatnonzero(steps <= 0)[0]) + 2
        raise ConversionError(f"{path.name}: column time: expected increasing time, "
                              f"it does not increase at data row {row}")
    return df


def convert(path, out_dir) -> Path:
    """Convert one raw run into ``out_dir`` (see the module); returns the CSV written."""
    path, out_dir = Path(path), Path(out_dir)
    if not path.is_file():
        raise ConversionError(f"{path}: expected an existing CSV file, got no such file")
    df = read_raw(path)
    angle = df.pend_pos.to_numpy() - math.pi
    unwrapped = np.unwrap(angle)
    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / path.name
    if target.resolve() == path.resolve():
        raise ConversionError(f"{path}: --out must not be the raw file's own folder")
    columns = {"time_s": df.time.to_numpy(), "voltage_V": voltage(df.force, df.cart_vel),
               "cart_position_m": df.cart_pos.to_numpy(), "pendulum_angle_rad": unwrapped}
    meta = {"source": dict(SOURCE, file=path.name,
                           sha256=hashlib.sha256(path.read_bytes()).hexdigest()),
            "rig": "Quanser IP02, medium (12-inch) pendulum, weighted cart; closed loop",
            "sheet": "sheet-medium",
            "voltage_map": MAP,
            "angle": "pendulum_angle_rad = pend_pos - pi: from hanging, theta = alpha + pi; "
                     f"unwrapped ({'changed' if np.any(unwrapped != angle) else 'already unwrapped'})",
            "force_limit_N": float(np.max(np.abs(df.force))),
            "generator": "data/real/ip02_dfki/convert.py"}
    return logs.write(target, columns, "ip02", meta)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("raw", nargs="+", help="published CSV files")
    parser.add_argument("--out", required=True, help="folder for the converted logs")
    args = parser.parse_args(argv)
    try:
        for raw in args.raw:
            print(convert(raw, args.out))
    except ConversionError as exc:
        print(f"convert: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
