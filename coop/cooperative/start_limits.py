"""How far from rest a design can start without asking its actuators for more than their limits
(beyond the thesis: the start procedure of the lab handout).

Start plant ``i`` at ``x_i[0] = s d`` (a direction ``d``, by default its ``H_i``; the other
plants at rest, every held input zero) and run the linear closed loop (4.13) under the periodic
rule (4.4) or the coordinator (4.21). The other plants stay at rest, and both rules are then
invariant to the scale ``s`` (the coordinator compares quadratic forms of plant ``i``'s ``eta``
alone), so every input is proportional to ``s``: the largest start within the limits is
``s_max = min_k u_max,k / peak_k``, with ``peak_k`` the largest ``|u_k|`` of the run from ``d``.
The handout enables the controller only within :data:`MARGIN` of it (``safe_scale``): a start
held by hand is not at rest, and the rig's model is not exact.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from coop.cooperative import analysis as cooperative_analysis
from coop.cooperative.model import Network
from coop.errors import InputError
from coop.switched import rules, simulate

__all__ = ["MARGIN", "StartLimit", "start_limit", "start_limits"]

#: The fraction of the largest start that the lab handout allows.
MARGIN = 0.8


@dataclass(frozen=True)
class StartLimit:
    """The largest start of one plant along one direction.

    Attributes
    ----------
    plant : str
    direction : ndarray
        ``d``, the start per unit of ``s``.
    peaks : ndarray
        Per input, the largest ``|u_k|`` of the run from ``d``.
    scale_max : float
        The largest ``s`` with every ``|u_k| <= u_max,k`` (``inf`` if nothing is limited).
    steps : int

    Examples
    --------
    >>> from coop.cooperative.start_limits import start_limit
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> s = start_limit(net, d.gains, d.sequence, 0, [1.0])  # |u| <= 1 on plant 1
    >>> s.plant, round(s.scale_max, 4)  # the largest start along H_1 keeping |u| <= 1
    ('p1', 1.1017)
    """

    plant: str
    direction: np.ndarray
    peaks: np.ndarray
    scale_max: float
    steps: int

    @property
    def safe_scale(self) -> float:
        """:data:`MARGIN` times :attr:`scale_max`: the start the handout allows."""
        return MARGIN * self.scale_max

    def to_dict(self) -> dict:
        """The ``start`` entries of ``python -m coop lab start --json``."""
        finite = bool(np.isfinite(self.scale_max))
        return {
            "plant": self.plant,
            "direction": self.direction.tolist(),
            "peaks": self.peaks.tolist(),
            "scale_max": self.scale_max if finite else None,
            "safe_scale": self.safe_scale if finite else None,
            "safe_start": (self.safe_scale * self.direction).tolist() if finite else None,
            "margin": MARGIN,
            "steps": self.steps,
        }


def _loop(net: Network, gains: Sequence, sequence: Sequence[int], scheduler: str):
    """The closed loop (4.13) and its rule, built once for every plant's start."""
    if scheduler not in ("coordinator", "periodic"):
        raise InputError("scheduler", "'coordinator' or 'periodic'", repr(scheduler))
    system = cooperative_analysis.closed_loop_system(net, gains)
    an = cooperative_analysis.corollary_4_1(net, gains, sequence)
    rule = (
        cooperative_analysis.coordinator(system, an)
        if scheduler == "coordinator"
        else rules.periodic(an.sequence, net.N)
    )
    return system, rule


def _start(net: Network, system, rule, plant: int, u_max, direction, steps: int) -> StartLimit:
    if not 0 <= plant < net.N:
        raise InputError("plant", f"0..{net.N - 1}", repr(plant))
    sp = net.plants[plant]
    d = sp.plant.H[:, 0] if direction is None else np.asarray(direction, dtype=float).ravel()
    if d.shape != (sp.n,) or not np.all(np.isfinite(d)) or not np.any(d):
        raise InputError("direction", f"{sp.n} finite numbers, not all zero", repr(direction))
    limits = [None] * sp.m if u_max is None else list(u_max)
    if len(limits) != sp.m:
        raise InputError("u_max", f"{sp.m} limits", f"{len(limits)}")
    sizes = [q.n + q.m for q in net.plants]
    off = int(np.sum(sizes[:plant]))
    x0 = np.zeros(system.n)
    x0[off : off + sp.n] = d
    tr = simulate.switched(system, rule, x0, steps)
    u = tr.x[1:, off + sp.n : off + sp.n + sp.m]
    peaks = np.max(np.abs(u), axis=0)
    ratios = [lim / pk for lim, pk in zip(limits, peaks) if lim is not None and pk > 0]
    return StartLimit(sp.name, d, peaks, float(min(ratios)) if ratios else float("inf"), steps)


def start_limit(
    net: Network,
    gains: Sequence,
    sequence: Sequence[int],
    plant: int,
    u_max,
    *,
    direction=None,
    scheduler: str = "coordinator",
    steps: int = 2000,
) -> StartLimit:
    """:class:`StartLimit` of plant ``plant`` (0-based) with input limits ``u_max`` (one per
    input, ``None`` for unlimited) under ``scheduler`` (``"coordinator"`` or ``"periodic"``).

    Examples
    --------
    The limit scales inversely with the start: a peak input of 0.9077 per unit start allows
    1 / 0.9077 = 1.1017 units:

    >>> from coop.cooperative.start_limits import start_limit
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> s = start_limit(net, d.gains, d.sequence, 0, [1.0], scheduler="periodic")
    >>> round(float(s.peaks[0]) * s.scale_max, 6)
    1.0
    """
    system, rule = _loop(net, gains, sequence, scheduler)
    return _start(net, system, rule, plant, u_max, direction, steps)


def start_limits(
    net: Network,
    gains: Sequence,
    sequence: Sequence[int],
    u_max: Sequence,
    *,
    scheduler: str = "coordinator",
    steps: int = 2000,
) -> tuple:
    """:func:`start_limit` of every plant along its ``H_i`` (``u_max[i]``: plant ``i``'s limits),
    with the closed loop and Corollary 4.1 built once.

    Examples
    --------
    >>> from coop.cooperative.start_limits import start_limits
    >>> import coop
    >>> from coop.examples import two_integrators
    >>> net = two_integrators()
    >>> d = coop.design(net, 2)
    >>> [s.plant for s in start_limits(net, d.gains, d.sequence, [[1.0], [None]])]
    ['p1', 'p2']
    """
    if len(u_max) != net.N:
        raise InputError("u_max", f"one entry per plant ({net.N})", f"{len(u_max)}")
    system, rule = _loop(net, gains, sequence, scheduler)
    return tuple(_start(net, system, rule, i, lim, None, steps) for i, lim in enumerate(u_max))
