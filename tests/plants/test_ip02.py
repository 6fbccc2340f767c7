"""IP02 models, eqs. (3.1)-(3.10) and (3.30): known-limit checks and the published matrices."""

import math

import numpy as np
import pytest
from scipy import integrate

from coop.errors import InputError
from coop.plants import ip02


@pytest.fixture(scope="module")
def p():
    return ip02.parameter_set("identified")


def test_eq_3_30_reproduced(p, thesis):
    A, B = ip02.linearised(p)
    A_pub = np.array(thesis["chapter3_ip02"]["eq_3_30_A"])
    B_pub = np.array(thesis["chapter3_ip02"]["eq_3_30_B"])
    for M, P in ((A, A_pub), (B, B_pub)):
        for i, j in zip(*np.nonzero(P)):
            rel = abs(M[i, j] / P[i, j] - 1)
            if (M is A) and (i, j) == (2, 3):
                # printed -0.0016 with two significant digits: the computed value rounds to it
                assert round(M[i, j], 4) == P[i, j]
            else:
                assert rel <= 5e-3, (i, j, M[i, j], P[i, j])


def test_zero_pendulum_mass_decouples_the_cart(p):
    """Eq. (3.13): with Mp = 0 the cart obeys Meq xc'' + Beq xc' = Aeq Vm, whatever theta does."""
    q = p.with_(Mp=0.0)
    for theta, omega in ((0.0, 0.0), (0.7, 3.0), (math.pi, -1.0)):
        x = [0.1, theta, 0.4, omega]
        dx = ip02.nonlinear_rhs(q, x, 2.0)
        assert dx[2] == pytest.approx((q.Aeq * 2.0 - q.Beq * 0.4) / q.Meq, rel=1e-12)


def test_small_angle_nonlinear_matches_linear(p):
    A, B = ip02.linearised(p)
    x0 = np.array([0.0, 1e-4, 0.0, 0.0])
    u = 1e-3

    def nl(t, x):
        return ip02.nonlinear_rhs(p, x, u)

    def lin(t, x):
        return A @ x + B[:, 0] * u

    T = 0.5
    a = integrate.solve_ivp(nl, (0, T), x0, rtol=1e-11, atol=1e-14).y[:, -1]
    b = integrate.solve_ivp(lin, (0, T), x0, rtol=1e-11, atol=1e-14).y[:, -1]
    assert np.allclose(a, b, rtol=1e-3, atol=1e-3 * np.abs(b).max())


def test_pendulum_frequency_roundtrip(p):
    wn, xi = ip02.pendulum_frequency(p)
    Jp, Bp = ip02.pendulum_from_frequency(wn, xi, p.Mp, p.lp, p.g)
    assert Jp == pytest.approx(p.Jp, rel=1e-12) and Bp == pytest.approx(p.Bp, rel=1e-12)


def test_jp_from_printed_omega_n_rounds_to_printed_jp(thesis):
    """Eq. (3.29) from Table 3.3's printed omega_n = 4.7201 and xi = 0.0028 (with the inferred
    Mp, lp) gives a Jp that rounds to the printed 0.0084 (half a unit: 5e-5). Source of both
    numbers: Table 3.3; the parameter file's Jp is *derived* from omega_n, so it is not used."""
    t33 = thesis["chapter3_ip02"]["table_3_3_identified_pendulum"]
    common = ip02.parameter_file()["common"]
    Jp, _ = ip02.pendulum_from_frequency(
        t33["omega_n_rad_per_s"],
        t33["xi"],
        common["Mp"]["value"],
        common["lp"]["value"],
        common["g"]["value"],
    )
    assert abs(Jp - t33["Jp_kg_m2"]) <= 5e-5


def test_quanser_aeq_from_motor_data(thesis):
    """Eq. (3.5) with the Quanser constants gives Table 3.4's Aeq to 0.2 % (the sheet's constants
    are printed to 2-3 digits, so no closer agreement can be asked for)."""
    assert ip02.quanser_lumped_constants().Aeq == pytest.approx(
        thesis["chapter3_ip02"]["table_3_4_quanser_vs_identified"]["Aeq"]["quanser"], rel=2e-3
    )


def test_parameter_validation():
    with pytest.raises(InputError, match="^Meq: expected a value > 0"):
        ip02.IP02Parameters(Mp=0.2, lp=0.3, Jp=0.01, Bp=0.0, Meq=0.0, Beq=1.0, Aeq=1.0)
    with pytest.raises(InputError, match="^Bp: expected a finite number"):
        ip02.IP02Parameters(Mp=0.2, lp=0.3, Jp=0.01, Bp=float("nan"), Meq=1.0, Beq=1.0, Aeq=1.0)
    with pytest.raises(InputError, match="parameter_set"):
        ip02.parameter_set("mine")


def test_quanser_sheet_set_departs_from_the_thesis_column():
    """The manufacturer-consistent set: Meq from eq. (3.3) is about 1.06 kg (not 1.2863) and Beq
    adds eq. (3.4)'s back-EMF damping (about 4.8 kg/s) to the sheet's viscous 5.4 kg/s.
    Expected values worked by hand from the sheet's constants in ip02_parameters.json."""
    sheet = ip02.parameter_set("quanser-sheet")
    Kg, Jm, r, Kt, Rm = 3.71, 3.9e-7, 0.00635, 0.00767, 2.6
    assert sheet.Meq == pytest.approx(0.94 + 0.9 * Kg**2 * Jm / r**2, rel=1e-12)
    assert sheet.Beq == pytest.approx(5.4 + 0.69 * 0.9 * Kg**2 * Kt * Kt / (r**2 * Rm), rel=1e-12)
    assert 1.05 < sheet.Meq < 1.07 and 10.1 < sheet.Beq < 10.3
    with pytest.raises(InputError, match="parameter_set"):
        ip02.parameter_set("sheet")
