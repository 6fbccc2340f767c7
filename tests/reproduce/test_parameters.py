"""Notebook parameters (issue 20, class 9): a wrongly typed papermill value stops the notebook
at once with one message naming it, and relative folders are read from the project's
``notebooks/``, never from the caller's working directory."""

import time
from pathlib import Path

import pytest

from coop.errors import InputError
from coop.reproduce import parameters as P

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize(
    "validator, value, words",
    [
        (P.list_of(P.count), 5, "a non-empty list, each entry an integer >= 1"),
        (P.list_of(P.count), [2, 0], "a non-empty list, each entry an integer >= 1"),
        (P.positive, "0.2", "a finite number > 0"),
        (P.positive, float("nan"), "a finite number > 0"),
        (P.count, True, "an integer >= 1"),
        (P.choice("impulse", "average"), "impluse", "one of 'impulse', 'average'"),
        (P.boolean, "yes", "True or False"),
        (P.optional(P.positive), -1, "None or a finite number > 0"),
    ],
)
def test_a_wrong_value_names_the_parameter(validator, value, words):
    with pytest.raises(InputError, match="notebook parameter x") as info:
        P.check({"x": value}, x=validator)
    assert words in str(info.value) and repr(value) in str(info.value)


def test_relative_folders_are_read_from_the_notebooks_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    got = P.check({"ledger_dir": "../book/_generated/ledgers"}, ledger_dir=P.folder)
    assert Path(got["ledger_dir"]) == ROOT / "book" / "_generated" / "ledgers"
    assert P.check({"f": str(tmp_path)}, f=P.folder)["f"] == str(tmp_path)  # absolute: kept


@pytest.mark.notebooks
def test_a_mistyped_papermill_parameter_fails_at_once(tmp_path):
    papermill = pytest.importorskip("papermill")
    start = time.monotonic()
    with pytest.raises(papermill.PapermillExecutionError) as info:
        papermill.execute_notebook(
            str(ROOT / "notebooks" / "04_cooperative_control.ipynb"),
            str(tmp_path / "out.ipynb"),
            parameters={"kappa_sweep": 5, "ledger_dir": str(tmp_path)},
            kernel_name="python3",
            cwd=str(tmp_path),
            progress_bar=False,
        )
    assert "notebook parameter kappa_sweep" in str(info.value)
    assert time.monotonic() - start < 20  # the check cell, not 20 s of work first


def test_shipped_logs_are_told_from_someone_elses(tmp_path):
    """Expected: a copy of the shipped real IP02 logs counts as shipped (same names, same bytes);
    the same folder with one file changed by one byte, with one file more, or with one file
    fewer does not, nor does an empty folder (a unit check of the rule that decides whether
    chapter 3's real-rig targets bind)."""
    shipped = ROOT / "data" / "real" / "ip02_dfki" / "converted"
    copy = tmp_path / "copy"
    copy.mkdir()
    for p in shipped.glob("*.csv"):
        (copy / p.name).write_bytes(p.read_bytes())
    assert P.shipped(copy, shipped)
    first = sorted(copy.glob("*.csv"))[0]
    data = first.read_bytes()
    first.write_bytes(data[:-1] + (b"0" if data[-1:] != b"0" else b"1"))
    assert not P.shipped(copy, shipped)
    first.write_bytes(data)
    (copy / "extra.csv").write_bytes(data)
    assert not P.shipped(copy, shipped)
    (copy / "extra.csv").unlink()
    first.unlink()
    assert not P.shipped(copy, shipped)
    empty = tmp_path / "empty"
    empty.mkdir()
    assert not P.shipped(empty, empty)
