"""Recovering unpublished weights (coop.cooperative.weights) and the experiment's spec file."""

from pathlib import Path

import numpy as np
import pytest
import yaml

from coop.cooperative import model
from coop.cooperative import periodic_lqr, weights
from coop.plants import ip02

ROOT = Path(__file__).resolve().parents[2]


def test_held_lqr_gain_is_the_periodic_lqr_of_pattern_served_held():
    """The premise of the recovery: for [1 2] (served, held) the constant gain is the 2h-LQR
    gain."""
    A, B = ip02.linearised(ip02.parameter_set("identified"))
    C, D = weights.output_matrices([100.0, 1.0, 10.0, 0.1])
    sp = model.network([model.plant(A, B, C, D, np.ones((4, 1)), "p")], 0.01).plants[0]
    L_periodic = periodic_lqr.solve(sp, (True, False)).L[0]
    assert np.allclose(L_periodic, weights.held_lqr_gain(A, B, C, D, 0.02), rtol=1e-6, atol=1e-8)


def test_recover_known_weights(rng):
    A, B = ip02.linearised(ip02.parameter_set("identified"))
    q_true = np.array([300.0, 5.0, 20.0, 0.5])
    L = weights.held_lqr_gain(A, B, *weights.output_matrices(q_true), 0.02)
    fit = weights.recover(A, B, L, 0.02, starts=4, seed=1)
    assert fit.relative_residual < 1e-6
    assert np.allclose(fit.gain, L, rtol=1e-5)


def test_fit_scales_exact():
    M = np.array([[1.0, 2.0], [2.0, 1.0], [1.0, 1.0]])
    c, res = weights.fit_scales(M, M @ np.array([0.5, 3.0]))
    assert np.allclose(c, [0.5, 3.0]) and np.allclose(res, 0)


@pytest.mark.slow
def test_experiment_spec_matches_fresh_recovery():
    """data/specs/chapter4_experiment.yaml does what experiment_weights() recovers (no drift).

    The recovery determines the gains and the costs, not every weight: the pendulum's velocity
    weights are poorly identified (many values give the same gain), and a multi-start fit
    lands on different ones on different CPUs (seen: 0.0027 against 0.0074, with gains equal
    to 4e-8). So the plants must be equal entry-wise, and the weights must give the same 2h-LQR
    gains and the same Theorem 4.2 values at the fitted kappas. The values agree to the fit's
    reproducibility across CPUs, not to the solver's: the shipped file was written on one CPU,
    and on an AVX-512 EPYC the fresh fit's Theorem 4.2 costs differ from it by up to 4.3e-6
    relative (Clarabel's own settings change them by 3e-9 only), so 2e-5 is asked; a real drift
    of the recovery moves them by far more (Table 4.1's costs are printed to 1e-4)."""
    from coop.cooperative import codesign
    from coop.reproduce import chapter4

    ew = chapter4.experiment_weights()
    fresh = chapter4.experiment_spec(ew)
    shipped = yaml.safe_load((ROOT / "data" / "specs" / "chapter4_experiment.yaml").read_text())
    assert shipped["h"] == fresh["h"]
    for a, b in zip(shipped["plants"], fresh["plants"]):
        for key in ("A", "B", "H"):
            assert np.allclose(a[key], b[key], rtol=1e-12, atol=0), (a["name"], key)
        La, Lb = (
            weights.held_lqr_gain(*(np.array(p[k]) for k in "ABCD"), 2 * shipped["h"])
            for p in (a, b)
        )
        # the fit's own accuracy is 6e-5 of the published gains; agreement between fits, 1e-6
        assert np.allclose(La, Lb, rtol=1e-6, atol=1e-8), a["name"]
    nets = [
        model.network(
            [model.plant(*(np.array(p[k]) for k in "ABCDH"), p["name"]) for p in spec["plants"]],
            spec["h"],
        )
        for spec in (shipped, fresh)
    ]
    for _, seq, _ in ew.scale_rows:
        va, vb = (
            sum(
                codesign.theorem_4_2(sp, net.pattern(seq, i)).sdp_cost
                for i, sp in enumerate(net.plants)
            )
            for net in nets
        )
        assert va == pytest.approx(vb, rel=2e-5), seq


def test_a_scale_fitted_to_zero_is_refused_not_turned_into_a_plant_without_cost():
    """Published costs that the plants' unit costs fit best with plant 2 left out (non-negative
    least squares puts its scale at the bound 0): expected an ImplausibleModel naming plant 2,
    where a zero scale used to become C = D = 0 and, three calls later, an InputError about
    the spec's D that the user never wrote (chapter 5 at -p h 0.02)."""
    from coop.cooperative.weights import fit_scales
    from coop.errors import ImplausibleModel

    with pytest.raises(ImplausibleModel, match="plant 2's weights came out 0"):
        fit_scales(np.array([[1.0, 0.0], [0.0, 1.0]]), np.array([1.0, -1.0]))


def test_chapter_5_at_another_h_designs_the_weights_recovered_at_the_printed_h():
    """Chapter 5 at -p h 0.02 stopped: the weights were recovered at 0.02 s from gains and costs
    printed for 0.01 s, and no positive scale fitted. Expected: the recovery is always at the
    printed 0.01 s (an identity: the same weights, scales and continuous plants as at h = 0.01,
    entry for entry), only the design's network is sampled at 0.02 s, and it designs with a
    verified certificate at kappa = 4."""
    import coop
    from coop.reproduce import chapter4

    at, other = (
        chapter4.experiment_weights(starts=1),
        chapter4.experiment_weights(starts=1, h=0.02),
    )
    assert other.network.h == 0.02 and other.unit_network.h == at.unit_network.h == 0.01
    assert np.array_equal(other.scales, at.scales)
    for a, b in zip(at.network.plants, other.network.plants):
        for key in "ABCDH":
            assert np.array_equal(getattr(a.plant, key), getattr(b.plant, key)), key
    assert coop.design(other.network, 4).certificate.verified
    with pytest.raises(coop.InputError, match="^h: expected a finite number > 0, got -0.01"):
        chapter4.experiment_weights(starts=1, h=-0.01)
