"""The section 4.2 virtual-lab experiment: road profile, sampled-data loop, hold pattern."""

import numpy as np
import pytest

from coop.lab import experiment
from coop.switched import rules
from coop.switched import simulate


def test_road_profile_and_filter():
    assert experiment.road_height(0.5) == 0.02 and experiment.road_height(2.5) == 0.0
    # F(s) = 2.5e5 s / (s + 500)^2: the filtered derivative of a unit step integrates to 1
    xf, dt, total = np.zeros(2), 1e-5, 0.0
    for _ in range(20000):
        xf = xf + dt * experiment.road_filter_rhs(xf, 1.0)
        total += dt * experiment.road_velocity(xf)
    assert total == pytest.approx(1.0, rel=1e-3)


def test_sampled_data_matches_discrete_model_for_linear_plant():
    """A linear plant under the ZOH: the sampled-data simulation equals x[n+1] = A_h x + B_h u."""
    from coop import sampling

    A = np.array([[0.0, 1.0], [-2.0, -0.3]])
    B = np.array([[0.0], [1.0]])
    m = sampling.zoh_cost_preserving(A, B, np.eye(2), np.zeros((2, 1)), 0.05)
    L = np.array([[-1.0, -0.5]])

    def decide(n, t, states):
        return 0, [L @ states[0]]

    tr = simulate.sampled_data(
        [lambda t, x, u: A @ x + B[:, 0] * u[0]], [[1.0, 0.0]], decide, 0.05, 40, 20
    )
    x = np.array([1.0, 0.0])
    for n in range(40):
        x = m.A @ x + m.B @ (L @ x)
    assert np.allclose(tr.x[0][-1], x, atol=1e-9)


def test_controller_holds_unserved_inputs():
    gains = [
        (np.array([[1.0, -2.0, 0.5, -0.3]]), np.zeros((1, 1))),
        (np.array([[10.0, -1.0, 2.0, 0.0]]), np.zeros((1, 1))),
    ]
    tr = experiment.run(gains, lambda: rules.periodic((0, 1, 1), 2), 0.5, seed=3).trajectory
    du = [np.diff(u[:, 0]) != 0 for u in tr.u]
    served = tr.sigma[1:]
    assert not np.any(du[0] & (served != 0)) and not np.any(du[1] & (served != 1))
    assert list(tr.sigma[:6]) == [0, 1, 1, 0, 1, 1]


def test_zero_gain_pendulum_falls():
    """Open loop, the nominal pendulum leaves the upright position (a sanity check of the
    model)."""
    zero = [(np.zeros((1, 4)), np.zeros((1, 1)))] * 2
    tr = experiment.run(
        zero,
        lambda: rules.periodic((0, 1), 2),
        1.0,
        sensors=experiment.Sensors.ideal(),
        friction=experiment.Friction.none(),
    ).trajectory
    assert abs(tr.x[0][-1, 1]) > abs(tr.x[0][0, 1]) * 3


def test_amplifier_saturates_the_pendulum_input():
    """The IP02's power module delivers at most 10 V: a gain that asks for far more gets exactly
    +-10 V, held while the other plant is served, while Actuators.none() passes it through."""
    big = [
        (np.array([[0.0, 1000.0, 0.0, 0.0]]), np.zeros((1, 1))),
        (np.zeros((1, 4)), np.zeros((1, 1))),
    ]
    rule = lambda: rules.periodic((0, 1), 2)  # noqa: E731
    kw = dict(sensors=experiment.Sensors.ideal(), friction=experiment.Friction.none())
    saturated = experiment.run(big, rule, 0.1, **kw).trajectory
    linear = experiment.run(big, rule, 0.1, actuators=experiment.Actuators.none(), **kw).trajectory
    # x0 has theta = -pi/18, so the first command is 1000 * (-0.1745) = -174.5 V
    assert linear.u[0][0, 0] == pytest.approx(-1000 * np.pi / 18)
    assert saturated.u[0][0, 0] == -10.0 and np.max(np.abs(saturated.u[0])) == 10.0
    assert saturated.u[0][1, 0] == -10.0  # held at the saturated value while plant 2 is served


def test_saturate_names_no_limit_as_none():
    from coop.lab.hardware import saturate

    assert np.array_equal(saturate([-20.0, 3.0, 20.0], 10.0), [-10.0, 3.0, 10.0])
    assert np.array_equal(saturate([-20.0, 20.0], None), [-20.0, 20.0])


def test_chassis_position_follows_the_filtered_road_at_rest():
    """With zero gains and no friction, the chassis oscillates about the road's new height: after
    the 0.02 m step (held for t < 2 s) the filtered road is 0.02 m (the filter's DC gain is 1),
    and the lightly damped z_s swings about it, so its mean over the second half is near 0.02 m."""
    zero = [(np.zeros((1, 4)), np.zeros((1, 1)))] * 2
    tr = experiment.run(
        zero,
        lambda: rules.periodic((0, 1), 2),
        1.9,
        sensors=experiment.Sensors.ideal(),
        friction=experiment.Friction.none(),
    ).trajectory
    zs = experiment.chassis_position(tr.x[1])
    assert zs[0] == 0.0
    assert experiment.filtered_road(tr.x[1])[-1] == pytest.approx(0.02, rel=1e-6)
    assert np.mean(zs[tr.t > 0.95]) == pytest.approx(0.02, rel=0.1)
