"""One table style for the book: numbers to six significant figures, nothing left out, and a
dash where a table has no value.

By default pandas shows a DataFrame with its text cells cut to 50 characters and ``...``
(``display.max_colwidth``), and a table of more than 60 rows as its first and last five
(``display.max_rows``): a check's statement on a chapter page ended mid-word, and chapter 3's
list of checks showed 10 of its 69 rows. A book's table shows all of its rows and all of its
text, wrapped in its cells; ``tests/browser`` checks that no cell of the built book ends in an
ellipsis.

A cell without a value (a quantity the method does not have, such as the Coulomb friction of the
thesis's friction-free fit, or the cost of a sequence that never serves a plant) is shown as
:data:`MISSING` in the book's HTML, not as ``NaN``: the notebooks put those there; a number they
compute is checked (by the ledger or an assertion) before it is shown. An infinite value stays
``inf``: it is a result (a schedule beyond its loss limit has an infinite expected cost).
"""

from __future__ import annotations

__all__ = ["SIGNIFICANT_FIGURES", "MISSING", "apply", "html"]

#: Significant figures of the numbers in the book's tables: costs to 6, gains to 4-6 (a
#: printed value's own digits are compared by the ledger, not by the display).
SIGNIFICANT_FIGURES = 6
#: What a table shows where it has no value (pandas' NaN or None).
MISSING = "\u2014"


def apply() -> None:
    """Set pandas' display options for the book's tables, and show DataFrames in a notebook as
    :func:`html` does (call once per notebook).

    Examples
    --------
    >>> import pandas as pd
    >>> apply()
    >>> text = "a statement longer than the fifty characters pandas shows by default"
    >>> pd.DataFrame({"check": [text], "value": [2 / 3]}).to_string(index=False).split("\\n")[1]
    'a statement longer than the fifty characters pandas shows by default 0.666667'
    >>> len(pd.DataFrame({"n": range(100)}).to_string().splitlines())  # header and 100 rows
    101
    >>> for option in ("float_format", "max_colwidth", "max_rows"):
    ...     pd.reset_option(f"display.{option}")
    """
    import pandas as pd

    pd.set_option("display.float_format", f"{{:.{SIGNIFICANT_FIGURES}g}}".format)
    pd.set_option("display.max_colwidth", None)
    pd.set_option("display.max_rows", None)
    try:
        from IPython import get_ipython
    except ImportError:  # outside IPython there is no notebook display to set
        return
    shell = get_ipython()
    if shell is not None:
        shell.display_formatter.formatters["text/html"].for_type(pd.DataFrame, html)


def html(frame) -> str:
    """``frame`` as pandas shows it in a notebook, with :data:`MISSING` where it has no value
    (pandas' own notebook HTML fixes that cell to ``NaN``, with no option to change it, so this
    calls ``to_html`` with the display options it reads).

    Examples
    --------
    >>> import numpy as np
    >>> import pandas as pd
    >>> cells = html(pd.DataFrame({"Fc [N]": [np.nan, 0.126]})).split("<td>")[1:]
    >>> [c.split("<")[0] for c in cells]
    ['\u2014', '0.126']
    """
    import pandas as pd

    return frame.to_html(
        na_rep=MISSING,
        notebook=True,
        float_format=pd.get_option("display.float_format"),
        max_rows=pd.get_option("display.max_rows"),
        max_cols=pd.get_option("display.max_columns"),
        show_dimensions=pd.get_option("display.show_dimensions"),
    )
