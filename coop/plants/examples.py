"""The academic examples of the thesis, as library objects.

The matrices are typed from the thesis; ``tests/test_examples.py`` checks
them against the independent transcription in ``data/thesis-values.json``.
"""
from __future__ import annotations

import numpy as np

from ..network import Network, Plant, network, plant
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


def cart_pendulum(m: float, l: float, M: float, g: float, d: float, H, name: str) -> Plant:
    """One plant of the academic example of section 4.1.3, eq. (4.35).

    ``(M + m) r'' - m l theta'' = f`` and ``r'' - l theta'' + g theta = 0``, so
    ``r'' = f/M + (m g/M) theta`` and ``theta'' = (r'' + g theta)/l``. State
    ``x = [r, r_dot, theta, theta_dot]``, input ``u = f``, output ``z = [r, theta, d u]``.
    """
    A = np.zeros((4, 4))
    A[0, 1] = A[2, 3] = 1.0
    A[1, 2] = m * g / M
    A[3, 2] = (m * g / M + g) / l
    B = np.array([[0.0], [1.0 / M], [0.0], [1.0 / (M * l)]])
    C = np.array([[1.0, 0, 0, 0], [0, 0, 1.0, 0], [0, 0, 0, 0]])
    D = np.array([[0.0], [0.0], [d]])
    return plant(A, B, C, D, H, name)


#: Section 4.1.3: masses m_i, lengths l_i, cart masses M_i, weights d_i; h = 0.2 s.
ACADEMIC = {"m": (2.0, 4.0), "l": (1.0, 1.0), "M": (10.0, 10.0), "d": (0.5, 0.5), "g": 9.8, "h": 0.2,
            "H": ([[0], [0], [np.pi / 3], [0]], [[0], [0], [-np.pi / 4], [0]])}


def chapter4_academic_example(h: float | None = None) -> Network:
    """The two decoupled cart-pendulums of section 4.1.3 (eq. 4.35), sampled with h (0.2 s)."""
    a = ACADEMIC
    plants = [cart_pendulum(a["m"][i], a["l"][i], a["M"][i], a["g"], a["d"][i], a["H"][i],
                            f"pendulum {i + 1}") for i in range(2)]
    return network(plants, a["h"] if h is None else h)
