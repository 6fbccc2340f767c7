"""The command-line contract: ``python -m coop switched`` and ``reproduce table-2.1``."""

import json
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import coop_in_process

ROOT = Path(__file__).resolve().parents[2]
SPEC = ROOT / "data" / "specs" / "chapter2_example.yaml"


run = coop_in_process  # the command line's results and errors, without a process each


def test_switched_json_contract(thesis):
    res = run("switched", str(SPEC), "--kappa", "2-3", "--metzler-step", "0.5", "--json")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert (
        set(out) == {"results", "metzler", "partial"} and out["partial"] is False
    )  # keys are only added
    assert [r["kappa"] for r in out["results"]] == [2, 3]
    for r in out["results"]:
        assert {
            "kappa",
            "guaranteed_cost",
            "sequence",
            "periodic_cost",
            "state_dependent_cost",
        } <= set(r)
        assert all(isinstance(i, int) and i >= 1 for i in r["sequence"])  # 1-based
    table = thesis["chapter2_example"]["table_2_1"]
    assert out["results"][0]["guaranteed_cost"] == pytest.approx(
        table["guaranteed_cost_cor_2_1"][0], rel=1e-3
    )
    assert {"guaranteed_cost", "Pi"} <= set(out["metzler"])


def test_switched_without_metzler_has_no_key():
    res = run("switched", str(SPEC), "--kappa", "2", "--json")
    assert res.returncode == 0, res.stderr
    assert "metzler" not in json.loads(res.stdout)


def test_a_sweep_through_an_infeasible_period_reports_it_and_goes_on():
    """Expected: ``--kappa 1-2`` on chapter 2's example, whose subsystems are both unstable, so
    kappa = 1 is infeasible (see tests/switched/test_study.py). Before: the whole sweep ended in
    one error line (exit 1). Now exit 0: ``results`` holds kappa 2 with the keys it always had,
    and the new key ``infeasible`` names kappa 1 with the reason; the text says so in kappa's
    order. Alone, ``--kappa 1`` is still the one error line (exit 1)."""
    res = run("switched", str(SPEC), "--kappa", "1-2", "--json")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert [r["kappa"] for r in out["results"]] == [2]
    assert [r["kappa"] for r in out["infeasible"]] == [1]
    assert "does not stabilise" in out["infeasible"][0]["reason"]
    text = run("switched", str(SPEC), "--kappa", "1-2", "--quiet").stdout.splitlines()
    assert text[1].split()[:2] == ["1", "infeasible:"] and text[2].split()[0] == "2"
    alone = run("switched", str(SPEC), "--kappa", "1", "--quiet")
    assert alone.returncode == 1 and alone.stderr.count("\n") == 1
    assert "kappa=1: infeasible" in alone.stderr


def test_reproduce_table_2_1_json(thesis):
    res = run("reproduce", "table-2.1", "--json")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    table = thesis["chapter2_example"]["table_2_1"]
    assert [r["kappa"] for r in out["rows"]] == table["kappa"]
    for r, pub in zip(out["rows"], table["guaranteed_cost_cor_2_1"]):
        assert {
            "kappa",
            "guaranteed_cost",
            "periodic_cost",
            "state_dependent_cost",
            "sequence",
            "published",
        } <= set(r)
        assert r["guaranteed_cost"] == pytest.approx(pub, rel=1e-3)
        assert r["published"]["guaranteed_cost"] == pub
    assert out["metzler_cost"] == pytest.approx(129.91, rel=1e-3)  # printed, Theorem 2.2 (2.46)


