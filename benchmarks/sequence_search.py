"""Side-by-side timing of the sequence search (issue "Design at scale"), in one run.

    .venv/bin/python benchmarks/sequence_search.py [--quick] [--no-dask]

1. Baseline: one fresh cvxpy problem per sequence, joint over all plants, as the thesis's
   appendix does (:func:`joint_sdp`: every plant's eliminated, preconditioned LMIs of
   coop.cooperative.codesign in one cvxpy problem), for the Table 4.1 sweep (N = 2,
   kappa = 2..7) and for N = 3, kappa = 6.
2. The engine (coop.cooperative.dp): serial, with 2 worker processes, and for N = 6,
   kappa = 10 on a dask LocalCluster.
3. The floor: the sum of Clarabel's own solve times for the SDPs the engine solved.
4. "Build once, solve many": one plant's Theorem 4.2 SDP for every pattern of a length,
   (a) a fresh cvxpy problem per pattern, (b) one DPP-parametrised cvxpy problem compiled
   once (the pattern enters as parameters), (c) the conic data assembled directly for
   Clarabel (coop.sdp.conic, what the engine uses).

Prints tables with ratios and writes them to book/performance.md, naming the machine.
Not a test: timings depend on the machine.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import json
import os
import platform
import resource
import time
from pathlib import Path

import cvxpy as cp
import numpy as np

from coop.cooperative import codesign, literal
from coop.cooperative import dp
from coop.cooperative import model
from coop.errors import CoopError
from coop.examples import pendulum_network, random_plant
from coop.reproduce import chapter4
from coop.sdp import lmi
from coop.sequences import sequences

ROOT = Path(__file__).resolve().parents[1]


def assembly(kappa: int = 6):
    """Wall and solver time of one plant's SDP over all 2^kappa - 1 patterns, three ways."""
    sp = model.network([random_plant(np.random.default_rng(2))], 0.1).plants[0]
    patterns = [tuple(bool(m >> k & 1) for k in range(kappa)) for m in range(1, 1 << kappa)]
    rows = []
    for label, how in [
        ("fresh cvxpy problem per pattern", "cvxpy"),
        ("direct assembly for Clarabel", "direct"),
    ]:
        start, solver, values = time.perf_counter(), 0.0, {}
        for p in patterns:
            try:
                d = codesign.theorem_4_2(sp, p, assembly=how)
                solver += d.solve_time
                values[p] = d.sdp_cost
            except CoopError:
                pass
        rows.append((label, time.perf_counter() - start, solver, len(values), values, 0.0))
    # DPP: the literal LMIs with sigma_k in {0, 1} as parameters, compiled on the first solve
    sigma = [cp.Parameter(nonneg=True) for _ in range(kappa)]
    W, _, _, cons = literal.lmis(sp, tuple(sigma))
    problem = cp.Problem(cp.Minimize(cp.trace(W)), cons)
    assert problem.is_dpp()
    start, solver, values, first = time.perf_counter(), 0.0, {}, None
    for p in patterns:
        for par, v in zip(sigma, p):
            par.value = float(v)
        try:
            problem.solve(solver="CLARABEL")
            if problem.status == cp.OPTIMAL:
                values[p] = problem.value
            solver += problem.solver_stats.solve_time or 0.0
        except cp.error.SolverError:
            pass
        if first is None:
            first = time.perf_counter() - start
    rows.insert(
        1,
        (
            "one DPP problem, compiled once",
            time.perf_counter() - start,
            solver,
            len(values),
            values,
            first,
        ),
    )
    reference = rows[-1][4]
    out = []
    for label, wall, solver, n, values, compile_s in rows:
        common = [p for p in values if p in reference]
        dev = max((abs(values[p] / reference[p] - 1) for p in common), default=float("nan"))
        out.append(
            {
                "method": label,
                "wall_s": wall,
                "solver_s": solver,
                "solved": n,
                "patterns": len(patterns),
                "max_rel_dev": dev,
                "first_solve_s": compile_s,
            }
        )
        print(out[-1], flush=True)
    return out


def joint_sdp(plants, sequence) -> float:
    """One SDP for the whole sequence, joint over all plants, as the thesis's appendix poses it
    (each plant's LMIs eliminated and preconditioned as coop.cooperative.codesign builds them).
    Its value is the sum of the per-plant SDPs (block separability), which the engine uses."""
    seq = tuple(int(j) for j in sequence)
    built = [
        codesign._build(sp, tuple(j == i for j in seq), False, None, codesign._Cvxpy)
        for i, sp in enumerate(plants)
    ]
    scale = sum(b.J for b in built)
    objective = sum(b.J * b.objective for b in built) / scale
    problem = cp.Problem(cp.Minimize(objective), [c for b in built for c in b.backend.constraints])
    return lmi.solve_robust(problem, "Theorem 4.2 (joint)", None) * scale


