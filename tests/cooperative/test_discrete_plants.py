"""Discrete-time plants (``discrete: true``) and disturbance matrices with several columns."""

import control
import numpy as np
import pytest
from scipy import linalg

import coop
from coop import spec


def _dare_cost(A, B, Q, R, H):
    # independent recomputation: scipy's DARE for x+ = A x + B u, cost sum x'Qx + u'Ru
    P = linalg.solve_discrete_are(A, B, Q, R)
    return float(np.trace(H.T @ P @ H))


def test_discrete_plant_served_every_step_costs_its_dare():
    # A with a negative real eigenvalue: no real continuous-time equivalent exists
    A = np.array([[-0.6, 0.3], [0.0, 1.2]])
    B = np.array([[0.0], [1.0]])
    C = np.vstack([np.eye(2), np.zeros((1, 2))])
    D = np.array([[0.0], [0.0], [0.5]])
    H = np.array([[1.0, 0.0], [0.2, 1.0]])  # two disturbance columns: their costs add up
    sys_ = control.ss(A, B, C, D, 0.05)
    net = coop.network([coop.Plant.from_statespace(sys_, H=H, name="d")], h=0.05)
    d = coop.design(net, 1)
    expected = _dare_cost(A, B, C.T @ C, D.T @ D, H)
    assert d.guaranteed_cost == pytest.approx(expected, rel=1e-6)
    assert d.certificate.verified


def test_network_refuses_a_discrete_plant_sampled_at_another_period():
    sys_ = control.ss([[0.5]], [[1.0]], [[1.0], [0.0]], [[0.0], [1.0]], 0.1)
    with pytest.raises(coop.InputError, match=r"dt: expected the network's h = 0.2"):
        coop.network([coop.Plant.from_statespace(sys_, H=[[1.0]])], h=0.2)


def test_spec_reads_discrete_and_refuses_a_non_boolean(tmp_path):
    good = {
        "h": 0.1,
        "plants": [
            {
                "A": [[-0.5]],
                "B": [[1.0]],
                "C": [[1.0], [0.0]],
                "D": [[0.0], [1.0]],
                "H": [[1.0]],
                "discrete": True,
            }
        ],
    }
    net = spec.network_spec(good)
    assert net.plants[0].plant.discrete
    np.testing.assert_array_equal(net.plants[0].model.A, [[-0.5]])  # not re-sampled
    bad = dict(good, plants=[dict(good["plants"][0], discrete="yes")])
    with pytest.raises(coop.InputError, match=r"plants\[0\].discrete"):
        spec.network_spec(bad)
