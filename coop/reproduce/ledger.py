"""A ledger of reproduced values: what was checked, against what, of which kind, and how closely.

Each notebook records one entry per number it compares. Every entry has a **kind**, which says
what sort of evidence it is:

``published``
    an independent recomputation of a number printed in the thesis. The reference must be a
    :class:`~coop.reproduce.published.Printed` value, and the default tolerance is half a unit
    in its last printed digit.
``peer``
    an independent recomputation of a number printed by another author (Demirel et al.), not
    the thesis. It is reported beside the thesis's numbers, never counted among them.
``identity``
    a value that one of the thesis's equations says the computed value must equal (or, with
    ``relation="at most"``, must not exceed). The reference is computed another way.
``round-trip``
    recovery of a ground truth that this project itself put into synthetic data (the virtual
    labs). It tests a method, not the thesis.
``real data``
    a method of the thesis (or of this project) applied to real logs from another lab's rig,
    scored against a target stated before the run (a fit percentage, a baseline) or against
    the manufacturer's sheet. It tests the method on hardware, not the thesis, and is not
    counted as reproduced.
``fitted``
    a printed number used to fit something the thesis does not publish. The residual is shown;
    it is never evidence of reproduction. Each fitted entry names a fit registered with
    :meth:`Ledger.fit`, which states how many free parameters were fitted to how many distinct
    published numbers.

The **expected** status is recorded by the caller as a literal in the source; it is never
derived from the result (``tests/reproduce/test_ledger_rules.py`` enforces that on the
notebooks). It is one of

``"matches"``
    asserted: in a ledger that is *binding* (the published configuration), an entry that does
    not match raises ``AssertionError`` and stops the notebook;
``"differs"``
    asserted too: a binding entry that *matches* raises ``AssertionError`` ("unexpected
    match"), because a predicted difference that vanished is information;
``"undetermined"``
    the reference is one of many values the thesis's problem allows (an entry of a Lyapunov
    matrix the objective does not pin, the cost of a rule that uses such a matrix). It is shown
    with its note and asserted neither way, and counted neither as a match nor as a difference.

With other parameters (``binding=False``) the entries are recorded and shown, marked as not
binding, and do not stop the notebook.

A tolerance other than the printed-precision default needs a ``reason``, shown on the page.

The Reproduced page's headline (:func:`headline`) counts only **thesis numbers recomputed
independently, at printed precision**: ``published`` entries with ``relation="equal"``, a
tolerance no wider than half a unit in the last printed digit, an expectation other than
``"undetermined"``, and no ``fit`` (a published entry that names a fit is checked *given* that
fit: consistent with it, not independent of it). Everything else is counted beside it, each group
as what it is.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

from coop.reproduce.published import Printed

__all__ = [
    "KINDS",
    "EVIDENCE",
    "RELATIONS",
    "EXPECTATIONS",
    "CLOSE",
    "HEADLINE_GROUPS",
    "Entry",
    "Fit",
    "Ledger",
    "load_all",
    "headline",
]

#: The kinds of evidence, in the order the Reproduced page shows them.
KINDS = ("published", "peer", "identity", "round-trip", "real data", "fitted")
#: The kinds that are evidence about the thesis (independent recomputations and identities).
EVIDENCE = ("published", "identity")
RELATIONS = ("equal", "at most", "at least")
EXPECTATIONS = ("matches", "differs", "undetermined")
#: The groups of :func:`headline`, in the order the Reproduced page shows them: ``(group, what
#: the headline calls its rows, the page's section title)``, one place for both wordings.
HEADLINE_GROUPS = (
    (
        "thesis",
        "thesis numbers recomputed independently, at printed precision",
        "Thesis numbers, recomputed independently at printed precision",
    ),
    (
        "thesis, wider tolerance",
        "thesis numbers recomputed at a stated wider tolerance",
        "Thesis numbers at a stated wider tolerance",
    ),
    (
        "thesis, bound",
        "thesis numbers used as bounds (computed ≤ or ≥ printed)",
        "Thesis numbers as bounds",
    ),
    (
        "thesis, given a fit",
        "thesis numbers checked given a fit (consistent with it, not independent)",
        "Thesis numbers checked given a fit (consistent with it, not independent)",
    ),
    (
        "undetermined",
        "thesis numbers the problem does not determine (shown, not counted)",
        "Thesis numbers the problem does not determine (shown, not counted)",
    ),
    (
        "peer",
        "a peer's printed numbers (Demirel et al.), recomputed",
        "A peer's numbers (Demirel et al.), not the thesis's",
    ),
    (
        "identity",
        "identities and inequalities the thesis's equations demand",
        "Identities and inequalities the thesis's equations demand",
    ),
    (
        "round-trip",
        "round trips through our own synthetic data",
        "Round trips through our own synthetic data (not reproduction)",
    ),
    (
        "real data",
        "the method on another lab's real logs",
        "Real logs from another lab's rig (the method on hardware, not reproduction)",
    ),
    (
        "fitted",
        "fitted to printed numbers (never evidence)",
        "Fitted to printed numbers (never evidence)",
    ),
)
#: Relative differences up to this count as "close" rather than "differs".
CLOSE = 0.05


#: How each relation is shown beside the tolerance.
_RELATION_MARK = {"equal": "±", "at most": "≤ ", "at least": "≥ "}


@dataclass
class Entry:
    """One compared number.

    Examples
    --------
    A printed 1.25 carries half a unit of its last digit, 0.004 relative, as its tolerance:

    >>> from coop.reproduce.ledger import Ledger
    >>> from coop.reproduce.published import Printed
    >>> ledger = Ledger("chapter 9", "09_example")
    >>> e = ledger.check("Table 9.9", "a value", Printed("1.25"), 1.2504, kind="published")
    >>> e.tolerance, e.expected
    (0.004, 'matches')
    """

    artefact: str  # e.g. "Table 2.1"
    quantity: str  # e.g. "guaranteed cost, kappa = 2"
    kind: str  # one of KINDS
    reference: float  # the printed value, or the value an equation demands
    computed: float
    tolerance: float  # relative
    expected: str  # "matches", "differs" or "undetermined", recorded as a literal
    printed: str = ""  # the reference as printed in the thesis ("" if not printed)
    relation: str = "equal"
    reason: str = ""  # why the tolerance is not the printed-precision default
    note: str = ""  # why a difference is expected, or what the row means
    link: str = ""  # page#anchor of the explanation
    fit: str = ""  # for kind "fitted": the name of the fit
    binding: bool = True  # False: recorded under non-published parameters, not asserted

    @property
    def relative_difference(self) -> float:
        if self.reference == 0:
            return abs(self.computed)
        return (self.computed - self.reference) / abs(self.reference)

    @property
    def status(self) -> str:
        rel = self.relative_difference
        if self.relation == "at most":
            return "matches" if rel <= self.tolerance else "differs"
        if self.relation == "at least":
            return "matches" if rel >= -self.tolerance else "differs"
        if abs(rel) <= self.tolerance:
            return "matches"
        return "close" if abs(rel) <= CLOSE else "differs"

    @property
    def as_expected(self) -> bool:
        if self.expected == "undetermined":
            return True
        return (self.status == "matches") == (self.expected == "matches")

    @property
    def group(self) -> str:
        """This entry's group in :func:`headline` (see the module docstring)."""
        if self.kind != "published":
            return self.kind
        if self.expected == "undetermined":
            return "undetermined"
        if self.fit:
            return "thesis, given a fit"
        if self.relation != "equal":
            return "thesis, bound"
        if self.printed and self.tolerance <= _printed_half_unit(self.printed) * (1 + 1e-9):
            return "thesis"
        return "thesis, wider tolerance"


