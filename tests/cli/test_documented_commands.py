"""Every command shown in a ``console`` block of README.md, book/teaching.md and book/intro.md
runs and exits 0, so a documented command can never fail silently.

The commands run in order, in a scratch folder that links the repository's ``.venv``, ``data``
and ``notebooks`` (so their relative paths work), holds the teaching page's ``my_plants.yaml``,
and links the IP02 logs under the bare names the teaching page uses. Optional ``[--flag]``
groups are dropped. Notebook runs get the smoke test's small parameters (``conftest.SMALL``)
for the settings a command does not give; where a documented setting would take minutes
(``LONG``), the small value replaces it. ``make book``, ``make test`` and ``make html
EDITION=student`` are
not run here: ``.ci/run`` runs them on a fresh clone.
"""

import os
import re
import shlex
import subprocess
from pathlib import Path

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
    given = set()
    for i, w in enumerate(words[:-2]):
        if w == "-p":
            key = words[i + 1]
            given.add(key)
            if (notebook, key) in LONG:
                words[i + 2] = repr(small[key])
        elif w == "-y":
            given.add(words[i + 1].split(":")[0].strip())
    for key, value in small.items():
        if key not in given:
            words += ["-y", f"{key}: {value!r}".replace("'", '"')]
    words += ["-p", "ledger_dir", str(ledger_dir)]
    return shlex.join(words)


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
            command = _small_notebook_args(line, workspace / "ledgers")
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
