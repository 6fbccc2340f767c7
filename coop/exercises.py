"""Checked answers for the book's exercises: ``coop.exercises.check("7.2", answer)``.

Each entry names the exercise by chapter and number, as the book does ("7.2" is the second
exercise of chapter 7). It also says where its expected value comes from: worked by hand in the
solution, or computed by the library from the thesis's data. One rule for every tolerance, which
each exercise states: a numeric answer is right within a relative :data:`RTOL` (four
significant figures), and a count or an index only exactly. An answer that is not a finite
number is refused with a message that names the exercise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from coop.errors import InputError

__all__ = ["RTOL", "Exercise", "Verdict", "EXERCISES", "check", "expected"]

#: The relative tolerance of every numeric answer (counts and indices are exact).
RTOL = 1e-4


@dataclass(frozen=True)
class Exercise:
    """One checkable exercise: what to compute, where the answer comes from, and how close is
    right.

    Examples
    --------
    >>> from coop.exercises import EXERCISES
    >>> ex = EXERCISES["6.1"]
    >>> ex.label, ex.rtol  # a count: exact
    ('6.1', 0.0)
    """

    label: str
    question: str
    answer: Callable[[], float]  # evaluated lazily (some answers need a design)
    rtol: float
    source: str  # "worked by hand" or what the library computes


@dataclass(frozen=True)
class Verdict:
    """The outcome of :func:`check`.

    Examples
    --------
    >>> from coop.exercises import check
    >>> bool(check("6.1", 150)), bool(check("6.1", 243))  # 3^5 - 3 2^5 + 3; not every plant served
    (True, False)
    """

    label: str
    correct: bool
    message: str

    def __bool__(self) -> bool:
        return self.correct

    def __repr__(self) -> str:
        return self.message


def _scalar_loss_limit(a: float) -> float:
    # worked by hand (exercise 7.2): det(I - T(p)) = (1 - p)(1 - p a (2a + 1))
    return 1.0 / (a * (2 * a + 1))


def _average_rotation() -> float:
    from coop.cooperative import codesign
    from coop.examples import chapter4_academic_example

    net = chapter4_academic_example()
    return sum(
        codesign.theorem_4_2(sp, net.pattern((1, 0, 1, 0), i), cost="average").sdp_cost
        for i, sp in enumerate(net.plants)
    )


def _meeting_point() -> float:
    from coop.reproduce import chapter7

    return chapter7.meeting_point()[0]


def _surjections(N: int, kappa: int) -> int:
    # worked by hand (exercise 6.1): inclusion and exclusion over the plants never served
    return sum((-1) ** j * math.comb(N, j) * (N - j) ** kappa for j in range(N + 1))


def _necklaces(kappa: int) -> int:
    # worked by hand (exercise 6.2): Burnside over the rotations, minus the empty pattern
    return (
        sum(_phi(d) * 2 ** (kappa // d) for d in range(1, kappa + 1) if kappa % d == 0) // kappa
        - 1
    )


def _phi(n: int) -> int:
    return sum(1 for k in range(1, n + 1) if math.gcd(k, n) == 1)


def _decrement_xi(ratio: float) -> float:
    # worked by hand (exercise 3.4): (3.27) gives tg(phi) = pi / ln(1/ratio), (3.23) gives xi
    return math.log(1 / ratio) / math.sqrt(math.pi**2 + math.log(1 / ratio) ** 2)


def _ip02_unstable_pole() -> float:
    import numpy as np

    from coop.plants import ip02

    A, _ = ip02.linearised(ip02.parameter_set("identified"))
    return float(max(np.linalg.eigvals(A).real))


def _margin_slope() -> float:
    import numpy as np

    from coop import lyapunov
    from coop.plants import suspension

    A, _, H = suspension.matrices()
    P1 = lyapunov.lyapunov(A, np.eye(A.shape[0]))
    return float(np.trace(H.T @ P1 @ H))


def _samples_to_e() -> float:
    # exercise 5.4: an error grows by e in 1/lambda seconds, 1/(lambda h) samples at h = 0.01 s
    return 1.0 / (_ip02_unstable_pole() * 0.01)


EXERCISES = {
    "1.1": Exercise(
        "1.1",
        "the slope Tr(H'P_1H) of the LMI value's excess over the norm, chapter 1's "
        "suspension, with A'P_1 + P_1A + I = 0",
        _margin_slope,
        RTOL,
        "computed by coop.lyapunov from the thesis's eq. (3.33)",
    ),
    "1.3": Exercise(
        "1.3",
        "the squared H2 norm of 1/(s^2 + 2 zeta w s + w^2), zeta = 0.5, w = 2",
        lambda: 1 / (4 * 0.5 * 2.0**3),
        RTOL,
        "worked by hand: 1/(4 zeta w^3)",
    ),
    "1.4": Exercise(
        "1.4",
        "the input weight D_h'D_h of the sampled integrator at h = 0.1 s",
        lambda: 0.1**3 / 3,
        RTOL,
        "worked by hand: h^3 / 3",
    ),
    "2.3": Exercise(
        "2.3",
        "the thesis index of (2 2 1 2 1 1) in C(6), N = 2",
        lambda: 1 + 32 + 16 + 4,
        0.0,
        "worked by hand: 1 + sum i[n] N^(kappa-1-n)",
    ),
    "2.4": Exercise(
        "2.4",
        "the supremum of pi_11 allowed by (2.32) when a_1 = 2",
        lambda: 1 / 2.0**2,
        RTOL,
        "worked by hand: 1 / a^2",
    ),
    "3.1": Exercise(
        "3.1",
        "the factor by which 95 % intervals widen with ten times the noise and a sixth "
        "of the samples (one 10 s log instead of two 30 s logs)",
        lambda: 10 * math.sqrt(6),
        RTOL,
        "worked by hand: intervals scale as noise / sqrt(samples)",
    ),
    "3.4": Exercise(
        "3.4",
        "the damping ratio when successive extrema shrink by 0.9",
        lambda: _decrement_xi(0.9),
        RTOL,
        "worked by hand from (3.23) and (3.27)",
    ),
    "3.5": Exercise(
        "3.5",
        "the natural frequency when extrema are 0.5 s apart and shrink by 0.9 [rad/s]",
        lambda: 2 * math.pi / math.sqrt(1 - _decrement_xi(0.9) ** 2),
        RTOL,
        "worked by hand from (3.21), (3.25) and exercise 3.4",
    ),
    "4.3": Exercise(
        "4.3",
        "the exact cost of x+ = 1.2 x + u, z = [x; u], H = 1, served every step with L = -1",
        lambda: 2 / (1 - 0.2**2),
        RTOL,
        "worked by hand: (1 + L^2) / (1 - (a + L)^2)",
    ),
    "4.4": Exercise(
        "4.4",
        "the Riccati solution of x+ = 2x + u with q = r = 1",
        lambda: 2 + math.sqrt(5),
        RTOL,
        "worked by hand: P^2 - 4P - 1 = 0",
    ),
    "5.3": Exercise(
        "5.3",
        "the sequences of C(7) that serve both plants",
        lambda: 2**7 - 2,
        0.0,
        "worked by hand: 2^7 - 2",
    ),
    "5.4": Exercise(
        "5.4",
        "the unstable eigenvalue of eq. (3.30) with the identified parameters [rad/s]",
        _ip02_unstable_pole,
        RTOL,
        "computed by numpy from coop.plants.ip02",
    ),
    "5.5": Exercise(
        "5.5",
        "samples at h = 0.01 s for an error of the unheld pendulum to grow by e",
        _samples_to_e,
        RTOL,
        "worked by hand: 1/(lambda h), lambda from exercise 5.4",
    ),
    "6.1": Exercise(
        "6.1",
        "sequences of C(5) that serve each of three plants",
        lambda: _surjections(3, 5),
        0.0,
        "worked by hand: 3^5 - 3 * 2^5 + 3",
    ),
    "6.2": Exercise(
        "6.2",
        "periodic LQRs per plant to bound every non-empty pattern at kappa = 8",
        lambda: _necklaces(8),
        0.0,
        "worked by hand: binary necklaces of length 8, minus one",
    ),
    "6.3": Exercise(
        "6.3",
        "subset pairs (t, s), s a non-empty subset of t, per plant at kappa = 10",
        lambda: 3**10 - 2**10,
        0.0,
        "worked by hand: 3^kappa - 2^kappa",
    ),
    "7.2": Exercise(
        "7.2",
        "the largest loss probability p at which x+ = 2x + u with the dead-beat gain "
        "and held input stays mean-square stable",
        lambda: _scalar_loss_limit(2.0),
        RTOL,
        "worked by hand: p = 1/(a(2a + 1)) with a = 2",
    ),
    "7.3": Exercise(
        "7.3",
        "the average cost (mean over the phases) of [2 1 2 1] on the academic example",
        _average_rotation,
        RTOL,
        "computed by Theorem 4.2 with cost='average'",
    ),
    "7.5": Exercise(
        "7.5",
        "Tr(S W) summed over the three plants of the published study with perfect "
        "state measurement, every plant updated every step",
        _meeting_point,
        RTOL,
        "computed by coop.cooperative.prediction from the study's seed",
    ),
}


def expected(label: str) -> float:
    """The expected answer of an exercise (for teachers; students use :func:`check`).

    Examples
    --------
    >>> from coop.exercises import expected
    >>> expected("6.1")
    150.0
    """
    return float(_entry(label).answer())


def _entry(label: str) -> Exercise:
    if label not in EXERCISES:
        raise InputError("exercise", "one of " + ", ".join(sorted(EXERCISES)), repr(label))
    return EXERCISES[label]


def check(label: str, answer) -> Verdict:
    """Compare a student's numeric answer with the exercise's expected value.

    Returns a :class:`Verdict` that is truthy when the answer is within the exercise's relative
    tolerance, with a message saying so (and, when wrong, how far off, without the answer).

    Raises
    ------
    InputError
        If the label is unknown or the answer is not a finite number.

    Examples
    --------
    >>> from coop.exercises import check
    >>> check("6.1", 150).message
    'exercise 6.1: correct (within 0 relative)'
    >>> check("6.1", 140).message  # how far off, not the answer
    'exercise 6.1: not yet: 0.067 relative too low (tolerance 0)'
    """
    ex = _entry(label)
    try:
        value = float(answer)
    except (TypeError, ValueError):
        raise InputError(f"exercise {label}: answer", "a number", repr(answer)) from None
    if not math.isfinite(value):
        raise InputError(f"exercise {label}: answer", "a finite number", repr(answer))
    target = float(ex.answer())
    rel = abs(value - target) / max(abs(target), 1e-300)
    if rel <= ex.rtol:
        return Verdict(label, True, f"exercise {label}: correct (within {ex.rtol:g} relative)")
    side = "high" if value > target else "low"
    return Verdict(
        label,
        False,
        f"exercise {label}: not yet: {rel:.2g} relative too {side} (tolerance {ex.rtol:g})",
    )
