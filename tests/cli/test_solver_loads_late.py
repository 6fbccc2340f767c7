"""The solver stack (cvxpy, about 1.5 s to import) loads only where an SDP is posed with it
(issue 24): a refused option answers at once, and the fast engine, which assembles its SDPs for
Clarabel itself, never loads it.

Kind of evidence: a property of the process (which modules it imported), checked in a fresh
interpreter; no number. Chapter 2's search, whose SDPs are posed in cvxpy, is the case that
shows the check can fail.
"""

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
ACADEMIC = str(ROOT / "data" / "specs" / "chapter4_academic.yaml")
SWITCHED = str(ROOT / "data" / "specs" / "chapter2_example.yaml")

#: Valid specs with one bad option each: every one is refused (exit 2) before a solver loads.
REFUSED = [
    ["design", ACADEMIC, "--kappa", "0"],
    ["design", ACADEMIC, "--workers", "0"],
    ["compare", ACADEMIC, "--kappa", "4", "--loss", "2"],
    ["compare", ACADEMIC, "--kappa", "4", "--trials", "0"],
    ["compare", ACADEMIC, "--kappa", "x"],
    ["switched", SWITCHED, "--metzler-step", "0.3"],
    ["analyze", ACADEMIC, "--sequence", "1,3"],
    ["export", ACADEMIC, "--design", "missing.json", "--target", "c", "--out", "out"],
    ["lab", "start", ACADEMIC, "--design", "missing.json"],
]


def _loaded(code: str, cwd) -> dict:
    """Run ``code`` in a fresh interpreter; it leaves its result in ``out``, returned with
    whether cvxpy was imported."""
    report = "print(json.dumps({'out': out, 'cvxpy': 'cvxpy' in sys.modules}))"
    script = f"import json, sys\n{code}\n{report}"
    res = subprocess.run(
        [sys.executable, "-c", script], cwd=cwd, capture_output=True, text=True, timeout=300
    )
    assert res.returncode == 0, res.stderr
    return json.loads(res.stdout.splitlines()[-1])


def test_a_refused_option_does_not_load_the_solver_stack(tmp_path):
    """Expected: exit 2 for each of :data:`REFUSED`, with cvxpy never imported."""
    code = f"from coop.cli import main\nout = [main(argv) for argv in {REFUSED!r}]"
    res = _loaded(code, tmp_path)
    assert res["out"] == [2] * len(REFUSED)
    assert not res["cvxpy"]


def test_a_design_does_not_load_cvxpy_and_a_chapter_2_search_does(tmp_path):
    """Expected: the design of the academic example at kappa = 2 (both engines assemble their
    SDPs for Clarabel directly) finds the thesis's sequence (1 2) and leaves cvxpy unloaded;
    chapter 2's search, whose Corollary 2.1 SDPs are posed in cvxpy, loads it."""
    design = _loaded(
        "import coop\nfrom coop.examples import chapter4_academic_example\n"
        "out = list(coop.design(chapter4_academic_example(), [2]).sequence)",
        tmp_path,
    )
    search = _loaded(
        "import coop\nfrom coop.examples import chapter2_example\n"
        "out = list(coop.corollary_2_1_search(chapter2_example(), 2).best.sequence)",
        tmp_path,
    )
    assert design["out"] == [0, 1] and not design["cvxpy"]
    assert len(search["out"]) == 2 and search["cvxpy"]


def test_help_loads_neither_the_models_nor_scipy(tmp_path):
    """Expected: ``coop --help`` prints the usage (exit 0) without importing scipy or the spec
    reader (and so the plant models): it needs the parser alone."""
    code = (
        "from coop.cli import main\n"
        "try:\n    main(['--help'])\nexcept SystemExit as exc:\n    code = exc.code\n"
        "out = [code, 'scipy' in sys.modules, 'coop.spec' in sys.modules]"
    )
    assert _loaded(code, tmp_path)["out"] == [0, False, False]


def test_version_is_the_packages_and_loads_nothing_else(tmp_path):
    """Expected: ``coop --version`` prints ``coop`` and the version that pyproject.toml declares
    (the package's metadata, a source outside the command line), exit 0, without scipy."""
    import tomllib

    version = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    code = (
        "import contextlib, io\nfrom coop.cli import main\nbuf = io.StringIO()\n"
        "try:\n    with contextlib.redirect_stdout(buf):\n        main(['--version'])\n"
        "except SystemExit as exc:\n    code = exc.code\n"
        "out = [code, buf.getvalue().strip(), 'scipy' in sys.modules]"
    )
    assert _loaded(code, tmp_path)["out"] == [0, f"coop {version}", False]
