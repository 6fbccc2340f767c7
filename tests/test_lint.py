"""The linted tree (issue 24): ruff's checks (pycodestyle errors and warnings, pyflakes) and its
formatter hold the library, the tests, the benchmarks and the book's scripts at 99 columns
(``[tool.ruff]`` in pyproject.toml); the notebooks get the same checks at their own 79 columns
(``notebooks/ruff.toml``; their formatting and width are held by tests/test_notebook_style.py).

Evidence: a property of the committed sources.
"""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TREE = ["coop", "tests", "benchmarks", "book/execute.py", "book/print_pdf.py", "book/_ext"]


def _ruff(*args):
    return subprocess.run(
        [sys.executable, "-m", "ruff", *args, *TREE], cwd=ROOT, capture_output=True, text=True
    )


def test_ruff_check_passes():
    run = _ruff("check", "--output-format", "concise")
    assert run.returncode == 0, run.stdout + run.stderr


def test_ruff_format_is_applied():
    run = _ruff("format", "--check")
    assert run.returncode == 0, "run `.venv/bin/ruff format` on:\n" + run.stdout + run.stderr


def test_ruff_check_passes_on_the_notebooks():
    run = subprocess.run(
        [sys.executable, "-m", "ruff", "check", "--output-format", "concise", "."],
        cwd=ROOT / "notebooks",
        capture_output=True,
        text=True,
    )
    assert run.returncode == 0, run.stdout + run.stderr
