"""Notebooks: stored without outputs, each with a parameters cell, and each runs with small
parameters (a smoke test; the full runs happen in ``make book``), drawing every figure at print
width."""

import json
import os
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))

from conftest import SMALL  # noqa: E402  (small parameters, shared with the documented-commands test)


def test_there_are_notebooks():
    assert len(NOTEBOOKS) >= 3


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_committed_without_outputs(path):
    nb = json.loads(path.read_text())
    for cell in nb["cells"]:
        if cell["cell_type"] == "code":
            assert not cell.get("outputs"), f"{path.name} carries outputs"
            assert cell.get("execution_count") is None, f"{path.name} carries execution counts"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_every_cell_has_a_unique_id(path):
    """nbformat 4.5 cell ids (a missing one is a warning today and an error in future nbformat)."""
    cells = json.loads(path.read_text())["cells"]
    ids = [c.get("id") for c in cells]
    assert None not in ids, [i for i, c in enumerate(cells) if "id" not in c]
    assert len(set(ids)) == len(ids)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_has_parameters_cell(path):
    nb = nbformat.read(path, as_version=4)
    tagged = [c for c in nb.cells if "parameters" in c.metadata.get("tags", [])]
    assert len(tagged) == 1
    if path.name[0] == "0":  # chapters record what they reproduce
        assert "ledger_dir" in tagged[0].source


@pytest.fixture(scope="session")
def smoke_dir(tmp_path_factory):
    """One folder for the smoke runs: the summary notebook reads the chapters' ledgers."""
    return tmp_path_factory.mktemp("smoke")


# One test per notebook (issue 24: a failure names its notebook, and the time of each shows in
# --durations), run in this order in one process (`make test-slow`): the summary notebook (90)
# needs the chapters' ledgers.
@pytest.mark.notebooks
@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_runs_with_small_parameters(path, smoke_dir):
    papermill = pytest.importorskip("papermill")
    ledgers = smoke_dir / "ledgers"
    params = dict(SMALL.get(path.name, {}))
    if path.name == "91_status.ipynb":
        params["status_file"] = str(smoke_dir / "status.json")  # absent: the page says so
    else:
        params["ledger_dir"] = str(ledgers)
    tagged = [
        c.source
        for c in nbformat.read(path, as_version=4).cells
        if "parameters" in c.metadata.get("tags", [])
    ]
    if "handout_dir" in tagged[0]:  # the lab handout's tables: not into the tree
        params["handout_dir"] = str(smoke_dir / "lab")
    if path.name == "03_identification.ipynb":
        params["real_log_dir"] = str(_short_real_runs(smoke_dir / "real"))
    if path.name == "90_reproduced.ipynb":
        if os.environ.get("PYTEST_XDIST_WORKER") and not ledgers.exists():
            pytest.skip("needs the chapters' smoke runs in this process: run `make test-slow`")
        assert {p.stem for p in ledgers.glob("*.json")} >= CHAPTERS, "run the chapters first"
    papermill.execute_notebook(
        str(path),
        str(smoke_dir / path.name),
        parameters=params,
        kernel_name="python3",
        cwd=str(path.parent),
        execution_timeout=600,
        progress_bar=False,
    )
    # Print width (issue 23): a figure wider than the text column is shrunk when printed,
    # and its 9-pt text with it. 0.25 in allows the tight bounding box's padding.
    from coop.reproduce.figure_style import PRINT_WIDTH_IN, figure_widths_in

    wide = [
        (n, w) for n, w in figure_widths_in(smoke_dir / path.name) if w > PRINT_WIDTH_IN + 0.25
    ]
    assert not wide, f"{path.name}: figures wider than the print width (cell, inches): {wide}"
    if path.name == "04_cooperative_control.ipynb":
        # Chapter 4 ran with kappa = 2, not the thesis's 4: its comparisons with the printed
        # values are still recorded (a student sees them), each marked not binding, and none
        # stopped the run.
        ch4 = json.loads((ledgers / "04_cooperative_control.json").read_text())
        assert ch4["binding"] is False and ch4["entries"]
        assert not any(e["binding"] for e in ch4["entries"])
    if path.name == "03_identification.ipynb":
        # Expected: with someone else's short runs the real-rig section ran to its end; its
        # targets and sheet comparisons are recorded, none binding; the gap section (which
        # cuts a run into two of at least 2 s) was left out; the identities of the method
        # (runs joined with cat against the runs as files) stay binding and held.
        ch3 = json.loads((ledgers / "03_identification.json").read_text())
        real = [e for e in ch3["entries"] if e["artefact"] == "real IP02"]
        data = [e for e in real if e["kind"] == "real data"]
        same = [e for e in real if e["kind"] == "identity"]
        assert data and not any(e["binding"] for e in data)
        assert same and all(e["binding"] and e["as_expected"] for e in same)
        assert not any("split at its gap" in e["quantity"] for e in real)


def _short_real_runs(folder: Path) -> Path:
    """The shipped real IP02 runs cut to their first 260 rows (2.6 s), with their sidecars: logs
    that are not the shipped ones, too short for the targets chapter 3 sets for those. The
    first is saved as MATLAB would (a MAT-file of named vectors), so that the chapter reads a
    folder of mixed formats as the command line does."""
    import pandas as pd
    from scipy.io import savemat

    folder.mkdir(exist_ok=True)
    runs = sorted((ROOT / "data" / "real" / "ip02_dfki" / "converted").glob("*.csv"))
    for k, log in enumerate(runs):
        short = pd.read_csv(log).iloc[:260]
        if k == 0:
            savemat(folder / log.with_suffix(".mat").name, {c: short[c].to_numpy() for c in short})
        else:
            short.to_csv(folder / log.name, index=False)
        sidecar = json.loads(log.with_suffix(".json").read_text())
        sidecar["rows"] = 260
        del sidecar["sha256"]  # the checksum of the whole run, which these are not
        (folder / log.with_suffix(".json").name).write_text(json.dumps(sidecar))
    return folder


#: The chapters whose ledgers the summary notebook reads.
CHAPTERS = {
    "01_lyapunov_h2",
    "02_switched_systems",
    "03_identification",
    "04_cooperative_control",
    "05_experiment",
    "06_scaling",
    "07_beyond",
}
