"""Execute every notebook in ``notebooks/`` with papermill into ``book/chapters/``.

Used by ``make book``. The notebooks run with ``notebooks/`` as working
directory (as in a plain Jupyter session), in file-name order, so that the
"reproduced" summary notebook runs last and reads the ledgers the chapters
wrote. Timings and versions go to ``book/_generated/status.json``.

Usage: python book/execute.py [--timeout SECONDS] [--jobs N] [-p NAME VALUE ...]
Parameters given with ``-p`` are passed to every notebook that declares them. ``--jobs N`` runs
up to N chapters side by side (each notebook is its own kernel process); the summary pages
("9x") run after all of them.
"""

from __future__ import annotations

import argparse
import ast
import concurrent.futures
import json
import os
import platform
import shutil
import sys
import threading
import time
from importlib import metadata
from pathlib import Path

import nbformat
import papermill
import psutil

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = ROOT / "notebooks"
OUT = ROOT / "book" / "chapters"
GENERATED = ROOT / "book" / "_generated"
PACKAGES = [
    "numpy",
    "scipy",
    "cvxpy",
    "clarabel",
    "control",
    "matplotlib",
    "pandas",
    "papermill",
    "jupyter-book",
]


def declared_parameters(path: Path) -> set[str]:
    nb = nbformat.read(path, as_version=4)
    names = set()
    for cell in nb.cells:
        if cell.cell_type == "code" and "parameters" in cell.metadata.get("tags", []):
            for node in ast.parse(cell.source).body:
                if isinstance(node, ast.Assign):
                    names.update(t.id for t in node.targets if isinstance(t, ast.Name))
    return names


def bookkeeping(source: str) -> bool:
    """Whether a code cell is bookkeeping a student need not read: it records ledger rows, or
    consists only of asserts and ``glue`` calls (values for the prose)."""
    if "ledger." in source:
        return True
    try:
        body = ast.parse(source).body
    except SyntaxError:
        return False

    def quiet(node):
        if isinstance(node, ast.Assert):
            return True
        if isinstance(node, ast.Expr) and isinstance(node.value, ast.Call):
            return getattr(node.value.func, "id", "") == "glue"
        if isinstance(node, (ast.For, ast.If)):
            return all(quiet(n) for n in node.body + node.orelse)
        return False

    return bool(body) and all(quiet(n) for n in body)


def tidy(path: Path, summary: bool) -> None:
    """Tags for the book: drop papermill's injected-parameters cell (it shows this machine's
    paths); on the summary pages hide the code, showing only what it computed; on the chapter
    pages fold the bookkeeping cells (ledger rows, asserts, glue) behind a "show code" button,
    so a page shows prose, equations, results and the calls a student should read."""
    nb = nbformat.read(path, as_version=4)
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        tags = cell.metadata.setdefault("tags", [])
        if "injected-parameters" in tags:
            tags.append("remove-cell")
        elif summary:
            tags.append("remove-input")
        elif bookkeeping(cell.source) and not {
            "remove-cell",
            "remove-input",
            "hide-input",
            "hide-cell",
        } & set(tags):
            tags.append("hide-input")
    nbformat.write(nb, path)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--timeout", type=int, default=1800, help="per-cell timeout [s]")
    parser.add_argument(
        "--jobs", type=int, default=1, help="chapters executed side by side (default 1)"
    )
    parser.add_argument(
        "-p",
        nargs=2,
        action="append",
        default=[],
        metavar=("NAME", "VALUE"),
        help="a parameter (value parsed as a Python literal when possible)",
    )
    args = parser.parse_args()
    if args.jobs < 1:
        parser.error(f"--jobs: expected a whole number >= 1 (BOOK_JOBS), got {args.jobs}")
    extra = {}
    for name, value in args.p:
        try:
            extra[name] = ast.literal_eval(value)
        except (ValueError, SyntaxError):
            extra[name] = value

    if OUT.exists():
        shutil.rmtree(OUT)
    OUT.mkdir(parents=True)
    ledgers = GENERATED / "ledgers"
    if ledgers.exists():
        shutil.rmtree(ledgers)
    ledgers.mkdir(parents=True)

    status = {
        "python": platform.python_version(),
        "machine": platform.platform(),
        "processor": platform.machine(),
        "cores": os.cpu_count(),
        "built": time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime()),
        "versions": {p: metadata.version(p) for p in PACKAGES},
        "notebooks": [],
        "jobs": args.jobs,
    }
    (GENERATED / "status.json").write_text(json.dumps(status, indent=1))
    status_lock = threading.Lock()  # chapters side by side record their times one at a time

    def say(line: str) -> None:  # one write a line: chapters side by side never share one
        sys.stdout.write(line + "\n")
        sys.stdout.flush()

    def run(path: Path) -> None:
        params = {k: v for k, v in extra.items() if k in declared_parameters(path)}
        params["ledger_dir"] = str(ledgers)
        if "handout_dir" in declared_parameters(path):
            params["handout_dir"] = str(GENERATED / "lab")
        if "status_file" in declared_parameters(path):
            params["status_file"] = str(GENERATED / "status.json")
        say(f"executing {path.name} {params}")
        start = time.perf_counter()
        papermill.execute_notebook(
            str(path),
            str(OUT / path.name),
            parameters=params,
            kernel_name="python3",
            cwd=str(NOTEBOOKS),
            execution_timeout=args.timeout,
            progress_bar=False,
        )
        elapsed = time.perf_counter() - start
        tidy(OUT / path.name, summary=path.name.startswith("9"))
        say(f"  {path.name} done in {elapsed:.1f} s")
        with status_lock:
            status["notebooks"].append({"notebook": path.name, "seconds": round(elapsed, 2)})
            status["notebooks"].sort(key=lambda row: row["notebook"])
            # written after every notebook, so that the status page (run last) sees the others
            (GENERATED / "status.json").write_text(json.dumps(status, indent=1))

    # The chapters in file-name order, up to --jobs at a time; the summary pages ("9x") read
    # every chapter's ledger and the status, so they run after them, one by one. (Two chapters
    # side by side once took far longer on this 2-core machine, chapter 3 230 s instead of 85 s,
    # while each kernel's BLAS ran two threads; with one thread each, as the Makefile sets, they
    # are no slower side by side than alone: chapter 3 96 s against 100 s, chapter 5 92 s
    # against 91 s, measured on 2026-12-20.)
    paths = sorted(NOTEBOOKS.glob("*.ipynb"))
    chapters = [p for p in paths if not p.name.startswith("9")]
    start = time.perf_counter()
    with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
        futures = [pool.submit(run, path) for path in chapters]
        try:
            for done in concurrent.futures.as_completed(futures):
                done.result()  # the first failure fails the build, as in a serial run ...
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)  # ... and no chapter starts after it
            # The kernels run in sessions of their own (jupyter_client), so a Ctrl-C reaches
            # only this process, whose threads would wait for the running chapters to end (66 s
            # measured): end the kernels, also one a thread started a moment ago, and the
            # threads' papermill calls return at once.
            while not all(f.done() for f in futures):
                for kernel in psutil.Process().children(recursive=True):
                    kernel.kill()
                concurrent.futures.wait(futures, timeout=0.5)
            raise
    status["chapters_wall_seconds"] = round(time.perf_counter() - start, 2)
    for path in paths:
        if path not in chapters:
            run(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