def baseline(net, kappas):
    """Every sequence that serves all plants, one fresh joint SDP each; returns (best, seconds,
    n)."""
    start, best, n = time.perf_counter(), None, 0
    for k in kappas:
        for seq in sequences(net.N, k):
            if len(set(seq)) < net.N:
                continue
            n += 1
            try:
                cost = joint_sdp(net.plants, seq)
            except CoopError:
                continue
            if best is None or cost < best[0] * (1 - 1e-6):
                best = (cost, seq)
    return best, time.perf_counter() - start, n


#: Serial runs of the engine per case; the page shows the run of median wall time.
SERIAL_RUNS = 3


def engine(net, kappas, executor=None):
    start = time.perf_counter()
    results = [dp.search(net, k, executor=executor) for k in kappas]
    elapsed = time.perf_counter() - start
    low = min(r.cost for r in results)
    best = min((r for r in results if r.cost <= low * (1 + 1e-6)), key=lambda r: r.kappa)
    floor = sum(r.stats.solver_seconds for r in results)
    sdps = sum(r.stats.sdps_solved for r in results)
    counts = {
        key: sum(getattr(r.stats, "sequences_" + key) for r in results)
        for key in ("pruned", "bounded_out", "evaluated", "failed")
    }
    counts["lqr"] = sum(r.stats.lqr_solved for r in results)
    return (
        (best.cost, best.sequence),
        elapsed,
        floor,
        sdps,
        all(r.certified for r in results),
        counts,
    )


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
    ap.add_argument(
        "--page-only",
        action="store_true",
        help="rewrite book/performance.md from the last run's measurements "
        "(benchmarks/last_run.json)",
    )
    args = ap.parse_args()
    saved = ROOT / "benchmarks" / "last_run.json"
    if args.page_only:
        run = json.loads(saved.read_text())
        write_page(run["rows"], run["assembly"], run["quick"], run["machine"], run["date"])
        return 0
    rows = []
    sweep = [2, 3] if args.quick else [2, 3, 4, 5, 6, 7]
    cases = [
        ("Table 4.1 sweep", chapter4.experiment_weights(starts=3).network, sweep, True),
        ("pendulums", pendulum_network(3), [4] if args.quick else [6], True),
        ("pendulums", pendulum_network(4), [5] if args.quick else [8], False),
    ]
    if not args.quick:  # issue 24's target case: under 30 s serial, within 1.5x the floor
        cases.append(("pendulums", pendulum_network(6), [12], False))
    for label, net, kappas, with_baseline in cases:
        kap = f"{kappas[0]}" if len(kappas) == 1 else f"{kappas[0]}..{kappas[-1]}"
        name = f"{label}, N = {net.N}, kappa = {kap}"
        row = {"case": name, "sequences": sum(net.N**k for k in kappas)}
        if with_baseline:
            (bcost, bseq), bsec, n = baseline(net, kappas)
            row.update(baseline_s=bsec, baseline_best=f"{bcost:.6g} {fmt_seq(bseq)}")
        # the serial engine three times, the run of median wall time kept: these machines are
        # shared, and one run's time has been seen to double with the host's load
        runs = sorted((engine(net, kappas) for _ in range(SERIAL_RUNS)), key=lambda r: r[1])
        (cost, seq), sec, floor, sdps, certified, counts = runs[len(runs) // 2]
        row.update(
            engine_s=sec,
            floor_s=floor,
            sdps=sdps,
            best=f"{cost:.6g} {fmt_seq(seq)}",
            certified=certified,
            counts=counts,
        )
        with cf.ProcessPoolExecutor(2) as ex:
            (cost2, seq2), sec2, _, _, _, _ = engine(net, kappas, ex)
        row.update(
            engine2_s=sec2, same_with_2_workers=(seq2 == seq and abs(cost2 - cost) <= 1e-9 * cost)
        )
        if with_baseline:
            row["same_as_baseline"] = bseq == seq and abs(bcost / cost - 1) < 1e-5
        row["peak_MiB"] = peak_mib()
        rows.append(row)
        print(row, flush=True)
    if not args.no_dask and not args.quick:
        from distributed import Client, LocalCluster

        net = pendulum_network(6)
        with (
            LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None) as cluster,
            Client(cluster) as client,
        ):
            (cost, seq), sec, floor, sdps, certified, counts = engine(
                net, [10], client.get_executor()
            )
        (scost, sseq), ssec, _, _, _, _ = engine(net, [10])
        rows.append(
            {
                "case": "N = 6, kappa = 10 (2 workers: dask LocalCluster)",
                "sequences": 6**10,
                "engine_s": ssec,
                "engine2_s": sec,
                "floor_s": floor,
                "sdps": sdps,
                "best": f"{cost:.6g} {fmt_seq(seq)}",
                "certified": certified,
                "peak_MiB": peak_mib(),
                "counts": counts,
                "same_with_2_workers": sseq == seq and abs(scost - cost) <= 1e-9 * cost,
            }
        )
        print(rows[-1], flush=True)
    assembly_rows = [{k: v for k, v in a.items()} for a in assembly(4 if args.quick else 6)]
    machine = (
        f"{platform.platform()}, {platform.machine()}, {os.cpu_count()} cores, Python "
        f"{platform.python_version()}"
    )
    date = time.strftime("%Y-%m-%d", time.gmtime())
    saved.write_text(
        json.dumps(
            {
                "rows": rows,
                "assembly": assembly_rows,
                "quick": args.quick,
                "machine": machine,
                "date": date,
            },
            indent=1,
        )
    )
    write_page(rows, assembly_rows, args.quick, machine, date)
    return 0


