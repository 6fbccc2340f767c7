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
   ``Y`` is ``m x n``. :mod:`coop.cooperative.literal` keeps the literal form, used as
   a test oracle on small cases and as a benchmark baseline.
2. **Preconditioning.** Each variable is written around the periodic-LQR
   solution of the same pattern, ``X[n] = R[n] Xs[n] R[n]'`` with
   ``R R' = P_lqr[n]^-1``, each LMI is multiplied by the matching congruence,
   and the objective is divided by the periodic-LQR cost. The feasible set is
   unchanged; the SDP's data become O(1).
3. **Composition of held runs.** A held step has nothing to design, so a run
   of held steps between two kept phases (the served ones, and phase 0 for
   the impulse cost) is composed into one LMI of the same form (``_Run``, and
   the proposition "Runs of held steps compose into one LMI" of the book's
   theory page): exactly, since the intermediate ``P[n]`` can be taken equal
   to their Lyapunov right-hand sides. The average cost reads a composed
   phase through its run (``_reads``). A pattern served twice in 12 steps
   keeps at most 3 of its 12 LMIs; on 30 patterns of the six pendulums
   Clarabel's time fell 4.2 times, and the values moved by at most 7e-6
   relative, downwards (the composed SDP reaches the exact cost of its own
   gain to 1e-9 on patterns served once in 12 steps, where the uncomposed
   one stopped up to 7e-6 above it).

Only solver status ``optimal`` is accepted. Every design carries a verified
certificate (:mod:`coop.cooperative.analysis`): the gains are rebuilt, their
exact periodic-Lyapunov cost computed, and the LMI margins rebuilt from the
returned ``X``.

``phase_dependent=True`` gives a variant beyond the thesis with one
``(G[n], Y[n])`` per served step; it is still an LMI and it reaches the
periodic LQR, the exact optimum for the schedule.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from coop import objective as cost_objective
from coop.cooperative import periodic_lqr
from coop.cooperative.model import SampledPlant
from coop.errors import InputError, SolverFailure
from coop.sdp import conic, lmi
from coop.sdp.lmi import cp

__all__ = ["COSTS", "PlantDesign", "theorem_4_2"]

