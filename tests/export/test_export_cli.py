"""``coop export``, ``coop analyze --log`` and ``coop lab`` from the command line (issue 22): the
documented commands work end to end, and bad input gets one line naming the field."""

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import coop_in_process

from coop import spec as spec_io
from coop.cooperative import measured_cost
from coop.export import build, controller
from coop.lab import closed_loop

ROOT = Path(__file__).resolve().parents[2]
SPEC = ROOT / "data" / "specs" / "chapter4_experiment.yaml"


run = coop_in_process  # the command line's results and errors, without a process each


def one_line_error(res, *words):
    assert res.returncode == 2, (res.returncode, res.stderr)
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("coop: error:"), res.stderr
    for w in words:
        assert w in lines[0], (w, lines[0])


@pytest.fixture(scope="module")
def design_json(tmp_path_factory):
    path = tmp_path_factory.mktemp("design") / "d.json"
    res = run("design", SPEC, "--kappa", "4", "--json")
    assert res.returncode == 0, res.stderr
    path.write_text(res.stdout)
    return path


def test_design_json_carries_what_the_controller_needs(design_json):
    d = json.loads(design_json.read_text())
    assert d["h"] == 0.01 and d["controller"]["sampling_period"] == 0.01
    for p in d["controller"]["plants"]:
        assert len(p["S"]) == len(p["R"]) == len(p["P"]) == d["kappa"]
        assert np.array(p["S"][0]).shape == (5, 5)
    assert "k(n) = n mod kappa" in d["controller"]["phase"]


def test_an_inconsistent_design_or_an_unwritable_out_is_one_line(design_json, tmp_path):
    """A design file whose kappa is not its sequence's length was edited or mixed up: refused,
    naming kappa, by export and by lab start alike. An --out that cannot be written (under a
    file, or where nothing can be created) is bad input, not an internal error."""
    d = json.loads(design_json.read_text())
    d["kappa"] = len(d["sequence"]) + 3
    edited = tmp_path / "edited.json"
    edited.write_text(json.dumps(d))
    one_line_error(
        run("export", SPEC, "--design", edited, "--target", "c", "--out", tmp_path / "x"),
        "kappa",
        f"the sequence's length, {len(d['sequence'])}",
    )
    one_line_error(run("lab", "start", SPEC, "--design", edited), "kappa")
    (tmp_path / "file").write_text("")
    for out in (tmp_path / "file" / "sub", Path("/proc/coop-cannot-write-here")):
        one_line_error(
            run("export", SPEC, "--design", design_json, "--target", "c", "--out", out), "--out"
        )


@pytest.mark.parametrize(
    "edit, words",
    [
        (lambda d: d.update(h=0.05), ["h", "the spec's sampling period 0.01, got 0.05"]),
        (
            lambda d: d.update(sequence=[1] * len(d["sequence"])),
            ["sequence", "serves every plant", "plant(s) [2] never served"],
        ),
    ],
    ids=["another h", "a plant never served"],
)
def test_a_design_file_of_another_period_or_serving_a_plant_never_is_refused_everywhere(
    design_json, tmp_path, edit, words
):
    """Expected: one line naming the field, from every command that reads a design file. The
    gains of a design at h = 0.05 s are not this spec's (h = 0.01 s), and a sequence that never
    serves plant 2 has no finite cost: input errors (exit 2), not a computation. Before, lab
    start and analyze read the other period's gains as this one's, and the unserved sequence
    came out as 'infeasible' (exit 1)."""
    d = json.loads(design_json.read_text())
    edit(d)
    edited = tmp_path / "edited.json"
    edited.write_text(json.dumps(d))
    out = tmp_path / "x"
    one_line_error(run("export", SPEC, "--design", edited, "--target", "c", "--out", out), *words)
    one_line_error(run("lab", "start", SPEC, "--design", edited), "--design", *words)
    if words[0] == "h":  # --gains reads the gains alone (the sequence is --sequence's)
        one_line_error(run("analyze", SPEC, "--sequence", "1,2", "--gains", edited), "--gains")


@pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler (cc)")
def test_export_c_and_python_from_the_command_line(design_json, tmp_path):
    res = run(
        "export", SPEC, "--design", design_json, "--target", "c", "--out", tmp_path / "c", "--json"
    )
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert out["sequence"] == [1, 2, 1, 2] and out["operations"]["flops"] > 0
    header = (tmp_path / "c" / "coop_controller.h").read_text()
    assert "chapter4_experiment.yaml" in header and "SHA-256" in header
    build.compile_c(tmp_path / "c")
    res = run(
        "export",
        SPEC,
        "--design",
        design_json,
        "--target",
        "python",
        "--out",
        tmp_path / "py",
        "--scheduler",
        "periodic",
    )
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "py" / "coop_controller.py").is_file()
    ctrl = build.PythonController(tmp_path / "py")
    u = ctrl.step(np.zeros(5))
    assert u.shape == (2,) and ctrl.sigma == 0  # the periodic sequence starts with plant 1


