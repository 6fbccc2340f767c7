"""Time the command line's start: ``coop --help``, refusing a bad spec and refusing a bad option
of a good one (issue 24: each under 0.5 s, because the solver stack loads only where an SDP is
posed in cvxpy).

Usage: python benchmarks/startup.py [--runs N]

Prints the median wall time of each over N runs (default 7) and whether it meets the target,
and exits 1 if one does not. Run it on a quiet machine.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TARGET_S = 0.5
ACADEMIC = Path(__file__).resolve().parents[1] / "data" / "specs" / "chapter4_academic.yaml"


def median_time(cmd: list[str], runs: int) -> float:
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        subprocess.run(cmd, capture_output=True, check=False)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=7)
    args = ap.parse_args()
    bad = Path(tempfile.mkdtemp()) / "bad.yaml"
    bad.write_text("h: -1\nplants: []\n")
    cases = {
        "coop --help": [sys.executable, "-m", "coop", "--help"],
        "coop design <bad spec>": [sys.executable, "-m", "coop", "design", str(bad)],
        "coop design <spec> --kappa 0": [
            sys.executable,
            "-m",
            "coop",
            "design",
            str(ACADEMIC),
            "--kappa",
            "0",
        ],
        "coop compare <spec> --loss 2": [
            sys.executable,
            "-m",
            "coop",
            "compare",
            str(ACADEMIC),
            "--kappa",
            "4",
            "--loss",
            "2",
        ],
        "python -c 'import coop'": [sys.executable, "-c", "import coop"],
    }
    failed = 0
    for name, cmd in cases.items():
        t = median_time(cmd, args.runs)
        ok = t < TARGET_S
        failed += not ok
        print(
            f"{name:<26} median {t:.3f} s over {args.runs} runs  "
            f"{'meets' if ok else 'MISSES'} the {TARGET_S} s target"
        )
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
