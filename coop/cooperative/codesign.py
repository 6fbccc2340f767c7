"""Theorem 4.2: joint design of the gains and the periodic Lyapunov matrices.

For one sequence and one plant ``i`` (the LMIs of Theorem 4.2 share no
variable between plants and the objective is a sum, so the joint problem is
one independent SDP per plant), the thesis solves::

    inf  Tr(W_i)
    s.t. [[G' + G - X[n], *, *], [A G + B Y, X[n+1], *], [C G + D Y, 0, I]] > 0   (served, 4.29)
         [[X[n], *, *], [A X[n], X[n+1], *], [C X[n], 0, I]] > 0                   (held, 4.30)
         [[W, *], [H_aug, X[0]]] > 0                                               (4.31)

with ``K_i = Y G^-1`` and ``P[n] = X[n]^-1``. Posed literally this is numerically
hard (the infimum is not attained: ``X`` grows without bound along the held
input), so :func:`theorem_4_2` solves an exactly equivalent, well-conditioned form:

1. **Elimination of the held input at served steps.** The feedback of
   ``u[n-1]`` can be taken zero (``K_i = [L_i, 0]``): at a served step the
   held input affects neither ``z[n]`` nor ``eta[n+1]``. ``X[n]`` then lives
   on ``x`` (``n x n``) at served steps and on ``eta`` at held steps, with the
   transitions projected as in :mod:`coop.cooperative.periodic_lqr`; ``G`` is ``n x n`` and
   ``Y`` is ``m x n``. :func:`theorem_4_2_literal` keeps the literal form, used as
   a test oracle on small cases.
2. **Preconditioning.** Each variable is written around the periodic-LQR
   solution of the same pattern, ``X[n] = R[n] Xs[n] R[n]'`` with
   ``R R' = P_lqr[n]^-1``, each LMI is multiplied by the matching congruence,
   and the objective is divided by the periodic-LQR cost. The feasible set is
   unchanged; the SDP's data become O(1).

Only solver status ``optimal`` is accepted. Every design carries a verified
certificate (:mod:`coop.cooperative.analysis`): the gains are rebuilt, their
exact periodic-Lyapunov cost computed, and the LMI margins rebuilt from the
returned ``X``.

``phase_dependent=True`` gives a variant beyond the thesis with one
``(G[n], Y[n])`` per served step; it is still an LMI and it reaches the
periodic LQR, the exact optimum for the schedule.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import cvxpy as cp
import numpy as np

from coop.cooperative import periodic_lqr
from coop.cooperative.model import SampledPlant
from coop.errors import Infeasible, InputError
from coop.sdp import conic, lmi


@dataclass(frozen=True)
class PlantDesign:
    """Theorem 4.2 solved for one plant and one service pattern.

    Attributes
    ----------
    pattern : tuple of bool
    sdp_cost : float
        The SDP's optimal value ``Tr(W_i)`` (the thesis's guaranteed cost).
    L : tuple of ndarray
        The gain ``L_i`` at each served step (all equal unless ``phase_dependent``).
    X : tuple of ndarray
        ``X[n]`` in reduced coordinates (``n x n`` at served steps).
    lqr_cost : float
        The periodic LQR's optimal cost for the pattern (a lower bound).
    phase_dependent : bool
    margins : dict
        Relative eigenvalue margins of the rebuilt LMIs (4.29)-(4.31).
    """

    pattern: tuple
    sdp_cost: float
    L: tuple
    X: tuple
    lqr_cost: float
    phase_dependent: bool
    margins: dict
    solve_time: float = 0.0     # the solver's own reported time [s]

    @property
    def gain(self) -> np.ndarray:
        """The constant gain ``L_i`` (first served step's, for a phase-dependent design)."""
        return next(g for g in self.L if g is not None)


def _inv_sqrt_factor(P: np.ndarray) -> np.ndarray:
    """``R`` with ``R R' = P^-1`` (``P`` regularised if singular)."""
    s, V = np.linalg.eigh((P + P.T) / 2)
    floor = 1e-10 * max(1.0, float(s.max()))
    s = np.clip(s, floor, None)
    return V / np.sqrt(s)


class _Cvxpy:
    """Backend of :func:`_build` that writes the LMIs as a cvxpy problem (the baseline)."""

    def __init__(self, name):
        self.name, self.constraints = name, []

    def variable(self, rows, cols=None, symmetric=False):
        return cp.Variable((rows, rows if cols is None else cols), symmetric=symmetric)

    bmat = staticmethod(cp.bmat)
    trace = staticmethod(cp.trace)

    def psd(self, M):
        self.constraints.append(lmi.psd(M))

    @staticmethod
    def value(expr):
        return np.asarray(expr.value)


class _Direct(conic.SDP):
    """Backend of :func:`_build` that assembles the conic data for Clarabel directly."""

    bmat = staticmethod(conic.bmat)
    trace = staticmethod(conic.trace)


@dataclass
class _Built:
    """One plant's eliminated, preconditioned SDP (variables, constraints and how to read them)."""

    backend: object
    Ws: object
    J: float
    steps: list
    R: list
    Xs: list
    G: dict
    Y: dict
    H0: np.ndarray
    pattern: tuple
    lqr: object
    phase_dependent: bool

    def design(self, value, solve_time: float = 0.0) -> PlantDesign:
        """The design read from the solved variables (``value(expr)`` gives an expression's value)."""
        kappa = len(self.steps)
        Xv = [self.R[k] @ ((value(self.Xs[k]) + value(self.Xs[k]).T) / 2) @ self.R[k].T for k in range(kappa)]
        Gv = {k: value(self.G[k]) for k in self.G}
        Yv = {k: value(self.Y[k]) for k in self.Y}
        L = tuple(np.linalg.solve(Gv[k].T, Yv[k].T).T if k in Gv else None for k in range(kappa))
        W_trace = float(np.trace(value(self.Ws))) * self.J
        margins = _margins(self.steps, Xv, Gv, Yv, self.H0, W_trace)
        return PlantDesign(self.pattern, W_trace, L, tuple(Xv), self.lqr.cost, self.phase_dependent,
                           margins, solve_time)


def _build(sp: SampledPlant, pattern: tuple, phase_dependent: bool,
           lqr: periodic_lqr.PeriodicLQR | None, backend_class=None) -> _Built:
    """Eqs. (4.29)-(4.31), eliminated and preconditioned (module docstring), for one plant.

    ``backend_class`` is :class:`_Direct` (Clarabel's conic data, the default) or
    :class:`_Cvxpy`; both receive the same LMIs from this one function.
    """
    name = f"Theorem 4.2, {sp.name or 'plant'}, pattern {''.join('S' if s else 'h' for s in pattern)}"
    bk = (backend_class or _Direct)(name)
    lqr = lqr or periodic_lqr.solve(sp, pattern)
    steps = periodic_lqr.reduced_steps(sp, pattern)
    kappa = len(steps)
    R = [_inv_sqrt_factor(P) for P in lqr.P]
    Rinv = [np.linalg.inv(r) for r in R]
    Xs = [bk.variable(r.shape[0], symmetric=True) for r in R]
    X = [R[k] @ Xs[k] @ R[k].T for k in range(kappa)]
    served = [k for k in range(kappa) if pattern[k]]
    n, m = sp.n, sp.m
    G, Y = {}, {}
    if phase_dependent:
        for k in served:
            Gs, Ys = bk.variable(n, n), bk.variable(m, n)
            G[k], Y[k] = R[k] @ Gs @ R[k].T, Ys @ R[k].T
    else:
        k0 = served[0]
        Gs, Ys = bk.variable(n, n), bk.variable(m, n)
        for k in served:
            G[k], Y[k] = R[k0] @ Gs @ R[k0].T, Ys @ R[k0].T
    H0 = periodic_lqr.reduced_initial(sp, pattern)
    nw = H0.shape[1]
    Ws = bk.variable(nw, symmetric=True)
    nz = steps[0].C.shape[0]
    for k, st in enumerate(steps):
        k1 = (k + 1) % kappa
        if st.served:
            first = G[k].T + G[k] - X[k]
            mid = st.F @ G[k] + st.G @ Y[k]
            out = st.C @ G[k] + st.D @ Y[k]
        else:
            first, mid, out = X[k], st.F @ X[k], st.C @ X[k]
        d0, d1 = first.shape[0], X[k1].shape[0]
        M = bk.bmat([[first, mid.T, out.T],
                     [mid, X[k1], np.zeros((d1, nz))],
                     [out, np.zeros((nz, d1)), np.eye(nz)]])
        S = np.zeros((d0 + d1 + nz,) * 2)
        S[:d0, :d0] = Rinv[k]
        S[d0:d0 + d1, d0:d0 + d1] = Rinv[k1]
        S[d0 + d1:, d0 + d1:] = np.eye(nz)
        bk.psd(S @ M @ S.T)
    J = lqr.cost
    bk.psd(bk.bmat([[Ws, (Rinv[0] @ H0).T / np.sqrt(J)], [Rinv[0] @ H0 / np.sqrt(J), Xs[0]]]))
    return _Built(bk, Ws, J, steps, R, Xs, G, Y, H0, pattern, lqr, phase_dependent)


def _solve_time(problem) -> float:
    stats = problem.solver_stats
    return float(stats.solve_time) if stats is not None and stats.solve_time is not None else 0.0


def theorem_4_2(sp: SampledPlant, pattern: Sequence[bool], phase_dependent: bool = False,
                solver: str | None = None, lqr: periodic_lqr.PeriodicLQR | None = None,
                assembly: str = "direct") -> PlantDesign:
    """Solve Theorem 4.2 (eqs. 4.28-4.31) for one plant and pattern, eliminated and preconditioned.

    ``assembly="direct"`` (the default, Clarabel only) writes the conic data straight for
    Clarabel (:mod:`coop.sdp.conic`); ``"cvxpy"`` poses the same LMIs in cvxpy, which is slower
    but accepts any cvxpy ``solver``. A solver other than Clarabel implies ``"cvxpy"``.

    Raises
    ------
    Infeasible
        If the plant is never served or the pattern cannot stabilise it
        (from the periodic LQR, before any SDP), or if the solver certifies it.
    SolverFailure
        If the solver fails or is inaccurate.
    """
    pattern = tuple(bool(s) for s in pattern)
    if assembly not in ("direct", "cvxpy"):
        raise InputError("assembly", "'direct' or 'cvxpy'", repr(assembly))
    if assembly == "direct" and (solver is None or solver.upper() == lmi.DEFAULT_SOLVER):
        built = _build(sp, pattern, phase_dependent, lqr, _Direct)
        built.backend.minimize(built.backend.trace(built.Ws))
        sol = built.backend.solve()
        return built.design(lambda e: e.value(sol.x), sol.solve_time)
    built = _build(sp, pattern, phase_dependent, lqr, _Cvxpy)
    problem = cp.Problem(cp.Minimize(cp.trace(built.Ws)), built.backend.constraints)
    lmi.solve_robust(problem, built.backend.name, solver)
    return built.design(_Cvxpy.value, _solve_time(problem))


def theorem_4_2_joint(plants: Sequence[SampledPlant], sequence: Sequence[int],
                      solver: str | None = None) -> tuple[float, float]:
    """One SDP for the whole sequence, joint over all plants, as the thesis's appendix poses it
    (eliminated and preconditioned like :func:`theorem_4_2`). Returns ``(cost, solver time)``.

    Equal to the sum of the per-plant values (block separability); kept as the baseline of
    ``benchmarks/sequence_search.py``.
    """
    seq = tuple(int(j) for j in sequence)
    built = [_build(sp, tuple(j == i for j in seq), False, None, _Cvxpy) for i, sp in enumerate(plants)]
    scale = sum(b.J for b in built)
    objective = sum(b.J * cp.trace(b.Ws) for b in built) / scale
    problem = cp.Problem(cp.Minimize(objective), [c for b in built for c in b.backend.constraints])
    value = lmi.solve_robust(problem, "Theorem 4.2 (joint)", solver)
    return value * scale, _solve_time(problem)


def _margins(steps, X, G, Y, H0, W_trace) -> dict:
    """Relative margins of (4.29)-(4.31) rebuilt in numpy from the returned matrices."""
    kappa = len(steps)
    out = {}
    for k, st in enumerate(steps):
        k1 = (k + 1) % kappa
        if st.served:
            first, mid, outp = G[k].T + G[k] - X[k], st.F @ G[k] + st.G @ Y[k], st.C @ G[k] + st.D @ Y[k]
            label = f"(4.29) n={k}"
        else:
            first, mid, outp = X[k], st.F @ X[k], st.C @ X[k]
            label = f"(4.30) n={k}"
        nz, d1 = outp.shape[0], X[k1].shape[0]
        M = np.block([[first, mid.T, outp.T], [mid, X[k1], np.zeros((d1, nz))],
                      [outp, np.zeros((nz, d1)), np.eye(nz)]])
        # congruence by the block diagonal of M keeps the margin scale-free
        d = np.sqrt(np.clip(np.abs(np.diag(M)), 1e-300, None))
        out[label] = lmi.relative_margin(M / np.outer(d, d))
    # (4.31) in Schur form: W - H0' X[0]^-1 H0 >= 0 is equivalent; check trace consistency
    bound = float(np.trace(H0.T @ np.linalg.solve(X[0], H0)))
    out["(4.31)"] = (W_trace - bound) / max(1.0, abs(W_trace))
    return out


def _literal_lmis(sp: SampledPlant, pattern: tuple, margin: float = 0.0):
    """Variables and constraints of eqs. (4.29)-(4.31) exactly as printed, for one plant.

    An entry of ``pattern`` may be a cvxpy ``Parameter`` ``sigma`` in [0, 1] instead of a bool:
    the LMI of that step is then ``sigma (4.29) + (1 - sigma) (4.30)``, which is DPP, so one
    compiled problem serves every pattern of a length (measured in ``benchmarks/``).
    """
    kappa, n, m = len(pattern), sp.n, sp.m
    d = n + m
    As, Bs, Cs, Ds = sp.served()
    Ah, _, Ch, _ = sp.held()
    X = [cp.Variable((d, d), symmetric=True) for _ in range(kappa)]
    G, Y = cp.Variable((d, d)), cp.Variable((m, d))
    nz = Cs.shape[0]
    cons = []
    for k in range(kappa):
        k1 = (k + 1) % kappa
        served = (G.T + G - X[k], As @ G + Bs @ Y, Cs @ G + Ds @ Y)
        held = (X[k], Ah @ X[k], Ch @ X[k])
        if isinstance(pattern[k], cp.Parameter):
            sigma = pattern[k]
            first, mid, out = (sigma * a + (1 - sigma) * b for a, b in zip(served, held))
        else:
            first, mid, out = served if pattern[k] else held
        M = cp.bmat([[first, mid.T, out.T], [mid, X[k1], np.zeros((d, nz))],
                     [out, np.zeros((nz, d)), np.eye(nz)]])
        cons.append(lmi.psd(M - margin * np.eye(2 * d + nz)))
    H = sp.H_aug
    W = cp.Variable((H.shape[1],) * 2, symmetric=True)
    cons.append(lmi.psd(cp.bmat([[W, H.T], [H, X[0]]])))
    return W, G, Y, cons


def theorem_4_2_literal(sp: SampledPlant, pattern: Sequence[bool], solver: str | None = None,
                        margin: float = 0.0) -> tuple[float, np.ndarray]:
    """Eqs. (4.29)-(4.31) exactly as printed, on the full ``eta`` (a test oracle).

    Returns ``(Tr(W), K)`` with ``K = Y G^-1 = [L K_u]``. Numerically fragile on
    badly scaled plants (see the module docstring); use small, well-scaled cases.
    """
    pattern = tuple(bool(s) for s in pattern)
    if not any(pattern):
        raise Infeasible("Theorem 4.2 (literal)", "the plant is never served")
    W, G, Y, cons = _literal_lmis(sp, pattern, margin)
    value = lmi.solve(cp.Problem(cp.Minimize(cp.trace(W)), cons), "Theorem 4.2 (literal)", solver)
    return value, np.linalg.solve(G.value.T, Y.value.T).T


def theorem_4_2_joint_literal(plants: Sequence[SampledPlant], sequence: Sequence[int],
                              solver: str | None = None) -> float:
    """The thesis's joint problem for one sequence: every plant's literal LMIs in one SDP,
    minimising ``sum_i Tr(W_i)`` (eq. 4.28), as the appendix's ``lmi_condition`` does.
    A test oracle for the per-plant decomposition; small, well-scaled cases only."""
    seq = tuple(int(j) for j in sequence)
    Ws, cons = [], []
    for i, sp in enumerate(plants):
        pattern = tuple(j == i for j in seq)
        if not any(pattern):
            raise Infeasible("Theorem 4.2 (joint)", f"plant {i + 1} is never served")
        W, _, _, c = _literal_lmis(sp, pattern)
        Ws.append(W)
        cons += c
    objective = cp.Minimize(sum(cp.trace(W) for W in Ws))
    return lmi.solve_robust(cp.Problem(objective, cons), "Theorem 4.2 (joint, literal)", solver)
