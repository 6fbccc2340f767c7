"""Fast, exact search over sequences for N plants (Theorem 4.2, eq. 4.28).

The value of a sequence is ``sum_i f_i(S_i)``, where ``S_i`` is the set of phases at which
plant ``i`` is served and ``f_i`` is plant ``i``'s Theorem 4.2 value for that pattern (block
separability, :mod:`coop.cooperative.search`). A sequence is therefore an assignment of the
``kappa`` phases to the ``N`` plants, every plant getting at least one phase, and

    min over sequences  =  min over partitions (S_1, ..., S_N) of {0..kappa-1}  sum_i f_i(S_i),

which dynamic programming over subsets solves in ``O(N 3^kappa)`` additions (vectorised over
the subset pairs), never listing the ``N^kappa`` sequences. Only ``f_i(S)`` needs SDPs, and
most are never solved:

* the periodic LQR ``g_i(S) <= f_i(S)`` bounds every pattern from below. A rotation of a
  pattern has the same periodic Riccati solution, shifted
  (:func:`coop.cooperative.periodic_lqr.rotate`),
  so one LQR per plant and necklace (rotation class) gives all of them: at kappa = 8, 35
  solves per plant instead of 255;
* each round runs the DP on ``h = f`` where solved and ``h = g`` elsewhere; the DP value is a
  lower bound on the optimum, and if its minimiser uses only solved patterns it *is* the
  optimum (its value equals a feasible sequence's value). Otherwise the unsolved patterns of
  the minimiser are solved (in parallel on the given executor) and the round repeats.

The SDPs are assembled directly for Clarabel (:mod:`coop.sdp.conic`), with the periodic LQR of the
bound reused as preconditioner. The result is exact and independent of the number of workers
(ties go to the lowest thesis index). Ctrl-C returns the best certified design so far, marked
``partial``. The statistics split the ``N^kappa`` sequences into pruned, bounded out,
evaluated and failed.

Rounds are sequential: each needs the previous one's values. With SDPs of tens of
milliseconds and one to three of them per round, a process pool gains little on small cases
(measured in ``benchmarks/sequence_search.py``); filling rounds with speculative SDPs of the
lowest bounds was tried and did not reduce the number of rounds.
"""

from __future__ import annotations

import concurrent.futures as cf
from dataclasses import dataclass, field
from functools import lru_cache
from math import comb

import numpy as np

from coop import validation
from coop.cooperative import codesign, periodic_lqr
from coop.cooperative.analysis import Gains
from coop.cooperative.model import Network, base_pattern
from coop.errors import (
    CoopError,
    Infeasible,
    InputError,
    NumericalError,
    OutOfMemory,
    SolverFailure,
)
from coop.sequences import no_sequence, require_period_serves_all, thesis_index, within_tie

__all__ = [
    "LQR_BATCHES",
    "MAX_KAPPA",
    "SearchStats",
    "SequenceValue",
    "SearchResult",
    "gains_of",
    "LQROptimum",
    "periodic_lqr_optimum",
    "check_kappa",
    "search",
]

INF = float("inf")  # internal DP sentinel for infeasible patterns; never returned as a cost


def _pattern(mask: int, kappa: int) -> tuple:
    return tuple(bool(mask >> k & 1) for k in range(kappa))


def _necklace(pattern: tuple) -> tuple:
    """``(c, r)``: the smallest rotation ``c`` of ``pattern`` and the shift with
    ``pattern[k] == c[(k + r) % kappa]``. Rotations share one periodic-LQR solve."""
    kappa = len(pattern)
    c = min(pattern[r:] + pattern[:r] for r in range(kappa))
    return c, next(r for r in range(kappa) if c[r:] + c[:r] == pattern)


def _lqr_task(args):
    """Periodic LQRs of one plant for a list of patterns (batched: each costs milliseconds)."""
    sp, patterns = args
    out = []
    for pattern in patterns:
        try:
            out.append((periodic_lqr.solve(sp, pattern), ""))
        except (NumericalError, OutOfMemory):
            # not a property of the pattern: the whole problem's numbers (an
            # overflowing cost) or size
            raise
        except CoopError as exc:
            out.append((None, exc))
    return out


