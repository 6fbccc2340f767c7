"""The printable PDF (``make pdf``, run by ``make browser-test`` first): it exists, it has a
bookmark for every page of the table of contents in reading order, and each chapter's title is
in its text. Expected values come from ``book/_toc.yml`` and the chapters' own first headings
in the built HTML, not from the printing script."""

from __future__ import annotations

import re
import unicodedata
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
HTML = ROOT / "book" / "_build" / "html"
PDF = HTML / "coop-book.pdf"


def _toc_pages() -> list[str]:
    spec = yaml.safe_load((ROOT / "book" / "_toc.yml").read_text())
    return [spec["root"]] + [c["file"] for part in spec["parts"] for c in part["chapters"]]


def _first_heading(page: str) -> str:
    html = (HTML / f"{page}.html").read_text()
    h1 = re.search(r"<h1[^>]*>(.*?)</h1>", html, re.S).group(1)
    return re.sub(r"\s+", " ", re.sub(r"<[^>]+>", "", h1)).replace("#", "").strip()


@pytest.fixture(scope="module")
def reader():
    pypdf = pytest.importorskip("pypdf")
    assert PDF.is_file(), "no book/_build/html/coop-book.pdf (run `make pdf` after `make book`)"
    return pypdf.PdfReader(str(PDF))


def test_one_bookmark_per_page_in_reading_order(reader):
    pages = _toc_pages()
    outline = [item.title for item in reader.outline]
    assert len(outline) == len(pages)
    for title, page in zip(outline, pages):
        assert title.replace("¶", "").strip() == _first_heading(page), page
    starts = [reader.get_destination_page_number(item) for item in reader.outline]
    assert starts == sorted(starts) and len(set(starts)) == len(starts)


def test_every_chapter_is_printed(reader):
    starts = [reader.get_destination_page_number(item) for item in reader.outline] + [
        len(reader.pages)
    ]
    for k, page in enumerate(_toc_pages()):
        if not page.startswith("chapters/0"):
            continue
        # NFKC undoes the font's ligatures (the "fi" of "identification" is one glyph)
        first = " ".join(
            unicodedata.normalize("NFKC", reader.pages[starts[k]].extract_text()).split()
        )
        words = _first_heading(page).split()[:3]
        assert " ".join(words) in first, f"{page}: its title is not on its first printed page"
        assert starts[k + 1] - starts[k] >= 3, f"{page}: fewer than 3 printed pages"
    assert len(reader.pages) > 100