def _mean_sdp_ms(rows) -> float:
    """Clarabel's mean time per SDP over the cases, in milliseconds."""
    sdps = sum(r["sdps"] for r in rows if r.get("floor_s"))
    return 1e3 * sum(r["floor_s"] for r in rows if r.get("floor_s")) / max(1, sdps)


def _targets(rows) -> list[str]:
    """The page's sentences on issue 24's targets, from the measured rows."""
    ratios = {r["case"]: r["engine_s"] / r["floor_s"] for r in rows if r.get("floor_s")}
    out = [
        f"Serial wall / floor is at most {max(ratios.values()):.2f} over these cases "
        f"({max(ratios, key=ratios.get)}).",
    ]
    big = next((r for r in rows if r["case"] == "pendulums, N = 6, kappa = 12"), None)
    if big:
        verdict = "within" if big["engine_s"] < 30 else "above"
        ratio = ratios[big["case"]]
        out += [
            f"Pendulums N = 6, kappa = 12 take {big['engine_s']:.1f} s serial, {verdict} the",
            f"30 s target, of which Clarabel's own time is {big['floor_s']:.1f} s for "
            f"{big['sdps']} SDPs",
            f"(wall / floor {ratio:.2f}, target 1.5).",
        ]
        out += (
            [
                "The floor is what the SDPs cost, so going lower needs fewer or cheaper SDPs,",
                "not less overhead.",
            ]
            if ratio <= 1.5
            else [
                "The rest is the engine's own work, which the SDPs no longer hide since",
                "Theorem 4.2's held runs are composed (`coop.cooperative.codesign`, step 3):",
                "the periodic LQR of every plant and necklace (one DARE each, "
                f"{big.get('counts', {}).get('lqr', 'n/a')} of them),",
                "the partition DP's tables (3^kappa subset pairs each, a few per round) and the "
                "SDPs'",
                "assembly (Clarabel's reported time includes its own setup).",
            ]
        )
    return out


