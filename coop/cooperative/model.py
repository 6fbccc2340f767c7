"""The networked control system of chapter 4 (eqs. 4.1-4.16), for N plants.

Each plant ``x_i' = A_i x_i + B_i u_i + H_i w_i``, ``z_i = C_i x_i + D_i u_i``
(eq. 4.1) is sampled with the cost-preserving zero-order hold of eqs.
(4.8)-(4.12). At each step one plant is *served* (``sigma[n] = i``) and
receives ``u_i[n] = K_i u_i[n-1] + L_i x_i[n]``; the others *hold*
``u_i[n] = u_i[n-1]`` (eq. 4.3). With ``eta_i = [x_i; u_i[n-1]]`` the plant
is the switched system (4.13) with the matrices of eq. (4.14):

    served (j = i):  A = [[A_h, 0], [0, 0]],  B = [[B_h], [I]],  C = [C_h, 0],  D = D_h
    held   (j != i): A = [[A_h, B_h], [0, I]], B = 0,           C = [C_h, D_h], D = 0

and ``eta_i[0] = [H_i; 0] e_q``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from coop import lyapunov, sampling, validation
from coop.errors import InputError, NumericalError

__all__ = ["Plant", "plant", "SampledPlant", "Network", "network", "base_pattern"]


@dataclass(frozen=True)
class Plant:
    """A plant of eq. (4.1), ``x' = A x + B u + H w``, ``z = C x + D u``: build it with
    :func:`plant` (which validates) or :meth:`Plant.from_statespace`.

    Examples
    --------
    >>> import coop
    >>> p = coop.plant([[0.0]], [[1.0]], [[1.0], [0.0]], [[0.0], [1.0]], [[1.0]], "p")
    >>> isinstance(p, coop.Plant), p.discrete
    (True, False)
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    H: np.ndarray
    name: str = ""
    discrete: bool = False  # A, B already sampled at the network's h; z[n] = C x + D u
    vertices: tuple = ()  # ((A_v, B_v), ...): corners of a polytope of (A, B), beyond the thesis
    dt: float | None = None  # a discrete plant's own sampling period, if it states one

    @property
    def n(self) -> int:
        return self.A.shape[0]

    @property
    def m(self) -> int:
        return self.B.shape[1]

    @classmethod
    def from_statespace(cls, sys, *, H: Any, name: str = "plant") -> "Plant":
        """A plant of eq. (4.1) from a ``control.StateSpace``.

        ``sys`` gives ``A, B`` and the weighted output ``z = C x + D u`` of the H2 cost; ``H`` is
        the impulse direction (the initial condition ``x(0) = H``; several columns sum their
        costs). A continuous-time ``sys`` (``dt = 0``) is sampled by the network with its period
        ``h`` (eqs. 4.8-4.12). A discrete-time ``sys`` (``dt > 0``) is used as it is
        (:func:`coop.sampling.already_sampled`); the network then requires ``h == sys.dt``.

        Raises
        ------
        InputError
            If ``sys`` is not a state-space system, or its ``dt`` is unspecified (``True``).
        """
        if not all(hasattr(sys, a) for a in ("A", "B", "C", "D")):
            raise InputError(f"{name}: sys", "a control.StateSpace", type(sys).__name__)
        dt = getattr(sys, "dt", 0)
        if dt is True:
            raise InputError(
                f"{name}: sys.dt",
                "0 (continuous time) or the sampling period in seconds",
                "True (unspecified sampling period)",
            )
        discrete = dt is not None and float(dt) > 0
        return plant(
            sys.A,
            sys.B,
            sys.C,
            sys.D,
            H,
            name,
            discrete=discrete,
            dt=float(dt) if discrete else None,
        )