#: The periodic LQRs are sent to the executor in this many batches (fixed, so that the work
#: does not depend on the executor).
LQR_BATCHES = 8


def _sdp_task(args):
    sp, pattern, solver, lqr, cost, robust = args
    try:
        return codesign.theorem_4_2(
            sp, pattern, solver=solver, lqr=lqr, cost=cost, robust=robust
        ), ""
    except (NumericalError, OutOfMemory):  # the whole problem's, not the pattern's
        raise
    except CoopError as exc:  # the error itself: a certified infeasibility or a solver failure
        return None, exc


@dataclass
class SearchStats:
    """What the search did.

    Examples
    --------
    >>> from coop.cooperative.dp import search
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> st = search(net, 3).stats
    >>> st.sequences, st.never_serving, st.sdps_solved  # 2^3 sequences, 2 serve one plant only
    (8, 2, 2)
    >>> st.sequences_pruned + st.sequences_bounded_out + st.sequences_evaluated
    8
    """

    sequences: int = 0  # N ** kappa
    never_serving: int = 0  # sequences pruned because some plant is never served
    patterns: int = 0  # N (2^kappa - 1)
    lqr_infeasible: int = 0  # patterns the periodic LQR cannot stabilise
    lqr_solved: int = 0  # periodic LQRs solved (one per necklace; rotations share it)
    sdps_solved: int = 0
    sdps_failed: int = 0
    rounds: int = 0
    solver_seconds: float = 0.0  # sum of the solver's own times over the SDPs solved
    # The N^kappa sequences, split four ways (they add up to ``sequences``):
    sequences_pruned: int = (
        0  # a plant never served, or a pattern the periodic LQR cannot stabilise
    )
    sequences_bounded_out: int = 0  # some pattern unsolved: their LQR bound is above the optimum
    #                                 (for a partial result: not decided yet)
    sequences_evaluated: int = 0  # every pattern solved: their exact value is known
    sequences_failed: int = 0  # some pattern's SDP failed (see SearchResult.certified)

    #: The CLI's ``search`` keys (users' scripts read them: never renamed) and the field each sums.
    JSON_KEYS = {
        "sdps_solved": "sdps_solved",
        "sdps_failed": "sdps_failed",
        "patterns": "patterns",
        "never_serving_pruned": "never_serving",
        "periodic_lqrs": "lqr_solved",
        "sequences_pruned": "sequences_pruned",
        "sequences_bounded_out": "sequences_bounded_out",
        "sequences_evaluated": "sequences_evaluated",
        "sequences_failed": "sequences_failed",
    }

    @classmethod
    def summed(cls, stats) -> dict:
        """The counts of several searches (one per period) added up, under the JSON keys."""
        stats = list(stats)
        return {key: sum(getattr(s, f) for s in stats) for key, f in cls.JSON_KEYS.items()}


@dataclass(frozen=True)
class SequenceValue:
    """One sequence of a search: its Theorem 4.2 value and periodic-LQR bound, or why it has
    none.

    Examples
    --------
    >>> from coop.cooperative.search import exhaustive
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> v = exhaustive(net, 2).values[0]  # (1 1): plant 2 is never served
    >>> v.sequence, v.cost, v.reason
    ((0, 0), None, 'plant(s) [2] never served: pruned')
    """

    sequence: tuple
    cost: float | None
    lqr_cost: float | None
    reason: str = ""

    @property
    def feasible(self) -> bool:
        return self.cost is not None


