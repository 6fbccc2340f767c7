"""Careless and hostile input on the command line (issue 20): every one gives exit 0, 1 or 2 with
one line on stderr and no traceback, within bounded memory, and ``--json`` is strict JSON.

Expected outcomes are the issue's contract (written before the fixes): 2 for what the user gave,
1 for a numerical or solver failure or an implausible result. Each case is one of the issue's
examples of a class; the limits they hit are the documented ones (README, "Limits").
"""

import json
import math
import resource
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
ACADEMIC = ROOT / "data" / "specs" / "chapter4_academic.yaml"
CH2 = ROOT / "data" / "specs" / "chapter2_example.yaml"

BOMB = """a: &a [1,1,1,1,1,1,1,1,1,1]
b: &b [*a,*a,*a,*a,*a,*a,*a,*a,*a,*a]
c: &c [*b,*b,*b,*b,*b,*b,*b,*b,*b,*b]
d: &d [*c,*c,*c,*c,*c,*c,*c,*c,*c,*c]
e: &e [*d,*d,*d,*d,*d,*d,*d,*d,*d,*d]
f: &f [*e,*e,*e,*e,*e,*e,*e,*e,*e,*e]
g: &g [*f,*f,*f,*f,*f,*f,*f,*f,*f,*f]
h: 0.1
plants: [{name: p, A: *g, B: [[1]], C: [[1]], D: [[0]], H: [[1]]}]
"""


