"""Every command shown in a ``console`` block of README.md, book/teaching.md and book/intro.md
runs and exits 0, so a documented command can never fail silently.

The commands run in order, in a scratch folder that links the repository's ``.venv``, ``data``
and ``notebooks`` (so their relative paths work), holds the teaching page's ``my_plants.yaml``,
and links the IP02 logs under the bare names the teaching page uses. Optional ``[--flag]``
groups are dropped. Notebook runs get the smoke test's small parameters (``conftest.SMALL``)
for the settings a command does not give; where a documented setting would take minutes
(``LONG``), the small value replaces it. A notebook command that then asks for exactly the
smoke test's run (``tests/test_notebooks.py``, which runs every notebook with ``SMALL``) is not
run a second time: it is checked to resolve (the notebook exists and has every parameter the
command sets), which is what the smoke run cannot check (issue 24). ``make book``, ``make
test`` and ``make html EDITION=student`` are not run here: ``.ci/run`` runs them on a fresh
clone.
"""

import glob
import os
import re
import shlex
import subprocess
from pathlib import Path

import nbformat
import pytest
from conftest import SMALL

ROOT = Path(__file__).resolve().parents[2]
DOCS = [ROOT / "README.md", ROOT / "book" / "teaching.md", ROOT / "book" / "intro.md"]
#: Documented notebook settings replaced by the small ones (notebook, parameter).
LONG = {
    ("02_switched_systems.ipynb", "kappa_max"),
    ("02_switched_systems.ipynb", "metzler_step"),
    ("05_experiment.ipynb", "trials"),
    ("05_experiment.ipynb", "horizon_s"),
}
SKIP = ("make book", "make test", "make html")


def documented_commands(doc: Path):
    text = doc.read_text()
    for block in re.findall(r"```console\n(.*?)```", text, re.S):
        for line in re.sub(r"\\\n\s*", " ", block).splitlines():
            line = re.sub(r"\s\[--?[^\]]*\]", "", line).strip()
            if line and not line.startswith("#") and not line.startswith(SKIP):
                yield line


def _small_notebook_args(line: str, ledger_dir: Path) -> str:
    """The papermill command with small settings: LONG ones replaced, missing ones added.
    (Papermill applies -p after -y, so a documented -p value is replaced in place.)"""
    words = shlex.split(line, comments=True)
    notebook = Path(words[1]).name
    small = SMALL.get(notebook, {})
    given = _papermill_settings(line)[1]
    for i, w in enumerate(words[:-2]):
        if w == "-p" and (notebook, words[i + 1]) in LONG:
            words[i + 2] = repr(small[words[i + 1]])
    for key, value in small.items():
        if key not in given:
            words += ["-y", f"{key}: {value!r}".replace("'", '"')]
    words += ["-p", "ledger_dir", str(ledger_dir)]
    return shlex.join(words)


def _papermill_settings(line: str) -> tuple[str, dict]:
    """The notebook of a documented papermill command and the settings it gives (text)."""
    words = shlex.split(line, comments=True)
    given = {}
    for i, w in enumerate(words[:-2]):
        if w == "-p":
            given[words[i + 1]] = words[i + 2]
        elif w == "-y":
            key, _, value = words[i + 1].partition(":")
            given[key.strip()] = value.strip()
    return words[1], given


def _is_the_smoke_run(line: str) -> bool:
    """Whether the command, with small settings, is the smoke test's run of its notebook."""
    notebook, given = _papermill_settings(line)
    small = SMALL.get(Path(notebook).name, {})
    return all(
        (Path(notebook).name, k) in LONG or (k in small and str(small[k]) == v)
        for k, v in given.items()
    )


def _resolves(line: str, cwd: Path) -> str:
    """Empty if the notebook exists and has every parameter the command sets, else why not."""
    notebook, given = _papermill_settings(line)
    path = cwd / notebook
    if not path.exists():
        return f"no notebook {notebook}"
    cell = next(
        c.source
        for c in nbformat.read(path, as_version=4).cells
        if "parameters" in c.metadata.get("tags", [])
    )
    names = set(re.findall(r"^(\w+)\s*=", cell, re.M))
    unknown = sorted(set(given) - names)
    return f"{notebook} has no parameter {unknown}" if unknown else ""


