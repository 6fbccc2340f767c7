"""The academic examples of the thesis, as library objects.

The matrices are typed from the thesis; ``tests/test_examples.py`` checks
them against the independent transcription in ``data/thesis-values.json``.
"""
from __future__ import annotations

from ..switched import SwitchedSystem, switched_system

#: Section 2.4.3, eqs. (2.43)-(2.44): two unstable subsystems, h = 0.1 s.
CHAPTER2_AC = (
    [[0, 1, 0], [0, 0, 1], [-45, -29, 1]],    # A_c1, eq. (2.43)
    [[0, 1, 0], [0, 0, 1], [10, -5, -50]],    # A_c2, eq. (2.44)
)
CHAPTER2_C = ([[3, 0, 2]], [[1, 0, 2]])        # C_1, C_2
CHAPTER2_H = [[-1], [1], [1]]                  # H_1 = H_2
CHAPTER2_H_PERIOD = 0.1                        # h [s]


def chapter2_example(h: float = CHAPTER2_H_PERIOD) -> SwitchedSystem:
    """The switched system of section 2.4.3 with ``A_i = expm(A_ci h)`` (eqs. 2.43-2.44)."""
    return switched_system(list(CHAPTER2_AC), list(CHAPTER2_C), CHAPTER2_H, h=h)