def plant(
    A: Any,
    B: Any,
    C: Any,
    D: Any,
    H: Any,
    name: str = "plant",
    *,
    discrete: bool = False,
    vertices: Sequence = (),
    dt: float | None = None,
) -> Plant:
    """Validate the matrices of eq. (4.1) and make a :class:`Plant`.

    ``x' = A x + B u + H w``, ``z = C x + D u`` (eq. 4.1). Errors name the plant and the matrix.

    Parameters
    ----------
    A, B, C, D, H : array_like
        The matrices of eq. (4.1): ``A`` is ``n x n``, ``B`` is ``n x m``, ``C`` is ``p x n``,
        ``D`` is ``p x m``, ``H`` is ``n x q`` (one column per disturbance).
    name : str
        The plant's name, used in every message and table.
    discrete : bool
        ``True``: ``A, B`` are already sampled at the network's ``h`` and ``C, D`` weigh ``z[n]``
        directly (beyond the thesis).
    vertices : sequence of (A_v, B_v), optional
        The corners of a polytope of plants sharing ``C, D, H`` (robust design, beyond the
        thesis), in the same time domain as ``A, B``; ``{A:, B:}`` mappings are accepted too.
    dt : float, optional
        A discrete plant's sampling period, checked against the network's ``h``.

    Returns
    -------
    Plant

    Raises
    ------
    InputError
        A matrix of the wrong shape or with non-finite entries, naming the plant and the matrix.

    Examples
    --------
    >>> import coop
    >>> p = coop.plant([[0.0]], [[1.0]], [[1.0], [0.0]], [[0.0], [1.0]], [[1.0]], "integrator")
    >>> p.name, p.A.shape
    ('integrator', (1, 1))
    """
    A = validation.matrix(f"{name}.A", A, square=True)
    n = A.shape[0]
    B = validation.matrix(f"{name}.B", B, rows=n)
    C = validation.matrix(f"{name}.C", C, cols=n)
    D = validation.matrix(f"{name}.D", D, rows=C.shape[0], cols=B.shape[1])
    H = validation.matrix(f"{name}.H", H, rows=n)
    if discrete and np.linalg.matrix_rank(D) < D.shape[1]:
        # (eq. 4.12's weight is positive definite on u for a sampled continuous plant; a discrete
        # plant must weigh its input itself, or the optimal gain is unbounded: cheap control)
        raise InputError(
            f"{name}.D",
            "full column rank for a discrete plant (the cost must weigh every input)",
            f"rank {np.linalg.matrix_rank(D)} of {D.shape[1]}",
        )
    corners = []
    if not isinstance(vertices, (list, tuple)):
        raise InputError(f"{name}.vertices", "a list of {A, B} corners", type(vertices).__name__)
    for v, item in enumerate(vertices):
        where = f"{name}.vertices[{v}]"
        if isinstance(item, dict):
            missing = [k for k in ("A", "B") if k not in item]
            if missing:
                raise InputError(f"{where}.{missing[0]}", "a value", "missing")
            Av, Bv = item["A"], item["B"]
        elif isinstance(item, (list, tuple)) and len(item) == 2:
            Av, Bv = item
        else:
            raise InputError(where, "a mapping {A, B} or a pair (A, B)", type(item).__name__)
        corners.append(
            (
                validation.matrix(f"{where}.A", Av, rows=n, cols=n),
                validation.matrix(f"{where}.B", Bv, rows=n, cols=B.shape[1]),
            )
        )
    return Plant(A, B, C, D, H, name, bool(discrete), tuple(corners), dt)


