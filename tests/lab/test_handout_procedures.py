"""The lab handout's procedures, tried on the virtual rigs (issue 22).

* Step test (kind: an identity of eq. 3.13, then a run on the virtual rig): a step of V held
  for T moves the car by Aeq V T / Beq before it stops, whatever its mass; the durations
  ``coop lab step-test`` prints keep the virtual cart (Coulomb friction, quantised encoder,
  with and without the added mass) inside +-0.35 m, and the car identification still fits them.
* Start (kind: a run on the virtual rig against a limit stated before the run): from the window
  ``coop lab start`` computes, the exported controller on the full virtual rig never reaches
  +-10 V and keeps the cart inside +-0.35 m; from the thesis's start it saturates (the problem
  the window solves).
* Measured cost (kind: an identity): the measured cost of the linear closed loop's own run from
  ``[H; 0]`` under the periodic rule is Corollary 4.1's cost (the sum of z'z with eq. 4.12's
  weights is the H2 cost); under the coordinator it does not exceed the bound of its start.
"""

import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from coop import spec as spec_io
from coop.cooperative import analysis as ca
from coop.cooperative import measured_cost, start_limits
from coop.cooperative.search import design
from coop.export import build, controller, render
from coop.identification import thesis_ip02
from coop.lab import closed_loop, step_test
from coop.lab.virtual_ip02 import VirtualIP02
from coop.plants import ip02
from coop.switched import rules, simulate

ROOT = Path(__file__).resolve().parents[2]
SPEC = ROOT / "data" / "specs" / "chapter4_experiment.yaml"
VOLTAGES = (2.5, 3.0, 3.5, 4.0)


def test_stopping_distance_does_not_depend_on_the_mass():
    p = ip02.parameter_set("identified")
    for mass in (0.0, 0.369, 1.0):
        M = p.Meq + mass
        V, T = 3.0, 0.4
        tau = M / p.Beq
        v_ss = p.Aeq * V / p.Beq
        x_T = v_ss * (T - tau * (1 - math.exp(-T / tau)))
        v_T = v_ss * (1 - math.exp(-T / tau))
        assert x_T + v_T * tau == pytest.approx(p.Aeq * V * T / p.Beq, rel=1e-12)


@pytest.mark.parametrize("start", ["centre", "end"])
def test_step_durations_keep_the_virtual_cart_on_the_track(start):
    p = ip02.parameter_set("identified")
    rows = step_test.step_durations(p, VOLTAGES, start=start)
    lab = VirtualIP02(p, seed=3)
    offset = -step_test.TRAVEL_LIMIT_M if start == "end" else 0.0
    for r in rows:
        assert r.duration_s > 0.3  # long enough to see the steady velocity
        for mass in (0.0, 0.369):
            log = lab.car_step(
                r.voltage_V, mass, pulse_s=r.duration_s, duration=r.duration_s + 3.0
            )
            x = offset + log["cart_position_m"]
            assert np.max(x) < step_test.TRAVEL_LIMIT_M, (start, r.voltage_V, mass)
            assert np.min(x) > -step_test.TRAVEL_LIMIT_M - 1e-3  # (from -0.35 m at the end)
            assert abs(x[-1] - x[-200]) < 1e-4  # it has stopped
            fit = thesis_ip02.fit_step(log["time_s"], log["cart_position_m"], log["voltage_V"])
            assert fit.tau == pytest.approx((p.Meq + mass) / p.Beq, rel=0.05)


def test_one_second_steps_would_pass_the_end_stop():
    """The handout's old procedure, for the record: 1 s at 3.5 V passes 0.4 m."""
    lab = VirtualIP02(ip02.parameter_set("identified"), seed=0)
    log = lab.car_step(3.5, 0.0, duration=1.25)
    assert np.max(log["cart_position_m"]) > 0.4


def test_an_added_mass_no_cart_carries_is_refused():
    """``--added-mass 1e6`` printed a time constant of 159,893 s. Expected: refused above ten
    times the cart's Meq (step_test.MAX_ADDED_MASS_FACTOR), naming the option; the IP02's own
    weight (0.369 kg, the handout's) and none are accepted."""
    from coop.errors import InputError

    p = ip02.parameter_set("identified")
    for mass in (0.0, 0.369, step_test.MAX_ADDED_MASS_FACTOR * p.Meq):
        step_test.step_durations(p, VOLTAGES, added_mass_kg=mass)
    with pytest.raises(InputError, match=r"added_mass_kg: expected at most 10 times"):
        step_test.step_durations(p, VOLTAGES, added_mass_kg=1e6)


@pytest.fixture(scope="module")
def rig():
    data = spec_io.load(SPEC)
    net = spec_io.network_spec(data)
    rigs = spec_io.rig(data, net)
    d = design(net, 4)
    return net, rigs, d


@pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler (cc)")
@pytest.mark.parametrize("scheduler", ["coordinator", "periodic"])
def test_start_window_needs_no_saturation_on_the_virtual_rig(rig, scheduler, tmp_path):
    net, rigs, d = rig
    window = start_limits.start_limit(
        net, d.gains, d.sequence, 0, rigs[0].u_max, scheduler=scheduler
    )
    ex = controller.from_design(net, rigs, d.sequence, d.gains, scheduler=scheduler)
    render.write(ex, "c", tmp_path)
    c = build.CController(tmp_path, [sp.n for sp in net.plants])
    theta_safe = window.safe_scale * net.plants[0].plant.H[1, 0]
    for theta0 in (theta_safe, -theta_safe):
        for seed in (0, 1):
            trial, log = closed_loop.run(
                c, 10.0, net.h, theta0=theta0, seed=seed
            )  # full rig, road on
            assert np.max(np.abs(log.u[0])) < 10.0, (theta0, seed)
            assert np.max(np.abs(trial.trajectory.x[0][:, 0])) < step_test.TRAVEL_LIMIT_M
            assert abs(trial.trajectory.x[0][-1, 1]) < np.deg2rad(2)
    # from the thesis's start the same controller saturates: the window is needed
    _, log = closed_loop.run(c, 2.0, net.h)
    assert np.max(np.abs(log.u[0])) == pytest.approx(10.0)


def test_suspension_window_keeps_the_force_within_its_limit(rig):
    """On the full virtual rig, a road square wave of the suspension's safe height leaves the
    15 N actuator unsaturated; the thesis's 0.02 m saturates it at the edges (what the handout
    says)."""
    net, rigs, d = rig
    window = start_limits.start_limit(net, d.gains, d.sequence, 1, rigs[1].u_max)
    pendulum = start_limits.start_limit(net, d.gains, d.sequence, 0, rigs[0].u_max)
    theta0 = pendulum.safe_scale * net.plants[0].plant.H[1, 0]
    law = controller.from_design(net, rigs, d.sequence, d.gains).library_law()
    for height, saturates in ((window.safe_scale, False), (0.02, True)):
        _, log = closed_loop.run(law, 10.0, net.h, theta0=theta0, road_amplitude=height)
        assert (np.max(np.abs(log.u[1])) >= 15.0 - 1e-12) == saturates, height


def _linear_run(net, d, rule_of, x0, steps=3000):
    system = ca.closed_loop_system(net, d.gains)
    an = ca.corollary_4_1(net, d.gains, d.sequence)
    tr = simulate.switched(system, rule_of(system, an), x0, steps)
    sizes = np.cumsum([0] + [sp.n + sp.m for sp in net.plants])
    x = [tr.x[:-1, a : a + sp.n] for a, sp in zip(sizes, net.plants)]
    u = [tr.x[1:, a + sp.n : b] for a, b, sp in zip(sizes[:-1], sizes[1:], net.plants)]
    return an, x, u


def test_measured_cost_of_the_periodic_impulse_run_is_the_guaranteed_cost(rig):
    net, _, d = rig
    x0 = np.concatenate([sp.H_aug[:, 0] for sp in net.plants])
    an, x, u = _linear_run(net, d, lambda s, a: rules.periodic(a.sequence, net.N), x0)
    got = measured_cost.measured_cost(net, x, u)
    assert got.total == pytest.approx(an.cost, rel=1e-9)
    assert got.plant_costs == pytest.approx(an.costs, rel=1e-9)
    assert measured_cost.bound_from_start(
        an, [sp.plant.H[:, 0] for sp in net.plants]
    ) == pytest.approx(an.cost, rel=1e-12)


def test_coordinator_never_exceeds_the_bound_of_its_start(rig):
    net, _, d = rig
    rng = np.random.default_rng(7)
    for _ in range(5):
        starts = [rng.standard_normal(sp.n) * np.abs(sp.plant.H[:, 0]).max() for sp in net.plants]
        x0 = np.concatenate(
            [np.concatenate([s, np.zeros(sp.m)]) for s, sp in zip(starts, net.plants)]
        )
        an, x, u = _linear_run(net, d, ca.coordinator, x0)
        got = measured_cost.measured_cost(net, x, u).total
        assert got <= measured_cost.bound_from_start(an, starts) * (1 + 1e-9)


def test_every_plants_window_at_once_is_each_plants_own(rig):
    net, rigs, d = rig
    together = start_limits.start_limits(net, d.gains, d.sequence, [r.u_max for r in rigs])
    for i, (r, w) in enumerate(zip(rigs, together)):
        alone = start_limits.start_limit(net, d.gains, d.sequence, i, r.u_max)
        assert w.scale_max == alone.scale_max and np.array_equal(w.peaks, alone.peaks)