def _printed_half_unit(text: str) -> float:
    return Printed(text).relative_half_unit


@dataclass(frozen=True)
class Fit:
    """A fit of unpublished quantities to published numbers.

    Examples
    --------
    >>> from coop.reproduce.ledger import Fit
    >>> Fit("weights", 6, 8, "the section 4.2 weights").parameters
    6
    """

    name: str
    parameters: int  # free parameters fitted
    distinct_numbers: int  # distinct published numbers they were fitted to
    what: str


@dataclass
class Ledger:
    """The entries of one chapter.

    ``binding`` is True when the notebook runs with the published configuration; see the module
    docstring.

    Examples
    --------
    A comparison that fails where it was expected to match stops the notebook:

    >>> from coop.reproduce.ledger import Ledger
    >>> from coop.reproduce.published import Printed
    >>> ledger = Ledger("chapter 9", "09_example")
    >>> ledger.check("Table 9.9", "a value", Printed("1.25"), 1.3, kind="published")
    ... # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    AssertionError: Table 9.9, a value: computed 1.3 vs published 1.25 (relative difference ...
    """

    chapter: str
    page: str
    binding: bool = True
    entries: list = field(default_factory=list)
    fits: dict = field(default_factory=dict)

    def fit(self, name: str, parameters: int, distinct_numbers: int, what: str) -> Fit:
        """Register a fit: ``parameters`` free parameters fitted to ``distinct_numbers``
        distinct published numbers."""
        f = Fit(name, int(parameters), int(distinct_numbers), what)
        self.fits[name] = f
        return f

    def check(
        self,
        artefact: str,
        quantity: str,
        reference,
        computed: float,
        *,
        kind: str,
        expect: str = "matches",
        tolerance: float | None = None,
        reason: str = "",
        relation: str = "equal",
        anchor: str = "",
        note: str = "",
        fit: str = "",
        binding: bool = True,
    ) -> Entry:
        """Record one compared value; raise ``AssertionError`` if a binding expectation fails.

        Parameters
        ----------
        reference : Printed or float
            For ``kind="published"`` and ``"fitted"``, the printed value
            (:func:`coop.reproduce.published.printed`). Otherwise the reference value.
        tolerance : float, optional
            Relative tolerance. Defaults to half a unit in the last printed digit; required for
            the other kinds. A tolerance other than that default needs ``reason``.
        relation : ``"equal"``, ``"at most"`` or ``"at least"``
            ``"at most"`` asserts ``computed <= reference * (1 + tolerance)``; ``"at least"``
            asserts ``computed >= reference * (1 - tolerance)`` (a target, a baseline to beat).
        expect : ``"matches"``, ``"differs"`` or ``"undetermined"``
            Recorded as a literal. ``"differs"`` and ``"undetermined"`` need ``note`` saying why.
        binding : bool
            False records this entry without asserting it even in a binding ledger (for a row
            whose premise does not hold in this run, such as a round trip on logs that did not
            come from the virtual lab's default procedure).
        """
        where = f"{artefact}, {quantity}"
        if kind not in KINDS:
            raise ValueError(f"{where}: kind: one of {KINDS}, got {kind!r}")
        if expect not in EXPECTATIONS:
            raise ValueError(f"{where}: expect: one of {EXPECTATIONS}, got {expect!r}")
        if relation not in RELATIONS:
            raise ValueError(f"{where}: relation: one of {RELATIONS}, got {relation!r}")
        printed_text = ""
        if isinstance(reference, Printed):
            printed_text = reference.text
            default_tol = reference.relative_half_unit
        elif kind in ("published", "peer", "fitted"):
            raise ValueError(
                f"{where}: a {kind} entry needs the printed value "
                "(coop.reproduce.published.printed), got a bare number"
            )
        else:
            default_tol = None
        if tolerance is None:
            if default_tol is None:
                raise ValueError(f"{where}: tolerance: required for a {kind} entry")
            tolerance = default_tol
        elif not reason and not (default_tol is not None and math.isclose(tolerance, default_tol)):
            raise ValueError(
                f"{where}: reason: a tolerance other than half a unit in the last "
                "printed digit needs a reason"
            )
        if kind == "fitted" and fit not in self.fits:
            raise ValueError(
                f"{where}: fit: a fitted entry names a fit registered with Ledger.fit, got {fit!r}"
            )
        if fit and kind not in ("fitted", "published"):
            raise ValueError(
                f"{where}: fit: only a fitted entry, or a published one checked "
                f"given a fit, names a fit (got kind {kind!r})"
            )
        if fit and fit not in self.fits:
            raise ValueError(f"{where}: fit: {fit!r} is not registered with Ledger.fit")
        if expect in ("differs", "undetermined") and not note:
            raise AssertionError(f"{where}: an expected {expect!r} needs a note saying why")
        reference = float(reference)
        computed = float(computed)
        if not (math.isfinite(reference) and math.isfinite(computed)):
            raise AssertionError(
                f"{where}: non-finite value (reference {reference}, computed {computed})"
            )
        link = f"{self.page}#{anchor}" if anchor else self.page
        entry = Entry(
            artefact,
            quantity,
            kind,
            reference,
            computed,
            float(tolerance),
            expect,
            printed_text,
            relation,
            reason,
            note,
            link,
            fit,
            self.binding and binding,
        )
        if entry.binding and expect == "matches" and entry.status != "matches":
            rel = entry.relative_difference
            raise AssertionError(
                f"{where}: computed {computed:.6g} vs {kind} {printed_text or reference:} "
                f"(relative difference {rel:+.3e}, tolerance {tolerance:.3e}, {relation})"
            )
        if entry.binding and expect == "differs" and entry.status == "matches":
            raise AssertionError(
                f"{where}: unexpected match: computed {computed:.6g} vs {kind} "
                f"{printed_text or reference:} within {tolerance:.3e}, although a difference was "
                f"expected ({note}); update the expectation and its explanation"
            )
        self.entries.append(entry)
        return entry

    def frame(self):
        """The entries as a pandas DataFrame (for display on a chapter page); a ``binding`` column
        appears when some entry was recorded under other parameters than the published ones."""
        import pandas as pd

        rows = [
            {
                "artefact": e.artefact,
                "quantity": e.quantity,
                "kind": e.kind,
                "reference": e.printed or f"{e.reference:.6g}",
                "computed": f"{e.computed:.6g}",
                "rel. diff.": f"{e.relative_difference:+.2e}",
                "tolerance": f"{_RELATION_MARK[e.relation]}{e.tolerance:.1e}",
                "expected": e.expected,
                "status": e.status,
            }
            for e in self.entries
        ]
        if any(not e.binding for e in self.entries):
            for row, e in zip(rows, self.entries):
                row["binding"] = "yes" if e.binding else "no (other parameters)"
        return pd.DataFrame(rows)

    def save(self, folder: str | Path) -> Path:
        """Write ``<folder>/<chapter>.json``."""
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / f"{self.chapter}.json"
        data = {
            "chapter": self.chapter,
            "page": self.page,
            "binding": self.binding,
            "fits": [asdict(f) for f in self.fits.values()],
            "entries": [
                dict(
                    asdict(e),
                    status=e.status,
                    as_expected=e.as_expected,
                    relative_difference=e.relative_difference,
                    group=e.group,
                )
                for e in self.entries
            ],
        }
        path.write_text(json.dumps(data, indent=1))
        return path


