import json
import os
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]

# The browser tests need the built book; `make browser-test` runs them after `make book`.
collect_ignore = [] if os.environ.get("COOP_BROWSER_TESTS") else ["browser"]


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
