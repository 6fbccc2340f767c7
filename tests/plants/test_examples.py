"""The models typed in coop.plants against the independent transcription in data/."""

import numpy as np
from scipy import linalg

from coop import examples
from coop.plants import suspension


def test_chapter2_example_matches_transcription(thesis):
    ex = thesis["chapter2_example"]
    system = examples.chapter2_example()
    assert system.h == ex["h"]
    for i, key in enumerate(["Ac1", "Ac2"]):
        assert np.allclose(system.A[i], linalg.expm(np.array(ex[key], float) * ex["h"]))
        assert np.allclose(system.C[i], ex[f"C{i + 1}"])
        assert np.allclose(system.H[i], ex["H"])


def test_suspension_reproduces_eq_3_33_to_printed_digits(thesis):
    """Eq. (3.33): A, B, H from the parameters printed before it (QUANSER, 2012a)."""
    sus = thesis["chapter3_suspension"]
    p = suspension.SuspensionParameters(**sus["parameters"])
    A, B, H = suspension.matrices(p)
    for computed, printed in [(A, sus["eq_3_33_A"]), (B, sus["eq_3_33_B"]), (H, sus["eq_3_33_H"])]:
        printed = np.array(printed, float)
        # each printed entry has 2 decimals (A) or 4 (B): compare to half a unit in the last digit
        assert np.all(np.abs(computed - printed) <= 0.005 + 1e-12), (computed, printed)


def test_shipped_chapter2_spec_is_the_library_example():
    from pathlib import Path

    from coop import spec

    path = Path(__file__).resolve().parents[2] / "data" / "specs" / "chapter2_example.yaml"
    shipped = spec.switched(spec.load(path))
    lib = examples.chapter2_example()
    assert shipped.h == lib.h
    for a, b in zip(shipped.A + shipped.C + shipped.H, lib.A + lib.C + lib.H):
        assert np.allclose(a, b)
