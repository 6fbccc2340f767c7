"""Count the library's code lines: not docstrings, comments or blank lines (issue 24).

Usage: python benchmarks/code_lines.py [--baseline FILE] [--json]

Counts per package of ``coop/`` (a top-level module is its own package). With ``--baseline``
(a JSON list of module paths, such as ``benchmarks/code_lines_baseline.json``), modules are split
into those that existed then ("today's modules") and those added since.
"""

from __future__ import annotations

import argparse
import ast
import io
import json
import tokenize
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def code_lines(source: str) -> int:
    """Lines that carry code: not blank, not only a comment, not part of a docstring."""
    tree = ast.parse(source)
    doc_lines: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if (
                body
                and isinstance(body[0], ast.Expr)
                and isinstance(body[0].value, ast.Constant)
                and isinstance(body[0].value.value, str)
            ):
                doc_lines.update(range(body[0].lineno, body[0].end_lineno + 1))
    lines: set[int] = set()
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type in (
            tokenize.COMMENT,
            tokenize.NL,
            tokenize.NEWLINE,
            tokenize.INDENT,
            tokenize.DEDENT,
            tokenize.ENDMARKER,
            tokenize.ENCODING,
        ):
            continue
        lines.update(range(tok.start[0], tok.end[0] + 1))
    return len(lines - doc_lines)


def package(path: Path) -> str:
    rel = path.relative_to(ROOT / "coop")
    return rel.parts[0] if len(rel.parts) > 1 else rel.stem


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", type=Path)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    base = set(json.loads(args.baseline.read_text())) if args.baseline else None
    counts: dict[str, dict[str, int]] = defaultdict(lambda: {"today": 0, "new": 0})
    for path in sorted((ROOT / "coop").rglob("*.py")):
        rel = path.relative_to(ROOT).as_posix()
        which = "today" if base is None or rel in base else "new"
        counts[package(path)][which] += code_lines(path.read_text())
    total = {k: sum(c[k] for c in counts.values()) for k in ("today", "new")}
    if args.json:
        print(json.dumps({"packages": counts, "total": total}, indent=1))
        return
    print(f"{'package':<16} {'today':>7} {'new':>7}")
    for name, c in sorted(counts.items()):
        print(f"{name:<16} {c['today']:>7} {c['new']:>7}")
    print(f"{'total':<16} {total['today']:>7} {total['new']:>7}")


if __name__ == "__main__":
    main()
