"""The Quanser IP02 cart-pendulum, thesis section 3.1.1.

Nonlinear model, eqs. (3.1)-(3.2), with ``theta = 0`` upright:

    (Mp + Meq) xc'' + Beq xc' - Mp lp cos(theta) theta'' + Mp lp sin(theta) theta'^2 = Aeq Vm
    (Mp lp^2 + Jp) theta'' + Bp theta' - Mp lp cos(theta) xc'' - Mp lp g sin(theta) = 0

Lumped constants from the motor and gear, eqs. (3.3)-(3.5); the linearisation
about the upright point, eqs. (3.6)-(3.10), with state ``[xc, theta, xc_dot,
theta_dot]`` and input ``Vm``. The parameter sets live in
``ip02_parameters.json`` beside this file, with units and sources.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, replace
from functools import lru_cache
from pathlib import Path

import numpy as np

from coop import validation
from coop.errors import InputError

__all__ = [
    "STATE",
    "VOLTAGE_LIMIT_V",
    "parameter_file",
    "IP02Parameters",
    "PARAMETER_SETS",
    "parameter_set",
    "LumpedConstants",
    "lumped_constants",
    "quanser_lumped_constants",
    "quanser_sheet_parameters",
    "medium_sheet_parameters",
    "accelerations",
    "nonlinear_rhs",
    "linearised",
    "pendulum_frequency",
    "pendulum_from_frequency",
]

STATE = ("xc [m]", "theta [rad]", "xc_dot [m/s]", "theta_dot [rad/s]")
#: The most the IP02's power module delivers to the motor [V], either way (the lab handout's
#: limit).
VOLTAGE_LIMIT_V = 10.0
_DATA = Path(__file__).with_name("ip02_parameters.json")


@lru_cache(maxsize=None)
def parameter_file() -> dict:
    """The parameter sets with units and provenance (``ip02_parameters.json``)."""
    return json.loads(_DATA.read_text())


@dataclass(frozen=True)
class IP02Parameters:
    """Parameters of eqs. (3.1)-(3.2). Units: kg, m, N/V, kg/s, N m s/rad, kg m^2, m/s^2.

    Examples
    --------
    >>> from coop.plants import ip02
    >>> p = ip02.parameter_set("identified")  # Tables 3.2-3.3
    >>> p.Mp, p.lp, p.name
    (0.23, 0.3302, 'identified')
    """

    Mp: float
    lp: float
    Jp: float
    Bp: float
    Meq: float
    Beq: float
    Aeq: float
    g: float = 9.81
    name: str = "custom"

    def __post_init__(self):
        for field in ("Mp", "lp", "Jp", "Bp", "Meq", "Beq", "Aeq", "g"):
            value = getattr(self, field)
            if not (isinstance(value, (int, float)) and math.isfinite(value)):
                raise InputError(field, "a finite number", repr(value))
            object.__setattr__(self, field, float(value))  # a numpy scalar becomes a float
        for field in ("lp", "Meq", "Aeq", "g"):
            if getattr(self, field) <= 0:
                raise InputError(field, "a value > 0", repr(getattr(self, field)))
        for field in ("Mp", "Jp", "Bp", "Beq"):
            if getattr(self, field) < 0:
                raise InputError(field, "a value >= 0", repr(getattr(self, field)))

    def with_(self, **changes) -> "IP02Parameters":
        """A copy with some parameters changed (e.g. ``Mp=0`` to decouple the cart, eq. 3.13)."""
        return replace(self, **changes)


#: The parameter sets :func:`parameter_set` knows.
PARAMETER_SETS = ("quanser", "identified", "quanser-sheet", "sheet-medium")


def parameter_set(name: str) -> IP02Parameters:
    """A named parameter set of eqs. (3.1)-(3.2).

    ``"quanser"`` is Table 3.4's first column as printed, ``"identified"`` Tables 3.2-3.3, and
    ``"quanser-sheet"`` the manufacturer's own constants through eqs. (3.3)-(3.5)
    (:func:`quanser_sheet_parameters`), which the thesis's Quanser column departs from.
    ``"sheet-medium"`` is the same sheet for another rig: the medium pendulum on the weighted
    cart, with ``eta_g = eta_m = 1`` (:func:`medium_sheet_parameters`; the real logs of
    ``data/real/ip02_dfki``).

    Examples
    --------
    >>> from coop.plants import ip02
    >>> p = ip02.parameter_set("identified")  # Tables 3.2-3.3
    >>> p.Meq, p.Aeq
    (1.157, 1.0274)
    >>> ip02.parameter_set("ip03")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    coop.errors.InputError: parameter_set: expected one of 'quanser', 'identified', ...
    """
    if name not in PARAMETER_SETS:
        raise InputError(
            "parameter_set", "one of " + ", ".join(map(repr, PARAMETER_SETS)), repr(name)
        )
    if name == "quanser-sheet":
        return quanser_sheet_parameters()
    if name == "sheet-medium":
        return medium_sheet_parameters()
    return IP02Parameters(name=name, **_values("common"), **_values(name))


@dataclass(frozen=True)
class LumpedConstants:
    """``Meq``, ``Beq - Bc`` and ``Aeq`` of eqs. (3.3)-(3.5).

    Examples
    --------
    >>> from coop.plants import ip02
    >>> round(ip02.quanser_lumped_constants().Meq, 4)
    1.0598
    """

    Meq: float
    Beq_motor: float
    Aeq: float


def lumped_constants(
    Mc: float,
    Jm: float,
    Kg: float,
    r_mp: float,
    Kt: float,
    Km: float,
    Rm: float,
    eta_g: float,
    eta_m: float,
    Bc: float = 0.0,
) -> LumpedConstants:
    """Eqs. (3.3)-(3.5): equivalent mass, viscous friction and actuation gain.

    ``Meq = Mc + eta_g Kg^2 Jm / r_mp^2`` (3.3),
    ``Beq = Bc + eta_m eta_g Kg^2 Kt Km / (r_mp^2 Rm)`` (3.4),
    ``Aeq = eta_m eta_g Kg Kt / (r_mp Rm)`` (3.5).

    Examples
    --------
    Without gearing (``Kg = 0``) the cart alone remains, and no force reaches it:

    >>> from coop.plants.ip02 import lumped_constants
    >>> lumped_constants(0.94, 3.9e-7, 0.0, 6.35e-3, 7.68e-3, 7.68e-3, 2.6, 0.9, 0.69, Bc=0.1)
    LumpedConstants(Meq=0.94, Beq_motor=0.1, Aeq=0.0)
    """
    Meq = Mc + eta_g * Kg**2 * Jm / r_mp**2
    Beq = Bc + eta_m * eta_g * Kg**2 * Kt * Km / (r_mp**2 * Rm)
    Aeq = eta_m * eta_g * Kg * Kt / (r_mp * Rm)
    return LumpedConstants(Meq, Beq, Aeq)


def quanser_lumped_constants() -> LumpedConstants:
    """Eqs. (3.3)-(3.5) evaluated with the Quanser motor and gear data.

    Examples
    --------
    >>> from coop.plants import ip02
    >>> c = ip02.quanser_lumped_constants()
    >>> round(c.Meq, 4), round(c.Aeq, 4)
    (1.0598, 1.0703)
    """
    mg = _values("motor_gear")
    return lumped_constants(**{k: mg[k] for k in _LUMPED})


def quanser_sheet_parameters() -> IP02Parameters:
    """The IP02 from the manufacturer's constants alone: eqs. (3.3)-(3.5) with the motor and gear
    data, the cart's viscous friction ``Bc`` added to the back-EMF damping of (3.4), and
    ``Jp = Mp Lp^2 / 12``. Compare with the thesis's Quanser column (:func:`parameter_set`).

    Examples
    --------
    >>> from coop.plants import ip02
    >>> ip02.quanser_sheet_parameters().name
    'quanser-sheet'
    """
    return _from_sheet(dict(_values("common"), **_values("quanser_sheet")), "quanser-sheet")


def medium_sheet_parameters() -> IP02Parameters:
    """The sheet's IP02 with the medium (12-inch) pendulum on the weighted cart and
    ``eta_g = eta_m = 1``, through eqs. (3.3)-(3.5) as :func:`quanser_sheet_parameters`.

    Examples
    --------
    >>> from coop.plants import ip02
    >>> ip02.medium_sheet_parameters().name
    'sheet-medium'
    """
    return _from_sheet(_values("medium_weighted_sheet"), "sheet-medium")


#: The motor and gear data that eqs. (3.3)-(3.5) take (:func:`lumped_constants`).
_LUMPED = ("Mc", "Jm", "Kg", "r_mp", "Kt", "Km", "Rm", "eta_g", "eta_m")


def _values(section: str) -> dict:
    """The values (without their units and sources) of one section of the parameter file."""
    return {k: v["value"] for k, v in parameter_file()[section].items()}


def _from_sheet(sheet: dict, name: str) -> IP02Parameters:
    """Eqs. (3.3)-(3.5) with the motor and gear data, overridden by ``sheet`` where it says
    (``Mc``, ``eta_g``, ``eta_m``), plus the sheet's pendulum and cart friction ``Bc``."""
    mg = dict(
        _values("motor_gear"), **{k: sheet[k] for k in ("Mc", "eta_g", "eta_m") if k in sheet}
    )
    lumped = lumped_constants(**{k: mg[k] for k in _LUMPED}, Bc=sheet["Bc"])
    return IP02Parameters(
        Mp=sheet["Mp"],
        lp=sheet["lp"],
        Jp=sheet["Jp"],
        Bp=sheet["Bp"],
        Meq=lumped.Meq,
        Beq=lumped.Beq_motor,
        Aeq=lumped.Aeq,
        g=sheet.get("g", 9.81),
        name=name,
    )


