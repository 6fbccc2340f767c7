"""Time and peak memory of ``coop identify ip02`` (or ``suspension``) on long logs sampled fast
(issue 20: memory stays bounded; a rig logged at 1 kHz for minutes is ordinary).

Usage: python benchmarks/long_logs.py [--kind ip02|suspension] [--durations 4,16,60,120]
                                       [--gap-every S]

``--kind suspension`` writes the virtual suspension's road and force chirps (500 Hz, seeded,
default durations 30,120,600 s) and identifies each: the fit simulates at most
:data:`coop.identification.suspension_fit.MAX_FIT_SAMPLES` samples of a log (in windows spread
over it), so its time stops growing with the log's length; the same targets apply. Measured
before the windows (commit 0550211): 120 s took 50 s on a quiet host. The scores are taken on
the whole log, its offsets estimated chunk by chunk
(:data:`coop.identification.suspension_fit.OFFSET_CHUNK`): the largest log read (2200 s, 64 MB,
``--durations 2200``) peaked at 579 MB with the basis formed whole, 321 MB chunked.

Writes the virtual lab's 1.5 Hz, 4 V square-wave run (``coop.lab.virtual_ip02``, 1 kHz, seeded)
for each duration, identifies each in its own process, and prints the wall time and the peak
resident memory of that process. Targets: every run's peak memory under 400 MB, Python and its
libraries included (the fit's windows are spaced and capped, :data:`coop.identification.
cart_pendulum.MAX_WINDOWS`, so memory stops growing with the log once the cap is reached, at
20 s for 1 kHz), and the longest run under 30 s. Exits 1 if
one is missed. Measured before the windows were spaced (commit 91ef0c5): 4 s took 23 s and
843 MB, 16 s took 99 s and 2.8 GB.

``--gap-every S`` drops one sample every ``S`` seconds of each log, as a logger that misses
deadlines does: the log is fitted as its stretches between the gaps
(:mod:`coop.identification.gaps`), and the same targets hold, since a log's stretches share its
window limits (``MAX_WINDOWS``, ``MAX_FIT_SAMPLES``) instead of each taking the whole.
Measured on 2026-12-22 (2 cores, one run each): 60 s at 1 kHz with a sample dropped every 3 s
(20 stretches) 13.3 s and 197 MB, without gaps 13.9 s and 204 MB; before the stretches were
simulated in one call (one call each) 65.5 s and 176 MB.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MAX_MB = 400.0
LONGEST_S = 30.0


def _with_gaps(columns: dict, every_s: float | None) -> dict:
    """``columns`` less one sample every ``every_s`` seconds (none for ``None``)."""
    import numpy as np

    if every_s is None:
        return columns
    t = np.asarray(columns["time_s"])
    step = max(2, int(round(every_s / (t[1] - t[0]))))
    keep = np.ones(t.size, bool)
    keep[step::step] = False
    return {k: np.asarray(v)[keep] for k, v in columns.items()}


def write_log(path: Path, duration: float, kind: str, gap_every: float | None = None) -> Path:
    sys.path.insert(0, str(ROOT))
    from coop.identification import logs

    if kind == "suspension":
        from coop.lab.virtual_suspension import Experiment, VirtualSuspension

        run = Experiment(
            "long",
            "train",
            duration,
            road=dict(amplitude=3e-3, f0=0.5, f1=12.0),
            force=dict(amplitude=3.0, f0=0.7, f1=15.0),
        )
        columns = _with_gaps(VirtualSuspension(seed=3).experiment(run), gap_every)
        return logs.write(path, columns, "suspension", {"synthetic": True})
    from coop.lab.virtual_ip02 import LabConfig, VirtualIP02
    from coop.plants import ip02

    lab = VirtualIP02(ip02.parameter_set("identified"), LabConfig(), seed=3)
    run = lab.square_wave(1.5, 4.0, duration)
    run = _with_gaps(run, gap_every)
    return logs.write(path, run, "ip02", {"synthetic": True, "duration_s": duration})


def measure(log: Path, kind: str) -> tuple[float, float]:
    """Wall time [s] and peak resident memory [MB] of one identification, in its own process."""
    cmd = [sys.executable, "-m", "coop", "identify", kind, str(log)]
    cmd += ["--sheet", "identified"] if kind == "ip02" else []
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"{log.name}: {proc.stderr.read().decode().strip()}")
    return wall, usage.ru_maxrss / 1024  # ru_maxrss is in KiB on Linux


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kind", default="ip02", choices=["ip02", "suspension"])
    ap.add_argument("--durations", default=None, help="log lengths [s], comma-separated")
    ap.add_argument("--gap-every", type=float, default=None, help="drop a sample every S s")
    args = ap.parse_args()
    default = "4,16,60,120" if args.kind == "ip02" else "30,120,600"
    durations = sorted(float(d) for d in (args.durations or default).split(","))
    rate = 1000 if args.kind == "ip02" else 500
    folder = Path(tempfile.mkdtemp())
    rows = []
    for d in durations:
        log = write_log(folder / f"{args.kind}_{d:g}s.csv", d, args.kind, args.gap_every)
        wall, mb = measure(log, args.kind)
        rows.append((d, wall, mb))
        gaps = f", a sample dropped every {args.gap_every:g} s" if args.gap_every else ""
        print(
            f"{d:6g} s at {rate} Hz ({int(d * rate) + 1} samples{gaps}): {wall:6.1f} s, "
            f"peak {mb:6.0f} MB"
        )
    memory_ok = all(mb < MAX_MB for _, _, mb in rows)
    time_ok = rows[-1][1] < LONGEST_S
    verdict = {True: "meets", False: "MISSES"}
    print(
        f"peak memory under {MAX_MB:g} MB: {verdict[memory_ok]} (longest / shortest "
        f"{rows[-1][2] / rows[0][2]:.2f}); "
        f"longest log under {LONGEST_S:g} s: {verdict[time_ok]}"
    )
    return 0 if memory_ok and time_ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
