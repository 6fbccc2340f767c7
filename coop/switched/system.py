"""The discrete-time switched linear system of eq. (2.23).

    x[n+1] = A_sigma x[n] + H_sigma w[n],   z[n] = C_sigma x[n],   x[-1] = 0.

With the impulse ``w[n] = e_r delta[n+1]`` this is eq. (2.24): ``x[0] = H_m e_r``
with ``m = sigma[-1]``. The thesis leaves ``m`` free ("for a given m"); here it
is the argument ``m`` (0-based) of every cost, defaulting to the first
subsystem. In the chapter-2 example all ``H_i`` are equal, so it does not matter.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from coop import lyapunov, sampling, validation
from coop.errors import InputError

__all__ = ["SwitchedSystem", "switched_system"]


@dataclass(frozen=True)
class SwitchedSystem:
    """Validated data of eq. (2.23), in discrete time (build it with :func:`switched_system`).

    Examples
    --------
    >>> import coop
    >>> s = coop.switched_system([[[0.5]], [[2.0]]], [[[1.0]], [[1.0]]], [[1.0]])
    >>> isinstance(s, coop.SwitchedSystem), s.N
    (True, 2)

    Attributes
    ----------
    A, C, H : tuple of ndarray
        ``A_i`` (n x n), ``C_i`` (p x n) and ``H_i`` (n x nw), one per subsystem.
    h : float or None
        The sampling period when the system came from continuous-time
        matrices through ``A_i = expm(A_ci h)`` (section 2.4.3); else ``None``.
    """

    A: tuple
    C: tuple
    H: tuple
    h: float | None = None

    @property
    def N(self) -> int:
        """Number of subsystems."""
        return len(self.A)

    @property
    def n(self) -> int:
        """State dimension."""
        return self.A[0].shape[0]

    @classmethod
    def from_statespaces(cls, systems: Sequence[Any], h: Any = None) -> "SwitchedSystem":
        """A switched system (2.23)-(2.24) from one ``control.StateSpace`` per subsystem.

        Each ``sys_i`` gives ``A_i`` (its ``A``), ``H_i`` (its ``B``: the impulse direction of
        eq. 2.24) and ``C_i`` (its ``C``; ``D`` must be zero, as the cost has no feedthrough).
        Discrete-time systems (``dt > 0``) are used as they are, and must share one ``dt``;
        continuous-time ones need ``h`` and are sampled with ``A_i = expm(A_ci h)``.

        Raises
        ------
        InputError
            Naming the subsystem: not a state-space system, a non-zero ``D``, mixed or
            different ``dt``, or continuous systems without ``h``.
        """
        systems = list(systems)
        if not systems:
            raise InputError("systems", "at least one control.StateSpace")
        dts = []
        for i, sys_ in enumerate(systems):
            where = f"systems[{i + 1}]"
            if not all(hasattr(sys_, a) for a in ("A", "B", "C", "D")):
                raise InputError(where, "a control.StateSpace", type(sys_).__name__)
            if np.any(np.asarray(sys_.D) != 0):
                raise InputError(
                    f"{where}.D", "zeros (the switched cost z = C_i x has no feedthrough)"
                )
            dt = getattr(sys_, "dt", 0)
            dts.append(0.0 if dt in (None, 0) else (1.0 if dt is True else float(dt)))
        if len(set(dts)) > 1:
            raise InputError("systems[].dt", "one time base for every subsystem", repr(dts))
        if dts[0] > 0 and h is not None:
            raise InputError(
                "h", "no h for discrete-time subsystems (their dt is the period)", repr(h)
            )
        if dts[0] == 0 and h is None:
            raise InputError("h", "a sampling period h > 0 for continuous-time subsystems")
        return switched_system(
            [s.A for s in systems],
            [s.C for s in systems],
            [s.B for s in systems],
            h=h,
            per_subsystem_H=True,
        )

    def x0(self, m: int = 0) -> np.ndarray:
        """Initial states ``x[0] = H_m`` (one column per impulse direction)."""
        m = validation.integer_at_least("m", m, 0)
        if m >= self.N:
            raise InputError("m", f"a subsystem index in 0..{self.N - 1}", repr(m))
        return self.H[m]

    def balancing_units(self, m: int = 0) -> np.ndarray:
        """The scales ``w`` of :meth:`in_units` in which the subsystems' ``A_i`` are balanced
        together (the power-of-two scales of :func:`coop.lyapunov.balancing_scales`) and the
        outputs ``C_i`` and the impulse ``H_m`` have the same norm, or ones where the states are
        in comparable units already (every system of the thesis). Scaling every ``w_j`` by
        one number leaves the ``A_i`` and the cost ``Tr(H' P H)`` as they are and moves scale
        between the ``C_i`` and ``H_m``; balanced ``A_i`` alone can leave ``C`` at 1e6 and
        ``H`` at 1e-6, where Clarabel called a feasible LMI of Corollary 2.1 infeasible.

        Examples
        --------
        >>> import coop
        >>> s = coop.switched_system([[[0.5, 1e6], [0.0, 0.5]]], [[[1.0, 0.0]]], [[1.0], [0.0]])
        >>> w = s.balancing_units()
        >>> b = s.in_units(w)
        >>> float(w[0] / w[1]), float(abs(b.x0()).max()), float(abs(b.C[0]).max())
        (1048576.0, 1.0, 1.0)
        """
        w = lyapunov.balancing_scales(*self.A)
        if w is None:
            return np.ones(self.n)
        b = self.in_units(w)
        c, h = max(np.linalg.norm(C) for C in b.C), np.linalg.norm(b.x0(m))
        return w * np.sqrt(h / c) if c > 0 and h > 0 else w

    def in_units(self, w) -> "SwitchedSystem":
        """The same system with its state ``x = diag(w) x~``: ``A~_i = D^-1 A_i D``,
        ``C~_i = C_i D``, ``H~_i = D^-1 H_i``. A cost ``Tr(H' P H)`` is the same in either, with
        ``P = D^-1 P~ D^-1``.

        Examples
        --------
        >>> import coop
        >>> s = coop.switched_system([[[0.5, 1.0], [0.0, 0.5]]], [[[1.0, 0.0]]], [[1.0], [0.0]])
        >>> float(s.in_units([1e-3, 1.0]).A[0][0, 1])  # x1 in mm
        1000.0
        """
        w = validation.scales("w", w, self.n)
        return dataclasses.replace(
            self,
            A=tuple(A / w[:, None] * w for A in self.A),
            C=tuple(C * w for C in self.C),
            H=tuple(H / w[:, None] for H in self.H),
        )


def switched_system(
    A: Sequence[Any],
    C: Sequence[Any],
    H: Any,
    h: Any = None,
    names: str = "subsystems",
    per_subsystem_H: bool | None = None,
) -> SwitchedSystem:
    """Build and validate a :class:`SwitchedSystem`.

    Parameters
    ----------
    A : sequence of array_like
        One state matrix per subsystem. Continuous-time if ``h`` is given
        (then ``A_i = expm(A[i] h)``), discrete-time otherwise.
    C : sequence of array_like
        One output matrix per subsystem (all with the same number of rows).
    H : array_like or sequence of array_like
        A shared input matrix, or one per subsystem.
    h : float, optional
        Sampling period, ``h > 0``.
    names : str
        Prefix for error messages (``"subsystems"`` gives ``subsystems[1].A``).
    per_subsystem_H : bool, optional
        Whether ``H`` is a list with one matrix per subsystem. Detected when
        omitted (a list of 2-D matrices, one per subsystem).

    Returns
    -------
    SwitchedSystem
        The discrete-time system (2.23), ``x[n+1] = A_sigma x[n]``, ``z = C_sigma x``.

    Raises
    ------
    InputError
        A missing, non-finite or misshapen matrix, named as ``subsystems[i].A`` and so on.

    Examples
    --------
    >>> import coop
    >>> s = coop.switched_system([[[0.0, 1.0], [-2.0, 0.1]], [[0.1, 1.0], [-0.5, 0.0]]],
    ...                          [[[1.0, 0.0]], [[1.0, 0.0]]], [[1.0], [0.0]], h=0.1)
    >>> s.N, s.n
    (2, 2)
    """
    if not isinstance(A, (list, tuple)) or len(A) == 0:
        raise InputError(names, "a non-empty list of subsystems")
    if not isinstance(C, (list, tuple)) or len(C) != len(A):
        raise InputError(f"{names}[*].C", f"one output matrix per subsystem ({len(A)})")
    As = [validation.matrix(f"{names}[{i}].A", a, square=True) for i, a in enumerate(A)]
    n = As[0].shape[0]
    for i, a in enumerate(As):
        if a.shape != (n, n):
            raise InputError(
                f"{names}[{i}].A", f"shape ({n}, {n}) like {names}[0].A", f"shape {a.shape}"
            )
    Cs = [validation.matrix(f"{names}[{i}].C", c, cols=n) for i, c in enumerate(C)]
    for i, c in enumerate(Cs):
        if c.shape[0] != Cs[0].shape[0]:
            raise InputError(
                f"{names}[{i}].C", f"{Cs[0].shape[0]} rows like {names}[0].C", f"shape {c.shape}"
            )
    if per_subsystem_H is None:
        per_subsystem_H = (
            isinstance(H, (list, tuple))
            and len(H) == len(As) > 1
            and all(np.ndim(hh) == 2 for hh in H)
        )
    if per_subsystem_H:
        if not isinstance(H, (list, tuple)) or len(H) != len(As):
            raise InputError(f"{names}[*].H", f"one input matrix per subsystem ({len(As)})")
        Hs = [validation.matrix(f"{names}[{i}].H", hh, rows=n) for i, hh in enumerate(H)]
        for i, hh in enumerate(Hs):
            if hh.shape[1] != Hs[0].shape[1]:
                raise InputError(f"{names}[{i}].H", f"{Hs[0].shape[1]} columns like {names}[0].H")
    else:
        shared = validation.matrix("H", H, rows=n)
        Hs = [shared] * len(As)
    if h is not None:
        h = validation.positive("h", h)
        As = [sampling.transition(a, h) for a in As]
    return SwitchedSystem(tuple(As), tuple(Cs), tuple(Hs), h)
