"""The fast search (bounded DP over service patterns) against the exhaustive search."""

import concurrent.futures as cf

import numpy as np
import pytest

from coop.cooperative import dp
from coop.cooperative import model
from coop.cooperative import search as design_search
from coop.errors import InputError
from coop.examples import cart_pendulum, chapter4_academic_example, random_plant


def _random_net(rng, N):
    return model.network([random_plant(rng, name=f"p{i + 1}") for i in range(N)], 0.1)


@pytest.mark.parametrize("seed, N, kappa", [(0, 2, 3), (1, 2, 4), (2, 3, 3), (3, 3, 4)])
def test_fast_equals_exhaustive(seed, N, kappa):
    """The decomposed optimum equals the sequence-by-sequence optimum, and the same sequence
    wins."""
    net = _random_net(np.random.default_rng(seed), N)
    fast = dp.search(net, kappa)
    full = design_search.exhaustive(net, kappa)
    assert fast.cost == pytest.approx(full.cost, rel=1e-6)
    assert fast.sequence == full.sequence
    assert fast.sequences_feasible == full.sequences_feasible
    assert fast.certified and not fast.partial
    assert fast.stats.sdps_solved <= N * (2**kappa - 1)
    st = fast.stats
    assert st.sequences_pruned == st.sequences - full.sequences_feasible
    assert (
        st.sequences_pruned
        + st.sequences_bounded_out
        + st.sequences_evaluated
        + st.sequences_failed
        == st.sequences
    )
    assert st.sequences_evaluated >= 1


@pytest.mark.parametrize("N, kappa", [(2, 3), (3, 4), (3, 5), (4, 6)])
def test_subset_dp_and_count_against_enumeration(N, kappa):
    """The vectorised DP's minimum and count equal a plain enumeration of all N^kappa sequences."""
    import itertools

    rng = np.random.default_rng(N * 10 + kappa)
    v = rng.uniform(1, 10, (N, 1 << kappa))
    v[rng.random(v.shape) < 0.2] = np.inf
    best, count = np.inf, 0
    for seq in itertools.product(range(N), repeat=kappa):
        masks = [sum(1 << k for k in range(kappa) if seq[k] == i) for i in range(N)]
        if 0 in masks:
            continue
        val = sum(v[i, m] for i, m in enumerate(masks))
        count += bool(np.isfinite(val))
        best = min(best, val)
    value, masks = dp._dp(v, N, kappa)
    assert value == pytest.approx(best)
    assert sum(v[i, m] for i, m in enumerate(masks)) == pytest.approx(best)
    assert dp._count(np.isfinite(v), N, kappa) == count


def test_the_dp_kept_between_rounds_equals_a_fresh_one():
    """Round trip: the search keeps the DP's tables of the plants whose values did not change
    (issue 24's speed-up); after any change of any rows it must return what a fresh DP returns,
    and what a plain enumeration finds. Integer values give many ties."""
    import itertools

    rng = np.random.default_rng(7)
    for _ in range(40):
        N = int(rng.integers(1, 4))
        kappa = int(rng.integers(N, 6))
        v = rng.integers(0, 4, (N, 1 << kappa)).astype(float)
        kept = dp._Partitions(N, kappa)
        for _ in range(4):
            rows = rng.random(N) < 0.5
            v[rows] += rng.integers(0, 2, (int(rows.sum()), 1 << kappa))
            got = kept(v)
            assert got == dp._dp(v, N, kappa)
            best = min(
                sum(v[i, sum(1 << k for k in range(kappa) if s[k] == i)] for i in range(N))
                for s in itertools.product(range(N), repeat=kappa)
                if len(set(s)) == N
            )
            assert got[0] == best


def test_academic_example_and_counts():
    net = chapter4_academic_example()
    r = dp.search(net, 4)
    assert [i + 1 for i in r.sequence] == [1, 2, 1, 2]
    # 15198.59: our own earlier output, not a printed number: the infimum of the reduced
    # Theorem 4.2 SDP for
    # [1 2 1 2] (section 4.1.3), which the solver-free exact cost of its gains (Corollary 4.1)
    # confirms in chapter 4's certificate; the thesis prints 1.5212e4, LMI Lab's stopping
    # point above it
    assert r.cost == pytest.approx(15198.59, rel=1e-5)
    assert r.stats.sequences == 16 and r.stats.never_serving == 2
    assert r.stats.sdps_solved < 2 * 15  # the bound spares most SDPs
    cert = design_search.certify(net, r.sequence, r.plants)
    assert cert.verified


def test_same_result_whatever_the_worker_count():
    plants = [
        cart_pendulum(m, 1.0, 10.0, 9.8, 0.5, [[0], [0], [a], [0]], f"p{i}")
        for i, (m, a) in enumerate([(2, 1.0), (4, -0.8), (3, 0.5)])
    ]
    net = model.network(plants, 0.2)
    serial = dp.search(net, 5)
    with cf.ProcessPoolExecutor(2) as ex:
        parallel = dp.search(net, 5, executor=ex)
    assert parallel.sequence == serial.sequence
    assert parallel.cost == serial.cost


class _InterruptAfter(cf.Executor):
    """An executor that runs the LQR bounds and the first SDP round, then 'Ctrl-C'."""

    def __init__(self, rounds):
        self.calls, self.rounds = 0, rounds

    def map(self, fn, items):
        self.calls += 1
        if self.calls > self.rounds:
            raise KeyboardInterrupt
        return [fn(x) for x in items]


