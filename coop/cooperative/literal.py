"""Theorem 4.2's LMIs (4.29)-(4.31) exactly as printed, on the full ``eta = [x; u[n-1]]``.

The library designs with :func:`coop.cooperative.codesign.theorem_4_2`, an exactly equivalent,
eliminated and preconditioned form (its module docstring says why the literal one is
numerically hard: the infimum is not attained). This module keeps the thesis's form as the
test oracle of that equivalence on small, well-scaled cases (``tests/cooperative/``,
``tests/sdp/``) and as the baseline of ``benchmarks/sequence_search.py``.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from coop.cooperative.model import SampledPlant
from coop.errors import CoopError, SolverFailure
from coop.sdp import lmi
from coop.sdp.lmi import cp
from coop.sequences import require_served

__all__ = ["lmis", "theorem_4_2", "theorem_4_2_joint"]


def lmis(sp: SampledPlant, pattern: tuple, margin: float = 0.0, robust: bool = False):
    """Variables and constraints of eqs. (4.29)-(4.31) exactly as printed, for one plant.

    An entry of ``pattern`` may be a cvxpy ``Parameter`` ``sigma`` in [0, 1] instead of a bool:
    the LMI of that step is then ``sigma (4.29) + (1 - sigma) (4.30)``, which is DPP, so one
    compiled problem serves every pattern of a length (measured in ``benchmarks/``).

    ``robust=True`` writes them at every vertex with its own ``X_v[n]`` and ``W_v`` and one
    ``G, Y``; the returned ``W`` is then a list, one per vertex.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.cooperative import literal
    >>> from coop.cooperative.model import network
    >>> from coop.examples import random_plant
    >>> sp = network([random_plant(np.random.default_rng(2))], 0.1).plants[0]
    >>> W, G, Y, constraints = literal.lmis(sp, (True, False))
    >>> G.shape, Y.shape, len(constraints) >= 3  # G, Y on eta = [x; u[n-1]]
    ((3, 3), (1, 3), True)
    """
    kappa, n, m = len(pattern), sp.n, sp.m
    d = n + m
    G, Y = cp.Variable((d, d)), cp.Variable((m, d))
    corners = [sp.at_vertex(v) for v in range(sp.n_vertices)] if robust else [sp]
    cons, Ws = [], []
    for corner in corners:
        As, Bs, Cs, Ds = corner.served()
        Ah, _, Ch, _ = corner.held()
        X = [cp.Variable((d, d), symmetric=True) for _ in range(kappa)]
        nz = Cs.shape[0]
        for k in range(kappa):
            k1 = (k + 1) % kappa
            served = (G.T + G - X[k], As @ G + Bs @ Y, Cs @ G + Ds @ Y)
            held = (X[k], Ah @ X[k], Ch @ X[k])
            if isinstance(pattern[k], cp.Parameter):
                sigma = pattern[k]
                first, mid, out = (sigma * a + (1 - sigma) * b for a, b in zip(served, held))
            else:
                first, mid, out = served if pattern[k] else held
            M = cp.bmat(
                [
                    [first, mid.T, out.T],
                    [mid, X[k1], np.zeros((d, nz))],
                    [out, np.zeros((nz, d)), np.eye(nz)],
                ]
            )
            cons.append(lmi.psd(M - margin * np.eye(2 * d + nz)))
        H = corner.H_aug
        W = cp.Variable((H.shape[1],) * 2, symmetric=True)
        cons.append(lmi.psd(cp.bmat([[W, H.T], [H, X[0]]])))
        Ws.append(W)
    return (Ws if robust else Ws[0]), G, Y, cons


def theorem_4_2(
    sp: SampledPlant,
    pattern: Sequence[bool],
    solver: str | None = None,
    margin: float = 0.0,
    robust: bool = False,
) -> tuple[float, np.ndarray]:
    """Eqs. (4.29)-(4.31) exactly as printed, on the full ``eta`` (a test oracle).

    Returns ``(Tr(W), K)`` with ``K = Y G^-1 = [L K_u]``; with ``robust=True`` the value is the
    worst vertex's ``Tr(W_v)``. Numerically fragile on badly scaled plants (see the module
    docstring); use small, well-scaled cases.

    Examples
    --------
    On a small well-scaled plant the literal LMIs reach the eliminated form's value:

    >>> import numpy as np
    >>> from coop.cooperative import codesign, literal
    >>> from coop.cooperative.model import network
    >>> from coop.examples import random_plant
    >>> sp = network([random_plant(np.random.default_rng(2))], 0.1).plants[0]
    >>> value, K = literal.theorem_4_2(sp, (True, False))
    >>> abs(value / codesign.theorem_4_2(sp, (True, False)).sdp_cost - 1) < 1e-4, K.shape
    (True, (1, 3))
    """
    pattern = tuple(bool(s) for s in pattern)
    require_served(pattern, "Theorem 4.2 (literal)")
    W, G, Y, cons = lmis(sp, pattern, margin, robust)
    if robust:
        t = cp.Variable()
        cons = cons + [cp.trace(Wv) <= t for Wv in W]
        objective = t
    else:
        objective = cp.trace(W)
    value = lmi.solve_robust(
        cp.Problem(cp.Minimize(objective), cons), "Theorem 4.2 (literal)", solver
    )
    K = np.linalg.solve(G.value.T, Y.value.T).T
    _check_bound(sp, pattern, K, value, robust)
    return value, K


def _check_bound(sp: SampledPlant, pattern, K: np.ndarray, value: float, robust: bool) -> None:
    """Theorem 4.2 guarantees that the gain's exact cost (Corollary 4.1, solver-free) is at most
    the value; a solver point outside the LMIs can claim less. On the academic example's
    [1 2 1 2] it claimed Tr(W) = 10,172 for a gain whose exact cost is 32,677 (the certified
    optimum is 15,198.6), so the oracle's answer is checked here, not trusted."""
    from coop.cooperative import analysis

    gains = (K[:, : sp.n], K[:, sp.n :])
    corners = [sp.at_vertex(v) for v in range(sp.n_vertices)] if robust else [sp]
    try:
        exact = max(analysis.plant_cost(c, gains, pattern) for c in corners)
    except CoopError as exc:
        raise SolverFailure("Theorem 4.2 (literal)", "inaccurate", f"its gain: {exc}") from None
    if exact > value * (1 + lmi.BOUND_TOLERANCE):
        raise SolverFailure(
            "Theorem 4.2 (literal)",
            "inaccurate",
            f"the gain's exact cost {exact:.6g} exceeds the claimed value {value:.6g}",
        )


