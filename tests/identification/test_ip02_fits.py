"""Identification recovers known parameters from virtual-lab logs generated with parameters
other than the thesis's (eqs. 3.13-3.29)."""

import numpy as np
import pytest

from coop.errors import InputError
from coop.identification import thesis_ip02
from coop.lab.virtual_ip02 import LabConfig, VirtualIP02
from coop.plants import ip02

OTHER = ip02.IP02Parameters(
    Mp=0.127, lp=0.1778, Jp=1.2e-3, Bp=5e-4, Meq=0.9, Beq=5.0, Aeq=1.2, name="other"
)


def _car_runs(lab, amps, mass, fit):
    out = []
    for a in amps:
        d = lab.car_step(a, mass)
        out.append(thesis_ip02.fit_step(d["time_s"], d["cart_position_m"], d["voltage_V"], fit))
    return out


# The 63 % rule reads the steady state from the end of a record that the rail keeps short
# (about 3.5 time constants here), so it is looser than the least-squares fit.
@pytest.mark.parametrize("fit, tol", [("least-squares", 0.01), ("63%", 0.05)])
def test_car_recovers_other_parameters(fit, tol):
    lab = VirtualIP02(OTHER, LabConfig(cart_coulomb_N=0.2), seed=7)
    amps = (1.5, 2.0, 2.5)
    res = thesis_ip02.identify_car(
        _car_runs(lab, amps, 0.0, fit), _car_runs(lab, amps, 0.5, fit), 0.5, "coulomb"
    )
    assert res.Aeq == pytest.approx(OTHER.Aeq, rel=tol)
    assert res.Meq == pytest.approx(OTHER.Meq, rel=tol)
    assert res.Beq == pytest.approx(OTHER.Beq, rel=tol)
    assert res.coulomb_N == pytest.approx(0.2, rel=0.2)


def test_thesis_combination_exact_without_coulomb():
    lab = VirtualIP02(OTHER, LabConfig(cart_coulomb_N=0.0, noise_counts=0.0), seed=1)
    amps = (2.0, 3.0)
    res = thesis_ip02.identify_car(
        _car_runs(lab, amps, 0.0, "least-squares"),
        _car_runs(lab, amps, 0.5, "least-squares"),
        0.5,
        "thesis",
    )
    assert res.Aeq == pytest.approx(OTHER.Aeq, rel=2e-3)
    assert res.Beq == pytest.approx(OTHER.Beq, rel=2e-3)


def test_coulomb_biases_the_thesis_combination():
    lab = VirtualIP02(OTHER, LabConfig(cart_coulomb_N=0.3), seed=2)
    amps = (2.0, 3.0)
    wo, wi = _car_runs(lab, amps, 0.0, "least-squares"), _car_runs(lab, amps, 0.5, "least-squares")
    thesis = thesis_ip02.identify_car(wo, wi, 0.5, "thesis")
    coulomb = thesis_ip02.identify_car(wo, wi, 0.5, "coulomb")
    assert thesis.Aeq < OTHER.Aeq * 0.97  # biased low by Fc / (Aeq V)
    assert coulomb.Aeq == pytest.approx(OTHER.Aeq, rel=0.01)


def test_pendulum_recovers_other_parameters():
    lab = VirtualIP02(OTHER, LabConfig(pendulum_coulomb_Nm=2e-5), seed=3)
    d = lab.pendulum_free(0.5, 60.0)
    wn, xi = ip02.pendulum_frequency(OTHER)
    res = thesis_ip02.identify_pendulum(
        d["time_s"], d["pendulum_angle_rad"], OTHER.Mp, OTHER.lp, OTHER.g, method="corrected"
    )
    assert res.omega_n == pytest.approx(wn, rel=2e-3)
    assert res.Jp == pytest.approx(OTHER.Jp, rel=0.02)
    assert res.xi == pytest.approx(xi, rel=0.15)
    # the thesis's formulas read the large-amplitude period as a lower omega_n
    plain = thesis_ip02.identify_pendulum(
        d["time_s"], d["pendulum_angle_rad"], OTHER.Mp, OTHER.lp, OTHER.g, method="thesis"
    )
    assert plain.omega_n < res.omega_n


def test_pendulum_small_amplitude_thesis_formulas_exact():
    lab = VirtualIP02(
        OTHER, LabConfig(pendulum_coulomb_Nm=0.0, noise_counts=0.0, pendulum_count_rad=0.0), seed=0
    )
    d = lab.pendulum_free(0.02, 40.0)
    wn, xi = ip02.pendulum_frequency(OTHER)
    res = thesis_ip02.identify_pendulum(
        d["time_s"], d["pendulum_angle_rad"], OTHER.Mp, OTHER.lp, OTHER.g, method="thesis"
    )
    assert res.omega_n == pytest.approx(wn, rel=1e-4)
    assert res.xi == pytest.approx(xi, rel=1e-2)


def test_errors():
    t = np.linspace(0, 1, 100)
    with pytest.raises(InputError, match="voltage_V: expected a voltage step"):
        thesis_ip02.fit_step(t, t, np.zeros_like(t), name="flat.csv")
    with pytest.raises(InputError, match="^runs_without: expected"):
        thesis_ip02.identify_car([], [], 0.369, "thesis")
    with pytest.raises(InputError, match="an oscillation"):
        thesis_ip02.identify_pendulum(t, np.zeros_like(t), 0.2, 0.3)
    with pytest.raises(InputError, match="^added_mass: expected"):
        thesis_ip02.identify_car([], [], -1.0)


