"""The Quanser active suspension, thesis section 3.2 (eqs. 3.31-3.33).

State ``x = [zs - zus, zs_dot, zus - zr, zus_dot]``, input ``u = Fc`` [N],
disturbance ``w = zr_dot`` [m/s] (road velocity).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["STATE", "SuspensionParameters", "matrices"]

STATE = ("zs - zus [m]", "zs_dot [m/s]", "zus - zr [m]", "zus_dot [m/s]")


@dataclass(frozen=True)
class SuspensionParameters:
    """Parameters of Table 3.5, values from the Quanser manual (QUANSER, 2012a), as printed
    before eq. (3.33).

    Examples
    --------
    >>> from coop.plants.suspension import SuspensionParameters
    >>> SuspensionParameters().Ks  # N/m
    900.0
    """

    Ms: float = 2.45  # sprung mass [kg]
    Mus: float = 1.0  # unsprung mass [kg]
    Ks: float = 900.0  # suspension stiffness [N/m]
    Kus: float = 2300.0  # tyre stiffness [N/m]
    Bs: float = 7.5  # suspension damping [N s/m]
    Bus: float = 5.0  # tyre damping [N s/m]

    def __post_init__(self):
        for name in self.__dataclass_fields__:  # a numpy scalar (a fit's) becomes a float
            value = getattr(self, name)
            if isinstance(value, (int, float, np.floating)) and not isinstance(value, bool):
                object.__setattr__(self, name, float(value))


def matrices(
    p: SuspensionParameters = SuspensionParameters(),
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(A, B, H)`` of eq. (3.32); with the default parameters, eq. (3.33).

    Examples
    --------
    Eq. (3.33) (printed row 2: ``-367.35, -3.06, 0, 3.06``):

    >>> from coop.plants.suspension import matrices
    >>> A, B, H = matrices()
    >>> A[1].round(2).tolist(), A.shape, B.shape, H.shape
    ([-367.35, -3.06, 0.0, 3.06], (4, 4), (4, 1), (4, 1))
    """
    A = np.array(
        [
            [0.0, 1.0, 0.0, -1.0],
            [-p.Ks / p.Ms, -p.Bs / p.Ms, 0.0, p.Bs / p.Ms],
            [0.0, 0.0, 0.0, 1.0],
            [p.Ks / p.Mus, p.Bs / p.Mus, -p.Kus / p.Mus, -(p.Bs + p.Bus) / p.Mus],
        ]
    )
    B = np.array([[0.0], [1.0 / p.Ms], [0.0], [-1.0 / p.Mus]])
    H = np.array([[0.0], [0.0], [-1.0], [p.Bus / p.Mus]])
    return A, B, H