def theorem_4_2_joint(
    plants: Sequence[SampledPlant], sequence: Sequence[int], solver: str | None = None
) -> float:
    """The thesis's joint problem for one sequence: every plant's literal LMIs in one SDP,
    minimising ``sum_i Tr(W_i)`` (eq. 4.28), as the appendix's ``lmi_condition`` does.
    A test oracle for the per-plant decomposition; small, well-scaled cases only.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.cooperative import codesign, literal
    >>> from coop.cooperative.model import network
    >>> from coop.examples import random_plant
    >>> rng = np.random.default_rng(2)
    >>> net = network([random_plant(rng, name="a"), random_plant(rng, name="b")], 0.1)
    >>> joint = literal.theorem_4_2_joint(net.plants, (0, 1))
    >>> split = sum(codesign.theorem_4_2(sp, p).sdp_cost
    ...             for sp, p in zip(net.plants, [(True, False), (False, True)]))
    >>> abs(joint / split - 1) < 1e-4  # the joint problem splits by plant
    True
    """
    seq = tuple(int(j) for j in sequence)
    Ws, cons = [], []
    for i, sp in enumerate(plants):
        pattern = tuple(j == i for j in seq)
        require_served(pattern, "Theorem 4.2 (joint)", f"plant {i + 1}")
        W, _, _, c = lmis(sp, pattern)
        Ws.append(W)
        cons += c
    objective = cp.Minimize(sum(cp.trace(W) for W in Ws))
    return lmi.solve_robust(cp.Problem(objective, cons), "Theorem 4.2 (joint, literal)", solver)