def test_a_t_max_that_leaves_no_swing_names_itself():
    """A decaying swing of period 1 s: t_max <= 0 is refused as t_max; t_max = 0.6 s keeps only
    the extremum at 0.25 s (the next is at 0.75 s), and the error says the 3 needed are missing
    before it (before: 'at least 3 extrema, got 0', naming the column alone)."""
    t = np.linspace(0, 10, 2001)
    a = 0.3 * np.exp(-0.1 * t) * np.cos(2 * np.pi * (t - 0.25))
    with pytest.raises(InputError, match=r"^t_max: expected a finite number > 0, got -1"):
        thesis_ip02.identify_pendulum(t, a, 0.2, 0.3, t_max=-1.0)
    with pytest.raises(InputError, match=r"3 extrema before t_max = 0.6 s, got 1"):
        thesis_ip02.identify_pendulum(t, a, 0.2, 0.3, t_max=0.6)
    assert thesis_ip02.identify_pendulum(t, a, 0.2, 0.2, t_max=5.0).n_extrema >= 3


@pytest.mark.parametrize("offset", [0.05, -0.02])
def test_the_corrected_pendulum_fit_ignores_where_the_encoder_was_zeroed(offset):
    """Round trip: the shipped virtual free oscillation with its angle shifted by a constant (a
    real encoder zeroed a little off the bottom). Expected: the corrected method's xi, omega_n
    and Jp move by under 0.1 % (before: a 0.05 rad shift made xi 25 times too large, silently).
    The thesis's method, eqs. (3.25) and (3.28) as printed, is left as it is."""
    from pathlib import Path

    from coop.identification import logs

    log = Path(__file__).resolve().parents[2] / "data" / "ip02" / "pendulum_free.csv"
    df = logs.read(log, "pendulum")
    t, a = df.time_s.to_numpy(), df.pendulum_angle_rad.to_numpy()
    plain = thesis_ip02.identify_pendulum(t, a, Mp=0.230, lp=0.3302)
    shifted = thesis_ip02.identify_pendulum(t, a + offset, Mp=0.230, lp=0.3302)
    for key in ("xi", "omega_n", "Jp"):
        assert getattr(shifted, key) == pytest.approx(getattr(plain, key), rel=1e-3), key


@pytest.mark.parametrize(
    "edit, hint",
    [
        (np.degrees, "(degrees or milliradians?)"),
        (lambda a: a + np.pi, "the angle from upright? subtract pi"),  # the rig's theta
        (lambda a: a % (2 * np.pi), "written in [0, 2 pi)? use [-pi, pi)"),
    ],
    ids=["degrees", "from upright", "wrapped to [0, 2 pi)"],
)
def test_a_free_swing_in_the_wrong_convention_is_named_for_the_likely_one(edit, hint):
    """The shipped virtual free oscillation written three ways a rig's logger writes angles.
    Expected: each refused in one line that names the column and the likely convention (the
    message guessed 'degrees or milliradians?' for all three)."""
    from pathlib import Path

    from coop.identification import logs

    log = Path(__file__).resolve().parents[2] / "data" / "ip02" / "pendulum_free.csv"
    df = logs.read(log, "pendulum")
    t, a = df.time_s.to_numpy(), df.pendulum_angle_rad.to_numpy()
    with pytest.raises(InputError, match="column pendulum_angle_rad") as exc:
        thesis_ip02.identify_pendulum(t, edit(a), Mp=0.230, lp=0.3302, name="free.csv")
    assert hint in str(exc.value) and "\n" not in str(exc.value)


def test_logs_timed_in_ms_are_refused_naming_the_time_column():
    """A free swing and car steps of the virtual lab whose time column is in ms (a logger's
    default) with nothing in the header to say so. Expected: the swing's Jp comes out about
    10^6 times too large (omega_n 1,000 times too small), above PLAUSIBLE_FACTOR times Mp lp^2
    (a uniform rod's Jp is Mp lp^2 / 3: the bound's source is the rod, not this code), refused
    naming the time column; the car's least-squares step fit (its tau 1,000 times too long,
    once outside the solver's fixed 100 s bound: 'numerical failure, Initial guess is outside of
    provided bounds') fits, and the car it gives is refused as implausible, naming the time
    column."""
    from coop.errors import ImplausibleModel

    lab = VirtualIP02(OTHER, LabConfig(), seed=3)
    d = lab.pendulum_free(0.2, 20.0)
    t, a = d["time_s"], d["pendulum_angle_rad"]
    good = thesis_ip02.identify_pendulum(t, a, OTHER.Mp, OTHER.lp)
    assert good.Jp < thesis_ip02.PLAUSIBLE_FACTOR * OTHER.Mp * OTHER.lp**2
    with pytest.raises(ImplausibleModel, match=r"Jp came out .*time column \(in s, not ms\)"):
        thesis_ip02.identify_pendulum(1000 * t, a, OTHER.Mp, OTHER.lp)
    runs = []
    for mass in (0.0, 0.5):
        fits = []
        for amp in (1.5, 2.5):
            s = lab.car_step(amp, mass)
            fits.append(
                thesis_ip02.fit_step(1000 * s["time_s"], s["cart_position_m"], s["voltage_V"])
            )
        runs.append(fits)
    with pytest.raises(ImplausibleModel, match="check the time and position columns' units"):
        thesis_ip02.identify_car(runs[0], runs[1], 0.5)
