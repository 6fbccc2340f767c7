"""Property-based tests of hostile and careless input (issue 20): specs, logs, command lines and
API calls drawn at random, plus the issue's classes as explicit cases.

Every draw must give one of the promised outcomes: exit 0, 1, 2 or 130; at most one line on
stderr and never a traceback or an "internal error"; strict JSON on stdout with ``--json``; an
identified model printed with exit 0 only if its parameters are physical; and memory that stays
bounded (the peak resident size of this process, measured around the suite).

Profiles (``COOP_FUZZ_PROFILE``): ``ci`` (the default, run by ``make test``: fixed seed,
derandomised, under a minute) and ``long`` (random seeds, many more examples):

    COOP_FUZZ_PROFILE=long .venv/bin/python -m pytest tests/fuzz -q
"""

import json
import math
import os
import resource
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from conftest import coop_in_process

import coop
from coop import spec as spec_io

ROOT = Path(__file__).resolve().parents[2]
ACADEMIC = ROOT / "data" / "specs" / "chapter4_academic.yaml"
CH2 = ROOT / "data" / "specs" / "chapter2_example.yaml"

settings.register_profile(
    "ci",
    max_examples=60,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
settings.register_profile(
    "long",
    max_examples=400,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
settings.load_profile(os.environ.get("COOP_FUZZ_PROFILE", "ci"))
#: The slower properties' example counts grow with the profile.
SCALE = 10 if os.environ.get("COOP_FUZZ_PROFILE") == "long" else 1

#: Resident memory a draw may add to this process [KiB] (the issue's bound: 2 GiB).
MEMORY_BOUND_KIB = 2 * 1024 * 1024


def cli(*argv) -> tuple[int, str, str]:
    """``python -m coop ARGV`` in this process: ``(exit, stdout, stderr)``; SIGINT restored."""
    res = coop_in_process(*argv)
    return res.returncode, res.stdout, res.stderr


def promised(code, out, err, argv):
    where = f"argv {argv}"
    assert code in (0, 1, 2, 130), (where, code, err)
    assert "Traceback" not in err and "internal error" not in err, (where, err)
    lines = [line for line in err.splitlines() if line.strip() and "%|" not in line]
    assert len(lines) <= 1 or code == 0, (where, err)
    if code != 0:
        assert len(lines) == 1 and lines[0].startswith("coop:"), (where, err)
    if "--json" in argv and code == 0:
        json.loads(out, parse_constant=lambda c: pytest.fail(f"{where}: {c} is not JSON"))


# --- Specs -------------------------------------------------------------------------------------

numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.integers(-(10**6), 10**6),
    st.sampled_from([0.0, 1e-300, 1e300, -1e160, 1e160]),
)
values = st.one_of(
    numbers,
    st.text(max_size=5),
    st.none(),
    st.booleans(),
    st.lists(st.lists(numbers, max_size=4), max_size=4),
)
KEYS = [
    "A",
    "B",
    "C",
    "D",
    "H",
    "name",
    "discrete",
    "vertices",
    "u_max",
    "measure",
    "vertice",
    "h",
]


@st.composite
def mutated_specs(draw):
    """The academic spec with one to three entries replaced, removed or added."""
    data = yaml.safe_load(ACADEMIC.read_text())
    for _ in range(draw(st.integers(1, 3))):
        plants = data.get("plants")
        has_plants = (
            isinstance(plants, list) and plants and all(isinstance(q, dict) for q in plants)
        )
        target = draw(st.sampled_from(["top", "plant"])) if has_plants else "top"
        where = data if target == "top" else plants[draw(st.integers(0, len(plants) - 1))]
        key = draw(st.sampled_from(KEYS if target == "plant" else ["h", "plants", "H", "extra"]))
        action = draw(st.sampled_from(["replace", "remove", "scale"]))
        if action == "remove":
            where.pop(key, None)
        elif action == "scale" and key in where and isinstance(where[key], list):
            factor = draw(st.sampled_from([0.0, -1.0, 1e-12, 1e12, 1e200, float("nan")]))
            where[key] = [
                [v * factor for v in row] if isinstance(row, list) else row for row in where[key]
            ]
        else:
            where[key] = draw(values)
    return data


@given(mutated_specs())
def test_any_spec_builds_or_is_refused_naming_a_field(tmp_path_factory, data):
    path = tmp_path_factory.mktemp("spec") / "spec.json"
    path.write_text(json.dumps(data, allow_nan=True))
    try:
        net = spec_io.network_spec(spec_io.load(path))
        spec_io.rig(spec_io.load(path), net)
    except coop.CoopError as exc:
        assert str(exc).strip() and "\n" not in str(exc)
        return
    except Exception as exc:  # noqa: BLE001 (the property: nothing else escapes)
        pytest.fail(f"{type(exc).__name__}: {exc} for {data}")


@settings(max_examples=15 * SCALE)
@given(
    mutated_specs(),
    st.sampled_from(
        [
            ["--kappa", "2"],
            ["--kappa", "2-3", "--cost", "average"],
            ["--kappa", "2", "--engine", "exhaustive"],
        ]
    ),
)
def test_design_on_a_mutated_spec_keeps_its_promises(tmp_path_factory, data, extra):
    path = tmp_path_factory.mktemp("spec") / "spec.json"
    path.write_text(json.dumps(data, allow_nan=True))
    argv = ["design", path, *extra, "--json"]
    promised(*cli(*argv), argv)


# --- Command lines -----------------------------------------------------------------------------

WORDS = [
    "--kappa",
    "-1",
    "0",
    "2",
    "2-3",
    "3-2",
    "1e9",
    "x",
    "--cost",
    "impluse",
    "--json",
    "--quiet",
    "--engine",
    "nope",
    "--workers",
    "0",
    "--solver",
    "NOPE",
    "--m",
    "--metzler-step",
    "1e-12",
    "--loss",
    "1.5",
    "0.1",
    "--trials",
    "-5",
    "--seed",
    "--steps",
    "--sequence",
    "1,2,9",
    "--gains",
    "--log",
    "--design",
    "--target",
    "--out",
    "--voltages",
    "nan",
    "--start",
    "--sheet",
    "quanser-sheet",
]


@settings(max_examples=120 * SCALE)
@given(
    st.sampled_from(
        [
            ["design", ACADEMIC],
            ["switched", CH2],
            ["compare", ACADEMIC],
            ["analyze", ACADEMIC],
            ["lab", "step-test"],
            ["lab", "start", ACADEMIC],
            ["export", ACADEMIC],
            ["reproduce"],
            ["identify", "car"],
        ]
    ),
    st.lists(st.sampled_from(WORDS), max_size=5),
)
def test_any_command_line_keeps_its_promises(command, words):
    argv = [*command, *words]
    if "--kappa" not in words and command[0] in ("design", "compare", "switched"):
        argv += ["--kappa", "2"]  # keep the solvable draws small
    argv += ["--quiet"] if command[0] in ("design", "switched") else []
    promised(*cli(*argv), argv)


# --- Logs --------------------------------------------------------------------------------------


@st.composite
def car_logs(draw):
    n = draw(st.integers(0, 400))
    t = np.arange(n) * draw(st.sampled_from([1e-3, 0.0, -1e-3, 1.0]))
    V = np.where(t >= 0.1, draw(st.sampled_from([3.0, 0.0, -3.0, float("inf")])), 0.0)
    scale = draw(st.sampled_from([1.0, 1000.0, -1.0, 1e300, 0.0]))
    x = scale * 0.16 * 3.0 * np.clip(t - 0.1, 0, None)
    noise = draw(st.floats(0, 1e-3))
    x = x + noise * np.sin(np.arange(n))
    drop = draw(st.sampled_from([None, "voltage_V", "cart_position_m"]))
    cols = {"time_s": t, "voltage_V": V, "cart_position_m": x}
    if drop:
        cols.pop(drop)
    return cols


@given(
    st.lists(car_logs(), min_size=1, max_size=2),
    st.lists(car_logs(), min_size=1, max_size=2),
    st.sampled_from(["0.369", "0", "-1", "nan"]),
)
def test_any_car_log_is_identified_physically_or_refused(
    tmp_path_factory, without, with_mass, mass
):
    where = tmp_path_factory.mktemp("logs")
    paths = []
    for k, cols in enumerate(without + with_mass):
        path = where / f"log{k}.csv"
        names = list(cols)
        rows = zip(*(cols[c] for c in names))
        path.write_text(
            ",".join(names)
            + "\n"
            + "".join(",".join(repr(float(v)) for v in r) + "\n" for r in rows)
        )
        paths.append(path)
    argv = [
        "identify",
        "car",
        "--without-mass",
        *paths[: len(without)],
        "--with-mass",
        *paths[len(without) :],
        "--added-mass",
        mass,
        "--json",
    ]
    code, out, err = cli(*argv)
    promised(code, out, err, argv)
    if code == 0:  # printed as a model: every parameter physical
        d = json.loads(out)
        for key in ("Meq", "Beq", "Aeq"):
            value = d[key] if not isinstance(d[key], dict) else d[key].get("value")
            assert value is not None and math.isfinite(value) and value > 0, (key, d)


# --- MAT-files and LVM files ------------------------------------------------------------------


def _log_file_bytes(kind: str) -> bytes:
    """A valid free-swing log of 100 samples as a MAT-file (compressed or not) or an LVM file."""
    import io

    from scipy.io import savemat

    t = 0.01 * np.arange(100)
    angle = 0.3 * np.cos(4.7 * t)
    if kind == "lvm":
        head = (
            "LabVIEW Measurement\t\nSeparator\tTab\nDecimal_Separator\t.\nX_Columns\tOne\n"
            "***End_of_Header***\t\n\t\nChannels\t1\t\nSamples\t100\t\nX0\t0\t\n"
            "Delta_X\t0.01\t\n***End_of_Header***\t\nX_Value\tpendulum_angle_rad\tComment\n"
        )
        return (head + "".join(f"{a!r}\t{b!r}\n" for a, b in zip(t, angle))).encode()
    out = io.BytesIO()
    columns = {"time_s": t, "pendulum_angle_rad": angle}
    savemat(out, columns, do_compression=kind == "mat-compressed")
    return out.getvalue()


@settings(max_examples=8 * SCALE)
@given(
    st.sampled_from(["lvm", "mat", "mat-compressed"]),
    st.lists(st.tuples(st.integers(0, 1 << 30), st.integers(0, 255)), min_size=1, max_size=12),
    st.one_of(st.none(), st.integers(0, 1 << 30)),
)
def test_a_corrupted_mat_or_lvm_file_is_read_or_refused_in_one_line(
    tmp_path_factory, kind, flips, cut
):
    """Bytes of a valid MAT-file or LVM file overwritten at random (past a MAT-file's text
    header), and the file perhaps cut short. Expected: read, or refused with a CoopError; never
    another exception or a crash of this process (scipy's reader crashed on some: issue 20's
    "every input works or gets one clear line")."""
    from coop.errors import CoopError
    from coop.identification import logs

    raw = bytearray(_log_file_bytes(kind))
    start = 0 if kind == "lvm" else 128
    for at, value in flips:
        raw[start + at % (len(raw) - start)] = value
    if cut is not None:
        raw = raw[: start + cut % (len(raw) - start)]
    path = tmp_path_factory.mktemp("formats") / ("run.lvm" if kind == "lvm" else "run.mat")
    path.write_bytes(bytes(raw))
    for gaps in (False, True):
        try:
            logs.read_columns(path, logs.KINDS["pendulum"], missing=gaps, restarts=gaps)
        except CoopError as exc:
            assert "\n" not in str(exc), str(exc)


# --- The API -----------------------------------------------------------------------------------

junk = st.one_of(
    st.none(),
    st.integers(),
    st.floats(allow_nan=True),
    st.text(max_size=3),
    st.lists(st.integers(), max_size=3),
    st.just(object()),
    st.just(np.array([[1 + 1j]])),
)


@given(
    st.sampled_from(
        [
            "network",
            "design",
            "plant",
            "one_based",
            "compare",
            "h2_norm",
            "loss_study",
            "switched_system",
            "certify",
            "corollary_4_1",
            "corollary_2_1_search",
            "theorem_2_2_grid",
        ]
    ),
    junk,
    junk,
)
def test_any_api_call_raises_only_coop_errors(name, a, b):
    calls = {
        "network": lambda: coop.network(a, h=b),
        "design": lambda: coop.design(a, kappa=b),
        "plant": lambda: coop.plant(a, b, [[1]], [[0]], [[1]]),
        "one_based": lambda: coop.one_based(a),
        "compare": lambda: coop.compare(a, b),
        "h2_norm": lambda: coop.h2_norm(a),
        "loss_study": lambda: coop.loss_study(a, b, 10),
        "switched_system": lambda: coop.switched_system(a, b, [[1]]),
        # the functions that take a network or a switched system built by coop
        "certify": lambda: coop.certify(a, b, []),
        "corollary_4_1": lambda: coop.corollary_4_1(a, b, [0]),
        "corollary_2_1_search": lambda: coop.corollary_2_1_search(a, b),
        "theorem_2_2_grid": lambda: coop.theorem_2_2_grid(a, b),
    }
    try:
        calls[name]()
    except coop.CoopError as exc:
        assert str(exc).strip()


def test_memory_stayed_bounded():
    """Runs last in this module: the peak resident size of the process that ran every draw
    above."""
    peak_kib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    assert peak_kib < MEMORY_BOUND_KIB + 1024 * 1024, peak_kib  # + the test process's own ~1 GiB