def _contract_run(line: str, cwd: Path) -> str:
    """The JSON contract's command (``tests/cli/test_json_contract.py`` runs it with ``--json``)
    that a documented command is, once bash has expanded its file patterns; empty if none."""
    from test_json_contract import CONTRACT

    words = shlex.split(line, comments=True)
    if words[:3] != [".venv/bin/python", "-m", "coop"]:
        return ""
    argv = [m for w in words[3:] for m in (sorted(glob.glob(w, root_dir=cwd)) or [w])]
    for name, c in CONTRACT.items():
        if [w for w in c["argv"] if w not in ("--json", "--quiet")] == argv:
            return name
    return ""


def _teaching_spec() -> str:
    text = (ROOT / "book" / "teaching.md").read_text()
    return re.search(r"```yaml\n(h: .*?)```", text, re.S).group(1)


@pytest.fixture(scope="module")
def workspace(tmp_path_factory):
    ws = tmp_path_factory.mktemp("documented")
    for name in (".venv", "data", "notebooks"):
        os.symlink(ROOT / name, ws / name)
    for log in (ROOT / "data" / "ip02").glob("*.csv"):
        os.symlink(log, ws / log.name)
    (ws / "my_plants.yaml").write_text(_teaching_spec())
    return ws


def test_a_documented_notebook_command_is_checked_to_resolve(workspace):
    """What the documented commands test adds to the smoke run: a misspelt parameter or
    notebook in the docs fails, and only a command asking for the smoke run is skipped."""
    good = ".venv/bin/papermill notebooks/02_switched_systems.ipynb out.ipynb -p kappa_max 7"
    assert _is_the_smoke_run(good) and not _resolves(good, workspace)
    assert "no parameter ['kapa_max']" in _resolves(
        good.replace("kappa_max", "kapa_max"), workspace
    )
    assert "no notebook" in _resolves(good.replace("02_switched", "02_switch"), workspace)
    assert not _is_the_smoke_run(
        ".venv/bin/papermill notebooks/04_cooperative_control.ipynb out.ipynb -p kappa 6"
    )
    assert _is_the_smoke_run(
        ".venv/bin/papermill notebooks/03_identification.ipynb o.ipynb -p fit_method 63%"
    )


def test_a_documented_command_the_contract_runs_is_found(workspace):
    """The README's suspension fit is the JSON contract's (its pattern expanded), so it runs
    once; a command with other options is not taken for it."""
    line = next(c for c in documented_commands(DOCS[0]) if "identify suspension" in c)
    assert _contract_run(line, workspace) == "identify-suspension"
    assert not _contract_run(line.replace("validation_*", "validation_road_*"), workspace)
    assert not _contract_run("cc -c x.c", workspace)


def test_the_docs_show_commands():
    assert sum(1 for doc in DOCS for _ in documented_commands(doc)) >= 15
    assert any("63%" in c for c in documented_commands(DOCS[1]))  # chapter 3, the thesis's methods


@pytest.mark.slow
@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.name)
def test_documented_commands_run(doc, workspace):
    failures = []
    for line in documented_commands(doc):
        command = line
        if "papermill " in line:
            if _is_the_smoke_run(line):
                why = _resolves(line, workspace)
                if why:
                    failures.append(f"{line}\n  {why}")
                continue
            command = _small_notebook_args(line, workspace / "ledgers")
        elif _contract_run(line, workspace):
            continue  # the JSON contract test runs exactly this command
        res = subprocess.run(
            ["bash", "-c", command],
            cwd=workspace,
            capture_output=True,
            text=True,
            timeout=900,
            stdin=subprocess.DEVNULL,
        )
        if res.returncode != 0:
            failures.append(
                f"{line}\n  exit {res.returncode}: {res.stderr.strip().splitlines()[-1:]}"
            )
    assert not failures, "documented commands that fail:\n" + "\n".join(failures)
