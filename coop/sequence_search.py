"""Fast, exact search over sequences for N plants (Theorem 4.2, eq. 4.28).

The value of a sequence is ``sum_i f_i(S_i)``, where ``S_i`` is the set of phases at which
plant ``i`` is served and ``f_i`` is plant ``i``'s Theorem 4.2 value for that pattern (block
separability, :mod:`coop.design_search`). A sequence is therefore an assignment of the
``kappa`` phases to the ``N`` plants, every plant getting at least one phase, and

    min over sequences  =  min over partitions (S_1, ..., S_N) of {0..kappa-1}  sum_i f_i(S_i),

which dynamic programming over subsets solves in ``O(N 3^kappa)`` additions, never listing
the ``N^kappa`` sequences. Only ``f_i(S)`` needs SDPs, and most are never solved:

* the periodic LQR ``g_i(S) <= f_i(S)`` (milliseconds) bounds every pattern from below;
* each round runs the DP on ``h = f`` where solved and ``h = g`` elsewhere; the DP value is a
  lower bound on the optimum, and if its minimiser uses only solved patterns it *is* the
  optimum (its value equals a feasible sequence's value). Otherwise the unsolved patterns of
  the minimiser are solved (in parallel on the given executor) and the round repeats.

The result is exact and independent of the number of workers (ties go to the lowest thesis
index). Ctrl-C returns the best certified design so far, marked ``partial``.
"""
from __future__ import annotations

import concurrent.futures as cf
from dataclasses import dataclass, field
from math import comb
from typing import Sequence

import numpy as np

from . import codesign, periodic_lqr, validation
from .errors import CoopError, Infeasible, InputError
from .network import Network, base_pattern
from .search import thesis_index

INF = float("inf")   # internal DP sentinel for infeasible patterns; never returned as a cost


def _pattern(mask: int, kappa: int) -> tuple:
    return tuple(bool(mask >> k & 1) for k in range(kappa))


def _lqr_task(args):
    sp, pattern = args
    try:
        return periodic_lqr.solve(sp, pattern).cost, ""
    except CoopError as exc:
        return None, str(exc)


def _sdp_task(args):
    sp, pattern, solver = args
    try:
        return codesign.theorem_4_2(sp, pattern, solver=solver), ""
    except CoopError as exc:
        return None, str(exc)


@dataclass
class SearchStats:
    """What the search did."""

    sequences: int = 0            # N ** kappa
    never_serving: int = 0        # sequences pruned because some plant is never served
    patterns: int = 0             # N (2^kappa - 1)
    lqr_infeasible: int = 0       # patterns the periodic LQR cannot stabilise
    sdps_solved: int = 0
    sdps_failed: int = 0
    rounds: int = 0
    solver_seconds: float = 0.0   # sum of the solver's own times over the SDPs solved


@dataclass(frozen=True)
class FastResult:
    """The optimum of Theorem 4.2 over C(kappa)."""

    kappa: int
    sequence: tuple               # 0-based
    cost: float                   # sum of the per-plant SDP values
    lower_bound: float            # periodic-LQR value of the same sequence
    partial: bool
    certified: bool               # no failed SDP could hide a better sequence
    stats: SearchStats
    plants: tuple                 # codesign.PlantDesign of each plant for the optimal sequence
    sequences_feasible: int       # sequences serving every plant whose patterns all have an LQR
    failures: dict = field(default_factory=dict)   # (plant, mask) -> message


def _dp(values: np.ndarray, N: int, kappa: int):
    """min over partitions of sum_i values[i, S_i]; returns (value, masks) (masks[i] = S_i)."""
    full = (1 << kappa) - 1
    best = np.full(full + 1, INF)
    best[0] = 0.0
    choice = []
    for i in range(N):
        new = np.full(full + 1, INF)
        arg = np.zeros(full + 1, dtype=np.int64)
        for used in np.flatnonzero(np.isfinite(best)):
            free = full & ~int(used)
            s = free
            while s:
                v = best[used] + values[i, s]
                t = int(used) | s
                # ties: prefer the lexicographically smallest sequence (decided at the end)
                if v < new[t]:
                    new[t], arg[t] = v, s
                s = (s - 1) & free
        best = new
        choice.append(arg)
    if not np.isfinite(best[full]):
        return INF, None
    masks, t = [0] * N, full
    for i in range(N - 1, -1, -1):
        masks[i] = int(choice[i][t])
        t &= ~masks[i]
    return float(best[full]), masks


def _sequence(masks, kappa):
    seq = [0] * kappa
    for i, m in enumerate(masks):
        for k in range(kappa):
            if m >> k & 1:
                seq[k] = i
    return tuple(seq)