#: The objectives: the thesis's impulse at phase 0 (eq. 4.31), or the mean over the phases.
COSTS = cost_objective.COSTS  # (coop.objective holds the type and its check)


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
        ``X[n]`` in reduced coordinates (``n x n`` at served steps); ``None`` at the held
        phases composed away (module docstring, step 3), whose ``P[n]`` is implied.
    lqr_cost : float
        The periodic LQR's optimal cost for the pattern (a lower bound).
    phase_dependent : bool
    margins : dict
        Relative eigenvalue margins of the rebuilt LMIs (4.29)-(4.31).

    Examples
    --------
    >>> from coop.cooperative.codesign import theorem_4_2
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = theorem_4_2(net.plants[0], (True, False))  # served at phase 0 of 2
    >>> d.pattern, d.lqr_cost <= d.sdp_cost * (1 + 1e-6)
    ((True, False), True)
    """

    pattern: tuple
    sdp_cost: float
    L: tuple
    X: tuple
    lqr_cost: float
    phase_dependent: bool
    margins: dict
    solve_time: float = 0.0  # the solver's own reported time [s]
    cost: str = "impulse"  # the objective: "impulse" (eq. 4.31) or "average" (over phases)
    vertex_X: tuple = ()  # X[n] of every vertex (robust design); X is vertex 1's

    @property
    def gain(self) -> np.ndarray:
        """The constant gain ``L_i`` (first served step's, for a phase-dependent design)."""
        return next(g for g in self.L if g is not None)

    def from_units(self, t, e) -> "PlantDesign":
        """This design, found for the plant in the units of
        :meth:`~coop.SampledPlant.in_units` ``(t, e)``, in the plant's own:
        ``L = E L~ T^-1`` and ``X = S X~ S'`` (``S = diag(t)``, or ``diag(t, e)`` at a held
        phase); the cost and the LMIs' relative margins are the same."""
        w = np.r_[np.asarray(t, dtype=float), np.asarray(e, dtype=float)]
        n = len(t)

        def X(Xs):
            return tuple(None if x is None else x * np.outer(w, w)[: len(x), : len(x)] for x in Xs)

        L = tuple(None if g is None else g * w[n:, None] / w[:n] for g in self.L)
        return dataclasses.replace(
            self, L=L, X=X(self.X), vertex_X=tuple(X(v) for v in self.vertex_X)
        )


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

    @staticmethod
    def bmat(blocks):
        return cp.bmat(blocks)

    @staticmethod
    def trace(M):
        return cp.trace(M)

    def psd(self, M):
        self.constraints.append(lmi.psd(M))

    @staticmethod
    def value(expr):
        return np.asarray(expr.value)


class _Direct(conic.SDP):
    """Backend of :func:`_build` that assembles the conic data for Clarabel directly."""

    trace = staticmethod(conic.trace)

    def bmat(self, blocks):
        return conic.bmat(blocks, self.name)


@dataclass
class _Built:
    """One plant's eliminated, preconditioned SDP (variables, constraints and how to read them)."""

    backend: object
    objective: object  # the scaled objective (divide by scale ... multiply back by it)
    J: float
    vertices: list  # per vertex: (steps, R, Xs, H0 per phase)
    G: dict
    Y: dict
    pattern: tuple
    lqr: object
    phase_dependent: bool
    cost: str
    scale: float  # what the objective was divided by: J, or the plant's size where J is 0

    def design(self, value, solve_time: float = 0.0) -> PlantDesign:
        """The design read from the solved variables (``value(expr)`` gives an expression's
        value)."""
        Gv = {k: value(self.G[k]) for k in self.G}
        Yv = {k: value(self.Y[k]) for k in self.Y}
        kappa = len(self.pattern)
        try:
            L = tuple(
                np.linalg.solve(Gv[k].T, Yv[k].T).T if k in Gv else None for k in range(kappa)
            )
        except np.linalg.LinAlgError:  # no gain L = Y G^-1 to read: the solution is no design
            raise SolverFailure(
                self.backend.name, "singular G", "the solver's G is singular to working precision"
            ) from None
        sdp_value = float(np.asarray(value(self.objective)).reshape(-1)[0]) * self.scale
        margins, Xs_all = {}, []
        robust = len(self.vertices) > 1
        for v, (runs, steps, R, Xs, reads) in enumerate(self.vertices):
            Xv = {k: R[k] @ ((value(Xs[k]) + value(Xs[k]).T) / 2) @ R[k].T for k in runs}
            Xs_all.append(tuple(Xv.get(k) for k in range(kappa)))
            suffix = f" vertex {v + 1}" if robust else ""
            for label, m in _margins(runs, steps, Xv, Gv, Yv, reads, sdp_value, self.cost).items():
                margins[label + suffix] = m
        return PlantDesign(
            self.pattern,
            sdp_value,
            L,
            Xs_all[0],
            self.J,
            self.phase_dependent,
            margins,
            solve_time,
            self.cost,
            tuple(Xs_all),
        )


def _phase_initials(sp: SampledPlant, pattern: tuple, cost: str) -> dict:
    """The impulse directions of the objective, by phase: phase 0 only for the thesis's impulse
    cost (eq. 4.31); every phase for the average cost (the mean over the kappa phases)."""
    kappa = len(pattern)
    phases = [0] if cost == "impulse" else range(kappa)
    return {k: (sp.plant.H if pattern[k] else sp.H_aug) for k in phases}


def _step_blocks(st, X, G, Y) -> tuple:
    """The first column of (4.29) (served: ``G' + G - X``, ``F G + G_u Y``, ``C G + D Y``) or
    of (4.30) (held: ``X``, ``F X``, ``C X``) for one step."""
    if st.served:
        return G.T + G - X, st.F @ G + st.G @ Y, st.C @ G + st.D @ Y
    return X, st.F @ X, st.C @ X


@dataclass(frozen=True)
class _Run:
    """The held steps eliminated after a kept phase ``k`` up to the next kept phase ``end``.

    Over held steps ``j`` the Lyapunov inequality is ``P[j] >= F_j' P[j+1] F_j + C_j' C_j``
    with nothing to design, so a run of them composes exactly into one:
    ``P[k+1] >= Phi' P[end] Phi + Q' Q`` with ``Phi`` the product of the ``F_j`` and
    ``Q' Q = sum_j (F_{j-1} ... F_{k+1})' C_j' C_j (F_{j-1} ... F_{k+1})`` (the intermediate
    ``P[j]`` can always be taken equal to their right-hand sides, and the inequality is
    monotone in ``P``). The step at ``k`` then reaches ``X[end]`` through ``Phi`` and its
    output gains the rows ``Q`` (a Schur complement), so its LMI keeps the form of (4.29)
    or (4.30)."""

    end: int
    skipped: tuple  # the eliminated phases, in order
    Phi: np.ndarray | None  # None: nothing eliminated
    Q: np.ndarray | None

    def through(self, mid, out, bmat=np.block) -> tuple:
        """``(end, Phi mid, [out; Q mid])``: the step's blocks carried through the run
        (``bmat`` stacks them: ``numpy.block`` or the backend's)."""
        if self.Phi is None:
            return self.end, mid, out
        return self.end, self.Phi @ mid, bmat([[out], [self.Q @ mid]])

    def label(self, k: int) -> str:
        return f"{k}" if not self.skipped else f"{k}..{self.skipped[-1]}"


def _compose(steps, start: int, kept: set) -> tuple:
    """``(end, skipped, Phi, Q)`` of the held steps from phase ``start`` up to the next kept
    phase ``end``: ``Phi`` maps the state at ``start`` to the state at ``end``, and ``Q' Q``
    sums their outputs' squares (``Phi = Q = None`` when ``start`` is kept)."""
    kappa = len(steps)
    j, skipped, Phi, rows = start % kappa, [], None, []
    while j not in kept:
        st = steps[j]
        rows.append(st.C if Phi is None else st.C @ Phi)
        Phi = st.F if Phi is None else st.F @ Phi
        skipped.append(j)
        j = (j + 1) % kappa
    # the stacked outputs compressed to a square factor: Q'Q = the sum of the rows' squares
    return j, tuple(skipped), Phi, np.linalg.qr(np.vstack(rows), mode="r") if rows else None


def _runs(steps, kept: set) -> dict:
    """For every kept phase, the run of held steps after it that are eliminated (:class:`_Run`).

    Kept are the served phases and phase 0 for the impulse cost (the phase (4.31) reads); the
    held phases between are composed away."""
    return {k: _Run(*_compose(steps, k + 1, kept)) for k in sorted(kept)}


def _reads(steps, kept: set, H0s: dict) -> dict:
    """Where the objective reads each phase ``k``'s ``Tr(H_k' P[k] H_k)``: ``(e, Phi H_k, c)``
    with ``Tr(H_k' P[k] H_k) = Tr((Phi H_k)' P[e] (Phi H_k)) + c`` (``e = k`` at a kept
    phase; at a composed one, ``P[k]`` is its run's right-hand side, :class:`_Run`)."""
    out = {}
    for k, H0 in H0s.items():
        e, _, Phi, Q = _compose(steps, k, kept)
        out[k] = (e, H0, 0.0) if Phi is None else (e, Phi @ H0, float(np.sum((Q @ H0) ** 2)))
    return out


def _build(
    sp: SampledPlant,
    pattern: tuple,
    phase_dependent: bool,
    lqr: periodic_lqr.PeriodicLQR | None,
    backend_class=None,
    cost: str = "impulse",
    robust: bool = False,
) -> _Built:
    """Eqs. (4.29)-(4.31), eliminated and preconditioned (module docstring), for one plant.

    ``backend_class`` is :class:`_Direct` (Clarabel's conic data, the default) or
    :class:`_Cvxpy`; both receive the same LMIs from this one function.

    ``cost="average"`` replaces (4.31)'s phase-0 impulse by the mean over the phases of
    ``Tr(H' X[n]^-1 H)`` (one ``W[n]`` per phase). ``robust=True`` writes (4.29)-(4.31) at every
    vertex of the plant's polytope with its own ``X_v[n]`` and a common ``G, Y`` (so one gain),
    and minimises the worst vertex's objective through an epigraph variable ``t``.
    ``lqr`` is the periodic LQR of vertex 0 (of the plant itself without vertices).
    """
    cost_objective.check(cost)
    name = (
        f"Theorem 4.2, {sp.name or 'plant'}, pattern {''.join('S' if s else 'h' for s in pattern)}"
    )
    bk = (backend_class or _Direct)(name)
    corners = [sp.at_vertex(v) for v in range(sp.n_vertices)] if robust else [sp]
    lqr = lqr or periodic_lqr.solve(corners[0], pattern)
    lqrs = [lqr] + [periodic_lqr.solve(c, pattern) for c in corners[1:]]
    kappa = len(pattern)
    served = [k for k in range(kappa) if pattern[k]]
    n, m = sp.n, sp.m
    R0 = [_inv_sqrt_factor(P) for P in lqr.P]
    G, Y = {}, {}
    if phase_dependent:
        for k in served:
            Gs, Ys = bk.variable(n, n), bk.variable(m, n)
            G[k], Y[k] = R0[k] @ Gs @ R0[k].T, Ys @ R0[k].T
    else:
        k0 = served[0]
        Gs, Ys = bk.variable(n, n), bk.variable(m, n)
        for k in served:
            G[k], Y[k] = R0[k0] @ Gs @ R0[k0].T, Ys @ R0[k0].T
    J = periodic_lqr.cost_of(sp, lqr, cost)
    # the objective is divided by J to be O(1); a plant whose optimal cost is 0 (C blind to H's
    # response: J is rounding, even negative) is scaled by the size of its H and weights instead
    size = float(np.sum(sp.H_aug**2)) * float(np.linalg.norm(sp.model.Q, 2))
    scale = J if J > 1e-12 * size else size
    objectives, vertices = [], []
    for corner, q in zip(corners, lqrs):
        steps = periodic_lqr.reduced_steps(corner, pattern)
        kept = set(served) | ({0} if cost == "impulse" else set())
        runs = _runs(steps, kept)
        reads = _reads(steps, kept, _phase_initials(corner, pattern, cost))
        R = {k: _inv_sqrt_factor(q.P[k]) for k in runs}
        Rinv = {k: np.linalg.inv(r) for k, r in R.items()}
        Xs = {k: bk.variable(r.shape[0], symmetric=True) for k, r in R.items()}
        X = {k: R[k] @ Xs[k] @ R[k].T for k in runs}
        for k, run in runs.items():
            first, mid, out = _step_blocks(steps[k], X[k], G.get(k), Y.get(k))
            k1, mid, out = run.through(mid, out, bk.bmat)
            d0, d1, nz = first.shape[0], X[k1].shape[0], out.shape[0]
            M = bk.bmat(
                [
                    [first, mid.T, out.T],
                    [mid, X[k1], np.zeros((d1, nz))],
                    [out, np.zeros((nz, d1)), np.eye(nz)],
                ]
            )
            S = np.zeros((d0 + d1 + nz,) * 2)
            S[:d0, :d0] = Rinv[k]
            S[d0 : d0 + d1, d0 : d0 + d1] = Rinv[k1]
            S[d0 + d1 :, d0 + d1 :] = np.eye(nz)
            bk.psd(S @ M @ S.T)
        terms = []
        for e, a, c in reads.values():
            Ws = bk.variable(a.shape[1], symmetric=True)
            a = Rinv[e] @ a / np.sqrt(scale)
            bk.psd(bk.bmat([[Ws, a.T], [a, Xs[e]]]))
            terms.append(bk.trace(Ws) + c / scale if c else bk.trace(Ws))
        objective = terms[0]
        for t in terms[1:]:
            objective = objective + t
        objectives.append(objective / len(terms) if len(terms) > 1 else objective)
        vertices.append((runs, steps, R, Xs, reads))
    if len(objectives) == 1:
        objective = objectives[0]
    else:
        objective = bk.variable(1, symmetric=True)
        for o in objectives:
            bk.psd(objective - o)
    return _Built(bk, objective, J, vertices, G, Y, pattern, lqr, phase_dependent, cost, scale)


def _solve_time(problem) -> float:
    stats = problem.solver_stats
    return float(stats.solve_time) if stats is not None and stats.solve_time is not None else 0.0


def theorem_4_2(
    sp: SampledPlant,
    pattern: Sequence[bool],
    phase_dependent: bool = False,
    solver: str | None = None,
    lqr: periodic_lqr.PeriodicLQR | None = None,
    assembly: str = "direct",
    cost: str = "impulse",
    robust: bool = False,
) -> PlantDesign:
    """Solve Theorem 4.2 (eqs. 4.28-4.31) for one plant and pattern, eliminated and preconditioned.

    ``assembly="direct"`` (the default, Clarabel only) writes the conic data straight for
    Clarabel (:mod:`coop.sdp.conic`); ``"cvxpy"`` poses the same LMIs in cvxpy, which is slower
    but accepts any cvxpy ``solver``. A solver other than Clarabel implies ``"cvxpy"``.

    ``cost="average"`` minimises the mean over the phases of the phase-n cost instead of the
    thesis's phase-0 impulse; ``robust=True`` designs one gain for every vertex of the plant's
    polytope, minimising the worst vertex (the LMIs are built in ``_build``). Both are beyond
    the thesis.

    Raises
    ------
    Infeasible
        If the plant is never served or the pattern cannot stabilise it
        (from the periodic LQR, before any SDP), or if the solver certifies it.
    SolverFailure
        If the solver fails or is inaccurate.

    Returns
    -------
    PlantDesign

    References
    ----------
    Thesis Theorem 4.2, eqs. (4.28)-(4.31).

    Examples
    --------
    A plant served every other step: with one state the constant gain loses nothing against the
    periodic LQR's phase-dependent one (the SDP value equals the LQR's):

    >>> from coop.cooperative.codesign import theorem_4_2
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = theorem_4_2(net.plants[0], (True, False))
    >>> round(d.sdp_cost, 4), round(d.lqr_cost, 4)
    (1.0017, 1.0017)
    >>> theorem_4_2(net.plants[0], (False, False))  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.Infeasible: ...never served...
    """
    pattern = tuple(bool(s) for s in pattern)
    if assembly not in ("direct", "cvxpy"):
        raise InputError("assembly", "'direct' or 'cvxpy'", repr(assembly))
    units = sp.balancing_units()
    if units is not None:  # states in mixed units (a position in um beside an angle in rad)
        # the SDP's data span the units' scales: it is solved in balanced units (the periodic
        # LQR that preconditions it recomputed there) and the design mapped back; the cost is
        # the same (at 1e-6 m the SDP value in the units given was 1.6 % high, at 1e-8 m the
        # solver failed)
        balanced = sp.in_units(*units)
        design = _solve(balanced, pattern, phase_dependent, solver, None, assembly, cost, robust)
        return design.from_units(*units)
    return _solve(sp, pattern, phase_dependent, solver, lqr, assembly, cost, robust)


def _solve(sp, pattern, phase_dependent, solver, lqr, assembly, cost, robust) -> PlantDesign:
    """:func:`theorem_4_2` in the plant's units as they are."""
    if assembly == "direct" and (solver is None or solver.upper() == lmi.DEFAULT_SOLVER):
        built = _build(sp, pattern, phase_dependent, lqr, _Direct, cost, robust)
        built.backend.minimize(built.objective)
        sol = built.backend.solve()
        return built.design(lambda e: e.value(sol.x), sol.solve_time)
    built = _build(sp, pattern, phase_dependent, lqr, _Cvxpy, cost, robust)
    problem = cp.Problem(cp.Minimize(cp.sum(built.objective)), built.backend.constraints)
    lmi.solve_robust(problem, built.backend.name, solver)
    return built.design(_Cvxpy.value, _solve_time(problem))


def _margins(runs, steps, X, G, Y, reads, value, cost) -> dict:
    """Relative margins of (4.29)-(4.31) rebuilt in numpy from the returned matrices (a run of
    eliminated held steps is checked as the one LMI it was solved as, labelled by its phases)."""
    out = {}
    for k, run in runs.items():
        first, mid, outp = _step_blocks(steps[k], X[k], G.get(k), Y.get(k))
        k1, mid, outp = run.through(mid, outp)
        label = f"({'4.29' if steps[k].served else '4.30'}) n={run.label(k)}"
        nz, d1 = outp.shape[0], X[k1].shape[0]
        M = np.block(
            [
                [first, mid.T, outp.T],
                [mid, X[k1], np.zeros((d1, nz))],
                [outp, np.zeros((nz, d1)), np.eye(nz)],
            ]
        )
        # congruence by the block diagonal of M keeps the margin scale-free
        d = np.sqrt(np.clip(np.abs(np.diag(M)), 1e-300, None))
        out[label] = lmi.relative_margin(M / np.outer(d, d))
    # (4.31) in Schur form: W - H0' X[0]^-1 H0 >= 0 is equivalent; check the objective's bound
    bounds = [float(np.trace(a.T @ np.linalg.solve(X[e], a))) + c for e, a, c in reads.values()]
    bound = float(np.mean(bounds))
    out["(4.31)" if cost == "impulse" else "(4.31) averaged over phases"] = (value - bound) / max(
        1.0, abs(value)
    )
    return out
