"""Timing of the packet-loss Monte Carlo (issue "Beyond the thesis", target: 1,000 trials of the
experiment network over the book's horizon in under 30 s on 2 cores).

    .venv/bin/python benchmarks/packet_loss.py [--trials 1000] [--p 0.2] [--workers 2] [--baseline
    20]

Times, on section 4.2's network at kappa = 4 and loss probability p, over the horizon the book
uses at that p (``coop.cooperative.laws.horizon`` at the loss rate):

1. the vectorised Monte Carlo of each scheduler (periodic laws, coordinator, tod), serial;
2. the same with a process pool of ``--workers`` (results identical: fixed chunks and seeds);
3. a baseline that simulates one trial at a time in a Python loop per step (``--baseline``
   trials, extrapolated to ``--trials``), for the ratio.

Prints a table and writes ``benchmarks/packet_loss.json``. Not a test: timings depend on the
machine.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

from coop.cooperative import packet_loss, schedulers
from coop.cooperative.laws import horizon
from coop.reproduce import chapter7

ROOT = Path(__file__).resolve().parents[1]


def baseline(
    net, gains, P_blocks, p: float, trials: int, steps: int, kappa: int, seed: int = 0
) -> float:
    """Coordinator (4.21) under loss, one trial at a time, a Python loop per step (the naive
    way)."""
    modes = packet_loss.stacked_modes(net, gains)
    from scipy import linalg

    M = [
        [
            modes.A[j].T
            @ linalg.block_diag(*[Pi[(k + 1) % kappa] for Pi in P_blocks])
            @ modes.A[j]
            + modes.Q[j]
            for j in range(net.N)
        ]
        for k in range(kappa)
    ]
    rng = np.random.default_rng(seed)
    total = 0.0
    for _ in range(trials):
        for q in range(modes.H.shape[1]):
            x = modes.H[:, q].copy()
            for n in range(steps):
                j = int(np.argmin([x @ Mj @ x for Mj in M[n % kappa]]))
                if rng.random() < p:
                    j = net.N
                total += float(x @ modes.Q[j] @ x)
                x = modes.A[j] @ x
    return total / trials


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=1000)
    ap.add_argument("--p", type=float, default=0.2)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument(
        "--baseline", type=int, default=20, help="trials of the per-trial loop baseline"
    )
    args = ap.parse_args()

    net = chapter7.experiment_network()
    c = schedulers.compare(net, 4)
    d = c.design
    laws = c.row("periodic").laws
    steps = horizon(
        net,
        laws,
        c.steps,
        rate=packet_loss.energy_rate(net, laws, args.p),
        cap=packet_loss.MAX_STEPS,
    )
    P = d.certificate.analysis.P
    rows = []

    def timed(label, fn):
        start = time.perf_counter()
        out = fn()
        rows.append(
            {
                "what": label,
                "seconds": time.perf_counter() - start,
                "mean_cost": float(out.mean_cost) if hasattr(out, "mean_cost") else float(out),
            }
        )
        print(f"{label:<58} {rows[-1]['seconds']:8.2f} s   mean cost {rows[-1]['mean_cost']:.6g}")

    print(f"section 4.2 network, kappa = 4, p = {args.p}, {args.trials} trials, {steps} steps")
    timed(
        "periodic laws, vectorised, serial",
        lambda: packet_loss.monte_carlo_laws(net, laws, args.p, args.trials, steps=steps),
    )
    for rule in ("coordinator", "tod"):
        timed(
            f"{rule}, vectorised, serial",
            lambda rule=rule: packet_loss.monte_carlo(
                net, d.gains, rule, args.p, args.trials, steps=steps, kappa=4, P_blocks=P
            ),
        )
    with cf.ProcessPoolExecutor(args.workers) as ex:
        for rule in ("coordinator", "tod"):
            timed(
                f"{rule}, vectorised, {args.workers} worker processes",
                lambda rule=rule: packet_loss.monte_carlo(
                    net,
                    d.gains,
                    rule,
                    args.p,
                    args.trials,
                    steps=steps,
                    kappa=4,
                    P_blocks=P,
                    executor=ex,
                ),
            )
    start = time.perf_counter()
    baseline(net, d.gains, P, args.p, args.baseline, steps, 4)
    per_trial = (time.perf_counter() - start) / args.baseline
    rows.append(
        {
            "what": f"coordinator, one trial at a time (extrapolated from {args.baseline})",
            "seconds": per_trial * args.trials,
            "mean_cost": float("nan"),
        }
    )
    print(f"{rows[-1]['what']:<58} {rows[-1]['seconds']:8.2f} s")
    vec = next(r for r in rows if r["what"] == "coordinator, vectorised, serial")["seconds"]
    print(
        f"vectorised / per-trial loop: {vec / rows[-1]['seconds']:.3g} "
        f"(target: {args.trials} trials under 30 s: {'met' if vec < 30 else 'NOT met'})"
    )
    out = {
        "machine": {"platform": platform.platform(), "cpus": os.cpu_count()},
        "p": args.p,
        "trials": args.trials,
        "steps": steps,
        "rows": rows,
    }
    (ROOT / "benchmarks" / "packet_loss.json").write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
