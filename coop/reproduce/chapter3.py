"""Chapter 3 artefacts: Tables 3.2-3.4 from the (virtual-lab) logs, eqs. (3.30) and (3.33).

The logs in ``data/ip02`` are synthetic (see ``data/generate_ip02_logs.py``):
their ground truth *is* the thesis's identified parameter set, so matching
Tables 3.2-3.3 shows that the identification procedure recovers what
generated the data; it does not re-measure the thesis's rig. Point
``log_dir`` at real IP02 logs with the same columns to identify a real rig.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from coop.identification import ip02 as identification
from coop.identification import logs
from coop.plants import ip02, suspension
from coop.reproduce.published import data_dir, values

AMPLITUDES = (2.5, 3.0, 3.5, 4.0)


def default_log_dir() -> Path:
    return data_dir() / "ip02"


def car_fits(log_dir: str | Path | None = None, fit_method: str = "least-squares"):
    """Step fits of the eight car logs: (without mass, with mass)."""
    log_dir = Path(log_dir) if log_dir else default_log_dir()
    fit = []
    for suffix in ("", "_mass"):
        runs = []
        for amp in AMPLITUDES:
            path = log_dir / f"car_{amp:.1f}V{suffix}.csv"
            df = logs.read(path, "car")
            runs.append(identification.fit_step(df.time_s.to_numpy(), df.cart_position_m.to_numpy(),
                                                df.voltage_V.to_numpy(), fit_method, path.name))
        fit.append(tuple(runs))
    return fit[0], fit[1]


def table_3_2(log_dir=None, fit_method: str = "least-squares", method: str = "coulomb",
              added_mass: float | None = None) -> dict:
    """Table 3.2 (Aeq, Meq, Beq) identified from the car logs, with the published row."""
    pub = values()["chapter3_ip02"]["table_3_2_identified_car"]
    without, with_ = car_fits(log_dir, fit_method)
    mk = pub["added_mass_kg"] if added_mass is None else added_mass
    res = identification.identify_car(without, with_, mk, method)
    return {"Aeq": res.Aeq, "Meq": res.Meq, "Beq": res.Beq, "coulomb_N": res.coulomb_N,
            "fit_method": fit_method, "method": method,
            "runs": [{"file": r.file, "gain": r.gain, "tau": r.tau, "amplitude": r.amplitude}
                     for r in without + with_],
            "published": {k: pub[k] for k in ("Aeq_N_per_V", "Meq_kg", "Beq_kg_per_s")}}


def table_3_3(log_dir=None, method: str = "corrected", t_max: float | None = None) -> dict:
    """Table 3.3 (xi, omega_n, Bp, Jp) identified from the free-oscillation log."""
    pub = values()["chapter3_ip02"]
    log_dir = Path(log_dir) if log_dir else default_log_dir()
    df = logs.read(log_dir / "pendulum_free.csv", "pendulum")
    res = identification.identify_pendulum(df.time_s.to_numpy(), df.pendulum_angle_rad.to_numpy(),
                                           pub["Mp_kg_inferred"], pub["lp_m_inferred"], pub["g"],
                                           method=method, t_max=t_max, name="pendulum_free.csv")
    return {"xi": res.xi, "omega_n": res.omega_n, "Jp": res.Jp, "Bp": res.Bp,
            "coulomb_Nm": res.coulomb_Nm, "n_extrema": res.n_extrema, "method": method,
            "published": pub["table_3_3_identified_pendulum"]}


def table_3_4(car: dict | None = None, pend: dict | None = None) -> dict:
    """Table 3.4: Quanser values beside the identified ones, with the variation in %."""
    car = car or table_3_2()
    pend = pend or table_3_3()
    quanser = ip02.parameter_set("quanser")
    pub = values()["chapter3_ip02"]["table_3_4_quanser_vs_identified"]
    identified = {"Aeq": car["Aeq"], "Beq": car["Beq"], "Meq": car["Meq"], "Bp": pend["Bp"], "Jp": pend["Jp"]}
    rows = {}
    for key, ident in identified.items():
        q = getattr(quanser, key)
        rows[key] = {"quanser": q, "identified": ident, "variation_percent": 100 * (ident - q) / q,
                     "published": pub[key]}
    return rows


def eq_3_30(params: ip02.IP02Parameters | None = None) -> dict:
    """Eq. (3.30): the linearised A, B from a parameter set (default: identified), with the
    published matrices and the relative difference of each non-zero entry."""
    params = params or ip02.parameter_set("identified")
    A, B = ip02.linearised(params)
    pub = values()["chapter3_ip02"]
    A_pub, B_pub = np.array(pub["eq_3_30_A"]), np.array(pub["eq_3_30_B"])
    return {"A": A.tolist(), "B": B.tolist(), "published": {"A": A_pub.tolist(), "B": B_pub.tolist()},
            "relative_difference": {"A": _rel(A, A_pub).tolist(), "B": _rel(B, B_pub).tolist()}}


def eq_3_33() -> dict:
    """Eq. (3.33): the suspension's A, B, H from the parameters printed before it."""
    A, B, H = suspension.matrices()
    pub = values()["chapter3_suspension"]
    return {"A": A.tolist(), "B": B.tolist(), "H": H.tolist(),
            "published": {"A": pub["eq_3_33_A"], "B": pub["eq_3_33_B"], "H": pub["eq_3_33_H"]}}


def _rel(X, X_pub):
    out = np.zeros_like(X)
    nz = X_pub != 0
    out[nz] = (X[nz] - X_pub[nz]) / np.abs(X_pub[nz])
    return out
