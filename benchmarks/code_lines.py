"""Count the library's code: statements, not docstrings, comments or blank lines (issue 24).

Usage: python benchmarks/code_lines.py [--at REV] [--since REV [--by-commit]] [--physical]

Counts, per package of ``coop/`` (a top-level module is its own package), the *logical* lines
of code: Python statements (``NEWLINE`` tokens) outside docstrings. Unlike physical lines, the
count does not change when a formatter splits a long call over several lines, so it measures
what the code does, not how it is laid out. ``--at REV`` counts a git revision's tree instead of
the working tree. ``--since REV`` splits the modules into those that existed at ``REV``
("today's", when the issue was written) and those added since; a module renamed since ``REV``
counts as the one it was.

``--by-commit`` (with ``--since``) prints, for every commit on the first-parent line since
``REV``, how many logical lines it added to the modules that existed at ``REV`` and to the new
ones, so that a total can be split by the work that grew it (issue 24's target was set for the
modules of its day, and later issues added to them).

``--physical`` counts instead as the issue did: physical lines that are not blank, not only a
comment and not in a docstring, each file first formatted by ruff (``pyproject.toml``), so
that a tree formatted since and one formatted never are laid out alike. (Issue 24's 5,342 is
this count of the modules at 1bd03ac without the formatting.)
"""

from __future__ import annotations

import argparse
import ast
import io
import subprocess
import sys
import tokenize
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _docstrings(source: str) -> list[tuple[int, int]]:
    """``(first, last)`` line of every module, class and function docstring."""
    spans = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if (
                body
                and isinstance(body[0], ast.Expr)
                and isinstance(body[0].value, ast.Constant)
                and isinstance(body[0].value.value, str)
            ):
                spans.append((body[0].lineno, body[0].end_lineno))
    return spans


def logical_lines(source: str) -> int:
    """Statements outside docstrings."""
    doc_ends = {last for _, last in _docstrings(source)}
    return sum(
        1
        for tok in tokenize.generate_tokens(io.StringIO(source).readline)
        if tok.type == tokenize.NEWLINE and tok.start[0] not in doc_ends
    )


def physical_lines(source: str) -> int:
    """Non-blank lines that are neither only a comment nor part of a docstring."""
    doc = {i for first, last in _docstrings(source) for i in range(first, last + 1)}
    return sum(
        1
        for i, line in enumerate(source.splitlines(), 1)
        if line.strip() and not line.strip().startswith("#") and i not in doc
    )


def formatted(source: str) -> str:
    """``source`` as ``ruff format`` lays it out with the project's settings."""
    return subprocess.run(
        [sys.executable, "-m", "ruff", "format", "--stdin-filename", "x.py", "-"],
        input=source,
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    ).stdout


def _git(*args: str) -> str:
    return subprocess.run(
        ["git", *args], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout


def _files(rev: str | None) -> dict[str, str]:
    if rev is None:
        return {
            p.relative_to(ROOT).as_posix(): p.read_text() for p in (ROOT / "coop").rglob("*.py")
        }
    names = _git("ls-tree", "-r", "--name-only", rev, "coop").split()
    return {n: _git("show", f"{rev}:{n}") for n in names if n.endswith(".py")}


def _renames(rev: str, until: str = "HEAD") -> dict[str, str]:
    """Path at ``rev`` -> path at ``until`` of every module renamed between them, following
    each commit's renames (a module renamed and then grown is still the module it was)."""
    log = _git(
        "log",
        "--reverse",
        "--name-status",
        "-M",
        "--diff-filter=R",
        "--format=",
        f"{rev}..{until}",
        "--",
        "coop",
    )
    now = {}  # path at rev -> path at until
    for line in log.splitlines():
        if line.startswith("R"):
            _, old, new = line.split("\t")
            origin = next((o for o, cur in now.items() if cur == old), old)
            now[origin] = new
    return now


def renamed_since(rev: str) -> dict[str, str]:
    """Today's path of every module renamed since ``rev`` -> its path at ``rev``."""
    return {cur: origin for origin, cur in _renames(rev).items()}


def package(rel: str) -> str:
    parts = Path(rel).relative_to("coop").parts
    return parts[0] if len(parts) > 1 else Path(parts[0]).stem


def _existing(rev: str, since: str, base: set[str]) -> tuple[int, int]:
    """Logical lines at ``rev`` of the modules that existed at ``since`` and of the new ones."""
    was = {cur: origin for origin, cur in _renames(since, rev).items()}  # at rev -> at since
    counts = [0, 0]
    for rel, text in _files(rev).items():
        counts[0 if was.get(rel, rel) in base else 1] += logical_lines(text)
    return counts[0], counts[1]


def by_commit(since: str) -> None:
    """One row per first-parent commit since ``since``: lines it added to the existing and to
    the new modules, and the totals after it."""
    base = set(_files(since))
    before = _existing(since, since, base)
    print(f"{'existing':>8} {'new':>6} {'total':>6}  commit (total: the existing modules')")
    print(f"{'':>8} {'':>6} {before[0]:>6}  {since} (the start)")
    for rev in _git("rev-list", "--reverse", "--first-parent", f"{since}..HEAD").split():
        after = _existing(rev, since, base)
        subject = _git("log", "-1", "--format=%h %s", rev).strip()[:72]
        print(f"{after[0] - before[0]:>+8} {after[1] - before[1]:>+6} {after[0]:>6}  {subject}")
        before = after


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--at", help="count this git revision instead of the working tree")
    ap.add_argument("--since", help="split the modules into those at this revision and new ones")
    ap.add_argument(
        "--by-commit",
        action="store_true",
        help="with --since: each commit's lines added to the existing and the new modules",
    )
    ap.add_argument(
        "--physical", action="store_true", help="physical lines after ruff format (the issue's)"
    )
    args = ap.parse_args()
    if args.by_commit:
        if not args.since:
            ap.error("--by-commit needs --since REV")
        by_commit(args.since)
        return
    files = _files(args.at)
    base = set(_files(args.since)) if args.since else set(files)
    was = renamed_since(args.since) if args.since else {}
    counts: dict[str, dict[str, int]] = defaultdict(lambda: {"existing": 0, "new": 0})
    for rel, text in sorted(files.items()):
        n = physical_lines(formatted(text)) if args.physical else logical_lines(text)
        counts[package(rel)]["existing" if was.get(rel, rel) in base else "new"] += n
    print(f"{'package':<16} {'existing':>9} {'new':>7}")
    for name, c in sorted(counts.items()):
        print(f"{name:<16} {c['existing']:>9} {c['new']:>7}")
    total = {k: sum(c[k] for c in counts.values()) for k in ("existing", "new")}
    print(f"{'total':<16} {total['existing']:>9} {total['new']:>7}")


if __name__ == "__main__":
    main()
