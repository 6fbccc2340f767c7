"""An SDP too large for the free memory is refused in one line before it is built or solved
(``coop.sdp.memory``), where before Clarabel aborted the process (``memory allocation of
153266560 bytes failed``, signal 6) or the kernel killed it.

Expected outcomes were written before the runs: the estimate is the formula of the module's
docstring (an identity; its constant is a fit to measurements, benchmarks/sdp_memory.py); an
estimate above the free memory raises ``OutOfMemory`` naming the problem, through every search
that solves SDPs (it is the whole problem's size, not one pattern's or sequence's outcome); the
command line exits 1 with one line.
"""

import resource
import subprocess
import sys

import numpy as np
import pytest

import coop
from coop.errors import CoopError, OutOfMemory
from coop.examples import two_integrators
from coop.sdp import memory

from tests.conftest import ROOT, coop_in_process


def test_the_estimate_grows_with_each_lmis_dense_newton_block():
    """Identity of the formula: an LMI of size s has t = s(s+1)/2 free entries and a Newton
    block of t^2, at the module's fitted 12 bytes an entry."""
    assert memory.solver_bytes([2]) == 12 * 3**2
    assert memory.solver_bytes([2, 3]) == 12 * (3**2 + 6**2)
    assert memory.solver_bytes([]) == 0


def test_an_estimate_above_the_free_memory_is_refused_and_one_below_is_not(monkeypatch):
    monkeypatch.setattr(memory, "free_bytes", lambda: 10**9)
    memory.require("p", 10**9, "x")  # equal: fits
    with pytest.raises(OutOfMemory, match=r"^p: needs about 1 GB of memory for x, more than "):
        memory.require("p", 10**9 + 1, "x")
    monkeypatch.setattr(memory, "free_bytes", lambda: None)  # not known: nothing is refused
    memory.require("p", 10**18, "x")
    monkeypatch.setattr(memory, "free_bytes", lambda: 0)
    memory.require("p", memory.FLOOR - 1, "x")  # below the floor: not checked


def test_the_free_memory_is_at_most_what_ulimit_leaves():
    """In a process limited to 3 GB of address space, the free memory is below 3 GB."""
    limit = 3 * 10**9

    def cap():
        resource.setrlimit(resource.RLIMIT_AS, (limit, resource.RLIM_INFINITY))

    code = "from coop.sdp.memory import free_bytes; print(free_bytes())"
    res = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, preexec_fn=cap, cwd=ROOT
    )
    assert res.returncode == 0, res.stderr
    assert 0 < int(res.stdout) < limit


def test_each_of_n_workers_takes_a_nth_of_the_available_memory(monkeypatch):
    """Identity of the rule: with 8 GB available and no address-space limit, one process may
    take 8 GB and each of 4 workers 2 GB (they check before any allocates, so each alone would
    see 8 GB and all 4 together take 32). ``ulimit -v`` is per process and not divided."""
    monkeypatch.setattr(memory, "_meminfo_available", lambda: 8 * 10**9)
    monkeypatch.setattr(memory, "_address_space_left", lambda: None)
    assert memory.free_bytes() == 8 * 10**9
    try:
        memory.share(4)
        assert memory.free_bytes() == 2 * 10**9
        monkeypatch.setattr(memory, "_address_space_left", lambda: 10**9)
        assert memory.free_bytes() == 10**9
    finally:
        memory.share(1)


def _processes_sharing():
    return memory._processes


def test_the_command_lines_workers_each_take_their_share():
    """``--workers 3``: each worker process holds itself to a third (coop.cli._pool's
    initializer); the command's own process is not divided."""
    from coop import cli

    with cli._pool(3) as executor:
        shares = {executor.submit(_processes_sharing).result() for _ in range(6)}
    assert shares == {3} and memory._processes == 1


@pytest.fixture
def nothing_free(monkeypatch):
    """Every SDP's estimate, however small, is above the free memory."""
    monkeypatch.setattr(memory, "FLOOR", 0)
    monkeypatch.setattr(memory, "free_bytes", lambda: 0)