def test_export_refuses_a_design_of_another_spec(design_json, tmp_path):
    d = json.loads(design_json.read_text())
    d["controller"]["plants"][1]["S"][2][0][0] *= 1.001
    edited = tmp_path / "edited.json"
    edited.write_text(json.dumps(d))
    one_line_error(
        run("export", SPEC, "--design", edited, "--target", "c", "--out", tmp_path / "x"),
        "controller.plants[1].S[2]",
    )
    del d["controller"]
    edited.write_text(json.dumps(d))
    one_line_error(
        run("export", SPEC, "--design", edited, "--target", "c", "--out", tmp_path / "x"),
        "design file: controller",
        "re-run",
    )
    d = json.loads(design_json.read_text())
    d["certificate"]["verified"] = False
    edited.write_text(json.dumps(d))
    one_line_error(
        run("export", SPEC, "--design", edited, "--target", "c", "--out", tmp_path / "x"),
        "certificate.verified",
    )
    d = json.loads(design_json.read_text())
    d["plants"][0]["name"] = "cart"
    edited.write_text(json.dumps(d))
    one_line_error(
        run("export", SPEC, "--design", edited, "--target", "c", "--out", tmp_path / "x"),
        "plants[0].name",
    )
    one_line_error(
        run(
            "export",
            SPEC,
            "--design",
            design_json,
            "--target",
            "c",
            "--out",
            tmp_path / "x",
            "--velocity-filter-hz",
            "-3",
        ),
        "--velocity-filter-hz",
    )


@pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler (cc)")
def test_names_cannot_break_out_of_the_generated_comments(design_json, tmp_path):
    spec = yaml.safe_load(SPEC.read_text())
    spec["plants"][0]["measure"]["signals"][0] = 'x */ int evil; /* """ \\'
    path = tmp_path / "spec.yaml"
    path.write_text(yaml.safe_dump(spec))
    res = run("export", path, "--design", design_json, "--target", "c", "--out", tmp_path / "c")
    assert res.returncode == 0, res.stderr
    assert "x * / int evil; / *" in (tmp_path / "c" / "coop_controller.h").read_text()  # cleaned
    build.compile_c(tmp_path / "c")  # -Werror: a broken comment would not compile
    res = run(
        "export", path, "--design", design_json, "--target", "python", "--out", tmp_path / "py"
    )
    assert res.returncode == 0, res.stderr
    build.PythonController(tmp_path / "py")  # a broken docstring would not import


def test_spec_rig_keys_are_checked(tmp_path):
    spec = yaml.safe_load(SPEC.read_text())
    spec["plants"][1]["u_max"] = -15
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(spec))
    net = spec_io.network_spec(spec)
    with pytest.raises(Exception, match=r"plants\[1\]\.u_max"):
        spec_io.rig(spec, net)
    spec["plants"][1]["u_max"] = 15
    spec["plants"][1]["measure"]["velocity"] = [[0, 0, 0]] * 4  # no velocities: rank 2 of 4
    with pytest.raises(Exception, match=r"plants\[1\]\.measure"):
        spec_io.rig(spec, net)