@dataclass(frozen=True)
class SearchResult:
    """The optimum of Theorem 4.2 (eq. 4.28) found by either engine: this module's bounded DP
    (one kappa) or :func:`coop.cooperative.search.exhaustive` (every sequence, as the thesis).

    :func:`coop.design` certifies it and returns a :class:`coop.Design`.

    Examples
    --------
    >>> from coop.cooperative.dp import search
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> r = search(net, 3)
    >>> r.sequence, r.certified, r.lower_bound <= r.cost
    ((1, 0, 1), True, True)
    """

    kappa: int
    sequence: tuple  # 0-based
    cost: float  # sum of the per-plant SDP values
    lower_bound: float  # periodic-LQR value of the same sequence
    partial: bool
    certified: bool  # no failed SDP could hide a better sequence
    stats: SearchStats
    plants: tuple  # codesign.PlantDesign of each plant for the optimal sequence
    sequences_feasible: int  # sequences serving every plant whose patterns all have an LQR
    failures: dict = field(default_factory=dict)  # (plant, mask) -> message
    values: tuple = ()  # SequenceValue of every sequence (the exhaustive engine only)
    unresolved: tuple = ()  # failed SequenceValues that could hide a better one (exhaustive)

    @property
    def gains(self) -> tuple:
        """:class:`~coop.cooperative.analysis.Gains` ``(L_i, K_i)`` per plant (eq. 4.17);
        ``K_i = 0``."""
        return gains_of(self.plants)

    @property
    def lqr_cost(self) -> float:
        """The plants' periodic-LQR values for their patterns (a lower bound on :attr:`cost`)."""
        return float(sum(p.lqr_cost for p in self.plants))


def gains_of(plants) -> tuple:
    """:class:`~coop.cooperative.analysis.Gains` ``(L_i, 0)`` for each plant's Theorem 4.2
    design (eq. 4.17 with ``K_i = 0``).

    Examples
    --------
    >>> from coop.cooperative.dp import gains_of, search
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> L, K = gains_of(search(net, 2).plants)[0]
    >>> L.shape, K
    ((1, 1), array([[0.]]))
    """
    return tuple(Gains(p.gain, np.zeros((p.gain.shape[0],) * 2)) for p in plants)


@lru_cache(maxsize=4)
def _submask_pairs(kappa: int):
    """Every pair ``(t, s)`` with ``s`` a non-empty subset of ``t`` (``3^kappa - 2^kappa`` of
    them), sorted by ``t``, as ``(t - s, s, starts)`` with the start of each ``t``'s run; built
    one bit at a time. The indices are returned as ``intp``: numpy gathers with them 2.6 times
    as fast as with ``int32`` (7.3 ms against 2.8 ms for a table at kappa = 12), for twice the
    memory (76 MB at kappa = 14)."""
    t = np.zeros(1, dtype=np.int32)
    s = np.zeros(1, dtype=np.int32)
    for b in range(kappa):
        bit = np.int32(1 << b)
        t, s = np.concatenate([t, t | bit, t | bit]), np.concatenate([s, s, s | bit])
    keep = s != 0
    t, s = t[keep], s[keep]
    order = np.argsort(t, kind="stable")
    t, s = t[order], s[order]
    starts = np.searchsorted(t, np.arange(1, 1 << kappa))
    return (t ^ s).astype(np.intp), s.astype(np.intp), starts


def _step(best: np.ndarray, v: np.ndarray, kappa: int, work: np.ndarray) -> np.ndarray:
    """One plant more: ``new[t] = min over non-empty s subset of t of best[t - s] + v[s]``.

    ``work`` is ``(2, len(pairs))`` scratch: gathering into it, not into fresh arrays, halves the
    step's time at kappa = 12 (2.2 ms against 5.5 ms, 200 steps each), as each fresh 4 MB array
    is new memory the kernel must map. The scratch lives as long as the search (76 MB at
    kappa = 14, which the fresh arrays took at every step)."""
    TS, S, starts = _submask_pairs(kappa)
    np.take(best, TS, out=work[0])
    np.take(v, S, out=work[1])
    np.add(work[0], work[1], out=work[0])
    new = np.empty(1 << kappa)
    new[0] = INF
    np.minimum.reduceat(work[0], starts, out=new[1:])
    return new