@pytest.mark.parametrize("engine", ["fast", "exhaustive"])
def test_a_design_that_does_not_fit_is_refused_naming_its_sdp(nothing_free, engine):
    """Not 'no sequence is feasible': the searches pass the refusal on."""
    with pytest.raises(OutOfMemory, match=r"^Theorem 4\.2, .*: needs about .* more than the"):
        coop.design(two_integrators(), 2, engine=engine)


def test_a_switched_search_that_does_not_fit_is_refused(nothing_free):
    """Chapter 2's LMIs go through cvxpy (coop.sdp.lmi.solve), refused there."""
    system = coop.switched_system([[[0.5]], [[0.6]]], [[[1.0]], [[1.0]]], [[1.0]])
    with pytest.raises(OutOfMemory, match="Newton system"):
        coop.corollary_2_1_search(system, 2)


def test_the_refusal_is_a_coop_error(nothing_free):
    with pytest.raises(CoopError):
        coop.design(two_integrators(), 2)


def test_the_command_line_says_it_in_one_line_with_exit_1(nothing_free):
    res = coop_in_process(
        "design", ROOT / "data" / "specs" / "chapter4_academic.yaml", "--kappa", "2", "--quiet"
    )
    assert res.returncode == 1
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "needs about" in lines[0] and "free" in lines[0], res.stderr


def _big_spec(path, n):
    """Two random plants of ``n`` states (``benchmarks/sdp_memory.py``'s), as a spec file."""
    import json

    from coop.examples import random_plant

    rng = np.random.default_rng(0)
    plants = [random_plant(rng, n, f"p{i}", scale=1 / np.sqrt(n), shift=-0.5) for i in range(2)]
    keys = ("A", "B", "C", "D", "H")
    spec = {
        "h": 0.1,
        "plants": [{"name": p.name, **{k: getattr(p, k).tolist() for k in keys}} for p in plants],
    }
    path.write_text(json.dumps(spec))
    return path


@pytest.mark.slow
def test_a_design_too_large_for_ulimit_ends_in_one_line_not_an_abort(tmp_path):
    """End to end, as observed before the change: two plants of 30 states at kappa = 3 under
    ``ulimit -v 1.7 GB`` build their SDP, and Clarabel's allocation failed with signal 6 and
    Rust's line. Now: exit 1 with one line about memory."""
    spec = _big_spec(tmp_path / "big.json", 30)
    limit = 1_700_000 * 1024

    def cap():
        resource.setrlimit(resource.RLIMIT_AS, (limit, resource.RLIM_INFINITY))

    res = subprocess.run(
        [sys.executable, "-m", "coop", "design", str(spec), "--kappa", "3", "--quiet"],
        capture_output=True,
        text=True,
        preexec_fn=cap,
        cwd=ROOT,
        timeout=600,
    )
    assert res.returncode == 1, (res.returncode, res.stderr)
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "memory" in lines[0], res.stderr


def test_a_sweep_keeps_the_periods_that_fit(monkeypatch):
    """A longer period poses more LMIs: the periods whose SDPs fit are designed, the one that
    does not is listed without a design (with the refusal as its reason), and the optimum is not
    called certified (the period left out might hold a better design)."""
    from coop.sdp import conic

    def refuse_long(problem, sizes, solver="the solver"):  # "Theorem 4.2, p1, pattern ShS"
        if "pattern" in problem and len(problem.rsplit(" ", 1)[1]) >= 3:
            raise OutOfMemory(problem, "9 GB", "1 GB", "a test's LMIs")

    monkeypatch.setattr(conic.memory, "require_solve", refuse_long)
    d = coop.design(two_integrators(), [2, 3])
    assert d.kappa == 2 and not d.certified_optimum
    assert [k for k, _ in d.unsolved_periods] == [3]
    assert "needs about 9 GB" in d.unsolved_periods[0][1]
    with pytest.raises(OutOfMemory):  # no period fits: the first refusal is raised
        coop.design(two_integrators(), [3])
