"""Side-by-side timing of the sequence search (issue "Design at scale"), in one run.

    .venv/bin/python benchmarks/sequence_search.py [--quick] [--no-dask]

1. Baseline: one fresh cvxpy problem per sequence, joint over all plants, as the thesis's
   appendix does (coop.codesign.theorem_4_2_joint), for the Table 4.1 sweep (N = 2,
   kappa = 2..7) and for N = 3, kappa = 6.
2. The engine (coop.sequence_search): serial, with 2 worker processes, and for N = 6,
   kappa = 10 on a dask LocalCluster.
3. The floor: the sum of Clarabel's own solve times for the SDPs the engine solved.

Prints a table with ratios and writes it to book/performance.md, naming the machine.
Not a test: timings depend on the machine.
"""
from __future__ import annotations

import argparse
import concurrent.futures as cf
import os
import platform
import resource
import time
from pathlib import Path

import numpy as np

from coop import codesign, network, sequence_search
from coop.errors import CoopError
from coop.plants.examples import cart_pendulum
from coop.reproduce import chapter4
from coop.search import sequences

ROOT = Path(__file__).resolve().parents[1]


def pendulums(N: int, h: float = 0.2) -> network.Network:
    """N cart-pendulums of eq. (4.35) with different masses and initial angles."""
    masses = [2.0, 4.0, 3.0, 5.0, 2.5, 3.5, 4.5, 1.5]
    angles = [np.pi / 3, -np.pi / 4, np.pi / 6, -np.pi / 5, np.pi / 8, -np.pi / 7, np.pi / 9, -np.pi / 10]
    return network.network([cart_pendulum(masses[i], 1.0, 10.0, 9.8, 0.5, [[0], [0], [angles[i]], [0]],
                                          f"pendulum {i + 1}") for i in range(N)], h)


def baseline(net, kappas):
    """Every sequence that serves all plants, one fresh joint SDP each; returns (best, seconds, n)."""
    start, best, n = time.perf_counter(), None, 0
    for k in kappas:
        for seq in sequences(net.N, k):
            if len(set(seq)) < net.N:
                continue
            n += 1
            try:
                cost, _ = codesign.theorem_4_2_joint(net.plants, seq)
            except CoopError:
                continue
            if best is None or cost < best[0] * (1 - 1e-6):
                best = (cost, seq)
    return best, time.perf_counter() - start, n


def engine(net, kappas, executor=None):
    start = time.perf_counter()
    results = [sequence_search.search(net, k, executor=executor) for k in kappas]
    elapsed = time.perf_counter() - start
    low = min(r.cost for r in results)
    best = min((r for r in results if r.cost <= low * (1 + 1e-6)), key=lambda r: r.kappa)
    floor = sum(r.stats.solver_seconds for r in results)
    sdps = sum(r.stats.sdps_solved for r in results)
    return (best.cost, best.sequence), elapsed, floor, sdps, all(r.certified for r in results)


def peak_mib() -> float:
    self_kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    child_kb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return max(self_kb, child_kb) / 1024