def test_a_lab_2_log_gives_its_measured_cost_through_the_command(design_json, tmp_path):
    """A log the virtual lab writes through the exported (Python) controller: the command's
    measured cost is the library's (the same sum, read back from the CSV)."""
    ex = controller.load(SPEC, design_json)
    from coop.export import render

    render.write(ex, "python", tmp_path)
    ctrl = build.PythonController(tmp_path)
    _, log = closed_loop.run(ctrl, 3.0, 0.01, theta0=-0.05, road_amplitude=0.0)
    path = closed_loop.write_log(tmp_path / "lab2.csv", log)
    res = run("analyze", SPEC, "--log", path, "--design", design_json, "--json")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    expected = measured_cost.measured_cost(ex.network, log.x, log.u)
    assert out["measured_cost"] == pytest.approx(expected.total, rel=1e-12)
    assert out["steps"] == 300 and out["bound_from_start"] > 0
    assert sum(out["served_fraction"]) == pytest.approx(1.0)
    res = run("analyze", SPEC, "--log", path)  # the text rendering, without --design
    assert res.returncode == 0 and "Measured cost" in res.stdout
    # a log without a column, or sampled at another period, is refused naming it
    text = path.read_text().splitlines()
    cols = text[0].split(",")
    k = cols.index("u2_1")
    (tmp_path / "missing.csv").write_text(
        "\n".join(",".join(c for j, c in enumerate(r.split(",")) if j != k) for r in text) + "\n"
    )
    one_line_error(
        run("analyze", SPEC, "--log", tmp_path / "missing.csv"), "column u2_1", "missing"
    )
    rows = [r.split(",") for r in text[1:]]
    for r in rows:
        r[0] = repr(2 * float(r[0]))
    (tmp_path / "slow.csv").write_text(
        text[0] + "\n" + "\n".join(",".join(r) for r in rows) + "\n"
    )
    one_line_error(run("analyze", SPEC, "--log", tmp_path / "slow.csv"), "time_s", "h = 0.01")
    one_line_error(run("analyze", SPEC, "--log", path, "--sequence", "1,2"), "--log")
    # the time in milliseconds, as the header says: the same cost, and the conversion reported
    assert out["units_converted"] == {}
    for r in rows:
        r[0] = repr(float(r[0]) / 2 * 1e3)
    (tmp_path / "ms.csv").write_text(
        "time [ms],"
        + text[0].split(",", 1)[1]
        + "\n"
        + "\n".join(",".join(r) for r in rows)
        + "\n"
    )
    res = run("analyze", SPEC, "--log", tmp_path / "ms.csv", "--json")
    assert res.returncode == 0, res.stderr
    ms = json.loads(res.stdout)
    assert ms["measured_cost"] == pytest.approx(out["measured_cost"], rel=1e-12)
    assert ms["units_converted"] == {
        str(tmp_path / "ms.csv"): {"time_s": {"header": "time [ms]", "factor": 0.001}}
    }


def test_a_real_loops_lab_2_log_jitters_and_an_overflowing_one_is_named(design_json, tmp_path):
    """A Lab 2 log as a PC's real-time loop writes it: timestamps jittered by up to 0.5 ms at
    h = 10 ms. The measured cost does not use the time column, so it is expected to equal the
    plain log's exactly. A 0-based sigma is refused naming the value as the user wrote it; a
    state logged in wrong units (1e200) is a numerical error naming the plant, not a silent inf
    (the text rendering used to print 'inf' and exit 0)."""
    import pandas as pd

    law = controller.load(SPEC, design_json).library_law()
    _, log = closed_loop.run(law, 1.0, 0.01, theta0=-0.05, road_amplitude=0.0)
    plain = closed_loop.write_log(tmp_path / "lab2.csv", log)
    df = pd.read_csv(plain)
    jitter = np.random.default_rng(0).uniform(-5e-4, 5e-4, len(df))
    df.assign(time_s=df.time_s + jitter).to_csv(tmp_path / "jitter.csv", index=False)
    costs = [
        json.loads(run("analyze", SPEC, "--log", f, "--json").stdout)["measured_cost"]
        for f in (plain, tmp_path / "jitter.csv")
    ]
    assert costs[0] == costs[1]
    df.assign(sigma=df.sigma - 1).to_csv(tmp_path / "zero_based.csv", index=False)
    one_line_error(
        run("analyze", SPEC, "--log", tmp_path / "zero_based.csv"), "sigma", "got 0 at data row"
    )
    df.assign(x1_1=df.x1_1 * 1e200).to_csv(tmp_path / "units.csv", index=False)
    res = run("analyze", SPEC, "--log", tmp_path / "units.csv")
    assert res.returncode == 1 and res.stderr.count("\n") == 1, res.stderr
    assert "measured cost of pendulum: overflows" in res.stderr


def test_lab_commands(design_json):
    res = run("lab", "step-test", "--json")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert [r["voltage_V"] for r in out["steps"]] == [2.5, 3.0, 3.5, 4.0]
    assert all(r["travel_m"] < 0.35 for r in out["steps"])
    res = run("lab", "start", SPEC, "--design", design_json, "--json")
    assert res.returncode == 0, res.stderr
    start = json.loads(res.stdout)["start"]
    assert 0 < start[0]["scale_max"] < 1  # the thesis's start (scale 1) asks for more than 10 V
    assert start[0]["safe_start"][1] == pytest.approx(0.8 * start[0]["scale_max"] * -np.pi / 18)
    one_line_error(run("lab", "start", SPEC), "--design")
    one_line_error(run("lab", "step-test", "--voltages", "2.5,x"), "--voltages")
    one_line_error(run("lab", "step-test", "--voltages", "0"), "voltages")
    one_line_error(run("lab", "step-test", "--sheet", "nonesuch"), "nonesuch")