def write_page(rows, assembly_rows, quick, machine, date):
    lines = [
        "# Performance",
        "",
        "Measured by `benchmarks/sequence_search.py` on "
        + machine
        + ", "
        + date
        + ("" if not quick else " (quick run)")
        + ".",
        "This page is regenerated by that script, not when the book is built; the numbers are",
        "timings of this machine.",
        "",
        "| case | sequences | baseline [s] | engine, serial [s] | engine, 2 workers [s] | "
        "solver floor [s] | SDPs solved | speed-up vs baseline | wall / floor | best | checks |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        base = r.get("baseline_s")
        serial = r.get("engine_s")
        two = r.get("engine2_s")
        speed = (
            f"{base / min(x for x in (serial, two) if x):.0f}x"
            if base and (serial or two)
            else "n/a"
        )
        wall = min(x for x in (serial, two) if x)
        ratio = f"{wall / r['floor_s']:.1f}" if r.get("floor_s") else "n/a"
        checks = []
        if "same_as_baseline" in r:
            checks.append(
                "same optimum as baseline" if r["same_as_baseline"] else "DIFFERS from baseline"
            )
        if "same_with_2_workers" in r:
            checks.append(
                "same with 2 workers" if r["same_with_2_workers"] else "DIFFERS with 2 workers"
            )
        checks.append("certified" if r.get("certified") else "NOT certified")
        checks.append(f"peak RSS so far {r['peak_MiB']:.0f} MiB")
        lines.append(
            f"| {r['case']} | {r['sequences']} | {base:.1f} | "
            if base
            else f"| {r['case']} | {r['sequences']} | n/a | "
        )
        lines[-1] += (f"{serial:.1f} | " if serial else "n/a | ") + (
            f"{two:.1f} | " if two else "n/a | "
        )
        lines[-1] += (
            f"{r.get('floor_s', 0):.1f} | {r.get('sdps', 0)} | {speed} | {ratio} | {r['best']} | "
            f"{'; '.join(checks)} |"
        )
    lines += [
        "",
        "The solver floor is the sum of Clarabel's own reported solve times over the SDPs the",
        "engine solved; wall / floor (the faster of serial and 2 workers) is what the engine",
        "adds (periodic-LQR bounds, the DP, data assembly, process start-up). Peak RSS is the",
        "benchmark process's high-water mark so far.",
        "",
        "The floor is measured on the serial run; a ratio below 1 means the two workers",
        "overlapped their SDPs. The serial engine runs three times a case, and the run of",
        "median wall time is shown (its floor beside it): the host is shared, and one run's",
        "time has been seen to double with its load.",
        "",
        "Two workers gain little on this 2-core machine, and lose on the smallest cases, where",
        "starting the processes costs more than the SDPs. The search runs in rounds, each",
        "needing the previous one's values, and a round solves a few SDPs (up to N on larger",
        f"networks; {_mean_sdp_ms(rows):.0f} ms each on average over these cases); the periodic "
        "LQRs are the only",
        "wide parallel step.",
        *_targets(rows),
        "Filling rounds with speculative SDPs (the unsolved patterns of lowest bound) was tried",
        "and did not reduce the number of rounds.",
        "",
        "## Where the sequences went",
        "",
        "Every sequence is pruned (a plant never served, or a pattern no gain can stabilise),",
        "bounded out (its periodic-LQR bound is above the optimum, so its SDPs are never",
        "solved), evaluated (all its patterns solved) or failed (a pattern's SDP failed; the",
        "result says whether that could hide a better sequence).",
        "",
        "| case | sequences | pruned | bounded out | evaluated | failed | periodic LQRs | SDPs |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        c = r.get("counts")
        if c:
            lines.append(
                f"| {r['case']} | {r['sequences']} | {c['pruned']} | {c['bounded_out']} | "
                f"{c['evaluated']} | {c['failed']} | {c['lqr']} | {r.get('sdps', 0)} |"
            )
    kappa = assembly_rows[0]["patterns"].bit_length()
    lines += [
        "",
        "## Build once, solve many",
        "",
        "One plant (a random second-order plant, on which the literal LMIs also solve), its",
        f"Theorem 4.2 SDP for each of the {assembly_rows[0]['patterns']} patterns of length "
        f"{kappa}:",
        "",
        "| method | wall [s] | solver [s] | first solve [s] | overhead per later SDP [ms] | "
        "solved | "
        "max rel. deviation from direct |",
        "|---|---|---|---|---|---|---|",
    ]
    per = {}
    for a in assembly_rows:
        first = a.get("first_solve_s") or 0.0
        # overhead of the solves after the first (which compiles the DPP problem)
        per[a["method"]] = (
            1000
            * (a["wall_s"] - first - a["solver_s"])
            / max(1, a["patterns"] - (1 if first else 0))
        )
        lines.append(
            f"| {a['method']} | {a['wall_s']:.2f} | {a['solver_s']:.2f} | "
            f"{first:.2f} | {per[a['method']]:.1f} | "
            f"{a['solved']} / {a['patterns']} | {a['max_rel_dev']:.1e} |"
        )
    fresh, dpp, direct = (
        per[m]
        for m in (
            "fresh cvxpy problem per pattern",
            "one DPP problem, compiled once",
            "direct assembly for Clarabel",
        )
    )
    lines += [
        "",
        "The fresh cvxpy problem and the direct assembly pose the same eliminated, preconditioned",
        "LMIs (one builder, `coop.cooperative.codesign._build`, two backends). A DPP problem "
        "cannot: the",
        "elimination changes the size of `X[n]` with the pattern, and the preconditioning",
        "`R X R'` puts a parameter on both sides of a variable, which is not DPP. The DPP row",
        "therefore parametrises the literal LMIs (4.29)-(4.30) with `sigma_k` in {0, 1}, which",
        "is DPP but is the ill-conditioned form the engine avoids; its row measures cvxpy's",
        f"per-solve overhead once compiled: {dpp:.1f} ms, against {direct:.1f} ms for direct "
        "assembly",
        f"and {fresh:.1f} ms for a fresh cvxpy problem (those two rows also include the periodic",
        "LQR that preconditions each SDP and the rebuilt certificate). Only direct assembly can "
        "pose the",
        "eliminated, preconditioned SDP, which Clarabel solves faster (solver column) and more",
        "accurately (deviation column) than the literal one, so the engine uses direct assembly.",
    ]
    (ROOT / "book" / "performance.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    raise SystemExit(main())