def test_interrupt_returns_best_so_far_marked_partial():
    net = chapter4_academic_example()
    r = dp.search(net, 5, executor=_InterruptAfter(rounds=3))
    assert r.partial and not r.certified
    full = dp.search(net, 5)
    assert r.cost >= full.cost * (1 - 1e-9)  # a real design, never below the optimum


def test_kappa_below_N():
    net = chapter4_academic_example()
    with pytest.raises(InputError, match="kappa >= N = 2"):
        dp.search(net, 1)


def test_dask_distributed_executor():
    """dask.distributed works unchanged: pass Client(LocalCluster(...)).get_executor()."""
    distributed = pytest.importorskip("distributed")
    net = chapter4_academic_example()
    serial = dp.search(net, 4)
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        r = dp.search(net, 4, executor=client.get_executor())
    assert r.sequence == serial.sequence and r.cost == pytest.approx(serial.cost, rel=1e-9)


@pytest.mark.parametrize("base", [(True, False), (True, False, False), (False, True, True)])
def test_repeated_pattern_has_its_base_value(base):
    """The premise of solving a repeated pattern on its shortest period."""
    from coop.cooperative import codesign, periodic_lqr

    sp = chapter4_academic_example().plants[0]
    assert model.base_pattern(base * 2) == base
    assert codesign.theorem_4_2(sp, base * 2).sdp_cost == pytest.approx(
        codesign.theorem_4_2(sp, base).sdp_cost, rel=1e-5
    )
    assert periodic_lqr.solve(sp, base * 2).cost == pytest.approx(
        periodic_lqr.solve(sp, base).cost, rel=1e-9
    )


class _Counting(cf.Executor):
    def __init__(self):
        self.calls = 0

    def map(self, fn, items):
        self.calls += 1
        return [fn(x) for x in items]


def test_interrupt_between_periods_keeps_the_earlier_periods():
    """Ctrl-C as the second period starts (issue 20): coop.design returns the first period's
    design, marked partial and not certified, instead of an 'infeasible' for the second."""
    import coop

    net = chapter4_academic_example()
    counter = _Counting()
    first = coop.design(net, 2, executor=counter)
    d = coop.design(net, [2, 3], executor=_InterruptAfter(rounds=counter.calls))
    assert d.partial and not d.certified_optimum
    assert d.kappa == 2 and d.sequence == first.sequence
    assert d.guaranteed_cost == pytest.approx(first.guaranteed_cost, rel=1e-9)


@pytest.mark.parametrize("raised", ["SolverFailure", "Infeasible"])
def test_a_search_whose_sdps_all_fail_says_whether_it_was_proved_infeasible(monkeypatch, raised):
    """Every SDP of the search fails, in one run by the solver (undecided), in the other by a
    certificate of infeasibility. Expected: the first is reported as a SolverFailure (nothing
    was proved), the second as Infeasible, each naming the first SDP's own message. Before, both
    read 'infeasible (no sequence is feasible (2 SDPs failed))'."""
    from coop import errors
    from coop.cooperative import codesign
    from coop.examples import two_integrators

    def failing(sp, pattern, **_):
        if raised == "SolverFailure":
            raise errors.SolverFailure(f"SDP of {sp.name}", "AlmostSolved")
        raise errors.Infeasible(f"SDP of {sp.name}", "certified by CLARABEL")

    monkeypatch.setattr(codesign, "theorem_4_2", failing)
    for engine in ("fast", "exhaustive"):
        with pytest.raises(getattr(errors, raised)) as caught:
            design_search.design(two_integrators(), 2, engine=engine)
        assert "the first: SDP of" in str(caught.value), engine
        assert isinstance(caught.value, errors.SolverFailure) == (raised == "SolverFailure")


@pytest.mark.parametrize("failure", ["undecided", "infeasible"])
def test_a_sweep_through_a_period_that_fails_reports_it_and_goes_on(monkeypatch, failure):
    """``design(net, range(2, 5))`` where the search at kappa = 3 ends in SolverFailure (the
    experiment at h = 1 s does at kappa = 5) or Infeasible. Expected: the best of kappa 2 and 4,
    the same design as a sweep over ``[2, 4]`` alone; the period named with its reason; the
    optimum still certified when kappa = 3 was proved infeasible, not when the solver left it
    undecided (it could hide a better design). Every period failing raises the first error."""
    from coop.errors import Infeasible, SolverFailure

    net = chapter4_academic_example()
    others = design_search.design(net, [2, 4])
    real = dp.search

    def search(network, kappa, *args, **kwargs):
        if kappa == 3:
            if failure == "undecided":
                raise SolverFailure(f"Theorem 4.2, kappa={kappa}", "undecided", "stub")
            raise Infeasible(f"Theorem 4.2, kappa={kappa}", "no sequence is feasible")
        return real(network, kappa, *args, **kwargs)

    monkeypatch.setattr(dp, "search", search)
    d = design_search.design(net, range(2, 5))
    assert (d.kappa, d.sequence) == (others.kappa, others.sequence)
    assert d.sdp_cost == others.sdp_cost
    assert [k for k, _ in d.unsolved_periods] == [3]
    assert ("undecided" if failure == "undecided" else "no sequence is feasible") in (
        d.unsolved_periods[0][1]
    )
    assert d.certified_optimum is (failure == "infeasible")
    assert not d.partial
    assert d.to_dict()["unsolved_periods"] == [{"kappa": 3, "reason": d.unsolved_periods[0][1]}]
    with pytest.raises(SolverFailure if failure == "undecided" else Infeasible, match="kappa=3"):
        design_search.design(net, [3])
