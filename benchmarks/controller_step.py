"""Timing of one step of the exported controller (issue 22: "measure and report the time of one
step (µs) and its operation count").

    .venv/bin/python benchmarks/controller_step.py [--steps 200000] [--repeats 5] [--plants 2]

For section 4.2's network at kappa = 4 (and, with ``--plants N``, N copies of its plants, to
see how a step grows), exports both schedulers to C and Python and times:

1. the C ``coop_step`` compiled with ``-O2``, called by a small C program (no Python in the loop),
   median of ``--repeats`` runs of ``--steps`` steps;
2. the same through ``ctypes`` (what the software-in-the-loop test calls);
3. the Python target's ``coop_step`` (numpy), for a Python real-time loop;

beside the operation count the generator states. Prints a table and writes
``benchmarks/controller_step.json``. Not a test: timings depend on the machine.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from coop import spec as spec_io
from coop.cooperative.model import network
from coop.cooperative.search import design
from coop.export import build, controller, render

ROOT = Path(__file__).resolve().parents[1]
SPEC = ROOT / "data" / "specs" / "chapter4_experiment.yaml"


def _network(copies: int):
    data = spec_io.load(SPEC)
    net = spec_io.network_spec(data)
    rigs = spec_io.rig(data, net)
    if copies == 2:
        return net, rigs
    from dataclasses import replace

    plants = [
        replace(net.plants[i % 2].plant, name=f"{net.plants[i % 2].name} {i // 2 + 1}")
        for i in range(copies)
    ]
    return network(plants, net.h), tuple(rigs[i % 2] for i in range(copies))


def _per_step(fn, y, steps: int) -> float:
    t0 = time.perf_counter()
    for _ in range(steps):
        fn(y)
    return (time.perf_counter() - t0) / steps * 1e6


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=200_000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument(
        "--plants", type=int, default=2, help="plants (copies of section 4.2's two)"
    )
    args = parser.parse_args()
    net, rigs = _network(args.plants)
    kappa = max(4, net.N)
    d = design(net, kappa)
    rows = []
    for scheduler in ("coordinator", "periodic"):
        ex = controller.from_design(net, rigs, d.sequence, d.gains, scheduler=scheduler)
        where = Path(tempfile.mkdtemp(prefix="coop-bench-"))
        render.write(ex, "c", where)
        render.write(ex, "python", where)
        c_times = [build.time_c_step(where, args.steps) for _ in range(args.repeats)]
        cc = build.CController(where, [sp.n for sp in net.plants])
        py = build.PythonController(where)
        y = np.linspace(-0.01, 0.01, sum(r.measurement.p for r in rigs))
        few = max(1000, args.steps // 50)
        rows.append(
            {
                "scheduler": scheduler,
                "plants": net.N,
                "kappa": kappa,
                "flops": render.operations(ex)["flops"],
                "stack_bytes_gcc": build.stack_usage(where),
                "c_us_median": statistics.median(c_times),
                "c_us_runs": c_times,
                "ctypes_us": statistics.median(
                    _per_step(cc.step, y, few) for _ in range(args.repeats)
                ),
                "python_us": statistics.median(
                    _per_step(py.step, y, few) for _ in range(args.repeats)
                ),
            }
        )
    print(
        f"{'scheduler':<12} {'N':>3} {'flops':>6} {'stack [B]':>9} {'C [us]':>8} "
        f"{'ctypes [us]':>11} {'Python [us]':>11}"
    )
    for r in rows:
        print(
            f"{r['scheduler']:<12} {r['plants']:>3} {r['flops']:>6} {r['stack_bytes_gcc']:>9} "
            f"{r['c_us_median']:>8.3f} {r['ctypes_us']:>11.2f} {r['python_us']:>11.2f}"
        )
    print(
        "h = 10 ms leaves",
        f"{1e4 / max(r['python_us'] for r in rows):.0f} times the Python step's time",
    )
    out = {
        "rows": rows,
        "machine": platform.platform(),
        "processor": platform.machine(),
        "date": time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime()),
        "steps": args.steps,
        "repeats": args.repeats,
    }
    (ROOT / "benchmarks" / "controller_step.json").write_text(json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
