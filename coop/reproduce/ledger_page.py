"""The Reproduced page: its headline and its tables, from the saved ledgers.

The headline counts one thing, stated as such: **thesis numbers recomputed independently, at
printed precision** (:func:`coop.reproduce.ledger.headline`, group ``"thesis"``). Every other
group (wider tolerances, bounds, undetermined values, a peer's numbers, identities, round
trips, real data, fits) is counted beside it under its own name, never added to it.
"""

from __future__ import annotations

import html

import pandas as pd

from coop.reproduce.ledger import HEADLINE_GROUPS, headline

__all__ = ["headline_text", "group_table", "TITLES"]

#: Section titles of the page, by group (from :data:`coop.reproduce.ledger.HEADLINE_GROUPS`).
TITLES = {group: title for group, _, title in HEADLINE_GROUPS}


def headline_text(entries) -> str:
    """The page's headline as Markdown, from the saved ledger entries (``load_all``).

    Examples
    --------
    >>> e = {"group": "thesis", "status": "matches", "expected": "matches",
    ...      "as_expected": True, "binding": True}
    >>> headline_text([e, dict(e, status="close", expected="differs")]).split(";")[0]
    '**1 of 2 thesis numbers, recomputed independently, match at printed precision**'
    """
    counts = headline(entries)
    t = counts["thesis"]
    other = t["rows"] - t["match"]
    lines = [
        f"**{t['match']} of {t['rows']} thesis numbers, recomputed independently, match at "
        f"printed precision**; "
        + (
            f"the other {other} differ, as recorded in their expectations, and their notes "
            "say why."
            if other == t["expected_differ"]
            else f"{t['expected_differ']} were recorded as expected to differ."
        )
    ]
    beside = []
    for group, label, _ in HEADLINE_GROUPS[1:]:
        c = counts[group]
        if not c["rows"]:
            continue
        if group == "undetermined":
            beside.append(f"{label}: {c['rows']}")
        elif group == "fitted":
            beside.append(f"{label}: {c['rows']} rows, their residuals shown")
        else:
            beside.append(f"{label}: {c['match']} of {c['rows']} hold")
    lines.append("Beside it, each counted as what it is: " + "; ".join(beside) + ".")
    unexpected = sum(c["unexpected"] for c in counts.values())
    lines.append(
        f"Rows whose outcome was not the expected one: {unexpected}."
        if unexpected
        else "Every row came out as expected."
    )
    not_binding = sum(1 for e in entries if not e["binding"])
    if not_binding:
        lines.append(
            f"{not_binding} rows were recorded under non-published parameters and did not bind."
        )
    return " ".join(lines)


def _fmt(x: float) -> str:
    return f"{x:.6g}"


def group_table(rows: pd.DataFrame) -> str:
    """One group's rows as an HTML table (pandas ``Styler``), with each row's note, tolerance
    reason and a link to the section that explains it.

    ``rows`` holds the saved entries' fields (one row per entry).

    Examples
    --------
    >>> from coop.reproduce.ledger import Ledger
    >>> from coop.reproduce.published import Printed
    >>> ledger = Ledger("chapter 9", "09_example")
    >>> import tempfile
    >>> import pandas as pd
    >>> from coop.reproduce.ledger import load_all
    >>> from coop.reproduce.ledger_page import group_table
    >>> _ = ledger.check("Table 9.9", "a value", Printed("1.25"), 1.2504, kind="published")
    >>> folder = tempfile.mkdtemp()
    >>> _ = ledger.save(folder)
    >>> "<table" in group_table(pd.DataFrame(load_all(folder)[0]["entries"]))
    True
    """
    shown = []
    for _, r in rows.iterrows():
        page = r["link"].split("#")[0].replace(".html", "")
        small = [html.escape(r["note"])] if r["note"] else []
        if r["reason"]:
            small.append("tolerance: " + html.escape(r["reason"]))
        if r["fit"]:
            small.append("fit: " + html.escape(r["fit"]))
        if not r["binding"]:
            small.append("recorded under non-published parameters: not asserted")
        note = f"<br/><small>{'<br/>'.join(small)}</small>" if small else ""
        mark = {"at most": "≤ ", "at least": "≥ "}.get(r["relation"], "± ")
        shown.append(
            {
                "artefact": html.escape(r["artefact"]),
                "quantity": html.escape(r["quantity"]) + note,
                "reference": html.escape(r["printed"] or _fmt(r["reference"])),
                "computed": _fmt(r["computed"]),
                "rel. diff.": f"{r['relative_difference']:+.2e}",
                "tolerance": f"{mark}{r['tolerance']:.1e}",
                "expected": r["expected"],
                "status": f"<b>{r['status']}{'' if r['as_expected'] else ' (unexpected)'}</b>",
                "explained in": f'<a href="{html.escape(r["link"])}">{html.escape(page)}</a>',
            }
        )
    styler = pd.DataFrame(shown).style.hide(axis="index").set_table_attributes('class="table"')
    return f'<div class="ledger-table">{styler.to_html()}</div>'
