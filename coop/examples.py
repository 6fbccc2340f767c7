"""The academic examples of the thesis, as library objects.

The matrices are typed from the thesis; ``tests/plants/test_examples.py`` checks
them against the independent transcription in ``data/thesis-values.json``.
"""

from __future__ import annotations

import numpy as np

from coop.cooperative.model import Network, Plant, network, plant
from coop.errors import InputError
from coop.switched.system import SwitchedSystem, switched_system

__all__ = [
    "two_integrators",
    "two_integrators_spec",
    "CHAPTER2_AC",
    "CHAPTER2_C",
    "CHAPTER2_H",
    "CHAPTER2_H_PERIOD",
    "chapter2_example",
    "cart_pendulum",
    "ACADEMIC",
    "chapter4_academic_example",
    "random_plant",
    "PENDULUM_MASSES",
    "PENDULUM_ANGLES",
    "pendulum_network",
]

#: Section 2.4.3, eqs. (2.43)-(2.44): two unstable subsystems, h = 0.1 s.
CHAPTER2_AC = (
    [[0, 1, 0], [0, 0, 1], [-45, -29, 1]],  # A_c1, eq. (2.43)
    [[0, 1, 0], [0, 0, 1], [10, -5, -50]],  # A_c2, eq. (2.44)
)
CHAPTER2_C = ([[3, 0, 2]], [[1, 0, 2]])  # C_1, C_2
CHAPTER2_H = [[-1], [1], [1]]  # H_1 = H_2
CHAPTER2_H_PERIOD = 0.1  # h [s]


def chapter2_example(h: float = CHAPTER2_H_PERIOD) -> SwitchedSystem:
    """The switched system of section 2.4.3 with ``A_i = expm(A_ci h)`` (eqs. 2.43-2.44).

    Examples
    --------
    >>> from coop.examples import chapter2_example
    >>> s = chapter2_example()
    >>> s.N, s.n  # two subsystems of three states
    (2, 3)
    """
    return switched_system(list(CHAPTER2_AC), list(CHAPTER2_C), CHAPTER2_H, h=h)