class _Partitions:
    """``min over partitions of sum_i values[i, S_i]``: ``(value, masks)`` (``masks[i] = S_i``).

    ``best_i[t] = min over non-empty s subset of t of best_{i-1}[t - s] + values[i, s]``,
    vectorised over the submask pairs of :func:`_submask_pairs`. Only the tables of the first
    ``N - 1`` plants are built whole; the last plant needs ``t = full`` only, and the minimiser
    is recovered backwards from the tables (the first minimising ``s`` of each run, as a
    whole-table argmin would give). A round of :func:`search` changes the values of a few
    plants, so the tables of the plants before the first changed row are kept between calls.
    """

    def __init__(self, N: int, kappa: int):
        self.N, self.kappa = N, kappa
        self.rows: list[np.ndarray] = []  # the values of the last call
        self.tables: list[np.ndarray] = []  # tables[i] = best_i, for i < N - 1
        pairs = len(_submask_pairs(kappa)[1]) if N > 1 else 0
        self.work = np.empty((2, pairs))  # scratch of :func:`_step`

    def __call__(self, values: np.ndarray):
        N, kappa = self.N, self.kappa
        full = (1 << kappa) - 1
        _, S, starts = _submask_pairs(kappa)
        keep = 0
        while keep < min(len(self.rows), N - 1) and np.array_equal(self.rows[keep], values[keep]):
            keep += 1
        del self.tables[keep:]
        empty = np.full(full + 1, INF)
        empty[0] = 0.0
        for i in range(keep, N - 1):
            before = self.tables[-1] if self.tables else empty
            self.tables.append(_step(before, values[i], kappa, self.work))
        self.rows = [np.array(values[i], dtype=float) for i in range(N)]
        before = [empty] + self.tables  # before[i]: best over the plants ahead of plant i
        masks, t, value = [0] * N, full, INF
        for i in range(N - 1, -1, -1):
            run = S[starts[t - 1] : starts[t] if t < full else len(S)]
            cand = before[i][t ^ run] + values[i][run]
            j = int(np.argmin(cand))
            if i == N - 1:
                value = float(cand[j])
                if not np.isfinite(value):
                    return INF, None
            masks[i] = int(run[j])
            t ^= masks[i]
        return value, masks


def _dp(values: np.ndarray, N: int, kappa: int):
    """:class:`_Partitions` for one call."""
    return _Partitions(N, kappa)(values)


def _count(ok: np.ndarray, N: int, kappa: int) -> int:
    """Number of assignments (sequences) whose every pattern ``S_i`` has ``ok[i, S_i]``."""
    full = (1 << kappa) - 1
    TS, S, starts = _submask_pairs(kappa)
    # exact integers: int64 while N^kappa fits, Python integers beyond
    dtype = np.int64 if N**kappa < 2**62 else object
    count = np.zeros(full + 1, dtype=dtype)
    count[0] = 1
    for i in range(N):
        terms = count[TS] * ok[i, S].astype(dtype)
        count = np.concatenate([np.zeros(1, dtype=dtype), np.add.reduceat(terms, starts)])
    return int(count[full])


def _sequence(masks, kappa):
    seq = [0] * kappa
    for i, m in enumerate(masks):
        for k in range(kappa):
            if m >> k & 1:
                seq[k] = i
    return tuple(seq)


class _Rotations(dict):
    """``(plant, base pattern) -> PeriodicLQR`` (or ``None``), each rotated from its necklace's
    solve when it is first asked for: the search asks for a few hundred of the N 2^kappa."""

    def __init__(self, rotation: dict, plants: list):
        super().__init__()
        self.rotation, self.plants = rotation, plants

    def __missing__(self, key):
        sol, r = self.rotation[key]
        self[key] = None if sol is None else periodic_lqr.rotate(self.plants[key[0]], sol, r)
        return self[key]


@dataclass
class _Bounds:
    lower: np.ndarray  # (N, 2^kappa): the periodic-LQR value of each plant and pattern mask
    lqr_of: dict  # (plant, base pattern) -> PeriodicLQR or None
    base: dict  # (plant, mask) -> base pattern
    lqr_infeasible: int
    lqr_solved: int
    why: dict  # plant -> the first reason one of its periodic LQRs failed
    unsettled: dict  # (plant, base pattern) -> the SolverFailure of its periodic LQR