def _bad(tmp_path, data, name="spec.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data) if name.endswith(".yaml") else json.dumps(data))
    return run("switched", str(path), "--kappa", "2", "--json")


GOOD = yaml.safe_load(SPEC.read_text())


@pytest.mark.parametrize(
    "mutate, field",
    [
        (lambda d: d.pop("subsystems"), "subsystems"),
        (lambda d: d["subsystems"][1].pop("C"), "subsystems[1].C"),
        (lambda d: d.pop("H"), "H"),
        (lambda d: d["subsystems"][1].__setitem__("A", [[0, 1], [1, 0]]), "subsystems[1].A"),
        (lambda d: d["subsystems"][0].__setitem__("A", [[0, 1, 0], [1, 0, 0]]), "subsystems[0].A"),
        (lambda d: d["subsystems"][1].__setitem__("C", [[1, "x", 2]]), "subsystems[1].C"),
        (lambda d: d["subsystems"][1].__setitem__("C", [[1, 0]]), "subsystems[1].C"),
        (lambda d: d.__setitem__("h", -0.1), "h"),
        (lambda d: d.__setitem__("h", 0), "h"),
        (lambda d: d.__setitem__("H", [[1], [float("nan")], [1]]), "H"),
    ],
)
def test_bad_spec_exits_2_naming_field(tmp_path, mutate, field):
    data = json.loads(json.dumps(GOOD))
    mutate(data)
    res = _bad(tmp_path, data, "spec.json")
    assert res.returncode == 2, (res.stdout, res.stderr)
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1, res.stderr
    assert "Traceback" not in res.stderr
    assert f"error: {field}:" in lines[0], lines[0]


def test_unparseable_and_missing_spec(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("subsystems: [\n")
    res = run("switched", str(bad))
    assert res.returncode == 2 and "SPEC: expected valid YAML" in res.stderr
    res = run("switched", str(tmp_path / "nope.yaml"))
    assert res.returncode == 2 and "SPEC: expected an existing" in res.stderr


def test_bad_kappa_option():
    for bad in ("0", "5-3", "x"):
        res = run("switched", str(SPEC), "--kappa", bad)
        assert res.returncode == 2 and "--kappa: expected" in res.stderr


def test_per_subsystem_H_and_discrete_spec(tmp_path):
    data = {
        "subsystems": [
            {"A": [[0.5]], "C": [[1.0]], "H": [[1.0]]},
            {"A": [[0.8]], "C": [[1.0]], "H": [[2.0]]},
        ]
    }
    res = _bad(tmp_path, data)
    assert res.returncode == 0, res.stderr
    r = json.loads(res.stdout)["results"][0]
    assert r["guaranteed_cost"] == pytest.approx(1 / (1 - 0.25), rel=1e-6)  # m = 1: x0 = H_1 = 1


DATA = ROOT / "data" / "ip02"


def test_identify_car_json(thesis):
    wo = [str(DATA / f"car_{a:.1f}V.csv") for a in (2.5, 3.0, 3.5, 4.0)]
    wi = [str(DATA / f"car_{a:.1f}V_mass.csv") for a in (2.5, 3.0, 3.5, 4.0)]
    res = run(
        "identify",
        "car",
        "--without-mass",
        *wo,
        "--with-mass",
        *wi,
        "--added-mass",
        "0.369",
        "--json",
    )
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    pub = thesis["chapter3_ip02"]["table_3_2_identified_car"]
    assert out["Aeq"] == pytest.approx(pub["Aeq_N_per_V"], rel=0.02)
    assert out["Meq"] == pytest.approx(pub["Meq_kg"], rel=0.02)
    assert out["Beq"] == pytest.approx(pub["Beq_kg_per_s"], rel=0.02)
    assert len(out["runs"]) == 8 and {"file", "gain", "tau"} <= set(out["runs"][0])


def test_identify_pendulum_json(thesis, tmp_path):
    # a CSV without a sidecar is accepted when it has the documented columns
    src = DATA / "pendulum_free.csv"
    dst = tmp_path / "my_pendulum.csv"
    dst.write_text(src.read_text())
    res = run("identify", "pendulum", str(dst), "--Mp", "0.230", "--lp", "0.3302", "--json")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert set(out) >= {"xi", "omega_n", "Jp", "Bp"}
    pub = thesis["chapter3_ip02"]["table_3_3_identified_pendulum"]
    assert out["omega_n"] == pytest.approx(pub["omega_n_rad_per_s"], rel=0.02)


def test_identify_bad_file_exits_2(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("time_s,voltage_V\n0,0\n0.1,1\n0.2,1\n")
    res = run("identify", "car", "--without-mass", str(bad), "--with-mass", str(bad))
    assert res.returncode == 2
    assert res.stderr.strip().count("\n") == 0 and "column cart_position_m" in res.stderr
    res = run("identify", "pendulum", str(tmp_path / "missing.csv"))
    assert res.returncode == 2 and "no such file" in res.stderr


def test_contradictory_friction_options_exit_2_naming_both():
    """--friction and --no-friction together are a contradiction, not a silent pick of one."""
    log = str(ROOT / "data" / "suspension" / "force_chirp.csv")
    res = run("identify", "suspension", log, "--friction", "--no-friction")
    assert res.returncode == 2 and res.stderr.strip().count("\n") == 0
    assert "--friction" in res.stderr and "--no-friction" in res.stderr


def test_an_option_value_starting_with_a_minus_is_a_value():
    """argparse reads only -3 or -2.5 as values, so --voltages -3,3 exited 2 with 'expected one
    argument'. Expected: the step test runs for -3 V as for 3 V (the same |V|, the same safe
    duration), --kappa -2-4 or -4 is refused as a kappa below 1 (they are integers; any other
    word, as not one), and a step the power module would clip
    (above 10 V, the lab handout's limit) is refused naming the voltages."""
    res = run("lab", "step-test", "--voltages", "-3,3", "--json")
    assert res.returncode == 0, res.stderr
    rows = json.loads(res.stdout)["steps"]
    assert [r["voltage_V"] for r in rows] == [-3.0, 3.0]
    assert rows[0]["duration_s"] == rows[1]["duration_s"] > 0
    spec = str(ROOT / "data" / "specs" / "chapter4_academic.yaml")
    for kappa in ("-2-4", "-4", "0", "5-3"):
        res = run("design", spec, "--kappa", kappa)
        assert res.returncode == 2, kappa
        assert "--kappa: expected 1 <= first <= last (kappa >= 1)" in res.stderr, res.stderr
    for kappa in ("4.0", "2-", "two", "2-4-6"):
        res = run("design", spec, "--kappa", kappa)
        assert "--kappa: expected an integer or a range like 2-6" in res.stderr, res.stderr
    res = run("lab", "step-test", "--voltages", "3,12")
    assert res.returncode == 2 and "voltages: expected steps of at most 10 V" in res.stderr


_CH2 = str(SPEC)
_CH4 = str(ROOT / "data" / "specs" / "chapter4_academic.yaml")
_PENDULUM = str(ROOT / "data" / "ip02" / "pendulum_free.csv")
_IP02_RUN = str(ROOT / "data" / "real" / "ip02_dfki" / "converted" / "167332dirtran.csv")
_SUSPENSION = str(ROOT / "data" / "suspension" / "force_chirp.csv")
_CAR = [
    "--without-mass",
    str(ROOT / "data" / "ip02" / "car_2.5V.csv"),
    "--with-mass",
    str(ROOT / "data" / "ip02" / "car_2.5V_mass.csv"),
]


@pytest.mark.parametrize(
    "option, argv",
    [
        ("--metzler-step", ["switched", _CH2, "--kappa", "2", "--metzler-step", "0.3"]),
        ("--steps", ["switched", _CH2, "--kappa", "2", "--steps", "0"]),
        ("--solver", ["switched", _CH2, "--kappa", "2", "--solver", "NOPE"]),
        ("--solver", ["design", _CH4, "--kappa", "2", "--solver", "NOPE"]),
        ("--kappa", ["design", _CH4, "--kappa", "1"]),
        ("--kappa", ["compare", _CH4, "--kappa", "1"]),
        ("--loss", ["compare", _CH4, "--kappa", "2", "--loss", "1.5"]),
        ("--sheet", ["lab", "step-test", "--sheet", "nope"]),
        ("--added-mass", ["lab", "step-test", "--added-mass", "-1"]),
        ("--voltages", ["lab", "step-test", "--voltages", "3,0"]),
        ("--Mp", ["identify", "pendulum", _PENDULUM, "--Mp", "-1"]),
        ("--lp", ["identify", "pendulum", _PENDULUM, "--lp", "nan"]),
        ("--g", ["identify", "pendulum", _PENDULUM, "--g", "0"]),
        ("--t-max", ["identify", "pendulum", _PENDULUM, "--t-max", "-1"]),
        ("--method", ["identify", "pendulum", _PENDULUM, "--method", "nope"]),
        ("--added-mass", ["identify", "car", *_CAR, "--added-mass", "-1"]),
        ("--method", ["identify", "car", *_CAR, "--method", "nope"]),
        ("--sheet", ["identify", "ip02", _IP02_RUN, "--sheet", "nope"]),
        ("--lp", ["identify", "ip02", _IP02_RUN, "--lp", "-1"]),
        ("--Mp", ["identify", "ip02", _IP02_RUN, "--hold", "Mp", "--Mp", "-1"]),
        ("--Ms", ["identify", "suspension", _SUSPENSION, "--Ms", "-1"]),
    ],
)
def test_a_bad_option_value_is_named_by_the_option_the_user_typed(option, argv):
    """A value the library refuses was named by the library's parameter (``added_mass_kg:``
    for ``--added-mass``, ``metzler_step:`` for ``--metzler-step``, ``parameter_set:`` for
    ``--sheet``). Expected (the source is the command line itself): exit 2 and one line that
    starts with the option as typed. Each case fails on the old code."""
    res = run(*argv)
    assert res.returncode == 2, res.stderr
    assert res.stderr.startswith(f"coop: error: {option}: expected "), res.stderr
    assert res.stderr.strip().count("\n") == 0


def test_a_spec_files_own_field_keeps_its_name_beside_an_option_of_that_name(tmp_path):
    """The renaming is only of the options' own values: a spec file's key ``kappa:`` (not a
    spec field) is named as the spec's, not as ``--kappa`` (negative control)."""
    spec = yaml.safe_load(Path(_CH4).read_text())
    spec["kappa"] = 3
    path = tmp_path / "spec.yaml"
    path.write_text(yaml.safe_dump(spec))
    res = run("design", path, "--kappa", "2")
    assert res.returncode == 2 and "--kappa" not in res.stderr, res.stderr
    assert "kappa" in res.stderr


def test_workers_the_exhaustive_engine_cannot_use_are_reported_unused():
    """--engine exhaustive runs serially (the thesis's enumeration); --workers 2 with it was
    silently ignored. Expected: the same design, its JSON saying workers 1 with a note naming
    --workers, and the text saying so."""
    spec = str(ROOT / "data" / "specs" / "chapter4_academic.yaml")
    args = ("design", spec, "--kappa", "4", "--engine", "exhaustive")
    one = json.loads(run(*args, "--json").stdout)
    two = json.loads(run(*args, "--workers", "2", "--json").stdout)
    assert two["sequence"] == one["sequence"] and two["guaranteed_cost"] == one["guaranteed_cost"]
    assert one["search"]["workers"] == two["search"]["workers"] == 1
    assert (
        "workers_note" not in one["search"]
        and "--workers 2 unused" in two["search"]["workers_note"]
    )
    assert "--workers 2 unused" in run(*args, "--workers", "2", "--quiet").stdout


def test_a_librarys_warning_does_not_reach_the_terminal(monkeypatch, capsys):
    """A solver's RuntimeWarning printed to stderr would make an error two lines or more; the
    command line leaves warnings out unless the user asks for them with -W."""
    import warnings

    import coop.cli

    def noisy(progress):
        warnings.warn("divide by zero encountered in divide", RuntimeWarning)
        return {}

    monkeypatch.setattr(coop.cli, "_reproducers", lambda: {"table-3.2": (noisy, print)})
    monkeypatch.setattr(sys, "warnoptions", [])
    with warnings.catch_warnings(record=True) as shown:  # what would reach stderr
        warnings.simplefilter("always")
        assert coop.cli.main(["reproduce", "table-3.2"]) == 0
    assert shown == [] and capsys.readouterr().err == ""
    monkeypatch.setattr(sys, "warnoptions", ["default"])  # -W default: the user asked for them
    with warnings.catch_warnings(record=True) as shown:
        warnings.simplefilter("always")
        coop.cli.main(["reproduce", "table-3.2"])
    assert [str(w.message) for w in shown] == ["divide by zero encountered in divide"]


def test_a_periodic_schedule_above_its_loss_limit_prints_an_infinite_expected_cost(tmp_path):
    """The two integrators' periodic design is mean-square stable up to p = 0.675 (the
    proposition of chapter 7). At p = 0.8 its expected cost is infinite: expected in the text
    as 'infinite', not as the '-' of a scheduler that has no exact cost (the coordinator)."""
    from coop.examples import two_integrators_spec

    spec = tmp_path / "two.yaml"
    spec.write_text(yaml.safe_dump(two_integrators_spec()))
    res = run("compare", spec, "--kappa", "2", "--loss", "0.8", "--trials", "20")
    assert res.returncode == 0, res.stderr
    rows = {line.split()[0]: line.split()[1] for line in res.stdout.splitlines()[-6:]}
    assert rows["periodic"] == "infinite" and rows["coordinator"] == "-", res.stdout


def _reproduce(artefact):
    res = run("reproduce", artefact, "--json")
    assert res.returncode == 0, res.stderr
    return json.loads(res.stdout)


def test_reproduce_table_3_2_and_3_3_round_trip(thesis):
    """Round trip: the virtual lab's truth is Tables 3.2-3.3, and identification recovers it
    to 0.2 % (noise, quantisation and friction in the synthetic logs)."""
    pub = thesis["chapter3_ip02"]
    car = _reproduce("table-3.2")
    for key, pkey in (("Aeq", "Aeq_N_per_V"), ("Meq", "Meq_kg"), ("Beq", "Beq_kg_per_s")):
        assert car[key] == pytest.approx(pub["table_3_2_identified_car"][pkey], rel=2e-3)
    assert car["method"] == "coulomb" and len(car["runs"]) >= 4
    pend = _reproduce("table-3.3")
    assert pend["omega_n"] == pytest.approx(
        pub["table_3_3_identified_pendulum"]["omega_n_rad_per_s"], rel=2e-3
    )


def test_reproduce_table_3_4_carries_the_printed_columns(thesis):
    t34 = _reproduce("table-3.4")
    printed = thesis["chapter3_ip02"]["table_3_4_quanser_vs_identified"]
    assert set(t34) == set(printed)
    for key, row in t34.items():
        assert row["quanser"] == printed[key]["quanser"]
        assert row["published"]["variation_percent"] == printed[key]["variation_percent"]
        assert row["variation_percent"] == pytest.approx(
            100 * (row["identified"] / row["quanser"] - 1)
        )


def test_reproduce_eq_3_30_and_3_33(thesis):
    """Eq. (3.30) to 0.5 % or half a printed unit (Mp, lp inferred); eq. (3.33) to half a unit
    of its printed digits (two decimals, four for B)."""
    e330 = _reproduce("eq-3.30")
    A_pub = np.array(thesis["chapter3_ip02"]["eq_3_30_A"])
    A = np.array(e330["A"])
    mask = A_pub != 0
    assert np.all(np.abs(A[mask] - A_pub[mask]) <= np.maximum(5e-3 * np.abs(A_pub[mask]), 5e-5))
    e333 = _reproduce("eq-3.33")
    assert np.all(
        np.abs(np.array(e333["A"]) - np.array(thesis["chapter3_suspension"]["eq_3_33_A"])) <= 5e-3
    )
    assert np.all(
        np.abs(np.array(e333["B"]) - np.array(thesis["chapter3_suspension"]["eq_3_33_B"])) <= 5e-5
    )


NET_SPEC = ROOT / "data" / "specs" / "chapter4_academic.yaml"


def test_design_json_contract(thesis, tmp_path):
    res = run("design", str(NET_SPEC), "--kappa", "2-4", "--json")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    keys = {
        "kappa",
        "guaranteed_cost",
        "sequence",
        "plants",
        "sequences_solved",
        "sequences_feasible",
        "certificate",
        "periodic_cost",
        "coordinator_cost",
        "periodic_lqr_cost",
    }
    assert keys <= set(out)
    assert out["kappa"] == 2 and out["sequence"] == [1, 2]  # ties go to the smaller kappa
    assert out["sequences_solved"] == 4 + 8 + 16
    assert out["certificate"]["verified"] is True
    assert out["guaranteed_cost"] <= thesis["chapter4_academic_example"]["guaranteed_cost"]
    assert [p["name"] for p in out["plants"]] == ["pendulum 1", "pendulum 2"]
    search = out["search"]
    assert (
        search["sequences_pruned"]
        + search["sequences_bounded_out"]
        + search["sequences_evaluated"]
        + search["sequences_failed"]
        == 4 + 8 + 16
    )
    assert search["sequences_pruned"] == 2 + 2 + 2  # (1 1), (2 2), ...: a plant never served
    gains = tmp_path / "gains.json"
    gains.write_text(json.dumps(out))
    res = run("analyze", str(NET_SPEC), "--sequence", "1,2", "--gains", str(gains), "--json")
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)["guaranteed_cost"] == pytest.approx(
        out["guaranteed_cost"], rel=1e-9
    )


def test_reproduce_example_4():
    res = run("reproduce", "example-4", "--json")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert out["sequence"] == out["published"]["sequence"] == [1, 2, 1, 2]
    assert max(out["gain_relative_difference"]) < 0.05


@pytest.mark.parametrize(
    "mutate, field",
    [
        (lambda d: d.pop("plants"), "plants"),
        (lambda d: d.pop("h"), "h"),
        (lambda d: d["plants"][1].pop("B"), "plants[1].B"),
        (lambda d: d["plants"][0].__setitem__("D", [[0], [0]]), "plants[0].D"),
        # an unstabilisable plant: the cart position cannot be moved
        (
            lambda d: d["plants"][1].__setitem__("B", [[0], [0], [0], [0]]),
            "plants[1] (pendulum 2).(A, B)",
        ),
    ],
)
def test_bad_network_spec_exits_2(tmp_path, mutate, field):
    data = yaml.safe_load(NET_SPEC.read_text())
    mutate(data)
    path = tmp_path / "net.json"
    path.write_text(json.dumps(data))
    res = run("design", str(path), "--kappa", "2", "--json")
    assert res.returncode == 2, (res.stdout, res.stderr)
    assert len(res.stderr.strip().splitlines()) == 1 and f"error: {field}" in res.stderr, (
        res.stderr
    )


def test_a_sequence_as_printed_and_a_range_with_a_typographic_dash_are_read(tmp_path):
    """Expected: ``--sequence`` takes the thesis's and coop's printed form, ``(1 2 1 2)``,
    and a list, with the same Corollary 4.1 cost as ``1,2,1,2`` (identity: the same input); an
    empty entry (``1,,2``, ``1,2,``) is still refused naming the option; ``--kappa 2–3`` with
    the en dash a page renders is the range 2-3 (parse_kappa([2, 3]))."""
    from coop.cli import parse_kappa

    gains = tmp_path / "g.json"
    res = run("design", str(NET_SPEC), "--kappa", "4", "--json", "--quiet")
    gains.write_text(res.stdout)
    costs = set()
    for text in ["1,2,1,2", "(1 2 1 2)", "1 2 1 2", "[1, 2, 1, 2]", " 1, 2 ,1,2 "]:
        res = run("analyze", str(NET_SPEC), "--sequence", text, "--gains", str(gains), "--json")
        assert res.returncode == 0, (text, res.stderr)
        costs.add(json.loads(res.stdout)["guaranteed_cost"])
    assert len(costs) == 1
    for text in ["1,,2", "1,2,", "", "()", "1;2"]:
        res = run("analyze", str(NET_SPEC), "--sequence", text, "--gains", str(gains))
        assert res.returncode == 2 and "--sequence: expected 1-based plant indices" in res.stderr
    assert parse_kappa("2\u20133") == parse_kappa("2\u20143") == parse_kappa("2-3") == [2, 3]


def test_analyze_bad_sequence(tmp_path):
    gains = tmp_path / "g.json"
    gains.write_text(json.dumps({"plants": [{"L": [[0, 0, 0, 0]]}, {"L": [[0, 0, 0, 0]]}]}))
    res = run("analyze", str(NET_SPEC), "--sequence", "1,3", "--gains", str(gains))
    assert (
        res.returncode == 2 and "--sequence: expected plant indices in 1..2, got 3" in res.stderr
    )
    res = run("analyze", str(NET_SPEC), "--sequence", "1,1", "--gains", str(gains))
    assert res.returncode == 2 and "plant(s) [2] never served" in res.stderr
    res = run("analyze", str(NET_SPEC), "--sequence", "1,2", "--gains", str(gains))
    assert res.returncode == 1 and "not stable" in res.stderr  # zero gains do not stabilise
    res = run("design", str(NET_SPEC), "--kappa", "1")
    assert res.returncode == 2 and "kappa: expected kappa >= N = 2" in res.stderr


@pytest.mark.parametrize(
    "content",
    [b"\x89PNG\r\n\x1a\n\x00\x00\xff\xfe", b"h: 0.1\nname: caf\xe9\n"],
    ids=["binary", "latin-1"],
)
def test_design_on_undecodable_spec_exits_2_with_one_line(tmp_path, content):
    bad = tmp_path / "bad.yaml"
    bad.write_bytes(content)
    res = run("design", str(bad), "--kappa", "2")
    assert res.returncode == 2
    assert (
        res.stderr.strip().count("\n") == 0
        and "SPEC" in res.stderr
        and "Traceback" not in res.stderr
    )


def test_text_output_warns_on_partial_and_uncertified(capsys):
    """The text rendering must say what --json says under "partial" and "certified_optimum"."""
    from coop import cli

    out = {
        "kappa": 2,
        "sequence": [1, 2],
        "sequences_feasible": 2,
        "sequences_solved": 4,
        "search": {
            "engine": "fast",
            "partial": True,
            "certified_optimum": False,
            "sequences_pruned": 2,
            "sequences_bounded_out": 0,
            "sequences_evaluated": 2,
            "sequences_failed": 0,
            "sdps_solved": 2,
            "periodic_lqrs": 2,
        },
        "guaranteed_cost": 1.0,
        "sdp_cost": 1.0,
        "periodic_lqr_cost": 1.0,
        "periodic_cost": 1.0,
        "coordinator_cost": 1.0,
        "plants": [],
        "certificate": {"verified": False, "min_margin": 0.0},
        "unresolved_sequences": [],
    }
    cli.report.design(out)
    text = capsys.readouterr().out
    assert "WARNING: partial result" in text
    assert "NOT certified" in text
    assert "certificate did NOT verify" in text
    out["search"].update(partial=False, certified_optimum=True)
    out["certificate"]["verified"] = True
    cli.report.design(out)
    assert "WARNING" not in capsys.readouterr().out


def test_compare_json_names_and_loss_block():
    res = run(
        "compare",
        "data/specs/chapter4_experiment.yaml",
        "--kappa",
        "2",
        "--loss",
        "0.2",
        "--trials",
        "300",
        "--json",
    )
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert [s["name"] for s in out["schedulers"]] == [
        "periodic",
        "coordinator",
        "round-robin",
        "tod",
        "periodic-lqr",
        "unconstrained",
    ]
    per = out["schedulers"][0]
    assert per["sequence"] == [1, 2] and per["cost"] == pytest.approx(
        per["guaranteed_cost"], rel=1e-6
    )
    loss = out["loss"]
    assert loss["probability"] == 0.2 and loss["trials"] == 300
    rows = {r["name"]: r for r in loss["schedulers"]}
    assert (
        rows["coordinator"]["expected_cost"] is None
        and rows["coordinator"]["ms_stability_limit"] is None
    )
    lo, hi = rows["periodic"]["ci95"]
    assert lo <= rows["periodic"]["expected_cost"] <= hi


@pytest.mark.parametrize(
    "args, field",
    [
        (["--loss", "1.0"], "--loss"),
        (["--loss", "-0.2"], "--loss"),
        (["--loss", "0.1", "--trials", "0"], "--trials"),
        (["--robust"], "robust"),
    ],
)
def test_compare_bad_input_exits_2_with_one_line(args, field):
    res = run("compare", "data/specs/chapter4_academic.yaml", "--kappa", "2", *args)
    assert (
        res.returncode == 2 and field in res.stderr and len(res.stderr.strip().splitlines()) == 1
    )


def test_design_robust_and_average_json(tmp_path):
    res = run(
        "design",
        "data/specs/chapter7_robust_experiment.yaml",
        "--kappa",
        "2",
        "--robust",
        "--json",
        "--quiet",
    )
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    rb = out["robust"]
    assert rb["vertices"] == [3, 1] and len(rb["vertex_costs"][0]) == 3
    assert all(c <= out["sdp_cost"] for row in rb["vertex_costs"] for c in row)
    assert out["guaranteed_cost"] == pytest.approx(rb["worst_cost"])
    spec = yaml.safe_load(open(ROOT / "data/specs/chapter7_robust_experiment.yaml"))
    spec["plants"][0]["vertices"][1]["A"] = [[0.0, 1.0]]
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(spec))
    res = run("design", str(bad), "--kappa", "2", "--robust", "--json")
    assert res.returncode == 2 and "plants[0].vertices[1].A" in res.stderr
    res = run(
        "design",
        "data/specs/chapter4_academic.yaml",
        "--kappa",
        "4",
        "--cost",
        "average",
        "--json",
        "--quiet",
    )
    assert res.returncode == 0 and json.loads(res.stdout)["cost"] == "average"


def test_cli_and_library_defaults_agree():
    """Issue 11: a command without options computes what the library's defaults compute (the
    identification methods once defaulted to the thesis's in the library and to the refined
    ones on the command line)."""
    import inspect

    import coop
    from coop.cli import build_parser
    from coop.cooperative import packet_loss
    from coop.identification import suspension_fit, thesis_ip02

    def default(f, name):
        return inspect.signature(f).parameters[name].default

    car = build_parser().parse_args(["identify", "car"])
    assert (
        car.fit
        == default(thesis_ip02.fit_step, "method")
        == default(thesis_ip02.fit_step_log, "method")
    )
    assert car.method is None  # the library's default applies: see cmd_identify
    assert default(thesis_ip02.identify_car, "method") == "coulomb"
    assert (
        default(thesis_ip02.identify_pendulum, "method")
        == default(thesis_ip02.identify_pendulum_log, "method")
        == "corrected"
    )
    assert car.g == default(thesis_ip02.identify_pendulum, "g")
    assert car.Ms == default(suspension_fit.identify_suspension, "Ms")
    design = build_parser().parse_args(["design", "spec.yaml"])
    assert (design.engine, design.cost, design.robust) == (
        default(coop.design, "engine"),
        default(coop.design, "cost"),
        default(coop.design, "robust"),
    )
    compare = build_parser().parse_args(["compare", "spec.yaml", "--kappa", "4"])
    assert compare.seed == default(packet_loss.loss_study, "seed")
    assert compare.cost == default(coop.compare, "cost")


def test_a_multi_input_gain_is_printed_on_one_line_as_the_json_has_it(tmp_path):
    """numpy's form broke a gain of two rows over lines, so the text of ``design`` for a plant
    with two inputs ran ``L = [[...]`` into the next line. Expected: one line per plant, whose
    entries are the JSON's gains to six significant figures (the JSON is the source)."""
    spec = {
        "h": 0.1,
        "plants": [
            {
                "name": name,
                "A": [[0.0, 1.0], [a, 0.0]],
                "B": [[1.0, 0.0], [0.0, 1.0]],
                "C": [[1.0, 0.0], [0.0, 1.0], [0.0, 0.0], [0.0, 0.0]],
                "D": [[0.0, 0.0], [0.0, 0.0], [0.5, 0.0], [0.0, 0.5]],
                "H": [[1.0], [0.0]],
            }
            for name, a in (("two inputs", 1.0), ("also two", 2.0))
        ],
    }
    path = tmp_path / "spec.yaml"
    path.write_text(yaml.safe_dump(spec))
    res = run("design", path, "--kappa", "2", "--quiet")
    assert res.returncode == 0, res.stderr
    out = json.loads(run("design", path, "--kappa", "2", "--json").stdout)
    for plant in out["plants"]:
        line = next(s for s in res.stdout.splitlines() if s.strip().startswith(plant["name"]))
        L = json.loads(line.split("L = ")[1].split(", K = ")[0])
        assert np.shape(L) == (2, 2)
        np.testing.assert_allclose(L, plant["L"], rtol=1e-5)


def _in_ms(src: Path, dst: Path) -> str:
    """``src`` rewritten with its time column in milliseconds, as the header then says."""
    lines = src.read_text().splitlines()
    names = lines[0].split(",")
    assert names[0] == "time_s"
    rows = [line.split(",") for line in lines[1:]]
    body = "\n".join(",".join([repr(float(r[0]) * 1e3)] + r[1:]) for r in rows)
    dst.write_text(",".join(["time [ms]"] + names[1:]) + "\n" + body + "\n")
    return str(dst)


_IP02 = ROOT / "data" / "ip02"
_CONVERTED_KINDS = {
    "car": lambda d: [
        "--without-mass",
        _in_ms(_IP02 / "car_2.5V.csv", d / "a.csv"),
        str(_IP02 / "car_3.0V.csv"),
        "--with-mass",
        _in_ms(_IP02 / "car_2.5V_mass.csv", d / "b.csv"),
        str(_IP02 / "car_3.0V_mass.csv"),
    ],
    "pendulum": lambda d: [_in_ms(_IP02 / "pendulum_free.csv", d / "a.csv")],
    "ip02": lambda d: [
        _in_ms(
            ROOT / "data" / "real" / "ip02_dfki" / "converted" / "167332dirtran.csv", d / "a.csv"
        ),
        "--sheet",
        "sheet-medium",
    ],
}


@pytest.mark.parametrize("what", sorted(_CONVERTED_KINDS))
def test_a_log_read_in_other_units_is_reported_as_converted(tmp_path, what):
    """A log whose header gives the time in ms (converted on reading, 01d274d) is reported under
    ``units_converted`` with its header and factor (1e-3, the definition of a millisecond), in
    the JSON and in the text; the logs in the expected units are not listed. Failed on the old
    code, which did not say which columns it had converted."""
    args = _CONVERTED_KINDS[what](tmp_path)
    res = run("identify", what, *args, "--json")
    assert res.returncode == 0, res.stderr
    converted = json.loads(res.stdout)["units_converted"]
    expected = {a for a in args if a.startswith(str(tmp_path))}
    assert set(converted) == expected
    for columns in converted.values():
        assert columns == {"time_s": {"header": "time [ms]", "factor": 0.001}}
    text = run("identify", what, *args)
    assert text.returncode == 0, text.stderr
    assert "units converted:" in text.stdout
    assert "time_s from 'time [ms]' (x 0.001)" in text.stdout


def test_a_wrapped_angle_is_reported_and_a_free_swing_from_upright_says_so(tmp_path):
    """A real run logged in degrees folded to (-180, 180] reads unwrapped: the text lists the
    degree's factor and the unwrap, the JSON both (``factor`` pi/180, the degree's definition,
    and ``from``). A free swing logged as the angle from upright, folded by atan2, flips between
    +-pi about hanging. Expected: the one line that names the convention ("the angle from
    upright?"), exit 2; before this, the fold went through to the fit, which answered with an
    implausible Jp (exit 1) and pointed at lp, g and the time column."""
    import pandas as pd

    run_log = pd.read_csv(ROOT / "data" / "real" / "ip02_dfki" / "converted" / "167332dirtran.csv")
    alpha = run_log.pop("pendulum_angle_rad")
    run_log["Pendulum angle [deg]"] = np.degrees(np.angle(np.exp(1j * alpha)))
    run_log.to_csv(tmp_path / "run.csv", index=False)
    args = ("identify", "ip02", str(tmp_path / "run.csv"), "--sheet", "sheet-medium")
    text = run(*args)
    assert text.returncode == 0, text.stderr
    assert (
        "pendulum_angle_rad from 'Pendulum angle [deg]' (x 0.0174533; an angle wrapped"
        in text.stdout
    )
    said = json.loads(run(*args, "--json").stdout)["units_converted"][str(tmp_path / "run.csv")]
    assert said["pendulum_angle_rad"]["factor"] == pytest.approx(np.pi / 180, rel=1e-15)
    assert said["pendulum_angle_rad"]["from"] == "an angle wrapped to one turn, unwrapped"
    free = pd.read_csv(_IP02 / "pendulum_free.csv")
    free["pendulum_angle_rad"] = np.angle(np.exp(1j * (free.pendulum_angle_rad + np.pi)))
    free.to_csv(tmp_path / "free.csv", index=False)
    res = run("identify", "pendulum", str(tmp_path / "free.csv"))
    assert res.returncode == 2 and res.stderr.count("\n") == 1, res.stderr
    assert "the angle from upright?" in res.stderr


def test_a_folder_given_for_logs_stands_for_the_logs_it_holds(tmp_path):
    """``identify pendulum DIR``, DIR holding the free swing beside its sidecar: expected the
    very JSON of ``identify pendulum DIR/pendulum_free.csv`` (the folder is its one log; the
    sidecar is not a log). An empty folder is refused in one line naming the option."""
    import shutil

    shutil.copy(_IP02 / "pendulum_free.csv", tmp_path)
    shutil.copy(_IP02 / "pendulum_free.json", tmp_path)
    folder, file = (
        run("identify", "pendulum", str(tmp_path), "--json"),
        run("identify", "pendulum", str(tmp_path / "pendulum_free.csv"), "--json"),
    )
    assert folder.returncode == 0, folder.stderr
    assert json.loads(folder.stdout) == json.loads(file.stdout)
    (tmp_path / "empty").mkdir()
    res = run("identify", "ip02", str(tmp_path / "empty"))
    assert res.returncode == 2 and res.stderr.count("\n") == 1
    assert "LOG: expected a log, or a folder holding logs" in res.stderr


def test_identify_ip02_splits_a_log_at_its_gaps_and_says_so(tmp_path):
    """A real run with rows 260-265 dropped and a missing cell at data row 400 (a logger that
    missed deadlines and a sensor read). Expected: exit 0; the JSON's ``gaps`` lists the file's
    stretches (rows 1-259, 260-398, 400-512), fits the first and leaves out the others, 139 and
    113 samples, under the 201 of a run; the text names them. On the old code: exit 2, the
    missing value refused ('expected finite numeric values')."""
    import pandas as pd

    df = pd.read_csv(_IP02_RUN).drop(index=range(259, 265)).reset_index(drop=True)
    df.loc[398, "voltage_V"] = None
    df.to_csv(tmp_path / "gappy.csv", index=False)
    args = ("identify", "ip02", tmp_path / "gappy.csv", "--sheet", "sheet-medium")
    res = run(*args, "--json")
    assert res.returncode == 0, res.stderr
    split = json.loads(res.stdout)["gaps"]["gappy.csv"]
    assert split["used"] == [[1, 259]] and split["rows_left_out"] == 253
    short = "fewer than the 201 samples of a run (2.0 s)"
    assert split["left_out"] == [
        {"rows": [260, 398], "reason": short},
        {"rows": [400, 512], "reason": short},
    ]
    text = run(*args)
    assert text.returncode == 0, text.stderr
    assert "gappy.csv: split at its gaps" in text.stdout
    assert "rows 260-398 left out: fewer than the 201 samples" in text.stdout
    pd.concat([pd.read_csv(_IP02_RUN)] * 2).to_csv(tmp_path / "twice.csv", index=False)
    twice = run("identify", "ip02", tmp_path / "twice.csv", "--sheet", "sheet-medium")
    assert twice.returncode == 0, twice.stderr
    assert "twice.csv: split at its gaps" in twice.stdout
    assert "time restarts at row 519): rows 1-518, 519-1036 used" in twice.stdout


def test_a_log_with_thousands_of_gaps_names_ten_stretches_in_the_text(tmp_path):
    """The real run, then 3,000 rows with a missing voltage in every third (a sensor failing
    for good). Expected: exit 0; the text names 10 stretches left out
    (coop.cli.report.GAP_LINES) and counts the other 990, so the output stays a screen; --json
    lists all 1,000. Before, the text printed a line per stretch."""
    import numpy as np
    import pandas as pd

    from coop.cli import report

    df = pd.read_csv(_IP02_RUN)
    tail = pd.DataFrame({c: np.resize(df[c].to_numpy(), 3000) for c in df.columns})
    tail["time_s"] = df.time_s.iloc[-1] + 0.01 * np.arange(1, 3001)
    tail.loc[::3, "voltage_V"] = None
    pd.concat([df, tail]).to_csv(tmp_path / "failing.csv", index=False)
    args = ("identify", "ip02", tmp_path / "failing.csv", "--sheet", "sheet-medium")
    text = run(*args)
    assert text.returncode == 0, text.stderr
    assert text.stdout.count(" left out: fewer than") == report.GAP_LINES == 10
    assert "and 990 more stretches left out (--json lists them all)" in text.stdout
    res = run(*args, "--json")
    assert len(json.loads(res.stdout)["gaps"]["failing.csv"]["left_out"]) == 1000


def test_identify_car_leaves_out_a_row_with_a_missing_value_and_says_so(tmp_path):
    """A virtual-lab step log with its cart position missing at data row 400 (a failed encoder
    read). Expected: exit 0, the row counted under ``runs[].rows_left_out`` (1) and in the text;
    Aeq, Meq and Beq within 0.5 % of the complete log's (one sample of 1,856 fewer: a round trip
    through our synthetic data). A log with fewer than 3 complete rows is one line. On the old
    code: exit 2, the missing value refused."""
    import pandas as pd

    df = pd.read_csv(ROOT / "data" / "ip02" / "car_3.0V.csv")
    df.loc[399, "cart_position_m"] = None
    df.to_csv(tmp_path / "hole.csv", index=False)
    rest = ["data/ip02/car_2.5V.csv", "--with-mass", "data/ip02/car_3.0V_mass.csv"]
    rest += ["data/ip02/car_2.5V_mass.csv", "--added-mass", "0.369"]
    res = run("identify", "car", "--without-mass", tmp_path / "hole.csv", *rest, "--json")
    full = run("identify", "car", "--without-mass", "data/ip02/car_3.0V.csv", *rest, "--json")
    assert res.returncode == 0 and full.returncode == 0, res.stderr + full.stderr
    got, want = json.loads(res.stdout), json.loads(full.stdout)
    assert [r["rows_left_out"] for r in got["runs"]] == [1, 0, 0, 0]
    for key in ("Aeq", "Meq", "Beq"):
        assert abs(got[key] / want[key] - 1) < 5e-3, (key, got[key], want[key])
    text = run("identify", "car", "--without-mass", tmp_path / "hole.csv", *rest)
    assert "hole.csv: 1 row with a missing value left out" in text.stdout
    df.loc[2:, "cart_position_m"] = None
    df.to_csv(tmp_path / "empty.csv", index=False)
    bad = run("identify", "car", "--without-mass", tmp_path / "empty.csv", *rest)
    assert bad.returncode == 2 and "at least 3 rows without a missing value" in bad.stderr


def test_identify_pendulum_leaves_out_a_row_with_a_missing_value_and_says_so(tmp_path):
    """The shipped free-swing log with its angle missing at data row 500 (a failed encoder read)
    and empty at row 2,000. Expected: exit 0, ``rows_left_out`` 2 in the JSON and the text line;
    xi, omega_n, Jp and Bp within 0.1 % of the complete log's (two samples of its thousands
    fewer, and the extrema are refined on each sample's own time: a round trip through our
    synthetic data). On the old code: exit 2, the missing value refused."""
    import pandas as pd

    df = pd.read_csv(ROOT / "data" / "ip02" / "pendulum_free.csv")
    df.loc[499, "pendulum_angle_rad"] = None
    df.loc[1999, "pendulum_angle_rad"] = float("nan")
    df.to_csv(tmp_path / "hole.csv", index=False)
    opts = ["--Mp", "0.230", "--lp", "0.3302", "--json"]
    res = run("identify", "pendulum", tmp_path / "hole.csv", *opts)
    full = run("identify", "pendulum", "data/ip02/pendulum_free.csv", *opts)
    assert res.returncode == 0 and full.returncode == 0, res.stderr + full.stderr
    got, want = json.loads(res.stdout), json.loads(full.stdout)
    assert got["rows_left_out"] == 2 and want["rows_left_out"] == 0
    for key in ("xi", "omega_n", "Jp", "Bp"):
        assert abs(got[key] / want[key] - 1) < 1e-3, (key, got[key], want[key])
    text = run("identify", "pendulum", tmp_path / "hole.csv", *opts[:-1])
    assert f"{tmp_path / 'hole.csv'}: 2 rows with a missing value left out" in text.stdout
