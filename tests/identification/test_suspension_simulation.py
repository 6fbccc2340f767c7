"""The suspension fit's simulation (fast: no fit is run).

Kind of evidence: identities the state-space equations demand. The transfer-function filter
of ``suspension_fit._dlsim`` must reproduce the recursion ``x[k+1] = Ad x[k] + Bd u[k]``,
``y[k] = Cd x[k] + Dd u[k]`` written out here, and ``_free_response`` must be ``Cd Ad^k``
from explicit matrix powers. Expected values written before the run: within 1e-8 of the
outputs' peak (the issue's own fits resolve parameters to about 1e-4; the filter it replaced,
``scipy.signal.ss2tf`` per pair, was about 6e-7 off on these plants), and 1e-12 for the powers.
"""

import numpy as np
import pytest

from coop.identification import suspension_fit
from coop.plants.suspension import SuspensionParameters


def _plant(seed: int) -> tuple:
    rng = np.random.default_rng(seed)
    p = SuspensionParameters(
        Ms=2.45,
        Mus=rng.uniform(0.6, 1.6),
        Ks=900 * rng.uniform(0.4, 2.5),
        Kus=2300 * rng.uniform(0.4, 2.5),
        Bs=7.5 * rng.uniform(0.4, 2.5),
        Bus=5.0 * rng.uniform(0.4, 2.5),
    )
    tau = (0.0, 2e-3, 2e-2)[seed % 3]  # 4 states, or 5 with the actuator's lag
    return suspension_fit._discrete(p, rng.uniform(-2, 2), 2e-3, tau), rng


def _recursion(Ad, Bd, Cd, Dd, u):
    x, y = np.zeros(Ad.shape[0]), np.empty((u.shape[0], Cd.shape[0]))
    for k, uk in enumerate(u):
        y[k] = Cd @ x + Dd @ uk
        x = Ad @ x + Bd @ uk
    return y


@pytest.mark.parametrize("seed", range(6))
def test_filter_is_the_state_space_recursion(seed):
    (Ad, Bd, Cd, Dd), rng = _plant(seed)
    t = np.arange(3000) * 2e-3
    u = np.column_stack(
        [
            3e-3 * np.sin(2 * np.pi * (1 + t) * t),  # a road chirp
            rng.standard_normal(t.size),  # a noisy force
            0.03 * np.sign(np.sin(2 * np.pi * 2.5 * t)),  # a friction-like direct force
        ]
    )
    want = _recursion(Ad, Bd, Cd, Dd, u)
    got = suspension_fit._dlsim(Ad, Bd, Cd, Dd, u)
    assert np.max(np.abs(got - want)) <= 1e-8 * np.max(np.abs(want))
    u[:, 1] = 0.0  # an input that is zero throughout is skipped, not mis-simulated
    assert np.allclose(
        suspension_fit._dlsim(Ad, Bd, Cd, Dd, u), _recursion(Ad, Bd, Cd, Dd, u), rtol=0, atol=1e-9
    )


@pytest.mark.parametrize("seed", range(3))
def test_free_response_is_the_matrix_powers(seed):
    (Ad, _, Cd, _), _ = _plant(seed)
    n = 37  # not a power of two: the last doubling is partial
    want = np.array([Cd @ np.linalg.matrix_power(Ad, k) for k in range(n)])
    assert np.allclose(suspension_fit._free_response(Ad, Cd, n), want, rtol=0, atol=1e-12)


def test_the_measured_peak_of_logs_of_other_lengths_and_rates_is_the_long_logs():
    """Round trip through the shipped virtual log (30 s at 500 Hz): its first 5 s, and the whole
    log at half the rate, have other Welch bins. Expected: the peak of the three together is the
    long log's own within one of its bins (1/8 Hz), where the averaging of unequal grids used to
    raise a ValueError that ended `identify suspension` as a 'numerical failure'."""
    from pathlib import Path

    log = Path(__file__).resolve().parents[2] / "data" / "suspension" / "force_chirp.csv"
    full = suspension_fit.read_log(log)
    short = tuple(a[:2500] for a in full)
    half = tuple(a[::2] for a in full)
    alone = suspension_fit.response_peak_hz([full])
    together = suspension_fit.response_peak_hz([full, short, half])
    assert abs(together - alone) <= 0.125, (alone, together)