def _bounds(net: Network, kappa: int, run, cost: str = "impulse", robust: bool = False) -> _Bounds:
    """The periodic-LQR value of every plant and pattern of length ``kappa``: one LQR per plant
    and necklace (rotation class of base patterns), rotated to every member. A pattern serving
    a plant at more than ``kappa - N + 1`` phases leaves another plant unserved, so it is in no
    sequence the search counts, and its value is left infinite (at N = 6, kappa = 12, 794 of
    the 4,095 patterns)."""
    N, full = net.N, (1 << kappa) - 1
    lower = np.full((N, full + 1), INF)
    jobs = [
        (i, m) for i in range(N) for m in range(1, full + 1) if bin(m).count("1") <= kappa - N + 1
    ]
    base = {(i, m): base_pattern(_pattern(m, kappa)) for i, m in jobs}
    neck = {b: _necklace(b) for b in set(base.values())}
    unique = sorted({(i, neck[base[(i, m)]][0]) for i, m in jobs})
    size = -(-len(unique) // LQR_BATCHES)
    groups = []  # (plant, its patterns) within one batch
    for k in range(0, len(unique), size):
        chunk = unique[k : k + size]
        for i in sorted({j for j, _ in chunk}):
            groups.append((i, [c for j, c in chunk if j == i]))
    bound_plant = [sp.at_vertex(0) if robust else sp for sp in net.plants]
    results = run(_lqr_task, [(bound_plant[i], cs) for i, cs in groups])
    solved_lqr = {(i, c): r for (i, cs), out in zip(groups, results) for c, r in zip(cs, out)}
    costs = {  # every rotation's value, per plant and necklace
        (i, c): periodic_lqr.rotation_costs(bound_plant[i], out[0], cost)
        for (i, c), out in solved_lqr.items()
        if out[0] is not None
    }
    rotation, infeasible, unsettled = {}, 0, {}
    for i, m in jobs:
        b = base[(i, m)]
        c, r = neck[b]
        sol, exc = solved_lqr[(i, c)]
        rotation[(i, b)] = (sol, r)
        if isinstance(exc, SolverFailure):
            # no bound (the recursion could not settle in double precision, which proves
            # nothing): costs are >= 0, and the pattern's SDP, which needs this LQR too, fails
            # and is reported as a failure (without solving the same recursion again)
            lower[i, m] = 0.0
            unsettled[(i, b)] = exc
        elif sol is None:
            infeasible += 1
        else:
            lower[i, m] = costs[(i, c)][r % kappa]
    lqr_of = _Rotations(rotation, bound_plant)
    why = {}
    for (i, _), out in sorted(solved_lqr.items()):
        if out[0] is None:
            why.setdefault(i, str(out[1]))
    return _Bounds(lower, lqr_of, base, infeasible, len(unique), why, unsettled)


@dataclass(frozen=True)
class LQROptimum:
    """The best periodic schedule of ``C(kappa)`` with phase-dependent gains (periodic LQR).

    Examples
    --------
    >>> from coop.cooperative.dp import periodic_lqr_optimum
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> o = periodic_lqr_optimum(net, 3)
    >>> o.sequence, len(o.plants)
    ((1, 0, 1), 2)
    """

    kappa: int
    sequence: tuple  # 0-based
    cost: float  # sum of the plants' periodic-LQR values for the objective
    plants: tuple  # periodic_lqr.PeriodicLQR per plant, for the sequence's patterns


def periodic_lqr_optimum(net: Network, kappa: int, cost: str = "impulse") -> LQROptimum:
    """``min over sequences of C(kappa)`` of the periodic-LQR cost (phase-dependent gains): the
    exact optimum over periodic schedules of length ``kappa``, a lower bound of every periodic
    design with that period (beyond the thesis). The same subset DP as :func:`search`, on the
    bounds alone; ties go to the lowest thesis index.

    Raises
    ------
    Infeasible
        If no sequence can stabilise every plant.

    Examples
    --------
    The phase-dependent gains bound the constant-gain design of the same period from below:

    >>> import coop
    >>> from coop.cooperative.dp import periodic_lqr_optimum
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> periodic_lqr_optimum(net, 3).cost <= coop.design(net, 3).sdp_cost
    True
    """
    kappa = require_period_serves_all(net.N, validation.integer_at_least("kappa", kappa, 1))
    bounds = _bounds(net, kappa, lambda fn, items: [fn(x) for x in items], cost)
    value, masks = _dp(bounds.lower, net.N, kappa)
    if masks is None:
        raise Infeasible(f"periodic LQR, kappa={kappa}", "no sequence stabilises every plant")
    seq = _lowest_index_tie(net, kappa, _sequence(masks, kappa), value, bounds.lower)
    masks = [sum(1 << k for k in range(kappa) if seq[k] == i) for i in range(net.N)]
    plants = []
    for i, sp in enumerate(net.plants):
        # the pattern itself (not its base), so that the gains are indexed by the phases of seq
        plants.append(periodic_lqr.solve(sp, _pattern(masks[i], kappa)))
    return LQROptimum(
        kappa, seq, float(sum(bounds.lower[i, m] for i, m in enumerate(masks))), tuple(plants)
    )


#: Longest period the subset DP takes: it visits 3^kappa subset pairs (4.8 million at 14, whose
#: indices and the DP's scratch take about 150 MB; a search at N = 2, kappa = 14 peaked 290 MiB
#: above one at kappa = 8, 414 MiB in all).
MAX_KAPPA = 14


def check_kappa(N: int, kappa) -> int:
    """``kappa`` as an int, or :class:`InputError`: below ``N`` no sequence serves every plant, and
    above :data:`MAX_KAPPA` the DP's tables outgrow the memory.

    Examples
    --------
    >>> from coop.cooperative.dp import check_kappa
    >>> check_kappa(2, 3)
    3
    >>> check_kappa(3, 2)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.InputError: kappa: expected kappa >= N = 3, ...
    """
    kappa = require_period_serves_all(N, validation.integer_at_least("kappa", kappa, 1))
    if kappa > MAX_KAPPA:
        raise InputError(
            "kappa",
            f"kappa <= {MAX_KAPPA} (the subset DP visits 3^kappa subset pairs; "
            "at kappa = 14 that is 4.8 million, and about 300 MB of memory)",
            f"{kappa}",
        )
    return kappa


def search(
    net: Network,
    kappa: int,
    solver: str | None = None,
    executor: cf.Executor | None = None,
    progress: bool = False,
    max_rounds: int = 100000,
    cost: str = "impulse",
    robust: bool = False,
) -> SearchResult:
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
    cost : ``"impulse"`` or ``"average"``
        The objective (:func:`coop.cooperative.codesign.theorem_4_2`); the periodic-LQR bound
        uses the same objective (:func:`coop.cooperative.periodic_lqr.cost_of`), and the
        average cost is rotation-invariant, so the necklace sharing still holds.
    robust : bool
        Robust design over each plant's polytope; the bound is vertex 1's periodic LQR (the
        robust value is at least any vertex's value, which is at least its LQR).
    Raises
    ------
    Infeasible
        If no sequence is feasible.
    SolverFailure
        If no sequence is solved and the solver left some SDPs undecided (not proved infeasible).

    Examples
    --------
    The bounded DP solves 2 SDPs where the thesis's exhaustive search would solve one per sequence;
    it agrees with that search:

    >>> from coop.cooperative.dp import search
    >>> from coop.cooperative.search import exhaustive
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> r = search(net, 3)
    >>> r.sequence, r.stats.sdps_solved
    ((1, 0, 1), 2)
    >>> e = exhaustive(net, 3)
    >>> e.sequence == r.sequence and abs(e.cost / r.cost - 1) < 1e-6
    True
    """
    N = net.N
    kappa = check_kappa(N, kappa)
    full = (1 << kappa) - 1
    stats = SearchStats(sequences=N**kappa, patterns=N * full)
    # sequences that serve every plant = surjections onto N plants
    surj = sum((-1) ** j * comb(N, j) * (N - j) ** kappa for j in range(N + 1))
    stats.never_serving = N**kappa - surj
    run = (
        (lambda fn, items: list(executor.map(fn, items)))
        if executor
        else (lambda fn, items: [fn(x) for x in items])
    )

    bounds = _bounds(net, kappa, run, cost, robust)
    lower, lqr_of, base = bounds.lower, bounds.lqr_of, bounds.base
    stats.lqr_infeasible, stats.lqr_solved = bounds.lqr_infeasible, bounds.lqr_solved
    sdp_of = {}  # (plant, base pattern) -> (design or None, message)
    exact = np.full((N, full + 1), np.nan)
    designs = {}
    failures = {}
    best_seq, best_cost, partial = None, None, False
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(desc=f"kappa={kappa}: SDP rounds", unit="round")
    partitions = _Partitions(N, kappa)  # keeps its tables from round to round
    solver_failed = False  # some SDP failed in the solver (rather than being proved infeasible)
    try:
        for _ in range(max_rounds):
            stats.rounds += 1
            h = np.where(np.isnan(exact), lower, exact)
            for i, m in failures:
                h[i, m] = INF  # a failed SDP cannot be certified; excluded and reported
            value, masks = partitions(h)
            if masks is None:
                break
            todo = [(i, m) for i, m in enumerate(masks) if np.isnan(exact[i, m])]
            if not todo:
                best_seq, best_cost = _sequence(masks, kappa), value
                break
            new = sorted({(i, base[(i, m)]) for i, m in todo} - set(sdp_of))
            sdp_of.update((k, (None, bounds.unsettled[k])) for k in new if k in bounds.unsettled)
            solve = [k for k in new if k not in bounds.unsettled]
            tasks = [(net.plants[i], b, solver, lqr_of[(i, b)], cost, robust) for i, b in solve]
            sdp_of.update(zip(solve, run(_sdp_task, tasks)))
            for i, m in todo:
                design, exc = sdp_of[(i, base[(i, m)])]
                if design is None:
                    failures[(i, m)] = str(exc)
                    solver_failed = solver_failed or not isinstance(exc, Infeasible)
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
        if masks is None:  # nothing solved yet at this period: an interrupt, not an infeasibility
            raise
        best_seq, best_cost = _sequence(masks, kappa), value
    finally:
        if bar is not None:
            bar.close()
    if best_seq is None:
        stuck = [i for i in range(N) if not np.isfinite(lower[i]).any()]  # no pattern has an LQR
        detail = (
            f" ({len(failures)} SDPs failed; the first: {next(iter(failures.values()))})"
            if failures
            else ""
        ) + (
            f"; every pattern of {net.plants[stuck[0]].name} fails: {bounds.why[stuck[0]]}"
            if stuck and stuck[0] in bounds.why
            else ""
        )
        raise no_sequence(f"Theorem 4.2, kappa={kappa}", detail, solver_failed)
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
    feasible = np.isfinite(lower)
    not_failed = feasible.copy()
    for i, m in failures:
        not_failed[i, m] = False
    n_feasible, n_not_failed = _count(feasible, N, kappa), _count(not_failed, N, kappa)
    stats.sequences_evaluated = _count(~np.isnan(exact), N, kappa)
    stats.sequences_pruned = stats.sequences - n_feasible
    stats.sequences_failed = n_feasible - n_not_failed
    stats.sequences_bounded_out = n_not_failed - stats.sequences_evaluated
    return SearchResult(
        kappa, best_seq, cost, bound, partial, certified, stats, plants, n_feasible, failures
    )


def _lowest_index_tie(net, kappa, seq, cost, exact):
    """Among sequences whose *solved* value ties the optimum, the lowest thesis index.

    Only sequences made of solved patterns can tie (an unsolved one has a lower bound above
    the optimum, or it would have been solved), so this enumerates solved patterns only.
    """
    N = net.N
    solved = [[m for m in range(1, (1 << kappa)) if not np.isnan(exact[i, m])] for i in range(N)]
    best = seq

    def rec(i, used, acc, masks):
        nonlocal best
        if not within_tie(acc, cost):  # the one tie rule (coop.sequences.best_of)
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
