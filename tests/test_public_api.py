"""The public API: `import coop` is enough to design for your own plants, with python-control
in."""

import inspect
import json
import subprocess
import sys
from pathlib import Path

import control
import numpy as np
import pytest
import yaml

import coop

ROOT = Path(__file__).resolve().parents[1]
SPEC = ROOT / "data" / "specs" / "chapter4_academic.yaml"


def test_every_public_name_is_documented():
    for name in coop.__all__:
        obj = getattr(coop, name)
        assert inspect.getdoc(obj), f"coop.{name} has no docstring"


def test_every_module_declares_its_public_names_and_documents_them():
    """Issue 11: an ``__all__`` in every module with public names; each name exists, and each
    public function and class has a docstring (constants are described where they are set)."""
    import importlib
    import pkgutil

    undeclared, missing, undocumented = [], [], []
    for info in pkgutil.walk_packages(coop.__path__, "coop."):
        if info.name == "coop.__main__":
            continue
        module = importlib.import_module(info.name)
        own = [
            n
            for n, v in vars(module).items()
            if not n.startswith("_")
            and (inspect.isfunction(v) or inspect.isclass(v))
            and v.__module__ == info.name
        ]
        if own and not hasattr(module, "__all__"):
            undeclared.append(info.name)
        for name in getattr(module, "__all__", ()):
            if not hasattr(module, name):
                missing.append(f"{info.name}.{name}")
            elif inspect.isroutine(obj := getattr(module, name)) or inspect.isclass(obj):
                doc = (
                    obj.__doc__ or ""
                )  # a dataclass without one gets "Name(fields)": not a docstring
                if not doc.strip() or doc.startswith(f"{obj.__name__}("):
                    undocumented.append(f"{info.name}.{name}")
    assert not undeclared, f"modules without __all__: {undeclared}"
    assert not missing, f"names in __all__ that do not exist: {missing}"
    assert not undocumented, "public names without a docstring:\n" + "\n".join(undocumented)


def test_design_from_statespace_matches_the_cli_on_the_same_spec():
    """The issue's example: the same plants through python-control and through the spec file
    give the same sequence and cost (the CLI is the reference, run as a separate process)."""
    spec = yaml.safe_load(SPEC.read_text())
    plants = [
        coop.Plant.from_statespace(
            control.ss(p["A"], p["B"], p["C"], p["D"]), H=p["H"], name=p["name"]
        )
        for p in spec["plants"]
    ]
    d = coop.design(coop.network(plants, h=spec["h"]), kappa=4)
    assert d.certificate.verified
    res = subprocess.run(
        [sys.executable, "-m", "coop", "design", str(SPEC), "--kappa", "4", "--json"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=600,
    )
    assert res.returncode == 0, res.stderr
    cli = json.loads(res.stdout)
    assert coop.one_based(d.sequence) == cli["sequence"]
    assert d.guaranteed_cost == pytest.approx(cli["guaranteed_cost"], rel=1e-9)
    assert d.to_dict()["sequence"] == cli["sequence"]
    assert set(cli) <= set(d.to_dict()) | {"search"}


def test_design_over_a_range_and_both_engines_agree():
    net = coop.network(
        [
            coop.plant(
                [[0.0, 1.0], [0.0, 0.0]],
                [[0.0], [1.0]],
                np.eye(2)[:, :2].tolist() + [[0, 0]],
                [[0.0], [0.0], [1.0]],
                [[1.0], [0.0]],
                "a",
            ),
            coop.plant([[-0.5]], [[1.0]], [[1.0], [0.0]], [[0.0], [1.0]], [[1.0]], "b"),
        ],
        h=0.1,
    )
    fast = coop.design(net, range(2, 5))
    full = coop.design(net, range(2, 5), engine="exhaustive")
    assert fast.sequence == full.sequence and fast.kappa == full.kappa
    assert fast.sdp_cost == pytest.approx(full.sdp_cost, rel=1e-6)
    frame = full.to_frame()
    assert len(frame) == 4 + 8 + 16 and {"sequence", "theorem_4_2", "periodic_lqr"} <= set(
        frame.columns
    )
    assert fast.certified_optimum and not fast.partial


def test_from_statespace_takes_discrete_plants_and_refuses_non_statespace():
    # a discrete plant is used as given (issue: discrete plants); its D must weigh the input
    p = coop.Plant.from_statespace(
        control.ss([[0.5]], [[1.0]], [[1.0], [0.0]], [[0.0], [1.0]], 0.1), H=[[1.0]], name="d"
    )
    assert p.discrete and p.dt == 0.1
    with pytest.raises(coop.InputError, match="d.D"):
        coop.Plant.from_statespace(
            control.ss([[0.5]], [[1.0]], [[1.0]], [[0.0]], 0.1), H=[[1.0]], name="d"
        )
    with pytest.raises(coop.InputError, match="control.StateSpace"):
        coop.Plant.from_statespace(np.eye(2), H=[[1.0], [0.0]])


def test_design_refuses_bad_engine_and_kappa():
    net = coop.network(
        [coop.plant([[-1.0]], [[1.0]], [[1.0], [0.0]], [[0.0], [1.0]], [[1.0]], "x")], h=0.1
    )
    with pytest.raises(coop.InputError, match="engine"):
        coop.design(net, 2, engine="quick")
    with pytest.raises(coop.InputError, match="kappa"):
        coop.design(net, 0)
    # a float period, alone or in a list, is named as such (it used to raise a bare TypeError)
    with pytest.raises(coop.InputError, match=r"kappa: expected an integer >= 1 or an iterable"):
        coop.design(net, 2.5)
    with pytest.raises(coop.InputError, match=r"kappa: expected an integer >= 1, got 2.5"):
        coop.design(net, [2, 2.5])


def test_network_refuses_an_unstabilisable_plant_and_names_it():
    # x2' = 2 x2 with B = [1; 0]: the mode at 2 cannot be moved (PBH), so no schedule or gain can
    # control it; the library says which plant, instead of an infeasible search (issue: bad input)
    C, D, H = [[1, 0], [0, 1], [0, 0]], [[0], [0], [1]], [[1], [0]]
    good = coop.plant([[0, 1], [0, 0]], [[0], [1]], C, D, H, "cart")
    bad = coop.plant([[1, 0], [0, 2]], [[1], [0]], C, D, H, "stuck")
    with pytest.raises(
        coop.InputError, match=r"plants\[1\] \(stuck\)\.\(A, B\): expected a stabilisable"
    ):
        coop.network([good, bad], h=0.2)
    # a vertex is checked too
    corner = coop.plant(
        [[0, 1], [0, 0]], [[0], [1]], C, D, H, "robust", vertices=[([[1, 0], [0, 2]], [[1], [0]])]
    )
    with pytest.raises(coop.InputError, match=r"plants\[0\] \(robust\)\.vertices\[0\]"):
        coop.network([corner], h=0.2)


def test_h2_norm_accepts_a_statespace():
    sys_ = control.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]])
    # ||1/(s+1)||_2^2 = 1/2, worked by hand
    assert coop.h2_norm(sys_) == pytest.approx(np.sqrt(0.5), rel=1e-12)