def search(net: Network, kappa: int, solver: str | None = None, executor: cf.Executor | None = None,
           progress: bool = False, max_rounds: int = 100000) -> FastResult:
    """Exact minimum of Theorem 4.2 over ``C(kappa)`` by bounded dynamic programming.

    Parameters
    ----------
    net : Network
    kappa : int
        ``kappa >= N``.
    executor : concurrent.futures.Executor, optional
        Runs the periodic LQRs and the SDPs (e.g. ``ProcessPoolExecutor(2)`` or a
        ``dask.distributed`` client's ``get_executor()``); serial if omitted.
    progress : bool
        A tqdm progress bar over rounds.

    Raises
    ------
    Infeasible
        If no sequence is feasible.
    """
    kappa = validation.integer_at_least("kappa", kappa, 1)
    N = net.N
    if kappa < N:
        raise InputError("kappa", f"kappa >= N = {N}, so that a sequence can serve every plant", f"{kappa}")
    if kappa > 16:
        raise InputError("kappa", "kappa <= 16 (the subset DP holds 2^kappa values per plant)", f"{kappa}")
    full = (1 << kappa) - 1
    stats = SearchStats(sequences=N ** kappa, patterns=N * full)
    # sequences that serve every plant = surjections onto N plants
    surj = sum((-1) ** j * comb(N, j) * (N - j) ** kappa for j in range(N + 1))
    stats.never_serving = N ** kappa - surj
    run = (lambda fn, items: list(executor.map(fn, items))) if executor else (lambda fn, items: [fn(x) for x in items])

    lower = np.full((N, full + 1), INF)
    jobs = [(i, m) for i in range(N) for m in range(1, full + 1)]
    base = {(i, m): base_pattern(_pattern(m, kappa)) for i, m in jobs}
    unique = sorted({(i, base[(i, m)]) for i, m in jobs})
    lqr_of = dict(zip(unique, run(_lqr_task, [(net.plants[i], b) for i, b in unique])))
    for i, m in jobs:
        val, _ = lqr_of[(i, base[(i, m)])]
        if val is None:
            stats.lqr_infeasible += 1
        else:
            lower[i, m] = val
    sdp_of = {}   # (plant, base pattern) -> (design or None, message)
    exact = np.full((N, full + 1), np.nan)
    designs = {}
    failures = {}
    best_seq, best_cost, partial = None, None, False
    bar = None
    if progress:
        from tqdm.auto import tqdm
        bar = tqdm(desc=f"kappa={kappa}: SDP rounds", unit="round")
    try:
        for _ in range(max_rounds):
            stats.rounds += 1
            h = np.where(np.isnan(exact), lower, exact)
            for (i, m) in failures:
                h[i, m] = INF   # a failed SDP cannot be certified; excluded and reported
            value, masks = _dp(h, N, kappa)
            if masks is None:
                break
            todo = [(i, m) for i, m in enumerate(masks) if np.isnan(exact[i, m])]
            if not todo:
                best_seq, best_cost = _sequence(masks, kappa), value
                break
            new = sorted({(i, base[(i, m)]) for i, m in todo} - set(sdp_of))
            sdp_of.update(zip(new, run(_sdp_task, [(net.plants[i], b, solver) for i, b in new])))
            for i, m in todo:
                design, msg = sdp_of[(i, base[(i, m)])]
                if design is None:
                    failures[(i, m)] = msg
                else:
                    exact[i, m] = design.sdp_cost
                    designs[(i, m)] = design
            for key in new:
                design = sdp_of[key][0]
                if design is None:
                    stats.sdps_failed += 1
                else:
                    stats.sdps_solved += 1
                    stats.solver_seconds += design.solve_time
            if bar is not None:
                bar.update(1)
                bar.set_postfix(sdps=stats.sdps_solved)
    except KeyboardInterrupt:
        partial = True
        h = np.where(np.isnan(exact), INF, exact)
        value, masks = _dp(h, N, kappa)
        if masks is not None:
            best_seq, best_cost = _sequence(masks, kappa), value
    finally:
        if bar is not None:
            bar.close()
    if best_seq is None:
        raise Infeasible(f"Theorem 4.2, kappa={kappa}", "no sequence is feasible"
                         + (f" ({len(failures)} SDPs failed)" if failures else ""))
    best_seq = _lowest_index_tie(net, kappa, best_seq, best_cost, exact)
    masks = [sum(1 << k for k in range(kappa) if best_seq[k] == i) for i in range(N)]
    cost = float(sum(exact[i, m] for i, m in enumerate(masks)))
    bound = float(sum(lower[i, m] for i, m in enumerate(masks)))
    # A failed SDP is excluded above; the optimum stands only if, with every failed pattern at
    # its lower bound, no assignment can go below it.
    certified = not partial
    if failures and not partial:
        h = np.where(np.isnan(exact), lower, exact)
        certified = _dp(h, N, kappa)[0] >= cost * (1 - 1e-9)
    plants = tuple(designs[(i, m)] for i, m in enumerate(masks))
    return FastResult(kappa, best_seq, cost, bound, partial, certified, stats, plants,
                      _count_feasible(np.isfinite(lower), N, kappa), failures)


def _count_feasible(ok: np.ndarray, N: int, kappa: int) -> int:
    """Number of assignments (sequences) whose every pattern is marked ``ok``."""
    full = (1 << kappa) - 1
    count = np.zeros(full + 1, dtype=object)
    count[0] = 1
    for i in range(N):
        new = np.zeros(full + 1, dtype=object)
        for used in range(full + 1):
            if not count[used]:
                continue
            free = full & ~used
            s = free
            while s:
                if ok[i, s]:
                    new[used | s] += count[used]
                s = (s - 1) & free
        count = new
    return int(count[full])


def _lowest_index_tie(net, kappa, seq, cost, exact, tol=1e-6):
    """Among sequences whose *solved* value ties the optimum, the lowest thesis index.

    Only sequences made of solved patterns can tie (an unsolved one has a lower bound above
    the optimum, or it would have been solved), so this enumerates solved patterns only.
    """
    N = net.N
    solved = [[m for m in range(1, (1 << kappa)) if not np.isnan(exact[i, m])] for i in range(N)]
    best = seq

    def rec(i, used, acc, masks):
        nonlocal best
        if acc > cost * (1 + tol):
            return
        if i == N:
            if used == (1 << kappa) - 1:
                cand = _sequence(masks, kappa)
                if thesis_index(cand, N) < thesis_index(best, N):
                    best = cand
            return
        for m in solved[i]:
            if m & used:
                continue
            rec(i + 1, used | m, acc + exact[i, m], masks + [m])
    rec(0, 0, 0.0, [])
    return best