def accelerations(
    p: IP02Parameters, x: np.ndarray, force: float, pendulum_torque: float = 0.0
) -> tuple[float, float]:
    """``(xc'', theta'')`` from eqs. (3.1)-(3.2) for state ``x``.

    ``force`` is the cart force ``Aeq Vm`` plus any other force on the cart
    (e.g. Coulomb friction, negative); ``pendulum_torque`` is an extra torque
    on the pendulum. Solves the 2 x 2 mass matrix of the coupled equations.

    ``x`` may also be a ``(4, n)`` array of ``n`` states (with ``force`` and
    ``pendulum_torque`` scalars or length-``n`` arrays): the accelerations are then arrays, as
    the batched simulation of :mod:`coop.identification.cart_pendulum` needs. A scalar state
    takes the ``math`` functions, so the virtual lab's logs stay bit-for-bit reproducible.

    Examples
    --------
    At rest upright nothing moves; tilted, the pendulum falls and pushes the cart:

    >>> import numpy as np
    >>> from coop.plants import ip02
    >>> p = ip02.parameter_set("identified")  # Tables 3.2-3.3
    >>> [float(a) for a in ip02.accelerations(p, np.zeros(4), 0.0)]
    [0.0, 0.0]
    >>> [round(float(a), 4) for a in ip02.accelerations(p, np.array([0.0, 0.1, 0.0, 0.0]), 0.0)]
    [0.1382, 2.5365]
    """
    _, theta, v, omega = x
    if isinstance(theta, float):
        c, s = math.cos(theta), math.sin(theta)
    else:
        c, s = np.cos(theta), np.sin(theta)
    m11 = p.Mp + p.Meq
    m12 = -p.Mp * p.lp * c
    m22 = p.Mp * p.lp**2 + p.Jp
    r1 = force - p.Beq * v - p.Mp * p.lp * s * omega**2
    r2 = pendulum_torque - p.Bp * omega + p.Mp * p.lp * p.g * s
    det = m11 * m22 - m12 * m12
    return (m22 * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det


def nonlinear_rhs(p: IP02Parameters, x, Vm: float) -> np.ndarray:
    """State derivative of eqs. (3.1)-(3.2) for ``x = [xc, theta, xc_dot, theta_dot]``.

    Examples
    --------
    >>> import numpy as np
    >>> from coop.plants import ip02
    >>> p = ip02.parameter_set("identified")  # Tables 3.2-3.3
    >>> ip02.nonlinear_rhs(p, np.array([0.0, 0.1, 0.0, 0.0]), 0.0).round(4)
    array([0.    , 0.    , 0.1382, 2.5365])
    """
    a, alpha = accelerations(p, x, p.Aeq * Vm)
    return np.array([x[2], x[3], a, alpha])


def linearised(p: IP02Parameters) -> tuple[np.ndarray, np.ndarray]:
    """``(A, B)`` of eqs. (3.8)-(3.10), linearised about the upright point.

    ``JT = Meq (Mp lp^2 + Jp) + Jp Mp``; with the identified parameters this
    gives eq. (3.30).

    Examples
    --------
    Eq. (3.30) from the identified parameters (printed: ``A[3, 1] = 25.4435``, ``B[3] = 1.9212``):

    >>> from coop.plants import ip02
    >>> p = ip02.parameter_set("identified")  # Tables 3.2-3.3
    >>> A, B = ip02.linearised(p)
    >>> round(float(A[3, 1]), 2), round(float(B[3, 0]), 4)
    (25.44, 1.9212)
    """
    JT = p.Meq * (p.Mp * p.lp**2 + p.Jp) + p.Jp * p.Mp
    A = np.zeros((4, 4))
    A[0, 2] = A[1, 3] = 1.0
    A[2, 1] = p.Mp**2 * p.lp**2 * p.g / JT
    A[2, 2] = -p.Beq * (p.Mp * p.lp**2 + p.Jp) / JT
    A[2, 3] = -p.Bp * p.Mp * p.lp / JT
    A[3, 1] = p.Mp * p.lp * p.g * (p.Meq + p.Mp) / JT
    A[3, 2] = -p.Beq * p.Mp * p.lp / JT
    A[3, 3] = -p.Bp * (p.Meq + p.Mp) / JT
    B = p.Aeq / JT * np.array([[0.0], [0.0], [p.Mp * p.lp**2 + p.Jp], [p.Mp * p.lp]])
    return A, B


def pendulum_frequency(p: IP02Parameters) -> tuple[float, float]:
    """``(omega_n, xi)`` of the locked-cart pendulum, eq. (3.20).

    Examples
    --------
    >>> from coop.plants import ip02
    >>> p = ip02.parameter_set("identified")  # Tables 3.2-3.3
    >>> wn, xi = ip02.pendulum_frequency(p)
    >>> round(wn, 3), round(xi, 5)
    (4.72, 0.00276)
    """
    J = p.Mp * p.lp**2 + p.Jp
    wn = math.sqrt(p.Mp * p.lp * p.g / J)
    return wn, p.Bp / (2 * wn * J)


def pendulum_from_frequency(
    omega_n: float, xi: float, Mp: float, lp: float, g: float = 9.81
) -> tuple[float, float]:
    """``(Jp, Bp)`` from ``omega_n`` and ``xi``, eq. (3.29).

    Examples
    --------
    The inverse of :func:`pendulum_frequency` (a round trip):

    >>> from coop.plants import ip02
    >>> p = ip02.parameter_set("identified")  # Tables 3.2-3.3
    >>> Jp, Bp = ip02.pendulum_from_frequency(*ip02.pendulum_frequency(p), p.Mp, p.lp, p.g)
    >>> round(Jp, 6), round(Bp, 6)
    (0.008363, 0.00087)
    """
    omega_n = validation.positive("omega_n", omega_n)
    Jp = Mp * lp * g / omega_n**2 - Mp * lp**2
    Bp = 2 * xi * omega_n * (Mp * lp**2 + Jp)
    return Jp, Bp
