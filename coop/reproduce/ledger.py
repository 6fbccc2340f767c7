"""A ledger of reproduced values: published, computed, difference, status.

Each notebook adds one entry per number it reproduces. ``check`` fails the
notebook (``AssertionError``) when a value that is claimed to match drifts
past its tolerance; values known to differ are recorded with the reason and
a link to the book's explanation. The ledgers are saved as JSON and the
book's "Reproduced" page is generated from them.
"""
from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

#: Relative differences up to this count as "close" rather than "differs".
CLOSE = 0.05


@dataclass
class Entry:
    """One reproduced number."""

    artefact: str          # e.g. "Table 2.1"
    quantity: str          # e.g. "guaranteed cost, kappa = 2"
    published: float
    computed: float
    tolerance: float       # relative tolerance for "matches"
    link: str = ""         # page#anchor of the explanation
    note: str = ""
    kind: str = "published"  # "published": a number printed in the thesis;
                             # "identity": a value an equation of the thesis says must hold

    @property
    def relative_difference(self) -> float:
        if self.published == 0:
            return abs(self.computed)
        return (self.computed - self.published) / abs(self.published)

    @property
    def status(self) -> str:
        rel = abs(self.relative_difference)
        if rel <= self.tolerance:
            return "matches"
        return "close" if rel <= CLOSE else "differs"


@dataclass
class Ledger:
    """The entries of one chapter."""

    chapter: str
    page: str
    entries: list = field(default_factory=list)

    def check(self, artefact: str, quantity: str, published: float, computed: float,
              tolerance: float, expect: str = "matches", anchor: str = "", note: str = "",
              kind: str = "published") -> Entry:
        """Record one value; raise ``AssertionError`` if it does not behave as ``expect``.

        ``expect="matches"`` asserts ``|computed - published| <= tolerance * |published|``.
        ``expect="differs"`` records a known, explained difference (no assertion
        on the value, but ``note`` must say why).
        ``kind="identity"`` marks a reference value that is not printed in the
        thesis but that one of its equations says the computed value must equal.
        """
        if kind not in ("published", "identity"):
            raise ValueError(f"kind: 'published' or 'identity', got {kind!r}")
        if not (math.isfinite(published) and math.isfinite(computed)):
            raise AssertionError(f"{artefact}, {quantity}: non-finite value "
                                 f"(published {published}, computed {computed})")
        link = f"{self.page}#{anchor}" if anchor else self.page
        entry = Entry(artefact, quantity, float(published), float(computed), float(tolerance), link,
                      note, kind)
        if expect == "matches":
            if entry.status != "matches":
                raise AssertionError(
                    f"{artefact}, {quantity}: computed {computed:.6g} vs published {published:.6g} "
                    f"(relative difference {entry.relative_difference:+.3%}, tolerance {tolerance:.3%})")
        elif expect == "differs":
            if not note:
                raise AssertionError(f"{artefact}, {quantity}: a known difference needs a note")
        else:
            raise ValueError(f"expect: 'matches' or 'differs', got {expect!r}")
        self.entries.append(entry)
        return entry

    def frame(self):
        """The entries as a pandas DataFrame (for display)."""
        import pandas as pd
        rows = [{"artefact": e.artefact, "quantity": e.quantity, "reference": e.kind,
                 "published": e.published,
                 "computed": e.computed, "rel. diff.": e.relative_difference,
                 "tolerance": e.tolerance, "status": e.status} for e in self.entries]
        return pd.DataFrame(rows)

    def save(self, folder: str | Path) -> Path:
        """Write ``<folder>/<chapter>.json``."""
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / f"{self.chapter}.json"
        data = {"chapter": self.chapter, "page": self.page,
                "entries": [dict(asdict(e), status=e.status,
                                 relative_difference=e.relative_difference) for e in self.entries]}
        path.write_text(json.dumps(data, indent=1))
        return path


def load_all(folder: str | Path) -> list[dict]:
    """Every saved ledger in ``folder``, sorted by chapter name."""
    folder = Path(folder)
    return [json.loads(p.read_text()) for p in sorted(folder.glob("*.json"))]
