"""One figure style for the book: drawn at print width, so text prints at its own size.

A figure is drawn at most :data:`PRINT_WIDTH_IN` inches wide (the book's text column, printed),
with text of at least :data:`MIN_FONT_PT` points. Shown at that width on paper or in the PDF,
its text keeps that size; a figure drawn 13 in wide and shrunk to the column would print its
10-pt text at 5 pt. ``tests/test_notebooks.py`` measures every figure the notebooks draw.
"""

from __future__ import annotations

__all__ = ["PRINT_WIDTH_IN", "MIN_FONT_PT", "DPI", "apply", "figure_widths_in"]

#: The printed text column of the book and its PDF [in].
PRINT_WIDTH_IN = 6.5
#: The smallest text size in a figure [pt].
MIN_FONT_PT = 9.0
#: Figure resolution [dots per inch]; the notebooks show figures at twice this (retina).
DPI = 100


def apply() -> None:
    """Set matplotlib's parameters for the book's figures (call once per notebook).

    Examples
    --------
    >>> import matplotlib
    >>> apply()
    >>> matplotlib.rcParams["figure.figsize"][0] <= PRINT_WIDTH_IN
    True
    """
    import matplotlib

    size = MIN_FONT_PT
    matplotlib.rcParams.update(
        {
            "figure.figsize": (PRINT_WIDTH_IN, 4.0),
            "figure.dpi": DPI,
            "savefig.dpi": 2 * DPI,
            "figure.facecolor": "white",
            "font.size": size,
            "axes.titlesize": size + 1,
            "axes.labelsize": size,
            "xtick.labelsize": size,
            "ytick.labelsize": size,
            "legend.fontsize": size,
            "legend.title_fontsize": size,
            "figure.titlesize": size + 1,
        }
    )
    try:
        from matplotlib_inline.backend_inline import set_matplotlib_formats
    except ImportError:  # outside Jupyter
        return
    set_matplotlib_formats("retina")  # twice the pixels at the same size


def figure_widths_in(notebook) -> list[tuple[int, float]]:
    """``(cell index, width in inches)`` of every PNG figure in an executed notebook, read from
    the PNG's own header: figures are drawn at :data:`DPI` and shown at twice the pixels.

    Examples
    --------
    >>> import json, tempfile
    >>> from pathlib import Path
    >>> from coop.reproduce.figure_style import figure_widths_in
    >>> nb = {"cells": [{"cell_type": "markdown", "source": "no figure"}]}
    >>> path = Path(tempfile.mkdtemp()) / "empty.ipynb"
    >>> _ = path.write_text(json.dumps(nb))
    >>> figure_widths_in(path)
    []
    """
    import base64
    import json
    import struct
    from pathlib import Path

    widths = []
    for n, cell in enumerate(json.loads(Path(notebook).read_text())["cells"]):
        for out in cell.get("outputs", []):
            png = out.get("data", {}).get("image/png")
            if png:
                raw = base64.b64decode(png)
                if raw[:8] != b"\x89PNG\r\n\x1a\n":
                    raise ValueError(f"{notebook}, cell {n}: an image/png output that is no PNG")
                widths.append((n, struct.unpack(">I", raw[16:20])[0] / (2 * DPI)))
    return widths