def cart_pendulum(m: float, l: float, M: float, g: float, d: float, H, name: str) -> Plant:  # noqa: E741
    """One plant of the academic example of section 4.1.3, eq. (4.35).

    ``(M + m) r'' - m l theta'' = f`` and ``r'' - l theta'' + g theta = 0``, so
    ``r'' = f/M + (m g/M) theta`` and ``theta'' = (r'' + g theta)/l``. State
    ``x = [r, r_dot, theta, theta_dot]``, input ``u = f``, output ``z = [r, theta, d u]``.

    Examples
    --------
    The upright pendulum is unstable: ``theta'' = (g/l)(1 + m/M) theta`` without force.

    >>> import numpy as np
    >>> from coop.examples import cart_pendulum
    >>> p = cart_pendulum(0.1, 0.5, 1.0, 9.8, 0.5, [[0], [0], [0.1], [0]], "p")
    >>> round(float(max(np.linalg.eigvals(p.A).real)) ** 2, 6)  # (9.8 / 0.5) * 1.1
    21.56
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
ACADEMIC = {
    "m": (2.0, 4.0),
    "l": (1.0, 1.0),
    "M": (10.0, 10.0),
    "d": (0.5, 0.5),
    "g": 9.8,
    "h": 0.2,
    "H": ([[0], [0], [np.pi / 3], [0]], [[0], [0], [-np.pi / 4], [0]]),
}


def chapter4_academic_example(h: float | None = None) -> Network:
    """The two decoupled cart-pendulums of section 4.1.3 (eq. 4.35), sampled with h (0.2 s).

    Examples
    --------
    >>> from coop.examples import chapter4_academic_example
    >>> net = chapter4_academic_example()
    >>> net.N, net.h, [p.name for p in net.plants]
    (2, 0.2, ['pendulum 1', 'pendulum 2'])
    """
    a = ACADEMIC
    plants = [
        cart_pendulum(
            a["m"][i], a["l"][i], a["M"][i], a["g"], a["d"][i], a["H"][i], f"pendulum {i + 1}"
        )
        for i in range(2)
    ]
    return network(plants, a["h"] if h is None else h)


def two_integrators(h: float = 0.1) -> Network:
    """The library's smallest example network, used by the docstrings' examples: an integrator
    ``x' = u`` and an unstable first-order plant ``x' = 0.5 x + u``, each weighing its state and
    its input (``z = [x; u]``) and disturbed through ``H = 1``, sampled with ``h``.

    Examples
    --------
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> [sp.name for sp in net.plants], net.h
    (['p1', 'p2'], 0.1)
    """
    C, D, H = [[1.0], [0.0]], [[0.0], [1.0]], [[1.0]]
    return network(
        [plant([[0.0]], [[1.0]], C, D, H, "p1"), plant([[0.5]], [[1.0]], C, D, H, "p2")], h
    )


def two_integrators_spec(h: float = 0.1) -> dict:
    """:func:`two_integrators` as a spec mapping (what a YAML spec file holds), for the examples
    that go through :mod:`coop.spec` (the rig limits of the controller export, say).

    Examples
    --------
    >>> import numpy as np
    >>> from coop.examples import two_integrators, two_integrators_spec
    >>> from coop.spec import network_spec
    >>> a, b = network_spec(two_integrators_spec()), two_integrators()
    >>> all(np.array_equal(x.plant.A, y.plant.A) for x, y in zip(a.plants, b.plants))
    True
    """
    C, D, H = [[1.0], [0.0]], [[0.0], [1.0]], [[1.0]]
    return {
        "h": h,
        "plants": [
            {"name": name, "A": [[a]], "B": [[1.0]], "C": C, "D": D, "H": H}
            for name, a in (("p1", 0.0), ("p2", 0.5))
        ],
    }


def random_plant(
    rng: np.random.Generator, n: int = 2, name: str = "p", scale: float = 1.0, shift: float = 0.0
) -> Plant:
    """A random ``n``-state, one-input plant with ``z = [x; u]`` (``C = [I; 0]``, ``D = [0; 1]``).

    Beyond the thesis: small, well-scaled cases on which even the literal LMIs (4.29)-(4.31)
    solve, used by the tests and the benchmarks. ``A``, ``B`` and ``H`` are drawn from ``rng``
    in that order, each standard normal, and ``A`` is then ``scale A + shift I`` (with
    ``scale = 1/sqrt(n)`` and ``shift = -0.5`` its eigenvalues lie in a disc of radius about 1
    around -0.5 whatever ``n``: a large plant of moderate speed, ``benchmarks/sdp_memory.py``).

    Examples
    --------
    >>> import numpy as np
    >>> from coop.examples import random_plant
    >>> random_plant(np.random.default_rng(0), n=3).A.shape
    (3, 3)
    """
    A = scale * rng.normal(size=(n, n)) + shift * np.eye(n)
    B = rng.normal(size=(n, 1))
    C = np.vstack([np.eye(n), np.zeros((1, n))])
    D = np.vstack([np.zeros((n, 1)), [[1.0]]])
    return plant(A, B, C, D, rng.normal(size=(n, 1)), name)


#: Beyond the thesis: masses and initial angles of up to eight cart-pendulums of eq. (4.35)
#: (l = 1 m, M = 10 kg, d = 0.5), for the scaling study (notebook 06, ``benchmarks/``).
PENDULUM_MASSES = (2.0, 4.0, 3.0, 5.0, 2.5, 3.5, 4.5, 1.5)
PENDULUM_ANGLES = (
    np.pi / 3,
    -np.pi / 4,
    np.pi / 6,
    -np.pi / 5,
    np.pi / 8,
    -np.pi / 7,
    np.pi / 9,
    -np.pi / 10,
)


def pendulum_network(N: int, h: float = 0.2) -> Network:
    """``N`` cart-pendulums of eq. (4.35) with the masses and angles above, sampled with ``h``.

    Raises
    ------
    InputError
        If ``N`` is not between 1 and the number of masses listed (8).

    Examples
    --------
    >>> from coop.examples import pendulum_network
    >>> pendulum_network(3).N
    3
    """
    if not 1 <= N <= len(PENDULUM_MASSES):
        raise InputError("N", f"between 1 and {len(PENDULUM_MASSES)}", repr(N))
    return network(
        [
            cart_pendulum(
                PENDULUM_MASSES[i],
                1.0,
                10.0,
                9.8,
                0.5,
                [[0], [0], [PENDULUM_ANGLES[i]], [0]],
                f"pendulum {i + 1}",
            )
            for i in range(N)
        ],
        h,
    )
