"""The SDP layer: solve LMI problems with status checks and rebuild certificates.

Every LMI problem in ``coop`` is posed with cvxpy and solved by Clarabel by
default. This module owns the three rules of the project's numerics:

1. A solver status other than ``optimal`` is never accepted as a result.
   ``optimal_inaccurate`` in particular raises :class:`~coop.errors.SolverFailure`
   (an inaccurate point was seen to lie *below* the true optimum).
2. An infeasible problem raises :class:`~coop.errors.Infeasible`; a solver
   crash raises :class:`~coop.errors.SolverFailure`. Nothing returns ``inf``.
3. A result carries a :class:`Certificate`: the matrices the solver returned,
   and the smallest eigenvalue of every LMI *rebuilt in numpy from those
   numbers*, so the claim can be checked without trusting the solver.

Strict inequalities (``> 0`` in the thesis) are posed as non-strict ones. The
optimal value is then the thesis's *infimum*; any point strictly inside is a
strict certificate with a cost above the infimum by an arbitrarily small amount.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from coop.errors import Infeasible, InputError, SolverFailure
from coop.sdp import memory


class _LazyCvxpy:
    """cvxpy, imported at its first use: ``import coop``, the command line's refusals of bad
    options and the fast engine (which assembles its SDPs for Clarabel itself,
    :mod:`coop.sdp.conic`) do not wait the second and a half that cvxpy takes to load. An
    interrupt while it loads is held until the import has finished (:mod:`coop.interrupts`)."""

    def __getattr__(self, name):
        import cvxpy

        return getattr(cvxpy, name)


#: cvxpy as every module of ``coop`` uses it (``from coop.sdp.lmi import cp``), loaded when
#: first used.
cp = _LazyCvxpy()

__all__ = [
    "DEFAULT_SOLVER",
    "solver_name",
    "RELATIVE_TOLERANCE",
    "BOUND_TOLERANCE",
    "sym",
    "psd",
    "min_eig",
    "Certificate",
    "relative_margin",
    "certificate",
    "solve",
    "CLARABEL_LADDER",
    "climb",
    "solve_robust",
]

DEFAULT_SOLVER = "CLARABEL"

#: Relative tolerance on rebuilt LMI eigenvalues: an LMI ``M >= 0`` passes when
#: ``lambda_min(M) >= -RELATIVE_TOLERANCE * max(1, ||M||_2)``.
RELATIVE_TOLERANCE = 1e-6
#: How far a gain's exact cost (Corollary 4.1, solver-free) may exceed the SDP value it was
#: designed with, relative, and the value still count as its bound (the solver's accuracy).
BOUND_TOLERANCE = 1e-6


def sym(expr):
    """Symmetric part of a cvxpy expression, so that ``>> 0`` is well posed.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.sdp.lmi import sym
    >>> sym(np.array([[0.0, 2.0], [0.0, 0.0]]))
    array([[0., 1.],
           [1., 0.]])
    """
    return (expr + expr.T) / 2


def psd(expr):
    """The constraint ``expr >= 0`` (positive semidefinite) on the symmetric part.

    Examples
    --------
    >>> import cvxpy as cp
    >>> import numpy as np
    >>> from coop.sdp.lmi import psd, solve
    >>> P = cp.Variable((1, 1), symmetric=True)
    >>> round(solve(cp.Problem(cp.Minimize(cp.trace(P)), [psd(P - np.eye(1))]), "P >= I"), 6)
    1.0
    """
    return sym(expr) >> 0


def min_eig(M: np.ndarray) -> float:
    """Smallest eigenvalue of the symmetric part of ``M``.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.sdp.lmi import min_eig
    >>> min_eig(np.array([[2.0, 1.0], [1.0, 2.0]]))
    1.0
    """
    M = np.asarray(M, dtype=float)
    return float(np.linalg.eigvalsh((M + M.T) / 2).min())


@dataclass(frozen=True)
class Certificate:
    """The numbers behind a claim, with the LMIs rebuilt from them.

    Attributes
    ----------
    P : tuple of ndarray
        The Lyapunov matrices (or other certificate matrices) the claim rests on.
    margins : dict
        For each LMI ``M >= 0`` (by name), ``lambda_min(M) / scale``: its relative eigenvalue
        margin rebuilt from the returned numbers, where ``scale`` is ``max(1, ||M||_2)`` for an
        LMI, and for an equality residual ``M = X - Y`` (exact up to round-off, as in eq. 4.26)
        the size of what it is the difference of, ``||X||_2 + ||Y||_2`` (see
        :func:`certificate`). A small negative value is round-off at the boundary of the
        feasible set; see :data:`RELATIVE_TOLERANCE`.
    scales : dict
        The scale each margin was divided by.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.sdp.lmi import certificate
    >>> c = certificate([np.eye(1)], {"P > 0": np.eye(1)})
    >>> c.verified, c.describe_worst()  # doctest: +ELLIPSIS
    (True, 'P > 0: margin 1...')
    """

    P: tuple
    margins: Mapping[str, float] = field(default_factory=dict)
    scales: Mapping[str, float] = field(default_factory=dict)

    @property
    def min_margin(self) -> float:
        """The smallest relative margin over all LMIs (``inf`` if there are none)."""
        return min(self.margins.values()) if self.margins else float("inf")

    @property
    def verified(self) -> bool:
        """Whether every rebuilt LMI holds to :data:`RELATIVE_TOLERANCE`."""
        return bool(self.margins) and self.min_margin >= -RELATIVE_TOLERANCE

    def worst(self) -> str:
        """Name of the LMI with the smallest margin."""
        return min(self.margins, key=self.margins.get)

    def describe_worst(self) -> str:
        """The worst item in words: ``"(4.26) plant 3, n=9: margin -6e-11 of a scale 8e6"``."""
        if not self.margins:
            return "no LMI"
        name = self.worst()
        scale = self.scales.get(name)
        return f"{name}: margin {self.margins[name]:.3g}" + (
            f" of a scale {scale:.3g}" if scale else ""
        )


def relative_margin(M: np.ndarray) -> float:
    """``lambda_min(M) / max(1, ||M||_2)`` for a matrix that should be PSD.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.sdp.lmi import relative_margin
    >>> relative_margin(np.diag([4.0, -0.5]))  # -0.5 against a norm of 4
    -0.125
    """
    M = np.asarray(M, dtype=float)
    Ms = (M + M.T) / 2
    scale = max(1.0, float(np.linalg.norm(Ms, 2)))
    return min_eig(Ms) / scale


def certificate(
    P: Sequence[np.ndarray],
    lmis: Mapping[str, np.ndarray],
    scales: Mapping[str, float] | None = None,
) -> Certificate:
    """Build a :class:`Certificate` from matrices that should be PSD.

    Parameters
    ----------
    P : sequence of ndarray
        Certificate matrices to store.
    lmis : mapping of str to ndarray
        Each value is an LMI matrix ``M`` rebuilt in numpy that the claim
        needs to satisfy ``M >= 0``.
    scales : mapping of str to float, optional
        For an item that is an equality residual ``X - Y`` rather than an LMI, the size of its
        terms, ``||X|| + ||Y||``: its margin is ``lambda_min / max(scale, ||M||)``. A residual is
        round-off of the terms it is the difference of, so its own norm (which may be far below
        1 for a ``P`` of norm 1e7) is no scale for it: divided by ``max(1, ||M||)``, a residual of
        -5e-4 against terms of 8e6 would fail a 1e-6 tolerance that it meets by five orders.

    Returns
    -------
    Certificate

    Examples
    --------
    >>> import numpy as np
    >>> from coop.sdp.lmi import certificate
    >>> c = certificate([np.eye(2)], {"P > 0": np.eye(2), "(2.20)": np.diag([1.0, -1e-3])})
    >>> c.verified, c.worst(), c.min_margin
    (False, '(2.20)', -0.001)
    >>> certificate([], {"residual": np.diag([-5e-4])}, {"residual": 8e6}).verified
    True
    """
    scales = dict(scales or {})
    margins, used = {}, {}
    for name, M in lmis.items():
        if name in scales:
            Ms = (np.asarray(M, dtype=float) + np.asarray(M, dtype=float).T) / 2
            used[name] = max(
                float(scales[name]), float(np.linalg.norm(Ms, 2)), np.finfo(float).tiny
            )
            margins[name] = min_eig(Ms) / used[name]
        else:
            margins[name] = relative_margin(M)
            used[name] = max(1.0, float(np.linalg.norm((np.asarray(M) + np.asarray(M).T) / 2, 2)))
    return Certificate(tuple(np.array(p, dtype=float) for p in P), margins, used)


def solver_name(solver: str | None, field: str = "solver") -> str:
    """``solver`` as cvxpy names it (upper case), :data:`DEFAULT_SOLVER` for ``None``; an unknown
    or uninstalled solver is bad input, named as ``field``, not a solver failure.

    Examples
    --------
    >>> from coop.sdp.lmi import solver_name
    >>> solver_name("clarabel"), solver_name(None)
    ('CLARABEL', 'CLARABEL')
    >>> solver_name("gurobix")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.InputError: solver: expected ...
    """
    if solver is None:
        return DEFAULT_SOLVER
    installed = cp.installed_solvers()
    if not isinstance(solver, str) or solver.upper() not in installed:
        raise InputError(
            field, "one of the installed cvxpy solvers: " + ", ".join(installed), repr(solver)
        )
    return solver.upper()


def solve(problem: cp.Problem, name: str, solver: str | None = None, **options) -> float:
    """Solve ``problem`` and return its optimal value, or raise.

    Parameters
    ----------
    problem : cvxpy.Problem
        The SDP.
    name : str
        A human-readable name used in error messages (e.g. ``"Cor. 2.1, sequence (1 2)"``).
    solver : str, optional
        A cvxpy solver name; :data:`DEFAULT_SOLVER` (Clarabel) if omitted.
    **options
        Passed to ``problem.solve`` (solver settings).

    Returns
    -------
    float
        The optimal value.

    Raises
    ------
    Infeasible
        The solver certified infeasibility.
    SolverFailure
        The solver raised, hit a limit, or returned an inaccurate status.
    OutOfMemory
        The solver's estimated memory (:mod:`coop.sdp.memory`) exceeds what is free; the
        problem is not handed to it.

    Examples
    --------
    >>> import cvxpy as cp
    >>> import numpy as np
    >>> from coop.sdp.lmi import psd, solve
    >>> P = cp.Variable((1, 1), symmetric=True)
    >>> problem = cp.Problem(cp.Minimize(cp.trace(P)), [psd(P), psd(-P - np.eye(1))])
    >>> solve(problem, "P >= 0, P <= -I")
    Traceback (most recent call last):
        ...
    coop.errors.Infeasible: P >= 0, P <= -I: infeasible (certified by CLARABEL)
    """
    solver = solver_name(solver)
    memory.require_solve(
        name,
        [c.args[0].shape[0] for c in problem.constraints if isinstance(c, cp.constraints.PSD)],
        solver,
    )
    try:
        with warnings.catch_warnings():
            # cvxpy warns about inaccurate solutions; the status is checked below instead
            warnings.simplefilter("ignore", UserWarning)
            problem.solve(solver=solver, **options)
    except cp.error.SolverError as exc:
        raise SolverFailure(
            name, "solver_error", str(exc).splitlines()[0] if str(exc) else ""
        ) from None
    status = problem.status
    if status == cp.OPTIMAL:
        value = float(problem.value)
        if not np.isfinite(value):
            raise SolverFailure(name, status, f"non-finite optimal value {value}")
        return value
    if status == cp.INFEASIBLE:
        raise Infeasible(name, f"certified by {solver}")
    raise SolverFailure(name, str(status), "inaccurate or incomplete results are never accepted")


#: Clarabel settings tried in order by :func:`solve_robust`. The problems of
#: :mod:`coop.cooperative.codesign` are preconditioned by the caller, and on a few of them
#: Clarabel's own equilibration or its default regularisation stops at
#: ``optimal_inaccurate``; another setting then returns ``optimal``.
CLARABEL_LADDER = ({}, {"equilibrate_enable": False}, {"static_regularization_constant": 1e-7})


def climb(name: str, ladder, attempt):
    """``attempt(settings)`` for each setting of ``ladder`` until one returns.

    A :class:`~coop.errors.SolverFailure` moves on to the next setting; anything else
    (:class:`~coop.errors.Infeasible` in particular) propagates. If every setting fails, raises
    the last failure, listing every status seen. Shared by :func:`solve_robust` and
    ``coop.sdp.conic.SDP.solve``.

    Examples
    --------
    >>> from coop.errors import SolverFailure
    >>> from coop.sdp.lmi import climb
    >>> def attempt(settings):
    ...     if not settings:
    ...         raise SolverFailure("example", "AlmostSolved", "inaccurate")
    ...     return settings
    >>> climb("example", [{}, {"equilibrate_enable": False}], attempt)
    {'equilibrate_enable': False}
    """
    statuses = []
    for settings in ladder:
        try:
            return attempt(settings)
        except SolverFailure as exc:
            statuses.append(f"{exc.status} with {settings or 'defaults'}")
    raise SolverFailure(name, statuses[-1].split(" with ")[0], "; ".join(statuses))


def solve_robust(problem: cp.Problem, name: str, solver: str | None = None) -> float:
    """:func:`solve`, retried with each setting of :data:`CLARABEL_LADDER` on ``SolverFailure``.

    Every attempt must still end with status ``optimal``; nothing inaccurate is
    accepted. Raises the last failure, listing every status seen.

    Examples
    --------
    >>> import cvxpy as cp
    >>> import numpy as np
    >>> from coop.sdp.lmi import psd, solve_robust
    >>> P = cp.Variable((1, 1), symmetric=True)
    >>> problem = cp.Problem(cp.Minimize(cp.trace(P)), [psd(P - 2 * np.eye(1))])
    >>> round(solve_robust(problem, "P >= 2 I"), 6)
    2.0
    """
    solver = solver or DEFAULT_SOLVER
    ladder = CLARABEL_LADDER if solver.upper() == "CLARABEL" else ({},)
    return climb(name, ladder, lambda settings: solve(problem, name, solver, **settings))