def fmt_seq(seq):
    return "[" + " ".join(str(i + 1) for i in seq) + "]"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="small cases only (a smoke run)")
    ap.add_argument("--no-dask", action="store_true", help="skip the N = 6, kappa = 10 dask case")
    args = ap.parse_args()
    rows = []
    sweep = [2, 3] if args.quick else [2, 3, 4, 5, 6, 7]
    cases = [("Table 4.1 sweep", chapter4.experiment_weights(starts=3).network, sweep, True),
             ("pendulums", pendulums(3), [4] if args.quick else [6], True),
             ("pendulums", pendulums(4), [5] if args.quick else [8], False)]
    for label, net, kappas, with_baseline in cases:
        kap = f"{kappas[0]}" if len(kappas) == 1 else f"{kappas[0]}..{kappas[-1]}"
        name = f"{label}, N = {net.N}, kappa = {kap}"
        row = {"case": name, "sequences": sum(net.N ** k for k in kappas)}
        if with_baseline:
            (bcost, bseq), bsec, n = baseline(net, kappas)
            row.update(baseline_s=bsec, baseline_best=f"{bcost:.6g} {fmt_seq(bseq)}")
        (cost, seq), sec, floor, sdps, certified = engine(net, kappas)
        row.update(engine_s=sec, floor_s=floor, sdps=sdps, best=f"{cost:.6g} {fmt_seq(seq)}", certified=certified)
        with cf.ProcessPoolExecutor(2) as ex:
            (cost2, seq2), sec2, _, _, _ = engine(net, kappas, ex)
        row.update(engine2_s=sec2, same_with_2_workers=(seq2 == seq and abs(cost2 - cost) <= 1e-9 * cost))
        if with_baseline:
            row["same_as_baseline"] = bseq == seq and abs(bcost / cost - 1) < 1e-5
        row["peak_MiB"] = peak_mib()
        rows.append(row)
        print(row, flush=True)
    if not args.no_dask and not args.quick:
        from distributed import Client, LocalCluster
        net = pendulums(6)
        with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None) as cluster, \
                Client(cluster) as client:
            (cost, seq), sec, floor, sdps, certified = engine(net, [10], client.get_executor())
        rows.append({"case": "N = 6, kappa = 10 (dask LocalCluster, 2 workers)", "sequences": 6 ** 10,
                     "engine2_s": sec, "floor_s": floor, "sdps": sdps, "best": f"{cost:.6g} {fmt_seq(seq)}",
                     "certified": certified, "peak_MiB": peak_mib()})
        print(rows[-1], flush=True)
    write_page(rows, args.quick)
    return 0


def write_page(rows, quick):
    machine = (f"{platform.platform()}, {platform.machine()}, {os.cpu_count()} cores, Python "
               f"{platform.python_version()}")
    lines = ["# Performance", "",
             "Measured by `benchmarks/sequence_search.py` on " + machine + ", "
             + time.strftime("%Y-%m-%d", time.gmtime()) + ("" if not quick else " (quick run)") + ".",
             "This page is regenerated by that script, not when the book is built; the numbers are",
             "timings of this machine.", "",
             "| case | sequences | baseline [s] | engine, serial [s] | engine, 2 workers [s] | "
             "solver floor [s] | SDPs solved | speed-up vs baseline | wall / floor | best | checks |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        base = r.get("baseline_s")
        serial = r.get("engine_s")
        two = r.get("engine2_s")
        speed = f"{base / min(x for x in (serial, two) if x):.0f}x" if base and (serial or two) else "n/a"
        wall = min(x for x in (serial, two) if x)
        ratio = f"{wall / r['floor_s']:.1f}" if r.get("floor_s") else "n/a"
        checks = []
        if "same_as_baseline" in r:
            checks.append("same optimum as baseline" if r["same_as_baseline"] else "DIFFERS from baseline")
        if "same_with_2_workers" in r:
            checks.append("same with 2 workers" if r["same_with_2_workers"] else "DIFFERS with 2 workers")
        checks.append("certified" if r.get("certified") else "NOT certified")
        checks.append(f"peak {r['peak_MiB']:.0f} MiB")
        lines.append(f"| {r['case']} | {r['sequences']} | {base:.1f} | " if base else f"| {r['case']} | {r['sequences']} | n/a | ")
        lines[-1] += (f"{serial:.1f} | " if serial else "n/a | ") + (f"{two:.1f} | " if two else "n/a | ")
        lines[-1] += f"{r.get('floor_s', 0):.1f} | {r.get('sdps', 0)} | {speed} | {ratio} | {r['best']} | {'; '.join(checks)} |"
    lines += ["", "The engine's time is mostly the periodic-LQR bounds and the DP, not the SDPs: see",
              "`coop/sequence_search.py`. The solver floor is Clarabel's own reported solve time."]
    (ROOT / "book" / "performance.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    raise SystemExit(main())
