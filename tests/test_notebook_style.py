"""The notebooks' code as a student reads it in the book and the PDF: formatted by ruff at 79
columns (notebooks/ruff.toml), and no line wider than the code box (79 characters).

Evidence: a property of the committed sources (issue 23: code cut on screen and in print).
"""

import json
import subprocess
import sys
from pathlib import Path

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
WIDTH = 79


def test_notebook_code_is_ruff_formatted():
    run = subprocess.run(
        [sys.executable, "-m", "ruff", "format", "--check", str(NOTEBOOKS)],
        capture_output=True,
        text=True,
    )
    assert run.returncode == 0, (
        "run `.venv/bin/ruff format notebooks/`:\n" + run.stdout + run.stderr
    )


def test_no_notebook_code_line_is_wider_than_the_code_box():
    wide = []
    for path in sorted(NOTEBOOKS.glob("*.ipynb")):
        for n, cell in enumerate(json.loads(path.read_text())["cells"]):
            if cell["cell_type"] != "code":
                continue
            for line in "".join(cell["source"]).splitlines():
                if len(line) > WIDTH:
                    wide.append(f"{path.name}, cell {n}: {len(line)} columns: {line.strip()[:60]}")
    assert not wide, "\n".join(wide)


def test_figures_use_the_book_style_and_no_smaller_text():
    """Every notebook that draws applies coop.reproduce.figure_style (print width, text of at
    least MIN_FONT_PT) and sets no smaller font size of its own."""
    import re

    from coop.reproduce.figure_style import MIN_FONT_PT

    for path in sorted(NOTEBOOKS.glob("*.ipynb")):
        code = "\n".join(
            "".join(c["source"])
            for c in json.loads(path.read_text())["cells"]
            if c["cell_type"] == "code"
        )
        if "plt.subplots" not in code:
            continue
        assert "figure_style.apply()" in code, path.name
        assert "rcParams" not in code, f"{path.name}: set the style in coop.reproduce.figure_style"
        sizes = [float(v) for v in re.findall(r"\b(?:fontsize|labelsize)=([0-9.]+)", code)]
        small = [v for v in sizes if v < MIN_FONT_PT]
        assert not small, f"{path.name}: text smaller than {MIN_FONT_PT} pt: {small}"
        for w in re.findall(r"figsize=\(([0-9.]+),", code):
            assert float(w) <= 6.5, f"{path.name}: figsize width {w} in"


def test_tables_use_the_book_style():
    """Every notebook that shows a DataFrame applies coop.reproduce.table_style (six significant
    figures, no text cut short) and sets no pandas display option of its own: before, seven
    notebooks each set the number format, and none the cell width, so pandas cut 73 cells."""
    for path in sorted(NOTEBOOKS.glob("*.ipynb")):
        code = "\n".join(
            "".join(c["source"])
            for c in json.loads(path.read_text())["cells"]
            if c["cell_type"] == "code"
        )
        assert "set_option" not in code, f"{path.name}: set it in coop.reproduce.table_style"
        if "pd.DataFrame" in code or "to_frame()" in code:
            assert "table_style.apply()" in code, path.name


def test_every_notebook_assertion_says_what_failed():
    """A student who runs a chapter with other parameters and breaks one of its checks reads
    what was expected and what came out (with the parameter to change where one is to blame),
    not a bare ``AssertionError``: every ``assert`` in the notebooks' code carries a message.
    Expected: none without one (there were 32 before, e.g. chapter 5's weight recovery with
    ``-p weight_starts 2``)."""
    import ast

    bare = []
    for path in sorted(NOTEBOOKS.glob("*.ipynb")):
        for n, cell in enumerate(json.loads(path.read_text())["cells"]):
            if cell["cell_type"] != "code":
                continue
            source = "\n".join(
                line
                for line in "".join(cell["source"]).splitlines()
                if not line.lstrip().startswith(("%", "!"))
            )
            for node in ast.walk(ast.parse(source)):
                if isinstance(node, ast.Assert) and node.msg is None:
                    bare.append(f"{path.name}, cell {n}, line {node.lineno}")
    assert not bare, "assertions without a message:\n" + "\n".join(bare)