@dataclass(frozen=True)
class SampledPlant:
    """A plant after the cost-preserving discretisation, with the matrices of eq. (4.14): what
    a :class:`Network` holds.

    Examples
    --------
    >>> import coop
    >>> p = coop.plant([[0.0]], [[1.0]], [[1.0], [0.0]], [[0.0], [1.0]], [[1.0]], "p")
    >>> sp = coop.network([p], h=0.1).plants[0]
    >>> isinstance(sp, coop.SampledPlant), round(float(sp.model.B[0, 0]), 6)   # h for x' = u
    (True, 0.1)
    """

    plant: Plant
    model: sampling.SampledModel
    vertex_models: tuple = ()  # one SampledModel per polytope vertex (robust design)

    def at_vertex(self, v: int) -> "SampledPlant":
        """This plant with vertex ``v``'s sampled model (no vertices: ``v = 0`` is the plant)."""
        if not self.vertex_models:
            if v != 0:
                raise InputError(f"{self.name}: vertex", "0 (the plant has no vertices)", str(v))
            return self
        return SampledPlant(self.plant, self.vertex_models[v])

    @property
    def n_vertices(self) -> int:
        return len(self.vertex_models) or 1

    def balancing_units(self):
        """``(t, e)`` of :meth:`in_units` in which the sampled pair is balanced (the power-of-two
        scales of ``[A B; 0 0]``, :func:`coop.lyapunov.pair_scales`), or ``None`` where
        they are within :data:`coop.lyapunov.BALANCE_SPREAD` of each other (units comparable
        already: every plant of the thesis).

        Examples
        --------
        >>> import coop
        >>> p = coop.plant([[0.0, 1e6], [0.0, 0.0]], [[0.0], [1.0]], [[1.0, 0.0], [0.0, 0.0]],
        ...                [[0.0], [1.0]], [[1.0], [0.0]], "cart, x1 in um")
        >>> t, e = coop.network([p], h=0.1).plants[0].balancing_units()
        >>> float(t[0] / t[1])  # x1 in units 2^16 times larger
        65536.0
        """
        return lyapunov.pair_scales(self.model.A, self.model.B)

    def state_units(self) -> np.ndarray:
        """The scale of each augmented state ``[x; u]`` in which this plant's states are
        comparable (:meth:`balancing_units`; ones where they are already): dividing by it makes
        an energy ``x'x`` independent of the units the plant is written in."""
        units = self.balancing_units()
        return np.ones(self.n + self.m) if units is None else np.r_[units[0], units[1]]

    def in_units(self, t, e) -> "SampledPlant":
        """The same plant and cost with the states ``x = diag(t) x~`` and the inputs
        ``u = diag(e) u~`` (``A~ = T^-1 A T``, ``B~ = T^-1 B E``, ``C~ = C T``, ``D~ = D E``,
        ``H~ = T^-1 H``, sampled models alike: sampling commutes with the change of units).

        Examples
        --------
        >>> import coop
        >>> p = coop.plant([[0.0, 1.0], [0.0, 0.0]], [[0.0], [1.0]], [[1.0, 0.0], [0.0, 0.0]],
        ...                [[0.0], [1.0]], [[1.0], [0.0]], "cart")
        >>> sp = coop.network([p], h=0.1).plants[0].in_units([1e-3, 1.0], [1.0])  # x1 in mm
        >>> float(sp.plant.A[0, 1]), float(sp.plant.H[0, 0])
        (1000.0, 1000.0)
        """
        t, e = validation.scales("t", t, self.n), validation.scales("e", e, self.m)
        w = np.r_[t, e]

        def pair(A, B):
            return A / t[:, None] * t, B / t[:, None] * e

        def model(s: sampling.SampledModel) -> sampling.SampledModel:
            A, B = pair(s.A, s.B)
            return dataclasses.replace(s, A=A, B=B, C=s.C * t, D=s.D * e, Q=s.Q * np.outer(w, w))

        p = self.plant
        A, B = pair(p.A, p.B)
        vertices = tuple(pair(Av, Bv) for Av, Bv in p.vertices)
        plant = dataclasses.replace(
            p, A=A, B=B, C=p.C * t, D=p.D * e, H=p.H / t[:, None], vertices=vertices
        )
        return SampledPlant(plant, model(self.model), tuple(map(model, self.vertex_models)))

    @property
    def name(self) -> str:
        return self.plant.name

    @property
    def n(self) -> int:
        return self.plant.n

    @property
    def m(self) -> int:
        return self.plant.m

    @property
    def H_aug(self) -> np.ndarray:
        """``[H_i; 0]``: the augmented initial condition of eq. (4.13)."""
        return np.vstack([self.plant.H, np.zeros((self.m, self.plant.H.shape[1]))])

    def served(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(A, B, C, D)`` of eq. (4.14) with ``delta = 1`` (this plant is served)."""
        n, m, s = self.n, self.m, self.model
        A = np.zeros((n + m, n + m))
        A[:n, :n] = s.A
        B = np.vstack([s.B, np.eye(m)])
        C = np.hstack([s.C, np.zeros((s.C.shape[0], m))])
        return A, B, C, s.D

    def held(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(A, B, C, D)`` of eq. (4.14) with ``delta = 0`` (another plant is served)."""
        n, m, s = self.n, self.m, self.model
        A = np.block([[s.A, s.B], [np.zeros((m, n)), np.eye(m)]])
        B = np.zeros((n + m, m))
        C = np.hstack([s.C, s.D])
        return A, B, C, np.zeros_like(s.D)

    def closed_loop(
        self, L: np.ndarray, K: np.ndarray | None = None, served: bool = True
    ) -> tuple[np.ndarray, np.ndarray]:
        """``(A~, C~)`` of eqs. (4.15)-(4.17) for the gain ``[L K]``."""
        if not served:
            A, _, C, _ = self.held()
            return A, C
        K = np.zeros((self.m, self.m)) if K is None else K
        A, B, C, D = self.served()
        gain = np.hstack([L, K])
        return A + B @ gain, C + D @ gain


@dataclass(frozen=True)
class Network:
    """N sampled plants sharing one channel with period ``h``.

    Build one with :func:`network`, which samples each :class:`Plant` (eqs. 4.8-4.12) and checks
    that it is stabilisable. Constructed directly, a network checks that it holds plants sampled
    that way with its own ``h``, so that no unsampled plant gets in.

    Examples
    --------
    >>> import coop
    >>> p = coop.plant([[0.0]], [[1.0]], [[1.0], [0.0]], [[0.0], [1.0]], [[1.0]], "p")
    >>> net = coop.network([p], h=0.1)
    >>> coop.Network(net.plants, 0.1).N
    1
    >>> coop.Network((p,), 0.1)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    coop.errors.InputError: plants[0]: expected a plant sampled by coop.network ...
    """

    plants: tuple
    h: float

    def __post_init__(self):
        if not isinstance(self.plants, tuple) or not self.plants:
            raise InputError(
                "plants",
                "a non-empty tuple of sampled plants (use coop.network)",
                type(self.plants).__name__,
            )
        for i, sp in enumerate(self.plants):
            if not isinstance(sp, SampledPlant):
                raise InputError(
                    f"plants[{i}]",
                    "a plant sampled by coop.network (a SampledPlant)",
                    type(sp).__name__,
                )
            if not np.isclose(sp.model.h, self.h, rtol=1e-12, atol=0.0):
                raise InputError(
                    f"plants[{i}]", f"a plant sampled with h = {self.h:g}", f"h = {sp.model.h:g}"
                )

    @property
    def N(self) -> int:
        return len(self.plants)

    def state_units(self) -> np.ndarray:
        """:meth:`SampledPlant.state_units` of every plant, stacked as the closed loop's state
        ``[x_1; u_1; ...; x_N; u_N]``."""
        return np.concatenate([sp.state_units() for sp in self.plants])

    def pattern(self, sequence: Sequence[int], i: int) -> tuple[bool, ...]:
        """Plant ``i``'s service pattern over the sequence: ``True`` where it is served."""
        return tuple(j == i for j in sequence)


def base_pattern(pattern: tuple) -> tuple:
    """The shortest period of a pattern: ``(S h S h)`` -> ``(S h)``.

    A repeated pattern has its base pattern's value (Theorem 4.2 and periodic LQR alike: the
    repeated problem is the base problem run several times per period), so it is solved on the
    base, which is smaller and better conditioned (a pattern served once every four steps,
    written over eight, was seen to defeat Clarabel while its four-step base solves).

    Examples
    --------
    >>> from coop.cooperative.model import base_pattern
    >>> base_pattern((True, False, True, False)), base_pattern((True, True, False))
    ((True, False), (True, True, False))
    """
    kappa = len(pattern)
    for p in range(1, kappa + 1):
        if kappa % p == 0 and pattern == pattern[:p] * (kappa // p):
            return pattern[:p]
    return pattern


def _sample(p: Plant, A, B, h: float, where: str = "plant") -> sampling.SampledModel:
    """Eqs. (4.8)-(4.12) for one plant (or vertex); :class:`NumericalError` naming it when the
    matrix exponential over ``h`` overflows or does not converge."""
    if p.discrete:
        return sampling.already_sampled(A, B, p.C, p.D, h)
    size = float(np.linalg.norm(A, 2)) * h
    try:
        with np.errstate(all="ignore"):
            model = sampling.zoh_cost_preserving(A, B, p.C, p.D, h)
    except (ArithmeticError, ValueError, np.linalg.LinAlgError) as exc:
        raise NumericalError(
            f"{where}: sampling with h = {h:g}",
            f"the matrix exponential fails ({type(exc).__name__}; |A| h = {size:.3g})",
        ) from None
    if not all(np.all(np.isfinite(M)) for M in (model.A, model.B, model.Q)):
        raise NumericalError(
            f"{where}: sampling with h = {h:g}",
            f"the sampled model overflows (|A| h = {size:.3g})",
        )
    n = A.shape[0]
    R = model.Q[n:, n:]
    if np.linalg.eigvalsh((R + R.T) / 2).min() <= 1e-12 * max(
        1.0, float(np.linalg.norm(model.Q, 2))
    ):
        # (4.12)'s weight on u is only positive semidefinite: some input costs nothing, so the
        # optimal gain is unbounded (cheap control) and the Riccati and LMI solutions degenerate
        raise InputError(
            f"{where}.D",
            "a cost that weighs every input: D of full column rank, or a C "
            "that sees what each input does over a period (eq. 4.12's weight on u "
            "positive definite)",
            "an input that the cost does not weigh",
        )
    return model


def _sampling_keeps_controllability(A, h: float) -> bool:
    """Kalman-Ho-Narendra: sampling with ``h`` keeps a (continuous) stabilisable pair
    stabilisable unless two unstable eigenvalues with the same real part differ in imaginary
    part by a nonzero multiple of ``2 pi / h`` (pathological sampling). It tells a rank test that
    failed on the numbers' scale (a strongly unstable mode's huge sampled entries) from a mode
    that sampling really hides."""
    lam = [v for v in np.linalg.eigvals(A) if v.real >= -1e-12]
    for i, a in enumerate(lam):
        for b in lam[i + 1 :]:
            if abs(a.real - b.real) <= 1e-9 * (1 + abs(a)):
                k = (a.imag - b.imag) * h / (2 * np.pi)
                if abs(k) > 0.5 and abs(k - round(k)) < 1e-6:
                    return False
    return True


def network(plants: Sequence[Plant], h: Any) -> Network:
    """Sample every plant with period ``h``: the cost-preserving hold of eqs. (4.8)-(4.12).

    A discrete plant is used as given. A plant's polytope vertices, if any, are sampled the same
    way (``SampledPlant.vertex_models``).

    Parameters
    ----------
    plants : sequence of Plant
        The plants sharing the channel (:func:`plant`), two or more for a schedule to matter.
    h : float
        The sampling period [s], ``h > 0``.

    Returns
    -------
    Network
        The sampled plants with the matrices of eq. (4.14).

    Raises
    ------
    InputError
        If ``h <= 0``, a discrete plant's ``dt`` is not ``h``, or a plant (or a vertex) is not
        stabilisable: continuous ``(A, B)``, or the pair sampled with ``h`` (PBH test,
        :func:`coop.lyapunov.require_stabilisable`, of the pair balanced by
        :func:`coop.lyapunov.balanced`, so that states in mixed units are no obstacle). No
        schedule or gain could control it, and the error names the plant instead of an
        infeasible search. Also if a plant's ``H`` is zero (its cost is 0 for every gain).
    NumericalError
        If the matrix exponential over ``h`` overflows or does not converge, naming the plant;
        if the sampled pair is too badly scaled for the PBH test (``h`` far from the plant's
        time scale: the message says which way to move it); or if a pair's entries span more
        than :data:`coop.lyapunov.UNDECIDABLE_SPREAD` even balanced, where a failed test is no
        verdict on the model.

    Examples
    --------
    >>> import coop
    >>> p1 = coop.plant([[0.0]], [[1.0]], [[1.0], [0.0]], [[0.0], [1.0]], [[1.0]], "p1")
    >>> p2 = coop.plant([[0.5]], [[1.0]], [[1.0], [0.0]], [[0.0], [1.0]], [[1.0]], "p2")
    >>> net = coop.network([p1, p2], h=0.1)
    >>> net.N, net.h, net.plants[0].n + net.plants[0].m   # eta = [x; u[n-1]], eq. (4.13)
    (2, 0.1, 2)
    """
    h = validation.positive("h", h)
    if isinstance(plants, (str, bytes)) or not hasattr(plants, "__iter__"):
        raise InputError("plants", "a sequence of coop.Plant", type(plants).__name__)
    plants = list(plants)
    if not plants:
        raise InputError("plants", "at least one plant")
    for i, p in enumerate(plants):
        if not isinstance(p, Plant):
            raise InputError(
                f"plants[{i}]",
                "a coop.Plant (from coop.plant or Plant.from_statespace)",
                type(p).__name__,
            )
    sampled = []
    for i, p in enumerate(plants):
        where = f"plants[{i}] ({p.name})" if p.name else f"plants[{i}]"
        dt = p.dt
        if p.discrete and dt is not None and abs(dt - h) > 1e-12 * h:
            raise InputError(
                f"{where}: dt",
                f"the network's h = {h:g} s (a discrete plant is already sampled)",
                f"{dt:g} s",
            )
        with np.errstate(over="ignore"):
            h_energy = float(np.sum(p.H * p.H))
        if h_energy == 0:  # Tr(H' P H) = 0 for every gain: the SDP would have no objective
            raise InputError(
                f"{where}.H",
                "a disturbance direction that is not zero (with H = 0 the plant's cost is 0 "
                "whatever its gain, so Theorem 4.2 has nothing to design)",
                "all zeros",
            )
        if not np.isfinite(h_energy):  # every cost is a quadratic form in H: none is representable
            raise NumericalError(
                f"{where}.H",
                f"the cost scales as |H|^2, which overflows "
                f"(|H| = {np.abs(p.H).max():.3g}); rescale H",
            )
        if not p.discrete:
            lyapunov.require_stabilisable_in_any_units(f"{where}.(A, B)", p.A, p.B, discrete=False)
        sp = SampledPlant(
            p,
            _sample(p, p.A, p.B, h, where),
            tuple(
                _sample(p, Av, Bv, h, f"{where}.vertices[{v}]")
                for v, (Av, Bv) in enumerate(p.vertices)
            ),
        )
        label = "(A, B)" if p.discrete else "(A, B) sampled with h"
        models = [(where, sp.model, p.A, p.B)] + [
            (f"{where}.vertices[{v}]", m, Av, Bv)
            for v, (m, (Av, Bv)) in enumerate(zip(sp.vertex_models, p.vertices))
        ]
        for field, model, Ac, Bc in models:
            if p.discrete:
                lyapunov.require_stabilisable_in_any_units(
                    f"{field}.{label}", model.A, model.B, discrete=True
                )
                continue
            if field != where:
                lyapunov.require_stabilisable_in_any_units(
                    f"{field}.(A, B)", Ac, Bc, discrete=False
                )
            try:
                lyapunov.require_stabilisable_in_any_units(
                    f"{field}.{label}", model.A, model.B, discrete=True
                )
            except (InputError, NumericalError):
                if not _sampling_keeps_controllability(Ac, h):
                    raise  # pathological sampling: the pair really loses a mode
                # the continuous pair is stabilisable and the sampling is not pathological, so
                # the sampled pair is too: the rank test failed on the numbers' scale, the
                # period's against the plant's (the states' units are balanced out)
                norm = np.linalg.norm(lyapunov.balanced(Ac, Bc)[0], 2)
                scale = 1.0 / max(norm, 1e-300)  # the time scale [s], 1 / ||A||
                raise NumericalError(
                    f"{field}: sampling with h = {h:g}",
                    "the sampled model is too badly scaled to compute with (h is "
                    + ("long" if h > scale else "short")
                    + f" beside the plant's time scale 1/||A|| = {scale:.3g} s; a "
                    + ("shorter" if h > scale else "longer")
                    + " h is needed)",
                ) from None
        sampled.append(sp)
    return Network(tuple(sampled), h)