def run(*args, timeout=300):
    return subprocess.run(
        [sys.executable, "-m", "coop", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=timeout,
    )


def one_line(res) -> str:
    assert "Traceback" not in res.stderr, res.stderr
    lines = [line for line in res.stderr.splitlines() if line.strip() and "%|" not in line]
    assert len(lines) == 1, res.stderr
    return lines[0]


def academic_with(tmp_path, old, new, name="spec.yaml"):
    path = tmp_path / name
    path.write_text(ACADEMIC.read_text().replace(old, new, 1))
    return path


CASES = {
    "kappa range of a billion": (["design", ACADEMIC, "--kappa", "2-1000000000"], 2, "--kappa"),
    "exhaustive at kappa 40": (
        ["design", ACADEMIC, "--kappa", "40", "--engine", "exhaustive"],
        2,
        "sequences to enumerate",
    ),
    "fast engine past its cap, checked first": (
        ["design", ACADEMIC, "--kappa", "2-20", "--quiet"],
        2,
        "kappa <= 14",
    ),
    "switched at kappa 40": (
        ["switched", CH2, "--kappa", "40", "--quiet"],
        2,
        "sequences to enumerate",
    ),
    "Metzler step 1e-9": (
        ["switched", CH2, "--kappa", "2", "--metzler-step", "1e-9", "--quiet"],
        2,
        "--metzler-step",
    ),
    "a trillion trials": (
        ["compare", ACADEMIC, "--kappa", "4", "--loss", "0.1", "--trials", "1000000000000"],
        2,
        "--trials",
    ),
    "a thousand workers": (
        ["compare", ACADEMIC, "--kappa", "4", "--loss", "0.1", "--workers", "1000"],
        2,
        "--workers",
    ),
    "unknown solver": (
        ["design", ACADEMIC, "--kappa", "2", "--solver", "NOPE", "--quiet"],
        2,
        "solver",
    ),
    "subsystem 0 (1-based)": (["switched", CH2, "--kappa", "2", "--m", "0", "--quiet"], 2, "--m"),
    "negative seed": (
        ["compare", ACADEMIC, "--kappa", "4", "--loss", "0.1", "--seed", "-1"],
        2,
        "--seed",
    ),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_bounds_and_words(name):
    args, code, words = CASES[name]
    res = run(*args)
    assert res.returncode == code, (res.returncode, res.stderr)
    assert words in one_line(res)


@pytest.mark.parametrize(
    "change, words",
    [
        (
            ("  - name: pendulum 1\n", "  - name: pendulum 1\n    vertice: []\n"),
            "plants[0].vertice",
        ),
        (("h: 0.2", "h: 0.2\nh: 0.3"), "a key given once"),
        (("name: pendulum 2", "name: pendulum 1"), "a name no other plant has"),
        (("name: pendulum 2", "name: null"), "plants[1].name"),
    ],
)
def test_strict_specs(tmp_path, change, words):
    res = run("design", academic_with(tmp_path, *change), "--kappa", "2", "--quiet")
    assert res.returncode == 2 and words in one_line(res)


@pytest.mark.parametrize("h", ["8", "1000"])
def test_a_period_too_long_is_a_numerical_failure_naming_the_plant(tmp_path, h):
    """h = 8 s makes the academic pendulum's unstable mode grow by 8e11 per period, h = 1000 s
    overflows the matrix exponential: a numerical failure (exit 1) naming the plant and the step,
    not 'not stabilisable' (the continuous pair is) and not a LinAlgError."""
    res = run("design", academic_with(tmp_path, "h: 0.2", f"h: {h}"), "--kappa", "2", "--quiet")
    assert res.returncode == 1
    line = one_line(res)
    assert "plants[0] (pendulum 1): sampling with h = " + h in line and "stabilisable" not in line


def _academic_plant_1(tmp_path, **changes):
    import yaml

    spec = yaml.safe_load(ACADEMIC.read_text())
    spec["plants"][0].update(changes)
    path = tmp_path / "plant1.yaml"
    path.write_text(yaml.safe_dump(spec))
    return path, spec["plants"][0]


@pytest.mark.parametrize("engine", ["fast", "exhaustive"])
def test_a_cost_that_weighs_no_input_is_bad_input_naming_the_plant(tmp_path, engine):
    """``C: 0, D: 0``: eq. (4.12)'s weight on u is zero, the optimal gain unbounded (was a raw
    'Singular matrix' from the periodic LQR)."""
    _, p = _academic_plant_1(tmp_path)
    path, _ = _academic_plant_1(tmp_path, C=[[0.0] * len(p["A"])], D=[[0.0] * len(p["B"][0])])
    res = run("design", path, "--kappa", "2", "--quiet", "--engine", engine)
    assert res.returncode == 2
    line = one_line(res)
    assert "plants[0] (pendulum 1).D" in line and "weighs every input" in line


@pytest.mark.parametrize(
    "scale, engine, words",
    [
        ("1e160", "fast", "plants[0] (pendulum 1).H: the cost scales as |H|^2, which overflows"),
        (
            "1e160",
            "exhaustive",
            "plants[0] (pendulum 1).H: the cost scales as |H|^2, which overflows",
        ),
        ("1e152", "fast", "pendulum 1: the cost Tr(H' P H): overflows"),
    ],
)
def test_an_overflowing_cost_is_a_numerical_failure_not_infeasible(tmp_path, scale, engine, words):
    _, p = _academic_plant_1(tmp_path)
    path, _ = _academic_plant_1(tmp_path, H=[[float(scale)] for _ in p["H"]])
    res = run("design", path, "--kappa", "2", "--quiet", "--engine", engine)
    assert res.returncode == 1
    line = one_line(res)
    assert words in line and "infeasible" not in line


#: How much longer than on a quiet host a command may take to stop after a Ctrl-C here: CI runs
#: its two lanes side by side on 2 cores, beside another tenant (a design that stops in 0.4 s
#: on a quiet host took 1.7 s at load 6). Responsiveness itself is a speed target; these tests
#: check that the command stops, what it prints, and that it does not hang.
LOADED_HOST = 2.5


def _interrupted(args, delay: float, within: float = 2.0) -> subprocess.CompletedProcess:
    """``python -m coop ARGS`` sent a Ctrl-C after ``delay`` seconds: its output, once asserted
    free of a traceback and back within ``within`` seconds of the signal on a quiet host
    (:data:`LOADED_HOST` times that here)."""
    import signal
    import time

    proc = subprocess.Popen(
        [sys.executable, "-m", "coop", *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
    )
    time.sleep(delay)
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    took = time.monotonic() - sent
    assert "Traceback" not in err, (args, delay, err)
    assert took < within * LOADED_HOST, (args, delay, took)
    return subprocess.CompletedProcess(proc.args, proc.returncode, out, err)


@pytest.mark.slow
def test_ctrl_c_during_a_switched_study_returns_the_periods_finished():
    """``switched --kappa 2-6 --metzler-step 0.05`` interrupted part way: the periods finished are
    printed, marked partial (exit 0), or one line if none was (exit 130); never a traceback."""
    for delay in (0.5, 3.0, 6.0):
        res = _interrupted(
            ["switched", CH2, "--kappa", "2-6", "--metzler-step", "0.05", "--json"], delay
        )
        if res.returncode == 130:
            assert res.stderr.strip() == "coop: interrupted before any result was found"
        else:
            assert res.returncode == 0, (delay, res.stderr)
            d = json.loads(res.stdout)
            assert d["results"] and isinstance(d["partial"], bool)
            if d["partial"]:
                assert len(d["results"]) < 5 or "metzler" not in d


def _until_partial(args, delays, within: float = 2.0) -> list:
    """:func:`_interrupted` at each of ``delays`` until a run prints a partial result: the JSON
    of every run that printed one (the last is partial), once each run with nothing to show has
    said so in one line (exit 130). Later delays serve a loaded host, where the first result
    comes later."""
    outputs = []
    for delay in delays:
        res = _interrupted(args, delay, within)
        if res.returncode == 130:
            assert res.stderr.strip() == "coop: interrupted before any result was found"
            continue
        assert res.returncode == 0, (delay, res.stderr)
        outputs.append(json.loads(res.stdout))
        if outputs[-1]["partial"]:
            return outputs
    raise AssertionError(f"no partial result at any of the delays {delays} s")


@pytest.mark.slow
def test_ctrl_c_during_a_suspension_fit_keeps_the_best_fit_of_the_stages_finished():
    """``identify suspension`` interrupted part way (it said 'interrupted before any result'
    for its whole 10 s): after the first start the best fit so far is printed, marked partial
    and saying how far it got, with finite parameters and the logs' scores (exit 0); before
    it, one line (exit 130); never a traceback, and within 2 s of the Ctrl-C."""
    logs_dir = ROOT / "data" / "suspension"
    args = ["identify", "suspension", logs_dir / "road_chirp.csv", logs_dir / "force_chirp.csv"]
    args += ["--validate", logs_dir / "validation_road_square.csv", "--json"]
    # 9 and 15 s for a loaded host (CI beside another tenant, or pytest -n 2), which takes
    # three times as long to finish the first start
    for d in _until_partial(args, (0.3, 3.0, 5.0, 9.0, 15.0)):
        assert all(math.isfinite(v) for v in d["parameters"].values())
        assert len(d["fit"]) == 3 and isinstance(d["partial"], bool)
        if d["partial"]:
            assert d["selection"]["by"].startswith("interrupted (Ctrl-C) after ")


@pytest.mark.slow
def test_ctrl_c_during_an_ip02_fit_keeps_the_best_point_it_had_evaluated():
    """``identify ip02`` on the two real runs takes about 7 s, nearly all of it one
    least-squares fit; a Ctrl-C in it said 'interrupted before any result was found'.
    Expected: after the fit's first evaluation the best point so far is scored and printed,
    marked ``partial`` (exit 0, finite parameters, a score per log, within 4 s of the Ctrl-C);
    before it, the one line (exit 130); never a traceback. Uninterrupted, ``partial`` is false
    (and the JSON as before but for that key, checked by hand)."""
    import time

    runs = sorted((ROOT / "data" / "real" / "ip02_dfki" / "converted").glob("*.csv"))
    args = ["identify", "ip02", *runs, "--json"]
    # the delays are fractions of an uninterrupted run timed on this host now (fixed delays
    # missed the fit on a loaded CI host: every run was either loading or done)
    start = time.monotonic()
    whole = run(*args)
    took = time.monotonic() - start
    assert whole.returncode == 0 and json.loads(whole.stdout)["partial"] is False, whole.stderr
    # scoring the best point takes about 1.3 s on a quiet host: up to 4 s is allowed
    delays = tuple(f * took for f in (0.5, 0.65, 0.8, 0.9))
    for d in _until_partial(args, delays, 4.0):
        assert all(math.isfinite(v) for v in d["parameters"].values())
        assert len(d["fit"]) == len(runs) and isinstance(d["partial"], bool)


@pytest.mark.slow
def test_ctrl_c_during_a_loss_study_keeps_the_trials_done():
    """``compare --loss`` interrupted in its Monte Carlo: the comparison and the trials finished
    are printed, marked partial, with the count done (exit 0)."""
    import time

    spec = ROOT / "data" / "specs" / "chapter4_experiment.yaml"
    # the Ctrl-C lands after the comparison as timed on this host now (a fixed 5 s fell inside
    # it on a loaded host); the Monte Carlo of 200,000 trials then runs for minutes
    start = time.monotonic()
    assert run("compare", spec, "--kappa", "4", "--json").returncode == 0
    delay = 1.5 * (time.monotonic() - start) + 1.0
    res = _interrupted(
        ["compare", spec, "--kappa", "4", "--loss", "0.2", "--trials", "200000", "--json"], delay
    )
    assert res.returncode == 0, res.stderr
    d = json.loads(res.stdout)
    assert d["schedulers"]  # the comparison itself
    if d["loss"] is None:
        assert d["loss_interrupted"] is True
    else:
        loss = d["loss"]
        assert loss["partial"] is True
        done = [r for r in loss["schedulers"] if r.get("partial")]
        assert len(done) == 1 and 0 < done[0]["trials_done"] < 200000
        assert any("not run" in r["note"] for r in loss["schedulers"])


def test_exponent_numbers_are_numbers_in_yaml(tmp_path):
    """YAML 1.1 reads ``2e-1`` as a string; the spec reader reads it as the number 0.2."""
    res = run("design", academic_with(tmp_path, "h: 0.2", "h: 2e-1"), "--kappa", "2", "--json")
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)["sequence"]


def test_a_spec_that_does_not_parse_says_where_and_as_what_it_was_read(tmp_path):
    """A YAML spec with a tab before a key: the line names the file, line 2, column 1, and
    what the parser found (before: only the parser's first line, 'while scanning ...', no
    place). A YAML spec saved under a .json name is read as JSON, and the line says so."""
    (tmp_path / "tab.yaml").write_text("h: 0.1\n\tplants: 1\n")
    res = run("design", tmp_path / "tab.yaml", "--kappa", "2")
    assert res.returncode == 2
    assert "valid YAML (tab.yaml)" in one_line(res) and "at line 2, column 1" in one_line(res)
    (tmp_path / "spec.json").write_text(ACADEMIC.read_text())
    res = run("design", tmp_path / "spec.json", "--kappa", "2")
    assert res.returncode == 2 and "spec.json is read as JSON" in one_line(res)


def test_alias_bomb_is_refused_before_it_is_expanded(tmp_path):
    path = tmp_path / "bomb.yaml"
    path.write_text(BOMB)
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    res = run("design", path, "--kappa", "2")
    assert res.returncode == 2 and "values" in one_line(res)
    # the largest child so far (kB on Linux) stays far below the 2 GiB bound
    assert max(before, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss) < 2 * 1024 * 1024


def test_diverged_monte_carlo_is_strict_json_with_a_reason():
    """At p = 0.5 every scheduler of the academic example diverges: each mean is null, beside the
    count of diverged trials, and the output parses with a parser that refuses NaN."""
    res = run("compare", ACADEMIC, "--kappa", "4", "--loss", "0.5", "--trials", "20", "--json")
    assert res.returncode == 0, res.stderr

    def refuse(constant):
        raise ValueError(f"not JSON: {constant}")

    out = json.loads(res.stdout, parse_constant=refuse)
    rows = out["loss"]["schedulers"]
    assert rows and all(
        r["mean_cost"] is None and r["diverged"] and r["diverged_trials"] > 0 for r in rows
    )
    assert all(r["unstable_fraction"] >= r["diverged_trials"] / 20 for r in rows)
    text = run("compare", ACADEMIC, "--kappa", "4", "--loss", "0.5", "--trials", "20")
    assert text.returncode == 0 and "diverged in" in text.stdout


def test_sidecars_are_validated_like_specs(tmp_path):
    log = tmp_path / "p.csv"
    log.write_text((ROOT / "data" / "ip02" / "pendulum_free.csv").read_text())
    for content, words in (
        ("[1, 2]", "a JSON object"),
        ('{"columns": ["a"]}', "columns"),
        (b"\xff\xfe", "UTF-8"),
    ):
        side = tmp_path / "p.json"
        side.write_bytes(content if isinstance(content, bytes) else content.encode())
        res = run("identify", "pendulum", log)
        assert res.returncode == 2 and words in one_line(res)


@pytest.mark.parametrize(
    "scale, column, args, code, words",
    [
        (1000.0, "pendulum_angle_rad", ["identify", "pendulum"], 2, "within +-pi rad"),
        (None, None, ["identify", "pendulum", "--g", "-9.81"], 2, "g:"),
        (1000.0, "cart_position_m", ["identify", "car"], 1, "came out"),
    ],
)
def test_impossible_parameters_are_never_printed(tmp_path, scale, column, args, code, words):
    """A log in milliradians or millimetres, or g < 0: refused with the parameter named, never an
    identification with exit 0."""
    import pandas as pd

    data = ROOT / "data" / "ip02"
    if args[1] == "pendulum":
        df = pd.read_csv(data / "pendulum_free.csv")
        if scale:
            df[column] *= scale
        df.to_csv(tmp_path / "p.csv", index=False)
        res = run(args[0], args[1], tmp_path / "p.csv", *args[2:])
    else:
        paths = {}
        for name in ("car_2.5V", "car_3.0V", "car_2.5V_mass", "car_3.0V_mass"):
            df = pd.read_csv(data / f"{name}.csv")
            df[column] *= scale
            df.to_csv(tmp_path / f"{name}.csv", index=False)
            paths[name] = tmp_path / f"{name}.csv"
        res = run(
            *args,
            "--without-mass",
            paths["car_2.5V"],
            paths["car_3.0V"],
            "--with-mass",
            paths["car_2.5V_mass"],
            paths["car_3.0V_mass"],
        )
    assert res.returncode == code, res.stderr
    assert words in one_line(res) and res.stdout == ""


def test_the_api_names_wrong_argument_types():
    """The Python API raises InputError naming the argument (issue 20, class 8), not
    AttributeError or TypeError, and never reads None as NaN or drops an imaginary part."""
    import numpy as np

    import coop

    cases = [
        (lambda: coop.network([1, 2], h=0.1), "plants[0]"),
        (lambda: coop.network(None, h=0.1), "plants"),
        (lambda: coop.design(None, kappa=2), "network"),
        (
            lambda: coop.plant(None, [[1]], [[1]], [[0]], [[1]]),
            "expected a numeric matrix, got None",
        ),
        (lambda: coop.plant(np.array([[1 + 2j]]), [[1]], [[1]], [[0]], [[1]]), "real entries"),
    ]
    for call, words in cases:
        with pytest.raises(coop.InputError, match=words.replace("[", r"\[").replace("]", r"\]")):
            call()


@pytest.mark.slow
def test_ctrl_c_at_ten_moments_of_a_design():
    """``design data/specs/chapter4_experiment.yaml --kappa 2-9`` interrupted at ten evenly spread
    moments, with and without ``--json`` and ``--workers 2`` (issue 20): it stops within 1 s (2 s
    with workers) and either prints the best design so far, marked partial (exit 0; a run that
    had already finished is not partial), or says in one line that nothing was found (exit 130).
    Never a traceback."""
    spec = ROOT / "data" / "specs" / "chapter4_experiment.yaml"
    for i in range(10):
        delay = 0.3 + 0.4 * i
        extra = (["--json"] if i % 2 == 0 else ["--quiet"]) + (
            ["--workers", "2"] if i % 3 == 0 else []
        )
        where = f"delay {delay:.1f} s, {extra}"
        res = _interrupted(
            ["design", spec, "--kappa", "2-9", *extra],
            delay,
            within=2.0 if "--workers" in extra else 1.0,
        )
        if res.returncode == 130:
            assert one_line(res) == "coop: interrupted before any result was found", where
        else:
            assert res.returncode == 0, (where, res.stderr)
            if "--json" in extra:
                d = json.loads(res.stdout)
                assert isinstance(d["search"]["partial"], bool) and d["sequence"], where
            else:
                assert "sequence" in res.stdout, where
