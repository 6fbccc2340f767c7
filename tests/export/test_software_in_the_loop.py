"""Software in the loop (issue 22): the exported C and Python controllers run against the virtual
lab for the section 4.2 experiment (both plants, h = 10 ms from the spec, 10 s), and their inputs
equal the library's own law (:meth:`ExportData.library_law`, which computes rule (4.21) from the
rule objects and a fresh Corollary 4.1, not from the exported tables).

Kind of evidence: an identity. One law, two independent implementations; the expected value is
the library's input at every step, and the tolerance is 1e-12 of that input's largest magnitude
over the run (round-off of sums taken in another order; nothing is fitted).

Two settings:
* closed loop with exact sensors: the library and the exported code each run their own loop
  (the plants see each one's inputs), so any difference would grow;
* the full virtual rig (quantised, noisy encoders, friction, amplifier limits): the exported
  code runs the loop and the library replays its measurements. A closed-loop comparison is not
  possible there, since a round-off difference of 1e-16 in a state can move a reading across an
  encoder count.
"""

import shutil
from pathlib import Path

import numpy as np
import pytest

from coop.cooperative.search import design
from coop.export import build, controller, render
from coop.lab import closed_loop, experiment
from coop.lab.rig_controller import RigPlant
from coop import spec as spec_io

ROOT = Path(__file__).resolve().parents[2]
SPEC = ROOT / "data" / "specs" / "chapter4_experiment.yaml"
TOL = 1e-12
HORIZON_S = 10.0

pytestmark = pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler (cc)")


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """The kappa = 4 design of the experiment's spec, exported for every scheduler, target and
    limit setting: ``{(scheduler, limited): (ExportData, {target: controller})}``."""
    data = spec_io.load(SPEC)
    net = spec_io.network_spec(data)
    rigs = spec_io.rig(data, net)
    assert net.h == 0.01  # the spec says h = 10 ms
    d = design(net, 4)
    out = {}
    for scheduler in ("coordinator", "periodic"):
        for limited in (True, False):
            these = rigs if limited else tuple(RigPlant(r.measurement, None) for r in rigs)
            ex = controller.from_design(net, these, d.sequence, d.gains, scheduler=scheduler)
            where = tmp_path_factory.mktemp(f"{scheduler}_{limited}")
            render.write(ex, "c", where)
            render.write(ex, "python", where)
            out[scheduler, limited] = (
                ex,
                {
                    "c": build.CController(where, [sp.n for sp in net.plants]),
                    "python": build.PythonController(where),
                },
                where,
            )
    return out


def _assert_same_inputs(ref, got):
    for i, (a, b) in enumerate(zip(ref, got)):
        scale = np.max(np.abs(a))
        assert scale > 0
        err = np.max(np.abs(a - b))
        assert err <= TOL * scale, f"plant {i + 1}: {err:.3g} against a peak of {scale:.3g}"


@pytest.mark.parametrize("target", ["c", "python"])
@pytest.mark.parametrize("limited", [True, False], ids=["saturating", "unlimited"])
@pytest.mark.parametrize("scheduler", ["coordinator", "periodic"])
def test_closed_loop_with_exact_sensors_matches_the_library(exported, scheduler, limited, target):
    ex, ctrls, _ = exported[scheduler, limited]
    kw = dict(
        horizon_s=HORIZON_S,
        h=ex.network.h,
        sensors=experiment.Sensors.ideal(),
        actuators=experiment.Actuators.none(),
    )
    _, ref = closed_loop.run(ex.library_law(), **kw)
    _, got = closed_loop.run(ctrls[target], **kw)
    assert np.array_equal(ref.sigma, got.sigma)
    _assert_same_inputs(ref.u, got.u)
    peak = np.max(np.abs(ref.u[0]))
    if limited:  # the +-10 V limit is reached from theta0 = -pi/18 (the design asks ~19 V)
        assert peak == pytest.approx(10.0)
    else:
        assert peak > 15.0


