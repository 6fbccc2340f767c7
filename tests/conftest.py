import contextlib
import io
import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]

#: Small parameters for a quick run of each notebook (smoke tests and documented commands).
SMALL = {
    "01_lyapunov_h2.ipynb": {
        "n_random": 3,
        "margins": [1e-2, 1e-4, 0.0],
        "sampling_periods": [0.01],
    },
    "02_switched_systems.ipynb": {
        "kappa_max": 3,
        "metzler_step": 0.5,
        "spread_solvers": ["CLARABEL"],
    },
    # the thesis's own methods (the book runs the defaults), as the teaching page shows them
    "03_identification.ipynb": {
        "suspension_ablations": False,
        # one start per suspension fit: the same model, Ks and friction on the worn rig as four
        # starts, in 9 s against 21 s (the book runs the default; tests/identification fit both)
        "suspension_starts": 1,
        "fit_method": "63%",
        "car_method": "thesis",
    },
    "04_cooperative_control.ipynb": {"kappa": 2, "kappa_sweep": [2, 3], "sim_steps": 40},
    "05_experiment.ipynb": {
        "kappas": [2, 3, 4],
        "trials": 3,
        "horizon_s": 2.0,
        "weight_starts": 3,
    },
    "06_scaling.ipynb": {"Ns": [2], "kappas": [2, 3], "best_kappas": [3, 4]},
    "07_beyond.ipynb": {
        "p_points": 2,
        "trials": 60,
        "polytope_samples": 10,
        "demirel_max_period": 4,
    },
}

# The browser tests need the built book; `make browser-test` runs them after `make book`.
collect_ignore = [] if os.environ.get("COOP_BROWSER_TESTS") else ["browser"]


def coop_in_process(*args) -> subprocess.CompletedProcess:
    """``python -m coop ARGS`` run by :func:`coop.cli.main` in this process, from the repository
    (relative paths as in a shell there): the exit status and what it printed, as
    ``subprocess.run`` would give them, without a new interpreter importing the solver stack
    (about 1.5 s a command). The Ctrl-C handler is put back after. The tests of what only a
    process shows (exit by signal, a Ctrl-C, the libraries' load) run ``python -m coop`` itself
    (``tests/cli/test_interrupts.py``, ``test_hostile_inputs.py``, the JSON contract and the
    documented commands)."""
    from coop.cli import main

    argv = [str(a) for a in args]
    handler = signal.getsignal(signal.SIGINT)
    out, err = io.StringIO(), io.StringIO()
    try:
        with (
            contextlib.chdir(ROOT),
            contextlib.redirect_stdout(out),
            contextlib.redirect_stderr(err),
        ):
            try:
                code = main(argv)
            except SystemExit as exc:  # argparse's usage errors and --help
                code = exc.code if isinstance(exc.code, int) else 2
    finally:
        signal.signal(signal.SIGINT, handler)
    return subprocess.CompletedProcess(argv, code, out.getvalue(), err.getvalue())


@pytest.fixture(scope="session")
def thesis():
    """The published values, from the repository's data/ copy of the transcription."""
    return json.loads((ROOT / "data" / "thesis-values.json").read_text())


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


def random_stable(rng, n, nw=1, nz=1, discrete=False):
    """A random stable system (A, H, C): Hurwitz, or Schur if ``discrete``."""
    M = rng.normal(size=(n, n))
    if discrete:
        A = M / (np.abs(np.linalg.eigvals(M)).max() * rng.uniform(1.1, 2.0))
    else:
        A = M - (np.linalg.eigvals(M).real.max() + rng.uniform(0.2, 2.0)) * np.eye(n)
    return A, rng.normal(size=(n, nw)), rng.normal(size=(nz, n))


def pendulum_in_units(scale):
    """Chapter 4's pendulum 1 with its cart position in units of 1/scale m (x' = T x with
    T = diag(scale, 1, 1, 1)): the same plant, stabilisable at every scale."""
    A = np.array([[0, 1, 0, 0], [0, 0, 1.96, 0], [0, 0, 0, 1], [0, 0, 11.76, 0.0]])
    B = np.array([[0], [0.1], [0], [0.1]])
    C = np.array([[1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 0.0]])
    T = np.diag([scale, 1.0, 1.0, 1.0])
    Ti = np.linalg.inv(T)
    return (
        T @ A @ Ti,
        T @ B,
        C @ Ti,
        np.array([[0], [0], [0.5]]),
        T @ np.array([[0], [0], [1.0], [0]]),
    )


def regenerated_logs_match(generator: str, committed: Path, out: Path) -> list:
    """Run ``data/<generator>.py``'s ``main(out)`` and check that every log it writes is
    byte-identical to the committed one in ``committed`` (same SHA-256, as its sidecar says).
    Returns the sidecars, for further checks."""
    import importlib.util

    from coop.identification import logs

    spec = importlib.util.spec_from_file_location(generator, ROOT / "data" / f"{generator}.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    written = gen.main(out)
    assert sorted(p.name for p in written) == sorted(p.name for p in committed.glob("*.csv"))
    sides = []
    for path in written:
        side = json.loads(logs.sidecar_path(committed / path.name).read_text())
        assert logs.sha256(path) == side["sha256"] == logs.sha256(committed / path.name), path.name
        sides.append(side)
    return sides


@pytest.fixture(scope="session")
def coop_command():
    """``run(argv)``: ``python -m coop *argv`` from the repository, run once per session and
    argv (issue 24: the JSON contract and the suspension test read the same fit's output)."""
    done = {}

    def run(argv):
        key = tuple(argv)
        if key not in done:
            done[key] = subprocess.run(
                [sys.executable, "-m", "coop", *argv],
                capture_output=True,
                text=True,
                cwd=ROOT,
                timeout=600,
            )
        return done[key]

    return run
