"""Direct assembly of small SDPs in Clarabel's standard form (no modelling layer).

:mod:`coop.cooperative.dp` solves hundreds of small SDPs of the same shape. Compiling each
through cvxpy took three (pendulums) to thirteen (a second-order plant) times the solver's own
time, against under one time assembled directly (``benchmarks/sequence_search.py``), so
:mod:`coop.cooperative.codesign` can instead write its LMIs with
:class:`Affine` matrices and hand the conic data straight to Clarabel:

    minimise  q'x   subject to   A x + s = b,   s in K = PSD_1 x ... x PSD_L,

where each ``PSD_l`` is Clarabel's ``PSDTriangleConeT``: the upper triangle of the LMI matrix,
column by column, off-diagonal entries scaled by ``sqrt(2)``. For an LMI ``M(x) = M_0 +
sum_j x_j M_j >= 0`` the slack is ``s = svec(M(x))``, so ``b = svec(M_0)`` and the ``j``-th
column of ``A`` is ``-svec(M_j)``.

An :class:`Affine` holds the coefficients of a matrix-valued affine function of the
variables, ``coeff[0] + sum_j x_j coeff[j + 1]``, as one array of shape ``(1 + nv, r, c)``;
numpy matrix products with constants act on all coefficients at once. Only what the LMIs of
Theorem 4.2 need is supported: sums, products with constants, transposes and block matrices.

The acceptance rules are those of :mod:`coop.sdp.lmi`: only ``Solved`` is accepted;
``PrimalInfeasible`` raises :class:`~coop.errors.Infeasible`; anything else is retried with the
next setting of :data:`LADDER` (no iterative refinement first, then
:data:`coop.sdp.lmi.CLARABEL_LADDER`) and finally raises
:class:`~coop.errors.SolverFailure`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import sparse

from coop.errors import Infeasible, SolverFailure
from coop.sdp import memory
from coop.sdp.lmi import CLARABEL_LADDER, climb

#: The settings :meth:`SDP.solve` tries in order. The first turns Clarabel's iterative
#: refinement off: on the pendulum networks' Theorem 4.2 SDPs it returns the same optimum (to
#: about 1e-9 relative) with 15 % less solver time (``benchmarks/sequence_search.py``), and the
#: "Solved" status still means the same residual tolerances. A failure climbs on to Clarabel's
#: defaults and the rest of :data:`coop.sdp.lmi.CLARABEL_LADDER`. (Turning
#: ``chordal_decomposition_compact`` off was faster still but stopped up to 2e-6 away from the
#: optimum, so it is not used.)
LADDER = ({"iterative_refinement_enable": False},) + tuple(CLARABEL_LADDER)

__all__ = ["DROP", "LADDER", "Affine", "bmat", "trace", "Solution", "SDP"]

#: Coefficients smaller than this, relative to their LMI's largest one, are taken as zero.
DROP = 1e-12


def _coeff(x) -> np.ndarray:
    if isinstance(x, Affine):
        return x.coeff
    a = np.asarray(x, dtype=float)
    if a.ndim == 0:
        a = a.reshape(1, 1)
    if a.ndim != 2:
        raise ValueError(f"a constant in an LMI must be a matrix, not shape {a.shape}")
    return a[None]


def _padded(*coeffs):
    depth = max(c.shape[0] for c in coeffs)
    return [
        c
        if c.shape[0] == depth
        else np.concatenate([c, np.zeros((depth - c.shape[0],) + c.shape[1:])])
        for c in coeffs
    ]


class Affine:
    """A matrix-valued affine function of the variables of one :class:`SDP`.

    ``coeff`` has shape ``(1 + nv, rows, cols)``: the constant, then one coefficient matrix
    per variable. Sums, products with constant matrices and scalars, and transposes stay
    affine; the product of two affine expressions is refused.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.sdp.conic import SDP
    >>> X = SDP("example").variable(2, symmetric=True)  # 3 variables: the upper triangle
    >>> Y = np.diag([1.0, 2.0]) @ X + np.eye(2)
    >>> Y.value(np.array([1.0, 0.0, 0.0]))  # X = [[1, 0], [0, 0]]
    array([[2., 0.],
           [0., 1.]])
    """

    __array_ufunc__ = None  # numpy defers ``ndarray @ Affine`` to ``__rmatmul__``

    def __init__(self, coeff: np.ndarray):
        self.coeff = coeff

    @property
    def shape(self) -> tuple:
        return self.coeff.shape[1:]

    @property
    def T(self) -> "Affine":
        return Affine(self.coeff.swapaxes(1, 2))

    def __add__(self, other):
        a, b = _padded(self.coeff, _coeff(other))
        return Affine(a + b)

    __radd__ = __add__

    def __neg__(self):
        return Affine(-self.coeff)

    def __sub__(self, other):
        return self + (-Affine(_coeff(other)))

    def __rsub__(self, other):
        return Affine(_coeff(other)) - self

    def __mul__(self, scalar):
        return Affine(self.coeff * float(scalar))

    __rmul__ = __mul__

    def __truediv__(self, scalar):
        return Affine(self.coeff / float(scalar))

    def __matmul__(self, other):
        if isinstance(other, Affine):
            raise TypeError("the product of two affine expressions is not affine")
        return Affine(self.coeff @ np.asarray(other, dtype=float))

    def __rmatmul__(self, other):
        return Affine(np.asarray(other, dtype=float) @ self.coeff)

    def value(self, x: np.ndarray) -> np.ndarray:
        """The matrix at the variable vector ``x``."""
        c = self.coeff
        return c[0] + np.tensordot(x[: c.shape[0] - 1], c[1:], axes=1)


def bmat(blocks, name: str = "an LMI") -> Affine:
    """Block matrix of :class:`Affine` expressions and constant arrays (like ``numpy.block``).

    Its dense coefficients are refused (:func:`coop.sdp.memory.require`, naming the problem
    ``name``) if they would not fit in the free memory.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.sdp.conic import SDP, bmat
    >>> t = SDP("example").variable(1, symmetric=True)
    >>> bmat([[t, np.ones((1, 1))], [np.ones((1, 1)), np.eye(1)]]).shape
    (2, 2)
    """
    rows = [[_coeff(b) for b in row] for row in blocks]
    depth = max(c.shape[0] for row in rows for c in row)
    size = (sum(row[0].shape[1] for row in rows), sum(c.shape[2] for c in rows[0]))
    memory.require(
        name,
        8 * depth * size[0] * size[1],
        f"its {size[0]} x {size[1]} coefficients over {depth - 1} variables (dense)",
    )
    flat = _padded(*[c for row in rows for c in row])
    it = iter(flat)
    rows = [[next(it) for _ in row] for row in rows]
    return Affine(np.concatenate([np.concatenate(row, axis=2) for row in rows], axis=1))


def trace(M: Affine) -> Affine:
    """The trace of an affine matrix expression (a scalar expression).

    Examples
    --------
    >>> import numpy as np
    >>> from coop.sdp.conic import SDP, trace
    >>> X = SDP("example").variable(2, symmetric=True)
    >>> trace(X).value(np.array([1.0, 5.0, 2.0]))  # X = [[1, 5], [5, 2]]
    array([[3.]])
    """
    return Affine(np.trace(M.coeff, axis1=1, axis2=2)[:, None, None])


@dataclass(frozen=True)
class Solution:
    """What Clarabel returned for an SDP solved with status ``Solved``.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.sdp.conic import SDP
    >>> sdp = SDP("smallest t >= 2")
    >>> t = sdp.variable(1, symmetric=True)
    >>> sdp.psd(t - 2 * np.eye(1))
    >>> sdp.minimize(t)
    >>> sol = sdp.solve()
    >>> round(sol.value, 6), sol.x.shape, sol.solve_time >= 0
    (2.0, (1,), True)
    """

    x: np.ndarray
    value: float  # optimal objective value, constant term included
    solve_time: float  # Clarabel's own reported time [s], summed over the ladder's attempts
    settings: dict  # the rung of the settings ladder that succeeded


class SDP:
    """Variables, LMIs ``M >= 0`` and a linear objective, assembled for Clarabel.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.sdp.conic import SDP, bmat
    >>> sdp = SDP("smallest t with [[t, 1], [1, 1]] >= 0")
    >>> t = sdp.variable(1, symmetric=True)
    >>> sdp.psd(bmat([[t, np.ones((1, 1))], [np.ones((1, 1)), np.eye(1)]]))
    >>> sdp.minimize(t)
    >>> sol = sdp.solve()
    >>> round(sol.value, 6), sol.settings  # the first rung of LADDER sufficed
    (1.0, {'iterative_refinement_enable': False})
    >>> round(float(t.value(sol.x)[0, 0]), 6)
    1.0
    """

    def __init__(self, name: str):
        self.name = name
        self.nv = 0
        self.lmis: list[Affine] = []
        self.objective: Affine | None = None

    def variable(self, rows: int, cols: int | None = None, symmetric: bool = False) -> Affine:
        """A new matrix variable; a symmetric one is parametrised by its upper triangle."""
        cols = rows if cols is None else cols
        if symmetric:
            if rows != cols:
                raise ValueError("a symmetric variable is square")
            i, j = np.triu_indices(rows)
        else:
            i, j = np.divmod(np.arange(rows * cols), cols)
        start, size = self.nv, len(i)
        self.nv += size
        coeff = np.zeros((1 + self.nv, rows, cols))
        idx = 1 + start + np.arange(size)
        coeff[idx, i, j] = 1.0
        if symmetric:
            coeff[idx, j, i] = 1.0
        return Affine(coeff)

    def psd(self, M: Affine) -> None:
        """Add the LMI ``M >= 0`` (``M`` is symmetrised)."""
        if M.shape[0] != M.shape[1]:
            raise ValueError(f"an LMI matrix is square, not {M.shape}")
        self.lmis.append(Affine((M.coeff + M.coeff.swapaxes(1, 2)) / 2))

    def minimize(self, f: Affine) -> None:
        if f.shape != (1, 1):
            raise ValueError(f"the objective is a scalar, not shape {f.shape}")
        self.objective = f

    def data(self):
        """``(q, A, b, cones, q0)`` of the standard form (``q0`` the objective's constant)."""
        import clarabel

        nv = self.nv
        blocks_A, blocks_b, cones = [], [], []
        for M in self.lmis:
            s = M.shape[0]
            col, row = np.tril_indices(s)  # (row, col) of the upper triangle, by column
            scale = np.where(row == col, 1.0, np.sqrt(2.0))
            v = M.coeff[:, row, col] * scale  # (1 + k, s(s+1)/2)
            # Round-off of structural zeros (products with the preconditioner leave entries
            # near 1e-28) is dropped: it changes the data by less than DROP relative to the
            # LMI's largest coefficient, far below the solver's 1e-8 tolerances, and it once
            # turned a "Solved" into "AlmostSolved" through Clarabel's chordal decomposition.
            v = np.where(np.abs(v) < DROP * max(1.0, float(np.abs(v).max())), 0.0, v)
            a = np.zeros((v.shape[1], nv))
            a[:, : v.shape[0] - 1] = -v[1:].T
            blocks_A.append(a)
            blocks_b.append(v[0])
            cones.append(clarabel.PSDTriangleConeT(s))
        f = self.objective.coeff[:, 0, 0]
        q = np.zeros(nv)
        q[: len(f) - 1] = f[1:]
        return (
            q,
            sparse.csc_matrix(np.vstack(blocks_A)),
            np.concatenate(blocks_b),
            cones,
            float(f[0]),
        )

    def solve(self) -> Solution:
        """Solve with Clarabel, climbing :data:`LADDER` until ``Solved``; refused with
        :class:`~coop.errors.OutOfMemory` first if its estimated memory (:mod:`coop.sdp.memory`)
        is more than is free."""
        import clarabel

        # the estimate was measured with the conic data's assembly below (benchmarks/sdp_memory.py)
        memory.require_solve(self.name, [M.shape[0] for M in self.lmis], "Clarabel")
        q, A, b, cones, q0 = self.data()
        P = sparse.csc_matrix((self.nv, self.nv))
        seconds = [0.0]

        def attempt(rung):
            settings = clarabel.DefaultSettings()
            settings.verbose = False
            for key, val in rung.items():
                setattr(settings, key, val)
            sol = clarabel.DefaultSolver(P, q, A, b, cones, settings).solve()
            status = str(sol.status)
            seconds[0] += float(sol.solve_time)
            if status == "PrimalInfeasible":
                raise Infeasible(self.name, "certified by CLARABEL")
            if status != "Solved":
                raise SolverFailure(
                    self.name, status, "inaccurate or incomplete results are never accepted"
                )
            x = np.asarray(sol.x, dtype=float)
            value = float(q @ x) + q0
            if not np.isfinite(value):
                raise SolverFailure(self.name, status, f"non-finite optimal value {value}")
            return Solution(x, value, seconds[0], dict(rung))

        return climb(self.name, LADDER, attempt)