def test_switched_system_from_statespaces_equals_the_matrix_form():
    from coop.examples import chapter2_example
    from coop.switched.system import SwitchedSystem

    ref = chapter2_example()
    pub = __import__("json").loads((ROOT / "data" / "thesis-values.json").read_text())[
        "chapter2_example"
    ]
    systems = [control.ss(pub[f"Ac{i}"], pub["H"], pub[f"C{i}"], [[0.0]]) for i in (1, 2)]
    sw = SwitchedSystem.from_statespaces(systems, h=pub["h"])
    for a, b in zip(sw.A, ref.A):
        assert np.allclose(a, b, rtol=1e-12, atol=1e-14)
    with pytest.raises(coop.InputError, match="h"):
        SwitchedSystem.from_statespaces(systems)
    with pytest.raises(coop.InputError, match=r"systems\[1\].D"):
        SwitchedSystem.from_statespaces([control.ss([[0.5]], [[1.0]], [[1.0]], [[1.0]], 0.1)])


def test_certify_checks_its_arguments():
    from coop.cooperative import dp
    from coop.examples import chapter4_academic_example

    net = chapter4_academic_example()
    found = dp.search(net, 2)
    assert coop.certify(net, found.sequence, found.plants).verified
    with pytest.raises(
        coop.InputError,
        match=r"plants: expected one Theorem 4.2 PlantDesign per plant \(2\), got 1",
    ):
        coop.certify(net, found.sequence, found.plants[:1])
    with pytest.raises(coop.InputError, match=r"sequence: expected indices in 0..1, got 3"):
        coop.certify(net, (0, 3), found.plants)


def test_a_wrong_kind_of_argument_is_named_not_a_type_error():
    """A user's slips at the public API, each expected to be one InputError naming the argument
    (they were TypeErrors from inside): gains that are not a list of pairs for
    corollary_4_1, and a spec already read (a dict) for load_network and load_switched."""
    from coop.examples import two_integrators

    net = two_integrators()
    for gains, got in ((None, "NoneType"), (3, "int")):
        with pytest.raises(
            coop.InputError, match=rf"^gains: expected one \(L, K\) per plant \(2\), got {got}$"
        ):
            coop.corollary_4_1(net, gains, [0, 1])
    with pytest.raises(coop.InputError, match=r"^plants\[0\]: expected a pair \(L, K\)"):
        coop.corollary_4_1(net, [np.zeros((1, 2)), np.zeros((1, 2))], [0, 1])
    for load in (coop.load_network, coop.load_switched):
        with pytest.raises(
            coop.InputError, match=r"^SPEC: expected the path of a YAML or JSON file .* got dict$"
        ):
            load({"h": 0.2, "plants": []})
