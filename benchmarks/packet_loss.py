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

``--plants N`` times instead a seeded network of ``N`` random plants (2 to 4 states, one input,
``z = [x; u]``, h = 0.1 s) at kappa = N, and writes nothing: the state-dependent rules' cost
grows with the stacked state. Measured at N = 8 (30 states), ``coop.loss_study`` of 200 trials:
43-49 s when each step gathered every trial's (N, d, d) matrices, 15 s with the rows of a phase
and of a mode advanced together; the coordinator alone, 200 trials over 5,000 steps: 17.9 s, then
2.3 s (the same mean cost).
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


def random_network(N: int, seed: int = 1):
    """``N`` seeded random plants of 2, 3, 4, 2, ... states, one input, ``z = [x; u]``."""
    import coop

    rng = np.random.default_rng(seed)
    plants = []
    for i in range(N):
        n = 2 + i % 3
        C = np.vstack([np.eye(n), np.zeros((1, n))])
        D = np.vstack([np.zeros((n, 1)), np.ones((1, 1))])
        A, B, H = 0.8 * rng.normal(size=(n, n)), rng.normal(size=(n, 1)), rng.normal(size=(n, 1))
        plants.append(coop.plant(A, B, C, D, H, name=f"p{i + 1}"))
    return coop.network(plants, 0.1)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=1000)
    ap.add_argument("--p", type=float, default=0.2)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument(
        "--baseline", type=int, default=20, help="trials of the per-trial loop baseline"
    )
    ap.add_argument("--plants", type=int, default=None, help="a random network of N plants")
    args = ap.parse_args()

    net = chapter7.experiment_network() if args.plants is None else random_network(args.plants)
    kappa = 4 if args.plants is None else args.plants
    c = schedulers.compare(net, kappa)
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

    which = "section 4.2 network" if args.plants is None else f"{args.plants} random plants"
    print(f"{which}, kappa = {kappa}, p = {args.p}, {args.trials} trials, {steps} steps")
    timed(
        "periodic laws, vectorised, serial",
        lambda: packet_loss.monte_carlo_laws(net, laws, args.p, args.trials, steps=steps),
    )
    for rule in ("coordinator", "tod"):
        timed(
            f"{rule}, vectorised, serial",
            lambda rule=rule: packet_loss.monte_carlo(
                net, d.gains, rule, args.p, args.trials, steps=steps, kappa=kappa, P_blocks=P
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
                    kappa=kappa,
                    P_blocks=P,
                    executor=ex,
                ),
            )
    start = time.perf_counter()
    baseline(net, d.gains, P, args.p, args.baseline, steps, kappa)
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
    if args.plants is None:
        (ROOT / "benchmarks" / "packet_loss.json").write_text(json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()