@pytest.mark.parametrize("target", ["c", "python"])
@pytest.mark.parametrize("scheduler", ["coordinator", "periodic"])
def test_full_virtual_rig_replayed_through_the_library(exported, scheduler, target):
    ex, ctrls, _ = exported[scheduler, True]
    _, got = closed_loop.run(ctrls[target], HORIZON_S, ex.network.h)  # every non-ideality on
    law = ex.library_law()
    law.reset()
    ref_u, ref_sigma = [], []
    for n in range(got.t.size):
        ref_u.append(law.step(np.concatenate([got.y[0][n], got.y[1][n]])))
        ref_sigma.append(law.sigma)
    ref_u = np.array(ref_u)
    assert np.array_equal(np.array(ref_sigma), got.sigma)
    _assert_same_inputs((ref_u[:, :1], ref_u[:, 1:]), got.u)
    assert np.max(np.abs(got.u[0])) == pytest.approx(10.0)  # the +-10 V limit is reached


def test_stack_and_operation_count_are_stated_and_bounded(exported, tmp_path):
    """The header's stack bound holds for the compiler's own report (-O0 and -O2); the
    operation count in the header is the one ``render.operations`` gives."""
    ex, _, where = exported["coordinator", True]
    header = (where / "coop_controller.h").read_text()
    ops = render.operations(ex)
    assert f"#define COOP_FLOPS_PER_STEP {ops['flops']}" in header
    bound = render.stack(ex)["bound"]
    assert f"#define COOP_STACK_BYTES {bound}" in header
    for level in ("-O0", "-O2"):
        copy = tmp_path / level
        shutil.copytree(where, copy, ignore=shutil.ignore_patterns("*.so", "*.su", "__pycache__"))
        build.compile_c(copy, optimise=level)
        assert build.stack_usage(copy) <= bound, level


def test_generated_c_needs_nothing_but_the_compiler(exported):
    """No dynamic memory, no includes beyond its own header (it does not even need <math.h>)."""
    _, _, where = exported["coordinator", True]
    src = (where / "coop_controller.c").read_text()
    assert "malloc" not in src and "free(" not in src
    includes = [line for line in src.splitlines() if line.startswith("#include")]
    assert includes == ['#include "coop_controller.h"']


@pytest.mark.parametrize("scheduler", ["coordinator", "periodic"])
def test_three_plants_one_with_two_inputs_match_the_library(scheduler, tmp_path):
    """Beyond the two-plant experiment: N = 3, the third plant with two inputs, a continuous
    double integrator and two stable plants, kappa = 3, full-state sensing without limits.
    Expected (an identity, as above): at each of 200 steps of arbitrary measurements (seeded
    normal draws, so every branch of rule (4.21) is exercised), both targets' inputs equal the
    library law's within 1e-12 of the run's peak, and they serve the same plant."""
    import yaml

    def plant(name, A, B, C, D):
        return {
            "name": name,
            "A": A,
            "B": B,
            "C": C,
            "D": D,
            "H": [[1.0]] + [[0.0]] * (len(A) - 1),
        }

    spec = {
        "h": 0.1,
        "plants": [
            plant("cart", [[0, 1], [0, 0]], [[0], [1]], [[1, 0], [0, 0]], [[0], [1]]),
            plant("lag", [[-1.0]], [[1.0]], [[1.0], [0.0]], [[0.0], [1.0]]),
            plant(
                "twin",
                [[0, 1], [-2, -0.5]],
                [[1, 0], [0, 1]],
                [[1, 0], [0, 1], [0, 0], [0, 0]],
                [[0, 0], [0, 0], [1, 0], [0, 1]],
            ),
        ],
    }
    path = tmp_path / "three.yaml"
    path.write_text(yaml.safe_dump(spec))
    data = spec_io.load(path)
    net = spec_io.network_spec(data)
    d = design(net, 3)
    ex = controller.from_design(
        net, spec_io.rig(data, net), d.sequence, d.gains, scheduler=scheduler
    )
    render.write(ex, "c", tmp_path)
    render.write(ex, "python", tmp_path)
    targets = [
        build.CController(tmp_path, [sp.n for sp in net.plants]),
        build.PythonController(tmp_path),
    ]
    law = ex.library_law()
    ys = np.random.default_rng(0).normal(size=(200, sum(law.sizes_y)))
    ref, got = [], [[] for _ in targets]
    for y in ys:
        ref.append(law.step(y))
        for out, target in zip(got, targets):
            out.append(target.step(y))
            assert target.sigma == law.sigma
    for out in got:
        _assert_same_inputs([np.array(ref)], [np.array(out)])