def load_all(folder: str | Path) -> list[dict]:
    """Every saved ledger in ``folder``, sorted by chapter name.

    Examples
    --------
    >>> from coop.reproduce.ledger import Ledger
    >>> from coop.reproduce.published import Printed
    >>> ledger = Ledger("chapter 9", "09_example")
    >>> import tempfile
    >>> from coop.reproduce.ledger import load_all
    >>> _ = ledger.check("Table 9.9", "a value", Printed("1.25"), 1.2504, kind="published")
    >>> folder = tempfile.mkdtemp()
    >>> _ = ledger.save(folder)
    >>> [(c["chapter"], len(c["entries"])) for c in load_all(folder)]
    [('chapter 9', 1)]
    """
    folder = Path(folder)
    return [json.loads(p.read_text()) for p in sorted(folder.glob("*.json"))]


def headline(entries) -> dict:
    """Count saved ledger entries by group: ``{group: {"rows", "match", "expected_differ",
    "unexpected"}}``, every group of :data:`HEADLINE_GROUPS` present.

    ``entries`` are the dicts of :meth:`Ledger.save` (``load_all``). The first group,
    ``"thesis"``, is the headline: published thesis numbers, relation "equal", at a tolerance no
    wider than half a unit in the last printed digit, not undetermined.

    Examples
    --------
    >>> from coop.reproduce.ledger import Ledger
    >>> from coop.reproduce.published import Printed
    >>> ledger = Ledger("chapter 9", "09_example")
    >>> import tempfile
    >>> from coop.reproduce.ledger import headline, load_all
    >>> e = ledger.check("Table 9.9", "a value", Printed("1.25"), 1.2504, kind="published")
    >>> folder = tempfile.mkdtemp()
    >>> _ = ledger.save(folder)
    >>> headline(load_all(folder)[0]["entries"])["thesis"]
    {'rows': 1, 'match': 1, 'expected_differ': 0, 'unexpected': 0}
    """
    counts = {
        g: {"rows": 0, "match": 0, "expected_differ": 0, "unexpected": 0}
        for g, *_ in HEADLINE_GROUPS
    }
    for e in entries:
        c = counts[e["group"]]
        c["rows"] += 1
        c["match"] += e["status"] == "matches"
        c["expected_differ"] += e["expected"] == "differs"
        c["unexpected"] += not e["as_expected"]
    return counts
