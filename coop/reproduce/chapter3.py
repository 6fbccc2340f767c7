"""Chapter 3 artefacts: Tables 3.2-3.4 from the (virtual-lab) logs, eqs. (3.30) and (3.33).

The logs in ``data/ip02`` are synthetic (see ``data/generate_ip02_logs.py``):
their ground truth *is* the thesis's identified parameter set, so matching
Tables 3.2-3.3 shows that the identification procedure recovers what
generated the data; it does not re-measure the thesis's rig. Point
``log_dir`` at real IP02 logs with the same columns to identify a real rig.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from coop.identification import thesis_ip02
from coop.identification import logs
from coop.plants import ip02, suspension
from coop.reproduce.published import data_dir, values

__all__ = [
    "AMPLITUDES",
    "default_log_dir",
    "car_fits",
    "Table32",
    "Table33",
    "LinearModel",
    "table_3_2",
    "table_3_3",
    "Table34Row",
    "table_3_4",
    "eq_3_30",
    "SuspensionModel",
    "eq_3_33",
]

AMPLITUDES = (2.5, 3.0, 3.5, 4.0)


def default_log_dir() -> Path:
    """``data/ip02``: the virtual-lab logs behind Tables 3.2 and 3.3.

    Examples
    --------
    >>> from coop.reproduce.chapter3 import default_log_dir
    >>> default_log_dir().name
    'ip02'
    """
    return data_dir() / "ip02"


def car_fits(log_dir: str | Path | None = None, fit_method: str = "least-squares"):
    """Step fits of the eight car logs: (without mass, with mass).

    Examples
    --------
    >>> from coop.reproduce.chapter3 import car_fits
    >>> without, with_mass = car_fits()
    >>> [f.file for f in without][:2]
    ['car_2.5V.csv', 'car_3.0V.csv']
    """
    log_dir = Path(log_dir) if log_dir else default_log_dir()
    fit = []
    for suffix in ("", "_mass"):
        runs = []
        for amp in AMPLITUDES:
            path = log_dir / f"car_{amp:.1f}V{suffix}.csv"
            runs.append(thesis_ip02.fit_step_log(path, fit_method, path.name))
        fit.append(tuple(runs))
    return fit[0], fit[1]


@dataclass(frozen=True)
class Table32:
    """Table 3.2 identified from the car logs: ``Aeq`` [N/V], ``Meq`` [kg], ``Beq`` [kg/s], the
    Coulomb force where the method estimates it, the step fits behind them, and the printed row.

    Examples
    --------
    See :func:`table_3_2`.
    """

    Aeq: float
    Meq: float
    Beq: float
    coulomb_N: float | None
    fit_method: str
    method: str
    runs: tuple  # thesis_ip02.StepFit: the four runs without the mass, then with
    published: dict  # Aeq_N_per_V, Meq_kg, Beq_kg_per_s

    def to_dict(self) -> dict:
        """The ``python -m coop reproduce table-3.2 --json`` object."""
        return {
            "Aeq": self.Aeq,
            "Meq": self.Meq,
            "Beq": self.Beq,
            "coulomb_N": self.coulomb_N,
            "fit_method": self.fit_method,
            "method": self.method,
            "runs": [
                {"file": r.file, "gain": r.gain, "tau": r.tau, "amplitude": r.amplitude}
                for r in self.runs
            ],
            "published": dict(self.published),
        }


@dataclass(frozen=True)
class Table33:
    """Table 3.3 identified from the free oscillation: ``xi``, ``omega_n`` [rad/s], ``Jp``
    [kg m^2], ``Bp`` [N m s/rad], the Coulomb torque where the method estimates it, and the
    printed row.

    Examples
    --------
    See :func:`table_3_3`.
    """

    xi: float
    omega_n: float
    Jp: float
    Bp: float
    coulomb_Nm: float | None
    n_extrema: int
    method: str
    published: dict

    def to_dict(self) -> dict:
        """The ``python -m coop reproduce table-3.3 --json`` object."""
        return {
            "xi": self.xi,
            "omega_n": self.omega_n,
            "Jp": self.Jp,
            "Bp": self.Bp,
            "coulomb_Nm": self.coulomb_Nm,
            "n_extrema": self.n_extrema,
            "method": self.method,
            "published": dict(self.published),
        }


@dataclass(frozen=True)
class LinearModel:
    """Eq. (3.30): the linearised ``A``, ``B`` (arrays), the printed matrices, and the relative
    difference of each entry that is printed non-zero (0 elsewhere).

    Examples
    --------
    See :func:`eq_3_30`.
    """

    A: np.ndarray
    B: np.ndarray
    published_A: np.ndarray
    published_B: np.ndarray
    relative_A: np.ndarray
    relative_B: np.ndarray

    def to_dict(self) -> dict:
        """The ``python -m coop reproduce eq-3.30 --json`` object (nested lists)."""
        return {
            "A": self.A.tolist(),
            "B": self.B.tolist(),
            "published": {"A": self.published_A.tolist(), "B": self.published_B.tolist()},
            "relative_difference": {"A": self.relative_A.tolist(), "B": self.relative_B.tolist()},
        }


def table_3_2(
    log_dir=None,
    fit_method: str = "least-squares",
    method: str = "coulomb",
    added_mass: float | None = None,
) -> Table32:
    """Table 3.2 (Aeq, Meq, Beq) identified from the car logs, with the published row.

    Examples
    --------
    Table 3.2 from the shipped virtual-lab logs (printed: Aeq 1.0274, Meq 1.1570):

    >>> from coop.reproduce.chapter3 import table_3_2
    >>> t = table_3_2()
    >>> round(t.Aeq, 3), round(t.Meq, 3)
    (1.027, 1.157)
    """
    pub = values()["chapter3_ip02"]["table_3_2_identified_car"]
    without, with_ = car_fits(log_dir, fit_method)
    mk = pub["added_mass_kg"] if added_mass is None else added_mass
    res = thesis_ip02.identify_car(without, with_, mk, method)
    return Table32(
        res.Aeq,
        res.Meq,
        res.Beq,
        res.coulomb_N,
        fit_method,
        method,
        tuple(without + with_),
        {k: pub[k] for k in ("Aeq_N_per_V", "Meq_kg", "Beq_kg_per_s")},
    )


def table_3_3(log_dir=None, method: str = "corrected", t_max: float | None = None) -> Table33:
    """Table 3.3 (xi, omega_n, Bp, Jp) identified from the free-oscillation log.

    Examples
    --------
    Table 3.3 from the shipped free-pendulum log (printed: omega_n 4.72 rad/s):

    >>> from coop.reproduce.chapter3 import table_3_3
    >>> round(table_3_3().omega_n, 2)
    4.72
    """
    pub = values()["chapter3_ip02"]
    log_dir = Path(log_dir) if log_dir else default_log_dir()
    df = logs.read(log_dir / "pendulum_free.csv", "pendulum")
    res = thesis_ip02.identify_pendulum(
        df.time_s.to_numpy(),
        df.pendulum_angle_rad.to_numpy(),
        pub["Mp_kg_inferred"],
        pub["lp_m_inferred"],
        pub["g"],
        method=method,
        t_max=t_max,
        name="pendulum_free.csv",
    )
    return Table33(
        res.xi,
        res.omega_n,
        res.Jp,
        res.Bp,
        res.coulomb_Nm,
        res.n_extrema,
        method,
        pub["table_3_3_identified_pendulum"],
    )


@dataclass(frozen=True)
class Table34Row:
    """One parameter of Table 3.4: Quanser's value, the identified one, the variation between
    them in %, and the printed row (``quanser``, ``identified``, ``variation_percent``).

    Examples
    --------
    See :func:`table_3_4`.
    """

    quanser: float
    identified: float
    variation_percent: float
    published: dict

    def to_dict(self) -> dict:
        return {
            "quanser": self.quanser,
            "identified": self.identified,
            "variation_percent": self.variation_percent,
            "published": self.published,
        }


def table_3_4(car: Table32 | None = None, pend: Table33 | None = None) -> dict[str, Table34Row]:
    """Table 3.4: Quanser values beside the identified ones, with the variation in %, one
    :class:`Table34Row` per parameter (``Aeq``, ``Beq``, ``Meq``, ``Bp``, ``Jp``).

    Examples
    --------
    >>> from coop.reproduce.chapter3 import table_3_4
    >>> row = table_3_4()["Aeq"]
    >>> row.quanser, row.published["identified"]  # Table 3.4's Aeq row as printed
    (1.0717, 1.0274)
    """
    car = car or table_3_2()
    pend = pend or table_3_3()
    quanser = ip02.parameter_set("quanser")
    pub = values()["chapter3_ip02"]["table_3_4_quanser_vs_identified"]
    identified = {"Aeq": car.Aeq, "Beq": car.Beq, "Meq": car.Meq, "Bp": pend.Bp, "Jp": pend.Jp}
    rows = {}
    for key, ident in identified.items():
        q = getattr(quanser, key)
        rows[key] = Table34Row(q, ident, 100 * (ident - q) / q, pub[key])
    return rows


def eq_3_30(params: ip02.IP02Parameters | None = None) -> LinearModel:
    """Eq. (3.30): the linearised A, B from a parameter set (default: identified), with the
    published matrices and the relative difference of each non-zero entry.

    Examples
    --------
    >>> from coop.reproduce.chapter3 import eq_3_30
    >>> m = eq_3_30()
    >>> round(float(m.A[3, 1]), 2), round(float(m.B[2, 0]), 4)  # printed: 25.4435, 0.8459
    (25.44, 0.8459)
    """
    params = params or ip02.parameter_set("identified")
    A, B = ip02.linearised(params)
    pub = values()["chapter3_ip02"]
    A_pub, B_pub = np.array(pub["eq_3_30_A"]), np.array(pub["eq_3_30_B"])
    return LinearModel(A, B, A_pub, B_pub, _rel(A, A_pub), _rel(B, B_pub))


@dataclass(frozen=True)
class SuspensionModel:
    """Eq. (3.33): the suspension's ``A``, ``B``, ``H`` (arrays) and the printed matrices.

    Examples
    --------
    See :func:`eq_3_33`.
    """

    A: np.ndarray
    B: np.ndarray
    H: np.ndarray
    published: dict  # A, B, H as printed (nested lists)

    def to_dict(self) -> dict:
        """The ``python -m coop reproduce eq-3.33 --json`` object (nested lists)."""
        return {
            "A": self.A.tolist(),
            "B": self.B.tolist(),
            "H": self.H.tolist(),
            "published": dict(self.published),
        }


def eq_3_33() -> SuspensionModel:
    """Eq. (3.33): the suspension's A, B, H from the parameters printed before it.

    Examples
    --------
    >>> from coop.reproduce.chapter3 import eq_3_33
    >>> eq_3_33().A[3].round(2).tolist()  # printed: 900, 7.50, -2300, -12.50
    [900.0, 7.5, -2300.0, -12.5]
    """
    A, B, H = suspension.matrices()
    pub = values()["chapter3_suspension"]
    return SuspensionModel(
        A, B, H, {"A": pub["eq_3_33_A"], "B": pub["eq_3_33_B"], "H": pub["eq_3_33_H"]}
    )


def _rel(X, X_pub):
    out = np.zeros_like(X)
    nz = X_pub != 0
    out[nz] = (X[nz] - X_pub[nz]) / np.abs(X_pub[nz])
    return out
